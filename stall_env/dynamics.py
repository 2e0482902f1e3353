"""Flight simulation: 6-DOF rigid body + strip aerodynamics + thrust, fixed-step RK4.

The state of one aircraft is the 13-element rigid-body state of :mod:`stall_env.rigid_body`
(NED position, body velocity of the CG relative to the earth, quaternion, body rates) plus the
engine thrust [N] at index ``THRUST_N``. Every RK4 stage evaluates the aerodynamics from the
exact local flow (air-relative velocity: earth velocity minus the steady wind and the gust
velocity; rates minus the gust rates), warm-starting the post-stall solution from the
previous stage, so the stall branch and its hysteresis are carried through the integration.

The hot path is compiled and batch-first and takes named records: :class:`Physics` (the
aircraft's arrays and solver choices), :class:`BatchParams` (per-aircraft mass properties and
scale factors), :class:`StepInputs` (deflections or actuator commands, throttle, wind, gusts),
:class:`~stall_env.aero.decamber.AeroState` (per-aircraft post-stall state),
:class:`StepWork` (scratch) and :class:`StepOutputs` (loads and named diagnostics).
:func:`step_batch` advances B aircraft by one agent step of ``n_substeps`` RK4 steps each; a
single aircraft is B = 1. It releases the GIL, and :class:`Simulator` splits a large batch
into contiguous ranges stepped by a pool of threads; each aircraft's arithmetic is the same
whatever range it falls in, so the results are bit-identical whatever the thread count.
"""

from __future__ import annotations

import math
import os
from typing import NamedTuple

import numpy as np
from numba import njit

from .actuators import actuator_path_kernel
from .aero.decamber import (
    DECAMBER_OFF,
    DECAMBER_THESIS,
    SMOOTH_TOLERANCE,
    aero_state_row,
    clear_aero_state,
)
from .aero.model import (
    DECAMBERING_METHODS,
    AeroArrays,
    aero_kernel,
    aero_model,
    make_aero_state,
    make_diagnostics,
    make_workspace,
    workspace_row,
)
from .aircraft import Aircraft
from .atmosphere import isa_kernel
from .constants import STANDARD_GRAVITY_MPS2
from .first_run import announce_compile
from .propulsion import (
    THRUST_CONSTANT,
    THRUST_ENGINE,
    PropulsionArrays,
    add_thrust,
    propulsion_arrays,
    thrust_rate_n_s,
)
from .rigid_body import STATE_SIZE, rigid_body_derivative_at, rotate_ned_to_body_kernel

#: index of the thrust [N] in the simulation state, and the simulation state size
THRUST_N = STATE_SIZE
SIM_STATE_SIZE = STATE_SIZE + 1
GRAVITY_MPS2 = STANDARD_GRAVITY_MPS2

#: diagnostics of one agent step (a record per aircraft): decambering iterations summed over
#: the RK4 stages and their maximum, stages whose post-stall solution did not converge, the
#: largest residual [cl], Jacobian factorisations, whether the state became non-finite
#: (the step is then undone), and the aero evaluations made (the first stage reuses the
#: last step's final evaluation when nothing it reads has changed: :class:`FinalStage`)
STEP_DIAG_DTYPE = np.dtype([("aero_iterations", np.float64),
                            ("aero_max_iterations", np.float64),
                            ("aero_unconverged_stages", np.float64),
                            ("aero_max_residual", np.float64),
                            ("aero_factorisations", np.float64),
                            ("nonfinite", np.bool_),
                            ("aero_evaluations", np.float64)])

THRUST_MODES = {"engine": THRUST_ENGINE, "constant": THRUST_CONSTANT}

#: batches at least this large are split over the simulator's threads
PARALLEL_MIN_BATCH = 4


#: the keys of a post-stall state dict (place, set_post_stall_state, trim results)
POST_STALL_STATE_KEYS = ("decamber_rad", "stalled", "strip_angle_rad")


class Physics(NamedTuple):
    """What the compiled step reads of the aircraft, fixed for a simulator: the aero model's
    arrays, the engine, and the solver choices (``post_stall_mode`` a ``DECAMBER_*`` code,
    ``thrust_mode`` a ``THRUST_*`` code)."""

    aero: AeroArrays
    prop: PropulsionArrays
    post_stall_mode: int
    thrust_mode: int


class BatchParams(NamedTuple):
    """Per-aircraft physical parameters (leading axis B), for domain randomisation.

    ``mass_kg`` (B,); ``inertia_kg_m2`` (B, 3, 3) tensor about the CG, body axes;
    ``cg_offset_m`` (B, 3) CG relative to the basis reference point (body axes);
    ``force_scale``, ``moment_scale`` (B, 3) multipliers on the aerodynamic force and moment;
    ``thrust_scale`` (B,) multiplier on the available thrust.

    Moving parts (a pivoting wing): ``inertia_dot_kg_m2_s`` (B, 3, 3) and ``cg_velocity_m_s``
    (B, 3) are the body-axis rates of the inertia tensor and of the CG offset, and
    ``h_rel_kg_m2_s`` / ``h_rel_dot_nm`` (B, 3) the angular momentum of the parts' motion
    relative to the body and its rate. Within a step they vary linearly in time; each step
    advances the inertia, the CG offset and ``h_rel`` by their rates (zero: a rigid aircraft).
    The CG's own motion enters the local flow and the moment arms; its effect on the
    translational equation (the momentum of the moving mass relative to the body) is
    neglected, as in docs/dynamics.md sec. 4.5.

    Actuators (used by :meth:`Simulator.step_actuated`): ``actuator_time_constant_s`` and
    ``actuator_rate_limit_rad_s`` (B, C) per control, ``surface_limit_rad`` (B, C) the
    deflection limits (commands are clipped to them).
    """

    mass_kg: np.ndarray
    inertia_kg_m2: np.ndarray
    cg_offset_m: np.ndarray
    force_scale: np.ndarray
    moment_scale: np.ndarray
    thrust_scale: np.ndarray
    inertia_dot_kg_m2_s: np.ndarray
    cg_velocity_m_s: np.ndarray
    h_rel_kg_m2_s: np.ndarray
    h_rel_dot_nm: np.ndarray
    actuator_time_constant_s: np.ndarray
    actuator_rate_limit_rad_s: np.ndarray
    surface_limit_rad: np.ndarray


