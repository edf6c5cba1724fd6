//! f64 SIMD lanes for the traction integrand ([`super::traction_simd`]): a small lane
//! trait with three implementations picked at run time, and the vectorised exp, expm1, ln,
//! sin/cos and asinh the integrand needs.
//!
//! **Why `std::arch` with detection, not `wide` or `pulp`.** `wide` picks its instruction
//! set at compile time (`target_feature`), so the default `x86-64` build would run SSE2
//! (2 lanes) on an AVX-512 machine. `pulp` does run-time dispatch, but its API changes
//! between minor versions and its transcendental functions are not f64-accurate enough to
//! bound here. The integrand needs only about twenty lane operations (add, mul, fma, div,
//! sqrt, min/max, compare/select and two integer tricks for 2ⁿ and the exponent field), so
//! [`Lanes`] wraps exactly those for AVX-512 (8 lanes), AVX2+FMA (4 lanes) and a portable
//! array of 4 plain `f64` (any target; LLVM may still vectorise it). The kernels are
//! written once, generic over [`Lanes`], `#[inline(always)]`, and instantiated inside one
//! `#[target_feature]` entry point per instruction set, so every intrinsic inlines.
//!
//! **The functions and their error.** All are the classic fdlibm/Cody-Waite
//! constructions, branch-free over lanes:
//! - `exp`: x = n ln2 + r, |r| ≤ ln2/2 (ln2 split hi/lo), expm1(r) by its Taylor series to
//!   r¹³ (truncation < 2⁻⁵⁶ relative), 2ⁿ built in the exponent field. Input clamped to
//!   [−708, 709] (normal results only; the integrand's arguments lie within ±60).
//! - `expm1`: the same reduction, 2ⁿ·expm1(r) + (2ⁿ − 1) by one fma, so it keeps full
//!   relative accuracy for tiny |x| (the Newtonian limit τ ≈ τ_L·x). Input clamped to
//!   [−60, 709] (expm1(−60) = −1 to double precision).
//! - `ln`: x = 2ᵏ m, m ∈ [√½, √2), fdlibm's `log` kernel (s = f/(2 + f), degree-14 odd
//!   series). Positive normal inputs only. On AVX-512 and AVX2 a table-driven kernel
//!   replaces it (below).
//! - `exp2`, `exp2m1`, `exp2_pair` (2ᵃ, 2ᵃ − 1, (2ᵃ, 2⁻ᵃ) for |a| ≤ 1020, not clamped): the
//!   integrand's exponentials in base 2, with log₂e folded into their constants so the
//!   reduction a = n + f is exact. Portable: the series above on f ln2.
//!
//! **The table kernels** (`Lanes::ln_kernel`, `exp2_kernel`, `exp2m1_kernel`,
//! `exp2_pair_kernel`, overridden for [`Avx512`] and [`Avx2`], written once over
//! [`TableLanes`]): a 16-entry table (on AVX-512 held in two registers, one `vpermt2pd` per
//! lookup; on AVX2 one gather) shrinks the reduced interval, so the polynomials are short.
//! 2ᵃ: n = round(16a), r = a − n/16 exact (|r| ≤ 1/32), 2^(j/16) from the table, 2ʳ − 1 of
//! degree 6, ⌊n/16⌋ added into the exponent field: 14 instructions against 24. ln:
//! m ∈ [0.75, 1.5) and the exponent (`getmant`/`getexp`; on AVX2 the exponent field and
//! the mantissa, halved from 1.5 on), c = j/16 nearest m from the table (c = 1 exactly near
//! m = 1, so ln keeps its relative accuracy at x → 1), r = m/c − 1 by one fma
//! (|r| ≤ 1/24), ln(1 + r) of degree 10: 20 instructions against 35, and no division. 2ᵃ − 1 adds the table's low part and a degree-7 fit with
//! k(0) = ln2 held, so it is relative-accurate near 0. The fits are Chebyshev interpolants
//! rounded to doubles; `benches/fit_simd_kernels.py` (mpmath) regenerates them and prints
//! each fit's own error (1.5e-17 and below). All of them stay within 2 ulp of libm.
//! - `sin_cos`: Cody-Waite reduction by π/2 in four parts (exact products up to
//!   |x| ≈ 2²⁰), fdlibm's `__kernel_sin`/`__kernel_cos` on |r| ≤ π/4.
//! - `asinh(x)` = ln(x + √(x² + 1)), x ≥ 0: absolute error ~1e-16 (only used for the
//!   edge map's stretch, where absolute error is what matters).
//!
//! The error bounds are measured against the platform libm (glibc: < 1 ulp) in
//! `tests/suite/traction_simd.rs` over dense samples of the argument ranges the integrand sees;
//! docs/model.md (traction section) states the figures.

// The kernels' constants are fdlibm's published 20-digit decimals, kept verbatim (each
// rounds to the intended double).
#![allow(clippy::excessive_precision)]

use std::ops::{Add, Div, Mul, Neg, Sub};

/// One f64 vector type and its mask type.
pub trait Lanes: Copy {
    const N: usize;
    type V: Copy
        + Add<Output = Self::V>
        + Sub<Output = Self::V>
        + Mul<Output = Self::V>
        + Div<Output = Self::V>
        + Neg<Output = Self::V>;
    type M: Copy;

    fn splat(x: f64) -> Self::V;
    /// Loads `N` values from `s[0..N]`.
    fn load(s: &[f64]) -> Self::V;
    fn store(v: Self::V, s: &mut [f64]);
    /// a·b + c (fused where the instruction set has it).
    fn fma(a: Self::V, b: Self::V, c: Self::V) -> Self::V;
    fn sqrt(a: Self::V) -> Self::V;
    fn min(a: Self::V, b: Self::V) -> Self::V;
    fn max(a: Self::V, b: Self::V) -> Self::V;
    fn lt(a: Self::V, b: Self::V) -> Self::M;
    fn gt(a: Self::V, b: Self::V) -> Self::M;
    fn eq(a: Self::V, b: Self::V) -> Self::M;
    fn and(a: Self::M, b: Self::M) -> Self::M;
    fn or(a: Self::M, b: Self::M) -> Self::M;
    /// m ? a : b, lane by lane.
    fn select(m: Self::M, a: Self::V, b: Self::V) -> Self::V;
    /// 2ⁿ for integral n ∈ [−1022, 1023] held as f64.
    fn pow2i(n: Self::V) -> Self::V;
    /// (biased exponent field as f64, mantissa scaled into [1, 2)) of positive normal x.
    fn frexp(x: Self::V) -> (Self::V, Self::V);
    fn sum(v: Self::V) -> f64;
    /// 1/x for finite nonzero x, within 1 ulp (a division unless overridden).
    #[inline(always)]
    fn recip(x: Self::V) -> Self::V {
        Self::splat(1.0) / x
    }
    /// √x for finite x ≥ 0, within 1 ulp (the IEEE square root unless overridden).
    #[inline(always)]
    fn sqrt_fast(x: Self::V) -> Self::V {
        Self::sqrt(x)
    }
    /// [`ln`]'s kernel: fdlibm's unless the lane type has a table-driven one.
    #[inline(always)]
    fn ln_kernel(x: Self::V) -> Self::V {
        ln_fdlibm::<Self>(x)
    }
    /// [`exp2`]'s kernel: the Taylor series on |r| ≤ ln2/2 unless the lane type has a
    /// table-driven one.
    #[inline(always)]
    fn exp2_kernel(a: Self::V) -> Self::V {
        exp2_series::<Self>(a)
    }
    /// [`exp2_pair`]'s kernel, likewise.
    #[inline(always)]
    fn exp2_pair_kernel(a: Self::V) -> (Self::V, Self::V) {
        exp2_pair_series::<Self>(a)
    }
    /// [`exp2m1`]'s kernel, likewise.
    #[inline(always)]
    fn exp2m1_kernel(a: Self::V) -> Self::V {
        exp2m1_series::<Self>(a)
    }
}

