#!/usr/bin/env python3
"""Run time against error from tools/bench-accuracy's runs: one table per study
(runs/bench/NAME-ENGINE), errors as paired differences to the reference setting on the
same packing seed, the Pareto front, and the fastest setting within 0.5 deg.

    tools/bench_report.py runs/bench docs/benchmarks.md

runs/ is not in git and a new machine starts without it, so every finished run's
result.json and each study's invocations are first copied to docs/data/bench/ (beside the
page, in git), and the page is made from that archive: a study can be finished on a later
machine, and the page can always be remade from what is committed.
"""
import json
import pathlib
import re
import shutil
import statistics
import sys

TOLERANCE_DEG = 0.5  # issue 8: the default is the fastest setting within this of the reference
RUNAWAY_M_PER_DEG, RUNAWAY_WINDOW_DEG = 0.005, 0.2  # FailureSpec's defaults (src/core/scene.h)
SCENES = pathlib.Path(__file__).resolve().parent.parent / "scenes"  # what the scenes ship is read from here


def first_runaway(x, y, rate, window):
    """The same rule as first_runaway in src/core/failure_detector.cpp."""
    j = 0
    for i in range(1, min(len(x), len(y))):
        while j + 1 < i and x[j] < x[i] - window:
            j += 1
        if x[i] > x[j] and (y[i] - y[j]) / (x[i] - x[j]) >= rate:
            return x[i]
    return None


def runaway_angle(result, folder):
    """result.json's run-away angle, or (runs made before it was reported) from series.csv."""
    if "runaway_angle_deg" in result:
        return result["runaway_angle_deg"]
    series = folder / "series.csv"
    if not series.exists():
        return None
    import csv
    rows = list(csv.DictReader(open(series)))
    return first_runaway([float(r["slope_angle_deg"]) for r in rows],
                         [float(r["watched_displacement_m"]) for r in rows], RUNAWAY_M_PER_DEG, RUNAWAY_WINDOW_DEG)


def invocations(folder):
    """The study's command lines, each with its commit, oldest first."""
    commands = []
    if (folder / "command.txt").exists():  # the first form: one invocation, its commit apart
        commit = (folder / "commit.txt").read_text().strip() if (folder / "commit.txt").exists() else "?"
        commands.append(f"{(folder / 'command.txt').read_text().strip()}  # at commit {commit}")
    if (folder / "commands.txt").exists():
        commands += [c for c in (folder / "commands.txt").read_text().splitlines() if c.strip()]
    return commands


def archive_runs(root, store):
    """Copy the finished runs and the invocations of every study under root into store."""
    for folder in sorted(p for p in root.iterdir() if p.is_dir()) if root.is_dir() else []:
        finished = [r for r in sorted(folder.glob("*/seed*/result.json"))
                    if json.loads(r.read_text()).get("status") == "completed"]
        if not finished:
            continue
        for result in finished:
            dest = store / folder.name / result.parent.parent.name / result.parent.name / "result.json"
            dest.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(result, dest)
        kept = invocations(store / folder.name)
        (store / folder.name / "commands.txt").write_text(
            "\n".join(kept + [c for c in invocations(folder) if c not in kept]) + "\n")


def load_study(folder):
    runs = {}
    for result in sorted(folder.glob("*/seed*/result.json")):
        setting, seed = result.parent.parent.name, int(result.parent.name[4:])
        r = json.loads(result.read_text())
        if r.get("status") != "completed":
            continue
        r["_runaway"] = runaway_angle(r, result.parent)
        runs.setdefault(setting, {})[seed] = r
    return runs


def scene_overrides_of(commands):
    """The overrides a study's invocations gave every run (`--set` after the settings, which
    bench-accuracy passes to each run): the study's scene, not a setting of it."""
    return {m for c in commands for m in re.findall(r"--set (\S+)", c.split("#", 1)[0])}


def variant_of(commands):
    """The name a study of a scene variant was given (`--study NAME`), or None for a study of
    a scene as it ships (with its material at most changed)."""
    named = [m for c in commands for m in re.findall(r"--study (\S+)", c.split("#", 1)[0])]
    return named[-1] if named else None


