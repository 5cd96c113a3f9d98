//! Tests of the scene's lab forms (`lab_forms/`).
use super::*;
use crate::model::lab;
use crate::scene::{apply_overrides, parse_scene};

/// The paper's drop in water at 25 C, with `droplet`, `particles`,
/// `diffusivity` and `dt` as written.
fn lab_scene(droplet: &str, particles: &str, diffusivity: &str, dt: &str) -> String {
    format!(
        "Scene(\n  name: \"lab\",\n  droplet: ({droplet}),\n  particles: ({particles}),\n  \
         effects: (diffusion: true, advection: true, capillary_attraction: true),\n  \
         diffusion: (diffusivity_um2_per_s: {diffusivity}),\n  capillary: (reach_um: 7.0),\n  \
         time_step_s: {dt},\n  seed: 1,\n  materials: (liquid_density_kg_m3: 997.0, viscosity_pa_s: 0.890e-3, \
         temperature_k: 298.15, vapour_diffusivity_m2_s: 2.505e-5, saturated_vapour_density_kg_m3: 0.02303, \
         relative_humidity: 0.7906),\n)"
    )
}

fn ca_drop() -> String {
    "contact_radius_um: 60.0, contact_angle_deg: 10.0, drying_time_s: FromMaterials, contact_line: ConstantAngle".into()
}

const PAPER_DROP: &str = "contact_radius_um: 60.0, contact_angle_deg: 10.0, drying_time_s: 1.0";
const PAPER_PARTICLES: &str = "count: 9000, radius_um: 0.35";

fn error(text: &str) -> String {
    parse_scene(text, "lab.ron").unwrap_err().to_string()
}

#[test]
fn an_explicit_scene_is_not_touched() {
    let text = lab_scene(PAPER_DROP, PAPER_PARTICLES, "0.2", "1e-4");
    let loaded = parse_scene(&text, "lab.ron").unwrap();
    assert!(loaded.lab().is_explicit());
    let s = loaded.scene();
    assert_eq!(
        (
            s.droplet.contact_radius_um,
            s.droplet.drying_time_s,
            s.time_step_s
        ),
        (60.0, 1.0, 1e-4)
    );
    assert_eq!(s.diffusion.unwrap().diffusivity_um2_per_s, 0.2);
    // Every shipped scene without a form loads to the scene its text
    // writes back, with no form recorded.
    for (path, loaded) in crate::scene::load::scenes_under(std::path::Path::new("scenes")) {
        let loaded = loaded.unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let text = std::fs::read_to_string(&path).unwrap();
        let forms = [
            "FromMaterials",
            "StokesEinstein",
            "Auto",
            "volume_ul",
            "_fraction",
            "FromTemperature",
        ];
        if !forms.iter().any(|f| text.contains(f)) {
            assert!(loaded.lab().is_explicit(), "{}", path.display());
        }
    }
}

#[test]
fn the_drying_time_from_the_materials_is_hu_and_larsons() {
    // 25 C water at H = 0.7906 dries the paper's drop in 1.000 s.
    let drop = "contact_radius_um: 60.0, contact_angle_deg: 10.0, drying_time_s: FromMaterials";
    let loaded = parse_scene(&lab_scene(drop, PAPER_PARTICLES, "0.2", "Auto"), "lab.ron").unwrap();
    let t = loaded.scene().droplet.drying_time_s;
    assert!((t - 1.0).abs() < 1e-3, "{t}");
    assert!(loaded.lab().drying_time_from_materials);
    // A constant-angle drop takes longer (its rate falls with R).
    let ca = drop.to_string() + ", contact_line: ConstantAngle";
    let e = error(&lab_scene(&ca, PAPER_PARTICLES, "0.2", "Auto"));
    assert!(
        e.contains("time_step_s") && e.contains("pinned drop"),
        "{e}"
    );
    let ca = lab_scene(&ca, PAPER_PARTICLES, "0.2", "1e-4");
    let ca = parse_scene(
        &ca.replace("relative_humidity: 0.7906", "relative_humidity: 0.4"),
        "lab.ron",
    );
    let ca = match ca {
        Ok(ca) => ca,
        // 1e-4 s rarely divides the computed time: the error proposes a step.
        Err(e) => {
            let e = e.to_string();
            assert!(e.contains("whole ticks"), "{e}");
            let step = e.split("use ").nth(1).unwrap().split(' ').next().unwrap();
            let text = lab_scene(&ca_drop(), PAPER_PARTICLES, "0.2", step)
                .replace("relative_humidity: 0.7906", "relative_humidity: 0.4");
            parse_scene(&text, "lab.ron").unwrap()
        }
    };
    let pinned_at_04 = t * (1.0 - 0.7906) / 0.6;
    assert!(ca.scene().droplet.drying_time_s > 1.4 * pinned_at_04);
}

