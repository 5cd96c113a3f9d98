//! The speed yardstick beside `deposit` in one bench run: the plain
//! cell-list loop kept outside the project (`../shared/reference-loop`, its
//! README says how to build it; none of its code is here) against the
//! matching `deposit run`, both as child processes of the bench, in turn
//! (deposit, reference, deposit, ...), each timed as its CPU seconds (user +
//! system, `getrusage(RUSAGE_CHILDREN)` across its wait), so that both pay
//! for their start-up, placement, observables and files alike, and a drift
//! of the machine's speed hits both halves of a pair.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use anyhow::{Context, Result, bail};

/// One configuration of the reference loop and the `deposit run` that
/// matches it (the reference loop's README).
#[derive(Debug, Clone, Copy)]
pub struct Matched {
    /// The reference loop's `--config`.
    pub config: &'static str,
    /// `t_max`, s (both programs).
    pub drying_time_s: f64,
    /// The effects `deposit run` switches off (`--without`).
    pub without: &'static [&'static str],
}

/// ADC at the paper's 1 s, and diffusion alone for 2000 ticks (0.2 s).
pub const MATCHED: [Matched; 2] = [
    Matched {
        config: "ADC",
        drying_time_s: 1.0,
        without: &[],
    },
    Matched {
        config: "D",
        drying_time_s: 0.2,
        without: &["advection", "capillary"],
    },
];

/// CPU seconds of both programs, pair by pair.
#[derive(Debug, Clone)]
pub struct SideBySide {
    /// The configuration timed.
    pub matched: Matched,
    /// `deposit run`'s CPU seconds, one per pair.
    pub deposit_cpu_s: Vec<f64>,
    /// The reference loop's CPU seconds, one per pair.
    pub reference_cpu_s: Vec<f64>,
}

impl SideBySide {
    /// The reference loop's CPU time over deposit's, pair by pair, sorted.
    pub fn ratios(&self) -> Vec<f64> {
        let mut r: Vec<f64> = (self.reference_cpu_s.iter())
            .zip(&self.deposit_cpu_s)
            .map(|(reference, deposit)| reference / deposit)
            .collect();
        r.sort_by(f64::total_cmp);
        r
    }

    /// The median of the pairs' ratios (how many times faster deposit is).
    pub fn median_ratio(&self) -> f64 {
        median(&self.ratios())
    }
}

fn median(sorted: &[f64]) -> f64 {
    match sorted.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => sorted[n / 2],
        n => 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]),
    }
}

/// CPU seconds (user + system) so far of `who`: `libc::RUSAGE_SELF` (this
/// process, every thread: the cost on a shared machine, where wall time
/// also counts the other jobs) or `libc::RUSAGE_CHILDREN` (every child
/// process waited for).
pub(crate) fn cpu_seconds(who: libc::c_int) -> f64 {
    let mut usage = std::mem::MaybeUninit::<libc::rusage>::zeroed();
    // SAFETY: `getrusage` writes a `rusage` into the pointer it is given,
    // which points at one; both `who`s above are valid.
    let usage = unsafe {
        libc::getrusage(who, usage.as_mut_ptr());
        usage.assume_init()
    };
    let seconds = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    seconds(usage.ru_utime) + seconds(usage.ru_stime)
}

