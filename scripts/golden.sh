#!/usr/bin/env bash
# Golden-output harness: runs a fixed list of `strider` commands and records the sha256 of
# every file they write and of their stdout, stderr and exit code, so a refactoring can be
# checked to leave every output bit-identical.
#
#   scripts/golden.sh record DIR     run every case into DIR/cases/, write DIR/manifest.txt
#   scripts/golden.sh check DIR      run every case again into a fresh folder and compare
#                                    with DIR/manifest.txt; lists every file that differs
#                                    (exit 1) or says "bit-identical" (exit 0)
#   scripts/golden.sh list           the case names
#
# scripts/golden/ holds the recorded manifests (manifest-092ce4e.txt: base of issue 10,
# manifest-issue-10.txt: its branch, manifest-issue-12.txt: main with issues 10-18 and
# issue 12's branch, manifest-2bbee00.txt: main after the next merges of 11, 12, 14, 17);
# scripts/golden/README.md lists what changed between them and why.
# To check against one without running its tree, copy it to DIR/manifest.txt and run
# `check DIR`.
#
# Options (environment): STRIDER_BIN=path (default: builds and uses target/release/strider),
# CASES="name1 name2" (run only these). Masked before hashing: wall-clock fields (`seconds`,
# `strides_per_second`, `region_seconds`, the region command's timing line) and the row
# order of the resumable sweeps' CSV files (cells are appended as they finish). Takes 5-12
# minutes on 2 shared cores (the 2D gait finder is most of it); not part of .ci/run.
set -euo pipefail

root="$(cd "$(dirname "$0")/.." && pwd)"

