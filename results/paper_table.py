"""Writes the two tables of results/paper.md (headline numbers; the ring's
inner front) from the run folders of the ten paper scenes:
python3 results/paper_table.py RUNS_DIR > tables.md
(RUNS_DIR holds a-1s/, dc-1s/, ... as written by `deposit run --out`)."""

import json
import sys

SCENES = [f"{e}-{t}s" for t in (1, 10) for e in ("a", "dc", "ac", "ad", "adc")]
COLUMNS = [
    ("peak_density", "peak"),
    ("ring_density", "ring"),
    ("centre_density", "centre"),
    ("plateau_packing_fraction", "plateau packing"),
    ("ring_packing_fraction", "ring packing"),
    ("critical_time_fraction", "t_cri / t_max"),
    ("critical_radius_over_r", "r_cri / R"),
    ("ring_hexatic_order", "ring \\|psi6\\|"),
]
FRONT_COLUMNS = [
    ("inner_front_over_r", "r_in / R"),
    ("front_width_dp", "front width / d_p"),
    ("front_roughness_beta", "beta"),
]


def show(stat):
    if stat is None:
        return "absent"
    sd = stat["sd"]
    return f"{stat['mean']:.3f} ± {sd:.3f}" if sd is not None else f"{stat['mean']:.3f}"


def table(runs, columns, wall):
    head = ["scene", "ring in"] + [c[1] for c in columns]
    head += ["wall s (2 threads)"] if wall else []
    print("| " + " | ".join(head) + " |")
    print("|" + " --- |" * len(head))
    for scene in SCENES:
        try:
            with open(f"{runs}/{scene}/summary.json") as f:
                s = json.load(f)
        except FileNotFoundError:
            print(f"| {scene} | not run |" + " |" * (len(head) - 2))
            continue
        o = s["observables"]
        cells = [f"**{scene}**", f"{s['repeats_with_ring']}/{s['repeats']}"]
        cells += [show(o.get(key)) for key, _ in columns]
        if wall:
            cells.append(f"{s['performance']['wall_time_s']:.0f}")
        print("| " + " | ".join(cells) + " |")


def main(runs):
    table(runs, COLUMNS, wall=True)
    print()
    table(runs, FRONT_COLUMNS, wall=False)


if __name__ == "__main__":
    main(sys.argv[1])
