//! The bond-orientational order of each disc (MODEL.md "Morphology"):
//! `|psi6| = |(1/n) sum_j exp(6 i theta_j)|` over its `n` neighbours, the
//! neighbours being its clipped Voronoi neighbours (the discs whose Voronoi
//! cells, clipped to the discs grown to 1.8 times their radius, share an
//! edge with its own). A disc with fewer than [`MIN_NEIGHBOURS`] has no
//! `|psi6|`. A neighbour within a fixed distance would leave a gas's discs
//! one or two bonds, and one bond always scores 1: a random gas at area
//! fraction 0.3 then reads 0.66-0.69; unclipped Voronoi cells at a free
//! edge reach across the empty plane, and a perfect crystal's edge reads
//! 0.6. Where no cell reaches past its grown disc this is freud's `Hexatic`
//! (k = 6, unweighted) over its `Voronoi` neighbour list (checked against
//! freud itself in CI).

use glam::DVec2;

use crate::analysis::neighbours::clipped_voronoi_neighbours;

/// Fewest neighbours that give a disc a `|psi6|`.
pub const MIN_NEIGHBOURS: usize = 2;

/// `exp(6 i theta)` of a bond along the unit vector `u`, as (real,
/// imaginary): `(cos t + i sin t)^6` by repeated multiplication, without
/// trigonometry. A bond and its reverse give the same value.
#[inline]
pub fn sixfold_bond(u: DVec2) -> (f64, f64) {
    let (c, s) = (u.x, u.y);
    let (c2, s2) = (c * c - s * s, 2.0 * c * s);
    let (c3, s3) = (c2 * c - s2 * s, c2 * s + s2 * c);
    (c3 * c3 - s3 * s3, 2.0 * c3 * s3)
}

/// `|psi6|` of every disc of radius `radii[i]` at `positions[i]` (`None`
/// with fewer than [`MIN_NEIGHBOURS`] neighbours).
pub fn hexatic_order(positions: &[DVec2], radii: &[f64]) -> Vec<Option<f64>> {
    let neighbours = clipped_voronoi_neighbours(positions, radii);
    (0..positions.len())
        .map(|i| {
            let bonds = neighbours.of(i);
            if bonds.len() < MIN_NEIGHBOURS {
                return None;
            }
            let (re, im) = bonds.iter().fold((0.0, 0.0), |(re, im), &j| {
                let (r6, i6) = sixfold_bond((positions[j as usize] - positions[i]).normalize());
                (re + r6, im + i6)
            });
            Some((re * re + im * im).sqrt() / bonds.len() as f64)
        })
        .collect()
}

