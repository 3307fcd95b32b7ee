#!/usr/bin/env python3
"""docs/nail-angle.md (+ nail-angle.png) from the nail-angle sweep
(tiltbox sweep scenes/sweeps/nail-angle.json): the failure angle against the nails'
installation angle to the surface, mean and range over packing seeds, the optimum, and
where it lies against the sigma_3 direction of the unreinforced slope.

    tools/nail_angle_report.py runs/sweeps/nail-angle docs/nail-angle.md [--unreinforced RESULT.json]
                               [--sweep scenes/sweeps/nail-angle.json]

--unreinforced names a run of the same slope without nails and with an analysis block: its
principal stress cells at failure give the measured sigma_1 direction (sigma_3 lies at 90 deg
to it), and its failure angle is the baseline the nails are measured against. --sweep names
the sweep file the runs came from (default: the D-case study); its description heads the page.
"""
import argparse
import csv
import json
import pathlib
import statistics
import sys

POINTER = "/reinforcement/nails/angle_to_surface_deg"


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("folder", type=pathlib.Path)
    parser.add_argument("out", type=pathlib.Path)
    parser.add_argument("--unreinforced", type=pathlib.Path)
    parser.add_argument("--sweep", type=pathlib.Path, default=pathlib.Path("scenes/sweeps/nail-angle.json"))
    args = parser.parse_args()
    folder, out = args.folder, args.out
    sigma3 = baseline = None
    if args.unreinforced:
        r = json.loads(args.unreinforced.read_text())
        s1 = r.get("analysis", {}).get("at_failure", {}).get("region_sigma1_to_surface_deg")
        sigma3 = None if s1 is None else 90.0 - s1
        baseline = r.get("failure_angle_deg")
    description = json.loads(args.sweep.read_text()).get("description", "")
    rows = list(csv.DictReader(open(folder / "results.csv"))) if (folder / "results.csv").exists() else []
    by_angle = {}
    for r in rows:
        if r["status"] == "completed" and r["failure_angle_deg"]:
            by_angle.setdefault(float(r[POINTER]), []).append(float(r["failure_angle_deg"]))
    lines = ["# Nail angle: failure angle against the installation angle", "",
             f"Made by `tiltbox sweep {args.sweep}` then",
             f"`tools/nail_angle_report.py {' '.join(sys.argv[1:])}`.", "", description, "",
             "Angles are to the surface: 90 = perpendicular (D1), 57.5 = the paper's sigma_3 direction (D2),",
             "below 90 leaning upslope into the slope.", ""]
    if not by_angle:
        lines += ["No run of the sweep has finished yet (each is a B1-sized run, about an hour on Box2D",
                  "on this machine: the sweep's 87 runs are a cluster job, `sbatch runs/sweeps/nail-angle/sweep.sbatch`)."]
        out.write_text("\n".join(lines) + "\n")
        print(f"wrote {out}")
        return
    lines += ["| angle to surface (deg) | seeds | mean failure angle (deg) | range (deg) |", "|---|---|---|---|"]
    means = {a: statistics.mean(v) for a, v in by_angle.items()}
    for a in sorted(by_angle):
        v = by_angle[a]
        lines.append(f"| {a:g} | {len(v)} | {means[a]:.2f} | {min(v):.2f}-{max(v):.2f} |")
    best = max(means, key=means.get)
    lines += ["", f"Optimum: **{best:g} deg** to the surface (mean failure angle {means[best]:.2f} deg)."]
    if baseline is not None:
        lines.append(f"Without nails the same slope fails at {baseline:.2f} deg ({args.unreinforced}): "
                     f"the best nails add {means[best] - baseline:+.2f} deg, the worst {min(means.values()) - baseline:+.2f}.")
    if sigma3 is not None:
        lines.append(f"The unreinforced slope's sigma_3 lies at {sigma3:.1f} deg to the surface at failure "
                     f"(from {args.unreinforced}): the optimum is {best - sigma3:+.1f} deg from it.")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        xs = sorted(by_angle)
        fig, ax = plt.subplots(figsize=(7, 4))
        ax.errorbar(xs, [means[a] for a in xs],
                    yerr=[[means[a] - min(by_angle[a]) for a in xs], [max(by_angle[a]) - means[a] for a in xs]], fmt="o-")
        ax.axvline(57.5, ls="--", color="grey", label="paper's sigma_3 (57.5)")
        if baseline is not None:
            ax.axhline(baseline, ls="-.", color="green", label=f"no nails ({baseline:.2f})")
        if sigma3 is not None:
            ax.axvline(sigma3, ls=":", color="red", label=f"measured sigma_3 ({sigma3:.1f})")
        ax.set_xlabel("nail angle to the surface (deg)")
        ax.set_ylabel("failure angle (deg)")
        ax.legend()
        fig.tight_layout()
        fig.savefig(out.with_suffix(".png"), dpi=120)
        lines += ["", f"![nail angle]({out.with_suffix('.png').name})"]
    except ImportError:  # loudly: the plot is part of the page
        print(f"nail_angle_report: no plot: this python ({sys.executable}) has no matplotlib; "
              "Debian's /usr/bin/python3 has it once tools/setup has run", file=sys.stderr)
    out.write_text("\n".join(lines) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
