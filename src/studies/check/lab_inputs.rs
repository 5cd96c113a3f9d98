//! What the lab conditions of a scene's `materials` imply for the model's
//! inputs, each with the law that gave it (MODEL.md "Lab conditions"): the
//! humidity that would give the scene's drying time, the vapour at its
//! temperature, the flux exponent its contact angle implies, Stokes-Einstein's
//! `D`, the volume fraction its particle count is, and the automatic time
//! step. (The drying time from the materials is in the regime assessment.)

use crate::model::lab::{self, Air};
use crate::scene::lab_forms::{self, Concentration, LabForms, StepLimit};
use crate::scene::text::Num;
use crate::scene::{Scene, ValidScene};

/// The air the scene's `materials` describe.
pub fn air(scene: &Scene) -> Air {
    let m = &scene.materials;
    Air {
        vapour_diffusivity_m2_s: m.vapour_diffusivity_m2_s,
        saturated_vapour_density_kg_m3: m.saturated_vapour_density_kg_m3,
        relative_humidity: m.relative_humidity,
    }
}

/// Contact radius (m) and initial angle (rad) of the scene's drop.
fn drop_geometry(scene: &Scene) -> (f64, f64) {
    (
        scene.droplet.contact_radius_um * 1e-6,
        scene.droplet.contact_angle_deg.to_radians(),
    )
}

/// One line per derived input, each naming its law.
pub fn lines(scene: &Scene) -> Vec<String> {
    let mut out = vec![humidity(scene), vapour(scene)];
    out.push(flux_exponent(scene));
    out.push(stokes_einstein(scene));
    out.push(concentration(scene));
    out.extend(time_step(scene));
    out
}

fn humidity(scene: &Scene) -> String {
    let (radius, angle) = drop_geometry(scene);
    let m = &scene.materials;
    let t_max = scene.droplet.drying_time_s;
    match lab::humidity_for_drying_time(t_max, radius, angle, m.liquid_density_kg_m3, &air(scene)) {
        Some(h) => format!(
            "humidity for t_max          H = {h:.4} dries the drop in t_max = {t_max} s (t_f ~ 1 / (1 - H)); the materials say H = {}",
            Num(m.relative_humidity),
            h = Num(h),
            t_max = Num(t_max),
        ),
        None => {
            let dry = lab::pinned_drying_time_s(
                radius,
                angle,
                m.liquid_density_kg_m3,
                &air(scene).with_humidity(0.0),
            );
            format!(
                "humidity for t_max          none: even dry air (H = 0) takes {dry:.4} s, longer than t_max = {t_max} s",
                dry = Num(dry),
                t_max = Num(t_max),
            )
        }
    }
}

fn vapour(scene: &Scene) -> String {
    let m = &scene.materials;
    let t = m.temperature_k;
    format!(
        "water vapour                c_v = {:.4e} kg/m^3 at T = {} K by Buck's p_sat and the ideal gas, D_v = {:.4e} m^2/s by Marrero & Mason's T^2.072 at 1 atm (the materials give {:.4e} and {:.4e})",
        lab::water_saturated_vapour_density_kg_m3(t),
        Num(t),
        lab::water_vapour_diffusivity_m2_s(t, lab::STANDARD_ATMOSPHERE_PA),
        m.saturated_vapour_density_kg_m3,
        m.vapour_diffusivity_m2_s
    )
}

fn flux_exponent(scene: &Scene) -> String {
    let (_, angle) = drop_geometry(scene);
    let used = match scene.droplet.evaporation.is_deegan() {
        true => "the simulation's Deegan flux keeps the paper's 1/2".to_string(),
        false => format!(
            "the scene's {} flux is used instead",
            scene
                .droplet
                .evaporation
                .flow(scene.droplet.contact_angle_deg.to_radians())
                .label()
        ),
    };
    format!(
        "flux exponent lambda        {:.4} at theta0 = {} deg by Deegan's (pi - 2 theta) / (2 pi - 2 theta) (Hu & Larson's 1/2 - theta/pi: {:.4}); {used}",
        lab::deegan_flux_exponent(angle),
        Num(scene.droplet.contact_angle_deg),
        lab::hu_larson_flux_exponent(angle),
    )
}

fn stokes_einstein(scene: &Scene) -> String {
    let m = &scene.materials;
    let rp = scene.particles.radius_um();
    let d = lab::stokes_einstein_um2_per_s(m.temperature_k, m.viscosity_pa_s, rp);
    let given = match scene.diffusion {
        Some(spec) => format!("the scene's D = {} um^2/s", Num(spec.diffusivity_um2_per_s)),
        None => "the scene has no diffusion".to_string(),
    };
    format!(
        "Stokes-Einstein D           {d:.4} um^2/s = k_B T / (6 pi eta r_p) for r_p = {rp} um; {given}",
        d = Num(d),
        rp = Num(rp),
    )
}