#[test]
fn a_drop_given_by_volume_has_its_caps_radius() {
    let drop = "volume_ul: 1.0, contact_angle_deg: 30.0, drying_time_s: 500.0";
    let text = lab_scene(drop, "count: 1000, radius_um: 0.5", "0.2", "1e-2");
    let loaded = parse_scene(&text, "lab.ron").unwrap();
    let r = loaded.scene().droplet.contact_radius_um;
    assert!((r - 1323.89).abs() < 0.01, "{r}");
    assert_eq!(loaded.lab().volume_ul, Some(1.0));
    // Written back, the scene is explicit and loads to the same one.
    let again = parse_scene(&crate::scene::to_ron(loaded.scene()), "again").unwrap();
    assert_eq!(again.scene(), loaded.scene());
    let both = lab_scene(
        "volume_ul: 1.0, contact_radius_um: 60.0, contact_angle_deg: 30.0, drying_time_s: 500.0",
        PAPER_PARTICLES,
        "0.2",
        "1e-2",
    );
    let e = error(&both);
    assert!(
        e.contains("lab.ron:3:") && e.contains("droplet.volume_ul") && e.contains("keep one"),
        "{e}"
    );
    let neither = lab_scene(
        "contact_angle_deg: 30.0, drying_time_s: 5.0",
        PAPER_PARTICLES,
        "0.2",
        "1e-2",
    );
    let e = error(&neither);
    assert!(
        e.contains("missing required field `contact_radius_um`") && e.contains("volume_ul"),
        "{e}"
    );
    let bad = lab_scene(
        "volume_ul: -1.0, contact_angle_deg: 30.0, drying_time_s: 5.0",
        PAPER_PARTICLES,
        "0.2",
        "1e-2",
    );
    let e = error(&bad);
    assert!(
        e.contains("droplet.volume_ul") && e.contains("is -1; must be a positive"),
        "{e}"
    );
}

#[test]
fn the_count_follows_the_concentration_and_must_fit() {
    // 1 uL at 30 deg with 1 um spheres at 0.1%: 1 909 859.
    let drop = "volume_ul: 1.0, contact_angle_deg: 30.0, drying_time_s: 500.0";
    let text = lab_scene(drop, "volume_fraction: 1e-3, radius_um: 0.5", "0.2", "1e-2");
    let loaded = parse_scene(&text, "lab.ron").unwrap();
    assert_eq!(loaded.scene().particles.count, 1_909_859);
    // The paper's drop (V = 5.0e-6 uL) at 30% by volume would need about
    // 84 000 discs of 0.35 um; about 16 000 fit.
    let e = error(&lab_scene(
        PAPER_DROP,
        "volume_fraction: 0.3, radius_um: 0.35",
        "0.2",
        "1e-4",
    ));
    assert!(
        e.contains("particles.volume_fraction")
            && e.contains("random sequential addition places at most about"),
        "{e}"
    );
    let e = error(&lab_scene(
        PAPER_DROP,
        "volume_fraction: 1e-9, radius_um: 0.35",
        "0.2",
        "1e-4",
    ));
    assert!(e.contains("at least 1 is needed"), "{e}");
    let e = error(&lab_scene(
        PAPER_DROP,
        "count: 5, volume_fraction: 1e-3, radius_um: 0.35",
        "0.2",
        "1e-4",
    ));
    assert!(e.contains("particles.count sets it too"), "{e}");
    // 0.1 wt% silica (2200 kg/m^3) in 997 kg/m^3 water is 0.0453 vol%.
    let text = lab_scene(drop, "mass_fraction: 1e-3, radius_um: 0.5", "0.2", "1e-2");
    let text = text.replace(
        "liquid_density_kg_m3: 997.0",
        "particle_density_kg_m3: 2200.0, liquid_density_kg_m3: 997.0",
    );
    let n = parse_scene(&text, "lab.ron")
        .unwrap()
        .scene()
        .particles
        .count as f64;
    assert!((n / 1_909_859.0 - 0.4535).abs() < 1e-3, "{n}");
}

