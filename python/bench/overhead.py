"""Benchmark (not a test): the cost of calling Strider from Python, measured side by side in
one process.

    python python/bench/overhead.py [--n 20000] [--repeat 5] [--json out.json]

Simple walker (one stride on the cycle u* = (-0.3, 0.05), hip rate 1.2 rad/s, default
tolerances): a Rust loop of strides inside one call (no Python in between), single
``walker.stride(x, u)`` calls from Python, and the batch ``walker.strides(X, U)`` on one
thread and on all cores. Biped: simulated seconds per wall second of the ``stand`` scenario
with its built-in drives, the same law written in Python at 1 kHz (zero-order hold; hips
and ankles in Python, splays Rust), a Python callback returning zeros at 1 kHz on top of
the built-in drives (what the hold itself costs), the built-in 2D walking controller, and
a Gymnasium ``BipedEnv.step`` at 100 Hz against the raw ``Simulation.advance``. Each figure
is the best of ``--repeat`` interleaved runs, in this thread's CPU time (the all-cores batch
in wall time); read the ratios, which are taken in one run.
"""

import argparse
import json
import os
import platform
import sys
import time

import numpy as np

import strider

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))


def best(fn, repeat, clock=time.perf_counter):
    times = []
    for _ in range(repeat):
        t0 = clock()
        fn()
        times.append(clock() - t0)
    return min(times)


# Single-thread figures use CPU time (this thread's, or the process's for the batch, which
# runs on rayon's threads): on a shared machine the wall clock also counts the time spent
# waiting for a core. The all-cores batch is wall time.
cpu = time.thread_time


def simple(n, repeat):
    w = strider.SimpleWalker()
    c = w.cycle(hip=-0.3, splay=0.05, hip_rate=1.2)
    x, u = c.x_star, c.u_star
    X = np.tile(x, (n, 1))

    def single():
        for _ in range(n):
            w.stride(x, u)

    def energies():
        for _ in range(n):
            w.energy(x)

    # Interleaved, best of `repeat` rounds: on a loaded machine the five see the same load.
    t = {"rust": [], "single": [], "batch1": [], "batch_all": [], "energy": []}
    for _ in range(repeat):
        c0 = cpu()
        strider._bench_rust_strides(w, x, u, n)
        t["rust"].append(cpu() - c0)
        t["single"].append(best(single, 1, cpu))
        # The batch runs on rayon's threads: count the whole process's CPU time.
        t["batch1"].append(best(lambda: w.strides(X, u, threads=1), 1, time.process_time))
        t["batch_all"].append(best(lambda: w.strides(X, u), 1))
        t["energy"].append(best(energies, 1, cpu))
    rust, one, batch1, batch_all, energy = (
        min(t[k]) / n for k in ("rust", "single", "batch1", "batch_all", "energy")
    )
    return {
        "strides": n,
        "rust_loop_us": rust * 1e6,
        "python_single_call_us": one * 1e6,
        "single_call_overhead_us": (one - rust) * 1e6,
        "single_call_ratio": one / rust,
        "batch_1_thread_us_per_stride": batch1 * 1e6,
        "batch_1_thread_ratio": batch1 / rust,
        "batch_all_threads_us_per_stride": batch_all * 1e6,
        "batch_all_threads_ratio": batch_all / rust,
        "cores": os.cpu_count(),
        "energy_call_us": energy * 1e6,
    }


