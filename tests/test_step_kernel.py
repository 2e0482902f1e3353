"""The compiled agent step: factorisation reuse, actuators inside the step, parallel batches,
and blow-ups that stay inside the undo path.

The references are the solver and the step as first validated: a fresh Newton factorisation
per step of the decambering solver (``reuse_factorisation=False``), the closed-form actuator
path of :mod:`stall_env.actuators` handed to :meth:`Simulator.step` one substep at a time,
and the serial batch loop.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from stall_env import load_aircraft
from stall_env.actuators import actuator_path_rad
from stall_env.aero import aero_coefficients
from stall_env.analysis import trim
from stall_env.dynamics import Simulator

DEG = math.pi / 180.0


@pytest.fixture(scope="module")
def ga():
    return load_aircraft("sutton_ga")


@pytest.fixture(scope="module")
def slow_trim(ga):
    return trim(ga, speed_mps=36.0)


def _stall_entry(ga, slow_trim, reuse, seconds=2.0, num_aircraft=1, threads=None):
    """Full aft elevator and some rudder from a slow trim: into and through the stall."""
    sim = Simulator(ga, num_aircraft, reuse_factorisation=reuse, threads=threads)
    for i in range(num_aircraft):
        sim.place(i, slow_trim["state"], slow_trim["aero_state"])
    names = sim.control_names
    command = np.zeros((num_aircraft, len(names)))
    command[:, names.index("elevator")] = -25.0 * DEG
    command[:, names.index("rudder")] = np.linspace(-10.0, 10.0, num_aircraft) * DEG
    throttle = np.full(num_aircraft, slow_trim["throttle"])
    stalled = 0.0
    for _ in range(int(round(seconds / 0.05))):
        sim.step_actuated(command, throttle, 0.01, 5)
        stalled = max(stalled, float(sim.aero_state.stalled.mean()))
    return sim, stalled


def test_kept_factorisation_flies_the_same_stall(ga, slow_trim):
    new, stalled = _stall_entry(ga, slow_trim, reuse=True)
    old, _ = _stall_entry(ga, slow_trim, reuse=False)
    assert stalled > 0.3  # the entry really stalls the wing
    # both solve the same equations to 1e-7 in cl; through a wing-dropping stall, where small
    # differences grow about e^(1.7 t), the trajectories stay within a few times what halving
    # the physics step changes (about 1e-3 m/s, 4e-4 rad/s here): far below what matters
    np.testing.assert_allclose(new.states[0, 3:6], old.states[0, 3:6], rtol=0, atol=1e-2)
    np.testing.assert_allclose(new.states[0, 6:13], old.states[0, 6:13], rtol=0, atol=2e-3)
    np.testing.assert_allclose(new.states[0, :3], old.states[0, :3], rtol=0, atol=1e-2)


def test_kept_factorisation_converges_as_often_to_the_same_solutions(ga):
    """Random cold states of the convergence benchmark's distribution (seeded)."""
    rng = np.random.default_rng(7)
    n = 150
    same = converged_new = converged_old = 0
    for _ in range(n):
        kwargs = dict(alpha_rad=rng.uniform(-math.pi, math.pi),
                      beta_rad=rng.uniform(-1.2, 1.2), p_hat=rng.uniform(-0.3, 0.3),
                      q_hat=rng.uniform(-0.1, 0.1), r_hat=rng.uniform(-0.3, 0.3),
                      controls=dict(zip(ga.control_names, rng.uniform(-0.44, 0.44, 3),
                                        strict=True)))
        a = aero_coefficients(ga, **kwargs)
        b = aero_coefficients(ga, reuse_factorisation=False, **kwargs)
        converged_new += a["converged"]
        converged_old += b["converged"]
        if a["converged"] and b["converged"]:
            same += all(abs(a[k] - b[k]) < 1e-4 for k in ("CX", "CY", "CZ", "Cl", "Cm", "Cn"))
    assert converged_new >= converged_old - 1
    assert converged_new >= 0.97 * n
    # several post-stall solutions can exist; nearly every state reaches the same one
    assert same >= 0.95 * min(converged_new, converged_old)


def test_actuators_inside_the_step_match_the_closed_form_path(ga, slow_trim):
    """One compiled call per agent step equals the substep-by-substep closed-form path."""
    a = Simulator(ga, 1)
    b = Simulator(ga, 1)
    for sim in (a, b):
        sim.place(0, slow_trim["state"], slow_trim["aero_state"])
    n_c = len(a.control_names)
    tau, rate = 0.05, math.radians(60.0)
    a.params.actuator_time_constant_s[:] = tau
    a.params.actuator_rate_limit_rad_s[:] = rate
    rng = np.random.default_rng(3)
    surface = np.zeros((1, n_c))
    for _ in range(10):
        command = rng.uniform(-0.3, 0.3, (1, n_c))
        a.step_actuated(command, np.array([0.5]), 0.01, 5)
        for _ in range(5):
            path = actuator_path_rad(surface, command, 0.01, tau, rate)
            b.step(path, np.array([0.5]), 0.01, 1)
            surface = path[:, 2]
        np.testing.assert_allclose(a.surface_rad, surface, atol=1e-13)
    np.testing.assert_allclose(a.states, b.states, rtol=1e-12, atol=1e-9)


