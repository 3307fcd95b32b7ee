#!/usr/bin/env python3
"""Side-by-side micromechanics of tilt runs made with an `analysis` block, as a Markdown table.

usage: tools/micromechanics_table.py RUN_DIR... > docs/FILE.md

Each RUN_DIR holds result.json and analysis/cells.csv. The columns are the paper's
(MODEL.md section 4): mobilized friction (eq. 13) over the deformed cells, over the slid
layer (rows above the run's slip surface) and per depth row; sigma1 to the surface;
the slip surface. The slid-layer mean is read from result.json when the run wrote it
and otherwise recomputed from cells.csv with the same definition (analysis_recorder.cpp).
"""
import csv
import json
import math
import os
import sys


def fmt(v, digits=1):
    return "-" if v is None else f"{v:.{digits}f}"


def slid_layer_mean(cells, state, slip_depth):
    vals = [float(c["mobilized_friction_deg"]) for c in cells
            if c["state"] == state and c["mobilized_friction_deg"] != ""
            and (int(c["row"]) == 0 or float(c["depth0_m"]) < slip_depth)]
    return sum(vals) / len(vals) if vals else None


def stress_ratio_friction(cells, state, slip_depth):
    vals = [float(c["tau_over_sigma_surface_plane"]) for c in cells
            if c["state"] == state and (int(c["row"]) == 0 or float(c["depth0_m"]) < slip_depth)]
    return math.degrees(math.atan(sum(vals) / len(vals))) if vals else None


def row_means(cells, state):
    rows = {}
    for c in cells:
        if c["state"] == state and c["mobilized_friction_deg"] != "":
            rows.setdefault(int(c["row"]), []).append(float(c["mobilized_friction_deg"]))
    return [sum(v) / len(v) for _, v in sorted(rows.items())]


def main(dirs):
    print("| run | engine | material | failure angle (deg) | state | phi_mo deformed cells (n) | "
          "phi_mo slid layer | atan(tau/sigma) slid layer | phi_mo by row, 9 mm each from the surface | sigma1 to surface (band) | "
          "F_S slid layer (phi 23) | slip surface | max depth (m) | analysis wall (s) | run wall (s) |")
    print("|" + " --- |" * 15)
    for d in dirs:
        r = json.load(open(os.path.join(d, "result.json")))
        cells = list(csv.DictReader(open(os.path.join(d, "analysis", "cells.csv"))))
        a = r["analysis"]
        slip = r["slip_surface"]
        for key in ("at_start", "at_failure", "at_end"):
            s = a.get(key)
            if s is None:
                continue
            state = s.get("label", key[3:])
            slid = s.get("mean_mobilized_friction_slid_layer_deg")
            if slid is None and state != "start":
                slid = slid_layer_mean(cells, state, slip["max_depth_m"])
            fs = s.get("safety_factor_slid_layer")
            if fs is None and slid:
                fs = math.tan(math.radians(23.0)) / math.tan(math.radians(slid))
            ratio = s.get("stress_ratio_friction_slid_layer_deg")
            if ratio is None and state != "start":
                ratio = stress_ratio_friction(cells, state, slip["max_depth_m"])
            rows = " / ".join(fmt(v) for v in row_means(cells, state))
            print(f"| {os.path.basename(d.rstrip('/'))} | {r['engine']} | {r['material'].get('name', '?')} | "
                  f"{fmt(r['failure_angle_deg'], 2)} | {state} {fmt(s['slope_deg'], 2)} | "
                  f"{fmt(s['mean_mobilized_friction_deformed_deg'])} ({s['deformed_cells']}) | {fmt(slid)} | {fmt(ratio)} | {rows} | "
                  f"{fmt(s['region_sigma1_to_surface_deg'])} | {fmt(fs, 2)} | {slip['shape']} | "
                  f"{fmt(slip['max_depth_m'], 3)} | {fmt(a.get('wall_time_s'), 2)} | {fmt(r['wall_time_s'], 0)} |")


if __name__ == "__main__":
    main(sys.argv[1:])
