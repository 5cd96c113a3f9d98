//! One repeat over MPI ranks (the cargo feature `mpi`): `mpirun -np N
//! deposit run` writes the bytes of a one-process run for any N, over
//! shared memory and over TCP alone, with ranks that own no particle; more
//! ranks than the layout can use are refused before any work. A run
//! stopped over ranks (a stop tick, SIGUSR1, SIGTERM, a killed rank) leaves
//! the checkpoint of one process, which resumes to the same bytes on
//! another number of ranks or on one process. Every run is under a
//! timeout, so that a deadlock fails instead of hanging CI.
//!
//! `cargo test --release --features mpi --test mpi -- --test-threads 1`
//! (one at a time: each oversubscribes the cores with its own ranks); needs
//! `mpirun` (OpenMPI).
//! With `DEPOSIT_PLAIN_BIN` set to a build without the feature, its run is
//! the reference too.
#![cfg(feature = "mpi")]

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Longest an MPI run of these tests may take before it counts as a
/// deadlock (each takes a few seconds, oversubscribed on a loaded machine).
const DEADLOCK: Duration = Duration::from_secs(300);

const BIN: &str = env!("CARGO_BIN_EXE_deposit");

/// A small ADC drop (few particles, fast), two repeats, GSD frames and
/// the final positions; `side_um` the numerics' domain side (8 um in an 80
/// um drop: 13 x 13 domains in 25 of the capillary sweep's 3 x 3 blocks,
/// shared out along a Hilbert curve: work for 8 ranks and more).
fn scene(dir: &Path, count: u32, radius_um: f64, side_um: &str) -> PathBuf {
    let text = format!(
        "Scene(name: \"mpi\", droplet: (contact_radius_um: {radius_um}, contact_angle_deg: 10.0, drying_time_s: 0.03), \
         particles: (count: {count}, radius_um: 0.35), \
         effects: (diffusion: true, advection: true, capillary_attraction: true), \
         diffusion: (diffusivity_um2_per_s: 0.2, step: Paper), capillary: (reach_um: 7.0), \
         time_step_s: 1e-4, seed: 7, repeats: 2, \
         outputs: (profile_times: [0.5, 1.0], profile_bins: 10, final_positions: true, picture: false, \
         trajectory: Some((every_ticks: 50, formats: [Gsd]))), \
         numerics: ({side_um}))"
    );
    let path = dir.join(format!("mpi-{count}.ron"));
    std::fs::write(&path, text).unwrap();
    path
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("deposit-mpi-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `command` to its end, killing it (and failing) past [`DEADLOCK`].
fn run_bounded(mut command: Command) -> Output {
    let child = command
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("mpirun on the PATH");
    let started = Instant::now();
    let id = child.id();
    let (done, waited) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = done.send(child.wait_with_output());
    });
    loop {
        if let Ok(output) = waited.recv_timeout(Duration::from_secs(1)) {
            return output.unwrap();
        }
        if started.elapsed() > DEADLOCK {
            // SIGKILL to mpirun: its ranks lose their daemon and end too.
            let _ = Command::new("kill").args(["-9", &id.to_string()]).status();
            panic!("{command:?} ran past {DEADLOCK:?}: a deadlock");
        }
    }
}

/// `deposit run SCENE --out OUT` on `ranks` ranks (`mca`: extra mpirun options).
fn mpirun(ranks: usize, mca: &[&str], scene: &Path, out: &Path) -> Output {
    mpirun_on_threads(ranks, 1, mca, scene, out)
}

/// `mpirun` of `deposit run` on `ranks` ranks of `threads` threads each.
fn mpirun_on_threads(
    ranks: usize,
    threads: usize,
    mca: &[&str],
    scene: &Path,
    out: &Path,
) -> Output {
    let mut command = Command::new("mpirun");
    command
        .args(["--allow-run-as-root", "--oversubscribe"])
        .args(mca)
        .args(["-np", &ranks.to_string(), BIN, "run"])
        .arg(scene)
        .arg("--out")
        .arg(out)
        .args(["--threads", &threads.to_string()]);
    run_bounded(command)
}

