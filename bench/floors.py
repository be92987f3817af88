#!/usr/bin/env python3
"""The three floors side by side (issue 18): each scenario and walk on compliant, rigid and
hybrid, at the default tolerances and at 100x tighter ones (each model's own reference).

Reports CPU time (user + system, robust on a shared machine) per simulated second, integrator and constraint-solve counts, the error
against the tight run, penetration / drift, and the walks' gait numbers (with the stance
foot's slip). `--accuracy`: each scenario over a tolerance sweep, CPU time per simulated
second at equal accuracy. Every run has a
time limit; a run that hits it is reported as such (with the limit), not dropped.

    python3 bench/floors.py [--strider target/release/strider] [--limit 240] > out/floors.md
    python3 bench/floors.py --accuracy > out/floors_accuracy.md
    python3 bench/floors.py --only-slide-trend
"""
import argparse, csv, json, math, os, resource, subprocess, sys, tempfile, time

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


def tolerance(tight):
    """The default tolerances, or 100x tighter ones (rtol 1e-8, atol 1e-10); RODAS4 at both
    (the method the tables in docs/biped.md were measured with; `auto` would switch to
    Radau5 at rtol <= 1e-7)."""
    return ["--method", "rodas4"] + (["--rtol", "1e-8"] if tight else [])


def final_q(out_dir):
    with open(os.path.join(out_dir, "trajectory.csv")) as f:
        rows = list(csv.reader(f))
    head, last = rows[0], rows[-1]
    keep = head[1:16]  # base pose and the joint angles
    return {h: float(x) for h, x in zip(head, last) if h in keep}


def trajectory_q(out_dir):
    """Sample time -> the base pose and joint angles of every row of trajectory.csv."""
    with open(os.path.join(out_dir, "trajectory.csv")) as f:
        rows = list(csv.reader(f))
    return {round(float(r[0]), 9): [float(x) for x in r[1:16]] for r in rows[1:]}


def trajectory_error(q, ref):
    """Largest |dq| over the samples both runs have (the same fixed grid of times)."""
    common = q.keys() & ref.keys()
    return max(max(abs(x - y) for x, y in zip(q[t], ref[t])) for t in common)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--strider", default="target/release/strider")
    ap.add_argument("--limit", type=float, default=240.0)
    ap.add_argument("--only-slide-trend", action="store_true")
    ap.add_argument("--only-walks", action="store_true", help="only the walks' table")
    ap.add_argument("--case", action="append", help="with --accuracy: only this scenario (repeatable)")
    ap.add_argument("--no-walks", action="store_true", help="the scenarios and the slide trend")
    ap.add_argument("--accuracy", action="store_true",
                    help="only the tolerance sweep: CPU time per simulated second at equal error")
    a = ap.parse_args()
    d = tempfile.mkdtemp()
    if a.only_slide_trend:
        return slide_trend(a, d)
    if a.accuracy:
        return accuracy(a, d)
    if not a.only_walks:
        scenarios(a, d)
    if not a.no_walks:
        walks(a, d)
    if not a.only_walks:
        slide_trend(a, d)