/// Runs `command` to its end; its CPU seconds. The bench starts no other
/// child meanwhile, so the growth of the children's total is this one's.
fn cpu_of(mut command: Command) -> Result<f64> {
    let before = cpu_seconds(libc::RUSAGE_CHILDREN);
    let shown = format!("{command:?}");
    let out = command
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .output()
        .with_context(|| format!("cannot start {shown}"))?;
    let spent = cpu_seconds(libc::RUSAGE_CHILDREN) - before;
    if !out.status.success() {
        bail!(
            "{shown} failed ({}): {}",
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    Ok(spent)
}

/// The `deposit run` of `m`: the paper's ADC 1 s scene, one repeat on one
/// thread, pictures and final positions off, with seed `seed`.
fn deposit_command(deposit: &Path, m: Matched, seed: u64, out: &Path) -> Command {
    let mut c = Command::new(deposit);
    c.args([
        "run",
        "scenes/paper/adc-1s.ron",
        "--repeats",
        "1",
        "--threads",
        "1",
    ]);
    c.args(["--seed", &seed.to_string(), "--force", "--out"])
        .arg(out);
    for set in [
        "outputs.picture=false".to_string(),
        "outputs.final_positions=false".to_string(),
        format!("droplet.drying_time_s={:?}", m.drying_time_s),
    ] {
        c.args(["--set", &set]);
    }
    for effect in m.without {
        c.args(["--without", effect]);
    }
    c
}

/// The reference loop's run of `m` with seed `seed`.
fn reference_command(reference: &Path, m: Matched, seed: u64, out: &Path) -> Command {
    let mut c = Command::new(reference);
    c.args([
        "run",
        "--config",
        m.config,
        "--tmax",
        &format!("{:?}", m.drying_time_s),
    ]);
    c.args(["--seed", &seed.to_string(), "--out"]).arg(out);
    c
}

/// Times `pairs` pairs of each configuration of `configs`, alternating
/// `deposit` (this program's binary) and the reference loop's binary
/// `reference`; their files go to a temporary folder, removed at the end.
pub fn side_by_side(
    deposit: &Path,
    reference: &Path,
    configs: &[Matched],
    pairs: usize,
) -> Result<Vec<SideBySide>> {
    if !reference.is_file() {
        bail!(
            "--reference-bin {}: no such file (build it as ../shared/reference-loop/README.md says)",
            reference.display()
        );
    }
    let scratch = scratch_folder()?;
    let result = time_pairs(deposit, reference, configs, pairs, &scratch);
    // The folder is this bench's own, made above.
    let _ = std::fs::remove_dir_all(&scratch);
    result
}

fn scratch_folder() -> Result<PathBuf> {
    let dir = std::env::temp_dir().join(format!("deposit-bench-reference-{}", std::process::id()));
    std::fs::create_dir(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    Ok(dir)
}

fn time_pairs(
    deposit: &Path,
    reference: &Path,
    configs: &[Matched],
    pairs: usize,
    scratch: &Path,
) -> Result<Vec<SideBySide>> {
    let mut timed = Vec::new();
    for &m in configs {
        let mut row = SideBySide {
            matched: m,
            deposit_cpu_s: Vec::new(),
            reference_cpu_s: Vec::new(),
        };
        for seed in 1..=pairs as u64 {
            let ours = scratch.join(format!("deposit-{}-{seed}", m.config));
            row.deposit_cpu_s
                .push(cpu_of(deposit_command(deposit, m, seed, &ours))?);
            let theirs = scratch.join(format!("reference-{}-{seed}", m.config));
            row.reference_cpu_s
                .push(cpu_of(reference_command(reference, m, seed, &theirs))?);
        }
        timed.push(row);
    }
    Ok(timed)
}

/// The side-by-side table in Markdown.
pub fn table(md: &mut String, rows: &[SideBySide]) -> Result<()> {
    writeln!(
        md,
        "| configuration | pairs | deposit CPU s (median) | reference loop CPU s (median) | reference / deposit, median of pairs | min - max |\n| --- | ---: | ---: | ---: | ---: | ---: |"
    )?;
    for row in rows {
        let sorted = |v: &[f64]| {
            let mut v = v.to_vec();
            v.sort_by(f64::total_cmp);
            median(&v)
        };
        let ratios = row.ratios();
        writeln!(
            md,
            "| {} {} s | {} | {:.2} | {:.2} | {:.2}x | {:.2}x - {:.2}x |",
            row.matched.config,
            row.matched.drying_time_s,
            ratios.len(),
            sorted(&row.deposit_cpu_s),
            sorted(&row.reference_cpu_s),
            row.median_ratio(),
            ratios.first().copied().unwrap_or(f64::NAN),
            ratios.last().copied().unwrap_or(f64::NAN),
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_child_s_cpu_time_is_counted_and_its_failure_named() {
        // A child that spins for a while: its CPU time shows, and is not
        // more than it could have used.
        let mut spin = Command::new("sh");
        spin.args(["-c", "i=0; while [ $i -lt 200000 ]; do i=$((i+1)); done"]);
        let cpu = cpu_of(spin).unwrap();
        assert!(cpu > 0.0, "{cpu}");
        let mut fail = Command::new("sh");
        fail.args(["-c", "echo broken >&2; exit 3"]);
        let e = cpu_of(fail).unwrap_err().to_string();
        assert!(e.contains("broken") && e.contains('3'), "{e}");
    }

    #[test]
    fn ratios_are_paired_and_the_median_taken() {
        let row = SideBySide {
            matched: MATCHED[0],
            deposit_cpu_s: vec![1.0, 2.0, 4.0],
            reference_cpu_s: vec![3.0, 2.0, 10.0],
        };
        assert_eq!(row.ratios(), vec![1.0, 2.5, 3.0]);
        assert_eq!(row.median_ratio(), 2.5);
        let mut md = String::new();
        table(&mut md, &[row]).unwrap();
        assert!(
            md.contains("| ADC 1 s | 3 | 2.00 | 3.00 | 2.50x | 1.00x - 3.00x |"),
            "{md}"
        );
    }

    #[test]
    fn the_commands_match_the_reference_loop_s_readme() {
        let out = Path::new("/tmp/x");
        let d = format!(
            "{:?}",
            deposit_command(Path::new("deposit"), MATCHED[1], 4, out)
        );
        for word in [
            "--threads\" \"1",
            "--without\" \"advection",
            "drying_time_s=0.2",
            "--seed\" \"4",
        ] {
            assert!(d.contains(word), "{word} in {d}");
        }
        let r = format!(
            "{:?}",
            reference_command(Path::new("refsim"), MATCHED[1], 4, out)
        );
        assert!(r.contains("\"--config\" \"D\" \"--tmax\" \"0.2\""), "{r}");
    }

    #[test]
    fn a_missing_reference_binary_is_named() {
        let e = side_by_side(
            Path::new("deposit"),
            Path::new("/nonexistent/refsim"),
            &MATCHED,
            1,
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("/nonexistent/refsim") && e.contains("README"),
            "{e}"
        );
    }
}
