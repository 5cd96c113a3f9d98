//! A seeded fuzzing campaign against scene input: every committed scene,
//! mutated thousands of ways (extreme numbers, signs, deleted or repeated
//! text, swapped tokens), must either be refused with an error that names
//! the file, or be accepted with a pre-flight estimate that is finite; an
//! accepted scene small enough to build is built and stepped a few ticks.
//! Nothing may panic, and every case must finish quickly: the class of bugs
//! that let `check`-valid scenes panic, hang or exhaust memory stays closed
//! as fields are added.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::{Duration, Instant};

use deposit::run::preflight::Preflight;
use deposit::scene::parse_scene;
use deposit::sim::Simulation;
use rand::RngExt;
use rand_mt::Mt64;

/// Values that broke or nearly broke something once, and their neighbours.
const EXTREMES: &[&str] = &[
    "0",
    "-1",
    "0.0",
    "-0.0",
    "1e-300",
    "1e300",
    "1e308",
    "-1e308",
    "1e-320",
    "4294967296",
    "18446744073709551615",
    "2147483648",
    "1e9",
    "1e19",
    "1e30",
    "1e154",
    "0.5",
    "90.0",
    "89.9999",
    "1e-9",
    "3",
    "100000",
    "true",
    "None",
    "[]",
    "\"\"",
    "()",
    "Planar",
];

/// One random mutation of `text`.
fn mutate(text: &str, rng: &mut Mt64) -> String {
    let numbers: Vec<(usize, usize)> = number_spans(text);
    match rng.random_range(0..5) {
        // Replace a number by an extreme value.
        0 | 1 if !numbers.is_empty() => {
            let (a, b) = numbers[rng.random_range(0..numbers.len())];
            let value = EXTREMES[rng.random_range(0..EXTREMES.len())];
            format!("{}{value}{}", &text[..a], &text[b..])
        }
        // Delete a short run of characters.
        2 => {
            let a = rng.random_range(0..text.len());
            let b = (a + rng.random_range(1..8)).min(text.len());
            let (a, b) = (floor_char(text, a), floor_char(text, b));
            format!("{}{}", &text[..a], &text[b..])
        }
        // Repeat a line (duplicate fields, unbalanced brackets).
        3 => {
            let lines: Vec<&str> = text.lines().collect();
            let k = rng.random_range(0..lines.len());
            let mut out: Vec<&str> = lines.clone();
            out.insert(k, lines[k]);
            out.join("\n")
        }
        // Swap two numbers.
        _ if numbers.len() >= 2 => {
            let i = rng.random_range(0..numbers.len() - 1);
            let ((a, b), (c, d)) = (numbers[i], numbers[i + 1]);
            format!(
                "{}{}{}{}{}",
                &text[..a],
                &text[c..d],
                &text[b..c],
                &text[a..b],
                &text[d..]
            )
        }
        _ => text.to_string(),
    }
}

fn floor_char(text: &str, mut k: usize) -> usize {
    while !text.is_char_boundary(k) {
        k -= 1;
    }
    k
}

/// Byte spans of the numeric literals in `text`.
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let mut spans = Vec::new();
    let mut k = 0;
    while k < bytes.len() {
        let starts = bytes[k].is_ascii_digit()
            && (k == 0 || !(bytes[k - 1].is_ascii_alphanumeric() || bytes[k - 1] == b'_'));
        if starts {
            let a = k;
            while k < bytes.len()
                && (bytes[k].is_ascii_digit() || matches!(bytes[k], b'.' | b'e' | b'E' | b'-'))
            {
                k += 1;
            }
            spans.push((a, k));
        } else {
            k += 1;
        }
    }
    spans
}

/// Parses, pre-flights and (when small) builds and steps one scene text;
/// whether it was built.
fn exercise(text: &str) -> bool {
    let loaded = match parse_scene(text, "fuzz.ron") {
        Err(e) => {
            let message = e.to_string();
            assert!(
                message.contains("fuzz.ron"),
                "the error names the file: {message}"
            );
            return false;
        }
        Ok(loaded) => loaded,
    };
    let scene = &loaded;
    let preflight = Preflight::of(scene);
    let bytes = preflight.peak_bytes(1);
    assert!(bytes.is_finite() && bytes > 0.0, "memory estimate {bytes}");
    assert!(preflight.estimated_seconds(1).is_finite());
    // Build and step only what is cheap: the point is that nothing panics.
    let small = bytes < 64e6 && scene.particles.total_count() <= 3000;
    if small {
        let mut sim = Simulation::new(scene, 1).expect("a scene that parses can be built");
        for _ in 0..3 {
            sim.step();
        }
    }
    small
}

/// Fields a `--set` list may name (and a few that do not exist).
const FIELDS: &[&str] = &[
    "droplet.contact_radius_um",
    "droplet.contact_angle_deg",
    "droplet.drying_time_s",
    "particles.count",
    "particles.radius_um",
    "diffusion.diffusivity_um2_per_s",
    "diffusion.step",
    "capillary.reach_um",
    "time_step_s",
    "seed",
    "repeats",
    "outputs.profile_bins",
    "outputs.front_samples",
    "outputs.profile_times",
    "outputs.trajectory.every_ticks",
    "outputs.trajectory.formats",
    "numerics.max_substep_rp",
    "adsorption.rate_per_s",
    "droplet.evaporation",
    "droplet.contact_line",
    "effects.diffusion",
    "vertical",
    "vertical.marangoni_number",
    "vertical.sedimentation",
    "vertical.marangoni",
    "vertical.passing_over",
    "droplet.volume_ul",
    "particles.start",
    "numerics.domain_side_um",
    "name",
    "nosuch.field",
    "droplet",
];