/// Lane types with the bit operations of the table-driven kernels ([`ln_table`],
/// [`exp2_table`], [`exp2_pair_table`], [`exp2m1_table`]), which are written once over them:
/// AVX-512 and AVX2. `bits` is a double whose integer pattern holds k = round(16a) (the
/// bits of 16a + MAGIC, [`reduce16`]).
pub trait TableLanes: Lanes {
    /// `tab[k mod 16]` per lane.
    fn lookup16(tab: &[f64; 16], bits: Self::V) -> Self::V;
    /// y·2^⌊k/16⌋ (y·2^−⌊k/16⌋ when `down`), by an integer add into y's exponent field.
    fn scale_exponent<const DOWN: bool>(y: Self::V, bits: Self::V) -> Self::V;
    /// 2^(e − 1023) with the exponent field e = ⌊pattern/16⌋ + `bias` (mod 2¹², the pattern
    /// being `bits`' integer one, mantissa 0). With `bias` = 1023 less MAGIC's share of
    /// ⌊pattern/16⌋ that is 2^⌊k/16⌋ (e within 1..2046 for |a| ≤ 1020).
    fn pow2_of_bits(bits: Self::V, bias: i64) -> Self::V;
    /// (m, e) with x = m·2ᵉ, m ∈ [0.75, 1.5), for positive normal x.
    fn mant_exp(x: Self::V) -> (Self::V, Self::V);
}

/// 1.5·2⁵²: adding and subtracting it rounds |x| < 2⁵¹ to the nearest integer, and the low
/// bits of x + MAGIC are that integer.
const MAGIC: f64 = 6_755_399_441_055_744.0;
/// 2⁵²: the exponent field OR-ed into it reads back as an integer.
const TWO52: f64 = 4_503_599_627_370_496.0;
const EXP_BITS: u64 = 0x4330_0000_0000_0000;

#[inline(always)]
fn pow2i_bits(n: f64) -> f64 {
    f64::from_bits(((n + MAGIC).to_bits().wrapping_add(1023)) << 52)
}

#[inline(always)]
fn frexp_bits(x: f64) -> (f64, f64) {
    let b = x.to_bits();
    (
        f64::from_bits((b >> 52) | EXP_BITS) - TWO52,
        f64::from_bits((b & 0x000F_FFFF_FFFF_FFFF) | 0x3FF0_0000_0000_0000),
    )
}

/// Portable lanes: four plain f64 (any target).
#[derive(Clone, Copy, Debug)]
pub struct Portable;

#[derive(Clone, Copy, Debug)]
pub struct P4(pub [f64; 4]);

macro_rules! p4_binop {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for P4 {
            type Output = P4;
            #[inline(always)]
            fn $f(self, o: P4) -> P4 {
                P4(std::array::from_fn(|i| self.0[i] $op o.0[i]))
            }
        }
    };
}
p4_binop!(Add, add, +);
p4_binop!(Sub, sub, -);
p4_binop!(Mul, mul, *);
p4_binop!(Div, div, /);
impl Neg for P4 {
    type Output = P4;
    #[inline(always)]
    fn neg(self) -> P4 {
        P4(self.0.map(|x| -x))
    }
}

#[inline(always)]
fn p4_map2(a: P4, b: P4, f: impl Fn(f64, f64) -> f64) -> P4 {
    P4(std::array::from_fn(|i| f(a.0[i], b.0[i])))
}

impl Lanes for Portable {
    const N: usize = 4;
    type V = P4;
    type M = [bool; 4];
    #[inline(always)]
    fn splat(x: f64) -> P4 {
        P4([x; 4])
    }
    #[inline(always)]
    fn load(s: &[f64]) -> P4 {
        P4([s[0], s[1], s[2], s[3]])
    }
    #[inline(always)]
    fn store(v: P4, s: &mut [f64]) {
        s[..4].copy_from_slice(&v.0);
    }
    #[inline(always)]
    fn fma(a: P4, b: P4, c: P4) -> P4 {
        // Fused only where the target has the instruction (software fma is slow).
        P4(std::array::from_fn(|i| {
            if cfg!(target_feature = "fma") || cfg!(target_arch = "aarch64") {
                a.0[i].mul_add(b.0[i], c.0[i])
            } else {
                a.0[i] * b.0[i] + c.0[i]
            }
        }))
    }
    #[inline(always)]
    fn sqrt(a: P4) -> P4 {
        P4(a.0.map(f64::sqrt))
    }
    #[inline(always)]
    fn min(a: P4, b: P4) -> P4 {
        p4_map2(a, b, |x, y| if x < y { x } else { y })
    }
    #[inline(always)]
    fn max(a: P4, b: P4) -> P4 {
        p4_map2(a, b, |x, y| if x > y { x } else { y })
    }
    #[inline(always)]
    fn lt(a: P4, b: P4) -> [bool; 4] {
        std::array::from_fn(|i| a.0[i] < b.0[i])
    }
    #[inline(always)]
    fn gt(a: P4, b: P4) -> [bool; 4] {
        std::array::from_fn(|i| a.0[i] > b.0[i])
    }
    #[inline(always)]
    fn eq(a: P4, b: P4) -> [bool; 4] {
        std::array::from_fn(|i| a.0[i] == b.0[i])
    }
    #[inline(always)]
    fn and(a: [bool; 4], b: [bool; 4]) -> [bool; 4] {
        std::array::from_fn(|i| a[i] & b[i])
    }
    #[inline(always)]
    fn or(a: [bool; 4], b: [bool; 4]) -> [bool; 4] {
        std::array::from_fn(|i| a[i] | b[i])
    }
    #[inline(always)]
    fn select(m: [bool; 4], a: P4, b: P4) -> P4 {
        P4(std::array::from_fn(|i| if m[i] { a.0[i] } else { b.0[i] }))
    }
    #[inline(always)]
    fn pow2i(n: P4) -> P4 {
        P4(n.0.map(pow2i_bits))
    }
    #[inline(always)]
    fn frexp(x: P4) -> (P4, P4) {
        let r = x.0.map(frexp_bits);
        (P4(r.map(|t| t.0)), P4(r.map(|t| t.1)))
    }
    #[inline(always)]
    fn sum(v: P4) -> f64 {
        (v.0[0] + v.0[1]) + (v.0[2] + v.0[3])
    }
}

