#!/usr/bin/env bash
# Throughput of `formtune tune` on 1 process vs `mpirun -n 2` (one thread per
# rank) on tuning/mpi-throughput.yaml; checks that both give the same result.
# Run it on an otherwise idle machine (docs/cluster.md).
#   bash tuning/mpi-throughput.sh [build/formtune]
set -euo pipefail
cd "$(dirname "$0")/.."
formtune=${1:-build/formtune}
out=$(mktemp -d)
t0=$(date +%s.%N)
"$formtune" tune tuning/mpi-throughput.yaml --json --history "$out/1.csv" > "$out/1.json"
t1=$(date +%s.%N)
timeout 600 mpirun --allow-run-as-root --oversubscribe -n 2 "$formtune" tune tuning/mpi-throughput.yaml \
  --json --history "$out/2.csv" > "$out/2.json"
t2=$(date +%s.%N)
python3 - "$out" "$t0" "$t1" "$t2" <<'PY'
import json, sys
out, t0, t1, t2 = sys.argv[1], *map(float, sys.argv[2:])
a, b = (json.load(open(f"{out}/{n}.json"))["results"][0] for n in (1, 2))
same = a["cost"] == b["cost"] and a["gains"] == b["gains"] and a["ise"] == b["ise"]
print(f"1 rank : {t1 - t0:6.2f} s   cost {a['cost']['final']!r}")
print(f"2 ranks: {t2 - t1:6.2f} s   cost {b['cost']['final']!r}   identical: {same}")
print(f"throughput 2 ranks / 1 rank: {(t1 - t0) / (t2 - t1):.2f}x")
sys.exit(0 if same else 1)
PY
