//! The hash functions themselves, in the arithmetic a shader uses: wrapping `u32` for the integer
//! hashes, `f32` for the sine hash. Each is a pure function with its source named; none is
//! altered. Multi-dimensional keys are built from them in [`super::HashKind`].

/// The GLSL one-liner `fract(sin(dot(p, k)) · 43758.5453)` in f32 with the seed's constant, for a
/// 3-D point `p` and `k = (12.9898, 78.233, 37.719)` (the common 2-D constants, extended by a
/// third for the frame). `dot` is evaluated as a shader compiler would, with fused multiply-adds
/// (`p.z·k.z + (p.y·k.y + p.x·k.x)`), `sin` is the correctly range-reduced libm `sinf`, and
/// `fract(x) = x − floor(x)`.
///
/// Source: folklore; the earliest print is Rey 1998 ("On generating random numbers, with help of
/// y = [(a + x) sin(bx)] mod 1"); Jarzynski & Olano 2020 call it `trig`.
#[must_use]
#[inline]
pub fn sin_hash(p: [f32; 3]) -> f32 {
    fract(43_758.545_f32 * sin_dot(p).sin())
}

/// [`sin_hash`] with the sine evaluated as GPU special-function units do it: the argument is
/// first reduced in f32 as `r = fract(x · 1/(2π))`, then `sin(2π·r)` is exact. This models the
/// fast path (`sin.approx.f32`, `MUFU.SIN` after `RRO`) whose range reduction loses all
/// precision once `x/(2π)` exceeds 2²³: the fraction is then 0 and the hash returns 0.
#[must_use]
#[inline]
pub fn sin_hash_fast(p: [f32; 3]) -> f32 {
    let x = sin_dot(p);
    let r = fract(x * std::f32::consts::FRAC_1_PI * 0.5);
    let s = (f64::from(r) * std::f64::consts::TAU).sin() as f32;
    fract(43_758.545_f32 * s)
}

const SIN_K: [f32; 3] = [12.9898, 78.233, 37.719];

#[inline]
fn sin_dot(p: [f32; 3]) -> f32 {
    p[2].mul_add(SIN_K[2], p[1].mul_add(SIN_K[1], p[0] * SIN_K[0]))
}

/// GLSL `fract`: `x − floor(x)`, in `[0, 1)` for finite `x` (it can round to 1.0 for tiny
/// negative `x`, as on a GPU; callers that need `[0, 1)` clamp).
#[must_use]
#[inline]
pub fn fract(x: f32) -> f32 {
    x - x.floor()
}

/// The PCG hash (O'Neill's PCG-RXS-M-XS 32-bit output on one LCG step), as given by Jarzynski &
/// Olano 2020, "Hash Functions for GPU Rendering", JCGT 9(3).
#[must_use]
#[inline]
pub const fn pcg(v: u32) -> u32 {
    let state = v.wrapping_mul(747_796_405).wrapping_add(2_891_336_453);
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277_803_737);
    (word >> 22) ^ word
}

/// The LCG step both pcg3d and pcg4d start with (Numerical Recipes' constants).
#[inline]
const fn lcg(a: u32) -> u32 {
    a.wrapping_mul(1_664_525).wrapping_add(1_013_904_223)
}

/// `pcg3d` of Jarzynski & Olano 2020: an LCG step on each lane, two rounds of cross-lane
/// multiply-adds with an xor-shift between; three 32-bit outputs.
#[must_use]
#[inline]
pub const fn pcg3d(v: [u32; 3]) -> [u32; 3] {
    let mut x = lcg(v[0]);
    let mut y = lcg(v[1]);
    let mut z = lcg(v[2]);
    x = x.wrapping_add(y.wrapping_mul(z));
    y = y.wrapping_add(z.wrapping_mul(x));
    z = z.wrapping_add(x.wrapping_mul(y));
    x ^= x >> 16;
    y ^= y >> 16;
    z ^= z >> 16;
    x = x.wrapping_add(y.wrapping_mul(z));
    y = y.wrapping_add(z.wrapping_mul(x));
    z = z.wrapping_add(x.wrapping_mul(y));
    [x, y, z]
}

/// `pcg4d` of Jarzynski & Olano 2020: as [`pcg3d`] on four lanes (`x += y·w`, `y += z·x`,
/// `z += x·y`, `w += y·z`).
#[must_use]
#[inline]
pub const fn pcg4d(v: [u32; 4]) -> [u32; 4] {
    let mut x = lcg(v[0]);
    let mut y = lcg(v[1]);
    let mut z = lcg(v[2]);
    let mut w = lcg(v[3]);
    x = x.wrapping_add(y.wrapping_mul(w));
    y = y.wrapping_add(z.wrapping_mul(x));
    z = z.wrapping_add(x.wrapping_mul(y));
    w = w.wrapping_add(y.wrapping_mul(z));
    x ^= x >> 16;
    y ^= y >> 16;
    z ^= z >> 16;
    w ^= w >> 16;
    x = x.wrapping_add(y.wrapping_mul(w));
    y = y.wrapping_add(z.wrapping_mul(x));
    z = z.wrapping_add(x.wrapping_mul(y));
    w = w.wrapping_add(y.wrapping_mul(z));
    [x, y, z, w]
}

const PRIME32_2: u32 = 2_246_822_519;
const PRIME32_3: u32 = 3_266_489_917;
const PRIME32_4: u32 = 668_265_263;
const PRIME32_5: u32 = 374_761_393;

/// xxHash32's avalanche finaliser (Collet, xxHash).
#[inline]
const fn xx_avalanche(mut h: u32) -> u32 {
    h = PRIME32_2.wrapping_mul(h ^ (h >> 15));
    h = PRIME32_3.wrapping_mul(h ^ (h >> 13));
    h ^ (h >> 16)
}

