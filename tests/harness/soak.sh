#!/usr/bin/env bash
# Soak of pilot_node (issue 17): a lockstep soak and a wall-mode soak at 1 kHz side by side
# (DDS domains 0 and 1, so they do not hear each other), each with RSS sampling and every
# sample counted (tests/harness/soak.py). Run inside netns-run:
#   netns-run bash tests/harness/soak.sh 3600        # the 1 h soak of BENCHMARKS.md
#   netns-run bash tests/harness/soak.sh 60          # the CI version (run_integration.sh)
# Prints both JSON results, then one line per mode; exits non-zero if either failed.
# $PILOT_NODE selects the binary (default target/release/pilot_node); $SOAK_OUT a file for
# the two JSON lines.
set -uo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
REPO="$(cd "$HERE/../.." && pwd)"
DURATION="${1:-60}"
PY="${PY:-$REPO/.venv/bin/python}"
export PILOT_NODE="${PILOT_NODE:-$REPO/target/release/pilot_node}"
OUT="${SOAK_OUT:-$(mktemp -t soak-XXXX.json)}"
lock_out="$(mktemp -t soak-lockstep-XXXX.json)"
wall_out="$(mktemp -t soak-wall-XXXX.json)"
"$PY" "$HERE/soak.py" --mode lockstep --duration "$DURATION" --domain 0 >"$lock_out" &
lock_pid=$!
"$PY" "$HERE/soak.py" --mode wall --duration "$DURATION" --domain 1 >"$wall_out" &
wall_pid=$!
wait "$lock_pid"; lock_rc=$?
wait "$wall_pid"; wall_rc=$?
cat "$lock_out" "$wall_out" | tee "$OUT"
"$PY" - "$lock_out" "$wall_out" <<'PYEOF'
import json, sys
for path in sys.argv[1:]:
    try:
        r = json.load(open(path))
    except Exception as e:
        print(f"soak: unreadable result {path}: {e}")
        continue
    if "error" in r:
        print(f"soak {r.get('mode')}: {r['error']}")
        continue
    d = r["diagnostics"]
    print(f"soak {r['mode']}: {r['duration_s']} s, sent {r['sent']}, answered {r['answered']}, lost {r['lost']}, "
          f"nonfinite {r['nonfinite_outputs']}, input_gaps {d.get('input_gaps')}, overruns {d.get('overruns')}, "
          f"RSS {r['rss_kb_first']} -> {r['rss_kb_after_warmup']} (after {r['warmup_s']} s) -> {r['rss_kb_last']} kB "
          f"(growth {r['rss_growth_kb_after_warmup']} kB)"
          + (f"; FAILED: {'; '.join(r['failures'])}" if r["failures"] else "; ok"))
PYEOF
rm -f "$lock_out" "$wall_out"
[[ $lock_rc -eq 0 && $wall_rc -eq 0 ]]