fn plain(bin: &str, scene: &Path, out: &Path) -> Output {
    let mut command = Command::new(bin);
    command.arg("run").arg(scene).arg("--out").arg(out);
    run_bounded(command)
}

/// `mpirun` of `deposit ARGS` on `ranks` ranks (`mca`: extra mpirun options).
fn mpirun_command(ranks: usize, mca: &[&str], args: &[&std::ffi::OsStr]) -> Command {
    let mut command = Command::new("mpirun");
    command
        .args(["--allow-run-as-root", "--oversubscribe"])
        .args(mca)
        .args(["-np", &ranks.to_string(), BIN])
        .args(args)
        .args(["--threads", "1"]);
    command
}

fn succeeded(output: &Output, what: &str) {
    assert!(
        output.status.success(),
        "{what} failed: {}\n{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
}

/// The files that must be byte-identical, with `summary.json` less its
/// performance block (wall times, threads).
fn outputs(dir: &Path, also_drop: &[&str]) -> Vec<(String, Vec<u8>)> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| {
            (n.starts_with("particles-") && n.ends_with(".csv"))
                || (n.starts_with("trajectory-") && n.ends_with(".gsd"))
                || ["profile.csv", "front.csv", "summary.json"].contains(&n.as_str())
        })
        .collect();
    names.sort();
    names
        .into_iter()
        .map(|n| {
            let bytes = std::fs::read(dir.join(&n)).unwrap();
            if n != "summary.json" {
                return (n, bytes);
            }
            let mut summary: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
            for block in ["performance"].iter().chain(also_drop) {
                summary.as_object_mut().unwrap().remove(*block);
            }
            (n, serde_json::to_vec_pretty(&summary).unwrap())
        })
        .collect()
}

/// `also_drop`: blocks of `summary.json` left out besides the performance
/// (the `program` block names the build, which differs between builds).
fn same_outputs(reference: &Path, other: &Path, what: &str, also_drop: &[&str]) {
    let (a, b) = (outputs(reference, also_drop), outputs(other, also_drop));
    let names = |v: &[(String, Vec<u8>)]| v.iter().map(|f| f.0.clone()).collect::<Vec<_>>();
    assert_eq!(names(&a), names(&b), "{what}: the files differ");
    assert!(
        a.len() >= 7,
        "{what}: too few files compared: {:?}",
        names(&a)
    );
    for ((name, x), (_, y)) in a.iter().zip(&b) {
        if name.ends_with(".gsd") && resumed(other) {
            // The GSD library lays out its index by the history of opens
            // (a checkpoint marks the file): frames, not bytes.
            let frames = |dir: &Path| common::gsd_frames(&dir.join(name));
            assert!(
                frames(reference) == frames(other),
                "{what}: the frames of {name} differ from the one-process run"
            );
            continue;
        }
        assert!(x == y, "{what}: {name} differs from the one-process run");
    }
}

/// Whether the run in `dir` was stopped and resumed (its summary says so).
fn resumed(dir: &Path) -> bool {
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
    summary["performance"]["resumed"] == serde_json::Value::Bool(true)
}

/// Each of the `ranks` ranks (more than one) reported the domains it ran, and together they
/// ran every domain once (the work was shared out, not done by all).
fn shared_out(output: &Output, ranks: usize) {
    let stderr = String::from_utf8_lossy(&output.stderr);
    let reports: Vec<(usize, usize)> = stderr
        .lines()
        .filter_map(|line| {
            let rest = line.strip_prefix("MPI rank ")?;
            let (_, ran) = rest.split_once(": ran ")?;
            let mut words = ran.split(' ');
            let ran: usize = words.next()?.parse().ok()?;
            let of: usize = words.nth(1)?.parse().ok()?;
            Some((ran, of))
        })
        .collect();
    assert_eq!(reports.len(), ranks, "one report per rank: {stderr}");
    let total = reports[0].1;
    assert_eq!(
        reports.iter().map(|r| r.0).sum::<usize>(),
        total,
        "{stderr}"
    );
    assert!(reports.iter().all(|r| r.0 < total), "{stderr}");
}

