//! What a run measures: observables of one configuration ([`observe`]), the
//! headline numbers of one repeat in one table ([`observables`]), the record
//! of a repeat ([`repeat`]), statistics over repeats ([`ensemble`]) and the
//! catalogue of every number a summary holds ([`catalogue`]).

pub mod catalogue;
pub mod ensemble;
pub mod morphology;
pub mod observables;
pub mod observe;
pub mod order_profile;
pub mod repeat;
pub mod species;
