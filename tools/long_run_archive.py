#!/usr/bin/env python3
"""A completed long run (tools/long-run, docs/data/long-runs/NAME) into the validation table,
as the sweep would have tabulated it had it run there.

    tools/long_run_archive.py STORE PAGE TILTBOX [--replace]    (run by: tools/validate --long-run NAME)

A long run is one `tiltbox run` carried over several machines, so no sweep folder holds it.
This builds a one-run sweep folder for it in a temporary directory: the run's case, engine,
packing seed and material preset from its command (run.json), every other scene value it
changed (`--set` outside /engines/) as a sweep parameter of one value, as `tools/validate
--vary` names one, and its result.json where the sweep keeps a run's. `tiltbox sweep
--collect` then writes the row (the sweep's own code, so the columns are the table's), the
row gets a `source` saying what ran it (the long run, its commit, the engine settings it
changed, CPU time and segments), and tools/validation_report.py adds it to the archive and
the page with the invocation `tools/validate --long-run NAME  # at commit C`.

Engine settings (`--set /engines/...`) do not name the row: the table holds one row per
case, engine and preset, and a calibrated dem case can run only with settings of its own
(docs/dem-engine.md); the source says which. So two long runs of one case, engine and preset
share a row: the second is refused unless --replace puts it in the first's place. Exit 2, with
the file named, when the run has not completed or its command cannot be read.
"""
import csv
import json
import pathlib
import shutil
import subprocess
import sys
import tempfile

from validation_report import read_rows  # the archive's reader, beside this script

ROOT = pathlib.Path(__file__).resolve().parents[1]


def refuse(message):
    """Bad input, as everywhere in tiltbox: one message, exit 2."""
    print(f"validate --long-run: {message}", file=sys.stderr)
    sys.exit(2)


def read_json(path):
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        refuse(f"no {path}")
    except ValueError as e:
        refuse(f"{path} is not JSON: {e}")


def value_of(text):
    """A --set value as the sweep takes a parameter's: JSON where it parses, else a string."""
    try:
        return json.loads(text)
    except ValueError:
        return text


def what_ran(run, run_json):
    """(scene file, engine, seed, preset, scene values changed, engine settings changed) of
    the long run's `tiltbox run` command."""
    args = run.get("args")
    if not isinstance(args, list) or not args or not all(isinstance(a, str) for a in args):
        refuse(f"{run_json}: /args must be the run's command, a list of strings beginning with its scene")
    scene_file = ROOT / args[0]
    scene = read_json(scene_file)
    engine, seed, preset, varied, settings = "box2d", None, None, [], []
    rest = iter(args[1:])
    for a in rest:
        if a in ("--engine", "--set"):
            v = next(rest, None)
            if v is None:
                refuse(f"{run_json}: /args ends with {a} and no value")
            if a == "--engine":
                engine = v
                continue
            pointer, eq, text = v.partition("=")
            if not eq or not pointer.startswith("/"):
                refuse(f"{run_json}: /args has --set {v}, not /json/pointer=value")
            if pointer == "/material":
                preset = str(value_of(text))
            elif pointer == "/packing/seed":
                seed = value_of(text)
            elif pointer.startswith("/engines/"):
                settings.append(f"{pointer.rsplit('/', 1)[-1]} {text}")
            else:
                varied.append((pointer, value_of(text)))
    if seed is None:
        seed = scene.get("packing", {}).get("seed")
    if not isinstance(seed, int):
        refuse(f"{run_json}: no packing seed in the command, and {scene_file} has no integer /packing/seed")
    if preset is None:
        preset = scene.get("material")
    if not isinstance(preset, str):
        refuse(f"{run_json}: no /material in the command, and {scene_file}'s /material is not a preset's name")
    return scene_file, engine, seed, preset, varied, settings


def refuse_to_replace_another_run(archive, label, where, replace):
    """Engine settings do not name a row, so two long runs of one case, engine and preset (B1
    at two stiffnesses, say) share a label: the second must not put itself in the first's
    place unless told to."""
    if replace:
        return
    for row in read_rows(archive):
        if row["label"] == label and not row.get("source", "").startswith(str(where) + " "):
            refuse(f"{archive} already holds {label} from {row.get('source') or 'a validation sweep'}; "
                   f"pass --replace to put {where} in its place")


def collect(tiltbox, sweep_file):
    done = subprocess.run([tiltbox, "sweep", str(sweep_file), "--collect", "--quiet"], capture_output=True, text=True)
    if done.returncode not in (0, 1):  # 1: a run not finished, which the first collect expects
        refuse(f"tiltbox sweep --collect failed: {done.stderr.strip()}")


def main():
    args = [a for a in sys.argv[1:] if a != "--replace"]
    replace = "--replace" in sys.argv[1:]
    store, page, tiltbox = pathlib.Path(args[0]), pathlib.Path(args[1]), args[2]
    run_json, result_json = store / "run.json", store / "out" / "result.json"
    run = read_json(run_json)
    if not result_json.exists():
        refuse(f"{store.name} has not completed: no {result_json} (go on with tools/long-run {store.name} --hours H)")
    result = read_json(result_json)
    if result.get("status") != "completed":
        refuse(f"{result_json}: /status is {json.dumps(result.get('status'))}, not \"completed\"")
    scene_file, engine, seed, preset, varied, settings = what_ran(run, run_json)
    commit = str(run.get("commit", "?"))[:7]
    with tempfile.TemporaryDirectory() as tmp:
        folder = pathlib.Path(tmp)
        sweep = {
            "name": "validation",
            "description": f"the long run {store.name}, archived (tools/validate --long-run)",
            "scenes": [str(scene_file)],
            "engines": [engine],
            "seeds": [seed],
            "parameters": [{"pointer": "/material", "values": [preset]}]
                          + [{"pointer": p, "values": [v]} for p, v in varied],
            "out": str(folder),
            "jobs": 1,
        }
        (folder / "sweep.json").write_text(json.dumps(sweep, indent=2))
        collect(tiltbox, folder / "sweep.json")  # names the one run, not yet finished
        label = read_rows(folder / "results.csv")[0]["label"]
        where = store.relative_to(ROOT) if store.is_relative_to(ROOT) else store
        refuse_to_replace_another_run(page.parent / "data" / "validation" / "results.csv", label, where, replace)
        (folder / label).mkdir()
        shutil.copy(result_json, folder / label / "result.json")
        collect(tiltbox, folder / "sweep.json")
        rows = read_rows(folder / "results.csv")
        segments = len(run.get("segments", []))
        changed = ", ".join(settings) if settings else "the scene's own engine settings"
        rows[0]["source"] = (f"{where} (tools/long-run at {commit}, {changed}; "
                             f"{result.get('cpu_time_s', 0):,.0f} s of CPU over {segments} segments)")
        with open(folder / "results.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
        (folder / "command.txt").write_text(f"tools/validate --long-run {store.name}\n")
        (folder / "commit.txt").write_text(commit + "\n")
        report = subprocess.run([sys.executable, str(ROOT / "tools" / "validation_report.py"), str(folder), str(page)]
                                + (["--replace"] if replace else []))
        sys.exit(report.returncode)


if __name__ == "__main__":
    main()
