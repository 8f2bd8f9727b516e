//! Statistical harness: χ² on planar domains, KS, Šidák correction, two-level tests.