/// The mean of the present values (`None` if none is).
pub fn mean_present(values: impl IntoIterator<Item = Option<f64>>) -> Option<f64> {
    let (total, n) = values
        .into_iter()
        .flatten()
        .fold((0.0, 0usize), |(t, n), v| (t + v, n + 1));
    (n > 0).then(|| total / n as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::Lcg;

    fn lattice(n: usize, square: bool) -> Vec<DVec2> {
        (0..n * n)
            .map(|k| {
                let (i, j) = ((k % n) as f64, (k / n) as f64);
                match square {
                    true => DVec2::new(i, j),
                    false => DVec2::new(i + 0.5 * (j % 2.0), j * 3f64.sqrt() / 2.0),
                }
            })
            .collect()
    }

    /// A random sequential-addition gas of unit discs (radius 0.5) at area
    /// fraction `fraction` in a square of side `side`.
    fn random_gas(fraction: f64, side: f64, seed: u64) -> Vec<DVec2> {
        let mut rng = Lcg(seed);
        let target = (fraction * side * side / (std::f64::consts::PI * 0.25)) as usize;
        let mut gas: Vec<DVec2> = Vec::new();
        while gas.len() < target {
            let p = DVec2::new(rng.next() * side, rng.next() * side);
            if gas.iter().all(|q| (*q - p).length_squared() >= 1.0) {
                gas.push(p);
            }
        }
        gas
    }

    #[test]
    fn a_triangular_lattice_is_ordered_and_a_square_one_is_not() {
        let triangular = lattice(20, false);
        let order = hexatic_order(&triangular, &[0.5; 400]);
        assert!((order[210].unwrap() - 1.0).abs() < 1e-12);
        // A square lattice's Delaunay triangulation adds one diagonal per
        // square (which one is a tie): four bonds at 90 degrees (exp(6 i k
        // pi/2) = +-1, summing to 0) and up to four diagonals, each +-i:
        // |psi6| at most 1/3, far below the crystal's 1.
        let order = hexatic_order(&lattice(20, true), &[0.5; 400]);
        assert!(order[210].unwrap() <= 1.0 / 3.0 + 1e-9, "{:?}", order[210]);
        assert_eq!(hexatic_order(&[DVec2::ZERO], &[0.5]), [None]);
    }

    #[test]
    fn one_bond_gives_no_order_and_a_random_gas_reads_low() {
        // Regression: a disc with one neighbour scored 1, so a dilute gas
        // read |psi6| 0.85-1.0.
        let pair = [DVec2::ZERO, DVec2::X];
        assert_eq!(hexatic_order(&pair, &[0.5; 2]), [None, None]);
        // Random sequential-addition gases at area fractions 0.2 and 0.3
        // (issue 30: at most 0.6 at 0.3; a cut at 1.4 d read 0.66): the
        // clipped cells keep most of a gas's bonds (0.55 at 0.3, 0.59 at
        // 0.2, where a third of the discs keep fewer than 2).
        for (fraction, seed) in [(0.2, 12345), (0.3, 777)] {
            let gas = random_gas(fraction, 60.0, seed);
            let order = hexatic_order(&gas, &vec![0.5; gas.len()]);
            let valued = order.iter().flatten().count() as f64 / gas.len() as f64;
            let mean = mean_present(order).unwrap();
            assert!(mean <= 0.6, "a random gas at {fraction} reads {mean}");
            assert!(
                valued > 0.5,
                "{valued} of the gas at {fraction} has a value"
            );
        }
    }

    /// Mean `|psi6|` and disc count in annuli 2 d_p wide from the outermost
    /// disc edge inward (d_p = 1).
    fn annulus_means(points: &[DVec2], order: &[Option<f64>]) -> Vec<(f64, usize)> {
        let outer = points.iter().map(|p| p.length() + 0.5).fold(0.0, f64::max);
        let mut sums = vec![(0.0, 0usize); (outer / 2.0).ceil() as usize + 1];
        for (p, psi) in points.iter().zip(order) {
            let k = ((outer - p.length()) / 2.0) as usize;
            sums[k].0 += psi.expect("every lattice disc has neighbours");
            sums[k].1 += 1;
        }
        sums.iter()
            .map(|&(t, n)| (t / n.max(1) as f64, n))
            .collect()
    }

    #[test]
    fn a_crystal_reads_as_a_crystal_up_to_its_free_edges() {
        // Regression (issue 30): a perfect triangular lattice of touching
        // unit discs cut to an annulus read |psi6| 0.59 in its outer annulus
        // and 0.62 at the inner hole: the Voronoi cells at a free edge
        // reached across the empty plane (here 0.81 and 0.57). Offset and
        // turned so that no lattice row runs along a cut.
        let turn = DVec2::from_angle(0.3);
        let mut points = Vec::new();
        for j in -60..=60 {
            for i in -60..=60 {
                let p = DVec2::new(
                    i as f64 + 0.5 * (j as f64).rem_euclid(2.0) + 0.137,
                    j as f64 * 3f64.sqrt() / 2.0 + 0.071,
                );
                let p = turn.rotate(p);
                if (12.0..40.0).contains(&p.length()) {
                    points.push(p);
                }
            }
        }
        let order = hexatic_order(&points, &vec![0.5; points.len()]);
        let means = annulus_means(&points, &order);
        let full: Vec<&(f64, usize)> = means.iter().filter(|(_, n)| *n >= 50).collect();
        assert!(full.len() >= 12, "{means:?}");
        for (mean, n) in &full {
            assert!(
                *mean >= 0.95,
                "an annulus of {n} discs reads {mean}: {means:?}"
            );
        }
    }
}
