//! Command-line ergonomics: `--set` overrides validated like the file,
//! `deposit scenes` listing every scene, and the other commands run as a
//! user runs them.

mod common;

use common::{deposit, deposit_in};
use deposit::scene::{apply_overrides, load_scene};

#[test]
fn set_overrides_fields_and_is_validated_like_the_file() {
    let mut loaded = load_scene(None).unwrap();
    apply_overrides(
        &mut loaded,
        &[
            "droplet.drying_time_s=2.5".into(),
            "diffusion.step=Planar".into(),
            "outputs.profile_bins=7".into(),
            // An optional section left out of the scene is created.
            "outputs.trajectory.every_ticks=5".into(),
            // Enum variants inside a list (they became `null`).
            "outputs.trajectory.formats=[Xyz, Gsd]".into(),
            // A variant with fields (its name was dropped: "unknown variant `flux`").
            "droplet.evaporation=Profile(flux: [(0.0, 1.0), (1.0, 2.0)])".into(),
        ],
    )
    .unwrap();
    assert_eq!(
        loaded.scene().droplet.evaporation,
        deposit::scene::Evaporation::Profile {
            flux: vec![(0.0, 1.0), (1.0, 2.0)]
        }
    );
    assert_eq!(loaded.scene().droplet.drying_time_s, 2.5);
    assert_eq!(
        loaded.scene().diffusion.unwrap().step,
        deposit::scene::StepConvention::Planar
    );
    assert_eq!(loaded.scene().outputs.profile_bins, 7);
    // Regression: an optional section could not be removed.
    let mut adsorbing = load_scene(Some(std::path::Path::new(
        "scenes/examples/adc-1s-adsorption.ron",
    )))
    .unwrap();
    assert!(adsorbing.scene().adsorption.is_some());
    apply_overrides(&mut adsorbing, &["adsorption=None".into()]).unwrap();
    assert!(adsorbing.scene().adsorption.is_none());
    let trajectory = loaded.scene().outputs.trajectory.clone().unwrap();
    assert_eq!(trajectory.every_ticks, 5);
    assert_eq!(
        trajectory.formats,
        [
            deposit::scene::TrajectoryFormat::Xyz,
            deposit::scene::TrajectoryFormat::Gsd
        ]
    );
    for (bad, expect) in [
        ("droplet.contact_angle_deg=95", "between 0 and 90"),
        ("droplet.colour=1", "unknown field `colour`"),
        (
            "droplet.drying_time_s=abc",
            "give a number of seconds or the word FromMaterials",
        ),
        ("nosuch.field=1", "unknown field `nosuch`"),
        // Regressions: a non-finite number became `null` ("invalid type:
        // null"), and RON with a syntax error was silently taken as a string.
        ("time_step_s=-inf", "not a finite number"),
        ("time_step_s=NaN", "not a finite number"),
        ("time_step_s=1e999", "not a finite number"),
        ("outputs.profile_times=[0.5, inf]", "not a finite number"),
        ("time_step_s=(1", "not a valid RON value"),
        ("seed", "path.to.field=value"),
    ] {
        let mut loaded = load_scene(None).unwrap();
        let e = apply_overrides(&mut loaded, &[bad.to_string()])
            .unwrap_err()
            .to_string();
        assert!(e.contains(expect), "--set {bad}: {e}");
    }
}