#[test]
fn stokes_einstein_and_the_automatic_step() {
    let text = lab_scene(PAPER_DROP, PAPER_PARTICLES, "StokesEinstein", "Auto");
    let loaded = parse_scene(&text, "lab.ron").unwrap();
    let s = loaded.scene();
    let d = s.diffusion.unwrap().diffusivity_um2_per_s;
    assert!((d - 0.701).abs() < 0.001, "{d}");
    // Advection sets it (2.36e-4 s at 20 C's 1 s drop; the same drop
    // here); the step divides t_max into whole ticks under both limits.
    let limits = time_step_limits(s);
    let (diffusion, advection) = (limits.diffusion, limits.advection);
    assert_eq!(limits.marangoni, None);
    let dt = s.time_step_s;
    assert_eq!(loaded.lab().auto_time_step, Some(StepLimit::Advection));
    assert!(dt <= advection.unwrap() && dt <= diffusion.unwrap());
    let ticks = 1.0 / dt;
    assert!(
        (ticks - ticks.round()).abs() < 1e-6
            && dt > advection.unwrap() * (1.0 - 1.0 / ticks) - 1e-12
    );
    // Without advection the diffusion step sets it: (0.035)^2 / (2 D).
    let text = text.replace("advection: true", "advection: false");
    let loaded = parse_scene(&text, "lab.ron").unwrap();
    let want = 0.035f64.powi(2) / (2.0 * d);
    assert_eq!(loaded.lab().auto_time_step, Some(StepLimit::Diffusion));
    assert!(loaded.scene().time_step_s <= want && loaded.scene().time_step_s > 0.99 * want);
}

#[test]
fn a_word_out_of_place_is_named_with_its_line_and_the_valid_ones() {
    let e = error(&lab_scene(PAPER_DROP, PAPER_PARTICLES, "0.2", "Automatic"));
    assert!(
        e.contains("lab.ron:8:") && e.contains("time_step_s") && e.contains("or the word Auto"),
        "{e}"
    );
    let e = error(&lab_scene(PAPER_DROP, PAPER_PARTICLES, "Stokes", "1e-4"));
    assert!(
        e.contains("diffusivity_um2_per_s") && e.contains("StokesEinstein"),
        "{e}"
    );
    let moving = "contact_radius_um: 60.0, contact_angle_deg: 10.0, drying_time_s: 1.0, \
                  evaporation: DeeganExact, contact_line: ConstantAngle";
    let e = error(&lab_scene(moving, PAPER_PARTICLES, "0.2", "1e-4"));
    assert!(
        e.contains("droplet.contact_line") && e.contains("DeeganExact"),
        "{e}"
    );
    let humid = lab_scene(
        "contact_radius_um: 60.0, contact_angle_deg: 10.0, drying_time_s: FromMaterials",
        PAPER_PARTICLES,
        "0.2",
        "1e-4",
    )
    .replace("relative_humidity: 0.7906", "relative_humidity: 1.0");
    let e = error(&humid);
    assert!(
        e.contains("materials.relative_humidity") && e.contains("never dries"),
        "{e}"
    );
}

