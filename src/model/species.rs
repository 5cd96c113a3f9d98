//! The species of a polydisperse drop (MODEL.md "Particle sizes"): each
//! one's radius, diffusion step and fixing radius, and the per-species bands
//! the systems test against. A world of one species has none of this: its
//! one size is the droplet's `r_p`, and [`SizeBands::of`] gives its one band.

use bevy_ecs::prelude::Resource;

use crate::model::physics;
use crate::model::resources::{Droplet, FixingRadius};

/// The radius, um, of a particle of species `kind`: the table's in a world
/// of several species, the droplet's one `r_p` otherwise.
pub fn radius_of(
    droplet: &Droplet,
    table: Option<&SpeciesTable>,
    kind: Option<&crate::model::components::Species>,
) -> f64 {
    match (table, kind) {
        (Some(table), Some(kind)) => table.radius_um[kind.0 as usize],
        _ => droplet.particle_radius_um,
    }
}

/// Most species a scene may have (their radii live in the grid's geometry,
/// which is copied into every sweep, and in fixed arrays here).
pub const MAX_SPECIES: usize = 8;

/// The species table; present only in worlds of several species, indexed
/// by the particles' [`Species`](crate::model::components::Species).
#[derive(Resource, Debug, Clone, PartialEq)]
pub struct SpeciesTable {
    /// Each species' name.
    pub names: Vec<String>,
    /// Each species' radius `r_i`, um.
    pub radius_um: Vec<f64>,
    /// Each species' diffusion step `sqrt(2 D_i dt)` (or `sqrt(4 D_i dt)`),
    /// um; 0 when diffusion is off.
    pub diffusion_step_um: Vec<f64>,
    /// Each species' `R_f,i` of the current tick, um (tick step 1).
    pub fixing_radius_um: Vec<f64>,
}

impl SpeciesTable {
    /// Sets every species' fixing radius for the contact angle `angle_rad`
    /// (`R_f,i = sqrt(R^2 - 4 r_i R / theta)`, clamped to `r_i`).
    pub fn update_fixing_radii(&mut self, contact_radius_um: f64, angle_rad: f64) {
        for (rf, &r) in self.fixing_radius_um.iter_mut().zip(&self.radius_um) {
            *rf = physics::fixing_radius(contact_radius_um, r, angle_rad).radius_um;
        }
    }

    /// Number of species.
    pub fn len(&self) -> usize {
        self.radius_um.len()
    }

    /// Whether there are none (never, in a world).
    pub fn is_empty(&self) -> bool {
        self.radius_um.is_empty()
    }
}

/// The fixing band of one species: its `R_f,i` and radius `r_i`, um.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Band {
    /// `R_f,i` of the tick, um.
    pub fixing_radius_um: f64,
    /// `r_i`, um.
    pub particle_radius_um: f64,
}

/// Every species' band of the current tick, on the stack (no allocation per
/// tick); species 0 alone for one species.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SizeBands {
    bands: [Band; MAX_SPECIES],
    count: usize,
}

impl SizeBands {
    /// The bands of the tick: the species table's, or the one band of
    /// `fixing` and the droplet's `r_p`.
    pub fn of(droplet: &Droplet, fixing: &FixingRadius, species: Option<&SpeciesTable>) -> Self {
        let mut bands = [Band::default(); MAX_SPECIES];
        let count = match species {
            Some(table) => {
                for (k, band) in bands.iter_mut().take(table.len()).enumerate() {
                    *band = Band {
                        fixing_radius_um: table.fixing_radius_um[k],
                        particle_radius_um: table.radius_um[k],
                    };
                }
                table.len()
            }
            None => {
                bands[0] = Band {
                    fixing_radius_um: fixing.radius_um,
                    particle_radius_um: droplet.particle_radius_um,
                };
                1
            }
        };
        Self { bands, count }
    }

    /// The band of species `species`.
    #[inline]
    pub fn get(&self, species: usize) -> Band {
        self.bands[species]
    }

    /// The bands, in species order.
    pub fn all(&self) -> &[Band] {
        &self.bands[..self.count]
    }

