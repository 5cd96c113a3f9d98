//! Seeded fuzzing of the files `deposit` reads besides scenes: deposit
//! tables for `analyse` (CSV, TSV, trackpy's), mutated a thousand ways
//! (extreme numbers, deleted or repeated text, quotes, control bytes, a
//! byte-order mark, coincident points); sweep files; and the checkpoint
//! folders of stopped runs (bit flips, truncation, swapped, deleted or
//! foreign files). Each must be refused with an error naming the file, or
//! taken: a resumed run must then give exactly the uninterrupted run's
//! outputs. Nothing may panic, allocate without bound or hang.

use deposit::io::deposit_file::ReadOptions;
use deposit::studies::analyse::{AnalyseOptions, analyse_path};
use rand::RngExt;
use rand_mt::Mt64;
mod common;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

/// Values that broke `analyse` once, and their neighbours.
const EXTREMES: &[&str] = &[
    "0",
    "-0",
    "1e6",
    "-1e6",
    "1e9",
    "1e10",
    "1e300",
    "-1e300",
    "1e-9",
    "1e-320",
    "NaN",
    "inf",
    "-inf",
    "0.35",
    "0.7",
    "3.5",
    "\"\"",
    "\"1,2\"",
    "x",
    "",
    "\u{1b}[2J",
];

/// A small deposit of 300 discs on a loose lattice (x, y in um).
fn base_points() -> Vec<(f64, f64)> {
    (0..300)
        .map(|k| ((k % 20) as f64 * 0.8, (k / 20) as f64 * 0.8))
        .collect()
}

/// The three layouts an experiment or a run gives.
fn sources() -> Vec<(&'static str, String)> {
    let points = base_points();
    let mut ours = String::from("x_um,y_um,state,radius_um\n");
    let mut trackpy = String::from(",y,x,mass,size,ecc,signal,raw_mass,ep,frame\n");
    let mut tsv = String::from("# located by hand\nx_um\ty_um\n");
    for (k, (x, y)) in points.iter().enumerate() {
        ours.push_str(&format!("{x},{y},red,0.35\n"));
        trackpy.push_str(&format!(
            "{k},{},{},5.0,1.2,0.1,3.0,9.0,0.01,0\n",
            y * 10.0,
            x * 10.0
        ));
        tsv.push_str(&format!("{x}\t{y}\n"));
    }
    vec![
        ("ours.csv", ours),
        ("trackpy.csv", trackpy),
        ("hand.tsv", tsv),
    ]
}

fn floor_char(text: &str, mut k: usize) -> usize {
    while !text.is_char_boundary(k) {
        k -= 1;
    }
    k
}

/// One random mutation of a table.
fn mutate(text: &str, rng: &mut Mt64) -> String {
    let lines: Vec<&str> = text.lines().collect();
    if lines.len() < 2 {
        // Nothing left to mutate: a header and one disc again.
        return format!("{text}\nx_um,y_um\n0,0\n");
    }
    match rng.random_range(0..7) {
        // A field replaced by an extreme value.
        0 | 1 => {
            let k = rng.random_range(0..lines.len());
            let mut fields: Vec<String> = lines[k].split([',', '\t']).map(String::from).collect();
            let f = rng.random_range(0..fields.len());
            fields[f] = EXTREMES[rng.random_range(0..EXTREMES.len())].to_string();
            let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
            out[k] = fields.join(if text.contains('\t') { "\t" } else { "," });
            out.join("\n")
        }
        // A short run of characters deleted.
        2 => {
            let a = floor_char(text, rng.random_range(0..text.len()));
            let b = floor_char(text, (a + rng.random_range(1..12)).min(text.len()));
            format!("{}{}", &text[..a], &text[b..])
        }
        // A line repeated many times (coincident points).
        3 => {
            let k = rng.random_range(1..lines.len());
            let copies = [1, 10, 1000][rng.random_range(0..3)];
            let mut out: Vec<&str> = lines.clone();
            for _ in 0..copies {
                out.insert(k, lines[k]);
            }
            out.join("\n")
        }
        // A byte-order mark, a quote or a control character somewhere.
        4 => {
            let at = floor_char(text, rng.random_range(0..text.len()));
            let insert = ["\u{feff}", "\"", "\u{0}", "\r", "\t", "#"][rng.random_range(0..6)];
            format!("{}{insert}{}", &text[..at], &text[at..])
        }
        // The header alone, or nothing.
        5 => match rng.random_range(0..2) {
            0 => lines[0].to_string(),
            _ => String::new(),
        },
        // Two lines swapped (the header among them).
        _ => {
            let (i, j) = (
                rng.random_range(0..lines.len()),
                rng.random_range(0..lines.len()),
            );
            let mut out: Vec<&str> = lines.clone();
            out.swap(i, j);
            out.join("\n")
        }
    }
}

