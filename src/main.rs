//! `deposit` command line: parses the arguments with clap and dispatches to
//! the library; every report is built there and only printed here.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};

use deposit::io::progress::Progress;
use deposit::io::report::plural;
use deposit::io::run_folder::default_out_dir;
use deposit::scene::{
    Effect, LoadedScene, TrajectoryFormat, TrajectorySpec, apply_overrides, describe, disable,
    load_scene,
};
use deposit::sim::control::{EXIT_INTERRUPTED, Interrupted, RunControl};
use deposit::sim::repeats::{AlreadyFinished, resume_folder};

/// The bench build counts heap bytes (`--features heap-profile`); the shipped
/// binary uses the system allocator untouched.
#[cfg(feature = "heap-profile")]
#[global_allocator]
static ALLOCATOR: deposit::studies::alloc_counter::CountingAllocator =
    deposit::studies::alloc_counter::CountingAllocator;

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
    /// Take up a run that stopped early (signal, --walltime) or crashed, from
    /// the temporary folder it left (`.<name>.partial-<pid>`); its outputs go
    /// where the run was to put them, exactly as if it had never stopped.
    Resume {
        /// The folder the stopped run left.
        dir: PathBuf,
        #[command(flatten)]
        limits: LimitArgs,
        /// Worker threads (default: all cores). Results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Validate a scene and print the schedule and derived quantities, without running it.
    Check {
        /// Scene file (RON); the built-in default scene when omitted.
        scene: Option<PathBuf>,
        /// Override a field: `--set droplet.drying_time_s=2.5` (value in RON; repeatable).
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
        /// Print the scene with every default filled in (RON, loadable), instead of the report.
        #[arg(long)]
        print_scene: bool,
    },
    /// List every number summary.json and sweep.csv carry: its key, unit,
    /// meaning and the MODEL.md section that defines it (Markdown).
    Observables,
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
        /// Take up the stopped sweep in --out (default runs/<name>): finished
        /// points are kept, stopped ones resumed, the others run.
        #[arg(long)]
        resume: bool,
        #[command(flatten)]
        limits: LimitArgs,
    },
    /// Merge the finished points of a sweep folder (local, or a row project)
    /// into sweep.csv and sweep.png.
    Collect {
        /// The project folder (holding workflow.toml and sweep.ron).
        dir: PathBuf,
        /// Only these points (row passes the directories of the action's group).
        points: Vec<String>,
    },
    /// Rerun a scene at a ladder of time steps: error against run time.
    Convergence(ConvergenceArgs),
    /// Compare two runs (or two folders of runs, matched by name) observable by
    /// observable, in units of the combined standard error (prints Markdown).
    Compare {
        /// First run folder, or folder of run folders.
        first: PathBuf,
        /// Second run folder, or folder of run folders.
        second: PathBuf,
        /// Also write the table to this file.
        #[arg(long)]
        write: Option<PathBuf>,
    },
    /// Measure a deposit as a run measures its own: a run folder, a run's
    /// particles-<k>.csv, a table of centres (x_um, y_um; or trackpy's x, y
    /// in pixels with --pixel-um; CSV or TSV), or a frame of a .xyz or .gsd
    /// trajectory.
    Analyse {
        /// A file of particle centres, or a run folder.
        path: PathBuf,
        /// Radius of every particle, um, when the file has no radius_um column.
        #[arg(long)]
        radius_um: Option<f64>,
        /// Micrometres per pixel, for coordinates in pixels (trackpy's x, y).
        #[arg(long)]
        pixel_um: Option<f64>,
        /// The frame to take: of trackpy's frame column, or of a trajectory
        /// (default: the last).
        #[arg(long)]
        frame: Option<u64>,
        /// Centre of the deposit, um (default: a run's droplet axis, or
        /// estimated from the outermost discs).
        #[arg(long, value_name = "X,Y", value_parser = parse_point)]
        centre: Option<glam::DVec2>,
        /// The contact line's radius R, um (default: a run's, or the
        /// outermost disc's edge).
        #[arg(long)]
        contact_radius_um: Option<f64>,
        /// Discs touch within F (r_i + r_j); the report suggests F from the
        /// pair distribution when located positions need more.
        #[arg(long, value_name = "F", default_value_t = deposit::analysis::morphology::CONTACT_FACTOR)]
        contact_factor: f64,
        /// Bins of the radial density profile.
        #[arg(long, default_value_t = 20)]
        bins: usize,
        /// Also write the tables and pictures here (analysis.txt, ...).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Replace --out if it is an earlier analysis folder.
        #[arg(long)]
        force: bool,
    },
    /// The validation page: exact checks (rerun) and the comparisons with the
    /// paper (from results/paper), as Markdown.
    Validate {
        /// The committed paper runs.
        #[arg(long, default_value = "results/paper")]
        results: PathBuf,
        /// Also write the page to this file (e.g. results/validation.md).
        #[arg(long)]
        write: Option<PathBuf>,
    },
    /// Measure throughput, scaling, memory and parallel speed-up (prints Markdown).
    Bench {
        /// Shorten every part (a smoke test, not a measurement).
        #[arg(long)]
        quick: bool,
        /// Largest system of the scaling series and the large scenes (9000,
        /// 90000, 900000 or 9000000).
        #[arg(long, default_value_t = 9_000_000)]
        max_particles: u32,
        /// Run the large scenes of scenes/large/ to the end (the 9M one takes
        /// about an hour) instead of their first ticks.
        #[arg(long)]
        full_large: bool,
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
    /// Replace the output folder if it is an earlier output folder of deposit
    /// (nothing else is ever replaced).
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

    /// The worker threads: as asked, or all cores.
    fn threads(&self) -> usize {
        self.threads
            .unwrap_or_else(|| {
                std::thread::available_parallelism()
                    .map(|n| n.get())
                    .unwrap_or(1)
            })
            .max(1)
    }
}

