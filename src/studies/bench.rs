//! `deposit bench`: single-threaded throughput of the paper's scenes, cost
//! against system size, memory per particle and the parallel speed-up of
//! repeats. It measures and prints; nothing here fails on a time.
//!
//! Heap figures need the counting allocator, which only the bench build
//! installs (`cargo run --release --features heap-profile -- bench`); the
//! shipped binary uses the system allocator and reports them as absent.

use std::fmt::Write as _;
use std::time::Instant;

use anyhow::Result;

use crate::model::physics;
use crate::scene::{Scene, parse_scene};
use crate::sim::Simulation;
use crate::sim::run::run_repeat;
use crate::studies::alloc_counter;

/// One paper scene at `t_max = 1 s` with the paper's parameters.
fn paper_scene(effects: &str, count: u32, contact_radius_um: f64) -> Scene {
    let d = effects.contains('d');
    let a = effects.contains('a');
    let c = effects.contains('c');
    let text = format!(
        "Scene(name: \"bench-{effects}\", droplet: (contact_radius_um: {contact_radius_um}, contact_angle_deg: 10.0, drying_time_s: 1.0), \
         particles: (count: {count}, radius_um: 0.35), effects: (diffusion: {d}, advection: {a}, capillary_attraction: {c}), \
         diffusion: (diffusivity_um2_per_s: 0.2), capillary: (reach_um: 7.0), time_step_s: 1e-4, seed: 2019, \
         outputs: (picture: false, final_positions: false))"
    );
    parse_scene(&text, "bench")
        .expect("benchmark scenes are valid")
        .scene
}

/// Contact radius that keeps the paper's particle area fraction inside
/// for `count` particles: `R_f(0)` grows as `sqrt(N_p)` from the paper's 55.85 um.
pub fn scaled_radius(count: u32) -> f64 {
    let theta0 = 10f64.to_radians();
    let rp = 0.35;
    let paper_rf0 = physics::initial_fixing_radius(60.0, rp, theta0).expect("the paper's drop");
    physics::contact_radius_for_fixing_radius(
        paper_rf0 * (count as f64 / 9000.0).sqrt(),
        rp,
        theta0,
    )
}

/// Wall seconds of `ticks` ticks of repeat seed `seed`'s world, after building it.
fn time_ticks(scene: &Scene, ticks: u64, seed: u64) -> f64 {
    let mut sim = Simulation::new(scene, seed).expect("benchmark scenes fit");
    let started = Instant::now();
    sim.step_to(ticks);
    started.elapsed().as_secs_f64()
}

/// What the parts measured, for the targets table.
struct Measured {
    rates: std::collections::BTreeMap<&'static str, f64>,
    worst_cost_ratio: f64,
    worst_heap_bytes: Option<f64>,
    repeat_speedup: f64,
}

/// Runs the benchmark; returns the Markdown report. `quick` shortens every
/// part (for a smoke test), `max_particles` caps the scaling series.
pub fn run(quick: bool, max_particles: u32) -> Result<String> {
    let mut md = String::new();
    machine(&mut md)?;
    let ticks = if quick { 20 } else { 300 };
    let rates = paper_scenes(&mut md, quick)?;
    let (worst_cost_ratio, worst_heap_bytes) = cost_against_size(&mut md, ticks, max_particles)?;
    let repeat_speedup = parallel_repeats(&mut md, ticks)?;
    targets(
        &mut md,
        &Measured {
            rates,
            worst_cost_ratio,
            worst_heap_bytes,
            repeat_speedup,
        },
    )?;
    Ok(md)
}

fn cores() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

fn machine(md: &mut String) -> Result<()> {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into());
    writeln!(
        md,
        "Machine: {} cores (`nproc`), CPU: {cpu}; release build, default target CPU.\n",
        cores()
    )?;
    Ok(())
}

/// One full repeat of each paper scene at 1 s on one thread; returns the rates.
fn paper_scenes(
    md: &mut String,
    quick: bool,
) -> Result<std::collections::BTreeMap<&'static str, f64>> {
    writeln!(md, "## Paper scenes, t_max = 1 s, one thread\n")?;
    writeln!(
        md,
        "Full runs (one repeat, seed 2019, outputs off): particle-steps = N_p x round(t_max/dt) = 9000 x 10^4, over wall seconds.\n"
    )?;
    writeln!(md, "| scene | wall s | ticks stepped | particle-steps/s |")?;
    writeln!(md, "| --- | ---: | ---: | ---: |")?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let mut rates = std::collections::BTreeMap::new();
    for effects in ["a", "dc", "ad", "adc"] {
        let mut scene = paper_scene(effects, 9000, 60.0);
        if quick {
            scene.droplet.drying_time_s = 0.02;
        }
        let out = pool.install(|| run_repeat(&scene, 0, None, &|_| {}))?;
        let steps = scene.particles.count as f64 * out.total_ticks as f64;
        rates.insert(effects, steps / out.wall_s);
        writeln!(
            md,
            "| {} | {:.2} | {} | {:.3e} |",
            effects.to_uppercase(),
            out.wall_s,
            out.ticks_stepped,
            steps / out.wall_s
        )?;
    }
    Ok(rates)
}

