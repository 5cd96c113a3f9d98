//! The cost of one repeat over MPI ranks, by the model of docs/SCALING.md
//! ("Cost model of this version"): the compute shared evenly over the
//! ranks, and this version's exchange, in which every rank receives every
//! other rank's message of every phase.
//!
//! Measured here (docs/SCALING.md "Messages and bytes at 1 to 16 ranks",
//! exact on every rank at 2 to 16 ranks): a rank's message of one exchange
//! is an 8-byte header, a 77-byte side record per domain (or block) of its
//! own in the phase and 21 bytes per row it changed; every rank receives
//! every other rank's message; an exchange is two collectives (the sizes,
//! then the bytes), and a tick adds one reduction. A sweep whose reach fits
//! the colouring makes one exchange per colour (four); its records are one
//! per domain, or one per block for the capillary sweep. Measured on
//! `scenes/large/adc-90k-1s.ron`: how many rows change per particle and
//! tick. Assumed, for a typical cluster: the interconnect's latency and
//! bandwidth, and collectives that take `log2(ranks)` latencies (recursive
//! doubling).

use crate::engine::domains::ranks;

/// Bytes of one changed row in a message (row, position, state and
/// landing flag; `src/engine/domains/ranks.rs`).
pub const ROW_BYTES: f64 = ranks::ROW_BYTES as f64;

/// Bytes of one domain's (or block's) side record in a message.
pub const RECORD_BYTES: f64 = ranks::RECORD_BYTES as f64;

/// Bytes of a message's header, sent by every rank in every exchange.
pub const HEADER_BYTES: f64 = ranks::HEADER_BYTES as f64;

/// Rows changed per particle and tick, summed over the sweeps of the
/// moving systems: measured on `scenes/large/adc-90k-1s.ron`'s first 200
/// ticks over 2 ranks (rank 0, with 28 of the 49 domains, sent 61 k rows
/// per tick: about 107 k rows of 90 k particles in all; 1.02 on the
/// 7 500-particle drop of docs/SCALING.md's table, 0.89 without its flow).
/// An upper bound over a run: frozen particles change no row.
pub const CHANGED_ROWS_PER_PARTICLE_TICK: f64 = 1.2;

/// Exchanges of a sweep whose reach fits the colouring: one per colour.
pub const EXCHANGES_PER_SWEEP: f64 = 4.0;

/// Assumed interconnect latency per collective step, s (1-2 us is typical).
pub const ASSUMED_LATENCY_S: f64 = 2e-6;

/// Assumed interconnect bandwidth per rank, bytes/s (10-25 GB/s is typical).
pub const ASSUMED_BANDWIDTH_BYTES_PER_S: f64 = 10e9;

/// What one tick exchanges, over all the ranks together (each rank sends
/// its share, and receives the others').
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TickExchange {
    /// Exchanges (two collectives each) every rank takes part in.
    pub exchanges: f64,
    /// Side records, one per domain (or block) per sweep.
    pub records: f64,
    /// Changed rows.
    pub rows: f64,
}

impl TickExchange {
    /// A tick of `particles` particles and `sweeps` moving systems (one of
    /// them the capillary sweep when `capillary`) in `layout`, every sweep
    /// in colour phases.
    pub fn of(particles: f64, sweeps: u32, capillary: bool, layout: &Layout) -> Self {
        let sweeps = f64::from(sweeps);
        let capillary = f64::from(u8::from(capillary));
        let blocks = (layout.per_side / layout.unit).ceil().powi(2);
        Self {
            exchanges: EXCHANGES_PER_SWEEP * sweeps,
            records: layout.domains() * (sweeps - capillary) + blocks * capillary,
            rows: CHANGED_ROWS_PER_PARTICLE_TICK * particles,
        }
    }

    /// The bytes of every rank's messages together, less their headers.
    fn payload_bytes(&self) -> f64 {
        ROW_BYTES * self.rows + RECORD_BYTES * self.records
    }

    /// The mean bytes a rank of `ranks` sends per tick.
    pub fn sent_per_rank(&self, ranks: f64) -> f64 {
        self.payload_bytes() / ranks + HEADER_BYTES * self.exchanges
    }

    /// The mean bytes a rank of `ranks` receives per tick: the others'
    /// share of the payload, and a header from each other rank per
    /// exchange (the one term that grows with the ranks).
    pub fn received_per_rank(&self, ranks: f64) -> f64 {
        let others = ranks - 1.0;
        self.payload_bytes() * others / ranks + HEADER_BYTES * self.exchanges * others
    }