#[test]
fn set_resolves_the_forms_again() {
    let drop = "contact_radius_um: 60.0, contact_angle_deg: 10.0, drying_time_s: FromMaterials";
    let text = lab_scene(drop, PAPER_PARTICLES, "StokesEinstein", "Auto");
    let mut loaded = parse_scene(&text, "lab.ron").unwrap();
    let dry_air = loaded.scene().droplet.drying_time_s * (1.0 - 0.7906);
    apply_overrides(&mut loaded, &["materials.relative_humidity=0.9".into()]).unwrap();
    let t = loaded.scene().droplet.drying_time_s;
    assert!((t - dry_air / 0.1).abs() < 1e-9 * t, "{t}");
    assert!(loaded.lab().auto_time_step.is_some() && loaded.lab().stokes_einstein);
    // The temperature changes D; a number replaces a form.
    apply_overrides(&mut loaded, &["materials.temperature_k=310.0".into()]).unwrap();
    let d = loaded.scene().diffusion.unwrap().diffusivity_um2_per_s;
    assert!((d - lab::stokes_einstein_um2_per_s(310.0, 0.890e-3, 0.35)).abs() < 1e-12);
    apply_overrides(
        &mut loaded,
        &[
            "droplet.drying_time_s=3.0".into(),
            "time_step_s=1e-4".into(),
        ],
    )
    .unwrap();
    assert_eq!(
        (
            loaded.scene().droplet.drying_time_s,
            loaded.scene().time_step_s
        ),
        (3.0, 1e-4)
    );
    assert!(!loaded.lab().drying_time_from_materials && loaded.lab().auto_time_step.is_none());
    apply_overrides(&mut loaded, &["time_step_s=Auto".into()]).unwrap();
    assert!(loaded.lab().auto_time_step.is_some());
}

#[test]
fn a_changed_scene_resolves_its_lab_forms_again() {
    use crate::scene::{Effect, disable};
    let text = lab_scene(PAPER_DROP, PAPER_PARTICLES, "StokesEinstein", "Auto");
    let loaded = parse_scene(&text, "lab.ron").unwrap();
    assert_eq!(loaded.lab().auto_time_step, Some(StepLimit::Advection));
    // `--without advection`: the automatic step is the diffusion limit's,
    // bit for bit that of the scene written without advection, and so are
    // the ticks derived from it.
    let without = loaded.with(|s| disable(s, Effect::Advection)).unwrap();
    let written = parse_scene(
        &text.replace("advection: true", "advection: false"),
        "lab.ron",
    )
    .unwrap();
    assert_eq!(without.lab().auto_time_step, Some(StepLimit::Diffusion));
    assert_eq!(without.scene(), written.scene());
    assert_eq!(without.derived(), written.derived());
    assert_ne!(without.time_step_s, loaded.time_step_s);
    // A change that touches no form's inputs leaves every number as it was.
    let seeded = loaded.with(|s| s.seed = 7).unwrap();
    assert_eq!(seeded.time_step_s.to_bits(), loaded.time_step_s.to_bits());
    assert_eq!(*seeded.lab(), *loaded.lab());
    // A number set by hand replaces its form; the study's variant keeps
    // the numbers as they stand.
    let fixed = loaded.with(|s| s.time_step_s = 1e-4).unwrap();
    assert_eq!(
        (fixed.time_step_s, fixed.lab().auto_time_step),
        (1e-4, None)
    );
    let frozen = loaded
        .with_numbers(|s| disable(s, Effect::Advection))
        .unwrap();
    assert_eq!(frozen.time_step_s, loaded.time_step_s);
    assert!(frozen.lab().is_explicit());
}

#[test]
fn a_changed_angle_gives_the_drying_time_from_materials_again() {
    let drop = "contact_radius_um: 60.0, contact_angle_deg: 10.0, drying_time_s: FromMaterials";
    let text = lab_scene(drop, PAPER_PARTICLES, "0.2", "Auto");
    let loaded = parse_scene(&text, "lab.ron").unwrap();
    assert!(loaded.lab().drying_time_from_materials);
    let steeper = loaded.with(|s| s.droplet.contact_angle_deg = 20.0).unwrap();
    let written = parse_scene(
        &text.replace("contact_angle_deg: 10.0", "contact_angle_deg: 20.0"),
        "lab.ron",
    )
    .unwrap();
    assert_eq!(
        steeper.droplet.drying_time_s.to_bits(),
        written.droplet.drying_time_s.to_bits()
    );
    assert_ne!(steeper.droplet.drying_time_s, loaded.droplet.drying_time_s);
    assert_eq!(steeper.scene(), written.scene());
    assert_eq!(steeper.derived(), written.derived());
    // An error leaves the scene as it was and names the field.
    let e = loaded.with(|s| s.repeats = 0).unwrap_err().to_string();
    assert!(e.contains("repeats"), "{e}");
}

