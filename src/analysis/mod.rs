//! What a run measures: observables of one configuration ([`observe`]) and
//! statistics over repeats ([`ensemble`]).

pub mod ensemble;
pub mod observe;
