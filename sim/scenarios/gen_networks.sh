#!/usr/bin/env bash
# Regenerates the committed .net.xml files from the plain node/edge files.
# The output is deterministic for a given SUMO version (1.15 here).
set -euo pipefail
cd "$(dirname "$0")"
# The highway has no internal junction lanes: its junctions are straight
# continuations, and with internal lanes SUMO 1.15's LC2013 lane-change model
# trips an assertion (curr.lane != nullptr) a few minutes into the run.
for s in highway downtown; do
  extra=()
  [ "$s" = highway ] && extra=(--no-internal-links true)
  netconvert "${extra[@]}" --node-files "$s.nod.xml" --edge-files "$s.edg.xml" --output-file "$s.net.xml" \
    --no-turnarounds true --tls.default-type static --output.street-names false \
    --no-warnings true --xml-validation never >/dev/null
done
# Drop netconvert's header comment (it holds the time of generation).
for s in highway downtown; do
  python3 -c 'import re,sys; p=sys.argv[1]; t=open(p).read(); open(p,"w").write(re.sub(r"<!-- generated on.*?-->\n*", "", t, count=1, flags=re.S))' "$s.net.xml"
done
