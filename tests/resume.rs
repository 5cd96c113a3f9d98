//! Runs that lose nothing: a run stopped part-way (by its run control, or by
//! SIGINT) and resumed gives the same bytes as one that never stopped,
//! trajectories included; damaged or foreign checkpoints are refused by name.

mod common;

use common::scratch;
use std::path::{Path, PathBuf};
use std::process::Command;

use common::outputs;
use deposit::run::control::{EXIT_INTERRUPTED, Interrupted, RunControl};
use deposit::run::repeats::{resume_folder, run_to_folder, start_in_folder};
use deposit::scene::ValidScene;

/// A small ADC scene with three repeats and both trajectory formats.
fn scene() -> ValidScene {
    common::small_scene(12.0, 150, 0.5, 2e-4, "adc")
        .with(|scene| common::with_trajectories(scene, 3, 100))
        .unwrap()
}

fn stop_after(tick: u64) -> RunControl {
    RunControl {
        stop_after_tick: Some(tick),
        ..RunControl::default()
    }
}

/// Runs `scene` into `target` under `control`, expecting it to stop; returns
/// the folder it left.
fn run_until_stopped(scene: &ValidScene, target: &Path, control: &RunControl) -> PathBuf {
    let error = start_in_folder(scene, 2, target, false, control, &|_| {}).unwrap_err();
    let stopped = error
        .downcast_ref::<Interrupted>()
        .expect("an interruption");
    assert_eq!(stopped.finished, (0, 3));
    assert!(
        !target.exists(),
        "nothing is in the target before the run is done"
    );
    stopped.folder.clone()
}

