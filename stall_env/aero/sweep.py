"""Wing sweep as per-aircraft state: loading bases on a sweep grid, interpolated per aircraft.

A rigid pivot turns the wing's strips without changing their number, order, chords, areas or
sections, so the loading bases built at the grid angles (:data:`SWEEP_GRID_DEG`, each one
``aero_model(aircraft.with_pivot_angle(...))``, cached on disk by geometry hash as every
basis) line up strip by strip. :class:`SweepModel` interpolates linearly in sweep between
the two neighbouring grid bases into an aircraft's own :class:`~stall_env.aero.model.
AeroArrays` (unit vectors renormalised; the decambering's influence matrix interpolated and
refactorised; the body components, sections and averaging do not depend on sweep).
tests/test_sweep_basis.py measures the interpolation error against bases built at the exact
sweep.

:class:`SweptSimulator` is a :class:`~stall_env.dynamics.Simulator` whose aircraft each fly
their own arrays: :meth:`SweptSimulator.set_sweep` sets each aircraft's sweep (and its mass
properties, :func:`wing_mass_properties`) once per agent step, at the middle of the step, and
the step then runs aircraft by aircraft through the same compiled kernel. Once per agent step
is enough: at the fastest deployment in the seed (40 deg/s) the sweep moves 4 deg in a 0.1 s
agent step, so the loads lag the sweep by at most half of that, 2 deg (0.05 s), against a
short-period time scale of seconds; the mass properties do move within the step, linearly at
their rates (``BatchParams.inertia_dot_kg_m2_s``, ``cg_velocity_m_s``, ``h_rel_*``). The air
velocity of the strips due to the wing's own rotation (under 1 % of the flight speed at the
tips at 40 deg/s) is neglected.

Sweep convention (configs/aircraft/skewed_wing_spacecraft.yaml): the pivot angle is the sweep,
0 deployed, 90 stowed. The lattice cannot be built with chords more than 85 deg from the
stream (:data:`stall_env.aero.paneling.STREAMWISE_MIN_COS`): the grid ends at 85 deg and
sweeps beyond it keep the 85 deg geometry. From :data:`SWEEP_EXPOSED_DEG` (80) to the stowed
90 deg the wing strips' exposure (:attr:`~stall_env.aero.model.AeroArrays.exposure`) falls
linearly to :data:`MIN_EXPOSURE`: the stowed wing lies on the body's top surface, shielded
(its strips see the air's speed scaled by the exposure, their dynamic pressure by its
square), as in the seed's data "without wing (Lambda = 90 deg)".
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..aircraft import GEOMETRY_TO_BODY, Aircraft
from .decamber import lu_factor_inplace, trajectory_slopes
from .model import AeroArrays, AeroModel, aero_model

#: the sweep grid [deg] of the loading bases
SWEEP_GRID_DEG = (0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 85.0)
#: the largest sweep the lattice represents [deg]; beyond it the 85 deg loading is used
SWEEP_LATTICE_MAX_DEG = 85.0
#: the wing is fully exposed up to this sweep [deg] and shielded by the body when stowed
#: (90 deg: the seed's data "without wing (Lambda = 90 deg)", sec. 3); between, its strips'
#: exposure (the ratio of their local air speed to the free stream's) falls linearly
#: [est: the stowed wing lies on the body's top surface; the lattice, which knows no body,
#: would otherwise load it as a plate in cross-flow]
SWEEP_EXPOSED_DEG = 80.0
STOWED_SWEEP_DEG = 90.0
#: the least exposure (keeps the shielded strips' lift coefficient defined; the stowed wing
#: then sees 1e-4 of the dynamic pressure)
MIN_EXPOSURE = 0.01

_UNIT_FIELDS = ("span", "normal", "forward", "hinge_forward")
_LERP_FIELDS = ("strip_point", "strip_quarter_chord", "circulation", "control_weight",
                "mode_vector", "mode_point_vector", "mode_dot", "mode_cross", "quadratic")
_FIXED_FIELDS = ("chord", "area", "alpha0", "section")
#: the decambering's fields of an aircraft's own arrays (the influence matrix is interpolated)
_DECAMBERING_BUFFERS = ("influence", "lu", "pivots", "own_slope")


@njit(cache=True, error_model="numpy")
def _lerp_flat(stack, k, f, out):
    """``out = (1 - f) stack[k] + f stack[k + 1]`` over flattened rows."""
    g = 1.0 - f
    for i in range(out.shape[0]):
        out[i] = g * stack[k, i] + f * stack[k + 1, i]


@njit(cache=True, error_model="numpy")
def _lerp_unit(stack, k, f, out):
    """Rows of 3-vectors of ``stack[k]`` and ``stack[k + 1]`` interpolated and renormalised."""
    g = 1.0 - f
    for j in range(out.shape[0]):
        x = g * stack[k, j, 0] + f * stack[k + 1, j, 0]
        y = g * stack[k, j, 1] + f * stack[k + 1, j, 1]
        z = g * stack[k, j, 2] + f * stack[k + 1, j, 2]
        n = math.sqrt(x * x + y * y + z * z)
        out[j, 0] = x / n
        out[j, 1] = y / n
        out[j, 2] = z / n


@njit(cache=True, error_model="numpy")
def _lerp_influence(stack, k, f, influence, lu, pivots):
    """The decambering's influence matrix interpolated and its LU factors; False if it is
    singular."""
    g = 1.0 - f
    n = influence.shape[0]
    for i in range(n):
        for j in range(n):
            v = g * stack[k, i, j] + f * stack[k + 1, i, j]
            influence[i, j] = v
            lu[i, j] = v
    return lu_factor_inplace(lu, pivots)


class SweepModel:
    """Loading bases of ``aircraft`` on a sweep grid of the pivoted ``surface``.

    ``grid_deg`` increasing sweep angles [deg]; the remaining arguments as
    :func:`~stall_env.aero.model.aero_model`. Raises ``ValueError`` if the bases do not line
    up strip by strip.
    """

    def __init__(self, aircraft: Aircraft, surface: str = "wing",
                 grid_deg: tuple[float, ...] = SWEEP_GRID_DEG, core_model: str = "avl3.40",
                 reuse_factorisation: bool = True, finite_wing: bool = True):
        grid = np.asarray(grid_deg, dtype=float)
        if grid.ndim != 1 or grid.size < 2 or np.any(np.diff(grid) <= 0):
            raise ValueError(f"grid_deg must be at least two increasing angles, got {grid_deg}")
        self.aircraft = aircraft
        self.surface = surface
        self.grid_deg = grid
        self.models: tuple[AeroModel, ...] = tuple(
            aero_model(aircraft.with_pivot_angle(surface, float(a)), core_model,
                       reuse_factorisation, finite_wing) for a in grid)
        first = self.models[0]
        for a, m in zip(grid, self.models, strict=True):
            if m.n_strips != first.n_strips or not np.array_equal(
                    m.basis.strip_surface, first.basis.strip_surface) or not np.array_equal(
                    m.strip_sections, first.strip_sections):
                raise ValueError(f"the basis at {a:g} deg does not line up strip by strip with "
                                 f"the one at {grid[0]:g} deg")
            for name in _FIXED_FIELDS:
                if not np.allclose(getattr(m.arrays, name), getattr(first.arrays, name)):
                    raise ValueError(f"strip {name} changes with sweep (at {a:g} deg): a rigid "
                                     "pivot must keep every strip's chord, area and section")
        self._stack = {name: np.stack([getattr(m.arrays, name) for m in self.models])
                       for name in _UNIT_FIELDS + _LERP_FIELDS}
        self._flat = {name: self._stack[name].reshape(grid.size, -1) for name in _LERP_FIELDS}
        self._influence = np.stack([m.arrays.decambering.influence for m in self.models])
        names = first.basis.surface_names
        if surface not in names:
            raise ValueError(f"no surface {surface!r}; surfaces: {', '.join(names)}")
        self._wing_strips = first.basis.strip_surface == names.index(surface)

    @property
    def n_strips(self) -> int:
        return self.models[0].n_strips

    def clamp(self, sweep_deg: float) -> float:
        """The sweep the lattice represents: ``sweep_deg`` limited to the grid's range."""
        return float(np.clip(sweep_deg, self.grid_deg[0], self.grid_deg[-1]))

    def weights(self, sweep_deg: float) -> tuple[int, float]:
        """Lower grid index k and weight f of the upper one (sweep clamped to the grid)."""
        s = self.clamp(sweep_deg)
        k = int(np.clip(np.searchsorted(self.grid_deg, s, side="right") - 1, 0,
                        self.grid_deg.size - 2))
        f = (s - self.grid_deg[k]) / (self.grid_deg[k + 1] - self.grid_deg[k])
        return k, float(f)

    def exposure(self, sweep_deg: float) -> float:
        """The wing strips' exposure at ``sweep_deg`` (see :data:`SWEEP_EXPOSED_DEG`)."""
        e = (STOWED_SWEEP_DEG - sweep_deg) / (STOWED_SWEEP_DEG - SWEEP_EXPOSED_DEG)
        return float(np.clip(e, MIN_EXPOSURE, 1.0))

    def arrays_at(self, sweep_deg: float) -> AeroArrays:
        """The aircraft's aero arrays at ``sweep_deg`` [deg]: interpolated between the two
        neighbouring grid bases (a grid angle returns that basis' geometry exactly), with the
        wing strips' exposure of :meth:`exposure`; new arrays (see :meth:`fill_arrays`)."""
        return self.fill_arrays(self.new_arrays(), sweep_deg)

    def new_arrays(self) -> AeroArrays:
        """Aero arrays of the aircraft's own (the stowed basis' values): buffers for every
        field that :meth:`fill_arrays` interpolates, which it overwrites in place."""
        base = self.models[-1].arrays
        own = {name: getattr(base, name).copy() for name in _LERP_FIELDS + _UNIT_FIELDS}
        d = base.decambering
        dec = d._replace(**{name: getattr(d, name).copy() for name in _DECAMBERING_BUFFERS})
        return base._replace(decambering=dec, exposure=base.exposure.copy(), **own)

    def fill_arrays(self, arrays: AeroArrays, sweep_deg: float) -> AeroArrays:
        """The aero arrays at ``sweep_deg`` [deg], written into the buffers of ``arrays``
        (from :meth:`new_arrays`) by compiled kernels without allocation: the lerp of the two
        neighbouring grid bases' fields, unit vectors renormalised, the influence matrix
        interpolated and refactorised (a grid angle copies that basis exactly). Returns the
        buffers with every other field (chords, areas, sections, averaging, body, ...) taken
        from the lower grid basis, as they are."""
        if not math.isfinite(sweep_deg):
            raise ValueError(f"sweep_deg must be finite, got {sweep_deg}")
        k, f = self.weights(sweep_deg)
        if f == 1.0:
            k, f = k + 1, 0.0
        src, dec = self.models[k].arrays, arrays.decambering
        if f == 0.0:  # a grid angle: that basis exactly
            for name in _LERP_FIELDS + _UNIT_FIELDS:
                np.copyto(getattr(arrays, name), getattr(src, name))
            for name in _DECAMBERING_BUFFERS:
                np.copyto(getattr(dec, name), getattr(src.decambering, name))
        else:
            for name in _LERP_FIELDS:
                _lerp_flat(self._flat[name], k, f, _flat_view(getattr(arrays, name)))
            for name in _UNIT_FIELDS:
                _lerp_unit(self._stack[name], k, f, getattr(arrays, name))
            if not _lerp_influence(self._influence, k, f, dec.influence, dec.lu, dec.pivots):
                raise ValueError(f"the interpolated influence matrix at {sweep_deg:g} deg "
                                 "is singular")
            dec.own_slope[:] = trajectory_slopes(dec.influence, dec.a0)
        arrays.exposure[:] = 1.0
        arrays.exposure[self._wing_strips] = self.exposure(sweep_deg)
        own = {name: getattr(arrays, name) for name in _LERP_FIELDS + _UNIT_FIELDS}
        return src._replace(
            exposure=arrays.exposure, decambering=src.decambering._replace(
                **{name: getattr(dec, name) for name in _DECAMBERING_BUFFERS}), **own)


