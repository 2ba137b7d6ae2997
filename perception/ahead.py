"""What lies ahead along an opening: the stretches of constant affordances the rat would pass.

From where it stands the rat can judge, along each open direction, where its surroundings
change: a corridor runs on, then a junction opens to the sides, then a dead end closes in.
A **stretch** is a run of positions along the direction whose set of open directions (the
eight snapped directions, a bit mask: bit k = the turn of k x 45 degrees, counter-clockwise)
stays the same. The model uses them to stop at decision places instead of stepping past them
(``tamwg_mj.model.motivation``, "Displacement").

The clearances come from a function of positions, so the same rule runs on the exact walls
(kinematic world) and on the range scan (physics robot): ``scan_clearances`` here. A direction
counts as open at a position ahead only where the rat has seen the band free: what lies in
the shadow of a wall is unknown, and unknown is not open (``Visible``).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from perception.compass import N_DIRECTIONS, turn_index
from perception.compiled import kernels
from perception.numeric import pairs

LOOKAHEAD_M = 2.0      # how far along a direction the stretches are judged
SAMPLE_M = 0.04        # spacing of the judged positions
MARGIN_M = 0.02        # judged positions keep this much more than the body from the wall

# (positions (K, 2) in the robot's snapped frame, band half-widths (8)) -> band clearances
# (K, 8) along the eight snapped directions (column k: k x 45 degrees counter-clockwise from
# the snapped heading).
Clearances = Callable[[np.ndarray, np.ndarray], np.ndarray]
VIEW_MARGIN_M = 0.02   # a point counts as seen when the ray towards it ran this much beyond it
KNOWN_MARGIN_M = 0.05  # a direction open by this much more than its depth, unseen, is unknown


class Visible:
    """Which points the rat has seen from where it stands: a point (robot frame) is seen
    when the rays either side of its bearing both ran past it (a fan of ``angles_deg``,
    sorted, with their ``ranges``; NaN = no reading)."""

    def __init__(self, angles_deg: np.ndarray, ranges: np.ndarray) -> None:
        a = np.asarray(angles_deg, dtype=float)
        order, self.a = _sorted_fan(a.tobytes(), a.shape)
        self.r = np.where(np.isfinite(ranges), ranges, 0.0)[order]
        # [r[n - 1], r[0] .. r[n - 1], r[0]]: index hi and hi + 1 are rays hi - 1 and hi, mod n
        self._r_wrapped = np.concatenate([self.r[-1:], self.r, self.r[:1]])

    def __call__(self, pts: np.ndarray) -> np.ndarray:
        return self.sees(pts[..., 0], pts[..., 1])

    def sees(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """``self(pts)`` of the points with coordinates ``x`` and ``y``."""
        ang = np.arctan2(y, x)
        dist = np.hypot(x, y)
        hi = np.searchsorted(self.a, ang)          # the rays either side: hi - 1, hi (mod n)
        reach = np.minimum(self._r_wrapped[hi], self._r_wrapped[hi + 1])
        return dist + VIEW_MARGIN_M < reach


@functools.lru_cache(maxsize=8)
def _sorted_fan(angles_raw: bytes, shape: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
    """The order that sorts a fan's angles (float64 bytes) and the sorted angles in radians
    (read-only); cached: a fan's rays keep their angles from scan to scan."""
    a = np.frombuffer(angles_raw).reshape(shape)
    order = np.argsort(a)
    rad = np.radians(a[order])
    order.flags.writeable = False
    rad.flags.writeable = False
    return order, rad


@dataclass(frozen=True)
class Stretch:
    """A run of positions along a direction with one set of open directions."""

    start_m: float
    end_m: float
    open_mask: int         # bit k: the direction k x 45 degrees (snapped frame) is open
    bounded: bool          # its end was seen (a change, or the wall ahead); False: cut off
    known: bool = True     # every direction closed there was seen closed (none only unseen)

    @property
    def length_m(self) -> float:
        return self.end_m - self.start_m

    @property
    def middle_m(self) -> float:
        return (self.start_m + self.end_m) / 2