def overrides_of(runs_of_setting, scene_overrides=frozenset()):
    """The setting's overrides; for none, the engine settings its binary defaulted to, since
    a default can change (Box2D's iterations did in session 13)."""
    r = next(iter(runs_of_setting.values()))
    overridden = [o for o in r.get("overrides", []) if not o.startswith("/packing/seed=") and o not in scene_overrides]
    overrides = ", ".join(overridden)
    ran = settings_text(settings_ran(r))
    if not overrides:
        # With the study's own overrides (its --set), the settings ran come from those too.
        what = "the study's overrides and the engine defaults" if scene_overrides else "scene and engine defaults"
        return f"({what} of its binary: {ran})" if ran else f"({what})"
    if ran and not any(o.startswith("/engines/") for o in overridden):
        # A protocol setting runs at the engine settings of its binary and scene: name them.
        return f"{overrides} (engine at its defaults then: {ran})"
    return overrides


def is_engine_setting(runs_of_setting, scene_overrides=frozenset()):
    """Only engine settings can become an engine's default: the tilt rate and the record
    interval are the protocol, the same for every engine, and stay the scene's to set.
    A study made on another material than the scene's (`--set /material=...` on every run),
    or on a variant of the scene (the study's own --set), judges engine settings on that
    material or scene: those overrides are the study's, not a setting."""
    r = next(iter(runs_of_setting.values()))
    return all(o.startswith("/engines/") for o in r.get("overrides", [])
               if not o.startswith(("/packing/seed=", "/material=")) and o not in scene_overrides)


# What a study's errors are measured against, best first: "ref", the finest value of every
# axis at once; "dtref", Box2D's finest step at the default iterations and the scene's
# protocol, for a study of the step (strong bonds, where halving the step moved degrees:
# session 22); "engref", the finest engine setting at the scene's own protocol (tilt rate,
# record interval), which judges engine settings alone where "ref" costs too much (B1).
# dtref goes before engref: in a step study engref (a coarser step than dtref's, more
# iterations) is finer on neither axis, so it is one more setting there, and what more
# iterations do is said beside the reference (iterations_text).
REFERENCES = ("ref", "dtref", "engref")


def reference_of(runs):
    """The setting errors are measured against: the best reference that has run; until one
    has, the study's "default", so a partial study still shows how far each setting moves
    from it; None while none of them has run."""
    return next((name for name in REFERENCES + ("default",) if name in runs), None)


def engine_settings_of(runs_of_setting):
    """The engine settings every seed of a setting ran (result.json engine_settings), as a
    sortable tuple, or None where the seeds differ (a "default" re-run by a binary whose
    default had changed). The choice of a default compares these, not the labels: the
    label "default" named 50/20 before session 13 and 20/8 after."""
    ran = {settings_ran(r) for r in runs_of_setting.values()}
    return ran.pop() if len(ran) == 1 else None


# What result.json's engine_settings report that the engine derives from the settings and the
# scene (the dem engine's critical and used steps, its per-rod contact constants, the threads
# it got): not settings, and different from scene to scene for the same setting.
DERIVED_SETTINGS = {"critical_time_step_s", "time_step_used_s", "threads_used", "kn_per_rod_N_per_m",
                    "ks_per_rod_N_per_m", "eta_n_per_rod_Ns_per_m", "eta_s_per_rod_Ns_per_m"}


def settings_ran(result):
    """One run's engine settings, without what the engine derived, as a sorted tuple."""
    return tuple(sorted((k, v) for k, v in result.get("engine_settings", {}).items() if k not in DERIVED_SETTINGS))


def settings_text(ran):
    return ", ".join(f"{k}={v}" for k, v in ran)


def summarize(runs, scene_overrides=frozenset()):
    ref = runs.get(reference_of(runs), {})
    rows = []
    for setting, by_seed in runs.items():
        angles = {s: r["failure_angle_deg"] for s, r in by_seed.items() if r.get("failure_angle_deg") is not None}
        walls = [r["wall_time_s"] for r in by_seed.values()]
        cpus = [r["cpu_time_s"] for r in by_seed.values() if r.get("cpu_time_s") is not None]
        steps = [r["steps"] for r in by_seed.values()]
        paired = [angles[s] - ref[s]["failure_angle_deg"] for s in angles
                  if s in ref and ref[s].get("failure_angle_deg") is not None]
        runaway = {s: r["_runaway"] for s, r in by_seed.items() if r.get("_runaway") is not None}
        paired_runaway = [runaway[s] - ref[s]["_runaway"] for s in runaway if s in ref and ref[s].get("_runaway") is not None]
        rows.append({
            "setting": setting,
            "overrides": overrides_of(by_seed, scene_overrides),
            "engine_setting": is_engine_setting(by_seed, scene_overrides),
            "engine_settings_ran": engine_settings_of(by_seed),
            "seeds": sorted(by_seed),
            "angles": angles,
            "mean": statistics.mean(angles.values()) if angles else None,
            "bias": statistics.mean(paired) if paired else None,
            "mean_abs": statistics.mean(abs(d) for d in paired) if paired else None,
            "max_abs": max(abs(d) for d in paired) if paired else None,
            "paired_seeds": len(paired),
            "runaway": runaway,
            "runaway_mean_abs": statistics.mean(abs(d) for d in paired_runaway) if paired_runaway else None,
            "runaway_bias": statistics.mean(paired_runaway) if paired_runaway else None,
            "wall": statistics.median(walls),
            "cpu": statistics.median(cpus) if len(cpus) == len(walls) else None,
            "ms_per_step": 1000.0 * statistics.median(w / s for w, s in zip(walls, steps)),
            "experiment": by_seed[min(by_seed)]["reference"].get("experiment_deg"),
        })
    # Cost is CPU time where every run of the study recorded it (other jobs disturb it
    # least on a shared machine), else wall time (binaries before cpu_time_s existed).
    use_cpu = all(r["cpu"] is not None for r in rows)
    for r in rows:
        r["cost"] = r["cpu"] if use_cpu else r["wall"]
        r["cost_kind"] = "CPU" if use_cpu else "wall"
    rows.sort(key=lambda r: r["cost"])
    return rows


