#!/usr/bin/env python3
"""What the nails and tape strips of one analysed run carried (docs/analysis.md, "What the
reinforcement carries"): a markdown page from OUT/analysis/reinforcement.csv and
reinforcement-sections.csv and OUT/result.json.

    tools/reinforcement_report.py OUT PAGE.md [--states start,failure,end] [--command "..."]

For each chosen state (default: the start of tilting, failure and the end) a table with a
row per inclusion: contacts and their sliding share, the contact force along and across
its axis, the largest tension, compression, shear and bending moment over its sections and
the depth where the moment peaks, its displacement and rotation since tilting began; then
each nail's bending-moment profile at failure against depth, beside the slip surface the
run found. --command is printed as the command that made the run.
"""
import argparse
import csv
import json
import pathlib
import sys


def rows_of(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def state_names(rows):
    names = []
    for r in rows:
        if r["state"] not in names:
            names.append(r["state"])
    return names


def num(x, digits):
    return f"{float(x):.{digits}f}"


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("out_dir", type=pathlib.Path)
    parser.add_argument("page", type=pathlib.Path)
    parser.add_argument("--states", default="start,failure,end")
    parser.add_argument("--command", default="")
    args = parser.parse_args()

    analysis = args.out_dir / "analysis"
    table, sections_file, result_file = (analysis / "reinforcement.csv", analysis / "reinforcement-sections.csv",
                                         args.out_dir / "result.json")
    for f in (table, sections_file, result_file):
        if not f.is_file():
            print(f"reinforcement_report: no {f} (a run of a scene with nails or tape and an analysis block)",
                  file=sys.stderr)
            return 2
    rows, sections = rows_of(table), rows_of(sections_file)
    result = json.loads(result_file.read_text())
    wanted = [s for s in args.states.split(",") if s]
    present = state_names(rows)
    missing = [s for s in wanted if s not in present]
    if missing:
        print(f"reinforcement_report: {table} has no state {', '.join(missing)} (it has {', '.join(present)})",
              file=sys.stderr)
        return 2

    slip = result.get("slip_surface", {})
    lines = [f"# What the reinforcement carried: {result.get('scene', args.out_dir.name)}", ""]
    if args.command:
        lines += [f"Run: `{args.command}`", ""]
    made_by = f"tools/reinforcement_report.py {args.out_dir} {args.page}"
    if args.states != "start,failure,end":
        made_by += f" --states {args.states}"
    lines += [f"Made by `{made_by}`.", ""]
    fa = result.get("failure_angle_deg")
    lines += [f"Failure angle {fa:.2f} deg; slip surface {slip.get('shape', '?')}, "
              f"mean depth {100 * slip.get('mean_depth_m', float('nan')):.1f} cm, "
              f"deepest {100 * slip.get('max_depth_m', float('nan')):.1f} cm (at the end of the run)."
              if fa is not None else "The run did not fail.", ""]
    lines += ["Forces in N per rod (0.05 m of rod), moments in N m per rod. Axis: a nail's from its head to its "
              "tip, a strip's upslope; axial > 0 is tension (docs/analysis.md).", ""]
    for state in wanted:
        here = [r for r in rows if r["state"] == state]
        lines += [f"## {state} ({num(here[0]['slope_deg'], 2)} deg)", "",
                  "| inclusion | contacts | sliding | along axis (N) | across (N) | weight (N) | max tension (N) "
                  "| max compression (N) | max shear (N) | max moment (N m) | at depth (cm) | moved (mm) | turned (deg) |",
                  "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
        for r in here:
            lines.append(f"| {r['kind']} {r['index']} | {r['contacts']} | {100 * float(r['sliding_fraction']):.0f} % "
                         f"| {num(r['axial_n'], 3)} | {num(r['normal_n'], 3)} | {num(r['weight_n'], 4)} "
                         f"| {num(r['max_tension_n'], 3)} | {num(r['max_compression_n'], 3)} "
                         f"| {num(r['max_abs_shear_n'], 3)} | {float(r['max_abs_moment_nm']):.2e} "
                         f"| {100 * float(r['max_moment_depth_m']):.1f} | {1000 * float(r['displacement_m']):.2f} "
                         f"| {num(r['rotation_deg'], 2)} |")
        lines.append("")

    nails = sorted({int(r["index"]) for r in sections if r["kind"] == "nail"})
    at_failure = [r for r in sections if r["state"] == "failure" and r["kind"] == "nail"]
    if nails and at_failure:
        lines += ["## Nails at failure: bending moment (N m per rod) against depth", "",
                  "Sections every twentieth of the sheet's length; depth under the settled surface.", "",
                  "| depth (cm) | " + " | ".join(f"nail {k}" for k in nails) + " |",
                  "| ---: | " + " | ".join("---:" for _ in nails) + " |"]
        by_nail = {k: [r for r in at_failure if int(r["index"]) == k] for k in nails}
        for i in range(0, min(len(v) for v in by_nail.values()), 2):
            depth = float(by_nail[nails[0]][i]["depth_m"])
            lines.append(f"| {100 * depth:.1f} | " +
                         " | ".join(f"{float(by_nail[k][i]['moment_nm']):.2e}" for k in nails) + " |")
        lines += ["", "(Depths are nail 0's; the sheets lie at one angle, so the others' differ by their turn.)", ""]
    args.page.write_text("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
