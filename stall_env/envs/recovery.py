"""What StallRecovery-v0 and SpinRecovery-v0 share: the entry flown at reset, the limits, the
recovery conditions, reward terms, termination rules and episode metrics.

The entry is flown by the env itself at reset, with its own one-aircraft
:class:`~stall_env.dynamics.Simulator` (not through the env loop): trim, then the surfaces
driven through the same actuator model as the agent's (closed form, positions at the RK4
stage times) at the env's physics rate, until the entry's end; the final state, surface
positions, throttle and post-stall state are handed to the agent as an
:class:`~stall_env.envs.base.InitialCondition`. Everything random in the entry is drawn from
the episode's generator, so an episode is a pure function of its seed. The entry flies the
nominal aircraft: domain randomisation, when enabled, applies from the hand-over on.

Every threshold is computed from the aircraft model (:func:`~stall_env.analysis.performance.
flight_limits`): the stall alpha at the trimmed CL_max, the recovered alpha (stall margin) at
``stall_margin_cl_fraction`` of it, the alpha the elevator's limit holds, the stall speed,
the limit load factors and the never-exceed speed of the aircraft's category.
"""

from __future__ import annotations

import abc
import math
from dataclasses import dataclass

import numpy as np

from ..actuators import actuator_path_kernel
from ..analysis.performance import alpha_at_elevator_rad, flight_limits, stall_speed_mps
from ..analysis.trim import TrimError, trim
from ..atmosphere import isa, isa_kernel
from ..config_schema import ConfigError
from ..dynamics import Simulator
from .base import Task, ground_contact, numerical_failure
from .config import choice, number, pair
from .core import GRAVITY

RHO0 = 1.225

#: options shared by both recovery tasks (defaults; ranges and meanings in RECOVERY_OPTIONS)
RECOVERY_DEFAULTS = dict(
    aircraft="c172p",              # the trainer (configs/aircraft/c172p.yaml)
    never_exceed_speed_mps=None,   # None: the category's V_NE from the aircraft model
    stall_margin_cl_fraction=0.9,
    entry_speed_factor=1.3,
    hold_seconds=3.0,
    recovered_bank_deg=15.0,
    recovered_rate_deg_s=10.0,
    effort_weight=0.05,
    height_loss_weight=0.05,
    limit_margin_weight=1.0,
    success_bonus=100.0,
    termination_penalty=100.0,
)
RECOVERY_OPTIONS = dict(
    category=choice(("normal", "utility", "aerobatic"), "load-factor and V_NE category"),
    stall_margin_cl_fraction=number(0.5, 0.99, "recovered alpha: trimmed CL fraction of "
                                    "CL_max"),
    entry_speed_factor=number(1.05, 2, "entry trim speed / stall speed"),
    hold_seconds=number(0.05, 60, "how long the recovery conditions must hold"),
    recovered_bank_deg=number(1, 90, "wings-level tolerance"),
    recovered_rate_deg_s=number(0.5, 180, "body-rate tolerance"),
    effort_weight=number(0, 10, "smoothness penalty weight"),
    height_loss_weight=number(0, 10, "reward per metre lost"),
    limit_margin_weight=number(0, 100, "limit-margin penalty weight"),
    success_bonus=number(0, 10000, "bonus on success"),
    termination_penalty=number(0, 10000, "penalty on failure"),
    altitude_range_m=pair(100, 20000, "entry altitude range"),
    entry_deceleration_mps2=pair(0.1, 5, "speed decay into the stall"),
    max_height_loss_m=number(10, 100000, "height-loss failure"),
)

#: extra observations of both tasks
RECOVERY_OBSERVATION = (
    ("height_change", "m (altitude - hand-over altitude)", 100.0),
    ("alpha_minus_stall_alpha", "rad", 0.5),
    ("vertical_rotation_rate", "rad/s (earth vertical component of the body rates, + right)",
     math.pi),
    ("recovered_time", "s (time the recovery conditions have held)", 3.0),
)


