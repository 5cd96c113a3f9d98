//! How far apart touching discs really are (MODEL.md "Morphology", the
//! contact rule): the first peak of the pair distribution of `s = |p_i -
//! p_j| / (r_i + r_j)`. In a simulated deposit it is a spike just below 1;
//! located particles spread it by their localisation error, and a contact
//! factor inside the peak cuts touching pairs apart. The peak's position and
//! width give a factor that keeps them: its upper edge.

use glam::DVec2;

use crate::analysis::neighbours::for_each_pair_within;

/// Bins of `s` over [`S_RANGE`].
const BINS: usize = 500;

/// The range of `s` examined.
const S_RANGE: (f64, f64) = (0.5, 1.5);

/// The first peak of the pair distribution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactPeak {
    /// Where the peak is, in `r_i + r_j`.
    pub mode: f64,
    /// Its spread, in `r_i + r_j`: the root-mean-square distance from the
    /// mode of the pairs below it (within 0.2). Touching discs are never
    /// closer than contact, so those pairs are contacts moved by the
    /// localisation error alone; above the mode, contacts mix with near
    /// contacts and the shoulder would mislead.
    pub width: f64,
    /// The contact factor at its upper edge, `mode + 3 width` (at least the
    /// run's 1.02).
    pub suggested_factor: f64,
}

impl ContactPeak {
    /// Whether `factor` cuts into the peak (below `mode + 2 width`), so that
    /// touching pairs are counted apart.
    pub fn cuts(&self, factor: f64) -> bool {
        factor < self.mode + 2.0 * self.width
    }
}

/// The first peak of the pair distribution of a deposit: the highest bin of
/// `s` in [0.8, 1.2], pairs counted per unit `s` (in a 2D packing the number
/// of pairs at a distance grows with it, so the counts are divided by `s`),
/// and its width from below; `None` with fewer than 10 pairs there.
pub fn contact_peak(positions: &[DVec2], radii: &[f64]) -> Option<ContactPeak> {
    let largest = radii.iter().copied().fold(0.0, f64::max);
    let mut counts = [0.0f64; BINS];
    let step = (S_RANGE.1 - S_RANGE.0) / BINS as f64;
    for_each_pair_within(positions, S_RANGE.1 * 2.0 * largest, |i, j, d2| {
        let s = d2.sqrt() / (radii[i] + radii[j]);
        if (S_RANGE.0..S_RANGE.1).contains(&s) {
            let k = ((s - S_RANGE.0) / step) as usize;
            counts[k.min(BINS - 1)] += 1.0 / s;
        }
    });
    let centre = |k: usize| S_RANGE.0 + (k as f64 + 0.5) * step;
    let window: Vec<usize> = (0..BINS)
        .filter(|&k| (0.8..=1.2).contains(&centre(k)))
        .collect();
    if window.iter().map(|&k| counts[k]).sum::<f64>() < 10.0 {
        return None;
    }
    let top = *window
        .iter()
        .max_by(|&&a, &&b| counts[a].total_cmp(&counts[b]))
        .expect("a non-empty window");
    let mode = centre(top);
    let (mut squares, mut pairs) = (0.0, 0.0);
    for k in (0..top).filter(|&k| centre(k) >= mode - 0.2) {
        // Back to raw pair counts (the 1/s weight undone).
        let n = counts[k] * centre(k);
        squares += n * (centre(k) - mode).powi(2);
        pairs += n;
    }
    let width = match pairs > 0.0 {
        true => (squares / pairs).sqrt().max(0.5 * step),
        false => 0.5 * step,
    };
    Some(ContactPeak {
        mode,
        width,
        suggested_factor: (mode + 3.0 * width).max(crate::analysis::morphology::CONTACT_FACTOR),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A triangular crystal of unit spacing (discs of radius 0.5) whose
    /// centres are displaced by up to `noise` along each axis.
    fn crystal(noise: f64) -> Vec<DVec2> {
        let mut state = 99u64;
        let mut uniform = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        (0..2500)
            .map(|k| {
                let (i, j) = ((k % 50) as f64, (k / 50) as f64);
                DVec2::new(i + 0.5 * (j % 2.0), j * 3f64.sqrt() / 2.0)
                    + 2.0 * noise * DVec2::new(uniform(), uniform())
            })
            .collect()
    }

    #[test]
    fn the_peak_follows_the_localisation_error() {
        let exact = contact_peak(&crystal(0.0), &[0.5; 2500]).unwrap();
        assert!((exact.mode - 1.0).abs() <= 0.002, "{exact:?}");
        assert_eq!(
            exact.suggested_factor, 1.02,
            "the run's rule for exact contacts"
        );
        let noisy = contact_peak(&crystal(0.02), &[0.5; 2500]).unwrap();
        // A displacement uniform in +-0.02 per axis spreads a bond's length
        // by about 0.016 (sd): the suggestion clears the peak, 1.02 does not.
        assert!((noisy.width - 0.016).abs() < 0.006, "{noisy:?}");
        assert!(
            noisy.cuts(1.02) && !noisy.cuts(noisy.suggested_factor),
            "{noisy:?}"
        );
        assert!(
            noisy.suggested_factor > 1.03 && noisy.suggested_factor < 1.1,
            "{noisy:?}"
        );
    }
}
