//! The resolved flow of the thin drop (MODEL.md "The vertical"): the
//! lubrication profile `u_r(r, z)` whose depth average is the flat model's
//! `v_r`, with a no-slip substrate and a free surface carrying the Marangoni
//! stress `tau = d gamma / dr`, and `u_z` from continuity.
//!
//! The flat flow enters only through `v_r / r` as a function of `s = r^2`
//! (any flux, any contact-line mode), so this module has no flow of its
//! own. Only `+ - * /` and `sqrt` are used, as in `flow.rs`.

use bevy_ecs::prelude::Resource;

use crate::model::contact_line::ContactLine;
use crate::model::physics::split_mix;
use crate::model::resources::Droplet;
use crate::model::stream::RandomStream;

/// Standard gravity, m/s^2.
pub const STANDARD_GRAVITY_M_S2: f64 = 9.80665;

/// Relative step in `s = r^2` (of `R^2`) of the continuity derivative.
const CONTINUITY_STEP: f64 = 1e-5;

/// The Marangoni stress `tau / (mu r)` of a run, 1/(s um) (MODEL.md
/// "Marangoni stress", "Thermal Marangoni").
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MarangoniStress {
    /// One constant, `-2 Ma / (theta0 t_max R)` (0 without Marangoni): a
    /// surface tension falling as `(r/R)^2`, fixed in time.
    Uniform(f64),
    /// Latent-heat cooling over Deegan's flux: `per_angle * theta /
    /// sqrt(1 - r^2/R^2)`, `theta` the tick's angle; `per_angle = S gamma_T
    /// L_v rho theta0 / (16 k_l mu t_max)`, 1/(s um rad).
    ThermalDeegan {
        /// `tau / (mu r theta)` at the axis, 1/(s um rad).
        per_angle: f64,
    },
    /// Latent-heat cooling over the uniform flux: `per_angle * theta`,
    /// `per_angle = S gamma_T L_v rho theta0 / (4 k_l mu t_max)`.
    ThermalUniform {
        /// `tau / (mu r theta)`, 1/(s um rad).
        per_angle: f64,
    },
}

impl MarangoniStress {
    /// `tau h / (mu r)`, um/s per um, at `s = r^2` on `film`, whose height
    /// there is `h` um: finite at the line, where `tau` is not.
    #[inline]
    pub fn times_height(&self, film: &Film, radius_squared_um2: f64, h: f64) -> f64 {
        match *self {
            Self::Uniform(c) => c * h,
            Self::ThermalUniform { per_angle } => per_angle * film.angle_rad * h,
            Self::ThermalDeegan { per_angle } => {
                // h / sqrt(1 - x^2) = (theta R / 2) sqrt(1 - x^2).
                let r = film.contact_radius_um;
                let gap = (1.0 - radius_squared_um2 / (r * r)).max(0.0);
                per_angle * film.angle_rad * film.angle_rad * r / 2.0 * gap.sqrt()
            }
        }
    }

    /// `tau / (mu r)` at the axis, 1/(s um), on `film`.
    pub fn at_axis(&self, film: &Film) -> f64 {
        match *self {
            Self::Uniform(c) => c,
            Self::ThermalUniform { per_angle } | Self::ThermalDeegan { per_angle } => {
                per_angle * film.angle_rad
            }
        }
    }
}

/// The constants of the thermal Marangoni stress (MODEL.md "Thermal
/// Marangoni"), SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThermalMarangoni {
    /// `S`, the multiplier of the clean-interface stress.
    pub strength: f64,
    /// `gamma_T`, N/(m K).
    pub surface_tension_slope_n_per_m_k: f64,
    /// `L_v`, J/kg.
    pub latent_heat_j_per_kg: f64,
    /// `k_l`, W/(m K).
    pub liquid_conductivity_w_per_m_k: f64,
    /// `rho`, kg/m^3.
    pub liquid_density_kg_m3: f64,
    /// `mu`, Pa s.
    pub viscosity_pa_s: f64,
}

impl ThermalMarangoni {
    /// `S gamma_T L_v rho / (k_l mu)`, 1/m: the stress's constants.
    fn coefficient_per_m(&self) -> f64 {
        self.strength
            * self.surface_tension_slope_n_per_m_k
            * self.latent_heat_j_per_kg
            * self.liquid_density_kg_m3
            / (self.liquid_conductivity_w_per_m_k * self.viscosity_pa_s)
    }

