//! Stiff and extreme scenes (MODEL.md "Where the numerics bite"): each either
//! runs with every invariant intact or is refused with a clear message.

mod common;

use common::*;
use deposit::model::components::ColourState;
use deposit::scene::StepConvention;
use proptest::prelude::*;

/// A drop of the given size, particles and clock, the named effects on
/// (`d`, `a`, `c`), the capillary reach the paper's 20 `r_p`.
fn scene(
    radius_um: f64,
    angle_deg: f64,
    count: u32,
    particle_radius_um: f64,
    t_max: f64,
    dt: f64,
    effects: &str,
) -> SceneBuilder {
    SceneBuilder::new("x")
        .contact_radius_um(radius_um)
        .contact_angle_deg(angle_deg)
        .drying_time_s(t_max)
        .particles(count, particle_radius_um)
        .effects(effects)
        .diffusion(0.2, StepConvention::Paper)
        .capillary_reach_um(20.0 * particle_radius_um)
        .time_step_s(dt)
        .seed(4)
        .with(|s| s.outputs.front_samples = 100)
}

fn pinned_at_end(states: &[ColourState]) -> bool {
    states
        .iter()
        .all(|s| matches!(s, ColourState::Red | ColourState::Black))
}

#[test]
fn stiff_scene_steps_longer_than_a_particle_stay_correct() {
    // t_max = 0.05 s with dt = 1e-3 s: advection steps of several r_p near the edge.
    let loaded = scene(30.0, 10.0, 1500, 0.35, 0.05, 1e-3, "adc")
        .parse_as("stiff")
        .unwrap();
    let states = run_checked(&loaded, 1);
    assert!(pinned_at_end(&states));
    let (repeats, _) = deposit::run::repeats::repeats_in_memory(&loaded, 1, &|_| {}).unwrap();
    let counters = repeats[0].counters;
    assert!(
        counters.largest_displacement_um() > 0.35,
        "the scene is not stiff: {counters:?}"
    );
    assert!(
        counters.substepped_moves > 0 && counters.band_passovers > 0,
        "{counters:?}"
    );
}

#[test]
fn a_single_particle_runs() {
    for effects in ["adc", "a", "d"] {
        let loaded = scene(20.0, 10.0, 1, 0.35, 0.2, 1e-4, effects)
            .parse_as("one")
            .unwrap();
        let states = run_checked(&loaded, 1);
        assert_eq!(states.len(), 1);
        assert!(pinned_at_end(&states));
        // Regression: one particle counted as a ring whose quantities were null.
        let (repeats, performance) =
            deposit::run::repeats::repeats_in_memory(&loaded, 1, &|_| {}).unwrap();
        let ensemble = deposit::analysis::ensemble::aggregate(&loaded, &repeats, performance);
        let ring_density = ensemble.summary.observables.get("ring_density");
        assert_eq!(
            ensemble.summary.repeats_with_ring > 0,
            ring_density.is_some(),
            "{effects}: a ring is counted exactly when its quantities exist"
        );
    }
}

#[test]
fn an_empty_droplet_is_refused() {
    let e = scene(20.0, 10.0, 0, 0.35, 1.0, 1e-4, "adc")
        .parse_as("empty.ron")
        .unwrap_err();
    assert!(
        e.to_string().contains("particles.count") && e.to_string().contains("at least 1"),
        "{e}"
    );
}

#[test]
fn near_close_packed_start_runs_and_beyond_is_refused_with_how_many_fit() {
    // R = 20 um: R_f(0) = 15.48 um; 950 discs is an area fraction of 0.51 of the
    // centres' disc, close to random sequential addition's jamming limit 0.547.
    let loaded = scene(20.0, 10.0, 950, 0.35, 0.3, 2e-4, "adc")
        .parse_as("dense")
        .unwrap();
    let states = run_checked(&loaded, 50);
    assert!(pinned_at_end(&states));
    let crowded = scene(20.0, 10.0, 1200, 0.35, 0.3, 2e-4, "adc")
        .parse_as("crowded.ron")
        .unwrap_err()
        .to_string();
    let fit = loaded.derived().rsa_capacity;
    assert!(
        crowded.contains("crowded.ron")
            && crowded.contains("particles.count")
            && crowded.contains(&format!("at most about {fit}")),
        "{crowded}"
    );
}

