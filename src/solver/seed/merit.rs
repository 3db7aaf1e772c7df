//! Stage 3: the merit of a cell, `sin^2(angle(x, W))` with `W = D - s1 d1(x) - s2 d2(x)`, for the
//! four types at once. A root has merit zero and `W . x > 0`; elsewhere the merit says how far the
//! straight segment the closure equation asks for is from `x`. [`merits_of`] is the portable form,
//! written lane by lane so that the compiler vectorises it; [`merits_avx2`] is its twin in AVX2
//! instructions, the same IEEE operations in the same order, so the same bits on every machine.

use nalgebra::Vector3;

use super::super::geometry::{Frame, sin_inclination};
use super::TYPE_SIGN_VALUES;

/// Cells whose merits [`merits_of`] computes side by side.
pub(super) const LANES: usize = 4;

/// What the merit of a cell needs of the frame, component by component.
pub(super) struct MeritConstants {
    pub(super) v1: [f64; 3],
    pub(super) e1: [f64; 3],
    pub(super) e2: [f64; 3],
    pub(super) v2: [f64; 3],
    pub(super) d: [f64; 3],
    /// The final chord at `x = +-v2` is `(1 - cos t2) r e1` of the final basis, with `r` the radius
    /// of its least inclined plane: `e1` times this radius.
    pub(super) degenerate_chord: [f64; 3],
    pub(super) law: crate::model::RadiusLaw,
}

impl MeritConstants {
    pub(super) fn new(frame: &Frame) -> Self {
        let a = |v: &Vector3<f64>| [v.x, v.y, v.z];
        let b2 = &frame.b2;
        let r = frame.vehicle.radius(sin_inclination(&b2.v.cross(&b2.e1)));
        Self {
            v1: a(&frame.b1.v),
            e1: a(&frame.b1.e1),
            e2: a(&frame.b1.e2),
            v2: a(&b2.v),
            d: a(&frame.d),
            degenerate_chord: a(&(b2.e1 * r)),
            law: frame.vehicle,
        }
    }
}

/// [`LANES`] cells: polar and azimuth sines and cosines, and the initial arc's radius.
#[derive(Default)]
pub(super) struct CellLanes {
    pub(super) st: [f64; LANES],
    pub(super) ct: [f64; LANES],
    pub(super) sb: [f64; LANES],
    pub(super) cb: [f64; LANES],
    pub(super) r1: [f64; LANES],
}

/// `[f(0), .., f(LANES - 1)]`: one step of [`merits_of`] for every lane.
#[inline(always)]
pub(super) fn lanes(f: impl Fn(usize) -> f64) -> [f64; LANES] {
    // Spelt out rather than `std::array::from_fn`, whose helpers the compiler does not always
    // inline: each step must stay one vector instruction inside the AVX2 build.
    const _: () = assert!(LANES == 4);
    [f(0), f(1), f(2), f(3)]
}

/// `[f(0), f(1), f(2)]`: the three components of a vector of lanes.
#[inline(always)]
pub(super) fn components(f: impl Fn(usize) -> [f64; LANES]) -> [[f64; LANES]; 3] {
    [f(0), f(1), f(2)]
}

/// The four types' merits of [`LANES`] cells: [`chords`] and the merit, one lane per cell, each
/// step for all lanes at once.
#[inline(always)]
pub(super) fn merits_of(k: &MeritConstants, c: &CellLanes) -> [[f32; 4]; LANES] {
    // n1 = cos b e1 + sin b e2; x = cos t v1 + sin t n1; d1 = r1 [sin t v1 + (1 - cos t) n1].
    let n = components(|i| lanes(|l| k.e1[i] * c.cb[l] + k.e2[i] * c.sb[l]));
    let x = components(|i| lanes(|l| k.v1[i] * c.ct[l] + n[i][l] * c.st[l]));
    let d1 = components(|i| lanes(|l| (k.v1[i] * c.st[l] + n[i][l] * (1.0 - c.ct[l])) * c.r1[l]));
    // The final arc's short chord from v2 to x, as `short_chord`.
    let v = &k.v2;
    let cos2 = lanes(|l| (v[0] * x[0][l] + v[1] * x[1][l] + v[2] * x[2][l]).clamp(-1.0, 1.0));
    let rej = components(|i| lanes(|l| x[i][l] - v[i] * cos2[l]));
    let s2 = lanes(|l| rej[0][l] * rej[0][l] + rej[1][l] * rej[1][l] + rej[2][l] * rej[2][l]);
    let inv = lanes(|l| 1.0 / s2[l].sqrt());
    let ux = lanes(|l| v[1] * x[2][l] - v[2] * x[1][l]);
    let uy = lanes(|l| v[2] * x[0][l] - v[0] * x[2][l]);
    let sin_psi = lanes(|l| ((ux[l] * ux[l] + uy[l] * uy[l]).sqrt() * inv[l]).min(1.0));
    let r2 = lanes(|l| k.law.radius(sin_psi[l]));
    let d2 = components(|i| {
        lanes(|l| {
            let chord = (v[i] * (s2[l] * inv[l]) + rej[i][l] * ((1.0 - cos2[l]) * inv[l])) * r2[l];
            if s2[l] < 1e-24 { k.degenerate_chord[i] * (1.0 - cos2[l]) } else { chord }
        })
    });
    let mut out = [[0.0f32; 4]; LANES];
    for (t, (s1, s2)) in TYPE_SIGN_VALUES.iter().enumerate() {
        let w = components(|i| lanes(|l| k.d[i] - d1[i][l] * *s1 - d2[i][l] * *s2));
        let along = lanes(|l| w[0][l] * x[0][l] + w[1][l] * x[1][l] + w[2][l] * x[2][l]);
        let norm2 = lanes(|l| w[0][l] * w[0][l] + w[1][l] * w[1][l] + w[2][l] * w[2][l]);
        for l in 0..LANES {
            let m = (1.0 - along[l] * along[l] / norm2[l]) as f32;
            out[l][t] = if along[l] > 0.0 { m } else { f32::INFINITY };
        }
    }
    out
}