#[test]
fn a_run_stopped_twice_and_resumed_gives_the_same_bytes() {
    let tmp = scratch("resume-twice");
    let scene = scene();
    run_to_folder(&scene, 2, &tmp.join("whole"), false, &|_| {}).unwrap();
    let target = tmp.join("cut");
    let left = run_until_stopped(&scene, &target, &stop_after(300));
    for k in 0..3 {
        assert!(left.join(format!("checkpoint/repeat-{k}.state")).is_file());
    }
    let early: Vec<Vec<u8>> = (0..3)
        .map(|k| std::fs::read(left.join(format!("checkpoint/repeat-{k}.state"))).unwrap())
        .collect();
    // Stopped again, later on, then taken to the end on one thread.
    let error = resume_folder(&left, 2, &stop_after(600), &|_| {}).unwrap_err();
    assert!(error.downcast_ref::<Interrupted>().is_some(), "{error:#}");
    // A crash after a periodic checkpoint: the trajectories run on past the
    // last checkpoint (here, that of tick 300 put back). Resuming from it
    // rewrites nothing twice.
    for (k, state) in early.iter().enumerate() {
        std::fs::write(left.join(format!("checkpoint/repeat-{k}.state")), state).unwrap();
    }
    // A crash after the checkpoint leaves a torn frame at the end of the XYZ
    // file; the resumed run cuts it off.
    use std::io::Write;
    let mut xyz = std::fs::OpenOptions::new()
        .append(true)
        .open(left.join("trajectory-1.xyz"))
        .unwrap();
    xyz.write_all(b"150\nLattice=\"torn").unwrap();
    let (out, _) = resume_folder(&left, 1, &RunControl::default(), &|_| {}).unwrap();
    assert_eq!(out, std::fs::canonicalize(&target).unwrap());
    assert!(!left.exists(), "the temporary folder became the target");
    assert!(!target.join("checkpoint").exists());
    let (whole, cut) = (outputs(&tmp.join("whole"), false), outputs(&target, false));
    assert_eq!(
        whole.keys().collect::<Vec<_>>(),
        cut.keys().collect::<Vec<_>>()
    );
    for (name, bytes) in &whole {
        if name.ends_with(".gsd") {
            // The GSD library lays out its index by the history of opens, so
            // the frames are compared, not the bytes.
            let (a, b) = (tmp.join("whole").join(name), target.join(name));
            assert!(
                common::gsd_frames(&a) == common::gsd_frames(&b),
                "{name}: frames differ after stop and resume"
            );
        } else {
            assert!(bytes == &cut[name], "{name} differs after stop and resume");
        }
    }
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn a_bidisperse_run_stopped_and_resumed_gives_the_same_bytes() {
    // The species are not saved: they follow the ids from the placement the
    // resumed world repeats.
    let tmp = scratch("resume-sizes");
    let scene = common::small_bidisperse_scene(20.0, 300, 0.5, 2e-4, "adc")
        .with(|scene| {
            scene.repeats = 3;
        })
        .unwrap();
    let straight = tmp.join("straight");
    run_to_folder(&scene, 2, &straight, false, &|_| {}).unwrap();
    let target = tmp.join("resumed");
    let partial = run_until_stopped(&scene, &target, &stop_after(700));
    resume_folder(&partial, 1, &RunControl::default(), &|_| {}).unwrap();
    let (a, b) = (outputs(&straight, false), outputs(&target, false));
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
    for (name, bytes) in &a {
        assert!(bytes == &b[name], "{name} differs after the resume");
    }
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn a_run_passing_over_stopped_and_resumed_gives_the_same_bytes() {
    // Which rows are aloft is saved with their heights; the grid is
    // rebuilt from the rows in the layer only (MODEL.md "Passing over").
    let tmp = scratch("resume-passing-over");
    let vertical = ron::from_str(
        "(marangoni_number: 150.0, sedimentation: true, surface_capture: true, passing_over: true)",
    )
    .unwrap();
    let scene = common::small_scene(20.0, 300, 0.35, 2e-4, "adc")
        .with(|scene| {
            scene.repeats = 2;
            scene.vertical = Some(vertical);
        })
        .unwrap();
    let straight = tmp.join("straight");
    run_to_folder(&scene, 2, &straight, false, &|_| {}).unwrap();
    let target = tmp.join("resumed");
    let error = start_in_folder(&scene, 2, &target, false, &stop_after(700), &|_| {}).unwrap_err();
    let partial = error
        .downcast_ref::<Interrupted>()
        .expect("stopped")
        .folder
        .clone();
    resume_folder(&partial, 1, &RunControl::default(), &|_| {}).unwrap();
    let (a, b) = (outputs(&straight, false), outputs(&target, false));
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
    for (name, bytes) in &a {
        assert!(bytes == &b[name], "{name} differs after the resume");
    }
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn damaged_or_foreign_checkpoints_are_refused_by_name() {
    let tmp = scratch("resume-damaged");
    let scene = scene();
    let left = run_until_stopped(&scene, &tmp.join("cut"), &stop_after(300));
    let state = left.join("checkpoint/repeat-0.state");
    let good = std::fs::read(&state).unwrap();
    // Truncated: damaged, named.
    std::fs::write(&state, &good[..good.len() / 2]).unwrap();
    let e = format!(
        "{:#}",
        resume_folder(&left, 1, &RunControl::default(), &|_| {}).unwrap_err()
    );
    assert!(e.contains("repeat-0.state") && e.contains("damaged"), "{e}");
    assert!(left.exists(), "a failed resume deletes nothing");
    // Another scene: refused.
    std::fs::write(&state, &good).unwrap();
    let scene_file = left.join("checkpoint/scene.ron");
    let text = std::fs::read_to_string(&scene_file).unwrap();
    std::fs::write(&scene_file, text.replace("seed: 11", "seed: 12")).unwrap();
    let e = format!(
        "{:#}",
        resume_folder(&left, 1, &RunControl::default(), &|_| {}).unwrap_err()
    );
    assert!(e.contains("another scene"), "{e}");
    // Not a stopped run at all.
    let e = format!(
        "{:#}",
        resume_folder(&tmp, 1, &RunControl::default(), &|_| {}).unwrap_err()
    );
    assert!(e.contains("is not a stopped run"), "{e}");
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn sigint_stops_with_exit_code_75_and_run_resume_finishes_the_same_run() {
    let tmp = scratch("resume-sigint");
    let deposit = env!("CARGO_BIN_EXE_deposit");
    // About ten seconds of work on two threads: long enough to be
    // interrupted, and the outputs compared below do not depend on when.
    let args = |out: &Path| {
        vec![
            "run".to_string(),
            "scenes/paper/adc-1s.ron".into(),
            "--set".into(),
            "repeats=4".into(),
            "--threads".into(),
            "2".into(),
            "--out".into(),
            out.display().to_string(),
        ]
    };
    let child = Command::new(deposit)
        .args(args(&tmp.join("cut")))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(2000));
    Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(EXIT_INTERRUPTED), "{stderr}");
    let left = std::fs::read_dir(&tmp)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with(".cut.partial-")
        })
        .expect("the stopped run's folder");
    assert!(stderr.contains("deposit resume"), "{stderr}");
    // The same command with --resume takes the stopped run up (on one
    // thread), instead of starting again.
    let mut again = args(&tmp.join("cut"));
    let threads = again.iter().position(|a| a == "--threads").unwrap();
    again[threads + 1] = "1".into();
    again.push("--resume".into());
    let resumed = Command::new(deposit)
        .args(&again)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(
        resumed.status.success(),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    assert!(!left.exists(), "the stopped run's folder became the target");
    let whole = Command::new(deposit)
        .args(args(&tmp.join("whole")))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(whole.status.success());
    let (whole, cut) = (
        outputs(&tmp.join("whole"), false),
        outputs(&tmp.join("cut"), false),
    );
    assert_eq!(whole.len(), cut.len());
    for (name, bytes) in &whole {
        assert!(
            bytes == &cut[name],
            "{name} differs after SIGINT and resume"
        );
    }
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn a_wall_time_limit_stops_with_exit_code_75_and_the_same_command_finishes() {
    let tmp = scratch("resume-walltime");
    let deposit = env!("CARGO_BIN_EXE_deposit");
    let out = tmp.join("run");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "run",
            "scenes/paper/adc-1s.ron",
            "--set",
            "repeats=2",
            "--out",
            out.to_str().unwrap(),
            "--resume",
        ];
        args.extend(extra);
        Command::new(deposit)
            .args(&args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .unwrap()
    };
    // One second is far less than the run needs (several seconds here).
    let stopped = run(&["--walltime", "1"]);
    let stderr = String::from_utf8_lossy(&stopped.stderr);
    assert_eq!(stopped.status.code(), Some(EXIT_INTERRUPTED), "{stderr}");
    assert!(
        !out.exists(),
        "nothing in the target before the run is done"
    );
    // The same command, without the limit, takes it up and finishes.
    let finished = run(&[]);
    assert!(
        finished.status.success(),
        "{}",
        String::from_utf8_lossy(&finished.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let performance = &summary["performance"];
    assert_eq!(performance["resumed"], true);
    // Regression: the wall time was the last process's alone.
    assert_eq!(performance["processes"], 2);
    let (all, last) = (
        performance["wall_time_s"].as_f64().unwrap(),
        performance["process_wall_time_s"].as_f64().unwrap(),
    );
    assert!(
        all >= last + 0.9,
        "{all} s in all, {last} s in the last process"
    );
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn inconsistent_folders_are_refused_by_name() {
    let tmp = scratch("resume-consistent");
    let scene = scene();
    let left = run_until_stopped(&scene, &tmp.join("cut"), &stop_after(300));
    let state = left.join("checkpoint/repeat-0.state");
    let good = std::fs::read(&state).unwrap();
    let resume = |dir: &Path| {
        format!(
            "{:#}",
            resume_folder(dir, 1, &RunControl::default(), &|_| {}).unwrap_err()
        )
    };
    // Regression: 7 of 14 single-bit flips resumed with different results.
    let mut rng = 12345u64;
    for flip in 0..14 {
        rng = rng.wrapping_mul(6364136223846793005).wrapping_add(1);
        let bit = (rng >> 20) as usize % (good.len() * 8);
        let mut bad = good.clone();
        bad[bit / 8] ^= 1 << (bit % 8);
        std::fs::write(&state, &bad).unwrap();
        let e = resume(&left);
        assert!(
            e.contains("repeat-0.state"),
            "flip {flip} at bit {bit}: {e}"
        );
    }
    std::fs::write(&state, &good).unwrap();
    // Regression: an XYZ file shorter than its mark was padded with NUL bytes.
    let xyz = left.join("trajectory-1.xyz");
    let full = std::fs::read(&xyz).unwrap();
    std::fs::write(&xyz, &full[..full.len() / 2]).unwrap();
    let e = resume(&left);
    assert!(
        e.contains("trajectory-1.xyz") && e.contains("shorter"),
        "{e}"
    );
    std::fs::write(&xyz, &full).unwrap();
    // Another run's trajectory (another seed) in place of this one's.
    let other = tmp.join("other");
    let foreign = scene.with(|s| s.seed += 1).unwrap();
    let foreign_left = run_until_stopped(&foreign, &other, &stop_after(300));
    std::fs::copy(
        foreign_left.join("trajectory-2.gsd"),
        left.join("trajectory-2.gsd"),
    )
    .unwrap();
    let e = resume(&left);
    assert!(e.contains("trajectory-2.gsd"), "{e}");
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn finished_repeats_are_bound_to_their_repeat_and_trajectories() {
    let tmp = scratch("resume-done");
    let scene = scene();
    let left = run_until_stopped(&scene, &tmp.join("cut"), &stop_after(300));
    // Repeat 0 taken to its end in the folder: its record is saved there.
    let control = RunControl::default();
    deposit::run::repeat::repeat_to_end(&scene, 0, Some(&left), &control, &|_| {}).unwrap();
    let done = left.join("checkpoint/repeat-0.done");
    assert!(done.is_file());
    let resume = |dir: &Path| {
        format!(
            "{:#}",
            resume_folder(dir, 1, &RunControl::default(), &|_| {}).unwrap_err()
        )
    };
    // Regression: repeat 0's record renamed repeat 2's counted repeat 0 twice.
    let state_2 = left.join("checkpoint/repeat-2.state");
    let saved_state = std::fs::read(&state_2).unwrap();
    std::fs::remove_file(&state_2).unwrap();
    std::fs::copy(&done, left.join("checkpoint/repeat-2.done")).unwrap();
    let e = resume(&left);
    assert!(
        e.contains("repeat-2.done") && e.contains("holds repeat 0"),
        "{e}"
    );
    std::fs::remove_file(left.join("checkpoint/repeat-2.done")).unwrap();
    std::fs::write(&state_2, saved_state).unwrap();
    // Regression: a finished repeat's deleted trajectory was silently missing.
    let xyz = left.join("trajectory-0.xyz");
    let saved = std::fs::read(&xyz).unwrap();
    std::fs::remove_file(&xyz).unwrap();
    let e = resume(&left);
    assert!(
        e.contains("trajectory-0.xyz") && e.contains("missing"),
        "{e}"
    );
    std::fs::write(&xyz, saved).unwrap();
    // Whole again, it resumes.
    resume_folder(&left, 2, &RunControl::default(), &|_| {}).unwrap();
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn a_flipped_bit_in_a_marked_gsd_frame_is_refused_by_name() {
    // Regression: only the first frame's positions were checked, so a bit
    // flipped in a later frame of a stopped run's GSD file was resumed and
    // published.
    let tmp = scratch("resume-gsd-flip");
    let scene = scene();
    let left = run_until_stopped(&scene, &tmp.join("cut"), &stop_after(300));
    let gsd = left.join("trajectory-1.gsd");
    let good = std::fs::read(&gsd).unwrap();
    let frames = common::gsd_frames(&gsd);
    assert_eq!(frames.len(), 4, "frames of ticks 0, 100, 200, 300");
    // Each later frame's first position and capture tick, as stored.
    for (frame, (_, positions, _, captures)) in frames.iter().enumerate().skip(1) {
        let position: Vec<u8> = positions[0].iter().flat_map(|v| v.to_ne_bytes()).collect();
        let capture: Vec<u8> = captures.iter().flat_map(|v| v.to_ne_bytes()).collect();
        for (what, pattern) in [("position", position), ("capture ticks", capture)] {
            let at = good
                .windows(pattern.len())
                .rposition(|w| w == pattern.as_slice())
                .expect("the chunk is in the file");
            let mut bad = good.clone();
            bad[at + pattern.len() / 2] ^= 0x10;
            std::fs::write(&gsd, &bad).unwrap();
            let e = format!(
                "{:#}",
                resume_folder(&left, 1, &RunControl::default(), &|_| {}).unwrap_err()
            );
            assert!(
                e.contains("trajectory-1.gsd") && e.contains("differ"),
                "frame {frame}'s {what}: {e}"
            );
        }
    }
    std::fs::write(&gsd, &good).unwrap();
    resume_folder(&left, 2, &RunControl::default(), &|_| {}).unwrap();
    std::fs::remove_dir_all(&tmp).unwrap();
}
