"""Env steps per second of every registered task, attached flow and developed stall, beside
jsbgym's C172 task (JSBSim) when it is installed.

Usage: python benchmarks/speed.py [--seconds 3] [--batches 1 16 256] [--tasks ID ...]
           [--scaling] [--training] [--write-docs]

For each task: a single env (``gym.make``) and the native vector env
(``gym.make_vec(..., vectorization_mode="vector_entry_point")``) with B aircraft, in two
regimes (WingDeployment-v0, standalone: one, "deployment", whole episodes with zero action):

- attached: every aircraft placed in trimmed level flight at 1.5 times its 1-g stall speed,
  zero action (surfaces centred; the aircraft flies its own modes, attached);
- stall: every aircraft placed at alpha 25 deg, 30 deg nose up, at 1.1 times the stall speed,
  full aft stick and idle power held (a developed stall, decambering active at every stage).

With ``--scaling`` it also prints how the cost grows with the number of strips (sutton_ga
with its spanwise paneling scaled: microseconds per aerodynamic evaluation, attached and
stalled, warm-started, and the lift slope and CL_max against the validation paneling) and
with the batch size (compiled physics only, ``Simulator.step_actuated``, one and two
threads). With ``--training`` it steps the native vector env (B = 16) of every task as
training does, through whole episodes with a random-walk action and their autoresets, and
prints the share of the wall time that the resets (a recovery task's entry flight) take.

Each configuration is stepped for ``--seconds`` of wall-clock time after a warm-up (kernels
compiled and cached). Columns: env steps per second (aircraft x agent steps), simulated
seconds per wall-clock second (all aircraft together), the mean stalled fraction of the
strips and the fraction of RK4 stages whose post-stall solution converged. jsbgym's
``C172-HeadingControlTask-Shaping.STANDARD-NoFG-v0`` (agent step 0.2 s, JSBSim at 60 Hz)
runs in the same process with zero action. The machine's CPU is named. Rates are noisy on a
shared machine: compare rows of one run.
"""

from __future__ import annotations

import argparse
import math
import platform
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
from doc_blocks import write_block

import stall_env  # noqa: F401  (registers the environments)
from stall_env.analysis import trim
from stall_env.analysis.performance import stall_speed_mps
from stall_env.envs import ENVIRONMENTS, STANDALONE_ENVIRONMENTS
from stall_env.rigid_body import quat_from_euler

DOC = Path(__file__).resolve().parents[1] / "docs" / "performance.md"
SOURCE = "benchmarks/speed.py"
JSBGYM_ID = "C172-HeadingControlTask-Shaping.STANDARD-NoFG-v0"
WARMUP_STEPS = 10
STALL_ALPHA_DEG = 25.0
ALTITUDE_M = 2000.0


def cpu_name() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def regime_states(core, regime: str):
    """(state, aero_state or None) to place every aircraft of ``core`` in."""
    aircraft = core.aircraft
    v_stall = stall_speed_mps(aircraft)
    if regime == "attached":
        t = trim(aircraft, 1.5 * v_stall, ALTITUDE_M)
        return t["state"], t["aero_state"]
    speed = 1.1 * v_stall
    alpha = math.radians(STALL_ALPHA_DEG)
    state = np.zeros(core.sim.states.shape[1])
    state[2] = -ALTITUDE_M
    state[3], state[5] = speed * math.cos(alpha), speed * math.sin(alpha)
    state[6:10] = quat_from_euler(0.0, math.radians(30.0), 0.0)
    return state, None


def place_all(env, regime: str, placed: tuple) -> None:
    core = env.unwrapped.core if hasattr(env.unwrapped, "core") else env.core
    for i in range(core.num_aircraft):
        core.sim.place(i, placed[0], placed[1])


def action_for(regime: str, shape) -> np.ndarray:
    a = np.zeros(shape, dtype=np.float32)
    if regime == "stall":
        a[..., 0] = 1.0   # full aft stick (pilot convention: + nose up)
        a[..., 3] = -1.0  # idle
    return a


def _diag_stats(core):
    d = core.last_diag
    stages = 4 * core.n_substeps
    converged = 1.0 - float(np.mean(d["aero_unconverged_stages"])) / stages
    return float(core.sim.aero_state.stalled.mean()), converged