#[cfg(target_arch = "x86_64")]
pub use x86::{Avx2, Avx512};

#[cfg(target_arch = "x86_64")]
mod x86 {
    //! The intrinsics are `unsafe` because they need the CPU feature; the types are only
    //! used inside the `#[target_feature]` entry points of `traction_simd`, which are only
    //! called after `is_x86_feature_detected!` said yes.
    use super::{Lanes, TableLanes, EXP_BITS, MAGIC, TWO52};
    use std::arch::x86_64::*;
    use std::ops::{Add, Div, Mul, Neg, Sub};

    macro_rules! vec_ops {
        ($t:ident, $add:ident, $sub:ident, $mul:ident, $div:ident, $xor:ident, $set1:ident) => {
            impl Add for $t {
                type Output = $t;
                #[inline(always)]
                fn add(self, o: $t) -> $t {
                    unsafe { $t($add(self.0, o.0)) }
                }
            }
            impl Sub for $t {
                type Output = $t;
                #[inline(always)]
                fn sub(self, o: $t) -> $t {
                    unsafe { $t($sub(self.0, o.0)) }
                }
            }
            impl Mul for $t {
                type Output = $t;
                #[inline(always)]
                fn mul(self, o: $t) -> $t {
                    unsafe { $t($mul(self.0, o.0)) }
                }
            }
            impl Div for $t {
                type Output = $t;
                #[inline(always)]
                fn div(self, o: $t) -> $t {
                    unsafe { $t($div(self.0, o.0)) }
                }
            }
            impl Neg for $t {
                type Output = $t;
                #[inline(always)]
                fn neg(self) -> $t {
                    unsafe { $t($xor(self.0, $set1(-0.0))) }
                }
            }
        };
    }

    /// AVX-512F (+DQ for the xor): 8 lanes, k-register masks.
    #[derive(Clone, Copy, Debug)]
    pub struct Avx512;
    #[derive(Clone, Copy, Debug)]
    pub struct V8(__m512d);
    vec_ops!(
        V8,
        _mm512_add_pd,
        _mm512_sub_pd,
        _mm512_mul_pd,
        _mm512_div_pd,
        _mm512_xor_pd,
        _mm512_set1_pd
    );

    impl Lanes for Avx512 {
        const N: usize = 8;
        type V = V8;
        type M = __mmask8;
        #[inline(always)]
        fn splat(x: f64) -> V8 {
            unsafe { V8(_mm512_set1_pd(x)) }
        }
        #[inline(always)]
        fn load(s: &[f64]) -> V8 {
            assert!(s.len() >= 8);
            unsafe { V8(_mm512_loadu_pd(s.as_ptr())) }
        }
        #[inline(always)]
        fn store(v: V8, s: &mut [f64]) {
            assert!(s.len() >= 8);
            unsafe { _mm512_storeu_pd(s.as_mut_ptr(), v.0) }
        }
        #[inline(always)]
        fn fma(a: V8, b: V8, c: V8) -> V8 {
            unsafe { V8(_mm512_fmadd_pd(a.0, b.0, c.0)) }
        }
        #[inline(always)]
        fn sqrt(a: V8) -> V8 {
            unsafe { V8(_mm512_sqrt_pd(a.0)) }
        }
        #[inline(always)]
        fn min(a: V8, b: V8) -> V8 {
            unsafe { V8(_mm512_min_pd(a.0, b.0)) }
        }
        #[inline(always)]
        fn max(a: V8, b: V8) -> V8 {
            unsafe { V8(_mm512_max_pd(a.0, b.0)) }
        }
        #[inline(always)]
        fn lt(a: V8, b: V8) -> __mmask8 {
            unsafe { _mm512_cmp_pd_mask::<_CMP_LT_OQ>(a.0, b.0) }
        }
        #[inline(always)]
        fn gt(a: V8, b: V8) -> __mmask8 {
            unsafe { _mm512_cmp_pd_mask::<_CMP_GT_OQ>(a.0, b.0) }
        }
        #[inline(always)]
        fn eq(a: V8, b: V8) -> __mmask8 {
            unsafe { _mm512_cmp_pd_mask::<_CMP_EQ_OQ>(a.0, b.0) }
        }
        #[inline(always)]
        fn and(a: __mmask8, b: __mmask8) -> __mmask8 {
            a & b
        }
        #[inline(always)]
        fn or(a: __mmask8, b: __mmask8) -> __mmask8 {
            a | b
        }
        #[inline(always)]
        fn select(m: __mmask8, a: V8, b: V8) -> V8 {
            unsafe { V8(_mm512_mask_blend_pd(m, b.0, a.0)) }
        }
        #[inline(always)]
        fn pow2i(n: V8) -> V8 {
            unsafe {
                let t = _mm512_castpd_si512(_mm512_add_pd(n.0, _mm512_set1_pd(MAGIC)));
                let e = _mm512_slli_epi64::<52>(_mm512_add_epi64(t, _mm512_set1_epi64(1023)));
                V8(_mm512_castsi512_pd(e))
            }
        }
        #[inline(always)]
        fn frexp(x: V8) -> (V8, V8) {
            unsafe {
                let b = _mm512_castpd_si512(x.0);
                let e = _mm512_or_si512(_mm512_srli_epi64::<52>(b), _mm512_set1_epi64(EXP_BITS as i64));
                let m = _mm512_or_si512(
                    _mm512_and_si512(b, _mm512_set1_epi64(0x000F_FFFF_FFFF_FFFF)),
                    _mm512_set1_epi64(0x3FF0_0000_0000_0000),
                );
                (
                    V8(_mm512_sub_pd(_mm512_castsi512_pd(e), _mm512_set1_pd(TWO52))),
                    V8(_mm512_castsi512_pd(m)),
                )
            }
        }
        #[inline(always)]
        fn sum(v: V8) -> f64 {
            let mut a = [0.0; 8];
            Self::store(v, &mut a);
            ((a[0] + a[1]) + (a[2] + a[3])) + ((a[4] + a[5]) + (a[6] + a[7]))
        }
        /// rcp14 and two Newton steps (2⁻¹⁴ → 2⁻⁵⁶): the divider is the bottleneck.
        #[inline(always)]
        fn recip(x: V8) -> V8 {
            unsafe {
                let one = _mm512_set1_pd(1.0);
                let mut y = _mm512_rcp14_pd(x.0);
                for _ in 0..2 {
                    let e = _mm512_fnmadd_pd(x.0, y, one);
                    y = _mm512_fmadd_pd(y, e, y);
                }
                V8(y)
            }
        }
        #[inline(always)]
        fn ln_kernel(x: V8) -> V8 {
            super::ln_table::<Self>(x)
        }
        #[inline(always)]
        fn exp2_kernel(a: V8) -> V8 {
            super::exp2_table::<Self>(a)
        }
        #[inline(always)]
        fn exp2_pair_kernel(a: V8) -> (V8, V8) {
            super::exp2_pair_table::<Self>(a)
        }
        #[inline(always)]
        fn exp2m1_kernel(a: V8) -> V8 {
            super::exp2m1_table::<Self>(a)
        }
        /// rsqrt14, two Newton steps on 1/√x, one on √x; exact 0 at 0.
        #[inline(always)]
        fn sqrt_fast(x: V8) -> V8 {
            unsafe {
                let half = _mm512_set1_pd(0.5);
                let mut y = _mm512_rsqrt14_pd(x.0);
                let hx = _mm512_mul_pd(half, x.0);
                for _ in 0..2 {
                    // y (1.5 − x y²/2) = y + y (0.5 − (x/2) y²)
                    let e = _mm512_fnmadd_pd(hx, _mm512_mul_pd(y, y), half);
                    y = _mm512_fmadd_pd(y, e, y);
                }
                let s = _mm512_mul_pd(x.0, y);
                let r = _mm512_fnmadd_pd(s, s, x.0);
                let s = _mm512_fmadd_pd(_mm512_mul_pd(half, y), r, s);
                let zero = _mm512_setzero_pd();
                let z = _mm512_cmp_pd_mask::<_CMP_EQ_OQ>(x.0, zero);
                V8(_mm512_mask_blend_pd(z, s, zero))
            }
        }
    }

