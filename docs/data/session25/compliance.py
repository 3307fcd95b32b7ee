#!/usr/bin/python3
"""Failure angle against the slope's compliance before failure, both engines.

Session 25. For every finished run of the 0.31-scale B2 studies with bridges
(runs/bench/mini-B2-P0.0667-rup*, every seed), reads the failure angle and, from series.csv, the
watched surface rods' mean displacement when the slope passes 50 deg: well before any
of them fails, so it measures how far the intact assembly has yielded, elastically (dem)
or by the solver's creep (Box2D). Writes compliance.csv and compliance.png beside this
script: seed 1's runs joined by lines per engine and bridge, other seeds as crosses.
Run from the repository root: /usr/bin/python3 docs/data/session25/compliance.py
"""
import csv
import json
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

HERE = pathlib.Path(__file__).parent
PROBE_SLOPE_DEG = 50.0


def displacement_at(series, slope_deg):
    """Watched mean displacement (m) at the record nearest the given slope angle."""
    nearest = min(series, key=lambda row: abs(float(row["slope_angle_deg"]) - slope_deg))
    if abs(float(nearest["slope_angle_deg"]) - slope_deg) > 0.1:
        raise SystemExit(f"no record within 0.1 deg of {slope_deg} deg")
    return float(nearest["watched_displacement_m"])


rows = []
for result_path in sorted(pathlib.Path("runs/bench").glob("mini-B2-P0.0667-rup*-*/*/seed*/result.json")):
    result = json.loads(result_path.read_text())
    if result.get("status") != "completed":
        continue
    with open(result_path.with_name("series.csv")) as f:
        series = list(csv.DictReader(f))
    study = result_path.parts[2]
    rows.append({
        "study": study,
        "setting": result_path.parts[3],
        "seed": int(result_path.parts[4].removeprefix("seed")),
        "engine": result["engine"],
        "rupture_distance_m": result["adhesion"]["rupture_distance_m"],
        "failure_angle_deg": round(result["failure_angle_deg"], 2),
        "displacement_at_50deg_m": displacement_at(series, PROBE_SLOPE_DEG),
        "contacts_at_start": int(series[0]["contacts"]),
        "cpu_time_s": round(result["cpu_time_s"]),
    })

with open(HERE / "compliance.csv", "w", newline="") as f:
    writer = csv.DictWriter(f, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)

fig, ax = plt.subplots(figsize=(6.4, 4.2))
style = {"box2d": ("o", "tab:blue"), "dem": ("s", "tab:red")}
for engine in ("box2d", "dem"):
    for gap, fill in ((1e-5, True), (1e-4, False)):
        pts = sorted((r["displacement_at_50deg_m"] * 1e3, r["failure_angle_deg"], r["setting"])
                     for r in rows if r["engine"] == engine and r["seed"] == 1
                     and abs(r["rupture_distance_m"] - gap) < 1e-9)
        if not pts:
            continue
        marker, colour = style[engine]
        ax.plot([p[0] for p in pts], [p[1] for p in pts], marker=marker, color=colour,
                markerfacecolor=colour if fill else "none", linestyle="-" if fill else "--",
                label=f"{engine}, bridges to {gap * 1e3:g} mm")
        for x, y, setting in pts:  # Box2D's labels above its points, the dem engine's below
            ax.annotate(setting, (x, y), textcoords="offset points",
                        xytext=(4, 5) if engine == "box2d" else (4, -11), fontsize=7)
others = [r for r in rows if r["seed"] != 1]
for r in others:
    ax.plot(r["displacement_at_50deg_m"] * 1e3, r["failure_angle_deg"], marker="x", markersize=8,
            color=style[r["engine"]][1], linestyle="none")
    ax.annotate(f'{r["setting"]}, seed {r["seed"]}', (r["displacement_at_50deg_m"] * 1e3, r["failure_angle_deg"]),
                textcoords="offset points", xytext=(4, 5), fontsize=7, color=style[r["engine"]][1])
ax.set_xscale("log")
ax.set_xlabel("watched surface rods' mean displacement at a 50 deg slope (mm)")
ax.set_ylabel("failure angle (deg)")
ax.set_title("0.31-scale B2, 25 weights per bond, rods-paper (lines: seed 1)")
ax.grid(True, which="both", alpha=0.3)
ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig(HERE / "compliance.png", dpi=120)
for r in rows:
    print(r)