#[test]
fn check_accepts_set_and_scenes_lists_the_paper_scenes() {
    let out = deposit(&[
        "check",
        "scenes/paper/adc-1s.ron",
        "--set",
        "droplet.drying_time_s=10.0",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("ticks                       100000"));
    // The masked example: the flux named, where it drives the liquid inward.
    let out = deposit(&["check", "scenes/examples/adc-1s-masked.ron"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}");
    for part in [
        "(tabulated flux: v_r(R/2) = 4.8",
        "the flow points inward over rt = 0.7",
    ] {
        assert!(text.contains(part), "{part:?} missing from\n{text}");
    }
    let out = deposit(&["scenes"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("built-in"));
    for name in [
        "a-1s", "dc-1s", "ac-1s", "ad-1s", "adc-1s", "a-10s", "dc-10s", "ac-10s", "ad-10s",
        "adc-10s",
    ] {
        assert!(
            text.contains(&format!("scenes/paper/{name}.ron")),
            "{name} missing from\n{text}"
        );
    }
}

#[test]
fn animate_writes_a_gif_with_the_requested_frames() {
    let out = common::scratch_path("animate");
    deposit(&[
        "run",
        "--out",
        out.to_str().unwrap(),
        "--repeats",
        "1",
        "--set",
        "droplet.drying_time_s=0.05",
        "--animate",
        "5",
    ]);
    let gif = std::fs::read(out.join("animation.gif")).unwrap();
    assert_eq!(&gif[..6], b"GIF89a");
    // One graphic control extension per frame.
    let frames = gif.windows(3).filter(|w| *w == [0x21, 0xF9, 0x04]).count();
    assert_eq!(frames, 5);
    for picture in [
        "final.png",
        "final.svg",
        "profile.png",
        "evolution.png",
        "front.png",
    ] {
        assert!(out.join(picture).exists(), "{picture} missing");
    }
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn no_arguments_runs_the_built_in_default_scene_exactly_as_run_does() {
    // The README's first command, `cargo run --release`, is the binary with
    // no arguments, here off a terminal (stderr is a pipe, as in a job log).
    // Regression: it built its options by `Default`, not by clap, so it
    // checkpointed on every tick and logged a progress line on every report
    // (about 300 lines and 1.3 GB of checkpoints for the default scene).
    let bare_dir = common::scratch("cli-no-args");
    let run_dir = common::scratch("cli-no-args-run");
    let bare = deposit_in(&bare_dir, &[]);
    let run = deposit_in(&run_dir, &["run"]);
    for (what, out) in [("deposit", &bare), ("deposit run", &run)] {
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            out.status.success(),
            "{what}: exit {:?}: {stderr}",
            out.status
        );
        assert!(
            stderr.lines().count() <= 3,
            "{what} logged more than a handful of lines off a terminal:\n{stderr}"
        );
        assert!(String::from_utf8_lossy(&out.stdout).contains("scene `default`"));
    }
    let summary = |dir: &std::path::Path| -> serde_json::Value {
        let text = std::fs::read_to_string(dir.join("runs/default/summary.json")).unwrap();
        serde_json::from_str(&text).unwrap()
    };
    let (mut bare_summary, mut run_summary) = (summary(&bare_dir), summary(&run_dir));
    // The periodic checkpoint is every 10:00; a run of a few seconds writes none.
    assert_eq!(bare_summary["performance"]["checkpoints_written"], 0);
    assert_eq!(run_summary["performance"]["checkpoints_written"], 0);
    assert_eq!(
        bare_summary["performance"]["threads"],
        run_summary["performance"]["threads"]
    );
    bare_summary["performance"] = serde_json::Value::Null;
    run_summary["performance"] = serde_json::Value::Null;
    assert_eq!(bare_summary, run_summary, "the bare form ran another scene");
    for file in ["scene.ron", "summary.json", "final.png", "particles-1.csv"] {
        assert!(
            bare_dir.join("runs/default").join(file).is_file(),
            "{file} missing"
        );
    }
    std::fs::remove_dir_all(bare_dir).unwrap();
    std::fs::remove_dir_all(run_dir).unwrap();
}

#[test]
fn force_never_replaces_what_is_not_an_earlier_run_folder() {
    let quick = [
        "--repeats",
        "1",
        "--set",
        "droplet.drying_time_s=0.01",
        "--set",
        "time_step_s=1e-3",
        "--force",
    ];
    let dir = common::scratch("cli-force");
    let inner = dir.join("sandbox");
    std::fs::create_dir_all(&inner).unwrap();
    std::fs::write(inner.join("keep.txt"), "keep").unwrap();
    std::fs::write(dir.join("parent.txt"), "parent").unwrap();
    let mut unrelated = dir.join("unrelated");
    std::fs::create_dir_all(&unrelated).unwrap();
    std::fs::write(unrelated.join("data.txt"), "data").unwrap();
    for out in [".", "..", "/", unrelated.to_str().unwrap()] {
        let mut args = vec!["run", "--out", out];
        args.extend(quick);
        let result = deposit_in(&inner, &args);
        assert!(!result.status.success(), "--out {out} --force was accepted");
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert!(
            stderr.contains("never writes") || stderr.contains("not an earlier run folder"),
            "--out {out}: {stderr}"
        );
    }
    assert_eq!(
        std::fs::read_to_string(inner.join("keep.txt")).unwrap(),
        "keep"
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("parent.txt")).unwrap(),
        "parent"
    );
    assert_eq!(
        std::fs::read_to_string(unrelated.join("data.txt")).unwrap(),
        "data"
    );
    // An earlier run folder is replaced, and nothing is left beside it.
    unrelated = dir.join("earlier");
    for _ in 0..2 {
        let mut args = vec!["run", "--out", unrelated.to_str().unwrap()];
        args.extend(quick);
        let result = deposit_in(&inner, &args);
        assert!(
            result.status.success(),
            "{}",
            String::from_utf8_lossy(&result.stderr)
        );
    }
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["earlier", "parent.txt", "sandbox", "unrelated"]);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn collect_and_replot_refuse_what_is_not_theirs() {
    let tmp = common::scratch("cli-refuse");
    // Regression: `collect` took a summary.json of `[]` and wrote an empty table.
    let ws = tmp.join("ws");
    let out = deposit(&[
        "sweep",
        "tests/sweeps/tiny.ron",
        "--workspace",
        ws.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let point = std::fs::read_dir(ws.join("workspace"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    std::fs::create_dir_all(point.join("run")).unwrap();
    std::fs::write(point.join("run/summary.json"), "[]").unwrap();
    let out = deposit(&["collect", ws.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && stderr.contains("not a summary.json"),
        "{stderr}"
    );
    // Regression: `convergence --replot` of an empty table overwrote the picture.
    let csv = tmp.join("convergence.csv");
    std::fs::write(&csv, "").unwrap();
    std::fs::write(tmp.join("convergence.png"), "a picture").unwrap();
    let out = deposit(&["convergence", "--replot", csv.to_str().unwrap()]);
    assert!(!out.status.success(), "an empty table was re-plotted");
    assert_eq!(
        std::fs::read(tmp.join("convergence.png")).unwrap(),
        b"a picture"
    );
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn print_scene_loads_back_to_the_same_scene_and_observables_lists_every_key() {
    for scene in [None, Some("scenes/examples/adc-1s-masked.ron")] {
        let mut args = vec!["check", "--print-scene"];
        args.extend(scene);
        let out = deposit(&args);
        assert!(out.status.success());
        let text = String::from_utf8(out.stdout).unwrap();
        assert!(text.contains("evaporation:"), "{text}");
        let printed = deposit::scene::parse_scene(&text, "printed").unwrap();
        let path = scene.map(std::path::Path::new);
        assert_eq!(printed.scene(), load_scene(path).unwrap().scene());
    }
    let out = deposit(&["observables"]);
    let table = String::from_utf8(out.stdout).unwrap();
    for number in deposit::analysis::catalogue::summary_numbers() {
        assert!(
            table.contains(&format!("| `{}` | {} |", number.key, number.unit)),
            "{} missing",
            number.key
        );
    }
    // Every number a run writes has its unit in summary.json.
    let dir = common::scratch("cli-units");
    let run = deposit_in(&dir, &["run", "--set", "droplet.drying_time_s=0.05"]);
    assert!(run.status.success());
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("runs/default/summary.json")).unwrap(),
    )
    .unwrap();
    for read in deposit::analysis::catalogue::read(&summary) {
        assert_eq!(
            summary["units"][&read.key], read.unit,
            "units of {}",
            read.key
        );
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn force_replaces_only_folders_of_deposits_own_files_and_never_a_home_ancestor() {
    let quick = [
        "--repeats",
        "1",
        "--set",
        "droplet.drying_time_s=0.01",
        "--set",
        "time_step_s=1e-3",
        "--force",
    ];
    let dir = common::scratch("cli-force-own");
    // An earlier run folder with a user's file in it.
    let earlier = dir.join("earlier");
    let mut args = vec!["run", "--out", earlier.to_str().unwrap()];
    args.extend(quick);
    assert!(deposit_in(&dir, &args).status.success());
    std::fs::create_dir_all(earlier.join("data")).unwrap();
    std::fs::write(earlier.join("data/raw.dat"), "mine").unwrap();
    std::fs::write(earlier.join("notes.txt"), "mine").unwrap();
    // Regression: scene.ron and summary.json sufficed, and data/ was deleted.
    let out = deposit_in(&dir, &args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success(),
        "replaced a folder holding the user's files"
    );
    assert!(
        stderr.contains("data") && stderr.contains("notes.txt"),
        "{stderr}"
    );
    assert_eq!(
        std::fs::read_to_string(earlier.join("data/raw.dat")).unwrap(),
        "mine"
    );
    // Regression: an ancestor of $HOME holding scene.ron and summary.json
    // was replaced, and the home directory with it.
    let home = dir.join("users/me");
    std::fs::create_dir_all(&home).unwrap();
    let ancestor = dir.join("users");
    std::fs::write(ancestor.join("scene.ron"), "x").unwrap();
    std::fs::write(ancestor.join("summary.json"), "{}").unwrap();
    let mut args = vec!["run", "--out", ancestor.to_str().unwrap()];
    args.extend(quick);
    let out = common::deposit_command(&args)
        .current_dir(&dir)
        .env("HOME", &home)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{stderr}");
    assert!(
        stderr.contains("ancestor of your home directory"),
        "{stderr}"
    );
    assert!(home.is_dir());
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_file_on_the_output_path_is_named() {
    // Regression: `--out existing_file/sub` said only "File exists".
    let dir = common::scratch("cli-file-on-path");
    std::fs::write(dir.join("notes.txt"), "keep").unwrap();
    for out in ["notes.txt/sub", "notes.txt/a/b"] {
        let run = deposit_in(&dir, &["run", "--out", out, "--repeats", "1"]);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(1), "{stderr}");
        assert!(
            stderr.contains("notes.txt is a file, not a folder") && !stderr.contains("File exists"),
            "{out}: {stderr}"
        );
    }
    assert_eq!(
        std::fs::read_to_string(dir.join("notes.txt")).unwrap(),
        "keep"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn resuming_a_finished_run_has_nothing_to_do_and_exits_0() {
    // Regression: `run --resume` on a finished target exited 1 ("already
    // holds files"), so a job script resubmitted after success failed.
    let dir = common::scratch("cli-resume-finished");
    let quick = ["--repeats", "1", "--set", "droplet.drying_time_s=0.01"];
    let with = |extra: &[&str]| -> Vec<String> {
        let mut args: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
        args.extend(quick.iter().map(|s| s.to_string()));
        args
    };
    let run = |args: &[String]| {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        deposit_in(&dir, &args)
    };
    let first = run(&with(&["run", "--out", "r"]));
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let summary = std::fs::read(dir.join("r/summary.json")).unwrap();
    let again = run(&with(&["run", "--out", "r", "--resume"]));
    let stderr = String::from_utf8_lossy(&again.stderr);
    assert_eq!(again.status.code(), Some(0), "{stderr}");
    assert!(stderr.contains("nothing to do"), "{stderr}");
    // `deposit resume` on the finished folder, and on its temporary folder
    // once it is gone (moved into place).
    for gone in ["r", ".r.partial-4242"] {
        let resumed = deposit_in(&dir, &["resume", gone]);
        let stderr = String::from_utf8_lossy(&resumed.stderr);
        assert_eq!(resumed.status.code(), Some(0), "{gone}: {stderr}");
        assert!(stderr.contains("nothing to do"), "{gone}: {stderr}");
    }
    // Another scene in the target is still refused.
    let mut other = with(&["run", "--out", "r", "--resume"]);
    other.extend(["--set".to_string(), "seed=99".to_string()]);
    let refused = run(&other);
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("already holds files"), "{stderr}");
    assert_eq!(std::fs::read(dir.join("r/summary.json")).unwrap(), summary);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn scenes_lists_the_contact_line_and_the_flux_in_aligned_columns() {
    // Regression: `deposit scenes` omitted the contact-line mode and the
    // flux, and a path longer than its 32-character column pushed the rest
    // of its line out of alignment.
    let out = deposit(&["scenes"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<&str> = text.lines().collect();
    let header = lines[0];
    for heading in ["name", "effects", "N_p", "line", "flux"] {
        assert!(
            header.contains(heading),
            "{heading:?} missing from {header}"
        );
    }
    let row = |path: &str| {
        *lines
            .iter()
            .find(|l| l.starts_with(path))
            .unwrap_or_else(|| panic!("{path} missing from\n{text}"))
    };
    let cells = |line: &str| {
        line.split_whitespace()
            .map(str::to_string)
            .collect::<Vec<_>>()
    };
    let sj = cells(row("scenes/examples/adc-1s-stick-jump.ron"));
    assert!(
        sj.ends_with(&["SJ".into(), "5°".into(), "Deegan".into()]),
        "{sj:?}"
    );
    let uniform = cells(row("scenes/examples/adc-1s-uniform-constant-angle.ron"));
    assert!(
        uniform.ends_with(&["CA".into(), "Uniform".into()]),
        "{uniform:?}"
    );
    // Every valid scene's name starts in the header's `name` column, however
    // long its path (the longest here is over 45 characters).
    let name_at = header.find("name").unwrap();
    let longest = lines
        .iter()
        .map(|l| l.split("  ").next().unwrap_or("").len())
        .max()
        .unwrap();
    assert!(longest > 40, "{longest}");
    for line in lines.iter().skip(1).filter(|l| !l.contains("invalid:")) {
        let (before, after) = line.split_at(name_at);
        assert!(
            before.ends_with("  ") && !after.starts_with(' '),
            "the name is not in its column:\n{header}\n{line}"
        );
    }
}

/// `deposit run`'s arguments as the command line gives them.
#[derive(clap::Parser)]
struct RunLine {
    #[command(flatten)]
    run: deposit::cli::args::RunArgs,
}

#[test]
fn without_an_effect_the_automatic_step_is_derived_again() {
    use clap::Parser;
    // `scenes/lab/water-1ul-30deg.ron`'s forms on a drop small enough to
    // load at once: advection sets its automatic step.
    let tmp = common::scratch("cli-auto");
    let text = |advection: bool| {
        format!(
            "Scene(name: \"auto\", droplet: (contact_radius_um: 60.0, contact_angle_deg: 10.0, \
             drying_time_s: FromMaterials), particles: (count: 900, radius_um: 0.35), \
             effects: (diffusion: true, advection: {advection}, capillary_attraction: false), \
             diffusion: (diffusivity_um2_per_s: StokesEinstein), time_step_s: Auto, seed: 1)"
        )
    };
    let path = tmp.join("auto.ron");
    std::fs::write(&path, text(true)).unwrap();
    let shown = path.display().to_string();
    let args = |extra: &[&str]| {
        let line = [&["deposit", shown.as_str()], extra].concat();
        deposit::cli::run::scene_from_args(&RunLine::parse_from(line).run).unwrap()
    };
    let with_all = args(&[]);
    let without = args(&["--without", "advection", "--seed", "5"]);
    let written = deposit::scene::parse_scene(&text(false), "auto.ron").unwrap();
    assert_ne!(without.time_step_s, with_all.time_step_s);
    assert_eq!(without.time_step_s.to_bits(), written.time_step_s.to_bits());
    assert_eq!(without.derived().total_ticks, written.derived().total_ticks);
    // `--repeats` and `--seed` change nothing else.
    let seeded = args(&["--seed", "5", "--repeats", "3"]);
    assert_eq!(seeded.time_step_s.to_bits(), with_all.time_step_s.to_bits());
    assert_eq!((seeded.seed, seeded.repeats), (5, 3));
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn a_file_name_with_control_characters_is_echoed_escaped() {
    // Regression: an error echoed a file name's escape sequence (here one
    // that clears the terminal) and U+202E raw, where --set's echoes were
    // escaped.
    let name = "x\u{1b}[2Jy\u{202e}z";
    for args in [
        vec!["check".to_string(), format!("{name}.ron")],
        vec!["analyse".to_string(), format!("{name}.csv")],
        vec![
            "run".to_string(),
            "--out".to_string(),
            format!("/dev/null/{name}"),
        ],
    ] {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = deposit(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(
            !stderr.contains('\u{1b}') && !stderr.contains('\u{202e}'),
            "{args:?}: {stderr:?}"
        );
        assert!(
            stderr.contains(r"x\u{1b}[2Jy\u{202e}z"),
            "{args:?}: {stderr}"
        );
    }
}

#[test]
fn a_ten_thousand_character_path_is_echoed_cut() {
    // Regression: a 10,000-character scene path came back whole in its
    // error, a 10 kB message; its start and end now frame the cut.
    let path = format!("start{}end.ron", "a".repeat(10_000));
    let out = deposit(&["check", &path]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.len() < 1_000, "{} bytes: {stderr}", stderr.len());
    assert!(
        stderr.contains("start")
            && stderr.contains("aend.ron")
            && stderr.contains("characters cut"),
        "{stderr}"
    );
}

#[test]
fn bench_quick_runs_every_part_to_its_targets() {
    // `deposit bench` as a user runs it, shortened: every part that fits
    // 9000 particles prints its table and the targets close the report
    // (no part may panic: its same-physics part once did at 90k, on a
    // drying time of no whole number of ticks; src/studies/bench tests).
    let out = deposit(&["bench", "--quick", "--max-particles", "9000"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for part in [
        "## Paper scenes",
        "## Cost against size",
        "## Same physics at three sizes",
        "## Same physics, whole runs",
        "## The paper's drop on every core",
        "## Parallel repeats",
        "## Targets",
    ] {
        assert!(text.contains(part), "no {part:?} in:\n{text}");
    }
}
