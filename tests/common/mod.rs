//! Shared helpers of the integration tests: scenes built from named settings
//! ([`SceneBuilder`]), invariant checks, scratch folders and the binary.
#![allow(dead_code, reason = "each test binary uses a part of the helpers")]

use bevy_ecs::prelude::*;
use deposit::engine::grid::OVERLAP_TOLERANCE;
use deposit::model::components::ColourState;
use deposit::scene::ValidScene;
use deposit::sim::Simulation;
use glam::DVec2;

pub mod scene_builder;
pub use scene_builder::SceneBuilder;

/// A scene with the paper's particles, angle and area fraction in a smaller
/// droplet, every effect named in `effects` on (`d`, `a`, `c`).
pub fn small_drop(
    radius_um: f64,
    count: u32,
    drying_time_s: f64,
    time_step_s: f64,
    effects: &str,
) -> SceneBuilder {
    SceneBuilder::new(&format!("small-{effects}"))
        .contact_radius_um(radius_um)
        .drying_time_s(drying_time_s)
        .particles(count, 0.35)
        .effects(effects)
        .diffusion(0.2, deposit::scene::StepConvention::Paper)
        .capillary_reach_um(7.0)
        .time_step_s(time_step_s)
        .seed(11)
        .repeats(2)
        .with(|s| {
            s.outputs.profile_times = vec![0.0, 0.5, 1.0];
            s.outputs.profile_bins = 10;
            s.outputs.front_samples = 100;
        })
}

/// [`small_drop`], loaded.
pub fn small_scene(
    radius_um: f64,
    count: u32,
    drying_time_s: f64,
    time_step_s: f64,
    effects: &str,
) -> ValidScene {
    small_drop(radius_um, count, drying_time_s, time_step_s, effects)
        .parse_as("test scene")
        .unwrap()
}

/// Sets `scene` to `repeats` repeats writing trajectory frames every
/// `every_ticks` ticks in both formats (XYZ and GSD): what the resume and
/// fault tests stop and compare.
pub fn with_trajectories(scene: &mut deposit::scene::Scene, repeats: u32, every_ticks: u64) {
    scene.repeats = repeats;
    scene.outputs.trajectory = Some(deposit::scene::TrajectorySpec {
        every_ticks,
        formats: vec![
            deposit::scene::TrajectoryFormat::Xyz,
            deposit::scene::TrajectoryFormat::Gsd,
        ],
    });
}

/// [`small_scene`] with two species instead of the paper's one size: a
/// third of the particles 0.5 um, the rest 0.25 um (about the paper's area
/// fraction), with Stokes-Einstein diffusivities.
pub fn small_bidisperse_scene(
    radius_um: f64,
    count: u32,
    drying_time_s: f64,
    time_step_s: f64,
    effects: &str,
) -> ValidScene {
    let large = count / 3;
    small_drop(radius_um, count, drying_time_s, time_step_s, effects)
        .species(&[("small", count - large, 0.25), ("large", large, 0.5)])
        .parse_as("test scene")
        .expect("a valid bidisperse scene")
}

/// Positions and states by particle index, read from the ECS components.
pub fn snapshot(world: &mut World) -> (Vec<DVec2>, Vec<ColourState>) {
    let rows = deposit::model::particle::rows_by_id(world);
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row.id.0 as usize, k, "particle indices are 0..N");
    }
    (
        rows.iter().map(|r| r.position.0).collect(),
        rows.iter().map(|r| r.state).collect(),
    )
}

/// Asserts no NaN, no overlap (brute force), nobody beyond `max_radius_um`.
pub fn assert_valid_configuration(
    positions: &[DVec2],
    particle_radius_um: f64,
    max_radius_um: f64,
    when: &str,
) {
    let radii = vec![particle_radius_um; positions.len()];
    let limits = vec![max_radius_um; positions.len()];
    assert_valid_sized_configuration(positions, &radii, &limits, when);
}