#[test]
fn mutated_deposit_tables_are_refused_or_analysed_but_never_panic() {
    let dir = std::env::temp_dir().join(format!("deposit-fuzz-inputs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let sources = sources();
    let mut rng = Mt64::new(20261216);
    let (mut analysed, mut refused) = (0usize, 0usize);
    for case in 0..1500 {
        let (name, base) = &sources[case % sources.len()];
        let mut text = base.clone();
        for _ in 0..rng.random_range(1..4) {
            text = mutate(&text, &mut rng);
        }
        let path = dir.join(name);
        std::fs::write(&path, &text).unwrap();
        let options = AnalyseOptions {
            read: ReadOptions {
                radius_um: Some(0.35),
                pixel_um: Some(0.1),
                frame: None,
            },
            centre: None,
            contact_radius_um: None,
            contact_factor: 1.02,
            profile_bins: 20,
        };
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            analyse_path(&path, &options).map(|a| a.len())
        }));
        match outcome {
            Err(_) => panic!("case {case} (from {name}) panicked; the file was:\n{text}"),
            Ok(Ok(_)) => analysed += 1,
            Ok(Err(e)) => {
                let message = format!("{e:#}");
                assert!(
                    message.contains(path.to_str().unwrap()) || message.contains(name),
                    "case {case}: the error names no file: {message}"
                );
                assert!(
                    !message.contains('\u{1b}'),
                    "case {case}: a raw escape: {message}"
                );
                refused += 1;
            }
        }
    }
    eprintln!("{analysed} analysed, {refused} refused");
    assert!(
        analysed > 150 && refused > 150,
        "{analysed} analysed, {refused} refused"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// One random mutation of a sweep file's text.
fn mutate_sweep(text: &str, rng: &mut Mt64) -> String {
    let values = [
        "0",
        "-1",
        "1e308",
        "NaN",
        "[]",
        "\"\"",
        "()",
        "Uniform",
        "Profile(flux: [])",
        "Profile(flux: [(0.0, 1.0), (1.0, 1e300)])",
        "\"/etc\"",
        "\"../x\"",
        "[1.0, 1.0]",
    ];
    let labels = [
        ", labels: [\"a\", \"a\", \"b\"]",
        ", labels: [\"a\", \"b\", \"c\"]",
        ", labels: [\"a\", \"a\"]",
        ", labels: [\"x y\", \"b\", \"c\"]",
        ", labels: [\"\u{202e}\", \"b\", \"c\"]",
        ", labels: []",
    ];
    match rng.random_range(0..5) {
        4 => text.replacen(
            "])",
            &format!("]{})", labels[rng.random_range(0..labels.len())]),
            1,
        ),
        0 => {
            let at = floor_char(text, rng.random_range(0..text.len()));
            let v = values[rng.random_range(0..values.len())];
            format!("{}{v}{}", &text[..at], &text[at..])
        }
        1 => {
            let a = floor_char(text, rng.random_range(0..text.len()));
            let b = floor_char(text, (a + rng.random_range(1..10)).min(text.len()));
            format!("{}{}", &text[..a], &text[b..])
        }
        2 => text.replacen("0.05", values[rng.random_range(0..values.len())], 1),
        _ => text.replacen(
            "droplet.drying_time_s",
            [
                "seed",
                "particles",
                "nosuch",
                "droplet",
                "",
                "droplet.drying_time_s ",
                " seed",
                "droplet..drying_time_s",
            ][rng.random_range(0..8)],
            1,
        ),
    }
}

#[test]
fn mutated_sweep_files_are_refused_or_loaded_but_never_panic() {
    let dir = std::env::temp_dir().join(format!("deposit-fuzz-sweeps-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bases = [
        std::fs::read_to_string("tests/sweeps/tiny.ron").unwrap(),
        r#"Sweep(name: "f", base: "default", fields: [(field: "droplet.evaporation", values: [Uniform, Profile(flux: [(0.0, 1.0), (1.0, 3.0)])]), (field: "seed", values: [1, 2])], log_x: true)"#.to_string(),
    ];
    let mut rng = Mt64::new(7);
    let (mut loaded, mut refused) = (0, 0);
    for case in 0..600 {
        let mut text = bases[case % bases.len()].clone();
        for _ in 0..rng.random_range(1..3) {
            text = mutate_sweep(&text, &mut rng);
        }
        let path = dir.join("fuzz.ron");
        std::fs::write(&path, &text).unwrap();
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            // The points as sweep.csv's rows show them: their shown values
            // (the folder names are unique by their index prefix alone).
            deposit::studies::sweep::load(&path).map(|l| {
                l.points
                    .iter()
                    .map(|p| p.values.clone())
                    .collect::<Vec<_>>()
            })
        }));
        match outcome {
            Err(_) => panic!("case {case} panicked; the sweep was:\n{text}"),
            Ok(Ok(names)) => {
                // Every point its own row of sweep.csv: no two alike.
                let mut unique = names.clone();
                unique.sort();
                unique.dedup();
                assert_eq!(unique.len(), names.len(), "case {case}: {names:?}\n{text}");
                loaded += 1
            }
            Ok(Err(e)) => {
                let message = format!("{e:#}");
                assert!(
                    message.contains("fuzz.ron"),
                    "case {case}: the error names no file: {message}"
                );
                refused += 1;
            }
        }
    }
    eprintln!("{loaded} loaded, {refused} refused");
    assert!(
        loaded > 30 && refused > 30,
        "{loaded} loaded, {refused} refused"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `deposit args...`: its exit code and its standard error.
fn deposit_stderr(args: &[&str]) -> (Option<i32>, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_deposit"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn negative_and_out_of_range_option_values_are_refused_by_name() {
    // Regression: `--pixel-um -1` gave clap's "unexpected argument '-1'".
    let cases: &[(&[&str], &str)] = &[
        (&["analyse", "x.csv", "--pixel-um"], "--pixel-um"),
        (&["analyse", "x.csv", "--radius-um"], "--radius-um"),
        (
            &["analyse", "x.csv", "--contact-radius-um"],
            "--contact-radius-um",
        ),
        (&["analyse", "x.csv", "--frame"], "--frame"),
        (&["analyse", "x.csv", "--bins"], "--bins"),
        (&["run", "--repeats"], "--repeats"),
        (&["run", "--seed"], "--seed"),
        (&["run", "--threads"], "--threads"),
        (&["run", "--trajectory-every"], "--trajectory-every"),
        (&["run", "--animate"], "--animate"),
        (&["run", "--walltime"], "--walltime"),
        (&["convergence", "--dt"], "--dt"),
        (&["convergence", "--repeats"], "--repeats"),
        (&["resume", "x", "--threads"], "--threads"),
        (&["sweep", "x.ron", "--threads"], "--threads"),
    ];
    let mut rng = Mt64::new(23);
    for (args, option) in cases {
        for value in [
            "-1",
            "-0.5",
            "-1e300",
            "-3",
            &format!("-{}", rng.random_range(1..1_000_000u32)),
        ] {
            let mut all = args.to_vec();
            all.push(value);
            let (code, stderr) = deposit_stderr(&all);
            assert_eq!(code, Some(2), "{all:?}: {stderr}");
            assert!(
                !stderr.contains("unexpected argument") && stderr.contains(option),
                "{all:?}: {stderr}"
            );
            assert!(
                stderr.contains("must be") || stderr.contains("is not"),
                "{all:?} says no valid range: {stderr}"
            );
        }
    }
    // A negative number where one is valid is taken: a centre at -1, 2.
    let (_, stderr) = deposit_stderr(&["analyse", "/nonexistent.csv", "--centre", "-1,2"]);
    assert!(!stderr.contains("unexpected argument"), "{stderr}");
}

#[test]
fn set_echoes_are_sanitized_and_bounded_and_type_errors_read_plainly() {
    // Regression: --set echoed control characters and U+202E raw, a
    // 10,000-character path three times, and serde's "invalid type:
    // string \"abc\", expected f64".
    let hostile = [
        "\u{1b}[31m",
        "\u{202e}",
        "\u{7}",
        "\r",
        "\u{200f}",
        "\u{2066}",
    ];
    let mut rng = Mt64::new(31);
    for case in 0..60 {
        let piece = |rng: &mut Mt64| hostile[rng.random_range(0..hostile.len())];
        let long = "a".repeat([1, 100, 10_000][case % 3]);
        let (path, value) = match case % 4 {
            0 => (
                format!("droplet.{}{long}", piece(&mut rng)),
                "1".to_string(),
            ),
            1 => (
                "droplet.contact_radius_um".to_string(),
                format!("{}{long}", piece(&mut rng)),
            ),
            2 => (
                format!("{long}{}", piece(&mut rng)),
                format!("\"{}\"", piece(&mut rng)),
            ),
            _ => (
                "name".to_string(),
                format!("\"x{}{long}\"", piece(&mut rng)),
            ),
        };
        let set = format!("{path}={value}");
        let (code, stderr) = deposit_stderr(&["check", "--set", &set]);
        assert_eq!(code, Some(1), "case {case}: {stderr}");
        assert!(stderr.len() < 2000, "case {case}: {} bytes", stderr.len());
        let raw = stderr
            .trim_end()
            .chars()
            .find(|c| c.is_control() || ('\u{200b}'..='\u{206f}').contains(c));
        assert_eq!(raw, None, "case {case}: {stderr:?}");
    }
    for (set, says) in [
        (
            "droplet.contact_radius_um=abc",
            "expected a number (such as 2.5 or 1e-3), got the text \"abc\"",
        ),
        (
            "particles.count=1.5",
            "expected a whole number from 0 to 4294967295, got 1.5",
        ),
        (
            "particles.count=-3",
            "expected a whole number from 0 to 4294967295, got -3",
        ),
        ("effects.diffusion=3", "expected true or false, got 3"),
        ("droplet=1", "expected a section"),
    ] {
        let (_, stderr) = deposit_stderr(&["check", "--set", set]);
        assert!(stderr.contains(says), "--set {set}: {stderr}");
    }
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        match entry.file_type().unwrap().is_dir() {
            true => copy_dir(&entry.path(), &target),
            false => {
                std::fs::copy(entry.path(), target).unwrap();
            }
        }
    }
}

