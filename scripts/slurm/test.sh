#!/usr/bin/env bash
# The Slurm test: runs a map on one machine, submits the same map as 4 shards through
# sbatch (scripts/slurm/region.sbatch: a job array and a dependent merge job) and checks
# that the merged folder equals the single-machine folder byte for byte (every file but
# the timing record). Needs a running Slurm (scripts/slurm/local-cluster.sh start) and
# SLURM_CONF exported if it is not the system's. Exit 0: equal; 1: different or failed.
#   scripts/slurm/test.sh [SPEC.toml]      (default specs/region-ci.toml)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
spec=${1:-$root/specs/region-ci.toml}
bin=${STRIDER_BIN:-$root/target/release/strider}
[ -x "$bin" ] || (cd "$root" && cargo build --release -p strider)
work=$(mktemp -d /tmp/strider-slurm-test.XXXXXX)
trap 'rm -rf "$work"' EXIT

"$bin" biped region --spec "$spec" --out "$work/single" >/dev/null
t0=$(date +%s)
STRIDER_BIN=$bin STRIDER_SLURM_WAIT=1 "$root/scripts/slurm/region.sbatch" 4 "$work/slurm" \
    biped region --spec "$spec"
echo "sbatch: 4 shards and the merge in $(($(date +%s) - t0)) s"

status=0
for f in "$work"/single/*; do
    name=$(basename "$f")
    case $name in *.timing.json) continue ;; esac
    if ! cmp -s "$f" "$work/slurm/merged/$name"; then
        echo "DIFFERENT: $name" >&2
        status=1
    fi
done
extra=$(cd "$work/slurm/merged" && ls | grep -v '\.timing\.json$' | while read -r n; do
    [ -e "$work/single/$n" ] || echo "$n"
done)
if [ -n "$extra" ]; then
    echo "only in the merged folder: $extra" >&2
    status=1
fi
n=$(($(wc -l <"$work/single/region.csv") - 2))
if [ $status = 0 ]; then
    echo "slurm test: merged result of 4 sbatch shards equals the single-machine run ($n walks, $(ls "$work/single" | grep -vc timing) files)"
else
    sed -n '1,50p' "$work"/slurm/slurm/*.out >&2 || true
fi
exit $status
