//! Statistical harness: χ² on planar domains, KS, Šidák correction, two-level tests.

pub mod chi2;
pub mod consistency;
pub mod ks;
pub mod quadrature;
mod region;
pub mod sidak;
