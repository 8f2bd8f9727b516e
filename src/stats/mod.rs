//! Statistical harness: χ² on planar domains, KS, Šidák correction, two-level tests.

pub mod chi2;
pub mod sidak;
