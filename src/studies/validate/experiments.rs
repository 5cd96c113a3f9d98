//! The committed ADC runs' ring set beside experiments on real drops: its
//! morphology, its order profile (Marin et al.'s ordered outer ring) and the
//! roughness of its inner front (Yunker et al.'s growth exponents). The
//! experiments are not this model, so the rows are set beside them.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};

use super::show_observable;

/// The growth exponent of the ring's inner front against Yunker et al.'s
/// three universality classes. Their experiments are not this model, so the
/// rows are set beside them, not passed or failed.
pub(super) fn roughness_section(results: &Path) -> Result<String> {
    let mut out = String::from(
        "\n## The roughness of the ring's inner front (Yunker et al., PRL 110, 035501, 2013)\n\n\
         The front's width `w(t)` over sectors of about 4 `d_p` and its growth exponent \
         `beta` (`w ~ t^beta`, 0.1 `t_max` to `t_cri`), mean ± sd of the 10 per-repeat \
         fits (MODEL.md, \"The front's roughness\"). Yunker et al. measured `beta` = 0.5 for \
         spheres (a Poisson-like process: columns grow independently), 0.33 (KPZ) for \
         slightly anisotropic ellipsoids and 0.68 (KPZ with quenched disorder) for strongly \
         anisotropic ones. This model's discs are spheres, so 0.5 is the class to expect \
         if its front grew as theirs did.\n\n\
         | scene | `beta` | width at `t_cri`, `d_p` | Yunker et al., spheres |\n\
         | --- | --- | --- | --- |\n",
    );
    for scene in ["a-1s", "ac-1s", "adc-1s", "adc-10s"] {
        let _ = writeln!(
            out,
            "| {scene} | {} | {} | 0.5 |",
            show_observable(results, scene, "front_roughness_beta")?,
            show_observable(results, scene, "front_width_dp")?,
        );
    }
    out.push_str(
        "\nNot the spheres' class, and no growth class at all. Without diffusion the \
         front is a fringe of radial chains a few diameters deep whose width grows with \
         an exponent near 0.7, above the 1/2 of independent columns and the 1/3 of the \
         KPZ class. The flux onto the front grows as the drop dries (the flow speed goes \
         as `1 / (t_max - t)`), which steepens `w(t)`; against the front's mean advance \
         instead of time the exponent is about 0.6 (`results/paper.md`). An exponent above \
         1/2 is also the mark of shadowing (a chain that gets ahead screens its neighbours \
         from what arrives) or of unstable growth, not of a universality class. With \
         diffusion the front is flat to within a particle: its width starts at the \
         measurement's floor (a flat front of touching discs reads 0.16 `d_p`) and stays \
         below one window (one `d_p`), so `beta`, though the repeats agree on it, is not a \
         measurable growth exponent there. This drop's \
         ring is 15-30 layers deep and built in an accelerating flow.\n",
    );
    Ok(out)
}

/// The ring's order profile of the ADC paper runs, from `order_profile.csv`,
/// the first 16 annuli from the outer edge.
pub(super) fn order_section(results: &Path) -> Result<String> {
    let mut out = String::from(
        "\n## The ring's order profile (Marin et al., PRL 107, 085502, 2011)\n\n\
         Mean `|psi6|` ± sd over 10 repeats and the area fraction, per annulus of width \
         `d_p` from the deposit's outer edge (`order_profile.csv`). Marin et al. saw the \
         ring ordered at its outer edge and disordered inside.\n\n\
         | from edge, d_p | ADC 1 s `|psi6|` | area fraction | ADC 10 s `|psi6|` | area fraction |\n\
         | ---: | --- | ---: | --- | ---: |\n",
    );
    let read = |scene: &str| -> Result<Vec<Vec<String>>> {
        let path = results.join(scene).join("order_profile.csv");
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        Ok(text
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect())
    };
    let (short, long) = (read("adc-1s")?, read("adc-10s")?);
    let cell = |row: Option<&Vec<String>>| -> (String, String) {
        let Some(r) = row else {
            return ("-".into(), "-".into());
        };
        let num = |k: usize| r.get(k).and_then(|v| v.parse::<f64>().ok());
        let psi = match (num(2), num(3)) {
            (Some(m), Some(sd)) => format!("{m:.3} ± {sd:.3}"),
            (Some(m), None) => format!("{m:.3}"),
            _ => "-".into(),
        };
        (psi, num(4).map_or("-".into(), |a| format!("{a:.3}")))
    };
    for k in 0..16 {
        let ((p1, a1), (p10, a10)) = (cell(short.get(k)), cell(long.get(k)));
        let _ = writeln!(out, "| {}.5 | {p1} | {a1} | {p10} | {a10} |", k);
    }
    out.push_str(&order_verdict(
        &profile_numbers(&short),
        &profile_numbers(&long),
    ));
    Ok(out)
}

/// `(|psi6| mean, area fraction mean)` of each annulus of an order profile.
fn profile_numbers(rows: &[Vec<String>]) -> Vec<(f64, f64)> {
    rows.iter()
        .filter_map(|r| {
            let num = |k: usize| r.get(k).and_then(|v| v.parse::<f64>().ok());
            Some((num(2)?, num(4)?))
        })
        .collect()
}

