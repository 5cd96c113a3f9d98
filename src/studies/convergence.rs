//! `deposit convergence`: what each time step buys and what it costs.
//!
//! For a ladder of time steps the scene is rerun and four error measures are
//! set against the wall time:
//! 1. diffusion: mean squared displacement of a dilute free population after a
//!    fixed time against `2 D t` (or `4 D t`), relative, with its standard error;
//! 2. advection: lone tracers moved by the simulator's own `advect` system,
//!    against [`crate::studies::reference::tracer_scaled_radius`] (adaptive
//!    Dormand-Prince to 1e-12), largest relative radius error, and the observed
//!    order `log2(e(2 dt) / e(dt))`;
//! 3. the whole model: final profile (L1 distance over `rt`), `t_cri / t_max`,
//!    `r_cri / R` and ring packing fraction against the finest time step, each
//!    with the standard error of the difference of the two ensemble means (the
//!    repeat-to-repeat noise floor);
//! 4. statistics: at the scene's own `dt`, the standard error of the same
//!    observables against the number of repeats (and so against run time).

use std::path::Path;
use std::time::Instant;

use anyhow::Result;
use bevy_ecs::prelude::*;
use bevy_ecs::schedule::SingleThreadedExecutor;
use glam::DVec2;

use crate::model::cell_list::CellList;
use crate::model::components::{ColourState, ParticleIndex, Position};
use crate::analysis::ensemble::Stat;
use crate::studies::reference::tracer_scaled_radius;
use crate::model::resources::*;
use crate::sim::run::{RepeatOutput, run_scene};
use crate::scene::Scene;
use crate::sim::setup::{derive, spawn_particles};

/// Default ladder, as multiples of the scene's `dt`.
pub const DEFAULT_FACTORS: [f64; 6] = [8.0, 4.0, 2.0, 1.0, 0.5, 0.25];
/// Release radii `r / R` of the advection tracers.
const TRACER_RELEASE: [f64; 4] = [0.1, 0.2, 0.3, 0.4];
/// Times `t / t_max` at which the tracers are compared.
const TRACER_TIMES: [f64; 4] = [0.2, 0.4, 0.6, 0.8];

/// One row of `convergence.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Which error measure.
    pub measure: String,
    /// Time step, s.
    pub time_step_s: f64,
    /// Repeats behind the number.
    pub repeats: u32,
    /// Wall seconds that produced it.
    pub wall_s: f64,
    /// The error (or standard error, for the `stat_*` measures).
    pub error: f64,
    /// Its standard error, where it is statistical.
    pub uncertainty: Option<f64>,
    /// Observed order of convergence against the next coarser step, where meaningful.
    pub order: Option<f64>,
}

/// Largest relative radius error of lone tracers advected by the simulator's
/// `advect` system with time step `dt`, against the reference trajectories.
pub fn advection_error(scene: &Scene, time_step_s: f64) -> f64 {
    let derived = derive(scene);
    let droplet = derived.droplet;
    let r = droplet.contact_radius_um;
    let total_ticks = (droplet.drying_time_s / time_step_s).round() as u64;
    let mut worst: f64 = 0.0;
    for &rt0 in &TRACER_RELEASE {
        let mut world = World::new();
        world.insert_resource(droplet);
        world.insert_resource(Clock {
            time_step_s,
            tick: 0,
            total_ticks,
        });
        // A band far outside the droplet: the tracer is never captured.
        world.insert_resource(FixingRadius {
            radius_um: 10.0 * r,
            contact_angle_rad: droplet.initial_contact_angle_rad,
            clamped: false,
        });
        world.insert_resource(MoveLimits {
            max_substep_um: scene.numerics.max_substep_rp * droplet.particle_radius_um,
        });
        world.insert_resource(NumericsCounters::default());
        world.insert_resource(TickActivity::default());
        let mut cells = CellList::new(r, droplet.particle_radius_um, 1);
        spawn_particles(
            &mut world,
            &mut cells,
            &[DVec2::new(rt0 * r, 0.0)],
            &[ColourState::Green],
        )
        .expect("one particle fits");
        world.insert_resource(cells);
        let mut schedule = Schedule::default();
        schedule.set_executor(SingleThreadedExecutor::new());
        schedule.add_systems(crate::systems::advect);
        let mut query = world.query::<(&ParticleIndex, &Position)>();
        let mut tick = 0;
        for &fraction in &TRACER_TIMES {
            let target = (fraction * total_ticks as f64).round() as u64;
            while tick < target {
                tick += 1;
                world.resource_mut::<Clock>().tick = tick;
                schedule.run(&mut world);
            }
            let exact_fraction = tick as f64 * time_step_s / droplet.drying_time_s;
            let Some(reference) = tracer_scaled_radius(rt0, exact_fraction) else {
                continue;
            };
            if reference > 0.9 {
                continue;
            }
            let (_, p) = query.single(&world).expect("one tracer");
            let simulated = p.0.length() / r;
            worst = worst.max((simulated - reference).abs() / reference);
        }
    }
    worst
}