    /// The largest `R_f,i - r_i` (the band's inner edge; no free particle of
    /// any species lies beyond it after the transitions), um.
    pub fn widest_inner_edge_um(&self) -> f64 {
        self.all()
            .iter()
            .map(|b| b.fixing_radius_um - b.particle_radius_um)
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

/// Every species' diffusion step, um, on the stack.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepLengths {
    lengths: [f64; MAX_SPECIES],
    count: usize,
}

impl StepLengths {
    /// The steps `steps_um`, one per species, um.
    pub fn from_steps(steps_um: &[f64]) -> Self {
        let mut lengths = [0.0; MAX_SPECIES];
        lengths[..steps_um.len()].copy_from_slice(steps_um);
        Self {
            lengths,
            count: steps_um.len(),
        }
    }

    /// The species table's steps, or the one step `one_um`.
    pub fn of(one_um: f64, species: Option<&SpeciesTable>) -> Self {
        match species {
            Some(table) => Self::from_steps(&table.diffusion_step_um[..table.len()]),
            None => Self::from_steps(&[one_um]),
        }
    }

    /// The step of species `species`, um.
    #[inline]
    pub fn get(&self, species: usize) -> f64 {
        self.lengths[species]
    }

    /// The longest step, um.
    pub fn longest_um(&self) -> f64 {
        self.lengths[..self.count]
            .iter()
            .copied()
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> SpeciesTable {
        SpeciesTable {
            names: vec!["small".into(), "large".into()],
            radius_um: vec![0.25, 0.5],
            diffusion_step_um: vec![0.02, 0.01],
            fixing_radius_um: vec![0.0, 0.0],
        }
    }

    #[test]
    fn each_species_gets_the_fixing_radius_of_its_own_diameter() {
        let mut t = table();
        let (r, theta) = (60.0, 0.1);
        t.update_fixing_radii(r, theta);
        for (k, rp) in [0.25f64, 0.5].into_iter().enumerate() {
            let expected = (r * r - 4.0 * rp * r / theta).sqrt();
            assert!((t.fixing_radius_um[k] - expected).abs() < 1e-12);
            // The film height there is the species' diameter.
            let rf = t.fixing_radius_um[k];
            let h = theta * (r * r - rf * rf) / (2.0 * r);
            assert!((h - 2.0 * rp).abs() < 1e-9, "species {k}: h = {h}");
        }
        // Larger particles are held farther in.
        assert!(t.fixing_radius_um[1] < t.fixing_radius_um[0]);
        // Past the clamp each species sits at its own radius.
        t.update_fixing_radii(r, 0.0);
        assert_eq!(t.fixing_radius_um, vec![0.25, 0.5]);
    }

    #[test]
    fn bands_and_steps_follow_the_table_or_the_one_size() {
        let droplet = Droplet {
            contact_radius_um: 60.0,
            initial_contact_angle_rad: 0.17,
            drying_time_s: 1.0,
            particle_radius_um: 0.35,
            initial_fixing_radius_um: 59.0,
        };
        let fixing = FixingRadius {
            radius_um: 58.0,
            contact_angle_rad: 0.17,
            clamped: false,
        };
        let one = SizeBands::of(&droplet, &fixing, None);
        assert_eq!(one.all().len(), 1);
        assert_eq!(one.get(0).particle_radius_um, 0.35);
        assert!((one.widest_inner_edge_um() - 57.65).abs() < 1e-12);
        let mut t = table();
        t.fixing_radius_um = vec![59.0, 58.0];
        let two = SizeBands::of(&droplet, &fixing, Some(&t));
        assert_eq!(two.all().len(), 2);
        assert_eq!(two.get(1).fixing_radius_um, 58.0);
        assert!((two.widest_inner_edge_um() - 58.75).abs() < 1e-12);
        let steps = StepLengths::of(0.3, Some(&t));
        assert_eq!(
            (steps.get(0), steps.get(1), steps.longest_um()),
            (0.02, 0.01, 0.02)
        );
        assert_eq!(StepLengths::of(0.3, None).longest_um(), 0.3);
    }
}
