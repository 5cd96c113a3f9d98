//! The laws of the lab forms, each turning one form into the number it
//! gives: a drop's radius from its volume, water's properties from its
//! temperature (`FromTemperature`), the diffusivity by `StokesEinstein`, a
//! count from a concentration, the drying time `FromMaterials` and the time
//! step `Auto`, each refusing by field what its law cannot take.

use super::{Concentration, FromTemperature, Origin, Resolved, StepLimit, UL_PER_M3, WrittenForms};
use crate::model::lab::{self, Air};
use crate::model::physics;
use crate::scene::constraints::{MAX_DRYING_TIME_S, MAX_PARTICLES};
use crate::scene::derived::RSA_JAMMING_FRACTION;
use crate::scene::schema::{ContactLine, Evaporation, Scene};
use crate::scene::step_limits::time_step_limits;
use crate::scene::text::{Num, show_number};

/// The contact angle a law of the drop's cap needs, rad: checked here,
/// since the radius and the drying time are computed before the validator
/// would name it.
fn contact_angle_rad(scene: &Scene, at: &Origin) -> Resolved<f64> {
    let theta = scene.droplet.contact_angle_deg;
    if theta > 0.0 && theta < 90.0 {
        return Ok(theta.to_radians());
    }
    at.fail(
        "droplet.contact_angle_deg",
        format!(
            "is {}; must lie strictly between 0 and 90 degrees (thin-cap model)",
            show_number(theta)
        ),
    )
}

/// `droplet.volume_ul`: `R` of the spherical cap of that volume and angle.
pub(super) fn radius_from_volume(
    scene: &mut Scene,
    written: &WrittenForms,
    at: &Origin,
) -> Resolved<Option<f64>> {
    let radius_given = written.droplet.contact_radius_um.is_some();
    let volume = scene.droplet.volume_ul.take();
    let Some(volume) = volume else {
        if radius_given {
            return Ok(None);
        }
        return at.fail(
            "droplet",
            "missing required field `contact_radius_um`: give the drop by droplet.contact_radius_um \
             (um) or by droplet.volume_ul (uL, with contact_angle_deg)"
                .into(),
        );
    };
    if radius_given {
        return at.fail(
            "droplet.volume_ul",
            "gives the drop, and droplet.contact_radius_um gives it too: keep one of the two"
                .into(),
        );
    }
    if !(volume.is_finite() && volume > 0.0 && volume <= 1e6) {
        return at.fail(
            "droplet.volume_ul",
            format!(
                "is {}; must be a positive, finite volume in uL, at most 1e6 (a litre)",
                show_number(volume)
            ),
        );
    }
    let theta = contact_angle_rad(scene, at)?;
    scene.droplet.contact_radius_um =
        lab::contact_radius_for_volume_m(volume / UL_PER_M3, theta) * 1e6;
    Ok(Some(volume))
}

/// `FromTemperature` in the materials: water's saturated vapour density
/// (Buck), vapour diffusivity in air at one atmosphere (Marrero & Mason)
/// and viscosity (Vogel) at `materials.temperature_k`, which must lie where
/// the laws hold (liquid water, 0 to 100 C).
pub(super) fn water_from_temperature(
    scene: &mut Scene,
    water: FromTemperature,
    at: &Origin,
) -> Resolved<FromTemperature> {
    if !water.any() {
        return Ok(water);
    }
    let m = &mut scene.materials;
    let t = m.temperature_k;
    let (low, high) = lab::WATER_TEMPERATURES_K;
    if !(low..=high).contains(&t) {
        return at.fail(
            "materials.temperature_k",
            format!(
                "is {} K; FromTemperature knows liquid water at one atmosphere, from {} to {} K (0 to 100 C)",
                show_number(t),
                Num(low),
                Num(high)
            ),
        );
    }
    if water.vapour_density {
        m.saturated_vapour_density_kg_m3 = lab::water_saturated_vapour_density_kg_m3(t);
    }
    if water.vapour_diffusivity {
        m.vapour_diffusivity_m2_s =
            lab::water_vapour_diffusivity_m2_s(t, lab::STANDARD_ATMOSPHERE_PA);
    }
    if water.viscosity {
        m.viscosity_pa_s = lab::water_viscosity_pa_s(t);
    }
    Ok(water)
}

/// `diffusivity_um2_per_s: StokesEinstein`: `k_B T / (6 pi eta r_p)` for
/// the reference radius (the first species'; the others follow it as `D
/// r_1 / r_i` unless they give their own).
pub(super) fn stokes_einstein(scene: &mut Scene, at: &Origin) -> Resolved<()> {
    const LAW: &str = "diffusion.diffusivity_um2_per_s: StokesEinstein";
    let m = scene.materials;
    at.material("temperature_k", m.temperature_k, "K", LAW)?;
    at.material("viscosity_pa_s", m.viscosity_pa_s, "Pa s", LAW)?;
    let rp = scene.particles.radius_um();
    if let Some(d) = scene.diffusion.as_mut() {
        d.diffusivity_um2_per_s =
            lab::stokes_einstein_um2_per_s(m.temperature_k, m.viscosity_pa_s, rp);
    }
    Ok(())
}

