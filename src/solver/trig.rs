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

#[cfg(test)]
mod tests {
    use super::*;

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
        for _ in 0..200_000 {
            let scale = [1.0, 10.0, 100.0, 1e5][(next() * 4.0) as usize % 4];
            check(std::array::from_fn(|_| (2.0 * next() - 1.0) * scale));
        }
        // Multiples of pi/2, where the reduction cancels, and the edges of the fast range.
        let quarter = std::f64::consts::FRAC_PI_2;
        for k in -64..=64 {
            let x = f64::from(k) * quarter;
            check([x, x.next_up(), x.next_down(), -x]);
        }
        check([LIMIT, -LIMIT, LIMIT.next_up(), 1e300]);
        check([f64::NAN, f64::INFINITY, 0.0, -0.0]);
        assert!(worst > 0.0, "no lane was compared");
    }
}
