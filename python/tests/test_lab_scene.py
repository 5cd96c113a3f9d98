"""Python's Scene setting the lab forms (MODEL.md "The scene's lab forms")
as a user would, word by word with ``Scene.set``, each derived number
checked against ``deposit check`` of the same scene written as a file with
the same words: the water's properties ``FromTemperature``, the drying time
``FromMaterials``, a drop given by its volume, a count from a volume
fraction, ``StokesEinstein``'s D and the ``Auto`` time step.
"""

import os
import pathlib
import re
import subprocess

import deposit

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = os.environ.get("DEPOSIT_BIN", str(ROOT / "target" / "release" / "deposit"))


def checked(path):
    """The derived inputs `deposit check` prints for the scene file `path`,
    at the precision it prints them (full for t_max, D, dt and R)."""
    result = subprocess.run([BIN, "check", str(path)], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    text = result.stdout

    def number(pattern):
        found = re.search(pattern, text)
        assert found, f"`deposit check` prints no {pattern!r}:\n{text}"
        return float(found.group(1))

    return {
        "contact_radius_um": number(r"R_f\(0\) .*\(R = (\S+) um"),
        "drying_time_s": number(r"drying time +t_max = (\S+) s from the materials \(FromMaterials\)"),
        "diffusivity_um2_per_s": number(r"diffusivity +D = (\S+) um\^2/s = k_B T / \(6 pi eta r_p\) \(StokesEinstein"),
        "time_step_s": number(r"time step +dt = (\S+) s \(Auto\)"),
        "ticks": number(r"\n  ticks +(\d+) = round\(t_max / dt\)"),
        "count": number(r"particle count +N_p = (\d+)"),
        "saturated_vapour_density_kg_m3": number(r"water properties +c_v = (\S+) kg/m\^3"),
        "vapour_diffusivity_m2_s": number(r"water properties .* D_v = (\S+) m\^2/s"),
        "viscosity_pa_s": number(r"water properties .* eta = (\S+) Pa s"),
    }


def resolved(scene):
    """The numbers the lab forms gave, from the scene as Python holds it."""
    text = scene.to_ron()

    def field(name):
        found = re.search(rf"\b{name}: ([^,\s)]+)", text)
        assert found, f"no {name} in {text}"
        return float(found.group(1))

    numbers = {name: field(name) for name in [
        "contact_radius_um", "drying_time_s", "diffusivity_um2_per_s", "time_step_s",
        "saturated_vapour_density_kg_m3", "vapour_diffusivity_m2_s", "viscosity_pa_s",
    ]}
    numbers["ticks"] = scene.total_ticks
    numbers["count"] = scene.particle_count
    return numbers


def assert_same(python, cli):
    for name, value in cli.items():
        # check prints the water's properties to 5 digits, the rest in full.
        digits = 1e-4 if name.endswith(("kg_m3", "m2_s", "pa_s")) else 0.0
        assert abs(python[name] - value) <= digits * abs(value), (name, python[name], value)


def lab_words_by_hand(scene):
    """What a user types to have the lab set the run: the water's
    properties at 35 C, the humidity, and every model input from them."""
    scene.set("materials.temperature_k", 308.15)
    scene.set("materials.relative_humidity", 0.6)
    for field in ["saturated_vapour_density_kg_m3", "vapour_diffusivity_m2_s", "viscosity_pa_s"]:
        scene.set(f"materials.{field}", "FromTemperature")
    # The step first: a drying time FromMaterials is no whole number of 1e-4 s.
    scene.set("time_step_s", "Auto")
    scene.set("droplet.drying_time_s", "FromMaterials")
    scene.set("diffusion.diffusivity_um2_per_s", "StokesEinstein")


MATERIALS_AT_35_C = """
    materials: (temperature_k: 308.15, relative_humidity: 0.6,
                saturated_vapour_density_kg_m3: FromTemperature,
                vapour_diffusivity_m2_s: FromTemperature, viscosity_pa_s: FromTemperature),
"""


def default_scene_with(droplet, particles):
    """scenes/default.ron as a user edits it: the lab's words in place of
    its numbers, `droplet` and `particles` its sections' new contents."""
    text = (ROOT / "scenes" / "default.ron").read_text()
    text = re.sub(r"droplet: \(.*?\n    \),", f"droplet: ({droplet}),", text, flags=re.S)
    text = re.sub(r"particles: \(.*?\n    \),", f"particles: ({particles}),", text, flags=re.S)
    text = re.sub(r"diffusivity_um2_per_s: [^,]+,", "diffusivity_um2_per_s: StokesEinstein,", text)
    text = re.sub(r"time_step_s: [^,]+,", "time_step_s: Auto,", text)
    return text.replace("Scene(", "Scene(" + MATERIALS_AT_35_C, 1)


def test_the_lab_words_set_from_python_give_the_numbers_check_prints(tmp_path):
    scene = deposit.default_scene()
    lab_words_by_hand(scene)
    file = tmp_path / "lab.ron"
    file.write_text(default_scene_with(
        "contact_radius_um: 30.0, contact_angle_deg: 10.0, drying_time_s: FromMaterials",
        "count: 1875, radius_um: 0.35",
    ))
    python, cli = resolved(scene), checked(file)
    assert_same(python, cli)
    # Hotter and drier than the scene's own 0.2 um^2/s and 1 s: the forms acted.
    assert python["diffusivity_um2_per_s"] > 0.8 and python["drying_time_s"] < 0.5
    assert deposit.load_scene(file).total_ticks == scene.total_ticks
    # The scene Python holds, written out, is the explicit scene check resolves.
    explicit = tmp_path / "explicit.ron"
    explicit.write_text(scene.to_ron())
    assert resolved(deposit.load_scene(explicit)) == python


def test_a_drop_given_by_volume_and_concentration_from_python_is_the_clis(tmp_path):
    scene = deposit.default_scene()
    lab_words_by_hand(scene)
    # A drop of 1e-4 uL at 20 deg (R about 71 um) with 0.35 um discs at 1% by
    # volume: whole sections, as `--set droplet=(...)` replaces one.
    droplet = "volume_ul: 1e-4, contact_angle_deg: 20.0, drying_time_s: FromMaterials"
    particles = "volume_fraction: 0.01, radius_um: 0.35"
    scene.set("droplet", f"({droplet})")
    scene.set("particles", f"({particles})")
    file = tmp_path / "volume.ron"
    file.write_text(default_scene_with(droplet, particles))
    python, cli = resolved(scene), checked(file)
    assert_same(python, cli)
    # N = phi V / v_p, V = 1e5 um^3, v_p = 4 pi 0.35^3 / 3 um^3.
    assert python["count"] == round(0.01 * 1e5 / (4 / 3 * 3.141592653589793 * 0.35**3))
    assert 60 < python["contact_radius_um"] < 80
    # A change after the forms resolves them again: half the volume, half the count.
    scene.set("droplet.volume_ul", 5e-5)
    assert abs(scene.particle_count / python["count"] - 0.5) < 1e-3
    assert resolved(scene)["drying_time_s"] < python["drying_time_s"]
