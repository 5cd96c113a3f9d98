//! Annuli of a deposit, from its outer edge inward (MODEL.md "Morphology"):
//! the area fraction of each, from the exact area of every disc inside it
//! (a disc that straddles two annuli counts in both, in proportion), so
//! that a crystal never reads above close packing; and the dense ring's
//! inner front `r_in` found from them.

use glam::DVec2;

use std::f64::consts::PI;

/// Area fraction an annulus of width `d_p` must reach to count as dense ring
/// (the same threshold as the inner front of the run's observables).
pub const DENSE_AREA_FRACTION: f64 = 0.3;

/// Area of the part of a disc of radius `a`, centred `d` from the origin,
/// that lies within `radius` of the origin (the lens of two circles).
pub fn disc_within(d: f64, a: f64, radius: f64) -> f64 {
    if radius <= 0.0 || d >= radius + a {
        return 0.0;
    }
    if d + a <= radius {
        return PI * a * a;
    }
    if d + radius <= a {
        return PI * radius * radius;
    }
    // Two circular segments, each from the chord's distance to its centre.
    let x = (d * d + radius * radius - a * a) / (2.0 * d);
    let half_chord = (radius * radius - x * x).max(0.0).sqrt();
    let segment = |r: f64, offset: f64| r * r * half_chord.atan2(offset) - offset * half_chord;
    segment(radius, x) + segment(a, d - x)
}

/// Area of a disc of radius `a`, centred `d` from the origin, between radii
/// `inner` and `outer`.
pub fn disc_between(d: f64, a: f64, inner: f64, outer: f64) -> f64 {
    (disc_within(d, a, outer) - disc_within(d, a, inner)).max(0.0)
}

/// Most annuli kept: a deposit wider than this many diameters (a sparse
/// file of far-apart points) has its innermost annuli lumped into the last.
pub const MAX_ANNULI: usize = 100_000;

/// Disc area per annulus of width `d_p`, from the outermost disc edge inward.
#[derive(Debug, Clone, PartialEq)]
pub struct Annuli {
    /// Outer edge of annulus 0: the outermost disc edge, um from the centre.
    pub outer_um: f64,
    /// Width of each annulus, um (the mean diameter).
    pub width_um: f64,
    /// Disc area inside each annulus, um^2.
    pub area: Vec<f64>,
}

impl Annuli {
    /// The annuli of a deposit around `centre`.
    pub fn of(positions: &[DVec2], radii: &[f64], centre: DVec2) -> Self {
        let width_um = 2.0 * radii.iter().sum::<f64>() / radii.len().max(1) as f64;
        let outer_um = positions
            .iter()
            .zip(radii)
            .map(|(p, r)| (*p - centre).length() + r)
            .fold(0.0, f64::max);
        let count = ((outer_um / width_um).ceil() as usize).clamp(1, MAX_ANNULI);
        let mut annuli = Self {
            outer_um,
            width_um,
            area: vec![0.0; count],
        };
        for (p, &a) in positions.iter().zip(radii) {
            let d = (*p - centre).length();
            // The annuli the disc reaches: those from its outer to its inner edge.
            let first = annuli.index(d + a);
            let last = annuli.index((d - a).max(0.0));
            for k in first..=last {
                let (lo, hi) = annuli.edges(k);
                annuli.area[k] += disc_between(d, a, lo, hi);
            }
        }
        annuli
    }

    /// Inner and outer edge of annulus `k`, um.
    pub fn edges(&self, k: usize) -> (f64, f64) {
        let hi = (self.outer_um - k as f64 * self.width_um).max(0.0);
        (self.inner_edge(k), hi)
    }

    /// Inner edge of annulus `k`, um (the last reaches the centre).
    pub fn inner_edge(&self, k: usize) -> f64 {
        match k + 1 >= self.area.len() {
            true => 0.0,
            false => (self.outer_um - (k + 1) as f64 * self.width_um).max(0.0),
        }
    }

    /// Area fraction of annulus `k`: disc area inside it over its area.
    pub fn area_fraction(&self, k: usize) -> f64 {
        let (lo, hi) = self.edges(k);
        let area = PI * (hi * hi - lo * lo);
        if area > 0.0 { self.area[k] / area } else { 0.0 }
    }

    /// The annulus holding the radius `r` um (clamped to the annuli).
    pub fn index(&self, r: f64) -> usize {
        (((self.outer_um - r) / self.width_um).max(0.0) as usize).min(self.area.len() - 1)
    }

    /// The dense ring: of the unbroken runs of annuli whose area fraction is
    /// at least [`DENSE_AREA_FRACTION`] and which begin in the outer half of
    /// the deposit, the one that holds the most disc area (the outermost of
    /// equals): its first annulus and the inner edge of its last, `r_in`;
    /// `None` if no annulus there is dense. Stragglers beyond the ring leave
    /// the outermost annuli sparse, and a fringe of chains outside it (a
    /// drop whose edge evaporates little) can be a short dense run of its
    /// own; a dense cluster at the centre is no ring.
    pub fn dense_ring(&self) -> Option<(usize, f64)> {
        let dense = |k: usize| self.area_fraction(k) >= DENSE_AREA_FRACTION;
        let outer_half = |k: usize| self.inner_edge(k) >= 0.5 * self.outer_um;
        let mut best: Option<(usize, usize, f64)> = None;
        let mut k = 0;
        while k < self.area.len() && outer_half(k) {
            if !dense(k) {
                k += 1;
                continue;
            }
            let last = (k..self.area.len())
                .take_while(|&j| dense(j))
                .last()
                .expect("k is dense");
            let held: f64 = self.area[k..=last].iter().sum();
            if best.is_none_or(|(_, _, most)| held > most) {
                best = Some((k, last, held));
            }
            k = last + 1;
        }
        best.map(|(first, last, _)| (first, self.inner_edge(last)))
    }

