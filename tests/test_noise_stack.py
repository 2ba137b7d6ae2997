"""The gyro's noise stack: pops take each batch from its end; reserve puts new batches under
what is left, so a compiled loop reading the buffer in place takes what pops would have."""

from __future__ import annotations

import numpy as np

from tamwg_mj.sim.noise_stack import NoiseStack


def _popped(stack: NoiseStack, k: int) -> list[float]:
    return [stack.pop() for _ in range(k)]


def test_pops_take_each_batch_from_its_end():
    stack = NoiseStack(np.random.default_rng(5), batch=4)
    ref = np.random.default_rng(5)
    first, second = ref.standard_normal(4), ref.standard_normal(4)
    assert _popped(stack, 6) == [*first[::-1].tolist(), *second[:-3:-1].tolist()]
    assert stack.size == 2 and stack.left() == second[:2].tolist()


def test_reserve_then_reading_in_place_gives_the_pops_stream():
    a = NoiseStack(np.random.default_rng(9), batch=8)
    b = NoiseStack(np.random.default_rng(9), batch=8)
    _popped(a, 3), _popped(b, 3)                  # 5 left of the first batch
    buffer = a.reserve(20)                       # two more batches underneath
    assert a.size == 21 and len(buffer) >= a.size
    taken = [buffer[a.size - 1 - i] for i in range(13)]   # as the drive loops take them
    a.size -= 13
    assert taken == _popped(b, 13)
    assert _popped(a, 10) == _popped(b, 10)      # and the stream goes on the same


def test_reserve_draws_nothing_when_enough_is_left():
    stack = NoiseStack(np.random.default_rng(1), batch=8)
    stack.pop()
    state = stack.rng.bit_generator.state
    stack.reserve(7)
    assert stack.size == 7 and stack.rng.bit_generator.state == state