/// ADC at 9k, 90k and 900k particles, first `ticks` ticks; returns the worst
/// cost ratio to 9k and the worst heap bytes per particle (if measured).
fn cost_against_size(
    md: &mut String,
    ticks: u64,
    max_particles: u32,
) -> Result<(f64, Option<f64>)> {
    writeln!(
        md,
        "\n## Cost against size (ADC, first {ticks} ticks, one thread)\n"
    )?;
    writeln!(
        md,
        "Contact radius scaled so that the particle area fraction stays the paper's. Memory: peak live heap bytes while building and stepping the world, over N_p.\n"
    )?;
    writeln!(
        md,
        "| N_p | R um | particle-steps/s | ns per particle-step | heap bytes per particle |"
    )?;
    writeln!(md, "| ---: | ---: | ---: | ---: | ---: |")?;
    let counting = alloc_counter::installed();
    let mut base_ns = None;
    let mut worst_ratio: f64 = 1.0;
    let mut worst_bytes: f64 = 0.0;
    for count in [9_000u32, 90_000, 900_000]
        .into_iter()
        .filter(|c| *c <= max_particles)
    {
        let scene = paper_scene("adc", count, scaled_radius(count));
        alloc_counter::reset_peak();
        let before = alloc_counter::live_bytes();
        let wall = time_ticks(&scene, ticks, 1);
        let peak = alloc_counter::peak_bytes().saturating_sub(before);
        let rate = count as f64 * ticks as f64 / wall;
        let ns = 1e9 / rate;
        let base = *base_ns.get_or_insert(ns);
        worst_ratio = worst_ratio.max(ns / base);
        worst_bytes = worst_bytes.max(peak as f64 / count as f64);
        let heap = if counting {
            format!("{:.0}", peak as f64 / count as f64)
        } else {
            "n/a".into()
        };
        writeln!(
            md,
            "| {count} | {:.1} | {rate:.3e} | {ns:.1} ({:.2}x of 9k) | {heap} |",
            scene.droplet.contact_radius_um,
            ns / base,
        )?;
    }
    if !counting {
        writeln!(
            md,
            "\nHeap not measured: build with `--features heap-profile` for the counting allocator."
        )?;
    }
    Ok((worst_ratio, counting.then_some(worst_bytes)))
}

/// 10 repeats of ADC 9k x `ticks` ticks on one thread, then on all cores;
/// returns the speed-up.
fn parallel_repeats(md: &mut String, ticks: u64) -> Result<f64> {
    let repeats = 10u32;
    writeln!(
        md,
        "\n## Parallel repeats (ADC 9k, {repeats} repeats x {ticks} ticks)\n"
    )?;
    let scene = paper_scene("adc", 9000, 60.0);
    let timed = |threads: usize| -> Result<f64> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()?;
        let started = Instant::now();
        pool.install(|| {
            use rayon::prelude::*;
            (0..repeats).into_par_iter().for_each(|k| {
                time_ticks(&scene, ticks, k as u64);
            })
        });
        Ok(started.elapsed().as_secs_f64())
    };
    let one = timed(1)?;
    let all = timed(cores())?;
    writeln!(md, "| threads | wall s | speed-up |")?;
    writeln!(md, "| ---: | ---: | ---: |")?;
    writeln!(md, "| 1 | {one:.2} | 1.00 |")?;
    writeln!(md, "| {} | {all:.2} | {:.2} |", cores(), one / all)?;
    Ok(one / all)
}

fn targets(md: &mut String, m: &Measured) -> Result<()> {
    let mark = |ok: bool| if ok { "met" } else { "missed" };
    writeln!(md, "\n## Targets\n")?;
    writeln!(md, "| target | measured | |")?;
    writeln!(md, "| --- | ---: | --- |")?;
    writeln!(
        md,
        "| ADC 1 s >= 1.2e7 particle-steps/s | {:.3e} | {} |",
        m.rates["adc"],
        mark(m.rates["adc"] >= 1.2e7)
    )?;
    writeln!(
        md,
        "| A 1 s >= 2.0e7 particle-steps/s | {:.3e} | {} |",
        m.rates["a"],
        mark(m.rates["a"] >= 2.0e7)
    )?;
    writeln!(
        md,
        "| cost per particle-step at the largest N within 1.5x of 9k | {:.2}x | {} |",
        m.worst_cost_ratio,
        mark(m.worst_cost_ratio <= 1.5)
    )?;
    match m.worst_heap_bytes {
        Some(bytes) => writeln!(
            md,
            "| heap under 200 bytes per particle | {bytes:.0} | {} |",
            mark(bytes < 200.0)
        )?,
        None => writeln!(md, "| heap under 200 bytes per particle | not measured | |")?,
    }
    writeln!(
        md,
        "| 10 repeats on all cores >= 1.8x one thread | {:.2}x | {} |",
        m.repeat_speedup,
        mark(m.repeat_speedup >= 1.8)
    )?;
    Ok(())
}

/// Replaces the generated block (between `<!-- bench:start -->` and
/// `<!-- bench:end -->`) of the document at `path` with `report`, keeping the
/// rest; appends the block when there is none.
pub fn write_into_document(path: &std::path::Path, report: &str) -> Result<()> {
    use anyhow::Context;
    const START: &str = "<!-- bench:start -->";
    const END: &str = "<!-- bench:end -->";
    let old = match std::fs::read_to_string(path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
        Err(e) => return Err(e).with_context(|| format!("cannot read {}", path.display())),
    };
    let text = match (old.find(START), old.find(END)) {
        (Some(a), Some(b)) if a < b => format!("{}{START}\n{report}{}", &old[..a], &old[b..]),
        _ => format!("{old}{START}\n{report}{END}\n"),
    };
    std::fs::write(path, text).with_context(|| format!("cannot write {}", path.display()))
}