    /// Collectives per tick: two per exchange and the tick's reduction.
    pub fn collectives(&self) -> f64 {
        2.0 * self.exchanges + 1.0
    }
}

/// A domain layout as the ranks see it: ownership units along a Hilbert
/// curve, one consecutive piece per rank (`src/engine/domains/ranks.rs`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layout {
    /// Domains per side.
    pub per_side: f64,
    /// Side of an ownership unit, in domains: the capillary sweep's block
    /// when its reach passes the allowance, else 1.
    pub unit: f64,
    /// Side of a domain, um.
    pub side_um: f64,
    /// Radius of the disc the particles can occupy, um, centred in the
    /// domains' square (half the grid's side: the drop and its margin).
    pub disc_um: f64,
}

impl Layout {
    /// Domains of the layout.
    pub fn domains(&self) -> f64 {
        self.per_side * self.per_side
    }

    /// Ownership units per side.
    pub fn units_per_side(&self) -> f64 {
        (self.per_side / self.unit).ceil()
    }

    /// Ownership units: the most ranks the layout is shared out to
    /// (`deposit run` refuses more).
    pub fn units(&self) -> f64 {
        self.units_per_side() * self.units_per_side()
    }

    /// Ownership units whose square meets the particles' disc: the most
    /// ranks that all get particles (the square's corners hold none).
    pub fn units_over_drop(&self) -> f64 {
        let side = self.unit * self.side_um;
        let last = self.units_per_side() - 1.0;
        // The disc is centred in the grid's square of side 2 disc_um.
        let centre = self.disc_um;
        let columns = 0..self.units_per_side() as u64;
        columns
            .map(|i| {
                // The disc's chord over column i, at its edge nearer the centre.
                let (left, right) = (i as f64 * side, (i + 1) as f64 * side);
                let dx = (left - centre).max(centre - right).max(0.0);
                if dx >= self.disc_um {
                    return 0.0;
                }
                let half_chord = (self.disc_um * self.disc_um - dx * dx).sqrt();
                let low = ((centre - half_chord) / side).floor().max(0.0);
                let high = ((centre + half_chord) / side).floor().min(last);
                high - low + 1.0
            })
            .sum()
    }
}

/// The grid and reaches a layout is made for, as `Derived` holds them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LayoutInputs {
    /// Cells per side of the grid.
    pub cells_per_side: f64,
    /// Side of a cell, um.
    pub cell_um: f64,
    /// How far a diffusion or advection update reaches, um.
    pub halo_um: f64,
    /// How far a capillary jump's update reaches, um.
    pub capillary_halo_um: Option<f64>,
}

impl LayoutInputs {
    /// The inputs of a scene's derived numbers.
    pub fn of(derived: &crate::scene::Derived) -> Self {
        Self {
            cells_per_side: derived.grid.cells_per_side() as f64,
            cell_um: derived.grid.side_um(),
            halo_um: derived.halo_um,
            capillary_halo_um: derived.capillary_halo_um,
        }
    }

    /// The layout of `per_side` domains per side, as `Domains` cuts it:
    /// equal domains of whole cells, the allowance a quarter of their side
    /// less a cell, and the capillary block the smallest whose reach
    /// allowance holds the jumps' halo.
    pub fn layout(&self, per_side: f64) -> Layout {
        let cells_per_domain = (self.cells_per_side / per_side).ceil();
        let side_um = cells_per_domain * self.cell_um;
        let allowance_um = (cells_per_domain / 4.0 - 1.0) * self.cell_um;
        let unit = self.capillary_halo_um.map_or(1.0, |halo| {
            let k = ((halo - allowance_um) / (side_um / 2.0)).ceil() + 1.0;
            k.clamp(1.0, per_side)
        });
        Layout {
            per_side,
            unit,
            side_um,
            disc_um: self.cells_per_side * self.cell_um / 2.0,
        }
    }

    /// The coarsest layout of at least `from` domains per side that gives
    /// each of `ranks` ranks units over the drop, if one with domains of the
    /// smallest side (four times the halo plus a cell) does.
    pub fn for_ranks(&self, from: f64, ranks: f64) -> Option<Layout> {
        self.layouts_from(from)
            .find(|l| l.units_over_drop() >= ranks)
    }

    /// The most ranks any layout of at least `from` domains per side gives
    /// units over the drop (the units' side, in um, hardly shrinks with the
    /// domains': a finer layout has larger capillary blocks).
    pub fn most_ranks(&self, from: f64) -> f64 {
        self.layouts_from(from)
            .map(|l| l.units_over_drop())
            .fold(1.0, f64::max)
    }