    impl TableLanes for Avx512 {
        /// The table held in two registers, one `vpermt2pd`.
        #[inline(always)]
        fn lookup16(tab: &[f64; 16], bits: V8) -> V8 {
            unsafe {
                V8(_mm512_permutex2var_pd(
                    _mm512_loadu_pd(tab.as_ptr()),
                    _mm512_castpd_si512(bits.0),
                    _mm512_loadu_pd(tab.as_ptr().add(8)),
                ))
            }
        }
        #[inline(always)]
        fn scale_exponent<const DOWN: bool>(y: V8, bits: V8) -> V8 {
            unsafe {
                let scale = _mm512_slli_epi64::<52>(_mm512_srli_epi64::<4>(_mm512_castpd_si512(bits.0)));
                let y = _mm512_castpd_si512(y.0);
                V8(_mm512_castsi512_pd(if DOWN {
                    _mm512_sub_epi64(y, scale)
                } else {
                    _mm512_add_epi64(y, scale)
                }))
            }
        }
        #[inline(always)]
        fn pow2_of_bits(bits: V8, bias: i64) -> V8 {
            unsafe {
                let k = _mm512_srli_epi64::<4>(_mm512_castpd_si512(bits.0));
                V8(_mm512_castsi512_pd(_mm512_slli_epi64::<52>(_mm512_add_epi64(
                    k,
                    _mm512_set1_epi64(bias),
                ))))
            }
        }
        /// `getmant` onto [0.75, 1.5) and `getexp`, one more where m < 1.
        #[inline(always)]
        fn mant_exp(x: V8) -> (V8, V8) {
            unsafe {
                let one = _mm512_set1_pd(1.0);
                let m = _mm512_getmant_pd::<_MM_MANT_NORM_P75_1P5, _MM_MANT_SIGN_ZERO>(x.0);
                let e = _mm512_getexp_pd(x.0);
                let e = _mm512_mask_add_pd(e, _mm512_cmp_pd_mask::<_CMP_LT_OQ>(m, one), e, one);
                (V8(m), V8(e))
            }
        }
    }

    /// AVX2 + FMA: 4 lanes, all-ones-lane masks.
    #[derive(Clone, Copy, Debug)]
    pub struct Avx2;
    #[derive(Clone, Copy, Debug)]
    pub struct V4(__m256d);
    vec_ops!(
        V4,
        _mm256_add_pd,
        _mm256_sub_pd,
        _mm256_mul_pd,
        _mm256_div_pd,
        _mm256_xor_pd,
        _mm256_set1_pd
    );

    impl Lanes for Avx2 {
        const N: usize = 4;
        type V = V4;
        type M = __m256d;
        #[inline(always)]
        fn splat(x: f64) -> V4 {
            unsafe { V4(_mm256_set1_pd(x)) }
        }
        #[inline(always)]
        fn load(s: &[f64]) -> V4 {
            assert!(s.len() >= 4);
            unsafe { V4(_mm256_loadu_pd(s.as_ptr())) }
        }
        #[inline(always)]
        fn store(v: V4, s: &mut [f64]) {
            assert!(s.len() >= 4);
            unsafe { _mm256_storeu_pd(s.as_mut_ptr(), v.0) }
        }
        #[inline(always)]
        fn fma(a: V4, b: V4, c: V4) -> V4 {
            unsafe { V4(_mm256_fmadd_pd(a.0, b.0, c.0)) }
        }
        #[inline(always)]
        fn sqrt(a: V4) -> V4 {
            unsafe { V4(_mm256_sqrt_pd(a.0)) }
        }
        #[inline(always)]
        fn min(a: V4, b: V4) -> V4 {
            unsafe { V4(_mm256_min_pd(a.0, b.0)) }
        }
        #[inline(always)]
        fn max(a: V4, b: V4) -> V4 {
            unsafe { V4(_mm256_max_pd(a.0, b.0)) }
        }
        #[inline(always)]
        fn lt(a: V4, b: V4) -> __m256d {
            unsafe { _mm256_cmp_pd::<_CMP_LT_OQ>(a.0, b.0) }
        }
        #[inline(always)]
        fn gt(a: V4, b: V4) -> __m256d {
            unsafe { _mm256_cmp_pd::<_CMP_GT_OQ>(a.0, b.0) }
        }
        #[inline(always)]
        fn eq(a: V4, b: V4) -> __m256d {
            unsafe { _mm256_cmp_pd::<_CMP_EQ_OQ>(a.0, b.0) }
        }
        #[inline(always)]
        fn and(a: __m256d, b: __m256d) -> __m256d {
            unsafe { _mm256_and_pd(a, b) }
        }
        #[inline(always)]
        fn or(a: __m256d, b: __m256d) -> __m256d {
            unsafe { _mm256_or_pd(a, b) }
        }
        #[inline(always)]
        fn select(m: __m256d, a: V4, b: V4) -> V4 {
            unsafe { V4(_mm256_blendv_pd(b.0, a.0, m)) }
        }
        #[inline(always)]
        fn pow2i(n: V4) -> V4 {
            unsafe {
                let t = _mm256_castpd_si256(_mm256_add_pd(n.0, _mm256_set1_pd(MAGIC)));
                let e = _mm256_slli_epi64::<52>(_mm256_add_epi64(t, _mm256_set1_epi64x(1023)));
                V4(_mm256_castsi256_pd(e))
            }
        }
        #[inline(always)]
        fn frexp(x: V4) -> (V4, V4) {
            unsafe {
                let b = _mm256_castpd_si256(x.0);
                let e = _mm256_or_si256(_mm256_srli_epi64::<52>(b), _mm256_set1_epi64x(EXP_BITS as i64));
                let m = _mm256_or_si256(
                    _mm256_and_si256(b, _mm256_set1_epi64x(0x000F_FFFF_FFFF_FFFF)),
                    _mm256_set1_epi64x(0x3FF0_0000_0000_0000),
                );
                (
                    V4(_mm256_sub_pd(_mm256_castsi256_pd(e), _mm256_set1_pd(TWO52))),
                    V4(_mm256_castsi256_pd(m)),
                )
            }
        }
        #[inline(always)]
        fn sum(v: V4) -> f64 {
            let mut a = [0.0; 4];
            Self::store(v, &mut a);
            (a[0] + a[1]) + (a[2] + a[3])
        }
        #[inline(always)]
        fn ln_kernel(x: V4) -> V4 {
            super::ln_table::<Self>(x)
        }
        #[inline(always)]
        fn exp2_kernel(a: V4) -> V4 {
            super::exp2_table::<Self>(a)
        }
        #[inline(always)]
        fn exp2_pair_kernel(a: V4) -> (V4, V4) {
            super::exp2_pair_table::<Self>(a)
        }
        #[inline(always)]
        fn exp2m1_kernel(a: V4) -> V4 {
            super::exp2m1_table::<Self>(a)
        }
    }