/// The lab scene with its water's vapour and viscosity `FromTemperature`
/// at `kelvin`.
fn water_from_temperature(kelvin: &str, diffusivity: &str) -> String {
    let drop = "contact_radius_um: 60.0, contact_angle_deg: 10.0, drying_time_s: FromMaterials";
    lab_scene(drop, PAPER_PARTICLES, diffusivity, "Auto")
        .replace(
            "viscosity_pa_s: 0.890e-3",
            "viscosity_pa_s: FromTemperature",
        )
        .replace("temperature_k: 298.15", &format!("temperature_k: {kelvin}"))
        .replace(
            "vapour_diffusivity_m2_s: 2.505e-5",
            "vapour_diffusivity_m2_s: FromTemperature",
        )
        .replace(
            "saturated_vapour_density_kg_m3: 0.02303",
            "saturated_vapour_density_kg_m3: FromTemperature",
        )
}

#[test]
fn the_water_from_its_temperature_is_the_tabulated_water() {
    let loaded = parse_scene(
        &water_from_temperature("298.15", "StokesEinstein"),
        "lab.ron",
    )
    .unwrap();
    let m = loaded.materials;
    let relative = |a: f64, b: f64| (a - b).abs() / b;
    // 25 C: saturated air holds 23.0 g/m^3; D_v = 0.251 cm^2/s (CRC's 0.242
    // at 20 C times the T^2.072 law, 0.5% of the table); the CRC's 0.8900
    // mPa s; and so Stokes-Einstein's 0.70 um^2/s for 0.35 um.
    assert!(
        relative(m.saturated_vapour_density_kg_m3, 0.0230) < 3e-3,
        "{m:?}"
    );
    assert!(relative(m.vapour_diffusivity_m2_s, 2.51e-5) < 5e-3, "{m:?}");
    assert!(relative(m.viscosity_pa_s, 0.8900e-3) < 1e-2, "{m:?}");
    let d = loaded.diffusion.unwrap().diffusivity_um2_per_s;
    assert!(relative(d, 0.70) < 1e-2, "{d}");
    let water = loaded.lab().from_temperature;
    assert!(water.vapour_density && water.vapour_diffusivity && water.viscosity);
    // The drying time uses the vapour the temperature gave: within 0.5% of
    // the explicit scene's 1 s (its vapour is the same laws' rounded).
    let t = loaded.droplet.drying_time_s;
    assert!(relative(t, 1.0) < 5e-3, "{t}");
    // The resolved scene is explicit: its numbers, written back, are the
    // same numbers with no form.
    let again = crate::scene::to_ron(&loaded);
    let reloaded = parse_scene(&again, "again.ron").unwrap();
    assert_eq!(reloaded.materials, m);
    assert!(!reloaded.lab().from_temperature.any());
}

#[test]
fn a_warmer_drop_dries_faster_and_its_particles_diffuse_faster() {
    let mut loaded = parse_scene(
        &water_from_temperature("288.15", "StokesEinstein"),
        "lab.ron",
    )
    .unwrap();
    let cold = (
        loaded.droplet.drying_time_s,
        loaded.diffusion.unwrap().diffusivity_um2_per_s,
    );
    apply_overrides(&mut loaded, &["materials.temperature_k=333.15".into()]).unwrap();
    let m = loaded.materials;
    // 60 C: Buck's 19.95 kPa (the steam table's 19.95), so c_v = 0.1298 kg/m^3.
    let cv = 19.946e3 * lab::WATER_MOLAR_MASS_KG_PER_MOL / (lab::GAS_CONSTANT_J_PER_MOL_K * 333.15);
    assert!(
        (m.saturated_vapour_density_kg_m3 / cv - 1.0).abs() < 1e-4,
        "{m:?}"
    );
    let hot = (
        loaded.droplet.drying_time_s,
        loaded.diffusion.unwrap().diffusivity_um2_per_s,
    );
    assert!(
        hot.0 < cold.0 / 5.0 && hot.1 > 2.0 * cold.1,
        "{cold:?} {hot:?}"
    );
    assert!(loaded.lab().from_temperature.any() && loaded.lab().auto_time_step.is_some());
}

