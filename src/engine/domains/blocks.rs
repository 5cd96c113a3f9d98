//! Blocks of `k x k` domains, coloured like the domains: what a sweep whose
//! updates reach beyond the allowance (the capillary jumps) runs
//! concurrently instead of single domains (MODEL.md "Sweep order").

use super::{Domains, checkerboard};

impl Domains {
    /// The block side (in domains) of a sweep whose updates reach `halo_um`
    /// from the particle they move (MODEL.md "Sweep order"): 1 (the domains'
    /// own colours) when the halo fits the allowance, otherwise the smallest
    /// `k` whose blocks of `k x k` domains, coloured like the domains, keep
    /// the reach of two blocks of one colour apart; `None` when none does.
    pub fn block_for(&self, halo_um: f64) -> Option<usize> {
        (1..=self.per_side).find(|&k| halo_um <= self.reach_allowance_um(k))
    }

    /// How far an update may reach from its particle when the blocks of
    /// `k x k` domains of one colour run concurrently, um: half the gap `k L`
    /// between two of them, less the allowance their particles may stray and
    /// two cells (the allowance itself for `k = 1`).
    pub fn reach_allowance_um(&self, block: usize) -> f64 {
        // k L / 2 - a - 2 s, written as a + (k - 1) L / 2 (a = L / 4 - s):
        // exactly the allowance for k = 1, with no rounding between them.
        self.allowance_um + (block as f64 - 1.0) * self.side_um() / 2.0
    }

    /// Blocks of `block x block` domains per side.
    pub fn blocks_per_side(&self, block: usize) -> usize {
        self.per_side.div_ceil(block)
    }

    /// Colour (0..4) of block `b` (`by * blocks_per_side + bx`).
    pub fn block_colour(&self, b: usize, block: usize) -> usize {
        let n = self.blocks_per_side(block);
        checkerboard(b % n, b / n)
    }

    /// The domains of block `b` of `block x block` domains, in index order
    /// (colour by colour, then row by row, as the domains are numbered).
    pub fn domains_of_block(&self, b: usize, block: usize) -> impl Iterator<Item = usize> + '_ {
        let n = self.blocks_per_side(block);
        let (x0, y0) = ((b % n) * block, (b / n) * block);
        let (x1, y1) = (
            (x0 + block).min(self.per_side),
            (y0 + block).min(self.per_side),
        );
        (0..4).flat_map(move |colour| {
            (y0..y1)
                .flat_map(move |iy| (x0..x1).map(move |ix| (ix, iy)))
                .filter(move |&(ix, iy)| checkerboard(ix, iy) == colour)
                .map(move |(ix, iy)| self.index_of[iy * self.per_side + ix] as usize)
        })
    }

    /// The block of `block x block` domains holding domain `d`.
    pub fn block_of_domain(&self, d: usize, block: usize) -> usize {
        let (ix, iy) = self.position_of[d];
        (iy as usize / block) * self.blocks_per_side(block) + ix as usize / block
    }
}

#[cfg(test)]
mod tests {
    use crate::engine::domains::Domains;
    use crate::engine::grid::GridGeometry;

    #[test]
    fn blocks_of_one_domain_are_the_domains_own_colours() {
        let grid = GridGeometry::new(60.0, 0.35);
        let domains = Domains::new(&grid, 1.5, None, 0);
        assert!((domains.reach_allowance_um(1) - domains.allowance_um()).abs() < 1e-12);
        assert_eq!(domains.block_for(domains.allowance_um()), Some(1));
        let beyond = domains.allowance_um() + 1e-9;
        assert_eq!(domains.block_for(beyond), Some(2));
        for b in 0..domains.blocks_per_side(1).pow(2) {
            let of_block: Vec<usize> = domains.domains_of_block(b, 1).collect();
            assert_eq!(of_block.len(), 1);
            assert_eq!(domains.block_colour(b, 1), domains.colour_of(of_block[0]));
        }
    }
}
