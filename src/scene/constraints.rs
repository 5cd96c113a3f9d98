//! Validation: every value of a parsed scene checked against what the model
//! can run, one validator per section, each error naming the file, the field,
//! its line and what would be valid.

use super::error::{SceneError, field_error};
use super::schema::*;
use super::text::{Num, sanitize, show_number};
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
                format!(
                    "is {}; must be a positive, finite number of {unit}",
                    show_number(value)
                ),
            )
        }
    }

    /// A whole number `value` must lie in `lo..=hi`.
    fn count_in(&self, field: &str, value: u64, (lo, hi): (u64, u64), what: &str) -> Checked {
        if (lo..=hi).contains(&value) {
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
    c.count_in("repeats", scene.repeats as u64, (1, MAX_REPEATS), "repeats")?;
    outputs(&c, &scene.outputs)?;
    numerics(&c, &scene.numerics)?;
    materials(&c, &scene.materials)?;
    // The derived numbers, computed once here for the last check and kept
    // by the `ValidScene`.
    let derived = super::derived::derive(scene);
    fits_by_placement(&c, scene, &derived)?;
    Ok(derived)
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

fn droplet(c: &Checker, d: &DropletSpec) -> Checked {
    c.positive("droplet.contact_radius_um", d.contact_radius_um, "um")?;
    c.in_range(
        "droplet.contact_radius_um",
        d.contact_radius_um,
        |v| v <= 1e6,
        "at most 1e6 um (a metre: the model is of droplets)",
    )?;
    c.in_range(
        "droplet.contact_angle_deg",
        d.contact_angle_deg,
        |v| v > 0.0 && v < 90.0,
        "strictly between 0 and 90 degrees (thin-cap model)",
    )?;
    c.positive("droplet.drying_time_s", d.drying_time_s, "seconds")?;
    c.in_range(
        "droplet.drying_time_s",
        d.drying_time_s,
        |v| v <= MAX_DRYING_TIME_S,
        "at or below 1e9 s (about 30 years: the model is of drying droplets)",
    )?;
    match &d.evaporation {
        Evaporation::Profile { flux } => flux_profile(c, flux)?,
        Evaporation::Deegan | Evaporation::Uniform | Evaporation::DeeganExact => {}
    }
    contact_line(c, d)
}

/// A moving line: a receding angle strictly between 0 and the initial
/// angle, and a flux whose strength the shrinking drop determines.
fn contact_line(c: &Checker, d: &DropletSpec) -> Checked {
    const FIELD: &str = "droplet.contact_line";
    if d.contact_line.is_pinned() {
        return Ok(());
    }
    if let Some(angle) = d.contact_line.receding_angle_deg() {
        let theta0 = d.contact_angle_deg;
        c.in_range(
            "droplet.contact_line.receding_angle_deg",
            angle,
            |v| v > 0.0 && v < theta0,
            &format!(
                "strictly between 0 and the initial contact_angle_deg ({}) degrees",
                show_number(theta0)
            ),
        )?;
    }
    if matches!(d.evaporation, Evaporation::Profile { .. }) {
        return c.fail(
            FIELD,
            format!(
                "is {} with a tabulated flux, which cannot drive a moving line (the table does not say how its strength changes as the drop shrinks); use Deegan or Uniform, or a Pinned line",
                d.contact_line.label()
            ),
        );
    }
    Ok(())
}

/// Most points a tabulated flux may have (its table is read once at setup).
const MAX_FLUX_POINTS: usize = 10_000;

/// A tabulated flux: 2 to [`MAX_FLUX_POINTS`] points, `rt` strictly
/// increasing in `[0, 1]`, every relative flux positive and finite.
fn flux_profile(c: &Checker, flux: &[(f64, f64)]) -> Checked {
    const FIELD: &str = "droplet.evaporation";
    if !(2..=MAX_FLUX_POINTS).contains(&flux.len()) {
        return c.fail(
            FIELD,
            format!(
                "has a flux table of {} points; Profile(flux: [(rt, relative_flux), ...]) needs 2 to {MAX_FLUX_POINTS}",
                flux.len()
            ),
        );
    }
    let mut previous_rt = f64::NEG_INFINITY;
    for (k, &(rt, relative)) in flux.iter().enumerate() {
        let point = format!(
            "flux point {} (rt {}, relative_flux {})",
            k + 1,
            show_number(rt),
            show_number(relative)
        );
        if !(0.0..=1.0).contains(&rt) {
            return c.fail(FIELD, format!("{point}: rt must lie in [0, 1] (r / R)"));
        }
        if rt <= previous_rt {
            return c.fail(
                FIELD,
                format!(
                    "{point}: rt must be strictly increasing, above the previous point's {}",
                    show_number(previous_rt)
                ),
            );
        }
        if !(relative.is_finite() && relative > 0.0) {
            return c.fail(
                FIELD,
                format!("{point}: relative_flux must be positive and finite (a shape: masked regions get a small positive value)"),
            );
        }
        previous_rt = rt;
    }
    Ok(())
}

fn particles(c: &Checker, p: &ParticleSpec) -> Checked {
    if p.species.is_some() {
        return species(c, p);
    }
    if p.count == 0 && p.radius_um == 0.0 {
        return c.fail(
            "particles",
            "has neither `count` and `radius_um` (one size) nor `species` (several): \
             (count: 9000, radius_um: 0.35) or (species: [(name: \"small\", count: 6000, radius_um: 0.25), ...])"
                .into(),
        );
    }
    if p.count == 0 {
        return c.fail(
            "particles.count",
            "is 0; a scene needs at least 1 particle".into(),
        );
    }
    c.count_in(
        "particles.count",
        p.count as u64,
        (1, MAX_PARTICLES),
        "particles",
    )?;
    c.positive("particles.radius_um", p.radius_um, "um")?;
    c.in_range(
        "particles.radius_um",
        p.radius_um,
        |v| (1e-4..=1e4).contains(&v),
        "in [1e-4, 1e4] um (colloids: paper 0.35)",
    )
}

/// The largest ratio of two species' radii: the overlap scan reads a block
/// of `(2 ceil(2 sqrt(2) ratio) + 1)^2` cells (MODEL.md "Particle sizes").
pub const MAX_SIZE_RATIO: f64 = 10.0;

/// The species list: 1 to 8 species, each named (distinct names of letters,
/// digits, `-`, `_`), counted and sized, no single-size fields beside it.
fn species(c: &Checker, p: &ParticleSpec) -> Checked {
    const FIELD: &str = "particles.species";
    if p.count != 0 || p.radius_um != 0.0 {
        return c.fail(
            "particles",
            "has both `species` and the single-size `count`/`radius_um`; give one form: \
             the species list with each species' count and radius_um"
                .into(),
        );
    }
    let list = p.species_list();
    c.count_in(
        FIELD,
        list.len() as u64,
        (1, crate::model::species::MAX_SPECIES as u64),
        "species",
    )?;
    for (k, s) in list.iter().enumerate() {
        one_species(c, k, s, &list[..k])?;
    }
    let (small, large) = (p.smallest_radius_um(), p.largest_radius_um());
    if large > MAX_SIZE_RATIO * small {
        return c.fail(
            FIELD,
            format!(
                "radii from {} to {} um differ by more than {MAX_SIZE_RATIO} times; \
                 the cell list's scans grow as the square of the ratio: keep it at most {MAX_SIZE_RATIO}",
                show_number(small),
                show_number(large)
            ),
        );
    }
    let total: u64 = list.iter().map(|s| s.count as u64).sum();
    c.count_in(FIELD, total, (1, MAX_PARTICLES), "particles in all")
}

/// Species `k` (0-based) of the list, after the `earlier` ones: its name
/// (unique, not one the outputs use), count, radius and diffusivity.
fn one_species(c: &Checker, k: usize, s: &SpeciesSpec, earlier: &[SpeciesSpec]) -> Checked {
    const FIELD: &str = "particles.species";
    let at = format!("species {} (\"{}\")", k + 1, sanitize(&s.name, 40));
    let valid_name = !s.name.is_empty()
        && s.name.len() <= 40
        && s.name
            .chars()
            .all(|ch| ch.is_ascii_alphanumeric() || "-_".contains(ch));
    if !valid_name {
        return c.fail(
            FIELD,
            format!("{at}: name must be 1 to 40 letters, digits, - or _ (it names output columns)"),
        );
    }
    if earlier.iter().any(|o| o.name == s.name) {
        return c.fail(
            FIELD,
            format!("{at}: the name is used twice; names must differ"),
        );
    }
    if s.name == "all" || s.name == "particles" {
        return c.fail(
            FIELD,
            format!(
                "{at}: the name is taken by the outputs (profile.csv's `all` rows are every particle's; `particles` is one size's): choose another"
            ),
        );
    }
    if s.count == 0 {
        return c.fail(
            FIELD,
            format!("{at}: count is 0; each species needs at least 1 particle"),
        );
    }
    if !(s.radius_um.is_finite() && (1e-4..=1e4).contains(&s.radius_um)) {
        return c.fail(
            FIELD,
            format!(
                "{at}: radius_um is {}; must be a positive number of um in [1e-4, 1e4] (paper: 0.35)",
                show_number(s.radius_um)
            ),
        );
    }
    if let Some(d) = s.diffusivity_um2_per_s
        && !(d.is_finite() && d > 0.0)
    {
        return c.fail(
            FIELD,
            format!(
                "{at}: diffusivity_um2_per_s is {}; must be a positive, finite number of um^2/s \
                 (or left out: Stokes-Einstein from diffusion.diffusivity_um2_per_s)",
                show_number(d)
            ),
        );
    }
    Ok(())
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
        if kinds.len() > 1 && !(step.is_finite() && *step <= scene.droplet.contact_radius_um) {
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
        (1, 100_000),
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
        (100, 1_000_000),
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

/// `R_f(0)` must be real and at least `2 r_p`: otherwise the droplet is too
/// thin for its particles (MODEL.md "The fixing radius"). A droplet smaller
/// than one particle is the droplet's fault; otherwise the particles are
/// named, with the other ways out.
fn fixing_radius(c: &Checker, scene: &Scene) -> Checked {
    // The largest particles are held farthest in: theirs is the binding R_f(0).
    let (d, rp) = (&scene.droplet, scene.particles.largest_radius_um());
    let theta0 = d.contact_angle_deg.to_radians();
    let value = physics::initial_fixing_radius(d.contact_radius_um, rp, theta0);
    if value.is_some_and(|rf0| rf0 >= 2.0 * rp) {
        return Ok(());
    }
    // Rounded up, so that the radius shown is itself accepted.
    let smallest_radius =
        (physics::contact_radius_for_fixing_radius(2.0 * rp, rp, theta0) * 1e4).ceil() / 1e4;
    if d.contact_radius_um < 2.0 * rp {
        return c.fail(
            "droplet.contact_radius_um",
            format!(
                "is {} um, smaller than one particle (2 r_p = {} um); with these particles and \
                 contact_angle_deg it must be at least {:.4} um (where R_f(0) reaches 2 r_p), and at most 1e6 um",
                Num(d.contact_radius_um),
                Num(2.0 * rp),
                Num(smallest_radius)
            ),
        );
    }
    let field = if scene.particles.species.is_none() {
        "particles.radius_um"
    } else {
        "particles.species"
    };
    let shown = value
        .map(|v| format!("{} um", show_number((v * 1e4).round() / 1e4)))
        .unwrap_or_else(|| "not real".into());
    c.fail(
        field,
        format!(
            "the droplet is too thin for its particles: R_f(0) = sqrt(R^2 - 4 r_p R / theta0) is {shown}, \
             below 2 r_p = {} um; use smaller particles (r_p < R theta0 / 4 = {:.4} um roughly), \
             a larger droplet.contact_angle_deg or a droplet.contact_radius_um of at least {:.4} um",
            Num(2.0 * rp),
            Num(d.contact_radius_um * theta0 / 4.0),
            Num(smallest_radius)
        ),
    )
}

/// A stick-jump line's first jump must move it by at least a particle's
/// diameter: a shorter one (a receding angle just below the initial one)
/// would pin the line at thousands of radii no deposit can tell apart
/// (MODEL.md "The moving contact line"; later jumps shorter than that end
/// the jumping).
fn stick_jump_spacing(c: &Checker, scene: &Scene) -> Checked {
    let d = &scene.droplet;
    let ContactLine::StickJump { receding_angle_deg } = d.contact_line else {
        return Ok(());
    };
    let diameter = 2.0 * scene.particles.largest_radius_um();
    let (r0, theta0) = (d.contact_radius_um, d.contact_angle_deg);
    let first_jump = r0 * (1.0 - (receding_angle_deg / theta0).cbrt());
    if first_jump >= diameter {
        return Ok(());
    }
    // R0 (1 - (theta_r / theta0)^(1/3)) >= d_p.
    // Rounded down, so that the angle shown is itself accepted.
    let largest_angle = (theta0 * (1.0 - diameter / r0).max(0.0).powi(3) * 1e4).floor() / 1e4;
    c.fail(
        "droplet.contact_line.receding_angle_deg",
        format!(
            "is {} degrees: the line's first jump, R0 (1 - (theta_r / theta0)^(1/3)) = {:.4} um, is shorter than \
             a particle's diameter ({} um), and the pinned radii could not be told apart; \
             give a receding angle of at most {:.4} degrees (or ConstantAngle, StickSlide)",
            Num(receding_angle_deg),
            Num(first_jump),
            Num(diameter),
            Num(largest_angle)
        ),
    )
}
