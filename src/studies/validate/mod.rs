//! The validation page, `results/validation.md` (`deposit validate --write
//! results/validation.md`): every check with the expected value, ours, the
//! tolerance and pass or fail. Exact checks (the flow of a dilute drop against
//! the integrated tracer, free diffusion against `2 D t`) are rerun; the
//! comparisons with the paper read the committed runs in `results/paper`.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};

use crate::model::components::ColourState;
use crate::model::physics;
use crate::scene::{ValidScene, parse_scene};
use crate::sim::Simulation;
use crate::studies::reference::tracer_scaled_radius;

mod contact_line;
mod experiments;

/// One row of a validation table.
pub struct Check {
    /// What is checked.
    pub name: String,
    /// Expected value (text, with its source).
    pub expected: String,
    /// Ours.
    pub ours: String,
    /// Tolerance (text).
    pub tolerance: String,
    /// Whether ours is within the tolerance of the expected value.
    pub pass: bool,
}

fn scene(text: &str) -> Result<ValidScene> {
    Ok(parse_scene(text, "validation scene")?)
}

/// The fraction of `t_max` at which a tracer released at `r0` um enters the
/// fixing band (`r >= R_f(t) - r_p`), by bisection on the exact trajectory.
fn predicted_capture_fraction(r0: f64, radius_um: f64, particle_um: f64, angle_rad: f64) -> f64 {
    let inside = |f: f64| {
        let rf = physics::fixing_radius(
            radius_um,
            particle_um,
            physics::contact_angle_rad(angle_rad, f, 1.0),
        );
        match tracer_scaled_radius(r0 / radius_um, f) {
            Some(rt) => rt * radius_um < rf.radius_um - particle_um,
            None => false,
        }
    };
    if !inside(0.0) {
        return 0.0;
    }
    let (mut lo, mut hi) = (0.0, 1.0 - 1e-12);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if inside(mid) { lo = mid } else { hi = mid }
    }
    hi
}

/// Advection alone in the paper's drop with 500 particles: the number pinned
/// (black or red) by 20 times against the exact prediction.
pub fn dilute_flow() -> Result<Vec<Check>> {
    let scene = scene(
        "Scene(name: \"dilute\", droplet: (contact_radius_um: 60.0, contact_angle_deg: 10.0, drying_time_s: 1.0), \
         particles: (count: 500, radius_um: 0.35), \
         effects: (diffusion: false, advection: true, capillary_attraction: false), \
         time_step_s: 1e-4, seed: 5, outputs: (profile_times: [1.0]))",
    )?;
    let derived = scene.derived();
    let d = derived.droplet;
    let mut sim = Simulation::new(&scene, 5)?;
    let start = sim.particles().by_id().0;
    let predicted: Vec<f64> = start
        .iter()
        .map(|p| {
            predicted_capture_fraction(
                p.length(),
                d.contact_radius_um,
                d.particle_radius_um,
                d.initial_contact_angle_rad,
            )
        })
        .collect();
    let total = derived.total_ticks;
    let mut checks = Vec::new();
    let mut ever_yellow = vec![false; start.len()];
    for k in 1..=20u64 {
        let tick = total * k / 20;
        while sim.tick() < tick {
            sim.step();
            let (_, states) = sim.particles().by_id();
            for (seen, s) in ever_yellow.iter_mut().zip(&states) {
                *seen |= *s == ColourState::Yellow;
            }
        }
        let fraction = tick as f64 / total as f64;
        let (_, states) = sim.particles().by_id();
        let pinned = states.iter().filter(|s| s.is_pinned()).count();
        let expected = predicted.iter().filter(|&&f| f <= fraction).count();
        // The explicit step may put a capture within a few ticks of the exact
        // time on either side; a collision can delay or advance one.
        let window = 5.0 / total as f64;
        let near = predicted
            .iter()
            .filter(|&&f| (f - fraction).abs() <= window)
            .count();
        let collisions = ever_yellow.iter().filter(|y| **y).count();
        let tolerance = near + collisions + 1;
        checks.push(Check {
            name: format!("pinned by t = {fraction:.2} t_max"),
            expected: format!("{expected} (exact trajectories)"),
            ours: pinned.to_string(),
            tolerance: format!("{tolerance} ({near} within 5 ticks, {collisions} collided, +1)"),
            pass: pinned.abs_diff(expected) <= tolerance,
        });
    }
    Ok(checks)
}

/// A contact line (as the scene writes it) and the exponent of a free
/// tracer's radius under a uniform flux, `r0 (1 - t/t_max)^power`.
#[derive(Clone, Copy)]
pub(super) struct TracerLaw {
    pub(super) line: &'static str,
    pub(super) power: f64,
}

