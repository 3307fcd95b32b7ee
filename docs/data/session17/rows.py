"""One line per run of a folder glob: failure angle, slip surface, what the sheets did.
usage: rows.py 'runs/s17/A1-*' [m]   (m: also the moment change from the start of tilting to failure)"""
import json, sys, glob, os
for d in sorted(glob.glob(sys.argv[1])):
    f = os.path.join(d, "result.json")
    if not os.path.isfile(f): continue
    r = json.load(open(f)); s = r["slip_surface"]; a = r["analysis"]
    fail = a.get("reinforcement_at_failure") or []
    rot = [x["rotation_deg"] for x in fail]; sl = [x["sliding_fraction"] for x in fail]
    mom0 = {x["index"]: x["max_abs_moment_nm"] for x in (a.get("reinforcement_at_start") or [])}
    if not fail:
        print(f"{os.path.basename(d)}: {r['failure_angle_deg']:.2f} deg, {s['shape']} mean {100*s['mean_depth_m']:.1f} max {100*s['max_depth_m']:.1f} cm, removed {[n['rods_removed'] for n in r['reinforcement']['nails']]}, CPU {r['cpu_time_s']:.0f} s"); continue
    print(f"{os.path.basename(d)}: {r['failure_angle_deg']:.2f} deg, {s['shape']} mean {100*s['mean_depth_m']:.1f} max {100*s['max_depth_m']:.1f} cm, "
          f"turned {min(rot):.2f}-{max(rot):.2f} deg, sliding {min(sl):.2f}-{max(sl):.2f}, moments at failure {min(x['max_abs_moment_nm'] for x in fail):.3f}-{max(x['max_abs_moment_nm'] for x in fail):.3f} N m, CPU {r['cpu_time_s']:.0f} s")

import csv
def moment_change(d):
    rows = list(csv.DictReader(open(os.path.join(d, "analysis", "reinforcement.csv"))))
    start = {r["index"]: float(r["max_abs_moment_nm"]) for r in rows if r["state"] == "start" and r["kind"] == "nail"}
    fail = {r["index"]: float(r["max_abs_moment_nm"]) for r in rows if r["state"] == "failure" and r["kind"] == "nail"}
    ch = [fail[k] - start[k] for k in fail if k in start]
    return (min(ch), max(ch), min(start.values()), max(start.values())) if ch else None
if len(sys.argv) > 2:
    for d in sorted(glob.glob(sys.argv[1])):
        if os.path.isfile(os.path.join(d, "analysis", "reinforcement.csv")) and os.path.isfile(os.path.join(d, "result.json")):
            m = moment_change(d)
            if m:
                print(os.path.basename(d), "moment change start->failure %.3f to %.3f (start %.3f-%.3f)" % m)
