"""The Python package against the command line: the same scenes, the same
errors, the same bytes. Run with pytest after `pip install .`; the CLI is
the `deposit` binary named by $DEPOSIT_BIN (default target/release/deposit).
"""

import csv
import os
import pathlib
import signal
import subprocess
import threading

import numpy as np
import pytest

import deposit

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = os.environ.get("DEPOSIT_BIN", str(ROOT / "target" / "release" / "deposit"))


def cli(*args, cwd=None):
    return subprocess.run([BIN, *args], capture_output=True, text=True, cwd=cwd)


def quick_scene():
    scene = deposit.default_scene()
    scene.set("droplet.drying_time_s", 0.05)
    scene.set("repeats", 1)
    return scene


def test_stepping_gives_the_clis_particle_file_exactly(tmp_path):
    out = tmp_path / "cli"
    result = cli("run", "--out", str(out), "--repeats", "1", "--set", "droplet.drying_time_s=0.05")
    assert result.returncode == 0, result.stderr
    with open(out / "particles-0.csv") as f:
        rows = list(csv.DictReader(f))
    sim = deposit.Simulation(quick_scene(), repeat=0)
    assert sim.tick == 0 and sim.time_s == 0.0
    sim.run_to_end()
    assert sim.tick == quick_scene().total_ticks
    xy = sim.positions_um
    assert xy.shape == (len(rows), 2)
    # Bit for bit: Rust writes the shortest text that reads back to the same
    # double, so equality of the parsed numbers is equality of the bytes.
    assert [float(r["x_um"]) for r in rows] == list(xy[:, 0])
    assert [float(r["y_um"]) for r in rows] == list(xy[:, 1])
    assert [r["state"] for r in rows] == [deposit.STATES[s] for s in sim.states]
    assert [float(r["radius_um"]) for r in rows] == list(sim.radii_um)
    observed = sim.observe()
    assert observed["red"] + observed["black"] + observed["green"] + observed["yellow"] == len(rows)
    assert observed["fixing_radius_um"] == sim.fixing_radius_um


def test_a_bad_scene_raises_value_error_with_the_clis_message(tmp_path):
    bad = tmp_path / "bad.ron"
    text = deposit.default_scene().to_ron().replace("contact_angle_deg: 10.0", "contact_angle_deg: 95.0")
    bad.write_text(text)
    with pytest.raises(ValueError) as raised:
        deposit.load_scene(str(bad))
    message = cli("check", str(bad)).stderr.strip()
    assert message == f"error: {raised.value}"
    with pytest.raises(ValueError, match="between 0 and 90"):
        deposit.default_scene().set("droplet.contact_angle_deg", 95.0)
    with pytest.raises(ValueError, match="unknown field"):
        deposit.load_scene_str('Scene(name: "x", colour: 1)')
    with pytest.raises(OSError):
        deposit.load_scene(str(tmp_path / "missing.ron"))


def test_run_writes_the_clis_folder_and_read_run_reads_it(tmp_path):
    summary = deposit.run(quick_scene(), out=tmp_path / "py", progress=False)
    assert summary["repeats"] == 1 and summary["folder"].endswith("py")
    result = cli("run", "--out", str(tmp_path / "cli"), "--repeats", "1", "--set", "droplet.drying_time_s=0.05")
    assert result.returncode == 0, result.stderr
    for name in ["profile.csv", "front.csv", "morphology.csv", "particles-0.csv"]:
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    tables = deposit.read_run(tmp_path / "py")
    assert tables["summary"]["observables"] == summary["observables"]
    profile = tables["profile"]
    with open(tmp_path / "py" / "profile.csv") as f:
        rows = list(csv.DictReader(f))
    assert list(profile["density_mean"]) == [float(r["density_mean"]) for r in rows]
    assert len(tables["particles"]) == 1 and len(tables["particles"][0]["x_um"]) == quick_scene().particle_count