def pareto(rows):
    front, best = [], float("inf")
    for r in rows:  # sorted by cost
        if r["mean_abs"] is not None and r["mean_abs"] < best:
            front.append(r["setting"])
            best = r["mean_abs"]
    return front


def plot(studies, png):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:  # loudly: the plot is part of the page
        print(f"bench_report: no plot ({png}): this python ({sys.executable}) has no matplotlib; "
              "Debian's /usr/bin/python3 has it once tools/setup has run", file=sys.stderr)
        return False
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    for name, rows in studies.items():
        pts = [r for r in rows if r["mean_abs"] is not None]
        if not pts:
            continue
        label = f"{name} ({rows[0]['cost_kind']} time)"
        line = ax.plot([r["cost"] for r in pts], [r["mean_abs"] for r in pts], "o", label=label)[0]
        for r in pts:
            ax.annotate(r["setting"], (r["cost"], r["mean_abs"]), fontsize=7, xytext=(3, 3), textcoords="offset points")
        on_front = set(pareto(rows))
        front = [r for r in pts if r["setting"] in on_front]
        ax.plot([r["cost"] for r in front], [r["mean_abs"] for r in front], "-", color=line.get_color(), alpha=0.5)
    ax.axhline(TOLERANCE_DEG, color="grey", ls="--", lw=0.8)
    ax.set_xscale("log")
    ax.set_xlabel("median CPU time per run (s; wall where the legend says so; 2-core machine, shared)")
    ax.set_ylabel("mean |failure angle - reference| over seeds (deg)")
    ax.set_title("Run time against error (paired by packing seed)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    return True


DEFAULTS_HEADING = "Each engine's default, over all its studies"
SHIPPED_HEADING = "What the scenes ship"
KEPT_NOTE = ("*Kept from the previous page: this study's runs are not on the machine that wrote it "
             "(runs/ is not in git and a new machine starts empty), so the section is carried over "
             "as it was, not regenerated.*")


def previous_sections(page):
    """The study sections of the page as last written, by study name: each kept verbatim
    when its runs are gone, so a new machine never erases a measured study."""
    sections, name = {}, None
    for line in page.read_text().splitlines() if page.exists() else []:
        if line.startswith("![run time against error]"):
            continue  # the plot link is re-added at the end
        if line.startswith("## "):
            name = line[3:].strip()
            sections[name] = [line]
        elif name is not None:
            sections[name].append(line)
    for heading in (DEFAULTS_HEADING, SHIPPED_HEADING):  # not studies: remade every time
        sections.pop(heading, None)
    for lines in sections.values():
        while lines and not lines[-1].strip():
            lines.pop()
        if KEPT_NOTE not in lines:
            lines[1:1] = ["", KEPT_NOTE]
    return sections


def rows_of_section(lines):
    """Setting, cost and mean |error| read back from a kept section's table, for the plot."""
    kind = next((m.group(1) for m in (re.match(r"Cost: median (\w+) time", l) for l in lines) if m), "wall")
    rows = []
    for line in lines:
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) not in (14, 15) or not cells[12 if kind == "CPU" else 11].replace(".", "").isdigit():
            continue
        mean_abs = float(cells[6]) if cells[6] else None
        rows.append({"setting": cells[0].replace(" (Pareto)", ""), "mean_abs": mean_abs,
                     "cost": float(cells[12 if kind == "CPU" else 11]), "cost_kind": kind})
    return sorted(rows, key=lambda r: r["cost"])


