#!/usr/bin/env bash
# Instruction counts (Ir) per step of the Puma vehicle step and of the coupled loop,
# optimized vs the pre-issue-20 reference step, under callgrind (repeatable on a loaded
# machine, unlike wall time). Only `run_vehicle` / `run_closed_loop` of
# benches/puma_steps.rs are collected (trim and setup excluded).
# Usage: bash benches/callgrind_puma.sh [STEPS] [annotate]
#   STEPS (default 200); "annotate" also prints the top functions (callgrind_annotate).
set -euo pipefail
cd "$(dirname "$0")/.."
steps=${1:-200}
exe=$(nice -n 10 cargo bench --bench puma_steps --no-run 2>&1 \
    | sed -n 's/.*Executable .*(\(.*\)).*/\1/p' | tail -1)
[ -x "$exe" ] || { echo "puma_steps binary not found" >&2; exit 1; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for what in vehicle closed_loop; do
    for variant in reference optimized; do
        f="$out/$what.$variant.out"
        valgrind --tool=callgrind --callgrind-out-file="$f" --collect-atstart=no \
            --toggle-collect="*run_${what}*" "$exe" "$what" "$variant" "$steps" \
            2>/dev/null
        ir=$(callgrind_annotate "$f" 2>/dev/null | awk '/PROGRAM TOTALS/ {gsub(",", "", $1); print $1}')
        printf '%-12s %-10s Ir/step %12.0f  (%s steps)\n' "$what" "$variant" \
            "$(echo "$ir / $steps" | bc -l)" "$steps"
        if [ "${2:-}" = annotate ]; then
            callgrind_annotate --inclusive=no "$f" 2>/dev/null | sed -n '1,40p' | grep -v '^$' | tail -25
        fi
    done
done
