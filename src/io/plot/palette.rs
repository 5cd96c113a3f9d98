//! Every colour of every picture, in one place: the states, the series of
//! the charts (one colour per species too, the same in the deposit pictures
//! and in the charts), the component classes of the morphology picture, the
//! greys of the ring's components, and the colour map of `|psi6|`.

use plotters::style::RGBColor;

use crate::model::components::ColourState;

/// Colour of each state in every picture.
pub fn state_colour(state: ColourState) -> RGBColor {
    match state {
        ColourState::Green => RGBColor(46, 160, 67),
        ColourState::Yellow => RGBColor(230, 180, 0),
        ColourState::Black => RGBColor(0, 0, 0),
        ColourState::Red => RGBColor(200, 30, 30),
    }
}

/// Line colours of the charts with several series (matplotlib's tab10).
pub const SERIES: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The colour of series `k`.
pub fn series(k: usize) -> RGBColor {
    SERIES[k % SERIES.len()]
}

/// The colour of species `k`, in the deposit pictures and the charts alike.
pub fn species(k: usize) -> RGBColor {
    series(k)
}

/// Colours of the component classes (isolated, dimer, chain, branched) in
/// the morphology picture; the ring's components are greys.
pub const CLASSES: [(&str, RGBColor); 4] = [
    ("isolated", RGBColor(230, 140, 20)),
    ("dimer", RGBColor(200, 40, 160)),
    ("chain", RGBColor(30, 120, 220)),
    ("branched", RGBColor(20, 160, 90)),
];

/// A grey for the `k`-th component of the ring: six shades from dark to
/// light, so that neighbouring arcs differ.
pub fn ring_grey(k: usize) -> RGBColor {
    const SHADES: [u8; 6] = [70, 150, 105, 185, 125, 90];
    let v = SHADES[k % SHADES.len()];
    RGBColor(v, v, v)
}

/// The colour of `|psi6|` in [0, 1] (viridis, from dark purple at 0 to
/// yellow at 1; nine stops, linear between them).
pub fn order_colour(value: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    let x = value.clamp(0.0, 1.0) * (STOPS.len() - 1) as f64;
    let k = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - k as f64;
    let mix = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The colour of a disc without a `|psi6|` in the order map.
pub const NO_ORDER: RGBColor = RGBColor(215, 215, 215);

/// The fixing radius `R_f(t)` in the front chart.
pub const FIXING_RADIUS: RGBColor = RGBColor(30, 80, 200);
/// The ring's inner front `r_in(t)` and its band in the front chart.
pub const RING_FRONT: RGBColor = RGBColor(200, 30, 30);
/// A moving contact line's `R(t)` in the front chart.
pub const MOVING_LINE: RGBColor = RGBColor(30, 140, 60);
/// A prediction drawn against the measurement (Deegan's front, dashed).
pub const PREDICTION: RGBColor = RGBColor(90, 90, 90);
/// The contact line's circle in the deposit pictures.
pub const CONTACT_CIRCLE: RGBColor = RGBColor(150, 150, 150);
/// The circles where a stick-jump line was pinned before.
pub const PINNED_LINE: RGBColor = RGBColor(110, 110, 110);
/// The ring's inner front drawn over the morphology picture.
pub const INNER_FRONT_MARK: RGBColor = RGBColor(0, 0, 0);
/// The annuli too sparse for `|psi6|` in the order profile.
pub const SPARSE_BAND: RGBColor = RGBColor(225, 225, 225);
