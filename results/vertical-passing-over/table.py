"""The table of results/vertical-passing-over/README.md from a sweep folder.

python3 table.py SWEEP_FOLDER  (the output of `deposit sweep
sweeps/vertical-passing-over.ron`): for each point, the final radial
profile's peak and where it lies, the density over the outer band 0.85-0.95 R,
the centre density (sweep.csv) and the share of particles stacked on the
layer (red, aloft: at the layer top z_b = (3 + theta0) r_p); also writes
final-profiles.csv beside this script.
"""

import csv
import math
import pathlib
import sys

HERE = pathlib.Path(__file__).parent
RP, THETA0 = 0.35, math.radians(10.0)
TOP = RP * (3.0 + THETA0)


def final_profile(point):
    rows = list(csv.DictReader(open(point / "profile.csv")))
    last = [r for r in rows if abs(float(r["time_fraction"]) - 1.0) < 1e-9]
    return [(float(r["rt_low"]), float(r["rt_high"]), float(r["density_mean"])) for r in last]


def stacked_share(point):
    total = stacked = 0
    for f in sorted(point.glob("particles-*.csv")):
        for r in csv.DictReader(open(f)):
            total += 1
            stacked += r["state"] == "red" and abs(float(r["z_um"]) - TOP) < 1e-6
    return stacked / total


def main(folder):
    folder = pathlib.Path(folder)
    sweep = {(r["vertical.marangoni_number"], r["adsorption.rate_per_s"], r["vertical.passing_over"]): r
             for r in csv.DictReader(open(folder / "sweep.csv"))}
    out = csv.writer(open(HERE / "final-profiles.csv", "w", newline=""))
    out.writerow(["marangoni", "adsorption", "exclusion", "rt_low", "rt_high", "density_mean"])
    print("| Ma | k (1/s) | exclusion | centre density | peak density at r/R | outer band 0.85-0.95 R | ring density | stacked |")
    print("| ---: | ---: | --- | ---: | --- | ---: | ---: | ---: |")
    for point in sorted(p for p in folder.iterdir() if p.is_dir()):
        labels = dict(part.split("=") for part in point.name[4:].split(","))
        key = (labels["marangoni_number"], labels["rate_per_s"], labels["passing_over"])
        profile = final_profile(point)
        for lo, hi, d in profile:
            out.writerow([*key, lo, hi, d])
        lo, hi, peak = max(profile, key=lambda b: b[2])
        outer = [d for lo_, hi_, d in profile if lo_ >= 0.85 - 1e-9 and hi_ <= 0.95 + 1e-9]
        row = sweep[key]
        print(f"| {key[0][2:]} | {key[1][1:]} | {key[2]} | {float(row['centre_density_mean']):.4f} "
              f"| {peak:.2f} at {lo:.2f}-{hi:.2f} | {sum(outer) / len(outer):.2f} "
              f"| {float(row['ring_density_mean']):.3f} | {100 * stacked_share(point):.1f}% |")


if __name__ == "__main__":
    main(sys.argv[1])