def biped(seconds, repeat):
    from test_biped import PYTHON_JOINTS, hip_damped_stand, pd_stand_controller

    b = strider.Biped()
    res = {"simulated_s": seconds}

    def builtin():
        sim, _ = hip_damped_stand(b, 5.0)
        assert sim.advance(seconds).reached
        res["stand_builtin_steps"] = sim.stats["steps"]

    res["stand_builtin_cpu_s"] = best(builtin, repeat, cpu)

    in_python = [0.0]  # CPU time spent inside the Python law

    def python_1khz():
        sim, mode = hip_damped_stand(b, 5.0)
        law = pd_stand_controller(b, mode)
        m = sim.mode
        for j in PYTHON_JOINTS:
            m["drives"][j] = {"kind": "passive"}
        sim.mode = m
        in_python[0] = 0.0

        def f(t, q, v, forces):
            t0 = cpu()
            tau = law(t, q, v, forces)
            keep = np.zeros(8)
            keep[PYTHON_JOINTS] = tau[PYTHON_JOINTS]
            in_python[0] += cpu() - t0
            return keep

        assert sim.advance(seconds, controller=f, rate=1000.0).reached
        res["stand_python_1khz_segments"] = sim.stats["segments"]
        res["stand_python_1khz_steps"] = sim.stats["steps"]

    res["stand_python_1khz_cpu_s"] = best(python_1khz, repeat, cpu)
    res["stand_python_1khz_in_python_s"] = in_python[0]

    zeros = np.zeros(8)

    def zero_hold():
        sim, _ = hip_damped_stand(b, 5.0)
        assert sim.advance(seconds, controller=lambda t, q, v, f: zeros, rate=1000.0).reached
        res["stand_zero_callback_1khz_steps"] = sim.stats["steps"]

    res["stand_zero_callback_1khz_cpu_s"] = best(zero_hold, repeat, cpu)
    res["python_1khz_vs_builtin"] = res["stand_python_1khz_cpu_s"] / res["stand_builtin_cpu_s"]
    res["zero_callback_vs_builtin"] = res["stand_zero_callback_1khz_cpu_s"] / res["stand_builtin_cpu_s"]

    walk = strider.biped_walk(mode="2d", steps=4)
    res["walk_2d_builtin_simulated_s"] = walk.summary["duration"]
    res["walk_2d_builtin_cpu_s"] = best(lambda: strider.biped_walk(mode="2d", steps=4), repeat, cpu)
    return res


def gym_step(steps, repeat):
    from strider.gym import BipedEnv

    env = BipedEnv(action_type="pd", episode_seconds=1e9)
    obs, _ = env.reset(seed=0)
    hold = obs[7:15] / env.action_scale

    def env_steps():
        env.reset(seed=0)
        for _ in range(steps):
            env.step(hold)

    def raw_steps():
        sim = strider.Simulation(env.biped, env._q0, env._v0, mode=env._mode)
        mode = dict(env._mode)
        mode["drives"] = [
            {"kind": "pd", "setpoint": float(s), "gains": g} for s, g in zip(hold * env.action_scale, env._gains)
        ]
        sim.mode = mode
        for k in range(steps):
            sim.advance((k + 1) * env.dt)

    e = best(env_steps, repeat, cpu) / steps
    r = best(raw_steps, repeat, cpu) / steps
    return {"env_steps": steps, "env_step_us": e * 1e6, "raw_advance_us": r * 1e6, "env_vs_raw": e / r}


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, default=5000, help="strides per measurement")
    p.add_argument("--repeat", type=int, default=11)
    p.add_argument("--seconds", type=float, default=2.0, help="simulated seconds of the biped runs")
    p.add_argument("--json", help="write the figures here")
    a = p.parse_args()
    out = {
        "python": platform.python_version(),
        "machine": platform.machine(),
        "simple_walker": simple(a.n, a.repeat),
        "biped": biped(a.seconds, max(1, a.repeat // 3)),
        "gym": gym_step(200, max(1, a.repeat // 3)),
    }
    s = out["simple_walker"]
    print(f"stride: Rust loop {s['rust_loop_us']:.2f} us; one Python call {s['python_single_call_us']:.2f} us "
          f"(overhead {s['single_call_overhead_us']:.2f} us, x{s['single_call_ratio']:.2f}); "
          f"batch 1 thread x{s['batch_1_thread_ratio']:.3f} of Rust, all {s['cores']} cores x{s['batch_all_threads_ratio']:.3f} (wall); "
          f"a trivial call (walker.energy(x)) {s['energy_call_us']:.2f} us")
    bp = out["biped"]
    print(f"biped stand {bp['simulated_s']} s: built-in {bp['stand_builtin_cpu_s']:.3f} s CPU; Python law at 1 kHz "
          f"{bp['stand_python_1khz_cpu_s']:.3f} s (x{bp['python_1khz_vs_builtin']:.1f}; {bp['stand_python_1khz_in_python_s']:.3f} s "
          f"inside the Python function, {bp['stand_python_1khz_segments']} segments); zero-torque callback at 1 kHz "
          f"{bp['stand_zero_callback_1khz_cpu_s']:.3f} s (x{bp['zero_callback_vs_builtin']:.1f}); "
          f"built-in 2D walk {bp['walk_2d_builtin_simulated_s']:.2f} s simulated in {bp['walk_2d_builtin_cpu_s']:.3f} s")
    g = out["gym"]
    print(f"gym BipedEnv.step (pd, 100 Hz): {g['env_step_us']:.0f} us vs raw Simulation.advance {g['raw_advance_us']:.0f} us (x{g['env_vs_raw']:.2f})")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(out, f, indent=2)


if __name__ == "__main__":
    main()