def _flat_view(a: np.ndarray) -> np.ndarray:
    """A 1-D view of a contiguous buffer (never a copy: writes must land in ``a``)."""
    v = a.reshape(-1)
    if not np.shares_memory(v, a):
        raise ValueError("fill_arrays needs the contiguous buffers of new_arrays()")
    return v


def coefficients_with_arrays(model: AeroModel, arrays: AeroArrays, alpha_rad: float,
                             beta_rad: float = 0.0, speed_mps: float = 100.0,
                             rho_kg_m3: float = 1.0, controls: dict | None = None,
                             post_stall: bool = True) -> dict:
    """:func:`~stall_env.aero.model.aero_coefficients` with given ``arrays`` (e.g. from
    :meth:`SweepModel.arrays_at`) in place of ``model``'s own; ``model`` supplies the
    reference values and strip tables of the result (any grid model of the same aircraft)."""
    from .decamber import DECAMBER_OFF, DECAMBER_ROBUST
    from .model import (
        _coefficients,
        aero_kernel,
        body_velocity,
        control_vector,
        make_aero_state,
        make_diagnostics,
        make_workspace,
    )

    v = body_velocity(speed_mps, alpha_rad, beta_rad)
    aero, ws = make_aero_state(model), make_workspace(model)
    force, moment, diag = np.zeros(3), np.zeros(3), make_diagnostics()
    aero_kernel(arrays, DECAMBER_ROBUST if post_stall else DECAMBER_OFF, v, np.zeros(3),
                rho_kg_m3, control_vector(model.control_names, controls), np.zeros(3), aero,
                ws, force, moment, diag[0])
    return _coefficients(model, force, moment, speed_mps, rho_kg_m3, alpha_rad, beta_rad, ws,
                         aero, diag[0])


