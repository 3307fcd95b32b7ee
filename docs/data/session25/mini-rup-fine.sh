#!/bin/bash
# Session 25: session 24's B2 at 0.31 scale at 25 weights with bridges spanning 0.01 mm gaps,
# one step finer on each engine: Box2D at 0.125 ms and the dem engine at stiffness x0.03,
# the two runs side by side (one core each). Do the engines rise towards one limit?
cd "$(dirname "$0")/../../.."  # the repository root
export TILTBOX_BIN=${TILTBOX_BIN:-/tmp/tiltbox-s25}  # a copy of the Release build of 28dab67
common=(--seeds "1" --jobs 1 --set /adhesion/force_N=0.0667 --set /adhesion/rupture_distance_m=0.00001 --set /box/length=0.25 --set /box/height=0.1 --set /packing/region/crest_height=0.08 --set /tilt/freeze_below_depth_m=10 --set /tilt/max_box_angle_deg=47 --study mini-B2-P0.0667-rup0.01mm)
case "${1:-both}" in
  box2d) tools/bench-accuracy scenes/B2.json --engine box2d --settings "dt0125" "${common[@]}" ;;
  dem)   tools/bench-accuracy scenes/B2.json --engine dem --settings "k0.03" "${common[@]}" ;;
  both)  "$0" box2d & "$0" dem; wait ;;
esac