#[test]
fn the_same_bytes_on_one_to_four_ranks_as_one_process() {
    let dir = scratch("identity");
    let scene = scene(&dir, 1200, 80.0, "domain_side_um: Some(8.0)");
    let reference = dir.join("one-process");
    succeeded(&plain(BIN, &scene, &reference), "the one-process run");
    if let Ok(bin) = std::env::var("DEPOSIT_PLAIN_BIN") {
        let out = dir.join("without-feature");
        succeeded(&plain(&bin, &scene, &out), "the build without the feature");
        same_outputs(
            &reference,
            &out,
            "the build without the feature",
            &["program"],
        );
    }
    for ranks in 1..=4 {
        let out = dir.join(format!("np{ranks}"));
        let output = mpirun(ranks, &[], &scene, &out);
        succeeded(&output, &format!("-np {ranks}"));
        if ranks > 1 {
            shared_out(&output, ranks);
        }
        same_outputs(&reference, &out, &format!("-np {ranks}"), &[]);
    }
    // Ranks x threads: each rank's crew shares out its domains of a phase.
    let out = dir.join("np2-threads2");
    let output = mpirun_on_threads(2, 2, &[], &scene, &out);
    succeeded(&output, "-np 2 --threads 2");
    shared_out(&output, 2);
    same_outputs(&reference, &out, "-np 2 --threads 2", &[]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Each rank's counts from its report line: exchanges, records, rows,
/// bytes sent, bytes received.
fn traffic(output: &Output) -> Vec<[u64; 5]> {
    let stderr = String::from_utf8_lossy(&output.stderr);
    let number = |line: &str, before: &str| -> u64 {
        let (head, _) = line.split_once(before).expect(before);
        let word = head.rsplit([' ', '(']).next().unwrap();
        word.parse()
            .unwrap_or_else(|_| panic!("{before} in {line}"))
    };
    stderr
        .lines()
        .filter(|l| l.starts_with("MPI rank ") && l.contains(" exchanges ("))
        .map(|l| {
            let fields = [
                " exchanges (",
                " records,",
                " rows)",
                " bytes sent",
                " received",
            ];
            fields.map(|f| number(l, f))
        })
        .collect()
}

#[test]
fn the_same_bytes_on_eight_ranks_with_every_byte_of_the_exchanges_accounted_for() {
    // An 80 um drop in 8 um domains: 13 x 13 domains in 25 of the capillary
    // sweep's 3 x 3 blocks, but only 5 rows of them: more ranks than rows,
    // which strips could not share out, each rank a patch of blocks along
    // the curve. Without the flow, whose steps at 8 um domains pass the
    // allowance (one exchange per domain, docs/SCALING.md): every sweep in
    // colour phases, a few seconds.
    let dir = scratch("eight");
    let path = scene(&dir, 400, 80.0, "domain_side_um: Some(8.0)");
    let text = std::fs::read_to_string(&path).unwrap();
    let text = text
        .replace("advection: true", "advection: false")
        .replace("drying_time_s: 0.03", "drying_time_s: 0.005")
        .replace("every_ticks: 50", "every_ticks: 10");
    std::fs::write(&path, text).unwrap();
    let reference = dir.join("one-process");
    succeeded(&plain(BIN, &path, &reference), "the one-process run");
    let out = dir.join("np8");
    let output = mpirun(8, &[], &path, &out);
    succeeded(&output, "-np 8");
    shared_out(&output, 8);
    same_outputs(&reference, &out, "-np 8", &[]);
    // Every rank's message: a header, its records, its rows; every rank
    // receives every other rank's (docs/SCALING.md's fit).
    let ranks = traffic(&output);
    assert_eq!(ranks.len(), 8);
    let all_sent: u64 = ranks.iter().map(|r| r[3]).sum();
    for [exchanges, records, rows, sent, received] in &ranks {
        assert_eq!(
            *exchanges, ranks[0][0],
            "every rank takes part in every exchange"
        );
        assert_eq!(*sent, 8 * exchanges + 77 * records + 21 * rows);
        assert_eq!(*received, all_sent - sent);
    }
    assert!(
        ranks.iter().filter(|r| r[2] > 0).count() > 4,
        "most ranks changed rows: {ranks:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_same_bytes_when_every_message_crosses_tcp() {
    // The transport is what this test is about, so the layout is coarser
    // than the others' (7 x 7 domains of 20 um, 16 or 17 a rank): 6 564
    // exchanges a rank in place of 8 um's 123 304. An exchange over TCP
    // waits for every rank to be scheduled, and on two busy cores that is a
    // time slice each (6 ms measured): with 8 um domains the run took 17.9 s
    // on idle cores and passed its 300 s bound in a CI whose cores two
    // builds shared; with 20 um, 1.3 s idle and 43 s beside two busy loops.
    let dir = scratch("tcp");
    let scene = scene(&dir, 800, 80.0, "domain_side_um: Some(20.0)");
    let reference = dir.join("one-process");
    succeeded(&plain(BIN, &scene, &reference), "the one-process run");
    let out = dir.join("tcp");
    let tcp = ["--mca", "pml", "ob1", "--mca", "btl", "tcp,self"];
    succeeded(&mpirun(3, &tcp, &scene, &out), "-np 3 over TCP");
    same_outputs(&reference, &out, "-np 3 over TCP", &[]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn ranks_that_own_no_particle_change_nothing() {
    // Three particles, four ranks: one rank at least owns none.
    let dir = scratch("empty");
    let scene = scene(&dir, 3, 80.0, "domain_side_um: Some(8.0)");
    let reference = dir.join("one-process");
    succeeded(&plain(BIN, &scene, &reference), "the one-process run");
    let out = dir.join("np4");
    succeeded(&mpirun(4, &[], &scene, &out), "-np 4");
    same_outputs(&reference, &out, "-np 4 with three particles", &[]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_run_passing_over_gives_the_same_bytes_on_three_ranks() {
    // Rows aloft move out of the grid, on their owner's rank and on the
    // others that apply the move (MODEL.md "Passing over").
    let dir = scratch("passing-over");
    let path = scene(&dir, 800, 80.0, "domain_side_um: Some(8.0)");
    let vertical = "vertical: (marangoni_number: 150.0, sedimentation: true, passing_over: true), ";
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(
        &path,
        text.replace("time_step_s:", &format!("{vertical}time_step_s:")),
    )
    .unwrap();
    let reference = dir.join("one-process");
    succeeded(&plain(BIN, &path, &reference), "the one-process run");
    let out = dir.join("np3");
    succeeded(&mpirun(3, &[], &path, &out), "-np 3");
    same_outputs(&reference, &out, "-np 3, passing over", &[]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn more_ranks_than_the_layout_shares_out_are_refused_before_any_work() {
    // The default layout of a 40 um drop: a few domains per side, so 16
    // ranks have no row to own.
    let dir = scratch("refused");
    let scene = scene(&dir, 100, 40.0, "");
    let out = dir.join("np16");
    let output = mpirun(16, &[], &scene, &out);
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("numerics.domain_side_um") && stderr.contains("16 ranks"),
        "{stderr}"
    );
    assert!(!out.exists(), "a refused run wrote {}", out.display());
    let _ = std::fs::remove_dir_all(&dir);
}

/// The exit code of a run that stopped early with everything saved.
const EXIT_INTERRUPTED: i32 = 75;

/// The stopped run's folder (`.<target>.partial-<pid>`) beside `target`.
fn stopped_folder(target: &Path) -> Option<PathBuf> {
    let prefix = format!(".{}.partial-", target.file_name()?.to_str()?);
    std::fs::read_dir(target.parent()?)
        .ok()?
        .flatten()
        .map(|e| e.path())
        .find(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with(&prefix)
        })
}

fn stopped(output: &Output, what: &str) {
    assert_eq!(
        output.status.code(),
        Some(EXIT_INTERRUPTED),
        "{what}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
}

/// A checkpoint file less its wall time (and the checksum that covers
/// it): the header, then the body after the repeat, the seed (varints)
/// and the wall-clock seconds (8 bytes).
fn without_wall_time(bytes: &[u8]) -> Vec<u8> {
    let header = b"deposit checkpoint\n".len() + 4 + 8;
    let mut at = header + 8;
    for _ in 0..2 {
        while bytes[at] & 0x80 != 0 {
            at += 1;
        }
        at += 1;
    }
    [&bytes[..header], &bytes[header + 8..at], &bytes[at + 8..]].concat()
}

/// `deposit resume DIR` (no launcher when `ranks` is 0) with `bin`.
fn resume(bin: &str, ranks: usize, dir: &Path) -> Output {
    let args = [std::ffi::OsStr::new("resume"), dir.as_os_str()];
    run_bounded(match ranks {
        0 => {
            let mut command = Command::new(bin);
            command.args(args);
            command
        }
        _ => mpirun_command(ranks, &[], &args),
    })
}

#[test]
fn a_run_stopped_on_three_ranks_resumes_on_two_and_on_one_to_the_same_bytes() {
    let dir = scratch("resume");
    let scene = scene(&dir, 800, 80.0, "domain_side_um: Some(8.0)");
    let reference = dir.join("one-process");
    succeeded(&plain(BIN, &scene, &reference), "the one-process run");
    let stop = |out: &Path, ranks: usize| {
        let mut args = vec![std::ffi::OsStr::new("run"), scene.as_os_str()];
        args.extend([std::ffi::OsStr::new("--out"), out.as_os_str()]);
        args.extend(["--stop-after-tick", "140"].map(std::ffi::OsStr::new));
        let output = run_bounded(match ranks {
            0 => {
                let mut command = Command::new(BIN);
                command.args(&args);
                command
            }
            _ => mpirun_command(ranks, &[], &args),
        });
        stopped(&output, &format!("the stop on {ranks} ranks"));
        stopped_folder(out).expect("a stopped run folder")
    };
    let (three, one) = (stop(&dir.join("np3"), 3), stop(&dir.join("single"), 0));
    // Rank 0 wrote the checkpoint a single process writes at that tick.
    for k in 0..2 {
        let file =
            |d: &Path| std::fs::read(d.join(format!("checkpoint/repeat-{k}.state"))).unwrap();
        assert!(
            without_wall_time(&file(&three)) == without_wall_time(&file(&one)),
            "repeat {k}: the checkpoint of 3 ranks is not that of one process"
        );
    }
    succeeded(&resume(BIN, 2, &one), "the resume on 2 ranks");
    // A resumed run's `program` block lists each process that worked on it.
    let program = &["program"][..];
    same_outputs(
        &reference,
        &dir.join("single"),
        "resumed on 2 ranks",
        program,
    );
    let bin = std::env::var("DEPOSIT_PLAIN_BIN").unwrap_or(BIN.to_string());
    succeeded(&resume(&bin, 0, &three), "the resume on one process");
    same_outputs(
        &reference,
        &dir.join("np3"),
        "stopped on 3, resumed on 1",
        program,
    );
    // A job requeued after the run finished: nothing to do, exit 0.
    let again = resume(BIN, 2, &dir.join("np3"));
    succeeded(&again, "a resume of the finished run on 2 ranks");
    assert!(String::from_utf8_lossy(&again.stderr).contains("nothing to do"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Starts `deposit run SCENE --out OUT` on 3 ranks, waits for `ready` (a
/// path in the run folder) and does `act` to the job; its output.
fn run_and(mca: &[&str], scene: &Path, out: &Path, ready: &str, act: impl FnOnce(u32)) -> Output {
    let args = [
        std::ffi::OsStr::new("run"),
        scene.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ];
    let mut command = mpirun_command(3, mca, &args);
    command.args(["--checkpoint-every", "1"]);
    let child = command
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("mpirun on the PATH");
    let id = child.id();
    let started = Instant::now();
    while !stopped_folder(out).is_some_and(|d| d.join(ready).exists()) {
        assert!(started.elapsed() < DEADLOCK, "no {ready} in the run folder");
        std::thread::sleep(Duration::from_millis(20));
    }
    act(id);
    let (done, waited) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = done.send(child.wait_with_output());
    });
    match waited.recv_timeout(DEADLOCK) {
        Ok(output) => output.unwrap(),
        Err(_) => {
            let _ = Command::new("kill").args(["-9", &id.to_string()]).status();
            panic!("the job did not end within {DEADLOCK:?} of the signal: a rank waits");
        }
    }
}

fn signal(pid: u32, name: &str) {
    assert!(
        Command::new("kill")
            .args(["-s", name, &pid.to_string()])
            .status()
            .unwrap()
            .success()
    );
}

/// The pid of rank `rank` among the children of `mpirun` (`launcher`).
fn rank_pid(launcher: u32, rank: usize) -> u32 {
    let wanted = format!("OMPI_COMM_WORLD_RANK={rank}");
    let children =
        std::fs::read_to_string(format!("/proc/{launcher}/task/{launcher}/children")).unwrap();
    children
        .split_whitespace()
        .map(|p| p.parse::<u32>().unwrap())
        .find(|p| {
            std::fs::read(format!("/proc/{p}/environ"))
                .is_ok_and(|e| e.split(|&b| b == 0).any(|v| v == wanted.as_bytes()))
        })
        .expect("rank among mpirun's children")
}

#[test]
fn a_signal_or_a_killed_rank_leaves_a_checkpoint_that_resumes_exactly() {
    let dir = scratch("faults");
    // 10 000 ticks a repeat, so that the job is still running when the test
    // acts, on an idle machine too: SIGTERM reaches the ranks only after
    // mpirun's 5 s kill delay, and 1000 ticks (a tick takes a millisecond
    // or two over 3 ranks on 2 idle cores) ended before it in a fresh CI
    // run. The signals stop it early; each resume, on one process, runs
    // the rest.
    let path = scene(&dir, 400, 80.0, "domain_side_um: Some(8.0)");
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(
        &path,
        text.replace("drying_time_s: 0.03", "drying_time_s: 1.0"),
    )
    .unwrap();
    let reference = dir.join("one-process");
    succeeded(&plain(BIN, &path, &reference), "the one-process run");
    // SIGUSR1 (mpirun forwards it), then SIGTERM with mpirun's kill delay
    // raised (it passes SIGTERM on after that delay, and SIGKILLs as long
    // after; mpirun itself then exits 1, having been told to end).
    let sigterm = ["--mca", "odls_base_sigkill_timeout", "5"];
    for (name, mca) in [("USR1", &[][..]), ("TERM", &sigterm[..])] {
        let out = dir.join(name);
        // After a first periodic checkpoint: the repeat is under way.
        let ready = "checkpoint/repeat-0.state";
        let output = run_and(mca, &path, &out, ready, |id| signal(id, name));
        let stderr = String::from_utf8_lossy(&output.stderr);
        match name {
            "USR1" => stopped(&output, "SIGUSR1 to mpirun"),
            // The first repeat may have finished before the delay ran out.
            _ => assert!(
                stderr.contains("stopped early: ") && stderr.contains("checkpointed in"),
                "SIGTERM: {stderr}"
            ),
        }
        let folder = stopped_folder(&out).unwrap();
        succeeded(
            &resume(BIN, 0, &folder),
            &format!("the resume after SIG{name}"),
        );
        same_outputs(
            &reference,
            &out,
            &format!("stopped by SIG{name}, resumed"),
            &["program"],
        );
    }
    // A rank killed after a periodic checkpoint: the job ends, the
    // checkpoint resumes.
    let out = dir.join("killed");
    let output = run_and(&[], &path, &out, "checkpoint/repeat-0.state", |id| {
        let _ = Command::new("kill")
            .args(["-9", &rank_pid(id, 1).to_string()])
            .status();
    });
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("rank 1") && stderr.contains("signal 9"),
        "{stderr}"
    );
    succeeded(
        &resume(BIN, 0, &stopped_folder(&out).unwrap()),
        "the resume after a killed rank",
    );
    same_outputs(
        &reference,
        &out,
        "a rank killed, resumed on one process",
        &["program"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}
