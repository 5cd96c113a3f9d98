//! What `deposit check` says about a scene beyond validity: numerical warnings
//! (steps longer than a particle, diffusion too coarse to resolve ordering) and
//! the model's own domain of validity (the estimates the paper uses to justify
//! its simplifications), each with numbers and what to change.

use crate::model::flow::{FLOW_TABLE_STEPS, Flow};
use crate::model::lab;
use crate::model::physics;
use crate::scene::text::Num;
use crate::scene::{Evaporation, Scene, ValidScene};

/// Standard gravity, m/s^2.
const GRAVITY_M_PER_S2: f64 = 9.806_65;
/// A diffusion step longer than this fraction of `d_p` resolves ordering poorly.
const COARSE_DIFFUSION_STEP_DP: f64 = 0.1;

/// One line of the assessment.
#[derive(Debug, Clone, PartialEq)]
pub struct Finding {
    /// A warning (the scene leaves a safe regime) or an informative estimate.
    pub warning: bool,
    /// The text, with numbers.
    pub text: String,
}

fn note(text: String) -> Finding {
    Finding {
        warning: false,
        text,
    }
}

fn warn(text: String) -> Finding {
    Finding {
        warning: true,
        text,
    }
}

/// Largest advection step `v_r dt` at the band's inner edge over the run, um
/// (where green particles move fastest), sampling at most 100 000 ticks.
pub fn largest_advection_step_um(scene: &ValidScene) -> f64 {
    let d = scene.derived();
    let dr = d.droplet;
    let dt = scene.time_step_s;
    let stride = (d.total_ticks / 100_000).max(1);
    let flow = scene
        .droplet
        .evaporation
        .flow(scene.droplet.contact_angle_deg.to_radians());
    let mut largest: f64 = 0.0;
    let mut tick = 1;
    while tick <= d.total_ticks {
        let t = (tick - 1) as f64 * dt;
        let angle = physics::contact_angle_rad(dr.initial_contact_angle_rad, t, dr.drying_time_s);
        let rf = physics::fixing_radius(dr.contact_radius_um, dr.particle_radius_um, angle);
        if rf.clamped {
            break;
        }
        let r = (rf.radius_um - dr.particle_radius_um).max(0.0);
        largest =
            largest.max(flow.fastest_within(r, dr.contact_radius_um, t, dr.drying_time_s) * dt);
        tick += stride;
    }
    largest
}

/// Numerical warnings and validity estimates for a validated scene.
pub fn assess(scene: &ValidScene) -> Vec<Finding> {
    let mut findings = Vec::new();
    findings.extend(advection_step(scene));
    findings.extend(evaporation_profile(scene));
    findings.extend(adsorption_per_tick(scene));
    findings.extend(substrate_layer(scene));
    findings.extend(diffusion_step(scene));
    findings.extend(sedimentation(scene));
    findings.extend(stokes_einstein(scene));
    findings.push(drying_time(scene));
    findings.push(monolayer(scene));
    findings.push(quasi_stationary_vapour(scene));
    findings
}

/// Centre height `h0 = R theta0 / 2`, um.
fn centre_height_um(scene: &Scene) -> f64 {
    scene.droplet.contact_radius_um * scene.droplet.contact_angle_deg.to_radians() / 2.0
}

/// The longest advection step against a particle radius.
fn advection_step(scene: &ValidScene) -> Option<Finding> {
    if !scene.effects.advection {
        return None;
    }
    let rp = scene.particles.radius_um();
    let step = largest_advection_step_um(scene);
    let text = format!(
        "largest advection step (at the band, before R_f clamps) is {step:.3e} um = {:.3} r_p",
        Num(step / rp)
    );
    Some(if step > rp {
        warn(format!(
            "{text}: longer than a particle radius; moves are split into sub-steps of at most {} r_p \
             (counted in summary.json), but the flow is poorly resolved: use a shorter time_step_s \
             (below {:.2e} s for steps under r_p)",
            scene.numerics.max_substep_rp,
            scene.time_step_s * rp / step
        ))
    } else {
        note(text)
    })
}