#: actuator defaults for a simulator built without them: a fast lag, no practical rate limit
DEFAULT_ACTUATOR_TIME_CONSTANT_S = 0.05
DEFAULT_ACTUATOR_RATE_LIMIT_RAD_S = math.radians(60.0)
DEFAULT_SURFACE_LIMIT_RAD = math.radians(30.0)


def nominal_params(aircraft: Aircraft, batch: int) -> BatchParams:
    """The aircraft's own mass properties for ``batch`` copies, unit scale factors, default
    actuators."""
    n_c = len(aircraft.control_names)
    return BatchParams(
        mass_kg=np.full(batch, aircraft.mass.mass_kg),
        inertia_kg_m2=np.repeat(aircraft.mass.inertia_tensor_body[None], batch, axis=0),
        cg_offset_m=np.zeros((batch, 3)), force_scale=np.ones((batch, 3)),
        moment_scale=np.ones((batch, 3)), thrust_scale=np.ones(batch),
        inertia_dot_kg_m2_s=np.zeros((batch, 3, 3)), cg_velocity_m_s=np.zeros((batch, 3)),
        h_rel_kg_m2_s=np.zeros((batch, 3)), h_rel_dot_nm=np.zeros((batch, 3)),
        actuator_time_constant_s=np.full((batch, n_c), DEFAULT_ACTUATOR_TIME_CONSTANT_S),
        actuator_rate_limit_rad_s=np.full((batch, n_c), DEFAULT_ACTUATOR_RATE_LIMIT_RAD_S),
        surface_limit_rad=np.full((batch, n_c), DEFAULT_SURFACE_LIMIT_RAD))


class StepInputs(NamedTuple):
    """Inputs of one agent step (leading axis B), held over the step.

    ``deflection_rad`` (B, 3, C): the control deflections at the start, middle and end of a
    physics step (the RK4 stage times; equal rows hold them constant), used when
    ``actuated`` is False. With ``actuated`` True the surfaces follow ``command_rad`` (B, C)
    through the actuators (first-order lag with a rate limit, solved exactly at the stage
    times) from the positions in ``surface_rad`` (B, C), which the step advances.
    ``throttle`` (B,) in [0, 1]; ``wind_ned_mps`` (B, 3) [m/s]; ``gust_body`` (B, 6) body-axis
    gust velocity [m/s] and rates [rad/s].
    """

    deflection_rad: np.ndarray
    command_rad: np.ndarray
    surface_rad: np.ndarray
    throttle: np.ndarray
    wind_ned_mps: np.ndarray
    gust_body: np.ndarray
    actuated: bool


class FinalStage(NamedTuple):
    """The evaluation at the end of the last agent step, kept so that the next step's first
    RK4 stage (at the same state) need not repeat it (leading axis B).

    ``key`` (B, K) packs everything a stage evaluation reads but the throttle
    (:func:`_stage_key`: state, deflections, wind, gust, mass properties and the post-stall
    state it leaves). Its results stay where the final evaluation wrote them (the slope
    ``k1``, the stage diagnostics, the lag rates of the aero workspace: only evaluations of
    the aircraft write them); the next step takes them if its own key has the same bits and
    ``valid`` (B,) is set, with the thrust rate recomputed for the new throttle from the
    kept density and airspeed ``air`` (B, 2). The repeated evaluation would start from a
    post-stall solution whose residual is below ``SMOOTH_TOLERANCE``, take no iteration and
    give the same bits, so reuse changes no result. ``valid`` is cleared by every other
    evaluation and by code that changes an aircraft's aero arrays in place (a new wing sweep,
    :meth:`Simulator.use_physics`); ``candidate`` is scratch for the new key.
    """

    key: np.ndarray
    candidate: np.ndarray
    air: np.ndarray
    valid: np.ndarray


def final_stage_key_size(n_controls: int, n_strips: int) -> int:
    """Length of :func:`_stage_key`'s packing."""
    return SIM_STATE_SIZE + n_controls + 6 + 3 + 38 + 4 * n_strips + 1


class StepWork(NamedTuple):
    """Scratch of the compiled step (leading axis B): RK4 slopes ``k1``..``k4``, the stage
    state and the start-of-step ``backup`` (B, SIM_STATE_SIZE); air-relative vectors (B, 3);
    the actuator ``path_rad`` (B, 3, C); the aero workspace and per-stage aero diagnostics;
    the static decambering ``lag_target`` and inverse lag time constants ``lag_inv_tau``
    (B, 4, N) at the four stages, for the lagged decambering; the kept end-of-step
    evaluation ``final`` (:class:`FinalStage`)."""

    k1: np.ndarray
    k2: np.ndarray
    k3: np.ndarray
    k4: np.ndarray
    stage_state: np.ndarray
    backup: np.ndarray
    v_wind: np.ndarray
    v_ref: np.ndarray
    omega: np.ndarray
    cg: np.ndarray
    path_rad: np.ndarray
    aero: object
    stage_diag: np.ndarray
    lag_target: np.ndarray
    lag_inv_tau: np.ndarray
    final: FinalStage


