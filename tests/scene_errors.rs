//! Bad scenes give a clear error naming the file, the field, the line and what
//! would be valid; the binary exits non-zero without a panic and writes nothing.

use std::process::Command;

use deposit::scene::parse_scene;

const GOOD: &str = r#"Scene(
    name: "t",
    droplet: (
        contact_radius_um: 60.0,
        contact_angle_deg: 10.0,
        drying_time_s: 1.0,
    ),
    particles: (count: 100, radius_um: 0.35),
    effects: (diffusion: true, advection: true, capillary_attraction: true),
    diffusion: (diffusivity_um2_per_s: 0.2),
    capillary: (reach_um: 7.0),
    time_step_s: 1e-4,
    seed: 1,
    outputs: (profile_times: [0.5, 1.0], profile_bins: 20),
)"#;

/// Replaces `from` by `to` in the good scene and returns the error text.
fn error_for(from: &str, to: &str) -> String {
    assert!(GOOD.contains(from), "test typo: {from}");
    let text = GOOD.replacen(from, to, 1);
    match parse_scene(&text, "bad.ron") {
        Ok(_) => panic!("scene with `{to}` was accepted"),
        Err(e) => e.to_string(),
    }
}

fn assert_mentions(error: &str, parts: &[&str]) {
    for part in parts {
        assert!(
            error.contains(part),
            "error {error:?} does not mention {part:?}"
        );
    }
}

#[test]
fn the_good_scene_is_accepted() {
    parse_scene(GOOD, "good.ron").unwrap();
}

#[test]
fn malformed_ron_names_line_and_column() {
    let e = error_for("seed: 1,", "seed: 1,,");
    assert_mentions(&e, &["bad.ron:13:"]);
}

#[test]
fn unknown_field_lists_the_valid_ones() {
    let e = error_for("seed: 1,", "seed: 1, colour: 3,");
    assert_mentions(
        &e,
        &["bad.ron:13:", "unknown field `colour`", "time_step_s"],
    );
}

#[test]
fn missing_field_is_named() {
    let e = error_for("        drying_time_s: 1.0,\n", "");
    assert_mentions(&e, &["bad.ron:", "drying_time_s"]);
}

#[test]
fn impossible_values_name_field_line_and_valid_range() {
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "contact_radius_um: 60.0",
            "contact_radius_um: -1.0",
            &["droplet.contact_radius_um", ":4:", "positive"],
        ),
        (
            "contact_angle_deg: 10.0",
            "contact_angle_deg: 95.0",
            &["droplet.contact_angle_deg", ":5:", "between 0 and 90"],
        ),
        (
            "contact_angle_deg: 10.0",
            "contact_angle_deg: 0.0",
            &["droplet.contact_angle_deg", "between 0 and 90"],
        ),
        (
            "drying_time_s: 1.0",
            "drying_time_s: 0.0",
            &["droplet.drying_time_s", ":6:", "positive"],
        ),
        (
            "count: 100",
            "count: 0",
            &["particles.count", ":8:", "at least 1"],
        ),
        (
            "radius_um: 0.35",
            "radius_um: -0.35",
            &["particles.radius_um", "positive"],
        ),
        (
            "radius_um: 0.35",
            "radius_um: 3.0",
            &["particles.radius_um", "too thin", "R_f(0)", "not real"],
        ),
        (
            // R_f(0) real (2.03 um) but below 2 r_p = 5.23 um.
            "radius_um: 0.35",
            "radius_um: 2.615",
            &[
                "particles.radius_um",
                "too thin",
                "is 2.029",
                "below 2 r_p = 5.23",
            ],
        ),
        (
            "time_step_s: 1e-4",
            "time_step_s: 1.0",
            &["time_step_s", ":12:", "shorter than"],
        ),
        (
            "time_step_s: 1e-4",
            "time_step_s: 0.0",
            &["time_step_s", "positive"],
        ),
        (
            "profile_times: [0.5, 1.0]",
            "profile_times: [0.5, 1.5]",
            &["outputs.profile_times", ":14:", "[0, 1]"],
        ),
        (
            "profile_bins: 20",
            "profile_bins: 0",
            &["outputs.profile_bins", ":14:", "from 1 to 100000"],
        ),
        (
            "reach_um: 7.0",
            "reach_um: 0.5",
            &["capillary.reach_um", ":11:", "2 r_p"],
        ),
        (
            // Found by the fuzzing test: the ring walk overflowed.
            "reach_um: 7.0",
            "reach_um: 1e308",
            &["capillary.reach_um", ":11:", "diameter 2 R = 120 um"],
        ),
        (
            "diffusivity_um2_per_s: 0.2",
            "diffusivity_um2_per_s: -0.2",
            &["diffusion.diffusivity_um2_per_s", ":10:"],
        ),
        (
            "    capillary: (reach_um: 7.0),\n",
            "",
            &[
                "effects.capillary_attraction",
                ":9:",
                "capillary: (reach_um",
            ],
        ),
    ];
    for (from, to, parts) in cases {
        let e = error_for(from, to);
        assert!(e.starts_with("bad.ron"), "{e}");
        assert_mentions(&e, parts);
    }
}

