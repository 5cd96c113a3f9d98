//! Faults of the file system, made for real where the machine lets a test
//! mount a tmpfs (root with CAP_SYS_ADMIN, as on CI and the development
//! machines): a mount point as `--out`, where the final rename fails with
//! EBUSY, and a full disk. Elsewhere each test says it is skipped; the
//! same failures are also made by hand in `src/io/run_folder.rs`'s unit tests.

mod common;

use common::{deposit, scratch};
use std::path::{Path, PathBuf};
use std::process::Command;

/// A tmpfs mounted on a folder for the life of the value.
struct Mount(PathBuf);

impl Mount {
    /// Mounts a tmpfs of `size` (as mount(8) takes it) on `dir`, or `None`
    /// where this machine does not allow it.
    fn tmpfs(dir: &Path, size: &str) -> Option<Self> {
        std::fs::create_dir_all(dir).unwrap();
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(dir)
            .output()
            .is_ok_and(|o| o.status.success());
        if !ok {
            eprintln!("skipped: this machine does not let a test mount a tmpfs");
        }
        ok.then(|| Self(dir.to_path_buf()))
    }
}

impl Drop for Mount {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

const QUICK: [&str; 4] = ["--set", "droplet.drying_time_s=0.05", "--repeats", "1"];

/// The `.<name>.partial-<pid>` folder in `dir`.
fn partial_in(dir: &Path, name: &str) -> PathBuf {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with(&format!(".{name}.partial-"))
        })
        .expect("the temporary folder is kept")
}