/// The largest relative error of free tracers at `t_max / 2` under a
/// uniform flux (`evaporation`: `Uniform`, or a constant table) with the
/// contact line `line`, against `r0 (1 - t/t_max)^power` (`-1/4` pinned,
/// `1/4` at constant angle), and how many were compared.
pub(super) fn uniform_tracer_error(
    time_step_s: f64,
    evaporation: &str,
    TracerLaw { line, power }: TracerLaw,
) -> Result<(f64, usize)> {
    let scene = scene(&format!(
        "Scene(name: \"uniform\", droplet: (contact_radius_um: 60.0, contact_angle_deg: 10.0, drying_time_s: 1.0, evaporation: {evaporation}, contact_line: {line}), \
         particles: (count: 200, radius_um: 0.35), \
         effects: (diffusion: false, advection: true, capillary_attraction: false), \
         time_step_s: {time_step_s}, seed: 5, outputs: (profile_times: [1.0]))"
    ))?;
    let total = scene.derived().total_ticks;
    let mut sim = Simulation::new(&scene, 5)?;
    let start = sim.particles().by_id().0;
    let mut collided = vec![false; start.len()];
    while sim.tick() < total / 2 {
        sim.step();
        let (_, states) = sim.particles().by_id();
        for (c, s) in collided.iter_mut().zip(&states) {
            *c |= *s != ColourState::Green;
        }
    }
    let (end, _) = sim.particles().by_id();
    let factor = 0.5f64.powf(power);
    let errors: Vec<f64> = (0..start.len())
        .filter(|&k| !collided[k] && start[k].length() > 1.0)
        .map(|k| {
            (end[k].length() - start[k].length() * factor).abs() / (start[k].length() * factor)
        })
        .collect();
    Ok((errors.iter().copied().fold(0.0, f64::max), errors.len()))
}

/// The uniform-flux tracer check at `dt` = 1e-4 s and 5e-5 s.
pub fn uniform_tracers() -> Result<Vec<Check>> {
    let pinned = TracerLaw {
        line: "Pinned",
        power: -0.25,
    };
    let (coarse, n) = uniform_tracer_error(1e-4, "Uniform", pinned)?;
    let (fine, _) = uniform_tracer_error(5e-5, "Uniform", pinned)?;
    let (table, m) = uniform_tracer_error(1e-4, "Profile(flux: [(0.0, 2.0), (1.0, 2.0)])", pinned)?;
    let mut checks = tracer_order_checks("", coarse, fine, n);
    checks.push(
        Check {
            name: format!(
                "the same through a tabulated constant flux, `Profile(flux: [(0.0, 2.0), (1.0, 2.0)])`, dt = 1e-4 s ({m} tracers)"
            ),
            expected: format!("{coarse:.2e} (Uniform's)"),
            ours: format!("{table:.2e}"),
            tolerance: "1e-9 relative (the table is 1 to rounding)".into(),
            pass: m == n && (table - coarse).abs() <= 1e-9 * coarse,
        }
    );
    Ok(checks)
}

/// The two rows of a tracer check: the largest relative error at `dt` =
/// 1e-4 s over `n` tracers, and its ratio to the error at 5e-5 s (first
/// order), named after `prefix`.
pub(super) fn tracer_order_checks(prefix: &str, coarse: f64, fine: f64, n: usize) -> Vec<Check> {
    let ratio = coarse / fine;
    vec![
        Check {
            name: format!(
                "{prefix}largest relative error of r(t_max/2), dt = 1e-4 s ({n} tracers)"
            ),
            expected: "0 (exact trajectory)".into(),
            ours: format!("{coarse:.2e}"),
            tolerance: "1e-3 (ten times dt / t_max)".into(),
            pass: n > 50 && coarse <= 1e-3,
        },
        Check {
            name: format!("{prefix}error ratio, dt = 1e-4 s over 5e-5 s"),
            expected: "2 (first order)".into(),
            ours: format!("{ratio:.3}"),
            tolerance: "± 0.1".into(),
            pass: (ratio - 2.0).abs() <= 0.1,
        },
    ]
}

