"""Where an agent step's time goes: one aero evaluation by stage, and a single env's step by
part.

Usage: python benchmarks/step_breakdown.py [--steps 400] [--write-docs]

1. The compiled aero evaluation (``aero_kernel``) of c172p and sutton_ga, in attached flow
   (alpha 4 deg) and in a developed stall (alpha 25 deg, beta 5 deg), reached quasi-statically:
   microseconds per evaluation while the state drifts slowly (alpha +-0.2 deg, as between
   RK4 stages; compiled loop, no dispatch) with the decambering iterations it takes, and
   each stage timed alone at the converged solution (the decambering then only checks its
   residual). The difference between the drifting evaluation and the sum of the stages is
   what the decambering's iterations cost.
2. StallRecovery-v0 as a single env (its defaults: no turbulence, no sensor noise), placed
   in trimmed level flight at 1.5 times the stall speed (zero action) or at alpha 25 deg
   (full aft stick, idle) as benchmarks/speed.py does, profiled over ``--steps`` agent
   steps (cProfile, which slows Python about 1.5x, so the shares of the compiled parts are
   lower bounds): milliseconds per step by part.

3. The same evaluation at its solution, and its force forms, with the model's arrays in the
   caches and after 4 MB of other data has passed through them; the forms also from a
   single-precision copy of their quadratic coefficients (a measured option, not what the
   model uses), with the largest change of the near-field loads it makes.

``--write-docs`` writes the tables into docs/performance.md.
"""

from __future__ import annotations

import argparse
import cProfile
import math
import pstats
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
DOC = ROOT / "docs" / "performance.md"

from stall_env import load_aircraft  # noqa: E402
from stall_env.aero import model as aero  # noqa: E402
from stall_env.aero.body import body_loads  # noqa: E402
from stall_env.aero.decamber import DECAMBER_ROBUST, decamber_solve  # noqa: E402
from stall_env.aero.kinematics import strip_local_flow  # noqa: E402
from stall_env.aero.loads import add_section_loads, lifting_force_moment  # noqa: E402
from stall_env.aero.sections import section_coefficients  # noqa: E402
from stall_env.aero.shielding import apply_tail_shielding  # noqa: E402

CASES = (("attached", 4.0, 0.0), ("stall", 25.0, 5.0))
SPEED_MPS, RHO, OMEGA = 50.0, 1.225, np.array([0.05, 0.02, 0.05])


@njit(cache=True)
def _drift(n, arr, alpha_rad, beta_rad, omega, rho, dfl, cg, st, ws, f, m, d):
    """n evaluations along a slow alpha drift; returns the decambering iterations."""
    iters = 0.0
    ca, sb = math.cos(beta_rad), math.sin(beta_rad)
    v = np.empty(3)
    for k in range(n):
        a = alpha_rad + math.radians(0.2) * math.sin(0.05 * k)
        v[0] = SPEED_MPS * math.cos(a) * ca
        v[1] = SPEED_MPS * sb
        v[2] = SPEED_MPS * math.sin(a) * ca
        aero.aero_kernel(arr, DECAMBER_ROBUST, v, omega, rho, dfl, cg, st, ws, f, m, d)
        iters += d.iterations
    return iters / n


@njit(cache=True)
def _stage(n, which, arr, v, omega, rho, dfl, st, ws, d):
    sp = arr.sections
    for _ in range(n):
        if which == 0:
            strip_local_flow(arr.strip_point, arr.normal, arr.forward, arr.hinge_forward,
                             arr.alpha0, v, omega, ws.speed, ws.theta, ws.v_normal, ws.v_chord,
                             ws.v_hinge)
            apply_tail_shielding(arr.shielding, arr.strip_point, v, omega, ws.theta, ws.speed,
                                 ws.v_normal, ws.v_chord, ws.v_hinge, ws.q_ratio)
        elif which == 1:
            decamber_solve(arr, DECAMBER_ROBUST, ws, dfl, omega, st, d)
        elif which == 2:
            for j in range(arr.chord.shape[0]):
                _, cd, cm = section_coefficients(sp.alpha_rad, sp.n_knots, sp.cl_coef,
                                                 sp.cd_coef, sp.cm_coef, arr.section[j],
                                                 ws.alpha_eff[j])
                ws.cd[j] = cd
                ws.cm[j] = cm
        elif which == 3:
            lifting_force_moment(arr.mode_vector, arr.mode_point_vector, arr.mode_dot,
                                 arr.mode_cross, arr.quadratic, ws.x, v, omega, rho,
                                 ws.force_ref, ws.moment_ref, ws.mode_point_sum,
                                 ws.mode_cross_sum)
        elif which == 4:
            add_section_loads(arr.strip_quarter_chord, arr.span, arr.normal, arr.forward,
                              arr.area, arr.chord, ws.speed, ws.v_normal, ws.v_chord, ws.cd,
                              ws.cm, rho, ws.force_ref, ws.moment_ref)
        else:
            body_loads(arr.body, v, omega, rho, ws.force_ref, ws.moment_ref)