/// A tabulated flux: where its flow points inward, and whether the velocity
/// table (4096 steps in `rt^2`) resolves its narrowest segment.
fn evaporation_profile(scene: &Scene) -> Vec<Finding> {
    let evaporation = &scene.droplet.evaporation;
    let (true, Evaporation::Profile { flux }) = (scene.effects.advection, evaporation) else {
        return Vec::new();
    };
    let Flow::Tabulated(table) = evaporation.flow(0.0) else {
        return Vec::new();
    };
    let mut findings = Vec::new();
    let inward: Vec<String> = table
        .inward_ranges()
        .iter()
        .map(|(a, b)| format!("{a:.3}-{b:.3}"))
        .collect();
    findings.push(note(format!(
        "tabulated flux of {} points over rt = {}..{} (constant beyond); the flow points {}",
        flux.len(),
        flux[0].0,
        flux[flux.len() - 1].0,
        if inward.is_empty() {
            "outward everywhere".to_string()
        } else {
            format!("inward over rt = {}", inward.join(", "))
        }
    )));
    let step = 1.0 / FLOW_TABLE_STEPS as f64;
    if let Some(pair) = flux
        .windows(2)
        .find(|p| p[1].0 * p[1].0 - p[0].0 * p[0].0 < step)
    {
        findings.push(warn(format!(
            "the flux segment rt = {}..{} spans less than one step of the velocity table (1/{FLOW_TABLE_STEPS} in rt^2): the flow smooths it over about {:.1e} in rt there",
            pair[0].0,
            pair[1].0,
            step / (2.0 * pair[1].0.max(step.sqrt()))
        )));
    }
    findings
}

/// Adsorption: a per-tick probability near 1 means the order of the moves
/// within a tick decides which particles adsorb where.
fn adsorption_per_tick(scene: &Scene) -> Option<Finding> {
    // With the vertical the probability is the substrate layer's instead
    // ([`substrate_layer`]).
    let a = scene.adsorption.filter(|_| scene.vertical.is_none())?;
    let per_tick = -(-a.rate_per_s * scene.time_step_s).exp_m1();
    let text = format!("adsorption probability per tick 1 - exp(-k dt) = {per_tick:.3e}");
    Some(if per_tick > 0.1 {
        warn(format!(
            "{text}: most free particles adsorb within a few ticks, so where they stop depends on the time step; a time_step_s below {:.2e} s keeps it under 0.1",
            0.1 / a.rate_per_s
        ))
    } else {
        note(text)
    })
}

/// Adsorption on contact, with the vertical (MODEL.md "On contact, with the
/// vertical"): each species' substrate layer, its reaction speed and the
/// probability that one visit to the layer adsorbs, which must stay small
/// for the layer to stand for the substrate's Robin condition.
fn substrate_layer(scene: &ValidScene) -> Vec<Finding> {
    let (Some(a), Some(_)) = (scene.adsorption, scene.vertical) else {
        return Vec::new();
    };
    let d = scene.derived();
    let kinds = scene.particles.kinds();
    let radii: Vec<f64> = kinds.iter().map(|k| k.radius_um).collect();
    let steps = crate::model::species::StepLengths::from_steps(&d.diffusion_steps_um);
    let layers = crate::systems::adsorb_on_substrate::SubstrateLayers::of(
        &d.droplet,
        &radii,
        &steps,
        a.rate_per_s,
        scene.time_step_s,
    );
    let mut findings = Vec::new();
    for (kind, spec) in kinds.iter().enumerate() {
        let who = match kinds.len() {
            1 => String::new(),
            _ => format!("species {}: ", spec.name),
        };
        let layer = Layer {
            delta_um: layers.thickness_um[kind],
            range_um: layers.depth_um[kind],
            kappa_um_per_s: a.rate_per_s * layers.depth_um[kind],
            per_tick: layers.probability_per_tick[kind],
            dt_s: scene.time_step_s,
        };
        let (delta, kappa, per_tick) = (layer.delta_um, layer.kappa_um_per_s, layer.per_tick);
        let damkohler = layer.damkohler();
        let text = format!(
            "{who}adsorption on contact: substrate layer {delta:.3e} um (one vertical step), reaction speed \
             {kappa:.3e} um/s, probability per tick in the layer {per_tick:.3e}, Damkohler number \
             kappa (h0 - 2 r_p) / D_z = {damkohler:.3e}"
        );
        let warnings = layer.warnings();
        findings.push(match warnings.is_empty() {
            true => note(text),
            false => warn(format!("{text}: {}", warnings.join("; and "))),
        });
    }
    findings
}

/// One species' substrate layer as `deposit check` judges it.
struct Layer {
    /// `delta`, one vertical step, um.
    delta_um: f64,
    /// `max(h0 - 2 r_p, delta)`, um.
    range_um: f64,
    /// `kappa = k` times the range, um/s.
    kappa_um_per_s: f64,
    /// The probability that a tick in the layer adsorbs.
    per_tick: f64,
    /// The time step, s.
    dt_s: f64,
}

