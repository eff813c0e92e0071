#!/bin/bash
# Wall time, exit code, stops, POIs observed and unplanned legs of `scantour plan` under a
# series of time limits (docs/results.md, "The first tour under a time limit").
# Usage: benchmarks/tools/time_limits.sh SCANTOUR DIR [LIMIT ...]
#   DIR holds district.ply and district.scenario.yaml (`scantour dataset district -o DIR`).
set -u
B=$1
D=$2
shift 2
LIMITS=${*:-5 10 20 30 60}
OUT=$(mktemp -d)
for T in $LIMITS; do
  s=$(date +%s.%N)
  "$B" --json plan "$D/district.ply" --scenario "$D/district.scenario.yaml" -o "$OUT/p$T" \
    --time-limit "$T" --overwrite >"$OUT/p$T.json" 2>"$OUT/p$T.err"
  rc=$?
  e=$(date +%s.%N)
  python3 - "$T" "$rc" "$s" "$e" "$OUT" <<'PY'
import json, os, sys
T, rc, s, e, out = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), sys.argv[5]
p = os.path.join(out, "p%s" % T, "plan.json")
if os.path.exists(p):
    d = json.load(open(p))
    obs = sum(len(x["observes"]) for x in d["stops"])
    print("limit %s wall %.2f exit %d stops %d observed %d unplanned %d of %d legs length %.0f "
          "cost %.0f %s" % (T, e - s, rc, len(d["stops"]), obs, d.get("unplanned_legs", 0),
                            len(d["legs"]), d["length"], d["cost"], d["tour_status"]))
else:
    err = open(os.path.join(out, "p%s.err" % T)).read().strip().splitlines()
    print("limit %s wall %.2f exit %d no plan: %s" % (T, e - s, rc, err[-1] if err else ""))
PY
done
rm -rf "$OUT"
