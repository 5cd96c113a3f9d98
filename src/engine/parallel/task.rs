//! One domain's share of a sweep, [`DomainTask`]: every update of a moving
//! system goes through it. It writes only rows it handed out as
//! [`OwnRow`]s, reads only those and the [`SeenRow`]s its scans found
//! within the declared reach, and records what it did in its own
//! [`SweepRecord`] (merged after the sweep).

use std::ops::Range;
use std::sync::atomic::Ordering;

use glam::DVec2;

use super::rows::{OwnRow, OwnRows, SeenRow};
use super::view::SweepView;
use crate::engine::clearance::{self, NO_CERTIFICATE, NO_PARTNER};
use crate::engine::domains::{DomainTally, Domains, SweepRecord};
use crate::engine::grid::{Blocker, Candidate, EMPTY, GridGeometry, Occupancy, Scan};
use crate::model::components::ColourState;

/// Which rows the tasks running beside a task own (rows it may not read).
pub(super) enum Beside<'t> {
    /// The rows of this colour's domains (contiguous: domains are numbered
    /// colour by colour), in a sweep of the domains' colours.
    Rows(Range<usize>),
    /// The domains of the other blocks of colour `colour`, in a sweep of
    /// blocks of `block x block` domains; this task's block is `of`.
    Blocks {
        /// The decomposition.
        domains: &'t Domains,
        /// The blocks' side, in domains.
        block: usize,
        /// This task's block.
        of: usize,
        /// The colour of the blocks running.
        colour: usize,
    },
}

/// What a particle's clearance certificate says of a move
/// ([`DomainTask::certified_outcome`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CertifiedOutcome {
    /// The certificate does not cover the move (or there is none, or its
    /// partner is a row this task may not read): a scan decides.
    Uncovered,
    /// The certificate covers the move, and nothing blocks it.
    Free,
    /// The certificate covers the move, and its partner blocks it.
    Blocked(Blocker),
}

/// An own row's index in the certificate columns, checked against the row
/// count when the certificates exist ([`DomainTask::certificate_slot`]).
#[derive(Clone, Copy)]
struct CertificateSlot(usize);

/// One domain's share of a sweep.
pub struct DomainTask<'t, 'a> {
    pub(super) view: &'t SweepView<'a>,
    pub(super) rows: Range<usize>,
    /// What this domain's updates did.
    pub(super) record: &'t mut SweepRecord,
    /// The home square widened by the allowance.
    pub(super) home: (DVec2, DVec2),
    /// Longest move of the colours already swept in this sweep, um.
    pub(super) earlier_longest_um: f64,
    /// Drift bound of the completed sweeps, um.
    pub(super) completed_drift_um: f64,
    /// Whether other domains' tasks run at the same time as this one.
    pub(super) concurrent: bool,
    /// Square of the declared reach (with a rounding margin), um^2: how far
    /// from its particle an update may look or move when `concurrent`.
    pub(super) reach_squared_um2: f64,
    /// The region this task may write, debug builds' check: the home
    /// square widened by twice the allowance.
    pub(super) region: (DVec2, DVec2),
    /// Who runs beside this task, when `concurrent`.
    pub(super) beside: Beside<'t>,
}

