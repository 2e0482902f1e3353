"""Sweep as per-aircraft state: the sweep grid of loading bases, its interpolation against
bases built at the exact sweep, the symmetry of the skewed wing's cross-coupling, the
swinging wing's mass properties, and aircraft of one batch flying at their own sweeps."""

import math

import numpy as np
import pytest

from stall_env import load_aircraft
from stall_env.aero.model import aero_model
from stall_env.aero.sweep import (
    SWEEP_GRID_DEG,
    SweepModel,
    SweptSimulator,
    WingMass,
    coefficients_with_arrays,
    wing_mass_properties,
)

KEYS = ("CL", "CD", "Cm", "Cl", "Cn", "CY")


@pytest.fixture(scope="module")
def aircraft():
    return load_aircraft("skewed_wing_spacecraft")


@pytest.fixture(scope="module")
def sweep(aircraft):
    return SweepModel(aircraft)


def _coeffs(model, arrays, alpha_deg, beta_deg=0.0, post_stall=True):
    return coefficients_with_arrays(model, arrays, math.radians(alpha_deg), math.radians(beta_deg),
                                    speed_mps=150.0, rho_kg_m3=0.5, post_stall=post_stall)


def test_grid_bases_line_up_and_grid_angles_are_exact(sweep):
    assert sweep.n_strips == sweep.models[0].n_strips
    for angle, model in zip(SWEEP_GRID_DEG[:-1], sweep.models[:-1], strict=True):
        arr = sweep.arrays_at(angle)
        r1, r2 = _coeffs(model, arr, 6.0, 3.0), _coeffs(model, model.arrays, 6.0, 3.0)
        assert all(r1[k] == r2[k] for k in KEYS)


@pytest.mark.parametrize("sweep_deg", [25.0, 45.0, 65.0])
def test_interpolated_basis_matches_the_exact_basis(aircraft, sweep, sweep_deg):
    """Forces and moments over alpha and beta at sweeps midway between grid bases: the
    interpolated arrays against a basis built at the exact sweep. Measured: CL within 0.0015,
    the moments and side force within 0.0003 (docs/wing_deployment.md); the change across
    one grid interval is 10 to 50 times larger."""
    exact = aero_model(aircraft.with_pivot_angle("wing", sweep_deg))
    arr = sweep.arrays_at(sweep_deg)
    k = int(np.searchsorted(SWEEP_GRID_DEG, sweep_deg)) - 1
    lo, hi = sweep.models[k], sweep.models[k + 1]
    for alpha in (-4.0, 0.0, 4.0, 8.0, 12.0):
        for beta in (0.0, 4.0):
            r_int = _coeffs(exact, arr, alpha, beta)
            r_ex = _coeffs(exact, exact.arrays, alpha, beta)
            assert abs(r_int["CL"] - r_ex["CL"]) < 0.0025
            assert abs(r_int["CD"] - r_ex["CD"]) < 0.0005
            for key in ("Cm", "Cl", "Cn", "CY"):
                assert abs(r_int[key] - r_ex[key]) < 0.0006, key
    # the interval itself changes the lift far more than the interpolation error
    span = abs(_coeffs(lo, lo.arrays, 8.0)["CL"] - _coeffs(hi, hi.arrays, 8.0)["CL"])
    assert span > 0.02


def test_cross_coupling_is_odd_in_skew_and_longitudinal_is_even(aircraft):
    """Rolling and yawing moment and side force due to alpha change sign with the skew
    direction and vanish unskewed; lift, drag and pitching moment are even."""
    plus = aero_model(aircraft.with_pivot_angle("wing", 40.0))
    minus = aero_model(aircraft.with_pivot_angle("wing", -40.0))
    zero = aero_model(aircraft.with_pivot_angle("wing", 0.0))
    for alpha in (0.0, 6.0, 12.0):
        a, b = _coeffs(plus, plus.arrays, alpha), _coeffs(minus, minus.arrays, alpha)
        z = _coeffs(zero, zero.arrays, alpha)
        for key in ("Cl", "Cn", "CY"):
            assert a[key] == pytest.approx(-b[key], abs=1e-9)
            assert abs(z[key]) < 1e-9
        for key in ("CL", "CD", "Cm"):
            assert a[key] == pytest.approx(b[key], abs=1e-9)
    # the coupling derivatives (per deg of alpha) are non-zero when skewed ...
    d = {k: (_coeffs(plus, plus.arrays, 6.0)[k] - _coeffs(plus, plus.arrays, 2.0)[k]) / 4.0
         for k in ("Cl", "Cn", "CY")}
    assert abs(d["Cn"]) > 1e-4 and abs(d["CY"]) > 1e-4


