"""The paper's ADC 1 s deposit from Python: its radial density profile
(Kolegov & Barash 2019, Fig. 4), and a sweep over the drying time as a
plain Python loop.

Run from the repository's root after `pip install .`:
    python3 examples/python/paper_profile.py [OUT_DIR]
Writes OUT_DIR/profile.png when matplotlib is installed.
"""

import pathlib
import sys

import numpy as np

import deposit

ROOT = pathlib.Path(__file__).resolve().parents[2]
OUT = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "runs/python-example")


def final_profile(folder):
    """The final density profile of a run folder (time fraction 1)."""
    profile = deposit.read_run(folder)["profile"]
    rows = [k for k, t in enumerate(profile["time_fraction"]) if t == 1.0]
    pick = lambda column: np.array([profile[column][k] for k in rows])
    return pick("rt_low"), pick("rt_high"), pick("density_mean"), pick("density_sd")


scene = deposit.load_scene(str(ROOT / "scenes" / "paper" / "adc-1s.ron"))
summary = deposit.run(scene, out=OUT / "adc-1s", repeats=2, force=True)
lo, hi, density, sd = final_profile(summary["folder"])
print("ADC 1 s, final radial density (N_p / R^2), 2 repeats:")
for a, b, d in zip(lo, hi, density):
    print(f"  r/R {a:.2f}-{b:.2f}: {d:.3f}")

# Against the committed paper run (10 repeats): the same model, the same
# scene, so each bin within a few standard errors.
_, _, paper, paper_sd = final_profile(ROOT / "results" / "paper" / "adc-1s")
z = np.abs(density - paper) / np.sqrt(sd**2 / 2 + paper_sd**2 / 10 + 1e-12)
print(f"largest difference from results/paper in standard errors: {z.max():.2f}")
assert z.max() < 5, z

# A sweep over the drying time, one repeat each, as a plain loop: the ring's
# order from the final deposit, measured by deposit.analyse.
print("drying time (s)  ring |psi6|  r_in / R")
for t_max in [0.5, 1.0, 2.0]:
    scene.set("droplet.drying_time_s", t_max)
    sim = deposit.Simulation(scene)
    sim.run_to_end()
    xy = sim.positions_um
    measured = deposit.analyse(xy[:, 0], xy[:, 1], sim.radii_um, centre=(0.0, 0.0), contact_radius_um=60.0)
    o = measured["summary"]["observables"]
    print(f"  {t_max:13.1f}  {o['ring_hexatic_order']:11.3f}  {o['inner_front_over_r']:8.3f}")

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    sys.exit(0)
centres = (lo + hi) / 2
plt.errorbar(centres, density, yerr=sd, label="this run (2 repeats)")
plt.errorbar(centres, paper, yerr=paper_sd, label="results/paper (10 repeats)", alpha=0.6)
plt.xlabel("r / R")
plt.ylabel("density (N_p / R²)")
plt.title("ADC 1 s: final radial density")
plt.legend()
plt.savefig(OUT / "profile.png", dpi=120)
print(f"wrote {OUT / 'profile.png'}")
