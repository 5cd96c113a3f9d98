//! One repeat over several MPI ranks (the cargo feature `mpi`,
//! docs/SCALING.md): which rank runs which domains, and the exchange that
//! follows each phase of a sweep, so that every rank's copy of the particle
//! columns and the grid is the one a single process would hold.
//!
//! **Ownership.** The ownership units (`unit x unit` domains, the largest
//! block a jump sweep colours, so that a block never spans two ranks) are
//! put in the order of a Hilbert curve over them, and the curve is cut into
//! one piece per rank, consecutive units balanced by the particles each
//! holds at the start. A piece of a Hilbert curve is a connected, compact
//! patch of the drop (its perimeter, which a halo exchange would send,
//! grows as the square root of its units, where a strip's grows with the
//! drop's width), and the rank count is bounded by the units, not by their
//! rows. Rank `r` runs the tasks of the domains of its piece, with their
//! random streams; the layout of the domains is the scene's alone, so the
//! results never depend on the number of ranks or on who owns what.
//!
//! **Exchange.** Each rank holds every particle. After each phase of a
//! sweep (a colour of domains or blocks, or one unit at a time when the
//! units of a colour may not run side by side), each rank sends the rows its
//! phase changed (row, position, state and landing flag: 21 bytes) and the
//! side records of its phase's domains, in one all-gather; every rank then
//! applies the others' rows in their row order, moving the grid's cells as
//! the owner's tasks moved them. This first version sends a phase's changed
//! rows to every rank, not only to the neighbours whose halo they lie in:
//! with every particle on every rank, each rank needs every change, and
//! docs/SCALING.md measures what it costs and what the halo exchange of
//! owned rows alone would save.
//!
//! The buffers are kept from phase to phase: no allocation once they have
//! grown to the largest phase.

use glam::DVec2;

use crate::engine::domains::{Domains, SweepRecord};
use crate::model::components::ColourState;

/// Bytes of one changed row in a phase message: row (4), position (16),
/// state with the landing flag in its top bit (1).
pub const ROW_BYTES: usize = 21;

/// Bytes of one domain's side record in a phase message: domain (4), nine
/// words, flags (1).
pub const RECORD_BYTES: usize = 4 + 9 * 8 + 1;

/// Bytes of a phase message's header: its record and row counts.
pub const HEADER_BYTES: usize = 8;

/// The per-tick agreements ([`any_rank`]) this process took part in.
static REDUCTIONS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// How many all-reduces [`any_rank`] made in this process: one per tick
/// and one before each repeat (the ticks' agreements on a stop).
pub fn reductions() -> u64 {
    REDUCTIONS.load(std::sync::atomic::Ordering::Relaxed)
}

/// This process's rank and the number of ranks, when it is one of several
/// ranks of an MPI job that initialised MPI (`None` otherwise: one process,
/// as without the feature).
pub fn process() -> Option<(usize, usize)> {
    #[cfg(feature = "mpi")]
    {
        use mpi::traits::Communicator;
        if mpi::environment::is_initialized() && !mpi::environment::is_finalized() {
            let world = mpi::topology::SimpleCommunicator::world();
            if world.size() > 1 {
                return Some((world.rank() as usize, world.size() as usize));
            }
        }
    }
    None
}

/// The bitwise OR of every rank's `bits` (one all-reduce, called by every
/// rank at the same point), or `bits` itself in one process: how the ranks
/// agree on a flag any one of them raised (a signal it caught).
pub fn any_rank(bits: u8) -> u8 {
    #[cfg(feature = "mpi")]
    if process().is_some() {
        use mpi::collective::SystemOperation;
        use mpi::traits::*;
        let world = mpi::topology::SimpleCommunicator::world();
        REDUCTIONS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let mut all = 0u8;
        world.all_reduce_into(&bits, &mut all, SystemOperation::bitwise_or());
        return all;
    }
    bits
}