class StepOutputs(NamedTuple):
    """Results of a step at its final state (leading axis B): ``force_n`` / ``moment_nm``
    (B, 3) total external force and moment about the CG (aero + thrust, body axes),
    ``specific_force_mps2`` (B, 3) what an accelerometer reads (load factor
    n = -specific_force_z / g), ``diag`` (B,) records of ``STEP_DIAG_DTYPE``."""

    force_n: np.ndarray
    moment_nm: np.ndarray
    specific_force_mps2: np.ndarray
    diag: np.ndarray


def make_step_work(model, batch: int) -> StepWork:
    n_c, n = len(model.control_names), model.n_strips
    z = [np.zeros((batch, SIM_STATE_SIZE)) for _ in range(6)]
    v = [np.zeros((batch, 3)) for _ in range(4)]
    k = final_stage_key_size(n_c, n)
    final = FinalStage(np.zeros((batch, k)), np.zeros((batch, k)), np.zeros((batch, 2)),
                       np.zeros(batch, np.bool_))
    return StepWork(*z, *v, np.zeros((batch, 3, n_c)), make_workspace(model, batch),
                    make_diagnostics(batch), np.zeros((batch, 4, n)), np.zeros((batch, 4, n)),
                    final)


def make_step_outputs(batch: int) -> StepOutputs:
    return StepOutputs(np.zeros((batch, 3)), np.zeros((batch, 3)), np.zeros((batch, 3)),
                       np.zeros(batch, dtype=STEP_DIAG_DTYPE))


@njit(cache=True, error_model="numpy")
def _stage(phys, x, params, a, s, deflection, inputs, state, work, out_dx, out_force,
           out_moment, diag):
    """State derivative of aircraft ``a`` at state ``x`` (aero, thrust, gravity), ``s``
    seconds into the current step (the mass properties move linearly within it); returns
    the density and airspeed the thrust rate used."""
    v_wind, v_ref, omega, cg = work.v_wind[a], work.v_ref[a], work.omega[a], work.cg[a]
    gust = inputs.gust_body[a]
    for i in range(3):
        cg[i] = params.cg_offset_m[a, i] + s * params.cg_velocity_m_s[a, i]
    rotate_ned_to_body_kernel(x[6:10], inputs.wind_ned_mps[a], v_wind)
    for i in range(3):
        omega[i] = x[10 + i] - gust[3 + i]
    for i in range(3):  # air-relative velocity of the CG, then of the reference point
        v_ref[i] = x[3 + i] - v_wind[i] - gust[i] - params.cg_velocity_m_s[a, i]
    wx, wy, wz = omega[0], omega[1], omega[2]
    v_ref[0] -= wy * cg[2] - wz * cg[1]
    v_ref[1] -= wz * cg[0] - wx * cg[2]
    v_ref[2] -= wx * cg[1] - wy * cg[0]
    _, _, rho, _ = isa_kernel(-x[2], 0.0)
    aero_kernel(phys.aero, phys.post_stall_mode, v_ref, omega, rho, deflection, cg, state,
                workspace_row(work.aero, a), out_force, out_moment, diag)
    for i in range(3):
        out_force[i] *= params.force_scale[a, i]
        out_moment[i] *= params.moment_scale[a, i]
    add_thrust(phys.prop, x[THRUST_N], cg, out_force, out_moment)
    rigid_body_derivative_at(x[:STATE_SIZE], out_force, out_moment, params.mass_kg[a],
                             params.inertia_kg_m2[a], params.inertia_dot_kg_m2_s[a],
                             params.h_rel_kg_m2_s[a], params.h_rel_dot_nm[a], s, GRAVITY_MPS2,
                             0.0, out_dx[:STATE_SIZE])
    airspeed = math.sqrt(v_ref[0] ** 2 + v_ref[1] ** 2 + v_ref[2] ** 2)
    out_dx[THRUST_N] = thrust_rate_n_s(phys.prop, x[THRUST_N], inputs.throttle[a], rho,
                                       airspeed, params.thrust_scale[a], phys.thrust_mode)
    return rho, airspeed


@njit(cache=True, error_model="numpy")
def _record(diag, stage_diag):
    it = stage_diag.iterations
    diag.aero_iterations += it
    diag.aero_max_iterations = max(diag.aero_max_iterations, it)
    if not stage_diag.converged:
        diag.aero_unconverged_stages += 1.0
    diag.aero_max_residual = max(diag.aero_max_residual, stage_diag.max_residual)
    diag.aero_factorisations += stage_diag.factorisations


@njit(cache=True, error_model="numpy")
def _rk4_one(phys, x, dt, params, a, path, inputs, state, work, force, moment, diag, reuse):
    """One RK4 step of aircraft ``a``, in place; ``path`` (3, C) holds the control
    deflections at the start, middle and end of the step (the stage times); ``reuse``: the
    first stage is the kept end-of-step evaluation (:class:`FinalStage`)."""
    n = x.shape[0]
    k1, k2, k3, k4, xs = work.k1[a], work.k2[a], work.k3[a], work.k4[a], work.stage_state[a]
    stage_diag = work.stage_diag[a]
    stages = ((0.0, 0), (0.5 * dt, 1), (0.5 * dt, 1), (dt, 2))
    ks = (k1, k2, k3, k4)
    lag = phys.aero.separation_lag_chords > 0.0
    target, inv_tau = work.lag_target[a], work.lag_inv_tau[a]
    lag_stage, lagged = work.aero.lag_stage[a], state.lagged_decamber_rad
    for m in range(4):
        offset, row = stages[m]
        weight = dt if m == 3 else 0.5 * dt
        if m == 0:
            stage = x
        else:
            prev = ks[m - 1]
            for i in range(n):
                xs[i] = x[i] + weight * prev[i]
            stage = xs
        if lag:
            lag_stage_value(lagged, target, inv_tau, m, weight, lag_stage)
        if m == 0 and reuse:
            _reuse_final_stage(phys, x, params, a, inputs, work.final, ks[0], stage_diag)
        else:
            _stage(phys, stage, params, a, offset, path[row], inputs, state, work, ks[m],
                   force, moment, stage_diag)
            diag.aero_evaluations += 1.0
        _record(diag, stage_diag)
        if lag:
            for j in range(lagged.shape[0]):
                target[m, j] = state.decamber_rad[j]
                inv_tau[m, j] = work.aero.lag_inv_tau[a, j]
    for i in range(n):
        x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    if lag:
        lag_advance(lagged, target, inv_tau, dt)
    norm = math.sqrt(x[6] ** 2 + x[7] ** 2 + x[8] ** 2 + x[9] ** 2)
    if norm > 0.0:
        for i in range(6, 10):
            x[i] /= norm


