//! The morphology of a final deposit (MODEL.md "Morphology"): which particles
//! touch, the connected components and their classes (isolated, dimer, chain,
//! branched cluster, the ring), the snakes (chain tips of the ring inside its
//! inner front, and their length), and the box-counting dimension of the
//! deposit inside the inner front.
//!
//! It works on plain centres and radii, so that a simulated deposit and
//! coordinates extracted from a micrograph are analysed by the same code
//! (`deposit analyse`).

use glam::DVec2;
use serde::{Deserialize, Serialize};

use crate::analysis::annuli::Annuli;
use crate::analysis::neighbours::{NeighbourLists, for_each_pair_within};

/// Two discs touch when their centres are within this factor times the sum of
/// their radii: moves stop up to about 1% of a diameter short of contact
/// (a run's own rule; located particles need more, see `deposit analyse`'s
/// suggestion from the pair distribution).
pub const CONTACT_FACTOR: f64 = 1.02;

/// The dense ring must hold at least this fraction of all particles
/// (otherwise there is no ring).
pub const RING_MIN_FRACTION: f64 = 0.05;

/// The dense ring's area fraction must be at least this multiple of that
/// inside it (the run's ring contrast, on area fractions).
pub const RING_CONTRAST: f64 = 1.3;

/// The class of a connected component.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ComponentClass {
    /// One particle touching nothing.
    Isolated,
    /// Two particles.
    Dimer,
    /// Three or more, none with more than two contacts.
    Chain,
    /// Three or more, at least one with three or more contacts.
    Branched,
    /// Two or more particles, one of them in the dense ring (`r >= r_in`,
    /// found from the annuli's area fractions): the ring is the union of
    /// these (a large or loose ring is many of them), with what grew onto
    /// them.
    Ring,
}

impl ComponentClass {
    /// All classes, in output order.
    pub const ALL: [ComponentClass; 5] = [
        Self::Isolated,
        Self::Dimer,
        Self::Chain,
        Self::Branched,
        Self::Ring,
    ];

    /// Lower-case name used in CSV and JSON files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Isolated => "isolated",
            Self::Dimer => "dimer",
            Self::Chain => "chain",
            Self::Branched => "branched",
            Self::Ring => "ring",
        }
    }
}

/// The box-counting dimension of a point set and the box sizes it was fitted over.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BoxDimension {
    /// Slope of `log N(s)` against `log (1/s)`.
    pub dimension: f64,
    /// Smallest and largest box side of the fit, um.
    pub fit_range_um: (f64, f64),
}

/// The morphology of one deposit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Morphology {
    /// Class of each particle's component, by particle.
    pub class_of: Vec<ComponentClass>,
    /// Each particle's component, numbered from 0 in the order of their
    /// first particle.
    pub component_of: Vec<u32>,
    /// Contacts of each particle.
    pub degree: Vec<u32>,
    /// `(class, size, count)`: how many components of each class and size.
    pub histogram: Vec<(ComponentClass, u32, u32)>,
    /// Inner edge of the dense ring `r_in`, um from the centre (`None`
    /// without a ring).
    pub inner_front_um: Option<f64>,
    /// Length of each snake, in particles from the tip to the dense ring.
    pub snake_lengths: Vec<u32>,
    /// Box-counting dimension of the particles inside `r_in` (`None` with too
    /// few of them or too narrow a range of box sizes).
    pub box_dimension: Option<BoxDimension>,
}

impl Morphology {
    /// Components of `class`.
    pub fn count(&self, class: ComponentClass) -> u32 {
        self.histogram
            .iter()
            .filter(|(c, _, _)| *c == class)
            .map(|(_, _, n)| n)
            .sum()
    }

    /// Mean size of the components of two or more particles not joined to
    /// the ring (`None` if there are none).
    pub fn mean_cluster_size(&self) -> Option<f64> {
        let (mut particles, mut clusters) = (0u64, 0u64);
        for &(class, size, n) in &self.histogram {
            if matches!(
                class,
                ComponentClass::Dimer | ComponentClass::Chain | ComponentClass::Branched
            ) {
                particles += size as u64 * n as u64;
                clusters += n as u64;
            }
        }
        (clusters > 0).then(|| particles as f64 / clusters as f64)
    }