    impl TableLanes for Avx2 {
        /// One gather (AVX2 has no two-register permute of doubles).
        #[inline(always)]
        fn lookup16(tab: &[f64; 16], bits: V4) -> V4 {
            unsafe {
                let k = _mm256_and_si256(_mm256_castpd_si256(bits.0), _mm256_set1_epi64x(15));
                V4(_mm256_i64gather_pd::<8>(tab.as_ptr(), k))
            }
        }
        #[inline(always)]
        fn scale_exponent<const DOWN: bool>(y: V4, bits: V4) -> V4 {
            unsafe {
                let scale = _mm256_slli_epi64::<52>(_mm256_srli_epi64::<4>(_mm256_castpd_si256(bits.0)));
                let y = _mm256_castpd_si256(y.0);
                V4(_mm256_castsi256_pd(if DOWN {
                    _mm256_sub_epi64(y, scale)
                } else {
                    _mm256_add_epi64(y, scale)
                }))
            }
        }
        #[inline(always)]
        fn pow2_of_bits(bits: V4, bias: i64) -> V4 {
            unsafe {
                let k = _mm256_srli_epi64::<4>(_mm256_castpd_si256(bits.0));
                V4(_mm256_castsi256_pd(_mm256_slli_epi64::<52>(_mm256_add_epi64(
                    k,
                    _mm256_set1_epi64x(bias),
                ))))
            }
        }
        /// [`Lanes::frexp`]'s m ∈ [1, 2) halved from 1.5 on (no `getmant` in AVX2).
        #[inline(always)]
        fn mant_exp(x: V4) -> (V4, V4) {
            let (e, m) = Self::frexp(x);
            let big = Self::gt(m, Self::splat(1.5));
            let big = Self::or(big, Self::eq(m, Self::splat(1.5)));
            (
                Self::select(big, m * Self::splat(0.5), m),
                e - Self::splat(1023.0) + Self::select(big, Self::splat(1.0), Self::splat(0.0)),
            )
        }
    }
}

// ---- the functions, generic over lanes ----

// The table kernels' tables and fits (regenerated and checked by
// `benches/fit_simd_kernels.py`, with mpmath).
/// 2^(j/16), j = 0..15, rounded.
const EXP2_T: [f64; 16] = [
    1.0,
    1.0442737824274138,
    1.0905077326652577,
    1.1387886347566916,
    1.189207115002721,
    1.241857812073484,
    1.2968395546510096,
    1.3542555469368927,
    std::f64::consts::SQRT_2,
    1.4768261459394993,
    1.5422108254079407,
    1.6104903319492543,
    1.681792830507429,
    1.7562521603732995,
    1.8340080864093424,
    1.9152065613971474,
];
/// 2^(−j/16), j = 0..15, rounded.
const EXP2_T_NEG: [f64; 16] = [
    1.0,
    0.9576032806985737,
    0.9170040432046712,
    0.8781260801866497,
    0.8408964152537145,
    0.8052451659746271,
    0.7711054127039704,
    0.7384130729697497,
    std::f64::consts::FRAC_1_SQRT_2,
    0.6771277734684463,
    0.6484197773255048,
    0.620928906036742,
    0.5946035575013605,
    0.5693943173783458,
    0.5452538663326288,
    0.5221368912137069,
];
/// 2^(j/16) − EXP2_T[j], rounded.
const EXP2_T_LO: [f64; 16] = [
    0.0,
    8.551889705537965e-17,
    -3.046782079812471e-17,
    8.912812676025408e-17,
    3.982015231465646e-17,
    4.658027591836937e-17,
    2.5382502794888315e-17,
    7.70094837980299e-17,
    -9.667293313452913e-17,
    -3.483994556892796e-17,
    7.949834809697621e-17,
    2.4707192569797888e-17,
    8.199010020581497e-17,
    2.960140695448873e-17,
    3.283107224245627e-17,
    -1.0619946056195963e-16,
];
/// (2ʳ − 1)/r ≈ Σ k_i rⁱ on |r| ≤ 1/32 (Chebyshev interpolation, max |error| of 2ʳ − 1 1.5e-17).
const EXP2_K: [f64; 6] = [
    0.6931471805599457,
    0.24022650695910075,
    0.0555041086566393,
    0.009618129106919537,
    0.0013333781576784715,
    0.00015403723980749644,
];
/// [`EXP2_K`] of one degree more with k(0) = ln2 (rounded) held: 2ʳ − 1 within 3.5e-17
/// relative, for 2ᵃ − 1 near 0.
const EXP2M1_K: [f64; 7] = [
    std::f64::consts::LN_2,
    0.24022650695910075,
    0.05550410866482158,
    0.009618129106919537,
    0.0013333558145882446,
    0.00015403723980749644,
    1.5252882897832349e-05,
];
/// 1/c_j rounded, c_j = (12 + j)/16 for j = 0..12 (entries 13..15 unused).
const LN_INV_C: [f64; 16] = [
    1.3333333333333333,
    1.2307692307692308,
    1.1428571428571428,
    1.0666666666666667,
    1.0,
    0.9411764705882353,
    0.8888888888888888,
    0.8421052631578947,
    0.8,
    0.7619047619047619,
    0.7272727272727273,
    0.6956521739130435,
    0.6666666666666666,
    1.0,
    1.0,
    1.0,
];
/// −ln(LN_INV_C[j]) rounded (of the rounded inverse, so m·(1/c) − 1 needs no correction).
const LN_C: [f64; 16] = [
    -0.28768207245178085,
    -0.20763936477824455,
    -0.13353139262452257,
    -0.06453852113757116,
    0.0,
    0.060624621816434854,
    0.11778303565638351,
    0.17185025692665928,
    0.2231435513142097,
    0.2719337154836418,
    0.3184537311185346,
    0.3629054936893685,
    0.40546510810816444,
    0.0,
    0.0,
    0.0,
];
/// (ln(1 + r) − r)/r² ≈ Σ g_i rⁱ on |r| ≤ 0.0418 (Chebyshev interpolation; ln(1 + r) within
/// 5.9e-18 relative).
const LN_G: [f64; 9] = [
    -0.5,
    0.33333333333330345,
    -0.2499999999999726,
    0.20000000022803613,
    -0.16666666687570852,
    0.1428566731540845,
    -0.12499956942254573,
    0.11146929519689505,
    -0.10032834487895723,
];