/// `particles.volume_fraction` or `mass_fraction`: `count = round(phi V /
/// v_p)`, refused with the numbers when placement cannot hold it.
pub(super) fn count_from_concentration(
    scene: &mut Scene,
    volume_ul: Option<f64>,
    at: &Origin,
) -> Resolved<Option<Concentration>> {
    let p = &mut scene.particles;
    let (field, concentration) = match (p.volume_fraction.take(), p.mass_fraction.take()) {
        (None, None) => return Ok(None),
        (Some(_), Some(_)) => {
            return at.fail(
                "particles.mass_fraction",
                "and particles.volume_fraction both give the concentration: keep one".into(),
            );
        }
        (Some(phi), None) => (
            "particles.volume_fraction",
            Concentration::VolumeFraction(phi),
        ),
        (None, Some(w)) => ("particles.mass_fraction", Concentration::MassFraction(w)),
    };
    if p.species.is_some() || p.count != 0 {
        let other = if p.species.is_some() {
            "particles.species"
        } else {
            "particles.count"
        };
        return at.fail(
            field,
            format!("sets the particle count, and {other} sets it too: keep one of the two"),
        );
    }
    let fraction = match concentration {
        Concentration::VolumeFraction(x) | Concentration::MassFraction(x) => x,
    };
    if !(fraction > 0.0 && fraction < 1.0) {
        return at.fail(
            field,
            format!(
                "is {}; must lie strictly between 0 and 1",
                show_number(fraction)
            ),
        );
    }
    let phi = volume_fraction(scene, concentration, at)?;
    let count = count_for(scene, phi, volume_ul, field, fraction, at)?;
    scene.particles.count = count;
    Ok(Some(concentration))
}

/// The volume fraction of a concentration.
fn volume_fraction(scene: &Scene, concentration: Concentration, at: &Origin) -> Resolved<f64> {
    match concentration {
        Concentration::VolumeFraction(phi) => Ok(phi),
        Concentration::MassFraction(w) => {
            let m = &scene.materials;
            const LAW: &str = "particles.mass_fraction";
            at.material(
                "particle_density_kg_m3",
                m.particle_density_kg_m3,
                "kg/m^3",
                LAW,
            )?;
            at.material(
                "liquid_density_kg_m3",
                m.liquid_density_kg_m3,
                "kg/m^3",
                LAW,
            )?;
            Ok(lab::volume_fraction_from_mass_fraction(
                w,
                m.particle_density_kg_m3,
                m.liquid_density_kg_m3,
            ))
        }
    }
}

/// `round(phi V / v_p)`, at least 1 and within what placement holds.
fn count_for(
    scene: &Scene,
    phi: f64,
    volume_ul: Option<f64>,
    field: &str,
    given: f64,
    at: &Origin,
) -> Resolved<u32> {
    let theta = contact_angle_rad(scene, at)?;
    let radius = scene.droplet.contact_radius_um;
    let rp = scene.particles.radius_um;
    if !(rp.is_finite() && rp > 0.0 && radius.is_finite() && radius > 0.0) {
        // The validator names the radius that is wrong.
        return Ok(1);
    }
    let volume_m3 = volume_ul.map_or(lab::cap_volume_m3(radius * 1e-6, theta), |v| v / UL_PER_M3);
    let exact = lab::particle_count(phi, volume_m3, rp);
    let count = exact.round();
    let numbers = format!(
        "N = phi V / v_p = {} particles (phi = {}, V = {} uL, v_p of r_p = {} um)",
        Num(exact),
        Num(phi),
        Num(volume_m3 * UL_PER_M3),
        Num(rp)
    );
    if count < 1.0 {
        return at.fail(
            field,
            format!("is {}: {numbers}; at least 1 is needed", show_number(given)),
        );
    }
    let fixing = physics::initial_fixing_radius(radius, rp, theta).unwrap_or(0.0);
    let capacity = (RSA_JAMMING_FRACTION * fixing * fixing / (rp * rp)).floor();
    if count > capacity || count > MAX_PARTICLES as f64 {
        return at.fail(
            field,
            format!(
                "is {}: {numbers}, but random sequential addition places at most about {} discs \
                 in r <= R_f(0) = {} um (area fraction 0.547): lower it to {} or less, or enlarge the drop",
                show_number(given),
                Num(capacity.min(MAX_PARTICLES as f64)),
                Num(fixing),
                Num(given * capacity.min(MAX_PARTICLES as f64) / count)
            ),
        );
    }
    Ok(count as u32)
}

