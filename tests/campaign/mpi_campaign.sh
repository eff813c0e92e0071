#!/usr/bin/env bash
# A 2 x 2 campaign of 250 m tiles under `mpirun -np 1` and `-np 2` (one thread a rank): the
# second run's tiles are shared by both ranks, and every file, tiles included, is the same
# bytes as the first run's (timings.json aside).
#   mpi_campaign.sh SCANTOUR MPIEXEC
set -euo pipefail
cli=$1
mpiexec=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$cli" dataset city --tiles 2 --pois 40 --tile-size 250 --seed 3 -q -o "$work/city"
"$mpiexec" --oversubscribe -np 1 "$cli" campaign "$work/city/campaign.yaml" -o "$work/one" -q
"$mpiexec" --oversubscribe -np 2 "$cli" campaign "$work/city/campaign.yaml" -o "$work/two" \
  2> "$work/two.log" > /dev/null
grep -q '^rank 0: tile' "$work/two.log" || { echo "rank 0 ran no tile"; cat "$work/two.log"; exit 1; }
grep -q '^rank 1: tile' "$work/two.log" || { echo "rank 1 ran no tile"; cat "$work/two.log"; exit 1; }
for f in plan.json waypoints.csv plan.gpkg route.geojson route.gpx plan.png plan.svg; do
  cmp "$work/one/$f" "$work/two/$f"
done
diff -r "$work/one/tiles" "$work/two/tiles"
echo "mpi_campaign: -np 1 and -np 2 wrote the same files"
