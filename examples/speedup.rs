fn main() {
    let ticks: u64 = std::env::args().nth(1).unwrap().parse().unwrap();
    let path = std::env::args().nth(2);
    let scene = match path {
        Some(p) => {
            deposit::scene::load_scene(Some(std::path::Path::new(&p)))
                .unwrap()
                .scene
        }
        None => {
            let count = 900000;
            let r = deposit::studies::bench::scaled_radius(count);
            let text = format!(
                "Scene(name: \"b\", droplet: (contact_radius_um: {r}, contact_angle_deg: 10.0, drying_time_s: 1.0), \
             particles: (count: {count}, radius_um: 0.35), effects: (diffusion: true, advection: true, capillary_attraction: true), \
             diffusion: (diffusivity_um2_per_s: 0.2), capillary: (reach_um: 7.0), time_step_s: 1e-4, seed: 2019)"
            );
            deposit::scene::parse_scene(&text, "b").unwrap().scene
        }
    };
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut sim = deposit::sim::Simulation::new(&scene, 1).unwrap();
            let t0 = std::time::Instant::now();
            sim.step_to(ticks);
            println!("threads {threads}: {:.2}s", t0.elapsed().as_secs_f64());
        });
    }
}
