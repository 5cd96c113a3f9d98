//! The domains' unit tests.

use super::*;

struct Labels(Vec<u32>, u32);

impl RowMover for Labels {
    fn save(&mut self, row: usize) {
        self.1 = self.0[row];
    }
    fn copy(&mut self, dst: usize, src: usize) {
        self.0[dst] = self.0[src];
    }
    fn restore(&mut self, dst: usize) {
        self.0[dst] = self.1;
    }
}

#[test]
fn colours_alternate_and_same_colour_domains_are_a_side_apart() {
    let grid = GridGeometry::new(100.0, 0.35);
    let domains = Domains::new(&grid, 7.7, None, 0);
    assert!(domains.side_um() >= 4.0 * 7.7 && domains.allowance_um() >= 7.7);
    for c in 0..4 {
        let members: Vec<_> = domains.colour(c).map(|d| domains.position_of[d]).collect();
        for (k, a) in members.iter().enumerate() {
            for b in &members[k + 1..] {
                let gap = (a.0 as i64 - b.0 as i64)
                    .abs()
                    .max((a.1 as i64 - b.1 as i64).abs());
                assert!(gap >= 2, "colour {c}: {a:?} and {b:?} are neighbours");
            }
        }
    }
}

#[test]
fn renumbering_groups_rows_by_domain_stably() {
    let grid = GridGeometry::new(100.0, 0.35);
    let mut domains = Domains::new(&grid, 7.7, None, 6);
    let points = [
        DVec2::new(90.0, 90.0),
        DVec2::new(-90.0, -90.0),
        DVec2::new(91.0, 90.0),
        DVec2::new(-91.0, -90.0),
        DVec2::new(0.0, 0.0),
        DVec2::new(-92.0, -90.0),
    ];
    let mut labels = Labels((0..6).collect(), 0);
    domains.renumber(&points, &mut labels);
    // Rows are grouped by domain in domain order; within a domain, in the old order.
    let order: Vec<usize> = labels
        .0
        .iter()
        .map(|&old| domains.domain_of(points[old as usize]))
        .collect();
    assert!(order.windows(2).all(|w| w[0] <= w[1]), "{order:?}");
    let corner: Vec<u32> = labels
        .0
        .iter()
        .copied()
        .filter(|&o| points[o as usize].x < -50.0)
        .collect();
    assert_eq!(corner, vec![1, 3, 5]);
    for d in 0..domains.count() {
        for row in domains.rows(d) {
            assert_eq!(domains.domain_of(points[labels.0[row] as usize]), d);
        }
    }
    assert_eq!(domains.rows(domains.count() - 1).end, 6);
}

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

#[test]
fn a_requested_side_lifts_the_cap_and_the_default_layout_is_kept() {
    // A 1 mm grid of 0.35 um cells: the default layout stops at 8 per
    // side; domains of 20 um cut it into 50 per side.
    let (cells, cell) = (2858.0, 0.35);
    let default = Domains::per_side_for(cells, cell, 1.0, None);
    assert!(
        (7.0..=MAX_DOMAINS_PER_SIDE as f64).contains(&default),
        "{default}"
    );
    let fine = Domains::per_side_for(cells, cell, 1.0, Some(20.0));
    assert_eq!(fine, (cells / (20.0f64 / cell).ceil()).floor());
    assert!(fine > MAX_DOMAINS_PER_SIDE as f64);
    // Never below four times the halo plus a cell (the allowance).
    let floor = Domains::per_side_for(cells, cell, 5.0, Some(1.0));
    assert_eq!(floor, (cells / (4.0 * 5.35f64 / cell).ceil()).floor());
}