/// Asserts no NaN, no overlap at `r_i + r_j` (brute force), and particle
/// `i` no farther than `max_radius_um[i]` from the axis.
pub fn assert_valid_sized_configuration(
    positions: &[DVec2],
    radii_um: &[f64],
    max_radius_um: &[f64],
    when: &str,
) {
    let largest = radii_um.iter().copied().fold(0.0, f64::max);
    for (i, p) in positions.iter().enumerate() {
        assert!(p.is_finite(), "{when}: particle {i} at {p:?}");
        assert!(
            p.length() <= max_radius_um[i],
            "{when}: particle {i} at r = {} > {}",
            p.length(),
            max_radius_um[i]
        );
    }
    // Sort by x for an O(N log N + N k) overlap sweep.
    let mut order: Vec<usize> = (0..positions.len()).collect();
    order.sort_by(|&a, &b| positions[a].x.total_cmp(&positions[b].x));
    for (k, &i) in order.iter().enumerate() {
        for &j in &order[k + 1..] {
            if positions[j].x - positions[i].x >= 2.0 * largest {
                break;
            }
            let contact = (radii_um[i] + radii_um[j]) * (1.0 - OVERLAP_TOLERANCE);
            let d = (positions[i] - positions[j]).length();
            assert!(
                d >= contact,
                "{when}: particles {i} and {j} overlap at distance {d} < {contact}"
            );
        }
    }
}

/// Each particle's radius and its bound, by particle id, read from a world
/// before its first tick: `R_f(0) + r_p` for one size; with several, the
/// largest `R_f,i(0) + r_i` (that of the smallest species), for any species
/// (MODEL.md "Particle sizes": a capillary jump may land a large disc beside
/// a small one beyond its own band).
pub fn radii_and_limits(world: &mut World) -> (Vec<f64>, Vec<f64>) {
    use deposit::model::resources::{Droplet, FixingRadius};
    use deposit::model::species::SpeciesTable;
    let table = world.get_resource::<SpeciesTable>().cloned();
    let droplet = *world.resource::<Droplet>();
    let rf0 = world.resource::<FixingRadius>().radius_um;
    let rows: Vec<(u32, usize)> = deposit::model::particle::rows_by_id(world)
        .iter()
        .map(|r| (r.id.0, r.species.0 as usize))
        .collect();
    let bound = match &table {
        Some(t) => (0..t.len())
            .map(|s| t.fixing_radius_um[s] + t.radius_um[s])
            .fold(0.0, f64::max),
        None => rf0 + droplet.particle_radius_um,
    };
    rows.iter()
        .map(|&(_, s)| match &table {
            Some(t) => (t.radius_um[s], bound),
            None => (droplet.particle_radius_um, bound),
        })
        .unzip()
}

/// Whether the model allows a particle to go from `old` to `new` within one tick.
pub fn allowed_transition(old: ColourState, new: ColourState) -> bool {
    use ColourState::*;
    match (old, new) {
        (a, b) if a == b => true,
        (Red, _) => false,
        (Black, Red) => true,
        (Black, _) => false,
        _ => true,
    }
}

/// Steps a scene's first repeat tick by tick, checking invariants; returns the final states.
pub fn run_checked(loaded: &deposit::scene::ValidScene, check_every: u64) -> Vec<ColourState> {
    let scene = loaded;
    let derived = scene.derived();
    let mut sim = Simulation::new(scene, 5).unwrap();
    let (radii, limits) = radii_and_limits(sim.world_mut());
    let (mut positions, mut states) = snapshot(sim.world_mut());
    assert_eq!(positions.len(), scene.particles.total_count() as usize);
    assert_valid_sized_configuration(&positions, &radii, &limits, "start");
    assert!(states.iter().all(|s| *s == ColourState::Green));
    for tick in 1..=derived.total_ticks {
        sim.step();
        let (new_positions, new_states) = snapshot(sim.world_mut());
        assert_eq!(
            new_positions.len(),
            positions.len(),
            "particle count changed at tick {tick}"
        );
        for i in 0..positions.len() {
            assert!(
                allowed_transition(states[i], new_states[i]),
                "tick {tick}: particle {i} went {:?} -> {:?}",
                states[i],
                new_states[i]
            );
            if states[i] == ColourState::Red {
                assert_eq!(
                    new_positions[i], positions[i],
                    "tick {tick}: red particle {i} moved"
                );
            }
        }
        if tick % check_every == 0 || tick == derived.total_ticks {
            let when = format!("tick {tick}");
            assert_valid_sized_configuration(&new_positions, &radii, &limits, &when);
        }
        positions = new_positions;
        states = new_states;
    }
    states
}