def rows_by_settings(rows, keys):
    """Rows that ran one engine setting for all their seeds, by that setting restricted to
    keys; where two rows agree on those, the cheaper one."""
    by_settings = {}
    for r in rows:
        if r["engine_settings_ran"]:
            ran = tuple((k, v) for k, v in r["engine_settings_ran"] if k in keys)
            if ran not in by_settings or r["cost"] < by_settings[ran]["cost"]:
                by_settings[ran] = r
    return by_settings


def engine_defaults(within, kept, unreferenced):
    """An engine's default must hold on every case studied: the engine setting within the
    tolerance on every study of that engine whose reference has run, cheapest in total."""
    lines = [f"## {DEFAULTS_HEADING}", ""]
    for name in sorted(kept):
        lines.append(f"- {name}: kept from an earlier page (below), its choice stated there; not part of the choice here.")
    for name in sorted(unreferenced):
        lines.append(f"- {name}: its reference has not run, so it is not part of the choice; its section shows how "
                     "far each setting moves the angle from the default.")
    for engine in sorted({name.rsplit("-", 1)[1] for name in within}):
        names = sorted(n for n in within if n.rsplit("-", 1)[1] == engine)
        # Each study's passing rows by the engine settings they ran, so that a setting is
        # matched across studies whatever it was called in each. A setting that only some
        # studies' runs report is one the others' scenes do not use (the dem engine reports
        # rolling_damping_ratio only for a rolling-resisted material), so it is left out of
        # the match rather than making every setting differ.
        shared = set.intersection(*({k for r in within[n][0].values() if r["engine_settings_ran"]
                                     for k, _ in r["engine_settings_ran"]} for n in names))
        ok = {n: rows_by_settings(within[n][0].values(), shared) for n in names}
        common = set.intersection(*(set(ok[n]) for n in names))
        if not common:
            lines.append(f"- {engine} ({', '.join(names)}): no engine setting is within {TOLERANCE_DEG} deg on all of them.")
            continue
        best = min(common, key=lambda ran: sum(ok[n][ran]["cost"] for n in names))
        per_study = "; ".join(f"{n} ({ok[n][best]['setting']}): mean |error| {ok[n][best]['mean_abs']:.2f} deg "
                              f"against {within[n][2]}, {ok[n][best]['cost']:.0f} s" for n in names)
        unfinished = [f"{n} misses {', '.join(sorted({st for st, _ in within[n][1]}))}" for n in names if within[n][1]]
        lines.append(f"- {engine}: **{settings_text(best)}**, the cheapest engine setting "
                     f"within {TOLERANCE_DEG} deg on every study of it ({per_study})."
                     + (f" Provisional while {'; '.join(unfinished)}." if unfinished else ""))
        # The dem engine refuses inertia scaling with rolling resistance (measured -1.62 deg on
        # A1, docs/dem-engine.md), so a scene that also runs the calibrated presets can only
        # ship a setting at the paper's masses: name the cheapest of those too.
        unscaled = [ran for ran in common if dict(ran).get("inertia_scale", 1.0) == 1.0] if engine == "dem" else [best]
        if best not in unscaled:
            if unscaled:
                safe = min(unscaled, key=lambda ran: sum(ok[n][ran]["cost"] for n in names))
                lines.append(f"- {engine} at the paper's masses (inertia_scale 1, which a scene that also runs a "
                             f"rolling-resisted preset must keep): **{settings_text(safe)}** ("
                             + "; ".join(f"{n} ({ok[n][safe]['setting']}): mean |error| {ok[n][safe]['mean_abs']:.2f} "
                                         f"deg, {ok[n][safe]['cost']:.0f} s" for n in names) + ").")
            else:
                lines.append(f"- {engine} at the paper's masses (inertia_scale 1): no setting is within "
                             f"{TOLERANCE_DEG} deg on all of its studies.")
    return lines + [""]