fn concentration(scene: &Scene) -> String {
    let (radius, angle) = drop_geometry(scene);
    let volume = lab::cap_volume_m3(radius, angle);
    let particles_m3: f64 = scene
        .particles
        .kinds()
        .iter()
        .map(|k| k.count as f64 * lab::particle_volume_m3(k.radius_um))
        .sum();
    format!(
        "particle volume fraction    phi = N v_p / V = {:.4e} (V = {:.4e} uL, the spherical cap of R and theta0)",
        particles_m3 / volume,
        volume * 1e9
    )
}

/// The automatic time step's limits and which one sets it (the pinned
/// drop's; MODEL.md "Lab conditions").
fn time_step(scene: &Scene) -> Option<String> {
    let limits = lab_forms::time_step_limits(scene);
    let (dt, set_by) = limits.smallest()?;
    let show = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{x:.3e} s"));
    let surface = match limits.marangoni {
        Some(m) => format!(
            "; surface step <= 0.5 r_p under the Marangoni stress: {}",
            show(Some(m))
        ),
        None => String::new(),
    };
    Some(format!(
        "automatic time step         {dt:.3e} s, set by {} (diffusion step <= 0.1 r_p: {}; advection step <= 0.5 r_p at R - 2 r_p until R_f clamps: {}{surface}); the scene's dt = {} s",
        limit_name(set_by),
        show(limits.diffusion),
        show(limits.advection),
        Num(scene.time_step_s)
    ))
}

/// The word `deposit check` names a limit by.
fn limit_name(limit: StepLimit) -> &'static str {
    match limit {
        StepLimit::Diffusion => "diffusion",
        StepLimit::Advection => "advection",
        StepLimit::Marangoni => "the Marangoni surface flow",
    }
}

/// The run's inputs, each with where it came from: the scene's number, or
/// the law of the lab form that gave it.
pub fn derived_lines(scene: &ValidScene, forms: &LabForms) -> Vec<String> {
    let d = &scene.droplet;
    let mut out = Vec::new();
    if let Some(volume) = forms.volume_ul {
        out.push(format!(
            "contact radius              R = {} um: the spherical cap of V = {} uL at theta0 = {} deg",
            Num(d.contact_radius_um),
            Num(volume),
            Num(d.contact_angle_deg)
        ));
    }
    out.extend(water_source(scene, forms));
    out.push(drying_time_source(scene, forms));
    out.push(exponent_source(scene));
    if let Some(spec) = scene.diffusion {
        out.push(match forms.stokes_einstein {
            true => format!(
                "diffusivity                 D = {} um^2/s = k_B T / (6 pi eta r_p) (StokesEinstein; T = {} K, eta = {} Pa s)",
                Num(spec.diffusivity_um2_per_s),
                Num(scene.materials.temperature_k),
                Num(scene.materials.viscosity_pa_s)
            ),
            false => format!("diffusivity                 D = {} um^2/s, the scene's", Num(spec.diffusivity_um2_per_s)),
        });
    }
    out.push(count_source(scene, forms));
    out.push(step_source(scene, forms));
    out.push(format!(
        "ticks                       {} = round(t_max / dt)",
        scene.derived().total_ticks
    ));
    out
}

/// The materials' water properties that `FromTemperature` gave, with their laws.
fn water_source(scene: &Scene, forms: &LabForms) -> Option<String> {
    let water = forms.from_temperature;
    let m = &scene.materials;
    let laws = [
        (
            water.vapour_density,
            format!(
                "c_v = {:.4e} kg/m^3 (Buck's p_sat M / (R T))",
                m.saturated_vapour_density_kg_m3
            ),
        ),
        (
            water.vapour_diffusivity,
            format!(
                "D_v = {:.4e} m^2/s (Marrero & Mason's T^2.072 at 1 atm)",
                m.vapour_diffusivity_m2_s
            ),
        ),
        (
            water.viscosity,
            format!(
                "eta = {:.4e} Pa s (Vogel's A 10^(B / (T - C)))",
                m.viscosity_pa_s
            ),
        ),
    ];
    let given: Vec<String> = laws
        .into_iter()
        .filter(|(set, _)| *set)
        .map(|(_, law)| law)
        .collect();
    (!given.is_empty()).then(|| {
        format!(
            "water properties            {} at T = {} K (FromTemperature)",
            given.join(", "),
            Num(m.temperature_k)
        )
    })
}