    /// Mean snake length, in particles (`None` without snakes).
    pub fn mean_snake_length(&self) -> Option<f64> {
        let n = self.snake_lengths.len();
        (n > 0).then(|| self.snake_lengths.iter().map(|&l| l as f64).sum::<f64>() / n as f64)
    }
}

/// The contact graph: particles `i` and `j` touch when their centres are
/// within `factor (r_i + r_j)`.
pub fn contact_graph(positions: &[DVec2], radii: &[f64], factor: f64) -> NeighbourLists {
    let mut pairs: Vec<(u32, u32)> = Vec::new();
    let reach = factor * 2.0 * radii.iter().copied().fold(0.0, f64::max);
    for_each_pair_within(positions, reach, |i, j, d2| {
        let contact = factor * (radii[i] + radii[j]);
        if d2 <= contact * contact {
            pairs.push((i as u32, j as u32));
        }
    });
    NeighbourLists::from_pairs(positions.len(), &pairs)
}

/// The component of each particle (numbered from 0 in order of first particle).
fn components(graph: &NeighbourLists) -> (Vec<u32>, u32) {
    let n = graph.len();
    let mut component = vec![u32::MAX; n];
    let mut stack = Vec::new();
    let mut count = 0;
    for start in 0..n {
        if component[start] != u32::MAX {
            continue;
        }
        component[start] = count;
        stack.push(start);
        while let Some(i) = stack.pop() {
            for &j in graph.of(i) {
                if component[j as usize] == u32::MAX {
                    component[j as usize] = count;
                    stack.push(j as usize);
                }
            }
        }
        count += 1;
    }
    (component, count)
}

/// Analyses the deposit of discs at `positions` with `radii`, around
/// `centre`, at the run's contact rule [`CONTACT_FACTOR`].
pub fn analyse(positions: &[DVec2], radii: &[f64], centre: DVec2) -> Morphology {
    analyse_with(positions, radii, None, centre, CONTACT_FACTOR)
}

/// The box-counting dimension of the discs whose centres lie inside the
/// ring's inner front `r_in`, boxes from one mean diameter up to `r_in`.
fn dimension_inside(
    positions: &[DVec2],
    radii: &[f64],
    centre: DVec2,
    r_in: f64,
) -> Option<BoxDimension> {
    let mean_radius = radii.iter().sum::<f64>() / radii.len() as f64;
    let inside: Vec<DVec2> = positions
        .iter()
        .filter(|p| (**p - centre).length() < r_in)
        .map(|p| *p - centre)
        .collect();
    box_counting_dimension(&inside, 2.0 * mean_radius, r_in)
}

/// [`analyse`] with discs touching within `contact_factor (r_i + r_j)`,
/// and, for several sizes, each disc's species (each species' own ring is
/// found apart, [`ring_front_of_species`]).
pub fn analyse_with(
    positions: &[DVec2],
    radii: &[f64],
    species: Option<&[u8]>,
    centre: DVec2,
    contact_factor: f64,
) -> Morphology {
    assert_eq!(positions.len(), radii.len());
    let graph = contact_graph(positions, radii, contact_factor);
    let (component, count) = components(&graph);
    let degree: Vec<u32> = (0..graph.len()).map(|i| graph.of(i).len() as u32).collect();
    let mut size = vec![0u32; count as usize];
    let mut branched = vec![false; count as usize];
    for (i, &c) in component.iter().enumerate() {
        size[c as usize] += 1;
        branched[c as usize] |= degree[i] >= 3;
    }
    let inner_front_um = match species {
        Some(of) => ring_front_of_species(positions, radii, of, centre),
        None => ring_front(positions, radii, centre),
    };
    let in_ring = |i: usize| inner_front_um.is_some_and(|r| (positions[i] - centre).length() >= r);
    let mut ring = vec![false; count as usize];
    for (i, &c) in component.iter().enumerate() {
        ring[c as usize] |= in_ring(i) && size[c as usize] >= 2;
    }
    let class = |c: usize| match size[c] {
        _ if ring[c] => ComponentClass::Ring,
        1 => ComponentClass::Isolated,
        2 => ComponentClass::Dimer,
        _ if branched[c] => ComponentClass::Branched,
        _ => ComponentClass::Chain,
    };
    let mut histogram = std::collections::BTreeMap::new();
    for (c, &s) in size.iter().enumerate() {
        *histogram.entry((class(c), s)).or_insert(0u32) += 1;
    }
    let class_of: Vec<ComponentClass> = component.iter().map(|&c| class(c as usize)).collect();
    let snake_lengths = match inner_front_um {
        Some(r_in) => snakes(&graph, positions, centre, &component, &ring, r_in),
        None => Vec::new(),
    };
    let box_dimension =
        inner_front_um.and_then(|r_in| dimension_inside(positions, radii, centre, r_in));
    Morphology {
        class_of,
        component_of: component,
        degree,
        histogram: histogram.into_iter().map(|((c, s), n)| (c, s, n)).collect(),
        inner_front_um,
        snake_lengths,
        box_dimension,
    }
}

