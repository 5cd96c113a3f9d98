//! The tick loop allocates nothing: after a warm-up, running the full schedule
//! (every effect combination, one size and two, the vertical, on one and on two threads, as runs do inside
//! their thread pool) for many ticks performs zero heap allocations.
//!
//! The counter is the process's, so nothing else may allocate while it
//! counts: this test has its own `main` (`harness = false` in Cargo.toml).
//! Under libtest, a test running over 60 s (this one, on a loaded machine)
//! makes the harness's main thread format its "running for over 60
//! seconds" line and list the test, two allocations counted as the tick
//! loop's (found with a backtrace in the allocator, 2026-12-24: the test
//! failed 2 runs in 8 with "1 allocations" while a second job loaded the
//! host).

mod common;

use deposit::sim::Simulation;
use deposit::studies::alloc_counter::{CountingAllocator, allocations};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

/// This test's name, as libtest would list it.
const NAME: &str = "ticks_do_not_allocate";

/// Runs the test unless the arguments `cargo test` passes on say otherwise,
/// read as libtest reads them: `--list` lists it; it is skipped by a filter
/// that its name does not contain (equal to, with `--exact`), by a `--skip`
/// that it contains, and by `--ignored` (it is not an ignored test).
fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "--list") {
        println!("{NAME}: test");
        return;
    }
    if !chosen(&args) {
        println!("no_alloc: 0 tests run ({NAME} filtered out)");
        return;
    }
    ticks_do_not_allocate();
    println!("no_alloc: {NAME} ... ok");
}

/// Whether libtest's arguments `args` choose this test.
fn chosen(args: &[String]) -> bool {
    // libtest's options that take a value as the next argument.
    const WITH_VALUE: [&str; 7] = [
        "--test-threads",
        "--skip",
        "--color",
        "--format",
        "--logfile",
        "--shuffle-seed",
        "-Z",
    ];
    let exact = args.iter().any(|a| a == "--exact");
    let matches = |f: &str| if exact { NAME == f } else { NAME.contains(f) };
    let (mut filters, mut skipped) = (Vec::new(), false);
    let mut rest = args.iter();
    while let Some(arg) = rest.next() {
        if WITH_VALUE.contains(&arg.as_str()) {
            let value = rest.next().map_or("", String::as_str);
            skipped |= arg == "--skip" && matches(value);
        } else if let Some(value) = arg.strip_prefix("--skip=") {
            skipped |= matches(value);
        } else if arg == "--ignored" {
            return false;
        } else if !arg.starts_with('-') {
            filters.push(arg.as_str());
        }
    }
    !skipped && (filters.is_empty() || filters.iter().any(|f| matches(f)))
}

fn ticks_do_not_allocate() {
    for threads in [1, 2] {
        // A fresh pool: its scheduler's one-off growth falls in the warm-up.
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            // One domain (R = 20 um) and nine (R = 60 um).
            for (radius, count) in [(20.0, 700), (60.0, 3000)] {
                for effects in ["adc", "a", "dc", "adc with sizes", "adc vertical", "adc passing over"] {
                    let scene = if effects.ends_with("sizes") {
                        common::small_bidisperse_scene(radius + 10.0, count, 1.0, 1e-4, "adc")
                    } else if effects.ends_with("vertical") {
                        vertical_scene(radius, count, false)
                    } else if effects.ends_with("over") {
                        vertical_scene(radius, count, true)
                    } else {
                        common::small_scene(radius, count, 1.0, 1e-4, effects)
                    };
                    let mut sim = Simulation::new(&scene, 3).unwrap();
                    sim.step_to(100);
                    let before = allocations();
                    sim.step_to(2100);
                    let during = allocations() - before;
                    assert_eq!(
                        during, 0,
                        "{threads} threads, R = {radius} um, effects {effects}: {during} allocations in 2000 ticks"
                    );
                }
            }
        });
    }
}

/// [`common::small_scene`] with every part of the vertical on: heights, the
/// resolved flow with Marangoni, sedimentation, capture by the surface and
/// adsorption on contact with the substrate; and passing over if asked.
fn vertical_scene(radius_um: f64, count: u32, passing_over: bool) -> deposit::scene::ValidScene {
    let vertical = ron::from_str(&format!(
        "(marangoni_number: 150.0, sedimentation: true, surface_capture: true, passing_over: {passing_over})"
    ))
    .unwrap();
    common::small_scene(radius_um, count, 1.0, 1e-4, "adc")
        .with(|scene| {
            scene.vertical = Some(vertical);
            scene.adsorption = Some(deposit::scene::AdsorptionSpec { rate_per_s: 1.0 });
        })
        .unwrap()
}
