//! One small drop, a few ticks: load a scene, step it, read the particles
//! (`cargo run --release --example one_drop`; also the crate's doctest).

use deposit::model::components::ColourState;
use deposit::model::resources::{Clock, FixingRadius};
use deposit::scene::parse_scene;
use deposit::sim::Simulation;

/// The paper's ADC drop (MODEL.md "The paper's parameters"), shrunk to 300
/// particles in a 15 um contact radius.
const SCENE: &str = "Scene(
    name: \"one-drop\",
    droplet: (contact_radius_um: 15.0, contact_angle_deg: 10.0, drying_time_s: 1.0),
    particles: (count: 300, radius_um: 0.35),
    effects: (diffusion: true, advection: true, capillary_attraction: true),
    diffusion: (diffusivity_um2_per_s: 0.2, step: Paper),
    capillary: (reach_um: 7.0),
    time_step_s: 1e-4,
    seed: 2019,
)";

fn main() {
    let scene = parse_scene(SCENE, "one_drop.rs").unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Simulation::new(&scene, 2019).expect("300 discs fit the drop");
    // Rows are regrouped by domain as particles move: compare them by id.
    let (start, _) = sim.particles().by_id();
    for _ in 0..20 {
        sim.step();
    }
    let (end, states) = sim.particles().by_id();
    let moved_um: f64 = start.iter().zip(&end).map(|(a, b)| a.distance(*b)).sum();
    let outermost_um = end.iter().map(|p| p.length()).fold(0.0, f64::max);
    let fixing_um = sim.resource::<FixingRadius>().radius_um;
    let time_s = sim.resource::<Clock>().tick_time_s();
    let tick = sim.tick();
    println!(
        "tick {tick} (t = {time_s:.4} s): R_f {fixing_um:.3} um, outermost {outermost_um:.3} um"
    );
    println!("  mean displacement {:.4} um", moved_um / end.len() as f64);
    for s in [
        ColourState::Green,
        ColourState::Yellow,
        ColourState::Black,
        ColourState::Red,
    ] {
        println!("  {s:?}: {}", states.iter().filter(|&&x| x == s).count());
    }
    assert_eq!((tick, end.len()), (20, 300));
    assert!(
        moved_um > 0.0 && outermost_um < fixing_um + 0.35,
        "moved, inside the band"
    );
}