/// The ring of a deposit of several species: each species' own ring
/// ([`ring_front`] of its discs alone, in annuli of its own diameter: the
/// species of a drying drop ring apart, each where the film is as thick as
/// its own diameter), and the deposit's ring from the innermost of them to
/// the outer edge. `None` if no species has a ring.
pub fn ring_front_of_species(
    positions: &[DVec2],
    radii: &[f64],
    species: &[u8],
    centre: DVec2,
) -> Option<f64> {
    species_fronts(positions, radii, species, centre)
        .into_iter()
        .flatten()
        .reduce(f64::min)
}

/// Each species' own ring front (see [`ring_front_of_species`]), by index.
pub fn species_fronts(
    positions: &[DVec2],
    radii: &[f64],
    species: &[u8],
    centre: DVec2,
) -> Vec<Option<f64>> {
    let count = species.iter().map(|&s| s as usize + 1).max().unwrap_or(0);
    (0..count)
        .map(|s| {
            let (mine, mine_radii): (Vec<DVec2>, Vec<f64>) = positions
                .iter()
                .zip(radii)
                .zip(species)
                .filter(|(_, k)| **k as usize == s)
                .map(|((p, r), _)| (*p, *r))
                .unzip();
            ring_front(&mine, &mine_radii, centre)
        })
        .collect()
}

/// The dense ring's inner front `r_in`, from the area fractions of the
/// annuli (not from who touches whom): the unbroken run of dense annuli
/// from the outer edge ([`Annuli::dense_ring`]), when it holds at least
/// [`RING_MIN_FRACTION`] of the particles and is at least [`RING_CONTRAST`]
/// times as dense as the deposit inside it. `None`: no ring.
pub fn ring_front(positions: &[DVec2], radii: &[f64], centre: DVec2) -> Option<f64> {
    if positions.is_empty() {
        return None;
    }
    let annuli = Annuli::of(positions, radii, centre);
    let (first, r_in) = annuli.dense_ring()?;
    let last = annuli.index(r_in + 0.5 * annuli.width_um);
    let held = positions
        .iter()
        .filter(|p| (**p - centre).length() >= r_in)
        .count();
    let ring = annuli.mean_area_fraction(first, last + 1);
    let inside = annuli.mean_area_fraction(last + 1, annuli.area.len());
    let enough = held as f64 >= RING_MIN_FRACTION * positions.len() as f64;
    (enough && ring >= RING_CONTRAST * inside).then_some(r_in)
}

/// The snakes: particles of the ring component with one contact inside
/// `r_in`; each one's length is the number of particles on the shortest path
/// from it to a particle of the component at or beyond `r_in` (the tip
/// counted, the ring's particle not).
fn snakes(
    graph: &NeighbourLists,
    positions: &[DVec2],
    centre: DVec2,
    component: &[u32],
    ring: &[bool],
    r_in: f64,
) -> Vec<u32> {
    let inside = |i: usize| (positions[i] - centre).length() < r_in;
    let mut distance = vec![u32::MAX; graph.len()];
    let mut queue = std::collections::VecDeque::new();
    // A breadth-first search from every ring particle at or beyond r_in at
    // once gives each inner particle its hops to the dense ring.
    for i in 0..graph.len() {
        if ring[component[i] as usize] && !inside(i) {
            distance[i] = 0;
            queue.push_back(i);
        }
    }
    while let Some(i) = queue.pop_front() {
        for &j in graph.of(i) {
            let j = j as usize;
            if distance[j] == u32::MAX {
                distance[j] = distance[i] + 1;
                queue.push_back(j);
            }
        }
    }
    (0..graph.len())
        .filter(|&i| ring[component[i] as usize] && inside(i) && graph.of(i).len() == 1)
        .map(|i| distance[i])
        .collect()
}

