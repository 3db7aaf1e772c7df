//! An arc from its end tangent alone: the chord, turn angle and plane of the short arc that turns
//! from a pose's direction to a grid direction `x`, and the closure parameters of a short or long
//! arc ending (or starting) with `x`. The merits of [`super::merit`] are these chords; the seeds of
//! [`super::pick`] are these parameters.

use std::f64::consts::TAU;

use nalgebra::Vector3;

use super::super::geometry::{ArcBasis, Frame, sin_inclination};
use super::super::trig::atan2_seed;

/// The displacement of a *short* arc turning from `v` to `x`, its turn angle `t` and its in-plane
/// normal (towards the centre), found from `x` alone. A long arc has displacement `-chord`, angle
/// `2 pi - t` and normal `-n`.
///
/// At `x = v` the plane is free and the least inclined one (`basis.e1`) is used; at `x = -v` it is
/// undefined and `basis.e1` is used too (the arc-angle charts cover that neighbourhood properly).
#[inline]
pub(super) fn short_chord(basis: &ArcBasis, frame: &Frame, x: &Vector3<f64>) -> Vector3<f64> {
    let v = &basis.v;
    let c = v.dot(x).clamp(-1.0, 1.0);
    let rej = x - v * c;
    let s2 = rej.norm_squared();
    if s2 < 1e-24 {
        let r = frame.vehicle.radius(sin_inclination(&v.cross(&basis.e1)));
        return basis.e1 * ((1.0 - c) * r);
    }
    let inv = 1.0 / s2.sqrt();
    // The plane normal v x n = (v x x) / |rej|; only its horizontal part matters.
    let ux = v.y * x.z - v.z * x.y;
    let uy = v.z * x.x - v.x * x.z;
    let sin_psi = ((ux * ux + uy * uy).sqrt() * inv).min(1.0);
    let r = frame.vehicle.radius(sin_psi);
    // r [sin t v + (1 - cos t) n] with sin t = |rej| and n = rej / |rej|.
    (v * (s2 * inv) + rej * ((1.0 - c) * inv)) * r
}

#[inline]
pub(super) fn short_arc_from_tangent(
    basis: &ArcBasis,
    frame: &Frame,
    x: &Vector3<f64>,
) -> (Vector3<f64>, f64, Vector3<f64>) {
    let c = basis.v.dot(x).clamp(-1.0, 1.0);
    let rej = x - basis.v * c;
    let s = rej.norm();
    let n = if s > 1e-12 { rej / s } else { basis.e1 };
    let r = frame.vehicle.radius(sin_inclination(&basis.v.cross(&n)));
    ((basis.v * s + n * (1.0 - c)) * r, atan2_seed(s, c), n)
}

/// The short chords of both arcs at grid point `x = cos t v1 + sin t n1`: the initial arc's in
/// arc-angle form (exact even on the U-turn row `t = pi`), the final arc's from `x` (its chord
/// `Xf - P2 = r2 tan(t2/2)(x + v2)` has the initial arc's form).
#[inline]
pub(super) fn chords(
    frame: &Frame,
    x: &Vector3<f64>,
    st: f64,
    ct: f64,
    n1: &Vector3<f64>,
    r1: f64,
) -> (Vector3<f64>, Vector3<f64>) {
    ((frame.b1.v * st + n1 * (1.0 - ct)) * r1, short_chord(&frame.b2, frame, x))
}

/// The angle `b` at which `n(b)` of `basis` points along `n` (any vector normal to its `v`), to
/// within `3e-9` radians ([`atan2_seed`]): a seed's plane angle.
#[inline]
pub(super) fn seed_angle_of(basis: &ArcBasis, n: &Vector3<f64>) -> f64 {
    atan2_seed(n.dot(&basis.e2), n.dot(&basis.e1))
}

/// Parameters `(a, b)` of an initial-type arc (`short` or long) ending with tangent `x`.
#[inline]
pub(super) fn initial_arc_params(
    basis: &ArcBasis,
    frame: &Frame,
    x: &Vector3<f64>,
    short: bool,
) -> (f64, f64) {
    let (_, t, n) = short_arc_from_tangent(basis, frame, x);
    if short { (t, seed_angle_of(basis, &n)) } else { (TAU - t, seed_angle_of(basis, &(-n))) }
}

/// Parameters `(a, b)` of a final arc starting with tangent `x`.
///
/// The short final arc's chord `Xf - P2 = r2 tan(t2/2)(x + v2)` has the same form as the initial
/// arc's, but its centre lies on the other side: `n2 = -n`.
#[inline]
pub(super) fn final_arc_params(basis: &ArcBasis, frame: &Frame, x: &Vector3<f64>, short: bool) -> (f64, f64) {
    let (_, t, n) = short_arc_from_tangent(basis, frame, x);
    if short { (t, seed_angle_of(basis, &(-n))) } else { (TAU - t, seed_angle_of(basis, &n)) }
}