    /// The layouts of `from` domains per side up to the finest (domains of
    /// four times the halo plus a cell).
    fn layouts_from(&self, from: f64) -> impl Iterator<Item = Layout> + '_ {
        let least_um = 4.0 * (self.halo_um + self.cell_um);
        let finest = (self.cells_per_side / (least_um / self.cell_um).ceil()).floor();
        let from = from.max(1.0);
        (0..=(finest - from).max(0.0) as u64).map(move |k| self.layout(from + k as f64))
    }
}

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
/// `ns_per_step` thread-nanoseconds per particle-step, each tick exchanging
/// `tick`, costs over `ranks` ranks.
pub fn over_ranks(
    particles: f64,
    ticks: f64,
    ns_per_step: f64,
    tick: &TickExchange,
    ranks: u32,
) -> RankEstimate {
    let p = f64::from(ranks.max(1));
    let compute_s = particles * ticks * ns_per_step * 1e-9 / p;
    let received_bytes_per_tick = tick.received_per_rank(p);
    let latency_per_tick = match ranks > 1 {
        true => tick.collectives() * ASSUMED_LATENCY_S * p.log2().ceil(),
        false => 0.0,
    };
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

    /// A tick of the 90k drop in 7 x 7 domains, diffusion, advection and
    /// capillary attraction (its blocks: 2 x 2 domains).
    fn drop_90k() -> TickExchange {
        let layout = Layout {
            per_side: 7.0,
            unit: 2.0,
            side_um: 52.0,
            disc_um: 182.0,
        };
        TickExchange::of(9e4, 3, true, &layout)
    }

    #[test]
    fn one_rank_exchanges_nothing_and_computes_everything() {
        let one = over_ranks(9e4, 1e4, NS, &drop_90k(), 1);
        assert_eq!(one.exchange_s, 0.0);
        assert_eq!(one.received_bytes_per_tick, 0.0);
        assert!((one.compute_s - 9e4 * 1e4 * NS * 1e-9).abs() < 1e-9);
    }

    #[test]
    fn the_compute_falls_as_one_over_n_and_the_received_bytes_do_not() {
        let tick = drop_90k();
        let (a, b) = (
            over_ranks(9e4, 1e4, NS, &tick, 16),
            over_ranks(9e4, 1e4, NS, &tick, 64),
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
        let two = over_ranks(9e4, 200.0, NS, &drop_90k(), 2);
        let measured_mean = 1.29e6 * (49.0 / 28.0) / 2.0;
        let ratio = two.received_bytes_per_tick / measured_mean;
        assert!((0.9..1.1).contains(&ratio), "{ratio}");
    }

    /// The measured means per rank and tick (bytes sent, received) at 2,
    /// 3, 4, 6, 8, 12 and 16 ranks, and the tick's totals, over the 49
    /// ticks of docs/SCALING.md's table.
    struct Measured {
        tick: TickExchange,
        means: [(f64, f64, f64); 7],
    }

    fn per_tick(exchanges: f64, records: f64, rows: f64) -> TickExchange {
        TickExchange {
            exchanges: exchanges / 49.0,
            records: records / 49.0,
            rows: rows / 49.0,
        }
    }

    #[test]
    fn the_bytes_per_rank_are_those_measured_at_two_to_sixteen_ranks() {
        let colour_phases = Measured {
            tick: per_tick(392.0, 120_785.0, 328_561.0),
            means: [
                (2.0, 165_372.0, 165_372.0),
                (3.0, 110_270.0, 220_539.0),
                (4.0, 82_718.0, 248_155.0),
                (6.0, 55_167.0, 275_834.0),
                (8.0, 41_391.0, 289_738.0),
                (12.0, 27_615.0, 303_769.0),
                (16.0, 20_728.0, 310_913.0),
            ],
        };
        // The flow's sweep one domain at a time: a header per rank and
        // exchange, the term that grows with the ranks.
        let one_at_a_time = Measured {
            tick: per_tick(118_524.0, 229_026.0, 376_081.0),
            means: [
                (2.0, 279_889.0, 279_889.0),
                (3.0, 193_043.0, 386_085.0),
                (4.0, 149_620.0, 448_859.0),
                (6.0, 106_197.0, 530_984.0),
                (8.0, 84_485.0, 591_397.0),
                (12.0, 62_774.0, 690_512.0),
                (16.0, 51_918.0, 778_771.0),
            ],
        };
        for m in [colour_phases, one_at_a_time] {
            for (ranks, sent, received) in m.means {
                let (s, r) = (m.tick.sent_per_rank(ranks), m.tick.received_per_rank(ranks));
                assert!(
                    (s - sent).abs() <= 1.0,
                    "{ranks} ranks: {s} sent, {sent} measured"
                );
                assert!(
                    (r - received).abs() <= 1.0,
                    "{ranks}: {r} received, {received}"
                );
            }
        }
    }

    #[test]
    fn a_layout_in_colour_phases_makes_the_measured_exchanges_and_records() {
        // The measured drop: 47 x 47 domains of 8.5 um, capillary blocks of
        // 3 x 3; diffusion and capillary attraction: 8 exchanges and 2 465
        // records a tick (2 209 domains, 256 blocks).
        let layout = Layout {
            per_side: 47.0,
            unit: 3.0,
            side_um: 8.5,
            disc_um: 200.0,
        };
        let tick = TickExchange::of(7500.0, 2, true, &layout);
        assert_eq!((tick.exchanges, tick.records), (8.0, 2465.0));
        assert_eq!(tick.collectives(), 17.0);
        // 16 x 16 units of 25.5 um; those meeting the 200 um disc: about
        // the disc's area in units (193) plus its rim's (the perimeter over
        // the side, 49, of which a part).
        assert_eq!(layout.units(), 256.0);
        let over = layout.units_over_drop();
        assert!((193.0..=242.0).contains(&over), "{over}");
        // Square by square: the disc's nearest point to each.
        let brute = (0..256)
            .filter(|k| {
                let nearest = |i: usize| (200.0f64).clamp(i as f64 * 25.5, (i + 1) as f64 * 25.5);
                let (x, y) = (nearest(k % 16) - 200.0, nearest(k / 16) - 200.0);
                x * x + y * y < 200.0 * 200.0
            })
            .count();
        assert_eq!(over, brute as f64);
    }

    #[test]
    fn the_layouts_are_those_the_domains_cut() {
        for (radius_um, side) in [(80.0, "Some(8.0)"), (200.0, "Some(8.0)"), (60.0, "None")] {
            let text = format!(
                "Scene(name: \"layout\", droplet: (contact_radius_um: {radius_um}, contact_angle_deg: 10.0, drying_time_s: 0.03), \
                 particles: (count: 100, radius_um: 0.35), \
                 effects: (diffusion: true, advection: true, capillary_attraction: true), \
                 diffusion: (diffusivity_um2_per_s: 0.2, step: Paper), capillary: (reach_um: 7.0), \
                 time_step_s: 1e-4, seed: 7, repeats: 1, numerics: (domain_side_um: {side}))"
            );
            let scene = crate::scene::parse_scene(&text, "layout").unwrap();
            let derived = scene.derived();
            let domains = crate::engine::domains::Domains::new(
                &derived.grid,
                derived.halo_um,
                scene.numerics.domain_side_um,
                0,
            );
            let inputs = LayoutInputs::of(derived);
            let layout = inputs.layout(derived.domains_per_side);
            assert_eq!(layout.per_side, domains.per_side() as f64, "{radius_um}");
            assert_eq!(
                layout.unit,
                derived.ownership_unit(&domains) as f64,
                "{radius_um}"
            );
            assert_eq!(layout.side_um, domains.side_um(), "{radius_um}");
            // The scene's own layout while its units suffice; none when
            // even the finest has too few.
            let enough = inputs.for_ranks(layout.per_side, layout.units_over_drop());
            assert_eq!(enough, Some(layout), "{radius_um}");
            assert!(inputs.for_ranks(layout.per_side, 1e6).is_none());
            let most = inputs.most_ranks(layout.per_side);
            assert!(inputs.for_ranks(layout.per_side, most).is_some());
            assert!(inputs.for_ranks(layout.per_side, most + 1.0).is_none());
            if side == "None" {
                // The default layout's few domains: a finer one for more ranks.
                let more = layout.units_over_drop() + 1.0;
                let finer = inputs.for_ranks(layout.per_side, more).unwrap();
                assert!(finer.units_over_drop() >= more && finer.per_side > layout.per_side);
            } else {
                // 8 um domains are the finest for these particles: 8 um is
                // four times the halo plus a cell.
                assert_eq!(
                    inputs.for_ranks(layout.per_side, layout.units_over_drop() + 1.0),
                    None
                );
            }
        }
    }
}