#[test]
fn random_set_lists_are_refused_or_accepted_but_never_panic() {
    let mut rng = Mt64::new(7);
    let values: Vec<String> = EXTREMES
        .iter()
        .map(|v| v.to_string())
        .chain(
            [
                "inf",
                "-inf",
                "NaN",
                "(1",
                "[Xyz, Gsd]",
                "\"/abs\"",
                "\"../x\"",
                "-1e-320",
                "Uniform",
                "Profile(flux: [(0.0, 1.0), (0.5, 1e-300), (1.0, 1e300)])",
                "Profile(flux: [(0.2, 1.0), (0.1, 1.0)])",
                "Profile(flux: [])",
                "ConstantAngle",
                "StickSlide(receding_angle_deg: 5.0)",
                "StickJump(receding_angle_deg: 9.999)",
                "StickJump(receding_angle_deg: 1e-300)",
                "StickSlide(receding_angle_deg: -1.0)",
                "StickJump(receding_angle_deg: NaN)",
                "StickJump()",
                "FromMaterials",
                "Auto",
                "StokesEinstein",
                "UniformVolume",
                "DeeganExact",
                "(marangoni_number: 1e300, sedimentation: true, surface_capture: true)",
                "(marangoni_number: -1e300, sedimentation: true, passing_over: true)",
                "Thermal()",
                "Thermal(strength: 1e3, latent_heat_j_per_kg: 1e8, liquid_conductivity_w_per_m_k: 1e-3)",
            ]
            .map(String::from),
        )
        .collect();
    for case in 0..3000 {
        let sets: Vec<String> = (0..rng.random_range(1..4))
            .map(|_| {
                let field = FIELDS[rng.random_range(0..FIELDS.len())];
                let value = &values[rng.random_range(0..values.len())];
                format!("{field}={value}")
            })
            .collect();
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            let mut loaded = deposit::scene::load_scene(None).unwrap();
            if deposit::scene::apply_overrides(&mut loaded, &sets).is_ok() {
                let preflight = Preflight::of(&loaded);
                assert!(preflight.peak_bytes(1).is_finite());
            }
        }));
        assert!(outcome.is_ok(), "case {case}: --set {sets:?} panicked");
    }
}

#[test]
fn mutated_scenes_are_refused_or_run_but_never_panic_or_hang() {
    let mut sources = vec![(
        "default".to_string(),
        std::fs::read_to_string("scenes/default.ron").unwrap(),
    )];
    for entry in std::fs::read_dir("scenes/paper").unwrap() {
        let path = entry.unwrap().path();
        sources.push((
            path.display().to_string(),
            std::fs::read_to_string(&path).unwrap(),
        ));
    }
    // The moving contact line's section too.
    // And the vertical's (heights, the resolved flow, Marangoni) and the lab
    // forms' (drying time from the materials, Stokes-Einstein D, Auto step).
    for name in [
        "adc-1s-stick-jump",
        "adc-1s-uniform-constant-angle",
        "adc-1s-marangoni",
        "../lab/paper-adc-1s-humid",
        "../lab/water-1ul-30deg",
    ] {
        let path = format!("scenes/examples/{name}.ron");
        sources.push((path.clone(), std::fs::read_to_string(&path).unwrap()));
    }
    // CI runs the same 6000 cases every time; a deeper campaign:
    // DEPOSIT_FUZZ_SEED=7 DEPOSIT_FUZZ_CASES=100000 cargo test --profile checked --test fuzz_scenes
    let env = |name: &str, default: u64| {
        std::env::var(name)
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(default)
    };
    let cases = env("DEPOSIT_FUZZ_CASES", 6000) as usize;
    let mut rng = Mt64::new(env("DEPOSIT_FUZZ_SEED", 20261215));
    let (mut accepted, mut refused, mut built) = (0usize, 0usize, 0usize);
    for case in 0..cases {
        let (name, base) = &sources[case % sources.len()];
        // Half the cases start from a drop of 300 particles, small enough
        // to be built and stepped.
        let mut text = match case % 2 {
            0 => base.replace("count: 9000", "count: 300"),
            _ => base.clone(),
        };
        for _ in 0..rng.random_range(1..4) {
            text = mutate(&text, &mut rng);
        }
        let started = Instant::now();
        let outcome = catch_unwind(AssertUnwindSafe(|| exercise(&text)));
        built += matches!(outcome, Ok(true)) as usize;
        assert!(
            outcome.is_ok(),
            "case {case} (from {name}) panicked; the scene was:\n{text}"
        );
        assert!(
            started.elapsed() < Duration::from_secs(20),
            "case {case} (from {name}) took {:?}; the scene was:\n{text}",
            started.elapsed()
        );
        match parse_scene(&text, "fuzz.ron") {
            Ok(_) => accepted += 1,
            Err(_) => refused += 1,
        }
    }
    // Both outcomes occur: the mutations reach past the parser.
    eprintln!("{accepted} accepted ({built} built and stepped), {refused} refused");
    assert!(
        accepted > cases / 10 && refused > cases / 10 && built > cases / 15,
        "{accepted} accepted ({built} built), {refused} refused"
    );
}