/// Relative error of the mean squared displacement after `0.1 t_max` of 2000
/// freely diffusing particles (the scene's `D`, step convention and `dt`, in a
/// droplet so large that neither collisions nor the band play a part), and its
/// standard error. `None` when the scene has no diffusion.
pub fn diffusion_error(scene: &Scene, time_step_s: f64) -> Option<(f64, f64)> {
    let spec = scene.diffusion.filter(|_| scene.effects.diffusion)?;
    let mut dilute = scene.clone();
    dilute.droplet.contact_radius_um = 400.0;
    dilute.particles.count = 2000;
    dilute.effects.advection = false;
    dilute.effects.capillary_attraction = false;
    dilute.droplet.drying_time_s = scene.droplet.drying_time_s * 1e4;
    dilute.time_step_s = time_step_s;
    let ticks = (0.1 * scene.droplet.drying_time_s / time_step_s).round() as u64;
    let mut world = crate::sim::setup::build_world(&dilute, 7).ok()?;
    let mut schedule = crate::systems::schedule::build_schedule(&dilute.effects);
    let start: Vec<DVec2> = world.resource::<CellList>().positions().to_vec();
    for tick in 1..=ticks {
        world.resource_mut::<Clock>().tick = tick;
        schedule.run(&mut world);
    }
    let cells = world.resource::<CellList>();
    let squares: Vec<f64> = start
        .iter()
        .zip(cells.positions())
        .zip(cells.states())
        .filter(|((a, _), s)| a.length() < 380.0 && **s == ColourState::Green)
        .map(|((a, b), _)| (*b - *a).length_squared())
        .collect();
    if squares.len() < 2 {
        return None;
    }
    let stat = Stat::all(squares.iter().copied());
    let expected = spec.step.msd_factor() * spec.diffusivity_um2_per_s * ticks as f64 * time_step_s;
    let se = stat.sd_or_zero() / (stat.n as f64).sqrt();
    Some(((stat.mean - expected).abs() / expected, se / expected))
}

/// The ensemble numbers the whole-model measure compares.
struct ModelRun {
    time_step_s: f64,
    wall_s: f64,
    repeats: Vec<RepeatOutput>,
}

impl ModelRun {
    fn profile(&self) -> Vec<Stat> {
        let bins = self.repeats[0].final_profile.len();
        (0..bins)
            .map(|b| Stat::all(self.repeats.iter().map(|r| r.final_profile[b])))
            .collect()
    }

    fn stat(&self, f: impl Fn(&RepeatOutput) -> Option<f64>) -> Option<Stat> {
        Stat::of(self.repeats.iter().map(f))
    }
}

fn standard_error(s: &Stat) -> f64 {
    s.sd_or_zero() / (s.n as f64).sqrt()
}

