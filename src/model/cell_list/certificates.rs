//! Clearance certificates (see the module docs of [`super`]): a scan that
//! accepts a move certifies a free margin, and later short moves inside it skip
//! the scan.

use glam::DVec2;

use super::*;

impl CellList {
    /// Starts a diffusion or advection sweep (each particle moves at most once in it).
    #[inline]
    pub fn begin_sweep(&mut self) {
        self.drift_um += self.sweep_longest_um;
        self.sweep_longest_um = 0.0;
    }

    /// Whether particle `index` can move by `length_um` without a scan: its
    /// certificate still covers its own travel, the step and everybody's drift.
    #[inline]
    pub fn certified_free(&self, index: u32, length_um: f64) -> bool {
        let i = index as usize;
        let drift = self.drift_um + self.sweep_longest_um - self.certified_at_drift_um[i];
        self.travel_um[i] + length_um + drift < self.clearance_um[i]
    }

    /// Records a move of `length_um` made under a certificate.
    #[inline]
    pub fn note_certified_move(&mut self, index: u32, length_um: f64) {
        self.travel_um[index as usize] += length_um;
        self.sweep_longest_um = self.sweep_longest_um.max(length_um);
    }

    /// Records a scanned move of `length_um` (0 when it was rejected) and the
    /// clearance the scan certified at the particle's (new) position.
    #[inline]
    pub fn note_scanned_move(&mut self, index: u32, length_um: f64, clearance_um: f64) {
        let i = index as usize;
        self.sweep_longest_um = self.sweep_longest_um.max(length_um);
        self.clearance_um[i] = clearance_um;
        // The whole current sweep counts as "since the certificate": others may
        // still move in it, by up to its longest move, which the drift of the
        // completed sweeps does not hold yet.
        self.certified_at_drift_um[i] = self.drift_um;
        self.travel_um[i] = 0.0;
    }

    /// Drops the certificates of every particle within `radius_um` of `centre`
    /// (after a capillary jump landed there), and of `index` itself.
    pub fn clear_certificates_near(&mut self, index: u32, centre: DVec2, radius_um: f64) {
        self.clearance_um[index as usize] = 0.0;
        let mut near = [0u32; 64];
        let mut count = 0;
        self.for_each_within(index, centre, radius_um, |other, _| {
            if count < near.len() {
                near[count] = other;
            }
            count += 1;
        });
        if count > near.len() {
            // Cannot happen for hard discs in a disc of radius 4 r_p; be safe anyway.
            self.clearance_um.iter_mut().for_each(|c| *c = 0.0);
            return;
        }
        for &other in &near[..count] {
            self.clearance_um[other as usize] = 0.0;
        }
    }
}