# A diagonal crosses a corridor along sqrt(2) times its width: to lead out of the corridor (not
# just across it) it must be free that much further.
DIAGONAL_DEPTH_FACTOR = math.sqrt(2.0)


# ... and leave the body more room at the corners it passes: a diagonal that clears a corner by
# a centimetre is no way a robot (or a rat) takes.
DIAGONAL_WIDTH_FACTOR = 1.5


def _diagonal(heading_k: int) -> np.ndarray:
    """Which of the eight directions are diagonal to a heading along direction ``heading_k``."""
    return (np.arange(N_DIRECTIONS) - heading_k) % 2 == 1


def direction_half_widths(half_width: float, heading_k: int = 0) -> np.ndarray:
    """Half the band each of the eight directions must leave free, for a rat heading along
    direction ``heading_k`` (both relative to the same frame)."""
    return np.where(_diagonal(heading_k), half_width * DIAGONAL_WIDTH_FACTOR, half_width)


def direction_depths(depth: float, heading_k: int = 0) -> np.ndarray:
    """The free depth that opens each of the eight directions for a rat heading along
    ``heading_k``: ``depth`` straight and square, sqrt(2) x ``depth`` diagonally."""
    return np.where(_diagonal(heading_k), depth * DIAGONAL_DEPTH_FACTOR, depth)


@functools.lru_cache(maxsize=64)
def _bands(depth: float, body_m: float, heading_k: int) -> tuple[np.ndarray, np.ndarray]:
    """``direction_depths`` and ``direction_half_widths`` (read-only: shared by the calls)."""
    depths, widths = direction_depths(depth, heading_k), direction_half_widths(body_m, heading_k)
    depths.flags.writeable = False
    widths.flags.writeable = False
    return depths, widths


_BIT_WEIGHTS = np.int64(1) << np.arange(N_DIRECTIONS, dtype=np.int64)


def masks(clear: np.ndarray, depths: np.ndarray) -> np.ndarray:
    """Bit masks (K,) of the directions whose clearance reaches their depth."""
    # bit k weighs 2^k: an integer product is exact, and one call instead of a shift and a sum
    return (clear >= depths[None, :]) @ _BIT_WEIGHTS


def seen_clearances(positions: np.ndarray, visible: Visible, offset_deg: float,
                    depths: np.ndarray) -> np.ndarray:
    """(K, 8): how far along each snapped direction from each position the rat has seen the
    way (up to its depth, ``depths``; beyond it, inf). The centre line of the band is what must have been
    seen: the near side of a side corridor hides behind the corner until the rat is in the
    junction, while its middle and far wall show from a step before."""
    k = len(positions)
    rows = np.repeat(np.arange(k), N_DIRECTIONS)
    cols = np.tile(np.arange(N_DIRECTIONS), k)
    return _seen_at(positions, rows, cols, visible, offset_deg, depths).reshape(k, N_DIRECTIONS)


def _seen_at(positions: np.ndarray, rows: np.ndarray, cols: np.ndarray, visible: Visible,
             offset_deg: float, depths: np.ndarray) -> np.ndarray:
    """``seen_clearances`` at the entries (``rows``, ``cols``) only, flat: each entry's
    samples are the same sums, so the values are those of the full table."""
    c, s = math.cos(math.radians(-offset_deg)), math.sin(math.radians(-offset_deg))
    t = depths[:, None] * _SEEN_FRAC[None, :]                            # 8 x T
    # E x T sample points of the bands' centre lines, in the snapped frame, then in the
    # robot frame. (A lateral offset of 0 x the normal would only turn a -0.0 into 0.0, and
    # none arises: no component of t x u is -0.0, so no sum with it is.)
    qx = positions[rows, 0][:, None] + (t * _U[:, 0][:, None])[cols]
    qy = positions[rows, 1][:, None] + (t * _U[:, 1][:, None])[cols]
    unseen = ~visible.sees(qx * c - qy * s, qx * s + qy * c)             # E x T
    t = t[cols]
    first_unseen = np.minimum.reduce(t, axis=1, where=unseen, initial=np.inf)
    # (inf - the finite step stays inf: none seen unseen, the way is seen to its depth)
    return first_unseen - t[:, 0]


