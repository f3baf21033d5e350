#!/usr/bin/env bash
# Runs the vehicle-link tests N times in a row with a busy-loop process on every core, and counts
# the runs that failed: a test that fails one run in twenty under load is a defect.
#   bench/flake.sh [--runs N] [--json] [-k EXPRESSION] [PYTEST ARGS...]
# Default: 20 runs of -k "tello or mavlink or bridge or contract or fault or commander". --json prints
# {"runs": N, "failed_runs": F} (and the failed runs' last lines go to stderr). Exit 0 only if none failed.
set -u
cd "$(dirname "$0")/.."
runs=20
json=0
expr="tello or mavlink or bridge or contract or fault or commander"
extra=()
while [ $# -gt 0 ]; do
    case "$1" in
        --runs) runs="$2"; shift 2 ;;
        --json) json=1; shift ;;
        -k) expr="$2"; shift 2 ;;
        *) extra+=("$1"); shift ;;
    esac
done
case "$runs" in ''|*[!0-9]*) echo "flake.sh: --runs needs a whole number, got '$runs'" >&2; exit 2 ;; esac
python=.venv/bin/python
[ -x "$python" ] || python=python3

burners=()
stop_burners() { for pid in "${burners[@]}"; do kill "$pid" 2>/dev/null; done; }
trap stop_burners EXIT
for _ in $(seq "$(nproc)"); do
    ( while :; do :; done ) &
    burners+=("$!")
done

failed=0
log=$(mktemp)
for run in $(seq "$runs"); do
    if "$python" -m pytest tests -k "$expr" "${extra[@]}" >"$log" 2>&1; then
        [ "$json" = 1 ] || echo "run $run/$runs: passed ($(tail -n 1 "$log"))"
    else
        failed=$((failed + 1))
        kept="${TMPDIR:-/tmp}/flake-run-$run.log"
        cp "$log" "$kept"
        echo "run $run/$runs: FAILED (whole log: $kept)" >&2
        grep -E "^(FAILED|ERROR)" "$log" >&2 || tail -n 20 "$log" >&2
    fi
done
rm -f "$log"
if [ "$json" = 1 ]; then
    echo "{\"runs\": $runs, \"failed_runs\": $failed}"
else
    echo "$failed of $runs runs failed"
fi
[ "$failed" = 0 ]
