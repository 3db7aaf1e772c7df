//! The closure equation in arc-angle / plane-angle form, and the damped Newton (Levenberg-Marquardt)
//! iteration that polishes a seed into a root.
//!
//! The paper writes closure as `X = D - s1 r1 tan(t1/2)(x+v1) - s2 r2 tan(t2/2)(x+v2)` with the tangent
//! direction `x` as unknown. That form is singular at a U-turn (`x -> -v`), where the turn plane is
//! undefined and `tan` blows up. Here each arc is described by its own turn angle `a` and the angle
//! `b` of its in-plane normal `n(b)` about the flight direction, so a half turn is an ordinary point:
//!
//! ```text
//! initial arc (X0 -> P1):  d1 = r1 [sin a1 v1 + (1 - cos a1) n1],  x1 = cos a1 v1 + sin a1 n1
//! final arc   (P2 -> Xf):  e2 = r2 [sin a2 v2 - (1 - cos a2) n2],  x2 = cos a2 v2 - sin a2 n2
//! closure:  d1 + L x1 + e2 - D = 0   and   x1 - x2 = 0          (6 equations, 5 unknowns, rank 5)
//! ```
//!
//! with `n(b) = cos b e1 + sin b e2` in an orthonormal basis of the plane normal to `v`, chosen so that
//! `b = 0` is the plane of smallest inclination through `v`. The turn radius of each arc is the
//! radius law of its own plane, whose unit normal (the rotation axis) is `u = v x n`.
//! Everything in this module works in a frame centred on `X0` with lengths in units of `r_v`.

use nalgebra::{Matrix5, SMatrix, Unit, Vector3, Vector5, Vector6};

use crate::model::{Problem, Vehicle};

/// Largest number of damped-Newton iterations spent on one seed.
pub const MAX_ITERATIONS: usize = 60;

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
        let (sb, cb) = b.sin_cos();
        (self.e1 * cb + self.e2 * sb, self.e2 * cb - self.e1 * sb)
    }

    /// The angle `b` at which `n(b)` points along `n` (any vector normal to `v`).
    #[inline]
    pub fn angle_of(&self, n: &Vector3<f64>) -> f64 {
        n.dot(&self.e2).atan2(n.dot(&self.e1))
    }
}

/// The radius law in units of `r_v`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ScaledVehicle {
    c: f64,
    m: f64,
}

impl ScaledVehicle {
    fn new(vehicle: &Vehicle) -> Self {
        let (c, m) = vehicle.law();
        Self { c: c / vehicle.vertical_radius(), m }
    }

    /// `r(s)/r_v` for `s = sin(psi)`.
    #[inline]
    pub fn radius(&self, s: f64) -> f64 {
        self.c * (s + (self.m + s * s).sqrt())
    }

    /// `r(s)/r_v` and its derivative with respect to `s`.
    #[inline]
    fn radius_and_slope(&self, s: f64) -> (f64, f64) {
        let q = (self.m + s * s).sqrt();
        (self.c * (s + q), self.c * (1.0 + s / q))
    }
}

/// `sin(psi)` of a plane with unit normal `u`.
#[inline]
pub(crate) fn sin_inclination(u: &Vector3<f64>) -> f64 {
    (u.x * u.x + u.y * u.y).sqrt().min(1.0)
}

/// `psi` in `[0, pi/2]` of a plane with unit normal `u`; `atan2` stays accurate near a vertical
/// plane, where `asin` of a sine close to one is not.
#[inline]
pub(crate) fn inclination(u: &Vector3<f64>) -> f64 {
    u.x.hypot(u.y).atan2(u.z.abs())
}

/// The scaled problem: `X0` at the origin, lengths in units of `r_v`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Frame {
    /// `(Xf - X0) / r_v`.
    pub d: Vector3<f64>,
    pub b1: ArcBasis,
    pub b2: ArcBasis,
    pub vehicle: ScaledVehicle,
}

