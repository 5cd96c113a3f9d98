//! Quantities derived from a validated scene that the setup, `deposit check`
//! and the statistics share: the droplet resource, the tick count, the
//! diffusion steps, how many particles fit, the moving line's law, the cell
//! grid, the domains' halo and layout, the species table and the vertical.
//! They are derived once, when a scene is validated, and kept by its
//! [`ValidScene`](super::ValidScene): nothing outside `scene` derives them.

use super::schema::{Scene, VerticalSpec};
use crate::engine::domains::Domains;
use crate::engine::grid::GridGeometry;
use crate::engine::parallel::Reach;
use crate::model::contact_line::LineLaw;
use crate::model::lubrication::{
    MarangoniStress, ThermalMarangoni, Vertical, settling_velocity_um_per_s,
};
use crate::model::physics;
use crate::model::resources::Droplet;
use crate::model::species::SpeciesTable;
use crate::model::surface_speed::DropFlow;

/// Random sequential addition in a bounded region jams at an area fraction of
/// about 0.547 (Feder 1980); no scene asking for more can be placed.
pub const RSA_JAMMING_FRACTION: f64 = 0.547;

/// Quantities derived from a scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Derived {
    /// The droplet resource.
    pub droplet: Droplet,
    /// Number of ticks `round(t_max / dt)`.
    pub total_ticks: u64,
    /// Diffusion step length, um (0 when diffusion is off).
    pub diffusion_step_um: f64,
    /// Radius of the disc holding the initial centres, `R_f(0) - r_p`, um.
    pub placement_radius_um: f64,
    /// Estimated RSA capacity of that disc.
    pub rsa_capacity: u64,
    /// Each kind of particle's diffusion step, um, in the scene's order (0
    /// when diffusion is off).
    pub diffusion_steps_um: Vec<f64>,
    /// The moving line's `R(t)` and `theta(t)`: `None` for the paper's
    /// pinned line (MODEL.md "The moving contact line").
    pub line: Option<LineLaw>,
    /// The species table of a scene of several species (`None` for one).
    pub species: Option<SpeciesTable>,
    /// The cell grid: cells from the smallest radius, covering every centre.
    pub grid: GridGeometry,
    /// How far a diffusion or advection update may reach from its particle
    /// whatever the tick, um: the domains are sized for it.
    pub halo_um: f64,
    /// How far a capillary jump's update reaches, um (`None` without the
    /// capillary attraction): the blocks it colours are the units the
    /// domains are shared out over MPI ranks in.
    pub capillary_halo_um: Option<f64>,
    /// Domains per side of the grid (the layout, from
    /// `numerics.domain_side_um` or the default), a function of the scene
    /// alone; in `f64`, for grids too large to build.
    pub domains_per_side: f64,
    /// The vertical's resource (`None` for the flat model).
    pub vertical: Option<Vertical>,
}

/// The estimated RSA capacity of a drop of several species, in particles of
/// its composition: the jamming fraction of the smallest species' disc
/// `r <= R_f,i(0)` (the largest species' one), over the mean disc area.
fn mixed_capacity(scene: &Scene, theta0: f64) -> u64 {
    let kinds = scene.particles.kinds();
    let disc = kinds
        .iter()
        .filter_map(|k| {
            physics::initial_fixing_radius(scene.droplet.contact_radius_um, k.radius_um, theta0)
        })
        .fold(f64::INFINITY, f64::min);
    let total: f64 = kinds.iter().map(|k| k.count as f64).sum();
    let mean_square: f64 = kinds
        .iter()
        .map(|k| k.count as f64 * k.radius_um * k.radius_um)
        .sum::<f64>()
        / total.max(1.0);
    (RSA_JAMMING_FRACTION * disc * disc / mean_square).floor() as u64
}

/// Each kind of particle's diffusion step, um, in the scene's order (0 when
/// diffusion is off): `sqrt(m D_i dt)` with each species' own diffusivity,
/// or by Stokes-Einstein from the scene's, `D_i = D r_1 / r_i`.
pub(super) fn diffusion_steps_um(scene: &Scene) -> Vec<f64> {
    let kinds = scene.particles.kinds();
    let r1 = kinds.first().map_or(1.0, |k| k.radius_um);
    kinds
        .iter()
        .map(|k| match (&scene.diffusion, scene.effects.diffusion) {
            (Some(d), true) => {
                let diffusivity = k
                    .diffusivity_um2_per_s
                    .unwrap_or(d.diffusivity_um2_per_s * r1 / k.radius_um);
                (d.step.msd_factor() * diffusivity * scene.time_step_s).sqrt()
            }
            _ => 0.0,
        })
        .collect()
}

