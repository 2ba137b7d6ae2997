"""The motion executor's turn and move loops over the MuJoCo World, compiled (numba).

``controllers.executor.MotionExecutor`` over ``World.step`` is the reference: these loops do
the same arithmetic in the same order (the PD law, the wheel speeds, the period's odometry
and gyro, the stall, timeout and range checks), so a run gives the same trials either way
(``tests/test_compiled_drive.py``). In Python the loop around ``mj_step`` cost about as much
as the physics itself; here it costs a few per cent of it.

Every array below is a view or a buffer the caller (``compiled_executor.py``) owns; the
layouts are the index constants. Nothing is bounds-checked: the caller sizes the buffers.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from tamwg_mj.sim.mj_calls import call_clock, call_md, call_multiray

# fn: addresses of mj_step, mj_kinematics, mj_camlight, mj_multiRay, the mjModel, the mjData,
# clock_gettime
F_STEP, F_KIN, F_CAMLIGHT, F_RAY, F_M, F_D, F_CLOCK = range(7)
# ip: the state's addresses, the period's length, the monotonic clock's id
(I_QADR, I_ENC0, I_ENC1, I_GYRO, I_ACT0, I_ACT1, I_NSUB, I_BODY, I_WQPOS, I_WQVEL, I_WQACC,
 I_CLOCK_ID) = range(12)
# wp: the robot's constants and this episode's sensor errors
W_DT, W_WMAX, W_RADIUS, W_TICK, W_ODO0, W_ODO1, W_BIAS, W_SIGMA, W_BASE = range(9)
# io: the World's odometry state, read and written back; the wall-clock deadline (monotonic
# clock seconds, inf for none)
(O_X, O_Y, O_TH, O_ENC_L, O_ENC_R, O_YAW_END, O_GYRO, O_STEPS, O_MAX_STEPS, O_NOISE,
 O_DEADLINE) = range(11)
# cp: the controller config, in ControllerConfig's field order
(C_TURN_KP, C_TURN_KD, C_HOLD_KP, C_HOLD_KD, C_MAX_RATE, C_HEAD_TOL, C_RATE_TOL, C_SETTLE,
 C_CRUISE, C_MIN_SPEED, C_ACCEL, C_DIST_KP, C_DIST_TOL, C_STOP_DIST, C_RANGE_EVERY, C_CONE,
 C_STALL_S, C_STALL_M, C_STALL_DEG, C_TURN_TIMEOUT, C_MOVE_FACTOR, C_MOVE_MARGIN) = range(22)

# What a loop returns first: how it ended.
DONE, TIMEOUT, BLOCKED, WALL, STALLED, STEP_LIMIT, UNSTABLE, FULL, WALL_LIMIT = range(9)
_OK = -1
ACTIVE_TURN_DPS = 10.0     # controllers.executor._ACTIVE_TURN_DPS
MJ_MAXVAL = 1e10           # mujoco.mjMAXVAL: the rays' cutoff
TWO_PI = 2 * math.pi


@numba.njit(cache=True, nogil=True)
def _wrap(a: float) -> float:
    return (a + 180.0) % 360.0 - 180.0


@numba.njit(cache=True, nogil=True)
def _remainder(x: float, y: float) -> float:
    """math.remainder as CPython computes it (numba has none)."""
    absx, absy = abs(x), abs(y)
    m = np.fmod(absx, absy)
    c = absy - m
    if m < c:
        r = m
    elif m > c:
        r = -c
    else:
        r = m - 2.0 * np.fmod(0.5 * (absx - m), absy)
    return math.copysign(1.0, x) * r


@numba.njit(cache=True, nogil=True)
def _yaw(qpos, a: int) -> float:
    w, x, y, z = qpos[a + 3], qpos[a + 4], qpos[a + 5], qpos[a + 6]
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


@numba.njit(cache=True, nogil=True)
def _warnings(warn, ip) -> int:
    return warn[ip[I_WQPOS]] + warn[ip[I_WQVEL]] + warn[ip[I_WQACC]]


@numba.njit(cache=True, nogil=True)
def _period(fn, ip, wp, io, qpos, qvel, ctrl, clock, warn, noise,
            left: float, right: float) -> int:
    """World.step(left, right): one control period and its odometry."""
    w, radius = wp[W_WMAX], wp[W_RADIUS]
    ctrl[ip[I_ACT0]] = min(w, max(-w, left / radius))
    ctrl[ip[I_ACT1]] = min(w, max(-w, right / radius))
    n, dt, qadr = ip[I_NSUB], wp[W_DT], ip[I_QADR]
    k = int(io[O_NOISE])
    if k < 2:
        return FULL
    warned0 = _warnings(warn, ip)
    yaw0 = _yaw(qpos, qadr) if math.isnan(io[O_YAW_END]) else io[O_YAW_END]
    for _ in range(n):
        call_md(fn[F_STEP], fn[F_M], fn[F_D])
        clock[0] += dt      # what mj_step does to mjData.time (the caller checks it did)
    left_e, right_e = qpos[ip[I_ENC0]], qpos[ip[I_ENC1]]
    tick = wp[W_TICK]
    if tick != 0.0:
        left_e, right_e = np.rint(left_e / tick) * tick, np.rint(right_e / tick) * tick
    dl = (left_e - io[O_ENC_L]) * wp[W_ODO0]
    dr = (right_e - io[O_ENC_R]) * wp[W_ODO1]
    sigma, bias = wp[W_SIGMA], wp[W_BIAS]
    yaw1 = _yaw(qpos, qadr)
    io[O_YAW_END] = yaw1
    turned = _remainder(yaw1 - yaw0, TWO_PI)
    # World._gyro_noise pops from the end of its batch: the period's first draw is the last.
    z1, z2 = noise[k - 1], noise[k - 2]
    io[O_NOISE] = k - 2
    dth = turned + (bias + sigma * z1 / math.sqrt(n)) * n * dt
    rate = qvel[ip[I_GYRO]] + bias + sigma * z2
    x, y, th = io[O_X], io[O_Y], io[O_TH]
    ds = (dl + dr) / 2
    mid = th + dth / 2
    io[O_X] = x + ds * math.cos(mid)
    io[O_Y] = y + ds * math.sin(mid)
    io[O_TH] = th + dth
    io[O_ENC_L], io[O_ENC_R], io[O_GYRO] = left_e, right_e, rate
    io[O_STEPS] += n
    # MuJoCo resets an unstable simulation (and its clock) and then counts the warning: World
    # reads the clock for it, this loop the count (the bindings give no view of the clock).
    if _warnings(warn, ip) != warned0 or not math.isfinite(qpos[qadr]):
        return UNSTABLE
    if io[O_MAX_STEPS] >= 0 and io[O_STEPS] > io[O_MAX_STEPS]:
        return STEP_LIMIT
    if io[O_DEADLINE] < math.inf and _now(fn, ip) > io[O_DEADLINE]:
        return WALL_LIMIT
    return _OK


@numba.njit(cache=True, nogil=True)
def _now(fn, ip) -> float:
    """The monotonic clock (s), as World._check_limits reads perf_counter each period."""
    ts = np.zeros(2, dtype=np.int64)
    call_clock(fn[F_CLOCK], ip[I_CLOCK_ID], ts.ctypes.data)
    return ts[0] + ts[1] * 1e-9


@numba.njit(cache=True, nogil=True)
def _trace(path, npath: int, clock, qpos, qadr: int) -> None:
    """The true pose after a period (the recording's path: PhysicsWorld._trace)."""
    path[npath, 0] = clock[0]
    path[npath, 1] = qpos[qadr]
    path[npath, 2] = qpos[qadr + 1]
    path[npath, 3] = math.degrees(_yaw(qpos, qadr))


@numba.njit(cache=True, nogil=True)
def _pd(kp: float, kd: float, max_rate: float, target: float, heading: float,
        rate_dps: float) -> float:
    rate = kp * _wrap(target - heading) - kd * rate_dps
    return max(-max_rate, min(max_rate, rate))


@numba.njit(cache=True, nogil=True)
def _stall(active: bool, t: float, value: float, has_start: bool, start_t: float,
           start_v: float, window: float, least: float):
    """controllers.executor._Stall.stalled: (stuck, and the window's new start)."""
    if not active:
        return False, False, start_t, start_v
    if not has_start or t - start_t >= window:
        return has_start and abs(value - start_v) < least, True, t, value
    return False, has_start, start_t, start_v


@numba.njit(cache=True, nogil=True)
def _heading(io) -> float:
    return _wrap(math.degrees(io[O_TH]))


@numba.njit(cache=True, nogil=True)
def turn_loop(fn, ip, wp, cp, io, qpos, qvel, ctrl, clock, warn, noise, path,
              target: float):
    """MotionExecutor.turn: (how it ended, path rows written, heading error, elapsed s)."""
    npath = 0
    t0 = clock[0]
    has_start, start_t, start_v = False, 0.0, 0.0
    turned, last, settled = 0.0, _heading(io), 0.0
    rate_dps = math.degrees(io[O_GYRO])
    while True:
        t, heading = clock[0], _heading(io)
        turned += _wrap(heading - last)
        last = heading
        error = _wrap(target - heading)
        if settled >= cp[C_SETTLE]:
            return DONE, npath, error, t - t0
        end, rate = _OK, 0.0
        if t - t0 > cp[C_TURN_TIMEOUT]:
            end = TIMEOUT
        else:
            rate = _pd(cp[C_TURN_KP], cp[C_TURN_KD], cp[C_MAX_RATE], target, heading, rate_dps)
            stuck, has_start, start_t, start_v = _stall(
                abs(rate) >= ACTIVE_TURN_DPS, t, turned, has_start, start_t, start_v,
                cp[C_STALL_S], cp[C_STALL_DEG])
            if stuck:
                end = BLOCKED
        if end != _OK:
            code = _period(fn, ip, wp, io, qpos, qvel, ctrl, clock, warn, noise, 0.0, 0.0)
            return (end if code == _OK else code), npath, error, t - t0
        half = math.radians(rate) * wp[W_BASE] / 2
        code = _period(fn, ip, wp, io, qpos, qvel, ctrl, clock, warn, noise,
                       0.0 - half, 0.0 + half)
        if code != _OK:
            return code, npath, error, t - t0
        if npath >= path.shape[0]:
            return FULL, npath, error, t - t0
        _trace(path, npath, clock, qpos, ip[I_QADR])
        npath += 1
        rate_dps = math.degrees(io[O_GYRO])
        calm = abs(_wrap(target - _heading(io))) <= cp[C_HEAD_TOL] and \
            abs(rate_dps) <= cp[C_RATE_TOL]
        settled = settled + (clock[0] - t) if calm else 0.0


@numba.njit(cache=True, nogil=True)
def _cast(fn, ip, ray_cam, ray_start, ray_local, ray_bearing, vec, dist, geom, xpos, xmat,
          bearing: float, cone: float) -> float:
    """FrontRays.cast then range_toward: the shortest valid range of the cone's rays."""
    call_md(fn[F_KIN], fn[F_M], fn[F_D])
    call_md(fn[F_CAMLIGHT], fn[F_M], fn[F_D])
    for g in range(ray_cam.size):
        cam, s, e = ray_cam[g], ray_start[g], ray_start[g + 1]
        for i in range(s, e):
            for r in range(3):
                vec[3 * i + r] = (ray_local[i, 0] * xmat[cam, 3 * r]
                                  + ray_local[i, 1] * xmat[cam, 3 * r + 1]
                                  + ray_local[i, 2] * xmat[cam, 3 * r + 2])
        call_multiray(fn[F_RAY], fn[F_M], fn[F_D], xpos.ctypes.data + 24 * cam,
                      vec.ctypes.data + 24 * s, ip[I_BODY], geom.ctypes.data + 4 * s,
                      dist.ctypes.data + 8 * s, e - s, MJ_MAXVAL)
    best = math.inf
    for i in range(dist.size):
        r = dist[i]
        if r >= 0 and r < best and abs(_wrap(ray_bearing[i] - bearing)) <= cone:
            best = r
    return best


@numba.njit(cache=True, nogil=True)
def move_loop(fn, ip, wp, cp, io, qpos, qvel, ctrl, clock, warn, noise, path,
              ray_cam, ray_start, ray_local, ray_bearing, vec, dist, geom, xpos, xmat,
              displacement: float, heading_deg: float):
    """MotionExecutor.move: (how it ended, path rows written, signed distance, heading
    error, largest heading error, elapsed s, metres to go, the time limit)."""
    sign = 1.0 if displacement >= 0 else -1.0
    bearing = 0.0 if sign > 0 else 180.0
    cone = cp[C_CONE]
    rays = dist.size > 0
    front = _cast(fn, ip, ray_cam, ray_start, ray_local, ray_bearing, vec, dist, geom, xpos,
                  xmat, bearing, cone) if rays else math.inf
    npath = 0
    t0, x0, y0 = clock[0], io[O_X], io[O_Y]
    ux, uy = math.cos(math.radians(heading_deg)), math.sin(math.radians(heading_deg))
    goal = abs(displacement)
    limit = cp[C_MOVE_FACTOR] * goal / cp[C_CRUISE] + cp[C_MOVE_MARGIN]
    has_start, start_t, start_v = False, 0.0, 0.0
    speed, max_err, dt = 0.0, 0.0, 0.02
    steps = 0
    checked = rays
    rate_dps = math.degrees(io[O_GYRO])
    while True:
        t, x, y, heading = clock[0], io[O_X], io[O_Y], _heading(io)
        progress = sign * ((x - x0) * ux + (y - y0) * uy)
        error = _wrap(heading_deg - heading)
        max_err = max(max_err, abs(error))
        to_go = goal - progress
        if to_go <= cp[C_DIST_TOL]:
            return DONE, npath, sign * progress, error, max_err, t - t0, to_go, limit
        end = _OK
        if checked and front < cp[C_STOP_DIST]:
            end = WALL
        elif t - t0 > limit:
            end = TIMEOUT
        else:
            stuck, has_start, start_t, start_v = _stall(
                speed >= cp[C_MIN_SPEED], t, progress, has_start, start_t, start_v,
                cp[C_STALL_S], cp[C_STALL_M])
            if stuck:
                end = STALLED
        if end != _OK:
            code = _period(fn, ip, wp, io, qpos, qvel, ctrl, clock, warn, noise, 0.0, 0.0)
            return ((end if code == _OK else code), npath, sign * progress, error, max_err,
                    t - t0, to_go, limit)
        speed = min(cp[C_CRUISE], speed + cp[C_ACCEL] * dt,
                    max(cp[C_MIN_SPEED], cp[C_DIST_KP] * to_go))
        rate = _pd(cp[C_HOLD_KP], cp[C_HOLD_KD], cp[C_MAX_RATE], heading_deg, heading, rate_dps)
        half = math.radians(rate) * wp[W_BASE] / 2
        code = _period(fn, ip, wp, io, qpos, qvel, ctrl, clock, warn, noise,
                       sign * speed - half, sign * speed + half)
        if code != _OK:
            return code, npath, sign * progress, error, max_err, t - t0, to_go, limit
        steps += 1
        checked = rays and steps % int(cp[C_RANGE_EVERY]) == 0
        if checked:
            front = _cast(fn, ip, ray_cam, ray_start, ray_local, ray_bearing, vec, dist, geom,
                          xpos, xmat, bearing, cone)
        if npath >= path.shape[0]:
            return FULL, npath, sign * progress, error, max_err, t - t0, to_go, limit
        _trace(path, npath, clock, qpos, ip[I_QADR])
        npath += 1
        rate_dps = math.degrees(io[O_GYRO])
        dt = max(1e-3, clock[0] - t)
