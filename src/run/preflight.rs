//! The pre-flight estimate of a run, before anything is allocated: the grid,
//! the memory of the worlds in flight and of what each finished repeat keeps,
//! the ticks and particle-steps, the threads worth using and the time it
//! should take. `deposit check` prints it; `deposit run` refuses a scene that
//! would not fit in the machine's available memory, naming the field to change.

use crate::scene::ValidScene;

/// Heap bytes of one particle in a world (measured, `BENCHMARKS.md`: 139 at
/// 900k; a margin for the smaller worlds' fixed share).
const WORLD_BYTES_PER_PARTICLE: f64 = 150.0;
/// Bytes per grid cell: one word and one bit of the occupancy bitmap.
const BYTES_PER_CELL: f64 = 4.0 + 1.0 / 8.0;
/// Bytes per domain: its random stream and bookkeeping.
const BYTES_PER_DOMAIN: f64 = 2600.0;
/// Bytes per particle of a kept configuration (position and state, by id).
const BYTES_PER_KEPT_PARTICLE: f64 = 17.0;
/// Bytes per particle a finished repeat keeps besides its configuration:
/// its `|psi6|` (16), component, class and degree (9).
const BYTES_PER_FINISHED_PARTICLE: f64 = 25.0;
/// Bytes of the largest picture being drawn: a density map's pixels (20 B
/// each: colour sums, count, area) and the bitmap (3 B), 1600 pixels a side.
const PICTURE_BYTES: f64 = 23.0 * 1600.0 * 1600.0;
/// Thread-nanoseconds per particle-step of a 9000-particle scene, for the
/// time estimate, with and without the flow and diffusion together (the ten
/// paper runs on 2 threads, `results/paper.md`: 31-43 ns for A, DC and AC,
/// 60-77 ns for AD and ADC).
const NS_PER_STEP_SIMPLE: f64 = 35.0;
const NS_PER_STEP_FLOW_AND_DIFFUSION: f64 = 70.0;
/// The growth of the cost with the particle count when the flow runs, fitted
/// to ADC at 9k and 900k (`docs/SCALING.md`): `61 ns + 0.10 ns sqrt(N_p)`.
fn flow_cost_growth(count: f64) -> f64 {
    (61.0 + 0.10 * count.sqrt()) / (61.0 + 0.10 * 9000f64.sqrt())
}
/// The most threads a run starts, whatever is asked.
pub const MAX_THREADS: usize = 256;

/// What a run of a scene will need.
#[derive(Debug, Clone, PartialEq)]
pub struct Preflight {
    /// Cells of the grid.
    pub cells: f64,
    /// Domains of the most numerous colour: the parallelism of one repeat.
    pub domains_per_colour: f64,
    /// Heap bytes of one repeat's world.
    pub world_bytes: f64,
    /// Heap bytes a finished repeat keeps until the outputs are written.
    pub record_bytes: f64,
    /// Heap bytes of repeat 0's snapshots and animation frames.
    pub pictures_bytes: f64,
    /// Ticks of one repeat.
    pub ticks: u64,
    /// Particle-steps of the whole run.
    pub particle_steps: f64,
    /// Repeats.
    pub repeats: usize,
    /// Estimated thread-nanoseconds per particle-step.
    pub ns_per_step: f64,
}

/// Thread-nanoseconds per particle-step of `scene`, from the measured runs
/// (within about 25% of them on this project's 2-core machine: the paper
/// scenes, and 700 against 885-937 s for `scenes/large/adc-900k-1s.ron`).
fn estimated_ns_per_step(scene: &crate::scene::Scene) -> f64 {
    let e = scene.effects;
    let base = if e.advection && e.diffusion {
        NS_PER_STEP_FLOW_AND_DIFFUSION
    } else {
        NS_PER_STEP_SIMPLE
    };
    if e.advection {
        base * flow_cost_growth(scene.particles.total_count() as f64)
    } else {
        base
    }
}

