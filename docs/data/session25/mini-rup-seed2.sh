#!/bin/bash
# Session 25: a second packing seed for the one-curve reading: Box2D at 0.25 ms and the dem
# engine at x0.001, whose displacements before failure were nearly equal on seed 1 (0.0141
# and 0.0130 mm) and whose angles 1.03 deg apart. The two runs side by side, one core each.
cd "$(dirname "$0")/../../.."  # the repository root
export TILTBOX_BIN=${TILTBOX_BIN:-/tmp/tiltbox-s25}  # a copy of the Release build of 28dab67
common=(--seeds "2" --jobs 1 --set /adhesion/force_N=0.0667 --set /adhesion/rupture_distance_m=0.00001 --set /box/length=0.25 --set /box/height=0.1 --set /packing/region/crest_height=0.08 --set /tilt/freeze_below_depth_m=10 --set /tilt/max_box_angle_deg=47 --study mini-B2-P0.0667-rup0.01mm)
tools/bench-accuracy scenes/B2.json --engine box2d --settings "dt025" "${common[@]}" &
tools/bench-accuracy scenes/B2.json --engine dem --settings "k0.001" "${common[@]}"
wait
