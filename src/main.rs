//! `deposit` command line: `run` a scene (the built-in default when none is
//! given) or `check` one without running it.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicU64, Ordering};

use anyhow::{Context, Result};
use bevy_ecs::prelude::World;
use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use deposit::io::outputs::{default_out_dir, run_to_folder};
use deposit::model::physics;
use deposit::scene::{Effect, LoadedScene, apply_overrides, describe, disable, load_scene};
use deposit::systems::schedule::{build_schedule, system_names};
use deposit::sim::setup::derive;

/// Appends one formatted line to a `String` (writing to a `String` cannot fail).
macro_rules! say {
    ($out:expr, $($arg:tt)*) => {{
        use std::fmt::Write as _;
        let _ = writeln!($out, $($arg)*);
    }};
}

#[derive(Parser)]
#[command(
    name = "deposit",
    version,
    about = "Colloidal deposits from drying droplets (Kolegov & Barash 2019), as an ECS simulation"
)]
struct Cli {
    /// Without a subcommand, `deposit` runs the built-in default scene (`deposit run`).
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene (default: the built-in default scene) and write its outputs.
    Run(RunArgs),
    /// Validate a scene and print the schedule and derived quantities, without running it.
    Check {
        /// Scene file (RON); the built-in default scene when omitted.
        scene: Option<PathBuf>,
        /// Override a field: `--set droplet.drying_time_s=2.5` (value in RON; repeatable).
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
    },
    /// List the built-in scene and the scenes under ./scenes, one line each.
    Scenes,
    /// Run a parameter sweep locally, or write it as a row project (--workspace).
    Sweep {
        /// Sweep file (RON).
        sweep: PathBuf,
        #[command(flatten)]
        output: OutputArgs,
        /// Write a row project into this folder instead of running.
        #[arg(long)]
        workspace: Option<PathBuf>,
        /// Override a field of every point's scene (repeatable).
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
    },
    /// Merge the finished points of a row project into sweep.csv and sweep.png.
    Collect {
        /// The project folder (holding workflow.toml and sweep.ron).
        dir: PathBuf,
        /// Only these points (row passes the directories of the action's group).
        points: Vec<String>,
    },
    /// Rerun a scene at a ladder of time steps: error against run time.
    Convergence(ConvergenceArgs),
    /// Measure throughput, scaling, memory and parallel speed-up (prints Markdown).
    Bench {
        /// Shorten every part (a smoke test, not a measurement).
        #[arg(long)]
        quick: bool,
        /// Largest system of the scaling series (9000, 90000 or 900000).
        #[arg(long, default_value_t = 900_000)]
        max_particles: u32,
        /// Also write the report to this file (e.g. BENCHMARKS.md's results section).
        #[arg(long)]
        write: Option<PathBuf>,
    },
}

#[derive(clap::Args)]
struct ConvergenceArgs {
    /// Scene file (RON); the built-in default scene when omitted.
    scene: Option<PathBuf>,
    /// Time steps, s, comma-separated (default: 8, 4, 2, 1, 1/2, 1/4 times the scene's).
    #[arg(long, value_delimiter = ',')]
    dt: Vec<f64>,
    /// Repeats per time step for the whole-model measures (default: the scene's, at least 2).
    #[arg(long)]
    repeats: Option<u32>,
    #[command(flatten)]
    output: OutputArgs,
    /// Only re-plot an existing convergence.csv into convergence.png beside it.
    #[arg(long, value_name = "CSV")]
    replot: Option<PathBuf>,
}

/// Where a command writes and how many threads it uses (run, sweep, convergence).
#[derive(clap::Args, Default)]
struct OutputArgs {
    /// Output folder (default: under runs/, named after the scene or sweep;
    /// -2, -3, ... appended if taken).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Replace the output folder if it already holds files.
    #[arg(long)]
    force: bool,
    /// Worker threads for the repeats (default: all cores). Results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
}

