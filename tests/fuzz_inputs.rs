//! Seeded fuzzing of the files `deposit` reads besides scenes: deposit
//! tables for `analyse` (CSV, TSV, trackpy's), mutated a thousand ways
//! (extreme numbers, deleted or repeated text, quotes, control bytes, a
//! byte-order mark, coincident points). Each must be refused with an error
//! naming the file, or analysed; nothing may panic, allocate without bound
//! or hang.

use deposit::io::deposit_file::ReadOptions;
use deposit::studies::analyse::{AnalyseOptions, analyse_path};
use rand::RngExt;
use rand_mt::Mt64;
use std::panic::{AssertUnwindSafe, catch_unwind};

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
