//! The bond-orientational order of each disc (MODEL.md "Morphology"):
//! `|psi6| = |(1/n) sum_j exp(6 i theta_j)|` over its `n` neighbours, the
//! neighbours being its Voronoi neighbours (the discs whose Voronoi cells
//! share an edge with its own: its Delaunay neighbours). A disc with fewer
//! than [`MIN_NEIGHBOURS`] has no `|psi6|`. A neighbour within a fixed
//! distance would leave a gas's discs one or two bonds, and one bond always
//! scores 1: a random gas at area fraction 0.2 then reads 0.6-1.0; with
//! Voronoi neighbours it reads 0.37 and a crystal 1. This is freud's
//! `Hexatic` (k = 6, unweighted) over its `Voronoi` neighbour list (checked
//! against freud itself in CI).

use glam::DVec2;

use crate::analysis::neighbours::delaunay_neighbours;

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

/// `|psi6|` of every disc (`None` with fewer than [`MIN_NEIGHBOURS`]
/// neighbours).
pub fn hexatic_order(positions: &[DVec2]) -> Vec<Option<f64>> {
    let neighbours = delaunay_neighbours(positions);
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

    #[test]
    fn a_triangular_lattice_is_ordered_and_a_square_one_is_not() {
        let triangular = lattice(20, false);
        let order = hexatic_order(&triangular);
        assert!((order[210].unwrap() - 1.0).abs() < 1e-12);
        // A square lattice's Delaunay triangulation adds one diagonal per
        // square (which one is a tie): four bonds at 90 degrees (exp(6 i k
        // pi/2) = +-1, summing to 0) and up to four diagonals, each +-i:
        // |psi6| at most 1/3, far below the crystal's 1.
        let order = hexatic_order(&lattice(20, true));
        assert!(order[210].unwrap() <= 1.0 / 3.0 + 1e-9, "{:?}", order[210]);
        assert_eq!(hexatic_order(&[DVec2::ZERO]), [None]);
    }

    #[test]
    fn one_bond_gives_no_order_and_a_random_gas_reads_low() {
        // Regression: a disc with one neighbour scored 1, so a dilute gas
        // read |psi6| 0.85-1.0.
        let pair = [DVec2::ZERO, DVec2::X];
        assert_eq!(hexatic_order(&pair), [None, None]);
        // A random sequential-addition gas at area fraction 0.2.
        let mut rng_state = 12345u64;
        let mut uniform = || {
            rng_state = rng_state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (rng_state >> 11) as f64 / (1u64 << 53) as f64
        };
        let side = 60.0;
        let target = (0.2 * side * side / (std::f64::consts::PI * 0.25)) as usize;
        let mut gas: Vec<DVec2> = Vec::new();
        while gas.len() < target {
            let p = DVec2::new(uniform() * side, uniform() * side);
            if gas.iter().all(|q| (*q - p).length() >= 1.0) {
                gas.push(p);
            }
        }
        let gas_order = mean_present(hexatic_order(&gas)).unwrap();
        assert!(gas_order < 0.45, "a random gas reads {gas_order}");
    }
}
