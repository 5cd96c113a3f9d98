//! Everything measured on a final deposit given as centres and radii: what
//! `deposit analyse` reports for a micrograph's located particles, and what
//! a run measures on its own final configuration, by the same functions
//! (MODEL.md "What a run measures", "Morphology").

use glam::DVec2;

use crate::analysis::annuli::{Annuli, disc_between};
use crate::analysis::contacts::{ContactPeak, contact_peak};
use crate::analysis::hexatic::{hexatic_order, mean_present};
use crate::analysis::morphology::{Morphology, analyse_with};
use crate::analysis::order_profile::{OrderRow, order_profile_of};
use crate::analysis::radial::radial_profile;
use crate::analysis::roughness::{FrontWindows, angular_front, sector_count, width};

/// How a deposit is measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DepositOptions {
    /// The drop's axis.
    pub centre: DVec2,
    /// The contact line's radius `R`, um (the density's unit `N_p / R^2`).
    pub contact_radius_um: f64,
    /// Discs touch within this factor of `r_i + r_j`.
    pub contact_factor: f64,
    /// Bins of the radial density profile on `r / R` in [0, 1].
    pub profile_bins: usize,
}

/// The headline numbers of a deposit (the final-configuration part of a
/// run's observables; `None` where there is no ring).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Headline {
    /// Largest bin of the radial density, `N_p / R^2`.
    pub peak_density: f64,
    /// Mean of the bins with `r/R < 0.5`, `N_p / R^2`.
    pub centre_density: f64,
    /// Mean of the bins between `r_in / R` and the outer edge, `N_p / R^2`.
    pub ring_density: Option<f64>,
    /// Area fraction of the densest bin.
    pub plateau_packing_fraction: f64,
    /// Disc area between `r_in` and the outer edge over that annulus.
    pub ring_packing_fraction: Option<f64>,
    /// Mean `|psi6|` of the discs beyond `r_in`.
    pub ring_hexatic_order: Option<f64>,
    /// `r_in / R`.
    pub inner_front_over_r: Option<f64>,
}

/// One species' share of the ring (several sizes only).
#[derive(Debug, Clone, PartialEq)]
pub struct SpeciesRing {
    /// Its name.
    pub name: String,
    /// How many discs of it.
    pub count: usize,
    /// Its own ring's inner front, um (the dense run of its own discs).
    pub inner_front_um: Option<f64>,
    /// The fraction of them beyond `r_in` (in the ring).
    pub ring_share: Option<f64>,
    /// Its own discs' area between `r_in` and the outer edge, over that annulus.
    pub ring_packing_fraction: Option<f64>,
    /// Mean `|psi6|` of its discs beyond `r_in`.
    pub ring_hexatic_order: Option<f64>,
}

/// Everything measured on one deposit.
#[derive(Debug, Clone)]
pub struct DepositMeasures {
    /// Components, ring, snakes, box-counting dimension.
    pub morphology: Morphology,
    /// Each disc's `|psi6|`.
    pub order: Vec<Option<f64>>,
    /// `|psi6|` and area fraction per annulus from the outer edge.
    pub order_profile: Vec<OrderRow>,
    /// Radial density, `N_p / R^2`, per bin.
    pub profile: Vec<f64>,
    /// The headline numbers.
    pub headline: Headline,
    /// The ring's inner front along the contact line, per sector (from the
    /// outer edge inward), um.
    pub angular_front: Vec<f64>,
    /// Its width (sd over the sectors), um.
    pub front_width_um: f64,
    /// The first peak of the pair distribution.
    pub contact_peak: Option<ContactPeak>,
    /// Per species, with several.
    pub species: Vec<SpeciesRing>,
}

/// Disc area of the discs selected by `pick` between `r_in` and the outer
/// edge of those discs, over that annulus; `None` when none lies there.
pub fn ring_packing_fraction(
    positions: &[DVec2],
    radii: &[f64],
    centre: DVec2,
    r_in: f64,
    pick: impl Fn(usize) -> bool,
) -> Option<f64> {
    let outer = positions
        .iter()
        .zip(radii)
        .map(|(p, r)| (*p - centre).length() + r)
        .fold(0.0, f64::max);
    let mut area = 0.0;
    let mut any = false;
    for (i, (p, &a)) in positions.iter().zip(radii).enumerate() {
        let d = (*p - centre).length();
        if pick(i) && d + a > r_in {
            area += disc_between(d, a, r_in, outer);
            any |= d >= r_in;
        }
    }
    let annulus = std::f64::consts::PI * (outer * outer - r_in * r_in);
    (any && annulus > 0.0).then(|| area / annulus)
}

