//! Four sines and cosines at once, for the closure iteration's four angles.
//!
//! A damped-Newton evaluation needs `sin` and `cos` of both arcs' turn and plane angles; four
//! calls of libm's `sincos` were three quarters of an evaluation's instructions (callgrind). Here
//! the four go through one argument reduction and one pair of polynomials, lane by lane, which the
//! compiler turns into vector instructions: the reduction is Cody-Waite by `pi/2` in three parts
//! (exact products for `|x| < 2^19 pi/2`), the polynomials are those of musl's `__sin` and `__cos`
//! kernels on `[-pi/4, pi/4]`. Within `LIMIT` the results are within a few units in the last place
//! of the correctly rounded values (tested against libm); a lane beyond it, or not finite, falls
//! back to libm.
//!
//! The compiler leaves that lane loop mostly scalar even in the iteration's AVX2 build, so where
//! the processor has AVX2 the iteration calls [`sincos4_avx2`], the same operations written in
//! AVX2 instructions, four lanes in one register. Which one an evaluation calls is chosen by a
//! [`Sincos4`] value: [`Portable`], or an [`Avx2`], which only exists where the processor has it.
//!
//! Also [`atan2_seed`]: an `atan2` to within `3e-9` radians for the seeding's angles.

// The constants are musl's, digit for digit as its sources print them (more digits than a double
// holds; each rounds to the intended double).
#![allow(clippy::excessive_precision)]

/// Arguments up to this magnitude take the fast reduction.
const LIMIT: f64 = 1e5;

// pi/2 in three parts, the first two with 33 significant bits (musl's __rem_pio2 constants).
const PIO2_1: f64 = 1.570_796_326_734_125_614_17e0;
const PIO2_2: f64 = 6.077_100_506_303_965_976_60e-11;
const PIO2_3: f64 = 2.022_266_248_711_166_455_80e-21;
const INV_PIO2: f64 = std::f64::consts::FRAC_2_PI;
/// Adding and subtracting this rounds a double below 2^51 to an integer (round to nearest).
const ROUNDER: f64 = 6_755_399_441_055_744.0; // 1.5 * 2^52

// musl's __sin and __cos kernel coefficients.
const S1: f64 = -1.666_666_666_666_663_243_48e-1;
const S2: f64 = 8.333_333_333_322_489_461_21e-3;
const S3: f64 = -1.984_126_982_985_794_931_74e-4;
const S4: f64 = 2.755_731_370_707_006_767_89e-6;
const S5: f64 = -2.505_076_025_340_686_341_95e-8;
const S6: f64 = 1.589_690_995_211_550_667_54e-10;
const C1: f64 = 4.166_666_666_666_660_190_37e-2;
const C2: f64 = -1.388_888_888_887_410_957_49e-3;
const C3: f64 = 2.480_158_728_947_672_941_35e-5;
const C4: f64 = -2.755_731_435_139_066_330_35e-7;
const C5: f64 = 2.087_572_321_298_174_827_07e-9;
const C6: f64 = -1.135_964_755_778_819_482_60e-11;

/// `(sin x[i], cos x[i])` for four angles.
#[inline(always)]
pub(crate) fn sincos4(x: [f64; 4]) -> ([f64; 4], [f64; 4]) {
    let mut sin = [0.0; 4];
    let mut cos = [0.0; 4];
    for i in 0..4 {
        // n = round(x / (pi/2)); the low bits of the shifted sum are n's, modulo 4 the quadrant.
        let shifted = x[i] * INV_PIO2 + ROUNDER;
        let quadrant = shifted.to_bits() & 3;
        let n = shifted - ROUNDER;
        let y = ((x[i] - n * PIO2_1) - n * PIO2_2) - n * PIO2_3;
        let z = y * y;
        let w = z * z;
        let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
        let s = y + z * y * (S1 + z * r);
        let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
        let hz = 0.5 * z;
        let one_minus = 1.0 - hz;
        let c = one_minus + (((1.0 - one_minus) - hz) + z * r);
        // Quadrant q: sin x = (s, c, -s, -c)[q], cos x = (c, -s, -c, s)[q].
        let (s, c) = if quadrant & 1 != 0 { (c, s) } else { (s, c) };
        sin[i] = if quadrant & 2 != 0 { -s } else { s };
        cos[i] = if (quadrant + 1) & 2 != 0 { -c } else { c };
    }
    for i in 0..4 {
        if x[i].is_nan() || x[i].abs() > LIMIT {
            (sin[i], cos[i]) = libm::sincos(x[i]);
        }
    }
    (sin, cos)
}

