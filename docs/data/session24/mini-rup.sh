#!/bin/bash
# Session 24: the B2 at 0.31 scale at 25 weights with bridges spanning 0.01 mm gaps: Box2D at
# 0.5 and 0.25 ms, the dem engine at stiffness x0.001, x0.003 and x0.01, one run at a time in
# this order (the session ran the last line as a second script once the others had finished).
cd "$(dirname "$0")/../../.."  # the repository root
export TILTBOX_BIN=${TILTBOX_BIN:-/tmp/tiltbox-s24}  # a copy of the Release build of c7b5898
common=(--seeds "1" --jobs 1 --set /adhesion/force_N=0.0667 --set /adhesion/rupture_distance_m=0.00001 --set /box/length=0.25 --set /box/height=0.1 --set /packing/region/crest_height=0.08 --set /tilt/freeze_below_depth_m=10 --set /tilt/max_box_angle_deg=47 --study mini-B2-P0.0667-rup0.01mm)
tools/bench-accuracy scenes/B2.json --engine box2d --settings "default" "${common[@]}"
tools/bench-accuracy scenes/B2.json --engine dem --settings "k0.001" "${common[@]}"
tools/bench-accuracy scenes/B2.json --engine box2d --settings "dt025" "${common[@]}"
tools/bench-accuracy scenes/B2.json --engine dem --settings "k0.003" "${common[@]}"
tools/bench-accuracy scenes/B2.json --engine dem --settings "default" "${common[@]}"