/// Area fraction of the densest profile bin (the peak density's bin, the
/// first of equals): the exact area of every disc inside that bin's annulus,
/// `r / R` in `[k / bins, (k + 1) / bins]` around `centre`, over the
/// annulus's area, so that a crystal never reads above close packing (the
/// peak density itself counts whole discs by their centres). 0 without bins.
pub fn plateau_packing_fraction(
    positions: &[DVec2],
    radii: &[f64],
    centre: DVec2,
    contact_radius_um: f64,
    profile: &[f64],
) -> f64 {
    let bins = profile.len() as f64;
    let Some(peak) = (0..profile.len()).reduce(|a, k| if profile[k] > profile[a] { k } else { a })
    else {
        return 0.0;
    };
    let inner = peak as f64 / bins * contact_radius_um;
    let outer = (peak + 1) as f64 / bins * contact_radius_um;
    let area: f64 = positions
        .iter()
        .zip(radii)
        .map(|(p, &a)| disc_between((*p - centre).length(), a, inner, outer))
        .sum();
    let annulus = std::f64::consts::PI * (outer * outer - inner * inner);
    if annulus > 0.0 { area / annulus } else { 0.0 }
}

/// Mean `|psi6|` of the discs selected by `pick` at `r >= r_in`.
pub fn ring_hexatic_order(
    order: &[Option<f64>],
    positions: &[DVec2],
    centre: DVec2,
    r_in: f64,
    pick: impl Fn(usize) -> bool,
) -> Option<f64> {
    mean_present(
        (0..positions.len())
            .filter(|&i| pick(i) && (positions[i] - centre).length() >= r_in)
            .map(|i| order[i]),
    )
}

/// The headline numbers from the profile, the morphology's `r_in` and each
/// disc's `|psi6|`.
fn headline(
    positions: &[DVec2],
    radii: &[f64],
    options: &DepositOptions,
    profile: &[f64],
    order: &[Option<f64>],
    r_in: Option<f64>,
) -> Headline {
    let r = options.contact_radius_um;
    let bins = profile.len();
    let centre_of = |k: usize| (k as f64 + 0.5) / bins as f64;
    let peak_density = profile.iter().copied().fold(0.0, f64::max);
    let inner: Vec<f64> = (0..bins)
        .filter(|&k| centre_of(k) < 0.5)
        .map(|k| profile[k])
        .collect();
    let outer = positions
        .iter()
        .map(|p| (*p - options.centre).length())
        .fold(0.0, f64::max);
    let ring_density = r_in.map(|r_in| {
        let inside: Vec<f64> = (0..bins)
            .filter(|&k| centre_of(k) >= r_in / r && centre_of(k) <= outer / r)
            .map(|k| profile[k])
            .collect();
        match inside.is_empty() {
            true => profile[((0.5 * (r_in + outer) / r * bins as f64) as usize).min(bins - 1)],
            false => inside.iter().sum::<f64>() / inside.len() as f64,
        }
    });
    Headline {
        peak_density,
        centre_density: inner.iter().sum::<f64>() / inner.len().max(1) as f64,
        ring_density,
        plateau_packing_fraction: plateau_packing_fraction(
            positions,
            radii,
            options.centre,
            r,
            profile,
        ),
        ring_packing_fraction: r_in.and_then(|r_in| {
            ring_packing_fraction(positions, radii, options.centre, r_in, |_| true)
        }),
        ring_hexatic_order: r_in
            .and_then(|r_in| ring_hexatic_order(order, positions, options.centre, r_in, |_| true)),
        inner_front_over_r: r_in.map(|r_in| r_in / r),
    }
}

