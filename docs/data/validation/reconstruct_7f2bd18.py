"""One-off of session 15: the archive rows (docs/data/validation/results.csv) behind the
measured rows of docs/validation.md as committed at 7f2bd18, whose runs/ were on machines
since reset. Every value comes from the page's row, except the per-seed angles of the
multi-seed groups, taken from the session records cited below; A1 on Box2D was rerun instead
(its rows mix two slip shapes over three seeds, and the page does not say which is whose).

    python3 docs/data/validation/reconstruct_7f2bd18.py OUT.csv   (from the repository root)
"""
import csv, json, pathlib, subprocess, sys
page = subprocess.run(["git", "show", "7f2bd18:docs/validation.md"], capture_output=True, text=True,
                      check=True).stdout.splitlines()
cases = {c["id"]: c for c in json.load(open("../shared/reference/cases.json"))["cases"]}
# (case, engine, preset) -> per-seed angles, where the page gives only a mean and range
per_seed = {
    ("A1", "dem", "rods-paper"): [21.66, 22.52, 24.01],       # results-session11.md line 70
    ("A1", "dem", "rods-calibrated"): [25.70, 24.62, 24.55],  # results-session11.md line 71
    ("A2", "box2d", "rods-paper"): [31.94, 29.95],             # results-session10.md line 35
}
rerun = {("A1", "box2d", "rods-paper"), ("A1", "box2d", "rods-calibrated")}  # rerun this session
rows = []
for line in page:
    cells = [c.strip() for c in line.strip().strip("|").split("|")]
    if len(cells) != 13 or cells[0] not in cases or cells[3].split("/")[0] in ("", "0"):
        continue
    case, engine, preset = cells[:3]
    if (case, engine, preset) in rerun:
        continue
    shape_part, _, depth_part = cells[10].partition("; ")
    shapes = shape_part.split(", ")
    assert len(shapes) == 1, cells
    depths = {}
    for item in depth_part.removesuffix(" cm").split("; "):
        s, d = item.split(": ")
        depths[int(s)] = float(d) / 100
    seeds = sorted(depths)
    if len(seeds) == 1:
        lo, hi = cells[5].split("-")
        assert lo == hi
        angles = [float(lo)]
    else:
        angles = per_seed[(case, engine, preset)]
        assert abs(sum(angles) / len(angles) - float(cells[4])) < 0.006, (cells, angles)  # 2-decimal inputs
        assert f"{min(angles):.2f}-{max(angles):.2f}" == cells[5], (cells, angles)
    exp = cases[case]["experiment_deg"]
    for seed, angle in zip(seeds, angles):
        rows.append({
            "label": f"{case}-{engine}-seed{seed}-material={preset}", "scene": case, "engine": engine,
            "seed": str(seed), "/material": preset, "status": "completed",
            "failure_angle_deg": f"{angle:.2f}", "experiment_low_deg": repr(exp[0]), "experiment_high_deg": repr(exp[1]),
            "within_experiment": "true" if exp[0] <= angle <= exp[1] else "false", "slip_shape": shapes[0],
            "slip_max_depth_m": f"{depths[seed]:.3f}",
            # the page gives the group's median wall time; a single run's is its own
            "wall_time_s": cells[12] if len(seeds) == 1 else "",
            "group_median_wall_s": cells[12] if len(seeds) > 1 else "",
            "source": "docs/validation.md at 7f2bd18 (runs not archived)",
        })
out = pathlib.Path(sys.argv[1])
with open(out, "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(sorted(rows, key=lambda r: r["label"]))
print(len(rows), "rows")