def test_cross_coupling_vanishes_when_stowed(aircraft, sweep):
    """At 90 deg the wing lies on the body (shielded): no cross-coupling from it."""
    stowed = sweep.arrays_at(90.0)
    model = sweep.models[-1]
    half = sweep.arrays_at(45.0)
    for alpha in (4.0, 10.0):
        s = _coeffs(model, stowed, alpha)
        h = _coeffs(model, half, alpha)
        for key in ("Cl", "Cn", "CY"):
            assert abs(s[key]) < 0.2 * abs(h[key]) + 2e-4, key


@pytest.mark.parametrize("sweep_deg", [0.0, 30.0, 60.0, 80.0])
def test_decambering_converges_at_every_exposed_sweep(sweep, sweep_deg):
    model = sweep.models[0]
    arr = sweep.arrays_at(sweep_deg)
    for alpha in (14.0, 22.0, 30.0):
        r = _coeffs(model, arr, alpha)
        assert r["converged"] and all(np.isfinite(r[k]) for k in KEYS)
    lin = _coeffs(model, arr, 22.0, post_stall=False)
    post = _coeffs(model, arr, 22.0)
    if sweep_deg <= 60.0:  # the wing is stalled past 20 deg: lift below the linear model's
        assert post["CL"] < lin["CL"] - 0.01


@pytest.mark.parametrize("sweep_deg", [85.0, 90.0])
def test_shielded_wing_loads_stay_small_and_finite(sweep, sweep_deg):
    """Between 80 and 90 deg the stowing wing is shielded (its strips see the air's speed
    scaled by the exposure); the robust solver may end at its iteration limit there (a known
    limitation, docs/wing_deployment.md) but the loads stay finite and the wing's share of
    the lift is small against the exposed wing's."""
    model = sweep.models[0]
    arr = sweep.arrays_at(sweep_deg)
    stowed, exposed = sweep.arrays_at(90.0), sweep.arrays_at(80.0)
    for alpha in (6.0, 14.0, 22.0):
        r = _coeffs(model, arr, alpha)
        assert all(np.isfinite(r[k]) for k in KEYS) and r["max_residual"] < 1.0
        wing = abs(r["CL"] - _coeffs(model, stowed, alpha)["CL"])
        full = abs(_coeffs(model, exposed, alpha)["CL"] - _coeffs(model, stowed, alpha)["CL"])
        assert wing <= 0.5 * full + 1e-3


def test_wing_mass_properties_follow_the_rod(aircraft):
    w = WingMass(453.6, 8.827, 0.0, (10.038, 0.0, 0.60))
    rod = 453.6 * 8.827 ** 2 / 12.0
    stowed = wing_mass_properties(aircraft, w, 90.0)
    out = wing_mass_properties(aircraft, w, 0.0)
    mid = wing_mass_properties(aircraft, w, 45.0, sweep_rate_deg_s=-10.0)
    i0, i90 = out["inertia_kg_m2"], stowed["inertia_kg_m2"]
    np.testing.assert_allclose(i90, aircraft.mass.inertia_tensor_body, atol=1e-9)
    assert i0[0, 0] - i90[0, 0] == pytest.approx(rod, rel=1e-9)   # I_xx grows
    assert i90[1, 1] - i0[1, 1] == pytest.approx(rod, rel=1e-9)   # I_yy shrinks
    assert abs(mid["inertia_kg_m2"][0, 1]) == pytest.approx(rod / 2.0, rel=1e-9)  # I_xy
    assert abs(i0[0, 1]) < 1e-9 and abs(i90[0, 1]) < 1e-9
    # rates: d I / dt = d I / d sweep * sweep rate
    h = 0.01
    fd = (wing_mass_properties(aircraft, w, 45.0 + h)["inertia_kg_m2"]
          - wing_mass_properties(aircraft, w, 45.0 - h)["inertia_kg_m2"]) / (2 * h) * -10.0
    np.testing.assert_allclose(mid["inertia_dot_kg_m2_s"], fd, rtol=1e-6, atol=1e-6)
    assert mid["h_rel_kg_m2_s"][2] == pytest.approx(rod * math.radians(10.0))
    # a mass centre off the pivot moves the CG as the wing swings
    off = WingMass(453.6, 8.827, -0.1, (10.038, 0.0, 0.60))
    cg = wing_mass_properties(aircraft, off, 0.0)["cg_offset_m"]
    assert np.linalg.norm(cg) == pytest.approx(453.6 / aircraft.mass.mass_kg * 0.1 * math.sqrt(2))


