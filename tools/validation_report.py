#!/usr/bin/env python3
"""docs/validation.md from a validation sweep (tools/validate): per case, engine and
material preset, the failure angle's mean and range over packing seeds against the
experiment and the paper's DEM, the failure mode and depth, and the run time; then the
ordering of the stabilized cases (MODEL.md section 5: B1 < C1 ~ D1 < D2 ~ C2), what each
reinforcement adds over B1 frozen as deep, the rise from dry to moist (A1 -> A2, B1 -> B2;
the paper: about +5 deg) and the agreement of the two engines (issue 5: within 1 deg).

    tools/validation_report.py runs/validation docs/validation.md [--replace]

runs/ is not in git and a new machine starts without it, so the table is made from every
finished run of the sweep here together with those archived in docs/data/validation/ (a
run here replaces its archived copy once it has finished), and the archive is then brought
up to date, with the invocation that ran them: a later machine adds cases and seeds to the
table instead of starting it again. Rows archived from an earlier page rather than from
their runs (docs/data/validation/reconstruct_7f2bd18.py) carry their group's median wall
time in group_median_wall_s, which stands in for the run's own.

A run made with a scene value changed (tools/validate --vary /adhesion/force_N=0.0667: a
sweep parameter other than /material, a column of its own) is a case of its own, named by
that value ("B2 (force_N = 0.0667)"): it stands beside the case as the scene ships it, is
compared with the experiment of its scene, and never enters the ordering of the stabilized
cases, which is of the scenes as shipped.
"""
import csv
import json
import pathlib
import re
import statistics
import sys

CASES = ["A1", "A2", "B1", "B2", "C1", "C2", "D1", "D2"]
PAPER_DEM = {"A1": 25.0, "A2": 30.0}
EXPERIMENT_FAILURE = {
    "A1": "shallow plane, 3 cm", "A2": "circular arc, up to 10 cm", "B1": "shallow plane",
    "B2": "circular arc, up to 10 cm", "C1": "plane from the toe, 2-3 cm", "C2": "taped cover slides first",
    "D1": "", "D2": "",
}


def scene_of(case):
    """The scene a case of the table ran: "B2" for "B2" and for "B2 (force_N = 0.0667)"."""
    return case.split(" ", 1)[0]


def varied_values(run):
    """The scene values a run changed: the sweep's parameters but the material, which is a
    column of the table."""
    return {p: v for p, v in run.items() if p.startswith("/") and p != "/material" and v}


def case_of(run):
    """A run's case: its scene, and the scene values it changed, if any."""
    varied = varied_values(run)
    if not varied:
        return run["scene"]
    # A string value is JSON text, quotes and all, as the material's is (main strips those too).
    named = (pointer.rsplit("/", 1)[-1] + " = " + value.strip('"') for pointer, value in varied.items())
    return run["scene"] + " (" + ", ".join(named) + ")"


def measured_groups(page):
    """(case, engine, preset) of every row of the page as last written with a finished seed."""
    keys = set()
    for line in page.read_text().splitlines() if page.exists() else []:
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 13 and scene_of(cells[0]) in CASES and cells[3].split("/")[0] not in ("", "0"):
            keys.add(tuple(cells[:3]))
    return keys


def read_rows(path):
    return list(csv.DictReader(open(path))) if path.exists() else []


def read_lines(path):
    return [line for line in path.read_text().splitlines() if line.strip()] if path.exists() else []


def merged_rows(current, archived):
    """One row per run (its label): a finished run here, else the archived one, else the
    unfinished row here (so the table shows it as not done)."""
    by_label = {r["label"]: r for r in archived}
    for r in current:
        if r["status"] == "completed" or r["label"] not in by_label:
            by_label[r["label"]] = r
    return list(by_label.values())


