//! The targets table of `deposit bench`: each figure the parts measured
//! against the target it was set for (throughput of the paper's scenes, cost
//! growth with size, the reference loop, the parallel speed-ups), marked
//! met or not. It reports; nothing fails on a time.

use std::fmt::Write as _;

use anyhow::Result;

use super::Measured;

/// The targets table of what `m` holds.
pub(super) fn targets(md: &mut String, m: &Measured) -> Result<()> {
    writeln!(md, "\n## Targets\n")?;
    writeln!(md, "| target | measured | |\n| --- | ---: | --- |")?;
    for (scene, target) in [("adc", 1.6e7), ("a", 3.0e7)] {
        let Some(&rate) = m.rates.get(scene) else {
            continue;
        };
        writeln!(
            md,
            "| {} 1 s, one thread, >= {target:.1e} particle-steps/s | {rate:.3e} | {} |",
            scene.to_uppercase(),
            mark(rate >= target)
        )?;
    }
    size_targets(md, m)?;
    speedup_targets(md, m)
}

/// `met` or `missed`.
fn mark(ok: bool) -> &'static str {
    if ok { "met" } else { "missed" }
}

/// Cost per particle-step and heap against the drop's size, and at the same
/// physics.
fn size_targets(md: &mut String, m: &Measured) -> Result<()> {
    let base = m.sizes.first().map_or(1.0, |s| s.ns_per_step);
    for s in m.sizes.iter().filter(|s| s.count >= 900_000) {
        let (count, growth) = (s.count, s.ns_per_step / base);
        writeln!(
            md,
            "| cost per particle-step at {count} within 1.3x of 9k | {growth:.2}x | {} |",
            mark(growth <= 1.3)
        )?;
        match s.heap_per_particle {
            Some(h) => writeln!(
                md,
                "| heap at {count} at most 200 bytes per particle | {h:.0} | {} |",
                mark(h <= 200.0)
            )?,
            None => writeln!(
                md,
                "| heap at {count} at most 200 bytes per particle | not measured | |"
            )?,
        }
    }
    let base = m.same_physics.first().map_or(1.0, |s| s.ns_per_step);
    for s in m.same_physics.iter().skip(1) {
        let growth = s.ns_per_step / base;
        writeln!(
            md,
            "| same physics: CPU-ns per particle-step at {} within 1.3x of 9k | {growth:.2}x | {} |",
            s.count,
            mark(growth <= 1.3)
        )?;
    }
    for (what, costs) in [
        ("first 5% of the ticks", &m.same_physics_mobile),
        ("whole runs", &m.same_physics_whole),
    ] {
        let base = costs.first().map_or(1.0, |c| c.1);
        for (count, ns) in costs.iter().skip(1) {
            let growth = ns / base;
            writeln!(
                md,
                "| same physics, {what}: CPU-ns per mobile particle-step at {count} within 1.3x of 9k | {growth:.2}x | {} |",
                mark(growth <= 1.3)
            )?;
        }
    }
    reference_targets(md, m)
}

/// Deposit against the reference loop: 2.5x on ADC 1 s, 3x on D.
fn reference_targets(md: &mut String, m: &Measured) -> Result<()> {
    for row in &m.reference {
        let target = if row.matched.config == "D" { 3.0 } else { 2.5 };
        let x = row.median_ratio();
        writeln!(
            md,
            "| {} {} s, one thread, >= {target:.1}x the reference loop (CPU time) | {x:.2}x | {} |",
            row.matched.config,
            row.matched.drying_time_s,
            mark(x >= target)
        )?;
    }
    Ok(())
}

/// Speed-ups on every core, and the large run's wall time.
fn speedup_targets(md: &mut String, m: &Measured) -> Result<()> {
    let speedups = [
        (
            "the paper's drop (one repeat) on all cores >= 1.6x one thread",
            m.paper_drop_speedup,
            1.6,
        ),
        (
            "one large repeat on all cores >= 1.75x one thread",
            m.large_speedup,
            1.75,
        ),
        (
            "10 repeats on all cores >= 1.8x one thread",
            m.repeat_speedup,
            1.8,
        ),
    ];
    for (what, measured, target) in speedups {
        if let Some(x) = measured {
            writeln!(md, "| {what} | {x:.2}x | {} |", mark(x >= target))?;
        }
    }
    for (name, wall) in m.large_runs.iter().filter(|r| r.0 == "adc-900k-1s") {
        writeln!(
            md,
            "| {name} in at most 10 minutes | {wall:.0} s | {} |",
            mark(*wall <= 600.0)
        )?;
    }
    Ok(())
}