def shipped_settings(scenes=SCENES):
    """Each tilt scene's `engines` block, read from the scene files so the page cannot drift
    from them: where a scene's own study chose otherwise than the engine's default above, the
    scene carries that choice (Box2D's 20/8 on A1 and A2, say), and why is written beside it
    in docs/dem-engine.md and docs/findings.md."""
    rows = []
    for path in sorted(scenes.glob("*.json")) if scenes.is_dir() else []:
        scene = json.loads(path.read_text())
        if scene.get("kind", "tilt") != "tilt":  # the direct-shear scenes have no tilt test to choose for
            continue
        blocks = scene.get("engines", {})
        cells = [", ".join(f"{k}={json.dumps(v)}" for k, v in blocks[e].items()) if blocks.get(e)
                 else "the engine's defaults" for e in ("box2d", "dem")]
        rows.append(f"| {path.stem} | {cells[0]} | {cells[1]} |")
    if not rows:
        return []
    return [f"## {SHIPPED_HEADING}", "",
            "The `engines` block of each case scene (scenes/*.json): what `tiltbox run` uses unless a `--set`",
            "overrides it, on top of each engine's built-in defaults (tabulated in docs/scene-format.md, so they",
            "are not restated here). Where a scene's own study chose otherwise than the",
            "default above, the scene carries that choice; the reason for each is in docs/dem-engine.md (the dem",
            "engine) and docs/findings.md (Box2D).", "",
            "| scene | box2d | dem |", "|---|---|---|", *rows, ""]


def last_halving(rows):
    """For a step study: the row at twice dtref's step with every other setting the same."""
    ref = next((r for r in rows if r["setting"] == "dtref" and r["engine_settings_ran"]), None)
    if ref is None:
        return None
    fine = dict(ref["engine_settings_ran"])
    coarse = dict(fine, time_step_s=2 * fine.get("time_step_s", 0))
    return next((r for r in rows if dict(r["engine_settings_ran"] or ()) == coarse), None)


def last_halving_text(rows):
    coarser = last_halving(rows)
    if coarser is None or coarser["bias"] is None:
        return ""
    verdict = "under" if abs(coarser["bias"]) <= TOLERANCE_DEG else "more than"
    return (f": halving the step to it from `{coarser['setting']}` moved the angle by {-coarser['bias']:+.2f} deg, "
            f"{verdict} {TOLERANCE_DEG} deg")


ITERATIONS = ("velocity_iterations", "position_iterations")


def iteration_counts(row):
    """The (velocity, position) iterations a row ran, or None if it names no such counts."""
    ran = dict(row["engine_settings_ran"] or ())
    return tuple(ran[k] for k in ITERATIONS) if all(k in ran for k in ITERATIONS) else None


def iteration_pairs(rows):
    """(more, fewer) row pairs that ran the same engine settings but for the iteration
    counts, `more` with more of both and `fewer` the next count below it that ran: what one
    raise of the iterations alone does at that step."""
    def rest(r):
        return {k: v for k, v in r["engine_settings_ran"] if k not in ITERATIONS}
    ran = [r for r in rows if r["engine_setting"] and iteration_counts(r)]
    pairs = []
    for a in ran:
        below = [b for b in ran if rest(b) == rest(a)
                 and all(x > y for x, y in zip(iteration_counts(a), iteration_counts(b)))]
        if below:
            pairs.append((a, max(below, key=iteration_counts)))
    return pairs


def iterations_text(rows):
    """For a step study: what each raise of the iterations did at any step where two counts
    ran, paired by seed. dtref is converged in the step at its own iteration count, so this
    says whether the iterations are a second axis: judged at the finest step where they were
    raised, since there they come nearest to the reference's own step."""
    def counts(r):
        return "/".join(map(str, iteration_counts(r)))
    measured = []
    for more, fewer in iteration_pairs(rows):
        diffs = [more["angles"][s] - fewer["angles"][s] for s in more["angles"] if s in fewer["angles"]]
        if diffs:
            step_ms = 1000 * dict(more["engine_settings_ran"]).get("time_step_s", 0.0)
            measured.append((step_ms, statistics.mean(diffs), more, fewer, len(diffs)))
    if not measured:
        return ""
    measured.sort(key=lambda m: (-m[0], iteration_counts(m[2])))
    parts = [f"{counts(more)} against {counts(fewer)} iterations at {ms:g} ms moved the angle by {diff:+.2f} deg "
             f"(`{more['setting']}` against `{fewer['setting']}`, {n} seed{'s' if n != 1 else ''})"
             for ms, diff, more, fewer, n in measured]
    finest = min(m[0] for m in measured)
    worst = max(abs(m[1]) for m in measured if m[0] == finest)
    verdict = (f" At the finest step where they were raised ({finest:g} ms) that is within {TOLERANCE_DEG} deg; at the "
               "reference's own step they have not been raised." if worst <= TOLERANCE_DEG else
               f" At the finest step where they were raised ({finest:g} ms) that is more than {TOLERANCE_DEG} deg, so "
               "the reference is converged in the step at its own iteration count, not in the iterations.")
    return " The iterations: " + "; ".join(parts) + "." + verdict