/// Rank 0's `bytes` on every rank (called by every rank at the same point;
/// the other ranks' `bytes` are replaced): what only rank 0 read, sent.
pub fn from_rank_zero(bytes: &mut Vec<u8>) {
    #[cfg(feature = "mpi")]
    if process().is_some() {
        use mpi::traits::*;
        let world = mpi::topology::SimpleCommunicator::world();
        let root = world.process_at_rank(0);
        let mut len = bytes.len() as u64;
        root.broadcast_into(&mut len);
        bytes.resize(len as usize, 0);
        // An empty buffer's pointer is dangling: MPI refuses it.
        if len > 0 {
            root.broadcast_into(&mut bytes[..]);
        }
    }
    let _ = bytes;
}

/// Every rank's `mine`, in rank order, at rank 0 (called by every rank at
/// the same point; the other ranks get nothing back).
pub fn at_rank_zero(mine: &[u8]) -> Vec<Vec<u8>> {
    #[cfg(feature = "mpi")]
    if let Some((rank, size)) = process() {
        use mpi::datatype::PartitionMut;
        use mpi::traits::*;
        let world = mpi::topology::SimpleCommunicator::world();
        let root = world.process_at_rank(0);
        let count = i32::try_from(mine.len()).expect("a rank's share is under 2 GiB");
        if rank != 0 {
            root.gather_into(&count);
            root.gather_varcount_into(mine);
            return Vec::new();
        }
        let mut counts = vec![0i32; size];
        root.gather_into_root(&count, &mut counts[..]);
        let displs: Vec<i32> = counts
            .iter()
            .scan(0i32, |at, &c| {
                let start = *at;
                *at += c;
                Some(start)
            })
            .collect();
        let mut all = vec![0u8; counts.iter().map(|&c| c as usize).sum()];
        let mut partition = PartitionMut::new(&mut all[..], &counts[..], &displs[..]);
        root.gather_varcount_into_root(mine, &mut partition);
        return (0..size)
            .map(|r| all[displs[r] as usize..(displs[r] + counts[r]) as usize].to_vec())
            .collect();
    }
    vec![mine.to_vec()]
}

/// What the exchanges of one rank moved, summed over the run. A rank's
/// message of one exchange is its header, its records and its rows:
/// `bytes_sent = HEADER_BYTES x exchanges + RECORD_BYTES x records_sent +
/// ROW_BYTES x rows_sent`, and it receives every other rank's message.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Traffic {
    /// All-gathers of phases (two collectives each: the sizes, the bytes).
    pub exchanges: u64,
    /// Of the exchanges, those after a phase of one domain (or block): the
    /// sweeps whose domains of a colour may not run side by side.
    pub unit_exchanges: u64,
    /// Sweeps shared out over the ranks (one per moving system and tick).
    pub sweeps: u64,
    /// Bytes this rank sent.
    pub bytes_sent: u64,
    /// Bytes this rank received from the others.
    pub bytes_received: u64,
    /// Changed rows this rank sent.
    pub rows_sent: u64,
    /// Side records this rank sent: one per domain (or block) of its own
    /// per phase, whether or not a row in it changed.
    pub records_sent: u64,
    /// Wall time in the exchanges (waiting for the slowest rank included), s.
    pub seconds: f64,
}

/// Why a layout over ranks was refused.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TooManyRanks {
    /// Ranks asked for.
    pub ranks: usize,
    /// Ownership units the layout has: the most ranks it shares out to.
    pub units: usize,
    /// Domains of the layout.
    pub domains: usize,
}

impl std::fmt::Display for TooManyRanks {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(
            f,
            "{} ranks, but the scene's domain layout ({} domains, {} blocks of them to \
             share out) gives work to at most {}: run on fewer ranks, or set a smaller \
             numerics.domain_side_um for more domains",
            self.ranks, self.domains, self.units, self.units
        )
    }
}