#[test]
fn bad_flux_tables_name_the_point_and_what_is_valid() {
    let at = "drying_time_s: 1.0,";
    let cases: &[(&str, &[&str])] = &[
        ("[]", &["0 points", "2 to 10000"]),
        ("[(0.0, 1.0)]", &["1 points", "2 to 10000"]),
        (
            "[(0.0, 1.0), (1.5, 1.0)]",
            &["flux point 2", "rt 1.5", "[0, 1]"],
        ),
        (
            "[(0.0, 1.0), (0.6, 1.0), (0.5, 1.0)]",
            &["flux point 3", "strictly increasing", "0.6"],
        ),
        (
            "[(0.0, 1.0), (0.5, 1.0), (0.5, 2.0)]",
            &["flux point 3", "strictly increasing"],
        ),
        (
            "[(0.0, 1.0), (1.0, 0.0)]",
            &["flux point 2", "positive and finite"],
        ),
        (
            "[(0.0, -1.0), (1.0, 1.0)]",
            &["flux point 1", "positive and finite"],
        ),
    ];
    for (table, parts) in cases {
        let e = error_for(at, &format!("{at} evaporation: Profile(flux: {table}),"));
        assert!(e.starts_with("bad.ron:6:"), "{e}");
        assert_mentions(&e, &["droplet.evaporation"]);
        assert_mentions(&e, parts);
    }
    // Regression: unknown fields inside Profile(...) were taken silently.
    for extra in [
        "flux: [(0.0, 1.0), (1.0, 2.0)], scale: 2.0",
        "flx: [(0.0, 1.0), (1.0, 2.0)]",
    ] {
        let e = error_for(at, &format!("{at} evaporation: Profile({extra}),"));
        assert_mentions(&e, &["bad.ron:6:", "droplet.evaporation"]);
        assert!(e.contains("scale") || e.contains("flx"), "{e}");
    }
    let e = error_for(at, &format!("{at} evaporation: Masked,"));
    assert_mentions(&e, &["bad.ron:6:", "Profile(flux: [(rt, relative_flux)"]);
}

#[test]
fn bad_contact_lines_name_the_field_line_and_what_is_valid() {
    let at = "        drying_time_s: 1.0,";
    for (line, field, valid) in [
        (
            "StickSlide(receding_angle_deg: 12.0)",
            "droplet.contact_line.receding_angle_deg",
            "strictly between 0 and the initial contact_angle_deg (10)",
        ),
        (
            "StickJump(receding_angle_deg: 0.0)",
            "droplet.contact_line.receding_angle_deg",
            "strictly between 0",
        ),
        (
            "StickJump(receding_angle_deg: NaN)",
            "droplet.contact_line.receding_angle_deg",
            "strictly between 0",
        ),
    ] {
        let e = error_for(at, &format!("{at} contact_line: {line},"));
        assert_mentions(&e, &["bad.ron:6:", field, valid]);
    }
    let profile = format!(
        "{at} evaporation: Profile(flux: [(0.0, 1.0), (1.0, 2.0)]), contact_line: ConstantAngle,"
    );
    let e = error_for(at, &profile);
    assert_mentions(
        &e,
        &[
            "droplet.contact_line",
            "tabulated flux",
            "Deegan or Uniform",
        ],
    );
    let e = error_for(at, &format!("{at} contact_line: Receding,"));
    assert_mentions(&e, &["Pinned", "ConstantAngle", "StickSlide", "StickJump"]);
}