impl Layer {
    /// The walk's vertical diffusivity, um^2/s: `a^2 = 2 D_z dt`.
    fn vertical_diffusivity(&self) -> f64 {
        self.delta_um * self.delta_um / (2.0 * self.dt_s)
    }

    /// `kappa (h0 - 2 r_p) / D_z`.
    fn damkohler(&self) -> f64 {
        self.kappa_um_per_s * self.range_um / self.vertical_diffusivity()
    }

    /// What is wrong with the layer: a visit that often adsorbs (the step
    /// names the cure), and a transport-limited wall (no step cures it).
    fn warnings(&self) -> Vec<String> {
        let (delta, kappa, dt) = (self.delta_um, self.kappa_um_per_s, self.dt_s);
        let mut warnings = Vec::new();
        if self.per_tick > 0.1 {
            // The exponent kappa dt / delta grows as sqrt(dt) (delta is one
            // step, ~ sqrt(dt)), or as dt where the film is under one layer
            // deep (kappa = k delta there).
            let exponent = kappa * dt / delta;
            let power = if self.range_um > delta { 2 } else { 1 };
            let dt_fine = dt * (-(-0.1f64).ln_1p() / exponent).powi(power);
            warnings.push(format!(
                "a tick in the layer often adsorbs, so the wall is near its absorbing end and the \
                 rate depends on the step; a time_step_s below about {dt_fine:.2e} s keeps it under 0.1"
            ));
        }
        if self.damkohler() >= 1.0 {
            warnings.push(format!(
                "the substrate empties the layer above it faster than diffusion refills it \
                 (in about D_z / kappa^2 = {:.2e} s), so the rate is set by the supply to the \
                 substrate, by diffusion and the flow, not by k (a transport-limited wall, whatever \
                 the step)",
                self.vertical_diffusivity() / (kappa * kappa)
            ));
        }
        warnings
    }
}

/// The diffusion step of each kind of particle against its radius and
/// against resolving order (each species with its own step and diameter).
fn diffusion_step(scene: &ValidScene) -> Vec<Finding> {
    if scene.diffusion.is_none() || !scene.effects.diffusion {
        return Vec::new();
    }
    let kinds = scene.particles.kinds();
    let steps = scene.derived().diffusion_steps_um.iter().copied();
    let mut findings = Vec::new();
    for (kind, step) in kinds.iter().zip(steps) {
        let who = match kinds.len() {
            1 => String::new(),
            _ => format!("species {}: ", kind.name),
        };
        let rp = kind.radius_um;
        let dp = 2.0 * rp;
        if step > rp {
            findings.push(warn(format!(
                "{who}diffusion step {step:.3e} um = {:.3} r_p is longer than a particle radius; moves are split \
                 into sub-steps of at most {} r_p",
                Num(step / rp),
                scene.numerics.max_substep_rp
            )));
        }
        // The ordering time d_p^2 / D, with D from the step: step^2 = m D dt.
        let factor = scene.diffusion.map_or(2.0, |d| d.step.msd_factor());
        let ordering_s = dp * dp * factor * scene.time_step_s / (step * step);
        if step > COARSE_DIFFUSION_STEP_DP * dp {
            // Steps to diffuse one diameter: (d_p / L)^2.
            let steps = (dp / step).powi(2);
            let dt_fine = scene.time_step_s * (COARSE_DIFFUSION_STEP_DP * dp / step).powi(2);
            findings.push(warn(format!(
                "{who}time_step_s = {1} s is too long to resolve ordering: the diffusion step is {2:.3} d_p, so a particle \
                 crosses its own diameter (the ordering time d_p^2/D = {0} s) in only {3:.0} steps; \
                 use time_step_s <= {dt_fine:.2e} s for steps under {COARSE_DIFFUSION_STEP_DP} d_p",
                Num(ordering_s),
                Num(scene.time_step_s),
                Num(step / dp),
                Num(steps)
            )));
        }
    }
    findings
}

/// Stokes settling time over the centre height against the drying time.
fn sedimentation(scene: &Scene) -> Option<Finding> {
    let m = &scene.materials;
    let r_m = scene.particles.radius_um() * 1e-6;
    let t_max = scene.droplet.drying_time_s;
    let h0_um = centre_height_um(scene);
    let stokes_m_s =
        2.0 * r_m * r_m * (m.particle_density_kg_m3 - m.liquid_density_kg_m3) * GRAVITY_M_PER_S2
            / (9.0 * m.viscosity_pa_s);
    if stokes_m_s <= 0.0 {
        return None;
    }
    let settle_s = h0_um * 1e-6 / stokes_m_s;
    let text = format!(
        "sedimentation time h0 / U_Stokes = {:.3} s (h0 = R theta0 / 2 = {:.3} um, U = {:.3e} um/s) vs t_max = {} s",
        Num(settle_s),
        Num(h0_um),
        stokes_m_s * 1e6,
        Num(t_max)
    );
    Some(if settle_s < t_max {
        warn(format!(
            "{text}: particles settle before the drop dries, but the model has no sedimentation; \
             use smaller or lighter particles or a shorter drying_time_s"
        ))
    } else {
        note(text)
    })
}