def scenarios(a, d):
    print("| case | floor | CPU s / sim s | steps | RHS | constraint solves | impacts | "
          "error vs tight (max |Δq| at end) | penetration / drift (mm) | extra |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name, dur in SCENARIOS:
        for floor in FLOORS:
            res = {}
            for tight in (False, True):
                od = os.path.join(d, f"{name}_{floor}_{tight}")
                cmd = [a.strider, "biped", "simulate", "--scenario", name, "--duration", str(dur),
                       "--floor", floor, *tolerance(tight), "--out", od, "--json"]
                out, _, cpu = cpu_run(cmd, a.limit)
                res[tight] = (out and json.loads(out), cpu, out and final_q(od))
            (s, cpu, q), (_, _, qt) = res[False], res[True]
            if s is None:
                print(f"| {name} | {floor} | > {a.limit / dur:.0f} (limit {a.limit:.0f} s) | | | | | | | |")
                continue
            err = max(abs(q[k] - qt[k]) for k in q) if qt else float("nan")
            pen = s["max_penetration"] if floor == "compliant" else s["max_drift"]
            extra = (f"slip {1e3 * s['slip_distance']:.3f} mm, support point moved "
                     f"{1e3 * s['foot_travel']:.2f} mm" if name == "slide" else "")
            if s["fell"]:
                extra += f" fell at {s['fell']['t']:.3f} s"
            print(f"| {name} | {floor} | {cpu / s['duration']:.3f} | {s['steps_taken']} | "
                  f"{s['rhs_evaluations']} | {s['constraint_solves']} | {s['impacts']} | "
                  f"{err:.1e} | {1e3 * pen:.2e} | {extra} |")


def walks(a, d):
    print()
    print("| walk | floor | CPU s / sim s | steps | RHS | constraint solves | impacts | "
          "error vs tight (step time, s) | clearance mm | penetration mm | step time s | "
          "length m | speed m/s | slip mm / step | steps walked |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    # The rigid floor walks with more friction (docs/biped.md, "Walking on the constrained
    # floors"): the 2D walk with mu_st = mu_c = 2 as one more row.
    mu2 = os.path.join(d, "mu2.toml")
    with open(mu2, "w") as f:
        f.write("[floor]\nmu_st = 2.0\nmu_c = 2.0\n")
    cases = [(name, args, floor) for name, args in WALKS for floor in FLOORS]
    cases.append(("walk 2d, mu = 2", WALKS[0][1] + ["--config", mu2], "rigid"))
    for name, args, floor in cases:
        res = {}
        for tight in (False, True):
            cmd = [a.strider, "biped", "walk", *args, "--floor", floor, *tolerance(tight), "--json"]
            out, _, cpu = cpu_run(cmd, a.limit)
            res[tight] = (out and json.loads(out[: out.rindex("}") + 1]), cpu)
        (w, cpu), (wt, _) = res[False], res[True]
        if w is None:
            print(f"| {name} | {floor} | > limit {a.limit:.0f} s | | | | | | | | | | | | |")
            continue
        it = w["integrator"]
        err = abs(w["step_time"] - wt["step_time"]) if wt else float("nan")
        print(f"| {name} | {floor} | {cpu / w['duration']:.3f} | {it['steps']} | "
              f"{it['rhs_evaluations']} | {it.get('constraint_solves', 0)} | {it.get('impacts', 0)} | "
              f"{err:.1e} | {1e3 * w['clearance']:.1f} | {1e3 * w['penetration']:.2e} | "
              f"{w['step_time']:.3f} | {w['step_length']:.3f} | {w['speed']:.3f} | "
              f"{1e3 * w['slip']:.3f} | "
              f"{w['steps_taken']}{' (fell)' if w['fell'] else ''} |")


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


def cpu_run(cmd, limit):
    """`run`, plus the child's CPU time (user + system): robust on a loaded machine."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    out, wall = run(cmd, limit)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return out, wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


SWEEP = [1e-4, 1e-5, 1e-6, 1e-7]
REFERENCE = 1e-9
TARGET = 1e-6  # the common error (max |dq| over the samples, m or rad) the floors are compared at


def accuracy(a, d):
    """Each scenario on each floor at rtol 1e-4 ... 1e-7 against the same floor's rtol 1e-9
    run: the error (largest |dq| over the 1 ms samples) and the CPU seconds per simulated second, and
    the CPU time each floor needs for the error TARGET (log-log interpolation between the
    two sweep points around it)."""
    print(f"| case | floor | rtol | max |Δq| vs own rtol {REFERENCE:g} run | CPU s / sim s | steps | RHS |")
    print("|---|---|---|---|---|---|---|")
    at_target = {}
    chosen = [c for c in SCENARIOS if not a.case or c[0] in a.case]
    for name, dur in chosen:
        for floor in FLOORS:
            pts = []
            ref = None
            for rtol in [REFERENCE] + SWEEP:
                od = os.path.join(d, f"acc_{name}_{floor}_{rtol:g}")
                cmd = [a.strider, "biped", "simulate", "--scenario", name, "--duration", str(dur),
                       "--floor", floor, "--method", "rodas4", "--rtol", str(rtol),
                       "--out", od, "--json"]
                out, _, cpu = cpu_run(cmd, a.limit)
                if out is None:
                    print(f"| {name} | {floor} | {rtol:g} | over the {a.limit:.0f} s limit | | | |")
                    continue
                s = json.loads(out)
                q = trajectory_q(od)
                if rtol == REFERENCE:
                    ref = q
                    print(f"| {name} | {floor} | {rtol:g} | (reference) | {cpu / s['duration']:.3f} | "
                          f"{s['steps_taken']} | {s['rhs_evaluations']} |")
                    continue
                err = trajectory_error(q, ref) if ref else float("nan")
                pts.append((err, cpu / s["duration"]))
                print(f"| {name} | {floor} | {rtol:g} | {err:.1e} | {cpu / s['duration']:.3f} | "
                      f"{s['steps_taken']} | {s['rhs_evaluations']} |")
            at_target[(name, floor)] = interpolate(pts, TARGET)
    print()
    print(f"CPU s per simulated second at the error {TARGET:g} (log-log interpolation; "
          "ratio to the compliant floor):")
    print()
    print("| case | compliant | rigid | hybrid |")
    print("|---|---|---|---|")
    for name, _ in chosen:
        c = at_target[(name, "compliant")]
        cells = []
        for floor in FLOORS:
            t = at_target[(name, floor)]
            if t is None:
                cells.append("n/a")
            elif floor == "compliant" or c is None:
                cells.append(f"{t:.3f}")
            else:
                cells.append(f"{t:.3f} ({t / c:.1f}x)")
        print(f"| {name} | {' | '.join(cells)} |")


def interpolate(pts, target):
    """CPU time at error `target` from (error, cpu) points: log-log between the nearest
    points on either side; None when the sweep does not reach it."""
    pts = sorted(p for p in pts if p[0] > 0 and math.isfinite(p[0]))
    for (e0, c0), (e1, c1) in zip(pts, pts[1:]):
        if e0 <= target <= e1:
            w = (math.log(target) - math.log(e0)) / (math.log(e1) - math.log(e0))
            return math.exp(math.log(c0) + w * (math.log(c1) - math.log(c0)))
    # Every sweep point is at least as accurate: the cheapest of them meets the target.
    if pts and pts[0][0] <= target and all(e <= target for e, _ in pts):
        return min(c for _, c in pts)
    return None


if __name__ == "__main__":
    main()
