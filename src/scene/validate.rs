//! Validation: every value of a parsed scene checked against what the model
//! can run, one validator per section, each error naming the file, the field,
//! its line and what would be valid.

use super::load::{SceneError, field_error};
use super::schema::*;
use crate::model::physics;

/// Where a scene came from, to build located errors.
struct Checker<'a> {
    origin: &'a str,
    source: &'a str,
}

type Checked = Result<(), SceneError>;

impl Checker<'_> {
    fn fail(&self, field: &str, message: String) -> Checked {
        Err(field_error(self.origin, self.source, field, message))
    }

    /// `value` must be positive and finite.
    fn positive(&self, field: &str, value: f64, unit: &str) -> Checked {
        if value.is_finite() && value > 0.0 {
            Ok(())
        } else {
            self.fail(
                field,
                format!("is {value}; must be a positive, finite number of {unit}"),
            )
        }
    }

    /// `value` must lie in the range `valid` (described as `range_text`).
    fn in_range(
        &self,
        field: &str,
        value: f64,
        valid: impl Fn(f64) -> bool,
        range_text: &str,
    ) -> Checked {
        if valid(value) {
            Ok(())
        } else {
            self.fail(field, format!("is {value}; must lie {range_text}"))
        }
    }
}

/// Checks every value against what the model can run.
pub(super) fn validate(scene: &Scene, origin: &str, source: &str) -> Checked {
    let c = Checker { origin, source };
    droplet(&c, &scene.droplet)?;
    particles(&c, &scene.particles)?;
    time_step(&c, scene)?;
    diffusion(&c, scene)?;
    capillary(&c, scene)?;
    if scene.repeats == 0 {
        return c.fail("repeats", "is 0; must be at least 1".into());
    }
    outputs(&c, &scene.outputs)?;
    numerics(&c, &scene.numerics)?;
    materials(&c, &scene.materials)?;
    fixing_radius(&c, scene)
}

fn droplet(c: &Checker, d: &DropletSpec) -> Checked {
    c.positive("droplet.contact_radius_um", d.contact_radius_um, "um")?;
    c.in_range(
        "droplet.contact_angle_deg",
        d.contact_angle_deg,
        |v| v > 0.0 && v < 90.0,
        "strictly between 0 and 90 degrees (thin-cap model)",
    )?;
    c.positive("droplet.drying_time_s", d.drying_time_s, "seconds")
}

fn particles(c: &Checker, p: &ParticleSpec) -> Checked {
    if p.count == 0 {
        return c.fail(
            "particles.count",
            "is 0; a scene needs at least 1 particle".into(),
        );
    }
    c.positive("particles.radius_um", p.radius_um, "um")
}

fn time_step(c: &Checker, scene: &Scene) -> Checked {
    let t_max = scene.droplet.drying_time_s;
    c.positive("time_step_s", scene.time_step_s, "seconds")?;
    if scene.time_step_s >= t_max {
        return c.fail(
            "time_step_s",
            format!(
                "is {} s, not shorter than droplet.drying_time_s = {t_max} s; the run needs at least one tick (paper: 1e-4 s)",
                scene.time_step_s
            ),
        );
    }
    let ticks = (t_max / scene.time_step_s).round();
    if ticks > 1e12 {
        return c.fail(
            "time_step_s",
            format!("gives {ticks:e} ticks; at most 1e12 are supported"),
        );
    }
    Ok(())
}

fn diffusion(c: &Checker, scene: &Scene) -> Checked {
    if !scene.effects.diffusion {
        return Ok(());
    }
    match &scene.diffusion {
        None => c.fail(
            "effects.diffusion",
            "is true but the scene has no `diffusion: (diffusivity_um2_per_s: ..)` section".into(),
        ),
        Some(spec) => c.positive(
            "diffusion.diffusivity_um2_per_s",
            spec.diffusivity_um2_per_s,
            "um^2/s",
        ),
    }
}

