#!/usr/bin/env python3
"""One markdown row per run: failure and run-away angle, the slip surface's shape, depth
and extent along the surface, and the CPU time, from each run's result.json.

    slide_table.py LABEL=RUN_FOLDER ...

The extent is the span of the 5 cm bins along the surface (from the toe) whose moved
layer is at least 5 mm deep, read from slip_surface.profile_along_depth_m.
"""
import json
import os
import sys


def row(label, folder):
    r = json.load(open(os.path.join(folder, "result.json")))
    s = r["slip_surface"]
    deep = [x for x, d in s["profile_along_depth_m"] if d >= 0.005]
    half = 0.5 * s["bin_m"]
    extent = f"{min(deep) - half:.2f}-{max(deep) + half:.2f}" if deep else "-"
    runaway = r.get("runaway_angle_deg")
    return (f"| {label} | {r['failure_angle_deg']:.2f} | {runaway:.2f} | {s['shape']} | "
            f"{100 * s['mean_depth_m']:.1f} | {100 * s['max_depth_m']:.1f} | {extent} | {r['cpu_time_s']:.0f} |"
            if runaway is not None else
            f"| {label} | {r['failure_angle_deg']:.2f} | - | {s['shape']} | {100 * s['mean_depth_m']:.1f} | "
            f"{100 * s['max_depth_m']:.1f} | {extent} | {r['cpu_time_s']:.0f} |")


def main(args):
    if not args:
        sys.exit(__doc__)
    print("| run | failure (deg) | run-away (deg) | slip | mean depth (cm) | deepest (cm) | "
          "moved >= 5 mm, along the surface (m) | CPU (s) |")
    print("| --- | ---: | ---: | --- | ---: | ---: | --- | ---: |")
    for a in args:
        label, folder = a.split("=", 1)
        print(row(label, folder))


if __name__ == "__main__":
    main(sys.argv[1:])
