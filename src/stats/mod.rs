//! Statistical harness: χ² on planar domains, KS, Šidák correction, two-level tests.

pub mod chi2;
#[cfg(test)]
pub(crate) mod consistency;
pub mod ks;
pub mod quadrature;
mod region;
pub mod sidak;
