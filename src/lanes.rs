//! SIMD lanes for the packet path: [`Lanes`] over `glam::Vec4` (4 lanes, SSE on x86-64, the
//! portable baseline), over `F32x8` (8 lanes, AVX2) and over `F32x16` (16 lanes, AVX-512F), the
//! wider two chosen at run time.
//!
//! Every operation is lane-wise IEEE-754 f32 arithmetic (add, sub, mul, div, sqrt, min, max,
//! compare, bitwise select) with no fused multiply-add, so a lane's value does not depend on the
//! packet width: 16-, 8- and 4-lane renders are bitwise equal (`tests/render_simd.rs`).
//! `min`/`max` keep SSE's operand order (`minps(a, b)` returns `b` when either is NaN) on all.

use glam::{BVec4A, Vec4};
use std::ops::{Add, BitAnd, BitOr, Div, Mul, Not, Sub};

/// Lane-wise square root.
#[inline]
pub(crate) fn sqrt4(v: Vec4) -> Vec4 {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::_mm_sqrt_ps;
        // SAFETY: SSE2 is part of the x86_64 baseline.
        #[allow(unused_unsafe)]
        unsafe {
            Vec4::from(_mm_sqrt_ps(v.into()))
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        Vec4::from_array(v.to_array().map(f32::sqrt))
    }
}

/// A lane mask (all-ones or all-zeros per lane).
pub trait Mask: Copy + BitAnd<Output = Self> + BitOr<Output = Self> + Not<Output = Self> {
    /// Whether any lane is set.
    fn any(self) -> bool;
    /// Every lane set.
    fn all() -> Self;
    /// One bit per lane, lane 0 in bit 0.
    fn bits(self) -> u32;
}

/// `N` f32 lanes.
pub trait Lanes:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self>
{
    /// Its mask type.
    type M: Mask;
    /// Number of lanes.
    const N: usize;
    /// Every lane `v`.
    fn splat(v: f32) -> Self;
    /// Lane `k` is `f(k)`.
    fn from_fn(f: impl FnMut(usize) -> f32) -> Self;
    /// Lanes from consecutive 4-lane quads (`N / 4` of them).
    fn from_quads(q: &[Vec4]) -> Self;
    /// The first `N` values of `a` (`a.len() ≥ N`).
    fn load(a: &[f32]) -> Self;
    /// Lane `k`.
    fn lane(self, k: usize) -> f32;
    /// Add each lane's `(r, g, b)` to `sum` and its square to `sum2`, in f64, lane by lane in
    /// lane order (the fourth channel gets `+0`): the same sums, bitwise, at every width.
    fn accumulate(rgb: [Self; 3], sum: &mut [f64; 4], sum2: &mut [f64; 4]);
    /// Lane-wise minimum, `minps(self, o)`.
    fn min(self, o: Self) -> Self;
    /// Lane-wise maximum, `maxps(self, o)`.
    fn max(self, o: Self) -> Self;
    /// Lane-wise |x|.
    fn abs(self) -> Self;
    /// Lane-wise IEEE square root.
    fn sqrt(self) -> Self;
    /// `1 / x` by division.
    fn recip(self) -> Self;
    /// Magnitude of `self`, sign of `s`.
    fn copysign(self, s: Self) -> Self;
    /// `m ? t : f`, lane-wise.
    fn select(m: Self::M, t: Self, f: Self) -> Self;
    /// `<`.
    fn lt(self, o: Self) -> Self::M;
    /// `<=`.
    fn le(self, o: Self) -> Self::M;
    /// `>`.
    fn gt(self, o: Self) -> Self::M;
    /// `>=`.
    fn ge(self, o: Self) -> Self::M;
    /// `==`.
    fn eq(self, o: Self) -> Self::M;
    /// Lanes where `floor(x) + floor(y)` is even, with `x`, `y` clamped to ±1e9 (NaN → −1e9)
    /// and a wrapping integer sum: the scalar `fast_floor` checkerboard.
    fn checker_even(x: Self, y: Self) -> Self::M;
}

impl Mask for BVec4A {
    #[inline(always)]
    fn any(self) -> bool {
        BVec4A::any(self)
    }
    #[inline(always)]
    fn all() -> Self {
        BVec4A::splat(true)
    }
    #[inline(always)]
    fn bits(self) -> u32 {
        self.bitmask()
    }
}

