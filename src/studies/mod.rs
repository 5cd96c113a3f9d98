//! Tools built on runs: the validity assessment of `deposit check`
//! ([`validity`]), time-step convergence ([`convergence`]) with its reference
//! solution ([`reference`]), parameter sweeps ([`sweep`]) and benchmarks
//! ([`bench`], with the counting allocator [`alloc_counter`]), and the
//! morphology of any deposit file ([`analyse`]).

pub mod alloc_counter;
pub mod analyse;
pub mod bench;
pub mod check;
pub mod compare;
pub mod convergence;
pub mod reference;
pub mod sweep;
pub mod validation;
pub mod validity;