/// What the two profiles say about Marin et al.'s ordered outer ring, with
/// the numbers read from the profiles: the dense ring is the run of annuli,
/// after the outermost, with area fraction at least 0.7.
/// The annuli after the outermost whose area fraction is at least 0.7, in
/// order until the first below: each one's index and `|psi6|`.
fn dense_annuli(profile: &[(f64, f64)]) -> Vec<(usize, f64)> {
    profile
        .iter()
        .enumerate()
        .skip(1)
        .take_while(|(_, (_, area))| *area >= 0.7)
        .map(|(k, (psi, _))| (k, *psi))
        .collect()
}

/// The lowest and highest `|psi6|` of some annuli.
fn psi_range(annuli: &[(usize, f64)]) -> (f64, f64) {
    annuli
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (_, p)| {
            (lo.min(*p), hi.max(*p))
        })
}

fn order_verdict(short: &[(f64, f64)], long: &[(f64, f64)]) -> String {
    let (dense_short, dense_long) = (dense_annuli(short), dense_annuli(long));
    if dense_short.is_empty() || dense_long.is_empty() {
        return "\nNo annulus after the outermost reaches area fraction 0.7: no dense ring \
                to read.\n"
            .into();
    }
    let (lo_short, hi_short) = psi_range(&dense_short);
    let (_, hi_long) = psi_range(&dense_long);
    let disordered = dense_short.iter().map(|(_, p)| p).sum::<f64>() / dense_short.len() as f64;
    // Where the 10 s ring is within 0.03 of its best, and where, past that,
    // it falls below halfway to the 1 s ring's mean.
    let ordered: Vec<usize> = dense_long
        .iter()
        .filter(|(_, p)| *p >= hi_long - 0.03)
        .map(|(k, _)| *k)
        .collect();
    let halfway = 0.5 * (hi_long + disordered);
    let last_ordered = *ordered.last().unwrap_or(&0);
    let crossover = long
        .iter()
        .enumerate()
        .skip(last_ordered)
        .find(|(_, (p, _))| *p < halfway);
    let crossing = crossover.map_or("beyond the profile".into(), |(k, (_, area))| {
        format!("at {k}.5 `d_p` from the edge (area fraction {area:.2})")
    });
    format!(
        "\nWhat it says (the numbers are read from the profiles above). **At 1 s the \
         answer is no**: apart from the outermost row, lined up along the band's edge \
         ({:.2}), `|psi6|` is {lo_short:.2}-{hi_short:.2} across the whole dense ring \
         (area fraction at least 0.7), with no ordered outer part: particles arrive faster \
         than they can rattle into place (`t_max` < `d_p^2/D`). **At 10 s, yes, in part**: \
         the ring is ordered, `|psi6|` up to {hi_long:.2}, from {} to {} `d_p` from the \
         edge, and the order falls below halfway to the 1 s ring's mean ({disordered:.2}) \
         {crossing}, where the ring ends. The inner rows are the ones deposited last, when \
         the flow speeds up towards `t_max` and particles arrive too fast to order, which \
         is the mechanism Marin et al. proposed (the \"rush hour\"); this model has no flow \
         singularity inside the band, and its outermost rows ({:.2}, {:.2}) are less ordered \
         than the middle of the ring, which their experiments did not show.\n",
        short[0].0,
        ordered.first().copied().unwrap_or(0),
        last_ordered + 1,
        long[0].0,
        long.get(1).map_or(f64::NAN, |r| r.0),
    )
}

/// The morphology of the ADC paper runs, from their `summary.json`.
pub(super) fn morphology_section(results: &Path) -> Result<String> {
    let mut out = String::from(
        "\n## Morphology of the paper's ADC runs\n\nFrom `summary.json`'s `morphology` \
         (mean ± sd over 10 repeats; MODEL.md \"Morphology\" defines each). No published \
         value exists for this model's cluster sizes, snake counts or fractal dimension: \
         Kolegov & Barash describe the chains only qualitatively, and the calibration of \
         Zolotarev & Kolegov (2021) is for another parameter set. So these are our \
         numbers, with nothing to pass or fail against.\n\n\
         | scene | branched clusters | chains | mean cluster size | snakes | mean snake length | box dimension inside r_in (fit range, um) |\n\
         | --- | --- | --- | --- | --- | --- | --- |\n",
    );
    for scene in ["adc-1s", "adc-10s"] {
        let path = results.join(scene).join("summary.json");
        let v: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(&path)
                .with_context(|| format!("cannot read {}", path.display()))?,
        )?;
        let m = &v["morphology"];
        let stat = |s: &serde_json::Value| match s["mean"].as_f64() {
            Some(mean) => format!("{mean:.2} ± {:.2}", s["sd"].as_f64().unwrap_or(0.0)),
            None => "-".into(),
        };
        let range = m["box_fit_range_um"]
            .as_array()
            .map(|r| {
                format!(
                    " ({:.1}-{:.1})",
                    r[0].as_f64().unwrap_or(0.0),
                    r[1].as_f64().unwrap_or(0.0)
                )
            })
            .unwrap_or_default();
        let _ = writeln!(
            out,
            "| {scene} | {} | {} | {} | {} | {} | {}{range} |",
            stat(&m["components"]["branched"]),
            stat(&m["components"]["chain"]),
            stat(&m["mean_cluster_size"]),
            stat(&m["snakes"]),
            stat(&m["mean_snake_length"]),
            stat(&m["box_dimension"]),
        );
    }
    Ok(out)
}