/// Derives the resources' numbers from a validated scene (once, when its
/// [`ValidScene`](super::ValidScene) is made).
pub(super) fn derive(scene: &Scene) -> Derived {
    let droplet = droplet_of(scene).expect("validated scenes have a real R_f(0)");
    let theta0 = droplet.initial_contact_angle_rad;
    let rp = droplet.particle_radius_um;
    let placement = droplet.initial_fixing_radius_um - rp;
    // Discs may reach r_p beyond the centres' disc; count that area too.
    let capacity = if scene.particles.several() {
        mixed_capacity(scene, theta0)
    } else {
        (RSA_JAMMING_FRACTION * (placement + rp).powi(2) / (rp * rp)).floor() as u64
    };
    let diffusion_steps_um = diffusion_steps_um(scene);
    let diffusion_step_um = match (&scene.diffusion, scene.effects.diffusion) {
        (Some(d), true) => {
            // One kind steps by its own diffusivity when its species entry
            // gives one (there is no species table to carry it); without
            // one, by the scene's `D` itself, not `D r_1 / r_1`, which can
            // differ in its last bit.
            let own = match scene.particles.several() {
                false => scene.particles.kinds()[0].diffusivity_um2_per_s,
                true => None,
            };
            let diffusivity = own.unwrap_or(d.diffusivity_um2_per_s);
            (d.step.msd_factor() * diffusivity * scene.time_step_s).sqrt()
        }
        _ => 0.0,
    };
    let species = species_table(scene, &droplet, &diffusion_steps_um);
    let grid = grid_geometry(scene, &droplet);
    let halo_um = static_halo_um(diffusion_step_um, species.as_ref(), &grid);
    Derived {
        droplet,
        total_ticks: (scene.droplet.drying_time_s / scene.time_step_s)
            .round()
            .max(1.0) as u64,
        diffusion_step_um,
        placement_radius_um: placement,
        rsa_capacity: capacity,
        diffusion_steps_um,
        line: line_law(scene),
        species,
        grid,
        halo_um,
        capillary_halo_um: capillary_halo_um(scene, &grid),
        domains_per_side: Domains::per_side_for(
            grid.cells_per_side() as f64,
            grid.side_um(),
            halo_um,
            scene.numerics.domain_side_um,
        ),
        vertical: scene.vertical.map(|v| vertical_of(scene, &droplet, v)),
    }
}

/// The droplet resource of a scene, `None` when its drop is too thin for
/// its particles (no real `R_f(0)`; the validator says so).
pub(super) fn droplet_of(scene: &Scene) -> Option<Droplet> {
    let theta0 = scene.droplet.contact_angle_deg.to_radians();
    let rp = scene.particles.radius_um();
    let rf0 = physics::initial_fixing_radius(scene.droplet.contact_radius_um, rp, theta0)?;
    Some(Droplet {
        contact_radius_um: scene.droplet.contact_radius_um,
        initial_contact_angle_rad: theta0,
        drying_time_s: scene.droplet.drying_time_s,
        particle_radius_um: rp,
        initial_fixing_radius_um: rf0,
    })
}

/// The resolved flow's pieces of a scene (MODEL.md "The vertical"): its
/// drop, its moving line, its flux's flow and its Marangoni stress (none
/// without a `vertical` section, or without a real `R_f(0)`). Read from the
/// scene's numbers alone, so the automatic time step can use it before
/// the scene is validated, and `deposit check` and the side view after.
pub fn drop_flow(scene: &Scene) -> Option<DropFlow> {
    let v = scene.vertical?;
    let droplet = droplet_of(scene)?;
    Some(DropFlow {
        droplet,
        line: line_law(scene),
        flow: scene
            .droplet
            .evaporation
            .flow(droplet.initial_contact_angle_rad),
        stress_over_viscosity_radius: marangoni_stress(scene, &droplet, v),
    })
}

impl Derived {
    /// The side, in domains, of the square units the domains are shared
    /// out over MPI ranks in: the blocks a capillary sweep colours when its
    /// reach passes the allowance (so that no block spans two ranks), else
    /// 1. `domains` is this scene's layout.
    pub fn ownership_unit(&self, domains: &Domains) -> usize {
        self.capillary_halo_um
            .and_then(|halo| domains.block_for(halo))
            .unwrap_or(1)
    }
}

