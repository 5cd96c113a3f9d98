//! The text report printed after a run: where its outputs are and its
//! headline numbers. Built here so that tests can read it.

use std::fmt::Write as _;
use std::path::Path;

use crate::analysis::ensemble::{Stat, Summary};
use crate::analysis::observables::OBSERVABLES;

/// `mean +- sd`, the mean alone for one repeat, or "absent".
fn show(stat: Option<Stat>) -> String {
    match stat {
        None => "absent".into(),
        Some(s) => match s.sd {
            Some(sd) => format!("{:.4} +- {:.4}", s.mean, sd),
            None => format!("{:.4}", s.mean),
        },
    }
}

/// `1 repeat`, `3 repeats`: a count and its noun, singular or plural.
pub fn plural(count: usize, noun: &str) -> String {
    match count {
        1 => format!("1 {noun}"),
        _ => format!("{count} {noun}s"),
    }
}

/// The summary of a finished run: where its outputs are, whether a ring
/// formed, every observable of the table, and the speed.
pub fn run_summary(origin: &str, summary: &Summary, dir: &Path) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "deposit: scene `{}` ({origin}), {}",
        summary.scene,
        plural(summary.repeats, "repeat")
    );
    let _ = writeln!(out, "  outputs in {}", dir.display());
    let _ = writeln!(
        out,
        "  ring formed in {} of {}",
        summary.repeats_with_ring,
        plural(summary.repeats, "repeat")
    );
    if summary.repeats > 1 {
        let _ = writeln!(out, "  (mean +- standard deviation over the repeats)");
    }
    for o in &OBSERVABLES {
        let _ = writeln!(
            out,
            "  {:<22}{}",
            o.label,
            show(summary.observables.get(o.name))
        );
    }
    let _ = writeln!(
        out,
        "  wall time {:.2} s, {:.3e} particle-steps/s on {}",
        summary.performance.wall_time_s,
        summary.performance.particle_steps_per_second,
        plural(summary.performance.threads, "thread")
    );
    out
}