const LN2_HI: f64 = 6.931_471_803_691_238_164_90e-1;
const LN2_LO: f64 = 1.908_214_929_270_587_700_02e-10;
const LOG2_E: f64 = std::f64::consts::LOG2_E;

/// a = k/16 + r with k = round(16a) and r exact (|r| ≤ 1/32): (16a + MAGIC, whose integer
/// pattern's low four bits are k mod 16 and whose rest shifted down by four is ⌊k/16⌋, r).
#[inline(always)]
fn reduce16<S: Lanes>(a: S::V) -> (S::V, S::V) {
    let t = S::fma(a, S::splat(16.0), S::splat(MAGIC));
    let n = t - S::splat(MAGIC);
    (t, S::fma(-n, S::splat(1.0 / 16.0), a))
}

/// 2ᵃ's reduction: (the bits of [`reduce16`], 2^(k mod 16 / 16) from `tab`, 2ʳ − 1 by `poly`).
#[inline(always)]
fn exp2_reduce<S: TableLanes, const K: usize>(
    a: S::V,
    tab: &[f64; 16],
    poly: &[f64; K],
) -> (S::V, S::V, S::V) {
    let (bits, r) = reduce16::<S>(a);
    let tab = S::lookup16(tab, bits);
    let mut k = S::splat(poly[K - 1]);
    for c in (0..K - 1).rev() {
        k = S::fma(k, r, S::splat(poly[c]));
    }
    (bits, tab, r * k)
}

/// Table-driven ln: x = m·2ᵉ with m ∈ [0.75, 1.5) ([`TableLanes::mant_exp`]), c = j/16
/// nearest m (13 entries, one lookup each for 1/c and ln c), r = m/c − 1 (|r| ≤ 1/24, one
/// fma), ln(1 + r) = r + r² g(r) with g of degree 8 (Chebyshev fit, 6e-18 relative). m near
/// 1 takes c = 1 exactly, so ln keeps its relative accuracy at x → 1. About 20 operations
/// against fdlibm's 35, and no division.
#[inline(always)]
fn ln_table<S: TableLanes>(x: S::V) -> S::V {
    let (m, e) = S::mant_exp(x);
    let j = S::fma(m, S::splat(16.0), S::splat(MAGIC - 12.0));
    let r = S::fma(m, S::lookup16(&LN_INV_C, j), S::splat(-1.0));
    let mut g = S::splat(LN_G[8]);
    for k in (0..8).rev() {
        g = S::fma(g, r, S::splat(LN_G[k]));
    }
    let p = S::fma(r * r, g, r);
    let hi = S::fma(e, S::splat(LN2_HI), S::lookup16(&LN_C, j));
    let lo = S::fma(e, S::splat(LN2_LO), p);
    hi + lo
}

/// Table-driven 2ᵃ: k = round(16a), r = a − k/16 (exact, |r| ≤ 1/32), 2^(k mod 16 / 16)
/// from a 16-entry table, 2ʳ − 1 = r q(r) with q of degree 5 (Chebyshev fit, 1.5e-17),
/// 2^⌊k/16⌋ added into the exponent field. About 14 operations against the series' 22.
#[inline(always)]
fn exp2_table<S: TableLanes>(a: S::V) -> S::V {
    let (bits, tab, q) = exp2_reduce::<S, 6>(a, &EXP2_T, &EXP2_K);
    S::scale_exponent::<false>(S::fma(tab, q, tab), bits)
}

/// (2ᵃ, 2⁻ᵃ) from one reduction: 2^(∓j/16) from two tables, 2^(±r) − 1 from the odd and
/// even parts of [`EXP2_K`]'s polynomial, ±⌊k/16⌋ added into the exponents.
#[inline(always)]
fn exp2_pair_table<S: TableLanes>(a: S::V) -> (S::V, S::V) {
    let (bits, r) = reduce16::<S>(a);
    let (up, down) = (S::lookup16(&EXP2_T, bits), S::lookup16(&EXP2_T_NEG, bits));
    let z = r * r;
    let k = |i: usize| S::splat(EXP2_K[i]);
    // q(r) = r (k0 + k2 z + k4 z²) + z (k1 + k3 z + k5 z²).
    let odd = r * S::fma(S::fma(k(4), z, k(2)), z, k(0));
    let even = z * S::fma(S::fma(k(5), z, k(3)), z, k(1));
    (
        S::scale_exponent::<false>(S::fma(up, even + odd, up), bits),
        S::scale_exponent::<true>(S::fma(down, even - odd, down), bits),
    )
}

/// 2ᵃ − 1 on [`exp2_table`]'s reduction: t = 2^(k/16) (table hi + lo), (t − 1) + (t·q + t_lo);
/// near 0 (k = 0) it is q itself, so its fit is one degree higher and keeps q's k(0) = ln2
/// (relative error 3.5e-17 for all |r| ≤ 1/32).
#[inline(always)]
fn exp2m1_table<S: TableLanes>(a: S::V) -> S::V {
    let (bits, tab, q) = exp2_reduce::<S, 7>(a, &EXP2_T, &EXP2M1_K);
    let lo = S::lookup16(&EXP2_T_LO, bits);
    // 2^⌊k/16⌋ as a double (⌊k/16⌋ + 1023 in the exponent field).
    let s = S::pow2_of_bits(bits, 1023 - (((MAGIC.to_bits() as i64) >> 4) & 0xFFF));
    let t = tab * s;
    let tail = S::fma(t, q, lo * s);
    (t - S::splat(1.0)) + tail
}