#: (the lagged separation, off for these aircraft, is not timed)
STAGES = ("local flow and tail shielding", "decambering at its solution (residual check)",
          "section drag and moment (table lookups)",
          "near-field force forms (6 quadratic forms in the mode amplitudes)",
          "section loads", "body components")


def _timed(fn, *args, seconds=0.3):
    fn(10, *args)
    n, start = 200, time.perf_counter()
    fn(n, *args)
    per = (time.perf_counter() - start) / n
    n = max(200, int(seconds / max(per, 1e-9)))
    start = time.perf_counter()
    out = fn(n, *args)
    return (time.perf_counter() - start) / n * 1e6, out


def evaluation_breakdown(aircraft_name: str, alpha_deg: float, beta_deg: float) -> dict:
    model = aero.aero_model(load_aircraft(aircraft_name))
    arr = model.arrays
    st, ws, diag = aero.make_aero_state(model), aero.make_workspace(model), aero.make_diagnostics()
    f, m, cg = np.zeros(3), np.zeros(3), np.zeros(3)
    dfl = np.zeros(len(model.control_names))
    for a in np.linspace(0.0, alpha_deg, 30):  # reach the branch quasi-statically
        aero.aero_kernel(arr, DECAMBER_ROBUST, aero.body_velocity(
            SPEED_MPS, math.radians(a), math.radians(beta_deg)), OMEGA, RHO, dfl, cg, st, ws, f,
            m, diag[0])
    a_rad, b_rad = math.radians(alpha_deg), math.radians(beta_deg)
    drift_us, iters = _timed(_drift, arr, a_rad, b_rad, OMEGA, RHO, dfl, cg, st, ws, f, m,
                             diag[0])
    v = aero.body_velocity(SPEED_MPS, a_rad, b_rad)
    for _ in range(5):  # converge at one state
        aero.aero_kernel(arr, DECAMBER_ROBUST, v, OMEGA, RHO, dfl, cg, st, ws, f, m, diag[0])
    stages = [_timed(_stage, k, arr, v, OMEGA, RHO, dfl, st, ws, diag[0])[0]
              for k in range(len(STAGES))]
    return dict(strips=model.n_strips, modes=arr.quadratic.shape[1], drift_us=drift_us,
                iterations=iters, stages=stages)


def evaluation_table() -> str:
    cols = [(name, case) for name in ("c172p", "sutton_ga") for case in CASES]
    res = [evaluation_breakdown(name, a, b) for name, (_, a, b) in cols]
    head = ("| microseconds per evaluation | "
            + " | ".join(f"{n} {c[0]} ({r['strips']} strips, {r['modes']} modes)"
                         for (n, c), r in zip(cols, res, strict=True))
            + " |\n| :--- |" + " ---: |" * len(cols) + "\n")
    rows = ["| evaluation along a slow drift (as between RK4 stages) | "
            + " | ".join(f"{r['drift_us']:.1f}" for r in res) + " |",
            "| its decambering iterations | "
            + " | ".join(f"{r['iterations']:.1f}" for r in res) + " |"]
    for k, stage in enumerate(STAGES):
        rows.append(f"| {stage} | " + " | ".join(f"{r['stages'][k]:.1f}" for r in res) + " |")
    rows.append("| decambering iterations and the rest (drift minus the stages) | "
                + " | ".join(f"{r['drift_us'] - sum(r['stages']):.1f}" for r in res) + " |")
    return head + "\n".join(rows) + "\n"