def test_parallel_batch_is_bit_identical_to_serial(ga, slow_trim):
    serial, _ = _stall_entry(ga, slow_trim, True, seconds=0.5, num_aircraft=8, threads=1)
    parallel, _ = _stall_entry(ga, slow_trim, True, seconds=0.5, num_aircraft=8, threads=2)
    np.testing.assert_array_equal(serial.states, parallel.states)
    np.testing.assert_array_equal(serial.aero_state.decamber_rad,
                                  parallel.aero_state.decamber_rad)
    # and every aircraft is what it would be alone
    alone = Simulator(ga, 1, threads=1)
    alone.place(0, slow_trim["state"], slow_trim["aero_state"])
    names = alone.control_names
    command = np.zeros((1, len(names)))
    command[0, names.index("elevator")] = -25.0 * DEG
    command[0, names.index("rudder")] = -10.0 * DEG
    for _ in range(10):
        alone.step_actuated(command, np.array([slow_trim["throttle"]]), 0.01, 5)
    np.testing.assert_array_equal(alone.states[0], serial.states[0])


@pytest.mark.parametrize("rate_rad_s", [1e3, 1e6])
def test_a_blow_up_is_undone_and_flagged_not_raised(ga, slow_trim, rate_rad_s):
    sim = Simulator(ga, 1)
    state = slow_trim["state"].copy()
    state[10:13] = rate_rad_s
    sim.place(0, state)
    before = sim.states.copy()
    diag = sim.step_actuated(np.zeros((1, 3)), np.array([0.5]), 0.01, 5)
    assert np.all(np.isfinite(sim.states))
    if diag[0]["nonfinite"]:
        np.testing.assert_array_equal(sim.states, before)
    assert np.all(np.isfinite(sim.force)) or diag[0]["nonfinite"]


@pytest.mark.parametrize("entry", ["stall", "spin"])
def test_default_physics_rate_is_converged_through_a_stall_and_a_spin_entry(entry):
    """The envs' default 40 Hz RK4 (two substeps per 20 Hz agent step) against 400 Hz over
    4 s of the c172p's stall (full aft elevator, a little rudder) and spin entry (pro-spin
    controls held): centimetres, centimetres per second and milliradians per second, below
    the envs' own sensor noise, and the error falls as the step is halved."""
    ac = load_aircraft("c172p")
    t = trim(ac, speed_mps=30.0)

    def fly(hz):
        sim = Simulator(ac, 1)
        sim.place(0, t["state"], t["aero_state"])
        names = sim.control_names
        c = np.zeros((1, len(names)))
        c[0, names.index("elevator")] = -25.0 * DEG
        c[0, names.index("rudder")] = (-16.0 if entry == "spin" else -5.0) * DEG
        if entry == "spin":
            c[0, names.index("aileron")] = 10.0 * DEG
        throttle = np.array([0.0 if entry == "spin" else t["throttle"]])
        n = int(round(hz / 20.0))
        for _ in range(80):
            sim.step_actuated(c, throttle, 1.0 / hz, n)
        return sim.states[0].copy()

    ref, default, coarse = fly(400.0), fly(40.0), fly(20.0)
    error = np.abs(default - ref)
    assert error[:3].max() < 0.1 and error[3:6].max() < 0.05 and error[10:13].max() < 0.01
    assert np.abs(coarse - ref)[3:6].max() > 2.0 * error[3:6].max()


def _fly_keeping(ga, slow_trim, keep_final, gusts=False, steps=40, num_aircraft=2,
                 **options):
    """A stall entry with a command and a throttle that change every step. ``keep_final``
    False forgets the kept end-of-step evaluation before every step, so every first RK4
    stage is evaluated afresh (the reference); ``options`` go to the Simulator."""
    sim = Simulator(ga, num_aircraft, **options)
    for i in range(num_aircraft):
        sim.place(i, slow_trim["state"], slow_trim["aero_state"])
    names = sim.control_names
    rng = np.random.default_rng(0)
    record, evaluations, stalled = [], [], 0.0
    b = num_aircraft
    for k in range(steps):
        command = np.zeros((b, len(names)))
        command[:, names.index("elevator")] = -25.0 * DEG if k < 25 else rng.uniform(-10, 10) * DEG
        command[1, names.index("rudder")] = 10.0 * DEG * (k % 2)
        throttle = np.full(b, 0.2 + 0.3 * (k % 3))
        gust = rng.normal(0.0, 0.5, (b, 6)) * [1, 1, 1, 0.01, 0.01, 0.01] if gusts else None
        if not keep_final:
            sim._work.final.valid[:] = False
        diag = sim.step_actuated(command, throttle, 0.025, 2, gust_body=gust)
        evaluations.append(diag["aero_evaluations"].copy())
        stalled = max(stalled, float(sim.aero_state.stalled.mean()))
        fields = [f for f in diag.dtype.names if f != "aero_evaluations"]
        record.append([sim.states.copy(), sim.force.copy(), sim.moment.copy(),
                       sim.surface_rad.copy(), *[f.copy() for f in sim.aero_state],
                       *[diag[f].copy() for f in fields]])
    return record, np.array(evaluations), stalled


