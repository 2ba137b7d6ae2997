"""MuJoCo's C functions called from compiled (numba) code by address.

A numba function that calls a ctypes object cannot be cached (the address is baked in), and
compiling the control loops costs seconds in every process. So the loops take the functions'
addresses as integer arguments and call them through these intrinsics: the compiled code is
cached once and loads in milliseconds. ``addresses()`` gives the addresses of the running
process's MuJoCo library, the same one the Python bindings use.
"""

from __future__ import annotations

import ctypes
import functools
import glob
import os

from llvmlite import ir
from numba import types
from numba.extending import intrinsic

from tamwg_mj.sim._mujoco import mujoco

_I8P = ir.IntType(8).as_pointer()


@intrinsic
def call_md(typingctx, fn, m, d):
    """``void fn(const mjModel*, mjData*)``: mj_step, mj_kinematics, mj_camlight."""
    sig = types.void(types.intp, types.intp, types.intp)

    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(ir.VoidType(), [_I8P, _I8P])
        f = builder.inttoptr(args[0], fnty.as_pointer())
        builder.call(f, [builder.inttoptr(args[1], _I8P), builder.inttoptr(args[2], _I8P)])
        return context.get_dummy_value()
    return sig, codegen


@intrinsic
def call_multiray(typingctx, fn, m, d, pnt, vec, body, geomid, dist, nray, cutoff):
    """``mj_multiRay(m, d, pnt, vec, NULL, 1, body, geomid, dist, NULL, nray, cutoff)``:
    all geom groups, static geoms included, the robot's own body excluded."""
    sig = types.void(types.intp, types.intp, types.intp, types.intp, types.intp, types.intp,
                     types.intp, types.intp, types.intp, types.float64)

    def codegen(context, builder, signature, args):
        i8, i32, f64 = ir.IntType(8), ir.IntType(32), ir.DoubleType()
        fnty = ir.FunctionType(ir.VoidType(), [_I8P, _I8P, _I8P, _I8P, _I8P, i8, i32, _I8P,
                                               _I8P, _I8P, i32, f64])
        fn_, m_, d_, pnt_, vec_, body_, geom_, dist_, nray_, cut_ = args
        f = builder.inttoptr(fn_, fnty.as_pointer())
        null = ir.Constant(_I8P, None)
        builder.call(f, [builder.inttoptr(m_, _I8P), builder.inttoptr(d_, _I8P),
                         builder.inttoptr(pnt_, _I8P), builder.inttoptr(vec_, _I8P), null,
                         ir.Constant(i8, 1), builder.trunc(body_, i32),
                         builder.inttoptr(geom_, _I8P), builder.inttoptr(dist_, _I8P), null,
                         builder.trunc(nray_, i32), cut_])
        return context.get_dummy_value()
    return sig, codegen


@intrinsic
def call_clock(typingctx, fn, clock_id, out):
    """``int clock_gettime(clockid_t, struct timespec*)`` into ``out`` (two int64)."""
    sig = types.intp(types.intp, types.intp, types.intp)

    def codegen(context, builder, signature, args):
        i32 = ir.IntType(32)
        fnty = ir.FunctionType(i32, [i32, _I8P])
        f = builder.inttoptr(args[0], fnty.as_pointer())
        rc = builder.call(f, [builder.trunc(args[1], i32), builder.inttoptr(args[2], _I8P)])
        return builder.sext(rc, ir.IntType(64))
    return sig, codegen


def clock_address() -> int:
    """clock_gettime in this process's C library: the compiled loops read the clock that
    ``time.clock_gettime(time.CLOCK_MONOTONIC)`` reads, for the trial's wall-clock limit."""
    libc = ctypes.CDLL(None)
    return ctypes.cast(libc.clock_gettime, ctypes.c_void_p).value


@functools.lru_cache(maxsize=1)
def _library() -> ctypes.CDLL:
    here = os.path.dirname(mujoco.__file__)
    found = sorted(glob.glob(os.path.join(here, "libmujoco.so*")) +
                   glob.glob(os.path.join(here, "libmujoco*.dylib")) +
                   glob.glob(os.path.join(here, "mujoco.dll")))
    if not found:
        raise ImportError(f"no MuJoCo shared library next to {mujoco.__file__}")
    # The bindings have loaded it already: this finds the same copy in the process.
    return ctypes.CDLL(found[0])


def addresses() -> tuple[int, int, int, int]:
    """(mj_step, mj_kinematics, mj_camlight, mj_multiRay) in this process."""
    lib = _library()
    return tuple(ctypes.cast(getattr(lib, name), ctypes.c_void_p).value
                 for name in ("mj_step", "mj_kinematics", "mj_camlight", "mj_multiRay"))