def test_vector_outputs_are_set_from_python_and_put_an_svg_beside_each_png(tmp_path):
    scene = quick_scene()
    scene.set("outputs.vector", True)
    assert "vector: true" in scene.to_ron()
    deposit.run(scene, out=tmp_path / "py", progress=False)
    pngs = sorted(p.stem for p in (tmp_path / "py").glob("*.png"))
    assert "profile" in pngs
    assert pngs == sorted(p.stem for p in (tmp_path / "py").glob("*.svg"))
    assert (tmp_path / "py" / "profile.svg").read_text().lstrip().startswith("<svg")


def test_analyse_measures_arrays_as_the_cli_measures_files(tmp_path):
    out = tmp_path / "run"
    assert cli("run", "--out", str(out), "--repeats", "1", "--set", "droplet.drying_time_s=0.2").returncode == 0
    with open(out / "particles-0.csv") as f:
        rows = list(csv.DictReader(f))
    x = np.array([float(r["x_um"]) for r in rows])
    y = np.array([float(r["y_um"]) for r in rows])
    result = deposit.analyse(x, y, 0.35, centre=(0.0, 0.0), contact_radius_um=30.0)
    analysed = cli("analyse", str(out / "particles-0.csv"), "--centre", "0,0", "--contact-radius-um", "30", "--out", str(tmp_path / "a"))
    assert analysed.returncode == 0, analysed.stderr
    with open(tmp_path / "a" / "particles.csv") as f:
        psi = [float(r["psi6"]) if r["psi6"] else float("nan") for r in csv.DictReader(f)]
    assert np.array_equal(np.array(psi), result["particles"]["psi6"], equal_nan=True)
    with open(tmp_path / "a" / "morphology.csv") as f:
        counts = [int(r["count"]) for r in csv.DictReader(f)]
    assert list(result["morphology"]["count"]) == counts
    with pytest.raises(ValueError, match="overlap"):
        deposit.analyse(np.zeros(3), np.zeros(3), 0.35)


def interrupt_after(seconds):
    """Sends this process SIGINT after `seconds`, as Ctrl-C would."""
    # Python turns SIGINT into KeyboardInterrupt only if it found SIGINT at
    # its default at start-up; a test runner started in the background of a
    # non-interactive shell inherits it ignored (POSIX), so Ctrl-C's handler
    # is installed here rather than assumed.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(seconds, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    return timer


def test_ctrl_c_interrupts_step_and_run_cleanly(tmp_path):
    scene = deposit.load_scene(str(ROOT / "scenes" / "paper" / "adc-1s.ron"))
    sim = deposit.Simulation(scene)
    interrupt_after(0.5)
    with pytest.raises(KeyboardInterrupt):
        sim.run_to_end()
    assert 0 < sim.tick < scene.total_ticks
    sim.step(3)  # still usable
    scene.set("repeats", 2)
    interrupt_after(0.5)
    with pytest.raises(KeyboardInterrupt):
        deposit.run(scene, out=tmp_path / "cut", progress=False)
    stopped = [p for p in tmp_path.iterdir() if p.name.startswith(".cut.partial-")]
    assert len(stopped) == 1 and (stopped[0] / "checkpoint").is_dir()
    summary = deposit.run(scene, out=tmp_path / "cut", resume=True, progress=False)
    assert summary["performance"]["resumed"] is True
    assert (tmp_path / "cut" / "summary.json").is_file()


def resident_mb():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 1e6


def test_memory_stays_flat_over_a_thousand_simulations():
    scene = deposit.default_scene()
    scene.set("particles.count", 200)
    for _ in range(100):
        deposit.Simulation(scene).step(2)
    before = resident_mb()
    for _ in range(1000):
        deposit.Simulation(scene).step(2)
    grown = resident_mb() - before
    assert grown < 20, f"the resident set grew by {grown:.1f} MB over 1000 simulations"


