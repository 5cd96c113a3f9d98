"""Plots where each size ends against the total particle count, from the
points' summary.json files: python3 results/bidisperse/plot.py (needs
matplotlib). Writes bidisperse.png and prints the table of README.md."""
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

here = os.path.dirname(os.path.abspath(__file__))
points = []
for name in os.listdir(os.path.join(here, "points")):
    summary = json.load(open(os.path.join(here, "points", name, "summary.json")))
    sizes = summary["sizes"]
    total = sum(s["count"] for s in sizes["species"])
    points.append((total, sizes, summary["repeats"]))
points.sort(key=lambda p: p[0])
totals = [p[0] for p in points]


def stat(pick):
    return [pick(p[1])["mean"] for p in points], [pick(p[1])["sd"] or 0.0 for p in points]


fig, (left, right) = plt.subplots(1, 2, figsize=(12, 5))
for k, (colour, marker) in enumerate([("tab:blue", "o"), ("tab:red", "s")]):
    name = points[0][1]["species"][k]["name"]
    radius = points[0][1]["species"][k]["radius_um"]
    for key, style in [("peak_rt", "-"), ("mean_rt", ":")]:
        mean, sd = stat(lambda s, k=k, key=key: s["species"][k][key])
        left.errorbar(totals, mean, yerr=sd, fmt=marker + style, color=colour, capsize=3,
                      label=f"{name} ({radius} um): {key}")
left.set_xlabel("particles in the drop (2 small : 1 large)")
left.set_ylabel("r / R")
left.set_title("where each size ends (4 repeats per point)")
left.legend(fontsize=8)
for key, colour in [("peak_gap_rt", "black"), ("mean_gap_rt", "tab:grey"), ("outer_gap_rt", "tab:green")]:
    mean, sd = stat(lambda s, key=key: s[key])
    right.errorbar(totals, mean, yerr=sd, fmt="o-", color=colour, capsize=3, label=key)
right.axhline(0, color="grey", lw=0.8)
right.set_xlabel("particles in the drop (2 small : 1 large)")
right.set_ylabel("small minus large, r / R")
right.set_title("the size gap: positive = small nearer the contact line")
right.legend(fontsize=8)
fig.tight_layout()
fig.savefig(os.path.join(here, "bidisperse.png"), dpi=110)

print("| particles | small peak r/R | large peak r/R | peak gap | mean gap | outer-edge gap (99%) |")
print("| ---: | ---: | ---: | ---: | ---: | ---: |")
for total, sizes, _ in points:
    s, l = sizes["species"]
    f = lambda x: f"{x['mean']:.3f} +- {(x['sd'] or 0):.3f}"
    print(f"| {total} | {f(s['peak_rt'])} | {f(l['peak_rt'])} | {f(sizes['peak_gap_rt'])} | "
          f"{f(sizes['mean_gap_rt'])} | {f(sizes['outer_gap_rt'])} |")
