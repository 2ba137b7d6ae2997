"""The compiled perception paths added for speed against what they replace, bit for bit:
the pruned band table against the full loop, the exact wall compass's kernels against its
numpy code, the colour's connected components against OpenCV's. (The other kernels:
tests/test_perception_kernels.py, whose helpers these use.)"""

from __future__ import annotations

import math
import subprocess
import sys

import cv2
import numpy as np

from perception import _kernels as K
from perception.openings import refine_axis_offset
from test_perception_kernels import _both, _fan, same


def test_the_pruned_band_table_is_the_full_loop() -> None:
    """``band_table`` tests only the origins near a point's band; ``band_table_full`` tests
    all. Origins along a line (evenly spaced, as the judged positions are) and scattered,
    points right at a band's edge, NaN and inf, widths of zero and inf, far coordinates."""
    rng = np.random.default_rng(11)
    for i in range(3000):
        n, kn = int(rng.integers(0, 40)), int(rng.integers(0, 25))
        pts = rng.uniform(-3, 3, (n, 2)) * float(rng.choice([1.0, 1.0, 1e3, 1e8]))
        turn = math.radians(45 * int(rng.integers(8)))
        origins = np.arange(kn)[:, None] * 0.04 * np.array([math.cos(turn), math.sin(turn)])
        if i % 3 == 0:
            origins = rng.uniform(-2, 2, (kn, 2))
        if i % 11 == 0 and kn:
            origins[rng.random(kn) < 0.3] = np.nan
        d = np.radians(np.arange(8) * 45.0) if i % 2 else rng.uniform(-math.pi, math.pi, 8)
        ux, uy = np.cos(d), np.sin(d)
        if i % 2:
            ux[0], uy[0] = 1.0, 0.0
        widths = rng.choice([0.11, 0.2, 2.0, 0.0, np.inf], 8) if i % 4 else rng.uniform(0, .3, 8)
        if n and kn and i % 5 == 0:         # points on a band's edge as seen from an origin
            for j in range(n):
                o, k = int(rng.integers(kn)), int(rng.integers(8))
                side = float(rng.choice([-1.0, 1.0])) * (widths[k] if np.isfinite(widths[k]) else .1)
                pts[j] = origins[o] + rng.uniform(-1, 2) * np.array([ux[k], uy[k]]) \
                    + side * np.array([-uy[k], ux[k]])
        if n and i % 7 == 0:
            pts[rng.random(n) < 0.2] = rng.choice([np.nan, np.inf, -np.inf])
        for exact in (True, False):
            args = (pts, origins, ux, uy, widths, exact)
            assert same(K.band_table(*args), K.band_table_full(*args)), (i, exact)


def test_the_exact_wall_compass_is_the_reference() -> None:
    """refine_axis_offset: clean rooms turned by any offset (the exact triples vote), noisy
    and random fans, faults, guesses near and far, spans wide and narrow, tiny fans."""
    rng = np.random.default_rng(12)
    hits = 0
    for i in range(1500):
        n = int(rng.choice([2, 3, 5, 16, 64, 64, 360]))
        a, r = _fan(rng, n)
        if i % 4 == 0:                       # a clean room, the robot turned by `turn`
            turn = float(rng.uniform(-40, 40))
            w, h = rng.uniform(0.3, 2.0, 2)
            t = np.radians(a + turn)
            with np.errstate(divide="ignore"):
                r = np.minimum(np.abs(w / np.cos(t)), np.abs(h / np.sin(t)))
        guess = float(rng.choice([0.0, rng.uniform(-22.5, 22.5), 21.0, -22.5]))
        span = float(rng.choice([6.0, 2.9, 30.0]))
        fast, ref = _both(refine_axis_offset, r, a, guess, span)
        assert same(fast, ref), i
        hits += fast is not None
    assert hits > 100                        # the walls gave a heading often enough to test


def test_components_are_opencvs() -> None:
    """_components.components against cv2.connectedComponentsWithStats (8-connectivity) of
    the colour's mask in a box: the same count, label image and stats, whatever the box's
    size (odd or even: OpenCV numbers by 2 x 2 blocks), with other labels around, on one and
    two OpenCV threads."""
    rng = np.random.default_rng(13)
    threads = cv2.getNumThreads()
    try:
        for i in range(4000):
            cv2.setNumThreads(1 + i % 2)
            h, w = (int(rng.integers(1, 14)), int(rng.integers(1, 14))) if i % 4 else \
                (int(rng.integers(1, 121)), int(rng.integers(1, 161)))
            label = rng.integers(0, 4, (h + 4, w + 6)).astype(np.uint8)
            if i % 3 == 0:           # patches: posts and food as the frames show them
                label[:] = 0
                for _ in range(int(rng.integers(1, 6))):
                    y0, x0 = int(rng.integers(0, h + 4)), int(rng.integers(0, w + 6))
                    label[y0:y0 + int(rng.integers(1, 30)), x0:x0 + int(rng.integers(1, 20))] = 2
            elif i % 3 == 1:
                label = np.where(rng.random(label.shape) < rng.uniform(0.05, 0.95), 2,
                                 label).astype(np.uint8)
            if i % 50 == 0:
                label[:] = 2          # no background at all
            ox, oy = int(rng.integers(0, 7)), int(rng.integers(0, 5))
            bw, bh = min(w, label.shape[1] - ox), min(h, label.shape[0] - oy)
            # (not cv2.compare with a number: a 4 x 1 box takes it for a 4-vector)
            mask = (label[oy:oy + bh, ox:ox + bw] == 2).astype(np.uint8) * np.uint8(255)
            n, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
            got = K.components(label, 2, ox, oy, bw, bh)
            assert got[0] == n and same(got[1], labels) and same(got[2], stats), i
    finally:
        cv2.setNumThreads(threads)


def test_loading_the_kernels_loads_every_one_of_them() -> None:
    # perception.pipeline.warm_up runs each compiled loop once, so that no decision of a run
    # pays a load (the robot's wall compass among them); in a fresh interpreter.
    code = ("import numba\nfrom perception import compiled\nk = compiled.kernels()\n"
            "print(sorted(n for n in dir(k) if not n.startswith('_') and "
            "isinstance(getattr(k, n), numba.core.dispatcher.Dispatcher) and "
            "not getattr(k, n).signatures))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=300, check=True).stdout
    assert out.strip() == "['np_mod']"      # called only from within the other loops
