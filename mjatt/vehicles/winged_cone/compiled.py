"""Compiled (numba) ``mjcb_passive`` for the winged cone: the same passive force as
:class:`mjatt.vehicles.winged_cone.callback.WingedConeAero` (the reference), without Python in the loop.

Paper 004's model, as :mod:`mjatt.vehicles.winged_cone.aero` writes it: the polynomial coefficients
(:func:`aero._parts` and its ``_*_elevon`` helpers are compiled from **their own source**, not copied),
q̄ = ½ ρ(H) V², the wind-to-body force F_b = C_bw (−D, Y, −L), the moments with eq 1's transfer term
("site", "eq1" or "none"), g(H) = g0 (R_e / (R_e + H))² at the CoM, the uncertainty case's factors and
external moment inside its window, the runner's disturbance moment, frozen or free flight.

How MuJoCo calls it
-------------------
MuJoCo's Python bindings accept a ctypes function object for ``mujoco.set_mjcb_passive`` and install the
C function pointer behind it (checked: a ``numba.cfunc``'s ``.ctypes`` is accepted, and the callback
then runs with no Python frame).  The C arguments are ``(const mjModel*, mjData*)``; rather than read
MuJoCo's structs through their C layout, every handler **binds** to the one MjData it is stepped with
(:meth:`CompiledWingedConeAero.bind`, once per run): the raw addresses of the numpy arrays that MuJoCo's
bindings expose (``qvel``, ``xmat``, ``xipos``, ``site_xpos``, ``xanchor``, ``act``, ``qfrc_passive`` —
views of the mjData's own buffer, fixed for its lifetime; RK4 evaluates every stage in that same mjData)
and of ``d->time`` are written into one row of a process-wide table.  The compiled function reads the
table through its address (one of this process's words at a C symbol, :func:`mjatt.jit.process_words`)
and applies the rows whose model and data pointers equal its arguments: any other model or data is left
alone, so several runs and models coexist in one process.

Batch mode (``mujoco.batch.Batch``)
-----------------------------------
A batch's MjData are internal and each serves many simulations, so there is no data to bind; instead
:func:`batch_session` binds every case **by its model** (``set_models`` runs simulation i on the caller's
``models[i]``, one model per case, so the model pointer names the case).  Each case is one row of a batch
table sorted by model address: its int64 row holds the element indices of its body, root, site, free joint
and activations (the same in every data of that model), its float row the same parameters as a bound row
(configuration, uncertainty window, the runner's disturbance moment ``P_EXT``, the calls count).  The
table is allocated per session (thousands of rows) and published through a fixed slot, found as the
bound rows' table is (rows, and the int and float tables' addresses).  When the C callback's (model, data)
pair matches no bound row, it finds the model's rows by binary search and reads the data's array pointers
(and ``time``) **through mjData's C struct layout**: the byte offsets of those pointer fields are found
once per process by scanning a real MjData's struct for the numpy arrays' addresses (as ``time`` is
found), and checked on a second data and on a data of another model.  The per-row arithmetic is
:func:`apply_row`'s, so a batch case steps bit-identically to the same case bound alone
(tests/test_winged_cone_batch.py).  The callback runs on the batch's threads at once: it only reads the
tables and writes its own case's ``qfrc_passive`` and calls count (one simulation runs on one thread at
a time); the tables change only between the batch's calls (on session entry and exit).

``mj_applyFT`` is replaced by its closed form for a free joint (``apply_ft``): the translational
dofs take the world force, the rotational dofs (in the joint body's **local** frame) take
R_rootᵀ (τ + (p − x_anchor) × F), with the anchor and R_root of the body that carries the free joint
(a scene's attachment frame above ``winged_cone``).

Agreement with the reference (tests/test_winged_cone_compiled.py): the polynomials write their powers as
products (no pow(), no numba integer-power expansion) and are compiled from aero's own source, so the
wrench is **bit-identical** to :func:`aero.aero_wrench`; the generalised force differs from mj_applyFT's by its rounding only (its
Jacobian takes the lever arms through the subtree CoM at H ≈ 33 km: ≤ 2e-12 of the force's magnitude);
whole runs agree to ~1e-13 in every state signal.

The compiled functions, the C entry point included, are cached on disk by numba (``cache=True``; stale ones
dropped by :func:`mjatt.jit.drop_stale`).  The entry point holds no address of this process: it reads the
tables' addresses from process words (:func:`mjatt.jit.process_words`), so a new process loads it from the
cache instead of compiling it (a fresh process's first batch: 0.78-0.87 s before, 0.47 s after).
"""

from __future__ import annotations

import contextlib
import ctypes
import math

import mujoco
import numpy as np

from mjatt import jit, mjc
from mjatt.errors import CallbackError
from mjatt.vehicles.winged_cone import aero
from mjatt.vehicles.winged_cone.callback import WingedConeAero, install, install_many, installed_callback, remove, \
    remove_many

try:  # numba is a dependency of mjatt; without it only the Python backend is available (see AVAILABLE)
    import numba
    from numba import types as nt
    from numba.core import cgutils
    from numba.extending import intrinsic
except ImportError:  # pragma: no cover - exercised only in an environment without numba
    numba = None

__all__ = ["AVAILABLE", "CompiledWingedConeAero", "aero_outputs", "batch_session", "batch_table", "bound_rows",
           "flight_state", "read_cases"]

AVAILABLE = numba is not None

