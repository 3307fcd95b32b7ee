"""The A1 sheet-model table of docs/stabilization.md from runs/s17 (session 17)."""
import json, os, statistics
R = "runs/s17"  # run from the repository root
s16 = {("sheets", "90"): {2: 23.49, 3: 23.38}, ("sheets", "57.5"): {1: 23.73, 2: 24.07, 3: 24.20}}
conf = [("sheets", "nails{a}-cal-seed{s}", "bumpy, the rods' friction (session 16; 90 deg seed 1 rerun here)"),
        ("f35", "nails{a}-f35-cal-seed{s}", "the same, `\"friction_deg\": 35`"),
        ("void", "void{a}-cal-seed{s}", "`\"void_only\": true` (rods removed, no sheet)"),
        ("push", "push{a}-cal-seed{s}", "`\"insertion\": \"push\"` (pressed in, 0.02 m/s)")]
data = {}
for key, pat, label in conf:
    for a in ("90", "57.5"):
        vals, init = {}, {}
        for s in (1, 2, 3):
            f = os.path.join(R, "A1-" + pat.format(a=a, s=s), "result.json")
            if os.path.isfile(f):
                r = json.load(open(f)); vals[s] = r["failure_angle_deg"]; init[s] = r["initial_slope_deg"]
            elif (key, a) in s16 and s in s16[(key, a)]:
                vals[s] = s16[(key, a)][s]
        data[(key, a)] = (vals, init, statistics.mean(vals.values()) if len(vals) == 3 else None)
print("| sheets | angle (deg) | seed 1 | seed 2 | seed 3 | mean | mean - none | mean - void | initial slope, seeds 1-3 (deg) |")
print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |")
print("| none (docs/validation.md) | | 24.80 | 24.58 | 23.97 | 24.45 | | | |")
for key, pat, label in conf:
    for a in ("90", "57.5"):
        vals, init, m = data[(key, a)]
        mv = data[("void", a)][2]
        cells = [f"{vals[s]:.2f}" if s in vals else "" for s in (1, 2, 3)]
        mean = f"{m:.2f}" if m is not None else ""
        dn = f"{m - 24.45:+.2f}" if m is not None else ""
        dv = f"{m - mv:+.2f}" if (m is not None and mv is not None and key != "void") else ""
        ini = ", ".join(f"{init[s]:.2f}" if s in init else "-" for s in (1, 2, 3))
        print(f"| {label} | {a} | " + " | ".join(cells) + f" | {mean} | {dn} | {dv} | {ini} |")