impl Preflight {
    /// The estimate for `scene` (a validated one).
    pub fn of(scene: &ValidScene) -> Self {
        let derived = scene.derived();
        let cells_per_side = derived.grid.cells_per_side() as f64;
        let cells = cells_per_side * cells_per_side;
        let per_side = derived.domains_per_side;
        let n = scene.particles.total_count() as f64;
        let o = &scene.outputs;
        let kept = n * BYTES_PER_KEPT_PARTICLE;
        let panels = o
            .profile_times
            .len()
            .min(crate::sim::sampler::MAX_EVOLUTION_PANELS);
        let frames =
            o.animation_frames.unwrap_or(0) as f64 + if o.picture { panels as f64 } else { 0.0 };
        // The front along the contact line: the sampler's cells (the red
        // discs', and the copy each sample adds the loose ones to), a flag
        // per particle, and repeat 0's sectors at every sample.
        let droplet = derived.droplet;
        let sectors = crate::analysis::roughness::sector_count(
            droplet.initial_fixing_radius_um,
            2.0 * droplet.particle_radius_um,
        ) as f64;
        let front_cells = (sectors * droplet.initial_fixing_radius_um
            / (2.0 * droplet.particle_radius_um)
            * crate::analysis::roughness::SUBCELLS as f64)
            .min(crate::analysis::roughness::MAX_FRONT_CELLS as f64);
        let angular_front = (o.front_samples as f64 + 1.0) * sectors * 4.0;
        Self {
            cells,
            domains_per_colour: (per_side / 2.0).ceil().powi(2),
            world_bytes: n * WORLD_BYTES_PER_PARTICLE
                + cells * BYTES_PER_CELL
                + per_side * per_side * BYTES_PER_DOMAIN
                + 2.0 * front_cells * 8.0
                + n,
            record_bytes: kept
                + n * BYTES_PER_FINISHED_PARTICLE
                + (o.profile_times.len() as f64 + 1.0) * o.profile_bins as f64 * 8.0
                + (o.front_samples as f64 + 1.0) * 32.0,
            pictures_bytes: frames * kept
                + angular_front
                + if o.picture { PICTURE_BYTES } else { 0.0 },
            ticks: derived.total_ticks,
            particle_steps: n * derived.total_ticks as f64 * scene.repeats as f64,
            repeats: scene.repeats as usize,
            ns_per_step: estimated_ns_per_step(scene),
        }
    }

    /// The threads worth starting for `requested`: no more than the repeats
    /// times the parallelism of one repeat, nor than [`MAX_THREADS`].
    pub fn threads(&self, requested: usize) -> usize {
        let work = self.repeats as f64 * self.domains_per_colour.max(1.0);
        requested
            .clamp(1, MAX_THREADS)
            .min(work.min(MAX_THREADS as f64) as usize)
    }

    /// Peak heap bytes of a run on `threads` threads: the worlds in flight,
    /// every repeat's record, and repeat 0's pictures.
    pub fn peak_bytes(&self, threads: usize) -> f64 {
        let in_flight = threads.min(self.repeats).max(1) as f64;
        in_flight * self.world_bytes + self.repeats as f64 * self.record_bytes + self.pictures_bytes
    }

    /// About how long the run takes on `threads` threads, s.
    pub fn estimated_seconds(&self, threads: usize) -> f64 {
        self.particle_steps * self.ns_per_step * 1e-9 / threads.max(1) as f64
    }

