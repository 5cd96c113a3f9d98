fn main() {
    let ticks: u64 = std::env::args().nth(1).unwrap().parse().unwrap();
    let count: u32 = std::env::args().nth(2).unwrap().parse().unwrap();
    let adv = std::env::args().nth(3).map_or(true, |a| a == "adc");
    let r = deposit::studies::bench::scaled_radius(count);
    let text = format!(
        "Scene(name: \"b\", droplet: (contact_radius_um: {r}, contact_angle_deg: 10.0, drying_time_s: 1.0), \
     particles: (count: {count}, radius_um: 0.35), effects: (diffusion: true, advection: {adv}, capillary_attraction: true), \
     diffusion: (diffusivity_um2_per_s: 0.2), capillary: (reach_um: 7.0), time_step_s: 1e-4, seed: 2019)"
    );
    let scene = deposit::scene::parse_scene(&text, "b").unwrap().scene;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        let mut sim = deposit::sim::Simulation::new(&scene, 1).unwrap();
        sim.step_to(20);
        let t = std::time::Instant::now();
        sim.step_to(ticks);
        println!(
            "N {count}: {:.1} ns per particle-step",
            t.elapsed().as_secs_f64() * 1e9 / (count as f64 * (ticks - 20) as f64)
        );
    });
}