def make_env(env_id: str, batch: int | None):
    """The single env (``batch`` None) or the native vector env of B aircraft, and the base
    holding the batch (the single env's unwrapped env, or the vector env itself)."""
    if batch is None:
        env = gym.make(env_id)
        return env, env.unwrapped
    env = gym.make_vec(env_id, num_envs=batch, vectorization_mode="vector_entry_point")
    return env, env


def measure(env_id: str, batch: int | None, regime: str, seconds: float) -> dict:
    """Rates of one configuration; ``batch`` None is the single env."""
    env, base = make_env(env_id, batch)
    core = base.core
    start = time.perf_counter()
    env.reset(seed=0)
    reset_s = (time.perf_counter() - start) / core.num_aircraft
    placed = regime_states(core, regime)
    place_all(env, regime, placed)
    shape = env.action_space.shape
    action = action_for(regime, shape)
    stalled, converged, samples = 0.0, 0.0, 0
    steps = 0
    for _ in range(WARMUP_STEPS):
        env.step(action)
    place_all(env, regime, placed)
    start = time.perf_counter()
    while True:
        out = env.step(action)
        steps += 1
        s, c = _diag_stats(core)
        stalled, converged, samples = stalled + s, converged + c, samples + 1
        done = np.any(out[2]) or np.any(out[3])
        if done or steps % 200 == 0:  # keep every aircraft in its regime, without resets
            place_all(env, regime, placed)
            _undo_episode_end(env, core)
        if time.perf_counter() - start > seconds:
            break
    wall = time.perf_counter() - start
    env.close()
    n = 1 if batch is None else batch
    rate = steps * n / wall
    return dict(steps_per_s=rate, sim_s_per_s=rate * core.dt_agent,
                stalled=stalled / samples, converged=converged / samples,
                agent_hz=1.0 / core.dt_agent, physics_hz=1.0 / core.dt_physics,
                reset_ms=1e3 * reset_s)


def _compile_standalone(env_id: str) -> None:
    """Fly one whole episode first, so that no kernel is compiled (or loaded from the cache)
    inside a timed window: the standalone env's first interpolation of the swept wing comes
    only once the deployment starts, after the warm-up steps."""
    env = gym.make(env_id)
    env.reset(seed=0)
    action = np.zeros(env.action_space.shape, dtype=np.float32)
    while not any(env.step(action)[2:4]):
        pass
    env.close()


def measure_standalone(env_id: str, batch: int | None, seconds: float) -> dict:
    """Rates of a standalone env (WingDeployment: its own DeploymentBatch, no FlightCore):
    zero action through whole episodes as the task flies them (the deployment, the glide
    capture), resetting at episode ends (rare: an episode is hundreds of steps)."""
    _compile_standalone(env_id)
    env, base = make_env(env_id, batch)
    dep = base.batch
    start = time.perf_counter()
    env.reset(seed=0)
    reset_s = (time.perf_counter() - start) / dep.num
    action = np.zeros(env.action_space.shape, dtype=np.float32)
    for _ in range(WARMUP_STEPS):
        env.step(action)
    stages = 4 * dep.n_sub
    stalled, converged, steps = 0.0, 0.0, 0
    start = time.perf_counter()
    while time.perf_counter() - start < seconds:
        out = env.step(action)
        steps += 1
        stalled += float(dep.sim.aero_state.stalled.mean())
        converged += 1.0 - float(np.mean(dep.sim.diag["aero_unconverged_stages"])) / stages
        if batch is None and (out[2] or out[3]):
            env.reset()
    wall = time.perf_counter() - start
    env.close()
    rate = steps * (1 if batch is None else batch) / wall
    return dict(steps_per_s=rate, sim_s_per_s=rate * dep.dt, stalled=stalled / steps,
                converged=converged / steps, agent_hz=1.0 / dep.dt,
                physics_hz=dep.n_sub / dep.dt, reset_ms=1e3 * reset_s)


def _undo_episode_end(env, core) -> None:
    """Keep stepping the re-placed aircraft instead of resetting them: the table measures
    stepping; resets (a recovery task's flies its entry) are timed on their own."""
    core.steps[:] = 0
    base = env.unwrapped if hasattr(env, "unwrapped") else env
    if hasattr(base, "_needs_reset"):
        base._needs_reset = False
    if hasattr(base, "_autoreset"):
        base._autoreset[:] = False


