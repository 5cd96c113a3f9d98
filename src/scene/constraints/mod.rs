//! Validation: every value of a parsed scene checked against what the model
//! can run, one validator per section, each error naming the file, the field,
//! its line and what would be valid.

use std::ops::RangeInclusive;

use super::error::{SceneError, field_error};
use super::schema::*;
use super::text::{Num, sanitize, show_number};
mod drop;
mod particles;

use drop::{droplet, fixing_radius, stick_jump_spacing};
use particles::particles;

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
                format!(
                    "is {}; must be a positive, finite number of {unit}",
                    show_number(value)
                ),
            )
        }
    }

    /// A whole number `value` must lie in `lo..=hi`.
    fn count_in(&self, field: &str, value: u64, valid: RangeInclusive<u64>, what: &str) -> Checked {
        let (lo, hi) = (*valid.start(), *valid.end());
        if valid.contains(&value) {
            Ok(())
        } else {
            self.fail(
                field,
                format!("is {value}; must be from {lo} to {hi} {what}"),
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
            self.fail(
                field,
                format!("is {}; must lie {range_text}", show_number(value)),
            )
        }
    }
}

/// Checks every value against what the model can run. The order is that of
/// the fields' dependence: each field's own range first, then the droplet
/// against its particles, and only then the checks that combine a field
/// with those (the time step with the drying time, the diffusion step with
/// the droplet), so that the first field out of range is the one named.
pub(super) fn validate(
    scene: &Scene,
    origin: &str,
    source: &str,
) -> Result<super::derived::Derived, SceneError> {
    let c = Checker { origin, source };
    name(&c, &scene.name)?;
    droplet(&c, &scene.droplet)?;
    particles(&c, &scene.particles)?;
    fixing_radius(&c, scene)?;
    stick_jump_spacing(&c, scene)?;
    time_step(&c, scene)?;
    diffusion(&c, scene)?;
    capillary(&c, scene)?;
    if let Some(a) = &scene.adsorption {
        c.in_range(
            "adsorption.rate_per_s",
            a.rate_per_s,
            |k| (0.0..=1e12).contains(&k),
            "between 0 and 1e12 per s",
        )?;
        if scene.vertical.is_some() && !scene.effects.diffusion {
            // MODEL.md "On contact, with the vertical": the substrate layer
            // is one vertical diffusion step.
            c.fail(
                "adsorption",
                "needs diffusion with a `vertical` section: only particles within one \
                 vertical diffusion step of the substrate adsorb; turn \
                 `effects.diffusion` on, or drop `adsorption` or `vertical`"
                    .into(),
            )?;
        }
    }
    if let Some(v) = &scene.vertical {
        c.in_range(
            "vertical.marangoni_number",
            v.marangoni_number,
            |ma| (-1e6..=1e6).contains(&ma),
            "between -1e6 and 1e6",
        )?;
    }
    if scene.repeats == 0 {
        c.fail("repeats", "is 0; must be at least 1".into())?;
    }
    c.count_in("repeats", scene.repeats as u64, 1..=MAX_REPEATS, "repeats")?;
    outputs(&c, &scene.outputs)?;
    numerics(&c, &scene.numerics)?;
    materials(&c, &scene.materials)?;
    thermal_marangoni(&c, scene)?;
    // The derived numbers, computed once here for the last check and kept
    // by the `ValidScene`.
    let derived = super::derived::derive(scene);
    fits_by_placement(&c, scene, &derived)?;
    Ok(derived)
}

/// The thermal Marangoni form (MODEL.md "Thermal Marangoni"): its
/// constants' ranges, then what it needs of the scene (the pinned line,
/// Deegan's or the uniform flux, no `marangoni_number` beside it) and an
/// equivalent `Ma` in the given number's range.
fn thermal_marangoni(c: &Checker, scene: &Scene) -> Checked {
    let Some(v) = scene.vertical else {
        return Ok(());
    };
    let Some(source) = v.marangoni else {
        return Ok(());
    };
    thermal_constants(c, source)?;
    if v.marangoni_number != 0.0 {
        let ma = show_number(v.marangoni_number);
        c.fail(
            "vertical.marangoni",
            format!("is given beside marangoni_number: {ma}; give one of the two"),
        )?;
    }
    let deegan = match scene.droplet.evaporation {
        Evaporation::Deegan => true,
        Evaporation::Uniform => false,
        _ => {
            return c.fail(
                "vertical.marangoni",
                "Thermal needs evaporation: Deegan or Uniform (its flux in closed form)".into(),
            );
        }
    };
    if !scene.droplet.contact_line.is_pinned() {
        c.fail(
            "vertical.marangoni",
            "Thermal needs the pinned contact line (contact_line: Pinned)".into(),
        )?;
    }
    let thermal = super::derived::thermal_marangoni(scene, v).expect("a thermal section");
    let d = &scene.droplet;
    let ma = thermal.equivalent_number(
        deegan,
        d.contact_angle_deg.to_radians(),
        d.contact_radius_um,
    );
    c.in_range(
        "vertical.marangoni",
        ma,
        |ma| (-1e6..=1e6).contains(&ma),
        "as an equivalent Marangoni number between -1e6 and 1e6 (MODEL.md \"Thermal Marangoni\")",
    )
}

