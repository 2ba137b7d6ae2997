"""The gyro's white noise: N(0, 1) samples drawn from the episode's Generator in batches.

A draw per control period from numpy costs more than the period's arithmetic, so samples come
in batches of ``NOISE_BATCH`` and are taken from the end of the batch first. The compiled drive
loops read the same stack in place (``reserve`` puts new batches underneath, where ``pop``
would have drawn them next), so both executors consume one stream.
"""

from __future__ import annotations

import numpy as np

NOISE_BATCH = 1024          # samples drawn at once


class NoiseStack:
    """``buffer[:size]`` are the samples still to be taken; the last is taken first."""

    def __init__(self, rng: np.random.Generator, batch: int = NOISE_BATCH) -> None:
        self.rng = rng
        self.batch = batch
        self.buffer = np.zeros(0)
        self.size = 0

    def pop(self) -> float:
        """The next sample (a fresh batch when none is left)."""
        if self.size == 0:
            self.buffer = self.rng.standard_normal(self.batch)
            self.size = self.batch
        self.size -= 1
        return self.buffer.item(self.size)

    def reserve(self, count: int) -> np.ndarray:
        """At least ``count`` samples on the stack; the buffer, for a loop that takes from
        ``buffer[size - 1]`` down and then sets ``size`` to what it left."""
        while self.size < count:
            # The batch pop would draw next goes underneath the samples still left.
            self.buffer = np.concatenate([self.rng.standard_normal(self.batch),
                                          self.buffer[:self.size]])
            self.size += self.batch
        return self.buffer

    def left(self) -> list[float]:
        """The samples still on the stack, bottom first (as ``pop`` would take them reversed)."""
        return self.buffer[:self.size].tolist()