REUSE_CASES = {"robust": dict(), "gusts": dict(gusts=True),
               "separation lag": dict(separation_lag_chords=1.5),
               "no post-stall model": dict(post_stall=False),
               "threads": dict(num_aircraft=8, threads=4)}


@pytest.mark.parametrize("case", list(REUSE_CASES))
def test_reusing_the_final_evaluation_changes_no_bit(ga, slow_trim, case):
    """The next step's first RK4 stage, at the state where the last step ended, reuses that
    step's final evaluation (8 instead of 9 evaluations per agent step of two RK4 steps)
    only when nothing it reads has changed: through a stall with changing commands and
    throttle every state, load, post-stall state and diagnostic has the same bits as with
    every first stage evaluated afresh (with the separation lag, without the post-stall
    model, a threaded batch); changing gusts leave nothing to reuse."""
    options = REUSE_CASES[case]
    gusts = options.get("gusts", False)
    kept, evaluations, stalled = _fly_keeping(ga, slow_trim, True, **options)
    fresh, fresh_evaluations, _ = _fly_keeping(ga, slow_trim, False, **options)
    if case != "no post-stall model":
        assert stalled > 0.25  # the decambering is active: reuse past stall is exercised
    for a, b in zip(kept, fresh, strict=True):
        for x, y in zip(a, b, strict=True):
            np.testing.assert_array_equal(x, y)
    assert np.all(fresh_evaluations == 9)
    if gusts:
        assert np.all(evaluations == 9)
    else:  # the first step of a new simulator has nothing kept
        assert np.all(evaluations[0] == 9) and np.all(evaluations[1:] == 8)


def test_anything_changed_between_steps_is_evaluated_afresh(ga, slow_trim):
    """A changed state, mass property or post-stall state (here a force scale, a nudged
    speed, a forgotten decambering) means no reuse."""
    sim = Simulator(ga, 1)
    sim.place(0, slow_trim["state"], slow_trim["aero_state"])
    command = np.zeros((1, len(sim.control_names)))
    throttle = np.array([slow_trim["throttle"]])

    def evaluations():
        return float(sim.step_actuated(command, throttle, 0.025, 2)["aero_evaluations"][0])

    assert evaluations() == 9
    assert evaluations() == 8
    sim.params.force_scale[0, 2] = 1.01
    assert evaluations() == 9
    sim.states[0, 3] += 1e-9
    assert evaluations() == 9
    sim.aero_state.decamber_rad[0] = 0.0
    assert evaluations() == 9
    assert evaluations() == 8
    sim.derivative(0, sim.states[0], np.zeros(len(sim.control_names)), 0.5)
    assert evaluations() == 9


def test_prepared_inputs_step_as_the_checked_step(ga, slow_trim):
    """Simulator.step_prepared with inputs filled in place (the entry autopilots) flies the
    same bits as Simulator.step with the same values."""
    names = len(ga.control_names)

    def fly(prepared):
        sim = Simulator(ga, 1)
        sim.place(0, slow_trim["state"], slow_trim["aero_state"])
        inputs = sim.new_inputs()
        for k in range(30):
            path = np.zeros((1, 3, names))
            path[0, :, 0] = np.radians([-2.0 - 0.5 * k, -2.25 - 0.5 * k, -2.5 - 0.5 * k])
            throttle = np.array([0.3 + 0.01 * k])
            if prepared:
                inputs.deflection_rad[:] = path
                inputs.throttle[:] = throttle
                sim.step_prepared(inputs, 0.025)
            else:
                sim.step(path, throttle, 0.025)
        return sim.states.copy(), sim.force.copy(), sim.aero_state.decamber_rad.copy()

    for a, b in zip(fly(True), fly(False), strict=True):
        np.testing.assert_array_equal(a, b)


def test_the_stage_key_fills_exactly_its_declared_length(ga):
    """_stage_key writes without bounds checks: what it packs must be the length the kept
    evaluation's buffers are made with."""
    from stall_env.dynamics import _stage_key, final_stage_key_size

    sim = Simulator(ga, 2)
    inputs = sim.new_inputs()
    n = final_stage_key_size(len(sim.control_names), sim.model.n_strips)
    out = np.full(n + 5, np.nan)
    state = type(sim.aero_state)(*[f[1] for f in sim.aero_state])
    assert _stage_key(sim.states[1], inputs.deflection_rad[1, 0], inputs, sim.params, 1, state,
                      out) == n
    assert np.all(np.isfinite(out[:n])) and np.all(np.isnan(out[n:]))
    assert sim._work.final.key.shape == (2, n)
