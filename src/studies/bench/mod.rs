//! `deposit bench`: single-threaded throughput of the paper's scenes, cost
//! per particle-step against system size (9 thousand to 9 million
//! particles), memory per particle, the parallel speed-up of repeats and of
//! one large repeat, the large scenes of `scenes/large/`, and, given its
//! binary, the plain reference loop side by side ([`reference_loop`]). It
//! measures and prints; nothing here fails on a time.
//!
//! Heap figures need the counting allocator, which only the bench build
//! installs (`cargo run --release --features heap-profile -- bench`); the
//! shipped binary uses the system allocator and reports them as absent.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};

use crate::model::physics;
use crate::model::resources::NumericsCounters;
use crate::run::repeat::repeat_in_memory;
use crate::run::repeats::repeats_side_by_side;
use crate::scene::{ValidScene, load_scene, parse_scene};
use crate::sim::Simulation;
use crate::studies::alloc_counter;
use crate::studies::reference_loop;

mod targets;

/// What to measure.
#[derive(Debug, Clone)]
pub struct BenchOptions {
    /// Shorten every part (a smoke test, not a measurement).
    pub quick: bool,
    /// Largest system of the cost-against-size series.
    pub max_particles: u32,
    /// Run the large scenes to the end (minutes to an hour) instead of their
    /// first ticks.
    pub full_large: bool,
    /// Only this part (one of [`PARTS`]); every part when `None`.
    pub only: Option<&'static str>,
    /// The reference loop's binary (`../shared/reference-loop`), to time
    /// beside `deposit run`; the part `reference` is skipped without it.
    pub reference_bin: Option<PathBuf>,
}

/// The parts of the benchmark, in the order they run.
pub const PARTS: [&str; 7] = [
    "reference",
    "paper",
    "sizes",
    "same-physics",
    "paper-drop",
    "parallel",
    "large",
];

/// One paper scene at `t_max = 1 s` with the paper's parameters.
fn paper_scene(effects: &str, count: u32, contact_radius_um: f64) -> ValidScene {
    let d = effects.contains('d');
    let a = effects.contains('a');
    let c = effects.contains('c');
    let text = format!(
        "Scene(name: \"bench-{effects}\", droplet: (contact_radius_um: {contact_radius_um}, contact_angle_deg: 10.0, drying_time_s: 1.0), \
         particles: (count: {count}, radius_um: 0.35), effects: (diffusion: {d}, advection: {a}, capillary_attraction: {c}), \
         diffusion: (diffusivity_um2_per_s: 0.2), capillary: (reach_um: 7.0), time_step_s: 1e-4, seed: 2019, \
         outputs: (picture: false, final_positions: false))"
    );
    parse_scene(&text, "bench").expect("benchmark scenes are valid")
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

/// Wall seconds of `ticks` ticks of the world of `seed`, after building it,
/// on a pool of `threads` threads.
fn time_ticks(scene: &ValidScene, ticks: u64, seed: u64, threads: usize) -> Result<f64> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    pool.install(|| step_ticks(scene, ticks, seed))
}

/// Seconds to step a fresh world of `scene` through `ticks` ticks in the
/// current pool (as a run's repeats share the run's pool).
fn step_ticks(scene: &ValidScene, ticks: u64, seed: u64) -> Result<f64> {
    let mut sim = Simulation::new(scene, seed)?;
    let started = Instant::now();
    sim.step_to(ticks);
    Ok(started.elapsed().as_secs_f64())
}

fn cores() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

/// What one drop size costs.
#[derive(Debug, Clone, Copy)]
struct SizeCost {
    /// Particles.
    count: u32,
    /// Nanoseconds (CPU-ns for the same-physics drops) per particle-step.
    ns_per_step: f64,
    /// Heap bytes per particle, where measured.
    heap_per_particle: Option<f64>,
}

/// What the parts measured, for the targets table.
#[derive(Default)]
struct Measured {
    rates: BTreeMap<&'static str, f64>,
    /// The cost of each drop size.
    sizes: Vec<SizeCost>,
    repeat_speedup: Option<f64>,
    large_speedup: Option<f64>,
    /// The same-physics drops.
    same_physics: Vec<SizeCost>,
    paper_drop_speedup: Option<f64>,
    large_runs: Vec<(String, f64)>,
    /// The reference loop against `deposit run`.
    reference: Vec<reference_loop::SideBySide>,
    /// CPU-ns per mobile particle-step of the same-physics drops: the early
    /// share of the ticks, and the whole runs.
    same_physics_mobile: Vec<(u32, f64)>,
    same_physics_whole: Vec<(u32, f64)>,
}