@dataclass(frozen=True)
class EntryPhase:
    """One phase of an entry, flown for at most ``duration_s`` or until alpha reaches
    ``stop_alpha_rad`` (when given), with the aileron, rudder and throttle commands held.

    ``deceleration_mps2`` > 0: the elevator flies a speed that decays at that rate from the
    phase's starting speed (a PI law on the speed error with pitch-rate damping: the pilot's
    slow pull into the stall, climbing with power, descending at idle). Otherwise the
    elevator command ramps linearly from where it is to ``elevator_rad`` over ``ramp_s``.
    ``stop_bank_change_rad``: the phase also ends when the bank has changed by more than
    this since the phase began (a wing drop). ``aileron_mode``: ``"set"`` commands
    ``aileron_rad``; ``"add"`` adds it to the last command of the previous phase (an offset
    at the stall); ``"hold_bank"`` flies ``aileron_rad`` plus a wing leveller holding the
    phase's starting bank (the pilot keeping the wings level, or the bank, into the
    stall)."""

    name: str
    aileron_rad: float
    rudder_rad: float
    throttle: float
    duration_s: float
    stop_alpha_rad: float | None = None
    deceleration_mps2: float = 0.0
    elevator_rad: float = 0.0
    ramp_s: float = 0.0
    stop_bank_change_rad: float | None = None
    aileron_mode: str = "set"

    def __post_init__(self):
        if self.aileron_mode not in ("set", "add", "hold_bank"):
            raise ValueError(f"aileron_mode must be set, add or hold_bank, got "
                             f"{self.aileron_mode!r}")


#: speed-law gains of a decelerating phase: elevator [rad] per m/s, per m, per rad/s
SPEED_LAW_GAINS = (0.02, 0.002, 0.6)
#: wing-leveller gains: aileron [rad] per rad of bank error and per rad/s of roll rate
BANK_HOLD_GAINS = (0.5, 0.2)


def _norm3(v: np.ndarray) -> float:
    """Euclidean norm of a 3-vector, as np.linalg.norm computes it (sqrt of the dot)."""
    return math.sqrt(v.dot(v))


def _bank(state: np.ndarray) -> float:
    """Bank angle [rad] of a simulation state (quaternion at 6:10)."""
    w, x, y, z = state[6:10] / np.linalg.norm(state[6:10])
    return math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))


def vertical_rotation_rate(fl: dict) -> np.ndarray:
    """Earth-vertical component of the body rates [rad/s] (positive: turning right seen
    from above): -p sin(theta) + q sin(phi) cos(theta) + r cos(phi) cos(theta)."""
    p, qq, r = (fl["rates_rad_s"][..., k] for k in range(3))
    th, ph = fl["pitch_rad"], fl["roll_rad"]
    return -p * np.sin(th) + qq * np.sin(ph) * np.cos(th) + r * np.cos(ph) * np.cos(th)


def equivalent_airspeed_mps(fl: dict) -> np.ndarray:
    """Equivalent airspeed sqrt(2 q_bar / rho_0) [m/s]."""
    return np.sqrt(2.0 * fl["dynamic_pressure_pa"] / RHO0)


# ---------------------------------------------------------------- recovery conditions


def unstalled(task, fl) -> np.ndarray:
    """alpha below the stall margin (the recovered alpha)."""
    return fl["alpha_rad"] < task.limits.alpha_recovered_rad


def wings_level(task, fl) -> np.ndarray:
    """|bank| within ``recovered_bank_deg``."""
    return np.abs(fl["roll_rad"]) <= math.radians(task.config["recovered_bank_deg"])


def level_or_climbing(task, fl) -> np.ndarray:
    """Flight path at or above level (climb rate >= 0)."""
    return fl["climb_rate_mps"] >= 0.0


def rates_small(task, fl) -> np.ndarray:
    """Every body rate within ``recovered_rate_deg_s``."""
    return np.max(np.abs(fl["rates_rad_s"]), axis=1) <= math.radians(
        task.config["recovered_rate_deg_s"])


