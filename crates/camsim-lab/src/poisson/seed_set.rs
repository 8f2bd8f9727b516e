//! The seed reference's pre-computed "16-point Poisson disk" (a GLSL `vec2 poissonDisk[16]`).
//!
//! Copied digit for digit from the seed. Measured (tests below and in
//! `crates/camsim-lab/tests/poisson.rs`; `papers/lagae-dutre-2008-poisson-quality.md`): it is
//! **not** a disk kernel. Eight of its 16 points lie outside the unit circle (up to radius ≈
//! 1.234); all lie in the square `[−1, 1]²` (the largest coordinate magnitude is 0.99706507), so
//! its domain is `[−1, 1]²`.

/// The seed's 16 points, in `[−1, 1]²`.
pub const SEED_POISSON_16: [[f64; 2]; 16] = [
    [-0.942_016_24, -0.399_062_16],
    [0.945_586_09, -0.768_907_25],
    [-0.094_184_10, -0.929_388_70],
    [0.344_959_38, 0.293_877_60],
    [-0.915_885_81, 0.457_714_32],
    [-0.815_442_32, -0.879_124_64],
    [-0.382_775_43, 0.276_768_45],
    [0.974_843_98, 0.756_483_79],
    [0.443_233_25, -0.975_115_54],
    [0.537_429_81, -0.473_734_20],
    [-0.264_969_11, -0.418_930_23],
    [0.791_975_14, 0.190_901_88],
    [-0.241_888_40, 0.997_065_07],
    [-0.814_099_55, 0.914_375_90],
    [0.199_841_26, 0.786_413_67],
    [0.143_831_61, -0.141_007_90],
];