EVICT_BYTES = 4 * 1024 * 1024  # more than this machine's second-level cache per core


@njit(cache=True)
def _evict(n, junk):
    for _ in range(n):
        for i in range(junk.shape[0]):
            junk[i] += 1e-9


@njit(cache=True)
def _at_solution(n, arr, v, omega, rho, dfl, cg, st, ws, f, m, d, junk, evict):
    for _ in range(n):
        if evict:
            _evict(1, junk)
        aero.aero_kernel(arr, DECAMBER_ROBUST, v, omega, rho, dfl, cg, st, ws, f, m, d)


@njit(cache=True)
def _forms_loop(n, arr, quadratic, ws, v, omega, rho, junk, evict):
    """lifting_force_moment with the force forms ``quadratic`` (the model's, or a copy in
    another precision: numba compiles it for that type)."""
    for _ in range(n):
        if evict:
            _evict(1, junk)
        lifting_force_moment(arr.mode_vector, arr.mode_point_vector, arr.mode_dot,
                             arr.mode_cross, quadratic, ws.x, v, omega, rho, ws.force_ref,
                             ws.moment_ref, ws.mode_point_sum, ws.mode_cross_sum)


def cache_breakdown(aircraft_name: str) -> dict:
    """Attached flow (alpha 4 deg): the evaluation at its solution and its near-field force
    forms with the model's arrays in the caches and after EVICT_BYTES of other data; the
    forms also from a single-precision copy (not what the model uses), with the largest
    change of the near-field force and moment it makes, relative to their size, along a
    30-to-4-deg sweep."""
    model = aero.aero_model(load_aircraft(aircraft_name))
    arr = model.arrays
    st, ws, diag = aero.make_aero_state(model), aero.make_workspace(model), aero.make_diagnostics()
    f, m, cg = np.zeros(3), np.zeros(3), np.zeros(3)
    dfl = np.zeros(len(model.control_names))
    q64, q32 = arr.quadratic, arr.quadratic.astype(np.float32)
    change = 0.0
    for a in np.linspace(30.0, 4.0, 53):
        v = aero.body_velocity(SPEED_MPS, math.radians(a), 0.0)
        aero.aero_kernel(arr, DECAMBER_ROBUST, v, OMEGA, RHO, dfl, cg, st, ws, f, m, diag[0])
        loads = []
        for q in (q64, q32):
            _forms_loop(1, arr, q, ws, v, OMEGA, RHO, np.zeros(1), False)
            loads.append(np.r_[ws.force_ref, ws.moment_ref])
        change = max(change, float(np.abs(loads[1] - loads[0]).max()
                                   / np.abs(loads[0]).max()))
    junk = np.ones(EVICT_BYTES // 8)
    sweep_us, _ = _timed(_evict, junk)

    def hot_cold(fn, *args):
        return (_timed(fn, *args, junk, False)[0], _timed(fn, *args, junk, True)[0] - sweep_us)

    return dict(evaluation=hot_cold(_at_solution, arr, v, OMEGA, RHO, dfl, cg, st, ws, f, m,
                                    diag[0]),
                forms64=hot_cold(_forms_loop, arr, q64, ws, v, OMEGA, RHO),
                forms32=hot_cold(_forms_loop, arr, q32, ws, v, OMEGA, RHO), change=change,
                kib=(q64.nbytes / 1024, q32.nbytes / 1024))


def cache_table() -> str:
    names = ("c172p", "sutton_ga")
    res = [cache_breakdown(n) for n in names]
    head = ("| microseconds, attached flow (alpha 4 deg) | "
            + " | ".join(f"{n} in the caches | {n} after {EVICT_BYTES // 2**20} MB of other data"
                         for n in names) + " |\n| :--- |" + " ---: |" * 4 + "\n")
    kib64 = " / ".join(f"{r['kib'][0]:.0f}" for r in res)
    kib32 = " / ".join(f"{r['kib'][1]:.0f}" for r in res)
    rows = []
    for key, label in (("evaluation", "whole evaluation at its solution"),
                       ("forms64", "near-field force forms as the model stores them "
                                   f"(double, {kib64} KiB of quadratic forms)"),
                       ("forms32", f"the same with the quadratic forms in single precision "
                                   f"({kib32} KiB; not used)")):
        rows.append(f"| {label} | "
                    + " | ".join(f"{r[key][0]:.1f} | {r[key][1]:.1f}" for r in res) + " |")
    rows.append("| single precision: largest change of the near-field force and moment, "
                "relative to their size (30-to-4-deg sweep) | "
                + " | ".join(f"{r['change']:.0e} | -" for r in res) + " |")
    return head + "\n".join(rows) + "\n"


#: parts of a single env's step: (label, functions whose cumulative time it is, by
#: file suffix and name); the compiled physics is step_batch's own time
PARTS = (("compiled physics (step_batch: RK4, aero, actuators)",
          (("stall_env/dynamics.py", "step_batch"),)),
         ("flight quantities (air_data: one compiled call)",
          (("stall_env/envs/core.py", "flight"),)),
         ("termination rules and bookkeeping", (("stall_env/envs/recovery.py", "termination"),)),
         ("reward terms", (("stall_env/envs/recovery.py", "reward"),)),
         ("observation", (("stall_env/envs/base.py", "observe"),)),
         ("info", (("stall_env/envs/base.py", "info"),)))


def _cumulative(stats, file_suffix: str, func: str) -> float:
    return sum(v[3] for (f, _, name), v in stats.stats.items()
               if f.endswith(file_suffix) and name == func)


def step_breakdown(regime: str, steps: int) -> tuple[float, list]:
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from speed import action_for, make_env, place_all, regime_states

    env, base = make_env("StallEnv/StallRecovery-v0", None)
    env.reset(seed=0)
    placed = regime_states(base.core, regime)
    action = action_for(regime, env.action_space.shape)
    place_all(env, regime, placed)
    for _ in range(20):
        env.step(action)
    place_all(env, regime, placed)
    prof = cProfile.Profile()
    prof.enable()
    for k in range(steps):
        out = env.step(action)
        if out[2] or out[3] or k % 100 == 99:
            prof.disable()
            place_all(env, regime, placed)
            base.core.steps[:] = 0
            base._needs_reset = False
            prof.enable()
    prof.disable()
    stats = pstats.Stats(prof)
    total = _cumulative(stats, "stall_env/envs/base.py", "step")
    parts = []
    for label, funcs in PARTS:
        t = sum((v[2] if name == "step_batch" else v[3]) for (f, _, name), v
                in stats.stats.items() for suffix, fn in funcs
                if f.endswith(suffix) and name == fn)
        parts.append((label, t))
    parts.append(("the rest (actions and input checks, step bookkeeping, dispatch)",
                  total - sum(t for _, t in parts)))
    return total / steps * 1e3, [(label, t / steps * 1e3, t / total) for label, t in parts]


def step_table(steps: int) -> str:
    res = {regime: step_breakdown(regime, steps) for regime in ("attached", "stall")}
    head = ("| part of a StallRecovery-v0 step (single env, under cProfile) | "
            + " | ".join(f"{r} [ms] | {r} share" for r in res)
            + " |\n| :--- |" + " ---: |" * 4 + "\n")
    rows = [f"| whole step | {res['attached'][0]:.3f} | 100 % | {res['stall'][0]:.3f} | 100 % |"]
    for k, (label, _, _) in enumerate(res["attached"][1]):
        a, s = res["attached"][1][k], res["stall"][1][k]
        rows.append(f"| {label} | {a[1]:.3f} | {100 * a[2]:.0f} % | {s[1]:.3f} | "
                    f"{100 * s[2]:.0f} % |")
    return head + "\n".join(rows) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=400)
    p.add_argument("--write-docs", action="store_true")
    args = p.parse_args(argv)
    evals = evaluation_table()
    caches = cache_table()
    steps = step_table(args.steps)
    print(evals, caches, steps, sep="\n")
    if args.write_docs:
        from doc_blocks import write_block

        write_block(DOC, "benchmarks/step_breakdown.py (evaluation)", evals)
        write_block(DOC, "benchmarks/step_breakdown.py (caches)", caches)
        write_block(DOC, "benchmarks/step_breakdown.py (step)", steps)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