# ----------------------------------------------------------------------------------------
# Mass properties of the swinging wing


@dataclass(frozen=True)
class WingMass:
    """The swinging wing as a uniform rod: ``mass_kg``, ``span_m`` (tip to tip), its mass
    centre ``centroid_offset_m`` along its own chord from the pivot [m, aft positive], the
    pivot point [m, geometry axes] and the sweep at which the aircraft's declared mass
    properties hold (``reference_sweep_deg``, 90: stowed)."""

    mass_kg: float
    span_m: float
    centroid_offset_m: float
    pivot_m: tuple[float, float, float]
    reference_sweep_deg: float = 90.0


def _wing_centroid_body(w: WingMass, aircraft: Aircraft, sweep_deg: float) -> np.ndarray:
    lam = math.radians(sweep_deg)
    # the chord turns with the wing about geometry +z: x aft -> (cos, sin, 0)
    chord_g = np.array([math.cos(lam), math.sin(lam), 0.0])
    point_g = np.asarray(w.pivot_m) + w.centroid_offset_m * chord_g
    return aircraft.geometry_to_body(point_g)


def _wing_own_inertia(w: WingMass, sweep_deg: float) -> np.ndarray:
    """Inertia tensor [kg m^2, body axes] of the rod about its own mass centre."""
    lam = math.radians(sweep_deg)
    span_g = np.array([-math.sin(lam), math.cos(lam), 0.0])  # y turned about geometry +z
    e = span_g @ GEOMETRY_TO_BODY
    return w.mass_kg * w.span_m ** 2 / 12.0 * (np.eye(3) - np.outer(e, e))


