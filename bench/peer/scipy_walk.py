#!/usr/bin/env python3
"""scipy's Radau (order 5) on a walk's integration segments, against Strider's Radau5 and
RODAS4 on the same segments: the same right-hand side and analytic Jacobian, so only the
integrators differ.

    cargo build --release -p strider-research --bin walk_segments
    bench/peer/.venv/bin/python bench/peer/scipy_walk.py [--walks walk-3d,walk-lqr-off]
        [--steps 12] [--rtols 1e-6,1e-8,1e-10] [--json OUT]

The walking controller acts only at its events, so a walk is a sequence of smooth segments
(mode, floor switches, the controller's phase and setpoints and the aligner held). The
walk runs once in `walk_segments serve WALK` (Radau5, rtol 1e-10) and hands each segment
over a pipe: its start state and time span, the end state of a Radau5 rtol 1e-12
integration (the reference), and Strider's own integrations of the segment at each rtol.
scipy then runs `solve_ivp(method="Radau", rtol=RTOL, atol=RTOL/100, max_step=0.01,
jac=...)` over the segment. Both sides start each segment from a fresh initial step and
integrate it without events. Compared: accepted steps per simulated second over all
segments, and the largest end-of-segment error against the reference. Last, the walk
itself with Strider's Radau5 (events located, the step size carried over each restart or
not): steps per simulated second.
"""

import argparse
import json
import os
import subprocess
import sys

import numpy as np
import scipy
from scipy.integrate import solve_ivp

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from scipy_biped import Pipe  # noqa: E402  (the same pipe protocol)

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EXE = os.path.join(ROOT, "target", "release", "walk_segments")


class Segments(Pipe):
    def __init__(self, walk, steps, rtols):
        self.p = subprocess.Popen(
            [EXE, "serve", walk, "--steps", str(steps), "--rtols", ",".join(rtols)],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE)
        self.nf = self.nj = 0

    def next(self):
        line = self.p.stdout.readline()
        if not line:
            raise RuntimeError("walk_segments ended early (see its stderr)")
        head = json.loads(line)
        if head.get("done"):
            self.p.wait()
            return head
        self.n = head["n"]
        return head

    def done_with_segment(self):
        self.p.stdin.write(b"n")
        self.p.stdin.flush()


def run_walk(walk, steps, rtols):
    srv = Segments(walk, steps, rtols)
    acc = {float(r): {"scipy": [0, 0, 0, 0.0], "radau5": [0, 0, 0, 0.0], "rodas4": [0, 0, 0, 0.0]}
           for r in rtols}  # steps, rhs, jacobians, max error
    sim_time = 0.0
    nseg = 0
    while True:
        head = srv.next()
        if head.get("done"):
            break
        t0, t1 = head["t0"], head["t1"]
        y0, ref = np.array(head["y0"]), np.array(head["reference"])
        sim_time += t1 - t0
        nseg += 1
        for s in head["strider"]:
            a = acc[s["rtol"]][s["method"]]
            a[0] += s["steps"]
            a[1] += s["rhs"]
            a[2] += s["jacobians"]
            a[3] = max(a[3], s["error"])
        for rtol in acc:
            srv.nf = srv.nj = 0
            sol = solve_ivp(srv.f, (t0, t1), y0, method="Radau", rtol=rtol, atol=rtol * 1e-2,
                            max_step=0.01, jac=srv.jac)
            if not sol.success:
                raise RuntimeError(f"scipy failed on segment {head['segment']}: {sol.message}")
            a = acc[rtol]["scipy"]
            a[0] += len(sol.t) - 1
            a[1] += sol.nfev
            a[2] += sol.njev
            a[3] = max(a[3], float(np.max(np.abs(sol.y[:, -1] - ref))))
        srv.done_with_segment()
    return acc, sim_time, nseg, head


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--walks", default="walk-3d,walk-lqr-off")
    ap.add_argument("--steps", type=int, default=12)
    ap.add_argument("--rtols", default="1e-6,1e-8,1e-10")
    ap.add_argument("--json")
    a = ap.parse_args()
    if not os.path.exists(EXE):
        print("build first: cargo build --release -p strider-research --bin walk_segments",
              file=sys.stderr)
        sys.exit(2)
    rtols = a.rtols.split(",")
    print(f"scipy {scipy.__version__}, numpy {np.__version__}; {a.steps} steps per walk")
    rows = []
    for walk in a.walks.split(","):
        acc, sim_time, nseg, done = run_walk(walk, a.steps, rtols)
        print(f"{walk}: {nseg} segments over {sim_time:.3f} s ({done['steps_taken']} steps walked)")
        print(f"  {'rtol':>6} | {'scipy st/s':>10} {'err':>8} {'rhs/st':>6} | {'radau5 st/s':>11} "
              f"{'err':>8} {'rhs/st':>6} {'ratio':>6} | {'rodas4 st/s':>11} {'err':>8} {'ratio':>6} | "
              f"{'walk warm':>9} {'walk cold':>9}")
        for rtol, m in acc.items():
            rate = {k: v[0] / sim_time for k, v in m.items()}
            walks = {w["warm_restart"]: w for w in done["walks"] if w["rtol"] == rtol}
            wr = {k: w["steps"] / w["duration"] for k, w in walks.items()}
            print(f"  {rtol:6.0e} | {rate['scipy']:10.0f} {m['scipy'][3]:8.1e} "
                  f"{m['scipy'][1] / m['scipy'][0]:6.2f} | {rate['radau5']:11.0f} "
                  f"{m['radau5'][3]:8.1e} {m['radau5'][1] / m['radau5'][0]:6.2f} "
                  f"{rate['radau5'] / rate['scipy']:6.2f} | {rate['rodas4']:11.0f} "
                  f"{m['rodas4'][3]:8.1e} {rate['rodas4'] / rate['scipy']:6.2f} | "
                  f"{wr[True]:9.0f} {wr[False]:9.0f}", flush=True)
            rows.append({"walk": walk, "rtol": rtol, "sim_time": sim_time, "segments": nseg,
                         **{k: dict(zip(["steps", "rhs", "jacobians", "max_error"], v))
                            for k, v in m.items()},
                         "walk_runs": list(walks.values())})
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
