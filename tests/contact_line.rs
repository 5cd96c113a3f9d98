//! The moving contact line end to end (MODEL.md "The moving contact line"):
//! a lone tracer carried by the flow of a constant-angle drop against the
//! exact velocity, first order in `dt`; a pinned scene's schedule without the
//! line's system; the line's scenes refused where they must be.

use common::SceneBuilder;
use deposit::scene::{ContactLine, Evaporation, ValidScene, parse_scene};
use deposit::sim::Simulation;
use deposit::sim::setup::build_world_with;
use deposit::systems::schedule::{build_schedule, system_names};
use glam::DVec2;

mod common;

/// A drop of `R0` = 60 um, 10 degrees, `t_max` = 1 s, with one tracer and
/// advection only, its line `line` and its flux `evaporation`.
fn tracer_scene(line: ContactLine, evaporation: Evaporation, dt: f64) -> ValidScene {
    SceneBuilder::new("tracer")
        .contact_radius_um(60.0)
        .evaporation(evaporation)
        .contact_line(line)
        .particles(1, 0.35)
        .effects("a")
        .time_step_s(dt)
        .parse_as("tracer")
        .unwrap()
}

/// The tracer's radius after stepping from `r0` to `t_end`.
fn tracer_radius(scene: &ValidScene, r0: f64, t_end: f64) -> f64 {
    let world = build_world_with(scene, &[DVec2::new(r0, 0.0)], &[Default::default()], 1).unwrap();
    let mut sim = Simulation::from_parts(world, build_schedule(scene));
    sim.step_to((t_end / scene.time_step_s).round() as u64);
    let (positions, states) = common::snapshot(sim.world_mut());
    assert_eq!(states[0], deposit::model::components::ColourState::Green);
    positions[0].length()
}

/// `dr/dt = v_r(r, t)` of a constant-angle drop under Deegan's flux, by RK4
/// with 20000 steps: `R = R0 sqrt(1 - t)`, `b = 1 / (2 (1 - t))`.
fn deegan_reference(r0: f64, t_end: f64) -> f64 {
    let v = |r: f64, t: f64| {
        let radius = 60.0 * (1.0 - t).sqrt();
        let s = (1.0 - (r / radius).powi(2)).sqrt();
        let b = 1.0 / (2.0 * (1.0 - t));
        r * b * (3.0 - s - s * s) / (4.0 * s * (1.0 + s))
    };
    let steps = 20_000;
    let h = t_end / steps as f64;
    let mut r = r0;
    for k in 0..steps {
        let t = k as f64 * h;
        let k1 = v(r, t);
        let k2 = v(r + h * k1 / 2.0, t + h / 2.0);
        let k3 = v(r + h * k2 / 2.0, t + h / 2.0);
        let k4 = v(r + h * k3, t + h);
        r += h * (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0;
    }
    r
}

#[test]
fn a_tracer_in_a_constant_angle_drop_follows_the_exact_flow_to_first_order() {
    // Uniform flux: inward, r = r0 (1 - t/t_max)^(1/4). Deegan: outward, RK4.
    let (r0, t_end) = (20.0, 0.5);
    let cases = [
        (Evaporation::Uniform, r0 * (1.0f64 - t_end).powf(0.25)),
        (Evaporation::Deegan, deegan_reference(r0, t_end)),
    ];
    for (evaporation, exact) in cases.clone() {
        let errors: Vec<f64> = [1e-3, 5e-4]
            .iter()
            .map(|&dt| {
                let scene = tracer_scene(ContactLine::ConstantAngle, evaporation.clone(), dt);
                (tracer_radius(&scene, r0, t_end) - exact).abs()
            })
            .collect();
        let moved = (exact - r0).abs();
        assert!(
            moved > 1.0,
            "{evaporation:?}: the tracer moves ({moved} um)"
        );
        assert!(
            errors[0] < 1e-2 * moved,
            "{evaporation:?}: error {errors:?} of {moved}"
        );
        let order = (errors[0] / errors[1]).log2();
        assert!(
            (0.8..1.2).contains(&order),
            "{evaporation:?}: first order in dt, got {order:.2} ({errors:?})"
        );
    }
    // Inward under the uniform flux, outward under Deegan's.
    assert!(cases[0].1 < r0 && cases[1].1 > r0);
}

#[test]
fn only_a_moving_line_has_the_line_system() {
    for (line, expected) in [
        (ContactLine::Pinned, false),
        (ContactLine::ConstantAngle, true),
        (
            ContactLine::StickJump {
                receding_angle_deg: 5.0,
            },
            true,
        ),
    ] {
        let scene = tracer_scene(line, Evaporation::Deegan, 1e-3);
        let world =
            build_world_with(&scene, &[DVec2::new(5.0, 0.0)], &[Default::default()], 1).unwrap();
        let mut sim = Simulation::from_parts(world, build_schedule(&scene));
        sim.step();
        let names = system_names(sim.schedule_mut());
        assert_eq!(
            names.iter().any(|n| n == "move_contact_line"),
            expected,
            "{line:?}: {names:?}"
        );
        let has_resource = sim
            .world()
            .contains_resource::<deposit::model::contact_line::ContactLine>();
        assert_eq!(has_resource, expected, "{line:?}");
    }
}

#[test]
fn a_stick_jump_angle_just_below_the_initial_one_is_refused_by_name() {
    // Regression: 9.999999 against 10 degrees made 10,000 phases (a 71 kB
    // `check` line, a 262 kB summary.json).
    let text = "Scene(name: \"sj\", droplet: (contact_radius_um: 60.0, contact_angle_deg: 10.0, drying_time_s: 1.0, \
                contact_line: StickJump(receding_angle_deg: 9.999999)), particles: (count: 100, radius_um: 0.35), \
                effects: (diffusion: false, advection: true, capillary_attraction: false), time_step_s: 1e-4, seed: 1)";
    let e = parse_scene(text, "sj.ron").unwrap_err().to_string();
    for part in [
        "droplet.contact_line.receding_angle_deg",
        "shorter than a particle's diameter",
        "at most 9.",
    ] {
        assert!(e.contains(part), "{part:?} missing from {e}");
    }
    // The largest angle the message offers is taken.
    let largest: f64 = e
        .split("at most ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next())
        .unwrap()
        .parse()
        .unwrap();
    let accepted = text.replace("9.999999", &largest.to_string());
    parse_scene(&accepted, "sj.ron").unwrap();
}

#[test]
fn check_shows_the_first_and_last_pinned_radii_of_a_long_stick_jump() {
    // R0 = 1000 um, 9.9 of 10 degrees: about 470 pinned radii (the jumps
    // stop once one is under a particle's diameter).
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_deposit"))
        .args([
            "check",
            "--set",
            "droplet.contact_radius_um=1000",
            "--set",
            "droplet.contact_line=StickJump(receding_angle_deg: 9.9)",
        ])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}");
    let line = text
        .lines()
        .find(|l| l.contains("contact line"))
        .expect("a contact line line");
    assert!(line.len() < 300, "{} characters: {line}", line.len());
    assert!(
        line.contains("1.000, 0.997") && line.contains("more"),
        "{line}"
    );
}
