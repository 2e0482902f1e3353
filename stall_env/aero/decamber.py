"""Post-stall correction: one-variable decambering (compiled; one aircraft per call).

Each strip j carries a decambering delta_j [rad] that lowers its effective incidence
(Mukherjee & Gopalarathnam 2006; Sutton 2010 ch. 2; docs/physics.md sec. 3):

    cl_j(delta)    = cl_lin,j - (1/V_j) sum_k G_jk V_k delta_k            (Ghat = V^-1 G V)
    alpha_eff,j    = cl_j / a0 + alpha_0l,j + delta_j

and the decambering must make the strip sit on its section curve c_j. Two solvers:

``thesis`` (``DECAMBER_THESIS``): the scheme of the thesis, kept as the reference. Each
strip's trajectory line (its point's locus when delta_j alone changes, slope s_j = -G_jj /
(1 - G_jj / a0)) crosses c_j at the target; stall flags choose between several crossings and
persist (hysteresis); a run of unstalled strips with several crossings bounded by stalled
ones is stalled (contiguity rule); the Newton step uses the constant Jacobian -Ghat (G
factorised once) with under-relaxation. In practice it rarely reaches the tolerance, from a
cold start even in attached flow and along warm-started sweeps mostly not past stall
(docs/decambering_convergence.md counts it); past stall, on a negative section slope the
strip-local relation is ill-posed, because the spanwise modes of the decambering shorter
than about two chords are unstable (lifting-line theory: a sinusoidal loading of wavenumber
k has lift slope a0 / (1 + a0 c k / 4), below |c'| for short waves); its solution branches
fold densely and the iteration cycles.

``robust`` (``DECAMBER_ROBUST``, the default): the same equations with the section curve
evaluated at the *coherence-averaged* effective angle

    alphabar_j = sum_k W_jk alpha_eff,k      (Gaussian over the span, width ``sigma`` chords)
    delta_j    = alphabar_j - alpha_0l,j - c_j(alphabar_j) / a0

i.e. a strip's viscous lift deficit is set by the flow over about a chord of span around it
(separation is spanwise-coherent), while its own potential-flow response stays local. With
sigma -> 0 this is exactly the thesis' relation; with a linear section delta = 0 exactly.
The strip's point (alphabar_j, a0 (alphabar_j - alpha_0l,j - delta_j)) lies on its section
curve. The residual R = delta - (alphabar - alpha_0l - c(alphabar)/a0) is smooth; it is
solved by cheap Picard steps while they contract and otherwise by pseudo-transient
continuation (Kelley & Keyes 1998) of the relaxation d delta / d tau = -R, whose stable
equilibria are the physical branches: (I / dtau + J) step = -R with the exact Jacobian
J = I - diag(1 - c' / a0) W (I - Ghat / a0) and dtau grown as the residual falls (Newton in
the limit). Warm starts carry the branch (stall hysteresis); stall flags are derived from
alphabar, so a converged pattern cannot alternate on the scale of single strips.

Neither solver returns NaN: iterations are capped, the convergence and the residual are
reported, and on failure the best iterate found is kept.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from .kinematics import TWO_PI, mode_amplitudes
from .loads import FAST, strip_circulation, strip_lift_coefficient
from .sections import line_intersections, section_cl_slope

DECAMBER_OFF = 0
DECAMBER_ROBUST = 1
DECAMBER_THESIS = 2

#: diagnostics of one evaluation (a record per aircraft): iterations, whether the residual
#: fell below TOLERANCE, the final residual [cl], the stalled fraction of all strips, the
#: Newton-type steps taken and the Jacobian factorisations they needed
AERO_DIAG_DTYPE = np.dtype([("iterations", np.float64), ("converged", np.bool_),
                            ("max_residual", np.float64), ("stalled_fraction", np.float64),
                            ("newton_steps", np.float64), ("factorisations", np.float64)])

#: solver settings: a solution counts as converged below TOLERANCE (section-curve residual in
#: cl); the robust solver iterates on to SMOOTH_TOLERANCE, so that the loads are a smooth
#: function of the flight state at the level RK4 needs; iteration caps
TOLERANCE = 1e-4
SMOOTH_TOLERANCE = 1e-7
MAX_ITERATIONS = 60
THESIS_MAX_ITERATIONS = 200
THESIS_RELAXATION = 0.1
COHERENCE_SIGMA_CHORDS = 0.75
INITIAL_INV_DTAU = 0.1
#: a step with a kept (older) Jacobian factorisation is accepted if it shrinks the residual
#: norm by at least this factor; otherwise the Jacobian is factorised afresh
CHORD_CONTRACTION = 0.25
CHORD_REFRESH_INV_DTAU = 0.1
_MAX_CROSSINGS = 16


class Decambering(NamedTuple):
    """Geometry-fixed data of the decambering solvers (N strips).

    ``influence`` G (N, N) [1/rad]; ``averaging`` W (N, N), rows summing to 1, non-zero on
    ``band_lo[j] <= k < band_hi[j]``; ``lu``, ``pivots`` LU factors of G (scipy layout);
    ``own_slope`` (N,) the thesis' trajectory-line slopes [1/rad]; ``run_start`` (N,) True at
    the first strip of each surface; ``a0`` potential-flow lift slope [1/rad];
    ``reuse_factorisation``: the robust solver keeps its Newton factorisation in the aero
    state across iterations, evaluations and RK4 stages (chord Newton), refactorising only
    when a step contracts poorly (False: a fresh factorisation per Newton step).
    """

    influence: np.ndarray
    averaging: np.ndarray
    band_lo: np.ndarray
    band_hi: np.ndarray
    lu: np.ndarray
    pivots: np.ndarray
    own_slope: np.ndarray
    run_start: np.ndarray
    a0: float
    reuse_factorisation: bool


class AeroState(NamedTuple):
    """Post-stall state of one aircraft (N strips; a leading batch axis B for many).

    ``decamber_rad`` (N,) the decambering delta_j; ``stalled`` (N,) stall flags;
    ``strip_angle_rad`` (N,) the local strip angles of the last evaluation (to unwrap
    through +-180 deg);
    ``newton_lu`` (N, N) and ``newton_pivots`` (N,) the robust solver's kept Jacobian
    factorisation, valid where ``newton_ready`` (1,) is True; ``lagged_decamber_rad`` (N,)
    the decambering that the unsteady separation lag lets the loads see (the simulator
    integrates it; valid where ``lag_ready`` (1,) is True, else it starts at the static
    solution). All of it is read as the warm start and overwritten; all zero/False is a cold
    start.
    """

    decamber_rad: np.ndarray
    stalled: np.ndarray
    strip_angle_rad: np.ndarray
    newton_lu: np.ndarray
    newton_pivots: np.ndarray
    newton_ready: np.ndarray
    lagged_decamber_rad: np.ndarray
    lag_ready: np.ndarray


def aero_state(n_strips: int, batch: int | None = None) -> AeroState:
    """A cold post-stall state for one aircraft (``batch`` None) or ``batch`` aircraft."""
    lead = () if batch is None else (batch,)
    return AeroState(np.zeros(lead + (n_strips,)), np.zeros(lead + (n_strips,), np.bool_),
                     np.zeros(lead + (n_strips,)), np.zeros(lead + (n_strips, n_strips)),
                     np.zeros(lead + (n_strips,), np.int64), np.zeros(lead + (1,), np.bool_),
                     np.zeros(lead + (n_strips,)), np.zeros(lead + (1,), np.bool_))


@njit(cache=True, error_model="numpy")
def aero_state_row(s, i):
    """Aircraft ``i``'s post-stall state (views into the batch arrays)."""
    return AeroState(s.decamber_rad[i], s.stalled[i], s.strip_angle_rad[i], s.newton_lu[i],
                     s.newton_pivots[i], s.newton_ready[i], s.lagged_decamber_rad[i],
                     s.lag_ready[i])