/// x = n ln2 + r with |r| ≤ ln2/2 (+ rounding), for |x| ≤ 710: (n, expm1(r)).
#[inline(always)]
fn exp_reduce<S: Lanes>(x: S::V) -> (S::V, S::V) {
    let n = S::fma(x, S::splat(LOG2_E), S::splat(MAGIC)) - S::splat(MAGIC);
    let r = S::fma(-n, S::splat(LN2_HI), x);
    let r = S::fma(-n, S::splat(LN2_LO), r);
    (n, expm1_series::<S>(r))
}

/// expm1(r) = r + r² Σ_{k≥2} r^{k−2}/k!, to r¹³ (truncation < 2⁻⁵⁶ relative for |r| ≤ ln2/2).
#[inline(always)]
fn expm1_series<S: Lanes>(r: S::V) -> S::V {
    let mut p = S::splat(1.0 / 6_227_020_800.0); // 1/13!
    for c in [
        1.0 / 479_001_600.0, // 1/12!
        1.0 / 39_916_800.0,
        1.0 / 3_628_800.0,
        1.0 / 362_880.0,
        1.0 / 40_320.0,
        1.0 / 5_040.0,
        1.0 / 720.0,
        1.0 / 120.0,
        1.0 / 24.0,
        1.0 / 6.0,
        0.5,
    ] {
        p = S::fma(p, r, S::splat(c));
    }
    S::fma(r * r, p, r)
}

/// 2ᵃ for a ∈ [−1020, 1020] (not clamped: the caller keeps a in range), ≈ 1 ulp. The
/// integrand's three exponentials are taken in base 2 with log₂e folded into their
/// constants, so the reduction a = n + f needs no ln2 split.
#[inline(always)]
pub fn exp2<S: Lanes>(a: S::V) -> S::V {
    S::exp2_kernel(a)
}

/// 2ᵃ − 1 for a ∈ [−1020, 1020] (not clamped), with full relative accuracy near 0 (the
/// shear law's 1 − e⁻ˣ in the Newtonian limit), ≈ 1 ulp.
#[inline(always)]
pub fn exp2m1<S: Lanes>(a: S::V) -> S::V {
    S::exp2m1_kernel(a)
}

/// The portable 2ᵃ − 1: [`exp2_series`]'s reduction, 2ⁿ·expm1(r) + (2ⁿ − 1) by one fma.
#[inline(always)]
fn exp2m1_series<S: Lanes>(a: S::V) -> S::V {
    let (n, r) = reduce2::<S>(a);
    let t = S::pow2i(n);
    S::fma(t, expm1_series::<S>(r), t - S::splat(1.0))
}

/// The portable 2ᵃ: n = round(a), f = a − n exact, eᶠˡⁿ² by [`expm1_series`].
#[inline(always)]
fn exp2_series<S: Lanes>(a: S::V) -> S::V {
    let (n, r) = reduce2::<S>(a);
    (S::splat(1.0) + expm1_series::<S>(r)) * S::pow2i(n)
}

/// The portable base-2 reduction: 2ᵃ = 2ⁿ eʳ with n = round(a), f = a − n exact and
/// r = f ln2 (ln2 split hi/lo, |r| ≤ ln2/2): (n, r).
#[inline(always)]
fn reduce2<S: Lanes>(a: S::V) -> (S::V, S::V) {
    let n = (a + S::splat(MAGIC)) - S::splat(MAGIC);
    let f = a - n;
    (n, S::fma(f, S::splat(LN2_HI), f * S::splat(LN2_LO)))
}

/// eˣ for x ∈ [−708, 709] (clamped outside), ≈ 1 ulp.
#[inline(always)]
pub fn exp<S: Lanes>(x: S::V) -> S::V {
    let x = S::min(S::max(x, S::splat(-708.0)), S::splat(709.0));
    let (n, q) = exp_reduce::<S>(x);
    (S::splat(1.0) + q) * S::pow2i(n)
}

/// (eˣ, e⁻ˣ) for x ∈ [−708, 708] (clamped outside) from one reduction: the even and odd
/// parts of the series give both without a division (the edge map's sinh and cosh).
#[inline(always)]
pub fn exp_pair<S: Lanes>(x: S::V) -> (S::V, S::V) {
    let x = S::min(S::max(x, S::splat(-708.0)), S::splat(708.0));
    let n = S::fma(x, S::splat(LOG2_E), S::splat(MAGIC)) - S::splat(MAGIC);
    let r = S::fma(-n, S::splat(LN2_HI), x);
    let r = S::fma(-n, S::splat(LN2_LO), r);
    exp_pair_series::<S>(n, r)
}

/// (eʳ 2ⁿ, e⁻ʳ 2⁻ⁿ) for |r| ≤ ln2/2 from the even and odd parts of the series.
#[inline(always)]
fn exp_pair_series<S: Lanes>(n: S::V, r: S::V) -> (S::V, S::V) {
    const E: [f64; 7] = [
        1.0,
        0.5,
        1.0 / 24.0,
        1.0 / 720.0,
        1.0 / 40_320.0,
        1.0 / 3_628_800.0,
        1.0 / 479_001_600.0,
    ];
    const O: [f64; 7] = [
        1.0,
        1.0 / 6.0,
        1.0 / 120.0,
        1.0 / 5_040.0,
        1.0 / 362_880.0,
        1.0 / 39_916_800.0,
        1.0 / 6_227_020_800.0,
    ];
    let z = r * r;
    let (mut pe, mut po) = (S::splat(E[6]), S::splat(O[6]));
    for k in (0..6).rev() {
        pe = S::fma(pe, z, S::splat(E[k]));
        po = S::fma(po, z, S::splat(O[k]));
    }
    (S::fma(r, po, pe) * S::pow2i(n), S::fma(-r, po, pe) * S::pow2i(-n))
}

/// The portable (2ᵃ, 2⁻ᵃ): n = round(a), f = a − n exact, r = f ln2, [`exp_pair_series`].
#[inline(always)]
fn exp2_pair_series<S: Lanes>(a: S::V) -> (S::V, S::V) {
    let (n, r) = reduce2::<S>(a);
    exp_pair_series::<S>(n, r)
}

/// (2ᵃ, 2⁻ᵃ) for a ∈ [−1020, 1020] (the edge map's sinh and cosh, with log₂e folded into
/// its constants), ≈ 1 ulp.
#[inline(always)]
pub fn exp2_pair<S: Lanes>(a: S::V) -> (S::V, S::V) {
    S::exp2_pair_kernel(a)
}