# ---- the process-wide table -----------------------------------------------------------------------------
ROWS = 64  # handlers bound at one time (a scene holds one per winged cone; runs are sequential)
# int64 row: addresses (0 = free row)
I_MODEL, I_DATA, I_QVEL, I_QFRC, I_XMAT, I_XMAT_ROOT, I_XIPOS, I_SITE, I_ANCHOR, I_ACT0, I_ACT1, I_ACT2, \
    I_TIME = range(13)
NI = 13
# float64 row: parameters (set at bind) and the disturbance moment (set each control period)
P_ALPHA_SCALE, P_X_CG, P_MASS, P_TRANSFER, P_FROZEN, P_UNC, P_START, P_STOP, P_RAMP = range(9)
P_BIAS = 9                   # 9 entries, aero.UNCERTAIN_KEYS order
P_AMP = P_BIAS + 9           # 9 entries
P_UMOM = P_AMP + 9           # uncertainty case's external moment (l, m, n) [N m]
P_EXT = P_UMOM + 3           # the runner's disturbance moment (l, m, n) [N m], FRD
P_CALLS = P_EXT + 3          # calls counted (float: exact up to 2^53)
P_HAS_OFF = P_CALLS + 1      # 1.0 when the coefficient offsets below are not all zero
P_OFF = P_HAS_OFF + 1        # aero.AeroConfig.offsets: (ΔC_L, ΔC_D, ΔC_Y, ΔC_l, ΔC_m, ΔC_n)
NP = P_OFF + 6
K_CL, K_CD, K_CY, K_Cl, K_Cm, K_Cn, K_CONTROL, K_RHO, K_J = range(9)
assert tuple(aero.UNCERTAIN_KEYS) == ("CL", "CD", "CY", "Cl", "Cm", "Cn", "control", "rho", "J")
TRANSFER_CODE = {"site": 0.0, "eq1": 1.0, "none": 2.0}

_INT = np.zeros((ROWS, NI), dtype=np.int64)
_PAR = np.zeros((ROWS, NP), dtype=np.float64)
_owner: list = [None] * ROWS  # the handler holding each row

# ---- batch mode: cases keyed by their model, the data's arrays read through mjData's C layout ------------------
# a case's int64 row: its model's address (the table is sorted by it), then element indices into its data's arrays
B_MODEL, B_QVEL, B_QFRC, B_XMAT, B_XMAT_ROOT, B_XIPOS, B_SITE, B_ANCHOR, B_ACT0, B_ACT1, B_ACT2 = range(11)
NB = 11
# byte offsets in the mjData struct of the pointer fields read (and of time), found once per process
F_QVEL, F_QFRC, F_XMAT, F_XIPOS, F_SITE, F_ANCHOR, F_ACT, F_TIME = range(8)
NF = 8
POINTER_FIELDS = ("qvel", "qfrc_passive", "xmat", "xipos", "site_xpos", "xanchor", "act")
# the fixed slot the compiled callback reads the batch table through: (cases, their ints' and params' addresses)
S_N, S_INT, S_PAR = range(3)
_SLOT = np.zeros(3, dtype=np.int64)
_FOFF = np.zeros(NF, dtype=np.int64)
_batch_cases: list = []   # the batch-bound handlers, in table order
_batch_table: list = []   # [(ints, params)] now published (kept alive while the callback may read them)


def bound_rows() -> int:
    """How many handlers are bound now, to a data or in a batch (0 after every run)."""
    return sum(o is not None for o in _owner) + len(_batch_cases)


# ---- compiled functions -----------------------------------------------------------------------------------
_jit: dict = {}
# the tables' addresses in this process (fixed for its lifetime), where the C entry point, cached on disk,
# reads them: process words at a C symbol
W_INT, W_PAR, W_SLOT, W_FOFF = range(4)
_ADDRESSES, _address = jit.process_words("winged_cone_tables", 4)
_ADDRESSES[:] = [int(a.ctypes.data) for a in (_INT, _PAR, _SLOT, _FOFF)]
#: why the compiled force cannot run (one line)
NO_NUMBA = "plant.aero = 'compiled' needs numba (pip install numba); or set plant.aero = 'python'"