@njit(cache=True, error_model="numpy")
def clear_aero_state(s):
    """Cold start: forget the decambering, flags, angles and the kept factorisation."""
    for j in range(s.decamber_rad.shape[0]):
        s.decamber_rad[j] = 0.0
        s.stalled[j] = False
        s.strip_angle_rad[j] = 0.0
        s.lagged_decamber_rad[j] = 0.0
    s.newton_ready[0] = False
    s.lag_ready[0] = False


class SolverWork(NamedTuple):
    """Scratch vectors (N,) and matrices (N, N) of the solvers (allocated once, reused);
    ``saved`` (6, N) keeps what the residual wrote before a trial step, so that undoing the
    step restores it instead of computing it again."""

    u: np.ndarray
    cl: np.ndarray
    alpha_e: np.ndarray
    alpha_bar: np.ndarray
    slope: np.ndarray
    resid: np.ndarray
    step: np.ndarray
    best: np.ndarray
    trial: np.ndarray
    cl_lin: np.ndarray
    zero: np.ndarray
    target: np.ndarray
    multi: np.ndarray
    crossings: np.ndarray
    jac: np.ndarray
    coupling: np.ndarray
    saved: np.ndarray


def trajectory_slopes(influence: np.ndarray, a0: float) -> np.ndarray:
    """Slope d cl_j / d alpha_eff,j when delta_j alone changes (thesis eq. 2.22)."""
    g = np.diag(influence)
    return -g / (1.0 - g / a0)