/// One diffusion step (the longest species') plus the overlap scan's
/// block, um (advection's reach depends on the tick and is checked at each
/// sweep; the capillary sweep, which reaches farther, runs class by class
/// of a coarser colouring).
fn static_halo_um(step_um: f64, species: Option<&SpeciesTable>, grid: &GridGeometry) -> f64 {
    let longest_um = species.map_or(step_um, |t| {
        t.diffusion_step_um.iter().copied().fold(0.0, f64::max)
    });
    Reach::Steps { longest_um }.halo_um(grid)
}

/// The capillary jumps' halo, um, when the attraction is on.
fn capillary_halo_um(scene: &Scene, grid: &GridGeometry) -> Option<f64> {
    match &scene.capillary {
        Some(c) if scene.effects.capillary_attraction => Some(
            Reach::Jumps {
                reach_um: c.reach_um,
            }
            .halo_um(grid),
        ),
        _ => None,
    }
}

/// The cell grid's geometry for a scene: cells from the smallest radius,
/// covering every centre (each stays within `R_f,i(0) + r_i` of the axis,
/// MODEL.md) with a margin of the largest radius.
fn grid_geometry(scene: &Scene, d: &Droplet) -> GridGeometry {
    if !scene.particles.several() {
        return GridGeometry::new(
            d.initial_fixing_radius_um + 2.0 * d.particle_radius_um,
            d.particle_radius_um,
        );
    }
    let radii = scene.particles.radii_um();
    let reach = radii
        .iter()
        .map(|&r| initial_fixing_radius_of(d, r) + r)
        .fold(0.0, f64::max);
    GridGeometry::with_sizes(reach + scene.particles.largest_radius_um(), &radii)
}

/// `R_f,i(0)` of discs of radius `radius_um` in the droplet `d`, um (real
/// for every species of a validated scene).
pub fn initial_fixing_radius_of(d: &Droplet, radius_um: f64) -> f64 {
    physics::initial_fixing_radius(d.contact_radius_um, radius_um, d.initial_contact_angle_rad)
        .expect("validated: every species has a real R_f(0)")
}

/// The species table of a scene of several species (MODEL.md "Particle
/// sizes"): diffusion steps from each species' own diffusivity, or by
/// Stokes-Einstein from the scene's, `D_i = D r_1 / r_i`; `None` for one.
fn species_table(scene: &Scene, d: &Droplet, steps_um: &[f64]) -> Option<SpeciesTable> {
    if !scene.particles.several() {
        return None;
    }
    let kinds = scene.particles.kinds();
    Some(SpeciesTable {
        names: kinds.iter().map(|k| k.name.clone()).collect(),
        radius_um: kinds.iter().map(|k| k.radius_um).collect(),
        diffusion_step_um: steps_um.to_vec(),
        fixing_radius_um: kinds
            .iter()
            .map(|k| {
                physics::fixing_radius(
                    d.contact_radius_um,
                    k.radius_um,
                    d.initial_contact_angle_rad,
                )
                .radius_um
            })
            .collect(),
    })
}

/// The vertical's resource of a scene (MODEL.md "The vertical").
fn vertical_of(scene: &Scene, d: &Droplet, v: VerticalSpec) -> Vertical {
    let m = scene.materials;
    Vertical {
        stress_over_viscosity_radius: marangoni_stress(scene, d, v),
        settling_um_per_s: if v.sedimentation {
            settling_velocity_um_per_s(
                d.particle_radius_um,
                m.particle_density_kg_m3,
                m.liquid_density_kg_m3,
                m.viscosity_pa_s,
            )
        } else {
            0.0
        },
        surface_capture: v.surface_capture,
        passing_over: v.passing_over,
    }
}

/// The Marangoni stress `tau / (mu r)` of a vertical section, thermal or
/// of a given number (`Uniform(0.0)` at `Ma = 0`).
fn marangoni_stress(scene: &Scene, d: &Droplet, v: VerticalSpec) -> MarangoniStress {
    match thermal_marangoni(scene, v) {
        Some(thermal) => thermal.stress(
            scene.droplet.evaporation.is_deegan(),
            d.initial_contact_angle_rad,
            d.drying_time_s,
        ),
        None => Vertical::stress_of(
            v.marangoni_number,
            d.initial_contact_angle_rad,
            d.drying_time_s,
            d.contact_radius_um,
        ),
    }
}

