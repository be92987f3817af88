#!/usr/bin/env bash
#SBATCH --job-name=strider-region
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
# A Strider map on Slurm: a job array, one shard of the map per array task
# (`--array=0-(N-1)`, task K runs `--shard K/N` into OUT/shard-K), then a merge job that
# starts when every task has succeeded (`--dependency=afterok`) and writes OUT/merged,
# byte for byte the folder one machine's run of the map writes.
#
# Submit from the repository (the login node), not with sbatch directly:
#   scripts/slurm/region.sbatch N OUT STRIDER-ARGS...
#   scripts/slurm/region.sbatch 4 out/map biped region --spec specs/region-ci.toml
#   scripts/slurm/region.sbatch 8 out/simple simple region --hip -0.3 --splay 0.05 --hip-rate 1.2 --grid 101
# It prints the array's and the merge's job ids. Environment:
#   STRIDER_BIN         the strider binary (default target/release/strider; built if missing)
#   STRIDER_SBATCH      extra sbatch options for the array tasks (e.g. "--cpus-per-task=4
#                       --time=2:00:00 --partition=short"); threads = the task's CPUs
#   STRIDER_SLURM_WAIT  1: wait for the merge job and exit with its status
# A failed or killed task leaves its shard folder resumable: resubmit the same command
# (finished shards return at once), or rerun one task with
#   sbatch --array=K scripts/slurm/region.sbatch   (with the same STRIDER_* exported).
set -euo pipefail

if [ -z "${SLURM_JOB_ID:-}" ]; then
    # The submitter.
    if [ $# -lt 3 ]; then
        sed -n '2,/^set -euo/p' "$0" | sed -n 's/^# \{0,1\}//p' >&2
        exit 2
    fi
    n=$1 out=$2
    shift 2
    if ! [[ $n =~ ^[0-9]+$ ]] || [ "$n" -lt 1 ] || [ "$n" -gt 10000 ]; then
        echo "N = $n; accepted: 1 ..= 10000 shards" >&2
        exit 2
    fi
    root=$(cd "$(dirname "$0")/../.." && pwd)
    bin=${STRIDER_BIN:-$root/target/release/strider}
    if [ ! -x "$bin" ]; then
        (cd "$root" && cargo build --release -p strider)
    fi
    bin=$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")
    mkdir -p "$out/slurm"
    out=$(cd "$out" && pwd)
    export STRIDER_BIN=$bin STRIDER_OUT=$out STRIDER_SHARDS=$n
    STRIDER_ARGS=$(printf '%q ' "$@")
    export STRIDER_ARGS
    # shellcheck disable=SC2086
    array=$(sbatch --parsable --array=0-$((n - 1)) ${STRIDER_SBATCH:-} \
        --output="$out/slurm/%A_%a.out" --chdir="$root" "$0")
    array=${array%%;*}
    wait_flag=()
    if [ "${STRIDER_SLURM_WAIT:-0}" = 1 ]; then wait_flag=(--wait); fi
    echo "array job $array: $n shards of: strider $*"
    merge=$(STRIDER_TASK=merge sbatch --parsable --dependency=afterok:"$array" \
        --job-name=strider-merge --output="$out/slurm/merge_%j.out" --chdir="$root" \
        "${wait_flag[@]}" "$0")
    echo "merge job ${merge%%;*}: $out/merged"
    exit 0
fi

if [ "${STRIDER_TASK:-}" = merge ]; then
    shards=()
    for k in $(seq 0 $((STRIDER_SHARDS - 1))); do shards+=("$STRIDER_OUT/shard-$k"); done
    exec "$STRIDER_BIN" merge "${shards[@]}" --out "$STRIDER_OUT/merged"
fi

k=$SLURM_ARRAY_TASK_ID
eval "args=($STRIDER_ARGS)"
exec "$STRIDER_BIN" "${args[@]}" --shard "$k/$STRIDER_SHARDS" \
    --threads "${SLURM_CPUS_PER_TASK:-1}" --out "$STRIDER_OUT/shard-$k"