/// This rank, its domains, and the buffers of the phase exchange. A clone
/// (of a checkpointed world's resources) starts its own traffic at zero.
#[derive(Debug)]
pub struct Ranks {
    rank: usize,
    size: usize,
    /// The rank that runs each domain.
    owner: Vec<u32>,
    /// The rows of the current phase this rank runs, as they were before it.
    before: Vec<(u32, DVec2, ColourState)>,
    send: Vec<u8>,
    recv: Vec<u8>,
    counts: Vec<i32>,
    displs: Vec<i32>,
    /// Whether the phases of the current sweep are colours (not one
    /// domain or block at a time).
    side_by_side: bool,
    /// What the exchanges moved.
    traffic: Traffic,
}

impl Clone for Ranks {
    fn clone(&self) -> Self {
        Self {
            rank: self.rank,
            size: self.size,
            owner: self.owner.clone(),
            before: Vec::new(),
            send: Vec::new(),
            recv: Vec::new(),
            counts: self.counts.clone(),
            displs: self.displs.clone(),
            side_by_side: self.side_by_side,
            traffic: Traffic::default(),
        }
    }
}

/// The traffic of every world of this process that was shared out over
/// ranks, added when each world's [`Ranks`] is dropped; and the domains
/// this rank ran of how many, in the last of them.
static PROCESS_TRAFFIC: std::sync::Mutex<(Traffic, usize, usize)> =
    std::sync::Mutex::new((Traffic::zero(), 0, 0));

impl Drop for Ranks {
    fn drop(&mut self) {
        let mut total = PROCESS_TRAFFIC.lock().unwrap_or_else(|e| e.into_inner());
        total.0.add(&self.traffic);
        total.1 = self
            .owner
            .iter()
            .filter(|&&o| o as usize == self.rank)
            .count();
        total.2 = self.owner.len();
    }
}

/// What this process's exchanges moved so far (every repeat's world that
/// is gone), and the domains it ran of how many.
pub fn process_traffic() -> (Traffic, usize, usize) {
    *PROCESS_TRAFFIC.lock().unwrap_or_else(|e| e.into_inner())
}

impl Traffic {
    const fn zero() -> Self {
        Self {
            exchanges: 0,
            unit_exchanges: 0,
            sweeps: 0,
            bytes_sent: 0,
            bytes_received: 0,
            rows_sent: 0,
            records_sent: 0,
            seconds: 0.0,
        }
    }

    fn add(&mut self, other: &Self) {
        self.exchanges += other.exchanges;
        self.unit_exchanges += other.unit_exchanges;
        self.sweeps += other.sweeps;
        self.bytes_sent += other.bytes_sent;
        self.bytes_received += other.bytes_received;
        self.rows_sent += other.rows_sent;
        self.records_sent += other.records_sent;
        self.seconds += other.seconds;
    }
}

/// What the phase exchange reads and writes of a sweep's rows: the view of
/// the sweep, between two phases (no task running).
pub(crate) trait PhaseRows {
    /// Row `row`'s centre, state and landing flag.
    fn row(&self, row: usize) -> (DVec2, ColourState, bool);
    /// Sets row `row` as another rank's phase left it, moving its cell
    /// (through the view's raw columns: no task runs between phases).
    fn apply(&self, row: usize, position: DVec2, state: ColourState, landed: bool);
}

