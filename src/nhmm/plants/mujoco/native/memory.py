# mypy: disable-error-code="call-arg, var-annotated"
"""Raw memory for the native kernels (:mod:`.kernels`).

Addresses turned into pointers and arrays, MuJoCo's functions called by address, the
reads of ``mjData`` and its contacts at the offsets of :mod:`.capi`, and a robot's
record of the table (:data:`.layout.ROBOT`) turned into the named tuples of
:mod:`.compiled.arguments`. Addresses are uint64 throughout (numba turns uint64 mixed
with int64 into a float).
"""

from __future__ import annotations

import numba
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

from nhmm.plants.mujoco.compiled.arguments import PARAMS, Laws, MjViews, Motors, Workspace

_jit = numba.njit(cache=True, nogil=True, error_model="numpy")


def _pointer_to(item: types.Type, ir_item: ir.Type):
    """An intrinsic that turns an address (uint64) into a pointer to ``item``."""

    @intrinsic
    def pointer(typingctx, addr):
        def codegen(context, builder, sig, args):
            return builder.inttoptr(args[0], ir_item.as_pointer())

        return types.CPointer(item)(types.uint64), codegen

    return pointer


_f64p = _pointer_to(types.float64, ir.DoubleType())
_i32p = _pointer_to(types.int32, ir.IntType(32))
_i64p = _pointer_to(types.int64, ir.IntType(64))
_u8p = _pointer_to(types.uint8, ir.IntType(8))


@intrinsic
def _vp(typingctx, addr):
    """An address (uint64) as a void pointer (for ``numba.carray`` of a record type)."""

    def codegen(context, builder, sig, args):
        return builder.inttoptr(args[0], ir.IntType(8).as_pointer())

    return types.voidptr(types.uint64), codegen


@intrinsic
def _u64(typingctx, addr):
    """The 8-byte word at an address (a pointer field of mjData)."""

    def codegen(context, builder, sig, args):
        return builder.load(builder.inttoptr(args[0], ir.IntType(64).as_pointer()))

    return types.uint64(types.uint64), codegen


@intrinsic
def _call2(typingctx, fn, a, b):
    """fn(a, b) for a C function void(const mjModel*, mjData*) at address fn."""

    def codegen(context, builder, sig, args):
        vp = ir.IntType(8).as_pointer()
        fnty = ir.FunctionType(ir.VoidType(), [vp, vp])
        f = builder.inttoptr(args[0], fnty.as_pointer())
        builder.call(f, [builder.inttoptr(args[1], vp), builder.inttoptr(args[2], vp)])
        return context.get_dummy_value()

    return types.void(types.uint64, types.uint64, types.uint64), codegen


@intrinsic
def _call3(typingctx, fn, a, b, c):
    """fn(a, b, c) for a C function void(const mjModel*, const mjData*, mjtNum*)."""

    def codegen(context, builder, sig, args):
        vp = ir.IntType(8).as_pointer()
        fnty = ir.FunctionType(ir.VoidType(), [vp, vp, vp])
        f = builder.inttoptr(args[0], fnty.as_pointer())
        builder.call(f, [builder.inttoptr(a_, vp) for a_ in args[1:]])
        return context.get_dummy_value()

    return types.void(types.uint64, types.uint64, types.uint64, types.uint64), codegen


@_jit
def _f64(addr, n):  # pragma: no cover - compiled
    return numba.carray(_f64p(addr), n)


@_jit
def _field(d, off, n):  # pragma: no cover - compiled
    """The mjtNum array of n entries that mjData field at byte offset ``off`` points to."""
    return numba.carray(_f64p(_u64(d + off)), n)


@_jit
def _count(d, off):  # pragma: no cover - compiled
    return numba.carray(_i32p(d + off), 1)[0]


@_jit
def _contacts(d, o, ncon, geom, adr, dim, frame, friction):  # pragma: no cover - compiled
    """The contacts' geoms, efc addresses, dimensions, frames and μ into arrays."""
    base = _u64(d + o.contact)
    size = o.c_size
    for i in range(ncon):
        c = base + numba.uint64(i) * size
        g = numba.carray(_i32p(c + o.c_geom), 2)
        geom[i, 0], geom[i, 1] = g[0], g[1]
        adr[i] = numba.carray(_i32p(c + o.c_efc_address), 1)[0]
        dim[i] = numba.carray(_i32p(c + o.c_dim), 1)[0]
        fr = numba.carray(_f64p(c + o.c_frame), 9)
        for j in range(9):
            frame[i, j] = fr[j]
        friction[i, 0] = numba.carray(_f64p(c + o.c_friction), 1)[0]


@_jit
def params(r):  # pragma: no cover - compiled
    """Robot record ``r``'s model parameters (:data:`.compiled.arguments.PARAMS`, shape (1,))."""
    return numba.carray(_vp(r.par), 1, PARAMS)


@_jit
def mj_views(d, o, nd):  # pragma: no cover - compiled
    """The :class:`.compiled.arguments.MjViews` of the ``mjData`` at address ``d``."""
    return MjViews(
        _field(d, o.qpos, nd.nq),
        _field(d, o.qvel, nd.nv),
        _field(d, o.xmat, nd.nbody * 9),
        _field(d, o.qfrc_bias, nd.nv),
        _field(d, o.qfrc_passive, nd.nv),
        _field(d, o.ctrl, nd.nu),
    )


@_jit
def workspace(r, nd):  # pragma: no cover - compiled
    """Robot record ``r``'s :class:`.compiled.arguments.Workspace`."""
    nv, ka = nd.nv, nd.ka
    return Workspace(
        _f64(r.q, 8),
        _f64(r.z, 4),
        _f64(r.G, nv * 4).reshape((nv, 4)),
        _f64(r.gdz, nv),
        _f64(r.R, 18).reshape((2, 3, 3)),
        _f64(r.M, nv * nv).reshape((nv, nv)),
        _f64(r.Q, ka * ka).reshape((ka, ka)),
        _f64(r.Bs, ka * ka).reshape((ka, ka)),
        _f64(r.CD, ka),
        _f64(r.tmp, ka * nv).reshape((ka, nv)),
        _f64(r.rhs, ka),
        _f64(r.tau, ka),
        _f64(r.zr, 4),
        _f64(r.zrd, 4),
    )


@_jit
def motors(r, nd):  # pragma: no cover - compiled
    """Robot record ``r``'s :class:`.compiled.arguments.Motors`."""
    ka = nd.ka
    return Motors(
        numba.carray(_i64p(r.act), ka),
        _f64(r.B, nd.nv * ka).reshape((nd.nv, ka)),
        numba.carray(_i64p(r.actuators), ka),
    )


@_jit
def laws(r):  # pragma: no cover - compiled
    """Robot record ``r``'s :class:`.compiled.arguments.Laws`."""
    return Laws(
        numba.carray(_i64p(r.law_kinds), 2),
        _f64(r.law_platform, r.n_law_platform),
        _f64(r.law_arm, r.n_law_arm),
    )
