#!/usr/bin/env python3
"""docs/nail-angle.md (+ nail-angle.png) from a nail-angle sweep
(tiltbox sweep scenes/sweeps/nail-angle.json): the failure angle against the nails'
installation angle to the surface, mean and range over packing seeds, the change against
the same slope without nails (paired by seed), the optimum, and where it lies against the
sigma_3 direction of the unreinforced slope.

    tools/nail_angle_report.py runs/sweeps/nail-angle docs/nail-angle.md
        [--sweep scenes/sweeps/nail-angle.json] [--baseline RESULT.json ...] [--stress RESULT.json]

--sweep names the sweep file the runs came from (default: the D-case study); its description
heads the page. --baseline names runs of the same slope without nails, one per packing seed,
made the same way as the sweep's (checkpoints included: on Box2D they change the broad
phase's order, docs/checkpoints.md); each nail run is compared with the one on its seed.
--stress names an unreinforced run with an analysis block: its principal stress at failure
gives the measured sigma_1 direction, and sigma_3 lies at 90 deg to it.

A run whose slope was already sliding when the tilt began (results.csv failed_as_tilt_began)
is marked: its failure angle is the slope it settled at, an upper bound, not a measurement.
"""
import argparse
import csv
import json
import pathlib
import statistics
import sys

POINTER = "/reinforcement/nails/angle_to_surface_deg"


def packing_seed(result):
    """The packing seed a result.json ran on: its /packing/seed override, else its scene's."""
    for o in result.get("overrides", []):
        if o.startswith("/packing/seed="):
            return int(o.split("=", 1)[1])
    return int(json.loads(pathlib.Path(result["scene_file"]).read_text())["packing"]["seed"])


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("folder", type=pathlib.Path)
    parser.add_argument("out", type=pathlib.Path)
    parser.add_argument("--sweep", type=pathlib.Path, default=pathlib.Path("scenes/sweeps/nail-angle.json"))
    parser.add_argument("--baseline", type=pathlib.Path, nargs="+", default=[])
    parser.add_argument("--stress", type=pathlib.Path)
    args = parser.parse_args()
    folder, out = args.folder, args.out

    baseline = {}  # packing seed -> failure angle without nails
    for path in args.baseline:
        r = json.loads(path.read_text())
        baseline[packing_seed(r)] = r["failure_angle_deg"]
    sigma3, band = None, ""
    if args.stress:
        at_failure = json.loads(args.stress.read_text()).get("analysis", {}).get("at_failure", {})
        s1 = at_failure.get("region_sigma1_to_surface_deg")
        sigma3 = None if s1 is None else 90.0 - s1
        cell_rows = at_failure.get("rows") or []
        if cell_rows:  # the region the stress is averaged over: the cells' band
            band = f" in the cells' band down to {100 * cell_rows[-1]['depth_m'][1]:.1f} cm"
    description = json.loads(args.sweep.read_text()).get("description", "")

    rows = list(csv.DictReader(open(folder / "results.csv"))) if (folder / "results.csv").exists() else []
    by_angle = {}  # angle -> {seed: failure angle}
    began = set()  # (angle, seed) whose slope slid as the tilt began
    for r in rows:
        if r["status"] == "completed" and r["failure_angle_deg"]:
            by_angle.setdefault(float(r[POINTER]), {})[int(r["seed"])] = float(r["failure_angle_deg"])
            if r.get("failed_as_tilt_began") == "true":
                began.add((float(r[POINTER]), int(r["seed"])))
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

    means = {a: statistics.mean(v.values()) for a, v in by_angle.items()}
    # The change the nails make on each seed's own packing: the seeds' scatter cancels.
    gains = {a: [x - baseline[s] for s, x in v.items() if s in baseline] for a, v in by_angle.items()}
    if baseline:
        lines += [f"Without nails (seeds {', '.join(str(s) for s in sorted(baseline))}): "
                  + ", ".join(f"{baseline[s]:.2f}" for s in sorted(baseline))
                  + f" deg, mean {statistics.mean(baseline.values()):.2f} "
                  f"({', '.join(str(p) for p in args.baseline)}).", ""]
    lines += ["| angle to surface (deg) | seeds | failure angle per seed (deg) | mean (deg) | range (deg) | change against no nails, paired by seed (mean; range) |",
              "|---|---|---|---|---|---|"]
    for a in sorted(by_angle):
        v, g = by_angle[a], gains[a]
        per_seed = ", ".join(f"{s}: {v[s]:.2f}" + ("*" if (a, s) in began else "") for s in sorted(v))
        change = f"{statistics.mean(g):+.2f}; {min(g):+.2f} to {max(g):+.2f}" if g else ""
        lines.append(f"| {a:g} | {len(v)} | {per_seed} | {means[a]:.2f} | {min(v.values()):.2f}-{max(v.values()):.2f} | {change} |")
    if began:
        lines += ["", "\\* the slope was already sliding as the tilt began: its failure angle is the slope it "
                  "settled at, an upper bound (result.json `failed_as_tilt_began`)."]
    best = max(means, key=means.get)
    lines += ["", f"Optimum: **{best:g} deg** to the surface (mean failure angle {means[best]:.2f} deg"
              + (f", {statistics.mean(gains[best]):+.2f} deg against no nails" if gains[best] else "") + ")."]
    if max(len(v) for v in by_angle.values()) < 2:
        # One packing per angle: the curve cannot tell the nails' effect from the packing's scatter.
        lines.append("One packing seed per angle: this sweep does not measure the scatter between packings, so a "
                     "difference between angles smaller than that scatter is not resolved.")
    if sigma3 is not None:
        lines.append(f"The unreinforced slope's sigma_3 lies at {sigma3:.1f} deg to the surface at failure{band} "
                     f"(from {args.stress}): the optimum is {best - sigma3:+.1f} deg from it.")
    if not plot(by_angle, means, baseline, sigma3, out.with_suffix(".png")):
        print(f"nail_angle_report: no plot: this python ({sys.executable}) has no matplotlib; "
              "Debian's /usr/bin/python3 has it once tools/setup has run", file=sys.stderr)
    else:
        lines += ["", f"![nail angle]({out.with_suffix('.png').name})"]
    out.write_text("\n".join(lines) + "\n")
    print(f"wrote {out}")


def plot(by_angle, means, baseline, sigma3, png):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:  # the caller says so aloud: the plot is part of the page
        return False
    xs = sorted(by_angle)
    fig, ax = plt.subplots(figsize=(7, 4))
    for s in sorted({s for v in by_angle.values() for s in v}):
        pts = [(a, by_angle[a][s]) for a in xs if s in by_angle[a]]
        ax.plot([p[0] for p in pts], [p[1] for p in pts], ".", alpha=0.5, label=f"seed {s}")
    ax.plot(xs, [means[a] for a in xs], "o-", color="black", label="mean over seeds")
    ax.axvline(57.5, ls="--", color="grey", label="paper's sigma_3 (57.5)")
    if sigma3 is not None:
        ax.axvline(sigma3, ls=":", color="red", label=f"measured sigma_3 ({sigma3:.1f})")
    if baseline:
        b = statistics.mean(baseline.values())
        ax.axhline(b, ls="-.", color="green", label=f"no nails ({b:.2f})")
    ax.set_xlabel("nail angle to the surface (deg)")
    ax.set_ylabel("failure angle (deg)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    return True


if __name__ == "__main__":
    main()