impl Ranks {
    /// Rank `rank` of `size` over `domains`: the `unit x unit` ownership
    /// units along a Hilbert curve, cut into `size` consecutive pieces
    /// balanced by `particles_per_domain`; refused when there are more ranks
    /// than units.
    pub fn along_curve(
        domains: &Domains,
        unit: usize,
        rank: usize,
        size: usize,
        particles_per_domain: &[u64],
    ) -> Result<Self, TooManyRanks> {
        let unit = unit.max(1);
        let units_per_side = domains.blocks_per_side(unit);
        let unit_of = |d: usize| domains.block_of_domain(d, unit);
        if size > units_per_side * units_per_side {
            return Err(TooManyRanks {
                ranks: size,
                units: units_per_side * units_per_side,
                domains: domains.count(),
            });
        }
        let curve = units_along_hilbert_curve(units_per_side);
        let mut place_on_curve = vec![0usize; curve.len()];
        for (at, &u) in curve.iter().enumerate() {
            place_on_curve[u] = at;
        }
        let mut weight = vec![0u64; curve.len()];
        for (d, &n) in particles_per_domain.iter().enumerate() {
            weight[place_on_curve[unit_of(d)]] += n;
        }
        let piece = balanced_pieces(&weight, size);
        let owner = (0..domains.count())
            .map(|d| piece[place_on_curve[unit_of(d)]] as u32)
            .collect();
        Ok(Self {
            rank,
            size,
            owner,
            before: Vec::new(),
            send: Vec::new(),
            recv: Vec::new(),
            counts: vec![0; size],
            displs: vec![0; size],
            side_by_side: true,
            traffic: Traffic::default(),
        })
    }

    /// This rank's index.
    pub fn rank(&self) -> usize {
        self.rank
    }

    /// Ranks in the run.
    pub fn size(&self) -> usize {
        self.size
    }

    /// Whether this rank runs domain `d`.
    #[inline]
    pub fn owns(&self, d: usize) -> bool {
        self.owner[d] as usize == self.rank
    }

    /// The rank that runs domain `d`.
    pub fn owner(&self, d: usize) -> usize {
        self.owner[d] as usize
    }

    /// Starts a sweep whose phases are colours (`side_by_side`) or one
    /// domain or block each (counted apart in the traffic).
    pub(crate) fn start_sweep(&mut self, side_by_side: bool) {
        self.side_by_side = side_by_side;
        self.traffic.sweeps += 1;
    }

    /// Remembers rows `rows` (this rank's rows of the coming phase) as they
    /// are, to send those the phase changes. A red row is left out: red is
    /// for good (it never moves, changes state or lands again), so no phase
    /// changes it, and late in a drop most rows are red.
    pub(crate) fn remember(&mut self, rows: std::ops::Range<usize>, view: &impl PhaseRows) {
        for row in rows {
            let (p, s, _) = view.row(row);
            if s != ColourState::Red {
                self.before.push((row as u32, p, s));
            }
        }
    }

    /// Sends this rank's share of a phase: the records of those of
    /// `domains` it owns (its domains of the phase, or the first domain of
    /// each of its blocks, which holds the block's record) and the
    /// remembered rows that changed, and receives every other rank's share
    /// (then [`Self::receive`]).
    pub(crate) fn send(
        &mut self,
        view: &impl PhaseRows,
        domains: impl Iterator<Item = usize>,
        records: &[SweepRecord],
    ) {
        let started = std::time::Instant::now();
        self.pack(view, domains, records);
        self.all_gather();
        self.traffic.exchanges += 1;
        self.traffic.unit_exchanges += u64::from(!self.side_by_side);
        self.traffic.seconds += started.elapsed().as_secs_f64();
    }

    /// Applies the other ranks' shares of the phase just sent: their rows
    /// to the view, their records merged into `records`.
    pub(crate) fn receive(&mut self, view: &impl PhaseRows, records: &mut [SweepRecord]) {
        self.unpack(view, records);
    }

    /// What the exchanges moved so far.
    pub fn traffic(&self) -> Traffic {
        self.traffic
    }

    fn pack(
        &mut self,
        view: &impl PhaseRows,
        domains: impl Iterator<Item = usize>,
        records: &[SweepRecord],
    ) {
        self.send.clear();
        self.send.extend_from_slice(&[0u8; HEADER_BYTES]);
        let mut record_count = 0u32;
        for d in domains.filter(|&d| self.owner[d] as usize == self.rank) {
            write_record(&mut self.send, d as u32, &records[d]);
            record_count += 1;
        }
        let mut row_count = 0u32;
        for &(row, p, s) in &self.before {
            let (now, state, landed) = view.row(row as usize);
            if now != p || state != s || landed {
                self.send.extend_from_slice(&row.to_le_bytes());
                self.send.extend_from_slice(&now.x.to_le_bytes());
                self.send.extend_from_slice(&now.y.to_le_bytes());
                self.send.push(state as u8 | (u8::from(landed) << 7));
                row_count += 1;
            }
        }
        self.before.clear();
        self.send[0..4].copy_from_slice(&record_count.to_le_bytes());
        self.send[4..8].copy_from_slice(&row_count.to_le_bytes());
        self.traffic.rows_sent += row_count as u64;
        self.traffic.records_sent += record_count as u64;
        self.traffic.bytes_sent += self.send.len() as u64;
    }