/// The thermal form's constants, each in its range.
fn thermal_constants(c: &Checker, source: MarangoniSource) -> Checked {
    let MarangoniSource::Thermal {
        strength,
        surface_tension_slope_n_per_m_k: slope,
        latent_heat_j_per_kg: latent,
        liquid_conductivity_w_per_m_k: conductivity,
    } = source;
    let at = |name: &str| format!("vertical.marangoni.{name}");
    let within = |hi: f64| move |x: f64| x > 0.0 && x <= hi;
    c.in_range(
        &at("strength"),
        strength,
        |s| (0.0..=1e3).contains(&s),
        "between 0 and 1e3",
    )?;
    c.in_range(
        &at("surface_tension_slope_n_per_m_k"),
        slope,
        |g| (-1e-2..=1e-2).contains(&g),
        "between -1e-2 and 1e-2 N/(m K)",
    )?;
    c.in_range(
        &at("latent_heat_j_per_kg"),
        latent,
        within(1e8),
        "in (0, 1e8] J/kg",
    )?;
    c.in_range(
        &at("liquid_conductivity_w_per_m_k"),
        conductivity,
        within(1e3),
        "in (0, 1e3] W/(m K)",
    )
}

/// Random sequential addition jams at an area fraction of about 0.547: no
/// more particles than that can be placed.
fn fits_by_placement(c: &Checker, scene: &Scene, d: &super::derived::Derived) -> Checked {
    if scene.particles.total_count() as u64 <= d.rsa_capacity {
        return Ok(());
    }
    if scene.particles.several() {
        return c.fail(
            "particles.species",
            format!(
                "{} particles in all; random sequential addition places at most about {} discs of this \
                 mixture in the droplet: lower the species' counts in proportion, or enlarge the droplet",
                scene.particles.total_count(),
                d.rsa_capacity
            ),
        );
    }
    c.fail(
        "particles.count",
        format!(
            "is {}; random sequential addition places at most about {} non-overlapping discs with \
             centres in r <= R_f(0) - r_p = {} um: lower particles.count to {} or fewer, or enlarge the droplet",
            scene.particles.total_count(),
            d.rsa_capacity,
            show_number((d.placement_radius_um * 1e3).round() / 1e3),
            d.rsa_capacity
        ),
    )
}

/// The longest drying time, s: beyond any droplet's (and beyond it the
/// tick count, `t_max / dt`, outgrows what a run can count).
pub const MAX_DRYING_TIME_S: f64 = 1e9;
/// The shortest drying time, s: a femtolitre drop (a micrometre across)
/// dries in about a millisecond, so a nanosecond is below any droplet's.
pub const MIN_DRYING_TIME_S: f64 = 1e-9;
/// The most repeats of one run (each keeps its summary until the end).
pub const MAX_REPEATS: u64 = 1_000_000;
/// The most particles of one run (rows are 31-bit).
pub const MAX_PARTICLES: u64 = (1 << 31) - 1;

/// A name is one path component (the default output folder `runs/<name>`):
/// letters, digits, `-`, `_`, `.`, `+`, `=`, `,`, not starting with a dot.
fn name(c: &Checker, name: &str) -> Checked {
    let allowed = |ch: char| ch.is_alphanumeric() || "-_.+=,".contains(ch);
    let valid = !name.is_empty()
        && name.chars().count() <= 100
        && !name.starts_with('.')
        && name.chars().all(allowed);
    if valid {
        return Ok(());
    }
    c.fail(
        "name",
        format!(
            "is \"{}\"; must be one folder name of at most 100 letters, digits and - _ . + = , \
             (no slash, not starting with a dot), such as \"adc-1s\"",
            sanitize(name, 60)
        ),
    )
}

fn time_step(c: &Checker, scene: &Scene) -> Checked {
    let t_max = scene.droplet.drying_time_s;
    c.positive("time_step_s", scene.time_step_s, "seconds")?;
    if scene.time_step_s >= t_max {
        return c.fail(
            "time_step_s",
            format!(
                "is {} s, not shorter than droplet.drying_time_s = {} s; the run needs at least one tick (paper: 1e-4 s)",
                Num(scene.time_step_s),
                Num(t_max)
            ),
        );
    }
    let ratio = t_max / scene.time_step_s;
    let ticks = ratio.round();
    if ticks > 1e12 {
        return c.fail(
            "time_step_s",
            format!(
                "is {} s, which gives {:.3} ticks of droplet.drying_time_s = {} s; at most 1e12 are supported: \
                 lengthen time_step_s to at least {} s or shorten the drying time",
                Num(scene.time_step_s),
                Num(ticks),
                Num(t_max),
                Num(t_max / 1e12)
            ),
        );
    }
    // The run has round(t_max / dt) ticks; the last must end at t_max.
    if (ratio - ticks).abs() > 0.01 {
        return c.fail(
            "time_step_s",
            format!(
                "is {} s, which does not divide droplet.drying_time_s = {} s into whole ticks \
                 ({} of them); use {} s ({ticks} ticks)",
                show_number(scene.time_step_s),
                show_number(t_max),
                show_number(ratio),
                show_number(t_max / ticks)
            ),
        );
    }
    Ok(())
}

