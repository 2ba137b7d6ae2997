"""The compiled perception kernels (perception._kernels, perception._image_kernels) give the
numpy reference code's results bit for bit: the same values, NaN and inf in the same places,
the same signs of zero (a difference would change percepts, and so whole runs). Each test
runs the kernel path (the default) and the reference (``compiled.USE_KERNELS = False``) on
many random and edge-case inputs."""

from __future__ import annotations

import contextlib
import dataclasses
import math
import os
import sys

import cv2
import numpy as np
import pytest

import perception.compiled as compiled
from fixtures.perception.frame_store import load_frames, read_truth
from perception import _image_kernels as IK
from perception import _kernels as K
from perception.ahead import Visible, _bands, _seen_masks, _seen_masks_numpy, scan_clearances
from perception.ahead import stretches_along
from perception.blobs import _blobs, _blobs_numpy, blobs_of_frame
from perception.camera import default_cameras, pinhole_camera
from perception.colour import COLOURS, classify
from perception.frames import frame_problem
from perception.openings import (_sectors_valid, _spike_filter_numpy, band_clearances,
                                 detect_openings)
from perception.pipeline import perceive
from perception.walls import AXES, densify_views
from tamwg_mj.config.maze import MazeConfig
from tamwg_mj.config.robot import RobotConfig
from tamwg_mj.sim.cameras import camera_infos
from tamwg_mj.worlds.physics import scene_spec

DIRS = [AXES, (0.0, 90.0), (90.0, 0.0, 45.0, 135.0), (30.0, 120.0)]
COLOURS_USED = ("red", "blue", "yellow", "green", "cyan")


@contextlib.contextmanager
def _reference():
    compiled.USE_KERNELS = False
    try:
        yield
    finally:
        compiled.USE_KERNELS = True


def _both(f, *args, **kw):
    """(kernel result, reference result) of one call."""
    assert compiled.USE_KERNELS and compiled.kernels() is not None    # else both are numpy
    fast = f(*args, **kw)
    with _reference():
        return fast, f(*args, **kw)