/// xxhash32 on a 3-D key as Jarzynski & Olano 2020 give it (from Shadertoy `Xt3cDn`): the last
/// coordinate seeds the state, the others are absorbed by `h += k·PRIME32_3; h = rotl(h,17)·PRIME32_4`,
/// then xxHash32's avalanche. (Not the byte-stream xxHash32 of a 12-byte message: no length term.)
#[must_use]
#[inline]
pub const fn xxhash32_3d(p: [u32; 3]) -> u32 {
    let mut h = p[2]
        .wrapping_add(PRIME32_5)
        .wrapping_add(p[0].wrapping_mul(PRIME32_3));
    h = PRIME32_4.wrapping_mul(h.rotate_left(17));
    h = h.wrapping_add(p[1].wrapping_mul(PRIME32_3));
    h = PRIME32_4.wrapping_mul(h.rotate_left(17));
    xx_avalanche(h)
}

/// Thomas Wang's 32-bit integer hash (as on Bob Jenkins' integer-hash page).
#[must_use]
#[inline]
pub const fn wang(mut v: u32) -> u32 {
    v = (v ^ 61) ^ (v >> 16);
    v = v.wrapping_mul(9);
    v ^= v >> 4;
    v = v.wrapping_mul(0x27d4_eb2d);
    v ^ (v >> 15)
}

/// Inigo Quilez's "Integer Hash - III" (Shadertoy `4tXyWN`, 2017): two LCG-style multiplies of
/// shifted, swapped lanes; 2-D key, one 32-bit output.
#[must_use]
#[inline]
pub const fn iqint3(x: [u32; 2]) -> u32 {
    const K: u32 = 1_103_515_245;
    let qx = K.wrapping_mul((x[0] >> 1) ^ x[1]);
    let qy = K.wrapping_mul((x[1] >> 1) ^ x[0]);
    K.wrapping_mul(qx ^ (qy >> 3))
}

/// Hugo Elias's integer noise as Inigo Quilez published it on Shadertoy, "Integer Hash - I"
/// (`llGSzw`, 2017), the integer hash most Shadertoy noise descends from:
/// `n = (n << 13) ^ n; n·(n²·15731 + 789221) + 1376312589`.
#[must_use]
#[inline]
pub const fn hugo_elias(mut n: u32) -> u32 {
    n ^= n << 13;
    n.wrapping_mul(n.wrapping_mul(n).wrapping_mul(15_731).wrapping_add(789_221))
        .wrapping_add(1_376_312_589)
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference values computed by hand from the published definitions (wrapping u32 arithmetic).
    #[test]
    fn pcg_matches_its_definition_at_zero() {
        // state = 2891336453; word = ((state >> (10 + 4)) ^ state) · 277803737.
        let state: u32 = 2_891_336_453;
        let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277_803_737);
        assert_eq!(pcg(0), (word >> 22) ^ word);
        assert_eq!(state >> 28, 10);
    }

    #[test]
    fn wang_and_elias_known_values() {
        // wang(0): v = 61 → 549 → 549 ^ 34 = 515 → ·0x27d4eb2d → ^ >> 15.
        let mut v: u32 = 61 * 9;
        v ^= v >> 4;
        v = v.wrapping_mul(0x27d4_eb2d);
        assert_eq!(wang(0), v ^ (v >> 15));
        // Hugo Elias: n = 0 gives the additive constant.
        assert_eq!(hugo_elias(0), 1_376_312_589);
        // n = 1: (1 << 13) ^ 1 = 8193.
        let n: u32 = 8193;
        let expect = n
            .wrapping_mul(n.wrapping_mul(n).wrapping_mul(15_731).wrapping_add(789_221))
            .wrapping_add(1_376_312_589);
        assert_eq!(hugo_elias(1), expect);
    }

    #[test]
    fn pcg3d_and_pcg4d_start_from_the_lcg_constant() {
        // A zero key: every lane starts at 1013904223; pcg3d and pcg4d differ (cross terms).
        let a = pcg3d([0, 0, 0]);
        let b = pcg4d([0, 0, 0, 0]);
        assert_ne!(a[0], b[0]);
        let c: u32 = 1_013_904_223;
        let x1 = c.wrapping_add(c.wrapping_mul(c));
        let y1 = c.wrapping_add(c.wrapping_mul(x1));
        let z1 = c.wrapping_add(x1.wrapping_mul(y1));
        let (x2, y2, z2) = (x1 ^ (x1 >> 16), y1 ^ (y1 >> 16), z1 ^ (z1 >> 16));
        assert_eq!(a[0], x2.wrapping_add(y2.wrapping_mul(z2)));
    }

    #[test]
    fn sin_hash_matches_the_glsl_expression_at_small_coordinates() {
        // p = (0.5, 0.5, 0): dot = 0.5·12.9898 + 0.5·78.233 = 45.6114.
        let h = sin_hash([0.5, 0.5, 0.0]);
        let d: f64 = 45.6114;
        let expect = (43_758.545_3 * d.sin()).rem_euclid(1.0);
        assert!((f64::from(h) - expect).abs() < 0.01, "{h} vs {expect}");
        assert!((0.0..1.0).contains(&h));
    }

    #[test]
    fn fast_sine_collapses_at_large_arguments() {
        // x/(2π) ≥ 2²³ has no fractional bits left in f32: the GPU-style reduction gives sin = 0.
        let big = 2.0e6f32;
        assert_eq!(sin_hash_fast([big, big, 0.0]), 0.0);
        assert_ne!(sin_hash([big, big, 0.0]), 0.0);
    }
}