#[test]
fn contact_angles_near_the_limits() {
    // 1 degree: R_f(0) exists only for R > 4 r_p / theta0 = 80.2 um; at R = 85 um it is
    // sqrt(R^2 - 4 r_p R / theta0) = 20.169 um, the film there as thick as a particle.
    let thin = scene(85.0, 1.0, 400, 0.35, 0.2, 2e-4, "adc")
        .parse_as("thin")
        .unwrap();
    let exact = (85.0_f64 * 85.0 - 4.0 * 0.35 * 85.0 / 1.0_f64.to_radians()).sqrt();
    assert!((exact - 20.169).abs() < 5e-4, "{exact}");
    let rf0 = thin.derived().droplet.initial_fixing_radius_um;
    assert!(
        (rf0 - exact).abs() <= 1e-12 * exact,
        "{rf0} against {exact}"
    );
    assert!(pinned_at_end(&run_checked(&thin, 100)));
    let steep = scene(15.0, 80.0, 400, 0.35, 0.2, 2e-4, "adc")
        .parse_as("steep")
        .unwrap();
    assert!(pinned_at_end(&run_checked(&steep, 100)));
    // 1 degree at R = 60 um: too thin for the particles.
    let e = scene(60.0, 1.0, 400, 0.35, 0.2, 2e-4, "adc")
        .parse_as("too-thin.ron")
        .unwrap_err();
    assert!(e.to_string().contains("too thin"), "{e}");
    for angle in [90.0, 0.0, -5.0] {
        assert!(
            scene(15.0, angle, 10, 0.35, 0.2, 2e-4, "adc")
                .parse_as("angle")
                .is_err()
        );
    }
}

#[test]
fn a_particle_too_large_for_the_film_is_refused() {
    let e = scene(20.0, 10.0, 5, 2.0, 1.0, 1e-4, "adc")
        .parse_as("big.ron")
        .unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("particles.radius_um") && text.contains("R_f(0)"),
        "{text}"
    );
}

#[test]
fn dt_must_divide_t_max_into_whole_ticks() {
    // 0.1 / 3e-4 = 333.33 ticks: the last tick would not end at t_max.
    let e = scene(12.0, 10.0, 100, 0.35, 0.1, 3e-4, "adc")
        .parse_as("round.ron")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("round.ron") && e.contains("time_step_s") && e.contains("333 ticks"),
        "{e}"
    );
    // Within 1% of a whole tick count is accepted and rounded.
    let near = scene(12.0, 10.0, 100, 0.35, 0.1, 1.0001e-3, "adc")
        .parse_as("near")
        .unwrap();
    assert_eq!(near.derived().total_ticks, 100);
    assert!(pinned_at_end(&run_checked(&near, 10)));
    let e = scene(12.0, 10.0, 100, 0.35, 0.1, 0.1, "adc")
        .parse_as("long-dt.ron")
        .unwrap_err();
    assert!(e.to_string().contains("time_step_s"), "{e}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]
    #[test]
    fn random_small_scenes_keep_every_invariant(
        radius_um in 8.0f64..20.0,
        angle_deg in 8.0f64..40.0,
        fill in 0.02f64..0.4,
        particle_radius_um in 0.2f64..0.5,
        t_max in 0.02f64..0.5,
        ticks in 20u32..300,
        effects in prop::sample::select(vec!["a", "d", "c", "ad", "ac", "dc", "adc"]),
    ) {
        let theta = angle_deg.to_radians();
        let radicand = radius_um * radius_um - 4.0 * particle_radius_um * radius_um / theta;
        prop_assume!(radicand > (4.0 * particle_radius_um).powi(2));
        let placement = radicand.sqrt() - particle_radius_um;
        let count = ((fill * placement * placement / (particle_radius_um * particle_radius_um)) as u32).max(1);
        let dt = t_max / ticks as f64;
        let loaded = scene(radius_um, angle_deg, count, particle_radius_um, t_max, dt, effects).parse_as("prop").unwrap();
        let states = run_checked(&loaded, 1);
        prop_assert!(pinned_at_end(&states));
    }
}
