#!/bin/bash
# The session-17 sheet study on the A1 proxy (docs/stabilization.md, "The sheet model taken
# apart"): five 10 cm sheets, 5 mm thick, rods-calibrated, Box2D, seeds 1-3 at 90 and 57.5
# deg, one variant per call:
#   a1-sheets.sh rough   # friction_deg 35 (and seed 1 at 90 deg with the rods' friction)
#   a1-sheets.sh void    # void_only: the rods removed, no sheet
#   a1-sheets.sh push    # insertion "push"
# Session 17 ran the three in that order, one after another, each on the build of the commit
# that brought its option: BIN=/tmp/tiltbox-s17f (afc2023), -s17v (5a2a7b4), -s17q (970b37a).
set -euo pipefail
cd "$(dirname "$0")/../../.."
variant=${1:?usage: a1-sheets.sh rough|void|push}
B=${BIN:-build/release/src/tiltbox}
run() { # out angle seed [extra nail fields]
  local nails="\"count\": 5, \"length_m\": 0.1, \"embedment_m\": 0.1, \"thickness_m\": 0.005, \"angle_to_surface_deg\": $2${4:+, $4}"
  "$B" run scenes/A1.json --engine box2d --out runs/s17/$1 --quiet --set /packing/seed=$3 --set '/material="rods-calibrated"' \
    --set "/reinforcement={\"nails\": {$nails}}" --set '/analysis={"every_deg":1.0}' --checkpoint-every 1 --resume > runs/s17/$1.log 2>&1
}
mkdir -p runs/s17
case $variant in
  rough) run A1-nails90-cal-seed1 90.0 1
         prefix=A1-nails; tag=-f35; extra='"friction_deg": 35.0' ;;
  void)  prefix=A1-void; tag=""; extra='"void_only": true' ;;
  push)  prefix=A1-push; tag=""; extra='"insertion": "push"' ;;
  *) echo "a1-sheets.sh: unknown variant $variant (rough, void or push)" >&2; exit 2 ;;
esac
for angle in 90.0 57.5; do
  for s in 1 2 3; do run "$prefix${angle%.0}$tag-cal-seed$s" "$angle" "$s" "$extra"; done
done