impl<'t> DomainTask<'t, '_> {
    /// The rows of the domain, in sweep order: the only rows it may write.
    pub fn rows(&self) -> OwnRows<'t> {
        OwnRows::new(self.rows.clone())
    }

    /// What this domain's updates did (the systems' counters).
    #[inline]
    pub fn tally(&mut self) -> &mut DomainTally {
        &mut self.record.tally
    }

    /// Refuses, in a concurrent sweep, a point farther from particle `row`
    /// than the declared reach: what lies beyond may belong to a domain
    /// running at the same time (a panic before the access, never a race).
    #[inline]
    fn within_reach(&self, row: OwnRow<'t>, point: DVec2) {
        if self.concurrent {
            let d2 = (point - self.view.position(row.raw())).length_squared();
            assert!(
                d2 <= self.reach_squared_um2,
                "row {}: an update {:.3} um from its particle, beyond the sweep's declared reach {:.3} um",
                row.index(),
                d2.sqrt(),
                self.reach_squared_um2.sqrt()
            );
        }
    }

    /// Whether row `row` (a stored partner, not a scan's find) is one no
    /// task running beside this one writes. The sequential sweep's answer
    /// (one flag) and an own row's are inlined into every move; the rows
    /// beside are looked up out of line.
    #[inline(always)]
    fn may_read(&self, row: u32) -> bool {
        !self.concurrent || self.rows.contains(&(row as usize)) || self.not_beside(row)
    }

    /// Whether no task running beside this one owns row `row` (not one of
    /// this task's): the concurrent half of [`may_read`](Self::may_read).
    #[inline(never)]
    fn not_beside(&self, row: u32) -> bool {
        let row = row as usize;
        match &self.beside {
            Beside::Rows(rows) => !rows.contains(&row),
            Beside::Blocks {
                domains,
                block,
                of,
                colour,
            } => {
                let b = domains.block_of_domain(domains.domain_of_row(row), *block);
                b == *of || domains.block_colour(b, *block) != *colour
            }
        }
    }

    /// Debug builds: `point` lies in this task's region (module docs).
    #[inline]
    fn debug_check_region(&self, point: DVec2) {
        let (lo, hi) = self.region;
        debug_assert!(
            !self.concurrent || (point.cmpge(lo).all() && point.cmplt(hi).all()),
            "a write at {point} outside the domain's region {lo}..{hi}"
        );
    }

    /// What overlaps a disc of particle `row` at `trial` (ignoring row
    /// `ignore`), as [`GridGeometry::blocker`].
    #[inline]
    pub fn blocker(
        &self,
        row: OwnRow<'t>,
        ignore: impl Into<SeenRow<'t>>,
        trial: DVec2,
    ) -> Option<Blocker> {
        if self.grid().sized() {
            self.blocker_as::<true>(row, ignore, trial)
        } else {
            self.blocker_as::<false>(row, ignore, trial)
        }
    }

    /// [`blocker`](Self::blocker) in a grid known to be of several sizes or of one.
    #[inline]
    pub fn blocker_as<const SIZED: bool>(
        &self,
        row: OwnRow<'t>,
        ignore: impl Into<SeenRow<'t>>,
        trial: DVec2,
    ) -> Option<Blocker> {
        self.within_reach(row, trial);
        let ignore = ignore.into().raw();
        self.view
            .grid
            .blocker_as::<SIZED>(self.view, row.raw(), ignore, trial)
    }

    /// The overlap scan of particle `row` at `trial`, as [`GridGeometry::scan_as`].
    #[inline]
    pub fn scan_as<const SIZED: bool>(&self, row: OwnRow<'t>, trial: DVec2, cap_um: f64) -> Scan {
        self.within_reach(row, trial);
        self.view
            .grid
            .scan_as::<SIZED>(self.view, row.raw(), trial, cap_um)
    }

    /// The discs that could block particle `row` on its way to `to`, as
    /// [`GridGeometry::gather_along`] (from the particle's position).
    #[inline]
    pub fn gather_along(&self, row: OwnRow<'t>, to: DVec2, out: &mut [Candidate]) -> Option<usize> {
        self.within_reach(row, to);
        let from = self.view.position(row.raw());
        self.view
            .grid
            .gather_along(self.view, row.raw(), (from, to), out)
    }

    /// The nearest particle to particle `row` within `reach_um` whose state
    /// `accept` takes, as [`GridGeometry::nearest_within`]: a row seen
    /// within the reach, which the task may read.
    #[inline]
    pub fn nearest_within(
        &self,
        row: OwnRow<'t>,
        reach_um: f64,
        accept: impl Fn(ColourState) -> bool,
    ) -> Option<(SeenRow<'t>, f64)> {
        assert!(
            !self.concurrent || reach_um * reach_um <= self.reach_squared_um2,
            "a search of {reach_um} um, beyond the sweep's declared reach"
        );
        let centre = self.view.position(row.raw());
        self.view
            .grid
            .nearest_within(self.view, row.raw(), centre, reach_um, accept)
            .map(|(found, d)| (SeenRow::new(found), d))
    }

    /// The grid's geometry.
    pub fn grid(&self) -> &GridGeometry {
        &self.view.grid
    }

    /// Centre of the particle in `row`, um.
    #[inline]
    pub fn position(&self, row: impl Into<SeenRow<'t>>) -> DVec2 {
        self.view.position(row.into().raw())
    }

    /// State of the particle in `row`.
    #[inline]
    pub fn state(&self, row: impl Into<SeenRow<'t>>) -> ColourState {
        self.view.state(row.into().raw())
    }

    /// Species index of the particle in `row` (0 with one species).
    #[inline]
    pub fn species(&self, row: impl Into<SeenRow<'t>>) -> usize {
        self.view.species(row.into().raw())
    }

    /// Debug builds: `row` is this task's (the token says so).
    #[inline]
    fn debug_own(&self, row: OwnRow<'t>) {
        debug_assert!(
            self.rows.contains(&row.index()),
            "row {row:?} is not this domain's"
        );
    }

    /// Sets the state of this domain's particle `row`.
    #[inline]
    pub fn set_state(&mut self, row: OwnRow<'t>, state: ColourState) {
        self.debug_own(row);
        assert!(row.index() < self.view.rows);
        // SAFETY: an own row (the token); no other task touches it.
        unsafe { *self.view.states.add(row.index()) = state };
    }

    /// Moves this domain's particle `row` from `from` (its position) to `to`,
    /// `length_um` away, in the columns and the grid, and records the move.
    #[inline]
    pub fn move_to(&mut self, row: OwnRow<'t>, from: DVec2, to: DVec2, length_um: f64) {
        self.debug_own(row);
        debug_assert_eq!(from, self.position(row), "row {row:?} moved from elsewhere");
        self.within_reach(row, to);
        self.debug_check_region(to);
        let (old, new) = (self.view.grid.cell_of(from), self.view.grid.cell_of(to));
        let index = row.index();
        assert!(index < self.view.rows);
        if old != new {
            assert!(new < self.view.cell_count && old < self.view.cell_count);
            // SAFETY: the cells of an own particle's old and new positions lie
            // in this domain's region; no other task touches them.
            unsafe {
                debug_assert_eq!(*self.view.cells.add(old), row.raw() + 1);
                debug_assert_eq!(*self.view.cells.add(new), EMPTY, "cell taken: overlap");
                *self.view.cells.add(old) = EMPTY;
                *self.view.cells.add(new) = row.raw() + 1;
                (*self.view.bits.add(old / 64)).fetch_and(!(1u64 << (old % 64)), Ordering::Relaxed);
                (*self.view.bits.add(new / 64)).fetch_or(1u64 << (new % 64), Ordering::Relaxed);
            }
        }
        // SAFETY: an own row (the token), in bounds (checked above).
        unsafe { (*self.view.positions.add(index)).0 = to };
        // Not `f64::max`: its NaN rules cost a blend on every move.
        if length_um > self.record.longest_move_um {
            self.record.longest_move_um = length_um;
        }
        self.note_home(to);
    }

    /// Moves this domain's particle `row`, which is in no cell (a particle
    /// aloft, passing over: MODEL.md "Passing over"), from `from` to `to`:
    /// its position alone. Nothing in the grid can meet it, so the move is
    /// neither checked nor counted in the certificates' drift.
    #[inline]
    pub fn move_aloft(&mut self, row: OwnRow<'t>, from: DVec2, to: DVec2) {
        self.debug_own(row);
        debug_assert_eq!(from, self.position(row), "row {row:?} moved from elsewhere");
        self.within_reach(row, to);
        self.debug_check_region(to);
        let index = row.index();
        assert!(index < self.view.rows);
        #[cfg(debug_assertions)]
        {
            let cell = self.view.grid.cell_of(from);
            assert!(cell < self.view.cell_count);
            // SAFETY: in bounds (checked); the cell of an own particle's
            // position lies in this domain's region, and is only read.
            let occupant = unsafe { *self.view.cells.add(cell) };
            debug_assert_ne!(occupant, row.raw() + 1, "row {row:?} is in the grid");
        }
        // SAFETY: an own row (the token), in bounds (checked above).
        unsafe { (*self.view.positions.add(index)).0 = to };
        self.note_home(to);
    }

    /// Records whether `to` lies outside this domain's home square.
    #[inline]
    fn note_home(&mut self, to: DVec2) {
        let (lo, hi) = self.home;
        if !(to.cmpge(lo).all() && to.cmplt(hi).all()) {
            self.record.left_home = true;
        }
    }
}