def coherence_weights(span_position_m: np.ndarray, surface: np.ndarray, chord_m: np.ndarray,
                      width_m: np.ndarray, sigma_chords: float) -> np.ndarray:
    """Gaussian spanwise averaging W (N, N): width ``sigma_chords`` local chords, strip-width
    weighted, truncated at 3 sigma, within each surface; identity for sigma = 0."""
    n = span_position_m.size
    if sigma_chords <= 0.0:
        return np.eye(n)
    dist = np.abs(span_position_m[:, None] - span_position_m[None, :])
    sigma = sigma_chords * chord_m[:, None]
    w = width_m[None, :] * np.exp(-0.5 * (dist / sigma) ** 2)
    w = np.where((surface[:, None] == surface[None, :]) & (dist <= 3.0 * sigma), w, 0.0)
    return w / w.sum(axis=1, keepdims=True)


def band_limits(averaging: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """First and one-past-last non-zero column of every row of W."""
    nz = averaging != 0.0
    lo = np.argmax(nz, axis=1)
    hi = averaging.shape[1] - np.argmax(nz[:, ::-1], axis=1)
    return lo.astype(np.int64), hi.astype(np.int64)


def solver_workspace(n_strips: int, batch: int | None = None) -> SolverWork:
    """Scratch arrays for :func:`decamber_solve` (one aircraft, or ``batch`` of them)."""
    lead = () if batch is None else (batch,)
    vec = [np.zeros(lead + (n_strips,)) for _ in range(13)]
    return SolverWork(*vec, np.zeros(lead + (_MAX_CROSSINGS,)),
                      np.zeros(lead + (n_strips, n_strips)),
                      np.zeros(lead + (n_strips, n_strips)), np.zeros(lead + (6, n_strips)))


@njit(cache=True, error_model="numpy")
def solver_work_row(w, i):
    """Aircraft ``i``'s scratch arrays (views)."""
    return SolverWork(w.u[i], w.cl[i], w.alpha_e[i], w.alpha_bar[i], w.slope[i], w.resid[i],
                      w.step[i], w.best[i], w.trial[i], w.cl_lin[i], w.zero[i], w.target[i],
                      w.multi[i], w.crossings[i], w.jac[i], w.coupling[i], w.saved[i])


# ----------------------------------------------------------------------------------------
# Dense linear algebra (small systems, no allocation)


@njit(cache=True, fastmath=FAST, error_model="numpy")
def lu_solve_inplace(lu, piv, b):
    """Solve (P L U) y = b in place (LAPACK getrf / scipy.linalg.lu_factor layout)."""
    n = b.shape[0]
    for i in range(n):
        p = piv[i]
        if p != i:
            t = b[i]
            b[i] = b[p]
            b[p] = t
    for i in range(n):
        acc = b[i]
        for k in range(i):
            acc -= lu[i, k] * b[k]
        b[i] = acc
    for i in range(n - 1, -1, -1):
        acc = b[i]
        for k in range(i + 1, n):
            acc -= lu[i, k] * b[k]
        b[i] = acc / lu[i, i]


@njit(cache=True, fastmath=FAST, error_model="numpy")
def lu_factor_inplace(a, piv):
    """LU factorisation with partial pivoting, in place (getrf layout). False if singular."""
    n = a.shape[0]
    for k in range(n):
        p = k
        big = abs(a[k, k])
        for i in range(k + 1, n):
            if abs(a[i, k]) > big:
                big = abs(a[i, k])
                p = i
        if not big > 1e-300:
            return False
        piv[k] = p
        if p != k:
            for c in range(n):
                t = a[k, c]
                a[k, c] = a[p, c]
                a[p, c] = t
        inv = 1.0 / a[k, k]
        for i in range(k + 1, n):
            f = a[i, k] * inv
            a[i, k] = f
            if f != 0.0:
                for c in range(k + 1, n):
                    a[i, c] -= f * a[k, c]
    return True


@njit(cache=True, fastmath=FAST, error_model="numpy")
def _lift(g, speed, cl_lin, decamber, u, cl):
    """cl = cl_lin - V^-1 G (V delta)."""
    n = cl.shape[0]
    for k in range(n):
        u[k] = speed[k] * decamber[k]
    for j in range(n):
        acc = 0.0
        for k in range(n):
            acc += g[j, k] * u[k]
        vj = speed[j] if speed[j] > 1e-9 else 1e-9
        cl[j] = cl_lin[j] - acc / vj


@njit(cache=True, error_model="numpy")
def _norm(v):
    acc = 0.0
    for x in v:
        acc += x * x
    return math.sqrt(acc)


# ----------------------------------------------------------------------------------------
# Shared set-up


@njit(cache=True, error_model="numpy")
def _linear_lift(arr, ws, deflection_rad, omega, work):
    """Strip cl without decambering into ``work.cl_lin``; True if every section is linear."""
    n = arr.chord.shape[0]
    for j in range(n):
        work.zero[j] = 0.0
    mode_amplitudes(ws.speed, ws.theta, work.zero, ws.v_hinge, arr.control_weight,
                    deflection_rad, omega, ws.x)
    strip_circulation(arr.circulation, ws.x, n, ws.gamma)
    strip_lift_coefficient(ws.gamma, ws.speed, arr.chord, work.cl_lin)
    for j in range(n):
        if not arr.sections.is_linear[arr.section[j]]:
            return False
    return True


@njit(cache=True, error_model="numpy")
def unwrap_decambering(dec, theta, theta_prev, decamber, cold, lagged, lag_stage):
    """Keep theta_j - delta_j continuous when the local angle wraps through +-180 deg.

    Warm: shift delta_j by 2 pi where theta_j jumped by more than pi since ``theta_prev``.
    Cold: unwrap along each surface so that neighbouring strips agree (the averaging of
    effective angles needs one branch of the angle per surface). The lagged decambering and
    its stage value get the same shifts.
    """
    n = theta.shape[0]
    for j in range(n):
        if cold:
            ref = theta[j - 1] - decamber[j - 1] if j > 0 and not dec.run_start[j] else theta[j]
            target = theta[j] - ref
        else:
            target = theta[j] - theta_prev[j]
        shift = 0.0
        if target > math.pi:
            shift = TWO_PI * math.floor((target + math.pi) / TWO_PI)
        elif target < -math.pi:
            shift = -TWO_PI * math.floor((-target + math.pi) / TWO_PI)
        decamber[j] += shift
        lagged[j] += shift
        lag_stage[j] += shift
        theta_prev[j] = theta[j]


@njit(cache=True, error_model="numpy")
def _finish(arr, ws, deflection_rad, omega, decamber):
    """Mode amplitudes, circulation and strip cl at the solved decambering."""
    n = arr.chord.shape[0]
    mode_amplitudes(ws.speed, ws.theta, decamber, ws.v_hinge, arr.control_weight,
                    deflection_rad, omega, ws.x)
    strip_circulation(arr.circulation, ws.x, n, ws.gamma)
    strip_lift_coefficient(ws.gamma, ws.speed, arr.chord, ws.cl)


@njit(cache=True, error_model="numpy")
def _attached(sp, isec, alpha_rad):
    """True if alpha (any branch of the angle) lies on the attached branch of section isec."""
    lo = sp.alpha_cl_min_rad[isec]
    hi = sp.alpha_cl_max_rad[isec]
    mid = 0.5 * (lo + hi)
    a = alpha_rad - TWO_PI * math.floor((alpha_rad - mid) / TWO_PI + 0.5)
    return lo <= a <= hi


# ----------------------------------------------------------------------------------------
# The robust solver


@njit(cache=True, fastmath=FAST, error_model="numpy")
def average_angles(dec, values, out):
    """out = W values: the coherence average over the span."""
    _average(dec, values, out)


@njit(cache=True, fastmath=FAST, error_model="numpy")
def _average(dec, values, out):
    for j in range(values.shape[0]):
        acc = 0.0
        for k in range(dec.band_lo[j], dec.band_hi[j]):
            acc += dec.averaging[j, k] * values[k]
        out[j] = acc


@njit(cache=True, error_model="numpy")
def _robust_residual(arr, speed, decamber, w):
    """R = delta - (alphabar - alpha0 - c(alphabar)/a0) into ``w.resid`` (section slopes
    into ``w.slope``); returns max |a0 R| (cl units)."""
    dec, sp = arr.decambering, arr.sections
    n = decamber.shape[0]
    a0 = dec.a0
    _lift(dec.influence, speed, w.cl_lin, decamber, w.u, w.cl)
    for j in range(n):
        w.alpha_e[j] = w.cl[j] / a0 + arr.alpha0[j] + decamber[j]
    _average(dec, w.alpha_e, w.alpha_bar)
    worst = 0.0
    for j in range(n):
        c, dc = section_cl_slope(sp.alpha_rad, sp.n_knots, sp.cl_coef, arr.section[j],
                                 w.alpha_bar[j])
        w.slope[j] = dc
        w.resid[j] = decamber[j] - (w.alpha_bar[j] - arr.alpha0[j] - c / a0)
        if speed[j] <= 1e-9:
            w.resid[j] = 0.0
        worst = max(worst, abs(a0 * w.resid[j]))
    return worst


@njit(cache=True, fastmath=FAST, error_model="numpy")
def _robust_coupling(dec, speed, coupling):
    """M = W (I - Ghat/a0), fixed within one evaluation (the strip speeds do not change);
    the Jacobian is then I - diag(1 - c'/a0) M."""
    n = speed.shape[0]
    a0 = dec.a0
    g = dec.influence
    for j in range(n):
        for k in range(n):
            coupling[j, k] = 0.0
        for m in range(dec.band_lo[j], dec.band_hi[j]):
            w = dec.averaging[j, m]
            if w == 0.0:
                continue
            vm = speed[m] if speed[m] > 1e-9 else 1e-9
            scale = w / (a0 * vm)
            for k in range(n):
                coupling[j, k] -= scale * g[m, k] * speed[k]
            coupling[j, m] += w


@njit(cache=True, fastmath=FAST, error_model="numpy")
def _robust_jacobian(coupling, slope, a0, inv_dtau, jac):
    """I / dtau + I - diag(1 - c'/a0) W (I - Ghat/a0)."""
    n = slope.shape[0]
    for j in range(n):
        f = 1.0 - slope[j] / a0
        for k in range(n):
            jac[j, k] = -f * coupling[j, k]
        jac[j, j] += 1.0 + inv_dtau


@njit(cache=True, error_model="numpy")
def _try_step(arr, speed, decamber, w):
    """Apply ``w.step``; returns (residual, norm) at the trial point (``w.trial`` and
    ``w.saved`` keep the previous iterate and its residual's arrays for :func:`_undo_step`)."""
    n = decamber.shape[0]
    saved = w.saved
    for j in range(n):
        saved[0, j] = w.u[j]
        saved[1, j] = w.cl[j]
        saved[2, j] = w.alpha_e[j]
        saved[3, j] = w.alpha_bar[j]
        saved[4, j] = w.slope[j]
        saved[5, j] = w.resid[j]
        w.trial[j] = decamber[j]
        decamber[j] += w.step[j]
    res_t = _robust_residual(arr, speed, decamber, w)
    return res_t, _norm(w.resid)


@njit(cache=True, error_model="numpy")
def _undo_step(decamber, w):
    """Back to the iterate before :func:`_try_step`, with its residual's arrays as they were
    (the same bits as computing them again; the caller keeps its residual)."""
    saved = w.saved
    for j in range(decamber.shape[0]):
        decamber[j] = w.trial[j]
        w.u[j] = saved[0, j]
        w.cl[j] = saved[1, j]
        w.alpha_e[j] = saved[2, j]
        w.alpha_bar[j] = saved[3, j]
        w.slope[j] = saved[4, j]
        w.resid[j] = saved[5, j]


@njit(cache=True, error_model="numpy")
def _robust_solve(arr, speed, state, w, diag):
    """Picard steps while they contract, then pseudo-transient continuation / Newton; with
    ``reuse_factorisation`` a kept Jacobian factorisation is tried first (chord Newton), and
    if that does not converge the solve is repeated from its best iterate with a fresh
    factorisation per step, so reuse never converges less often."""
    reuse = arr.decambering.reuse_factorisation
    if not reuse:
        state.newton_ready[0] = False
    res, it, newton, factorisations = _robust_iterate(arr, speed, state, w, reuse)
    if reuse and res >= TOLERANCE:
        state.newton_ready[0] = False
        res, it2, newton2, fact2 = _robust_iterate(arr, speed, state, w, False)
        it += it2
        newton += newton2
        factorisations += fact2
    diag.iterations = it
    diag.converged = res < TOLERANCE
    diag.max_residual = res
    diag.newton_steps = newton
    diag.factorisations = factorisations


@njit(cache=True, error_model="numpy")
def _robust_iterate(arr, speed, state, w, reuse):
    """The iteration of :func:`_robust_solve`; returns (residual, iterations, Newton-type
    steps, factorisations) and leaves the best iterate in ``state.decamber_rad``."""
    dec = arr.decambering
    decamber = state.decamber_rad
    n = decamber.shape[0]
    res = _robust_residual(arr, speed, decamber, w)
    best_res = res
    for j in range(n):
        w.best[j] = decamber[j]
    norm = _norm(w.resid)
    inv_dtau = INITIAL_INV_DTAU
    picard = True
    coupling_ready = False
    newton = 0
    factorisations = 0
    it = 0
    while it < MAX_ITERATIONS and res >= SMOOTH_TOLERANCE:
        it += 1
        accepted = False
        if picard:  # delta <- delta - R, kept while it contracts well (attached flow)
            for j in range(n):
                w.step[j] = -w.resid[j]
            res_t, norm_t = _try_step(arr, speed, decamber, w)
            if norm_t < 0.3 * norm:
                accepted = True
                res, norm = res_t, norm_t
            else:
                picard = False
                _undo_step(decamber, w)
        if not accepted and state.newton_ready[0]:  # the kept factorisation (chord step)
            newton += 1
            for j in range(n):
                w.step[j] = -w.resid[j]
            lu_solve_inplace(state.newton_lu, state.newton_pivots, w.step)
            res_t, norm_t = _try_step(arr, speed, decamber, w)
            if norm_t < CHORD_CONTRACTION * norm:
                accepted = True
                res, norm = res_t, norm_t
            else:
                _undo_step(decamber, w)
                state.newton_ready[0] = False
                if factorisations == 0:  # kept from a nearby solution: refresh it as Newton's
                    inv_dtau = CHORD_REFRESH_INV_DTAU * inv_dtau
        if not accepted:  # pseudo-transient continuation / Newton, freshly factorised
            if not coupling_ready:
                _robust_coupling(dec, speed, w.coupling)
                coupling_ready = True
            newton += 1
            factorisations += 1
            _robust_jacobian(w.coupling, w.slope, dec.a0, inv_dtau, state.newton_lu)
            if not lu_factor_inplace(state.newton_lu, state.newton_pivots):
                state.newton_ready[0] = False
                inv_dtau = max(4.0 * inv_dtau, 1.0)
                continue
            state.newton_ready[0] = reuse
            for j in range(n):
                w.step[j] = -w.resid[j]
            lu_solve_inplace(state.newton_lu, state.newton_pivots, w.step)
            res_t, norm_t = _try_step(arr, speed, decamber, w)
            if not norm_t < 4.0 * norm:  # reject: shorter pseudo-time step
                _undo_step(decamber, w)
                state.newton_ready[0] = False
                inv_dtau = max(4.0 * inv_dtau, 1.0)
                continue
            ratio = norm / norm_t if norm_t > 0.0 else 10.0
            inv_dtau = inv_dtau / min(10.0, max(0.25, ratio))
            if inv_dtau < 1e-8:
                inv_dtau = 0.0
            res, norm = res_t, norm_t
        if res < best_res:
            best_res = res
            for j in range(n):
                w.best[j] = decamber[j]
    if res > best_res:
        for j in range(n):
            decamber[j] = w.best[j]
        res = _robust_residual(arr, speed, decamber, w)
    return res, it, newton, factorisations


# ----------------------------------------------------------------------------------------
# The thesis' solver (reference)


@njit(cache=True, error_model="numpy")
def _thesis_target(sp, isec, alpha_e, cl_e, slope, stalled, j, crossings):
    """The thesis' target: one crossing sets the flag; several are chosen by the flag.
    Returns (target cl, number of crossings)."""
    count = line_intersections(sp.alpha_rad, sp.n_knots, sp.cl_coef, isec, alpha_e, cl_e,
                               slope, crossings)
    if count == 0:
        c, _ = section_cl_slope(sp.alpha_rad, sp.n_knots, sp.cl_coef, isec, alpha_e)
        return c, 0
    if count == 1:
        stalled[j] = not _attached(sp, isec, crossings[0])
        c, _ = section_cl_slope(sp.alpha_rad, sp.n_knots, sp.cl_coef, isec, crossings[0])
        return c, 1
    best = -1
    best_dist = math.inf
    for i in range(count):  # first attached crossing if unstalled, else the nearest post-stall
        att = _attached(sp, isec, crossings[i])
        if not stalled[j] and att:
            best = i
            break
        if stalled[j] and not att and abs(crossings[i] - alpha_e) < best_dist:
            best_dist = abs(crossings[i] - alpha_e)
            best = i
    if best < 0:
        best = 0
        stalled[j] = not _attached(sp, isec, crossings[0])
    c, _ = section_cl_slope(sp.alpha_rad, sp.n_knots, sp.cl_coef, isec, crossings[best])
    return c, count


@njit(cache=True, error_model="numpy")
def _thesis_solve(arr, speed, state, w, diag):
    dec, sp = arr.decambering, arr.sections
    decamber, stalled = state.decamber_rad, state.stalled
    n = decamber.shape[0]
    a0 = dec.a0
    it = 0
    res = math.inf
    for it in range(THESIS_MAX_ITERATIONS + 1):
        _lift(dec.influence, speed, w.cl_lin, decamber, w.u, w.cl)
        res = 0.0
        for j in range(n):
            alpha_e = w.cl[j] / a0 + arr.alpha0[j] + decamber[j]
            w.target[j], count = _thesis_target(sp, arr.section[j], alpha_e, w.cl[j],
                                                dec.own_slope[j], stalled, j, w.crossings)
            w.multi[j] = 1.0 if count > 1 else 0.0
            c, _ = section_cl_slope(sp.alpha_rad, sp.n_knots, sp.cl_coef, arr.section[j],
                                    alpha_e)
            if speed[j] > 1e-9:
                res = max(res, abs(w.cl[j] - c))
        _contiguity_rule(dec, stalled, w.multi)
        if res < TOLERANCE or it == THESIS_MAX_ITERATIONS:
            break
        for j in range(n):
            w.step[j] = speed[j] * (w.cl[j] - w.target[j])
        lu_solve_inplace(dec.lu, dec.pivots, w.step)
        for j in range(n):
            vj = speed[j] if speed[j] > 1e-9 else 1e-9
            decamber[j] += THESIS_RELAXATION * w.step[j] / vj
    diag.iterations = it
    diag.converged = res < TOLERANCE
    diag.max_residual = res
    diag.newton_steps = it
    diag.factorisations = 0


@njit(cache=True, error_model="numpy")
def _contiguity_rule(dec, stalled, multi):
    """A run of unstalled strips, all with several crossings, bounded by stalled strips on
    both sides (same surface) is switched to stalled (thesis sec. 2.2.3)."""
    n = stalled.shape[0]
    j = 1
    while j < n:
        if stalled[j] or dec.run_start[j] or not stalled[j - 1] or multi[j] == 0.0:
            j += 1
            continue
        k = j
        while k + 1 < n and not stalled[k + 1] and not dec.run_start[k + 1] and multi[k + 1]:
            k += 1
        if k + 1 < n and stalled[k + 1] and not dec.run_start[k + 1]:
            for i in range(j, k + 1):
                stalled[i] = True
        j = k + 1


# ----------------------------------------------------------------------------------------
# Entry point


@njit(cache=True, error_model="numpy")
def _reset_diag(diag):
    diag.iterations = 0.0
    diag.converged = False
    diag.max_residual = 0.0
    diag.stalled_fraction = 0.0
    diag.newton_steps = 0.0
    diag.factorisations = 0.0


@njit(cache=True, error_model="numpy")
def decamber_solve(arr, method, ws, deflection_rad, omega, state, diag):
    """Solve for the decambering of one aircraft; leave ``ws.x``, ``ws.gamma``, ``ws.cl`` at
    the solution and the angle at which each section is read in ``ws.alpha_eff`` (alphabar
    for the robust solver, alpha_eff for the thesis').

    ``arr`` the model's :class:`~stall_env.aero.model.AeroArrays`; ``ws`` its workspace with
    the local flow filled in (``speed``, ``theta``, ``v_hinge``) and the solver scratch
    ``ws.solver`` (:class:`SolverWork`); ``state`` (:class:`AeroState`) the warm start,
    overwritten; ``method`` ``DECAMBER_ROBUST`` or ``DECAMBER_THESIS``; ``diag`` a record of
    ``AERO_DIAG_DTYPE``.
    """
    dec = arr.decambering
    w = ws.solver
    decamber = state.decamber_rad
    n = arr.chord.shape[0]
    _reset_diag(diag)
    cold = True
    for j in range(n):
        if decamber[j] != 0.0 or state.stalled[j] or state.strip_angle_rad[j] != 0.0:
            cold = False
            break
    unwrap_decambering(dec, ws.theta, state.strip_angle_rad, decamber, cold,
                       state.lagged_decamber_rad, ws.lag_stage)
    if _linear_lift(arr, ws, deflection_rad, omega, w):
        for j in range(n):
            decamber[j] = 0.0
            state.stalled[j] = False
            ws.cl[j] = w.cl_lin[j]
            ws.alpha_eff[j] = ws.cl[j] / dec.a0 + arr.alpha0[j]
        diag.converged = True
        return
    if method == DECAMBER_THESIS:
        _thesis_solve(arr, ws.speed, state, w, diag)
        _lift(dec.influence, ws.speed, w.cl_lin, decamber, w.u, ws.cl)
        for j in range(n):
            ws.alpha_eff[j] = ws.cl[j] / dec.a0 + arr.alpha0[j] + decamber[j]
    else:
        _robust_solve(arr, ws.speed, state, w, diag)
        for j in range(n):
            ws.alpha_eff[j] = w.alpha_bar[j]
            state.stalled[j] = not _attached(arr.sections, arr.section[j], ws.alpha_eff[j])
    _finish(arr, ws, deflection_rad, omega, decamber)
    n_stalled = 0
    for j in range(n):
        if state.stalled[j]:
            n_stalled += 1
    diag.stalled_fraction = n_stalled / n