if AVAILABLE:
    # the functions here call aero's: their cache goes when aero's source changes (mjatt.jit.drop_stale)
    jit.drop_stale(__file__, aero.__file__)
    _aj = jit.aero_functions()  # aero's scalar functions compiled from their own source
    parts, density, speed_of_sound, gravity = _aj["_parts"], _aj["density"], _aj["speed_of_sound"], _aj["gravity"]
    smoothstep, wave = _aj["smoothstep"], _aj["disturbance_wave"]
    DEG, SPAN, CHORD, AREA = aero.DEG, aero.SPAN, aero.CHORD, aero.AREA

    @intrinsic
    def f64p(typingctx, addr):
        """int64 address → double* (the table's and MjData's arrays)."""
        def codegen(context, builder, signature, args):
            return builder.inttoptr(args[0], context.get_value_type(nt.CPointer(nt.float64)))
        return nt.CPointer(nt.float64)(addr), codegen

    @intrinsic
    def i64p(typingctx, addr):
        def codegen(context, builder, signature, args):
            return builder.inttoptr(args[0], context.get_value_type(nt.CPointer(nt.int64)))
        return nt.CPointer(nt.int64)(addr), codegen

    def _stack(kind):
        @intrinsic
        def stack(typingctx, n):
            """A pointer to ``n`` (a constant) uninitialised values on the calling function's stack, for
            ``numba.carray``: the callback's scratch arrays without a heap allocation per call (2-8 % less
            time per simulation-step, alone and in a batch: benchmarks/bench_batch_threads.py)."""
            if not isinstance(n, nt.IntegerLiteral):
                return None
            size = n.literal_value

            def codegen(context, builder, signature, args):
                return cgutils.alloca_once(builder, context.get_value_type(kind), size=size)
            return nt.CPointer(kind)(n), codegen
        return stack

    stack_f64, stack_i64 = _stack(nt.float64), _stack(nt.int64)

    @intrinsic
    def ptr_int(typingctx, ptr):
        """void* → int64 (compare the C arguments with a row's model and data)."""
        def codegen(context, builder, signature, args):
            return builder.ptrtoint(args[0], context.get_value_type(nt.int64))
        return nt.int64(ptr), codegen

    @numba.njit(cache=True)
    def coefficients(A, M, beta, le, re, rud, ph, qh, rh):
        """aero.coefficients: the database's composition of the parts (same order of the sums)."""
        (CLa, CL_RE, CL_LE, CDa, CD_RE, CD_LE, CD_RUD, CYb, CY_RE, CY_LE, CY_RUD, Clb, Cl_RE, Cl_LE, Cl_RUD,
         Clp, Clr, Cma, Cm_RE, Cm_LE, Cm_RUD, Cmq, Cnb, Cn_RE, Cn_LE, Cn_RUD, Cnp, Cnr) = parts(A, M, le, re, rud)
        return (CLa + CL_RE + CL_LE,
                CDa + CD_RE + CD_LE + CD_RUD,
                CYb * beta + CY_RE + CY_LE + CY_RUD,
                Clb * beta + Cl_RE + Cl_LE + Cl_RUD + Clp * ph + Clr * rh,
                Cma + Cm_RE + Cm_LE + Cm_RUD + Cmq * qh,
                Cnb * beta + Cn_RE + Cn_LE + Cn_RUD + Cnp * ph + Cnr * rh)

    @numba.njit(cache=True)
    def factors(par, t, fk):
        """aero.Uncertainty.factors into fk (9 factors, then the moment): False when inactive."""
        if par[P_UNC] == 0.0 or not (par[P_START] < t < par[P_STOP]):
            return False
        env = smoothstep((t - par[P_START]) / par[P_RAMP]) * smoothstep((par[P_STOP] - t) / par[P_RAMP])
        w = wave(t)
        for k in range(9):
            fk[k] = 1.0 + env * (par[P_BIAS + k] + par[P_AMP + k] * w)
        ew = env * w
        for k in range(3):
            fk[9 + k] = par[P_UMOM + k] * ew
        return True

    @numba.njit(cache=True)
    def wrench(par, alpha, beta, V, H, p, q, r, d0, d1, d2, t, out):
        """aero.aero_wrench → out = (F_b[3], moment_ref[3], moment_cg[3], L, D, Y, q̄, Mach, J factor)."""
        fk = numba.carray(stack_f64(12), 12)
        have = factors(par, t, fk)
        rho = density(H) * (fk[K_RHO] if have else 1.0)
        qbar = 0.5 * rho * V * V
        M = V / speed_of_sound(H)
        half_v = 0.5 / V
        A, ph, qh, rh = par[P_ALPHA_SCALE] * alpha, p * SPAN * half_v, q * CHORD * half_v, r * SPAN * half_v
        CL, CD, CY, Cl, Cm, Cn = coefficients(A, M, beta, DEG * d0, DEG * d1, DEG * d2, ph, qh, rh)
        off = par[P_HAS_OFF] != 0.0
        if off:
            CL, CD, CY = CL + par[P_OFF], CD + par[P_OFF + 1], CY + par[P_OFF + 2]
            Cl, Cm, Cn = Cl + par[P_OFF + 3], Cm + par[P_OFF + 4], Cn + par[P_OFF + 5]
        if have:
            zL, zD, zY, zl, zm, zn = coefficients(A, M, beta, 0.0, 0.0, 0.0, ph, qh, rh)
            if off:
                zL, zD, zY = zL + par[P_OFF], zD + par[P_OFF + 1], zY + par[P_OFF + 2]
                zl, zm, zn = zl + par[P_OFF + 3], zm + par[P_OFF + 4], zn + par[P_OFF + 5]
            fc = fk[K_CONTROL]
            CL, CD, CY, Cl, Cm, Cn = (fk[K_CL] * (zL + fc * (CL - zL)), fk[K_CD] * (zD + fc * (CD - zD)),
                                      fk[K_CY] * (zY + fc * (CY - zY)), fk[K_Cl] * zl + fc * (Cl - zl),
                                      fk[K_Cm] * zm + fc * (Cm - zm), fk[K_Cn] * zn + fc * (Cn - zn))
        qs = qbar * AREA
        L, D, Y = CL * qs, CD * qs, CY * qs
        ca, sa, cb, sb = math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta)
        fx = -ca * cb * D - ca * sb * Y + sa * L
        fy = -sb * D + cb * Y
        fz = -sa * cb * D - sa * sb * Y - ca * L
        ml, mm, mn = Cl * qs * SPAN, Cm * qs * CHORD, Cn * qs * SPAN
        x = par[P_X_CG]
        tr = par[P_TRANSFER]
        if tr == 0.0:      # "site": r × F with r = (x_cg, 0, 0)
            cl_, cm_, cn_ = ml, mm - x * fz, mn + x * fy
        elif tr == 1.0:    # "eq1" verbatim
            cl_, cm_, cn_ = ml, mm + x * (D * sa + L * ca), mn - x * Y
        else:
            cl_, cm_, cn_ = ml, mm, mn
        if have:
            ml, mm, mn = ml + fk[9], mm + fk[10], mn + fk[11]
            cl_, cm_, cn_ = cl_ + fk[9], cm_ + fk[10], cn_ + fk[11]
        out[0], out[1], out[2] = fx, fy, fz
        out[3], out[4], out[5] = ml, mm, mn
        out[6], out[7], out[8] = cl_, cm_, cn_
        out[9], out[10], out[11], out[12], out[13] = L, D, Y, qbar, M
        out[14] = fk[K_J] if have else 1.0

    @numba.njit(cache=True)
    def apply_ft(qfrc, Rr, anchor, fx, fy, fz, tx, ty, tz, px, py, pz):
        """mj_applyFT for a free joint: qfrc[0:3] += F; qfrc[3:6] += R_rootᵀ (τ + (p − anchor) × F)."""
        rx, ry, rz = px - anchor[0], py - anchor[1], pz - anchor[2]
        mx = tx + (ry * fz - rz * fy)
        my = ty + (rz * fx - rx * fz)
        mz = tz + (rx * fy - ry * fx)
        qfrc[0] += fx
        qfrc[1] += fy
        qfrc[2] += fz
        qfrc[3] += Rr[0] * mx + Rr[3] * my + Rr[6] * mz
        qfrc[4] += Rr[1] * mx + Rr[4] * my + Rr[7] * mz
        qfrc[5] += Rr[2] * mx + Rr[5] * my + Rr[8] * mz

    @numba.njit(cache=True)
    def apply_row(irow, par):
        """WingedConeAero.__call__ for one bound row (its state read through the row's addresses)."""
        par[P_CALLS] += 1.0
        R = numba.carray(f64p(irow[I_XMAT]), 9)       # FLU body → world, row-major
        v = numba.carray(f64p(irow[I_QVEL]), 6)       # free joint: world CoM velocity, FLU body rate
        com = numba.carray(f64p(irow[I_XIPOS]), 3)
        t = numba.carray(f64p(irow[I_TIME]), 1)[0]
        # inputs(): v_FLU = Rᵀ v_world, then FRD
        u = R[0] * v[0] + R[3] * v[1] + R[6] * v[2]
        vv = -(R[1] * v[0] + R[4] * v[1] + R[7] * v[2])
        w = -(R[2] * v[0] + R[5] * v[1] + R[8] * v[2])
        V = math.sqrt(u * u + vv * vv + w * w)
        alpha, beta = math.atan2(w, u), math.asin(max(-1.0, min(1.0, vv / V)))
        d0 = numba.carray(f64p(irow[I_ACT0]), 1)[0]
        d1 = numba.carray(f64p(irow[I_ACT1]), 1)[0]
        d2 = numba.carray(f64p(irow[I_ACT2]), 1)[0]
        out = numba.carray(stack_f64(15), 15)
        wrench(par, alpha, beta, V, com[2], v[3], -v[4], -v[5], d0, d1, d2, t, out)
        qfrc = numba.carray(f64p(irow[I_QFRC]), 6)
        Rr = numba.carray(f64p(irow[I_XMAT_ROOT]), 9)
        anchor = numba.carray(f64p(irow[I_ANCHOR]), 3)
        j_scale = out[14]
        frozen = par[P_FROZEN] != 0.0
        e0, e1, e2 = par[P_EXT], par[P_EXT + 1], par[P_EXT + 2]
        if par[P_TRANSFER] == 0.0 and j_scale == 1.0 and not frozen:
            # the force at the site: the transfer moment from r × F (as the reference)
            f0, f1, f2 = out[0], -out[1], -out[2]
            m0, m1, m2 = out[3] + e0, -(out[4] + e1), -(out[5] + e2)
            site = numba.carray(f64p(irow[I_SITE]), 3)
            px, py, pz = site[0], site[1], site[2]
        else:
            m0, m1, m2 = (out[6] + e0) / j_scale, -((out[7] + e1) / j_scale), -((out[8] + e2) / j_scale)
            if frozen:
                f0, f1, f2 = 0.0, 0.0, 0.0
            else:
                f0, f1, f2 = out[0], -out[1], -out[2]
            px, py, pz = com[0], com[1], com[2]
        apply_ft(qfrc, Rr, anchor,
                 R[0] * f0 + R[1] * f1 + R[2] * f2, R[3] * f0 + R[4] * f1 + R[5] * f2,
                 R[6] * f0 + R[7] * f1 + R[8] * f2,
                 R[0] * m0 + R[1] * m1 + R[2] * m2, R[3] * m0 + R[4] * m1 + R[5] * m2,
                 R[6] * m0 + R[7] * m1 + R[8] * m2, px, py, pz)
        if not frozen:
            apply_ft(qfrc, Rr, anchor, 0.0, 0.0, -par[P_MASS] * gravity(com[2]), 0.0, 0.0, 0.0,
                     com[0], com[1], com[2])


    @numba.njit(cache=True)
    def apply_batch(slot, foff, mi, di):
        """The batch cases of model ``mi`` (the table is sorted by model: a binary search), their state read
        from data ``di`` through the mjData struct's pointer fields; each row then as :func:`apply_row`."""
        n = slot[S_N]
        cases = numba.carray(i64p(slot[S_INT]), (n, NB))
        par = numba.carray(f64p(slot[S_PAR]), (n, NP))
        lo, hi = 0, n
        while lo < hi:
            mid = (lo + hi) // 2
            if cases[mid, B_MODEL] < mi:
                lo = mid + 1
            else:
                hi = mid
        if lo == n or cases[lo, B_MODEL] != mi:
            return
        qvel = numba.carray(i64p(di + foff[F_QVEL]), 1)[0]
        qfrc = numba.carray(i64p(di + foff[F_QFRC]), 1)[0]
        xmat = numba.carray(i64p(di + foff[F_XMAT]), 1)[0]
        xipos = numba.carray(i64p(di + foff[F_XIPOS]), 1)[0]
        site = numba.carray(i64p(di + foff[F_SITE]), 1)[0]
        anchor = numba.carray(i64p(di + foff[F_ANCHOR]), 1)[0]
        act = numba.carray(i64p(di + foff[F_ACT]), 1)[0]
        irow = numba.carray(stack_i64(NI), NI)
        irow[I_MODEL], irow[I_DATA], irow[I_TIME] = mi, di, di + foff[F_TIME]
        k = lo
        while k < n and cases[k, B_MODEL] == mi:
            c = cases[k]
            irow[I_QVEL], irow[I_QFRC] = qvel + 8 * c[B_QVEL], qfrc + 8 * c[B_QFRC]
            irow[I_XMAT], irow[I_XMAT_ROOT] = xmat + 8 * c[B_XMAT], xmat + 8 * c[B_XMAT_ROOT]
            irow[I_XIPOS], irow[I_SITE], irow[I_ANCHOR] = xipos + 8 * c[B_XIPOS], site + 8 * c[B_SITE], \
                anchor + 8 * c[B_ANCHOR]
            irow[I_ACT0], irow[I_ACT1], irow[I_ACT2] = act + 8 * c[B_ACT0], act + 8 * c[B_ACT1], act + 8 * c[B_ACT2]
            apply_row(irow, par[k])
            k += 1

    @numba.njit(cache=True)
    def flight_state_c(q0, q1, q2, q3, vx, vy, vz, wx, wy, wz):
        """adapter.flight_state compiled: (α, β, μ, V, γ, χ, p, q, r) from the free joint's quaternion
        (w-first, normalised here), world velocity and FLU body rate — the same formulas (mju_quat2Mat,
        R_nb = T R T, aero.flight_from_attitude), rounded in another order."""
        n = math.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
        q0, q1, q2, q3 = q0 / n, q1 / n, q2 / n, q3 / n
        q00, q01, q02, q03 = q0 * q0, q0 * q1, q0 * q2, q0 * q3
        q11, q12, q13, q22, q23, q33 = q1 * q1, q1 * q2, q1 * q3, q2 * q2, q2 * q3, q3 * q3
        # R (FLU → world), then R_nb = T R T with T = diag(1, −1, −1): entries (i, j) times s_i s_j
        r00, r01, r02 = q00 + q11 - q22 - q33, -(2.0 * (q12 - q03)), -(2.0 * (q13 + q02))
        r10, r11, r12 = -(2.0 * (q12 + q03)), q00 - q11 + q22 - q33, 2.0 * (q23 - q01)
        r20, r21, r22 = -(2.0 * (q13 - q02)), 2.0 * (q23 + q01), q00 - q11 - q22 + q33
        n0, n1, n2 = vx, -vy, -vz                   # v_NED = T v_world
        u = r00 * n0 + r10 * n1 + r20 * n2          # R_nbᵀ v_NED: the airspeed in FRD body axes
        v = r01 * n0 + r11 * n1 + r21 * n2
        w = r02 * n0 + r12 * n1 + r22 * n2
        V = math.sqrt(u * u + v * v + w * w)
        alpha, beta = math.atan2(w, u), math.asin(max(-1.0, min(1.0, v / V)))
        gamma = math.asin(max(-1.0, min(1.0, -n2 / V)))
        chi = math.atan2(n1, n0)
        ca, sa, cb, sb = math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta)
        # row 2 of R_nw = R_nb C_bw(α, β): columns 1 and 2 of C_bw are (−ca sb, cb, −sa sb), (−sa, 0, ca)
        rw21 = r20 * (-ca * sb) + r21 * cb + r22 * (-sa * sb)
        rw22 = r20 * (-sa) + r21 * 0.0 + r22 * ca
        mu = math.atan2(rw21, rw22)
        return alpha, beta, mu, V, gamma, chi, wx, -wy, -wz

    @numba.njit(cache=True)
    def read_cases(t, j, qpos, qvel, act, idx, table, rows, envelope, b_att, b_rates, b_flight, b_pos, b_quat,
                   b_defl, b_force, b_moment, b_mq, left):
        """The adapter's ``read`` for every case of a batch at once (:mod:`mjatt.vehicles.winged_cone.batch_io`):
        case i's state from row i of the batch's ``qpos``, ``qvel``, ``act`` (element indices ``idx``: quat 4,
        pos 3, vel 3, omega 3, act 3), its logged signals into output row ``j`` of the (rows, N, width) buffers
        (the aerodynamic outputs with its parameter row ``table[rows[i]]`` at ``t``), and ``left[i]``: whether
        it is outside the flight envelope |α|, |β| ≤ ``envelope``.  The same calls on the same numbers as
        ``read`` (flight_state, aero_outputs), so the same bits."""
        out = numba.carray(stack_f64(15), 15)
        for i in range(qpos.shape[0]):
            q0, q1, q2, q3 = qpos[i, idx[0]], qpos[i, idx[1]], qpos[i, idx[2]], qpos[i, idx[3]]
            a, b, mu, V, gamma, chi, p, q, r = flight_state_c(q0, q1, q2, q3, qvel[i, idx[7]], qvel[i, idx[8]],
                                                              qvel[i, idx[9]], qvel[i, idx[10]], qvel[i, idx[11]],
                                                              qvel[i, idx[12]])
            H = qpos[i, idx[6]]
            d0, d1, d2 = act[i, idx[13]], act[i, idx[14]], act[i, idx[15]]
            b_att[j, i, 0], b_att[j, i, 1], b_att[j, i, 2] = a, b, mu
            b_rates[j, i, 0], b_rates[j, i, 1], b_rates[j, i, 2] = q, r, p
            b_flight[j, i, 0], b_flight[j, i, 1], b_flight[j, i, 2], b_flight[j, i, 3] = V, gamma, chi, H
            b_pos[j, i, 0], b_pos[j, i, 1], b_pos[j, i, 2] = qpos[i, idx[4]], qpos[i, idx[5]], H
            b_quat[j, i, 0], b_quat[j, i, 1], b_quat[j, i, 2], b_quat[j, i, 3] = q0, q1, q2, q3
            b_defl[j, i, 0], b_defl[j, i, 1], b_defl[j, i, 2] = d0, d1, d2
            wrench(table[rows[i]], a, b, V, H, p, q, r, d0, d1, d2, t, out)
            b_force[j, i, 0], b_force[j, i, 1], b_force[j, i, 2] = out[9], out[10], out[11]
            b_moment[j, i, 0], b_moment[j, i, 1], b_moment[j, i, 2] = out[6], out[7], out[8]
            b_mq[j, i, 0], b_mq[j, i, 1] = out[13], out[12]
            left[i] = not (abs(a) <= envelope and abs(b) <= envelope)

    def _passive(m, d):
        """The C mjcb_passive: every bound row of this (model, data); else this model's batch cases."""
        table = numba.carray(i64p(_address(W_INT)), (ROWS, NI))
        par = numba.carray(f64p(_address(W_PAR)), (ROWS, NP))
        mi, di = ptr_int(m), ptr_int(d)
        bound = False
        for k in range(ROWS):
            if table[k, I_DATA] == di and table[k, I_MODEL] == mi and di != 0:
                apply_row(table[k], par[k])
                bound = True
        if not bound and di != 0:
            slot = numba.carray(i64p(_address(W_SLOT)), 3)
            if slot[S_N] > 0:
                apply_batch(slot, numba.carray(i64p(_address(W_FOFF)), NF), mi, di)