# The eight directions' unit vectors, and where along a band its centre line is
# sampled (fractions of its depth), for seen_clearances.
_DIRS = np.radians(45.0 * np.arange(N_DIRECTIONS))
_U = np.stack([np.cos(_DIRS), np.sin(_DIRS)], axis=1)                   # 8 x 2
_SEEN_FRAC = np.linspace(1 / 6, 1.0, 6)
_UX, _UY = np.ascontiguousarray(_U[:, 0]), np.ascontiguousarray(_U[:, 1])


def stretches_along(clearances: Clearances, turn_deg: float, free_m: float, body_m: float,
                    depth: float, lookahead_m: float = LOOKAHEAD_M,
                    visible: Visible | None = None, offset_deg: float = 0.0
                    ) -> tuple[Stretch, ...]:
    """The stretches along the snapped direction ``turn_deg`` (relative to the snapped
    heading), from the rat's place out to the wall ahead (``free_m``, minus the body) or
    ``lookahead_m``; with ``visible``, a direction is open only as far as it was seen. Each
    place ahead is judged as the rat will perceive it on arrival, heading along the move
    (which directions are diagonal, with their wider band and deeper reach, follows it)."""
    wall_limited = free_m - body_m - MARGIN_M < lookahead_m
    reach = max(0.0, min(lookahead_m, free_m - body_m - MARGIN_M))
    s = np.arange(0.0, reach + 1e-9, SAMPLE_M)
    if s.size == 0:
        return ()
    u = np.array([math.cos(math.radians(turn_deg)), math.sin(math.radians(turn_deg))])
    positions = s[:, None] * u[None, :]
    k = turn_index(turn_deg)
    depths, widths = _bands(depth, body_m, k)
    walls = clearances(positions, widths)
    # The kernels index without bounds checks: only the shapes they were written for (a fan of
    # one ray or more; a clearance per position and direction) go to them.
    kern = kernels() if isinstance(visible, Visible) and visible.a.ndim == 1 \
        and visible._r_wrapped.shape == (visible.a.size + 2,) \
        and np.shape(walls) == (len(positions), N_DIRECTIONS) else None
    if kern is not None:
        m, known = _seen_masks(kern, positions, walls, visible, offset_deg, depths)
        known = known.tolist()
    else:
        m, known = _seen_masks_numpy(positions, walls, visible, offset_deg, depths)
    # The walk from one change of mask to the next, on Python scalars (float arithmetic is
    # the same as numpy's, minus its cost).
    begins = [0, *((m[1:] != m[:-1]).nonzero()[0] + 1).tolist()]
    s, m = s.tolist(), m.tolist()
    out = []
    for begin, i in zip(begins, begins[1:] + [len(s)]):
        end = s[i - 1] if i == len(s) else (s[i - 1] + s[i]) / 2
        last = i == len(s)
        start = s[begin] if begin == 0 else (s[begin - 1] + s[begin]) / 2
        out.append(Stretch(start, end, m[begin], bounded=(not last) or wall_limited,
                           known=all(known[begin:i])))
    return tuple(out)


def _seen_masks_numpy(positions: np.ndarray, walls: np.ndarray, visible: Visible | None,
                      offset_deg: float, depths: np.ndarray) -> tuple[np.ndarray, list[bool]]:
    """Per position: the mask of the directions open by the walls and, with ``visible``, seen
    open; and whether it is known (the reference for ``_seen_masks``)."""
    open_ = walls >= depths[None, :]
    if visible is not None:
        # Open only as far as seen (``masks`` of the least of the walls' and the seen
        # clearances): only the entries the walls leave open need the look.
        rows, cols = open_.nonzero()
        open_[rows, cols] = _seen_at(positions, rows, cols, visible, offset_deg,
                                     depths) >= depths[cols]
    m = open_ @ _BIT_WEIGHTS
    known = [True] * len(positions)
    if visible is not None:
        # Unknown: open by the walls with room to spare, but not seen (a wall right at the
        # depth hides the band's end behind itself: that is closed, not unknown).
        known = ((masks(walls, depths + KNOWN_MARGIN_M) & ~m) == 0).tolist()
    return m, known


