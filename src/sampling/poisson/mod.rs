//! Poisson-disk point sets (filled in by the foundation issue).