    /// `Err` with the numbers and the field to change when the run would
    /// need more than `available_bytes`.
    pub fn fits(&self, threads: usize, available_bytes: f64) -> Result<(), String> {
        let need = self.peak_bytes(threads);
        if need <= available_bytes {
            return Ok(());
        }
        let in_flight = threads.min(self.repeats).max(1) as f64;
        let parts = [
            (
                in_flight * self.cells * BYTES_PER_CELL,
                "the grid covers the droplet in cells of about r_p: lower droplet.contact_radius_um or raise particles.radius_um",
            ),
            (
                in_flight * (self.world_bytes - self.cells * BYTES_PER_CELL),
                if self.repeats > 1 {
                    "lower particles.count, or run fewer repeats at once (--threads)"
                } else {
                    "lower particles.count"
                },
            ),
            (
                self.repeats as f64 * self.record_bytes,
                "each repeat keeps its final configuration, profiles and front until the end: lower repeats, outputs.front_samples or outputs.profile_bins",
            ),
            (
                self.pictures_bytes,
                "repeat 0 keeps a configuration per picture: lower outputs.animation_frames or the number of outputs.profile_times",
            ),
        ];
        let (_, advice) = parts
            .iter()
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .expect("four parts");
        Err(format!(
            "this run needs about {} of memory ({:.3e} grid cells, {} per world, {} per repeat kept) but {} are available; {advice}",
            bytes(need),
            self.cells,
            bytes(self.world_bytes),
            bytes(self.record_bytes),
            bytes(available_bytes)
        ))
    }
}

/// Refuses a scene whose one world would not fit in the memory available
/// (a Python `Simulation`: one repeat stepped alone, nothing kept beside
/// it), with the numbers and the field to change; `Ok` when the memory
/// available is unknown.
pub fn check_one_world(scene: &ValidScene) -> Result<(), String> {
    let one = Preflight {
        repeats: 1,
        record_bytes: 0.0,
        pictures_bytes: 0.0,
        ..Preflight::of(scene)
    };
    match available_memory_bytes() {
        Some(available) => one.fits(1, available),
        None => Ok(()),
    }
}

/// A byte count with a unit.
pub fn bytes(b: f64) -> String {
    let units = ["B", "kB", "MB", "GB", "TB", "PB"];
    let mut v = b;
    let mut k = 0;
    while v >= 1000.0 && k + 1 < units.len() {
        v /= 1000.0;
        k += 1;
    }
    format!("{v:.3} {}", units[k])
}

/// The memory this process may still take, bytes, if known: the least of
/// the machine's available memory (`MemAvailable`), what its control
/// group's limit leaves (a batch node's: cgroup v2 `memory.max` less
/// `memory.current`, or v1's `limit_in_bytes` less `usage_in_bytes`), and
/// what its address-space limit (`ulimit -v`, RLIMIT_AS) leaves above its
/// current size.
pub fn available_memory_bytes() -> Option<f64> {
    [
        machine_available(),
        cgroup_available(),
        address_space_available(),
    ]
    .into_iter()
    .flatten()
    .reduce(f64::min)
}

/// A number from the first whitespace-separated word of a small system file.
fn read_number(path: &str) -> Option<f64> {
    let text = std::fs::read_to_string(path).ok()?;
    text.split_whitespace().next()?.parse().ok()
}

/// `MemAvailable` of `/proc/meminfo`, bytes.
fn machine_available() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0)
}

/// What the process's control group's memory limit leaves, bytes.
fn cgroup_available() -> Option<f64> {
    let own = std::fs::read_to_string("/proc/self/cgroup").ok()?;
    // cgroup v2: the line "0::/path".
    if let Some(path) = own.lines().find_map(|l| l.strip_prefix("0::")) {
        let dir = format!("/sys/fs/cgroup{}", path.trim_end_matches('/'));
        if let Some(limit) = read_number(&format!("{dir}/memory.max")) {
            let used = read_number(&format!("{dir}/memory.current")).unwrap_or(0.0);
            return Some((limit - used).max(0.0));
        }
    }
    // cgroup v1: a "memory" controller line "N:memory:/path".
    let path = own.lines().find_map(|l| {
        let mut parts = l.splitn(3, ':');
        let (_, controllers, path) = (parts.next()?, parts.next()?, parts.next()?);
        controllers
            .split(',')
            .any(|c| c == "memory")
            .then_some(path)
    })?;
    let dir = format!("/sys/fs/cgroup/memory{}", path.trim_end_matches('/'));
    let limit = read_number(&format!("{dir}/memory.limit_in_bytes"))?;
    // An unlimited v1 group reports a huge number (about 2^63).
    if limit > 1e18 {
        return None;
    }
    let used = read_number(&format!("{dir}/memory.usage_in_bytes")).unwrap_or(0.0);
    Some((limit - used).max(0.0))
}