#[test]
fn a_mount_point_as_out_keeps_the_outputs_and_resume_moves_them_later() {
    let tmp = scratch("faults-mount");
    let out = tmp.join("out");
    let Some(mount) = Mount::tmpfs(&out, "16m") else {
        return;
    };
    let mut args = vec!["run", "--out", out.to_str().unwrap()];
    args.extend(QUICK);
    let run = deposit(&args);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success());
    // Regression: the message said the outputs were complete in the
    // temporary folder, which was deleted before the process exited.
    let partial = partial_in(&tmp, "out");
    assert!(stderr.contains(&partial.display().to_string()), "{stderr}");
    assert!(stderr.contains("deposit resume"), "{stderr}");
    for file in ["summary.json", "final.png", "particles-0.csv"] {
        assert!(partial.join(file).is_file(), "{file} was lost: {stderr}");
    }
    // Once the cause is gone, resume moves them into place.
    drop(mount);
    let resumed = deposit(&["resume", partial.to_str().unwrap()]);
    assert!(
        resumed.status.success(),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    assert!(out.join("summary.json").is_file() && !out.join("checkpoint").exists());
    assert!(!partial.exists());
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn force_onto_a_mount_point_keeps_both_the_earlier_and_the_new_outputs() {
    let tmp = scratch("faults-force-mount");
    let out = tmp.join("out");
    let Some(mount) = Mount::tmpfs(&out, "16m") else {
        return;
    };
    let mut args = vec!["run", "--out", out.to_str().unwrap()];
    args.extend(QUICK);
    // The earlier run goes inside the mounted folder (its final rename is
    // the partial onto the empty mount point: refused, so write it there).
    std::fs::write(out.join("scene.ron"), "earlier").unwrap();
    std::fs::write(out.join("summary.json"), "{}").unwrap();
    args.push("--force");
    let run = deposit(&args);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success());
    let partial = partial_in(&tmp, "out");
    assert!(stderr.contains(&partial.display().to_string()), "{stderr}");
    assert!(partial.join("summary.json").is_file(), "{stderr}");
    assert_eq!(
        std::fs::read_to_string(out.join("scene.ron")).unwrap(),
        "earlier"
    );
    drop(mount);
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn a_full_disk_is_a_clear_error_naming_the_file() {
    let tmp = scratch("faults-full");
    let disk = tmp.join("disk");
    let Some(mount) = Mount::tmpfs(&disk, "256k") else {
        return;
    };
    let out = disk.join("run");
    let mut args = vec![
        "run",
        "--out",
        out.to_str().unwrap(),
        "--trajectory-every",
        "1",
    ];
    args.extend(QUICK);
    let run = deposit(&args);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.to_lowercase().contains("no space left on device"),
        "{stderr}"
    );
    assert!(
        stderr.contains(disk.to_str().unwrap()),
        "no path in: {stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(!out.exists(), "a half-written target");
    drop(mount);
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn a_nearly_full_disk_is_named_at_every_level_never_a_sigbus() {
    // Regression: with 16 kB free on a tmpfs, creating the GSD trajectory
    // ended the process with SIGBUS (exit 135) and no message: the GSD
    // library grows its new file with `set_len`, leaving a hole, then reads
    // it through a memory map, and on a full tmpfs the page that read needs
    // cannot be had. Every level of free space from 4 to 60 kB must now give
    // either a finished run or exit 1 naming ENOSPC and the path.
    let tmp = scratch("faults-nearly-full");
    let disk = tmp.join("disk");
    let Some(mount) = Mount::tmpfs(&disk, "64k") else {
        return;
    };
    let out = disk.join("run");
    let mut gsd_named = false;
    for free_kb in (4..=60).step_by(4) {
        for entry in std::fs::read_dir(&disk).unwrap() {
            let path = entry.unwrap().path();
            let _ = std::fs::remove_dir_all(&path).or_else(|_| std::fs::remove_file(&path));
        }
        std::fs::write(disk.join("filler"), vec![1u8; (64 - free_kb) * 1024]).unwrap();
        let run = deposit(&[
            "run",
            "--out",
            out.to_str().unwrap(),
            "--set",
            "outputs.trajectory=(every_ticks: 1, formats: [Gsd])",
            "--set",
            "droplet.drying_time_s=0.05",
            "--repeats",
            "1",
        ]);
        let stderr = String::from_utf8_lossy(&run.stderr);
        if run.status.success() {
            continue;
        }
        assert_eq!(run.status.code(), Some(1), "{free_kb} kB free: {stderr}");
        assert!(
            stderr.contains("no space left on device")
                || stderr.contains("No space left on device"),
            "{free_kb} kB free: {stderr}"
        );
        assert!(
            stderr.contains(disk.to_str().unwrap()),
            "{free_kb} kB free, no path: {stderr}"
        );
        assert!(!out.exists(), "{free_kb} kB free: a half-written target");
        gsd_named |= stderr.contains("trajectory-0.gsd");
    }
    assert!(gsd_named, "no level of free space reached the GSD file");
    drop(mount);
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn an_address_space_limit_is_honoured_before_anything_is_allocated() {
    // Regression: only MemAvailable was read, so `ulimit -v` (or a batch
    // node's cgroup) let a 6.5 GB allocation abort the process.
    let tmp = scratch("faults-rlimit");
    let out = tmp.join("run");
    let script = format!(
        "ulimit -v 600000; exec {} run --out {} --repeats 1 --set droplet.contact_radius_um=3000 --set particles.count=10 --set droplet.drying_time_s=0.01",
        env!("CARGO_BIN_EXE_deposit"),
        out.display()
    );
    let run = Command::new("sh").args(["-c", &script]).output().unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("are available") && stderr.contains("droplet.contact_radius_um"),
        "{stderr}"
    );
    assert!(!out.exists());
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn a_thousand_profile_times_draw_a_bounded_evolution_picture() {
    // Regression: 1000 profile times made a 134 MB evolution.png and took
    // 2.47 GB; it now draws at most 12 panels (4 rows of 3).
    let tmp = scratch("faults-panels");
    let out = tmp.join("run");
    let times: Vec<String> = (0..1000).map(|k| format!("{}", k as f64 / 999.0)).collect();
    let set = format!("outputs.profile_times=[{}]", times.join(", "));
    let run = deposit(&[
        "run",
        "--out",
        out.to_str().unwrap(),
        "--repeats",
        "1",
        "--set",
        "droplet.drying_time_s=0.05",
        "--set",
        &set,
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let png = std::fs::read(out.join("evolution.png")).unwrap();
    // The PNG header's IHDR: width and height, big-endian, at bytes 16..24.
    let height = u32::from_be_bytes(png[20..24].try_into().unwrap());
    let width = u32::from_be_bytes(png[16..20].try_into().unwrap());
    // A panel is as wide as a third of the picture and 40 pixels taller.
    assert!(
        height <= 4 * (width / 3 + 40),
        "{width} x {height}: more than 4 rows of 3 panels"
    );
    std::fs::remove_dir_all(&tmp).unwrap();
}
