//! A scene and a seed give byte-identical outputs, run twice and with 1 or 2
//! threads; and the fixed-point stop changes no output.

mod common;

use std::collections::BTreeMap;

use common::outputs;
use std::path::Path;

use deposit::run::repeats::run_to_folder;
use deposit::scene::ValidScene;

fn run(scene: &ValidScene, threads: usize, dir: &Path) -> BTreeMap<String, Vec<u8>> {
    run_to_folder(scene, threads, dir, false, &|_| {}).unwrap();
    outputs(dir, false)
}

/// Runs `scene` (one repeat) on 1 and on 2 threads in the scratch folder
/// `name` and checks that every output has the same bytes.
fn assert_same_bytes_on_one_and_two_threads(scene: &ValidScene, name: &str) {
    let tmp = common::scratch_path(name);
    let one = run(scene, 1, &tmp.join("one"));
    let two = run(scene, 2, &tmp.join("two"));
    assert!(one.contains_key("particles-0.csv"));
    for (name, bytes) in &one {
        assert!(
            bytes == &two[name],
            "{name} differs between 1 and 2 threads"
        );
    }
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn same_seed_same_bytes_whatever_the_thread_count() {
    let tmp = common::scratch_path("determinism");
    let scene = common::small_scene(12.0, 150, 0.5, 2e-4, "adc")
        .with(|scene| {
            scene.repeats = 3;
        })
        .unwrap();
    let one = run(&scene, 1, &tmp.join("one"));
    let again = run(&scene, 1, &tmp.join("again"));
    let two = run(&scene, 2, &tmp.join("two"));
    assert!(one.contains_key("final.png") && one.contains_key("particles-2.csv"));
    assert_eq!(
        one.keys().collect::<Vec<_>>(),
        two.keys().collect::<Vec<_>>()
    );
    for (name, bytes) in &one {
        assert!(bytes == &again[name], "{name} differs between two runs");
        assert!(
            bytes == &two[name],
            "{name} differs between 1 and 2 threads"
        );
    }
    // Another seed gives other particles.
    let scene = scene.with(|s| s.seed += 1).unwrap();
    let other = run(&scene, 2, &tmp.join("other"));
    assert_ne!(one["particles-0.csv"], other["particles-0.csv"]);
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn one_repeat_over_many_domains_gives_the_same_bytes_on_one_and_two_threads() {
    // R = 120 um: many domains, so a single repeat sweeps them concurrently
    // on two threads; the capillary halo is beyond the domains' allowance, so
    // the capillary sweep runs over blocks of domains.
    let scene = common::small_scene(120.0, 5000, 0.4, 2e-4, "adc")
        .with(|scene| {
            scene.repeats = 1;
        })
        .unwrap();
    assert_same_bytes_on_one_and_two_threads(&scene, "domains");
}

#[test]
fn a_bidisperse_repeat_gives_the_same_bytes_on_one_and_two_threads() {
    // Two species over 25 domains: the species column moves with the rows
    // and the wider scans stay within the domains' reach.
    let scene = common::small_bidisperse_scene(120.0, 5000, 0.3, 2e-4, "adc")
        .with(|scene| {
            scene.repeats = 1;
        })
        .unwrap();
    assert_same_bytes_on_one_and_two_threads(&scene, "sizes");
}

#[test]
fn a_vertical_repeat_gives_the_same_bytes_on_one_and_two_threads() {
    // The vertical over many domains: heights, Marangoni, sedimentation and
    // capture, and the states by height (MODEL.md "The vertical").
    let vertical =
        ron::from_str("(marangoni_number: 150.0, sedimentation: true, surface_capture: true)")
            .unwrap();
    let scene = common::small_scene(120.0, 5000, 0.4, 2e-4, "adc")
        .with(|scene| {
            scene.repeats = 1;
            scene.vertical = Some(vertical);
        })
        .unwrap();
    assert_same_bytes_on_one_and_two_threads(&scene, "vertical");
}

#[test]
fn a_repeat_passing_over_gives_the_same_bytes_on_one_and_two_threads() {
    // Rows aloft move unchecked in the sweeps and cross the layer's edge
    // in one pass after them (MODEL.md "Passing over").
    let vertical = ron::from_str(
        "(marangoni_number: 150.0, sedimentation: true, surface_capture: true, passing_over: true)",
    )
    .unwrap();
    let scene = common::small_scene(120.0, 5000, 0.4, 2e-4, "adc")
        .with(|scene| {
            scene.repeats = 1;
            scene.vertical = Some(vertical);
        })
        .unwrap();
    assert_same_bytes_on_one_and_two_threads(&scene, "passing-over");
}

#[test]
fn stopping_at_the_fixed_point_changes_no_output() {
    let tmp = common::scratch_path("frozen");
    for effects in ["a", "adc", "dc"] {
        let scene = common::small_scene(12.0, 150, 0.5, 2e-4, effects)
            .with(|scene| {
                scene.outputs.front_samples = 1000;
                // Frames at every 7th tick: the fixed-point stop must write each one.
                scene.outputs.trajectory = Some(deposit::scene::TrajectorySpec {
                    every_ticks: 7,
                    formats: vec![deposit::scene::TrajectoryFormat::Xyz],
                });
            })
            .unwrap();
        let (_, stopped) = run_to_folder(
            &scene,
            2,
            &tmp.join(format!("stop-{effects}")),
            false,
            &|_| {},
        )
        .unwrap();
        let scene = scene.with(|s| s.numerics.stop_when_frozen = false).unwrap();
        let (_, stepped) = run_to_folder(
            &scene,
            2,
            &tmp.join(format!("step-{effects}")),
            false,
            &|_| {},
        )
        .unwrap();
        let early = &stopped.summary.numerics[0];
        assert!(
            early.ticks_stepped < early.total_ticks,
            "{effects}: the run never froze"
        );
        assert_eq!(stepped.summary.numerics[0].ticks_stepped, early.total_ticks);
        let a = outputs(&tmp.join(format!("stop-{effects}")), true);
        let b = outputs(&tmp.join(format!("step-{effects}")), true);
        for (name, bytes) in a.iter().filter(|(name, _)| *name != "scene.ron") {
            assert!(
                bytes == &b[name],
                "{effects}: {name} differs after stopping early"
            );
        }
    }
    std::fs::remove_dir_all(&tmp).unwrap();
}