fn capillary(c: &Checker, scene: &Scene) -> Checked {
    if !scene.effects.capillary_attraction {
        return Ok(());
    }
    let Some(spec) = &scene.capillary else {
        return c.fail(
            "effects.capillary_attraction",
            "is true but the scene has no `capillary: (reach_um: ..)` section".into(),
        );
    };
    let contact = 2.0 * scene.particles.radius_um;
    if spec.reach_um.is_finite() && spec.reach_um >= contact {
        return Ok(());
    }
    c.fail(
        "capillary.reach_um",
        format!(
            "is {}; must be at least the contact distance 2 r_p = {contact} um (paper: 20 r_p)",
            spec.reach_um
        ),
    )
}

fn outputs(c: &Checker, o: &OutputSpec) -> Checked {
    if let Some(bad) = o.profile_times.iter().find(|t| !(**t >= 0.0 && **t <= 1.0)) {
        return c.fail(
            "outputs.profile_times",
            format!("contains {bad}; every time is a fraction of t_max in [0, 1]"),
        );
    }
    if o.profile_bins == 0 {
        return c.fail(
            "outputs.profile_bins",
            "is 0; must be at least 1 (paper: 20)".into(),
        );
    }
    if o.front_samples < 100 {
        return c.fail(
            "outputs.front_samples",
            format!(
                "is {}; must be at least 100 (one sample per 1% of t_max)",
                o.front_samples
            ),
        );
    }
    if let Some(frames) = o.animation_frames.filter(|f| !(2..=1000).contains(f)) {
        return c.fail(
            "outputs.animation_frames",
            format!("is {frames}; must lie in 2..=1000"),
        );
    }
    match &o.trajectory {
        Some(t) if t.every_ticks == 0 => c.fail(
            "outputs.trajectory.every_ticks",
            "is 0; must be at least 1 (a frame every that many ticks)".into(),
        ),
        Some(t) if t.formats.is_empty() => c.fail(
            "outputs.trajectory.formats",
            "is empty; list Xyz, Gsd or both".into(),
        ),
        _ => Ok(()),
    }
}

fn numerics(c: &Checker, n: &NumericsSpec) -> Checked {
    c.in_range(
        "numerics.max_substep_rp",
        n.max_substep_rp,
        |v| v > 0.0 && v <= 1.0,
        "in (0, 1] (default 0.5)",
    )
}

fn materials(c: &Checker, m: &Materials) -> Checked {
    c.positive(
        "materials.particle_density_kg_m3",
        m.particle_density_kg_m3,
        "kg/m^3",
    )?;
    c.positive(
        "materials.liquid_density_kg_m3",
        m.liquid_density_kg_m3,
        "kg/m^3",
    )?;
    c.positive("materials.viscosity_pa_s", m.viscosity_pa_s, "Pa s")?;
    c.positive("materials.temperature_k", m.temperature_k, "K")?;
    c.positive(
        "materials.vapour_diffusivity_m2_s",
        m.vapour_diffusivity_m2_s,
        "m^2/s",
    )?;
    c.positive(
        "materials.saturated_vapour_density_kg_m3",
        m.saturated_vapour_density_kg_m3,
        "kg/m^3",
    )?;
    c.in_range(
        "materials.relative_humidity",
        m.relative_humidity,
        |v| (0.0..1.0).contains(&v),
        "in [0, 1)",
    )
}

/// `R_f(0)` must be real and at least `2 r_p`: otherwise the droplet is too
/// thin for its particles (MODEL.md "The fixing radius").
fn fixing_radius(c: &Checker, scene: &Scene) -> Checked {
    let (d, p) = (&scene.droplet, &scene.particles);
    let theta0 = d.contact_angle_deg.to_radians();
    let value = physics::initial_fixing_radius(d.contact_radius_um, p.radius_um, theta0);
    if value.is_some_and(|rf0| rf0 >= 2.0 * p.radius_um) {
        return Ok(());
    }
    let shown = value
        .map(|v| format!("{v:.4} um"))
        .unwrap_or_else(|| "not real".into());
    c.fail(
        "particles.radius_um",
        format!(
            "the droplet is too thin for its particles: R_f(0) = sqrt(R^2 - 4 r_p R / theta0) is {shown}, \
             below 2 r_p = {} um; use smaller particles (r_p < R theta0 / 4 = {:.4} um roughly), \
             a larger droplet.contact_angle_deg or a larger droplet.contact_radius_um",
            2.0 * p.radius_um,
            d.contact_radius_um * theta0 / 4.0
        ),
    )
}