def measure_jsbgym(seconds: float) -> dict | None:
    try:
        import jsbgym  # noqa: F401
    except ImportError:
        return None
    env = gym.make(JSBGYM_ID)
    env.reset(seed=0)
    sim = env.unwrapped.sim
    action = np.zeros(env.action_space.shape)
    for _ in range(WARMUP_STEPS):
        env.step(action)
    steps, sim_seconds = 0, 0.0
    start = time.perf_counter()
    while time.perf_counter() - start < seconds:
        before = sim.get_sim_time()
        _, _, terminated, truncated, _ = env.step(action)
        steps += 1
        if terminated or truncated:
            env.reset()
        else:
            sim_seconds += sim.get_sim_time() - before
    wall = time.perf_counter() - start
    env.close()
    return dict(steps_per_s=steps / wall, sim_s_per_s=sim_seconds / wall)


def measure_training(env_id: str, batch: int, seconds: float) -> dict:
    """The native vector env as training steps it: a random-walk action (an exploring
    policy) through whole episodes, the next-step autoresets and their entries included."""
    env, base = make_env(env_id, batch)
    task = base._run.task
    entry_s = [0.0]
    initial_condition = task.initial_condition

    def timed_initial_condition(i, rng):
        start = time.perf_counter()
        try:
            return initial_condition(i, rng)
        finally:
            entry_s[0] += time.perf_counter() - start

    task.initial_condition = timed_initial_condition
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    action = np.zeros(env.action_space.shape, dtype=np.float32)
    steps, ends = 0, 0
    entry_s[0] = 0.0
    start = time.perf_counter()
    while time.perf_counter() - start < seconds:
        action = np.clip(action + 0.3 * rng.standard_normal(action.shape), -1.0, 1.0)
        out = env.step(action.astype(np.float32))
        steps += 1
        ends += int(np.sum(out[2] | out[3]))
    wall = time.perf_counter() - start
    env.close()
    return dict(task=env_id.split("/")[-1], batch=batch, steps_per_s=steps * batch / wall,
                episode_steps=steps * batch / max(ends, 1), ends=ends,
                reset_share=entry_s[0] / wall)


def training_table(seconds: float, batch: int = 16) -> str:
    rows = [measure_training(env_id, batch, seconds) for env_id in sorted(ENVIRONMENTS)]
    lines = [f"The native vector env (B = {batch}) stepped as training steps it: a random-walk "
             "action (each step the last plus 0.3 times a standard normal, clipped), whole "
             "episodes with their next-step autoresets, for "
             f"{seconds:g} s per task: aircraft-steps per second with the resets included, "
             "the episodes that ended and their mean length, and the share of the wall time "
             "spent in the resets' initial conditions (a recovery task's entry flight).", "",
             "| task | env steps/s with resets | episodes ended | mean episode [steps] | "
             "share in resets |", "| :--- | ---: | ---: | ---: | ---: |"]
    for r in rows:
        lines.append(f"| {r['task']} | {r['steps_per_s']:,.0f} | {r['ends']} | "
                     f"{r['episode_steps']:,.0f} | {100 * r['reset_share']:.0f} % |")
    return "\n".join(lines)


def scaled_aircraft(name: str, factor: float):
    """The shipped aircraft ``name`` with every surface's spanwise panel count scaled."""
    import yaml

    from stall_env.aircraft import aircraft_from_dict, config_dir

    path = config_dir() / "aircraft" / f"{name}.yaml"
    data = yaml.safe_load(path.read_text())
    for surface in data["surfaces"]:
        pan = surface["paneling"]
        pan["spanwise"] = max(2, int(round(pan["spanwise"] * factor)))
    return aircraft_from_dict(data, source=f"{path} (spanwise x{factor})",
                              section_dir=str(path.parent))