# name | command line (run in the case's folder; $OUT is that folder)
cases() {
cat <<'EOF'
demo|demo --out $OUT/demo --steps 20
simplest_cycle|simplest cycle --slope 0.009 --json
simple_cycle|simple cycle --hip -0.3 --splay 0.05 --hip-rate 1.2 --json
simple_cycle_text|simple cycle --hip -0.3 --splay 0.05 --speed 0.8
simple_cycle_pushoff|simple cycle --hip -0.3 --splay 0.05 --hip-rate 1.2 --push-off-rate 0.38 --json
simple_walk|simple walk --hip -0.3 --splay 0.05 --hip-rate 1.2 --steps 20 --perturb 0,0.001 --out $OUT/walk --json
simple_walk_pole|simple walk --hip -0.3 --splay 0.05 --hip-rate 1.2 --controller pole --design-hip-rate 1.3 --steps 30 --perturb 0,0.02 --noise 0.001 --seed 3 --json
simple_walk_lqr|simple walk --hip -0.3 --splay 0.05 --hip-rate 1.2 --controller lqr --steps 30 --perturb 0,0.02 --json
simple_walk_sym|simple walk --hip -0.3 --splay 0.05 --hip-rate 1.2 --controller symmetry --steps 20 --push 3,0.3,0.04 --json
simple_walk_symlin|simple walk --hip -0.3 --splay 0.05 --hip-rate 1.2 --controller symmetry-linear --push 3,0.3,0.04 --floor-noise 0.005 --model-gravity 10 --seed 1 --steps 25 --out $OUT/walk
simple_family|simple family --hip -0.3 --splay 0:0.1:3 --speed 0.7:1.0:4 --csv $OUT/family.csv
simple_family_json|simple family --hip -0.3 --splay 0.05 --hip-rate 0.8:1.6:3 --json
simple_design_pole|simple design --hip -0.3 --splay 0.05 --hip-rate 1.2 --poles 0.1,0,-0.1 --json
simple_design_lqr|simple design --hip -0.3 --splay 0.05 --hip-rate 1.2 --lqr 1,1 --json
simple_design_text|simple design --hip -0.3 --splay 0.05 --hip-rate 1.2 --poles 0.1+0.2i,0.1-0.2i,0
simple_region|simple region --hip -0.3 --splay 0.05 --hip-rate 1.2 --controller symmetry-linear --grid 11 --steps 20 --out $OUT/region
simple_region_lqr|simple region --hip -0.3 --splay 0.05 --hip-rate 1.2 --controller lqr --grid 9 --steps 20 --range 0.3,0.3 --out $OUT/region
simple_compare|simple compare --out $OUT/compare --grid 7 --runs 4
biped_model|biped model --json
biped_model_text|biped model
biped_urdf|biped model --export urdf --out $OUT/biped.urdf
biped_mjcf|biped model --export mjcf
biped_aba|biped aba --state $OUT/../../state.json --json
biped_drop|biped simulate --scenario drop --out $OUT/drop --json
biped_stand|biped simulate --scenario stand --duration 3 --out $OUT/stand
biped_passive|biped simulate --scenario passive-fall --json
walk_2d|biped walk --mode 2d --steps 20 --out $OUT/w --json
walk_2d_text|biped walk --mode 2d --steps 8 --v-ramp 0.4,0.65
walk_3d_none|biped walk --mode 3d --controller none --steps 12 --out $OUT/w --json
walk_3d_predictor|biped walk --mode 3d --controller predictor --steps 12 --out $OUT/w --json
walk_3d_symmetry|biped walk --mode 3d --controller symmetry --steps 12 --out $OUT/w --json
walk_3d_capture|biped walk --mode 3d --controller capture --steps 12 --out $OUT/w --json
walk_3d_xcom|biped walk --mode 3d --controller xcom --steps 12 --out $OUT/w --json
walk_3d_lqr_off|biped walk --mode 3d --controller lqr --aligner 0,0 --steps 12 --out $OUT/w --json
walk_3d_lqr_text|biped walk --mode 3d --controller lqr --aligner 0,0 --steps 4
walk_3d_lqr_ramp|biped walk --mode 3d --controller lqr --aligner 0,0 --aligner-ramp 6 --steps 8 --json
walk_3d_disturbed|biped walk --mode 3d --controller predictor --aligner 100,13 --aligner-ramp 4 --aligner-start 500,50 --noise 0.005 --seed 3 --push 5,0.3,0.1 --step-down 3,-0.02 --steps 10 --json
walk_3d_replay_dir|biped walk --mode 3d --controller lqr --config $OUT/../walk_3d_lqr_off/w/config.toml --walk-config $OUT/../walk_3d_lqr_off/w/walk.toml --aligner 0,0 --steps 12 --json
gait_2d|biped gait --mode 2d --json
tune_2d|biped tune --mode 2d --generations 2 --population 4 --seeds 1 --steps 4 --out $OUT/tune --json
save_config|simple walk --hip -0.3 --splay 0.05 --hip-rate 1.2 --controller lqr --steps 10 --seed 7 --json --save-config $OUT/run.json
replay|replay $OUT/../save_config/run.json
err_noise|biped walk --mode 3d --noise -1
err_controller_2d|biped walk --mode 2d --controller predictor
err_push|biped walk --mode 3d --push 1,2,0
err_cycle|simple cycle --hip 0.3 --splay 0.05 --hip-rate 1.2
err_sample_dt|simple walk --hip -0.3 --splay 0.05 --hip-rate 1.2 --sample-dt 0 --out $OUT/w
err_gait_rtol|biped gait --mode 2d --rtol 1
err_tune|biped tune --mode 3d
err_lqr_start|biped walk --mode 3d --controller lqr --aligner 7,1 --start gait
EOF
}

normalised() {
  # Wall-clock values are not outputs of the computation; the resumable sweeps' CSV rows
  # are appended as cells finish, in any order (the reader sorts them by index).
  local f="$1"
  sed -E -e 's/("(seconds|strides_per_second|region_seconds)": )[-0-9.eE+]+/\1"<masked>"/g' \
    -e 's/[0-9.]+ s, ([0-9]+) plant strides \([0-9]+\/s\)/<t> s, \1 plant strides (<rate>\/s)/' "$f" |
    if [[ "$f" == *.csv ]] && head -c 6 "$f" | grep -q '^# run:'; then
      { IFS= read -r a; IFS= read -r b; printf '%s\n%s\n' "$a" "$b"; LC_ALL=C sort; }
    else
      cat
    fi
}