/// The scene's diffusivity against Stokes-Einstein.
fn stokes_einstein(scene: &Scene) -> Option<Finding> {
    let diffusion = scene.diffusion.filter(|_| scene.effects.diffusion)?;
    let m = &scene.materials;
    let se_um2_s = lab::stokes_einstein_um2_per_s(
        m.temperature_k,
        m.viscosity_pa_s,
        scene.particles.radius_um(),
    );
    let ratio = diffusion.diffusivity_um2_per_s / se_um2_s;
    let text = format!(
        "Stokes-Einstein diffusivity k T / (6 pi eta r_p) = {:.3} um^2/s vs the scene's D = {} um^2/s (ratio {:.2})",
        Num(se_um2_s),
        Num(diffusion.diffusivity_um2_per_s),
        Num(ratio)
    );
    Some(if !(0.1..=10.0).contains(&ratio) {
        warn(format!(
            "{text}: more than a factor 10 apart; check diffusion.diffusivity_um2_per_s or materials"
        ))
    } else {
        note(text)
    })
}

/// Pure-liquid drying time of the pinned drop from the materials: Hu &
/// Larson's rate over the spherical cap (MODEL.md "Lab conditions").
fn drying_time(scene: &Scene) -> Finding {
    let m = &scene.materials;
    let air = lab::Air {
        vapour_diffusivity_m2_s: m.vapour_diffusivity_m2_s,
        saturated_vapour_density_kg_m3: m.saturated_vapour_density_kg_m3,
        relative_humidity: m.relative_humidity,
    };
    let (radius_m, theta0) = (
        scene.droplet.contact_radius_um * 1e-6,
        scene.droplet.contact_angle_deg.to_radians(),
    );
    let drying_s = lab::pinned_drying_time_s(radius_m, theta0, m.liquid_density_kg_m3, &air);
    note(format!(
        "pure-liquid drying time from materials = {drying_s:.3} s (Hu & Larson's rate -pi R D_v (1 - H) c_v (0.27 theta^2 + 1.30) over the pinned spherical cap; \
         for small theta0 rho_l h0 R / (2 D_v c_v (1 - H)(0.27 theta0^2 + 1.30))) vs t_max = {} s",
        scene.droplet.drying_time_s
    ))
}

/// Monolayer: the film must be a few particle diameters thick at the centre
/// (of the largest particles, with several sizes).
fn monolayer(scene: &Scene) -> Finding {
    let h0_um = centre_height_um(scene);
    let largest = scene.particles.largest_radius_um();
    let layers = h0_um / (2.0 * largest);
    let unit = if scene.particles.several() {
        format!("largest d_p ({} um)", 2.0 * largest)
    } else {
        "d_p".to_string()
    };
    let text = format!(
        "centre height h0 = {:.3} um = {:.2} {unit}",
        Num(h0_um),
        Num(layers)
    );
    if layers < 2.0 {
        warn(format!(
            "{text}: thinner than two diameters; particles are pinned almost everywhere at once"
        ))
    } else if layers > 20.0 {
        warn(format!(
            "{text}: many diameters thick; the model's monolayer (2D) picture of the deposit is doubtful; \
             lower droplet.contact_angle_deg or droplet.contact_radius_um"
        ))
    } else {
        note(format!(
            "{text}: a few diameters, as the monolayer model assumes"
        ))
    }
}

