//! Exact planar geometry (filled in by the foundation issue).