def wing_mass_properties(aircraft: Aircraft, wing: WingMass, sweep_deg: float,
                         sweep_rate_deg_s: float = 0.0) -> dict:
    """Mass properties of ``aircraft`` with its wing at ``sweep_deg`` [deg].

    The aircraft's declared inertia and CG hold at ``wing.reference_sweep_deg``; the wing's
    own inertia and its parallel-axis term about the CG are exchanged for those at the
    given sweep. Returns ``inertia_kg_m2`` (3, 3) about the CG, ``cg_offset_m`` (3,) the CG
    relative to the declared one (body axes), ``inertia_dot_kg_m2_s`` and
    ``cg_velocity_m_s`` their rates at ``sweep_rate_deg_s`` [deg/s], and ``h_rel_kg_m2_s``
    (3,) the angular momentum of the wing's rotation relative to the body (body axes).
    """
    m, m_w = aircraft.mass.mass_kg, wing.mass_kg
    ref = wing.reference_sweep_deg

    def parallel(mass, v):
        return mass * (np.dot(v, v) * np.eye(3) - np.outer(v, v))

    r0 = _wing_centroid_body(wing, aircraft, ref)  # relative to the declared CG

    def state(sweep):
        r_w = _wing_centroid_body(wing, aircraft, sweep)
        cg = m_w / m * (r_w - r0)  # the CG relative to the declared one
        # about the declared CG: the wing's share at the reference sweep exchanged for the
        # share at this sweep; then moved to the new CG
        about_declared = (aircraft.mass.inertia_tensor_body
                          - _wing_own_inertia(wing, ref) - parallel(m_w, r0)
                          + _wing_own_inertia(wing, sweep) + parallel(m_w, r_w))
        return about_declared - parallel(m, cg), cg

    inertia, cg = state(sweep_deg)
    h = 1e-3
    i_p, c_p = state(sweep_deg + h)
    i_m, c_m = state(sweep_deg - h)
    rate = sweep_rate_deg_s
    spin = m_w * wing.span_m ** 2 / 12.0 * math.radians(rate)
    # the wing turns about geometry +z (body -z) at the sweep rate
    return dict(inertia_kg_m2=inertia, cg_offset_m=cg,
                inertia_dot_kg_m2_s=(i_p - i_m) / (2 * h) * rate,
                cg_velocity_m_s=(c_p - c_m) / (2 * h) * rate,
                h_rel_kg_m2_s=np.array([0.0, 0.0, 0.0 - spin]))  # +0.0, never -0.0, at rest


