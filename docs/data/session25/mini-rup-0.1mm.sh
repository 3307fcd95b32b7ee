#!/bin/bash
# Session 25: the B2 at 0.31 scale at 25 weights with bridges spanning gaps up to 0.1 mm, about
# an eighth of a rod's radius and the order of a real meniscus's rupture distance. The test: if
# the engines' dependence on their resolution comes from bonds that break at relative
# displacements comparable to the elastic ones, a rupture distance far above those should make
# the two dem stiffnesses and the two Box2D steps agree. Run as two lanes, one per core, each
# waiting for one of mini-rup-fine.sh's runs to finish (pass its bench-accuracy pid):
#   mini-rup-0.1mm.sh dem PID    (stiffness x0.001, then x0.003)
#   mini-rup-0.1mm.sh box2d PID  (0.5 ms, then 0.25 ms)
# The largest box angle is raised to 60 deg (a 77.9 deg slope): the longer bridges bond more
# pairs, and the 0.01 mm runs already failed within 3 deg of session 24's 47 deg limit.
cd "$(dirname "$0")/../../.."  # the repository root
export TILTBOX_BIN=${TILTBOX_BIN:-/tmp/tiltbox-s25}  # a copy of the Release build of 28dab67
common=(--seeds "1" --jobs 1 --set /adhesion/force_N=0.0667 --set /adhesion/rupture_distance_m=0.0001 --set /box/length=0.25 --set /box/height=0.1 --set /packing/region/crest_height=0.08 --set /tilt/freeze_below_depth_m=10 --set /tilt/max_box_angle_deg=60 --study mini-B2-P0.0667-rup0.1mm)
[ -n "${2:-}" ] && while kill -0 "$2" 2>/dev/null; do sleep 20; done
case "$1" in
  dem)   tools/bench-accuracy scenes/B2.json --engine dem --settings "k0.001 k0.003" "${common[@]}" ;;
  box2d) tools/bench-accuracy scenes/B2.json --engine box2d --settings "default dt025" "${common[@]}" ;;
esac