def test_scene_sets_the_lab_forms_as_the_cli_does():
    # MODEL.md "The scene's lab forms": Scene.set takes the words and
    # resolves them again after each change, as --set does.
    scene = deposit.load_scene(ROOT / "scenes" / "lab" / "water-1ul-30deg.ron")
    assert scene.particle_count == 1909859
    def drying_time():
        return float(repr(scene).split("t_max s ")[1].split()[0])

    dry = drying_time()
    assert abs(dry - 522.6) < 0.1
    scene.set("materials.relative_humidity", 0.7)
    # Half the dryness left: the drying time follows 1 / (1 - H).
    assert abs(drying_time() / dry - 0.6 / 0.3) < 1e-3
    scene.set("droplet.volume_ul", 0.5)
    assert scene.particle_count == 954930
    # An explicit step must divide the drying time the forms give.
    with pytest.raises(ValueError, match="whole ticks"):
        scene.set("time_step_s", 1e-3)
    scene.set("time_step_s", "Auto")
    with pytest.raises(ValueError, match="time_step_s"):
        scene.set("time_step_s", "Automatic")


def test_resume_of_a_finished_run_returns_its_summary_as_the_cli_exits_0(tmp_path):
    # Regression: deposit.run(..., resume=True) on a target holding this
    # scene's finished run raised RuntimeError ("nothing to do"), where
    # `deposit run --resume` and `deposit resume` exit 0: a notebook cell or
    # a job script run again after success must not fail.
    out = tmp_path / "done"
    first = deposit.run(quick_scene(), out=out, progress=False)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    again = deposit.run(quick_scene(), out=out, resume=True, progress=False)
    assert again == first
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before, "the finished run was touched"
    flags = ["--repeats", "1", "--set", "droplet.drying_time_s=0.05"]
    for args in [["run", "--out", str(out), "--resume", *flags], ["resume", str(out)]]:
        result = cli(*args)
        assert result.returncode == 0 and "nothing to do" in result.stderr, (args, result.stderr)
    # Without resume=True the folder is still refused, as by the CLI.
    with pytest.raises(Exception, match="--force|force"):
        deposit.run(quick_scene(), out=out, progress=False)


def test_scene_sets_the_thermal_marangoni_form():
    # MODEL.md "Thermal Marangoni": vertical.marangoni takes the section's
    # value as --set does, and is exclusive with marangoni_number.
    scene = deposit.load_scene(ROOT / "scenes" / "examples" / "adc-1s-marangoni.ron")
    with pytest.raises(ValueError, match="one of the two"):
        scene.set("vertical.marangoni", "Thermal(strength: 0.05)")
    scene.set("vertical.marangoni_number", 0.0)
    scene.set("vertical.marangoni", "Thermal(strength: 0.05)")
    text = scene.to_ron()
    assert "marangoni: Thermal(" in text and "strength: 0.05" in text, text
    assert "latent_heat_j_per_kg: 2440000.0" in text, text
    scene.set("vertical.marangoni.Thermal.liquid_conductivity_w_per_m_k", 150.0)
    assert "liquid_conductivity_w_per_m_k: 150.0" in scene.to_ron()
    with pytest.raises(ValueError, match="vertical.marangoni.strength"):
        scene.set("vertical.marangoni.Thermal.strength", -1.0)
    scene.set("vertical.marangoni", "None")
    assert "Thermal" not in scene.to_ron()


def test_scene_turns_passing_over_on():
    # MODEL.md "Passing over": a field of the vertical section, off by default.
    scene = deposit.load_scene(ROOT / "scenes" / "examples" / "adc-1s-marangoni.ron")
    assert "passing_over" not in scene.to_ron(), "off, it is left out"
    scene.set("vertical.passing_over", True)
    assert "passing_over: true" in scene.to_ron()
    with pytest.raises(ValueError, match="passing_over"):
        scene.set("vertical.passing_over", 3.0)