def _eval_cost(aircraft, alpha_deg: float, beta_deg: float, seconds: float) -> float:
    """Microseconds per warm-started evaluation at a slowly varying state."""
    from stall_env.aero.model import (
        aero_kernel,
        aero_model,
        body_velocity,
        make_aero_state,
        make_diagnostics,
        make_workspace,
    )

    model = aero_model(aircraft)
    ws, state, d = make_workspace(model), make_aero_state(model), make_diagnostics()
    f, m, z = np.zeros(3), np.zeros(3), np.zeros(3)
    defl = np.zeros(len(model.control_names))
    for a in np.linspace(0.0, alpha_deg, 30):  # reach the branch quasi-statically
        v = body_velocity(50.0, math.radians(a), math.radians(beta_deg))
        aero_kernel(model.arrays, 1, v, np.array([0.05, 0.02, 0.05]), 1.225, defl, z, state,
                    ws, f, m, d[0])
    calls, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        a = alpha_deg + 0.2 * math.sin(0.05 * calls)  # an RK4-like slow drift
        v = body_velocity(50.0, math.radians(a), math.radians(beta_deg))
        aero_kernel(model.arrays, 1, v, np.array([0.05, 0.02, 0.05]), 1.225, defl, z, state,
                    ws, f, m, d[0])
        calls += 1
    return (time.perf_counter() - start) / calls * 1e6