run_cases() {
  local dir="$1"
  mkdir -p "$dir/cases"
  printf '{"q":[0.1,-0.05,1.02,0.6,0.0,0.0,0.8,0.3,0.1,0.4,-0.2,-0.1,0.05,0.2,0.1],"v":[0.3,0.1,-0.2,0.5,-0.3,0.2,1.0,-0.5,0.3,0.2,-1.0,0.4,0.1,-0.3],"tau":[1,2,-1,0.5,-2,1,0.3,-0.4]}\n' >"$dir/state.json"
  local t0 line name cmd out
  while IFS= read -r line; do
    name="${line%%|*}"
    cmd="${line#*|}"
    if [[ -n "${CASES:-}" && " $CASES " != *" $name "* ]]; then continue; fi
    out="$dir/cases/$name"
    rm -rf "$out"
    mkdir -p "$out"
    t0=$(date +%s.%N)
    set +e
    # Relative paths, so the outputs do not name the folder they were written to.
    (cd "$out" && eval "\"$bin\" ${cmd//\$OUT/.}" >stdout.txt 2>stderr.txt)
    echo $? >"$out/exit_code.txt"
    set -e
    printf '%-22s exit %s  %6.1f s\n' "$name" "$(cat "$out/exit_code.txt")" \
      "$(echo "$(date +%s.%N) - $t0" | bc)" >&2
  done < <(cases)
}

manifest() {
  local dir="$1"
  (cd "$dir/cases" && find . -type f | LC_ALL=C sort | while IFS= read -r f; do
    printf '%s  %s\n' "$(normalised "$f" | sha256sum | cut -d' ' -f1)" "$f"
  done)
}

build() {
  if [[ -n "${STRIDER_BIN:-}" ]]; then
    bin="$STRIDER_BIN"
  else
    (cd "$root" && cargo build --release -p strider >&2)
    bin="$root/target/release/strider"
  fi
}

case "${1:-}" in
  record)
    [[ -n "${2:-}" ]] || { echo "usage: $0 record DIR" >&2; exit 2; }
    build
    mkdir -p "$2"
    dir="$(cd "$2" && pwd)"
    run_cases "$dir"
    manifest "$dir" >"$dir/manifest.txt"
    (cd "$root" && git rev-parse HEAD >"$dir/commit.txt" 2>/dev/null) || true
    echo "recorded $(wc -l <"$dir/manifest.txt") files in $dir/manifest.txt" >&2
    ;;
  check)
    [[ -n "${2:-}" && -f "$2/manifest.txt" ]] || { echo "usage: $0 check DIR (a folder made by record)" >&2; exit 2; }
    build
    ref="$(cd "$2" && pwd)"
    new="$(mktemp -d "${TMPDIR:-/tmp}/golden.XXXXXX")"
    run_cases "$new"
    manifest "$new" >"$new/manifest.txt"
    expected="$ref/manifest.txt"
    if [[ -n "${CASES:-}" ]]; then
      expected="$new/expected.txt"
      for c in $CASES; do grep "  ./$c/" "$ref/manifest.txt" || true; done >"$expected"
    fi
    if diff <(LC_ALL=C sort -k2 "$expected") <(LC_ALL=C sort -k2 "$new/manifest.txt") >"$new/diff.txt"; then
      echo "bit-identical: $(wc -l <"$new/manifest.txt") files (new outputs in $new)"
    else
      echo "DIFFERENT (reference $ref, new outputs in $new):"
      grep -E '^[<>]' "$new/diff.txt" | awk '{print $3}' | LC_ALL=C sort -u | sed 's/^/  /'
      exit 1
    fi
    ;;
  list)
    cases | cut -d'|' -f1
    ;;
  *)
    sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//'
    exit 2
    ;;
esac