RECOVERY_CONDITIONS = (unstalled, wings_level, level_or_climbing, rates_small)


# ---------------------------------------------------------------- termination rules


def overspeed_vne(task, fl) -> np.ndarray:
    """Equivalent airspeed above the never-exceed speed."""
    return equivalent_airspeed_mps(fl) > task.vne_mps


def load_limit(task, fl) -> np.ndarray:
    """Normal load factor outside the category's limits."""
    n = fl["load_factor"]
    return (n > task.limits.load_factor_max) | (n < task.limits.load_factor_min)


def height_loss_limit(task, fl) -> np.ndarray:
    """More than ``max_height_loss_m`` below the hand-over altitude."""
    return task.handover_altitude - fl["altitude_m"] > task.config["max_height_loss_m"]


def secondary_stall(task, fl) -> np.ndarray:
    """alpha back above the stall alpha after the wing had been unstalled for 1 s."""
    return task.armed & (fl["alpha_rad"] > task.limits.alpha_stall_rad)


def recovered(task, fl) -> np.ndarray:
    """The recovery conditions have held for ``hold_seconds`` (success)."""
    return task.hold_time >= task.config["hold_seconds"] - 1e-9


RECOVERY_RULES = (("numerical_failure", numerical_failure), ("ground", ground_contact),
                  ("overspeed", overspeed_vne), ("load_limit", load_limit),
                  ("height_loss", height_loss_limit), ("secondary_stall", secondary_stall),
                  ("recovered", recovered))
FAILURES = tuple(name for name, _ in RECOVERY_RULES if name != "recovered")


# ---------------------------------------------------------------- reward terms


def height_loss_term(new_loss_m, weight):
    """-weight per metre of new height lost (below the lowest point so far)."""
    return -weight * new_loss_m


def limit_margin_term(fraction, weight):
    """-weight * (excess / 20 % of the limit)^2 once ``fraction`` (value / limit) passes 0.8;
    zero within 80 % of the limit."""
    return -weight * (np.maximum(fraction - 0.8, 0.0) / 0.2) ** 2


def smoothness_term(actions, previous, weight):
    """-weight * |action - previous action|^2."""
    return -weight * np.sum((actions - previous) ** 2, axis=1)


def success_term(success, bonus):
    """+bonus on the step that completes the recovery."""
    return bonus * success


def failure_term(failed, penalty):
    """-penalty on the step that ends the episode in a failure."""
    return -penalty * failed