    /// The stress over Deegan's flux (`deegan`) or the uniform flux on a
    /// pinned drop of initial angle `theta0` (rad) drying in `t_max` (s).
    pub fn stress(
        &self,
        deegan: bool,
        initial_angle_rad: f64,
        drying_time_s: f64,
    ) -> MarangoniStress {
        // 1/(m s) -> 1/(um s).
        let per_angle = self.coefficient_per_m() * initial_angle_rad / drying_time_s * 1e-6;
        if deegan {
            MarangoniStress::ThermalDeegan {
                per_angle: per_angle / 16.0,
            }
        } else {
            MarangoniStress::ThermalUniform {
                per_angle: per_angle / 4.0,
            }
        }
    }

    /// `Ma_th(0) = S |gamma_T| L_v rho theta0^3 R / (32 k_l mu)` over
    /// Deegan's flux (`R` in um): the given-number form's `Ma` of the same
    /// stress at the axis at `t = 0` (four times it over the uniform flux).
    pub fn equivalent_number(&self, deegan: bool, initial_angle_rad: f64, radius_um: f64) -> f64 {
        let share = if deegan { 32.0 } else { 8.0 };
        -self.coefficient_per_m() * initial_angle_rad.powi(3) * radius_um * 1e-6 / share
    }
}

/// The vertical's parameters of one run (a resource only in a scene with a
/// `vertical` section).
#[derive(Resource, Debug, Clone, Copy, PartialEq)]
pub struct Vertical {
    /// `tau / (mu r)`: the Marangoni stress over the viscosity and the
    /// radius (`Uniform(0.0)` without Marangoni).
    pub stress_over_viscosity_radius: MarangoniStress,
    /// Stokes settling velocity of the first species (or the one), um/s;
    /// 0 without sedimentation. Another species' is this times `(a_i / a_1)^2`.
    pub settling_um_per_s: f64,
    /// Whether the free surface captures the particles that reach it.
    pub surface_capture: bool,
    /// Whether particles above the bottom layer pass over the deposit
    /// (MODEL.md "Passing over").
    pub passing_over: bool,
}

impl Vertical {
    /// `tau / (mu r)` of a Marangoni number `ma` on a drop of initial angle
    /// `theta0` (rad), drying time `t_max` (s) and radius `R` (um).
    pub fn stress_of(
        ma: f64,
        initial_angle_rad: f64,
        drying_time_s: f64,
        radius_um: f64,
    ) -> MarangoniStress {
        MarangoniStress::Uniform(-2.0 * ma / (initial_angle_rad * drying_time_s * radius_um))
    }
}

/// The vertical's random stream (initial heights, diffusion in `z`), drawn
/// in row order by one system at a time: `SplitMix64(repeat seed xor
/// 0x5A17_0FD1_A9)`, apart from the planar streams.
#[derive(Resource, Clone, Debug)]
pub struct VerticalStream(pub RandomStream);

impl VerticalStream {
    /// The stream of the repeat seeded `seed`.
    pub fn seeded(seed: u64) -> Self {
        Self(RandomStream::seeded(split_mix(seed ^ 0x5A_170F_D1A9)))
    }

    /// A uniform number in `[0, 1)` from the top 53 bits of one draw.
    pub fn unit(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// The top bit of one draw.
    pub fn sign(&mut self) -> bool {
        self.0.next_u64() >> 63 == 1
    }
}

/// The film of the tick evaluated at `time_s`: a moving line's `R` and
/// `theta`, or the pinned drop's `theta0 (1 - t / t_max)`.
pub fn film_now(droplet: &Droplet, time_s: f64, line: Option<&ContactLine>) -> Film {
    match line {
        Some(line) => Film {
            contact_radius_um: line.now.radius_um,
            angle_rad: line.now.angle_rad,
        },
        None => Film {
            contact_radius_um: droplet.contact_radius_um,
            angle_rad: crate::model::physics::contact_angle_rad(
                droplet.initial_contact_angle_rad,
                time_s,
                droplet.drying_time_s,
            ),
        },
    }
}

/// `z` put back into `[low, high]`, um.
#[inline]
pub fn into_range(z_um: f64, (low, high): (f64, f64)) -> f64 {
    z_um.max(low).min(high)
}

/// `z` after a step, reflected at the ends of `[low, high]`, then put
/// into the range should the step exceed it, um.
#[inline]
pub fn reflected(z_um: f64, (low, high): (f64, f64)) -> f64 {
    let z = if z_um > high { 2.0 * high - z_um } else { z_um };
    let z = if z < low { 2.0 * low - z } else { z };
    into_range(z, (low, high))
}

/// Stokes settling velocity `2 a^2 (rho_p - rho_l) g / (9 eta)`, um/s, of a
/// sphere of radius `radius_um` (SI densities and viscosity).
pub fn settling_velocity_um_per_s(
    radius_um: f64,
    particle_density_kg_m3: f64,
    liquid_density_kg_m3: f64,
    viscosity_pa_s: f64,
) -> f64 {
    let a_m = radius_um * 1e-6;
    let v_m_s =
        2.0 * a_m * a_m * (particle_density_kg_m3 - liquid_density_kg_m3) * STANDARD_GRAVITY_M_S2
            / (9.0 * viscosity_pa_s);
    v_m_s * 1e6
}

/// The thin film `h = theta (R^2 - r^2) / (2 R)` of one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Film {
    /// Contact radius `R`, um.
    pub contact_radius_um: f64,
    /// Contact angle `theta`, rad.
    pub angle_rad: f64,
}

