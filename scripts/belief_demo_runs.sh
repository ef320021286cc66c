#!/usr/bin/env bash
# Runs `scadas demo --vision --json` N times on each scenario (default 20)
# and prints the distribution of max_revisit_spread_mph and, over every
# recommendation, of the amount by which it exceeded the policy on the
# renderer's true facts (docs/belief.md quotes the latest figures).
#   scripts/belief_demo_runs.sh [N] [build/scadas]
# About 20 s of one core per run. Needs python3 for the summary.
set -euo pipefail
n=${1:-20}
scadas=${2:-build/scadas}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for scenario in highway downtown; do
  for i in $(seq 1 "$n"); do
    "$scadas" demo --vision --json --scenario "$scenario" --driver-seed "$i" >"$out/$scenario-$i.json" 2>/dev/null ||
      echo "run $scenario $i failed (exit $?)" >&2
  done
done
python3 - "$out" <<'PY'
import collections, glob, json, sys
d = sys.argv[1]
for scenario in ("highway", "downtown"):
    spreads, overs, failed = collections.Counter(), collections.Counter(), 0
    for f in sorted(glob.glob(f"{d}/{scenario}-*.json")):
        try:
            j = json.load(open(f))
        except Exception:
            failed += 1
            continue
        if j.get("error"):
            failed += 1
        spreads[j["max_revisit_spread_mph"]] += 1
        for r in j["revisits"]:
            for o in r.get("over_truth_mph", []):
                overs[o] += 1
    total = sum(overs.values())
    zero = overs.get(0, 0)
    print(json.dumps({
        "scenario": scenario,
        "runs": sum(spreads.values()), "failed_runs": failed,
        "max_revisit_spread_mph": {str(k): v for k, v in sorted(spreads.items())},
        "over_truth_mph": {str(k): v for k, v in sorted(overs.items())},
        "recommendations": total,
        "at_or_below_truth_pct": round(100.0 * zero / total, 1) if total else None,
        "max_over_truth_mph": max(overs) if overs else None,
    }))
PY