#[test]
fn too_many_particles_says_how_many_fit() {
    let text = GOOD.replacen("count: 100", "count: 40000", 1);
    let e = parse_scene(&text, "crowded.ron").unwrap_err().to_string();
    assert!(e.starts_with("crowded.ron"), "{e}");
    assert_mentions(
        &e,
        &[
            "particles.count",
            "is 40000",
            "at most about",
            "lower particles.count",
        ],
    );
}

#[test]
fn binary_exits_nonzero_with_one_paragraph_and_writes_nothing() {
    let dir = std::env::temp_dir().join(format!("deposit-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("bad.ron");
    std::fs::write(
        &scene,
        GOOD.replacen("contact_angle_deg: 10.0", "contact_angle_deg: 95.0", 1),
    )
    .unwrap();
    let out_dir = dir.join("out");
    for args in [
        vec!["check", scene.to_str().unwrap()],
        vec![
            "run",
            scene.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
        ],
    ] {
        let output = Command::new(env!("CARGO_BIN_EXE_deposit"))
            .args(&args)
            .output()
            .unwrap();
        assert!(!output.status.success());
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(stderr.starts_with("error: "), "{stderr}");
        assert!(
            stderr.contains("bad.ron:5:") && stderr.contains("contact_angle_deg"),
            "{stderr}"
        );
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
    assert!(!out_dir.exists(), "a failed run left an output folder");
    // A missing file is an error too, not a panic.
    let output = Command::new(env!("CARGO_BIN_EXE_deposit"))
        .args(["check", "/nonexistent/x.ron"])
        .output()
        .unwrap();
    assert!(!output.status.success());
    assert!(String::from_utf8_lossy(&output.stderr).contains("cannot read the scene file"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_occupied_output_folder_is_not_overwritten_without_force() {
    let dir = std::env::temp_dir().join(format!("deposit-occupied-{}", std::process::id()));
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let scene = dir.join("tiny.ron");
    let tiny = GOOD
        .replacen("contact_radius_um: 60.0", "contact_radius_um: 12.0", 1)
        .replacen("drying_time_s: 1.0", "drying_time_s: 0.05", 1)
        .replacen("count: 100", "count: 20", 1);
    std::fs::write(&scene, tiny).unwrap();
    let run = |force: bool| {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_deposit"));
        cmd.args([
            "run",
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        if force {
            cmd.arg("--force");
        }
        cmd.output().unwrap()
    };
    let refused = run(false);
    assert!(!refused.status.success());
    assert!(String::from_utf8_lossy(&refused.stderr).contains("--force"));
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
    // --force replaces only an earlier run folder of deposit, and this is not one.
    let forced = run(true);
    assert!(!forced.status.success());
    assert!(String::from_utf8_lossy(&forced.stderr).contains("not an earlier run folder"));
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
    std::fs::remove_dir_all(&out).unwrap();
    assert!(run(false).status.success(), "a fresh folder is written");
    let forced = run(true);
    assert!(
        forced.status.success(),
        "{}",
        String::from_utf8_lossy(&forced.stderr)
    );
    assert!(out.join("summary.json").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_species_are_refused_by_field_line_and_species() {
    let species = |list: &str| format!("particles: (species: [{list}]),");
    let one = "particles: (count: 100, radius_um: 0.35),";
    let small = r#"(name: "small", count: 60, radius_um: 0.25)"#;
    let cases: Vec<(String, Vec<&str>)> = vec![
        (species(""), vec!["particles.species", ":8:", "from 1 to 8 species"]),
        (
            species(&format!(r#"{small}, (name: "large", count: 30, radius_um: 0.0)"#)),
            vec!["particles.species", "species 2 (\"large\")", "radius_um is 0", "positive"],
        ),
        (
            species(&format!(r#"{small}, (name: "large", count: 30, radius_um: -0.5)"#)),
            vec!["species 2", "radius_um is -0.5"],
        ),
        (
            species(&format!(r#"{small}, (name: "large", count: 0, radius_um: 0.5)"#)),
            vec!["species 2", "count is 0"],
        ),
        (
            species(&format!(r#"{small}, (name: "small", count: 30, radius_um: 0.5)"#)),
            vec!["species 2", "used twice"],
        ),
        (
            species(&format!(r#"{small}, (name: "big one", count: 30, radius_um: 0.5)"#)),
            vec!["species 2", "letters, digits"],
        ),
        (
            species(&format!(
                r#"{small}, (name: "large", count: 30, radius_um: 0.5, diffusivity_um2_per_s: -1.0)"#
            )),
            vec!["species 2", "diffusivity_um2_per_s is -1", "Stokes-Einstein"],
        ),
        (
            species(&format!(r#"{small}, (name: "huge", count: 30, radius_um: 3.0)"#)),
            vec!["particles.species", "more than 10 times"],
        ),
        // Regression: a species' own diffusivity was unbounded (1e300 ran
        // with steps of 1e148 um; 1e308 panicked).
        (
            species(&format!(
                r#"{small}, (name: "large", count: 30, radius_um: 0.5, diffusivity_um2_per_s: 1e300)"#
            )),
            // Regression: it named the species by a 0-based index ("species 1
            // (large)" for the second), unlike every other species message.
            vec!["particles.species", "species 2 (\"large\")", "longer than the droplet's radius"],
        ),
        // Regression: one listed species steps by its own diffusivity, which
        // went unchecked (1e300 ran with steps of 1e148 um).
        (
            species(r#"(name: "alone", count: 30, radius_um: 0.5, diffusivity_um2_per_s: 1e300)"#),
            vec!["particles.species", "species 1 (\"alone\")", "longer than the droplet's radius"],
        ),
        // Regression: a species named `all` collided with profile.csv's rows.
        (
            species(&format!(r#"{small}, (name: "all", count: 30, radius_um: 0.5)"#)),
            vec!["species 2", "taken by the outputs"],
        ),
        (
            species(
                r#"(name: "a", count: 60, radius_um: 0.35), (name: "thick", count: 30, radius_um: 3.0)"#,
            ),
            vec!["particles.species", "too thin", "not real"],
        ),
        (
            r#"particles: (count: 100, radius_um: 0.35, species: [(name: "a", count: 1, radius_um: 0.3)]),"#
                .into(),
            vec!["particles", "both"],
        ),
        ("particles: (),".into(), vec!["particles", "neither"]),
    ];
    for (to, parts) in &cases {
        let e = error_for(one, to);
        assert_mentions(&e, parts);
        assert!(e.contains("bad.ron"), "{e}");
    }
    // A good mixture is accepted, and a list of one runs as one size.
    let good = GOOD.replacen(
        one,
        &species(&format!(
            r#"{small}, (name: "large", count: 30, radius_um: 0.5)"#
        )),
        1,
    );
    let scene = parse_scene(&good, "good.ron").unwrap();
    assert!(scene.particles.several());
    assert_eq!(scene.particles.total_count(), 90);
    let single = GOOD.replacen(one, &species(small), 1);
    assert!(!parse_scene(&single, "one.ron").unwrap().particles.several());
}

/// Whether `text` holds a run of 20 or more digits (a number printed in
/// full instead of in exponent form).
fn has_long_number(text: &str) -> bool {
    let mut run = 0;
    for c in text.chars() {
        run = if c.is_ascii_digit() { run + 1 } else { 0 };
        if run >= 20 {
            return true;
        }
    }
    false
}

#[test]
fn the_first_field_out_of_range_is_named() {
    // Regression: a radius of 1e-300 um blamed the diffusivity (its step
    // was longer than the drop), t_max = 1e308 s blamed time_step_s
    // ("gives inf ticks"), and so did t_max = 1e-300 s ("not shorter than").
    let e = error_for("contact_radius_um: 60.0", "contact_radius_um: 1e-300");
    assert_mentions(
        &e,
        &[
            "field `droplet.contact_radius_um`",
            ":4:",
            "1e-300",
            "at least",
        ],
    );
    let e = error_for("drying_time_s: 1.0", "drying_time_s: 1e308");
    assert_mentions(
        &e,
        &["field `droplet.drying_time_s`", ":6:", "1e308", "1e9 s"],
    );
    let e = error_for("drying_time_s: 1.0", "drying_time_s: 1e-300");
    assert_mentions(
        &e,
        &["field `droplet.drying_time_s`", ":6:", "1e-300", "1e-9 s"],
    );
    // A combination stays the combination's: too many ticks is the step's.
    let e = error_for("time_step_s: 1e-4", "time_step_s: 1e-300");
    assert_mentions(&e, &["field `time_step_s`", "1e-300", "at most 1e12"]);
}

#[test]
fn extreme_numbers_read_in_exponent_form_in_every_message() {
    // Regression: 1e300 and 1e-300 were printed with 300 digits.
    let cases = [
        ("drying_time_s: 1.0", "drying_time_s: 1e-300"),
        ("drying_time_s: 1.0", "drying_time_s: 1e308"),
        ("time_step_s: 1e-4", "time_step_s: 1e300"),
        ("time_step_s: 1e-4", "time_step_s: 1e-300"),
        ("capillary: (reach_um: 7.0)", "capillary: (reach_um: 1e300)"),
        (
            "capillary: (reach_um: 7.0)",
            "capillary: (reach_um: 1e-300)",
        ),
        ("profile_times: [0.5, 1.0]", "profile_times: [0.5, 1e300]"),
        ("contact_radius_um: 60.0", "contact_radius_um: 1e-300"),
        ("radius_um: 0.35", "radius_um: 1e300"),
    ];
    for (from, to) in cases {
        let e = error_for(from, to);
        assert!(!has_long_number(&e), "{to}: {e}");
        assert!(
            e.contains("e300") || e.contains("e-300") || e.contains("e308"),
            "{to}: {e}"
        );
    }
    // And `check`'s report of a valid scene with extreme materials.
    for set in [
        "materials.viscosity_pa_s=1e-300",
        "materials.temperature_k=1e300",
        "materials.vapour_diffusivity_m2_s=1e300",
        "diffusion.diffusivity_um2_per_s=1e-300",
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_deposit"))
            .args(["check", "--set", set])
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout).to_string()
            + &String::from_utf8_lossy(&out.stderr);
        assert!(!has_long_number(&text), "--set {set}:\n{text}");
        assert!(text.contains("Stokes-Einstein"), "--set {set}:\n{text}");
    }
}

#[test]
fn the_thermal_marangoni_form_loads_with_waters_defaults_and_writes_back() {
    use deposit::model::lubrication::MarangoniStress;
    use deposit::scene::{MarangoniSource, to_ron};
    let at = "    time_step_s: 1e-4,";
    let thermal = GOOD.replacen(
        at,
        &format!("    vertical: (marangoni: Thermal()),\n{at}"),
        1,
    );
    let loaded = parse_scene(&thermal, "thermal.ron").unwrap();
    let v = loaded.scene().vertical.unwrap();
    assert_eq!(
        v.marangoni,
        Some(MarangoniSource::Thermal {
            strength: 0.01,
            surface_tension_slope_n_per_m_k: -1.51e-4,
            latent_heat_j_per_kg: 2.44e6,
            liquid_conductivity_w_per_m_k: 0.598,
        })
    );
    // S gamma_T L_v rho theta0 / (16 k_l mu t_max), 1/(s um rad).
    let theta0 = 10f64.to_radians();
    let per_angle = 0.01 * -1.51e-4 * 2.44e6 * 998.0 * theta0 / (16.0 * 0.598 * 1e-3) * 1e-6;
    match loaded
        .derived()
        .vertical
        .unwrap()
        .stress_over_viscosity_radius
    {
        MarangoniStress::ThermalDeegan { per_angle: got } => {
            assert!(
                (got - per_angle).abs() <= 1e-12 * per_angle.abs(),
                "{got} vs {per_angle}"
            )
        }
        other => panic!("{other:?}"),
    }
    let text = to_ron(loaded.scene());
    assert!(text.contains("marangoni: Thermal("), "{text}");
    assert_eq!(
        parse_scene(&text, "again.ron").unwrap().scene(),
        loaded.scene()
    );
    // The uniform flux gives the quadratic surface tension.
    let uniform = thermal.replacen(
        "drying_time_s: 1.0,",
        "drying_time_s: 1.0, evaporation: Uniform,",
        1,
    );
    let loaded = parse_scene(&uniform, "uniform.ron").unwrap();
    assert!(matches!(
        loaded
            .derived()
            .vertical
            .unwrap()
            .stress_over_viscosity_radius,
        MarangoniStress::ThermalUniform { .. }
    ));
    // A given number's scene writes no `marangoni` and keeps its stress.
    let given = GOOD.replacen(
        at,
        &format!("    vertical: (marangoni_number: 3.0),\n{at}"),
        1,
    );
    let loaded = parse_scene(&given, "given.ron").unwrap();
    assert!(!to_ron(loaded.scene()).contains("marangoni:"));
    assert!(matches!(
        loaded.derived().vertical.unwrap().stress_over_viscosity_radius,
        MarangoniStress::Uniform(c) if c == -2.0 * 3.0 / (theta0 * 1.0 * 60.0)
    ));
}

#[test]
fn bad_thermal_marangoni_names_the_field_and_what_is_valid() {
    let at = "    time_step_s: 1e-4,";
    let with = |vertical: &str| format!("    vertical: {vertical},\n{at}");
    for (vertical, parts) in [
        (
            "(marangoni: Thermal(strength: -1.0))",
            &["vertical.marangoni.strength", "between 0 and 1e3"][..],
        ),
        (
            "(marangoni: Thermal(latent_heat_j_per_kg: 0.0))",
            &["vertical.marangoni.latent_heat_j_per_kg", "(0, 1e8]"],
        ),
        (
            "(marangoni: Thermal(liquid_conductivity_w_per_m_k: NaN))",
            &[
                "vertical.marangoni.liquid_conductivity_w_per_m_k",
                "(0, 1e3]",
            ],
        ),
        (
            "(marangoni: Thermal(surface_tension_slope_n_per_m_k: 1.0))",
            &[
                "vertical.marangoni.surface_tension_slope_n_per_m_k",
                "-1e-2",
            ],
        ),
        (
            "(marangoni_number: 5.0, marangoni: Thermal())",
            &[
                "vertical.marangoni",
                "marangoni_number: 5",
                "one of the two",
            ],
        ),
        (
            "(marangoni: Thermal(strength: 1e3, latent_heat_j_per_kg: 1e8, liquid_conductivity_w_per_m_k: 1e-2))",
            &["vertical.marangoni", "equivalent Marangoni number"],
        ),
        (
            "(marangoni: Thermal(strenght: 1.0))",
            &["strenght", "strength"],
        ),
    ] {
        let e = error_for(at, &with(vertical));
        assert_mentions(&e, parts);
    }
    let drop = "        drying_time_s: 1.0,";
    for (line, part) in [
        ("contact_line: ConstantAngle,", "the pinned contact line"),
        ("evaporation: DeeganExact,", "Deegan or Uniform"),
    ] {
        let text = GOOD.replacen(drop, &format!("{drop} {line}"), 1).replacen(
            at,
            &with("(marangoni: Thermal())"),
            1,
        );
        let e = parse_scene(&text, "bad.ron").unwrap_err().to_string();
        assert_mentions(&e, &["bad.ron:", "vertical.marangoni", part]);
    }
}

#[test]
fn adsorption_with_the_vertical_and_without_diffusion_is_refused_by_field_and_line() {
    // MODEL.md "On contact, with the vertical": the substrate layer is one
    // vertical diffusion step, so there is none without diffusion.
    let from = "    time_step_s: 1e-4,";
    let sections = "    vertical: (),\n    adsorption: (rate_per_s: 3.0),\n";
    let no_diffusion = GOOD
        .replacen(from, &format!("{sections}{from}"), 1)
        .replacen("diffusion: true,", "diffusion: false,", 1);
    let error = parse_scene(&no_diffusion, "bad.ron")
        .unwrap_err()
        .to_string();
    assert_mentions(
        &error,
        &["bad.ron:13:", "field `adsorption`", "effects.diffusion"],
    );
    // With diffusion the same sections load, and without the vertical so
    // does adsorption alone.
    let with_diffusion = GOOD.replacen(from, &format!("{sections}{from}"), 1);
    assert!(parse_scene(&with_diffusion, "good.ron").is_ok());
    let flat = no_diffusion.replacen("    vertical: (),\n", "", 1);
    assert!(parse_scene(&flat, "good.ron").is_ok());
}
