#!/bin/bash
cd /work/main
B=/tmp/tiltbox-s17f
run() { # out angle seed [friction]
  local nails="\"count\": 5, \"length_m\": 0.1, \"embedment_m\": 0.1, \"thickness_m\": 0.005, \"angle_to_surface_deg\": $2"
  [ -n "$4" ] && nails="$nails, \"friction_deg\": $4"
  $B run scenes/A1.json --engine box2d --out runs/s17/$1 --quiet --set /packing/seed=$3 --set '/material="rods-calibrated"' \
    --set "/reinforcement={\"nails\": {$nails}}" --set '/analysis={"every_deg":1.0}' --checkpoint-every 1 --resume > runs/s17/$1.log 2>&1
}
run A1-nails90-cal-seed1 90.0 1
for s in 1 2 3; do run A1-nails90-f35-cal-seed$s 90.0 $s 35.0; done
for s in 1 2 3; do run A1-nails57.5-f35-cal-seed$s 57.5 $s 35.0; done
echo ALLDONE > runs/s17/a1-rough.done
