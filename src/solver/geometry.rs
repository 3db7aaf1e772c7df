//! The arc geometry that the seeding search and the closure iteration share: the scaled problem
//! ([`Frame`]), each arc's basis of plane angles ([`ArcBasis`]), the unknowns ([`Params`]) and
//! the inclination of a plane from its normal.
//!
//! An arc leaving direction `v` turns in the plane spanned by `v` and its in-plane normal
//! `n(b) = cos b e1 + sin b e2`, where `(v, e1, e2)` is orthonormal and `b = 0` is the least
//! inclined plane through `v`; the plane's unit normal (the arc's rotation axis) is `u = v x n`, and
//! the radius is the vehicle's radius law at the plane's inclination. Everything here works in a
//! frame centred on `X0` with lengths in units of `r_v`.

use nalgebra::{Unit, Vector3, Vector5, Vector6};

use crate::model::{Problem, RadiusLaw};

/// Residual (in units of `r_v`, relative to `max(1, |D|/r_v)`) below which a seed has converged.
pub const RESIDUAL_TOL: f64 = 1e-12;

/// An orthonormal basis `(v, e1, e2)` with `e2 = v x e1` and `e1` horizontal when `v` is not
/// vertical, so that `n(0) = e1` spans, with `v`, the least inclined plane through `v`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ArcBasis {
    pub v: Vector3<f64>,
    pub e1: Vector3<f64>,
    pub e2: Vector3<f64>,
}

impl ArcBasis {
    pub fn new(v: &Unit<Vector3<f64>>) -> Self {
        let v = v.into_inner();
        let h = Vector3::z().cross(&v);
        // Below this the direction is vertical to working precision and every plane through it
        // is vertical: any horizontal normal will do, x is as good as any.
        let e1 = if h.norm() > 1e-9 { h.normalize() } else { (Vector3::x() - v * v.x).normalize() };
        Self { v, e1, e2: v.cross(&e1) }
    }

    /// In-plane normal `n(b)` and plane normal `u(b) = v x n(b)`.
    #[inline]
    pub fn normals(&self, b: f64) -> (Vector3<f64>, Vector3<f64>) {
        let (sb, cb) = libm::sincos(b);
        self.normals_from(sb, cb)
    }

    /// [`ArcBasis::normals`] from `sin b` and `cos b`.
    #[inline]
    pub fn normals_from(&self, sb: f64, cb: f64) -> (Vector3<f64>, Vector3<f64>) {
        (self.e1 * cb + self.e2 * sb, self.e2 * cb - self.e1 * sb)
    }
}

/// `sin(psi)` of a plane with unit normal `u`.
#[inline]
pub(crate) fn sin_inclination(u: &Vector3<f64>) -> f64 {
    (u.x * u.x + u.y * u.y).sqrt().min(1.0)
}

/// `psi` in `[0, pi/2]` of a plane with unit normal `u` and `sin(psi) = sin` (its
/// [`sin_inclination`]); `atan2` stays accurate near a vertical plane, where `asin` of a sine
/// close to one is not.
#[inline]
pub(crate) fn inclination(sin: f64, u: &Vector3<f64>) -> f64 {
    sin.atan2(u.z.abs())
}

/// The scaled problem: `X0` at the origin, lengths in units of `r_v`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Frame {
    /// `(Xf - X0) / r_v`.
    pub d: Vector3<f64>,
    pub b1: ArcBasis,
    pub b2: ArcBasis,
    /// The vehicle's radius law in units of `r_v`.
    pub vehicle: RadiusLaw,
}

impl Frame {
    pub fn new(problem: &Problem) -> Self {
        let rv = problem.vehicle().vertical_radius();
        Self {
            d: (problem.goal().position - problem.start().position) / rv,
            b1: ArcBasis::new(&problem.start().direction),
            b2: ArcBasis::new(&problem.goal().direction),
            vehicle: problem.vehicle().law().scaled(rv),
        }
    }

    /// Convergence threshold on the position residual's largest component (units of `r_v`),
    /// relative to the problem's size.
    pub fn tolerance(&self) -> f64 {
        RESIDUAL_TOL * self.d.norm().max(1.0)
    }

    /// Whether residual `res` has converged: positions relative to the problem's size, the
    /// tangent mismatch `x1 - x2` absolutely (it is a difference of unit vectors, and over a long
    /// straight a small angle becomes a large offset).
    #[inline]
    pub fn converged(&self, res: &Vector6<f64>) -> bool {
        res.fixed_rows::<3>(0).amax() <= self.tolerance() && res.fixed_rows::<3>(3).amax() <= RESIDUAL_TOL
    }
}

/// Unknowns `[a1, b1, a2, b2, L]`.
pub(crate) type Params = Vector5<f64>;
