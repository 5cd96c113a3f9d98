"""Plots results/adsorption/sweep.csv against k t_max on a log axis:
python3 results/adsorption/plot.py (needs matplotlib)."""
import csv
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

here = os.path.dirname(os.path.abspath(__file__))
rows = list(csv.DictReader(open(os.path.join(here, "sweep.csv"))))
k = [float(r["adsorption.rate_per_s"]) * 1.0 for r in rows]  # t_max = 1 s


def series(name):
    out = []
    for r in rows:
        m = r[f"{name}_mean"]
        out.append(float(m) if m else float("nan"))
    return out


peak, centre = series("peak_density"), series("centre_density")
fig, left = plt.subplots(figsize=(8, 5))
left.semilogx(k, [p / c for p, c in zip(peak, centre)], "o-", color="tab:red", label="peak / centre density")
left.axhline(1.3, color="grey", ls="--", lw=1, label="ring criterion (1.3)")
left.set_xlabel("k t_max (adsorption rate times drying time)")
left.set_ylabel("peak / centre density")
right = left.twinx()
right.semilogx(k, series("plateau_packing_fraction"), "s-", color="tab:blue", label="plateau packing")
right.semilogx(k, series("ring_packing_fraction"), "^-", color="tab:green", label="ring packing")
right.set_ylabel("packing fraction")
lines = left.get_legend_handles_labels()[0] + right.get_legend_handles_labels()[0]
labels = left.get_legend_handles_labels()[1] + right.get_legend_handles_labels()[1]
left.legend(lines, labels, loc="upper right")
left.set_title("ADC 1 s with substrate adsorption (2 repeats per point)")
fig.tight_layout()
fig.savefig(os.path.join(here, "adsorption.png"), dpi=120)