/// Measures the deposit of discs at `positions` with `radii` (and, for
/// several sizes, each disc's species index into `species_names`).
pub fn measure_deposit(
    positions: &[DVec2],
    radii: &[f64],
    species: Option<(&[u8], &[String])>,
    options: &DepositOptions,
) -> DepositMeasures {
    let of = species.map(|(of, _)| of);
    let morphology = analyse_with(positions, radii, of, options.centre, options.contact_factor);
    let order = hexatic_order(positions, radii);
    let annuli = Annuli::of(positions, radii, options.centre);
    let order_profile = order_profile_of(positions, &order, &annuli, options.centre);
    let relative: Vec<DVec2> = positions.iter().map(|p| *p - options.centre).collect();
    let mut profile = Vec::new();
    radial_profile(
        &relative,
        options.contact_radius_um,
        options.profile_bins,
        &mut profile,
    );
    let r_in = morphology.inner_front_um;
    let headline = headline(positions, radii, options, &profile, &order, r_in);
    let mut front = vec![0.0; sector_count(annuli.outer_um, annuli.width_um)];
    let area = |i: usize| std::f64::consts::PI * radii[i] * radii[i];
    let windows = FrontWindows {
        centre: options.centre,
        outer_um: annuli.outer_um,
        width_um: annuli.width_um,
        threshold: crate::analysis::annuli::DENSE_AREA_FRACTION,
    };
    angular_front(positions, area, |_| true, windows, &mut front);
    let species = match (species, r_in) {
        (Some((of, names)), _) => {
            species_rings(positions, radii, &order, options.centre, of, names, r_in)
        }
        (None, _) => Vec::new(),
    };
    DepositMeasures {
        front_width_um: width(&front),
        angular_front: front,
        contact_peak: contact_peak(positions, radii),
        morphology,
        order,
        order_profile,
        profile,
        headline,
        species,
    }
}

/// Each species' share of the ring beyond `r_in`.
fn species_rings(
    positions: &[DVec2],
    radii: &[f64],
    order: &[Option<f64>],
    centre: DVec2,
    of: &[u8],
    names: &[String],
    r_in: Option<f64>,
) -> Vec<SpeciesRing> {
    let fronts = crate::analysis::morphology::species_fronts(positions, radii, of, centre);
    names
        .iter()
        .enumerate()
        .map(|(s, name)| {
            let mine = |i: usize| of[i] as usize == s;
            let count = (0..positions.len()).filter(|&i| mine(i)).count();
            let beyond = |r_in: f64| {
                (0..positions.len())
                    .filter(|&i| mine(i) && (positions[i] - centre).length() >= r_in)
                    .count()
            };
            SpeciesRing {
                name: name.clone(),
                count,
                inner_front_um: fronts.get(s).copied().flatten(),
                ring_share: r_in
                    .filter(|_| count > 0)
                    .map(|r| beyond(r) as f64 / count as f64),
                ring_packing_fraction: r_in
                    .and_then(|r| ring_packing_fraction(positions, radii, centre, r, mine)),
                ring_hexatic_order: r_in
                    .and_then(|r| ring_hexatic_order(order, positions, centre, r, mine)),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const RP: f64 = 0.35;
    const R: f64 = 60.0;

    /// Touching discs of radius [`RP`] on a triangular lattice, turned by
    /// `turn` rad, kept where their centre is between `inner` and `outer` um
    /// from the origin.
    fn crystal(offset: DVec2, inner: f64, outer: f64) -> Vec<DVec2> {
        let mut points = Vec::new();
        for j in -100..=100 {
            for i in -100..=100 {
                let p = DVec2::new(
                    i as f64 + 0.5 * (j as f64).rem_euclid(2.0) + offset.x,
                    j as f64 * 3f64.sqrt() / 2.0 + offset.y,
                ) * 2.0
                    * RP;
                if (inner..=outer).contains(&p.length()) {
                    points.push(p);
                }
            }
        }
        points
    }

    fn plateau(points: &[DVec2], bins: usize) -> f64 {
        let options = DepositOptions {
            centre: DVec2::ZERO,
            contact_radius_um: R,
            contact_factor: 1.1,
            profile_bins: bins,
        };
        let radii = vec![RP; points.len()];
        measure_deposit(points, &radii, None, &options)
            .headline
            .plateau_packing_fraction
    }

    #[test]
    fn a_perfect_crystal_never_reads_above_close_packing_in_the_plateau() {
        // Regression (issue 30): whole discs binned by their centres read
        // up to 0.935 on a crystal annulus of 40 bins. The tolerances are
        // MODEL.md's: 0.001 for an annulus, 0.004 for the innermost bins.
        let close = std::f64::consts::PI / (2.0 * 3f64.sqrt());
        for k in 0..4 {
            let offset = DVec2::new(0.29 + 0.11 * k as f64, 0.13 + 0.07 * k as f64);
            let annulus = crystal(offset, 40.0, R - RP);
            let disc = crystal(offset, 0.0, R - RP);
            for bins in [10, 20, 40, 86] {
                let p = plateau(&annulus, bins);
                let case = format!("offset {k}, {bins} bins");
                assert!((p - close).abs() <= 0.001, "annulus, {case}: {p}");
                let p = plateau(&disc, bins);
                assert!(p <= close + 0.004 && p > 0.89, "disc, {case}: {p}");
            }
        }
    }
}
