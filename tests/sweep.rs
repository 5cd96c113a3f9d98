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