/// The clearance certificates of the task's rows.
impl<'t> DomainTask<'t, '_> {
    /// Everybody's drift bound for a move of this domain now, um.
    #[inline]
    fn drift_now(&self) -> f64 {
        self.completed_drift_um + self.earlier_longest_um.max(self.record.longest_move_um)
    }

    /// The slot of own row `row` in the certificate columns, if the world
    /// keeps certificates: the row checked once against the row count for
    /// the reads and writes of its certificate that follow.
    #[inline(always)]
    fn certificate_slot(&self, row: OwnRow<'t>) -> Option<CertificateSlot> {
        if self.view.budgets.is_null() {
            return None;
        }
        assert!(row.index() < self.view.rows);
        Some(CertificateSlot(row.index()))
    }

    #[inline(always)]
    fn budget(&self, slot: CertificateSlot) -> f64 {
        // SAFETY: in bounds (the slot); an own row's budget, which only this
        // task writes during the sweep.
        unsafe { *self.view.budgets.add(slot.0) }
    }

    /// The partner column of a slot (the view makes the partners with the
    /// budgets, of the same length).
    #[inline(always)]
    fn partner(&self, slot: CertificateSlot) -> u32 {
        // SAFETY: in bounds (the slot); an own row's partner, which only
        // this task writes.
        unsafe { *self.view.partners.add(slot.0) }
    }

    #[inline(always)]
    fn set_certificate(&mut self, row: OwnRow<'t>, budget: f64, partner: u32) {
        if let Some(slot) = self.certificate_slot(row) {
            // SAFETY: in bounds (the slot); an own row (the token).
            unsafe {
                *self.view.budgets.add(slot.0) = budget;
                *self.view.partners.add(slot.0) = partner;
            }
        }
    }

    /// What particle `row`'s certificate says of a move to `trial`, at
    /// squared distance `length_squared_um2`: the exact outcome of the
    /// move when the certificate covers it, otherwise that a scan decides.
    pub fn certified_outcome(
        &self,
        row: OwnRow<'t>,
        trial: DVec2,
        length_squared_um2: f64,
    ) -> CertifiedOutcome {
        if self.grid().sized() {
            self.certified_outcome_as::<true>(row, trial, length_squared_um2)
        } else {
            self.certified_outcome_as::<false>(row, trial, length_squared_um2)
        }
    }

    /// [`certified_outcome`](Self::certified_outcome) in a grid known to be
    /// of several sizes (`SIZED`) or of one. Always inlined: it decides
    /// most moves, and as a call of its own (5.2 M calls in the 500-tick
    /// ADC of BENCHMARKS.md) it cost 4% of the step's instructions.
    #[inline(always)]
    pub fn certified_outcome_as<const SIZED: bool>(
        &self,
        row: OwnRow<'t>,
        trial: DVec2,
        length_squared_um2: f64,
    ) -> CertifiedOutcome {
        // No certificates: a scan decides.
        let Some(slot) = self.certificate_slot(row) else {
            return CertifiedOutcome::Uncovered;
        };
        if !clearance::covers_squared(self.budget(slot), length_squared_um2, self.drift_now()) {
            return CertifiedOutcome::Uncovered;
        }
        let partner = self.partner(slot);
        if partner == NO_PARTNER {
            return CertifiedOutcome::Free;
        }
        // A partner a task beside this one owns cannot be read: a scan
        // decides instead (never in a valid run: a certificate's partner is
        // within the scan's reach of its particle).
        if !self.may_read(partner) {
            return CertifiedOutcome::Uncovered;
        }
        let d2 = (self.view.position(partner) - trial).length_squared();
        let grid = &self.view.grid;
        let contact_squared = grid.contact_squared_between::<SIZED>(self.view, row.raw(), partner);
        if d2 < contact_squared {
            CertifiedOutcome::Blocked(if self.view.state(partner).is_pinned() {
                Blocker::Pinned
            } else {
                Blocker::Free
            })
        } else {
            CertifiedOutcome::Free
        }
    }

    /// Spends `length_um` of particle `row`'s certificate on a certified move.
    #[inline]
    pub fn spend_certificate(&mut self, row: OwnRow<'t>, length_um: f64) {
        if let Some(slot) = self.certificate_slot(row) {
            // SAFETY: in bounds (the slot); an own row's budget (the token).
            unsafe { *self.view.budgets.add(slot.0) -= length_um };
        }
    }

    /// Gives particle `row` the certificate of a scan of a trial position
    /// `shift_um` from where the particle now is (0 when it moved there).
    #[inline]
    pub fn certify(&mut self, row: OwnRow<'t>, scan: &Scan, shift_um: f64) {
        // The whole current sweep counts as "since the certificate": others may
        // still move in it, which the completed sweeps' drift does not hold yet.
        let budget = clearance::budget(scan.margin_um, shift_um, self.completed_drift_um);
        self.set_certificate(row, budget, scan.nearest.unwrap_or(NO_PARTNER));
    }

    /// The disc a black particle `row` was last seen touching (kept in the
    /// certificate's partner column, which black particles do not use), if
    /// the world keeps certificates and no task beside this one owns it.
    #[inline]
    pub fn witness(&self, row: OwnRow<'t>) -> Option<SeenRow<'t>> {
        let w = self.partner(self.certificate_slot(row)?);
        (w != NO_PARTNER && (w as usize) < self.view.rows && self.may_read(w))
            .then(|| SeenRow::new(w))
    }

    /// Records that black particle `row` touches `partner`.
    #[inline]
    pub fn set_witness(&mut self, row: OwnRow<'t>, partner: SeenRow<'t>) {
        self.set_certificate(row, NO_CERTIFICATE, partner.raw());
    }

    /// Drops particle `row`'s certificate (after a move no scan certified).
    #[inline]
    pub fn uncertify(&mut self, row: OwnRow<'t>) {
        self.set_certificate(row, NO_CERTIFICATE, NO_PARTNER);
    }

    /// Drops the certificate of particle `row`, which has just landed by a
    /// capillary jump, and, after the sweep, those of every particle within
    /// [`clearance::certificate_reach_um`] of where it landed (a jump is
    /// not counted in the drift). The landing is kept in this task's own
    /// row; no certificate is read during a jump sweep, so clearing them
    /// after it gives the same certificates as clearing them now.
    pub fn drop_certificates_near(&mut self, row: OwnRow<'t>) {
        if self.view.budgets.is_null() {
            return;
        }
        self.uncertify(row);
        // SAFETY: in bounds (`uncertify` checked); an own row's flag.
        unsafe { *self.view.landed.add(row.index()) = true };
        self.record.landed = true;
    }
}