def _build() -> dict:
    """The compiled functions; the C entry point is compiled (or loaded from numba's cache) on first use."""
    if _jit:
        return _jit
    if not AVAILABLE:
        raise CallbackError(NO_NUMBA)
    passive = numba.cfunc(nt.void(nt.voidptr, nt.voidptr), cache=True)(_passive)
    # one ctypes object for the process: set_mjcb_passive keeps its pointer, we keep the object alive
    _jit.update(wrench=wrench, apply_row=apply_row, passive=passive, c_callback=passive.ctypes,
                flight_state=flight_state_c)
    return _jit


def aero_outputs(handler: "CompiledWingedConeAero", alpha, beta, V, H, pqr, deflection, t) -> np.ndarray:
    """aero.aero_wrench's logged outputs, compiled: (F_b[3], moment_ref[3], moment_cg[3], L, D, Y, q̄, Mach,
    J factor) at the given inputs with ``handler``'s configuration and uncertainty (factors at ``t``)."""
    out = np.empty(15)
    _build()["wrench"](handler.params, float(alpha), float(beta), float(V), float(H), float(pqr[0]),
                       float(pqr[1]), float(pqr[2]), float(deflection[0]), float(deflection[1]),
                       float(deflection[2]), float(t), out)
    return out


def flight_state(quat, v_world, omega_flu) -> tuple:
    """(α, β, μ, V, γ, χ, p, q, r): :func:`mjatt.vehicles.winged_cone.adapter.flight_state`, compiled."""
    q, v, w = quat, v_world, omega_flu
    return _build()["flight_state"](float(q[0]), float(q[1]), float(q[2]), float(q[3]), float(v[0]), float(v[1]),
                                    float(v[2]), float(w[0]), float(w[1]), float(w[2]))


