//! Free diffusion: the mean squared displacement of a dilute population after
//! `n` steps equals `2 D t` (paper convention) or `4 D t` (planar), within the
//! ensemble's own standard error (MODEL.md "Diffusion check").

mod common;

use common::SceneBuilder;
use deposit::scene::StepConvention;
use deposit::sim::Simulation;

/// MSD after `ticks` steps and its standard error, for 3000 particles in a
/// droplet so large (R = 300 um, area fraction 3e-3: a particle meets another about once per 100 um of path, against 0.4 um travelled) and slow (t_max = 1e5 s)
/// that collisions and the fixing band play no part.
fn msd(step: StepConvention, ticks: u64) -> (f64, f64, f64) {
    let scene = SceneBuilder::new("msd")
        .contact_radius_um(300.0)
        .drying_time_s(100000.0)
        .particles(3000, 0.35)
        .effects("d")
        .diffusion(0.2, step)
        .time_step_s(0.01)
        .seed(3)
        .load();
    let mut sim = Simulation::new(&scene, 99).unwrap();
    let (start, _) = common::snapshot(sim.world_mut());
    sim.step_to(ticks);
    let (end, states) = common::snapshot(sim.world_mut());
    // Particles placed in the fixing band at the edge are captured at once; the
    // bulk (r < 280 um, more than 10 um from the band) stays free throughout.
    let sq: Vec<f64> = start
        .iter()
        .zip(&end)
        .zip(&states)
        .filter(|((a, _), _)| a.length() < 280.0)
        .map(|((a, b), s)| {
            assert_eq!(*s, deposit::model::components::ColourState::Green);
            (*b - *a).length_squared()
        })
        .collect();
    assert!(sq.len() > 2500, "{}", sq.len());
    let n = sq.len() as f64;
    let mean = sq.iter().sum::<f64>() / n;
    let var = sq.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt(), ticks as f64 * 0.01)
}

#[test]
fn paper_step_gives_msd_2_d_t() {
    let (mean, se, t) = msd(StepConvention::Paper, 400);
    let expected = 2.0 * 0.2 * t;
    assert!(
        (mean - expected).abs() < 4.0 * se,
        "MSD {mean} vs 2Dt = {expected} (se {se})"
    );
    // And it is clearly not the planar value.
    assert!((mean - 2.0 * expected).abs() > 10.0 * se);
}

#[test]
fn planar_step_gives_msd_4_d_t() {
    let (mean, se, t) = msd(StepConvention::Planar, 400);
    let expected = 4.0 * 0.2 * t;
    assert!(
        (mean - expected).abs() < 4.0 * se,
        "MSD {mean} vs 4Dt = {expected} (se {se})"
    );
}
