//! The particles' checks: one size and count, or a list of species, each
//! named, counted and sized within [`MAX_SIZE_RATIO`] of the others.

use super::{Checked, Checker, MAX_PARTICLES};
use crate::scene::schema::*;
use crate::scene::text::{sanitize, show_number};

pub(super) fn particles(c: &Checker, p: &ParticleSpec) -> Checked {
    if p.species.is_some() {
        return species(c, p);
    }
    if p.count == 0 && p.radius_um == 0.0 {
        return c.fail(
            "particles",
            "has neither `count` and `radius_um` (one size) nor `species` (several): \
             (count: 9000, radius_um: 0.35) or (species: [(name: \"small\", count: 6000, radius_um: 0.25), ...])"
                .into(),
        );
    }
    if p.count == 0 {
        return c.fail(
            "particles.count",
            "is 0; a scene needs at least 1 particle".into(),
        );
    }
    c.count_in(
        "particles.count",
        p.count as u64,
        1..=MAX_PARTICLES,
        "particles",
    )?;
    c.positive("particles.radius_um", p.radius_um, "um")?;
    c.in_range(
        "particles.radius_um",
        p.radius_um,
        |v| (1e-4..=1e4).contains(&v),
        "in [1e-4, 1e4] um (colloids: paper 0.35)",
    )
}

/// The largest ratio of two species' radii: the overlap scan reads a block
/// of `(2 ceil(2 sqrt(2) ratio) + 1)^2` cells (MODEL.md "Particle sizes").
pub const MAX_SIZE_RATIO: f64 = 10.0;

/// The species list: 1 to 8 species, each named (distinct names of letters,
/// digits, `-`, `_`), counted and sized, no single-size fields beside it.
fn species(c: &Checker, p: &ParticleSpec) -> Checked {
    const FIELD: &str = "particles.species";
    if p.count != 0 || p.radius_um != 0.0 {
        return c.fail(
            "particles",
            "has both `species` and the single-size `count`/`radius_um`; give one form: \
             the species list with each species' count and radius_um"
                .into(),
        );
    }
    let list = p.species_list();
    c.count_in(
        FIELD,
        list.len() as u64,
        1..=crate::model::species::MAX_SPECIES as u64,
        "species",
    )?;
    for (k, s) in list.iter().enumerate() {
        one_species(c, k, s, &list[..k])?;
    }
    let (small, large) = (p.smallest_radius_um(), p.largest_radius_um());
    if large > MAX_SIZE_RATIO * small {
        return c.fail(
            FIELD,
            format!(
                "radii from {} to {} um differ by more than {MAX_SIZE_RATIO} times; \
                 the cell list's scans grow as the square of the ratio: keep it at most {MAX_SIZE_RATIO}",
                show_number(small),
                show_number(large)
            ),
        );
    }
    let total: u64 = list.iter().map(|s| s.count as u64).sum();
    c.count_in(FIELD, total, 1..=MAX_PARTICLES, "particles in all")
}

/// Species `k` (0-based) of the list, after the `earlier` ones: its name
/// (unique, not one the outputs use), count, radius and diffusivity.
fn one_species(c: &Checker, k: usize, s: &SpeciesSpec, earlier: &[SpeciesSpec]) -> Checked {
    const FIELD: &str = "particles.species";
    let at = format!("species {} (\"{}\")", k + 1, sanitize(&s.name, 40));
    species_name(c, &at, s, earlier)?;
    if s.count == 0 {
        return c.fail(
            FIELD,
            format!("{at}: count is 0; each species needs at least 1 particle"),
        );
    }
    if !(s.radius_um.is_finite() && (1e-4..=1e4).contains(&s.radius_um)) {
        return c.fail(
            FIELD,
            format!(
                "{at}: radius_um is {}; must be a positive number of um in [1e-4, 1e4] (paper: 0.35)",
                show_number(s.radius_um)
            ),
        );
    }
    if let Some(d) = s.diffusivity_um2_per_s
        && !(d.is_finite() && d > 0.0)
    {
        return c.fail(
            FIELD,
            format!(
                "{at}: diffusivity_um2_per_s is {}; must be a positive, finite number of um^2/s \
                 (or left out: Stokes-Einstein from diffusion.diffusivity_um2_per_s)",
                show_number(d)
            ),
        );
    }
    Ok(())
}

/// A species' name (`at` says which species): 1 to 40 letters, digits, `-`
/// or `_` (it names output columns), unlike the `earlier` species' names and
/// not a name the outputs take.
fn species_name(c: &Checker, at: &str, s: &SpeciesSpec, earlier: &[SpeciesSpec]) -> Checked {
    const FIELD: &str = "particles.species";
    let valid_name = !s.name.is_empty()
        && s.name.len() <= 40
        && s.name
            .chars()
            .all(|ch| ch.is_ascii_alphanumeric() || "-_".contains(ch));
    if !valid_name {
        return c.fail(
            FIELD,
            format!("{at}: name must be 1 to 40 letters, digits, - or _ (it names output columns)"),
        );
    }
    if earlier.iter().any(|o| o.name == s.name) {
        return c.fail(
            FIELD,
            format!("{at}: the name is used twice; names must differ"),
        );
    }
    if s.name == "all" || s.name == "particles" {
        return c.fail(
            FIELD,
            format!(
                "{at}: the name is taken by the outputs (profile.csv's `all` rows are every particle's; `particles` is one size's): choose another"
            ),
        );
    }
    Ok(())
}
