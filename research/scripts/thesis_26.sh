#!/usr/bin/env bash
# Thesis §2.6 re-run on the thesis-3d preset: fixed splays (--controller none) against the
# trajectory predictor, 20 seeds x noise {0, 0.01, 0.02} m/s, 40 steps each; prints one
# row per (controller, noise): mean/min/max steps, fall directions, slips per step.
# Usage: research/scripts/thesis_26.sh [PRESET] [EXTRA FLAGS...]   (from the repo root,
# after cargo build --release -p strider)
set -euo pipefail
preset=${1:-thesis-3d}
shift || true
S=${STRIDER:-target/release/strider}
out=$(mktemp)
for c in none predictor; do
  for n in 0 0.01 0.02; do
    for s in $(seq 1 20); do
      $S biped walk --preset "$preset" --controller $c --steps 40 --seed "$s" --noise $n --json "$@" \
        | python3 -c "import json,sys; d=json.load(sys.stdin); f=d['fell']; print('$c', $n, d['steps_taken'], f['direction'] if f else 'none', d['slips_per_step'])" >> "$out"
    done
  done
done
python3 - "$out" <<'PY'
import sys, collections
rows = collections.defaultdict(list)
for line in open(sys.argv[1]):
    c, n, steps, d, sl = line.split()
    rows[(c, float(n))].append((int(steps), d, float(sl)))
print("| controller | noise (m/s) | steps to fall: mean (min-max) | fall direction | slips per step |")
print("|---|---|---|---|---|")
for (c, n), v in sorted(rows.items()):
    st = [x[0] for x in v]
    dirs = collections.Counter(x[1] for x in v)
    sl = sum(x[2] for x in v) / len(v)
    print(f"| {c} | {n} | {sum(st)/len(st):.1f} ({min(st)}-{max(st)}) | "
          + ", ".join(f"{k} {m}" for k, m in sorted(dirs.items())) + f" | {sl:.2f} |")
PY
rm -f "$out"