# ----------------------------------------------------------------------------------------
# Simulator


class SweptSimulator:
    """A :class:`~stall_env.dynamics.Simulator` whose aircraft each
    carry their own sweep and aero arrays.

    ``sweep_model`` (:class:`SweepModel`); ``wing`` (:class:`WingMass` or None: the declared
    mass properties at every sweep, as the seed's study held them); ``threads``: threads
    that step the aircraft (each with its own arrays) in parallel groups, as the
    :class:`~stall_env.dynamics.Simulator` does (None: one per CPU; the results are
    bit-identical whatever the count); other arguments as
    :class:`~stall_env.dynamics.Simulator`. The wrapped simulator is ``sim``; its arrays
    (``states``, ``params``, ``surface_rad``, ...) are used in place.
    """

    def __init__(self, sweep_model: SweepModel, num_aircraft: int = 1,
                 wing: WingMass | None = None, threads: int | None = None, **kwargs):
        from ..dynamics import Physics, Simulator

        self.sweep_model = sweep_model
        self.wing = wing
        kwargs.setdefault("thrust_mode", "constant")
        self.sim = Simulator(sweep_model.models[-1].aircraft, num_aircraft, threads=threads,
                             **kwargs)
        self._physics_type = Physics
        b = self.sim.num_aircraft
        self.sweep_deg = np.full(b, STOWED_SWEEP_DEG)
        self._arrays = [sweep_model.arrays_at(STOWED_SWEEP_DEG) for _ in range(b)]
        self._arrays_sweep = np.full(b, STOWED_SWEEP_DEG)
        self._lag = self.sim.separation_lag_chords

    def set_sweep(self, index: int, sweep_deg: float, sweep_rate_deg_s: float = 0.0,
                  dt_s: float = 0.0) -> None:
        """Aircraft ``index`` flies at ``sweep_deg`` [deg] (its aero arrays at the sweep
        ``sweep_deg + sweep_rate_deg_s dt_s / 2``, the middle of the coming step of ``dt_s``
        seconds) with the mass properties at ``sweep_deg`` moving at ``sweep_rate_deg_s``."""
        if not (math.isfinite(sweep_deg) and math.isfinite(sweep_rate_deg_s)):
            raise ValueError("sweep_deg and sweep_rate_deg_s must be finite")
        mid = float(np.clip(sweep_deg + 0.5 * sweep_rate_deg_s * dt_s, 0.0, STOWED_SWEEP_DEG))
        self.sweep_deg[index] = sweep_deg
        if mid != self._arrays_sweep[index]:
            self._arrays[index] = self.sweep_model.fill_arrays(self._arrays[index], mid)
            self._arrays_sweep[index] = mid
            self.sim.aero_state.newton_ready[index] = False  # G changed: refactorise
            self.sim._work.final.valid[index] = False  # the kept final evaluation too
        p = self.sim.params
        if self.wing is None:
            return
        mp = wing_mass_properties(self.sim.aircraft, self.wing, sweep_deg, sweep_rate_deg_s)
        p.inertia_kg_m2[index] = mp["inertia_kg_m2"]
        p.cg_offset_m[index] = mp["cg_offset_m"]
        p.inertia_dot_kg_m2_s[index] = mp["inertia_dot_kg_m2_s"]
        p.cg_velocity_m_s[index] = mp["cg_velocity_m_s"]
        p.h_rel_kg_m2_s[index] = mp["h_rel_kg_m2_s"]
        p.h_rel_dot_nm[index] = 0.0

    def physics(self, index: int, static: bool = False):
        """The compiled step's :class:`~stall_env.dynamics.Physics` of aircraft ``index``."""
        arr = self._arrays[index]
        if not static and self._lag > 0.0:
            arr = arr._replace(separation_lag_chords=self._lag)
        return self._physics_type(arr, self.sim.prop, self.sim.post_stall_mode,
                                  self.sim.thrust_mode)

    def _run(self, dt_s, n_substeps, inputs):
        from ..dynamics import PARALLEL_MIN_BATCH, step_batch

        s = self.sim
        b = s.num_aircraft
        s.use_physics("swept")
        physics = [self.physics(a) for a in range(b)]

        def step_group(lo: int, hi: int) -> None:
            for a in range(lo, hi):  # the compiled step releases the GIL
                step_batch(physics[a], s.states, float(dt_s), int(n_substeps), s.params,
                           inputs, s.aero_state, s._work, s.outputs, a, a + 1)

        threads = min(s.threads, b // PARALLEL_MIN_BATCH) if b >= PARALLEL_MIN_BATCH else 1
        if threads <= 1:
            step_group(0, b)
        else:
            bounds = np.linspace(0, b, threads + 1).astype(int)
            pool = s._thread_pool(threads)
            jobs = [pool.submit(step_group, int(lo), int(hi))
                    for lo, hi in zip(bounds[:-1], bounds[1:], strict=True)]
            for job in jobs:
                job.result()
        return s.outputs.diag

    def step_actuated(self, command_rad, throttle, dt_s, n_substeps=1, wind_ned_mps=None,
                      gust_body=None):
        """:meth:`Simulator.step_actuated <stall_env.dynamics.Simulator.step_actuated>`,
        each aircraft with its own arrays."""
        from ..dynamics import StepInputs, _checked

        s = self.sim
        b, n_c = s.num_aircraft, len(s.control_names)
        command = np.clip(_checked(command_rad, (b, n_c), "command_rad"),
                          -s.params.surface_limit_rad, s.params.surface_limit_rad)
        throttle, wind, gust = s._common_inputs(throttle, wind_ned_mps, gust_body)
        inputs = StepInputs(s._work.path_rad, command, s.surface_rad, throttle, wind, gust, True)
        if not (dt_s > 0.0 and math.isfinite(dt_s)) or int(n_substeps) != n_substeps \
                or n_substeps < 1:
            raise ValueError(f"dt_s must be positive and n_substeps an integer >= 1, got "
                             f"{dt_s}, {n_substeps}")
        return self._run(dt_s, n_substeps, inputs)

    def derivative(self, index: int, state, deflection_rad, throttle=0.0):
        """d(state)/dt of aircraft ``index`` with its own arrays (static post-stall model)."""
        s = self.sim
        saved = s._static_physics
        s._static_physics = self.physics(index, static=True)
        try:
            return s.derivative(index, state, deflection_rad, throttle)
        finally:
            s._static_physics = saved
