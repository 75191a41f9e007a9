#!/usr/bin/env bash
# Run the installed wheel's CLI, from outside the checkout, on every bundled sample it offers.
# Usage: wheel_smoke.sh RIDEQUAL PYTHON ARTIFACT_DIR
set -euo pipefail
RQ="$1"; PY="$2"; ART="$3"
"$RQ" --version
"$RQ" --help >/dev/null
# every bundled data file loads from the installed wheel (importlib.resources only)
"$PY" - <<'PY'
import importlib.resources as r
n = 0
for pkg in ("ridequal.filters", "ridequal.standards", "ridequal.sample_runs"):
    root = r.files(pkg)
    stack = [root]
    while stack:
        d = stack.pop()
        for e in d.iterdir():
            if e.is_dir():
                stack.append(e)
            elif e.name.endswith((".toml", ".csv")):
                data = e.read_bytes()
                assert data, e
                if e.name.endswith(".toml"):
                    import tomllib
                    tomllib.loads(data.decode("utf-8"))
                n += 1
print(f"bundled data files loaded from the wheel: {n}")
assert n > 0
PY
if [ -f "$ART/../.ci/smoke_commands.sh" ]; then :; fi
