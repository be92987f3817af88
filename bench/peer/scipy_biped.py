#!/usr/bin/env python3
"""scipy's Radau (order 5) on Strider's biped, against Strider's Radau5 and RODAS4: the
same right-hand side and analytic Jacobian, so only the integrators differ.

    cargo build --release -p strider-research --bin integrator_study
    python3 bench/peer/scipy_biped.py [--cases stand,stand-rocking,slide,passive-fall,drop]
                                      [--rtols 1e-6,1e-7,1e-8,1e-9,1e-10] [--json OUT]

The right-hand side and Jacobian come from `integrator_study serve CASE` (a Rust process
answering over a pipe, f64 little endian), so scipy's wall time says nothing; what is
compared is the work: accepted steps per simulated second, RHS evaluations, Jacobians
and the end-state error against the Radau5 rtol 1e-12 reference that the server
computes. scipy runs `solve_ivp(method="Radau", rtol=RTOL, atol=RTOL/100, max_step=0.01,
jac=...)` without events: within these scenarios the biped's mode does not change, so
its events only restart Strider's integration (`segments`), they do not change the ODE.
Strider's side is `integrator_study probe CASE METHOD RTOL` (with its events).
"""

import argparse
import json
import os
import struct
import subprocess
import sys

import numpy as np
from scipy.integrate import solve_ivp
import scipy

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EXE = os.path.join(ROOT, "target", "release", "integrator_study")


class Pipe:
    """The RHS/Jacobian protocol of a Rust server on `self.p` (state dimension `self.n`):
    one byte `f` or `j`, then `t` and `y` as f64 little endian; answers f(t, y) or ∂f/∂y."""

    def _ask(self, op, t, y, count):
        self.p.stdin.write(op + struct.pack(f"<{self.n + 1}d", t, *y))
        self.p.stdin.flush()
        raw = self.p.stdout.read(8 * count)
        return np.frombuffer(raw, dtype="<f8")

    def f(self, t, y):
        self.nf += 1
        return self._ask(b"f", t, y, self.n).copy()

    def jac(self, t, y):
        self.nj += 1
        return self._ask(b"j", t, y, self.n * self.n).reshape(self.n, self.n).copy()


class Server(Pipe):
    def __init__(self, case):
        self.p = subprocess.Popen([EXE, "serve", case], stdin=subprocess.PIPE,
                                  stdout=subprocess.PIPE)
        head = json.loads(self.p.stdout.readline())
        self.n = head["n"]
        self.y0 = np.array(head["y0"])
        self.duration = head["duration"]
        self.reference = np.array(head["reference"])
        self.nf = self.nj = 0

    def close(self):
        self.p.stdin.write(b"q")
        self.p.stdin.flush()
        self.p.wait()


def strider(case, method, rtol):
    out = subprocess.run([EXE, "probe", case, method, repr(rtol)], check=True,
                         capture_output=True, text=True).stdout
    # "...: X s wall for T s simulated, SimStats { steps: S, rejected: R,
    #  rhs_evaluations: F, jacobians: J, segments: G }, completed true"
    fields = out.split("SimStats {")[1].split("}")[0]
    # Counters are integers; newer fields (max_projection) are floats.
    stats = {k.strip(): (int(v) if v.strip().isdigit() else float(v))
             for k, v in (p.split(":") for p in fields.split(","))}
    sim = float(out.split("wall for ")[1].split(" s simulated")[0])
    return stats, sim


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", default="stand,stand-rocking,slide,passive-fall,drop")
    ap.add_argument("--rtols", default="1e-6,1e-7,1e-8,1e-9,1e-10")
    ap.add_argument("--json")
    a = ap.parse_args()
    if not os.path.exists(EXE):
        print("build first: cargo build --release -p strider-research --bin integrator_study",
              file=sys.stderr)
        sys.exit(2)
    rows = []
    print(f"scipy {scipy.__version__}, numpy {np.__version__}")
    print(f"{'case':>14} {'rtol':>6} | {'scipy steps/s':>13} {'err':>8} {'nfev':>7} {'njev':>5} | "
          f"{'radau5 steps/s':>14} {'err':>8} {'ratio':>6} | {'rodas4 steps/s':>14} {'ratio':>6}")
    for case in a.cases.split(","):
        srv = Server(case)
        for rtol in (float(r) for r in a.rtols.split(",")):
            srv.nf = srv.nj = 0
            sol = solve_ivp(srv.f, (0.0, srv.duration), srv.y0, method="Radau", rtol=rtol,
                            atol=rtol * 1e-2, max_step=0.01, jac=srv.jac)
            sp_steps = len(sol.t) - 1
            sp_err = float(np.max(np.abs(sol.y[:, -1] - srv.reference)))
            sp_rate = sp_steps / srv.duration
            row = {"case": case, "rtol": rtol, "scipy": {"steps": sp_steps, "nfev": sol.nfev,
                   "njev": sol.njev, "nlu": sol.nlu, "error": sp_err, "success": sol.success}}
            for m in ("radau5", "rodas4"):
                st, sim = strider(case, m, rtol)
                row[m] = {**st, "sim_time": sim}
            r5, r4 = row["radau5"], row["rodas4"]
            r5_rate = r5["steps"] / r5["sim_time"]
            r4_rate = r4["steps"] / r4["sim_time"]
            row["radau5_over_scipy"] = r5_rate / sp_rate
            row["rodas4_over_scipy"] = r4_rate / sp_rate
            rows.append(row)
            print(f"{case:>14} {rtol:6.0e} | {sp_rate:13.0f} {sp_err:8.1e} {sol.nfev:7d} "
                  f"{sol.njev:5d} | {r5_rate:14.0f} {'':>8} {r5_rate / sp_rate:6.2f} | "
                  f"{r4_rate:14.0f} {r4_rate / sp_rate:6.2f}", flush=True)
        srv.close()
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