/// Runs the benchmark; returns the Markdown report.
pub fn run(options: BenchOptions) -> Result<String> {
    let mut md = String::new();
    let mut m = Measured::default();
    machine(&mut md)?;
    let ticks = if options.quick { 20 } else { 300 };
    let wanted = |part: &str| options.only.is_none_or(|only| only == part);
    if wanted("reference") {
        reference(&mut md, &options, &mut m)?;
    }
    if wanted("paper") {
        paper_scenes(&mut md, options.quick, &mut m)?;
    }
    if wanted("sizes") {
        cost_against_size(&mut md, ticks, options.max_particles, &mut m)?;
    }
    if wanted("same-physics") {
        same_physics(&mut md, &options, &mut m)?;
        same_physics_whole_runs(&mut md, &options, &mut m)?;
    }
    if wanted("paper-drop") {
        paper_drop_on_every_core(&mut md, options.quick, &mut m)?;
    }
    if wanted("parallel") {
        parallel(&mut md, ticks, options.max_particles, &mut m)?;
    }
    if wanted("large") {
        large_scenes(&mut md, &options, &mut m)?;
    }
    targets::targets(&mut md, &m)?;
    Ok(md)
}

/// The reference loop beside `deposit run` (ADC 1 s and D 0.2 s, one
/// repeat, one thread, whole processes in turn), when its binary is given
/// (quick: `t_max` = 0.01 s, one pair).
fn reference(md: &mut String, options: &BenchOptions, m: &mut Measured) -> Result<()> {
    let Some(bin) = options.reference_bin.as_deref() else {
        if options.only == Some("reference") {
            bail!("--only reference needs --reference-bin PATH (the reference loop's binary)");
        }
        return Ok(());
    };
    let mut configs = reference_loop::MATCHED;
    let pairs = if options.quick { 1 } else { 3 };
    if options.quick {
        configs.iter_mut().for_each(|c| c.drying_time_s = 0.01);
    }
    writeln!(
        md,
        "## Against the reference loop (one repeat, one thread, CPU time, {pairs} pairs in turn)\n"
    )?;
    writeln!(
        md,
        "Each pair: `deposit run scenes/paper/adc-1s.ron --repeats 1 --threads 1` (pictures and final positions off; D: `--without advection --without capillary`), then the reference loop's `run --config C --tmax T` with the same seed; CPU seconds (user + system) of each whole process.\n"
    )?;
    let deposit = std::env::current_exe().context("cannot find this program's binary")?;
    let rows = reference_loop::side_by_side(&deposit, bin, &configs, pairs)?;
    reference_loop::table(md, &rows)?;
    writeln!(md)?;
    m.reference = rows;
    Ok(())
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
    let build = if cfg!(debug_assertions) {
        "debug"
    } else {
        "release"
    };
    let target = target_cpu_of(&compiled_extensions());
    writeln!(
        md,
        "Machine: {} cores (`nproc`), CPU: {cpu}; {build} build, {target}.\n",
        cores()
    )?;
    Ok(())
}