/// The build of [`sincos4`] an evaluation calls: [`Portable`] anywhere, [`Avx2`] where the
/// processor has AVX2. Both give the same bits.
pub(crate) trait Sincos4: Copy {
    /// `(sin x[i], cos x[i])` for four angles, as [`sincos4`].
    fn sincos4(self, x: [f64; 4]) -> ([f64; 4], [f64; 4]);
}

/// [`sincos4`] as written, for any processor.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Portable;

impl Sincos4 for Portable {
    #[inline(always)]
    fn sincos4(self, x: [f64; 4]) -> ([f64; 4], [f64; 4]) {
        sincos4(x)
    }
}

/// [`sincos4_avx2`]; a value exists only where the processor has AVX2 ([`Avx2::detect`]).
#[cfg(target_arch = "x86_64")]
#[derive(Debug, Clone, Copy)]
pub(crate) struct Avx2(());

#[cfg(target_arch = "x86_64")]
impl Avx2 {
    /// `Some` where the processor has AVX2 (checked at run time).
    #[inline]
    pub(crate) fn detect() -> Option<Self> {
        std::arch::is_x86_feature_detected!("avx2").then_some(Self(()))
    }
}

#[cfg(target_arch = "x86_64")]
impl Sincos4 for Avx2 {
    #[inline(always)]
    fn sincos4(self, x: [f64; 4]) -> ([f64; 4], [f64; 4]) {
        // SAFETY: an `Avx2` is made only by `detect`, where the processor has AVX2.
        unsafe { sincos4_avx2(x) }
    }
}

/// [`sincos4`] in AVX2 instructions, the four lanes at once: the same IEEE operations in the same
/// order (no fused multiply-add), so the same bits, and the same libm fallback for the lanes
/// beyond `LIMIT` or not finite.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) fn sincos4_avx2(x: [f64; 4]) -> ([f64; 4], [f64; 4]) {
    use std::arch::x86_64::*;
    let splat = |a: f64| _mm256_set1_pd(a);
    let (mul, add, sub) = (_mm256_mul_pd, _mm256_add_pd, _mm256_sub_pd);
    // SAFETY: reads the four f64 of `x`.
    let lanes = unsafe { _mm256_loadu_pd(x.as_ptr()) };
    let shifted = add(mul(lanes, splat(INV_PIO2)), splat(ROUNDER));
    let quadrant = _mm256_and_si256(_mm256_castpd_si256(shifted), _mm256_set1_epi64x(3));
    let n = sub(shifted, splat(ROUNDER));
    let y = sub(sub(sub(lanes, mul(n, splat(PIO2_1))), mul(n, splat(PIO2_2))), mul(n, splat(PIO2_3)));
    let z = mul(y, y);
    let w = mul(z, z);
    let r = add(
        add(splat(S2), mul(z, add(splat(S3), mul(z, splat(S4))))),
        mul(mul(z, w), add(splat(S5), mul(z, splat(S6)))),
    );
    let s = add(y, mul(mul(z, y), add(splat(S1), mul(z, r))));
    let r = add(
        mul(z, add(splat(C1), mul(z, add(splat(C2), mul(z, splat(C3)))))),
        mul(mul(w, w), add(splat(C4), mul(z, add(splat(C5), mul(z, splat(C6)))))),
    );
    let hz = mul(splat(0.5), z);
    let one_minus = sub(splat(1.0), hz);
    let c = add(one_minus, add(sub(sub(splat(1.0), one_minus), hz), mul(z, r)));
    // Quadrant q: sin x = (s, c, -s, -c)[q], cos x = (c, -s, -c, s)[q].
    let bit = |q: __m256i, b: i64| {
        _mm256_castsi256_pd(_mm256_cmpeq_epi64(
            _mm256_and_si256(q, _mm256_set1_epi64x(b)),
            _mm256_set1_epi64x(b),
        ))
    };
    let odd = bit(quadrant, 1);
    let (s, c) = (_mm256_blendv_pd(s, c, odd), _mm256_blendv_pd(c, s, odd));
    let sign = splat(-0.0);
    let negate_sin = _mm256_and_pd(bit(quadrant, 2), sign);
    let negate_cos = _mm256_and_pd(bit(_mm256_add_epi64(quadrant, _mm256_set1_epi64x(1)), 2), sign);
    let mut sin = [0.0; 4];
    let mut cos = [0.0; 4];
    // SAFETY: each store writes the four f64 of a `[f64; 4]`.
    unsafe {
        _mm256_storeu_pd(sin.as_mut_ptr(), _mm256_xor_pd(s, negate_sin));
        _mm256_storeu_pd(cos.as_mut_ptr(), _mm256_xor_pd(c, negate_cos));
    }
    // `!(|x| <= LIMIT)`: beyond it, or NaN.
    let abs = _mm256_andnot_pd(sign, lanes);
    let far = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_NLE_UQ>(abs, splat(LIMIT)));
    if far != 0 {
        for i in 0..4 {
            if far & (1 << i) != 0 {
                (sin[i], cos[i]) = libm::sincos(x[i]);
            }
        }
    }
    (sin, cos)
}

