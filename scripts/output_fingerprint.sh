#!/usr/bin/env bash
# Writes the JSON results of the repository's own inputs into one directory, so
# that a refactoring can be checked to change no number:
#   scripts/output_fingerprint.sh OLD/formtune before/   # the old program
#   scripts/output_fingerprint.sh build/formtune after/  # the new one
#   diff -r before after
# simulate --json over every preset and scenario and all six cascades, gradient
# --json over every tuning file, tune --json and the controller file of --out
# over three tuning files (a fixed evaluation budget), identify --json over the real log (both methods). Each
# run's stdout, stderr and exit status are kept: a refusal must not change either.
# Wall-clock times (keys "time_s" and "seconds") and tune's history path (a
# temporary file) are dropped from the JSON.
set -uo pipefail
program="$(realpath "$1")"
out="$2"
cd "$(dirname "$0")/.."
mkdir -p "$out"
histories="$(mktemp -d)"  # tune's histories: not results, and not beside the tuning files
trap 'rm -rf "$histories"' EXIT
run() {
  local name="$1"
  shift
  "$program" "$@" > "$out/$name.json" 2> "$out/$name.stderr"
  echo "$?" > "$out/$name.status"
  python3 - "$out/$name.json" <<'PY'
import json, sys
path = sys.argv[1]
try:
    data = json.load(open(path))
except ValueError:
    sys.exit(0)  # a refusal: no JSON to normalise
def strip(node):
    if isinstance(node, dict):
        return {k: strip(v) for k, v in node.items()
                if k not in ("time_s", "seconds") and not (k == "history" and isinstance(v, str))}
    if isinstance(node, list):
        return [strip(v) for v in node]
    return node
with open(path, "w") as f:
    json.dump(strip(data), f, indent=1)
    f.write("\n")
PY
}
for scenario in paper-exp1 paper-exp2 scenarios/*.yaml; do
  run "simulate-$(basename "$scenario" .yaml)" simulate "$scenario" --controller all --json
done
for tuning in tuning/*.yaml tuning/chains/*.yaml; do
  grep -q '^tune:' "$tuning" || continue  # robot and sweep files
  run "gradient-$(basename "$tuning" .yaml)" gradient "$tuning" --json
done
for tuning in tuning/pd-smcv-paper.yaml tuning/pd-smcv-identified.yaml \
  tuning/chains/pd-per-component.yaml; do
  name="tune-$(basename "$tuning" .yaml)"
  run "$name" tune "$tuning" --json --max-evaluations 60 --history "$histories/$name.csv" \
    --out "$out/$name-controller.yaml"
done
run identify-output-error identify data/mrclam-real-fit.csv --json
run identify-equation-error identify data/mrclam-real-fit.csv --method equation-error --json
echo "output_fingerprint: $(ls "$out"/*.json | wc -l) runs in $out"