/// The instruction-set extensions beyond the architecture's baseline that
/// this binary was compiled to use (`-C target-cpu=...`), each with
/// whether it is on.
fn compiled_extensions() -> [(&'static str, bool); 7] {
    [
        ("sse4.2", cfg!(target_feature = "sse4.2")),
        ("avx", cfg!(target_feature = "avx")),
        ("avx2", cfg!(target_feature = "avx2")),
        ("fma", cfg!(target_feature = "fma")),
        ("bmi2", cfg!(target_feature = "bmi2")),
        ("avx512f", cfg!(target_feature = "avx512f")),
        ("sve", cfg!(target_feature = "sve")),
    ]
}

/// The report's words for the build's target CPU: the default, or the
/// extensions it was compiled for. Such a build is faster (BENCHMARKS.md:
/// 8-12% with `native` on an AMD EPYC) and runs only where they exist, so
/// its figures must not read as the default build's.
fn target_cpu_of(extensions: &[(&str, bool)]) -> String {
    let on: Vec<&str> = extensions
        .iter()
        .filter(|(_, on)| *on)
        .map(|(name, _)| *name)
        .collect();
    if on.is_empty() {
        "default target CPU".to_string()
    } else {
        format!(
            "compiled for {} (not the default target CPU)",
            on.join(", ")
        )
    }
}

/// One full repeat of each paper scene at 1 s on one thread.
fn paper_scenes(md: &mut String, quick: bool, m: &mut Measured) -> Result<()> {
    writeln!(md, "## Paper scenes, t_max = 1 s, one thread\n")?;
    writeln!(
        md,
        "Full runs (one repeat, seed 2019, outputs off): particle-steps = N_p x round(t_max/dt) = 9000 x 10^4, over wall seconds.\n"
    )?;
    writeln!(md, "| scene | wall s | ticks stepped | particle-steps/s |")?;
    writeln!(md, "| --- | ---: | ---: | ---: |")?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    for effects in ["a", "dc", "ad", "adc"] {
        let mut scene = paper_scene(effects, 9000, 60.0);
        if quick {
            scene = scene.with_numbers(|s| s.droplet.drying_time_s = 0.02)?;
        }
        let out = pool.install(|| repeat_in_memory(&scene, 0, &|_| {}))?;
        let steps = scene.particles.total_count() as f64 * out.total_ticks as f64;
        m.rates.insert(effects, steps / out.wall_s);
        writeln!(
            md,
            "| {} | {:.2} | {} | {:.3e} |",
            effects.to_uppercase(),
            out.wall_s,
            out.ticks_stepped,
            steps / out.wall_s
        )?;
    }
    two_sizes(md, quick, &pool)?;
    vertical_twins(md, quick, &pool)
}

/// `scenes/examples/<file>` without pictures or particle files, its drying
/// cut to 0.02 s when `quick`.
fn example_scene(file: &str, quick: bool) -> Result<ValidScene> {
    let path = Path::new("scenes/examples").join(file);
    let scene = load_scene(Some(&path))
        .with_context(|| "run the bench from the project folder (it reads scenes/examples/)")?
        .with_numbers(|s| {
            s.outputs.picture = false;
            s.outputs.final_positions = false;
            if quick {
                s.droplet.drying_time_s = 0.02;
            }
        })?;
    Ok(scene)
}

/// `scenes/examples/adc-1s-marangoni.ron` (the vertical: heights, the
/// resolved flow, Ma = 1000, capture), its flat twin (the same scene
/// without the `vertical` section) and the same with passing over, one
/// repeat each on one thread: the vertical's cost per particle-step.
fn vertical_twins(md: &mut String, quick: bool, pool: &rayon::ThreadPool) -> Result<()> {
    let vertical = example_scene("adc-1s-marangoni.ron", quick)?;
    let flat = vertical.with(|s| s.vertical = None)?;
    let over = vertical.with(|s| {
        if let Some(v) = s.vertical.as_mut() {
            v.passing_over = true;
        }
    })?;
    let mut ns = [0.0; 3];
    let twins = [
        ("flat twin", &flat),
        ("vertical", &vertical),
        ("passing over", &over),
    ];
    for (k, (label, scene)) in twins.into_iter().enumerate() {
        let out = pool.install(|| repeat_in_memory(scene, 0, &|_| {}))?;
        let steps = scene.particles.total_count() as f64 * out.total_ticks as f64;
        ns[k] = out.wall_s * 1e9 / steps;
        writeln!(
            md,
            "| ADC 1 s Marangoni, {label} ({:.0} ns per particle-step) | {:.2} | {} | {:.3e} |",
            ns[k],
            out.wall_s,
            out.ticks_stepped,
            steps / out.wall_s
        )?;
    }
    writeln!(
        md,
        "\nThe vertical (scenes/examples/adc-1s-marangoni.ron against itself without the `vertical` section) costs {:.2}x the flat twin per particle-step, {:.2}x with passing over.\n",
        ns[1] / ns[0],
        ns[2] / ns[0]
    )?;
    Ok(())
}

/// The ADC scene with two sizes (`scenes/examples/adc-1s-bidisperse.ron`:
/// 6000 discs of 0.25 um, 3000 of 0.5 um), one repeat on one thread: what
/// the wider scans of several sizes cost against the ADC row above.
fn two_sizes(md: &mut String, quick: bool, pool: &rayon::ThreadPool) -> Result<()> {
    let scene = example_scene("adc-1s-bidisperse.ron", quick)?;
    let out = pool.install(|| repeat_in_memory(&scene, 0, &|_| {}))?;
    let steps = scene.particles.total_count() as f64 * out.total_ticks as f64;
    writeln!(
        md,
        "| ADC, two sizes (0.25 and 0.5 um) | {:.2} | {} | {:.3e} |",
        out.wall_s,
        out.ticks_stepped,
        steps / out.wall_s
    )?;
    Ok(())
}

/// ADC at 9k, 90k, 900k and 9M particles (up to `max_particles`), first
/// `ticks` ticks on one thread.
fn cost_against_size(
    md: &mut String,
    ticks: u64,
    max_particles: u32,
    m: &mut Measured,
) -> Result<()> {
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
    for count in [9_000u32, 90_000, 900_000, 9_000_000]
        .into_iter()
        .filter(|c| *c <= max_particles)
    {
        let scene = paper_scene("adc", count, scaled_radius(count));
        alloc_counter::reset_peak();
        let before = alloc_counter::live_bytes();
        let wall = time_ticks(&scene, ticks, 1, 1)?;
        let peak = alloc_counter::peak_bytes().saturating_sub(before);
        let ns = 1e9 * wall / (count as f64 * ticks as f64);
        let heap = counting.then(|| peak as f64 / count as f64);
        let base = m.sizes.first().map_or(ns, |s| s.ns_per_step);
        m.sizes.push(SizeCost {
            count,
            ns_per_step: ns,
            heap_per_particle: heap,
        });
        writeln!(
            md,
            "| {count} | {:.1} | {:.3e} | {ns:.1} ({:.2}x of 9k) | {} |",
            scene.droplet.contact_radius_um,
            1e9 / ns,
            ns / base,
            heap.map_or("n/a".into(), |h| format!("{h:.0}"))
        )?;
    }
    if !counting {
        writeln!(
            md,
            "\nHeap not measured: build with `--features heap-profile` for the counting allocator."
        )?;
    }
    Ok(())
}

/// The ADC paper drop grown to `count` particles at the paper's area
/// fraction, with `t_max` grown with `R` (`t_max = R / (60 um/s)`, to a
/// whole number of ticks): the flow then moves a particle at the same
/// `r / R` by the same distance per tick, so every particle's tick is the
/// same work as at 9k (issue 24).
pub fn same_physics_scene(count: u32) -> ValidScene {
    let radius = if count == 9000 {
        60.0
    } else {
        scaled_radius(count)
    };
    with_drying_time(paper_scene("adc", count, radius), radius / 60.0)
}

/// `scene` drying in `t_max_s` rounded to a whole number of its ticks, at
/// least two (a scene whose step does not divide its drying time, or is
/// not shorter than it, is refused).
fn with_drying_time(scene: ValidScene, t_max_s: f64) -> ValidScene {
    let dt = scene.time_step_s;
    let ticks = (t_max_s / dt).round().max(2.0);
    scene
        .with_numbers(|s| s.droplet.drying_time_s = ticks * dt)
        .expect("a drying time of whole ticks is valid")
}

/// CPU-ns per particle-step, and per mobile (green or yellow) particle-step,
/// over the first `share` of the ticks of the same-physics ADC drop at 9k,
/// 90k and 900k (up to `max_particles`), one thread: the same phase of
/// drying at every size.
fn same_physics(md: &mut String, options: &BenchOptions, m: &mut Measured) -> Result<()> {
    let share = if options.quick { 0.002 } else { 0.05 };
    writeln!(
        md,
        "\n## Same physics at three sizes (ADC, t_max = R / 60 um/s, first {:.1}% of the ticks, one thread, CPU time)\n",
        100.0 * share
    )?;
    writeln!(
        md,
        "Mobile: the particle-steps of green or yellow particles (`mobile_particle_steps` of `summary.json`).\n"
    )?;
    writeln!(
        md,
        "| N_p | R um | t_max s | ticks timed | worlds | CPU s | mobile share | CPU-ns per particle-step (median) | vs 9k | CPU-ns per mobile particle-step (median) | vs 9k |\n| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
    )?;
    for count in [9_000u32, 90_000, 900_000]
        .into_iter()
        .filter(|c| *c <= options.max_particles)
    {
        let scene = same_physics_scene(count);
        let total = scene.derived().total_ticks;
        let ticks = ((total as f64 * share).ceil() as u64).max(1);
        let cost = early_cost(&scene, ticks)?;
        let base = m.same_physics.first().map_or(cost.ns, |s| s.ns_per_step);
        let mobile_base = m
            .same_physics_mobile
            .first()
            .map_or(cost.ns_mobile, |s| s.1);
        m.same_physics.push(SizeCost {
            count,
            ns_per_step: cost.ns,
            heap_per_particle: None,
        });
        m.same_physics_mobile.push((count, cost.ns_mobile));
        writeln!(
            md,
            "| {count} | {:.1} | {:.4} | {ticks} | {} | {:.1} | {:.3} | {:.1} | {:.2}x | {:.1} | {:.2}x |",
            scene.droplet.contact_radius_um,
            scene.droplet.drying_time_s,
            cost.worlds,
            cost.cpu_s,
            cost.mobile_share,
            cost.ns,
            cost.ns / base,
            cost.ns_mobile,
            cost.ns_mobile / mobile_base
        )?;
    }
    Ok(())
}

/// What the first ticks of a same-physics drop cost, over several worlds.
struct EarlyCost {
    worlds: u64,
    /// CPU seconds of all worlds.
    cpu_s: f64,
    /// Mobile particle-steps over all particle-steps, all worlds.
    mobile_share: f64,
    /// Median over the worlds of CPU-ns per particle-step.
    ns: f64,
    /// Median over the worlds of CPU-ns per mobile particle-step.
    ns_mobile: f64,
}

/// The first `ticks` ticks of `scene` on one thread, in enough worlds
/// (seeds) for 5e7 particle-steps and at least three below 1e9 (the 9k
/// share alone is half a second, too short on a noisy machine).
fn early_cost(scene: &ValidScene, ticks: u64) -> Result<EarlyCost> {
    let steps = scene.particles.total_count() as f64 * ticks as f64;
    let fewest = if steps < 1e9 { 3.0 } else { 1.0 };
    let worlds = (5e7 / steps).ceil().max(fewest) as u64;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let (mut per_step, mut per_mobile) = (Vec::new(), Vec::new());
    let (mut cpu_s, mut mobile) = (0.0, 0.0);
    for seed in 1..=worlds {
        let mut sim = Simulation::new(scene, seed)?;
        let before = reference_loop::cpu_seconds(libc::RUSAGE_SELF);
        pool.install(|| sim.step_to(ticks));
        let spent = reference_loop::cpu_seconds(libc::RUSAGE_SELF) - before;
        let moved = sim.resource::<NumericsCounters>().mobile_particle_steps as f64;
        cpu_s += spent;
        mobile += moved;
        per_step.push(1e9 * spent / steps);
        per_mobile.push(1e9 * spent / moved);
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    Ok(EarlyCost {
        worlds,
        cpu_s,
        mobile_share: mobile / (steps * worlds as f64),
        ns: median(&mut per_step),
        ns_mobile: median(&mut per_mobile),
    })
}

/// Whole runs of the same-physics drop at 9k and 90k (up to
/// `max_particles`), one repeat on one thread to its fixed point, in CPU-ns
/// per mobile particle-step: what a tick of the particles that can still
/// move costs over the whole drying (quick: `t_max` / 100).
fn same_physics_whole_runs(
    md: &mut String,
    options: &BenchOptions,
    m: &mut Measured,
) -> Result<()> {
    writeln!(
        md,
        "\n## Same physics, whole runs (ADC, t_max = R / 60 um/s{}, one repeat, one thread, CPU time of the repeat: placement, ticks and final analysis)\n",
        if options.quick { " / 100" } else { "" }
    )?;
    writeln!(
        md,
        "| N_p | R um | t_max s | ticks stepped | mobile share | CPU s | CPU-ns per particle-step | CPU-ns per mobile particle-step | vs 9k |\n| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
    )?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    for count in [9_000u32, 90_000]
        .into_iter()
        .filter(|c| *c <= options.max_particles)
    {
        let mut scene = same_physics_scene(count);
        if options.quick {
            let t_max_s = scene.droplet.drying_time_s / 100.0;
            scene = with_drying_time(scene, t_max_s);
        }
        let before = reference_loop::cpu_seconds(libc::RUSAGE_SELF);
        let out = pool.install(|| repeat_in_memory(&scene, 0, &|_| {}))?;
        let cpu_s = reference_loop::cpu_seconds(libc::RUSAGE_SELF) - before;
        let steps = count as f64 * out.ticks_stepped as f64;
        let mobile = out.counters.mobile_particle_steps as f64;
        let ns_mobile = 1e9 * cpu_s / mobile;
        let base = m.same_physics_whole.first().map_or(ns_mobile, |s| s.1);
        m.same_physics_whole.push((count, ns_mobile));
        writeln!(
            md,
            "| {count} | {:.1} | {:.4} | {} of {} | {:.3} | {cpu_s:.1} | {:.1} | {ns_mobile:.1} | {:.2}x |",
            scene.droplet.contact_radius_um,
            scene.droplet.drying_time_s,
            out.ticks_stepped,
            out.total_ticks,
            mobile / steps,
            1e9 * cpu_s / steps,
            ns_mobile / base
        )?;
    }
    Ok(())
}

/// One repeat of the paper's own ADC 1 s drop (9k) on one thread and on
/// every core, to the end (quick: its first 300 ticks).
fn paper_drop_on_every_core(md: &mut String, quick: bool, m: &mut Measured) -> Result<()> {
    let scene = paper_scene("adc", 9000, 60.0);
    let total = scene.derived().total_ticks;
    let ticks = if quick { 300 } else { total };
    writeln!(
        md,
        "\n## The paper's drop on every core (ADC 1 s, 9000 particles, one repeat, {ticks} ticks)\n"
    )?;
    let one = time_ticks(&scene, ticks, 1, 1)?;
    let all = time_ticks(&scene, ticks, 1, cores())?;
    m.paper_drop_speedup = Some(one / all);
    speedup_table(md, one, all)
}

/// Repeats in parallel (ADC 9k, 10 repeats), and one repeat of the largest
/// size up to 900k on one thread and on all cores.
fn parallel(md: &mut String, ticks: u64, max_particles: u32, m: &mut Measured) -> Result<()> {
    let repeats = 10u32;
    writeln!(
        md,
        "\n## Parallel repeats (ADC 9k, {repeats} repeats x {ticks} ticks)\n"
    )?;
    let scene = paper_scene("adc", 9000, 60.0);
    let timed = |threads: usize| -> Result<f64> {
        let started = Instant::now();
        // Shared out as `deposit run` shares them: each repeat side by side
        // in a pool of its share of the threads (in one pool of every
        // thread, each repeat's crew would take every thread too, and two
        // crews spin on two cores: 0.33x measured on 2026-12-25).
        let step = |k: u32| step_ticks(&scene, ticks, k as u64);
        repeats_side_by_side(repeats, threads, threads, &step)?;
        Ok(started.elapsed().as_secs_f64())
    };
    let (one, all) = (timed(1)?, timed(cores())?);
    m.repeat_speedup = Some(one / all);
    speedup_table(md, one, all)?;
    let count = max_particles.min(900_000);
    writeln!(
        md,
        "\n## One repeat on every core (ADC {count} particles, first {ticks} ticks)\n"
    )?;
    writeln!(
        md,
        "The same sequence of moves on any number of threads (domains of one colour swept concurrently).\n"
    )?;
    let scene = paper_scene("adc", count, scaled_radius(count));
    let one = time_ticks(&scene, ticks, 1, 1)?;
    let all = time_ticks(&scene, ticks, 1, cores())?;
    m.large_speedup = Some(one / all);
    speedup_table(md, one, all)?;
    Ok(())
}

/// The table of a speed-up: wall seconds on one thread and on all cores.
fn speedup_table(md: &mut String, one: f64, all: f64) -> Result<()> {
    writeln!(
        md,
        "| threads | wall s | speed-up |\n| ---: | ---: | ---: |"
    )?;
    writeln!(
        md,
        "| 1 | {one:.2} | 1.00 |\n| {} | {all:.2} | {:.2} |",
        cores(),
        one / all
    )?;
    Ok(())
}

/// The scenes of `scenes/large/` on every core: their first ticks, or whole
/// runs with `full_large`.
fn large_scenes(md: &mut String, options: &BenchOptions, m: &mut Measured) -> Result<()> {
    let ticks = if options.quick { 20 } else { 300 };
    let what = if options.full_large {
        "whole runs".to_string()
    } else {
        format!("first {ticks} ticks (`--full-large` runs them to the end)")
    };
    writeln!(
        md,
        "\n## Large scenes (`scenes/large/`, all cores, {what})\n"
    )?;
    writeln!(
        md,
        "| scene | N_p | wall s | particle-steps/s |\n| --- | ---: | ---: | ---: |"
    )?;
    for name in ["adc-900k-1s", "adc-9m-1s"] {
        let path = Path::new("scenes/large").join(format!("{name}.ron"));
        let scene = load_scene(Some(&path))
            .with_context(|| "run the bench from the project folder (it reads scenes/large/)")?;
        if scene.particles.total_count() > options.max_particles {
            continue;
        }
        let scene = scene.with_numbers(|s| {
            s.outputs.picture = false;
            s.outputs.final_positions = false;
        })?;
        let count = scene.particles.total_count() as f64;
        let (wall, steps) = if options.full_large {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(cores())
                .build()?;
            let out = pool.install(|| repeat_in_memory(&scene, 0, &|_| {}))?;
            m.large_runs.push((name.to_string(), out.wall_s));
            (out.wall_s, count * out.total_ticks as f64)
        } else {
            (time_ticks(&scene, ticks, 1, cores())?, count * ticks as f64)
        };
        writeln!(
            md,
            "| {name} | {count:.0} | {wall:.1} | {:.3e} |",
            steps / wall
        )?;
    }
    Ok(())
}

/// Replaces the generated block (between `<!-- bench:start -->` and
/// `<!-- bench:end -->`) of the document at `path` with `report`, keeping the
/// rest; appends the block when there is none.
pub fn write_into_document(path: &Path, report: &str) -> Result<()> {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_same_physics_drops_dry_in_whole_ticks_at_every_size() {
        // Regression: at 90k, t_max = R / 60 um/s = 3.0109 s is 30109.18
        // ticks of 1e-4 s, which the scene's rules refuse, and `deposit
        // bench` panicked in its same-physics part.
        for count in [9_000, 90_000, 900_000] {
            let scene = same_physics_scene(count);
            let radius = scene.droplet.contact_radius_um;
            let dt = scene.time_step_s;
            assert!(
                (scene.droplet.drying_time_s - radius / 60.0).abs() <= 0.5 * dt,
                "{count}: t_max {} s for R {radius} um",
                scene.droplet.drying_time_s
            );
            let quick = with_drying_time(scene.clone(), scene.droplet.drying_time_s / 100.0);
            assert_eq!(
                quick.derived().total_ticks,
                (scene.derived().total_ticks as f64 / 100.0).round() as u64
            );
        }
        // A drying time under a tick gets the fewest a scene may have.
        let short = with_drying_time(same_physics_scene(9_000), 1e-9);
        assert_eq!(short.derived().total_ticks, 2);
    }

    #[test]
    fn a_build_for_a_chosen_cpu_says_so_in_the_report() {
        // The README's cluster build (`-C target-cpu=native`) is 8-12%
        // faster; a report that called it the default would mislead.
        let none = [("avx2", false), ("fma", false)];
        assert_eq!(target_cpu_of(&none), "default target CPU");
        let native = [("sse4.2", true), ("avx2", true), ("fma", false)];
        assert_eq!(
            target_cpu_of(&native),
            "compiled for sse4.2, avx2 (not the default target CPU)"
        );
        // This binary's own line names what it was compiled with.
        let own = target_cpu_of(&compiled_extensions());
        assert_eq!(own.contains("avx2"), cfg!(target_feature = "avx2"), "{own}");
    }
}
