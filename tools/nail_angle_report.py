#!/usr/bin/env python3
"""docs/nail-angle.md (+ nail-angle.png) from a nail-angle sweep
(tiltbox sweep scenes/sweeps/nail-angle.json): the failure angle against the nails'
installation angle to the surface, mean and range over packing seeds, the change against
the same slope without nails (paired by seed), the optimum, and where it lies against the
sigma_3 direction of the unreinforced slope.

    tools/nail_angle_report.py runs/sweeps/nail-angle docs/nail-angle.md
        [--sweep SWEEP.json ...] [--baseline RESULT.json ...] [--stress RESULT.json ...]
        [--validation docs/data/validation/results.csv]

--sweep names the sweep files the runs came from (default: the D-case study); their
descriptions head the page. Passes of the study that share its folder are collected into
one table with `tiltbox sweep scenes/sweeps/nail-angle.json --collect`. --baseline names runs
of the same slope without nails, one per packing seed, made the same way as the sweep's
(checkpoints included: on Box2D they change the broad phase's order, docs/checkpoints.md);
each nail run is compared with the one on its seed. --stress names unreinforced runs with an
analysis block, one per seed: the principal stress at failure gives the measured sigma_1
direction, and sigma_3 lies at 90 deg to it. Where the run measured the discs' strain
(docs/analysis.md), the axis of greatest extension stands beside it, the soil-nail
literature's optimum direction: as the slope fails (the strain increment over the last
analysed span up to the failure record) and over the whole run (the strain since tilting
began, at its end, the slide included).

With baselines for every seed, the optimum is the angle with the largest mean change against
no nails, paired by seed: angles run on different sets of seeds are then compared without the
seeds' own scatter (one packing can fail 1 deg later than another with no nails at all).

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
SCENES = pathlib.Path(__file__).resolve().parents[1] / "scenes"  # the shipped scenes the validation runs


def packing_seed(result):
    """The packing seed a result.json ran on: its /packing/seed override, else its scene's."""
    for o in result.get("overrides", []):
        if o.startswith("/packing/seed="):
            return int(o.split("=", 1)[1])
    return int(json.loads(pathlib.Path(result["scene_file"]).read_text())["packing"]["seed"])


def shipped_nails(case):
    """(nail angle to the surface, material) of scenes/CASE.json as it ships; None for a scene
    that has no nails or is not shipped."""
    path = SCENES / f"{case}.json"
    if not path.exists():
        return None
    scene = json.loads(path.read_text())
    nails = scene.get("reinforcement", {}).get("nails")
    return None if nails is None else (nails.get("angle_to_surface_deg", 90.0), scene.get("material"))