def strip_scaling(seconds: float) -> str:
    from stall_env.analysis.performance import cl_max, lift_curve

    lines = ["sutton_ga with the spanwise paneling of every surface scaled (1.0: the AVL-exact "
             "validation paneling): strips, microseconds per warm-started evaluation in "
             "attached flow (alpha 4 deg) and in a developed stall (alpha 25 deg, beta 5 deg), "
             "lift slope between 0 and 4 deg and CL_max against the validation paneling.", "",
             "| spanwise scale | strips | attached [us] | stalled [us] | CL_alpha [1/rad] "
             "| CL_max | CL_max change |",
             "| ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    ref = None
    for factor in (0.5, 0.75, 1.0, 1.5):
        ac = scaled_aircraft("sutton_ga", factor)
        from stall_env.aero import aero_model

        n = aero_model(ac).n_strips
        attached = _eval_cost(ac, 4.0, 0.0, seconds / 2)
        stalled = _eval_cost(ac, 25.0, 5.0, seconds / 2)
        cl = lift_curve(ac, [0.0, 4.0])
        slope = (cl[1] - cl[0]) / math.radians(4.0)
        clm = cl_max(ac)[0]
        if factor == 1.0:
            ref = clm
        rows = (factor, n, attached, stalled, slope, clm)
        lines.append(rows)
        print(f"paneling x{factor}: {n} strips, {attached:.0f} us attached, {stalled:.0f} us "
              f"stalled, CL_alpha {slope:.3f}, CL_max {clm:.3f}", flush=True)
    out = lines[:4]
    for factor, n, attached, stalled, slope, clm in lines[4:]:
        out.append(f"| {factor:.2f} | {n} | {attached:.0f} | {stalled:.0f} | {slope:.3f} | "
                   f"{clm:.3f} | {100 * (clm / ref - 1):+.1f} % |")
    return "\n".join(out)


def batch_scaling(seconds: float) -> str:
    from stall_env import load_aircraft
    from stall_env.dynamics import Simulator

    ga = load_aircraft("sutton_ga")
    t = trim(ga, 1.5 * stall_speed_mps(ga), ALTITUDE_M)
    lines = ["Compiled physics only (`Simulator.step_actuated`, one agent step per call: two "
             "RK4 steps of 0.025 s, the default 40 Hz physics under a 20 Hz agent; sutton_ga "
             "trimmed in attached flow): aircraft-steps per second by batch size and thread "
             "count.", "",
             "| batch | 1 thread | 2 threads |", "| ---: | ---: | ---: |"]
    for b in (1, 16, 64, 256):
        rates = []
        for threads in (1, 2):
            sim = Simulator(ga, b, threads=threads)
            for i in range(b):
                sim.place(i, t["state"], t["aero_state"])
            command = np.zeros((b, len(sim.control_names)))
            throttle = np.full(b, t["throttle"])
            sim.step_actuated(command, throttle, 0.025, 2)
            calls, start = 0, time.perf_counter()
            while time.perf_counter() - start < seconds / 8 or calls < 2:
                sim.step_actuated(command, throttle, 0.025, 2)
                calls += 1
            rates.append(calls * b / (time.perf_counter() - start))
        lines.append(f"| {b} | {rates[0]:,.0f} | {rates[1]:,.0f} |")
        print(f"batch {b}: {rates[0]:,.0f} / {rates[1]:,.0f} aircraft-steps/s", flush=True)
    return "\n".join(lines)


def table(rows: list, jsb: dict | None, cpu: str) -> str:
    lines = [f"CPU: {cpu}. Env steps per second (aircraft x agent steps), simulated seconds per "
             "wall-clock second (all aircraft together), mean stalled fraction of the strips, "
             "fraction of RK4 stages whose post-stall solution converged, and the time of a "
             "reset per aircraft (a recovery task's reset flies its entry; episode ends "
             "during the timing are undone by re-placing the aircraft, so the rates are "
             "those of stepping; WingDeployment, a standalone env, flies whole episodes "
             "with zero action, its rare resets included, in the regime 'deployment').", "",
             "| task | env | regime | agent / physics Hz | env steps/s | sim s per s "
             "| stalled | converged | reset [ms per aircraft] |",
             "| :--- | :--- | :--- | :--- | ---: | ---: | ---: | ---: | ---: |"]
    for r in rows:
        lines.append(f"| {r['task']} | {r['env']} | {r['regime']} | "
                     f"{r['agent_hz']:.0f} / {r['physics_hz']:.0f} | {r['steps_per_s']:,.0f} | "
                     f"{r['sim_s_per_s']:,.0f} | {r['stalled']:.2f} | {r['converged']:.3f} | "
                     f"{r['reset_ms']:.0f} |")
    if jsb is not None:
        lines.append(f"| jsbgym `{JSBGYM_ID}` | single | zero action | 5 / 60 | "
                     f"{jsb['steps_per_s']:,.0f} | {jsb['sim_s_per_s']:,.0f} | - | - | - |")
    else:
        lines.append("| jsbgym (not installed: `pip install jsbgym`) | | | | | | | | |")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=3.0)
    parser.add_argument("--batches", type=int, nargs="+", default=[1, 16, 256])
    parser.add_argument("--tasks", nargs="*",
                        default=sorted(ENVIRONMENTS) + sorted(STANDALONE_ENVIRONMENTS))
    parser.add_argument("--regimes", nargs="+", default=["attached", "stall"])
    parser.add_argument("--scaling", action="store_true",
                        help="also the cost against the number of strips and the batch size")
    parser.add_argument("--training", action="store_true",
                        help="also the vector env through whole episodes with their resets")
    parser.add_argument("--write-docs", action="store_true")
    args = parser.parse_args(argv)
    if args.training:
        training = training_table(max(args.seconds, 20.0))
        print(training)
        if args.write_docs:
            write_block(DOC, f"{SOURCE} (training)", training)
    if args.scaling:
        strips = strip_scaling(args.seconds)
        batches = batch_scaling(args.seconds)
        print(strips, batches, sep="\n\n")
        if args.write_docs:
            write_block(DOC, f"{SOURCE} (strips)", strips)
            write_block(DOC, f"{SOURCE} (batch)", batches)
    rows = []
    for env_id in args.tasks:
        standalone = env_id in STANDALONE_ENVIRONMENTS
        for regime in ["deployment"] if standalone else args.regimes:
            for batch in [None, *args.batches]:
                r = (measure_standalone(env_id, batch, args.seconds) if standalone
                     else measure(env_id, batch, regime, args.seconds))
                r.update(task=env_id.split("/")[-1], regime=regime,
                         env="single" if batch is None else f"vector B={batch}")
                print(f"{r['task']:22s} {r['env']:16s} {regime:9s} {r['steps_per_s']:10,.0f} "
                      f"steps/s {r['sim_s_per_s']:9,.0f} sim s/s stalled {r['stalled']:.2f} "
                      f"converged {r['converged']:.3f}", flush=True)
                rows.append(r)
    jsb = measure_jsbgym(args.seconds)
    if jsb:
        print(f"jsbgym {JSBGYM_ID}: {jsb['steps_per_s']:,.0f} steps/s, "
              f"{jsb['sim_s_per_s']:,.0f} sim s/s")
    text = table(rows, jsb, cpu_name())
    print(text)
    if args.write_docs and rows:  # (--scaling --tasks with no task writes only its tables)
        write_block(DOC, SOURCE, text)
        print(f"wrote {DOC.name}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
