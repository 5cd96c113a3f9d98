//! What the tasks of a sweep record beside the particles they move: the
//! systems' tally and the engine's own record of each domain's moves, lent
//! to a sweep and summed after it.

use super::Domains;

/// What one domain's updates did during the current sweep, as the systems
/// count it (summed over domains after the sweep: sums and maxima, so the
/// order does not matter).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DomainTally {
    /// Accepted moves plus state changes.
    pub changes: u64,
    /// Moves split into sub-steps.
    pub substepped_moves: u64,
    /// Sub-stepped moves that stopped early in the fixing band.
    pub band_stops: u64,
    /// Accepted capillary jumps.
    pub capillary_jumps: u64,
    /// Green, then yellow, particles adsorbed onto the substrate (now red).
    pub adsorbed: [u64; 2],
    /// Square of the largest displacement asked for, um^2.
    pub largest_displacement_squared_um2: f64,
}

impl DomainTally {
    /// Adds `other` to this tally (sums, and the larger maximum).
    pub fn merge(&mut self, other: &Self) {
        self.changes += other.changes;
        self.substepped_moves += other.substepped_moves;
        self.band_stops += other.band_stops;
        self.capillary_jumps += other.capillary_jumps;
        self.adsorbed[0] += other.adsorbed[0];
        self.adsorbed[1] += other.adsorbed[1];
        self.largest_displacement_squared_um2 = self
            .largest_displacement_squared_um2
            .max(other.largest_displacement_squared_um2);
    }
}

/// One task's side outputs of a sweep: the systems' tally and what the
/// engine itself records of its moves (which no system may write: they
/// decide the certificates' drift and whether the grouping still holds).
/// Each task fills its own; they are merged after the sweep.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct SweepRecord {
    /// What the systems counted.
    pub(crate) tally: DomainTally,
    /// Longest accepted move of the sweep, um (for the clearance certificates).
    pub(crate) longest_move_um: f64,
    /// A particle ended a move beyond its home domain's allowance.
    pub(crate) left_home: bool,
    /// A capillary jump landed: certificates around it are to be dropped.
    pub(crate) landed: bool,
}

impl SweepRecord {
    /// Adds `other` to this record (sums, maxima, any).
    pub(crate) fn merge(&mut self, other: &Self) {
        self.tally.merge(&other.tally);
        self.longest_move_um = self.longest_move_um.max(other.longest_move_um);
        self.left_home |= other.left_home;
        self.landed |= other.landed;
    }
}

/// What a sweep borrows of the decomposition to write: each domain's
/// record, and each row's flag of a capillary landing (kept: no allocation
/// in a tick).
#[derive(Debug, Clone, Default)]
pub(crate) struct SweepScratch {
    /// Each domain's record of the current sweep.
    pub(crate) records: Vec<SweepRecord>,
    /// Each row's flag: it landed by a capillary jump in this sweep.
    pub(crate) landed: Vec<bool>,
}

impl Domains {
    /// Lends the per-domain records (all cleared) and the landing flags
    /// (all down) to a sweep; [`Self::close_sweep`] takes them back.
    pub(crate) fn take_scratch(&mut self) -> SweepScratch {
        std::mem::take(&mut self.scratch)
    }

    /// The longest move of domain `d` and its neighbours in `records`, um.
    pub(crate) fn longest_move_around(&self, records: &[SweepRecord], d: usize) -> f64 {
        self.neighbourhood(d)
            .map(|k| records[k].longest_move_um)
            .fold(0.0, f64::max)
    }

    /// Takes back what [`Self::take_scratch`] lent (the landing flags
    /// down again): the sum of the records, the grouping dropped if a
    /// particle left its home's allowance, the records cleared for the next
    /// sweep.
    pub(crate) fn close_sweep(&mut self, mut scratch: SweepScratch) -> SweepRecord {
        let mut total = SweepRecord::default();
        for record in scratch.records.iter_mut() {
            total.merge(record);
            *record = SweepRecord::default();
        }
        if total.left_home {
            self.grouped = None;
        }
        debug_assert!(!scratch.landed.contains(&true));
        self.scratch = scratch;
        total
    }
}