/// Free diffusion: the MSD of 3000 dilute particles after 4 s against `2 D t`
/// (paper) and `4 D t` (planar), within four standard errors.
pub fn free_diffusion() -> Result<Vec<Check>> {
    let mut checks = Vec::new();
    for (step, factor) in [("Paper", 2.0), ("Planar", 4.0)] {
        let scene = scene(&format!(
            "Scene(name: \"msd\", droplet: (contact_radius_um: 300.0, contact_angle_deg: 10.0, drying_time_s: 100000.0), \
             particles: (count: 3000, radius_um: 0.35), \
             effects: (diffusion: true, advection: false, capillary_attraction: false), \
             diffusion: (diffusivity_um2_per_s: 0.2, step: {step}), time_step_s: 0.01, seed: 3)"
        ))?;
        let mut sim = Simulation::new(&scene, 99)?;
        let start = sim.particles().by_id().0;
        sim.step_to(400);
        let end = sim.particles().by_id().0;
        // The bulk, far from the band at the edge.
        let sq: Vec<f64> = start
            .iter()
            .zip(&end)
            .filter(|(a, _)| a.length() < 280.0)
            .map(|(a, b)| (*b - *a).length_squared())
            .collect();
        let n = sq.len() as f64;
        let mean = sq.iter().sum::<f64>() / n;
        let se = (sq.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt();
        let expected = factor * 0.2 * 4.0;
        checks.push(Check {
            name: format!("MSD after 4 s, {step} step ({} particles)", sq.len()),
            expected: format!("{expected:.4} um^2 ({factor} D t)"),
            ours: format!("{mean:.4} ± {se:.4}"),
            tolerance: format!("4 se = {:.4}", 4.0 * se),
            pass: (mean - expected).abs() <= 4.0 * se,
        });
    }
    Ok(checks)
}

/// The paper's figures: (what, scene, observable, expected, tolerance).
/// "About" in the paper is taken as +- 0.03 (its figures are read off plots
/// to about that).
const PAPER_FIGURES: [(&str, &str, &str, f64, f64); 9] = [
    ("peak density, A 1 s", "a-1s", "peak_density", 0.56, 0.03),
    ("peak density, AD 1 s", "ad-1s", "peak_density", 0.81, 0.03),
    (
        "peak density, ADC 1 s",
        "adc-1s",
        "peak_density",
        0.81,
        0.03,
    ),
    (
        "peak density, ADC 10 s",
        "adc-10s",
        "peak_density",
        0.86,
        0.03,
    ),
    (
        "peak density, DC 1 s (nearly uniform)",
        "dc-1s",
        "peak_density",
        0.35,
        0.03,
    ),
    (
        "t_cri / t_max, ADC 1 s",
        "adc-1s",
        "critical_time_fraction",
        0.74,
        0.06,
    ),
    (
        "r_cri / R, ADC 1 s",
        "adc-1s",
        "critical_radius_over_r",
        0.7,
        0.05,
    ),
    (
        "plateau packing, ADC 1 s",
        "adc-1s",
        "plateau_packing_fraction",
        0.79,
        0.03,
    ),
    (
        "plateau packing, ADC 10 s",
        "adc-10s",
        "plateau_packing_fraction",
        0.84,
        0.03,
    ),
];

/// The paper's own figures against `results/paper/<scene>/summary.json`.
pub fn paper_figures(results: &Path) -> Result<Vec<Check>> {
    let read = |scene: &str, name: &str| -> Result<(f64, f64)> {
        let path = results.join(scene).join("summary.json");
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let v: serde_json::Value = serde_json::from_str(&text)
            .with_context(|| format!("{} is not JSON", path.display()))?;
        let stat = &v["observables"][name];
        let mean = stat["mean"]
            .as_f64()
            .with_context(|| format!("{}: no {name}", path.display()))?;
        Ok((mean, stat["sd"].as_f64().unwrap_or(0.0)))
    };
    PAPER_FIGURES
        .iter()
        .map(|&(name, scene, observable, expected, tolerance)| {
            let (mean, sd) = read(scene, observable)?;
            Ok(Check {
                name: name.to_string(),
                expected: format!("{expected} (Kolegov & Barash 2019)"),
                ours: format!("{mean:.3} ± {sd:.3}"),
                tolerance: format!("± {tolerance}"),
                pass: (mean - expected).abs() <= tolerance,
            })
        })
        .collect()
}

/// The page's head and the rerun checks: the dilute flow, free diffusion,
/// the tracer under uniform evaporation, and the paper's intro.
fn exact_sections() -> Result<String> {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# Validation\n\nWritten by `deposit validate --write results/validation.md` \
         ({}). The first two tables are rerun by that command; the others \
         read the committed runs in `results/paper/` (`results/paper.md` says how they \
         were made). Each row states the expected value, ours, the tolerance and \
         whether ours is within it.\n",
        crate::io::provenance::Program::this().describe()
    );
    let _ = writeln!(
        out,
        "## Exact flow, dilute drop\n\nAdvection alone, 500 particles in the paper's drop \
         (R = 60 um, theta0 = 10 deg, t_max = 1 s, dt = 1e-4 s): the particles pinned \
         (black or red) by time t against the exact prediction, each initial position \
         integrated along `dr/dt = v_r` (Dormand-Prince, `src/studies/reference.rs`) until \
         it enters the band `r >= R_f(t) - r_p`. Tolerance: the particles whose exact \
         capture lies within 5 ticks of t (the explicit step may put them on either side), \
         plus those that collided (ever turned yellow), plus one.\n"
    );
    out.push_str(&table(&dilute_flow()?));
    let _ = writeln!(
        out,
        "\n## Free diffusion\n\n3000 particles in a drop so large and slow that collisions \
         and the band play no part (R = 300 um, t_max = 1e5 s), diffusion alone, 400 ticks \
         of 0.01 s: the mean squared displacement against `2 D t` (the paper's step \
         `sqrt(2 D dt)`) and `4 D t` (planar step `sqrt(4 D dt)`), within four standard \
         errors of the ensemble.\n"
    );
    out.push_str(&table(&free_diffusion()?));
    let _ = writeln!(
        out,
        "\n## A tracer under uniform evaporation\n\nAdvection alone with \
         `evaporation: Uniform`, 200 particles in the paper's drop: at `t = t_max / 2` \
         every particle that is still free and never collided should sit at \
         `r0 (1 - t/t_max)^(-1/4)` (exact for `v_r = r / (4 (t_max - t))`). The explicit \
         step is first order: the largest relative error at two time steps, and its \
         ratio (2 for first order); a constant tabulated flux must give the same.\n"
    );
    out.push_str(&table(&uniform_tracers()?));
    let _ = writeln!(
        out,
        "\n## The paper's own figures\n\nOurs: mean ± sd over 10 repeats of `results/paper`. \
         The paper gives most figures as \"about\"; they are taken to ± 0.03 (read off \
         its plots), `t_cri` to its stated ± 0.06, `r_cri` (\"about 0.7 R\") to ± 0.05.\n"
    );
    Ok(out)
}