@njit(cache=True, error_model="numpy")
def _put(out, k, values):
    for i in range(values.shape[0]):
        out[k + i] = values[i]
    return k + values.shape[0]


@njit(cache=True, error_model="numpy")
def _put_matrix(out, k, values):
    for i in range(values.shape[0]):
        for j in range(values.shape[1]):
            out[k] = values[i, j]
            k += 1
    return k


@njit(cache=True, error_model="numpy")
def _stage_key(x, deflection, inputs, params, a, state, out):
    """Pack into ``out`` everything a stage evaluation of aircraft ``a`` at the start of a
    step reads but the throttle: state, deflections, gust, wind, mass properties and scale
    factors, and the post-stall state (decambering, strip angles, lagged decambering, stall
    flags); returns the length packed (:func:`final_stage_key_size`)."""
    k = _put(out, 0, x)
    k = _put(out, k, deflection)
    k = _put(out, k, inputs.gust_body[a])
    k = _put(out, k, inputs.wind_ned_mps[a])
    k = _put(out, k, params.cg_offset_m[a])
    k = _put(out, k, params.cg_velocity_m_s[a])
    k = _put(out, k, params.force_scale[a])
    k = _put(out, k, params.moment_scale[a])
    out[k] = params.thrust_scale[a]
    out[k + 1] = params.mass_kg[a]
    k = _put_matrix(out, k + 2, params.inertia_kg_m2[a])
    k = _put_matrix(out, k, params.inertia_dot_kg_m2_s[a])
    k = _put(out, k, params.h_rel_kg_m2_s[a])
    k = _put(out, k, params.h_rel_dot_nm[a])
    k = _put(out, k, state.decamber_rad)
    k = _put(out, k, state.strip_angle_rad)
    k = _put(out, k, state.lagged_decamber_rad)
    for j in range(state.stalled.shape[0]):
        out[k + j] = 1.0 if state.stalled[j] else 0.0
    k += state.stalled.shape[0]
    out[k] = 1.0 if state.lag_ready[0] else 0.0
    return k + 1


@njit(cache=True, error_model="numpy")
def _same_bits(a, b):
    """True if the two float arrays hold the same bit patterns (signed zeros and NaNs
    included)."""
    ia, ib = a.view(np.int64), b.view(np.int64)
    for i in range(ia.shape[0]):
        if ia[i] != ib[i]:
            return False
    return True


@njit(cache=True, error_model="numpy")
def _keep_final_stage(phys, x, deflection, params, a, inputs, state, work, rho, airspeed):
    """Keep the end-of-step evaluation (density ``rho`` and ``airspeed`` as its thrust rate
    used them) for the next step's first stage, if a repeat of it would take no decambering
    iteration (robust solver below SMOOTH_TOLERANCE, the linear sections, or no post-stall
    model; never the thesis' solver, whose flags may move)."""
    final = work.final
    keep = (phys.post_stall_mode != DECAMBER_THESIS
            and work.stage_diag[a].max_residual < SMOOTH_TOLERANCE)
    final.valid[a] = keep
    if keep:
        _stage_key(x, deflection, inputs, params, a, state, final.key[a])
        final.air[a, 0] = rho
        final.air[a, 1] = airspeed


@njit(cache=True, error_model="numpy")
def _reuse_final_stage(phys, x, params, a, inputs, final, out_dx, stage_diag):
    """The first stage as its repeat would give it: the slope ``out_dx``, the diagnostics
    ``stage_diag`` and the lag rates still hold the final evaluation's results; no
    iteration, and the thrust rate for this step's throttle."""
    out_dx[THRUST_N] = thrust_rate_n_s(phys.prop, x[THRUST_N], inputs.throttle[a],
                                       final.air[a, 0], final.air[a, 1],
                                       params.thrust_scale[a], phys.thrust_mode)
    stage_diag.iterations = 0.0
    stage_diag.newton_steps = 0.0
    stage_diag.factorisations = 0.0


@njit(cache=True, error_model="numpy")
def lag_stage_value(lagged, target, inv_tau, m, weight, out):
    """The lagged decambering at RK4 stage ``m``: relaxed towards the previous stage's
    static solution for the stage's time offset (exact for a held target, stable for any
    time constant; stage 0 is the start of the step)."""
    for j in range(lagged.shape[0]):
        if m == 0:
            out[j] = lagged[j]
        else:
            decay = math.exp(-inv_tau[m - 1, j] * weight)
            out[j] = target[m - 1, j] + (lagged[j] - target[m - 1, j]) * decay