/// eˣ − 1 for x ∈ [−60, 709] (clamped outside), full relative accuracy near 0.
#[inline(always)]
pub fn expm1<S: Lanes>(x: S::V) -> S::V {
    let x = S::min(S::max(x, S::splat(-60.0)), S::splat(709.0));
    let (n, q) = exp_reduce::<S>(x);
    let t = S::pow2i(n);
    S::fma(t, q, t - S::splat(1.0))
}

/// ln x for positive normal x, < 1 ulp.
#[inline(always)]
pub fn ln<S: Lanes>(x: S::V) -> S::V {
    S::ln_kernel(x)
}

/// fdlibm's `log` kernel over lanes.
#[inline(always)]
fn ln_fdlibm<S: Lanes>(x: S::V) -> S::V {
    const LG: [f64; 7] = [
        6.666_666_666_666_735_130e-1,
        3.999_999_999_940_941_908e-1,
        2.857_142_874_366_239_149e-1,
        2.222_219_843_214_978_396e-1,
        1.818_357_216_161_805_012e-1,
        1.531_383_769_920_937_332e-1,
        1.479_819_860_511_658_591e-1,
    ];
    let (e, m) = S::frexp(x);
    let big = S::gt(m, S::splat(std::f64::consts::SQRT_2));
    let m = S::select(big, m * S::splat(0.5), m);
    let k = e - S::splat(1023.0) + S::select(big, S::splat(1.0), S::splat(0.0));
    let f = m - S::splat(1.0);
    let s = f * S::recip(S::splat(2.0) + f);
    let z = s * s;
    let w = z * z;
    let t1 = w * S::fma(w, S::fma(w, S::splat(LG[5]), S::splat(LG[3])), S::splat(LG[1]));
    let t2 = z * S::fma(
        w,
        S::fma(w, S::fma(w, S::splat(LG[6]), S::splat(LG[4])), S::splat(LG[2])),
        S::splat(LG[0]),
    );
    let r = t2 + t1;
    let hfsq = S::splat(0.5) * f * f;
    let lo = S::fma(s, hfsq + r, k * S::splat(LN2_LO));
    k * S::splat(LN2_HI) - ((hfsq - lo) - f)
}

/// (sin x, cos x) for |x| ≤ 2²⁰ (π/2 reduction in four parts, fdlibm kernels), ≈ 1 ulp.
#[inline(always)]
pub fn sin_cos<S: Lanes>(x: S::V) -> (S::V, S::V) {
    const PIO2: [f64; 4] = [
        1.570_796_326_734_125_614_17e0,
        6.077_100_506_303_965_976_60e-11,
        2.022_266_248_711_166_455_80e-21,
        8.478_427_660_368_899_569_97e-32,
    ];
    const S1: f64 = -1.666_666_666_666_663_243_48e-1;
    const S: [f64; 5] = [
        8.333_333_333_322_489_461_24e-3,
        -1.984_126_982_985_794_931_34e-4,
        2.755_731_370_707_006_767_89e-6,
        -2.505_076_025_340_686_341_95e-8,
        1.589_690_995_211_550_102_21e-10,
    ];
    const C: [f64; 6] = [
        4.166_666_666_666_660_190_37e-2,
        -1.388_888_888_887_410_957_49e-3,
        2.480_158_728_947_672_941_78e-5,
        -2.755_731_435_139_066_330_35e-7,
        2.087_572_321_298_174_827_90e-9,
        -1.135_964_755_778_819_482_65e-11,
    ];
    let n = S::fma(x, S::splat(std::f64::consts::FRAC_2_PI), S::splat(MAGIC)) - S::splat(MAGIC);
    let mut r = x;
    for p in PIO2 {
        r = S::fma(-n, S::splat(p), r);
    }
    let z = r * r;
    let mut ps = S::splat(S[4]);
    for c in [S[3], S[2], S[1], S[0]] {
        ps = S::fma(ps, z, S::splat(c));
    }
    let sin_r = S::fma(z * r, S::fma(z, ps, S::splat(S1)), r);
    let mut pc = S::splat(C[5]);
    for c in [C[4], C[3], C[2], C[1], C[0]] {
        pc = S::fma(pc, z, S::splat(c));
    }
    let hz = S::splat(0.5) * z;
    let w = S::splat(1.0) - hz;
    let cos_r = w + (((S::splat(1.0) - w) - hz) + z * z * pc);
    // Quadrant q = n mod 4 ∈ {0, 1, 2, 3} (n/4 is exact; rounding n/4 − 3/8 floors it).
    let q = n - S::splat(4.0)
        * ((S::fma(n, S::splat(0.25), S::splat(-0.375)) + S::splat(MAGIC)) - S::splat(MAGIC));
    let one = S::eq(q, S::splat(1.0));
    let two = S::eq(q, S::splat(2.0));
    let three = S::eq(q, S::splat(3.0));
    let odd = S::or(one, three);
    let s = S::select(odd, cos_r, sin_r);
    let c = S::select(odd, sin_r, cos_r);
    (
        S::select(S::or(two, three), -s, s),
        S::select(S::or(one, two), -c, c),
    )
}

/// asinh x for x ≥ 0 (absolute error ~1e-16; x ≤ 1e150).
#[inline(always)]
pub fn asinh<S: Lanes>(x: S::V) -> S::V {
    ln::<S>(x + S::sqrt(S::fma(x, x, S::splat(1.0))))
}

/// The functions on plain slices at one lane set, for the error-bound test.
pub mod on_slices {
    use super::*;

    /// Which elementary function.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum Func {
        Exp,
        Expm1,
        Ln,
        Sin,
        Cos,
        Asinh,
        Exp2,
        Exp2m1,
        /// The first of [`exp2_pair`]'s pair, 2ᵃ.
        Exp2PairUp,
        /// The second, 2⁻ᵃ.
        Exp2PairDown,
    }

    #[inline(always)]
    pub(crate) fn apply<S: Lanes>(f: Func, x: &[f64], out: &mut [f64]) {
        let n = S::N;
        let mut buf = vec![0.0; n];
        let mut o = vec![0.0; n];
        for (xc, oc) in x.chunks(n).zip(out.chunks_mut(n)) {
            buf[..xc.len()].copy_from_slice(xc);
            for b in &mut buf[xc.len()..] {
                *b = 1.0;
            }
            let v = S::load(&buf);
            let r = match f {
                Func::Exp => exp::<S>(v),
                Func::Expm1 => expm1::<S>(v),
                Func::Ln => ln::<S>(v),
                Func::Sin => sin_cos::<S>(v).0,
                Func::Cos => sin_cos::<S>(v).1,
                Func::Asinh => asinh::<S>(v),
                Func::Exp2 => exp2::<S>(v),
                Func::Exp2m1 => exp2m1::<S>(v),
                Func::Exp2PairUp => exp2_pair::<S>(v).0,
                Func::Exp2PairDown => exp2_pair::<S>(v).1,
            };
            S::store(r, &mut o);
            oc.copy_from_slice(&o[..xc.len()]);
        }
    }
}