def test_each_aircraft_of_a_batch_flies_at_its_own_sweep(sweep):
    """Two aircraft at 20 and 60 deg in one batch step exactly as each does alone."""
    from stall_env.analysis.trim import build_state

    x = np.zeros(14)
    x[:13] = build_state(170.0, math.radians(6.0), 0.0, 0.0, math.radians(-8.0), 0.0, 9000.0)
    cmd = np.zeros((2, 3))

    def fly(sweeps):
        sim = SweptSimulator(sweep, len(sweeps))
        for i, s in enumerate(sweeps):
            sim.sim.place(i, x)
            sim.set_sweep(i, s, -10.0, 0.1)
        for _ in range(5):
            sim.step_actuated(cmd[:len(sweeps)], np.zeros(len(sweeps)), 0.02, 5)
        return sim.sim.states.copy()

    both = fly([20.0, 60.0])
    np.testing.assert_array_equal(both[0], fly([20.0])[0])
    np.testing.assert_array_equal(both[1], fly([60.0])[0])
    assert not np.allclose(both[0], both[1])


def test_compiled_interpolation_is_the_lerp_of_the_grid_bases(sweep):
    """fill_arrays (compiled, in place) against the interpolation written out in numpy: each
    field the lerp of its two grid neighbours (unit vectors renormalised), the influence
    matrix' LU factors reproducing it, the own slopes of thesis eq. 2.22, every other field
    the lower grid basis'; a grid angle after an interpolated fill gives that basis exactly;
    the grid bases themselves are never written (no buffer shares their memory)."""
    import scipy.linalg

    from stall_env.aero.decamber import trajectory_slopes
    from stall_env.aero.sweep import _DECAMBERING_BUFFERS, _LERP_FIELDS, _UNIT_FIELDS

    def leaves(arr, prefix=""):
        for name in arr._fields:
            v = getattr(arr, name)
            if hasattr(v, "_fields"):
                yield from leaves(v, prefix + name + ".")
            elif isinstance(v, np.ndarray):
                yield prefix + name, v

    snapshot = [{k: v.copy() for k, v in leaves(m.arrays)} for m in sweep.models]
    arrays = sweep.new_arrays()
    buffers = ([getattr(arrays, n) for n in _LERP_FIELDS + _UNIT_FIELDS] + [arrays.exposure]
               + [getattr(arrays.decambering, n) for n in _DECAMBERING_BUFFERS])
    for sweep_deg in (63.0, 17.5, 45.0):
        arrays = sweep.fill_arrays(arrays, sweep_deg)
        k = int(np.searchsorted(sweep.grid_deg, sweep_deg)) - 1
        f = (sweep_deg - sweep.grid_deg[k]) / (sweep.grid_deg[k + 1] - sweep.grid_deg[k])
        lo, hi = sweep.models[k].arrays, sweep.models[k + 1].arrays
        for name in _LERP_FIELDS:
            want = (1.0 - f) * getattr(lo, name) + f * getattr(hi, name)
            np.testing.assert_allclose(getattr(arrays, name), want, rtol=0, atol=1e-14,
                                       err_msg=name)
        for name in _UNIT_FIELDS:
            v = (1.0 - f) * getattr(lo, name) + f * getattr(hi, name)
            np.testing.assert_allclose(getattr(arrays, name),
                                       v / np.linalg.norm(v, axis=1, keepdims=True),
                                       rtol=0, atol=1e-15, err_msg=name)
        dec = arrays.decambering
        g = (1.0 - f) * lo.decambering.influence + f * hi.decambering.influence
        np.testing.assert_array_equal(dec.influence, g)
        rhs = np.linspace(-1.0, 1.0, g.shape[0])
        np.testing.assert_allclose(scipy.linalg.lu_solve((dec.lu, dec.pivots), rhs),
                                   np.linalg.solve(g, rhs), rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(dec.own_slope, trajectory_slopes(g, dec.a0), rtol=1e-15)
        for name in ("chord", "area", "alpha0", "sections", "body"):
            assert getattr(arrays, name) is getattr(lo, name), name
        assert dec.averaging is lo.decambering.averaging
        assert np.all(arrays.exposure == 1.0)
    arrays = sweep.fill_arrays(arrays, float(sweep.grid_deg[3]))   # back on a grid angle
    grid = dict(leaves(sweep.models[3].arrays))
    for name, v in leaves(arrays):
        np.testing.assert_array_equal(v, grid[name], err_msg=name)
    arrays = sweep.fill_arrays(arrays, 88.0)            # the shielded range
    assert arrays.exposure.min() == pytest.approx(sweep.exposure(88.0))
    for m, snap in zip(sweep.models, snapshot, strict=True):
        for name, v in leaves(m.arrays):
            np.testing.assert_array_equal(v, snap[name], err_msg=name)
            assert not any(np.shares_memory(v, b) for b in buffers), name


def test_a_new_sweep_is_evaluated_afresh(sweep):
    """The kept end-of-step evaluation belongs to the arrays it was made with: a vehicle
    whose sweep stays reuses it in the next step; one whose arrays move to a new sweep
    evaluates its first stage afresh, even with its mass properties put back."""
    from stall_env.analysis.trim import build_state

    x = np.zeros(14)
    x[:13] = build_state(170.0, math.radians(6.0), 0.0, 0.0, math.radians(-8.0), 0.0, 9000.0)
    sim = SweptSimulator(sweep, 1)
    sim.sim.place(0, x)
    cmd = np.zeros((1, 3))

    def evaluations():
        return float(sim.step_actuated(cmd, np.zeros(1), 0.05, 2)["aero_evaluations"][0])

    sim.set_sweep(0, 58.0)
    assert evaluations() == 9.0
    sim.set_sweep(0, 58.0)
    assert evaluations() == 8.0
    saved = [p.copy() for p in sim.sim.params]
    sim.set_sweep(0, 50.0)
    for dst, src in zip(sim.sim.params, saved, strict=True):
        dst[...] = src  # only the aero arrays differ from the kept evaluation's
    assert evaluations() == 9.0
    assert evaluations() == 8.0
    # the inner simulator stepped on its own (the base arrays) keeps nothing of the vehicle's
    diag = sim.sim.step(np.zeros((1, len(sim.sim.control_names))), np.zeros(1), 0.05, 2)
    assert float(diag["aero_evaluations"][0]) == 9.0
    assert evaluations() == 9.0


def test_a_held_sweep_with_the_wings_mass_reuses_its_final_evaluation(sweep):
    """With the wing's own mass properties, a sweep held between steps leaves nothing the
    evaluation reads changed (the relative angular momentum at rest is +0.0, as the step
    leaves it), so the next step reuses the final evaluation."""
    from stall_env.analysis.trim import build_state

    x = np.zeros(14)
    x[:13] = build_state(170.0, math.radians(6.0), 0.0, 0.0, math.radians(-8.0), 0.0, 9000.0)
    sim = SweptSimulator(sweep, 1, wing=WingMass(453.6, 8.827, 0.0, (10.038, 0.0, 0.60)))
    sim.sim.place(0, x)
    counts = []
    for _ in range(3):
        sim.set_sweep(0, 58.0, 0.0, 0.1)
        sim.step_actuated(np.zeros((1, 3)), np.zeros(1), 0.05, 2)
        counts.append(float(sim.sim.diag["aero_evaluations"][0]))
    assert counts == [9.0, 8.0, 8.0]