@njit(cache=True, error_model="numpy")
def lag_advance(lagged, target, inv_tau, dt):
    """Advance the lagged decambering over the step towards the RK4-weighted static
    solution of the stages (exponential integration of the first-order lag)."""
    for j in range(lagged.shape[0]):
        goal = (target[0, j] + 2.0 * target[1, j] + 2.0 * target[2, j] + target[3, j]) / 6.0
        rate = (inv_tau[0, j] + 2.0 * inv_tau[1, j] + 2.0 * inv_tau[2, j] + inv_tau[3, j]) / 6.0
        lagged[j] = goal + (lagged[j] - goal) * math.exp(-rate * dt)


@njit(cache=True, error_model="numpy")
def _advance_mass_properties(params, a, dt):
    """Move the inertia, CG offset and relative angular momentum of aircraft ``a`` on by
    ``dt`` seconds at their rates."""
    for i in range(3):
        params.cg_offset_m[a, i] += dt * params.cg_velocity_m_s[a, i]
        params.h_rel_kg_m2_s[a, i] += dt * params.h_rel_dot_nm[a, i]
        for j in range(3):
            params.inertia_kg_m2[a, i, j] += dt * params.inertia_dot_kg_m2_s[a, i, j]


@njit(cache=True, error_model="numpy")
def _reset_step_diag(diag):
    diag.aero_iterations = 0.0
    diag.aero_max_iterations = 0.0
    diag.aero_unconverged_stages = 0.0
    diag.aero_max_residual = 0.0
    diag.aero_factorisations = 0.0
    diag.nonfinite = False
    diag.aero_evaluations = 0.0


@njit(cache=True, error_model="numpy")
def _finite(x):
    for i in range(x.shape[0]):
        if not math.isfinite(x[i]):
            return False
    return True


@njit(cache=True, error_model="numpy")
def _step_one(phys, states, a, dt_s, n_substeps, params, inputs, aero_state, work, out):
    """Aircraft ``a``'s agent step: ``n_substeps`` RK4 steps, then the loads at the end."""
    x = states[a]
    diag = out.diag[a]
    _reset_step_diag(diag)
    backup = work.backup[a]
    for i in range(x.shape[0]):
        backup[i] = x[i]
    state = aero_state_row(aero_state, a)
    path = work.path_rad[a] if inputs.actuated else inputs.deflection_rad[a]
    final = work.final
    for sub in range(n_substeps):
        if inputs.actuated:
            actuator_path_kernel(inputs.surface_rad[a], inputs.command_rad[a], dt_s,
                                 params.actuator_time_constant_s[a],
                                 params.actuator_rate_limit_rad_s[a], path)
        reuse = False
        if sub == 0 and final.valid[a]:  # the last step's final evaluation, at this state?
            _stage_key(x, path[0], inputs, params, a, state, final.candidate[a])
            reuse = _same_bits(final.candidate[a], final.key[a])
        final.valid[a] = False
        _rk4_one(phys, x, dt_s, params, a, path, inputs, state, work, out.force_n[a],
                 out.moment_nm[a], diag, reuse)
        _advance_mass_properties(params, a, dt_s)
        if inputs.actuated:
            for c in range(path.shape[1]):
                inputs.surface_rad[a, c] = path[2, c]
        if not _finite(x):
            break
    if not _finite(x):
        diag.nonfinite = True
        for i in range(x.shape[0]):
            x[i] = backup[i]
        clear_aero_state(state)
    for j in range(state.lagged_decamber_rad.shape[0]):
        work.aero.lag_stage[a, j] = state.lagged_decamber_rad[j]
    rho, airspeed = _stage(phys, x, params, a, 0.0, path[2], inputs, state, work,
                           work.k1[a], out.force_n[a], out.moment_nm[a], work.stage_diag[a])
    diag.aero_evaluations += 1.0
    _keep_final_stage(phys, x, path[2], params, a, inputs, state, work, rho, airspeed)
    for i in range(3):
        out.specific_force_mps2[a, i] = out.force_n[a, i] / params.mass_kg[a]


@njit(cache=True, error_model="numpy", nogil=True)
def step_batch(phys, states, dt_s, n_substeps, params, inputs, aero_state, work, out, start,
               stop):
    """Advance aircraft ``start`` to ``stop - 1`` of B by ``n_substeps`` RK4 steps of ``dt_s``
    each, in place (the GIL is released, so threads can step disjoint ranges at once).

    ``phys`` (:class:`Physics`), ``states`` (B, SIM_STATE_SIZE), ``params``
    (:class:`BatchParams`; the inertia, CG offset and h_rel are advanced at their rates),
    ``inputs`` (:class:`StepInputs`), ``aero_state`` (batch
    :class:`~stall_env.aero.decamber.AeroState`), ``work`` (:class:`StepWork`), ``out``
    (:class:`StepOutputs`, filled at the final state). A step that produces a non-finite
    state is undone, its post-stall state cleared, and flagged (``diag.nonfinite``).
    """
    for a in range(start, stop):
        _step_one(phys, states, a, dt_s, n_substeps, params, inputs, aero_state, work, out)


@njit(cache=True, error_model="numpy")
def derivative_one(phys, x, params, a, deflection, inputs, aero_state, work, out_dx, out):
    """State derivative (SIM_STATE_SIZE,) of aircraft ``a`` (analysis: trim, linearisation),
    with its wind, gust and throttle from ``inputs``; the post-stall state is warm-started
    from and written back to ``aero_state``; ``out`` receives the loads."""
    state = aero_state_row(aero_state, a)
    work.final.valid[a] = False
    _stage(phys, x, params, a, 0.0, deflection, inputs, state, work, out_dx, out.force_n[a],
           out.moment_nm[a], work.stage_diag[a])
    for i in range(3):
        out.specific_force_mps2[a, i] = out.force_n[a, i] / params.mass_kg[a]