/// The air of the scene's materials.
pub fn air_of(scene: &Scene) -> Air {
    let m = &scene.materials;
    Air {
        vapour_diffusivity_m2_s: m.vapour_diffusivity_m2_s,
        saturated_vapour_density_kg_m3: m.saturated_vapour_density_kg_m3,
        relative_humidity: m.relative_humidity,
    }
}

/// `drying_time_s: FromMaterials`: Hu & Larson's rate over the pinned cap
/// (or the constant-angle one), in the scene's materials.
pub(super) fn drying_time_from_materials(scene: &mut Scene, at: &Origin) -> Resolved<()> {
    const LAW: &str = "droplet.drying_time_s: FromMaterials";
    let m = scene.materials;
    at.material(
        "liquid_density_kg_m3",
        m.liquid_density_kg_m3,
        "kg/m^3",
        LAW,
    )?;
    at.material(
        "vapour_diffusivity_m2_s",
        m.vapour_diffusivity_m2_s,
        "m^2/s",
        LAW,
    )?;
    let cv = m.saturated_vapour_density_kg_m3;
    at.material("saturated_vapour_density_kg_m3", cv, "kg/m^3", LAW)?;
    if !(0.0..1.0).contains(&m.relative_humidity) {
        return at.fail(
            "materials.relative_humidity",
            format!(
                "is {}; {LAW} needs a humidity in [0, 1) (at 1 the drop never dries)",
                show_number(m.relative_humidity)
            ),
        );
    }
    let theta = contact_angle_rad(scene, at)?;
    let radius_m = scene.droplet.contact_radius_um * 1e-6;
    let (rho, air) = (m.liquid_density_kg_m3, air_of(scene));
    let t = match scene.droplet.contact_line {
        ContactLine::Pinned => lab::pinned_drying_time_s(radius_m, theta, rho, &air),
        ContactLine::ConstantAngle => lab::constant_angle_drying_time_s(radius_m, theta, rho, &air),
        ContactLine::StickSlide { .. } | ContactLine::StickJump { .. } => {
            return at.fail(
                "droplet.drying_time_s",
                format!(
                    "is FromMaterials, which knows the Pinned and ConstantAngle lines; the {} line \
                     needs its drying time as a number of seconds",
                    scene.droplet.contact_line.label()
                ),
            );
        }
    };
    if !(t.is_finite() && t > 0.0 && t <= MAX_DRYING_TIME_S) {
        return at.fail(
            "droplet.drying_time_s",
            format!(
                "is FromMaterials, which gives {} s for these materials; must be positive and at most 1e9 s",
                show_number(t)
            ),
        );
    }
    scene.droplet.drying_time_s = t;
    Ok(())
}

/// The exact exponent follows the pinned drop's angle; a moving line's flow
/// is Deegan's or the uniform one.
pub(super) fn exact_exponent_needs_a_pinned_line(scene: &Scene, at: &Origin) -> Resolved<()> {
    let d = &scene.droplet;
    if d.evaporation == Evaporation::DeeganExact && !d.contact_line.is_pinned() {
        return at.fail(
            "droplet.contact_line",
            format!(
                "is {} with the DeeganExact flux, whose exponent follows the pinned drop's angle; \
                 use Deegan or Uniform with a moving line, or a Pinned line",
                d.contact_line.label()
            ),
        );
    }
    Ok(())
}

/// `time_step_s: Auto`: the largest step under the limits that divides
/// `t_max` into whole ticks, `t_max / ceil(t_max / limit)`.
pub(super) fn automatic_time_step(scene: &mut Scene, at: &Origin) -> Resolved<StepLimit> {
    let d = &scene.droplet;
    if !d.contact_line.is_pinned() || matches!(d.evaporation, Evaporation::Profile { .. }) {
        return at.fail(
            "time_step_s",
            "is Auto, which knows the pinned drop under Deegan's or the uniform flux; give a \
             number of seconds for this scene"
                .into(),
        );
    }
    let t_max = d.drying_time_s;
    let ready = [t_max, d.contact_radius_um, scene.particles.radius_um()]
        .iter()
        .all(|v| v.is_finite() && *v > 0.0);
    if !ready {
        // The validator names the field that is wrong before the step.
        scene.time_step_s = t_max;
        return Ok(StepLimit::Advection);
    }
    let Some((limit, set_by)) = time_step_limits(scene).smallest() else {
        return at.fail(
            "time_step_s",
            "is Auto, but neither diffusion nor advection runs, so nothing limits the step; \
             give a number of seconds"
                .into(),
        );
    };
    scene.time_step_s = t_max / (t_max / limit).ceil().max(1.0);
    Ok(set_by)
}