def validation_points(paths, engines):
    """(angle, seed) -> (failure angle, label) from validation tables: the finished runs of
    the nail scenes as they ship (their own material, no value varied) on the given engines."""
    points = {}
    for path in paths:
        for r in csv.DictReader(open(path)):
            if r["engine"] not in engines or r["status"] != "completed" or not r["failure_angle_deg"]:
                continue
            varied = [k for k, v in r.items() if k and k.startswith("/") and k != "/material" and v]
            shipped = shipped_nails(r["scene"])
            if varied or shipped is None or r["/material"] != shipped[1]:
                continue
            angle, _ = shipped
            points[(float(angle), int(r["seed"]))] = (float(r["failure_angle_deg"]), r["label"])
    return points


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("folder", type=pathlib.Path)
    parser.add_argument("out", type=pathlib.Path)
    parser.add_argument("--sweep", type=pathlib.Path, nargs="+", default=[pathlib.Path("scenes/sweeps/nail-angle.json")])
    parser.add_argument("--baseline", type=pathlib.Path, nargs="+", default=[])
    parser.add_argument("--stress", type=pathlib.Path, nargs="+", default=[])
    parser.add_argument("--validation", type=pathlib.Path, nargs="+", default=[])
    args = parser.parse_args()
    folder, out = args.folder, args.out

    baseline = {}  # packing seed -> failure angle without nails
    for path in args.baseline:
        r = json.loads(path.read_text())
        baseline[packing_seed(r)] = r["failure_angle_deg"]
    sigma3_by_seed, band = {}, ""  # packing seed -> sigma_3 to the surface at failure (deg)
    # packing seed -> {span: (greatest extension as a nail angle, dilatancy)}, where measured
    extension_by_seed = {}
    for path in args.stress:
        r = json.loads(path.read_text())
        at_failure = r.get("analysis", {}).get("at_failure", {})
        s1 = at_failure.get("region_sigma1_to_surface_deg")
        if s1 is not None:
            sigma3_by_seed[packing_seed(r)] = 90.0 - s1
        spans = {"failing": at_failure.get("region_strain_increment"),
                 "whole": r.get("analysis", {}).get("at_end", {}).get("region_strain_since_start")}
        spans = {k: (v["extension_nail_angle_deg"], v.get("dilatancy_deg")) for k, v in spans.items() if v}
        if spans:
            extension_by_seed[packing_seed(r)] = spans
        cell_rows = at_failure.get("rows") or []
        if cell_rows:  # the region the stress is averaged over: the cells' band
            band = f" in the cells' band down to {100 * cell_rows[-1]['depth_m'][1]:.1f} cm"
    sigma3 = statistics.mean(sigma3_by_seed.values()) if sigma3_by_seed else None
    descriptions = [json.loads(p.read_text()).get("description", "") for p in args.sweep]

    rows = list(csv.DictReader(open(folder / "results.csv"))) if (folder / "results.csv").exists() else []
    by_angle = {}  # angle -> {seed: failure angle}
    began = set()  # (angle, seed) whose slope slid as the tilt began
    for r in rows:
        if r["status"] == "completed" and r["failure_angle_deg"]:
            by_angle.setdefault(float(r[POINTER]), {})[int(r["seed"])] = float(r["failure_angle_deg"])
            if r.get("failed_as_tilt_began") == "true":
                began.add((float(r[POINTER]), int(r["seed"])))
    from_validation = {}  # (angle, seed) -> label of the validation run standing in
    engines = {r["engine"] for r in rows}
    for (a, seed), (angle, label) in validation_points(args.validation, engines).items():
        if seed not in by_angle.get(a, {}):
            by_angle.setdefault(a, {})[seed] = angle
            from_validation[(a, seed)] = label
    lines = ["# Nail angle: failure angle against the installation angle", "",
             "Made by " + ", ".join(f"`tiltbox sweep {p}`" for p in args.sweep) + " then",
             f"`tools/nail_angle_report.py {' '.join(sys.argv[1:])}`.", ""]
    for p, d in zip(args.sweep, descriptions):
        lines += [(f"{p}: " if len(args.sweep) > 1 else "") + d, ""]
    lines += [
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
        per_seed = ", ".join(f"{s}: {v[s]:.2f}" + ("*" if (a, s) in began else "")
                             + ("†" if (a, s) in from_validation else "") for s in sorted(v))
        change = f"{statistics.mean(g):+.2f}; {min(g):+.2f} to {max(g):+.2f}" if g else ""
        lines.append(f"| {a:g} | {len(v)} | {per_seed} | {means[a]:.2f} | {min(v.values()):.2f}-{max(v.values()):.2f} | {change} |")
    if began:
        lines += ["", "\\* the slope was already sliding as the tilt began: its failure angle is the slope it "
                  "settled at, an upper bound (result.json `failed_as_tilt_began`)."]
    if from_validation:
        lines += ["", "† the validation's run " + ", ".join(f"`{l}`" for l in sorted(from_validation.values()))
                  + f" ({', '.join(str(p) for p in args.validation)}): the study's scene at that angle, run by tools/validate with the sweep's settings."]
    # Rank by the paired change when every run has its seed's baseline, else by the mean.
    paired = all(len(gains[a]) == len(by_angle[a]) for a in by_angle)
    score = {a: statistics.mean(gains[a]) for a in by_angle} if paired else means
    all_seeds = {s for v in by_angle.values() for s in v}
    on_every_seed = [a for a in by_angle if set(by_angle[a]) == all_seeds]
    # With angles run on different seed sets, the fair optimum is among those every seed ran;
    # the best of all angles (some on fewer seeds) is named beside it.
    candidates = on_every_seed if len(all_seeds) > 1 and on_every_seed else list(by_angle)
    best = max(candidates, key=score.get)
    best_any = max(by_angle, key=score.get)

    def stated(a):
        seeds = ", ".join(str(s) for s in sorted(by_angle[a]))
        return (f"mean failure angle {means[a]:.2f} deg"
                + (f", {statistics.mean(gains[a]):+.2f} deg against no nails" if gains[a] else "")
                + f"; seed{'s' if len(by_angle[a]) > 1 else ''} {seeds}")
    lines += ["", f"Optimum: **{best:g} deg** to the surface ({stated(best)})"
              + (f", the best of the angles run on every seed ({', '.join(f'{a:g}' for a in sorted(on_every_seed))})"
                 if candidates is on_every_seed and len(on_every_seed) < len(by_angle) else "")
              + (", ranked by the change against no nails, paired by seed." if paired else ".")]
    if best_any != best:
        lines.append(f"Of all angles, some run on fewer seeds: {best_any:g} deg ({stated(best_any)}).")
    spreads = [max(g) - min(g) for g in gains.values() if len(g) > 1]
    if paired and spreads and len(candidates) > 1:
        between = max(score[a] for a in candidates) - min(score[a] for a in candidates)
        if max(spreads) > between:
            # The packings disagree more at one angle than the angles do on average.
            lines.append(f"Not resolved: the change at one angle differs between seeds by up to {max(spreads):.2f} deg, "
                         f"more than the mean changes of any two of these angles ({between:.2f} deg apart).")
    if max(len(v) for v in by_angle.values()) < 2:
        # One packing per angle: the curve cannot tell the nails' effect from the packing's scatter.
        lines.append("One packing seed per angle: this sweep does not measure the scatter between packings, so a "
                     "difference between angles smaller than that scatter is not resolved.")
    if sigma3 is not None:
        per_seed = "" if len(sigma3_by_seed) < 2 else (
            ", ".join(f"seed {s}: {v:.1f}" for s, v in sorted(sigma3_by_seed.items())) + "; ")
        lines.append(f"The unreinforced slope's sigma_3 lies at {sigma3:.1f} deg to the surface at failure{band}"
                     f"{' on average' if per_seed else ''} "
                     f"({per_seed}from {', '.join(str(p) for p in args.stress)}): the optimum is {best - sigma3:+.1f} deg from it.")
    extension = None  # the mean over seeds of the greatest extension as the slope fails, as a nail angle
    failing = {s: v["failing"] for s, v in extension_by_seed.items() if "failing" in v}
    if failing:
        extension = statistics.mean(a for a, _ in failing.values())

        def described(span):
            parts = []
            for s, v in sorted(extension_by_seed.items()):
                if span in v:
                    angle, psi = v[span]
                    parts.append((f"seed {s}: " if len(extension_by_seed) > 1 else "") + f"{angle:.1f}"
                                 + ("" if psi is None else f" (dilatancy {psi:.1f})"))
            return ", ".join(parts)
        lines.append("Its greatest extension (the best-fit strain of the band's discs, docs/analysis.md), the direction "
                     "the soil-nail literature puts a nail along, lies at a nail angle of "
                     f"{described('failing')} deg as the slope fails (the last analysed span up to failure)"
                     + (f" and {described('whole')} deg over the whole run (since tilting began, the slide included)"
                        if any("whole" in v for v in extension_by_seed.values()) else "")
                     + f": the optimum is {best - extension:+.1f} deg from the first"
                     + (" (its mean over seeds)" if len(failing) > 1 else "") + ".")
    if not plot(by_angle, means, baseline, sigma3, score if paired else None, out.with_suffix(".png"),
                extension):
        print(f"nail_angle_report: no plot: this python ({sys.executable}) has no matplotlib; "
              "Debian's /usr/bin/python3 has it once tools/setup has run", file=sys.stderr)
    else:
        lines += ["", f"![nail angle]({out.with_suffix('.png').name})"]
    out.write_text("\n".join(lines) + "\n")
    print(f"wrote {out}")


def plot(by_angle, means, baseline, sigma3, mean_change, png, extension=None):
    """Failure angle against nail angle; below it, with baselines for every run, the change
    against no nails paired by seed (what the ranking uses)."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:  # the caller says so aloud: the plot is part of the page
        return False
    xs = sorted(by_angle)
    seeds = sorted({s for v in by_angle.values() for s in v})
    panels = 2 if mean_change is not None else 1
    fig, axes = plt.subplots(panels, 1, figsize=(7, 4 * panels), sharex=True, squeeze=False)
    ax = axes[0][0]
    for s in seeds:
        pts = [(a, by_angle[a][s]) for a in xs if s in by_angle[a]]
        ax.plot([p[0] for p in pts], [p[1] for p in pts], ".-" if len(seeds) > 1 else ".", alpha=0.5, label=f"seed {s}")
    ax.plot(xs, [means[a] for a in xs], "o-", color="black", label="mean over the seeds run")
    if baseline:
        for s in sorted(baseline):
            ax.axhline(baseline[s], ls="-.", color="green", alpha=0.6,
                       label=f"no nails, seed {s} ({baseline[s]:.2f})")
    ax.set_ylabel("failure angle (deg)")
    if mean_change is not None:
        bx = axes[1][0]
        for s in seeds:
            pts = [(a, by_angle[a][s] - baseline[s]) for a in xs if s in by_angle[a]]
            bx.plot([p[0] for p in pts], [p[1] for p in pts], ".", alpha=0.5, label=f"seed {s}")
        bx.plot(xs, [mean_change[a] for a in xs], "o-", color="black", label="mean change, paired by seed")
        bx.axhline(0.0, color="green", ls="-.")
        bx.set_ylabel("change against no nails (deg)")
    for row in axes:
        a = row[0]
        a.axvline(57.5, ls="--", color="grey", label="paper's sigma_3 (57.5)")
        if sigma3 is not None:
            a.axvline(sigma3, ls=":", color="red", label=f"measured sigma_3 ({sigma3:.1f})")
        if extension is not None:
            a.axvline(extension, ls=":", color="blue", label=f"greatest extension as it fails ({extension:.1f})")
        a.legend(fontsize=7)
    axes[-1][0].set_xlabel("nail angle to the surface (deg)")
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    return True


if __name__ == "__main__":
    main()
