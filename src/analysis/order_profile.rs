//! The ring's order profile (MODEL.md "Morphology"): the mean hexatic order
//! `|psi6|` and the area fraction in annuli of width `d_p`, from the
//! deposit's outer edge inwards, to see whether the ring is ordered at its
//! outer edge and disordered inside (as Marin et al., PRL 107, 085502, 2011,
//! found in experiments).

use glam::DVec2;
use serde::{Deserialize, Serialize};

use crate::analysis::morphology::{annuli, for_each_pair_within};
use crate::analysis::observe::sixfold_bond;

/// Neighbours of the bond-order parameter: centres within this many
/// diameters (the same reach as the run's ring `|psi6|`).
pub const NEIGHBOUR_REACH_DP: f64 = 1.4;

/// One annulus of the profile.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OrderRow {
    /// Mean `|psi6|` of the particles with centres in the annulus and at
    /// least one neighbour (`None` if there are none).
    pub hexatic_order: Option<f64>,
    /// Disc area over the annulus's area.
    pub area_fraction: f64,
}

/// `|psi6|` of each particle: `|(1/n) sum_j exp(6 i theta_j)|` over its `n`
/// neighbours within [`NEIGHBOUR_REACH_DP`] mean diameters (`None` without
/// neighbours).
pub fn hexatic_order(positions: &[DVec2], radii: &[f64]) -> Vec<Option<f64>> {
    let mean_diameter = 2.0 * radii.iter().sum::<f64>() / radii.len().max(1) as f64;
    let mut sums = vec![(0.0f64, 0.0f64, 0u32); positions.len()];
    for_each_pair_within(positions, NEIGHBOUR_REACH_DP * mean_diameter, |i, j, _| {
        // The bond j -> i has the opposite direction and the same sixth power.
        let (re, im) = sixfold_bond((positions[j] - positions[i]).normalize());
        for k in [i, j] {
            sums[k].0 += re;
            sums[k].1 += im;
            sums[k].2 += 1;
        }
    });
    sums.iter()
        .map(|&(re, im, n)| (n > 0).then(|| (re * re + im * im).sqrt() / n as f64))
        .collect()
}

/// The profile of the deposit at `positions` around `centre`, one row per
/// annulus of width `d_p` from the outermost disc edge inwards.
pub fn order_profile(positions: &[DVec2], radii: &[f64], centre: DVec2) -> Vec<OrderRow> {
    if positions.is_empty() {
        return Vec::new();
    }
    let rings = annuli(positions, radii, centre);
    let order = hexatic_order(positions, radii);
    let mut sums = vec![(0.0, 0u32); rings.area.len()];
    for (p, psi) in positions.iter().zip(&order) {
        if let Some(psi) = psi {
            let k = rings.index((*p - centre).length());
            sums[k].0 += psi;
            sums[k].1 += 1;
        }
    }
    sums.iter()
        .enumerate()
        .map(|(k, &(total, n))| OrderRow {
            hexatic_order: (n > 0).then(|| total / n as f64),
            area_fraction: rings.area_fraction(k),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_triangular_lattice_is_perfectly_ordered_and_a_square_one_is_not() {
        let triangular: Vec<DVec2> = (0..400)
            .map(|k| {
                let (i, j) = ((k % 20) as f64, (k / 20) as f64);
                DVec2::new(i + 0.5 * j, j * 3f64.sqrt() / 2.0)
            })
            .collect();
        let order = hexatic_order(&triangular, &[0.5; 400]);
        // An inner site has six neighbours at 60 degrees: |psi6| = 1.
        assert!((order[210].unwrap() - 1.0).abs() < 1e-12);
        let square: Vec<DVec2> = (0..400)
            .map(|k| DVec2::new((k % 20) as f64, (k / 20) as f64))
            .collect();
        // Four neighbours at 90 degrees and four at 1.41 d (within 1.4 d? no:
        // sqrt 2 = 1.414 > 1.4), so four at 90 degrees: exp(6 i k pi/2) = +-1
        // alternating, |psi6| = 0.
        let order = hexatic_order(&square, &[0.5; 400]);
        assert!(order[210].unwrap() < 1e-12);
        assert_eq!(hexatic_order(&[DVec2::ZERO], &[0.5]), [None]);
    }

    #[test]
    fn the_profile_runs_from_the_outer_edge_inwards() {
        // A full ring of touching discs at radius 20 um and nothing inside:
        // annulus 0 (the outermost) holds them all.
        let n = (std::f64::consts::TAU * 20.0).floor() as usize;
        let ring: Vec<DVec2> = (0..n)
            .map(|k| DVec2::from_angle(std::f64::consts::TAU * k as f64 / n as f64) * 20.0)
            .collect();
        let profile = order_profile(&ring, &vec![0.5; n], DVec2::ZERO);
        assert_eq!(profile.len(), 21);
        assert!(profile[0].area_fraction > 0.3 && profile[0].hexatic_order.is_some());
        assert!(
            profile[1..]
                .iter()
                .all(|r| r.area_fraction == 0.0 && r.hexatic_order.is_none())
        );
    }
}