def variant_choices(variants, unreferenced=()):
    """The choice each study of a scene variant made for itself, after the engines' defaults;
    a variant whose reference has not run is named there too, with no choice."""
    if not variants and not unreferenced:
        return []
    lines = ["Studies of scene variants (a scene changed by `--set`, named with `--study`) choose for the "
             "scenes they stand for, not for the engine's default:", ""]
    for name in sorted(set(variants) | set(unreferenced)):
        if name not in variants:
            lines.append(f"- {name}: its reference has not run, so it chooses nothing yet; its section gives the angle "
                         "each setting read and, where `default` has run, how far each moved from it.")
            continue
        ok, missing, ref_name = variants[name]
        best = min(ok.values(), key=lambda r: r["cost"]) if ok else None
        if best is None:
            lines.append(f"- {name}: no engine setting is within {TOLERANCE_DEG} deg of its reference `{ref_name}`.")
        elif best["setting"] == ref_name:
            lines.append(f"- {name}: no setting cheaper than its reference `{ref_name}` ({best['overrides']}, "
                         f"{best['cost']:.0f} s) is within {TOLERANCE_DEG} deg of it"
                         + (", provisional: runs missing." if missing else "."))
        else:
            lines.append(f"- {name}: **{best['setting']}** ({best['overrides']}), the cheapest engine setting within "
                         f"{TOLERANCE_DEG} deg of `{ref_name}` (mean |error| {best['mean_abs']:.2f} deg, "
                         f"{best['cost']:.0f} s)" + (", provisional: runs missing." if missing else "."))
    return lines + [""]


def fmt(x, digits=2):
    return "" if x is None else f"{x:.{digits}f}"


def planned_runs(commands):
    """(setting, seed) of every run the study's invocations asked for."""
    planned = set()
    for c in commands:
        seeds = re.search(r'--seeds "([^"]*)"', c)
        settings = re.search(r'--settings "([^"]*)"', c)
        if seeds and settings:
            planned |= {(st, int(sd)) for st in settings.group(1).split() for sd in seeds.group(1).split()}
    return planned


def off_range(angle, experiment):
    """How far an angle lies outside the experiment's range: 0 inside it, negative below
    (the slope failed earlier than the lab's), positive above."""
    if angle is None or not experiment:
        return None
    low, high = experiment
    return angle - low if angle < low else angle - high if angle > high else 0.0