/// What the address-space limit leaves above the process's current size,
/// bytes (from `/proc/self/limits` and `VmSize` of `/proc/self/status`).
fn address_space_available() -> Option<f64> {
    let limits = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = limits
        .lines()
        .find(|l| l.starts_with("Max address space"))?;
    let soft: f64 = line.split_whitespace().nth(3)?.parse().ok()?;
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let size_kb: f64 = status
        .lines()
        .find(|l| l.starts_with("VmSize:"))?
        .split_whitespace()
        .nth(1)?
        .parse()
        .ok()?;
    // Each worker thread reserves its stack (2 MiB, Rust's default) too.
    Some((soft - size_kb * 1024.0 - 64.0 * 2.0 * 1048576.0).max(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{apply_overrides, load_scene};

    fn scene_with(sets: &[&str]) -> ValidScene {
        let mut loaded = load_scene(None).unwrap();
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        apply_overrides(&mut loaded, &sets).unwrap();
        loaded
    }

    #[test]
    fn a_huge_sparse_droplet_is_refused_for_its_grid() {
        let p = Preflight::of(&scene_with(&[
            "droplet.contact_radius_um=10000",
            "particles.count=10",
            "repeats=1",
        ]));
        // (2 R / (sqrt 2 r_p))^2 ~ 8e8 cells, about 3.3 GB.
        assert!(p.cells > 7e8, "{}", p.cells);
        let e = p.fits(1, 2e9).unwrap_err();
        assert!(e.contains("droplet.contact_radius_um"), "{e}");
        assert!(
            Preflight::of(&load_scene(None).unwrap())
                .fits(2, 2e9)
                .is_ok()
        );
    }

    #[test]
    fn the_time_estimate_follows_the_measured_costs() {
        let scene = |name: &str| {
            load_scene(Some(std::path::Path::new(&format!("scenes/{name}.ron")))).unwrap()
        };
        // 10 repeats on 2 threads: measured 32 s (ADC 1 s) and 14 s (A 1 s).
        let adc = Preflight::of(&scene("paper/adc-1s")).estimated_seconds(2);
        let a = Preflight::of(&scene("paper/a-1s")).estimated_seconds(2);
        assert!((25.0..40.0).contains(&adc), "{adc}");
        assert!((11.0..18.0).contains(&a), "{a}");
        // One repeat of 900k on 2 threads: measured 885-937 s.
        let large = Preflight::of(&scene("large/adc-900k-1s")).estimated_seconds(2);
        assert!((600.0..1000.0).contains(&large), "{large}");
    }

    #[test]
    fn threads_are_capped_at_the_work() {
        let scene = load_scene(None).unwrap();
        // The default scene (R = 30 um): 2 repeats of 4 domains per colour
        // (4 x 4 domains of at least 16 um).
        let p = Preflight::of(&scene);
        assert_eq!(p.domains_per_colour, 4.0);
        assert_eq!(p.threads(100_000), 8);
        assert_eq!(p.threads(3), 3);
        assert_eq!(p.threads(0), 1);
        // A drop of one domain: the repeats are all the work.
        let small = scene
            .with(|s| {
                s.droplet.contact_radius_um = 12.0;
                s.particles.count = 10;
            })
            .unwrap();
        assert_eq!(Preflight::of(&small).threads(100_000), 2);
    }
}