/// Quasi-stationary vapour field: the vapour diffusion time is short.
fn quasi_stationary_vapour(scene: &Scene) -> Finding {
    let contact_m = scene.droplet.contact_radius_um * 1e-6;
    let t_max = scene.droplet.drying_time_s;
    let vapour_s = contact_m * contact_m / scene.materials.vapour_diffusivity_m2_s;
    let text = format!(
        "vapour diffusion time R^2 / D_v = {vapour_s:.3e} s vs t_max = {} s",
        Num(t_max)
    );
    if vapour_s > 0.1 * t_max {
        warn(format!(
            "{text}: not much shorter than the drying time, so the quasi-stationary evaporation flux behind v_r does not hold"
        ))
    } else {
        note(format!("{text}: quasi-stationary evaporation holds"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::parse_scene;

    fn paper(t_max: &str, dt: &str, radius: &str) -> ValidScene {
        let text = format!(
            "Scene(name: \"p\", droplet: (contact_radius_um: 60.0, contact_angle_deg: 10.0, drying_time_s: {t_max}), \
             particles: (count: 1000, radius_um: {radius}), effects: (diffusion: true, advection: true, capillary_attraction: true), \
             diffusion: (diffusivity_um2_per_s: 0.2), capillary: (reach_um: 7.0), time_step_s: {dt}, seed: 1)"
        );
        parse_scene(&text, "p").unwrap()
    }

    #[test]
    fn paper_scene_gives_no_warning_and_the_paper_drying_estimate() {
        let findings = assess(&paper("1.0", "1e-4", "0.35"));
        assert!(findings.iter().all(|f| !f.warning), "{findings:#?}");
        let drying = findings
            .iter()
            .find(|f| f.text.starts_with("pure-liquid"))
            .unwrap();
        // 0.486 s by Hu & Larson's rate over the pinned cap (20 C water at
        // H = 0.4, the materials defaults); the old estimate (pi for 2,
        // theta0 for theta0^2) gave 0.297 s.
        assert!(drying.text.contains("= 0.486 s"), "{}", drying.text);
    }

    #[test]
    fn stiff_scene_warns_about_long_steps() {
        let findings = assess(&paper("0.05", "1e-3", "0.35"));
        assert!(
            findings
                .iter()
                .any(|f| f.warning && f.text.contains("largest advection step")),
            "{findings:#?}"
        );
        let coarse = assess(&paper("10.0", "0.5", "0.35"));
        assert!(
            coarse
                .iter()
                .any(|f| f.warning && f.text.contains("too long to resolve ordering")),
            "{coarse:#?}"
        );
    }

    /// The paper's drop with the vertical and adsorption on contact at `k`
    /// per s, at the step `dt`.
    fn adsorbing(k: f64, dt: f64) -> ValidScene {
        paper("1.0", &dt.to_string(), "0.35")
            .with(|s| {
                s.vertical = Some(ron::from_str("()").unwrap());
                s.adsorption = Some(ron::from_str(&format!("(rate_per_s: {k})")).unwrap());
            })
            .unwrap()
    }

    /// `deposit check`'s line on the substrate layer.
    fn layer_line(scene: &ValidScene) -> Finding {
        substrate_layer(scene)
            .into_iter()
            .next()
            .expect("one kind, one line")
    }

    /// The number after `label` in `text`.
    fn number_after(text: &str, label: &str) -> f64 {
        let rest = &text[text.find(label).unwrap_or_else(|| panic!("{text}")) + label.len()..];
        rest.trim_start()
            .split(|c: char| c.is_whitespace() || c == ',')
            .next()
            .unwrap()
            .parse()
            .unwrap()
    }

    #[test]
    fn a_fast_substrate_names_a_step_that_keeps_a_visit_under_one_in_ten() {
        // Regression: at a per-tick probability that rounds to 1 the
        // suggested step printed as 0 s, and the Damkohler warning was
        // dropped whenever this one was given.
        let certain = layer_line(&adsorbing(1e4, 1e-4));
        assert!(certain.warning, "{certain:?}");
        assert!(certain.text.contains("often adsorbs"), "{}", certain.text);
        assert!(
            certain.text.contains("transport-limited"),
            "{}",
            certain.text
        );
        let dt_fine = number_after(&certain.text, "a time_step_s below about");
        assert!(dt_fine > 0.0 && dt_fine < 1e-4, "{dt_fine}");
        // At k = 30 per s a visit adsorbs with probability 0.95; at the
        // step named (printed to 3 figures: 1% below it, in whole ticks of
        // 1 s), with about 0.1.
        let fast = layer_line(&adsorbing(30.0, 1e-4));
        let dt_fine = number_after(&fast.text, "a time_step_s below about");
        let whole = 1.0 / (1.0 / (0.99 * dt_fine)).ceil();
        let fine = layer_line(&adsorbing(30.0, whole));
        let per_tick = number_after(&fine.text, "probability per tick in the layer");
        assert!((0.09..=0.1).contains(&per_tick), "{}", fine.text);
        assert!(!fine.text.contains("often adsorbs"), "{}", fine.text);
    }

    #[test]
    fn heavy_particles_warn_about_sedimentation() {
        let findings = assess(&paper("10.0", "1e-4", "1.0"));
        assert!(
            findings
                .iter()
                .any(|f| f.warning && f.text.contains("sedimentation")),
            "{findings:#?}"
        );
    }
}