class RecoveryTask(Task):
    """Shared machinery; subclasses set ``category`` and ``entry_phases``."""

    extra_observation = RECOVERY_OBSERVATION

    def __init__(self, core, config):
        super().__init__(core, config)
        b = core.num_aircraft
        ac = core.aircraft
        self.limits = flight_limits(ac, config["category"], config["stall_margin_cl_fraction"])
        vne = config["never_exceed_speed_mps"]
        self.vne_mps = self.limits.never_exceed_speed_mps if vne is None else float(vne)
        self.alpha_elevator_limit_rad = alpha_at_elevator_rad(
            ac, -math.radians(config["elevator_limit_deg"]))
        self._entry_sim = Simulator(ac, 1, thrust_mode=config["thrust_mode"],
                                    post_stall_solver=config["post_stall_solver"])
        wing = next((k for k, s in enumerate(ac.surfaces) if s.name == "wing"), 0)
        on_wing = self._entry_sim.strip_surface == wing
        y = self._entry_sim.strip_position_m[:, 1]
        self._wing_halves = (on_wing & (y < 0), on_wing & (y > 0))
        self._wing_half_strips = tuple((np.flatnonzero(h), int(h.sum()))
                                       for h in self._wing_halves)
        self.handover_altitude = np.zeros(b)
        self.lowest_altitude = np.zeros(b)
        self.hold_time = np.zeros(b)
        self.unstalled_time = np.zeros(b)
        self.armed = np.zeros(b, dtype=bool)
        self.secondary_stalls = np.zeros(b, dtype=int)
        self.recovered_at = np.full(b, np.nan)
        self.peak_load = np.zeros(b)
        self.peak_alpha = np.zeros(b)
        self.peak_speed = np.zeros(b)
        self.turn_angle = np.zeros(b)
        self.prev_action = np.zeros((b, 4))
        self.end_reason = [""] * b
        self.entry_history = [None] * b
        self.entry_plan = [None] * b

    # ------------------------------------------------------------ entry

    @abc.abstractmethod
    def entry_start(self, rng: np.random.Generator) -> tuple[dict, dict]:
        """(trim result, plan) of the entry's starting trim; the plan (a dict of the draws,
        ``altitude_m`` at least) is kept in ``entry_plan[i]``."""

    @abc.abstractmethod
    def entry_phases(self, rng: np.random.Generator, trim_result: dict,
                     plan: dict) -> tuple[tuple[EntryPhase, ...], object | None]:
        """The entry's phases after the trim and the entry's turbulence (a one-aircraft
        :class:`~stall_env.turbulence.DrydenTurbulence`) or None; adds its draws to
        ``plan``."""

    def check_starting_states(self):
        cfg = self.config
        banks = (0.0, math.radians(cfg.get("max_bank_deg", 0.0)) * cfg["curriculum_level"])
        for altitude in cfg["altitude_range_m"]:
            for bank in sorted(set(banks)):
                try:
                    self.trim_entry(altitude, bank, 0.0)
                except (TrimError, ValueError) as err:
                    names = "'altitude_range_m', 'entry_speed_factor'" + (
                        ", 'max_bank_deg' x 'curriculum_level'" if bank else "")
                    raise ConfigError(f"options {names}: no entry trim at {altitude:g} m, bank "
                                      f"{math.degrees(bank):g} deg ({err}); narrow the ranges"
                                      ) from None

    def trim_entry(self, altitude_m: float, bank_rad: float, heading_rad: float) -> dict:
        """Trimmed level flight (a level turn when banked) at ``entry_speed_factor`` times
        the trimmed stall speed at that altitude and load factor."""
        n = 1.0 / math.cos(bank_rad)
        rho = float(isa(altitude_m).density_kg_m3)
        speed = (self.config["entry_speed_factor"]
                 * stall_speed_mps(self.core.aircraft, rho, load_factor=n))
        turn_rate = GRAVITY * math.tan(bank_rad) / speed
        try:
            t = trim(self.core.aircraft, speed, altitude_m, turn_rate_rad_s=turn_rate,
                     simulator=self._entry_sim)
        except TrimError:  # engine too weak for the turn: a gliding turn, idle
            t = trim(self.core.aircraft, speed, altitude_m, turn_rate_rad_s=turn_rate,
                     unknowns=("alpha", "phi", "elevator", "aileron", "rudder", "speed"),
                     throttle=0.0, gamma_rad=-0.08, simulator=self._entry_sim)
        from ..rigid_body import quat_from_euler

        state = t["state"].copy()
        state[6:10] = quat_from_euler(t["phi_rad"], t["theta_rad"], heading_rad)
        return dict(t, state=state)

    def fly_entry(self, i: int, rng: np.random.Generator):
        """Fly the entry of aircraft ``i``; returns the hand-over InitialCondition (the
        plan in ``entry_plan[i]``, the time history in ``entry_history[i]``)."""
        t_result, plan = self.entry_start(rng)
        phases, turbulence = self.entry_phases(rng, t_result, plan)
        initial, history = self.fly_phases(t_result, phases, plan, rng, turbulence)
        self.entry_history[i] = history
        self.entry_plan[i] = plan
        return initial

    def fly_phases(self, t_result: dict, phases, plan: dict, rng=None, turbulence=None):
        """Fly ``phases`` from the trim ``t_result`` with the entry simulator; returns the
        final InitialCondition and the time history (dict of arrays at the agent rate:
        ``time_s``, ``phase``, ``alpha_rad``, ``altitude_m``, ``airspeed_mps``,
        ``yaw_rate_rad_s``, ``roll_rate_rad_s``, ``bank_rad``, ``load_factor``, and the
        stalled fraction of the left and right wing halves). Adds ``entry_seconds`` to
        ``plan``."""
        from .base import InitialCondition

        sim, core = self._entry_sim, self.core
        names = sim.control_names
        idx = [names.index(n) for n in ("elevator", "aileron", "rudder")]
        sim.place(0, t_result["state"], t_result["aero_state"])
        c = t_result["controls"]
        surf = np.array([[c["elevator"], c["aileron"], c["rudder"]]])
        cfg = self.config
        tau = cfg["actuator_time_constant_s"]
        rate = math.radians(cfg["actuator_rate_limit_deg_s"])
        dt = core.dt_physics
        limit_e = math.radians(cfg["elevator_limit_deg"])
        limit_a = math.radians(cfg["aileron_limit_deg"])
        record_every = core.n_substeps
        inputs = sim.new_inputs()  # filled in place each physics step
        deflection, throttle, gust = inputs.deflection_rad, inputs.throttle, inputs.gust_body
        taus, rates = np.full(3, float(tau)), np.full(3, rate)
        path = np.zeros((1, 3, 3))
        cmd = np.zeros((1, 3))
        hist = {k: [] for k in ("time_s", "phase", "alpha_rad", "altitude_m", "airspeed_mps",
                                "yaw_rate_rad_s", "roll_rate_rad_s", "bank_rad",
                                "load_factor", "stalled_left", "stalled_right")}
        t_total, k = 0.0, 0
        if turbulence is not None:
            turbulence.reset(rng, altitude_m=np.array([plan["altitude_m"]]))
        n_lo, n_hi = self.limits.load_factor_min, self.limits.load_factor_max
        kp, ki, kq = SPEED_LAW_GAINS
        elevator_cmd, aileron_cmd = float(surf[0, 0]), float(surf[0, 1])
        k_phi, k_p = BANK_HOLD_GAINS
        done = False
        for p_index, ph in enumerate(phases):
            t_phase, integral = 0.0, 0.0
            start_cmd = elevator_cmd
            v0 = _norm3(sim.states[0, 3:6])
            throttle[0] = ph.throttle
            bank0 = _bank(sim.states[0])
            if ph.aileron_mode == "add":
                aileron_cmd += ph.aileron_rad
            elif ph.aileron_mode == "set":
                aileron_cmd = ph.aileron_rad
            for _ in range(int(round(ph.duration_s / dt))):
                s = sim.states[0]
                if ph.deceleration_mps2 > 0.0:   # speed law: pull when faster than planned
                    error = _norm3(s[3:6]) - (v0 - ph.deceleration_mps2 * t_phase)
                    integral += error * dt
                    elevator_cmd = start_cmd - kp * error - ki * integral + kq * s[11]
                else:
                    frac = 1.0 if ph.ramp_s <= 0 else min(t_phase / ph.ramp_s, 1.0)
                    elevator_cmd = start_cmd + frac * (ph.elevator_rad - start_cmd)
                elevator_cmd = min(max(elevator_cmd, -limit_e), limit_e)
                if ph.aileron_mode == "hold_bank":
                    aileron_cmd = ph.aileron_rad - k_phi * math.remainder(
                        _bank(s) - bank0, 2 * math.pi) - k_p * s[10]
                aileron_cmd = min(max(aileron_cmd, -limit_a), limit_a)
                cmd[0, 0], cmd[0, 1], cmd[0, 2] = elevator_cmd, aileron_cmd, ph.rudder_rad
                if turbulence is not None and k % record_every == 0:
                    gust[:] = turbulence.step(rng, np.array([max(_norm3(s[3:6]), 1.0)]),
                                              np.array([max(-s[2], 1.0)]),
                                              record_every * dt)
                actuator_path_kernel(surf[0], cmd[0], dt, taus, rates, path[0])
                deflection[:, :, idx] = path
                sim.step_prepared(inputs, dt, 1)
                surf = path[:, 2].copy()
                t_phase += dt
                t_total += dt
                k += 1
                s = sim.states[0]
                alpha = math.atan2(s[5], s[3])
                n = -sim.accel[0, 2] / GRAVITY
                if k % record_every == 0:
                    self._record(hist, t_total, p_index, s, alpha, n)
                if ph.stop_alpha_rad is not None and alpha >= ph.stop_alpha_rad:
                    break
                if ph.stop_bank_change_rad is not None and abs(math.remainder(
                        _bank(s) - bank0, 2 * math.pi)) > ph.stop_bank_change_rad:
                    break
                # guard the hand-over: never give the agent a state already past a limit
                rho = isa_kernel(max(-s[2], -1000.0), 0.0)[2]
                eas = math.sqrt(s[3] * s[3] + s[4] * s[4] + s[5] * s[5]) * math.sqrt(rho / RHO0)
                if (n > 0.7 * n_hi or n < 0.7 * n_lo or eas > 0.8 * self.vne_mps
                        or -s[2] < plan["altitude_m"] - 0.5 * cfg["max_height_loss_m"]):
                    done = True
                    break
            if done:
                break
        plan["entry_seconds"] = t_total
        initial = InitialCondition(
            state=sim.states[0].copy(),
            surfaces_rad=tuple(surf[0]), throttle=phases[-1].throttle,
            aero_state=sim.post_stall_state(0))
        return initial, {k: np.array(v) for k, v in hist.items()}

    def _record(self, hist, t, phase, s, alpha, n):
        from ..rigid_body import euler_from_quat_kernel

        euler = np.empty(3)
        euler_from_quat_kernel(s[6:10] / np.linalg.norm(s[6:10]), euler)
        stalled = self._entry_sim.stalled[0]
        (left, n_left), (right, n_right) = self._wing_half_strips
        for key, value in (("time_s", t), ("phase", phase), ("alpha_rad", alpha),
                           ("altitude_m", -s[2]), ("airspeed_mps", _norm3(s[3:6])),
                           ("yaw_rate_rad_s", s[12]), ("roll_rate_rad_s", s[10]),
                           ("bank_rad", float(euler[0])), ("load_factor", n),
                           ("stalled_left", np.count_nonzero(stalled[left]) / n_left),
                           ("stalled_right", np.count_nonzero(stalled[right]) / n_right)):
            hist[key].append(value)

    def initial_condition(self, i, rng):
        initial = self.fly_entry(i, rng)
        h = -initial.state[2]
        self.handover_altitude[i] = h
        self.lowest_altitude[i] = h
        self.hold_time[i] = 0.0
        self.unstalled_time[i] = 0.0
        self.armed[i] = False
        self.secondary_stalls[i] = 0
        self.recovered_at[i] = np.nan
        self.peak_load[i] = -np.inf
        self.peak_alpha[i] = -np.inf
        self.peak_speed[i] = 0.0
        self.turn_angle[i] = 0.0
        self.prev_action[i] = 0.0
        self.end_reason[i] = ""
        return initial

    # ------------------------------------------------------------ per step

    def observation(self, fl):
        return np.column_stack([fl["altitude_m"] - self.handover_altitude,
                                fl["alpha_rad"] - self.limits.alpha_stall_rad,
                                vertical_rotation_rate(fl), self.hold_time])

    def termination_rules(self):
        return RECOVERY_RULES

    def _update_recovery(self, fl):
        """Advance the hold and secondary-stall bookkeeping (once per step, before the
        termination rules read them)."""
        dt = self.core.dt_agent
        ok = np.ones(self.core.num_aircraft, dtype=bool)
        for condition in RECOVERY_CONDITIONS:
            ok &= condition(self, fl)
        self.hold_time = np.where(ok, self.hold_time + dt, 0.0)
        below = unstalled(self, fl)
        self.unstalled_time = np.where(below, self.unstalled_time + dt, 0.0)
        self.armed |= self.unstalled_time >= 1.0 - 1e-9
        restalled = self.armed & (fl["alpha_rad"] > self.limits.alpha_stall_rad)
        self.secondary_stalls += restalled

    def termination(self, fl):
        """The rules of :data:`RECOVERY_RULES`, after this step's bookkeeping (hold time,
        secondary stalls, new height lost, peaks, turns). The envs call it once per step,
        before :meth:`reward`, which reads the new height lost and the end reasons."""
        self._update_recovery(fl)
        new_loss = np.maximum(self.lowest_altitude - fl["altitude_m"], 0.0)
        self._new_loss = new_loss
        self.lowest_altitude = np.minimum(self.lowest_altitude, fl["altitude_m"])
        self.peak_load = np.maximum(self.peak_load, fl["load_factor"])
        self.peak_alpha = np.maximum(self.peak_alpha, fl["alpha_rad"])
        self.peak_speed = np.maximum(self.peak_speed, fl["airspeed_mps"])
        self.turn_angle += vertical_rotation_rate(fl) * self.core.dt_agent
        done, reasons = super().termination(fl)
        for i in np.nonzero(done)[0]:
            self.end_reason[i] = reasons[i]
            if reasons[i] == "recovered":
                self.recovered_at[i] = (self.core.steps[i] * self.core.dt_agent
                                        - self.config["hold_seconds"])
        return done, reasons

    def reward(self, fl, actions, terminated):
        cfg, lim = self.config, self.limits
        success = np.array([r == "recovered" for r in self.end_reason]) & terminated
        failed = terminated & ~success
        n = fl["load_factor"]
        load_fraction = np.maximum(n / lim.load_factor_max, n / lim.load_factor_min)
        terms = dict(
            height_loss=height_loss_term(self._new_loss, cfg["height_loss_weight"]),
            load_margin=limit_margin_term(load_fraction, cfg["limit_margin_weight"]),
            speed_margin=limit_margin_term(equivalent_airspeed_mps(fl) / self.vne_mps,
                                           cfg["limit_margin_weight"]),
            smoothness=smoothness_term(actions, self.prev_action, cfg["effort_weight"]),
            success=success_term(success, cfg["success_bonus"]),
            failure=failure_term(failed, cfg["termination_penalty"]))
        self.prev_action = actions.copy()
        return sum(terms.values()), terms

    def targets(self, i):
        lim = self.limits
        return dict(handover_altitude_m=float(self.handover_altitude[i]),
                    alpha_stall_rad=lim.alpha_stall_rad,
                    alpha_recovered_rad=lim.alpha_recovered_rad,
                    recovered_bank_rad=math.radians(self.config["recovered_bank_deg"]),
                    recovered_rate_rad_s=math.radians(self.config["recovered_rate_deg_s"]),
                    load_factor_max=lim.load_factor_max, load_factor_min=lim.load_factor_min,
                    never_exceed_speed_mps=self.vne_mps,
                    stall_speed_mps=lim.stall_speed_mps,
                    hold_seconds=float(self.config["hold_seconds"]))

    def episode_metrics(self, i):
        reason = self.end_reason[i]
        return dict(is_success=reason == "recovered",
                    height_lost_m=float(self.handover_altitude[i] - self.lowest_altitude[i]),
                    time_to_recover_s=float(self.recovered_at[i]),
                    peak_load_factor=float(self.peak_load[i]),
                    peak_alpha_deg=float(math.degrees(self.peak_alpha[i])),
                    peak_speed_mps=float(self.peak_speed[i]),
                    secondary_stalls=float(self.secondary_stalls[i]),
                    turns_after_handover=float(abs(self.turn_angle[i]) / (2 * math.pi)))