/// When a long run stops on its own and how often it saves itself. No
/// `Default`: clap's attributes are the one source of its defaults, and the
/// bare `deposit` is parsed as `deposit run` to get them.
#[derive(clap::Args)]
struct LimitArgs {
    /// Stop cleanly with a checkpoint after this much wall time (HH:MM:SS,
    /// MM:SS or seconds), exiting with code 75; give a few minutes less than
    /// the batch job's limit. `deposit resume` goes on.
    #[arg(long, value_name = "HH:MM:SS", value_parser = deposit::sim::control::parse_wall_time)]
    walltime: Option<std::time::Duration>,
    /// Checkpoint every repeat in progress this often (HH:MM:SS, MM:SS or
    /// seconds of wall time), so that a crash loses at most this much.
    #[arg(long, value_name = "HH:MM:SS", default_value = "10:00", value_parser = deposit::sim::control::parse_wall_time)]
    checkpoint_every: std::time::Duration,
    /// Off a terminal (a batch job's log), print a progress line this often.
    #[arg(long, value_name = "HH:MM:SS", default_value = "1:00", value_parser = deposit::sim::control::parse_wall_time)]
    progress_every: std::time::Duration,
    /// When another process works in the stopped run to be resumed, wait
    /// for it to end instead of refusing (then go on, or, if it finished
    /// the run, exit 0 with nothing to do).
    #[arg(long)]
    wait: bool,
}

impl LimitArgs {
    /// The run control: these limits, and a stop on SIGINT or SIGTERM (a
    /// second one ends the process at once).
    fn control(&self) -> Result<RunControl> {
        let control = RunControl {
            deadline: self.walltime.map(|w| std::time::Instant::now() + w),
            checkpoint_every: Some(self.checkpoint_every),
            wait_for_folder: self.wait,
            ..RunControl::default()
        };
        for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
            signal_hook::flag::register_conditional_shutdown(
                signal,
                130,
                control.stop_requested.clone(),
            )
            .context("cannot install the signal handler")?;
            signal_hook::flag::register(signal, control.stop_requested.clone())
                .context("cannot install the signal handler")?;
        }
        Ok(control)
    }
}

/// An effect, as named by `--without`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum EffectArg {
    /// Brownian motion.
    Diffusion,
    /// Capillary flow.
    Advection,
    /// Capillary attraction.
    Capillary,
}

impl From<EffectArg> for Effect {
    fn from(arg: EffectArg) -> Self {
        match arg {
            EffectArg::Diffusion => Effect::Diffusion,
            EffectArg::Advection => Effect::Advection,
            EffectArg::Capillary => Effect::Capillary,
        }
    }
}

