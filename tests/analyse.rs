//! `deposit analyse`: the same morphology from a run's particle file as the
//! run itself computed, a plain two-column CSV accepted, and bad files
//! refused with the line named.

mod common;

use std::path::Path;
use std::process::Command;

fn deposit(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_deposit"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("deposit-analyse-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn a_run_folder_is_analysed_exactly_as_the_run_did() {
    let tmp = scratch("run");
    let scene = common::small_scene(15.0, 300, 0.5, 2e-4, "adc").scene;
    let run = tmp.join("run");
    deposit::sim::repeats::run_to_folder(&scene, 2, &run, false, &|_| {}).unwrap();
    let out = tmp.join("analysis");
    let analysed = deposit(&[
        "analyse",
        run.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        analysed.status.success(),
        "{}",
        String::from_utf8_lossy(&analysed.stderr)
    );
    // morphology.csv of the run: repeat,class,size,count; of the analysis:
    // file,class,size,count. The rows after the first column agree.
    let tail = |path: &Path, first: &str| -> Vec<String> {
        std::fs::read_to_string(path)
            .unwrap()
            .lines()
            .skip(1)
            .filter(|l| l.starts_with(first))
            .map(|l| l.split_once(',').unwrap().1.to_string())
            .collect()
    };
    for k in 0..2 {
        let from_run = tail(&run.join("morphology.csv"), &format!("{k},"));
        let from_file = tail(&out.join("morphology.csv"), &format!("particles-{k}.csv,"));
        assert!(!from_run.is_empty());
        assert_eq!(from_run, from_file, "repeat {k}");
    }
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn plain_csv_files_are_read_and_bad_ones_refused_by_line() {
    let tmp = scratch("files");
    let write = |name: &str, text: &str| {
        let path = tmp.join(name);
        std::fs::write(&path, text).unwrap();
        path.display().to_string()
    };
    // A chain of three and an isolated particle, two columns, radius given.
    let good = write("good.csv", "x_um,y_um\n0,0\n1,0\n2,0\n10,10\n");
    let out = deposit(&["analyse", &good, "--radius-um", "0.5"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("4 particles"), "{text}");
    for (name, body, args, expect) in [
        (
            "nocol.csv",
            "a,b\n0,0\n",
            vec!["--radius-um", "0.5"],
            "lacks the columns x_um and y_um",
        ),
        ("noradius.csv", "x_um,y_um\n0,0\n", vec![], "--radius-um"),
        (
            "nan.csv",
            "x_um,y_um\n0,0\n1,NaN\n",
            vec!["--radius-um", "0.5"],
            ":3: column y_um",
        ),
        (
            "text.csv",
            "x_um,y_um,radius_um\n0,0,0.5\n5,5,big\n",
            vec![],
            ":3: column radius_um",
        ),
        (
            "dup.csv",
            "x_um,y_um\n0,0\n5,5\n0,0\n",
            vec!["--radius-um", "0.5"],
            "line 2 and line 4 overlap",
        ),
        ("empty.csv", "", vec!["--radius-um", "0.5"], "no header"),
        (
            "pixels.csv",
            ",y,x,mass\n0,1,2,3\n",
            vec!["--radius-um", "0.5"],
            "--pixel-um",
        ),
    ] {
        let path = write(name, body);
        let mut all = vec!["analyse", path.as_str()];
        all.extend(args);
        let out = deposit(&all);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{name} was accepted");
        assert!(
            stderr.contains(expect) && stderr.contains(name),
            "{name}: {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{name}: {stderr}");
    }
    std::fs::remove_dir_all(&tmp).unwrap();
}
