#!/bin/bash
cd /work/main
while [ ! -f runs/s17/a1-rough.done ]; do sleep 20; done
B=/tmp/tiltbox-s17v
run() { # out angle seed
  local nails="\"count\": 5, \"length_m\": 0.1, \"embedment_m\": 0.1, \"thickness_m\": 0.005, \"angle_to_surface_deg\": $2, \"void_only\": true"
  $B run scenes/A1.json --engine box2d --out runs/s17/$1 --quiet --set /packing/seed=$3 --set '/material="rods-calibrated"' \
    --set "/reinforcement={\"nails\": {$nails}}" --set '/analysis={"every_deg":1.0}' --checkpoint-every 1 --resume > runs/s17/$1.log 2>&1
}
for s in 1 2 3; do run A1-void90-cal-seed$s 90.0 $s; done
for s in 1 2 3; do run A1-void57.5-cal-seed$s 57.5 $s; done
echo ALLDONE > runs/s17/a1-void.done