impl Film {
    /// `h` at `s = r^2`, um (negative beyond the line).
    #[inline]
    pub fn height_at_squared(&self, radius_squared_um2: f64) -> f64 {
        let r = self.contact_radius_um;
        self.angle_rad * (r * r - radius_squared_um2) / (2.0 * r)
    }

    /// The range `[r_p, h - r_p]` of a sphere's centre at `s = r^2`: the one
    /// point `r_p` where `h < 2 r_p`.
    #[inline]
    pub fn range_at_squared(&self, radius_squared_um2: f64, particle_radius_um: f64) -> (f64, f64) {
        let top = self.height_at_squared(radius_squared_um2) - particle_radius_um;
        (particle_radius_um, top.max(particle_radius_um))
    }
}

/// `A(zeta) = (3/2)(2 zeta - zeta^2)`: the capillary profile, depth average 1.
#[inline]
pub fn capillary_profile(zeta: f64) -> f64 {
    1.5 * zeta * (2.0 - zeta)
}

/// `B(zeta) = (3 zeta^2 - 2 zeta) / 4`: the Marangoni profile per `tau h /
/// mu`, depth average 0, `B(1) = 1/4`.
#[inline]
pub fn marangoni_profile(zeta: f64) -> f64 {
    zeta * (3.0 * zeta - 2.0) / 4.0
}

/// `integral_0^zeta A = (3 zeta^2 - zeta^3) / 2`.
#[inline]
fn capillary_integral(zeta: f64) -> f64 {
    zeta * zeta * (3.0 - zeta) / 2.0
}

/// `integral_0^zeta B = (zeta^3 - zeta^2) / 4`.
#[inline]
fn marangoni_integral(zeta: f64) -> f64 {
    zeta * zeta * (zeta - 1.0) / 4.0
}

/// The resolved flow of one instant: the film, `v_r / r` as a function of
/// `s = r^2` (um^2 -> 1/s), and the Marangoni stress.
#[derive(Clone, Copy)]
pub struct ResolvedFlow<F: Fn(f64) -> f64> {
    /// The film of the instant.
    pub film: Film,
    /// `v_r / r` at `s = r^2`, 1/s: the flat model's depth-averaged flow.
    pub mean_over_radius: F,
    /// `tau / (mu r)`, 1/(s um).
    pub stress_over_viscosity_radius: MarangoniStress,
}

impl<F: Fn(f64) -> f64> ResolvedFlow<F> {
    /// `u_r / r` at `s = r^2` and height `z`, 1/s.
    #[inline]
    pub fn radial_over_radius(&self, radius_squared_um2: f64, z_um: f64) -> f64 {
        let h = self.film.height_at_squared(radius_squared_um2);
        let zeta = z_um / h;
        (self.mean_over_radius)(radius_squared_um2) * capillary_profile(zeta)
            + self.stress_times_height(radius_squared_um2, h) * marangoni_profile(zeta)
    }

    /// `tau h / (mu r)` at `s = r^2`, where the film is `h` um high, 1/s.
    #[inline]
    fn stress_times_height(&self, radius_squared_um2: f64, h: f64) -> f64 {
        self.stress_over_viscosity_radius
            .times_height(&self.film, radius_squared_um2, h)
    }

    /// `u_r(r, z)`, um/s, at radius `r` (signed: odd in `r`).
    pub fn radial(&self, radius_um: f64, z_um: f64) -> f64 {
        radius_um * self.radial_over_radius(radius_um * radius_um, z_um)
    }