impl Frame {
    pub fn new(problem: &Problem) -> Self {
        let rv = problem.vehicle().vertical_radius();
        Self {
            d: (problem.goal().position - problem.start().position) / rv,
            b1: ArcBasis::new(&problem.start().direction),
            b2: ArcBasis::new(&problem.goal().direction),
            vehicle: ScaledVehicle::new(problem.vehicle()),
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
    fn converged(&self, res: &Vector6<f64>) -> bool {
        res.fixed_rows::<3>(0).amax() <= self.tolerance() && res.fixed_rows::<3>(3).amax() <= RESIDUAL_TOL
    }
}

/// Unknowns `[a1, b1, a2, b2, L]`.
pub(crate) type Params = Vector5<f64>;

/// One arc at given angles: what the residual and the Jacobian need.
struct ArcState {
    n: Vector3<f64>,
    u: Vector3<f64>,
    r: f64,
    dr_db: f64,
    sa: f64,
    ca: f64,
}

#[inline]
fn arc_state(basis: &ArcBasis, vehicle: &ScaledVehicle, a: f64, b: f64) -> ArcState {
    let (n, u) = basis.normals(b);
    let s = sin_inclination(&u);
    let (r, dr_ds) = vehicle.radius_and_slope(s);
    // s = |u_xy| and du/db = -n, so ds/db = -(u_x n_x + u_y n_y) / s. At s = 0 (a horizontal plane)
    // the radius law has a kink; the zero subgradient is the right one-sided choice there because
    // the radius is minimal.
    let ds_db = if s > 1e-300 { -(u.x * n.x + u.y * n.y) / s } else { 0.0 };
    let (sa, ca) = a.sin_cos();
    ArcState { n, u, r, dr_db: dr_ds * ds_db, sa, ca }
}

/// Residual of the closure equations at `p`.
#[cfg(test)]
fn residual(frame: &Frame, p: &Params) -> Vector6<f64> {
    evaluate(frame, p, false).0
}

/// Residual and (optionally) Jacobian at `p`.
fn evaluate(frame: &Frame, p: &Params, with_jacobian: bool) -> (Vector6<f64>, SMatrix<f64, 6, 5>) {
    let (v1, v2) = (frame.b1.v, frame.b2.v);
    let s1 = arc_state(&frame.b1, &frame.vehicle, p[0], p[1]);
    let s2 = arc_state(&frame.b2, &frame.vehicle, p[2], p[3]);
    let l = p[4];
    let omc1 = 1.0 - s1.ca;
    let omc2 = 1.0 - s2.ca;

    // x1 = cos a1 v1 + sin a1 n1 ; d1 = r1 [sin a1 v1 + (1 - cos a1) n1]
    let x1 = v1 * s1.ca + s1.n * s1.sa;
    let chord1 = v1 * s1.sa + s1.n * omc1;
    // x2 = cos a2 v2 - sin a2 n2 ; e2 = r2 [sin a2 v2 - (1 - cos a2) n2]
    let x2 = v2 * s2.ca - s2.n * s2.sa;
    let chord2 = v2 * s2.sa - s2.n * omc2;

    // d1 + L x1 + e2 - D = 0 ; x1 - x2 = 0
    let close = chord1 * s1.r + x1 * l + chord2 * s2.r - frame.d;
    let tangent = x1 - x2;
    let res = Vector6::new(close.x, close.y, close.z, tangent.x, tangent.y, tangent.z);

    let mut jac = SMatrix::<f64, 6, 5>::zeros();
    if with_jacobian {
        let dx1_da1 = s1.n * s1.ca - v1 * s1.sa;
        let dx1_db1 = s1.u * s1.sa;
        let dx2_da2 = -(v2 * s2.sa + s2.n * s2.ca);
        let dx2_db2 = -(s2.u * s2.sa);
        let columns: [(Vector3<f64>, Vector3<f64>); 5] = [
            (x1 * s1.r + dx1_da1 * l, dx1_da1),
            (chord1 * s1.dr_db + s1.u * (s1.r * omc1) + dx1_db1 * l, dx1_db1),
            (x2 * s2.r, -dx2_da2),
            (chord2 * s2.dr_db - s2.u * (s2.r * omc2), -dx2_db2),
            (x1, Vector3::zeros()),
        ];
        for (j, (top, bottom)) in columns.iter().enumerate() {
            jac.fixed_view_mut::<3, 1>(0, j).copy_from(top);
            jac.fixed_view_mut::<3, 1>(3, j).copy_from(bottom);
        }
    }
    (res, jac)
}

/// A converged solution of the closure equations.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Root {
    pub p: Params,
    /// Largest residual component at `p` (units of `r_v`).
    pub residual: f64,
    pub iterations: usize,
}

/// Polishes `p` with Levenberg-Marquardt; `None` if it does not converge within [`MAX_ITERATIONS`].
///
/// The damping matters at the seeds' degenerate points: at `a = 0` (or a full loop) the plane
/// angle `b` has no effect and the Jacobian loses rank; damping leaves `b` where it is instead of
/// dividing by zero.
pub(crate) fn polish(frame: &Frame, p: Params) -> Option<Root> {
    polish_masked(frame, p, [true; 5])
}

/// [`polish`] with the unknowns where `free` is false held at their seed values (used to keep both
/// arcs in one chosen plane).
pub(crate) fn polish_masked(frame: &Frame, mut p: Params, free: [bool; 5]) -> Option<Root> {
    let evaluate = |p: &Params| {
        let (res, mut jac) = evaluate(frame, p, true);
        for (j, keep) in free.iter().enumerate() {
            if !keep {
                jac.column_mut(j).fill(0.0);
            }
        }
        (res, jac)
    };
    let (mut res, mut jac) = evaluate(&p);
    let mut cost = res.norm_squared();
    let mut lambda = 1e-6;
    for iteration in 0..MAX_ITERATIONS {
        if frame.converged(&res) {
            return Some(Root { p, residual: res.fixed_rows::<3>(0).amax(), iterations: iteration });
        }
        let jt = jac.transpose();
        let normal: Matrix5<f64> = jt * jac;
        let gradient = jt * res;
        let mut improved = false;
        for _ in 0..12 {
            let mut damped = normal;
            for i in 0..5 {
                damped[(i, i)] += lambda * (normal[(i, i)] + 1e-9);
            }
            let Some(chol) = damped.cholesky() else {
                lambda *= 10.0;
                continue;
            };
            let step = chol.solve(&(-gradient));
            let trial = p + step;
            let (trial_res, trial_jac) = evaluate(&trial);
            let trial_cost = trial_res.norm_squared();
            if trial_cost.is_finite() && trial_cost < cost {
                p = trial;
                res = trial_res;
                jac = trial_jac;
                cost = trial_cost;
                lambda = (lambda * 0.2).max(1e-12);
                improved = true;
                break;
            }
            lambda *= 8.0;
        }
        if !improved {
            break;
        }
    }
    frame.converged(&res).then_some(Root {
        p,
        residual: res.fixed_rows::<3>(0).amax(),
        iterations: MAX_ITERATIONS,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Pose, Problem, Vehicle};

    fn frame() -> Frame {
        let v = Vehicle::from_performance(15.0, 1.2002, 9.81).unwrap();
        let s = Pose::new(Vector3::zeros(), Vector3::new(0.3, 1.0, 0.2)).unwrap();
        let g = Pose::new(Vector3::new(300.0, 400.0, 500.0), Vector3::new(0.827, -0.3678, 0.4252)).unwrap();
        Frame::new(&Problem::new(s, g, v).unwrap())
    }

    #[test]
    fn analytic_jacobian_matches_central_differences() {
        let f = frame();
        for p in [
            Params::new(0.7, 0.4, 1.1, -2.0, 3.0),
            Params::new(3.1, 2.0, 4.5, 0.3, 1.5),
            Params::new(5.9, -1.0, 0.2, 1.4, 4.0),
        ] {
            let (_, jac) = evaluate(&f, &p, true);
            for j in 0..5 {
                let h = 1e-6;
                let mut dp = Params::zeros();
                dp[j] = h;
                let numeric = (residual(&f, &(p + dp)) - residual(&f, &(p - dp))) / (2.0 * h);
                for i in 0..6 {
                    assert!(
                        (numeric[i] - jac[(i, j)]).abs() < 1e-6,
                        "d R{i} / d p{j} at {p:?}: analytic {} numeric {}",
                        jac[(i, j)],
                        numeric[i]
                    );
                }
            }
        }
    }

    #[test]
    fn scaled_radius_law_is_the_vehicle_law_over_r_v() {
        let v = Vehicle::from_performance(15.0, 1.2002, 9.81).unwrap();
        let sv = ScaledVehicle::new(&v);
        for s in [0.0, 0.25, 0.5, 1.0] {
            let expected = v.radius_from_sin(s) / v.vertical_radius();
            assert!((sv.radius(s) - expected).abs() < 1e-14, "s = {s}");
        }
    }
}