/// Every file of a run folder; `summary.json` without its `performance` (wall
/// time) and `program` (the program of each part) members, and per-repeat `ticks_stepped` removed where asked.
pub fn outputs(
    dir: &std::path::Path,
    drop_ticks_stepped: bool,
) -> std::collections::BTreeMap<String, Vec<u8>> {
    let mut files = std::collections::BTreeMap::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let mut bytes = std::fs::read(&path).unwrap();
        if name == "summary.json" {
            let mut v: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
            let obj = v.as_object_mut().unwrap();
            assert!(obj.remove("performance").is_some());
            // Which program made each part: a resumed run has more parts.
            assert!(obj.remove("program").is_some());
            if drop_ticks_stepped {
                for r in obj["numerics"].as_array_mut().unwrap() {
                    r.as_object_mut().unwrap().remove("ticks_stepped");
                }
            }
            bytes = serde_json::to_vec_pretty(&v).unwrap();
        }
        files.insert(name, bytes);
    }
    files
}

/// Every frame of a GSD trajectory: step, positions, type ids, capture ticks.
pub type GsdFrame = (Vec<u64>, Vec<[f32; 3]>, Vec<u32>, Vec<i64>);

pub fn gsd_frames(path: &std::path::Path) -> Vec<GsdFrame> {
    use hoomd_gsd::file_layer::{GsdFile, Mode};
    let file = GsdFile::open(path, Mode::Read).unwrap();
    (0..file.n_frames())
        .map(|f| {
            (
                file.iter_scalars::<u64>(f, "configuration/step")
                    .unwrap()
                    .collect(),
                file.iter_arrays::<f32, 3>(f, "particles/position")
                    .unwrap()
                    .collect(),
                file.iter_scalars::<u32>(f, "particles/typeid")
                    .unwrap()
                    .collect(),
                file.iter_scalars::<i64>(f, "log/particles/capture_tick")
                    .unwrap()
                    .collect(),
            )
        })
        .collect()
}

/// A fresh path for one test's scratch folder, `deposit-<name>-<pid>` in the
/// system's temporary folder, not yet made (a leftover of an earlier run
/// of that name removed); the test removes the folder when it passes.
pub fn scratch_path(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("deposit-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// [`scratch_path`], made, empty, as a canonical path.
pub fn scratch(name: &str) -> std::path::PathBuf {
    let dir = scratch_path(name);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::canonicalize(dir).unwrap()
}

/// The `deposit` binary with `args`, from the crate's root, not yet started.
pub fn deposit_command(args: &[&str]) -> std::process::Command {
    let mut command = std::process::Command::new(env!("CARGO_BIN_EXE_deposit"));
    command.args(args).current_dir(env!("CARGO_MANIFEST_DIR"));
    command
}

/// The `deposit` binary with `args`, from the crate's root, run to its end.
pub fn deposit(args: &[&str]) -> std::process::Output {
    deposit_command(args).output().unwrap()
}

/// The `deposit` binary with `args`, from the folder `dir`, run to its end.
pub fn deposit_in(dir: &std::path::Path, args: &[&str]) -> std::process::Output {
    deposit_command(args).current_dir(dir).output().unwrap()
}