# ---- d->time: the one field that is not a numpy array (found once per process: mjatt.mjc) ---------------
_time_offset = mjc._time_offset
_time_address = mjc.time_address


# ---- batch mode: the pointer fields' offsets in mjData, the published table, the session ----------------------
_PROBE_XML = """<mujoco><option gravity="0 0 0"/><worldbody>
  <body name="a"><freejoint name="a"/><geom size="1" mass="1"/><site name="s1"/></body>
  <body name="b" pos="3 0 0"><freejoint/><geom size="1" mass="2"/><site name="s2"/><site name="s3"/></body>
  </worldbody><actuator><general joint="a" gear="0 0 0 1 0 0" dyntype="filter" dynprm="0.1"/></actuator></mujoco>"""


def _pointer_offsets(d: mujoco.MjData) -> list[int]:
    """Byte offsets in the mjData struct of :data:`POINTER_FIELDS`.  mjdata.h puts the buffer's pointers just
    after ``time``, so the struct is read from ``time`` on, in growing windows, until each field's array
    address is found; an empty field points where the next one starts, so the **last** hit is the field
    itself (checked on other datas by :func:`_field_offsets`)."""
    start = _time_offset[0]
    want = {f: getattr(d, f).ctypes.data for f in POINTER_FIELDS}
    size = 1024
    while size <= (1 << 16):
        raw = np.frombuffer(ctypes.string_at(d._address + start, size), dtype=np.int64)
        hits = {f: np.flatnonzero(raw == a) for f, a in want.items()}
        if all(len(h) for h in hits.values()):
            return [start + 8 * int(hits[f][-1]) for f in POINTER_FIELDS]
        size *= 2
    raise CallbackError("could not locate mjData's array pointers for the compiled winged-cone callback")