/// Renders checks as a Markdown table.
pub fn table(checks: &[Check]) -> String {
    let mut out = String::from(
        "| check | expected | ours | tolerance | result |\n| --- | --- | --- | --- | --- |\n",
    );
    for c in checks {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} |",
            c.name,
            c.expected,
            c.ours,
            c.tolerance,
            if c.pass { "pass" } else { "**fail**" }
        );
    }
    out
}

/// Deegan's inner front against the measured `r_in(t)` in
/// `results/<scene>/front.csv`, before the critical time: the largest
/// difference in particle diameters.
pub fn deegan_front(results: &Path, scene: &str, diameter_um: f64) -> Result<Check> {
    let path = results.join(scene).join("front.csv");
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("cannot read {}", path.display()))?;
    let summary = results.join(scene).join("summary.json");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&summary)?)?;
    let t_cri = v["observables"]["critical_time_fraction"]["mean"]
        .as_f64()
        .unwrap_or(1.0);
    let packing = v["observables"]["ring_packing_fraction"]["mean"]
        .as_f64()
        .unwrap_or(f64::NAN);
    let mut worst: f64 = 0.0;
    let mut rows = 0;
    let mut first_past_one: Option<f64> = None;
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let (Some(t), Some(measured), Some(deegan)) = (
            f.get(1).and_then(|v| v.parse::<f64>().ok()),
            f.get(3).and_then(|v| v.parse::<f64>().ok()),
            f.get(5).and_then(|v| v.parse::<f64>().ok()),
        ) else {
            continue;
        };
        // From a tenth of t_max (a ring a few d_p wide) to the critical time.
        if (0.1..=t_cri).contains(&t) {
            let difference = (measured - deegan).abs() / diameter_um;
            worst = worst.max(difference);
            if difference > 1.0 && first_past_one.is_none() {
                first_past_one = Some(t);
            }
            rows += 1;
        }
    }
    Ok(Check {
        name: format!(
            "{scene}: Deegan's inner front vs r_in(t), 0.1 t_max to t_cri ({rows} samples)"
        ),
        expected: format!("R_f(0) - w(t), ring packing p = {packing:.3}"),
        ours: format!(
            "largest difference {worst:.2} d_p; first above 1 d_p at {}",
            first_past_one.map_or("-".into(), |t| format!("{t:.2} t_max"))
        ),
        tolerance: "2 d_p".into(),
        pass: rows > 0 && worst <= 2.0,
    })
}

/// The validation page and how many of its rows fail.
pub struct Page {
    /// The Markdown page.
    pub text: String,
    /// Rows marked fail.
    pub failed: usize,
}

