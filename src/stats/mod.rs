//! Statistical harness: χ² on planar domains, KS, Šidák correction, two-level tests.

pub mod consistency;
pub mod ks;
pub mod quadrature;
