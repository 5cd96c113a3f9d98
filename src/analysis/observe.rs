//! Observables of one configuration (MODEL.md "What a run measures"): radial
//! density profile, inner ring front, ring packing and hexatic order.

use glam::DVec2;

use crate::model::components::ColourState;
use crate::model::grid::{GridGeometry, Occupancy};

/// Radial density profile: particles per unit area in `bins` equal-width
/// annuli of `rt = r / R` on [0, 1], normalised by `N_p / R^2`. A uniform
/// deposit over the whole disc gives `1 / pi` in every bin.
pub fn radial_profile(
    positions: &[DVec2],
    contact_radius_um: f64,
    bins: usize,
    out: &mut Vec<f64>,
) {
    out.clear();
    out.resize(bins, 0.0);
    for p in positions {
        let rt = p.length() / contact_radius_um;
        let bin = ((rt * bins as f64) as usize).min(bins - 1);
        out[bin] += 1.0;
    }
    let n = positions.len().max(1) as f64;
    let b2 = (bins * bins) as f64;
    for (k, value) in out.iter_mut().enumerate() {
        // Area of annulus k over R^2: pi ((k + 1)^2 - k^2) / bins^2.
        let area = std::f64::consts::PI * (2 * k + 1) as f64 / b2;
        *value /= area * n;
    }
}

/// Area fraction that a ring of width `d_p` must reach to count as deposit.
pub const FRONT_AREA_FRACTION: f64 = 0.3;

/// Inner front `r_in` of the annular deposit, um. Rings of width `d_p = 2 r_p`
/// are cut inward from `R_f(0)`: ring `k` spans `[R_f(0) - (k + 1) d_p, R_f(0) - k d_p)`,
/// so ring 0 is the ring that holds the deposit's outer edge (centres stop on
/// entering the band at `R_f(0) - r_p`, the middle of ring 0; the few centres
/// beyond `R_f(0)` count in ring 0 too). `r_in` is the inner edge of the last
/// ring of the unbroken run, from the outside, whose area fraction of non-green
/// particles (count x `pi r_p^2` / ring area) is at least 0.3; `R_f(0)` if ring 0
/// is below that. `scratch` is reused.
pub fn inner_front(
    positions: &[DVec2],
    states: &[ColourState],
    initial_fixing_radius_um: f64,
    particle_radius_um: f64,
    scratch: &mut Vec<u32>,
) -> f64 {
    let dp = 2.0 * particle_radius_um;
    let outer = initial_fixing_radius_um;
    let rings = (outer / dp).ceil() as usize;
    scratch.clear();
    scratch.resize(rings, 0);
    for (p, s) in positions.iter().zip(states) {
        if *s == ColourState::Green {
            continue;
        }
        let k = ((outer - p.length()) / dp).max(0.0) as usize;
        if k < rings {
            scratch[k] += 1;
        }
    }
    let disc_area = std::f64::consts::PI * particle_radius_um * particle_radius_um;
    let mut front = initial_fixing_radius_um;
    for (k, &count) in scratch.iter().enumerate() {
        let r_hi = outer - k as f64 * dp;
        let r_lo = (r_hi - dp).max(0.0);
        let area = std::f64::consts::PI * (r_hi * r_hi - r_lo * r_lo);
        if count as f64 * disc_area / area < FRONT_AREA_FRACTION {
            break;
        }
        front = r_lo;
    }
    front
}

/// Area fraction of the particles with `r >= r_in` over the annulus from `r_in`
/// to the outermost disc edge; `None` if no particle lies there.
pub fn ring_packing_fraction(
    positions: &[DVec2],
    particle_radius_um: f64,
    inner_front_um: f64,
) -> Option<f64> {
    let mut count = 0usize;
    let mut outermost: f64 = 0.0;
    for p in positions {
        let r = p.length();
        if r >= inner_front_um {
            count += 1;
            outermost = outermost.max(r + particle_radius_um);
        }
    }
    if count == 0 {
        return None;
    }
    let area = std::f64::consts::PI * (outermost * outermost - inner_front_um * inner_front_um);
    Some(count as f64 * std::f64::consts::PI * particle_radius_um * particle_radius_um / area)
}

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