/// The whole page. `results` is the folder of the committed paper runs;
/// it is refused by name when it is not there (the default
/// `results/paper` is relative to the working directory).
pub fn page(results: &Path) -> Result<Page> {
    if !results.join("adc-1s").join("summary.json").is_file() {
        anyhow::bail!(
            "{} holds no paper runs (no adc-1s/summary.json): run `deposit validate` from the \
             repository's root, or give the folder of the paper runs with --results",
            results.display()
        );
    }
    let text = page_text(results)?;
    let failed = text.matches("| **fail** |").count();
    Ok(Page { text, failed })
}

fn page_text(results: &Path) -> Result<String> {
    let mut out = exact_sections()?;
    out.push_str(&table(&paper_figures(results)?));
    let _ = writeln!(
        out,
        "\nThe DC peak fails: our peak density is the highest of the final profile's \
         20 bins, and for a flat deposit that is the top of its noise. The flat level \
         itself, the centre density, is 0.359 ± 0.003 (`results/paper.md`), near the \
         paper's 0.35; the tolerance was set before looking and is left as it is.\n\n\
         Ordered at 10 s, not at 1 s: the ring's mean `|psi6|` over its Voronoi \
         neighbours is {} at 1 s and {} at 10 s with diffusion (ADC; `results/paper.md`).\n\n\
         ## Deegan's inner front\n\n\
         The ring's inner front from Deegan et al.'s mass balance, `R_f(0) - w(t)` with the \
         measured ring packing fraction, against the measured `r_in(t)` (front.csv), from a \
         tenth of `t_max` (before that the ring is a few diameters wide) to the critical time.\n",
        show_observable(results, "adc-1s", "ring_hexatic_order")?,
        show_observable(results, "adc-10s", "ring_hexatic_order")?,
    );
    let checks = vec![
        deegan_front(results, "adc-1s", 0.7)?,
        deegan_front(results, "adc-10s", 0.7)?,
        deegan_front(results, "a-1s", 0.7)?,
    ];
    out.push_str(&table(&checks));
    out.push_str(
        "\nDeegan's mass balance describes the ring while it grows by accretion: the \
         measured front follows it to within a diameter until about 0.4 t_max (with \
         diffusion) and then runs ahead of it, inward, by 7-8 d_p at the critical time. \
         Two effects of this model that the balance leaves out: the receding fixing band \
         pins particles in place inside the ring's front (they count towards `r_in` once \
         an annulus reaches area fraction 0.3), and with capillarity the chains grown \
         onto the ring fill the annuli just inside it. Without diffusion (A) the ring is \
         a loose packing of radial chains from the start, and the front departs from \
         the balance earlier. These are findings, not tolerances to widen.\n",
    );
    out.push_str(&experiments::morphology_section(results)?);
    out.push_str(&experiments::order_section(results)?);
    out.push_str(&experiments::roughness_section(results)?);
    out.push_str(&contact_line::section(results)?);
    Ok(out)
}

fn read_summary(results: &Path, scene: &str) -> Result<serde_json::Value> {
    let path = results.join(scene).join("summary.json");
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("cannot read {}", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("{} is not JSON", path.display()))
}

/// `mean ± sd` of one observable of a committed run, or `absent`.
fn show_observable(results: &Path, scene: &str, name: &str) -> Result<String> {
    let stat = &read_summary(results, scene)?["observables"][name];
    Ok(match stat["mean"].as_f64() {
        Some(mean) => format!("{mean:.3} ± {:.3}", stat["sd"].as_f64().unwrap_or(0.0)),
        None => "absent".into(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tracer_at_the_band_is_captured_at_once_and_one_at_the_centre_never() {
        let (r, rp, angle) = (60.0, 0.35, 10f64.to_radians());
        let rf0 = physics::fixing_radius(r, rp, angle).radius_um;
        assert_eq!(predicted_capture_fraction(rf0, r, rp, angle), 0.0);
        // A tracer at the axis does not move; the band reaches it when R_f
        // has shrunk to r_p, at theta = 4 r_p / R: t = 1 - 4 r_p / (R theta0).
        let at_axis = predicted_capture_fraction(0.0, r, rp, angle);
        let clamp = 1.0 - 4.0 * rp / (r * angle);
        assert!((at_axis - clamp).abs() < 1e-3, "{at_axis} vs {clamp}");
        // Farther out is captured earlier.
        let (a, b) = (
            predicted_capture_fraction(20.0, r, rp, angle),
            predicted_capture_fraction(40.0, r, rp, angle),
        );
        assert!(b < a && a < 1.0, "{a} {b}");
    }
}