/// The files of a stopped run's folder that a mutation may touch.
fn files_of(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir.join("checkpoint"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .chain(std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()))
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    files
}

/// One random damage to a stopped run's folder; says what it did.
fn damage(dir: &Path, other: &Path, rng: &mut Mt64) -> String {
    let files = files_of(dir);
    let file = &files[rng.random_range(0..files.len())];
    let name = file.strip_prefix(dir).unwrap().display().to_string();
    let mut bytes = std::fs::read(file).unwrap();
    match rng.random_range(0..5) {
        0 if !bytes.is_empty() => {
            let bit = rng.random_range(0..bytes.len() * 8);
            bytes[bit / 8] ^= 1 << (bit % 8);
            std::fs::write(file, bytes).unwrap();
            format!("flipped bit {bit} of {name}")
        }
        1 => {
            let keep = rng.random_range(0..bytes.len().max(1));
            std::fs::write(file, &bytes[..keep]).unwrap();
            format!("cut {name} to {keep} bytes")
        }
        2 => {
            let second = &files[rng.random_range(0..files.len())];
            let theirs = std::fs::read(second).unwrap();
            std::fs::write(second, &bytes).unwrap();
            std::fs::write(file, theirs).unwrap();
            format!(
                "swapped {name} and {}",
                second.strip_prefix(dir).unwrap().display()
            )
        }
        3 => {
            std::fs::remove_file(file).unwrap();
            format!("deleted {name}")
        }
        _ => {
            // The same file from another run (another seed).
            let foreign = other.join(file.strip_prefix(dir).unwrap());
            if foreign.is_file() {
                std::fs::copy(&foreign, file).unwrap();
            }
            format!("replaced {name} by another run's")
        }
    }
}