impl OutputArgs {
    /// The output folder, or a fresh `runs/<name>` folder.
    fn target(&self, name: &str) -> PathBuf {
        self.out.clone().unwrap_or_else(|| default_out_dir(name))
    }
}

#[derive(clap::Args, Default)]
struct RunArgs {
    /// Scene file (RON); the built-in default scene when omitted.
    scene: Option<PathBuf>,
    #[command(flatten)]
    output: OutputArgs,
    /// Number of repeats (overrides the scene).
    #[arg(long)]
    repeats: Option<u32>,
    /// Base seed (overrides the scene).
    #[arg(long)]
    seed: Option<u64>,
    /// Switch an effect off (repeatable).
    #[arg(long, value_enum)]
    without: Vec<Effect>,
    /// Override a field: `--set droplet.drying_time_s=2.5` (value in RON; repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    set: Vec<String>,
    /// Stream trajectories (extended XYZ and GSD) with a frame every K ticks.
    #[arg(long, value_name = "K")]
    trajectory_every: Option<u64>,
    /// Write animation.gif of repeat 0 with this many frames (default 60 when given bare).
    #[arg(long, value_name = "FRAMES", num_args = 0..=1, default_missing_value = "60")]
    animate: Option<u32>,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli
        .command
        .unwrap_or_else(|| Command::Run(RunArgs::default()))
    {
        Command::Run(args) => run(args),
        Command::Check { scene, set } => check(scene, &set),
        Command::Scenes => scenes(),
        Command::Sweep {
            sweep,
            output,
            workspace,
            set,
        } => run_sweep(sweep, &output, workspace, &set),
        Command::Collect { dir, points } => {
            deposit::studies::sweep::collect_workspace(&dir, &points).map(|_| {
                emit(&format!(
                    "collected {} into {}\n",
                    dir.display(),
                    dir.join("sweep.csv").display()
                ));
            })
        }
        Command::Convergence(args) => convergence(args),
        Command::Bench {
            quick,
            max_particles,
            write,
        } => bench(quick, max_particles, write),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn load(path: Option<&PathBuf>) -> Result<LoadedScene> {
    Ok(load_scene(path.map(|p| p.as_path()))?)
}

#[global_allocator]
static ALLOCATOR: deposit::studies::alloc_counter::CountingAllocator =
    deposit::studies::alloc_counter::CountingAllocator;

fn bench(quick: bool, max_particles: u32, write: Option<PathBuf>) -> Result<()> {
    let report = deposit::studies::bench::run(quick, max_particles)?;
    emit(&report);
    if let Some(path) = write {
        // Replace the generated block of an existing document, keep the rest.
        const START: &str = "<!-- bench:start -->";
        const END: &str = "<!-- bench:end -->";
        let old = std::fs::read_to_string(&path).unwrap_or_default();
        let text = match (old.find(START), old.find(END)) {
            (Some(a), Some(b)) if a < b => format!("{}{START}\n{report}{}", &old[..a], &old[b..]),
            _ => format!("{old}{START}\n{report}{END}\n"),
        };
        std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(())
}

fn default_threads(requested: Option<usize>) -> usize {
    requested
        .unwrap_or_else(|| {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
        })
        .max(1)
}

fn convergence(args: ConvergenceArgs) -> Result<()> {
    use deposit::studies::convergence::{DEFAULT_FACTORS, read_csv, study, write_csv};
    if let Some(csv) = &args.replot {
        let rows = read_csv(csv)?;
        let png = csv.with_file_name("convergence.png");
        deposit::io::plot::write_convergence_png(&png, "error against run time", &rows)?;
        emit(&format!(
            "re-plotted {} rows into {}\n",
            rows.len(),
            png.display()
        ));
        return Ok(());
    }
    let loaded = load(args.scene.as_ref())?;
    let scene = &loaded.scene;
    let factors: Vec<f64> = if args.dt.is_empty() {
        DEFAULT_FACTORS.to_vec()
    } else {
        for dt in &args.dt {
            if !(*dt > 0.0 && *dt < scene.droplet.drying_time_s) {
                anyhow::bail!(
                    "--dt {dt}: every time step must lie in (0, drying_time_s = {} s)",
                    scene.droplet.drying_time_s
                );
            }
        }
        args.dt.iter().map(|dt| dt / scene.time_step_s).collect()
    };
    let repeats = args.repeats.unwrap_or(scene.repeats).max(2);
    let output = &args.output;
    let target = output.target(&format!("{}-convergence", scene.name));
    use deposit::io::run_folder::{FolderKind, RunFolder};
    // The folder is claimed before the study runs, so that a bad --out fails at once.
    let folder = RunFolder::create(&target, output.force, FolderKind::Convergence)?;
    let rows = study(scene, &factors, repeats, default_threads(output.threads))?;
    let written = write_csv(&folder.file("convergence.csv"), &rows).and_then(|_| {
        deposit::io::plot::write_convergence_png(
            &folder.file("convergence.png"),
            &format!(
                "{}: error against run time ({} repeats per dt)",
                scene.name, repeats
            ),
            &rows,
        )
    });
    if let Err(e) = written {
        folder.abandon();
        return Err(e);
    }
    let dir = folder.commit()?;
    let mut out = String::new();
    say!(
        out,
        "convergence of `{}` written to {}",
        scene.name,
        dir.display()
    );
    say!(
        out,
        "{:<28} {:>10} {:>9} {:>12} {:>12} {:>7}",
        "measure",
        "dt_s",
        "wall_s",
        "error",
        "+-",
        "order"
    );
    for r in &rows {
        say!(
            out,
            "{:<28} {:>10.3e} {:>9.2} {:>12.4e} {:>12} {:>7}",
            r.measure,
            r.time_step_s,
            r.wall_s,
            r.error,
            r.uncertainty
                .map(|u| format!("{u:.4e}"))
                .unwrap_or_default(),
            r.order.map(|o| format!("{o:.2}")).unwrap_or_default()
        );
    }
    emit(&out);
    Ok(())
}

fn run(args: RunArgs) -> Result<()> {
    let mut loaded = load(args.scene.as_ref())?;
    if let Some(repeats) = args.repeats {
        loaded.scene.repeats = repeats;
    }
    if let Some(seed) = args.seed {
        loaded.scene.seed = seed;
    }
    apply_overrides(&mut loaded, &args.set)?;
    if let Some(every_ticks) = args.trajectory_every {
        let formats = loaded
            .scene
            .outputs
            .trajectory
            .take()
            .map(|t| t.formats)
            .unwrap_or_else(deposit::io::trajectory::both_formats);
        loaded.scene.outputs.trajectory = Some(deposit::io::trajectory::TrajectorySpec {
            every_ticks,
            formats,
        });
    }
    if let Some(frames) = args.animate {
        loaded.scene.outputs.animation_frames = Some(frames);
    }
    for effect in &args.without {
        disable(&mut loaded.scene, *effect);
    }
    loaded
        .revalidate()
        .context("after command-line overrides")?;
    let scene = &loaded.scene;
    let target = args.output.target(&scene.name);
    let threads = default_threads(args.output.threads);
    let derived = derive(scene);
    let total = derived.total_ticks * scene.repeats as u64;
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template(
            "{msg} [{bar:40}] {percent}% ticks, {elapsed} elapsed, eta {eta}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar.set_message(format!(
        "{}: {} repeats on {} threads",
        scene.name, scene.repeats, threads
    ));
    let done = AtomicU64::new(0);
    let progress = |ticks: u64| {
        let now = done.fetch_add(ticks, Ordering::Relaxed) + ticks;
        bar.set_position(now);
    };
    let (dir, ensemble) = run_to_folder(scene, threads, &target, args.output.force, &progress)
        .with_context(|| format!("scene {}", loaded.origin))?;
    bar.finish_and_clear();
    print_summary(&loaded, &ensemble.summary, &dir);
    Ok(())
}

fn show(stat: Option<&deposit::analysis::ensemble::Stat>) -> String {
    match stat {
        None => "absent".into(),
        Some(s) => match s.sd {
            Some(sd) => format!("{:.4} +- {:.4}", s.mean, sd),
            None => format!("{:.4}", s.mean),
        },
    }
}

/// Writes to standard output, ignoring a closed pipe (`deposit check x | head`).
fn emit(text: &str) {
    use std::io::Write;
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
}

fn print_summary(
    loaded: &LoadedScene,
    summary: &deposit::analysis::ensemble::Summary,
    dir: &std::path::Path,
) {
    let o = &summary.observables;
    let mut out = String::new();
    say!(
        out,
        "deposit: scene `{}` ({}), {} repeats",
        summary.scene,
        loaded.origin,
        summary.repeats
    );
    say!(out, "  outputs in {}", dir.display());
    say!(
        out,
        "  ring formed in {} of {} repeats",
        summary.repeats_with_ring,
        summary.repeats
    );
    let rows: [(&str, Option<&deposit::analysis::ensemble::Stat>); 9] = [
        ("peak density", Some(&o.peak_density)),
        ("centre density", Some(&o.centre_density)),
        ("ring density", o.ring_density.as_ref()),
        ("plateau packing", Some(&o.plateau_packing_fraction)),
        ("ring packing", o.ring_packing_fraction.as_ref()),
        ("ring |psi6|", o.ring_hexatic_order.as_ref()),
        ("t_cri / t_max", o.critical_time_fraction.as_ref()),
        ("r_cri / R", o.critical_radius_over_r.as_ref()),
        ("r_in / R (final)", Some(&o.inner_front_over_r)),
    ];
    for (label, stat) in rows {
        say!(out, "  {label:<22}{}", show(stat));
    }
    say!(
        out,
        "  wall time {:.2} s, {:.3e} particle-steps/s on {} threads",
        summary.performance.wall_time_s,
        summary.performance.particle_steps_per_second,
        summary.performance.threads
    );
    emit(&out);
}

fn run_sweep(
    path: PathBuf,
    output: &OutputArgs,
    workspace: Option<PathBuf>,
    set: &[String],
) -> Result<()> {
    let (sweep, mut points) = deposit::studies::sweep::load(&path)?;
    for point in &mut points {
        apply_overrides(&mut point.scene, set)?;
    }
    match workspace {
        Some(dir) => {
            let exe = std::env::current_exe()?;
            deposit::studies::sweep::write_workspace(&path, &sweep, &points, &dir, &exe)?;
            emit(&format!(
                "wrote a row project with {} points to {}: `cd {} && row submit` runs them on the cluster, `deposit collect {}` merges them\n",
                points.len(),
                dir.display(),
                dir.display(),
                dir.display()
            ));
        }
        None => {
            let out = output.target(&sweep.name);
            let dir = deposit::studies::sweep::run_local(
                &sweep,
                &points,
                &out,
                default_threads(output.threads),
                output.force,
            )?;
            emit(&format!(
                "sweep of {} points written to {} (sweep.csv, sweep.png)\n",
                points.len(),
                dir.display()
            ));
        }
    }
    Ok(())
}

fn scenes() -> Result<()> {
    let mut out = String::new();
    let builtin = load_scene(None)?;
    say!(
        out,
        "{:<32} {}",
        "(built-in, `deposit run`)",
        describe(&builtin.scene)
    );
    let mut files = Vec::new();
    let mut dirs = vec![PathBuf::from("scenes")];
    while let Some(dir) = dirs.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            if path.is_dir() {
                dirs.push(path);
            } else if path.extension().is_some_and(|e| e == "ron") {
                files.push(path);
            }
        }
    }
    files.sort();
    for path in files {
        match load_scene(Some(&path)) {
            Ok(loaded) => say!(out, "{:<32} {}", path.display(), describe(&loaded.scene)),
            Err(e) => say!(out, "{:<32} invalid: {e}", path.display()),
        }
    }
    emit(&out);
    Ok(())
}