    fn unpack(&mut self, view: &impl PhaseRows, records: &mut [SweepRecord]) {
        for from in 0..self.size {
            if from == self.rank {
                continue;
            }
            let start = self.displs[from] as usize;
            let message = &self.recv[start..start + self.counts[from] as usize];
            self.traffic.bytes_received += message.len() as u64;
            let record_count = u32_at(message, 0) as usize;
            let row_count = u32_at(message, 4) as usize;
            let mut at = HEADER_BYTES;
            for _ in 0..record_count {
                let (d, record) = read_record(&message[at..at + RECORD_BYTES]);
                records[d].merge(&record);
                at += RECORD_BYTES;
            }
            for _ in 0..row_count {
                let m = &message[at..at + ROW_BYTES];
                let p = DVec2::new(f64_at(m, 4), f64_at(m, 12));
                let state = state_of(m[20] & 0x7f);
                view.apply(u32_at(m, 0) as usize, p, state, m[20] & 0x80 != 0);
                at += ROW_BYTES;
            }
        }
    }

    /// The all-gather of the phase messages: every rank's `send` into
    /// `recv`, at `displs`, `counts` long.
    #[cfg(feature = "mpi")]
    fn all_gather(&mut self) {
        use mpi::datatype::PartitionMut;
        use mpi::traits::*;
        let world = mpi::topology::SimpleCommunicator::world();
        let mine = self.send.len() as i32;
        world.all_gather_into(&mine, &mut self.counts[..]);
        let mut total = 0;
        for (displ, &count) in self.displs.iter_mut().zip(&self.counts) {
            *displ = total;
            total += count;
        }
        // Grows to the largest phase once, then only reused.
        if self.recv.len() < total as usize {
            self.recv.resize(total as usize, 0);
        }
        let mut partition =
            PartitionMut::new(&mut self.recv[..], &self.counts[..], &self.displs[..]);
        world.all_gather_varcount_into(&self.send[..], &mut partition);
    }

    /// Without MPI there is one rank: its own message is all there is.
    #[cfg(not(feature = "mpi"))]
    fn all_gather(&mut self) {
        assert_eq!(self.size, 1, "several ranks need the `mpi` feature");
        self.counts[0] = self.send.len() as i32;
        self.displs[0] = 0;
        self.recv.clear();
        self.recv.extend_from_slice(&self.send);
    }

    /// Heap bytes held.
    pub fn heap_bytes(&self) -> usize {
        self.owner.capacity() * 4
            + self.before.capacity() * std::mem::size_of::<(u32, DVec2, ColourState)>()
            + self.send.capacity()
            + self.recv.capacity()
            + (self.counts.capacity() + self.displs.capacity()) * 4
    }
}

/// The units of a `per_side x per_side` square (`iy * per_side + ix`) in
/// the order of the Hilbert curve over the smallest power-of-two square
/// holding it (the units outside skipped: consecutive units stay
/// neighbours, but for the jumps where the curve leaves the square).
fn units_along_hilbert_curve(per_side: usize) -> Vec<usize> {
    // Bits per coordinate: the curve's order (at least 1: fast_hilbert's
    // order-0 curve is a single point).
    let order = (usize::BITS - per_side.saturating_sub(1).leading_zeros()).max(1) as u8;
    let mut units: Vec<usize> = (0..per_side * per_side).collect();
    units.sort_by_key(|&u| fast_hilbert::xy2h((u % per_side) as u32, (u / per_side) as u32, order));
    units
}

