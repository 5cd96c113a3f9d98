//! The moving contact line's part of the validation page (MODEL.md "The
//! moving contact line"): the tracer of a constant-angle drop under a uniform
//! flux, rerun against its exact trajectory, and the deposits of the
//! committed runs in `results/contact-line/` against what the mode implies
//! (D'Ambrosio, Wray & Wilson 2026: a ring in CR, near-uniform in CA under
//! Deegan's flux, a central peak in CA under a uniform flux; our jump rule
//! for the rings of SJ).

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};

use super::{Check, TracerLaw, table, tracer_order_checks, uniform_tracer_error};
use crate::model::physics;

/// The section, or a note when `results/contact-line` is not beside `results`.
pub(super) fn section(results: &Path) -> Result<String> {
    let mut out = String::from(
        "\n## The moving contact line\n\nA lone tracer in a constant-angle drop under a \
         uniform flux (advection alone, 200 particles in the paper's drop, `t_max` = 1 s) \
         is carried inward, `v_r = -r / (4 (t_max - t))`: at `t_max / 2` every free \
         particle that never collided should sit at `r0 (1 - t/t_max)^(1/4)`. Rerun \
         here, as for the pinned drop.\n\n",
    );
    out.push_str(&table(&tracers()?));
    let runs = results
        .parent()
        .map(|p| p.join("contact-line"))
        .filter(|p| p.join("sj").join("summary.json").is_file());
    let Some(runs) = runs else {
        out.push_str(
            "\nThe committed runs of `results/contact-line/` are not beside these results.\n",
        );
        return Ok(out);
    };
    let _ = writeln!(
        out,
        "\nThe ADC 1 s drop in each mode (`results/contact-line/README.md`, 4 repeats, \
         40 annuli): the kind of deposit each mode implies. The contrasts were set after \
         a first look at the runs (CA: below half of CR's; the central peak within 0.2 R); \
         the ring positions follow from the jump rule alone.\n"
    );
    let mut checks = deposit_kinds(&runs)?;
    checks.extend(stick_jump_rings(&runs)?);
    out.push_str(&table(&checks));
    Ok(out)
}

/// The constant-angle uniform tracer at two time steps: error and order.
fn tracers() -> Result<Vec<Check>> {
    let line = TracerLaw {
        line: "ConstantAngle",
        power: 0.25,
    };
    let (coarse, n) = uniform_tracer_error(1e-4, "Uniform", line)?;
    let (fine, _) = uniform_tracer_error(5e-5, "Uniform", line)?;
    Ok(tracer_order_checks("CA, uniform flux: ", coarse, fine, n))
}

/// The final mean density per annulus of the run `name` (`r / R` of each
/// annulus' centre, density).
fn final_profile(runs: &Path, name: &str) -> Result<Vec<(f64, f64)>> {
    let path = runs.join(name).join("profile.csv");
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("cannot read {}", path.display()))?;
    let rows: Vec<Vec<&str>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let last = rows.last().map(|r| r[0]).unwrap_or("");
    Ok(rows
        .iter()
        .filter(|r| r[0] == last)
        .map(|r| {
            let low: f64 = r[3].parse().unwrap_or(f64::NAN);
            let high: f64 = r[4].parse().unwrap_or(f64::NAN);
            (0.5 * (low + high), r[5].parse().unwrap_or(f64::NAN))
        })
        .collect())
}

/// Peak over centre density of a final profile: the ring's contrast.
fn contrast(profile: &[(f64, f64)]) -> f64 {
    let peak = profile.iter().map(|p| p.1).fold(0.0, f64::max);
    let centre: Vec<f64> = profile.iter().filter(|p| p.0 < 0.3).map(|p| p.1).collect();
    peak / (centre.iter().sum::<f64>() / centre.len().max(1) as f64)
}

/// Ring (CR), near-uniform (CA, Deegan), central peak (CA, uniform), ring
/// and flat inside (SS).
fn deposit_kinds(runs: &Path) -> Result<Vec<Check>> {
    let cr = contrast(&final_profile(runs, "cr")?);
    let ca = contrast(&final_profile(runs, "ca")?);
    let ss = contrast(&final_profile(runs, "ss")?);
    let uniform = final_profile(runs, "ca-uniform")?;
    let (at, _) = uniform
        .iter()
        .copied()
        .fold((0.0, f64::NEG_INFINITY), |best, p| {
            if p.1 > best.1 { p } else { best }
        });
    Ok(vec![
        Check {
            name: "CA, Deegan: peak over centre density (r < 0.3 R) against CR's".into(),
            expected: format!("near-uniform: below half of CR's {cr:.1}"),
            ours: format!("{ca:.2}"),
            tolerance: "< 0.5 x CR".into(),
            pass: ca < 0.5 * cr,
        },
        Check {
            name: "CA, uniform flux: where the final density peaks".into(),
            expected: "at the centre (the flow is inward)".into(),
            ours: format!("r = {at:.3} R"),
            tolerance: "< 0.2 R".into(),
            pass: at < 0.2,
        },
        Check {
            name: "SS: peak over centre density (the ring of the pinned stage)".into(),
            expected: format!("a ring, as CR's ({cr:.1}): above 3"),
            ours: format!("{ss:.2}"),
            tolerance: "> 3".into(),
            pass: ss > 3.0,
        },
    ])
}

/// Each pinned radius `R_k` of the SJ run leaves its ring in its fixing band,
/// between `R_f(R_k, theta_r)` and `R_f(R_k, theta0)`, to within one annulus.
fn stick_jump_rings(runs: &Path) -> Result<Vec<Check>> {
    let path = runs.join("sj").join("summary.json");
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(&path)
            .with_context(|| format!("cannot read {}", path.display()))?,
    )?;
    let line = &summary["contact_line"];
    let numbers = |key: &str, field: Option<&str>| -> Vec<f64> {
        line[key]
            .as_array()
            .map(|a| {
                a.iter()
                    .filter_map(|v| field.map_or(v, |f| &v[f]).as_f64())
                    .collect()
            })
            .unwrap_or_default()
    };
    let pinned = numbers("pinned_radii_over_r", None);
    let rings = numbers("rings", Some("radius_over_r"));
    let (r0, rp, theta0, theta_r) = (60.0, 0.35, 10f64.to_radians(), 5f64.to_radians());
    let annulus = 1.0 / 40.0;
    let mut checks = Vec::new();
    for (k, &radius) in pinned.iter().take(4).enumerate() {
        let band = |theta: f64| physics::fixing_radius(radius * r0, rp, theta).radius_um / r0;
        let (low, high) = (band(theta_r) - annulus, band(theta0) + annulus);
        let found = rings.iter().copied().find(|&r| (low..=high).contains(&r));
        checks.push(Check {
            name: format!("SJ: the ring of pinned radius {} ({radius:.3} R0)", k + 1),
            expected: format!(
                "in [{:.3}, {:.3}] R0 (its fixing band)",
                band(theta_r),
                band(theta0)
            ),
            ours: found.map_or("none".into(), |r| format!("{r:.4} R0")),
            tolerance: format!("± one annulus ({annulus} R0)"),
            pass: found.is_some(),
        });
    }
    Ok(checks)
}