fn check(path: Option<PathBuf>, set: &[String]) -> Result<()> {
    let mut loaded = load(path.as_ref())?;
    apply_overrides(&mut loaded, set)?;
    let scene = &loaded.scene;
    let d = derive(scene);
    let mut schedule = build_schedule(&scene.effects);
    let mut world = World::new();
    schedule
        .initialize(&mut world)
        .map_err(|e| anyhow::anyhow!("schedule does not build: {e:?}"))?;
    let rp = d.droplet.particle_radius_um;
    let rf0 = d.droplet.initial_fixing_radius_um;
    let r = d.droplet.contact_radius_um;
    let mut out = String::new();
    say!(out, "scene `{}` ({}) is valid", scene.name, loaded.origin);
    say!(
        out,
        "schedule, in order: {}",
        system_names(&schedule).join(" -> ")
    );
    say!(out, "derived quantities:");
    say!(
        out,
        "  R_f(0)                      {rf0:.4} um  (R = {r} um, R_f(0)/R = {:.4})",
        rf0 / r
    );
    say!(
        out,
        "  particles                   {} of at most ~{} by random sequential addition (area fraction {:.3})",
        scene.particles.count,
        d.rsa_capacity,
        scene.particles.count as f64 * rp * rp / (d.placement_radius_um * d.placement_radius_um)
    );
    if scene.effects.diffusion {
        say!(
            out,
            "  diffusion step              {:.4e} um = {:.4} r_p",
            d.diffusion_step_um,
            d.diffusion_step_um / rp
        );
    }
    if scene.effects.advection {
        let dt = scene.time_step_s;
        let mid = physics::radial_velocity(0.5 * r, r, 0.0, d.droplet.drying_time_s) * dt;
        let edge = physics::radial_velocity(rf0 - rp, r, 0.0, d.droplet.drying_time_s) * dt;
        say!(
            out,
            "  advection step at t = 0     {mid:.4e} um at r = R/2, {edge:.4e} um = {:.4} r_p at the band",
            edge / rp
        );
    }
    if let Some(diffusion) = scene.diffusion.filter(|_| scene.effects.diffusion) {
        let ordering = (2.0 * rp).powi(2) / diffusion.diffusivity_um2_per_s;
        say!(
            out,
            "  ordering time d_p^2 / D     {ordering:.4} s  (t_max = {} s: {})",
            d.droplet.drying_time_s,
            if d.droplet.drying_time_s > ordering {
                "particles have time to order"
            } else {
                "faster than ordering"
            }
        );
    }
    if let Some(cap) = scene
        .capillary
        .filter(|_| scene.effects.capillary_attraction)
    {
        say!(
            out,
            "  capillary reach R_n         {} um = {:.2} r_p",
            cap.reach_um,
            cap.reach_um / rp
        );
    }
    say!(
        out,
        "  ticks                       {} (dt = {} s)",
        d.total_ticks,
        scene.time_step_s
    );
    say!(
        out,
        "  particle-steps              {:.4e} per repeat, {:.4e} for {} repeats",
        d.total_ticks as f64 * scene.particles.count as f64,
        d.total_ticks as f64 * scene.particles.count as f64 * scene.repeats as f64,
        scene.repeats
    );
    let findings = deposit::studies::validity::assess(scene);
    say!(out, "numerics and the model's domain of validity:");
    for f in &findings {
        say!(
            out,
            "  {} {}",
            if f.warning { "WARNING:" } else { "-" },
            f.text
        );
    }
    let warnings = findings.iter().filter(|f| f.warning).count();
    say!(out, "{warnings} warning(s)");
    emit(&out);
    Ok(())
}
