//! The cost of one repeat over MPI ranks, by the model of docs/SCALING.md
//! ("Cost model of this version"): the compute shared evenly over the
//! ranks, and this version's exchange, in which every rank receives every
//! row the others changed, in a fixed number of collectives per tick.
//!
//! Measured here (BENCHMARKS.md, issue 32): the 21 bytes a changed row
//! takes, how many rows change per particle and tick, and how many
//! collectives a tick makes. Assumed, for a typical cluster: the
//! interconnect's latency and bandwidth, and collectives that take
//! `log2(ranks)` latencies (recursive doubling).

/// Bytes of one changed row in an exchange (row, position, state, landing
/// flag; `src/engine/parallel/over_ranks.rs`).
pub const ROW_BYTES: f64 = 21.0;

/// Rows changed per particle and tick, summed over the sweeps of the
/// moving systems: measured on `scenes/large/adc-90k-1s.ron`'s first 200
/// ticks over 2 ranks (rank 0, with 28 of the 49 domains, sent 61 k rows
/// per tick: about 107 k rows of 90 k particles in all). An upper bound
/// over a run: frozen particles change no row.
pub const CHANGED_ROWS_PER_PARTICLE_TICK: f64 = 1.2;

/// Collectives per tick and moving system (an `MPI_Allgather` of the sizes
/// and an `MPI_Allgatherv` of the rows per colour phase): 26.8 per tick
/// measured with diffusion, advection and capillary attraction.
pub const COLLECTIVES_PER_TICK_PER_SYSTEM: f64 = 26.8 / 3.0;

/// Assumed interconnect latency per collective step, s (1-2 us is typical).
pub const ASSUMED_LATENCY_S: f64 = 2e-6;

/// Assumed interconnect bandwidth per rank, bytes/s (10-25 GB/s is typical).
pub const ASSUMED_BANDWIDTH_BYTES_PER_S: f64 = 10e9;

/// What one repeat costs over some ranks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RankEstimate {
    /// The ranks.
    pub ranks: u32,
    /// Each rank's share of the compute, s (an even share: the ring's load
    /// imbalance is not modelled).
    pub compute_s: f64,
    /// Each rank's time in the exchanges, s: bandwidth and latency.
    pub exchange_s: f64,
    /// Bytes each rank receives per tick.
    pub received_bytes_per_tick: f64,
}

impl RankEstimate {
    /// The wall time of the repeat, s.
    pub fn wall_s(&self) -> f64 {
        self.compute_s + self.exchange_s
    }

    /// The share of the wall time spent in the exchanges.
    pub fn exchange_share(&self) -> f64 {
        self.exchange_s / self.wall_s()
    }
}

/// What one repeat of `particles` particles over `ticks` ticks, at
/// `ns_per_step` thread-nanoseconds per particle-step with
/// `moving_systems` moving systems, costs over `ranks` ranks.
pub fn over_ranks(
    particles: f64,
    ticks: f64,
    ns_per_step: f64,
    moving_systems: u32,
    ranks: u32,
) -> RankEstimate {
    let p = f64::from(ranks.max(1));
    let compute_s = particles * ticks * ns_per_step * 1e-9 / p;
    let others = (p - 1.0) / p;
    let received_bytes_per_tick = ROW_BYTES * CHANGED_ROWS_PER_PARTICLE_TICK * particles * others;
    let collectives = COLLECTIVES_PER_TICK_PER_SYSTEM * f64::from(moving_systems);
    let latency_per_tick = collectives * ASSUMED_LATENCY_S * p.log2().ceil();
    let exchange_s =
        ticks * (received_bytes_per_tick / ASSUMED_BANDWIDTH_BYTES_PER_S + latency_per_tick);
    RankEstimate {
        ranks,
        compute_s,
        exchange_s,
        received_bytes_per_tick,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const NS: f64 = 140.0;

    #[test]
    fn one_rank_exchanges_nothing_and_computes_everything() {
        let one = over_ranks(9e4, 1e4, NS, 3, 1);
        assert_eq!(one.exchange_s, 0.0);
        assert_eq!(one.received_bytes_per_tick, 0.0);
        assert!((one.compute_s - 9e4 * 1e4 * NS * 1e-9).abs() < 1e-9);
    }

    #[test]
    fn the_compute_falls_as_one_over_n_and_the_received_bytes_do_not() {
        let (a, b) = (
            over_ranks(9e4, 1e4, NS, 3, 16),
            over_ranks(9e4, 1e4, NS, 3, 64),
        );
        assert!((a.compute_s / b.compute_s - 4.0).abs() < 1e-12);
        let every_row = ROW_BYTES * CHANGED_ROWS_PER_PARTICLE_TICK * 9e4;
        assert!(a.received_bytes_per_tick > 0.9 * every_row);
        assert!(b.received_bytes_per_tick > a.received_bytes_per_tick);
        assert!(b.exchange_share() > a.exchange_share());
    }

    #[test]
    fn two_ranks_receive_what_was_measured_at_90k() {
        // Rank 0 of 2 sent 1.29 MB per tick on the 90k drop (28 of 49
        // domains); the even split of the model gives the ranks' mean (the
        // rows per particle and tick were fitted to this run: the check is
        // that the constants say what the measurement said).
        let two = over_ranks(9e4, 200.0, NS, 3, 2);
        let measured_mean = 1.29e6 * (49.0 / 28.0) / 2.0;
        let ratio = two.received_bytes_per_tick / measured_mean;
        assert!((0.9..1.1).contains(&ratio), "{ratio}");
    }
}
