"""The final radial profiles of both sweeps (final-profiles.csv) and the
README's table: per point, the centre density (r < R/2), the peak density,
their ratio and where the final profile peaks, from each point's summary and
profile.csv. Usage: python3 table.py SWEEP_FOLDER [SWEEP_FOLDER ...]
(the folders `deposit sweep` wrote)."""

import csv
import glob
import json
import os
import sys


def final_profile(point):
    """(bins, densities, sds) of the profile at t = t_max."""
    with open(os.path.join(point, "profile.csv")) as f:
        rows = [r for r in csv.DictReader(f) if float(r["time_fraction"]) == 1.0]
    return rows


def mean(summary, name):
    return summary["observables"][name]["mean"]


def main(folders):
    out = []
    print("| point | centre | peak | centre / peak | profile max at r/R |")
    print("| --- | ---: | ---: | ---: | ---: |")
    for folder in folders:
        for point in sorted(glob.glob(os.path.join(folder, "p*"))):
            name = os.path.basename(point)
            rows = final_profile(point)
            for r in rows:
                out.append([name, r["bin"], r["rt_low"], r["rt_high"], r["density_mean"], r["density_sd"]])
            top = max(rows, key=lambda r: float(r["density_mean"]))
            with open(os.path.join(point, "summary.json")) as f:
                summary = json.load(f)
            centre, peak = mean(summary, "centre_density"), mean(summary, "peak_density")
            at = 0.5 * (float(top["rt_low"]) + float(top["rt_high"]))
            print(f"| {name} | {centre:.3f} | {peak:.3f} | {centre / peak:.2f} | {at:.3f} |")
    with open("final-profiles.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["point", "bin", "rt_low", "rt_high", "density_mean", "density_sd"])
        w.writerows(out)


if __name__ == "__main__":
    main(sys.argv[1:])