def _seen_masks(kern, positions: np.ndarray, walls: np.ndarray, visible: Visible,
                offset_deg: float, depths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``_seen_masks_numpy`` with a ``Visible``, compiled: the samples of the open entries
    (``_seen_at``'s sums) and the masks in loops, the bearings and distances by numpy."""
    c, s = math.cos(math.radians(-offset_deg)), math.sin(math.radians(-offset_deg))
    t = depths[:, None] * _SEEN_FRAC[None, :]
    rows, cols, x, y = kern.open_samples(walls, depths, positions, t, _U, c, s)
    seen = kern.seen_depths(cols, t, np.arctan2(y, x), np.hypot(x, y), visible.a,
                            visible._r_wrapped, VIEW_MARGIN_M)
    return kern.stretch_masks(walls, depths, depths + KNOWN_MARGIN_M, rows, cols, seen)


def scan_clearances(points: np.ndarray, offset_deg: float) -> Clearances:
    """Clearances judged from scan points (robot frame, N x 2) at hypothetical positions
    (given in the snapped frame): the band along each snapped direction, as ``band_clearance``
    does at the robot's own place."""
    c, s_ = math.cos(math.radians(offset_deg)), math.sin(math.radians(offset_deg))
    # Points into the snapped frame (the robot frame is the snapped one turned by -offset).
    pts = pairs(points[:, 0] * c - points[:, 1] * s_, points[:, 0] * s_ + points[:, 1] * c)
    ux, uy = _U[:, 0], _U[:, 1]
    kern = kernels()

    def clear(positions: np.ndarray, widths: np.ndarray) -> np.ndarray:
        if len(positions) == 0:
            return np.zeros((0, N_DIRECTIONS))
        if kern is not None:
            near = kern.near_points(pts, positions)
            return kern.band_table(near, positions, _UX, _UY, widths, True)
        lo, hi = positions.min(axis=0) - 1.0, positions.max(axis=0) + 1.0
        near = pts[(pts[:, 0] > lo[0]) & (pts[:, 0] < hi[0]) & (pts[:, 1] > lo[1])
                   & (pts[:, 1] < hi[1])]
        if len(near) == 0:
            return np.full((len(positions), N_DIRECTIONS), np.inf)
        rx = near[None, :, 0] - positions[:, None, 0]          # K x N
        ry = near[None, :, 1] - positions[:, None, 1]
        out = np.empty((len(positions), N_DIRECTIONS))
        # K x N scratch tables the eight directions share (not a new one per operation)
        fwd, lat, tmp = np.empty_like(rx), np.empty_like(rx), np.empty_like(rx)
        blocked, inside = np.empty(rx.shape, bool), np.empty(rx.shape, bool)
        for k in range(N_DIRECTIONS):
            if ux[k] == 1.0 and uy[k] == 0.0:
                # Straight along x: rx * 1 + ry * 0 is rx (its sign of zero aside, which
                # blocks nothing) and |ry * 1 - rx * 0| is |ry|.
                along = rx
                np.abs(ry, out=lat)
            else:
                along = fwd
                np.multiply(rx, ux[k], out=fwd)
                fwd += np.multiply(ry, uy[k], out=tmp)
                np.multiply(ry, ux[k], out=lat)
                lat -= np.multiply(rx, uy[k], out=tmp)
                np.abs(lat, out=lat)
            np.greater(along, 0, out=blocked)
            blocked &= np.less(lat, widths[k], out=inside)
            # the least fwd of the blocking points (inf: none), with no masked copy of fwd
            np.minimum.reduce(along, axis=1, where=blocked, initial=np.inf, out=out[:, k])
        return out

    return clear