def _field_offsets(model: mujoco.MjModel) -> None:
    """Fill :data:`_FOFF` once per process (found on a data of ``model``, checked on a second one and on a
    data of a model of other sizes: the pointers and ``time`` read at the offsets are those datas' own)."""
    if _FOFF[F_TIME] != 0:
        return
    d = mujoco.MjData(model)
    _time_address(d)   # finds (or checks) time's offset
    found = _pointer_offsets(d)
    for d in (mujoco.MjData(model), mujoco.MjData(mujoco.MjModel.from_xml_string(_PROBE_XML))):
        for f, off in zip(POINTER_FIELDS, found):
            if ctypes.c_int64.from_address(d._address + off).value != getattr(d, f).ctypes.data:
                raise CallbackError(f"mjData.{f} is not where the compiled winged-cone callback expects it")
        _time_address(d)
    _FOFF[:F_TIME] = found
    _FOFF[F_TIME] = _time_offset[0]


def _publish(cases: list) -> None:
    """Make ``cases`` the batch table the compiled callback reads (sorted by model address, each handler's
    parameters carried over from where they are now); the old table stays alive until it is replaced."""
    order = sorted(cases, key=lambda h: h.model_address)
    ints, par = np.zeros((max(len(order), 1), NB), dtype=np.int64), np.zeros((max(len(order), 1), NP))
    for i, h in enumerate(order):
        ints[i], par[i] = h.case_row(), h.params
    _SLOT[S_N] = 0     # first: the callback sees no table while the addresses change
    _SLOT[S_INT], _SLOT[S_PAR] = ints.ctypes.data, par.ctypes.data
    _batch_table[:] = [(ints, par)]
    for i, h in enumerate(order):
        h.case = i
    _batch_cases[:] = order
    _SLOT[S_N] = len(order)