    /// `Q(s, z) = r integral_0^z u_r dz'`, um^3/s.
    #[inline]
    fn column_flux(&self, radius_squared_um2: f64, z_um: f64) -> f64 {
        let h = self.film.height_at_squared(radius_squared_um2);
        let zeta = z_um / h;
        radius_squared_um2
            * h
            * ((self.mean_over_radius)(radius_squared_um2) * capillary_integral(zeta)
                + self.stress_times_height(radius_squared_um2, h) * marangoni_integral(zeta))
    }

    /// `u_z(r, z) = -2 dQ/ds`, um/s, by a central difference in `s` (step
    /// `1e-5 R^2`, or a quarter of the distance to the line).
    pub fn vertical(&self, radius_squared_um2: f64, z_um: f64) -> f64 {
        let r2 = self.film.contact_radius_um * self.film.contact_radius_um;
        let step = (CONTINUITY_STEP * r2).min(0.25 * (r2 - radius_squared_um2));
        if step <= 0.0 {
            return 0.0;
        }
        let ahead = self.column_flux(radius_squared_um2 + step, z_um);
        let behind = self.column_flux(radius_squared_um2 - step, z_um);
        -(ahead - behind) / step
    }

    /// The surface velocity `u_r(h)` over `r`, 1/s.
    pub fn surface_over_radius(&self, radius_squared_um2: f64) -> f64 {
        let h = self.film.height_at_squared(radius_squared_um2);
        self.radial_over_radius(radius_squared_um2, h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::flow::Flow;

    const R: f64 = 60.0;
    const THETA0: f64 = std::f64::consts::PI / 18.0;

    /// Deegan's pinned drop of the paper at time `t` (t_max = 1 s), with
    /// Marangoni number `ma`.
    fn paper(t: f64, ma: f64) -> ResolvedFlow<impl Fn(f64) -> f64> {
        paper_with(t, Vertical::stress_of(ma, THETA0, 1.0, R), Flow::Deegan)
    }

    /// The paper's pinned drop at time `t` (t_max = 1 s) under `flux` with
    /// the Marangoni stress `stress`.
    fn paper_with(
        t: f64,
        stress: MarangoniStress,
        flux: Flow,
    ) -> ResolvedFlow<impl Fn(f64) -> f64> {
        ResolvedFlow {
            film: Film {
                contact_radius_um: R,
                angle_rad: THETA0 * (1.0 - t),
            },
            mean_over_radius: move |s: f64| flux.velocity_over_radius(s / (R * R), t, 1.0),
            stress_over_viscosity_radius: stress,
        }
    }

    /// Water's constants (the scene's defaults) at strength `strength`.
    fn water(strength: f64) -> ThermalMarangoni {
        ThermalMarangoni {
            strength,
            surface_tension_slope_n_per_m_k: -1.51e-4,
            latent_heat_j_per_kg: 2.44e6,
            liquid_conductivity_w_per_m_k: 0.598,
            liquid_density_kg_m3: 998.0,
            viscosity_pa_s: 1e-3,
        }
    }

    /// The thermal stress of clean water (`S = 1`) under Deegan's flux
    /// (`deegan`) or the uniform one, on the paper's drop.
    fn clean_water(deegan: bool) -> MarangoniStress {
        water(1.0).stress(deegan, THETA0, 1.0)
    }

    /// Depth average of `u_r` by Gauss-Legendre quadrature on 3 points (exact
    /// for the quadratic profile).
    fn depth_average<F: Fn(f64) -> f64>(flow: &ResolvedFlow<F>, r: f64) -> f64 {
        let h = flow.film.height_at_squared(r * r);
        let (a, w) = ((0.6f64).sqrt(), [5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0]);
        [-a, 0.0, a]
            .iter()
            .zip(w)
            .map(|(&x, w)| w * flow.radial(r, h * (1.0 + x) / 2.0))
            .sum::<f64>()
            / 2.0
    }

    #[test]
    fn the_depth_average_under_the_thermal_stress_is_the_flat_velocity() {
        for (flux, deegan) in [(Flow::Deegan, true), (Flow::Uniform, false)] {
            for kt in 0..9 {
                let t = kt as f64 / 10.0;
                let flow = paper_with(t, clean_water(deegan), flux.clone());
                for kr in 0..200 {
                    let r = R * kr as f64 / 201.0;
                    let flat = flux.velocity(r, R, t, 1.0);
                    let mean = depth_average(&flow, r);
                    assert!(
                        (mean - flat).abs() <= 1e-12 * flat.abs().max(1e-9),
                        "{flux:?} t {t} r {r}: {mean} vs {flat}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_depth_average_is_the_flat_velocity_at_every_r_and_t() {
        for &ma in &[0.0, 3.0, 40.0] {
            for kt in 0..9 {
                let t = kt as f64 / 10.0;
                let flow = paper(t, ma);
                for kr in 0..200 {
                    let r = R * kr as f64 / 201.0;
                    let flat = Flow::Deegan.velocity(r, R, t, 1.0);
                    let mean = depth_average(&flow, r);
                    assert!(
                        (mean - flat).abs() <= 1e-12 * flat.abs().max(1e-9),
                        "Ma {ma} t {t} r {r}: {mean} vs {flat}"
                    );
                }
            }
        }
    }

    #[test]
    fn no_slip_at_the_substrate_and_the_surface_stress_at_the_top() {
        for &ma in &[0.0, 5.0] {
            let flow = paper(0.3, ma);
            for &r in &[1.0, 20.0, 45.0, 55.0] {
                let s = r * r;
                let h = flow.film.height_at_squared(s);
                assert_eq!(flow.radial(r, 0.0), 0.0);
                assert_eq!(flow.vertical(s, 0.0), 0.0);
                // mu du/dz (h) = tau: a one-sided difference of the quadratic.
                let dz = 1e-6 * h;
                let shear = (flow.radial(r, h) - flow.radial(r, h - dz)) / dz;
                let tau = flow.stress_over_viscosity_radius.at_axis(&flow.film) * r;
                let curvature = 3.0 * flow.radial(r, h / 2.0).abs() / (h * h) + tau.abs() / h;
                assert!(
                    (shear - tau).abs() <= curvature * dz * 2.0 + 1e-12,
                    "Ma {ma} r {r}: {shear} vs {tau}"
                );
            }
        }
    }

    #[test]
    fn continuity_holds_inside_the_drop() {
        // (1/r) d(r u_r)/dr + du_z/dz, by differences of another step: ~0
        // against the size of its terms.
        let given = paper(0.4, 6.0);
        let thermal = paper_with(0.4, clean_water(true), Flow::Deegan);
        check_continuity(&given);
        check_continuity(&thermal);
    }

    fn check_continuity<F: Fn(f64) -> f64>(flow: &ResolvedFlow<F>) {
        for &r in &[0.5, 10.0, 30.0, 50.0] {
            let h = flow.film.height_at_squared(r * r);
            for &zeta in &[0.1, 0.5, 0.9] {
                let z = zeta * h;
                let (dr, dz) = (1e-3, 1e-4 * h);
                let ru = |r: f64| r * flow.radial(r, z);
                let radial = (ru(r + dr) - ru(r - dr)) / (2.0 * dr) / r;
                let vertical =
                    (flow.vertical(r * r, z + dz) - flow.vertical(r * r, z - dz)) / (2.0 * dz);
                let scale = radial.abs().max(vertical.abs());
                assert!(
                    (radial + vertical).abs() <= 1e-5 * scale,
                    "r {r} zeta {zeta}: {radial} + {vertical}"
                );
            }
        }
    }

    #[test]
    fn the_surface_obeys_the_kinematic_condition_under_deegans_flux() {
        // u_z(h) = dh/dt + u_r(h) dh/dr + J/rho, with J/rho = (h0/(t_max - t)) / (4 s)
        // (Deegan's flux, its magnitude from the volume loss) and dh/dt = -h0 s^2 / (t_max - t).
        let t = 0.25;
        let stresses = [
            Vertical::stress_of(0.0, THETA0, 1.0, R),
            Vertical::stress_of(8.0, THETA0, 1.0, R),
            clean_water(true),
        ];
        for stress in stresses {
            let flow = paper_with(t, stress, Flow::Deegan);
            let h0 = THETA0 * (1.0 - t) * R / 2.0;
            for &r in &[2.0, 15.0, 35.0, 52.0] {
                let x = r / R;
                let s = (1.0 - x * x).sqrt();
                let h = h0 * s * s;
                let slope = -2.0 * h0 * r / (R * R);
                let rate = h0 / (1.0 - t);
                let expected = -rate * s * s + flow.radial(r, h) * slope + rate / (4.0 * s);
                let got = flow.vertical(r * r, h);
                assert!(
                    (got - expected).abs() <= 1e-7 * expected.abs().max(rate),
                    "{stress:?} r {r}: {got} vs {expected}"
                );
            }
        }
    }

    #[test]
    fn marangoni_turns_the_surface_inward_beyond_nine_quarters() {
        // Near the axis u_r(h) / r = (R / t_max) (9/16 / (1 - t) - Ma (1 - t) / 4) / R.
        for &(ma, t) in &[(2.0, 0.0), (2.5, 0.0), (9.0, 0.4), (6.0, 0.4)] {
            let flow = paper(t, ma);
            let near_axis = flow.surface_over_radius(1e-6);
            let closed = (9.0 / 16.0 / (1.0 - t) - ma * (1.0 - t) / 4.0) / 1.0;
            assert!((near_axis - closed).abs() < 1e-6, "{near_axis} vs {closed}");
            let inward = ma * (1.0 - t) * (1.0 - t) > 9.0 / 4.0;
            assert_eq!(near_axis < 0.0, inward, "Ma {ma} t {t}");
        }
        // Zero stress: the surface moves at 3/2 of the mean, outward.
        let flow = paper(0.2, 0.0);
        let mean = Flow::Deegan.velocity_over_radius(0.25, 0.2, 1.0);
        assert!((flow.surface_over_radius(0.25 * R * R) - 1.5 * mean).abs() < 1e-12);
        // Near the substrate, outward whatever Ma (the vortex's lower arm).
        assert!(paper(0.0, 20.0).radial(20.0, 0.35) > 0.0);
    }

    /// The stagnation point `x*` of the closed form, by bisection.
    fn closed_stagnation(ma: f64, t: f64) -> f64 {
        let rhs = |x: f64| {
            let s = (1.0 - x * x).sqrt();
            1.5 * (1.0 / s - s * s) / (x * x * s * s)
        };
        let (mut lo, mut hi) = (1e-6, 1.0 - 1e-12);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if rhs(mid) < ma * (1.0 - t) * (1.0 - t) {
                lo = mid
            } else {
                hi = mid
            }
        }
        lo
    }

    #[test]
    fn the_surface_stagnation_point_sits_where_the_closed_form_puts_it() {
        let mut last = 0.0;
        for &ma in &[3.0, 5.0, 10.0, 30.0] {
            let x_star = closed_stagnation(ma, 0.0);
            assert!(x_star > last, "moves out as Ma grows");
            last = x_star;
            let flow = paper(0.0, ma);
            let at = |x: f64| flow.surface_over_radius(x * x * R * R);
            assert!(
                at(x_star - 1e-6) < 0.0 && at(x_star + 1e-6) > 0.0,
                "Ma {ma}: {x_star}"
            );
        }
    }

    /// The surface temperature below the substrate's, `T_s - T(r) = L_v J h
    /// / k_l`, K, of the paper's drop at time `t` (t_max = 1 s), from its
    /// parts in SI: Deegan's `J = J0 / sqrt(1 - x^2)` or the uniform `J0`,
    /// `J0` from the volume loss `pi theta0 R^3 / 4` per `t_max`.
    fn cooling_k(r_um: f64, t: f64, deegan: bool) -> f64 {
        let (c, radius) = (water(1.0), R * 1e-6);
        let x = r_um / R;
        let area_share = if deegan {
            // integral of 2 pi r J0 / sqrt(1 - x^2) = 2 pi R^2 J0.
            2.0 * std::f64::consts::PI * radius * radius
        } else {
            std::f64::consts::PI * radius * radius
        };
        let loss_kg_s =
            c.liquid_density_kg_m3 * std::f64::consts::PI * THETA0 * radius.powi(3) / 4.0;
        let j0 = loss_kg_s / area_share;
        let flux = if deegan {
            j0 / (1.0 - x * x).sqrt()
        } else {
            j0
        };
        let h_m = THETA0 * (1.0 - t) * (radius * radius - (x * radius).powi(2)) / (2.0 * radius);
        c.latent_heat_j_per_kg * flux * h_m / c.liquid_conductivity_w_per_m_k
    }

    #[test]
    fn the_thermal_stress_is_gamma_t_times_the_gradient_of_the_conducted_cooling() {
        // tau h / (mu r) from the model against gamma_T dT/dr h / (mu r), dT/dr
        // by a central difference of the cooling built from its parts.
        let c = water(1.0);
        for deegan in [true, false] {
            for &t in &[0.0, 0.5] {
                let flow = paper_with(t, clean_water(deegan), Flow::Uniform);
                for &r in &[3.0, 20.0, 40.0, 55.0, 59.0] {
                    let dr = 1e-4;
                    // T = T_s - cooling: dT/dr = -d cooling/dr, K/um -> K/m.
                    let slope_k_m = -(cooling_k(r + dr, t, deegan) - cooling_k(r - dr, t, deegan))
                        / (2.0 * dr)
                        * 1e6;
                    let tau = c.surface_tension_slope_n_per_m_k * slope_k_m;
                    let h_um = flow.film.height_at_squared(r * r);
                    // tau h / (mu r): N/m^2 um / (Pa s um) = 1/s.
                    let expected = tau * h_um / (c.viscosity_pa_s * r);
                    let got = flow.stress_times_height(r * r, h_um);
                    assert!(
                        (got - expected).abs() <= 1e-6 * expected.abs(),
                        "deegan {deegan} t {t} r {r}: {got} vs {expected}"
                    );
                    // A cold apex: warmer outward, gamma_T < 0, so tau < 0.
                    assert!(slope_k_m > 0.0 && got < 0.0);
                }
            }
        }
        // The apex's cooling of MODEL.md: 0.028 K on the paper's drop.
        assert!((cooling_k(0.0, 0.0, true) - 0.0279).abs() < 1e-4);
    }

    #[test]
    fn cooling_at_the_apex_pulls_the_surface_inward_and_the_substrate_flow_outward() {
        // The stress alone (no evaporation-driven mean): the surface moves
        // towards the cold apex, and, the profile's mean being zero, the
        // liquid below two thirds of the height returns outward.
        for deegan in [true, false] {
            let flow = ResolvedFlow {
                film: paper(0.3, 0.0).film,
                mean_over_radius: |_s: f64| 0.0,
                stress_over_viscosity_radius: clean_water(deegan),
            };
            for &r in &[1.0, 20.0, 45.0, 58.0] {
                let h = flow.film.height_at_squared(r * r);
                assert!(flow.radial(r, h) < 0.0, "surface at r {r}");
                assert!(flow.radial(r, 0.3 * h) > 0.0, "substrate side at r {r}");
            }
        }
    }

    #[test]
    fn the_thermal_surface_velocity_is_the_closed_form() {
        // u_r(h) = (R / t_max) [3 (1/s - s^2) / (8 x (1 - t)) - Ma0 x s (1 - t)^2 / 4].
        let ma0 = water(1.0).equivalent_number(true, THETA0, R);
        assert!((ma0 - 6.13).abs() < 0.01, "{ma0}");
        for &t in &[0.0, 0.3, 0.7] {
            let flow = paper_with(t, clean_water(true), Flow::Deegan);
            for &x in &[0.05, 0.3, 0.6, 0.9, 0.98] {
                let s = (1.0f64 - x * x).sqrt();
                let closed = R
                    * (3.0 * (1.0 / s - s * s) / (8.0 * x * (1.0 - t))
                        - ma0 * x * s * (1.0 - t) * (1.0 - t) / 4.0);
                let got = x * R * flow.surface_over_radius(x * x * R * R);
                assert!(
                    (got - closed).abs() <= 1e-9 * closed.abs().max(R),
                    "t {t} x {x}: {got} vs {closed}"
                );
            }
        }
    }

    #[test]
    fn the_resolved_field_is_the_two_profiles_of_model_md() {
        // u_r(r, z) = (3/2) vbar (2 zeta - zeta^2) + (tau h / (4 mu)) (3 zeta^2 -
        // 2 zeta), vbar = (R / t_max) (1/s - s^2) / (4 x (1 - t)) (Deegan's),
        // tau h / (4 mu) = -(R / t_max) Ma0 x s (1 - t)^2 / 4 (the thermal stress).
        let ma0 = water(1.0).equivalent_number(true, THETA0, R);
        for &t in &[0.0, 0.5] {
            let flow = paper_with(t, clean_water(true), Flow::Deegan);
            for &x in &[0.1, 0.5, 0.85] {
                let s = (1.0f64 - x * x).sqrt();
                let mean = R * (1.0 / s - s * s) / (4.0 * x * (1.0 - t));
                let surface_stress = -R * ma0 * x * s * (1.0 - t) * (1.0 - t) / 4.0;
                let h = flow.film.height_at_squared(x * x * R * R);
                for &zeta in &[0.0, 0.2, 0.5, 2.0 / 3.0, 0.9, 1.0] {
                    let closed = 1.5 * mean * zeta * (2.0 - zeta)
                        + surface_stress * zeta * (3.0 * zeta - 2.0);
                    let got = flow.radial(x * R, zeta * h);
                    assert!(
                        (got - closed).abs() <= 1e-9 * mean.abs(),
                        "t {t} x {x} zeta {zeta}: {got} vs {closed}"
                    );
                }
            }
        }
    }

    /// The thermal stagnation point of MODEL.md, by bisection: `x*` where
    /// `Ma0 (1 - t)^3 = 3 (1 + s + s^2) / (2 s^2 (1 + s))`.
    fn thermal_stagnation(ma0: f64, t: f64) -> f64 {
        let rhs = |x: f64| {
            let s = (1.0 - x * x).sqrt();
            3.0 * (1.0 + s + s * s) / (2.0 * s * s * (1.0 + s))
        };
        let (mut lo, mut hi) = (1e-9, 1.0 - 1e-12);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if rhs(mid) < ma0 * (1.0 - t).powi(3) {
                lo = mid
            } else {
                hi = mid
            }
        }
        lo
    }

    #[test]
    fn the_thermal_stagnation_point_sits_where_the_closed_form_puts_it() {
        // Clean water on the paper's drop: x* = 0.842 at t = 0 (MODEL.md),
        // moving in as the drop thins, gone after t = 0.284 t_max.
        let ma0 = water(1.0).equivalent_number(true, THETA0, R);
        assert!((thermal_stagnation(ma0, 0.0) - 0.842).abs() < 1e-3);
        let mut last = 1.0;
        for &t in &[0.0, 0.1, 0.2, 0.27] {
            let x_star = thermal_stagnation(ma0, t);
            assert!(x_star < last, "moves in as the drop thins");
            last = x_star;
            let flow = paper_with(t, clean_water(true), Flow::Deegan);
            let at = |x: f64| flow.surface_over_radius(x * x * R * R);
            assert!(
                at(x_star - 1e-6) < 0.0 && at(x_star + 1e-6) > 0.0,
                "t {t}: {x_star}"
            );
        }
        let end = 1.0 - (9.0 / (4.0 * ma0)).cbrt();
        assert!((end - 0.284).abs() < 1e-3, "{end}");
        let late = paper_with(end + 0.01, clean_water(true), Flow::Deegan);
        for &x in &[1e-3, 0.3, 0.8] {
            assert!(
                late.surface_over_radius(x * x * R * R) > 0.0,
                "outward at x {x}"
            );
        }
        // The default strength, 0.01: outward everywhere from the start.
        let weak = paper_with(0.0, water(0.01).stress(true, THETA0, 1.0), Flow::Deegan);
        for &x in &[1e-3, 0.3, 0.8] {
            assert!(
                weak.surface_over_radius(x * x * R * R) > 0.0,
                "S = 0.01, x {x}"
            );
        }
    }

    #[test]
    fn the_given_number_form_is_the_uniform_thermal_stress_at_the_same_number() {
        // Over the uniform flux the thermal stress is the quadratic surface
        // tension: at t = 0 it equals the given-number form's of Ma_th.
        let c = water(1.0);
        let ma = c.equivalent_number(false, THETA0, R);
        let film = paper(0.0, 0.0).film;
        let given = Vertical::stress_of(ma, THETA0, 1.0, R).at_axis(&film);
        let thermal = c.stress(false, THETA0, 1.0).at_axis(&film);
        assert!(
            (given - thermal).abs() <= 1e-12 * given.abs(),
            "{given} vs {thermal}"
        );
    }

    #[test]
    fn the_settling_velocity_of_the_papers_silica() {
        // 2 (0.35e-6)^2 (2200 - 998) 9.80665 / (9e-3) m/s = 0.3209 um/s.
        let v = settling_velocity_um_per_s(0.35, 2200.0, 998.0, 1e-3);
        assert!((v - 0.3209).abs() < 1e-4, "{v}");
        assert!(settling_velocity_um_per_s(0.35, 900.0, 998.0, 1e-3) < 0.0);
    }

    #[test]
    fn the_range_collapses_to_the_substrate_in_the_band() {
        let film = Film {
            contact_radius_um: R,
            angle_rad: THETA0,
        };
        let (lo, hi) = film.range_at_squared(0.0, 0.35);
        assert_eq!(lo, 0.35);
        assert!((hi - (THETA0 * R / 2.0 - 0.35)).abs() < 1e-12);
        assert_eq!(film.range_at_squared(59.9 * 59.9, 0.35), (0.35, 0.35));
    }
}