def table_lines(rows, ref_name, experiment=None):
    """The study's table; with the case's experiment range, each row's mean is also set
    against it (issue 8: error against the reference and against the experiment)."""
    lines = [f"| setting | overrides | seeds | failure angle per seed (deg) | mean | bias vs {ref_name or 'ref'} | mean abs err | max abs err | run-away angle per seed | run-away bias | run-away mean abs err | median wall (s) | median CPU (s) | ms/step | mean vs experiment |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    front = pareto(rows)
    for r in rows:
        per_seed = ", ".join(f"{s}: {a:.2f}" for s, a in sorted(r["angles"].items()))
        mark = " (Pareto)" if r["setting"] in front else ""
        per_seed_runaway = ", ".join(f"{s}: {a:.2f}" for s, a in sorted(r["runaway"].items()))
        lines.append(f"| {r['setting']}{mark} | {r['overrides']} | {len(r['seeds'])} | {per_seed} | {fmt(r['mean'])} | "
                     f"{fmt(r['bias'])} | {fmt(r['mean_abs'])} | {fmt(r['max_abs'])} | {per_seed_runaway} | "
                     f"{fmt(r['runaway_bias'])} | {fmt(r['runaway_mean_abs'])} | {r['wall']:.0f} | {fmt(r['cpu'], 0)} | "
                     f"{r['ms_per_step']:.1f} | {fmt(off_range(r['mean'], experiment))} |")
    return lines


def study_section(name, commands, runs, rows):
    """A study's section, and (once its reference has run) its engine settings within the
    tolerance, by name, with the runs still missing (None before the reference)."""
    lines = [f"## {name}", "", "Made by:", ""] + [f"    {c}" for c in commands] + [""]
    # The study's material and engine settings held fixed leave the scene as it is; the rest change it.
    scene = sorted(o for o in scene_overrides_of(commands) if not o.startswith(("/material=", "/engines/")))
    if scene:
        lines += [f"A variant of the scene, every run with {', '.join(scene)}: its choice is its own, "
                  "for the scenes it stands for, and not part of the engine's default.", ""]
    exp = rows[0]["experiment"]
    if exp and scene:
        lines += [f"Experiment: none for a variant (its scene's case: {exp[0]}-{exp[1]} deg).", ""]
    elif exp:
        lines += [f"Experiment: {exp[0]}-{exp[1]} deg (the last column: how far each setting's mean lies outside "
                  "that range, 0 inside it, negative below).", ""]
    ref_name = reference_of(runs)
    if ref_name is None:
        lines += ["Neither the reference setting nor the default has run yet: no errors are computed.", ""]
    elif ref_name == "engref":
        finest = ("the paper's masses (inertia_scale 1) at the scene's own protocol (its tilt rate and "
                  "record interval) and step fraction; on A1 half the step (`frac01`) moved the angle by 0.01 deg"
                  if name.endswith("-dem") else
                  "the finest engine setting at the scene's own protocol (its tilt rate and record interval)")
        lines += [f"The reference is `engref`, {finest}: the full reference (`ref`, also at 0.5 deg/s and every "
                  "0.01 deg) has not run. The errors below judge engine settings alone; a protocol setting's "
                  "difference to it mixes both axes and is not judged.", ""]
    elif ref_name == "dtref":
        fine = next(iter(runs["dtref"].values())).get("engine_settings", {}).get("time_step_s")
        lines += [f"The reference is `dtref`, Box2D's finest step{f' ({1000 * fine:g} ms)' if fine else ''} at the "
                  "default iterations and the scene's own protocol: a study of the step. Within 0.5 deg of "
                  "it is within 0.5 deg of converged only where the steps before it have stopped moving the "
                  "angle" + last_halving_text(rows) + "." + iterations_text(rows), ""]
    elif ref_name not in REFERENCES:
        lines += [f"The reference setting has not run yet: the errors below are differences to `{ref_name}`, "
                  "on the same seeds. They say how far each setting moves the angle from the current default, "
                  "not how far either is from converged, and no default is chosen from them.", ""]
    lines += [f"Cost: median {rows[0]['cost_kind']} time per run.", ""] + table_lines(rows, ref_name, None if scene else exp) + [""]
    planned = planned_runs(commands)
    done = {(st, sd) for st, by_seed in runs.items() for sd in by_seed}
    missing = sorted(planned - done)
    if missing:
        lines += [f"**Incomplete: {len(done)} of {len(planned)} planned runs have finished** (missing: "
                  + ", ".join(f"{st}/seed{sd}" for st, sd in missing) + "). No default is chosen from an "
                  "incomplete study; what follows is provisional.", ""]
    if ref_name not in REFERENCES:
        return lines + ["No default is chosen: the reference has not run.", ""], None
    # "ref" changes the protocol too, so it is no engine's default; "engref" is an engine
    # setting like any other (against "ref"), and where it is the reference it holds by
    # definition: on B1 with rolling resistance it is the only dem setting that does.
    ok = [r for r in rows if r["mean_abs"] is not None and r["mean_abs"] <= TOLERANCE_DEG
          and r["setting"] != "ref" and r["paired_seeds"] == len(runs[ref_name])]
    engine_ok = [r for r in ok if r["engine_setting"]]
    best = min(engine_ok, key=lambda r: r["cost"]) if engine_ok else None
    if best is not None and best["setting"] == ref_name:
        lines.append(f"{'Provisionally, no' if missing else 'No'} cheaper engine setting is within {TOLERANCE_DEG} deg "
                     f"of the reference: the reference itself, **{best['setting']}** ({best['overrides']}), median "
                     f"{best['cost']:.0f} s of {best['cost_kind']} time per run, is the only one known to hold"
                     + (" (against itself: whether the step has converged is said above)." if ref_name == "dtref"
                        else "."))
    elif best is not None:
        lines.append(f"{'Provisionally, the fastest' if missing else 'Fastest'} engine setting within "
                     f"{TOLERANCE_DEG} deg of the reference: **{best['setting']}** ({best['overrides']}), median "
                     f"{best['cost']:.0f} s of {best['cost_kind']} time per run, mean |error| "
                     f"{best['mean_abs']:.2f} deg (largest {best['max_abs']:.2f}) over {best['paired_seeds']} "
                     f"seed{'s' if best['paired_seeds'] != 1 else ''}.")
    else:
        lines.append(f"No engine setting is within {TOLERANCE_DEG} deg of the reference on every seed done yet.")
    mixed = [r["setting"] for r in engine_ok if r["engine_settings_ran"] is None]
    if mixed:
        lines += ["", f"Not comparable across studies, since their seeds ran different engine settings: {', '.join(mixed)}."]
    protocol = sorted((r for r in ok if not r["engine_setting"] and ref_name == "ref"), key=lambda r: r["cost"])
    if protocol:
        lines += ["", "Protocol settings within the same tolerance (not an engine's default: the scenes set them, "
                  "for both engines alike): " + "; ".join(
                      f"{r['setting']} ({r['overrides']}), {r['cost']:.0f} s, mean |error| {r['mean_abs']:.2f} deg"
                      for r in protocol) + "."]
    return lines + [""], ({r["setting"]: r for r in engine_ok}, missing, ref_name)


def main():
    root, out = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
    store = out.parent / "data" / "bench"
    archive_runs(root, store)
    # within: study -> its engine settings within the tolerance; variants: the same for the
    # studies of scene variants, which choose for themselves and not the engine's default.
    studies, within, variants = {}, {}, {}
    variant_names = set()  # studies of a scene changed by --set, chosen or not
    lines = ["# Run time against error", "",
             "Made by `tools/bench-accuracy` (one command per study, below; `tools/bench-accuracy --report-only`",
             "rewrites this page from the runs, archived with their invocations in docs/data/bench/, so a",
             "study can be finished on a later machine). Each setting runs the scene on several packing seeds; its",
             "error is the paired difference to the reference setting (`ref`, the finest value of every axis",
             "at once; where that costs more than a session, `engref`, the finest engine setting at the",
             "scene's own tilt rate and record interval; for a study of Box2D's step, `dtref`, its",
             "finest step at the default iterations, the reference even where `engref` has run too) on the",
             "same seed, so the packing's own scatter",
             "(1-2 deg between seeds) cancels. Times",
             "are medians over the seeds, measured with two or more runs sharing the machine's two cores",
             "(and sometimes a build): compare them within a study, not with other pages. Cost, for the",
             "Pareto front and the choice, is CPU time where every run of a study recorded it (the jobs",
             "sharing the cores disturb it least) and wall time otherwise (runs of binaries that did not",
             "record it); each study says which.",
             f"The chosen default is the cheapest engine setting whose mean |error| stays within {TOLERANCE_DEG} deg",
             "(the tilt rate and the record interval are the protocol, the scene's for both engines).",
             "The last column sets each setting's mean against the experiment's range (0 inside it): how far",
             "the model is from the lab, beside how far a setting is from the model converged.",
             "The run-away columns repeat the comparison for the run-away angle (the onset of sliding,",
             f"{1000 * RUNAWAY_M_PER_DEG:g} mm per degree over {RUNAWAY_WINDOW_DEG} deg; docs/failure-criteria.md).",
             "Box2D 2.4.1 has no sub-steps (Box2D v3 has): n sub-steps of one step would be n Box2D steps of",
             "dt/n with gravity and adhesion applied before each, which is the time-step axis (`dt025`,",
             "`dt0125`, `dtref`), so sub-steps are not a setting of their own.", ""]
    header = list(lines)
    for folder in sorted(p for p in store.iterdir() if p.is_dir()) if store.is_dir() else []:
        runs = load_study(folder)
        if not runs:
            continue
        commands = invocations(folder)
        studies[folder.name] = summarize(runs, scene_overrides_of(commands))
        section, chosen = study_section(folder.name, commands, runs, studies[folder.name])
        lines += section
        is_variant = variant_of(commands) is not None
        if is_variant:
            variant_names.add(folder.name)
        if chosen is not None:
            (variants if is_variant else within)[folder.name] = chosen
    if not studies:  # the runs are not in git: never overwrite a committed page with an empty one
        sys.exit(f"bench_report: no finished study under {root} or {store}; {out} left as it is")
    kept = {n: sec for n, sec in previous_sections(out).items() if n not in studies}
    unreferenced = [n for n in studies if n not in within and n not in variant_names]
    unreferenced_variants = sorted(variant_names - set(variants))
    lines[len(header):len(header)] = (engine_defaults(within, kept, unreferenced)  # the page's conclusion first
                                      + variant_choices(variants, unreferenced_variants)
                                      + shipped_settings())
    for name, section in sorted(kept.items()):
        lines += section + [""]
        print(f"bench_report: {name} has no runs under {root} or {store}; its section is kept from {out}",
              file=sys.stderr)
    plotted = dict(studies, **{n: rows_of_section(sec) for n, sec in kept.items()})
    if plot(plotted, out.with_name("benchmarks-pareto.png")):
        lines += ["![run time against error](benchmarks-pareto.png)", ""]
    out.write_text("\n".join(lines) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