/// The piece (0..`pieces`) of each item of `weight`, in order: consecutive
/// items, a piece closing once the pieces so far hold their share of the
/// total weight, and every piece at least one item (`items >= pieces`).
fn balanced_pieces(weight: &[u64], pieces: usize) -> Vec<usize> {
    let items = weight.len();
    let total: u64 = weight.iter().sum();
    let mut piece_of_item = vec![0; items];
    let (mut piece, mut held) = (0usize, 0u64);
    for (item, &w) in weight.iter().enumerate() {
        if item > 0 && piece + 1 < pieces {
            // Just enough items left for one in each later piece, or the
            // pieces so far hold their share.
            let forced = items - item == pieces - 1 - piece;
            if forced || held * pieces as u64 >= total * (piece as u64 + 1) {
                piece += 1;
            }
        }
        piece_of_item[item] = piece;
        held += w;
    }
    piece_of_item
}

fn write_record(out: &mut Vec<u8>, d: u32, r: &SweepRecord) {
    out.extend_from_slice(&d.to_le_bytes());
    let t = &r.tally;
    for word in [
        t.changes,
        t.substepped_moves,
        t.band_stops,
        t.capillary_jumps,
        t.adsorbed[0],
        t.adsorbed[1],
        t.largest_displacement_squared_um2.to_bits(),
        r.longest_move_um.to_bits(),
        0,
    ] {
        out.extend_from_slice(&word.to_le_bytes());
    }
    out.push(u8::from(r.left_home) | (u8::from(r.landed) << 1));
}

fn read_record(m: &[u8]) -> (usize, SweepRecord) {
    let word = |k: usize| u64::from_le_bytes(m[4 + 8 * k..12 + 8 * k].try_into().expect("8 bytes"));
    let mut r = SweepRecord::default();
    r.tally.changes = word(0);
    r.tally.substepped_moves = word(1);
    r.tally.band_stops = word(2);
    r.tally.capillary_jumps = word(3);
    r.tally.adsorbed = [word(4), word(5)];
    r.tally.largest_displacement_squared_um2 = f64::from_bits(word(6));
    r.longest_move_um = f64::from_bits(word(7));
    let flags = m[RECORD_BYTES - 1];
    r.left_home = flags & 1 != 0;
    r.landed = flags & 2 != 0;
    (u32_at(m, 0) as usize, r)
}

fn u32_at(m: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(m[at..at + 4].try_into().expect("4 bytes"))
}

fn f64_at(m: &[u8], at: usize) -> f64 {
    f64::from_le_bytes(m[at..at + 8].try_into().expect("8 bytes"))
}

