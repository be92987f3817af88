#!/usr/bin/env python3
"""Walking speed of the biped per integration method, measured side by side in one run.

    cargo build --release -p strider
    python3 bench/walk_speed.py [--repeats 3] [--rtol 1e-8] [--steps 40]
                                [--methods rodas4,radau5] [--json OUT]

Runs the two walks of issue 14 with the release CLI, pinned to one core (`taskset -c 0`
if present), for each method (default `rodas4`, the previous default, and `radau5`; `ros34pw2` on request),
interleaved so that the machine's load affects every method alike:

  walk-3d:      strider biped walk --mode 3d --steps N            (aligner 100/13)
  walk-lqr-off: strider biped walk --mode 3d --controller lqr --aligner 0,0 --steps N

at `--rtol RTOL` (atol = RTOL / 100). Prints per method the best and median
wall time, the real-time factor (simulated / wall seconds), the ratio to RODAS4, the
integrator counters, and how far the per-step metrics (steps.csv: step time, length,
speed, clearance, mean power, penetration, torso y and vy) are from a tight reference
(Radau5 at rtol 1e-11): the largest difference over all steps, per column, in units of
that column's spread over the walk. Nothing is built by this script.
"""

import argparse
import csv
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXE = os.path.join(ROOT, "target", "release", "strider")
WALKS = {
    "walk-3d": ["--mode", "3d"],
    "walk-lqr-off": ["--mode", "3d", "--controller", "lqr", "--aligner", "0,0"],
}
COLUMNS = ["step_time", "step_length", "speed", "clearance", "mean_power", "penetration",
           "torso_y", "torso_vy"]


def run(walk, method, rtol, steps, tmp, out=None):
    cmd = [EXE, "biped", "walk", *WALKS[walk], "--steps", str(steps), "--method", method,
           "--rtol", repr(rtol), "--json"]
    if out:
        cmd += ["--out", out]
    if shutil.which("taskset"):
        cmd = ["taskset", "-c", "0", *cmd]
    t0 = time.perf_counter()
    res = subprocess.run(cmd, check=True, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    return wall, json.loads(res.stdout)


def read_steps(path):
    with open(path) as f:
        return [{k: float(r[k]) for k in COLUMNS} for r in csv.DictReader(f)]


def metric_diff(a, b):
    """Largest per-step difference per column, relative to the column's spread."""
    n = min(len(a), len(b))
    worst = {}
    for k in COLUMNS:
        ref = [r[k] for r in b[:n]]
        spread = (max(ref) - min(ref)) or 1.0
        worst[k] = max(abs(a[i][k] - b[i][k]) for i in range(n)) / spread
    return worst


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--rtol", type=float, default=1e-8)
    ap.add_argument("--steps", type=int, default=40)
    ap.add_argument("--methods", default="rodas4,radau5")
    ap.add_argument("--json")
    a = ap.parse_args()
    methods = a.methods.split(",")
    if "rodas4" not in methods:
        methods.insert(0, "rodas4")
    if not os.path.exists(EXE):
        print("build first: cargo build --release -p strider", file=sys.stderr)
        sys.exit(2)
    tmp = tempfile.mkdtemp()
    rows = []
    for walk in WALKS:
        ref_dir = os.path.join(tmp, f"{walk}-ref")
        run(walk, "radau5", 1e-11, a.steps, tmp, ref_dir)
        ref = read_steps(os.path.join(ref_dir, "steps.csv"))
        walls = {m: [] for m in methods}
        summary = {}
        for _ in range(a.repeats):
            for m in methods:
                wall, s = run(walk, m, a.rtol, a.steps, tmp)
                walls[m].append(wall)
                summary[m] = s
        diffs = {}
        for m in methods:
            d = os.path.join(tmp, f"{walk}-{m}")
            run(walk, m, a.rtol, a.steps, tmp, d)
            diffs[m] = metric_diff(read_steps(os.path.join(d, "steps.csv")), ref)
        base = min(walls["rodas4"])
        print(f"\n{walk}: {a.steps} steps at rtol {a.rtol:g} (atol rtol/100), "
              f"{a.repeats} interleaved repeats, one core")
        print(f"{'method':>9} {'best s':>8} {'median s':>9} {'sim s':>7} {'x real':>7} "
              f"{'vs rodas4':>9} {'steps':>8} {'rhs':>9} {'jac':>7} {'seg':>5}  max metric diff")
        for m in methods:
            s = summary[m]
            best = min(walls[m])
            it = s["integrator"]
            worst = max(diffs[m].values())
            print(f"{m:>9} {best:8.3f} {statistics.median(walls[m]):9.3f} {s['duration']:7.2f} "
                  f"{s['duration'] / best:7.1f} {base / best:8.2f}x {it['steps']:8d} "
                  f"{it['rhs_evaluations']:9d} {it['jacobians']:7d} {it['segments']:5d}  "
                  f"{worst:.1e} ({max(diffs[m], key=diffs[m].get)})")
            rows.append({"walk": walk, "method": m, "rtol": a.rtol, "walls": walls[m],
                         "sim_time": s["duration"], "steps_taken": s["steps_taken"],
                         "integrator": it, "metric_diff_vs_reference": diffs[m]})
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