def published_params() -> np.ndarray | None:
    """The batch parameter table the compiled callback reads now (rows, NP), or None: a new array each time a
    session publishes one."""
    return _batch_table[0][1] if _batch_table else None


def batch_table(handlers) -> tuple[np.ndarray, np.ndarray]:
    """:func:`published_params` and each of ``handlers``' row in it (int64): valid inside their
    :func:`batch_session`, until another session publishes a table."""
    if any(h.case is None for h in handlers):
        raise CallbackError("a winged-cone batch case is not bound (outside its batch_session)")
    return published_params(), np.array([h.case for h in handlers], dtype=np.int64)


@contextlib.contextmanager
def batch_session(cases):
    """Every ``(model, handler)`` of ``cases`` bound by its model and the compiled callback installed for the
    ``with`` body (for ``mujoco.batch.Batch.set_models``: simulation i on ``models[i]``); unbound and removed on
    exit, also when it raises.  Yields the handlers; their ``set_moment``, ``calls`` and ``params`` address
    their cases' rows meanwhile."""
    pairs = [(m, h) for m, h in cases]
    for m, h in pairs:
        if not isinstance(h, CompiledWingedConeAero):
            raise CallbackError("a batch needs the compiled winged-cone handler (plant.aero = 'compiled')")
        if m._address != h.model_address:
            raise CallbackError("a batch case's handler was built for another model")
        if h.row is not None or h.case is not None:
            raise CallbackError("a batch case's compiled handler is already bound")
    if len({id(h) for _, h in pairs}) != len(pairs):
        raise CallbackError("a compiled winged-cone handler appears twice in one batch")
    c_callback = _build()["c_callback"]
    if pairs:
        _field_offsets(pairs[0][0])
    mine = [h for _, h in pairs]
    try:
        _publish(_batch_cases + mine)
        install_many(pairs)
        try:
            if pairs and installed_callback() is not c_callback:
                raise CallbackError("a batch steps the winged cone with the compiled callback alone, but another "
                                    "mjcb_passive is installed (mujoco.batch calls C callbacks only)")
            yield mine
        finally:
            remove_many(pairs)
    finally:
        for h in mine:
            if h.case is not None:
                h._own, h.case = h.params.copy(), None
        _publish([h for h in _batch_cases if h.case is not None])


