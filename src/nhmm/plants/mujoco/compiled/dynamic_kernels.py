r"""The exact linearization's arithmetic as numba kernels (the compiled path, :mod:`.kernels`
re-exports them): the starred terms of eq. 7 over G's active columns, and the torque with
its 4×4 solve, as :mod:`nhmm.control.dynamic` does it with NumPy.
"""

from __future__ import annotations

import math

import numba
import numpy as np

_jit = numba.njit(cache=True, nogil=True, error_model="numpy")


@_jit
def starred(M, bias, gdz, passive, G, act, B, Q, Bs, CD, tmp):  # pragma: no cover
    """Q* = GᵀMG, B* = GᵀB, C*ζ + D* = Gᵀ(M Ġζ + b − passive) over the active columns
    ``act`` of G, with M from ``mj_fullM`` (armature included) and b = ``qfrc_bias`` (what
    ``mj_rne`` with q̈ = Ġζ returns, less its M Ġζ); tmp is scratch (k, nv).
    """
    nv, k = M.shape[0], act.shape[0]
    nz = np.empty(nv, dtype=np.int64)
    for a in range(k):  # G is sparse: a column touches a handful of dofs
        ca = act[a]
        n = 0
        for i in range(nv):
            if G[i, ca] != 0.0:
                nz[n] = i
                n += 1
        for j in range(nv):
            acc = 0.0
            for r in range(n):
                i = nz[r]
                acc += G[i, ca] * M[i, j]
            tmp[a, j] = acc
        for c in range(B.shape[1]):
            acc = 0.0
            for r in range(n):
                i = nz[r]
                acc += G[i, ca] * B[i, c]
            Bs[a, c] = acc
        acc = 0.0
        for i in range(nv):  # (Gᵀ M) Ġζ is tmp @ gdz (M symmetric)
            acc += tmp[a, i] * gdz[i]
        for r in range(n):
            i = nz[r]
            acc += G[i, ca] * (bias[i] - passive[i])
        CD[a] = acc
    for a in range(k):
        for b in range(k):
            cb = act[b]
            acc = 0.0
            for j in range(nv):
                acc += tmp[a, j] * G[j, cb]
            Q[a, b] = acc


@_jit
def solve(A, b, x):  # pragma: no cover - compiled
    """Solve A x = b into x, by Gaussian elimination with partial pivoting (A, b kept)."""
    n = b.shape[0]
    U = A.copy()
    y = b.copy()
    for c in range(n):
        p = c
        for r in range(c + 1, n):
            if abs(U[r, c]) > abs(U[p, c]):
                p = r
        if U[p, c] == 0.0:
            x[:] = np.nan
            return False
        if p != c:
            for j in range(n):
                U[c, j], U[p, j] = U[p, j], U[c, j]
            y[c], y[p] = y[p], y[c]
        for r in range(c + 1, n):
            f = U[r, c] / U[c, c]
            for j in range(c, n):
                U[r, j] -= f * U[c, j]
            y[r] -= f * y[c]
    for r in range(n - 1, -1, -1):
        acc = y[r]
        for j in range(r + 1, n):
            acc -= U[r, j] * x[j]
        x[r] = acc / U[r, r]
    return True


@_jit
def exact_torque(Q, Bs, CD, z, zr, zrd, Km, act, tau, rhs):  # pragma: no cover - compiled
    """τ = (B*)⁻¹ (Q*(ζ̇r − Km (ζ − ζr)) + C*ζ + D*) over the active components; False if
    B* is singular or τ is not finite.
    """
    k = act.shape[0]
    for a in range(k):
        acc = 0.0
        for b in range(k):
            cb = act[b]
            acc += Q[a, b] * (zrd[cb] - Km * (z[cb] - zr[cb]))
        rhs[a] = acc + CD[a]
    if not solve(Bs, rhs, tau):
        return False
    for a in range(k):
        if not math.isfinite(tau[a]):
            return False
    return True