impl Lanes for Vec4 {
    type M = BVec4A;
    const N: usize = 4;
    #[inline(always)]
    fn splat(v: f32) -> Self {
        Vec4::splat(v)
    }
    #[inline(always)]
    fn from_fn(f: impl FnMut(usize) -> f32) -> Self {
        Vec4::from_array(std::array::from_fn(f))
    }
    #[inline(always)]
    fn from_quads(q: &[Vec4]) -> Self {
        q[0]
    }
    #[inline(always)]
    fn load(a: &[f32]) -> Self {
        Vec4::from_slice(a)
    }
    #[inline(always)]
    fn lane(self, k: usize) -> f32 {
        self[k]
    }
    #[inline(always)]
    fn accumulate(rgb: [Self; 3], sum: &mut [f64; 4], sum2: &mut [f64; 4]) {
        let [x, y, z] = rgb.map(|v| v.to_array());
        for ((x, y), z) in x.into_iter().zip(y).zip(z) {
            let v = [x, y, z, 0.0].map(f64::from);
            for ((s, s2), v) in sum.iter_mut().zip(sum2.iter_mut()).zip(v) {
                *s += v;
                *s2 += v * v;
            }
        }
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        Vec4::min(self, o)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        Vec4::max(self, o)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Vec4::abs(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        sqrt4(self)
    }
    #[inline(always)]
    fn recip(self) -> Self {
        Vec4::recip(self)
    }
    #[inline(always)]
    fn copysign(self, s: Self) -> Self {
        Vec4::copysign(self, s)
    }
    #[inline(always)]
    fn select(m: BVec4A, t: Self, f: Self) -> Self {
        Vec4::select(m, t, f)
    }
    #[inline(always)]
    fn lt(self, o: Self) -> BVec4A {
        self.cmplt(o)
    }
    #[inline(always)]
    fn le(self, o: Self) -> BVec4A {
        self.cmple(o)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> BVec4A {
        self.cmpgt(o)
    }
    #[inline(always)]
    fn ge(self, o: Self) -> BVec4A {
        self.cmpge(o)
    }
    #[inline(always)]
    fn eq(self, o: Self) -> BVec4A {
        self.cmpeq(o)
    }
    #[inline(always)]
    fn checker_even(x: Self, y: Self) -> BVec4A {
        checker_even4(x, y)
    }
}

/// [`Lanes::checker_even`] on four lanes.
#[inline(always)]
fn checker_even4(x: Vec4, y: Vec4) -> BVec4A {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{
            __m128, __m128i, _mm_add_epi32, _mm_and_si128, _mm_castps_si128, _mm_cmpgt_ps,
            _mm_cvtepi32_ps, _mm_cvttps_epi32, _mm_set1_epi32,
        };
        // SAFETY: SSE2 is part of the x86_64 baseline; inputs are clamped to the i32 range.
        #[allow(unused_unsafe)]
        unsafe {
            let floor = |v: Vec4| -> __m128i {
                let c: __m128 = v.max(Vec4::splat(-1e9)).min(Vec4::splat(1e9)).into();
                let i = _mm_cvttps_epi32(c);
                // Truncation rounded up (negative non-integers): subtract 1 (mask = −1).
                _mm_add_epi32(i, _mm_castps_si128(_mm_cmpgt_ps(_mm_cvtepi32_ps(i), c)))
            };
            let odd = _mm_and_si128(_mm_add_epi32(floor(x), floor(y)), _mm_set1_epi32(1));
            Vec4::from(_mm_cvtepi32_ps(odd)).cmpeq(Vec4::ZERO)
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let f = |v: f32| v.max(-1e9).min(1e9).floor() as i32;
        let e: [bool; 4] = std::array::from_fn(|k| f(x[k]).wrapping_add(f(y[k])) & 1 == 0);
        BVec4A::new(e[0], e[1], e[2], e[3])
    }
}

#[cfg(target_arch = "x86_64")]
pub(crate) use avx2::{F32x8, avx2_available};
#[cfg(target_arch = "x86_64")]
pub(crate) use avx512::{F32x16, avx512_available};

#[cfg(target_arch = "x86_64")]
mod avx2 {
    //! Eight lanes in one `__m256`. Every method is `#[inline(always)]` and is only reached from
    //! `#[target_feature(enable = "avx2")]` functions, after [`avx2_available`] said yes: the
    //! intrinsics inline there (a call from baseline code would not be legal on a CPU without
    //! AVX).

    use super::{Lanes, Mask};
    use glam::Vec4;
    use std::arch::x86_64::*;
    use std::ops::{Add, BitAnd, BitOr, Div, Mul, Not, Sub};

    /// Whether this CPU runs the 8-lane path (cached by the detection macro).
    #[must_use]
    pub(crate) fn avx2_available() -> bool {
        std::arch::is_x86_feature_detected!("avx2")
    }

    /// Eight f32 lanes.
    #[derive(Clone, Copy, Debug)]
    #[repr(transparent)]
    pub(crate) struct F32x8(__m256);

    /// Eight lane masks.
    #[derive(Clone, Copy, Debug)]
    #[repr(transparent)]
    pub(crate) struct M8(__m256);

    // SAFETY (every `unsafe` below): AVX/AVX2 intrinsics on values of this module's types,
    // which exist only on the AVX2 path (see the module note).

    macro_rules! binop {
        ($tr:ident, $f:ident, $ty:ident, $intr:ident) => {
            impl $tr for $ty {
                type Output = Self;
                #[inline(always)]
                fn $f(self, o: Self) -> Self {
                    Self(unsafe { $intr(self.0, o.0) })
                }
            }
        };
    }
    binop!(Add, add, F32x8, _mm256_add_ps);
    binop!(Sub, sub, F32x8, _mm256_sub_ps);
    binop!(Mul, mul, F32x8, _mm256_mul_ps);
    binop!(Div, div, F32x8, _mm256_div_ps);
    binop!(BitAnd, bitand, M8, _mm256_and_ps);
    binop!(BitOr, bitor, M8, _mm256_or_ps);

    impl Not for M8 {
        type Output = Self;
        #[inline(always)]
        fn not(self) -> Self {
            Self(unsafe { _mm256_xor_ps(self.0, _mm256_castsi256_ps(_mm256_set1_epi32(-1))) })
        }
    }

    impl Mask for M8 {
        #[inline(always)]
        fn any(self) -> bool {
            unsafe { _mm256_movemask_ps(self.0) != 0 }
        }
        #[inline(always)]
        fn all() -> Self {
            Self(unsafe { _mm256_castsi256_ps(_mm256_set1_epi32(-1)) })
        }
        #[inline(always)]
        fn bits(self) -> u32 {
            unsafe { _mm256_movemask_ps(self.0) as u32 }
        }
    }

    /// Four samples' `(r, g, b)` quads (`q[c]` = channel `c` of four lanes), transposed into
    /// `(r, g, b, 0)` rows by shuffles and added in lane order, widened to f64, to `s` and
    /// their squares to `s2`. Plain function, not a closure (see the module note).
    #[inline(always)]
    pub(super) fn add_quad(q: [__m128; 3], s: &mut __m256d, s2: &mut __m256d) {
        unsafe {
            let [x, y, z] = q;
            let zero = _mm_setzero_ps();
            let (xy_lo, xy_hi) = (_mm_unpacklo_ps(x, y), _mm_unpackhi_ps(x, y));
            let (z_lo, z_hi) = (_mm_unpacklo_ps(z, zero), _mm_unpackhi_ps(z, zero));
            let rows = [
                _mm_movelh_ps(xy_lo, z_lo),
                _mm_movehl_ps(z_lo, xy_lo),
                _mm_movelh_ps(xy_hi, z_hi),
                _mm_movehl_ps(z_hi, xy_hi),
            ];
            for r in rows {
                let v = _mm256_cvtps_pd(r);
                *s = _mm256_add_pd(*s, v);
                *s2 = _mm256_add_pd(*s2, _mm256_mul_pd(v, v));
            }
        }
    }

    impl F32x8 {
        #[inline(always)]
        fn cmp<const P: i32>(self, o: Self) -> M8 {
            M8(unsafe { _mm256_cmp_ps::<P>(self.0, o.0) })
        }
        #[inline(always)]
        fn to_array(self) -> [f32; 8] {
            // SAFETY: same size, every bit pattern valid.
            unsafe { std::mem::transmute(self.0) }
        }
    }

    impl Lanes for F32x8 {
        type M = M8;
        const N: usize = 8;
        #[inline(always)]
        fn splat(v: f32) -> Self {
            Self(unsafe { _mm256_set1_ps(v) })
        }
        #[inline(always)]
        fn from_fn(f: impl FnMut(usize) -> f32) -> Self {
            let a: [f32; 8] = std::array::from_fn(f);
            // SAFETY: same size, every bit pattern valid.
            Self(unsafe { std::mem::transmute::<[f32; 8], __m256>(a) })
        }
        #[inline(always)]
        fn from_quads(q: &[Vec4]) -> Self {
            Self(unsafe { _mm256_set_m128(q[1].into(), q[0].into()) })
        }
        #[inline(always)]
        fn load(a: &[f32]) -> Self {
            let a: &[f32; 8] = a[..8].try_into().expect("8 lanes");
            Self(unsafe { _mm256_loadu_ps(a.as_ptr()) })
        }
        #[inline(always)]
        fn lane(self, k: usize) -> f32 {
            self.to_array()[k]
        }
        #[inline(always)]
        fn accumulate(rgb: [Self; 3], sum: &mut [f64; 4], sum2: &mut [f64; 4]) {
            let [x, y, z] = [rgb[0].0, rgb[1].0, rgb[2].0];
            unsafe {
                let halves = [
                    [
                        _mm256_castps256_ps128(x),
                        _mm256_castps256_ps128(y),
                        _mm256_castps256_ps128(z),
                    ],
                    [
                        _mm256_extractf128_ps::<1>(x),
                        _mm256_extractf128_ps::<1>(y),
                        _mm256_extractf128_ps::<1>(z),
                    ],
                ];
                let (mut s, mut s2) = (
                    _mm256_loadu_pd(sum.as_ptr()),
                    _mm256_loadu_pd(sum2.as_ptr()),
                );
                for q in halves {
                    add_quad(q, &mut s, &mut s2);
                }
                _mm256_storeu_pd(sum.as_mut_ptr(), s);
                _mm256_storeu_pd(sum2.as_mut_ptr(), s2);
            }
        }
        #[inline(always)]
        fn min(self, o: Self) -> Self {
            Self(unsafe { _mm256_min_ps(self.0, o.0) })
        }
        #[inline(always)]
        fn max(self, o: Self) -> Self {
            Self(unsafe { _mm256_max_ps(self.0, o.0) })
        }
        #[inline(always)]
        fn abs(self) -> Self {
            Self(unsafe { _mm256_and_ps(self.0, _mm256_castsi256_ps(_mm256_set1_epi32(i32::MAX))) })
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            Self(unsafe { _mm256_sqrt_ps(self.0) })
        }
        #[inline(always)]
        fn recip(self) -> Self {
            Self::splat(1.0) / self
        }
        #[inline(always)]
        fn copysign(self, s: Self) -> Self {
            let m = Self::splat(-0.0).0;
            Self(unsafe { _mm256_or_ps(_mm256_and_ps(s.0, m), _mm256_andnot_ps(m, self.0)) })
        }
        #[inline(always)]
        fn select(m: M8, t: Self, f: Self) -> Self {
            // glam's select: (f & !m) | (t & m).
            Self(unsafe { _mm256_or_ps(_mm256_andnot_ps(m.0, f.0), _mm256_and_ps(t.0, m.0)) })
        }
        #[inline(always)]
        fn lt(self, o: Self) -> M8 {
            self.cmp::<_CMP_LT_OS>(o)
        }
        #[inline(always)]
        fn le(self, o: Self) -> M8 {
            self.cmp::<_CMP_LE_OS>(o)
        }
        #[inline(always)]
        fn gt(self, o: Self) -> M8 {
            self.cmp::<_CMP_GT_OS>(o)
        }
        #[inline(always)]
        fn ge(self, o: Self) -> M8 {
            self.cmp::<_CMP_GE_OS>(o)
        }
        #[inline(always)]
        fn eq(self, o: Self) -> M8 {
            self.cmp::<_CMP_EQ_OQ>(o)
        }
        #[inline(always)]
        fn checker_even(x: Self, y: Self) -> M8 {
            unsafe {
                let floor = |v: Self| -> __m256i {
                    let c = v.max(Self::splat(-1e9)).min(Self::splat(1e9)).0;
                    let i = _mm256_cvttps_epi32(c);
                    let up = _mm256_cmp_ps::<_CMP_GT_OS>(_mm256_cvtepi32_ps(i), c);
                    _mm256_add_epi32(i, _mm256_castps_si256(up))
                };
                let odd =
                    _mm256_and_si256(_mm256_add_epi32(floor(x), floor(y)), _mm256_set1_epi32(1));
                Self(_mm256_cvtepi32_ps(odd)).eq(Self::splat(0.0))
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod avx512 {
    //! Sixteen lanes in one `__m512`, masks in one `__mmask16`. As in `avx2`: every method is
    //! `#[inline(always)]` and only reached from `#[target_feature(enable = "avx512f,avx512dq")]`
    //! functions after [`avx512_available`] said yes. Blends, compares and integer ops give the
    //! same lane values as the AVX2 forms (a blend picks a whole lane, as the and/or select does).

    use super::{Lanes, Mask};
    use glam::Vec4;
    use std::arch::x86_64::*;
    use std::ops::{Add, BitAnd, BitOr, Div, Mul, Not, Sub};

    /// Whether this CPU runs the 16-lane path: AVX-512F, and DQ for the sampler's 64-bit
    /// multiplies (cached by the detection macro).
    #[must_use]
    pub(crate) fn avx512_available() -> bool {
        std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512dq")
    }

    /// Sixteen f32 lanes.
    #[derive(Clone, Copy, Debug)]
    #[repr(transparent)]
    pub(crate) struct F32x16(__m512);

    /// Sixteen lane masks, one bit each.
    #[derive(Clone, Copy, Debug)]
    #[repr(transparent)]
    pub(crate) struct M16(__mmask16);

    // SAFETY (every `unsafe` below): AVX-512F intrinsics on values of this module's types,
    // which exist only on the AVX-512 path (see the module note).

    macro_rules! binop {
        ($tr:ident, $f:ident, $intr:ident) => {
            impl $tr for F32x16 {
                type Output = Self;
                #[inline(always)]
                fn $f(self, o: Self) -> Self {
                    Self(unsafe { $intr(self.0, o.0) })
                }
            }
        };
    }
    binop!(Add, add, _mm512_add_ps);
    binop!(Sub, sub, _mm512_sub_ps);
    binop!(Mul, mul, _mm512_mul_ps);
    binop!(Div, div, _mm512_div_ps);

    impl BitAnd for M16 {
        type Output = Self;
        #[inline(always)]
        fn bitand(self, o: Self) -> Self {
            Self(self.0 & o.0)
        }
    }
    impl BitOr for M16 {
        type Output = Self;
        #[inline(always)]
        fn bitor(self, o: Self) -> Self {
            Self(self.0 | o.0)
        }
    }
    impl Not for M16 {
        type Output = Self;
        #[inline(always)]
        fn not(self) -> Self {
            Self(!self.0)
        }
    }

    impl Mask for M16 {
        #[inline(always)]
        fn any(self) -> bool {
            self.0 != 0
        }
        #[inline(always)]
        fn all() -> Self {
            Self(u16::MAX)
        }
        #[inline(always)]
        fn bits(self) -> u32 {
            u32::from(self.0)
        }
    }

    impl F32x16 {
        #[inline(always)]
        fn cmp<const P: i32>(self, o: Self) -> M16 {
            M16(unsafe { _mm512_cmp_ps_mask::<P>(self.0, o.0) })
        }
        #[inline(always)]
        fn bits(self) -> __m512i {
            unsafe { _mm512_castps_si512(self.0) }
        }
        #[inline(always)]
        fn from_bits(i: __m512i) -> Self {
            Self(unsafe { _mm512_castsi512_ps(i) })
        }
    }

    impl Lanes for F32x16 {
        type M = M16;
        const N: usize = 16;
        #[inline(always)]
        fn splat(v: f32) -> Self {
            Self(unsafe { _mm512_set1_ps(v) })
        }
        #[inline(always)]
        fn from_fn(f: impl FnMut(usize) -> f32) -> Self {
            let a: [f32; 16] = std::array::from_fn(f);
            // SAFETY: same size, every bit pattern valid.
            Self(unsafe { std::mem::transmute::<[f32; 16], __m512>(a) })
        }
        #[inline(always)]
        fn from_quads(q: &[Vec4]) -> Self {
            let q: [Vec4; 4] = [q[0], q[1], q[2], q[3]];
            // SAFETY: same size, every bit pattern valid.
            Self(unsafe { std::mem::transmute::<[Vec4; 4], __m512>(q) })
        }
        #[inline(always)]
        fn load(a: &[f32]) -> Self {
            let a: &[f32; 16] = a[..16].try_into().expect("16 lanes");
            Self(unsafe { _mm512_loadu_ps(a.as_ptr()) })
        }
        #[inline(always)]
        fn lane(self, k: usize) -> f32 {
            // SAFETY: same size, every bit pattern valid.
            let a = unsafe { std::mem::transmute::<__m512, [f32; 16]>(self.0) };
            a[k]
        }
        #[inline(always)]
        fn accumulate(rgb: [Self; 3], sum: &mut [f64; 4], sum2: &mut [f64; 4]) {
            let [x, y, z] = [rgb[0].0, rgb[1].0, rgb[2].0];
            unsafe {
                let quads = [
                    [
                        _mm512_castps512_ps128(x),
                        _mm512_castps512_ps128(y),
                        _mm512_castps512_ps128(z),
                    ],
                    [
                        _mm512_extractf32x4_ps::<1>(x),
                        _mm512_extractf32x4_ps::<1>(y),
                        _mm512_extractf32x4_ps::<1>(z),
                    ],
                    [
                        _mm512_extractf32x4_ps::<2>(x),
                        _mm512_extractf32x4_ps::<2>(y),
                        _mm512_extractf32x4_ps::<2>(z),
                    ],
                    [
                        _mm512_extractf32x4_ps::<3>(x),
                        _mm512_extractf32x4_ps::<3>(y),
                        _mm512_extractf32x4_ps::<3>(z),
                    ],
                ];
                let (mut s, mut s2) = (
                    _mm256_loadu_pd(sum.as_ptr()),
                    _mm256_loadu_pd(sum2.as_ptr()),
                );
                for q in quads {
                    super::avx2::add_quad(q, &mut s, &mut s2);
                }
                _mm256_storeu_pd(sum.as_mut_ptr(), s);
                _mm256_storeu_pd(sum2.as_mut_ptr(), s2);
            }
        }
        #[inline(always)]
        fn min(self, o: Self) -> Self {
            Self(unsafe { _mm512_min_ps(self.0, o.0) })
        }
        #[inline(always)]
        fn max(self, o: Self) -> Self {
            Self(unsafe { _mm512_max_ps(self.0, o.0) })
        }
        #[inline(always)]
        fn abs(self) -> Self {
            Self::from_bits(unsafe { _mm512_and_si512(self.bits(), _mm512_set1_epi32(i32::MAX)) })
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            Self(unsafe { _mm512_sqrt_ps(self.0) })
        }
        #[inline(always)]
        fn recip(self) -> Self {
            Self::splat(1.0) / self
        }
        #[inline(always)]
        fn copysign(self, s: Self) -> Self {
            unsafe {
                let m = _mm512_set1_epi32(i32::MIN);
                Self::from_bits(_mm512_or_si512(
                    _mm512_and_si512(s.bits(), m),
                    _mm512_andnot_si512(m, self.bits()),
                ))
            }
        }
        #[inline(always)]
        fn select(m: M16, t: Self, f: Self) -> Self {
            Self(unsafe { _mm512_mask_blend_ps(m.0, f.0, t.0) })
        }
        #[inline(always)]
        fn lt(self, o: Self) -> M16 {
            self.cmp::<_CMP_LT_OS>(o)
        }
        #[inline(always)]
        fn le(self, o: Self) -> M16 {
            self.cmp::<_CMP_LE_OS>(o)
        }
        #[inline(always)]
        fn gt(self, o: Self) -> M16 {
            self.cmp::<_CMP_GT_OS>(o)
        }
        #[inline(always)]
        fn ge(self, o: Self) -> M16 {
            self.cmp::<_CMP_GE_OS>(o)
        }
        #[inline(always)]
        fn eq(self, o: Self) -> M16 {
            self.cmp::<_CMP_EQ_OQ>(o)
        }
        #[inline(always)]
        fn checker_even(x: Self, y: Self) -> M16 {
            // A plain function, not a closure, so that it inlines into the AVX-512 caller.
            #[inline(always)]
            fn floor(v: F32x16) -> __m512i {
                unsafe {
                    let c = v.max(F32x16::splat(-1e9)).min(F32x16::splat(1e9)).0;
                    let i = _mm512_cvttps_epi32(c);
                    // Truncation rounded up (negative non-integers): subtract 1.
                    let up = _mm512_cmp_ps_mask::<_CMP_GT_OS>(_mm512_cvtepi32_ps(i), c);
                    _mm512_mask_sub_epi32(i, up, i, _mm512_set1_epi32(1))
                }
            }
            unsafe {
                let sum = _mm512_add_epi32(floor(x), floor(y));
                M16(_mm512_testn_epi32_mask(sum, _mm512_set1_epi32(1)))
            }
        }
    }
}
