#!/usr/bin/env python3
"""The three floors side by side (issue 18): each scenario and walk on compliant, rigid and
hybrid, at the default tolerances and at 100x tighter ones (each model's own reference).

Reports wall time per simulated second, integrator and constraint-solve counts, the error
against the tight run, penetration / drift, and the walks' gait numbers. Every run has a
time limit; a run that hits it is reported as such (with the limit), not dropped.

    python3 bench/floors.py [--strider target/release/strider] [--limit 240] > out/floors.md
"""
import argparse, csv, json, os, subprocess, sys, tempfile, time

FLOORS = ["compliant", "rigid", "hybrid"]
SCENARIOS = [("drop", 1.5), ("stand", 2.0), ("slide", 0.5), ("passive-fall", 3.0)]
WALKS = [("walk 2d", ["--mode", "2d", "--steps", "10"]), ("walk 3d", ["--mode", "3d", "--steps", "5"])]


def run(cmd, limit):
    t0 = time.perf_counter()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=limit)
    except subprocess.TimeoutExpired:
        return None, limit
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        sys.stderr.write(f"{' '.join(cmd)}: {p.stderr}\n")
        return None, wall
    return p.stdout, wall


def config(floor, tight, d):
    path = os.path.join(d, f"{floor}_{tight}.toml")
    with open(path, "w") as f:
        f.write(f'[floor]\nmodel = "{floor}"\n')
        if tight:
            f.write("[integrator]\nrtol = 1e-8\natol = 1e-10\n")
    return path


def final_q(out_dir):
    with open(os.path.join(out_dir, "trajectory.csv")) as f:
        rows = list(csv.reader(f))
    head, last = rows[0], rows[-1]
    keep = head[1:16]  # base pose and the joint angles
    return {h: float(x) for h, x in zip(head, last) if h in keep}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--strider", default="target/release/strider")
    ap.add_argument("--limit", type=float, default=240.0)
    ap.add_argument("--only-slide-trend", action="store_true")
    a = ap.parse_args()
    d = tempfile.mkdtemp()
    if a.only_slide_trend:
        return slide_trend(a, d)
    print("| case | floor | wall s / sim s | steps | RHS | constraint solves | impacts | "
          "error vs tight (max |Δq| at end) | penetration / drift (mm) | extra |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name, dur in SCENARIOS:
        for floor in FLOORS:
            res = {}
            for tight in (False, True):
                od = os.path.join(d, f"{name}_{floor}_{tight}")
                cmd = [a.strider, "biped", "simulate", "--scenario", name, "--duration", str(dur),
                       "--config", config(floor, tight, d), "--out", od, "--json"]
                out, wall = run(cmd, a.limit)
                res[tight] = (out and json.loads(out), wall, out and final_q(od))
            (s, wall, q), (_, _, qt) = res[False], res[True]
            if s is None:
                print(f"| {name} | {floor} | > {a.limit / dur:.0f} (limit {a.limit:.0f} s) | | | | | | | |")
                continue
            err = max(abs(q[k] - qt[k]) for k in q) if qt else float("nan")
            pen = s["max_penetration"] if floor == "compliant" else s["max_drift"]
            extra = (f"slip {1e3 * s['slip_distance']:.3f} mm, support point moved "
                     f"{1e3 * s['foot_travel']:.2f} mm" if name == "slide" else "")
            if s["fell"]:
                extra += f" fell at {s['fell']['t']:.3f} s"
            print(f"| {name} | {floor} | {wall / s['duration']:.3f} | {s['steps_taken']} | "
                  f"{s['rhs_evaluations']} | {s['constraint_solves']} | {s['impacts']} | "
                  f"{err:.1e} | {1e3 * pen:.2e} | {extra} |")
    print()
    print("| walk | floor | wall s / sim s | steps | RHS | constraint solves | impacts | "
          "error vs tight (step time, s) | clearance mm | penetration mm | step time s | "
          "length m | speed m/s | steps walked |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name, args in WALKS:
        for floor in FLOORS:
            res = {}
            for tight in (False, True):
                cmd = [a.strider, "biped", "walk", *args, "--config", config(floor, tight, d), "--json"]
                out, wall = run(cmd, a.limit)
                res[tight] = (out and json.loads(out[: out.rindex("}") + 1]), wall)
            (w, wall), (wt, _) = res[False], res[True]
            if w is None:
                print(f"| {name} | {floor} | > limit {a.limit:.0f} s | | | | | | | | | | | |")
                continue
            it = w["integrator"]
            err = abs(w["step_time"] - wt["step_time"]) if wt else float("nan")
            print(f"| {name} | {floor} | {wall / w['duration']:.3f} | {it['steps']} | "
                  f"{it['rhs_evaluations']} | {it.get('constraint_solves', 0)} | {it.get('impacts', 0)} | "
                  f"{err:.1e} | {1e3 * w['clearance']:.1f} | {1e3 * w['penetration']:.2e} | "
                  f"{w['step_time']:.3f} | {w['step_length']:.3f} | {w['speed']:.3f} | "
                  f"{w['steps_taken']}{' (fell)' if w['fell'] else ''} |")
    slide_trend(a, d)


def slide_trend(a, d):
    print()
    print("| slide, compliant k (N/m), lambda = 3 k | slip distance mm | max penetration mm |")
    print("|---|---|---|")
    for k in [1e4, 1e5, 1e6, 1e7, 1e8]:
        path = os.path.join(d, f"k{k:g}.toml")
        with open(path, "w") as f:
            f.write(f"[floor]\nk = {k}\nlambda = {3 * k}\n")
        out, _ = run([a.strider, "biped", "simulate", "--scenario", "slide", "--duration", "0.5",
                      "--config", path, "--json"], a.limit)
        s = out and json.loads(out)
        if s:
            print(f"| {k:.0e} | {1e3 * s['slip_distance']:.4f} | {1e3 * s['max_penetration']:.4f} |")
    for floor in ["hybrid", "rigid"]:
        out, _ = run([a.strider, "biped", "simulate", "--scenario", "slide", "--duration", "0.5",
                      "--floor", floor, "--json"], a.limit)
        s = out and json.loads(out)
        if s:
            print(f"| {floor} | {1e3 * s['slip_distance']:.4f} | {1e3 * s['max_drift']:.1e} |")


if __name__ == "__main__":
    main()