fn diffusion(c: &Checker, scene: &Scene) -> Checked {
    if !scene.effects.diffusion {
        return Ok(());
    }
    let Some(spec) = &scene.diffusion else {
        return c.fail(
            "effects.diffusion",
            "is true but the scene has no `diffusion: (diffusivity_um2_per_s: ..)` section".into(),
        );
    };
    let field = "diffusion.diffusivity_um2_per_s";
    c.positive(field, spec.diffusivity_um2_per_s, "um^2/s")?;
    // One step must stay a step: no longer than the droplet; for every
    // species too (regression: a species' own 1e300 um^2/s passed), named
    // as `one_species` names it: 1-based, as the user wrote it.
    let steps = super::derived::diffusion_steps_um(scene);
    let kinds = scene.particles.kinds();
    for (k, (kind, step)) in kinds.iter().zip(&steps).enumerate() {
        // One kind of its own diffusivity steps by it, too (the scene's is
        // checked below).
        let own_step = kinds.len() > 1 || kind.diffusivity_um2_per_s.is_some();
        if own_step && !(step.is_finite() && *step <= scene.droplet.contact_radius_um) {
            return c.fail(
                "particles.species",
                format!(
                    "species {} (\"{}\"): its diffusivity {} um^2/s gives a diffusion step sqrt({} D dt) = {} um, longer than the droplet's radius; lower its diffusivity_um2_per_s or time_step_s",
                    k + 1,
                    super::text::sanitize(&kind.name, 40),
                    show_number((step * step) / (spec.step.msd_factor() * scene.time_step_s)),
                    spec.step.msd_factor(),
                    show_number(*step)
                ),
            );
        }
    }
    let step = (spec.step.msd_factor() * spec.diffusivity_um2_per_s * scene.time_step_s).sqrt();
    if step.is_finite() && step <= scene.droplet.contact_radius_um {
        return Ok(());
    }
    c.fail(
        field,
        format!(
            "is {} um^2/s: one diffusion step sqrt({} D dt) = {} um is longer than the droplet's radius; \
             lower it or time_step_s (paper: 0.2 um^2/s)",
            show_number(spec.diffusivity_um2_per_s),
            spec.step.msd_factor(),
            show_number(step)
        ),
    )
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
    let contact = 2.0 * scene.particles.largest_radius_um();
    // No pair of discs in the drop is farther apart than its diameter.
    let diameter = 2.0 * scene.droplet.contact_radius_um;
    if spec.reach_um.is_finite() && spec.reach_um >= contact && spec.reach_um <= diameter {
        return Ok(());
    }
    c.fail(
        "capillary.reach_um",
        format!(
            "is {}; must be between the contact distance 2 r_p = {} um and the drop's diameter 2 R = {} um (paper: 20 r_p)",
            Num(spec.reach_um),
            Num(contact),
            Num(diameter)
        ),
    )
}

fn outputs(c: &Checker, o: &OutputSpec) -> Checked {
    if let Some(bad) = o.profile_times.iter().find(|t| !(**t >= 0.0 && **t <= 1.0)) {
        return c.fail(
            "outputs.profile_times",
            format!(
                "contains {}; every time is a fraction of t_max in [0, 1]",
                Num(*bad)
            ),
        );
    }
    c.count_in(
        "outputs.profile_bins",
        o.profile_bins as u64,
        1..=100_000,
        "bins (paper: 20)",
    )?;
    if o.front_samples < 100 {
        return c.fail(
            "outputs.front_samples",
            format!(
                "is {}; must be at least 100 (one sample per 1% of t_max)",
                o.front_samples
            ),
        );
    }
    c.count_in(
        "outputs.front_samples",
        o.front_samples as u64,
        100..=1_000_000,
        "samples",
    )?;
    if o.profile_times.len() > 1000 {
        return c.fail(
            "outputs.profile_times",
            format!("lists {} times; at most 1000", o.profile_times.len()),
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
        |v| (0.01..=1.0).contains(&v),
        "in [0.01, 1] (default 0.5)",
    )?;
    match n.domain_side_um {
        Some(side) => c.in_range(
            "numerics.domain_side_um",
            side,
            |v| (1.0..=1e6).contains(&v),
            "in [1, 1e6] um (absent: the default layout)",
        ),
        None => Ok(()),
    }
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
