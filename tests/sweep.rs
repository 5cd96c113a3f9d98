//! Sweeps: every point runs into its own folder and lands in sweep.csv; the
//! row project has one workspace directory per point and collects like a local
//! sweep.

mod common;

use std::path::Path;

fn deposit(args: &[&str]) -> std::process::Output {
    let out = common::deposit(args);
    assert!(
        out.status.success(),
        "deposit {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn csv_rows(path: &Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

#[test]
fn local_sweep_and_row_workspace_agree() {
    let tmp = std::env::temp_dir().join(format!("deposit-sweep-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    let local = tmp.join("local");
    deposit(&[
        "sweep",
        "tests/sweeps/tiny.ron",
        "--out",
        local.to_str().unwrap(),
    ]);
    let rows = csv_rows(&local.join("sweep.csv"));
    assert_eq!(rows.len(), 4, "header and three points");
    assert_eq!(rows[0][0], "droplet.drying_time_s");
    let times: Vec<&str> = rows[1..].iter().map(|r| r[0].as_str()).collect();
    assert_eq!(times, ["0.05", "0.1", "0.2"]);
    assert!(local.join("sweep.png").exists());

    // The row project: one directory per point with its scene and value.
    let ws = tmp.join("ws");
    deposit(&[
        "sweep",
        "tests/sweeps/tiny.ron",
        "--workspace",
        ws.to_str().unwrap(),
    ]);
    let toml = std::fs::read_to_string(ws.join("workflow.toml")).unwrap();
    assert!(
        toml.contains("name = \"run\"")
            && toml.contains("name = \"collect\"")
            && toml.contains("{directory}")
    );
    let mut dirs: Vec<_> = std::fs::read_dir(ws.join("workspace"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    dirs.sort();
    assert_eq!(dirs.len(), 3);
    let value: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dirs[1].join("value.json")).unwrap())
            .unwrap();
    assert_eq!(value["droplet.drying_time_s"], 0.1);
    // Run the points as row's `run` action would, then collect.
    for dir in &dirs {
        let scene = dir.join("scene.ron");
        deposit(&[
            "run",
            scene.to_str().unwrap(),
            "--out",
            dir.join("run").to_str().unwrap(),
            "--force",
        ]);
    }
    deposit(&["collect", ws.to_str().unwrap()]);
    let collected = csv_rows(&ws.join("sweep.csv"));
    assert_eq!(collected.len(), 4);
    // Same scenes and seeds: the same numbers as the local sweep (wall time aside).
    for (a, b) in rows.iter().zip(&collected) {
        assert_eq!(a[..a.len() - 1], b[..b.len() - 1]);
    }
    std::fs::remove_dir_all(&tmp).unwrap();
}

/// Writes `text` as a sweep file beside the tiny one's base and loads it.
fn load_sweep(name: &str, text: &str) -> anyhow::Result<Vec<deposit::studies::sweep::Point>> {
    let dir = std::env::temp_dir().join(format!("deposit-sweep-load-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.ron"));
    std::fs::write(&path, text).unwrap();
    deposit::studies::sweep::load(&path).map(|loaded| loaded.points)
}

#[test]
fn sweep_files_take_enum_values_and_refuse_what_cannot_run() {
    // Regression: enum variants became `()` and every point failed.
    let points = load_sweep(
        "enums",
        r#"Sweep(name: "e", base: "default", fields: [(field: "diffusion.step", values: [Planar, Paper])])"#,
    )
    .unwrap();
    let steps: Vec<_> = points
        .iter()
        .map(|p| p.scene.diffusion.unwrap().step)
        .collect();
    use deposit::scene::StepConvention::{Paper, Planar};
    assert_eq!(steps, [Planar, Paper]);
    assert_eq!(points[0].values[0].1, "Planar");
    // 10^9 points: refused before any is built (it aborted on memory).
    let many: Vec<String> = (0..1000).map(|k| format!("{}.0", k + 1)).collect();
    let list = many.join(", ");
    let e = load_sweep(
        "many",
        &format!(
            r#"Sweep(name: "m", base: "default", fields: [(field: "droplet.drying_time_s", values: [{list}]), (field: "seed", values: [{list}]), (field: "repeats", values: [{list}])])"#
        ),
    )
    .unwrap_err();
    assert!(
        format!("{e:#}").contains("more than 100000 points"),
        "{e:#}"
    );
    // A plot of a number that does not exist: named, with the valid ones.
    let e = load_sweep(
        "plot",
        r#"Sweep(name: "p", base: "default", fields: [(field: "seed", values: [1, 2])], plot: ["ring_sharpness"])"#,
    )
    .unwrap_err();
    let e = format!("{e:#}");
    assert!(
        e.contains("`ring_sharpness`") && e.contains("peak_density"),
        "{e}"
    );
    // A point whose value is invalid is named.
    let e = load_sweep(
        "bad",
        r#"Sweep(name: "b", base: "default", fields: [(field: "droplet.contact_angle_deg", values: [10.0, 95.0])])"#,
    )
    .unwrap_err();
    assert!(
        format!("{e:#}").contains("p1-contact_angle_deg=95"),
        "{e:#}"
    );
}

#[test]
fn a_sweep_of_species_lists_names_its_points_by_label() {
    // The base scene has one size: each value replaces the whole section.
    let species = |small: u32, large: u32| {
        format!(
            r#"(species: [(name: "small", count: {small}, radius_um: 0.25), (name: "large", count: {large}, radius_um: 0.5)])"#
        )
    };
    let text = format!(
        r#"Sweep(name: "s", base: "default", fields: [(field: "particles", values: [{}, {}], labels: ["dilute", "dense"])])"#,
        species(100, 50),
        species(400, 200)
    );
    let points = load_sweep("labels", &text).unwrap();
    let names: Vec<&str> = points.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["p0-particles=dilute", "p1-particles=dense"]);
    assert_eq!(points[1].values[0].1, "dense");
    let counts: Vec<u32> = points
        .iter()
        .map(|p| p.scene.particles.total_count())
        .collect();
    assert_eq!(counts, [150, 600]);
    assert!(points[0].scene.particles.several());
    // One label per value, each a safe name.
    let e = load_sweep(
        "short",
        &text.replace(r#"["dilute", "dense"]"#, r#"["dilute"]"#),
    )
    .unwrap_err();
    assert!(
        format!("{e:#}").contains("1 labels for the 2 values"),
        "{e:#}"
    );
    let e = load_sweep("slash", &text.replace("dense", "a/b")).unwrap_err();
    assert!(
        format!("{e:#}").contains("(\"a/b\") of `particles` must be"),
        "{e:#}"
    );
}

/// The rows of a sweep.csv without its wall-time column.
fn rows_without_wall_time(path: &Path) -> Vec<Vec<String>> {
    let rows = csv_rows(path);
    let wall = rows[0].iter().position(|h| h == "wall_time_s").unwrap();
    rows.into_iter()
        .map(|mut r| {
            r.remove(wall);
            r
        })
        .collect()
}

#[test]
fn a_sweep_stopped_twice_and_resumed_gives_the_uninterrupted_table() {
    let tmp = std::env::temp_dir().join(format!("deposit-sweep-stop-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).unwrap();
    let sweep = tmp.join("stop.ron");
    // Four points of a few seconds in all on two threads.
    std::fs::write(
        &sweep,
        r#"Sweep(name: "stop", base: "default",
           fields: [(field: "droplet.drying_time_s", values: [0.3, 0.6, 0.9, 1.2])],
           repeats: 2)"#,
    )
    .unwrap();
    let whole = tmp.join("whole");
    let cut = tmp.join("cut");
    let sweep_arg = sweep.to_str().unwrap();
    deposit(&["sweep", sweep_arg, "--out", whole.to_str().unwrap()]);
    // Regression: a sweep died on a stop (exit 143) with nothing kept.
    let base = ["sweep", sweep_arg, "--out", cut.to_str().unwrap()];
    let mut stops = 0;
    for extra in [
        &["--walltime", "0.7"][..],
        &["--resume", "--walltime", "0.7"],
    ] {
        let out = common::deposit(&[&base[..], extra].concat());
        let stderr = String::from_utf8_lossy(&out.stderr);
        match out.status.code() {
            Some(75) => {
                stops += 1;
                assert!(stderr.contains("--resume goes on"), "{stderr}");
            }
            Some(0) => {}
            code => panic!("exit {code:?}: {stderr}"),
        }
    }
    assert!(stops >= 1, "the sweep was never stopped: make it longer");
    let out = common::deposit(&[&base[..], &["--resume"]].concat());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        rows_without_wall_time(&whole.join("sweep.csv")),
        rows_without_wall_time(&cut.join("sweep.csv"))
    );
    // The folder is self-contained: collect works on it.
    std::fs::remove_file(cut.join("sweep.csv")).unwrap();
    deposit(&["collect", cut.to_str().unwrap()]);
    assert_eq!(
        rows_without_wall_time(&whole.join("sweep.csv")),
        rows_without_wall_time(&cut.join("sweep.csv"))
    );
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn sweep_csv_holds_every_summary_number_and_points_run_side_by_side() {
    let tmp = std::env::temp_dir().join(format!("deposit-sweep-all-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    let out = deposit(&[
        "sweep",
        "tests/sweeps/tiny.ron",
        "--out",
        tmp.to_str().unwrap(),
        "--threads",
        "2",
    ]);
    // One repeat per point on two threads: two points at a time.
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("2 side by side"), "{stderr}");
    let rows = csv_rows(&tmp.join("sweep.csv"));
    for column in [
        "repeats_with_ring",
        "final_red_mean",
        "components_chain_mean",
        "snakes_mean",
        "box_dimension_sd",
        "peak_density_mean",
    ] {
        assert!(
            rows[0].iter().any(|h| h == column),
            "{column} missing: {:?}",
            rows[0]
        );
    }
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn sweeps_of_profiles_and_of_two_fields_and_comments_with_quotes_load() {
    // Regressions: a `Profile(...)` value lost its name, and a quote in a
    // comment before `values:` opened a string.
    let points = load_sweep(
        "profile",
        r#"Sweep(name: "f", base: "default",
           // the flux's "shape"
           fields: [(field: "droplet.evaporation",
                     values: [Uniform, Profile(flux: [(0.0, 1.0), (1.0, 3.0)])]),
                    (field: "seed", values: [1, 2])])"#,
    )
    .unwrap();
    assert_eq!(points.len(), 4);
    assert_eq!(
        points[2].scene.droplet.evaporation,
        deposit::scene::Evaporation::Profile {
            flux: vec![(0.0, 1.0), (1.0, 3.0)]
        }
    );
    assert_eq!(points[2].name, "p2-evaporation=v1,seed=1");
    // The same field twice and zero repeats: refused, naming the sweep file.
    let e = load_sweep(
        "twice",
        r#"Sweep(name: "t", base: "default", fields: [(field: "seed", values: [1]), (field: "seed", values: [2])])"#,
    )
    .unwrap_err();
    assert!(format!("{e:#}").contains("listed twice"), "{e:#}");
    let e = load_sweep(
        "zero",
        r#"Sweep(name: "z", base: "default", fields: [(field: "seed", values: [1])], repeats: 0)"#,
    )
    .unwrap_err();
    let e = format!("{e:#}");
    assert!(e.contains("zero.ron") && e.contains("`repeats`"), "{e}");
}

#[test]
fn sweep_labels_and_values_that_cannot_be_told_apart_are_refused_by_line() {
    // Regression: labels ["a", "a"] gave two indistinguishable rows.
    let e = load_sweep(
        "dup-labels",
        "Sweep(\n  name: \"d\",\n  base: \"default\",\n  fields: [(field: \"droplet.drying_time_s\", values: [0.05, 0.1],\n    labels: [\"a\", \"a\"])],\n)",
    )
    .unwrap_err();
    let text = format!("{e:#}");
    for part in [
        "dup-labels.ron:5:19",
        "fields[0].labels",
        "labels 1 and 2",
        "\"a\"",
    ] {
        assert!(text.contains(part), "{part:?} missing from {text}");
    }
    // Two equal values without labels: the same.
    let e = load_sweep(
        "dup-values",
        "Sweep(name: \"d\", base: \"default\",\n  fields: [(field: \"droplet.drying_time_s\", values: [0.1, 0.1])])",
    )
    .unwrap_err();
    let text = format!("{e:#}");
    for part in ["dup-values.ron:2:", "fields[0].values", "values 1 and 2"] {
        assert!(text.contains(part), "{part:?} missing from {text}");
    }
    // Regression: a field name with a trailing space was blamed on the base
    // scene's `name` (the point's folder name held the space).
    let e = load_sweep(
        "space",
        "Sweep(name: \"d\", base: \"default\",\n  fields: [\n    (field: \"seed\", values: [1, 2]),\n    (field: \"droplet.drying_time_s \", values: [0.05, 0.1]),\n  ],\n)",
    )
    .unwrap_err();
    let text = format!("{e:#}");
    for part in [
        "space.ron:4:6",
        "fields[1].field",
        "\"droplet.drying_time_s \"",
        "no field path",
    ] {
        assert!(text.contains(part), "{part:?} missing from {text}");
    }
    assert!(!text.contains("field `name`"), "{text}");
}
