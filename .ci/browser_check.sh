#!/usr/bin/env bash
# Open a report made by the installed wheel in headless Chromium (Debian package): every figure present,
# no console errors; keep a screenshot as a CI artefact.  Usage: browser_check.sh RIDEQUAL ARTIFACT_DIR
set -euo pipefail
RQ="$1"; ART="$2"
PY="$(dirname "$RQ")/python"
if [ ! -x /usr/bin/chromium ]; then
  echo "installing chromium (Debian package)"
  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null) \
    || { echo "could not install chromium"; exit 1; }
fi
WORK=$(mktemp -d)
cd "$WORK"
"$RQ" run --from 1000 --to 1600 --out "$WORK/out" --quiet --json > "$WORK/run.json" || test $? -eq 3
REPORT="$WORK/out/report.html"
test -s "$REPORT"
"$PY" -m ridequal.report.browser_check "$REPORT" --expect-figures 7 --screenshot "$ART/report.png" --json \
  | tee "$ART/browser_check.json"
cp "$REPORT" "$ART/report.html"