/// `atan2(y, x)` of finite arguments to within `3e-9` radians, in a few multiplications and two
/// divisions rather than libm's correctly rounded `atan2` (about 140 instructions): for the
/// seeding, whose angles only start the iteration (a grid cell is several degrees wide). Not for
/// reported geometry.
///
/// The ratio `a` of the smaller magnitude to the larger is in `[0, 1]`; above `tan(pi/12)` it is
/// reduced by `atan(a) = pi/6 + atan((a sqrt 3 - 1) / (a + sqrt 3))`, and `atan` of the result,
/// at most `tan(pi/12) = 0.268` in magnitude, is its Taylor series to the 11th power (error at most
/// `0.268^13 / 13 < 3e-9`). The octant follows from the signs and the larger magnitude, as for
/// libm's; `(0, 0)` gives libm's signed zeros and `pi`s.
pub(crate) fn atan2_seed(y: f64, x: f64) -> f64 {
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_6, PI};
    const SQRT_3: f64 = 1.732_050_807_568_877_2;
    const TAN_PI_12: f64 = 0.267_949_192_431_122_7;
    let (ax, ay) = (x.abs(), y.abs());
    let steep = ay > ax;
    let (lo, hi) = if steep { (ax, ay) } else { (ay, ax) };
    if hi == 0.0 {
        return if x.is_sign_negative() { PI.copysign(y) } else { 0.0f64.copysign(y) };
    }
    let a = lo / hi;
    let (base, z) = if a > TAN_PI_12 { (FRAC_PI_6, (a * SQRT_3 - 1.0) / (a + SQRT_3)) } else { (0.0, a) };
    let z2 = z * z;
    let series = 1.0 / 9.0 - z2 * (1.0 / 11.0);
    let series = -1.0 / 3.0 + z2 * (1.0 / 5.0 + z2 * (-1.0 / 7.0 + z2 * series));
    let mut angle = base + (z + z * z2 * series);
    if steep {
        angle = FRAC_PI_2 - angle;
    }
    if x < 0.0 {
        angle = PI - angle;
    }
    if y.is_sign_negative() { -angle } else { angle }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atan2_seed_is_within_3e_9_of_atan2_in_every_octant() {
        let mut worst = 0.0f64;
        for i in 0..=200_000 {
            let angle = -std::f64::consts::PI + std::f64::consts::TAU * f64::from(i) / 200_000.0;
            for scale in [1e-300, 1e-3, 1.0, 7.5, 1e12] {
                let (y, x) = (angle.sin() * scale, angle.cos() * scale);
                let error = (atan2_seed(y, x) - y.atan2(x)).abs();
                // The same angle one turn away is the same angle (at +-pi).
                let error = error.min((error - std::f64::consts::TAU).abs());
                assert!(error < 3e-9, "atan2({y}, {x}): {} against {}", atan2_seed(y, x), y.atan2(x));
                worst = worst.max(error);
            }
        }
        assert!(worst > 1e-10, "the series is better than claimed ({worst}): is it tested?");
        for (y, x) in
            [(0.0, 0.0), (-0.0, 0.0), (0.0, -0.0), (-0.0, -0.0), (0.0, 2.0), (-0.0, -2.0), (3.0, 0.0)]
        {
            let (got, want) = (atan2_seed(y, x), f64::atan2(y, x));
            assert_eq!(got.to_bits(), want.to_bits(), "atan2({y}, {x}): {got} against {want}");
        }
        assert!(atan2_seed(f64::NAN, 1.0).is_nan() && atan2_seed(1.0, f64::NAN).is_nan());
    }

    /// Against libm's `sincos` (correctly rounded to within an ulp) over the range the iteration
    /// uses and beyond: within 3e-16 absolutely everywhere up to `LIMIT`, exactly libm past it.
    #[test]
    fn sincos4_agrees_with_libm() {
        let mut worst = 0.0f64;
        let mut next = crate::solver::uniform(0x853c_49e6_748f_ea9bu64);
        let mut check = |x: [f64; 4]| {
            let (s, c) = sincos4(x);
            for i in 0..4 {
                let (es, ec) = libm::sincos(x[i]);
                let error = (s[i] - es).abs().max((c[i] - ec).abs());
                if x[i].abs() > LIMIT || !x[i].is_finite() {
                    assert!(s[i].to_bits() == es.to_bits() && c[i].to_bits() == ec.to_bits(), "x = {}", x[i]);
                } else {
                    assert!(error <= 3e-16, "x = {:e}: ({}, {}) against libm ({es}, {ec})", x[i], s[i], c[i]);
                    worst = worst.max(error);
                }
            }
        };
        arguments(&mut next, &[1.0, 10.0, 100.0, 1e5], &mut check);
        assert!(worst > 0.0, "no lane was compared");
    }

    /// Calls `check` with 200 000 quadruples of uniform numbers from `next` times one of `scales`,
    /// then with multiples of pi/2, where the reduction cancels, the edges of the fast range, and
    /// NaN, infinity and signed zeros.
    fn arguments(next: &mut impl FnMut() -> f64, scales: &[f64], check: &mut impl FnMut([f64; 4])) {
        for _ in 0..200_000 {
            let scale = scales[(next() * scales.len() as f64) as usize % scales.len()];
            check(std::array::from_fn(|_| (2.0 * next() - 1.0) * scale));
        }
        let quarter = std::f64::consts::FRAC_PI_2;
        for k in -64..=64 {
            let x = f64::from(k) * quarter;
            check([x, x.next_up(), x.next_down(), -x]);
        }
        check([LIMIT, -LIMIT, LIMIT.next_up(), 1e300]);
        check([f64::NAN, f64::INFINITY, 0.0, -0.0]);
    }

    /// The AVX2 build gives the portable one's bits, lane for lane, over [`arguments`] (up to
    /// 1e6, so that lanes fall back to libm) and a few more values not finite or nearly zero.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn sincos4_avx2_is_sincos4_bit_for_bit() {
        let Some(avx2) = Avx2::detect() else { return };
        let mut next = crate::solver::uniform(0x2545_f491_4f6c_dd1d);
        let mut check = |x: [f64; 4]| {
            let (portable, vector) = (sincos4(x), avx2.sincos4(x));
            for i in 0..4 {
                let bits = |(s, c): ([f64; 4], [f64; 4])| (s[i].to_bits(), c[i].to_bits());
                assert_eq!(bits(portable), bits(vector), "x = {:e} in lane {i} of {x:?}", x[i]);
            }
        };
        arguments(&mut next, &[1.0, 10.0, 100.0, 1e5, 1e6], &mut check);
        check([f64::NEG_INFINITY, -f64::NAN, f64::MIN_POSITIVE, -1e-310]);
    }
}