fn drying_time_source(scene: &Scene, forms: &LabForms) -> String {
    let t = Num(scene.droplet.drying_time_s);
    if !forms.drying_time_from_materials {
        return format!("drying time                 t_max = {t} s, the scene's");
    }
    let over = match scene.droplet.contact_line.is_pinned() {
        true => "the pinned cap",
        false => "the cap at its constant angle",
    };
    format!(
        "drying time                 t_max = {t} s from the materials (FromMaterials): Hu & Larson's rate -pi R D_v (1 - H) c_v (0.27 theta^2 + 1.30) over {over}, H = {}",
        Num(scene.materials.relative_humidity)
    )
}

fn exponent_source(scene: &Scene) -> String {
    let theta0 = scene.droplet.contact_angle_deg.to_radians();
    match scene.droplet.evaporation {
        crate::scene::Evaporation::DeeganExact => format!(
            "flux exponent               lambda = (pi - 2 theta) / (2 pi - 2 theta) at theta(t) = theta0 (1 - t/t_max): {:.4} at the start, 1/2 at the end (DeeganExact)",
            lab::deegan_flux_exponent(theta0)
        ),
        crate::scene::Evaporation::Deegan => {
            "flux exponent               lambda = 1/2, the paper's (Deegan)".to_string()
        }
        ref other => format!(
            "flux exponent               none: the scene's {} flux",
            other.flow(theta0).label()
        ),
    }
}

fn count_source(scene: &Scene, forms: &LabForms) -> String {
    let n = scene.particles.total_count();
    let Some(concentration) = forms.concentration else {
        return format!("particle count              N_p = {n}, the scene's");
    };
    let given = match concentration {
        Concentration::VolumeFraction(phi) => format!("volume fraction phi = {}", Num(phi)),
        Concentration::MassFraction(w) => format!(
            "mass fraction {} (particles {} kg/m^3 in liquid {} kg/m^3)",
            Num(w),
            Num(scene.materials.particle_density_kg_m3),
            Num(scene.materials.liquid_density_kg_m3)
        ),
    };
    let (radius, angle) = drop_geometry(scene);
    let area =
        n as f64 * scene.particles.radius_um.powi(2) / scene.droplet.contact_radius_um.powi(2);
    format!(
        "particle count              N_p = {n} = round(phi V / v_p) for {given}, V = {} uL; area fraction N r_p^2 / R^2 = {:.3}",
        Num(lab::cap_volume_m3(radius, angle) * 1e9),
        area
    )
}

fn step_source(scene: &Scene, forms: &LabForms) -> String {
    let dt = Num(scene.time_step_s);
    match forms.auto_time_step {
        None => format!("time step                   dt = {dt} s, the scene's"),
        Some(limit) => format!(
            "time step                   dt = {dt} s (Auto): t_max over whole ticks under the {} limit",
            match limit {
                StepLimit::Diffusion => "diffusion step's 0.1 r_p",
                StepLimit::Advection => "advection step's 0.5 r_p at R - 2 r_p",
                StepLimit::Marangoni => "surface step's 0.5 r_p (Marangoni)",
            }
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::parse_scene;

    fn paper() -> Scene {
        let text = "Scene(name: \"p\", droplet: (contact_radius_um: 60.0, contact_angle_deg: 10.0, drying_time_s: 1.0), \
             particles: (count: 9000, radius_um: 0.35), effects: (diffusion: true, advection: true, capillary_attraction: true), \
             diffusion: (diffusivity_um2_per_s: 0.2), capillary: (reach_um: 7.0), time_step_s: 1e-4, seed: 1)";
        parse_scene(text, "p").unwrap().scene().clone()
    }

    #[test]
    fn the_paper_drop_gives_its_lab_inputs() {
        let text = lines(&paper()).join("\n");
        // 20 C water (the materials defaults): H = 0.709 dries it in 1 s; Deegan's lambda at 10 deg = 8/17.
        assert!(text.contains("H = 0.7087 dries the drop"), "{text}");
        assert!(
            text.contains(&format!("{:.4} at theta0 = 10 deg", 8.0 / 17.0)),
            "{text}"
        );
        // 1.0 mPa s at 293.15 K: 0.613 um^2/s for 0.35 um.
        assert!(text.contains("Stokes-Einstein D           0.613"), "{text}");
        // Advection sets the step: 0.5 * 0.35 / 742.7 um/s = 2.36e-4 s.
        assert!(
            text.contains("automatic time step         2.356e-4 s, set by advection"),
            "{text}"
        );
    }

    #[test]
    fn a_drying_time_faster_than_dry_air_has_no_humidity() {
        let mut scene = paper();
        scene.droplet.drying_time_s = 0.1;
        let text = lines(&scene).join("\n");
        assert!(text.contains("humidity for t_max          none"), "{text}");
    }
}