#[test]
fn damaged_checkpoint_folders_are_refused_or_resume_to_the_same_bytes() {
    use deposit::run::control::{Interrupted, RunControl};
    use deposit::run::repeats::{resume_folder, run_to_folder, start_in_folder};
    let tmp = std::env::temp_dir().join(format!("deposit-fuzz-checkpoints-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).unwrap();
    let scene = common::small_scene(12.0, 120, 0.2, 2e-4, "adc")
        .with(|scene| common::with_trajectories(scene, 3, 100))
        .unwrap();
    run_to_folder(&scene, 1, &tmp.join("whole"), false, &|_| {}).unwrap();
    let stop = RunControl {
        stop_after_tick: Some(150),
        ..RunControl::default()
    };
    let stopped = |scene: &deposit::scene::ValidScene, name: &str| -> PathBuf {
        let Err(e) = start_in_folder(scene, 1, &tmp.join(name), false, &stop, &|_| {}) else {
            panic!("the run finished before its stop");
        };
        e.downcast_ref::<Interrupted>()
            .expect("stopped")
            .folder
            .clone()
    };
    let pristine = stopped(&scene, "pristine");
    // Repeat 0 finished, so that the folder holds a finished record too.
    deposit::run::repeat::repeat_to_end(
        &scene,
        0,
        Some(&pristine),
        &RunControl::default(),
        &|_| {},
    )
    .unwrap();
    let foreign_scene = scene.with(|s| s.seed += 1).unwrap();
    let foreign = stopped(&foreign_scene, "foreign");
    let reference = common::outputs(&tmp.join("whole"), false);
    let mut rng = Mt64::new(99);
    let (mut refused, mut resumed) = (0, 0);
    for case in 0..40 {
        let dir = tmp.join(format!(".case{case}.partial-1"));
        copy_dir(&pristine, &dir);
        // The target record names where the outputs go: this case's own.
        let target = tmp.join(format!("case{case}"));
        std::fs::write(
            dir.join("checkpoint/target"),
            format!("{}\nno-force\n", target.display()),
        )
        .unwrap();
        let what = damage(&dir, &foreign, &mut rng);
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            resume_folder(&dir, 1, &RunControl::default(), &|_| {})
        }));
        match outcome {
            Err(_) => panic!("case {case} ({what}) panicked"),
            Ok(Err(e)) => {
                let message = format!("{e:#}");
                assert!(
                    message.contains(&tmp.display().to_string()),
                    "case {case} ({what}): no file named: {message}"
                );
                refused += 1;
            }
            Ok(Ok((out, _))) => {
                // Taken: then exactly the uninterrupted run's outputs.
                let got = common::outputs(&out, false);
                assert_eq!(
                    got.keys().collect::<Vec<_>>(),
                    reference.keys().collect::<Vec<_>>(),
                    "case {case} ({what})"
                );
                for (name, bytes) in &reference {
                    if name.ends_with(".gsd") {
                        let same = common::gsd_frames(&tmp.join("whole").join(name))
                            == common::gsd_frames(&out.join(name));
                        assert!(same, "case {case} ({what}): {name} differs");
                    } else {
                        assert!(bytes == &got[name], "case {case} ({what}): {name} differs");
                    }
                }
                resumed += 1;
            }
        }
    }
    eprintln!("{refused} refused, {resumed} resumed to the same bytes");
    assert!(refused > 10, "{refused} refused, {resumed} resumed");
    std::fs::remove_dir_all(&tmp).unwrap();
}
