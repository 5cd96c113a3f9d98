//! Sweeps: every point runs into its own folder and lands in sweep.csv; the
//! row project has one workspace directory per point and collects like a local
//! sweep.

use std::path::Path;
use std::process::Command;

fn deposit(args: &[&str]) -> std::process::Output {
    let out = Command::new(env!("CARGO_BIN_EXE_deposit"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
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
    deposit::studies::sweep::load(&path).map(|(_, points)| points)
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
        .map(|p| p.scene.scene.diffusion.unwrap().step)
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
        .map(|p| p.scene.scene.particles.total_count())
        .collect();
    assert_eq!(counts, [150, 600]);
    assert!(points[0].scene.scene.particles.several());
    // One label per value, each a safe name.
    let e = load_sweep(
        "short",
        &text.replace(r#"["dilute", "dense"]"#, r#"["dilute"]"#),
    )
    .unwrap_err();
    assert!(format!("{e:#}").contains("1 labels for 2 values"), "{e:#}");
    let e = load_sweep("slash", &text.replace("dense", "a/b")).unwrap_err();
    assert!(format!("{e:#}").contains("label \"a/b\""), "{e:#}");
}