/// The thermal Marangoni constants of a vertical section asking for them
/// (MODEL.md "Thermal Marangoni"), with the scene's liquid.
pub fn thermal_marangoni(scene: &Scene, v: VerticalSpec) -> Option<ThermalMarangoni> {
    use super::schema::MarangoniSource;
    let MarangoniSource::Thermal {
        strength,
        surface_tension_slope_n_per_m_k,
        latent_heat_j_per_kg,
        liquid_conductivity_w_per_m_k,
    } = v.marangoni?;
    Some(ThermalMarangoni {
        strength,
        surface_tension_slope_n_per_m_k,
        latent_heat_j_per_kg,
        liquid_conductivity_w_per_m_k,
        liquid_density_kg_m3: scene.materials.liquid_density_kg_m3,
        viscosity_pa_s: scene.materials.viscosity_pa_s,
    })
}

/// The moving line of a scene: `None` for the paper's pinned line
/// (MODEL.md "The moving contact line"). A validated scene's moving line has
/// Deegan's or the uniform flux.
fn line_law(scene: &Scene) -> Option<LineLaw> {
    use super::schema::{ContactLine, Evaporation};
    use crate::model::contact_line::LineMode;
    let d = &scene.droplet;
    let receding = |deg: f64| deg.to_radians();
    let mode = match d.contact_line {
        ContactLine::Pinned => return None,
        ContactLine::ConstantAngle => LineMode::ConstantAngle,
        ContactLine::StickSlide { receding_angle_deg } => LineMode::StickSlide {
            receding_angle_rad: receding(receding_angle_deg),
        },
        ContactLine::StickJump { receding_angle_deg } => LineMode::StickJump {
            receding_angle_rad: receding(receding_angle_deg),
        },
    };
    let flux_exponent = match d.evaporation {
        Evaporation::Deegan => 1,
        Evaporation::Uniform => 2,
        Evaporation::Profile { .. } | Evaporation::DeeganExact => return None,
    };
    Some(LineLaw::new(
        mode,
        flux_exponent,
        (d.contact_radius_um, d.contact_angle_deg.to_radians()),
        d.drying_time_s,
        scene.particles.largest_radius_um(),
    ))
}

#[cfg(test)]
mod tests {
    use crate::scene::parse_scene;

    /// A 60 um drop of one kind of particle, listed as `particles`.
    fn scene_with(particles: &str) -> crate::scene::ValidScene {
        let text = format!(
            "Scene(name: \"d\", droplet: (contact_radius_um: 60.0, contact_angle_deg: 10.0, drying_time_s: 1.0), \
             particles: {particles}, effects: (diffusion: true, advection: true, capillary_attraction: false), \
             diffusion: (diffusivity_um2_per_s: 0.2), time_step_s: 1e-4, seed: 1)"
        );
        parse_scene(&text, "derived test").unwrap()
    }

    #[test]
    fn one_listed_species_steps_by_its_own_diffusivity() {
        // Regression: the run stepped one listed species by the scene's D
        // while `deposit check` used its own.
        let own = scene_with(
            "(species: [(name: \"a\", count: 100, radius_um: 0.35, diffusivity_um2_per_s: 0.8)])",
        );
        let d = own.derived();
        // The paper's step: sqrt(2 D dt).
        assert_eq!(d.diffusion_step_um, (2.0f64 * 0.8 * 1e-4).sqrt());
        // Without its own, the scene's, bit for bit as without a list.
        let listed = scene_with("(species: [(name: \"a\", count: 100, radius_um: 0.35)])");
        let plain = scene_with("(count: 100, radius_um: 0.35)");
        assert_eq!(
            listed.derived().diffusion_step_um,
            plain.derived().diffusion_step_um
        );
        assert_eq!(
            plain.derived().diffusion_step_um,
            (2.0f64 * 0.2 * 1e-4).sqrt()
        );
    }

    #[test]
    fn one_kind_steps_by_the_scene_s_diffusivity_to_the_last_bit() {
        // Regression: one kind stepped by `D r_1 / r_1`, which is not `D` in
        // floating point: at r_p = 0.35 um and dt = 5e-5 s the step came out
        // one bit short of sqrt(2 D dt).
        let plain = scene_with("(count: 100, radius_um: 0.35)")
            .with(|s| s.time_step_s = 5e-5)
            .unwrap();
        assert_eq!(
            plain.derived().diffusion_step_um,
            (2.0f64 * 0.2 * 5e-5).sqrt()
        );
    }
}