    /// Mean area fraction of annuli `from..to`, weighted by their areas.
    pub fn mean_area_fraction(&self, from: usize, to: usize) -> f64 {
        let (mut disc, mut total) = (0.0, 0.0);
        for k in from..to.min(self.area.len()) {
            let (lo, hi) = self.edges(k);
            disc += self.area[k];
            total += PI * (hi * hi - lo * lo);
        }
        if total > 0.0 { disc / total } else { 0.0 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_disc_is_split_between_annuli_exactly() {
        // Inside, outside, and cut through its centre by a huge circle (half).
        assert!((disc_within(0.0, 1.0, 5.0) - PI).abs() < 1e-12);
        assert_eq!(disc_within(10.0, 1.0, 5.0), 0.0);
        assert!((disc_within(1e6, 1.0, 1e6) - PI / 2.0).abs() < 1e-6);
        // A small circle inside a big disc: its own area.
        assert!((disc_within(0.5, 10.0, 1.0) - PI).abs() < 1e-12);
        // The pieces of a disc over many thin annuli add up to the disc.
        let (d, a) = (20.3, 0.35);
        let total: f64 = (0..100)
            .map(|k| disc_between(d, a, 19.0 + 0.02 * k as f64, 19.0 + 0.02 * (k + 1) as f64))
            .sum();
        assert!((total - PI * a * a).abs() < 1e-9, "{total}");
        // Against a numerical integral of a chord through the disc.
        let inner = 20.3;
        let steps = 200_000;
        let numeric: f64 = (0..steps)
            .map(|k| {
                let r = inner - a + 2.0 * a * (k as f64 + 0.5) / steps as f64;
                // arc length of the circle of radius r inside the disc
                let cos = ((r * r + d * d - a * a) / (2.0 * r * d)).clamp(-1.0, 1.0);
                let arc = 2.0 * r * cos.acos();
                arc * 2.0 * a / steps as f64 * (r >= inner) as u8 as f64
            })
            .sum();
        assert!((disc_between(d, a, inner, 100.0) - numeric).abs() < 1e-6);
    }

    #[test]
    fn the_ring_is_the_heaviest_dense_run_not_a_fringe_outside_it() {
        // A fringe one annulus wide at 40 um, sparse annuli, then a ring five
        // annuli wide at 30-35 um: discs of radius 0.5 on square lattices.
        let lattice = |lo: f64, hi: f64, spacing: f64| -> Vec<DVec2> {
            let n = (hi / spacing).ceil() as i32;
            let mut out = Vec::new();
            for i in -n..=n {
                for j in -n..=n {
                    let p = DVec2::new(i as f64, j as f64) * spacing;
                    if (lo..hi).contains(&p.length()) {
                        out.push(p);
                    }
                }
            }
            out
        };
        let mut points = lattice(39.5, 40.5, 1.0);
        points.extend(lattice(30.0, 35.0, 1.0));
        points.extend(lattice(0.0, 29.0, 4.0));
        let radii = vec![0.5; points.len()];
        let annuli = Annuli::of(&points, &radii, DVec2::ZERO);
        let (first, r_in) = annuli.dense_ring().unwrap();
        assert!((r_in - 30.0).abs() < 1.5, "r_in {r_in}");
        assert!(annuli.inner_edge(first) < 36.0, "first annulus {first}");
    }

    #[test]
    fn a_hexagonal_crystal_never_reads_above_close_packing() {
        // Discs of radius 0.5 touching on a triangular lattice, a patch of
        // radius 40 around the origin.
        let mut points = Vec::new();
        for j in -50..=50 {
            for i in -50..=50 {
                let p = DVec2::new(
                    i as f64 + 0.5 * (j as f64).rem_euclid(2.0),
                    j as f64 * 3f64.sqrt() / 2.0,
                );
                if p.length() <= 40.0 {
                    points.push(p + DVec2::new(0.1234, 0.0567));
                }
            }
        }
        let annuli = Annuli::of(&points, &vec![0.5; points.len()], DVec2::ZERO);
        let close = PI / (2.0 * 3f64.sqrt());
        // Inside the patch (the outermost annuli are cut by its edge).
        let fractions: Vec<f64> = (3..35).map(|k| annuli.area_fraction(k)).collect();
        for f in &fractions {
            assert!(*f <= close + 0.003, "{f} above {close}: {fractions:?}");
        }
        let mean = fractions.iter().sum::<f64>() / fractions.len() as f64;
        assert!((mean - close).abs() < 0.003, "{mean}");
    }
}