/// No `Default` (see [`LimitArgs`]).
#[derive(clap::Args)]
struct RunArgs {
    /// Scene file (RON); the built-in default scene when omitted.
    scene: Option<PathBuf>,
    #[command(flatten)]
    output: OutputArgs,
    #[command(flatten)]
    limits: LimitArgs,
    /// If a stopped run of the same scene and target is waiting beside
    /// --out, take it up instead of starting again (so that one command in a
    /// job script or a row workflow starts or continues a run).
    #[arg(long)]
    resume: bool,
    /// Number of repeats (overrides the scene).
    #[arg(long)]
    repeats: Option<u32>,
    /// Base seed (overrides the scene).
    #[arg(long)]
    seed: Option<u64>,
    /// Switch an effect off (repeatable).
    #[arg(long, value_enum)]
    without: Vec<EffectArg>,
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

/// Parses the command line and dispatches, one arm per subcommand (longer
/// than a screen only because there are that many subcommands).
fn main() -> ExitCode {
    let cli = Cli::parse();
    let command = cli.command.unwrap_or_else(bare_command);
    let result = match command {
        Command::Run(args) => run(args),
        Command::Check {
            scene,
            set,
            print_scene,
        } => check(scene, &set, print_scene),
        Command::Observables => {
            emit(&deposit::analysis::catalogue::markdown());
            Ok(())
        }
        Command::Resume {
            dir,
            limits,
            threads,
        } => resume(&dir, &limits, threads),
        Command::Scenes => scenes(),
        Command::Sweep {
            sweep,
            output,
            workspace,
            set,
            resume,
            limits,
        } => run_sweep(sweep, &output, workspace, &set, resume, &limits),
        Command::Collect { dir, points } => {
            deposit::studies::sweep::collect(&dir, &points).map(|_| {
                emit(&format!(
                    "collected {} into {}\n",
                    dir.display(),
                    dir.join("sweep.csv").display()
                ));
            })
        }
        Command::Convergence(args) => convergence(args),
        Command::Validate { results, write } => validate(&results, write),
        Command::Analyse {
            path,
            radius_um,
            pixel_um,
            frame,
            centre,
            contact_radius_um,
            contact_factor,
            bins,
            out,
            force,
        } => {
            let options = deposit::studies::analyse::AnalyseOptions {
                read: deposit::io::deposit_file::ReadOptions {
                    radius_um,
                    pixel_um,
                    frame,
                },
                centre,
                contact_radius_um,
                contact_factor,
                profile_bins: bins,
            };
            analyse(&path, &options, out.as_deref(), force)
        }
        Command::Compare {
            first,
            second,
            write,
        } => compare(&first, &second, write),
        Command::Bench {
            quick,
            max_particles,
            full_large,
            write,
        } => bench(
            deposit::studies::bench::BenchOptions {
                quick,
                max_particles,
                full_large,
            },
            write,
        ),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e)
            if e.downcast_ref::<Interrupted>().is_some()
                || e.downcast_ref::<deposit::studies::sweep::SweepStopped>()
                    .is_some() =>
        {
            eprintln!("{e:#}");
            ExitCode::from(EXIT_INTERRUPTED as u8)
        }
        Err(e) if e.downcast_ref::<AlreadyFinished>().is_some() => {
            eprintln!("{e:#}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// What the bare `deposit` runs: exactly `deposit run`, parsed by clap so
/// that both forms take their defaults from the same attributes.
fn bare_command() -> Command {
    let program = std::env::args_os()
        .next()
        .unwrap_or_else(|| "deposit".into());
    Cli::parse_from([program, "run".into()])
        .command
        .expect("`run` is a subcommand")
}

/// Writes to standard output, ignoring a closed pipe (`deposit check x | head`).
fn emit(text: &str) {
    use std::io::Write;
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
}

fn load(path: Option<&PathBuf>) -> Result<LoadedScene> {
    Ok(load_scene(path.map(|p| p.as_path()))?)
}

fn compare(
    first: &std::path::Path,
    second: &std::path::Path,
    write: Option<PathBuf>,
) -> Result<()> {
    use deposit::studies::compare::{compare_runs, pairs, report};
    let mut rows = Vec::new();
    for (scene, a, b) in pairs(first, second)? {
        rows.extend(compare_runs(&scene, &a, &b)?);
    }
    let (table, all_pass) = report(
        &rows,
        &first.display().to_string(),
        &second.display().to_string(),
    );
    emit(&table);
    if let Some(path) = write {
        std::fs::write(&path, &table)
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    anyhow::ensure!(
        all_pass,
        "some observables differ by 3 standard errors or more (FAIL rows above)"
    );
    Ok(())
}

fn validate(results: &std::path::Path, write: Option<PathBuf>) -> Result<()> {
    let page = deposit::studies::validation::page(results)?;
    emit(&page.text);
    if let Some(path) = write {
        std::fs::write(&path, &page.text)
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    anyhow::ensure!(
        page.failed == 0,
        "{} of the checks above fail (rows marked fail)",
        page.failed
    );
    Ok(())
}

fn bench(options: deposit::studies::bench::BenchOptions, write: Option<PathBuf>) -> Result<()> {
    let report = deposit::studies::bench::run(options)?;
    emit(&report);
    if let Some(path) = write {
        deposit::studies::bench::write_into_document(&path, &report)?;
    }
    Ok(())
}

fn convergence(args: ConvergenceArgs) -> Result<()> {
    use deposit::io::run_folder::{FolderKind, RunFolder};
    use deposit::studies::convergence::{
        DEFAULT_FACTORS, convergence_table, read_csv, study, write_csv, write_png,
    };
    if let Some(csv) = &args.replot {
        let rows = read_csv(csv)?;
        if rows.is_empty() {
            anyhow::bail!(
                "{}: no rows to plot (the header alone, or an empty file)",
                csv.display()
            );
        }
        let png = csv.with_file_name("convergence.png");
        if png.exists() && !args.output.force {
            anyhow::bail!(
                "{} exists; pass --force to replace it with the re-plot",
                png.display()
            );
        }
        write_png(&png, "error against run time", &rows)?;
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
    // The folder is claimed before the study runs, so that a bad --out fails at once.
    let folder = RunFolder::create(&target, output.force, FolderKind::Convergence)?;
    let rows = study(scene, &factors, repeats, output.threads())?;
    write_csv(&folder.file("convergence.csv"), &rows)?;
    write_png(
        &folder.file("convergence.png"),
        &format!(
            "{}: error against run time ({repeats} repeats per dt)",
            scene.name
        ),
        &rows,
    )?;
    let dir = folder.commit()?;
    emit(&convergence_table(&scene.name, &dir, &rows));
    Ok(())
}

/// The scene of `deposit run`, with every command-line change applied and
/// validated.
fn run_scene(args: &RunArgs) -> Result<LoadedScene> {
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
            .unwrap_or_else(TrajectoryFormat::both);
        loaded.scene.outputs.trajectory = Some(TrajectorySpec {
            every_ticks,
            formats,
        });
    }
    if let Some(frames) = args.animate {
        loaded.scene.outputs.animation_frames = Some(frames);
    }
    for effect in &args.without {
        disable(&mut loaded.scene, (*effect).into());
    }
    loaded
        .revalidate()
        .context("after command-line overrides")?;
    Ok(loaded)
}

fn run(args: RunArgs) -> Result<()> {
    use deposit::sim::launch::{Launch, Start};
    let loaded = run_scene(&args)?;
    let scene = &loaded.scene;
    let target = args.output.target(&scene.name);
    let threads = args.output.threads();
    let control = args.limits.control()?;
    let launch = Launch {
        scene,
        target: &target,
        threads,
        force: args.output.force,
        resume: args.resume,
        control: &control,
    };
    if let Start::Resumed(dir) = launch.start()? {
        return resume(&dir, &args.limits, args.output.threads);
    }
    for note in launch.notes() {
        eprintln!("{note}");
    }
    let total = deposit::scene::derive(scene).total_ticks * scene.repeats as u64;
    // The threads the run will use: no more than its repeats and domains.
    let used = deposit::sim::preflight::Preflight::of(scene).threads(threads);
    let bar = Progress::new(
        total,
        format!(
            "{}: {} on {}",
            scene.name,
            plural(scene.repeats as usize, "repeat"),
            plural(used, "thread")
        ),
        args.limits.progress_every,
        false,
    );
    let (dir, ensemble) = launch
        .run(&|ticks: u64| bar.add(ticks))
        .map_err(|e| match e.downcast_ref::<Interrupted>() {
            Some(_) => e,
            None => e.context(format!("scene {}", loaded.origin)),
        })?;
    bar.finish();
    emit(&deposit::io::report::run_summary(
        &loaded.origin,
        &ensemble.summary,
        &dir,
    ));
    Ok(())
}

fn parse_point(text: &str) -> Result<glam::DVec2, String> {
    let parts: Vec<f64> = text
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("`{text}` is not X,Y in um"))?;
    match parts[..] {
        [x, y] if x.is_finite() && y.is_finite() => Ok(glam::DVec2::new(x, y)),
        _ => Err(format!("`{text}` is not X,Y in um")),
    }
}

fn analyse(
    path: &std::path::Path,
    options: &deposit::studies::analyse::AnalyseOptions,
    out: Option<&std::path::Path>,
    force: bool,
) -> Result<()> {
    use deposit::studies::analyse::{analyse_path, report, write_outputs};
    let positive = |v: Option<f64>| v.is_none_or(|v| v.is_finite() && v > 0.0);
    anyhow::ensure!(
        positive(options.read.radius_um)
            && positive(options.read.pixel_um)
            && positive(options.contact_radius_um),
        "--radius-um, --pixel-um and --contact-radius-um must be positive numbers of um"
    );
    anyhow::ensure!(
        (2..=10_000).contains(&options.profile_bins),
        "--bins {}: must lie in 2..=10000",
        options.profile_bins
    );
    let analysed = analyse_path(path, options)?;
    let text: String = analysed.iter().map(report).collect();
    emit(&text);
    if let Some(out) = out {
        let dir = write_outputs(out, force, &analysed, &text)?;
        emit(&format!("written to {}\n", dir.display()));
    }
    Ok(())
}

fn resume(dir: &std::path::Path, limits: &LimitArgs, threads: Option<usize>) -> Result<()> {
    let threads = OutputArgs {
        threads,
        ..OutputArgs::default()
    }
    .threads();
    let control = limits.control()?;
    let scene = deposit::sim::repeats::stopped_run_scene(dir)?;
    let total = deposit::scene::derive(&scene).total_ticks * scene.repeats as u64;
    let bar = Progress::new(
        total,
        format!(
            "{}: resumed on {}",
            scene.name,
            plural(
                deposit::sim::preflight::Preflight::of(&scene).threads(threads),
                "thread"
            )
        ),
        limits.progress_every,
        true,
    );
    let progress = |ticks: u64| bar.add(ticks);
    let (out, ensemble) = resume_folder(dir, threads, &control, &progress)?;
    bar.finish();
    emit(&deposit::io::report::run_summary(
        &dir.display().to_string(),
        &ensemble.summary,
        &out,
    ));
    Ok(())
}

fn run_sweep(
    path: PathBuf,
    output: &OutputArgs,
    workspace: Option<PathBuf>,
    set: &[String],
    resume: bool,
    limits: &LimitArgs,
) -> Result<()> {
    use deposit::studies::sweep::{LocalSweep, load_with, run_local, write_workspace};
    let loaded = load_with(&path, set)?;
    let count = loaded.points.len();
    if let Some(dir) = workspace {
        let exe = std::env::current_exe()?;
        write_workspace(&loaded, &dir, &exe)?;
        emit(&format!(
            "wrote a row project with {count} points to {}: `cd {} && row submit` runs them on the cluster, `deposit collect {}` merges them\n",
            dir.display(),
            dir.display(),
            dir.display()
        ));
        return Ok(());
    }
    // A resumed sweep without --out is the one in runs/<name> itself.
    let out = match (&output.out, resume) {
        (None, true) => std::path::Path::new("runs").join(&loaded.sweep.name),
        _ => output.target(&loaded.sweep.name),
    };
    let control = limits.control()?;
    let options = LocalSweep {
        out: &out,
        threads: output.threads(),
        force: output.force,
        resume,
        control: &control,
        progress_every: limits.progress_every,
    };
    let dir = run_local(&loaded, &options)?;
    emit(&format!(
        "sweep of {count} points written to {} (sweep.csv, sweep.png)\n",
        dir.display()
    ));
    Ok(())
}

fn scenes() -> Result<()> {
    let mut out = format!(
        "{:<32} {}\n",
        "(built-in, `deposit run`)",
        describe(&load_scene(None)?.scene)
    );
    for (path, loaded) in deposit::scene::load::scenes_under(std::path::Path::new("scenes")) {
        let line = match loaded {
            Ok(loaded) => describe(&loaded.scene),
            Err(e) => format!("invalid: {e}"),
        };
        out.push_str(&format!("{:<32} {line}\n", path.display()));
    }
    emit(&out);
    Ok(())
}

fn check(path: Option<PathBuf>, set: &[String], print_scene: bool) -> Result<()> {
    let mut loaded = load(path.as_ref())?;
    apply_overrides(&mut loaded, set)?;
    match print_scene {
        true => emit(&(deposit::scene::to_ron_full(&loaded.scene) + "\n")),
        false => emit(&deposit::studies::check::report(&loaded)?),
    }
    Ok(())
}