class CompiledWingedConeAero(WingedConeAero):
    """:class:`WingedConeAero` (same arguments, same checks) evaluated by compiled code.

    Bind it to the one MjData it is stepped with (:meth:`session`, or :meth:`bind`/:meth:`unbind`);
    called from Python (``handler(m, d)``) it applies its own row, so it also works under the Python
    dispatcher (next to Python handlers or a foreign callback).
    """

    compiled = True

    def __init__(self, model: mujoco.MjModel, config: aero.AeroConfig = aero.PHYSICAL, flight_mode: str = "free",
                 uncertainty: aero.Uncertainty = aero.NO_UNCERTAINTY, prefix: str = ""):
        super().__init__(model, config, flight_mode, uncertainty, prefix)
        if not AVAILABLE:
            raise CallbackError(NO_NUMBA)
        root = self.body
        while root > 0 and model.body_jntnum[root] == 0:
            root = int(model.body_parentid[root])
        self.root, self.jnt = root, int(model.body_jntadr[root])
        self.model_address = model._address
        p = np.zeros(NP)
        p[P_ALPHA_SCALE], p[P_X_CG], p[P_MASS] = config.alpha_scale, config.x_cg, self.mass
        p[P_TRANSFER] = TRANSFER_CODE[config.transfer]
        p[P_HAS_OFF] = 1.0 if any(config.offsets) else 0.0
        p[P_OFF:P_OFF + 6] = config.offsets
        p[P_FROZEN] = 1.0 if flight_mode == "frozen" else 0.0
        p[P_UNC] = 1.0 if uncertainty.active_any else 0.0
        p[P_START], p[P_STOP], p[P_RAMP] = uncertainty.start, uncertainty.stop, uncertainty.ramp
        for k, key in enumerate(aero.UNCERTAIN_KEYS):
            p[P_BIAS + k] = uncertainty.bias.get(key, 0.0)
            p[P_AMP + k] = uncertainty.amplitude.get(key, 0.0)
        p[P_UMOM:P_UMOM + 3] = uncertainty.moment
        self.case: int | None = None  # the row in the batch table while in a batch (batch_session)
        self._own = p            # parameters while unbound; the table row's view while bound
        self.row: int | None = None
        self.data = None

    # the parameter block: the table row while bound (the compiled callback reads it there)
    @property
    def params(self) -> np.ndarray:
        if self.row is not None:
            return _PAR[self.row]
        return self._own if self.case is None else _batch_table[0][1][self.case]

    def case_row(self) -> np.ndarray:
        """This handler's int64 row of the batch table: its model, and the element indices of its body, root,
        site, free joint and activations in any data of that model."""
        c = np.zeros(NB, dtype=np.int64)
        c[B_MODEL], c[B_QVEL], c[B_QFRC] = self.model_address, self.dof, self.dof
        c[B_XMAT], c[B_XMAT_ROOT], c[B_XIPOS] = 9 * self.body, 9 * self.root, 3 * self.body
        c[B_SITE], c[B_ANCHOR] = 3 * self.site, 3 * self.jnt
        c[B_ACT0:B_ACT2 + 1] = self.act_adr
        return c

    @property
    def calls(self) -> int:
        return int(self.params[P_CALLS])

    @calls.setter
    def calls(self, n) -> None:
        if hasattr(self, "_own"):
            self.params[P_CALLS] = n

    def set_moment(self, moment_frd) -> None:
        """External disturbance moment (l, m, n) [N m] in FRD body axes, held until changed."""
        super().set_moment(moment_frd)
        if hasattr(self, "_own"):
            self.params[P_EXT:P_EXT + 3] = self.moment_frd

    def bind(self, data: mujoco.MjData) -> None:
        """Resolve ``data``'s addresses into a free table row (see the module docstring)."""
        if self.row is not None or self.case is not None:
            raise CallbackError("this compiled handler is already bound to a data")
        try:
            row = _owner.index(None)
        except ValueError:
            raise CallbackError(f"more than {ROWS} compiled winged-cone handlers bound at once") from None
        b, dof = self.body, self.dof
        addr = lambda a: int(a.ctypes.data)  # noqa: E731 - the address of a view into the mjData buffer
        for arr in (data.qvel, data.qfrc_passive, data.xmat, data.xipos, data.site_xpos, data.xanchor, data.act):
            if not arr.flags.c_contiguous or arr.dtype != np.float64:
                raise CallbackError("unexpected MjData array layout")
        ints = np.zeros(NI, dtype=np.int64)
        ints[I_MODEL], ints[I_DATA] = self.model_address, data._address
        ints[I_QVEL], ints[I_QFRC] = addr(data.qvel[dof:]), addr(data.qfrc_passive[dof:])
        ints[I_XMAT], ints[I_XMAT_ROOT] = addr(data.xmat[b]), addr(data.xmat[self.root])
        ints[I_XIPOS], ints[I_SITE], ints[I_ANCHOR] = addr(data.xipos[b]), addr(data.site_xpos[self.site]), \
            addr(data.xanchor[self.jnt])
        ints[I_ACT0], ints[I_ACT1], ints[I_ACT2] = (addr(data.act[a:]) for a in self.act_adr)
        ints[I_TIME] = _time_address(data)
        _PAR[row] = self._own
        _owner[row] = self
        self.row, self.data = row, data
        _INT[row] = ints   # last: the row goes live only once complete

    def unbind(self) -> None:
        if self.row is None:
            return
        row = self.row
        _INT[row] = 0      # first: dead before its parameters go
        self._own = _PAR[row].copy()
        _PAR[row] = 0.0
        _owner[row] = None
        self.row, self.data = None, None

    @contextlib.contextmanager
    def session(self, model: mujoco.MjModel, data: mujoco.MjData):
        """Bound to ``data`` and installed for ``model`` for the ``with`` body; unbound and removed on exit,
        also when it raises."""
        if model._address != self.model_address:
            raise CallbackError("this handler was built for another model")
        self.bind(data)
        try:
            install(model, self)
            try:
                yield self
            finally:
                remove(model, self)
        finally:
            self.unbind()

    @property
    def _jit(self) -> dict:
        """The compiled functions, built (loaded from numba's cache) when a handler first steps: a handler that
        is only built (a sweep's parent sizing its batches, a scenario's validation) loads none of them."""
        return _build()

    @property
    def c_callback(self):
        """The ctypes function of the compiled ``mjcb_passive`` (all bound rows)."""
        return self._jit["c_callback"]

    def __call__(self, m, d) -> None:
        """Apply this handler's row (the Python dispatcher's path); ``d`` must be the bound data."""
        if self.row is None or d._address != _INT[self.row, I_DATA]:
            raise CallbackError("compiled winged-cone handler called with a data it is not bound to")
        self._jit["apply_row"](_INT[self.row], _PAR[self.row])