/// Runs the whole study.
pub fn study(scene: &Scene, factors: &[f64], repeats: u32, threads: usize) -> Result<Vec<Row>> {
    let mut steps: Vec<f64> = factors.iter().map(|f| f * scene.time_step_s).collect();
    steps.sort_by(|a, b| b.total_cmp(a));
    steps.dedup();
    let mut rows = Vec::new();
    // 2. advection (cheap: one particle).
    let mut previous: Option<f64> = None;
    for &dt in &steps {
        if dt >= scene.droplet.drying_time_s {
            continue;
        }
        let started = Instant::now();
        let error = advection_error(scene, dt);
        let order = previous
            .filter(|p| *p > 0.0 && error > 0.0)
            .map(|p| (p / error).log2());
        rows.push(Row {
            measure: "advection_tracer_rel_error".into(),
            time_step_s: dt,
            repeats: 1,
            wall_s: started.elapsed().as_secs_f64(),
            error,
            uncertainty: None,
            order,
        });
        previous = Some(error);
    }
    // 1. diffusion.
    for &dt in &steps {
        let started = Instant::now();
        if let Some((error, se)) = diffusion_error(scene, dt) {
            rows.push(Row {
                measure: "diffusion_msd_rel_error".into(),
                time_step_s: dt,
                repeats: 1,
                wall_s: started.elapsed().as_secs_f64(),
                error,
                uncertainty: Some(se),
                order: None,
            });
        }
    }
    // 3. the whole model, finest step last.
    let mut runs = Vec::new();
    for &dt in &steps {
        if dt >= scene.droplet.drying_time_s {
            continue;
        }
        let mut s = scene.clone();
        s.time_step_s = dt;
        s.repeats = repeats;
        let (outputs, performance) = run_scene(&s, threads, None, &|_| {})?;
        runs.push(ModelRun {
            time_step_s: dt,
            wall_s: performance.wall_time_s,
            repeats: outputs,
        });
    }
    let finest = runs.last().expect("at least one time step");
    let fine_profile = finest.profile();
    let bin_width = 1.0 / fine_profile.len() as f64;
    type Pick = fn(&RepeatOutput) -> Option<f64>;
    let observables: [(&'static str, Pick); 3] = [
        ("t_cri_abs_error", |r| r.observables.critical_time_fraction),
        ("r_cri_abs_error", |r| r.observables.critical_radius_over_r),
        ("ring_packing_abs_error", |r| {
            r.observables.ring_packing_fraction
        }),
    ];
    for run in &runs[..runs.len() - 1] {
        let profile = run.profile();
        let l1: f64 = profile
            .iter()
            .zip(&fine_profile)
            .map(|(a, b)| (a.mean - b.mean).abs() * bin_width)
            .sum();
        let noise: f64 = profile
            .iter()
            .zip(&fine_profile)
            .map(|(a, b)| {
                (standard_error(a).powi(2) + standard_error(b).powi(2)).sqrt() * bin_width
            })
            .sum();
        rows.push(Row {
            measure: "profile_l1_vs_finest".into(),
            time_step_s: run.time_step_s,
            repeats,
            wall_s: run.wall_s,
            error: l1,
            uncertainty: Some(noise),
            order: None,
        });
        for (name, pick) in observables {
            if let (Some(a), Some(b)) = (run.stat(pick), finest.stat(pick)) {
                rows.push(Row {
                    measure: name.into(),
                    time_step_s: run.time_step_s,
                    repeats,
                    wall_s: run.wall_s,
                    error: (a.mean - b.mean).abs(),
                    uncertainty: Some(
                        (standard_error(&a).powi(2) + standard_error(&b).powi(2)).sqrt(),
                    ),
                    order: None,
                });
            }
        }
    }
    // 4. statistics at the scene's own dt: standard error against repeats.
    if let Some(own) = runs
        .iter()
        .find(|r| (r.time_step_s - scene.time_step_s).abs() <= 1e-12 * scene.time_step_s)
    {
        let per_repeat_s =
            own.repeats.iter().map(|r| r.wall_s).sum::<f64>() / own.repeats.len() as f64;
        let measures: [(&'static str, Pick); 3] = [
            ("stat_se_t_cri", |r| r.observables.critical_time_fraction),
            ("stat_se_r_cri", |r| r.observables.critical_radius_over_r),
            ("stat_se_ring_packing", |r| {
                r.observables.ring_packing_fraction
            }),
        ];
        for (name, pick) in measures {
            if let Some(s) = own.stat(pick).filter(|s| s.n > 1) {
                for n in [1u32, 2, 4, 8, 16, 32, 64] {
                    rows.push(Row {
                        measure: name.into(),
                        time_step_s: own.time_step_s,
                        repeats: n,
                        wall_s: per_repeat_s * n as f64,
                        error: s.sd_or_zero() / (n as f64).sqrt(),
                        uncertainty: None,
                        order: None,
                    });
                }
            }
        }
    }
    Ok(rows)
}

/// Writes `convergence.csv`.
pub fn write_csv(path: &Path, rows: &[Row]) -> Result<()> {
    use std::io::Write;
    let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(
        out,
        "measure,time_step_s,repeats,wall_s,error,uncertainty,order"
    )?;
    for r in rows {
        writeln!(
            out,
            "{},{},{},{},{},{},{}",
            r.measure,
            r.time_step_s,
            r.repeats,
            r.wall_s,
            r.error,
            r.uncertainty.map(|v| v.to_string()).unwrap_or_default(),
            r.order.map(|v| v.to_string()).unwrap_or_default()
        )?;
    }
    out.flush()?;
    Ok(())
}

/// Reads a `convergence.csv` back (to re-plot it without rerunning).
pub fn read_csv(path: &Path) -> Result<Vec<Row>> {
    let text = std::fs::read_to_string(path)?;
    let optional =
        |s: &str| -> Result<Option<f64>> { Ok(if s.is_empty() { None } else { Some(s.parse()?) }) };
    text.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|line| {
            let f: Vec<&str> = line.split(',').collect();
            anyhow::ensure!(
                f.len() == 7,
                "{}: expected 7 columns in {line:?}",
                path.display()
            );
            Ok(Row {
                measure: f[0].to_string(),
                time_step_s: f[1].parse()?,
                repeats: f[2].parse()?,
                wall_s: f[3].parse()?,
                error: f[4].parse()?,
                uncertainty: optional(f[5])?,
                order: optional(f[6])?,
            })
        })
        .collect()
}