def same(a, b) -> bool:
    """Bit-for-bit equality of nested results: arrays (dtype, shape, NaN places, signs of
    zero), floats, tuples/lists, dataclasses."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        if a.dtype != b.dtype or a.shape != b.shape:
            return False
        if a.dtype.kind != "f":
            return np.array_equal(a, b)
        nan = np.isnan(a)
        return bool(np.array_equal(nan, np.isnan(b)) and np.array_equal(a[~nan], b[~nan])
                    and np.array_equal(np.signbit(a[~nan]), np.signbit(b[~nan])))
    if isinstance(a, float) or isinstance(b, float):
        if type(a) is not type(b):
            return False
        return (math.isnan(a) and math.isnan(b)) or (a == b and math.copysign(1, a) ==
                                                     math.copysign(1, b))
    if isinstance(a, (tuple, list)):
        return type(a) is type(b) and len(a) == len(b) and all(map(same, a, b))
    if dataclasses.is_dataclass(a):
        return type(a) is type(b) and all(same(getattr(a, f.name), getattr(b, f.name))
                                          for f in dataclasses.fields(a))
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    return type(a) is type(b) and a == b


def _fan(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    """A range fan: random or a (noisy) rectangular room, with faults sprinkled in."""
    a = np.sort(rng.uniform(-180, 180, n)) if rng.random() < 0.3 else \
        np.linspace(-180, 180, n, endpoint=False)
    if rng.random() < 0.3:
        r = rng.uniform(0.05, 3.0, n)
    else:
        cx, cy = rng.uniform(-0.3, 0.3, 2)
        w, h = rng.uniform(0.35, 2.0, 2)
        t = np.radians(a + rng.uniform(-10, 10))
        c, s = np.cos(t), np.sin(t)
        with np.errstate(divide="ignore"):
            r = np.minimum(np.abs(np.where(c > 0, w - cx, -w - cx) / c),
                           np.abs(np.where(s > 0, h - cy, -h - cy) / s))
        if rng.random() < 0.5:
            r = r + rng.normal(0, rng.choice([0.001, 0.01, 0.03]), n)
    fault = rng.random()
    if fault < 0.15:
        r[rng.random(n) < 0.2] = np.nan
    elif fault < 0.25:
        r[rng.random(n) < 0.2] = -1.0
    elif fault < 0.3:
        r[rng.random(n) < 0.3] = np.inf
    elif fault < 0.35:
        r[:] = 0.3
    elif fault < 0.38:
        r[:] = np.nan
    elif fault < 0.41 and n:
        a[0], r[0] = -0.0, -0.0
    return a, r


def test_pairwise_is_numpys_sum() -> None:
    rng = np.random.default_rng(0)
    for dt in (np.float32, np.float64):
        for n in [*range(0, 300), 383, 384, 385, 511, 512, 1000, 4097, 70001]:
            x = (rng.random(n) * rng.choice([1.0, 255.0])).astype(dt)
            if n % 3 == 0:
                x *= rng.choice([-1, 1], n).astype(dt)
            got = dt(0) + IK._pairwise(x, 0, n, dt(0))
            assert np.asarray(got, dt).tobytes() == np.add.reduce(x).tobytes(), (dt, n)


def test_np_mod_is_numpys_remainder() -> None:
    rng = np.random.default_rng(1)
    x = np.concatenate([rng.normal(0, 10, 3000), rng.normal(0, 1e-12, 300),
                        rng.normal(0, 1e6, 300),
                        [0.0, -0.0, 2 * math.pi, -2 * math.pi, 360.0, -360.0, np.nan, np.inf]])
    for y in (2 * math.pi, 360.0, 1.0, -3.0):
        with np.errstate(invalid="ignore"):
            want = x % y
        assert same(np.array([K.np_mod(v, y) for v in x]), want)


def test_spike_filter_is_the_reference() -> None:
    rng = np.random.default_rng(2)
    for i in range(1500):
        n = int(rng.choice([1, 2, 3, 4, 5, 6, 9, 64, 64, 360]))
        r = rng.uniform(-0.5, 3.0, n) if i % 2 else _fan(rng, n)[1]
        r[rng.random(n) < 0.1] = rng.choice([0.0, -0.0, 0.02, 20.0, np.inf, -np.inf, np.nan])
        got = K.spike_filter(r, 0.02, 20.0, 2, 0.05, 0.1)
        assert same(got, _spike_filter_numpy(r)), i
    # readings exactly at the spike threshold below their neighbours' median (not spikes)
    m = rng.uniform(0.3, 3.0, 4000)
    x = m - (0.05 + 0.1 * m)
    tie = m - x == 0.05 + 0.1 * m
    assert tie.sum() > 100
    for mi, xi in zip(m[tie][:200], x[tie][:200]):
        r = np.array([mi, mi, xi, mi, mi, 1.0])
        assert same(K.spike_filter(r, 0.02, 20.0, 2, 0.05, 0.1), _spike_filter_numpy(r))
        assert not np.isnan(_spike_filter_numpy(r)[2])


def test_scan_band_tables_are_the_reference() -> None:
    rng = np.random.default_rng(3)
    for i in range(400):
        n = int(rng.choice([0, 1, 5, 50, 300]))
        pts = rng.uniform(-2.5, 2.5, (n, 2))
        if i % 5 == 0 and n:
            pts[rng.random(n) < 0.2] = np.nan
        if i % 7 == 0 and n:
            pts[: n // 2] = np.round(pts[: n // 2], 1)           # on the positions' lines
        off = float(rng.uniform(-22.5, 22.5)) if i % 3 else 0.0
        clear = scan_clearances(pts, off)
        with _reference():
            clear_ref = scan_clearances(pts, off)        # the kernels are chosen when built
        turn = 45.0 * int(rng.integers(8))
        u = np.array([math.cos(math.radians(turn)), math.sin(math.radians(turn))])
        positions = np.arange(0.0, rng.uniform(0, 2) + 1e-9, 0.04)[:, None] * u[None, :]
        widths = _bands(0.45, float(rng.choice([0.11, 0.2, 2.0])), int(rng.integers(8)))[1]
        assert same(clear(positions, widths), clear_ref(positions, widths)), i
        dirs = list(rng.uniform(-math.pi, math.pi, 8)) if i % 2 else [0.0, math.pi / 2]
        hw = list(rng.uniform(0.05, 0.3, len(dirs)))
        assert same(*_both(band_clearances, pts, dirs, hw)), i
    assert clear(np.empty((0, 2)), widths).shape == (0, 8)


def test_seen_masks_are_the_reference() -> None:
    rng = np.random.default_rng(4)
    for i in range(300):
        n = int(rng.choice([3, 16, 64, 320]))
        a, r = _fan(rng, n)
        a = np.where(np.isfinite(a), a, 0.0)
        vis = Visible(a, np.where(r > 0.02, r, np.nan))
        turn = 45.0 * int(rng.integers(8))
        u = np.array([math.cos(math.radians(turn)), math.sin(math.radians(turn))])
        positions = np.arange(0.0, rng.uniform(0, 2) + 1e-9, 0.04)[:, None] * u[None, :]
        depths = _bands(float(rng.choice([0.3, 0.45])), 0.11, int(rng.integers(8)))[0]
        walls = rng.uniform(0, 1.5, (len(positions), 8))
        walls[rng.random(walls.shape) < 0.2] = np.inf
        if i % 10 == 0:
            walls[:] = 0.0                                          # nothing open
        off = float(rng.uniform(-22.5, 22.5))
        m, known = _seen_masks(K, positions, walls, vis, off, depths)
        m_ref, known_ref = _seen_masks_numpy(positions, walls, vis, off, depths)
        assert same(m, m_ref) and known.tolist() == known_ref, i


def test_seen_depths_are_visible_sees_at_the_boundaries() -> None:
    """Bearings on the rays' own angles (searchsorted ties) and distances a few ulps either
    side of the reach minus the margin: ``Visible.sees``' arithmetic, after its arctan2 and
    hypot, exactly."""
    rng = np.random.default_rng(13)
    for i in range(200):
        a, r = _fan(rng, int(rng.choice([3, 16, 64])))
        vis = Visible(np.where(np.isfinite(a), a, 0.0), np.where(r > 0.02, r, np.nan))
        e, t_n = int(rng.integers(0, 40)), 6
        cols = rng.integers(0, 8, e)
        t = rng.uniform(0.05, 0.7, 8)[:, None] * np.linspace(1 / 6, 1.0, t_n)[None, :]
        ang = rng.choice(np.concatenate([vis.a, rng.uniform(-math.pi, math.pi, 8),
                                         [-math.pi, math.pi, np.nan]]), (e, t_n))
        hi = np.searchsorted(vis.a, ang)
        reach = np.minimum(vis._r_wrapped[hi], vis._r_wrapped[hi + 1])
        dist = reach - 0.02
        for _ in range(int(rng.integers(0, 3))):
            dist = np.nextafter(dist, rng.choice([-np.inf, np.inf], dist.shape))
        got = K.seen_depths(cols, t, ang, dist, vis.a, vis._r_wrapped, 0.02)
        unseen = ~(dist + 0.02 < reach)
        want = np.minimum.reduce(t[cols], axis=1, where=unseen, initial=np.inf) - t[cols][:, 0]
        assert same(got, want), i


def test_stretches_along_are_the_reference() -> None:
    rng = np.random.default_rng(5)
    for i in range(200):
        a, r = _fan(rng, 64)
        vis = Visible(np.where(np.isfinite(a), a, 0.0), np.where(r > 0.02, r, np.nan))
        pts = rng.uniform(-2, 2, (int(rng.integers(0, 200)), 2))
        clear = scan_clearances(pts, 3.0)
        walls = (lambda p, w: np.full((len(p), 8), 1.0)) if i % 4 == 0 else clear
        args = (walls, 45.0 * int(rng.integers(-4, 4)), float(rng.uniform(0, 3)), 0.11, 0.45)
        assert same(*_both(stretches_along, *args, visible=vis, offset_deg=3.0)), i
        assert same(*_both(stretches_along, *args)), i


def test_densify_views_are_the_reference() -> None:
    rng = np.random.default_rng(6)
    for i in range(600):
        a, r = _fan(rng, int(rng.choice([4, 5, 8, 16, 32, 64, 64])))
        a, r = np.sort(a), np.where(np.isfinite(r) & (r > 0.02), r, np.nan)
        off = float(rng.choice([0.0, -0.0, rng.uniform(-22.5, 22.5)]))
        got = _both(densify_views, a, r, off, DIRS[i % len(DIRS)], 0.04)
        assert same(*got), i


def test_sectors_valid_are_the_reference() -> None:
    rng = np.random.default_rng(7)
    for i in range(300):
        a, r = _fan(rng, int(rng.choice([1, 8, 64])))
        dirs = list(rng.uniform(-200, 200, 8)) + [-180.0, 180.0, 0.0, -0.0]
        assert same(*_both(_sectors_valid, a, np.isfinite(r), dirs)), i


def test_detect_openings_is_the_reference() -> None:
    rng = np.random.default_rng(8)
    for i in range(400):
        a, r = _fan(rng, int(rng.choice([0, 3, 5, 16, 64, 64, 180])))
        off = [None, 0.0, float(rng.uniform(-22.5, 22.5))][i % 3]
        kw = dict(half_width=float(rng.choice([0.11, 0.05])), wall_dirs_deg=DIRS[i % len(DIRS)],
                  depth=float(rng.choice([0.45, 0.3])))
        assert same(*_both(detect_openings, r, a, off, **kw)), i


def test_frame_problem_is_the_reference() -> None:
    rng = np.random.default_rng(9)
    cams = [default_cameras()[0], pinhole_camera("odd", 0.0, width=15, height=9),
            pinhole_camera("thin", 0.0, width=1, height=7), pinhole_camera("flat", 0.0, width=6,
                                                                           height=1)]
    for i in range(300):
        cam = cams[i % len(cams)]
        shape = (cam.height, cam.width, 3)
        kind = i % 5
        img = rng.integers(0, 256, shape, dtype=np.uint8) if kind == 0 else \
            np.full(shape, int(rng.integers(0, 40)), np.uint8)
        if kind == 2:
            img[..., 0] = rng.integers(0, 256)                # dark green, bright red
        if kind == 3:
            img = (img + rng.integers(0, 30, shape)).astype(np.uint8)
        if kind == 4:
            img = np.ascontiguousarray(np.broadcast_to(img[:1], shape))
        assert same(*_both(frame_problem, img, cam)), i
        assert same(*_both(frame_problem, img[:, ::-1], cam)), i      # a strided view


def _scene(rng: np.random.Generator, w: int = 160, h: int = 120) -> np.ndarray:
    """Grey walls and floor with coloured patches: sharp or blurred (antialiased edges), at
    the borders, a pixel wide, wider than 128 pixels, shaded, off-palette."""
    img = np.full((h, w, 3), int(rng.integers(60, 200)), np.uint8)
    img[h // 2:] = int(rng.integers(40, 150))
    for _ in range(int(rng.integers(0, 7))):
        colour = COLOURS[COLOURS_USED[int(rng.integers(len(COLOURS_USED)))]]
        rgb = np.array(colour) * 255 * rng.uniform(0.3, 1.0)
        if rng.random() < 0.2:
            rgb = np.roll(rgb, 1) * 0.5 + rgb * 0.5               # off-palette hue
        x0 = int(rng.choice([0, rng.integers(0, w)]))
        y0 = int(rng.choice([0, rng.integers(0, h)]))
        pw = int(rng.choice([1, 2, 3, rng.integers(1, 40), 150]))
        ph = int(rng.choice([1, 2, rng.integers(1, 60), h]))
        img[y0:y0 + ph, x0:x0 + pw] = rgb.astype(np.uint8)
    if rng.random() < 0.5:
        img = cv2.GaussianBlur(img, (3, 3), float(rng.uniform(0.3, 1.2)))
    return img


def test_colour_labels_and_counts_are_opencvs() -> None:
    rng = np.random.default_rng(10)
    for i in range(150):
        img = _scene(rng) if i % 3 else rng.integers(0, 256, (120, 160, 3), dtype=np.uint8)
        fast, ref = _both(classify, img, COLOURS_USED)
        assert same(fast, ref), i
        hist = cv2.calcHist([fast.label], [0], None, [6], [0, 6]).ravel()
        counts, boxes = IK.label_boxes(fast.label, 6)
        assert counts.tolist() == hist.tolist()
        for k in range(1, 6):
            box = cv2.boundingRect(cv2.compare(fast.label, k, cv2.CMP_EQ))
            assert tuple(boxes[k].tolist()) == tuple(box), (i, k)


def test_blobs_are_the_reference() -> None:
    rng = np.random.default_rng(11)
    cam = default_cameras()[1]
    n_blobs = 0
    for i in range(400):
        frame = classify(_scene(rng), COLOURS_USED)
        for k, colour in enumerate(frame.colours, 1):
            got = _blobs(frame, cam, colour, k)
            assert same(got, _blobs_numpy(frame, cam, colour, k)), (i, colour)
            box = IK.label_boxes(frame.label, len(frame.colours) + 1)[1][k].tolist()
            if box[2]:          # the label's box given: the same blobs without the full mask
                assert same(_blobs(frame, cam, colour, k, box), got), (i, colour)
            n_blobs += len(got)
        assert same(*_both(blobs_of_frame, frame, cam)), i
    assert n_blobs > 500


REAL = os.path.join(os.path.dirname(__file__), "fixtures", "perception", "real")


@pytest.mark.parametrize("place", sorted(read_truth(REAL)))
def test_perceive_on_stored_frames_is_the_reference(place: str) -> None:
    truth = read_truth(REAL)[place]
    cams = camera_infos(RobotConfig())
    scene = scene_spec(MazeConfig(), RobotConfig())
    images = load_frames(REAL, place, cams)
    ranges = np.asarray(truth["ranges"], dtype=float)
    angles = np.asarray(truth["range_angles_deg"], dtype=float)
    rng = np.random.default_rng(12)
    for shift in (0, 1, 3):
        shifted = {c: np.ascontiguousarray(np.roll(im, shift, axis=1)) for c, im in images.items()}
        for off in (None, 0.0, float(rng.uniform(-5, 5))):
            noisy = ranges + (rng.normal(0, 0.02, ranges.size) if shift == 3 else 0.0)
            fast, ref = _both(perceive, shifted, cams, noisy, angles, scene, axis_offset_deg=off)
            assert same(fast, ref), (place, shift, off)


def _outcome(f, *args, **kw):
    """A call's result, or its exception's type."""
    try:
        return f(*args, **kw)
    except Exception as exc:
        return type(exc)


def test_calls_the_kernels_were_not_written_for_get_the_reference() -> None:
    # The kernels index without bounds checks: inputs of other shapes must never reach them.
    pts = np.array([[0.3, 0.0], [0.0, 0.5], [-0.4, 0.0]])
    fast, ref = _both(band_clearances, pts, [0.0, math.pi / 2, math.pi], [0.11])
    assert same(fast, ref) and fast.tolist() == [0.3, 0.5, 0.4]     # one width, broadcast
    empty = Visible(np.empty(0), np.empty(0))
    clear = scan_clearances(pts, 0.0)
    fast, ref = _both(_outcome, stretches_along, clear, 0.0, 3.0, 0.11, 0.45, visible=empty)
    assert fast is ref is IndexError
    img = np.full((9, 15, 3), 128, np.uint8)
    img[2:6, 9:13] = (255, 0, 0)
    narrow = pinhole_camera("narrow", 0.0, width=7, height=9)
    frame = classify(img, ("red",))
    fast, ref = _both(_outcome, blobs_of_frame, frame, narrow)
    assert fast is ref is ValueError


def test_kernels_that_cannot_load_leave_the_reference_and_say_why(monkeypatch, capsys):
    import perception
    monkeypatch.setattr(compiled, "_KERNELS", None)
    monkeypatch.setattr(compiled, "_UNAVAILABLE", [])
    monkeypatch.setitem(sys.modules, "perception._kernels", None)     # its import fails
    monkeypatch.delattr(perception, "_kernels", raising=False)
    assert compiled.kernels() is None and compiled.kernels() is None
    err = capsys.readouterr().err
    assert err.count("perception: compiled kernels unavailable (") == 1 and \
        "NUMBA_CACHE_DIR" in err