/// Box-counting dimension of `points` (around the origin, within `extent_um`):
/// boxes of side `d`, `2 d`, `4 d`, ... up to `extent_um / 2`; the slope of
/// `log N` against `log (1/s)` by least squares. `None` with fewer than 10
/// points or fewer than three box sizes.
pub fn box_counting_dimension(
    points: &[DVec2],
    smallest_um: f64,
    extent_um: f64,
) -> Option<BoxDimension> {
    if points.len() < 10 || smallest_um.is_nan() || smallest_um <= 0.0 {
        return None;
    }
    let mut sizes = Vec::new();
    let mut s = smallest_um;
    while s <= extent_um / 2.0 && sizes.len() < 40 {
        sizes.push(s);
        s *= 2.0;
    }
    if sizes.len() < 3 {
        return None;
    }
    let mut boxes: Vec<(i64, i64)> = Vec::with_capacity(points.len());
    let logs: Vec<(f64, f64)> = sizes
        .iter()
        .map(|&s| {
            boxes.clear();
            boxes.extend(
                points
                    .iter()
                    .map(|p| ((p.x / s).floor() as i64, (p.y / s).floor() as i64)),
            );
            boxes.sort_unstable();
            boxes.dedup();
            ((1.0 / s).ln(), (boxes.len() as f64).ln())
        })
        .collect();
    let n = logs.len() as f64;
    let (mx, my) = (
        logs.iter().map(|l| l.0).sum::<f64>() / n,
        logs.iter().map(|l| l.1).sum::<f64>() / n,
    );
    let sxy: f64 = logs.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = logs.iter().map(|(x, _)| (x - mx) * (x - mx)).sum();
    Some(BoxDimension {
        dimension: sxy / sxx,
        fit_range_um: (sizes[0], *sizes.last().expect("three sizes")),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const R: f64 = 0.5;

    fn line(n: usize, from: DVec2, step: DVec2) -> Vec<DVec2> {
        (0..n).map(|k| from + step * k as f64).collect()
    }

    fn run(points: &[DVec2]) -> Morphology {
        analyse(points, &vec![R; points.len()], DVec2::ZERO)
    }

    #[test]
    fn a_straight_chain_of_five_is_one_chain() {
        let m = run(&line(5, DVec2::ZERO, DVec2::X));
        assert_eq!(m.degree, [1, 2, 2, 2, 1]);
        // Five particles are too few to be a ring.
        assert_eq!(m.count(ComponentClass::Ring), 0);
        assert_eq!(m.count(ComponentClass::Chain), 1);
        // Without a ring (more particles elsewhere), it is a chain.
        let mut points = line(5, DVec2::ZERO, DVec2::X);
        points.extend(
            (0..200).map(|k| DVec2::new(100.0 + 3.0 * (k % 20) as f64, 3.0 * (k / 20) as f64)),
        );
        let m = run(&points);
        assert_eq!(m.count(ComponentClass::Chain), 1);
        assert_eq!(m.count(ComponentClass::Isolated), 200);
        assert!(m.histogram.contains(&(ComponentClass::Chain, 5, 1)));
    }

    /// Isolated far-away particles, so that no component is the ring.
    fn with_scatter(mut points: Vec<DVec2>) -> Vec<DVec2> {
        points.extend(
            (0..400).map(|k| DVec2::new(200.0 + 3.0 * (k % 20) as f64, 3.0 * (k / 20) as f64)),
        );
        points
    }

    #[test]
    fn a_y_of_seven_is_one_branched_cluster() {
        // A stem of two, the junction, and two arms of two: seven particles,
        // the junction with three contacts.
        let mut points = line(3, DVec2::ZERO, DVec2::X);
        let junction = DVec2::new(2.0, 0.0);
        let (up, down) = (DVec2::from_angle(1.0), DVec2::from_angle(-1.0));
        points.extend([
            junction + up,
            junction + 2.0 * up,
            junction + down,
            junction + 2.0 * down,
        ]);
        let m = run(&with_scatter(points));
        assert_eq!(m.count(ComponentClass::Branched), 1);
        assert!(m.histogram.contains(&(ComponentClass::Branched, 7, 1)));
        assert_eq!(m.degree[2], 3);
        assert_eq!(m.count(ComponentClass::Chain), 0);
    }

    #[test]
    fn two_dimers_and_an_isolated_particle() {
        let points = vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(10.0, 0.0),
            DVec2::new(10.0, 1.0),
            DVec2::new(20.0, 20.0),
        ];
        let m = run(&with_scatter(points));
        assert_eq!(m.count(ComponentClass::Dimer), 2);
        assert_eq!(m.count(ComponentClass::Isolated), 401);
        assert_eq!(m.mean_cluster_size(), Some(2.0));
        assert_eq!(m.count(ComponentClass::Ring), 0);
    }

    #[test]
    fn touching_is_decided_at_1_02_times_the_contact_distance() {
        let contact = 2.0 * R;
        for (factor, touching) in [(1.019, true), (1.021, false)] {
            let points = vec![DVec2::ZERO, DVec2::new(factor * contact, 0.0)];
            let m = run(&with_scatter(points));
            assert_eq!(
                m.count(ComponentClass::Dimer),
                touching as u32,
                "at {factor}"
            );
        }
    }

    #[test]
    fn a_ring_patch_with_two_snakes_of_known_length() {
        // A close-packed band at radius 40-44 um (the ring), with two
        // straight radial chains of 6 and 3 particles growing inward from it.
        let mut points = Vec::new();
        let mut radius = 44.0;
        let mut innermost_row = 0;
        while radius >= 40.0 {
            innermost_row = (std::f64::consts::TAU * radius / 1.0).floor() as usize;
            for k in 0..innermost_row {
                let angle = std::f64::consts::TAU * k as f64 / innermost_row as f64;
                points.push(DVec2::from_angle(angle) * radius);
            }
            radius -= 0.9;
        }
        let innermost = radius + 0.9;
        // Each chain starts one diameter inside a particle of the innermost row.
        let at = |k: usize| std::f64::consts::TAU * k as f64 / innermost_row as f64;
        for (angle, length) in [(at(20), 6), (at(150), 3)] {
            let direction = DVec2::from_angle(angle);
            for k in 1..=length {
                points.push(direction * (innermost - k as f64));
            }
        }
        // A straggler just beyond the ring's edge, touching nothing (it made
        // a 900k-particle drop's ring vanish when the ring was the component
        // of the outermost particle).
        points.push(DVec2::new(0.0, 44.0 + 1.05));
        let m = run(&points);
        assert_eq!(m.count(ComponentClass::Ring), 1);
        assert_eq!(m.count(ComponentClass::Isolated), 1);
        let r_in = m.inner_front_um.unwrap();
        assert!(
            r_in > innermost - 2.0 && r_in < innermost + 0.5,
            "r_in {r_in}"
        );
        let mut lengths = m.snake_lengths.clone();
        lengths.sort();
        // Each snake's tip is `length` hops from the ring, minus the chain
        // particles that lie beyond r_in (counted as ring).
        let beyond = |l: u32| (1..=l).filter(|k| innermost - *k as f64 >= r_in).count() as u32;
        assert_eq!(lengths, [3 - beyond(3), 6 - beyond(6)]);
    }

    #[test]
    fn box_counting_gives_two_for_a_filled_square_and_one_for_a_line() {
        // Sides of 128 um: boxes of 1 to 32 um tile them exactly.
        let square: Vec<DVec2> = (0..256 * 256)
            .map(|k| DVec2::new((k % 256) as f64 * 0.5, (k / 256) as f64 * 0.5))
            .collect();
        let d = box_counting_dimension(&square, 1.0, 100.0).unwrap();
        assert!((d.dimension - 2.0).abs() < 0.05, "{d:?}");
        let line: Vec<DVec2> = (0..2560)
            .map(|k| DVec2::new(k as f64 * 0.05, 0.0))
            .collect();
        let d = box_counting_dimension(&line, 1.0, 100.0).unwrap();
        assert!((d.dimension - 1.0).abs() < 0.05, "{d:?}");
        assert!(box_counting_dimension(&line[..5], 1.0, 100.0).is_none());
    }
}
