//! What a run measures: observables of one configuration ([`radial`]), the
//! headline numbers of one repeat in one table ([`observables`]), the record
//! of a repeat ([`repeat`]), statistics over repeats ([`ensemble`]) and the
//! catalogue of every number a summary holds ([`catalogue`]).

pub mod annuli;
pub mod catalogue;
pub mod contacts;
pub mod deposit;
pub mod ensemble;
pub mod hexatic;
pub mod morphology;
pub mod neighbours;
pub mod observables;
pub mod order_profile;
pub mod radial;
pub mod repeat;
pub mod rings;
pub mod roughness;
pub mod species;

/// A minimal random-number generator for the tests' synthetic
/// configurations (a 64-bit linear congruential one: its top 53 bits a
/// fraction in `[0, 1)`).
#[cfg(test)]
pub(crate) struct Lcg(pub(crate) u64);

#[cfg(test)]
impl Lcg {
    /// The next fraction in `[0, 1)`.
    pub(crate) fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}
