//! `deposit analyse`: the same morphology from a run's particle file as the
//! run itself computed, a plain two-column CSV accepted, and bad files
//! refused with the line named.

mod common;

use common::{deposit, scratch};
use std::path::Path;

#[test]
fn a_run_folder_is_analysed_exactly_as_the_run_did() {
    let tmp = scratch("analyse-run");
    let scene = common::small_scene(15.0, 300, 0.5, 2e-4, "adc");
    let run = tmp.join("run");
    deposit::run::repeats::run_to_folder(&scene, 2, &run, false, &|_| {}).unwrap();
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
    // Regression (issue 30, provenance): analysis.json and analysis.txt
    // named no program, unlike every other output.
    let label = deposit::io::provenance::COMMIT_LABEL;
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("analysis.json")).unwrap()).unwrap();
    let program = &json[0]["program"];
    assert_eq!(program["version"], deposit::io::provenance::VERSION);
    assert_eq!(program["commit"].as_str(), label.get(..40), "{program}");
    let text = std::fs::read_to_string(out.join("analysis.txt")).unwrap();
    assert!(text.ends_with(&format!("commit {label}.\n")), "{text}");
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn plain_csv_files_are_read_and_bad_ones_refused_by_line() {
    let tmp = scratch("analyse-files");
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

/// A ring of 400 touching discs around (0, 0), radius 30 um (0.471 um
/// apart: discs of radius 0.24 um touch), and a row of five apart inside:
/// a CSV of `x_um, y_um`.
fn ring_csv(tmp: &Path) -> String {
    let mut text = String::from("x_um,y_um\n");
    for k in 0..400 {
        let phi = std::f64::consts::TAU * k as f64 / 400.0;
        text += &format!("{},{}\n", 30.0 * phi.cos(), 30.0 * phi.sin());
    }
    for k in 0..5 {
        text += &format!("{},0\n", 3.0 * k as f64);
    }
    let path = tmp.join("ring.csv");
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

#[test]
fn a_contact_radius_or_centre_that_would_lose_the_meaning_is_refused_by_name() {
    let tmp = scratch("analyse-options");
    let ring = ring_csv(&tmp);
    let out = tmp.join("out").display().to_string();
    for (args, expect) in [
        // 1e-9 read a packing of 1e21; the smallest valid value is named.
        (
            vec!["--contact-radius-um", "1e-9"],
            "--contact-radius-um 1e-9: smaller than the outermost disc's distance from the centre, 30",
        ),
        (
            vec!["--contact-radius-um", "1e308"],
            "--contact-radius-um 1e308",
        ),
        (vec!["--contact-radius-um", "1000"], "give at most 302.4 um"),
        (
            vec!["--contact-radius-um", "NaN"],
            "invalid value 'NaN' for '--contact-radius-um",
        ),
        // 1e300 panicked in the pictures; NaN was taken.
        (
            vec!["--centre", "1e300,1e300", "--out", &out],
            "--centre 1e300,1e300: a centre must be two finite coordinates",
        ),
        (vec!["--centre", "NaN,0"], "NaN,0"),
        (
            vec!["--centre", "1e6,0", "--out", &out],
            "--centre 1000000,0: far off the deposit",
        ),
        (
            vec!["--contact-factor", "0"],
            "--contact-factor 0: must lie in [1, 2]",
        ),
        (
            vec!["--bins", "1"],
            "invalid value '1' for '--bins <BINS>': must be a whole number from 2 to 10000",
        ),
        (
            vec!["--pixel-um", "0"],
            "invalid value '0' for '--pixel-um <PIXEL_UM>': must be a positive",
        ),
    ] {
        let mut all = vec!["analyse", ring.as_str(), "--radius-um", "0.24"];
        all.extend(&args);
        let done = deposit(&all);
        let stderr = String::from_utf8_lossy(&done.stderr);
        assert!(!done.status.success(), "{args:?} was accepted");
        assert!(stderr.contains(expect), "{args:?}: {stderr}");
        assert!(
            !stderr.contains("panicked") && stderr.len() < 600,
            "{args:?}: {stderr}"
        );
    }
    assert!(
        !tmp.join("out").exists(),
        "a refused analysis wrote its folder"
    );
    // The outer edge as the radius, and a centre on the ring itself, are
    // taken.
    for given in [["--contact-radius-um", "30.24"], ["--centre", "30,0"]] {
        let mut all = vec![
            "analyse",
            ring.as_str(),
            "--radius-um",
            "0.24",
            "--out",
            &out,
            "--force",
        ];
        all.extend(given);
        let done = deposit(&all);
        assert!(
            done.status.success(),
            "{given:?}: {}",
            String::from_utf8_lossy(&done.stderr)
        );
    }
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn the_ring_count_is_said_to_depend_on_the_contact_factor_when_it_does() {
    // The located example: 21 ring components at 1.041, 11 at 1.061, 8 at
    // 1.081; its other classes are the true positions' at 1.061.
    let located = deposit(&[
        "analyse",
        "examples/analyse/located.csv",
        "--pixel-um",
        "0.1",
        "--radius-um",
        "0.35",
        "--contact-radius-um",
        "30",
        "--contact-factor",
        "1.061",
    ]);
    let text = String::from_utf8_lossy(&located.stdout);
    assert!(
        located.status.success(),
        "{}",
        String::from_utf8_lossy(&located.stderr)
    );
    assert!(
        text.contains("warning: the ring's component count depends on the contact factor (21 at 1.041, 11 at 1.061, 8 at 1.081)"),
        "{text}"
    );
    assert!(
        text.contains("restores the isolated, dimer, chain and branched counts"),
        "{text}"
    );
    // One closed ring of touching discs is one component at any factor.
    let tmp = scratch("analyse-sensitive");
    let ring = ring_csv(&tmp);
    let closed = deposit(&["analyse", &ring, "--radius-um", "0.24"]);
    let text = String::from_utf8_lossy(&closed.stdout);
    assert!(
        closed.status.success(),
        "{}",
        String::from_utf8_lossy(&closed.stderr)
    );
    assert!(
        text.contains("1 ring") && !text.contains("depends on the contact factor"),
        "{text}"
    );
    std::fs::remove_dir_all(&tmp).unwrap();
}