def write_archive(store, rows, invocation, finished_here):
    """Archive every finished run and list the invocation behind them. An invocation none of
    whose runs finished (a sweep stopped early) adds no row, so it is not listed as a source."""
    store.mkdir(parents=True, exist_ok=True)
    finished = [r for r in rows if r["status"] == "completed"]
    fields = list(dict.fromkeys(f for r in finished for f in r))
    with open(store / "results.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, restval="")
        w.writeheader()
        w.writerows(sorted(finished, key=lambda r: r["label"]))
    invocations = read_lines(store / "commands.txt")
    if finished_here and invocation not in invocations:
        invocations.append(invocation)
    (store / "commands.txt").write_text("\n".join(invocations) + "\n")
    return invocations


def refuse_to_drop_rows(page, groups, where):
    """The runs are not in git and a new machine starts without them: a sweep of a few cases
    must not erase the rows of the others, measured on an earlier machine."""
    measured = {k for k, g in groups.items() if any(r["status"] == "completed" for r in g)}
    lost = sorted(measured_groups(page) - measured)
    if lost:
        sys.exit(f"validation_report: {where} holds the runs behind {len(lost)} measured rows of {page} ("
                 + ", ".join(" ".join(k) for k in lost) + "); rerun them, or pass --replace to drop them. "
                 f"{page} left as it is")


def main():
    args = [a for a in sys.argv[1:] if a != "--replace"]
    folder, out = pathlib.Path(args[0]), pathlib.Path(args[1])
    store = out.parent / "data" / "validation"
    here = read_rows(folder / "results.csv")
    rows = merged_rows(here, read_rows(store / "results.csv"))
    if not rows:  # the runs are not in git: never overwrite a committed table with an empty one
        sys.exit(f"validation_report: no finished run under {folder} or {store}; {out} left as it is")
    command = (folder / "command.txt").read_text().strip() if (folder / "command.txt").exists() else "tools/validate"
    commit = (folder / "commit.txt").read_text().strip() if (folder / "commit.txt").exists() else "?"
    groups = {}  # (case, engine, preset) -> its runs
    for r in rows:
        preset = r.get("/material", "").strip('"')
        groups.setdefault((case_of(r), r["engine"], preset), []).append(r)
    # The presets the sweep ran, the paper's first: rods-calibrated is fitted on the type I
    # shear box, rods-calibrated-II on the type II one (the rods of cases B, C and D).
    presets = sorted({k[2] for k in groups}, key=lambda p: (p != "rods-paper", p))
    if "--replace" not in sys.argv:
        refuse_to_drop_rows(out, groups, f"neither {folder} nor {store}")
    finished_here = any(r["status"] == "completed" for r in here)
    invocations = write_archive(store, rows, f"{command}  # at commit {commit}", finished_here)
    lines = ["# Validation: every case against the experiments", "",
             "Made by these invocations, each a resumable `tiltbox sweep` (runs/validation/; the finished",
             "runs archived in docs/data/validation/, so a later machine adds to the table):", ""]
    lines += [f"    {c}" for c in invocations] + [""]
    table, angles_by_seed = case_table(groups)
    means = {k: statistics.mean(v.values()) if v else None for k, v in angles_by_seed.items()}
    lines += table + ordering_section(groups, means, presets) + reinforcement_section(groups, angles_by_seed, presets)
    lines += moisture_section(angles_by_seed, presets)
    lines += engines_section(angles_by_seed, presets)
    out.write_text("\n".join(lines) + "\n")
    print(f"wrote {out}")


def wall_time(run):
    """The run's wall time; for a run archived from an earlier page, which kept only its
    group's median (group_median_wall_s), that median. None when neither is known."""
    t = run["wall_time_s"] or run.get("group_median_wall_s", "")
    return float(t) if t else None


def case_table(groups):
    """The table of every case, engine and preset, and each one's failure angle per seed."""
    lines = ["Failure angle = slope-surface inclination when the watched surface rods' mean displacement",
             "passes 1 mm. `rods-paper` is exactly the paper's model, `rods-calibrated` adds rolling",
             "resistance fitted only to the type I direct shear test, `rods-calibrated-II` the same fitted on",
             "the type II box, the rods of cases B, C and D (docs/calibration.md). The dem engine runs each",
             "scene's own settings: stiffness x0.01 (A2 x0.001 since session 33), and in B to D with the paper's",
             "material also inertia x100 with the time scale restored (a calibrated B to D row runs at the paper's",
             "masses, as its source says). \"inside\" compares the mean with the experiment range, and \"within 1 deg\"",
             "allows 1 deg either side of it (issue 7's criterion). The slip surface's deepest point is given",
             "per seed (seed: depth), since one seed's deep late slide would hide the others' in a maximum.",
             "A seed that reached the box's limit unfailed counts as done and gives the slope it held to,",
             "a lower bound; the mean and range are over the seeds that failed.",
             *(["A case named with a value in brackets ran with that one scene value changed (tools/validate",
                "--vary; why is said beside its invocation above), beside the scene as shipped."]
               if any(scene_of(k[0]) != k[0] for k in groups) else []), "",
             "| case | engine | preset | seeds done | mean (deg) | range (deg) | experiment (deg) | paper DEM | inside | within 1 deg | failure (slip shape; max depth per seed) | experiment's failure | median wall (s) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    angles_by_seed = {}  # (case, engine, preset) -> {seed: failure angle}
    for scene in CASES:
        for key in sorted(k for k in groups if scene_of(k[0]) == scene):
            case = key[0]
            g = groups[key]
            done = [r for r in g if r["status"] == "completed" and r["failure_angle_deg"]]
            # A run that reached the box's limit unfailed: the slope it held to bounds its angle from below.
            held_runs = [r for r in g if r["status"] == "completed" and not r["failure_angle_deg"] and r.get("held_to_slope_deg")]
            held = sorted((int(r["seed"]), float(r["held_to_slope_deg"])) for r in held_runs)
            angles = [float(r["failure_angle_deg"]) for r in done]
            exp = (float(g[0]["experiment_low_deg"]), float(g[0]["experiment_high_deg"])) if g[0]["experiment_low_deg"] else None
            mean = statistics.mean(angles) if angles else None
            angles_by_seed[key] = {r["seed"]: float(r["failure_angle_deg"]) for r in done}
            inside = "" if mean is None or exp is None else ("yes" if exp[0] <= mean <= exp[1] else "no")
            near = "" if mean is None or exp is None else ("yes" if exp[0] - 1 <= mean <= exp[1] + 1 else "no")
            if mean is None and exp is not None and held and min(h for _, h in held) > exp[1] + 1:
                inside = near = "no"  # every seed held past the range: its angles lie above it
            unfailed = ("no failure by " + ", ".join(f"{h:.2f} deg (seed {s})" for s, h in held)) if held else ""
            shapes = sorted({r["slip_shape"] for r in done if r["slip_shape"]})
            depths = "; ".join(f"{r['seed']}: {100 * float(r['slip_max_depth_m']):.1f}"
                               for r in sorted(done, key=lambda r: int(r["seed"])) if r["slip_max_depth_m"])
            walls = [w for w in map(wall_time, done + held_runs) if w is not None]
            lines.append(
                f"| {case} | {key[1]} | {key[2]} | {len(done) + len(held)}/{len(g)} | {'' if mean is None else f'{mean:.2f}'} | "
                f"{'' if not angles else f'{min(angles):.2f}-{max(angles):.2f}'} | "
                f"{'' if exp is None else f'{exp[0]:g}-{exp[1]:g}'} | {PAPER_DEM.get(scene, '')} | {inside} | {near} | "
                f"{'; '.join(x for x in (', '.join(shapes) + (f'; {depths} cm' if depths else ''), unfailed) if x)} | "
                f"{EXPERIMENT_FAILURE[scene]} | "
                f"{'' if not walls else f'{statistics.median(walls):.0f}'} |")
    return lines, angles_by_seed


def ordering_section(groups, means, presets):
    lines = ["", "## Ordering of the stabilized cases", "",
             "The experiments: B1 < C1 ~ D1 < D2 ~ C2 (MODEL.md section 5).", ""]
    for engine in ("box2d", "dem"):
        for preset in presets:
            m = {c: means.get((c, engine, preset)) for c in ("B1", "C1", "D1", "D2", "C2")}
            if any(v is None for v in m.values()):
                missing = [c for c, v in m.items() if v is None]
                lines.append(f"- {engine}, {preset}: not all run yet (missing {', '.join(missing)}).")
                continue
            holds = m["B1"] < min(m["C1"], m["D1"]) and max(m["C1"], m["D1"]) < min(m["D2"], m["C2"])
            order = " < ".join(f"{c} {v:.2f}" for c, v in sorted(m.items(), key=lambda kv: kv[1]))
            by_stiffness = {}
            for c in m:
                by_stiffness.setdefault(stiffness_of(groups[(c, engine, preset)][0]), []).append(c)
            unlike = "" if len(by_stiffness) == 1 else ("; not one model's order: " + "; ".join(
                f"{', '.join(cs)} at {k}" for k, cs in sorted(by_stiffness.items())))
            lines.append(f"- {engine}, {preset}: {order}: the ordering {'holds' if holds else 'does not hold'}{unlike}.")
    return lines


SCENES = pathlib.Path(__file__).resolve().parents[1] / "scenes"
FREEZE = "/tilt/freeze_below_depth_m"


def frozen_depth(scene, varied):
    """The depth below which a case's bed is frozen: the value it varied, else its scene's,
    read from scenes/NAME.json as it is now. Every archived row of B1, C and D postdates the
    depths these scenes ship (C and D froze at them from 2b25604, before the earliest archived
    page, 7f2bd18); a scene whose depth changes must have its rows rerun."""
    if FREEZE in varied:
        return float(varied[FREEZE])
    tilt = json.loads((SCENES / f"{scene}.json").read_text()).get("tilt", {})
    return float(tilt.get("freeze_below_depth_m", 0.0))


def stiffness_of(run):
    """The contact stiffness a run used, as far as its row tells: a long run's source names
    a stiffness other than the scene's (`stiffness x0.001`); every other run used the scene's."""
    found = re.search(r"stiffness x[0-9.]+", run.get("source", ""))
    return found.group(0) if found else "the scene's stiffness"


def reinforcement_section(groups, angles_by_seed, presets):
    """Each stabilized case against the unreinforced slope on the same packing seeds and
    frozen as deep: on Box2D the free depth alone moves B1 by up to 1.6 deg (docs/economy.md),
    as much as the nails are meant to add, so D1 and D2 (frozen below 13 cm) are paired with
    a B1 frozen below 13 cm, not with the B1 of the table (10 cm)."""
    lines = ["", "## What each reinforcement adds", "",
             "Each stabilized case against B1 on the same packing seeds and frozen as deep (on Box2D the",
             "free depth alone moves B1's angle by up to 1.6 deg, docs/economy.md), beside the lab's gain",
             "between the midpoints of the two experiment ranges. The frozen depth is the scene's",
             "`tilt.freeze_below_depth_m` unless the case varied it. Where both runs recorded their",
             "run-away angle, the pair is read there too: a slope that creeps passes 1 mm early, and the",
             "run-away angle cannot be passed by creep (docs/failure-criteria.md).", ""]
    controls = {}  # (engine, preset, frozen depth) -> the B1 case frozen so, varied in nothing else
    for (case, engine, preset), runs in groups.items():
        varied = varied_values(runs[0])
        if scene_of(case) == "B1" and set(varied) <= {FREEZE}:
            controls[(engine, preset, frozen_depth("B1", varied))] = (case, runs[0])
    reinforced = sorted((k for k in groups if scene_of(k[0]) in ("C1", "C2", "D1", "D2")),
                        key=lambda k: (k[1], presets.index(k[2]), CASES.index(scene_of(k[0])), k[0]))
    for key in reinforced:
        case, engine, preset = key
        runs = groups[key]
        depth = frozen_depth(scene_of(case), varied_values(runs[0]))
        where = f"- {engine}, {preset}, {case}"
        control = controls.get((engine, preset, depth))
        angles = angles_by_seed.get(key, {})
        if control is None:
            lines.append(f"{where}: no B1 frozen below {100 * depth:g} cm run yet.")
            continue
        base = angles_by_seed.get((control[0], engine, preset), {})
        seeds = sorted(set(angles) & set(base), key=int)
        if not seeds:
            lines.append(f"{where} over {control[0]}: no packing seed failed on both yet.")
            continue
        lab = ""
        if runs[0]["experiment_low_deg"] and control[1]["experiment_low_deg"]:
            mid = lambda r: (float(r["experiment_low_deg"]) + float(r["experiment_high_deg"])) / 2
            lab = f" (lab {mid(runs[0]) - mid(control[1]):+.2f})"
        b, c = statistics.mean(base[s] for s in seeds), statistics.mean(angles[s] for s in seeds)
        # A long run may have used another stiffness than the scene's; only its source says so.
        stiffness = [stiffness_of(r) for r in (control[1], runs[0])]
        unlike = "" if stiffness[0] == stiffness[1] else (
            f"; not a clean pair: {control[0]} ran at {stiffness[0]}, {case} at {stiffness[1]}")
        lines.append(f"{where} over {control[0]}, {seeds_named(seeds)}: {b:.2f} -> {c:.2f} deg, {c - b:+.2f}{lab}"
                     f"{runaway_pair(groups[(control[0], engine, preset)], runs, seeds)}{unlike}.")
    return lines


def runaway_by_seed(runs):
    """{seed: run-away angle} of the runs that recorded one (results.csv runaway_angle_deg;
    blank in rows archived before session 41 whose result.json was gone by then)."""
    return {r["seed"]: float(r["runaway_angle_deg"]) for r in runs
            if r["status"] == "completed" and r.get("runaway_angle_deg")}


def runaway_pair(control_runs, case_runs, seeds):
    """The same pair read at run-away, over those of the paired seeds where both ran away
    and say so. A slope that creeps passes 1 mm early, and a control that creeps more than
    the case it is compared with (a freed bed does) makes a reinforcement look stronger at
    1 mm than it is; the run-away angle cannot be passed by creep."""
    base, case = runaway_by_seed(control_runs), runaway_by_seed(case_runs)
    both = [s for s in seeds if s in base and s in case]
    if not both:
        return ""
    b, c = statistics.mean(base[s] for s in both), statistics.mean(case[s] for s in both)
    over = "" if len(both) == len(seeds) else f" ({seeds_named(both)})"
    return f"; at run-away{over} {b:.2f} -> {c:.2f}, {c - b:+.2f}"


def seeds_named(seeds):
    """'seed 1' or 'seeds 1, 2': the packing seeds a paired comparison rests on."""
    return f"seed{'s' if len(seeds) > 1 else ''} {', '.join(seeds)}"


def moisture_section(angles_by_seed, presets):
    """The rise from each dry case to its moist one, paired on the packing seeds both have
    finished (the moist scene is the dry one's packing, wetted), so the packing's scatter
    cancels as it does between the engines; a dry mean over more seeds is said beside it."""
    lines = ["", "## From dry to moist", "",
             "The experiments: A1 23-25 -> A2 29-29.5 deg, B1 24-26.5 -> B2 29-29.5 deg (about +5 deg); "
             "the paper's DEM: A1 25 -> A2 30 deg. Paired on the packing seeds both cases have finished.", ""]
    # Each moist case, as shipped and as varied (a scaled bridge force, say), from its dry one.
    pairs = [(dry, moist) for dry, scene in (("A1", "A2"), ("B1", "B2"))
             for moist in sorted({k[0] for k in angles_by_seed if scene_of(k[0]) == scene} | {scene})]
    for engine in ("box2d", "dem"):
        for preset in presets:
            for dry, moist in pairs:
                a, b = angles_by_seed.get((dry, engine, preset), {}), angles_by_seed.get((moist, engine, preset), {})
                if not a and not b:
                    continue
                seeds = sorted(set(a) & set(b), key=int)
                where = f"- {engine}, {preset}, {dry} -> {moist}"
                if not a or not b:
                    lines.append(f"{where}: not both run yet.")
                elif not seeds:
                    lines.append(f"{where}: no packing seed run on both yet.")
                else:
                    dry_mean, moist_mean = statistics.mean(a[s] for s in seeds), statistics.mean(b[s] for s in seeds)
                    extra = (f" ({dry} over all its {len(a)} seeds: {statistics.mean(a.values()):.2f})"
                             if len(a) > len(seeds) else "")
                    lines.append(f"{where}, {seeds_named(seeds)}: "
                                 f"{dry_mean:.2f} -> {moist_mean:.2f} deg, {moist_mean - dry_mean:+.2f} deg{extra}.")
    return lines


def engines_section(angles_by_seed, presets):
    lines = ["", "## The two engines on the same case", "",
             "Paired on the packing seeds both engines have finished, so the packing's scatter cancels.", ""]
    cases = sorted({k[0] for k in angles_by_seed}, key=lambda c: (CASES.index(scene_of(c)), c))
    for case in cases:
        for preset in presets:
            a, b = angles_by_seed.get((case, "box2d", preset), {}), angles_by_seed.get((case, "dem", preset), {})
            seeds = sorted(set(a) & set(b), key=int)
            if seeds:
                diff = statistics.mean(b[s] - a[s] for s in seeds)
                verdict = "within 1 deg" if abs(diff) <= 1.0 else "more than 1 deg apart"
                lines.append(f"- {case}, {preset}, {seeds_named(seeds)}: box2d {statistics.mean(a[s] for s in seeds):.2f}, "
                             f"dem {statistics.mean(b[s] for s in seeds):.2f}, dem - box2d {diff:+.2f} deg: {verdict}.")
    return lines


if __name__ == "__main__":
    main()
