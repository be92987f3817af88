#!/usr/bin/env bash
# Checks that strider-py, built alone (as `pip install ./python` builds it), resolves every
# shared dependency with the features `cargo test --workspace` resolves it with. Then the
# Python build reuses the test build's release artefacts in target/ instead of rebuilding
# the workspace's crates (a second ~8-minute release build in .ci/run). When it fails, add
# the named features to the "Feature pins" block of crates/strider-py/Cargo.toml.
set -euo pipefail
cd "$(dirname "$0")/../.."
tree() { cargo tree --locked -f '{p} [{f}]' --prefix none "$@" | sed -e 's/ (\*)$//' -e 's/ (proc-macro)//' | LC_ALL=C sort -u; }
ws="$(tree --workspace -e normal,build,dev)"
py="$(tree -p strider-py -e normal,build)"
python3 - "$ws" "$py" <<'PY'
import re, sys

def features(text):
    d = {}
    for line in text.splitlines():
        m = re.match(r"(\S+) (v\S+)(?: \([^)]*\))? \[(.*)\]$", line.strip())
        if m:
            d.setdefault((m[1], m[2]), set()).update(f for f in m[3].split(",") if f)
    return d

ws, py = features(sys.argv[1]), features(sys.argv[2])
bad = [(k, py[k], ws[k]) for k in sorted(py) if k in ws and py[k] != ws[k]]
for (name, version), p, w in bad:
    print(f"feature pins: {name} {version}: strider-py alone has [{','.join(sorted(p))}], "
          f"the workspace's tests [{','.join(sorted(w))}]; pin the missing "
          f"[{','.join(sorted(w - p))}] in crates/strider-py/Cargo.toml", file=sys.stderr)
if bad:
    sys.exit(1)
print(f"feature pins: strider-py's {len(py)} dependencies match the workspace's features")
PY