/// [`merits_of`] in AVX2 instructions, written out, for cells whose polar and azimuth sines and
/// cosines and initial radius are the lanes of `st`, `ct`, `sb`, `cb` and `r1`: the four types'
/// merits of each cell, one vector per cell. The compiler vectorises the portable lanes' products
/// and quotients, but not their square roots, minima and clamps, which stayed four scalar
/// instructions each. The same IEEE operations in the same order (no fused multiply-add), so the
/// same bits; the tests of the cell merits compare the two.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
pub(super) fn merits_avx2(
    k: &MeritConstants,
    [st, ct, sb, cb, r1]: [std::arch::x86_64::__m256d; 5],
) -> [std::arch::x86_64::__m128; LANES] {
    use std::arch::x86_64::*;
    const _: () = assert!(LANES == 4);
    let splat = |a: f64| _mm256_set1_pd(a);
    let (mul, add, sub) = (_mm256_mul_pd, _mm256_add_pd, _mm256_sub_pd);
    let one = splat(1.0);
    let one_minus_ct = sub(one, ct);
    // Loops rather than `array::map`: the compiler did not always inline a `map`'s closure here,
    // and then every vector went through memory (40 % more instructions a plan).
    let [mut x, mut d1, mut v, mut d] = [[one; 3]; 4];
    for i in 0..3 {
        let n = add(mul(splat(k.e1[i]), cb), mul(splat(k.e2[i]), sb));
        x[i] = add(mul(splat(k.v1[i]), ct), mul(n, st));
        d1[i] = mul(add(mul(splat(k.v1[i]), st), mul(n, one_minus_ct)), r1);
        (v[i], d[i]) = (splat(k.v2[i]), splat(k.d[i]));
    }
    let dot =
        |a: &[__m256d; 3], b: &[__m256d; 3]| add(add(mul(a[0], b[0]), mul(a[1], b[1])), mul(a[2], b[2]));
    // `clamp(-1, 1)`: `max(-1, q)` and `min(1, q)` return `q` where it is NaN, as `clamp` does.
    let cos2 = _mm256_min_pd(one, _mm256_max_pd(splat(-1.0), dot(&v, &x)));
    let mut rej = [one; 3];
    for i in 0..3 {
        rej[i] = sub(x[i], mul(v[i], cos2));
    }
    let s2 = dot(&rej, &rej);
    let inv = _mm256_div_pd(one, _mm256_sqrt_pd(s2));
    let ux = sub(mul(v[1], x[2]), mul(v[2], x[1]));
    let uy = sub(mul(v[2], x[0]), mul(v[0], x[2]));
    // `f64::min(q, 1)` is 1 where `q` is NaN; so is `min(q, 1)` here.
    let sin_psi = _mm256_min_pd(mul(_mm256_sqrt_pd(add(mul(ux, ux), mul(uy, uy))), inv), one);
    let (law_c, law_m) = k.law.coefficients();
    let r2 = mul(splat(law_c), add(sin_psi, _mm256_sqrt_pd(add(splat(law_m), mul(sin_psi, sin_psi)))));
    let one_minus_cos2 = sub(one, cos2);
    let degenerate = _mm256_cmp_pd::<_CMP_LT_OQ>(s2, splat(1e-24));
    let mut d2 = [one; 3];
    for i in 0..3 {
        let chord = mul(add(mul(v[i], mul(s2, inv)), mul(rej[i], mul(one_minus_cos2, inv))), r2);
        d2[i] = _mm256_blendv_pd(chord, mul(splat(k.degenerate_chord[i]), one_minus_cos2), degenerate);
    }
    let infinite = splat(f64::INFINITY);
    let mut types = [_mm_setzero_ps(); 4];
    for (merits, &(s1, s2)) in types.iter_mut().zip(&TYPE_SIGN_VALUES) {
        // `d - d1 s1 - d2 s2` with `s = +-1`: the products are exact, and `a - (-b)` is `a + b`.
        let mut w = [one; 3];
        for i in 0..3 {
            let partial = if s1 > 0.0 { sub(d[i], d1[i]) } else { add(d[i], d1[i]) };
            w[i] = if s2 > 0.0 { sub(partial, d2[i]) } else { add(partial, d2[i]) };
        }
        let along = dot(&w, &x);
        let merit = sub(one, _mm256_div_pd(mul(along, along), dot(&w, &w)));
        let ahead = _mm256_cmp_pd::<_CMP_GT_OQ>(along, _mm256_setzero_pd());
        *merits = _mm256_cvtpd_ps(_mm256_blendv_pd(infinite, merit, ahead));
    }
    // Lanes are cells, one vector per type: transpose to one vector per cell.
    let (lo01, hi01) = (_mm_unpacklo_ps(types[0], types[1]), _mm_unpackhi_ps(types[0], types[1]));
    let (lo23, hi23) = (_mm_unpacklo_ps(types[2], types[3]), _mm_unpackhi_ps(types[2], types[3]));
    [
        _mm_movelh_ps(lo01, lo23),
        _mm_movehl_ps(lo23, lo01),
        _mm_movelh_ps(hi01, hi23),
        _mm_movehl_ps(hi23, hi01),
    ]
}