#[test]
fn a_temperature_out_of_the_laws_range_is_refused_with_it() {
    let e = error(&water_from_temperature("400.0", "0.2"));
    assert!(
        e.contains("materials.temperature_k") && e.contains("273.15 to 373.15 K"),
        "{e}"
    );
    let wrong = water_from_temperature("298.15", "0.2").replace(
        "saturated_vapour_density_kg_m3: FromTemperature",
        "saturated_vapour_density_kg_m3: FromTemp",
    );
    let e = error(&wrong);
    assert!(
        e.contains("saturated_vapour_density_kg_m3") && e.contains("the word FromTemperature"),
        "{e}"
    );
}

/// The paper's drop of 300 particles with a `vertical` section, `dt` Auto.
fn vertical_scene(vertical: &str) -> String {
    lab_scene(PAPER_DROP, "count: 300, radius_um: 0.35", "0.2", "Auto").replace(
        "  time_step_s:",
        &format!("  vertical: ({vertical}),\n  time_step_s:"),
    )
}

#[test]
fn the_marangoni_surface_flow_limits_the_automatic_step() {
    use crate::scene::step_limits::fastest_surface_speed;
    let loaded = parse_scene(&vertical_scene("marangoni_number: 1000.0"), "lab.ron").unwrap();
    let s = loaded.scene();
    assert_eq!(loaded.lab().auto_time_step, Some(StepLimit::Marangoni));
    // dt_M = 0.5 r_p / max |u_r(h)| over the scan deposit check makes: the
    // surface speed there is 0.0962 Ma R / t_max at t = 0 (x = 1/sqrt 3),
    // less 3/2 of the mean flow (14.5 um/s) it runs against.
    let speed = fastest_surface_speed(s).unwrap().speed_um_per_s;
    assert!(
        (speed / (0.096_225 * 1000.0 * 60.0) - 1.0).abs() < 0.01,
        "{speed}"
    );
    let limits = time_step_limits(s);
    assert_eq!(limits.marangoni, Some(0.5 * 0.35 / speed));
    assert!(limits.marangoni < limits.advection && limits.marangoni < limits.diffusion);
    // The whole-ticks step keeps the surface step at 0.5 r_p, and 1 % more
    // would cross it.
    let dt = s.time_step_s;
    assert_eq!(dt, 1.0 / (1.0 / limits.marangoni.unwrap()).ceil());
    assert!(
        speed * dt <= 0.5 * 0.35 * (1.0 + 1e-12),
        "{}",
        speed * dt / 0.35
    );
    assert!(speed * 1.01 * dt > 0.5 * 0.35, "{}", speed * dt / 0.35);
    // The thermal form has the limit too (clean water's Ma_th = 6.1 is
    // slower than the flat flow at the line, which sets the step).
    let thermal = parse_scene(
        &vertical_scene("marangoni: Thermal(strength: 1.0)"),
        "lab.ron",
    )
    .unwrap();
    assert!(time_step_limits(thermal.scene()).marangoni.is_some());
    assert_eq!(thermal.lab().auto_time_step, Some(StepLimit::Advection));
}

#[test]
fn an_automatic_step_without_marangoni_is_the_flat_one() {
    // Ma = 0, no thermal form: no surface limit, the step of the scene
    // without the vertical, bit for bit (dt_A's whole ticks).
    let flat = lab_scene(PAPER_DROP, "count: 300, radius_um: 0.35", "0.2", "Auto");
    let flat = parse_scene(&flat, "lab.ron").unwrap();
    let still = parse_scene(&vertical_scene("marangoni_number: 0.0"), "lab.ron").unwrap();
    assert_eq!(time_step_limits(still.scene()).marangoni, None);
    assert_eq!(still.lab().auto_time_step, Some(StepLimit::Advection));
    assert_eq!(still.time_step_s.to_bits(), flat.time_step_s.to_bits());
    let advection = time_step_limits(flat.scene()).advection.unwrap();
    assert_eq!(flat.time_step_s, 1.0 / (1.0 / advection).ceil());
    // Without advection nothing moves along the surface: no limit either.
    let still = parse_scene(
        &vertical_scene("marangoni_number: 1000.0").replace("advection: true", "advection: false"),
        "lab.ron",
    )
    .unwrap();
    assert_eq!(still.lab().auto_time_step, Some(StepLimit::Diffusion));
}