/// Mean hexatic order `|psi6|` of the particles with `r >= r_in`: for each,
/// `|(1/n) sum_j exp(6 i theta_j)|` over its `n >= 1` neighbours within
/// `1.4 d_p`; particles without neighbours are left out. `None` if none counts.
pub fn mean_ring_hexatic_order(
    grid: &GridGeometry,
    neighbours: &impl Occupancy,
    positions: &[DVec2],
    particle_radius_um: f64,
    inner_front_um: f64,
) -> Option<f64> {
    let reach = 1.4 * 2.0 * particle_radius_um;
    let mut total = 0.0;
    let mut counted = 0usize;
    for (i, p) in positions.iter().enumerate() {
        if p.length() < inner_front_um {
            continue;
        }
        let (mut re, mut im, mut n) = (0.0, 0.0, 0u32);
        grid.for_each_within(neighbours, i as u32, *p, reach, |_, offset| {
            let (r6, i6) = sixfold_bond(offset / offset.length());
            re += r6;
            im += i6;
            n += 1;
        });
        if n > 0 {
            total += (re * re + im * im).sqrt() / n as f64;
            counted += 1;
        }
    }
    (counted > 0).then(|| total / counted as f64)
}

/// Per-state counts.
pub fn state_counts(states: &[ColourState]) -> [u64; 4] {
    let mut counts = [0u64; 4];
    for s in states {
        counts[*s as usize] += 1;
    }
    counts
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::components::Position;

    #[test]
    fn uniform_points_give_one_over_pi() {
        // A fine square lattice over the unit disc.
        let mut pts = Vec::new();
        let n = 400;
        for i in 0..n {
            for j in 0..n {
                let p = DVec2::new(
                    (i as f64 + 0.5) / n as f64 * 2.0 - 1.0,
                    (j as f64 + 0.5) / n as f64 * 2.0 - 1.0,
                );
                if p.length() < 1.0 {
                    pts.push(p);
                }
            }
        }
        let mut profile = Vec::new();
        radial_profile(&pts, 1.0, 10, &mut profile);
        for (k, v) in profile.iter().enumerate() {
            assert!(
                (v - 1.0 / std::f64::consts::PI).abs() < 0.01,
                "bin {k}: {v}"
            );
        }
    }

    #[test]
    fn hexagonal_lattice_has_unit_order_and_dense_ring_is_found() {
        let rp = 0.5;
        let mut grid = crate::model::grid::CellGrid::new(30.0, rp);
        let mut positions = Vec::new();
        for i in -30i32..=30 {
            for j in -30i32..=30 {
                let p = DVec2::new(
                    i as f64 + 0.5 * (j & 1) as f64,
                    j as f64 * 3f64.sqrt() / 2.0,
                );
                if p.length() < 20.0 {
                    assert!(grid.insert(positions.len() as u32, p));
                    positions.push(p);
                }
            }
        }
        let states = vec![ColourState::Red; positions.len()];
        let column: Vec<Position> = positions.iter().map(|p| Position(*p)).collect();
        let view = grid.view(&column, &states, &[]);
        let interior =
            mean_ring_hexatic_order(grid.geometry(), &view, &positions, rp, 0.0).unwrap();
        assert!(interior > 0.9, "{interior}");
        let mut scratch = Vec::new();
        // A dense deposit out to r = 20 = R_f(0): the front reaches the axis.
        let front = inner_front(&positions, &states, 20.0, rp, &mut scratch);
        assert!(front < 1.0, "{front}");
        let green = vec![ColourState::Green; positions.len()];
        assert_eq!(
            inner_front(&positions, &green, 20.0, rp, &mut scratch),
            20.0
        );
        let packing = ring_packing_fraction(&positions, rp, 10.0).unwrap();
        assert!((packing - 0.9069).abs() < 0.06, "{packing}");
    }
}
