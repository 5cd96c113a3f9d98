//! Two processes on one run folder: a stopped run is taken up by exactly one
//! process at a time (the folder's lock), the other is refused by name or
//! waits, and the finished trajectories equal an uninterrupted run's.

mod common;

use common::{deposit_command, scratch};
use std::path::{Path, PathBuf};
use std::process::Output;

use deposit::io::folder_lock::{Acquired, FolderLock, in_use};
use deposit::run::control::{Interrupted, RunControl};
use deposit::run::repeats::{run_to_folder, start_in_folder};
use deposit::scene::ValidScene;

/// An ADC drop with trajectories in both formats whose resumed part takes
/// a second or two, so that two processes started together overlap.
fn scene() -> ValidScene {
    common::small_scene(40.0, 1600, 1.0, 2e-4, "adc")
        .with(|scene| common::with_trajectories(scene, 2, 250))
        .unwrap()
}

/// Runs `scene` into `target` until tick 500; returns the folder it left.
fn stopped_run(scene: &ValidScene, target: &Path) -> PathBuf {
    let control = RunControl {
        stop_after_tick: Some(500),
        ..RunControl::default()
    };
    let error = start_in_folder(scene, 2, target, false, &control, &|_| {}).unwrap_err();
    error
        .downcast_ref::<Interrupted>()
        .expect("an interruption")
        .folder
        .clone()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Every output of `a` equals that of `b`: files byte for byte (summary
/// without its timing), GSD trajectories frame by frame.
fn assert_same_outputs(a: &Path, b: &Path) {
    let (left, right) = (common::outputs(a, false), common::outputs(b, false));
    assert_eq!(
        left.keys().collect::<Vec<_>>(),
        right.keys().collect::<Vec<_>>()
    );
    for (name, bytes) in &left {
        if name.ends_with(".gsd") {
            assert!(
                common::gsd_frames(&a.join(name)) == common::gsd_frames(&b.join(name)),
                "{name}: frames differ"
            );
        } else {
            assert!(bytes == &right[name], "{name} differs");
        }
    }
}

#[test]
fn two_resumes_of_one_stopped_run_at_once_let_exactly_one_proceed() {
    let tmp = scratch("lock-two");
    let scene = scene();
    let scene_file = tmp.join("scene.ron");
    std::fs::write(&scene_file, deposit::scene::to_ron(&scene)).unwrap();
    run_to_folder(&scene, 2, &tmp.join("whole"), false, &|_| {}).unwrap();
    let target = tmp.join("cut");
    let left = stopped_run(&scene, &target);
    // Regression: both took the folder and wrote the same trajectory files
    // (one exited 0 with frames missing, the other failed).
    let left_arg = left.to_str().unwrap();
    let children: Vec<_> = [["resume", left_arg], ["resume", left_arg]]
        .iter()
        .map(|args| {
            deposit_command(args)
                .stderr(std::process::Stdio::piped())
                .stdout(std::process::Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    let outs: Vec<Output> = children
        .into_iter()
        .map(|c| c.wait_with_output().unwrap())
        .collect();
    let proceeded = outs.iter().filter(|o| o.status.success()).count();
    assert_eq!(
        proceeded,
        1,
        "{:?}",
        outs.iter().map(stderr).collect::<Vec<_>>()
    );
    let refused = outs.iter().find(|o| !o.status.success()).unwrap();
    let message = stderr(refused);
    // Refused while the other worked, or (if it started late) after the
    // other had finished and moved the folder away.
    assert!(
        message.contains("is in use") || message.contains("is not a stopped run"),
        "{message}"
    );
    assert_same_outputs(&tmp.join("whole"), &target);
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn a_live_owner_is_named_waited_for_and_never_offered() {
    let tmp = scratch("lock-owner");
    let scene = scene();
    let scene_file = tmp.join("scene.ron");
    std::fs::write(&scene_file, deposit::scene::to_ron(&scene)).unwrap();
    run_to_folder(&scene, 2, &tmp.join("whole"), false, &|_| {}).unwrap();
    let target = tmp.join("cut");
    let left = stopped_run(&scene, &target);
    // This test process plays the live owner.
    let Acquired::Locked(held) = FolderLock::acquire(&left, false).unwrap() else {
        panic!("the stopped run's folder is free");
    };
    assert!(in_use(&left));
    let me = format!("process {}", std::process::id());
    let resume = deposit_command(&["resume", left.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!resume.status.success());
    assert!(
        stderr(&resume).contains("is in use") && stderr(&resume).contains(&me),
        "{}",
        stderr(&resume)
    );
    // The job-script form neither starts afresh nor takes the live folder.
    let run_args = [
        "run",
        scene_file.to_str().unwrap(),
        "--out",
        target.to_str().unwrap(),
        "--resume",
    ];
    let run = deposit_command(&run_args).output().unwrap();
    assert!(!run.status.success(), "{}", stderr(&run));
    assert!(stderr(&run).contains(&me), "{}", stderr(&run));
    assert!(!target.exists(), "nothing was run into the target");
    // With --wait, the job-script form waits for the owner, then goes on.
    let mut wait_args = run_args.to_vec();
    wait_args.push("--wait");
    let waiter = deposit_command(&wait_args)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(500));
    assert!(left.exists(), "the waiter did not take the folder");
    drop(held);
    let waited = waiter.wait_with_output().unwrap();
    assert!(waited.status.success(), "{}", stderr(&waited));
    assert_same_outputs(&tmp.join("whole"), &target);
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn a_stopped_run_beside_a_live_one_is_offered_and_the_live_one_is_not() {
    let tmp = scratch("lock-offer");
    let scene = scene();
    let target = tmp.join("cut");
    let free = stopped_run(&scene, &target);
    let live = stopped_run(&scene, &target.with_file_name("other"));
    let Acquired::Locked(_held) = FolderLock::acquire(&live, false).unwrap() else {
        panic!("free");
    };
    assert_eq!(
        deposit::io::run_folder::stopped_runs_beside(&target),
        std::slice::from_ref(&free)
    );
    assert!(deposit::io::run_folder::stopped_runs_beside(&tmp.join("other")).is_empty());
    std::fs::remove_dir_all(&tmp).unwrap();
}