fn state_of(byte: u8) -> ColourState {
    match byte {
        0 => ColourState::Green,
        1 => ColourState::Yellow,
        2 => ColourState::Black,
        _ => ColourState::Red,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pieces_are_consecutive_balanced_and_never_empty() {
        let pieces = balanced_pieces(&[0, 10, 10, 10, 10, 0], 2);
        assert_eq!(pieces, vec![0, 0, 0, 1, 1, 1]);
        // As many pieces as items: one item each, even the empty ones.
        assert_eq!(balanced_pieces(&[0, 0, 5, 0], 4), vec![0, 1, 2, 3]);
        let three = balanced_pieces(&[1, 1, 1, 1, 1, 1, 100, 1, 1], 3);
        assert!(three.windows(2).all(|w| w[1] == w[0] || w[1] == w[0] + 1));
        assert_eq!((three[0], three[8]), (0, 2));
    }

    /// Rows of a phase held in a vector (a sweep's view stands in).
    #[cfg(not(feature = "mpi"))]
    struct Rows(std::cell::RefCell<Vec<(DVec2, ColourState)>>);

    #[cfg(not(feature = "mpi"))]
    impl PhaseRows for Rows {
        fn row(&self, row: usize) -> (DVec2, ColourState, bool) {
            let (p, s) = self.0.borrow()[row];
            (p, s, false)
        }
        fn apply(&self, row: usize, position: DVec2, state: ColourState, _: bool) {
            self.0.borrow_mut()[row] = (position, state);
        }
    }

    /// One rank exchanges with itself alone: the build without MPI.
    #[cfg(not(feature = "mpi"))]
    #[test]
    fn a_message_is_its_header_its_records_and_its_changed_rows() {
        let grid = crate::engine::grid::GridGeometry::new(100.0, 0.35);
        let domains = Domains::new(&grid, 7.7, None, 0);
        let empty = vec![0; domains.count()];
        let mut ranks = Ranks::along_curve(&domains, 1, 0, 1, &empty).unwrap();
        let rows = Rows(std::cell::RefCell::new(vec![
            (
                DVec2::ZERO,
                ColourState::Green
            );
            5
        ]));
        let mut records = vec![SweepRecord::default(); domains.count()];
        // A colour phase of two domains in which two of five rows changed.
        ranks.start_sweep(true);
        ranks.remember(0..5, &rows);
        rows.0.borrow_mut()[1].0 = DVec2::new(1.0, 2.0);
        rows.0.borrow_mut()[3].1 = ColourState::Red;
        ranks.send(&rows, 0..2, &records);
        ranks.receive(&rows, &mut records);
        let t = ranks.traffic();
        assert_eq!((t.sweeps, t.exchanges, t.unit_exchanges), (1, 1, 0));
        assert_eq!((t.records_sent, t.rows_sent), (2, 2));
        let message = HEADER_BYTES + 2 * RECORD_BYTES + 2 * ROW_BYTES;
        assert_eq!(t.bytes_sent, message as u64);
        // Its own message is not received from another rank.
        assert_eq!(t.bytes_received, 0);
        // A sweep one domain at a time: a phase of one domain, no row changed.
        ranks.start_sweep(false);
        ranks.remember(0..5, &rows);
        ranks.send(&rows, 2..3, &records);
        ranks.receive(&rows, &mut records);
        let t = ranks.traffic();
        assert_eq!((t.sweeps, t.exchanges, t.unit_exchanges), (2, 2, 1));
        assert_eq!((t.records_sent, t.rows_sent), (3, 2));
        let second = HEADER_BYTES + RECORD_BYTES;
        assert_eq!(t.bytes_sent, (message + second) as u64);
        // A red row is not remembered, so not sent (row 3 is red now; a
        // change to it stands in for one no phase can make).
        ranks.start_sweep(true);
        ranks.remember(0..5, &rows);
        rows.0.borrow_mut()[3].0 = DVec2::new(3.0, 4.0);
        rows.0.borrow_mut()[4].0 = DVec2::new(5.0, 6.0);
        ranks.send(&rows, 0..0, &records);
        ranks.receive(&rows, &mut records);
        assert_eq!(ranks.traffic().rows_sent, 3, "row 4 only");
    }

    #[test]
    fn the_curve_visits_every_unit_once_and_steps_to_a_neighbour() {
        for per_side in 1..=9 {
            let curve = units_along_hilbert_curve(per_side);
            let mut seen = curve.clone();
            seen.sort_unstable();
            assert_eq!(seen, (0..per_side * per_side).collect::<Vec<_>>());
            if per_side.is_power_of_two() {
                for pair in curve.windows(2) {
                    let (a, b) = (pair[0], pair[1]);
                    let dx = (a % per_side).abs_diff(b % per_side);
                    let dy = (a / per_side).abs_diff(b / per_side);
                    assert_eq!(dx + dy, 1, "{per_side}: {a} then {b}");
                }
            }
        }
    }

    /// The domains each rank of `size` owns, over a drop's disc of
    /// particles (one a domain inside it).
    fn owners(side_um: f64, unit: usize, size: usize) -> (Domains, Vec<usize>) {
        let grid = crate::engine::grid::GridGeometry::new(60.0, 0.35);
        let domains = Domains::new(&grid, 1.0, Some(side_um), 0);
        let n = domains.per_side() as f64;
        let weight: Vec<u64> = (0..domains.count())
            .map(|d| {
                let (ix, iy) = domains.position(d);
                let (x, y) = (ix as f64 + 0.5 - n / 2.0, iy as f64 + 0.5 - n / 2.0);
                u64::from(x * x + y * y < n * n / 4.0)
            })
            .collect();
        let ranks = Ranks::along_curve(&domains, unit, 0, size, &weight).unwrap();
        let owner = (0..domains.count()).map(|d| ranks.owner(d)).collect();
        (domains, owner)
    }

    #[test]
    fn more_ranks_than_rows_of_units_each_own_a_compact_share() {
        // 16 x 16 domains of 7.2 um in 2 x 2 units: 8 rows of units, 12 ranks.
        let (domains, owner) = owners(7.2, 2, 12);
        assert_eq!(domains.per_side(), 16);
        let per_side = 16;
        let inside = |d: usize| {
            let (ix, iy) = domains.position(d);
            let (x, y) = (ix as f64 - 7.5, iy as f64 - 7.5);
            x * x + y * y < 64.0
        };
        for rank in 0..12 {
            let mine: Vec<usize> = (0..domains.count()).filter(|&d| owner[d] == rank).collect();
            let held = mine.iter().filter(|&&d| inside(d)).count();
            // 200 domains of the disc over 12 ranks, within one unit (4).
            assert!((12..=22).contains(&held), "rank {rank} holds {held}");
            // Its domains form one patch (8 x 8 units: the curve never
            // leaves the square), a blob, not a strip across the drop.
            let (xs, ys): (Vec<usize>, Vec<usize>) =
                mine.iter().map(|&d| domains.position(d)).unzip();
            let width = xs.iter().max().unwrap() - xs.iter().min().unwrap() + 1;
            let height = ys.iter().max().unwrap() - ys.iter().min().unwrap() + 1;
            assert!(
                width < per_side && height < per_side,
                "rank {rank}: {width} x {height}"
            );
            assert!(connected(&domains, &mine), "rank {rank}: {mine:?}");
        }
        // More ranks than units is refused, naming how many there are.
        let grid = crate::engine::grid::GridGeometry::new(60.0, 0.35);
        let domains = Domains::new(&grid, 1.0, Some(7.2), 0);
        let empty = vec![0; domains.count()];
        let refused = Ranks::along_curve(&domains, 2, 0, 65, &empty).unwrap_err();
        assert_eq!((refused.units, refused.domains), (64, 256));
        assert!(Ranks::along_curve(&domains, 2, 0, 64, &empty).is_ok());
    }

    /// Whether `domains` of the layout form one 4-connected patch.
    fn connected(layout: &Domains, domains: &[usize]) -> bool {
        let at: std::collections::HashSet<_> =
            domains.iter().map(|&d| layout.position(d)).collect();
        let mut seen = std::collections::HashSet::new();
        let mut stack = vec![layout.position(domains[0])];
        while let Some((x, y)) = stack.pop() {
            if !at.contains(&(x, y)) || !seen.insert((x, y)) {
                continue;
            }
            stack.extend([
                (x + 1, y),
                (x.wrapping_sub(1), y),
                (x, y + 1),
                (x, y.wrapping_sub(1)),
            ]);
        }
        seen.len() == at.len()
    }

    #[test]
    fn a_record_crosses_a_message_unchanged() {
        let mut r = SweepRecord::default();
        r.tally.changes = 7;
        r.tally.adsorbed = [2, 3];
        r.tally.largest_displacement_squared_um2 = 0.125;
        r.longest_move_um = 1e-3;
        r.landed = true;
        let mut out = Vec::new();
        write_record(&mut out, 5, &r);
        assert_eq!(out.len(), RECORD_BYTES);
        assert_eq!(read_record(&out), (5, r));
    }
}