class Simulator:
    """B aircraft flown together (batch-first). Arrays are exposed for in-place use.

    ``states`` (B, SIM_STATE_SIZE): rigid-body state + thrust; ``aero_state`` (batch
    :class:`~stall_env.aero.decamber.AeroState`): the post-stall state; ``params``
    (:class:`BatchParams`); ``surface_rad`` (B, C) the actuated surface positions
    (:meth:`step_actuated`); ``outputs`` (:class:`StepOutputs`) the loads and diagnostics
    of the last step. ``thrust_mode``: ``"engine"`` (throttle, lag, density and speed
    effects) or ``"constant"`` (the thrust state is a fixed force, as in the thesis).
    ``separation_lag_chords``: the time constant of the unsteady separation lag in chord
    lengths travelled (0: static post-stall model; see
    :func:`stall_env.aero.model.lagged_separation`); the analysis (``derivative``, trim)
    always uses the static model.
    ``threads``: threads that step a batch of at least ``PARALLEL_MIN_BATCH`` aircraft in
    contiguous ranges (None: one per CPU core; 1: serial); results do not depend on it.
    """

    def __init__(self, aircraft: Aircraft, num_aircraft: int = 1, thrust_mode: str = "engine",
                 post_stall_solver: str = "robust", post_stall: bool = True,
                 core_model: str = "avl3.40", reuse_factorisation: bool = True,
                 finite_wing: bool = True, separation_lag_chords: float = 0.0,
                 threads: int | None = None):
        if int(num_aircraft) != num_aircraft or num_aircraft < 1:
            raise ValueError(f"num_aircraft must be an integer >= 1, got {num_aircraft}")
        if thrust_mode not in THRUST_MODES:
            raise ValueError(f"unknown thrust_mode {thrust_mode!r}; choose one of "
                             f"{', '.join(THRUST_MODES)}")
        if post_stall_solver not in DECAMBERING_METHODS:
            raise ValueError(f"unknown post_stall_solver {post_stall_solver!r}; choose one of "
                             f"{', '.join(DECAMBERING_METHODS)}")
        if threads is not None and (int(threads) != threads or threads < 1):
            raise ValueError(f"threads must be None or an integer >= 1, got {threads}")
        announce_compile(step_batch, "the flight-dynamics kernels")
        self.aircraft = aircraft
        self.model = aero_model(aircraft, core_model, reuse_factorisation, finite_wing)
        self.prop = propulsion_arrays(aircraft)
        method = DECAMBERING_METHODS[post_stall_solver] if post_stall else DECAMBER_OFF
        self.thrust_mode = THRUST_MODES[thrust_mode]
        self.post_stall_mode = method  # the DECAMBER_* code (OFF without post_stall)
        if not (math.isfinite(separation_lag_chords) and 0.0 <= separation_lag_chords <= 100.0):
            raise ValueError("separation_lag_chords must lie in [0, 100] chord lengths, got "
                             f"{separation_lag_chords}")
        self.separation_lag_chords = float(separation_lag_chords)
        lagged = self.model.arrays._replace(separation_lag_chords=self.separation_lag_chords)
        self.physics = Physics(lagged, self.prop, method, self.thrust_mode)
        self._static_physics = Physics(self.model.arrays, self.prop, method, self.thrust_mode)
        b, n_c = int(num_aircraft), len(self.model.control_names)
        self.num_aircraft = b
        self.threads = int(threads) if threads is not None else (os.cpu_count() or 1)
        self._pool = None
        self.states = np.zeros((b, SIM_STATE_SIZE))
        self.states[:, 6] = 1.0
        self.aero_state = make_aero_state(self.model, b)
        self.params = nominal_params(aircraft, b)
        self.surface_rad = np.zeros((b, n_c))
        self._work = make_step_work(self.model, b)
        self._physics_owner = "own"
        self.outputs = make_step_outputs(b)
        member = np.equal.outer(self.strip_surface, np.arange(len(aircraft.surfaces)))
        self._surface_membership = (member.astype(float), member.sum(axis=0).astype(float))

    def __getstate__(self):
        state = dict(self.__dict__)
        state["_pool"] = None  # threads are not copied; a copy makes its own pool
        return state

    def _thread_pool(self, threads: int):
        if self._pool is None or self._pool._max_workers < threads:
            from concurrent.futures import ThreadPoolExecutor

            self._pool = ThreadPoolExecutor(max_workers=threads)
        return self._pool

    # compatibility views (the env framework and analysis read these)
    @property
    def decamber(self) -> np.ndarray:
        return self.aero_state.decamber_rad

    @property
    def stalled(self) -> np.ndarray:
        return self.aero_state.stalled

    @property
    def force(self) -> np.ndarray:
        return self.outputs.force_n

    @property
    def moment(self) -> np.ndarray:
        return self.outputs.moment_nm

    @property
    def accel(self) -> np.ndarray:
        return self.outputs.specific_force_mps2

    @property
    def diag(self) -> np.ndarray:
        return self.outputs.diag

    @property
    def control_names(self) -> tuple[str, ...]:
        return self.model.control_names

    def place(self, index: int, state: np.ndarray, aero_state: dict | None = None,
              surface_rad: np.ndarray | None = None) -> None:
        """Set aircraft ``index`` to ``state`` (SIM_STATE_SIZE,) with the post-stall state
        ``aero_state`` (``decamber_rad``, ``stalled``, ``strip_angle_rad``, as a trim result
        or an :func:`~stall_env.aero.aero_coefficients` result carries it), or a cold start
        without one, and optionally the actuated surface positions ``surface_rad`` (C,).
        Checked before anything changes."""
        n_c = len(self.control_names)
        checked_state = _checked(state, (SIM_STATE_SIZE,), "state")
        if np.linalg.norm(checked_state[6:10]) < 1e-9:
            raise ValueError("state: the quaternion (indices 6-9) must be non-zero")
        surfaces = None if surface_rad is None else _checked(surface_rad, (n_c,), "surface_rad")
        aero = None if aero_state is None else self._checked_post_stall_state(aero_state)
        self.states[index] = checked_state
        if surfaces is not None:
            self.surface_rad[index] = surfaces
        self.reset_aero_state(index)
        if aero is not None:
            self._write_post_stall_state(index, aero)

    def post_stall_state(self, index: int) -> dict:
        """Copies of the post-stall state of aircraft ``index`` (``decamber_rad``,
        ``stalled``, ``strip_angle_rad``): the form :meth:`place` and trim results carry."""
        s = self.aero_state
        return dict(decamber_rad=s.decamber_rad[index].copy(), stalled=s.stalled[index].copy(),
                    strip_angle_rad=s.strip_angle_rad[index].copy())

    def set_post_stall_state(self, index: int, aero_state: dict) -> None:
        """Set the post-stall state of aircraft ``index`` (as :meth:`post_stall_state` gives
        it), forgetting its kept factorisation and separation lag; checked first."""
        aero = self._checked_post_stall_state(aero_state)
        self.reset_aero_state(index)
        self._write_post_stall_state(index, aero)

    def _checked_post_stall_state(self, aero_state: dict) -> tuple:
        n = self.model.n_strips
        missing = [k for k in POST_STALL_STATE_KEYS if k not in aero_state]
        if missing:
            raise ValueError(f"aero_state: missing {missing} (it needs "
                             f"{', '.join(POST_STALL_STATE_KEYS)}, as post_stall_state() or a "
                             "trim result give them)")
        aero = (_checked(aero_state["decamber_rad"], (n,), "aero_state['decamber_rad']"),
                np.asarray(aero_state["stalled"], dtype=np.bool_),
                _checked(aero_state["strip_angle_rad"], (n,), "aero_state['strip_angle_rad']"))
        if aero[1].shape != (n,):
            raise ValueError(f"aero_state['stalled']: expected shape ({n},), got "
                             f"{aero[1].shape}")
        return aero

    def _write_post_stall_state(self, index: int, aero: tuple) -> None:
        self.aero_state.decamber_rad[index] = aero[0]
        self.aero_state.stalled[index] = aero[1]
        self.aero_state.strip_angle_rad[index] = aero[2]

    def reset_aero_state(self, index=slice(None)) -> None:
        """Forget the post-stall state (cold start) of the selected aircraft."""
        for field in self.aero_state:
            field[index] = 0

    def use_physics(self, owner: str) -> None:
        """Say whose aero arrays the next step flies (``"own"``: :attr:`physics`; a wrapper
        that steps with arrays of its own names itself): a change forgets the kept
        end-of-step evaluations (:class:`FinalStage`), which belong to the arrays that made
        them."""
        if owner != self._physics_owner:
            self._work.final.valid[:] = False
            self._physics_owner = owner

    def _run(self, dt_s, n_substeps, inputs) -> np.ndarray:
        if not (dt_s > 0.0 and math.isfinite(dt_s)) or int(n_substeps) != n_substeps \
                or n_substeps < 1:
            raise ValueError(f"dt_s must be positive and n_substeps an integer >= 1, got "
                             f"{dt_s}, {n_substeps}")
        self.use_physics("own")
        args = (self.physics, self.states, float(dt_s), int(n_substeps), self.params, inputs,
                self.aero_state, self._work, self.outputs)
        b = self.num_aircraft
        threads = min(self.threads, b // PARALLEL_MIN_BATCH) if b >= PARALLEL_MIN_BATCH else 1
        if threads <= 1:
            step_batch(*args, 0, b)
        else:
            bounds = np.linspace(0, b, threads + 1).astype(int)
            pool = self._thread_pool(threads)
            jobs = [pool.submit(step_batch, *args, int(lo), int(hi))
                    for lo, hi in zip(bounds[:-1], bounds[1:], strict=True)]
            for job in jobs:
                job.result()
        return self.outputs.diag

    def _common_inputs(self, throttle, wind_ned_mps, gust_body):
        b = self.num_aircraft
        throttle = _checked(throttle, (b,), "throttle")
        wind = np.zeros((b, 3)) if wind_ned_mps is None else _checked(wind_ned_mps, (b, 3),
                                                                       "wind_ned_mps")
        gust = np.zeros((b, 6)) if gust_body is None else _checked(gust_body, (b, 6),
                                                                   "gust_body")
        return throttle, wind, gust

    def step(self, deflection_rad: np.ndarray, throttle: np.ndarray, dt_s: float,
             n_substeps: int = 1, wind_ned_mps: np.ndarray | None = None,
             gust_body: np.ndarray | None = None) -> np.ndarray:
        """Advance every aircraft by ``n_substeps`` RK4 steps of ``dt_s``; returns the step
        diagnostics (B,) records of ``STEP_DIAG_DTYPE``.

        ``deflection_rad`` (B, C) held over the step, or (B, 3, C) its values at the start,
        middle and end of a single step (``n_substeps`` = 1), so that moving surfaces keep
        RK4's order; ``throttle`` (B,), optional ``wind_ned_mps`` (B, 3) and ``gust_body``
        (B, 6). Inputs are checked (shape, finiteness) before anything changes.
        """
        b, n_c = self.num_aircraft, len(self.control_names)
        if np.ndim(deflection_rad) == 3:
            deflection = _checked(deflection_rad, (b, 3, n_c), "deflection_rad")
            if int(n_substeps) != 1:
                raise ValueError("a deflection path (B, 3, C) needs n_substeps = 1")
        else:
            held = _checked(deflection_rad, (b, n_c), "deflection_rad")
            deflection = np.repeat(held[:, None, :], 3, axis=1)
        throttle, wind, gust = self._common_inputs(throttle, wind_ned_mps, gust_body)
        inputs = StepInputs(deflection, self.surface_rad, self.surface_rad, throttle, wind, gust,
                            False)
        return self._run(dt_s, n_substeps, inputs)

    def new_inputs(self) -> StepInputs:
        """Held-deflection :class:`StepInputs` for :meth:`step_prepared`, zero-filled
        (``deflection_rad`` (B, 3, C), ``throttle`` (B,), ``wind_ned_mps``, ``gust_body``),
        for a caller that fills them in place."""
        b, n_c = self.num_aircraft, len(self.control_names)
        return StepInputs(np.zeros((b, 3, n_c)), self.surface_rad, self.surface_rad,
                          np.zeros(b), np.zeros((b, 3)), np.zeros((b, 6)), False)

    def step_prepared(self, inputs: StepInputs, dt_s: float, n_substeps: int = 1) -> np.ndarray:
        """:meth:`step` with inputs from :meth:`new_inputs` that the caller fills in place
        from values it has already checked (the entry autopilots: no checks, no new arrays
        per physics step); a non-finite state is still undone and flagged by the kernel."""
        return self._run(dt_s, n_substeps, inputs)

    def step_actuated(self, command_rad: np.ndarray, throttle: np.ndarray, dt_s: float,
                      n_substeps: int = 1, wind_ned_mps: np.ndarray | None = None,
                      gust_body: np.ndarray | None = None) -> np.ndarray:
        """Like :meth:`step`, with the surfaces driven through the actuators: ``command_rad``
        (B, C) held over the agent step, clipped to ``params.surface_limit_rad``; the surface
        positions ``surface_rad`` follow it (lag and rate limit of ``params``, solved
        exactly at the RK4 stage times of every substep), all in one compiled call."""
        b, n_c = self.num_aircraft, len(self.control_names)
        command = _checked(command_rad, (b, n_c), "command_rad")
        limit = self.params.surface_limit_rad
        command = np.clip(command, -limit, limit)
        throttle, wind, gust = self._common_inputs(throttle, wind_ned_mps, gust_body)
        inputs = StepInputs(self._work.path_rad, command, self.surface_rad, throttle, wind,
                            gust, True)
        return self._run(dt_s, n_substeps, inputs)

    def derivative(self, index: int, state: np.ndarray, deflection_rad: np.ndarray,
                   throttle: float, wind_ned_mps=None, gust_body=None) -> np.ndarray:
        """d(state)/dt of aircraft ``index`` at ``state`` (warm-starting its aero state); the
        loads land in ``outputs`` at ``index``."""
        b, n_c = self.num_aircraft, len(self.control_names)
        index = int(index)
        if not 0 <= index < b:
            raise IndexError(f"index {index} out of range for {b} aircraft")
        x = _checked(state, (SIM_STATE_SIZE,), "state")
        deflection = _checked(deflection_rad, (n_c,), "deflection_rad")
        throttle_b = np.zeros(b)
        if np.size(throttle) != 1:
            raise ValueError(f"throttle: expected one value, got shape {np.shape(throttle)}")
        throttle_b[index] = _checked(np.ravel(throttle), (1,), "throttle")[0]
        wind, gust = np.zeros((b, 3)), np.zeros((b, 6))
        if wind_ned_mps is not None:
            wind[index] = _checked(wind_ned_mps, (3,), "wind_ned_mps")
        if gust_body is not None:
            gust[index] = _checked(gust_body, (6,), "gust_body")
        inputs = StepInputs(self._work.path_rad, self.surface_rad, self.surface_rad,
                            throttle_b, wind, gust, False)
        out = np.zeros(SIM_STATE_SIZE)
        derivative_one(self._static_physics, x, self.params, index, deflection, inputs,
                       self.aero_state, self._work, out, self.outputs)
        return out

    @property
    def strip_surface(self) -> np.ndarray:
        """(strips,) index of the surface (in ``aircraft.surfaces``) each strip lies on."""
        return self.model.basis.strip_surface

    @property
    def strip_position_m(self) -> np.ndarray:
        """(strips, 3) quarter-chord point of each strip, body axes from the reference point."""
        return self.model.basis.strip_quarter_chord_m

    def strip_results(self, index: int = 0) -> dict:
        """Per-strip cl, section angle and stall flag of aircraft ``index`` at its last
        evaluation (the end of the last step)."""
        ws = self._work.aero
        return dict(cl=ws.cl[index].copy(), alpha_section_rad=ws.alpha_eff[index].copy(),
                    stalled=self.aero_state.stalled[index].copy(),
                    y_m=self.strip_position_m[:, 1].copy(),
                    z_m=self.strip_position_m[:, 2].copy(),
                    surface=self.strip_surface.copy())

    def stalled_fraction_by_surface(self) -> np.ndarray:
        """(B, surfaces) fraction of each surface's strips that are stalled."""
        member, counts = self._surface_membership
        return (self.aero_state.stalled @ member) / counts  # integer counts: exact sums


def _checked(value, shape, name) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be numeric, got {value!r}") from None
    if arr.shape != shape:
        try:
            arr = np.broadcast_to(arr, shape).copy()
        except ValueError:
            raise ValueError(f"{name}: expected shape {shape}, got {np.shape(value)}") from None
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {value}")
    return np.ascontiguousarray(arr)
