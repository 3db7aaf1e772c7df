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

#[cfg(test)]
use nalgebra::SMatrix;
use nalgebra::{Matrix5, Vector3, Vector5, Vector6};

use super::geometry::{ArcBasis, Frame, Params, sin_inclination};
#[cfg(target_arch = "x86_64")]
use super::trig::Avx2;
use super::trig::{Portable, Sincos4};
use crate::model::RadiusLaw;

/// Largest number of damped-Newton iterations spent on one seed.
pub const MAX_ITERATIONS: usize = 60;

/// A seed whose cost (squared residual) has not fallen below [`STALL_FACTOR`] times what it was
/// this many iterations earlier, once it has run twice as many, has stalled: it is dropped.
///
/// Near a collinear configuration, seeds that land on the floor of a valley between roots slide
/// along it for all [`MAX_ITERATIONS`] without converging (13 of the 44 seeds of the slowest
/// near-collinear case ran all 60, two thirds of its time), while a seed on its way to a root
/// at least halves its cost every few iterations, even in a valley. Checked with `seeding_stress`
/// on every family (500 cases each, and the near-collinear ones against the search at twice the
/// dense density): no type lost, no root longer. A window of 5 iterations lost a root in `uturn2`
/// (2.7 m longer).
pub const STALL_WINDOW: usize = 10;

/// See [`STALL_WINDOW`].
pub const STALL_FACTOR: f64 = 0.5;

/// One arc at given angles: what the residual and the Jacobian need.
struct ArcState {
    n: Vector3<f64>,
    u: Vector3<f64>,
    r: f64,
    dr_db: f64,
    sa: f64,
    ca: f64,
}

/// The state of an arc with `sin` and `cos` of its turn angle `a` and plane angle `b`.
#[inline(always)]
fn arc_state(basis: &ArcBasis, vehicle: &RadiusLaw, (sa, ca): (f64, f64), (sb, cb): (f64, f64)) -> ArcState {
    let (n, u) = basis.normals_from(sb, cb);
    let s = sin_inclination(&u);
    let (r, dr_ds) = vehicle.radius_and_slope(s);
    // s = |u_xy| and du/db = -n, so ds/db = -(u_x n_x + u_y n_y) / s. At s = 0 (a horizontal plane)
    // the radius law has a kink; the zero subgradient is the right one-sided choice there because
    // the radius is minimal.
    let ds_db = if s > 1e-300 { -(u.x * n.x + u.y * n.y) / s } else { 0.0 };
    ArcState { n, u, r, dr_db: dr_ds * ds_db, sa, ca }
}

/// Both arcs at given unknowns: everything the residual and the Jacobian are made of.
struct Evaluation {
    s1: ArcState,
    s2: ArcState,
    x1: Vector3<f64>,
    chord1: Vector3<f64>,
    x2: Vector3<f64>,
    chord2: Vector3<f64>,
    l: f64,
    residual: Vector6<f64>,
}

// The evaluation and the steps built from it are inlined into both builds of [`polish_unless`].
impl Evaluation {
    /// Both arcs at `p`, with the sines and cosines of `trig`.
    #[inline(always)]
    fn new(frame: &Frame, p: &Params, trig: impl Sincos4) -> Self {
        let v1 = frame.b1.v;
        let v2 = frame.b2.v;
        let (sin, cos) = trig.sincos4([p[0], p[1], p[2], p[3]]);
        let s1 = arc_state(&frame.b1, &frame.vehicle, (sin[0], cos[0]), (sin[1], cos[1]));
        let s2 = arc_state(&frame.b2, &frame.vehicle, (sin[2], cos[2]), (sin[3], cos[3]));
        let l = p[4];
        // x1 = cos a1 v1 + sin a1 n1 ; d1 = r1 [sin a1 v1 + (1 - cos a1) n1]
        let x1 = v1 * s1.ca + s1.n * s1.sa;
        let chord1 = v1 * s1.sa + s1.n * (1.0 - s1.ca);
        // x2 = cos a2 v2 - sin a2 n2 ; e2 = r2 [sin a2 v2 - (1 - cos a2) n2]
        let x2 = v2 * s2.ca - s2.n * s2.sa;
        let chord2 = v2 * s2.sa - s2.n * (1.0 - s2.ca);
        // d1 + L x1 + e2 - D = 0 ; x1 - x2 = 0
        let close = chord1 * s1.r + x1 * l + chord2 * s2.r - frame.d;
        let tangent = x1 - x2;
        let residual = Vector6::new(close.x, close.y, close.z, tangent.x, tangent.y, tangent.z);
        Self { s1, s2, x1, chord1, x2, chord2, l, residual }
    }

    /// [`Evaluation::jacobian`] with the columns of the unknowns that are not `free` zeroed.
    #[inline(always)]
    fn jacobian_of(&self, frame: &Frame, free: [bool; 5]) -> [(Vector3<f64>, Vector3<f64>); 5] {
        let mut jac = self.jacobian(frame);
        for (column, keep) in jac.iter_mut().zip(free) {
            if !keep {
                *column = (Vector3::zeros(), Vector3::zeros());
            }
        }
        jac
    }

    /// The Jacobian's columns `(position rows, tangent rows)`, one per unknown.
    #[inline(always)]
    fn jacobian(&self, frame: &Frame) -> [(Vector3<f64>, Vector3<f64>); 5] {
        let (v1, v2) = (frame.b1.v, frame.b2.v);
        let Self { s1, s2, x1, chord1, x2, chord2, l, .. } = self;
        let l = *l;
        let dx1_da1 = s1.n * s1.ca - v1 * s1.sa;
        let dx1_db1 = s1.u * s1.sa;
        let dx2_da2 = -(v2 * s2.sa + s2.n * s2.ca);
        let dx2_db2 = -(s2.u * s2.sa);
        [
            (x1 * s1.r + dx1_da1 * l, dx1_da1),
            (chord1 * s1.dr_db + s1.u * (s1.r * (1.0 - s1.ca)) + dx1_db1 * l, dx1_db1),
            (x2 * s2.r, -dx2_da2),
            (chord2 * s2.dr_db - s2.u * (s2.r * (1.0 - s2.ca)), -dx2_db2),
            (*x1, Vector3::zeros()),
        ]
    }
}

/// Residual of the closure equations at `p`.
#[cfg(test)]
fn residual(frame: &Frame, p: &Params) -> Vector6<f64> {
    Evaluation::new(frame, p, Portable).residual
}

/// The Jacobian at `p` as a matrix.
#[cfg(test)]
fn jacobian(frame: &Frame, p: &Params) -> SMatrix<f64, 6, 5> {
    let mut jac = SMatrix::<f64, 6, 5>::zeros();
    for (j, (top, bottom)) in Evaluation::new(frame, p, Portable).jacobian(frame).iter().enumerate() {
        jac.fixed_view_mut::<3, 1>(0, j).copy_from(top);
        jac.fixed_view_mut::<3, 1>(3, j).copy_from(bottom);
    }
    jac
}

/// `J^T J` and `J^T r` of the Jacobian columns `jac` (held unknowns zeroed) and residual `r`.
#[inline(always)]
fn normal_equations(
    jac: &[(Vector3<f64>, Vector3<f64>); 5],
    r: &Vector6<f64>,
) -> (Matrix5<f64>, Vector5<f64>) {
    let mut normal = Matrix5::zeros();
    for i in 0..5 {
        let (ti, bi) = &jac[i];
        for j in i..5 {
            let (tj, bj) = &jac[j];
            let v = ti.dot(tj) + bi.dot(bj);
            normal[(i, j)] = v;
            normal[(j, i)] = v;
        }
    }
    (normal, gradient(jac, r))
}

/// `J^T r` of the Jacobian columns `jac` and residual `r`.
#[inline(always)]
fn gradient(jac: &[(Vector3<f64>, Vector3<f64>); 5], r: &Vector6<f64>) -> Vector5<f64> {
    let (r_top, r_bottom) = (Vector3::new(r[0], r[1], r[2]), Vector3::new(r[3], r[4], r[5]));
    Vector5::from_fn(|i, _| jac[i].0.dot(&r_top) + jac[i].1.dot(&r_bottom))
}

/// The `L D L^T` factorisation of a symmetric positive definite 5x5 matrix, for solving with it.
///
/// nalgebra's Cholesky decomposition and solve took a sixth of the solver's time on the paper's
/// example (perf), mostly waiting on square roots and divisions in sequence; this takes one
/// division per pivot and no square root. A step with geodesic acceleration solves twice with the
/// same matrix, and factors it once.
struct Ldl {
    /// The unit lower triangle below the diagonal.
    l: [[f64; 5]; 5],
    /// `1 / D`.
    inv_d: [f64; 5],
}

impl Ldl {
    /// The factors of `a`, or `None` if `a` is not positive definite to working precision.
    #[inline(always)]
    fn new(a: &Matrix5<f64>) -> Option<Self> {
        let mut l = [[0.0; 5]; 5];
        let mut d = [0.0; 5];
        let mut inv_d = [0.0; 5];
        for j in 0..5 {
            let mut dj = a[(j, j)];
            for k in 0..j {
                dj -= l[j][k] * l[j][k] * d[k];
            }
            if !(dj > 0.0 && dj.is_finite()) {
                return None;
            }
            d[j] = dj;
            inv_d[j] = 1.0 / dj;
            for i in j + 1..5 {
                let mut v = a[(i, j)];
                for k in 0..j {
                    v -= l[i][k] * l[j][k] * d[k];
                }
                l[i][j] = v * inv_d[j];
            }
        }
        Some(Self { l, inv_d })
    }

    /// `x` with `a x = b`.
    #[inline(always)]
    fn solve(&self, b: &Vector5<f64>) -> Vector5<f64> {
        let Self { l, inv_d } = self;
        // L y = b, then L^T x = D^-1 y.
        let mut y = [0.0; 5];
        for i in 0..5 {
            let mut v = b[i];
            for k in 0..i {
                v -= l[i][k] * y[k];
            }
            y[i] = v;
        }
        let mut x = Vector5::zeros();
        for i in (0..5).rev() {
            let mut v = y[i] * inv_d[i];
            for k in i + 1..5 {
                v -= l[k][i] * x[k];
            }
            x[i] = v;
        }
        x
    }
}

/// The normal matrix `normal` damped by `lambda` (Levenberg-Marquardt's scaling by its own
/// diagonal, plus a floor for the unknowns with a zero column).
#[inline(always)]
fn damped(normal: &Matrix5<f64>, lambda: f64) -> Matrix5<f64> {
    let mut damped = *normal;
    for i in 0..5 {
        damped[(i, i)] += lambda * (normal[(i, i)] + 1e-9);
    }
    damped
}

/// Solves `a x = b` for a symmetric positive definite 5x5 `a` ([`Ldl`]), or `None` if `a` is not
/// positive definite to working precision.
#[cfg(test)]
fn solve_spd(a: &Matrix5<f64>, b: &Vector5<f64>) -> Option<Vector5<f64>> {
    Some(Ldl::new(a)?.solve(b))
}

/// A converged solution of the closure equations.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Root {
    pub p: Params,
    /// Largest residual component at `p` (units of `r_v`).
    pub residual: f64,
    pub iterations: usize,
}

impl Root {
    /// The root at `p` with residual `res`, reached in `iterations`.
    #[inline(always)]
    fn at(p: Params, res: &Vector6<f64>, iterations: usize) -> Self {
        Self { p, residual: res.fixed_rows::<3>(0).amax(), iterations }
    }
}

/// Polishes `p` with Levenberg-Marquardt; `None` if it does not converge within [`MAX_ITERATIONS`],
/// if it stalls ([`STALL_WINDOW`]), or as soon as `abandon` holds for `p` itself (before anything
/// is evaluated), for an accepted iterate that has not converged, or for the point a step aims at
/// (before the step's trials are evaluated, and before its acceleration): used to stop a seed that
/// starts in, has entered, or is about to enter the basin of a root already found. The unknowns where `free` is false are held at their seed values
/// (used to keep both arcs in one chosen plane).
///
/// The damping matters at the seeds' degenerate points: at `a = 0` (or a full loop) the plane
/// angle `b` has no effect and the Jacobian loses rank; damping leaves `b` where it is instead of
/// dividing by zero.
///
/// With `accelerate`, each step after the first gets a second-order correction along it
/// ([`accelerated`]); near a collinear configuration the roots lie in long, curved valleys where
/// plain steps only creep.
///
/// Where the processor has AVX2 (checked at run time) the iteration runs in a build of this code
/// for it: the evaluations' four sines and cosines are one AVX2 pass
/// ([`super::trig::sincos4_avx2`]), and the compiler vectorises what else it can for AVX2. It
/// does the same IEEE operations in the same order (no fused multiply-add), so the roots are the
/// same bits either way; a test compares the two.
pub(crate) fn polish_unless(
    frame: &Frame,
    p: Params,
    free: [bool; 5],
    accelerate: bool,
    abandon: impl FnMut(&Params) -> bool,
) -> Option<Root> {
    #[cfg(target_arch = "x86_64")]
    let root = match Avx2::detect() {
        // SAFETY: an `Avx2` exists only where the processor has AVX2.
        Some(avx2) => unsafe { polish_avx2(avx2, frame, p, free, accelerate, abandon) },
        None => polish(Portable, frame, p, free, accelerate, abandon),
    };
    #[cfg(not(target_arch = "x86_64"))]
    let root = polish(Portable, frame, p, free, accelerate, abandon);
    // Near-collinear problems are the ones that use the acceleration.
    root.map(|root| {
        if accelerate || near_loop(root.p[0]) || near_loop(root.p[2]) {
            pinned(frame, root, free)
        } else {
            root
        }
    })
}

/// [`polish`] compiled for AVX2, with the sines and cosines of [`super::trig::sincos4_avx2`].
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn polish_avx2(
    avx2: Avx2,
    frame: &Frame,
    p: Params,
    free: [bool; 5],
    accelerate: bool,
    abandon: impl FnMut(&Params) -> bool,
) -> Option<Root> {
    polish(avx2, frame, p, free, accelerate, abandon)
}

/// The iteration of [`polish_unless`], inlined into each of its builds, with the sines and cosines
/// of `trig`.
#[inline(always)]
fn polish(
    trig: impl Sincos4,
    frame: &Frame,
    mut p: Params,
    free: [bool; 5],
    accelerate: bool,
    mut abandon: impl FnMut(&Params) -> bool,
) -> Option<Root> {
    let jacobian = |e: &Evaluation| e.jacobian_of(frame, free);
    // A seed that starts in a found root's basin is not polished at all.
    if abandon(&p) {
        return None;
    }
    let first = Evaluation::new(frame, &p, trig);
    let mut res = first.residual;
    if frame.converged(&res) {
        return Some(Root::at(p, &res, 0));
    }
    let mut jac = jacobian(&first);
    let mut cost = res.norm_squared();
    let mut lambda = 1e-6;
    // The cost at the start of the last STALL_WINDOW iterations, oldest at `iteration % window`.
    let mut earlier = [f64::INFINITY; STALL_WINDOW];
    for iteration in 0..MAX_ITERATIONS {
        let slot = iteration % STALL_WINDOW;
        if iteration >= 2 * STALL_WINDOW && cost > STALL_FACTOR * earlier[slot] {
            return None;
        }
        earlier[slot] = cost;
        let (normal, gradient) = normal_equations(&jac, &res);
        let mut improved = false;
        'damping: for _ in 0..12 {
            let Some(factors) = Ldl::new(&damped(&normal, lambda)) else {
                lambda *= 10.0;
                continue;
            };
            let step = factors.solve(&(-gradient));
            // A step into a found root's basin: the seed is heading for that root.
            if abandon(&(p + step)) {
                return None;
            }
            // The first step from a seed descends into a valley rather than along one (see
            // `accelerated`).
            let bend = if accelerate && iteration > 0 {
                accelerated(trig, frame, &p, &res, &jac, &factors, &step)
            } else {
                Vector5::zeros()
            };
            // Along the step's path `t step + t^2 bend`, shortened before the damping is raised.
            for (shortened, t) in STEP_FRACTIONS.into_iter().enumerate() {
                let trial = p + step * t + bend * (t * t);
                // The Jacobian is only needed where a trial is accepted and has not converged.
                let evaluation = Evaluation::new(frame, &trial, trig);
                let trial_cost = evaluation.residual.norm_squared();
                if trial_cost.is_finite() && trial_cost < cost {
                    p = trial;
                    res = evaluation.residual;
                    if frame.converged(&res) {
                        return Some(Root::at(p, &res, iteration + 1));
                    }
                    if abandon(&p) {
                        return None;
                    }
                    jac = jacobian(&evaluation);
                    cost = trial_cost;
                    if shortened == 0 {
                        lambda = (lambda * 0.2).max(MIN_DAMPING);
                    }
                    improved = true;
                    break 'damping;
                }
            }
            lambda *= 8.0;
        }
        if !improved {
            break;
        }
    }
    frame.converged(&res).then(|| Root::at(p, &res, MAX_ITERATIONS))
}

/// How close (radians) to a full turn an arc's turn must be for a converged root to be
/// [`pinned`]. (A vanishing arc's plane is as free, but its length, its radius times its turn,
/// hardly depends on it.)
const NEAR_LOOP: f64 = 1e-3;

/// Whether an arc of turn `a` is within [`NEAR_LOOP`] of a full loop (the turn modulo `2 pi`
/// just under `2 pi`), without `rem_euclid`, whose `fmod` costs more than the rest of the test.
#[inline(always)]
fn near_loop(a: f64) -> bool {
    let turns = a * (1.0 / std::f64::consts::TAU);
    turns - turns.floor() > 1.0 - NEAR_LOOP / std::f64::consts::TAU
}

/// `root` after one more Gauss-Newton step, if that step lowers the residual (the unknowns that
/// are not `free` held). [`polish_unless`] takes it where an arc is a near-full loop
/// ([`near_loop`]) or the problem is near-collinear.
///
/// There the closure residual hardly constrains a plane angle, and the tolerance alone leaves the
/// length free within about 1e-6 m (to 1e-5 m near-collinear). Turning a near-full loop's plane
/// moves its end only by the gap left in the loop: where a loop lacks `3e-7` radians of a full
/// turn, a residual within the tolerance leaves the plane free within about `1e-6` radians, and
/// the loop's length, through the radius of its plane, within about `1e-6` m. Two searches then
/// converged to the same root with lengths `1.3e-6` m apart (`seeding_stress straight`, case
/// 109). Near-collinear problems have a plane through the line that is nearly free the same way
/// (`seeding_stress nearcoll` case 1075 against the search at twice the dense density: `1.1e-5` m).
/// A step more from a converged root takes the residual to rounding level and pins those angles.
/// Over 3 000 cases of every family it removes 48 of the 61 roots that were longer than the
/// dense search's (1.0e-6 to 3.4e-4 m, `straight` and `nearcoll`); the other 13 are roots the
/// default search misses. Over 500 cases of every family, at the dense density and at twice it,
/// no root is longer any more. Elsewhere the root is well conditioned and the step is not taken:
/// it would cost an iteration more for every root. The step counts among the root's iterations.
///
/// It is taken after either build of the iteration, in portable code, so it gives the same bits
/// on every processor.
fn pinned(frame: &Frame, root: Root, free: [bool; 5]) -> Root {
    let e = Evaluation::new(frame, &root.p, Portable);
    let (normal, gradient) = normal_equations(&e.jacobian_of(frame, free), &e.residual);
    let Some(factors) = Ldl::new(&damped(&normal, MIN_DAMPING)) else { return root };
    let p = root.p + factors.solve(&(-gradient));
    let res = Evaluation::new(frame, &p, Portable).residual;
    if res.norm_squared() < e.residual.norm_squared() { Root::at(p, &res, root.iterations + 1) } else { root }
}

/// The fractions `t` of a step at which [`polish_unless`] tries it, in order, before it raises the
/// damping: the step's path is `t step + t^2 bend` (`bend`: the acceleration's term of
/// [`accelerated`], or none), so a shortened accelerated step stays on the curve it was bent along.
///
/// A step the cost rejects used to be solved again with eight times the damping, which takes a new
/// factorisation and, near-collinear, a new evaluation for the acceleration. A shorter step along
/// the same path costs one evaluation. Seeds from the coarse grid overshoot in their first
/// iterations: over 300 `nearcoll` cases, 36 % of the trials were rejected (1.2 a seed in the
/// first iteration alone). Measured with callgrind (`family_plans FAMILY 50`, instructions per
/// plan): `nearcoll` -14 %, `uturn` -2 %, `random` and `figure4` within 0.3 %. A shortened step
/// that is accepted leaves the damping as it was; a full one lowers it as before.
const STEP_FRACTIONS: [f64; 3] = [1.0, 0.5, 0.25];

/// The least damping of the iteration (the factor of the normal matrix's diagonal).
const MIN_DAMPING: f64 = 1e-12;

/// Fraction of a step at which [`accelerated`] measures the residual's second derivative along
/// it.
const GEODESIC_PROBE: f64 = 0.1;

/// The geodesic acceleration's term of `step` (Transtrum and Sethna, "Improvements to the
/// Levenberg-Marquardt algorithm for nonlinear least-squares minimization", 2012): the residual's
/// second derivative along the step, `r_vv`, measured by finite differences from one more
/// evaluation, gives the correction `a = -(damped)^-1 J^T r_vv` (`damped`: the factors the step
/// was solved with); the step becomes `step + a / 2` (returned: `a / 2`), which follows a curved
/// valley instead of leaving it along its tangent. The caller still accepts the step only if it
/// lowers the cost.
///
/// Measured on 500 near-collinear configurations (`DENSE_SCALE=2 seeding_stress nearcoll 500`),
/// the default grid's seeds without it lost 3 types and found 6 roots longer than the dense
/// search (one by 99 m), because seeds in a valley ran out of iterations; with it, none (and in
/// 3 000 cases none lost, 4 roots 1.1e-6 to 1.1e-5 m longer). Elsewhere it costs an evaluation
/// per step for little gain, so only near-collinear problems use it.
///
/// A seed's first step is not corrected: it comes from a grid cell up to half a cell off the
/// valley floor and descends across the valley, where the correction measures the curvature
/// across it and the step is mostly shortened or rejected anyway. Over 300 `nearcoll` cases,
/// correcting every step but the first takes the evaluations from 493 to 441 a plan and the
/// instructions by 4 % (`family_plans nearcoll 50`); `seeding_stress` finds the same as with
/// every step corrected (`nearcoll` and `nearcoll5`, 3 000 cases each, at the dense density and
/// at twice it: no type lost, no root longer).
#[inline(always)]
fn accelerated(
    trig: impl Sincos4,
    frame: &Frame,
    p: &Params,
    res: &Vector6<f64>,
    jac: &[(Vector3<f64>, Vector3<f64>); 5],
    damped: &Ldl,
    step: &Vector5<f64>,
) -> Vector5<f64> {
    let h = GEODESIC_PROBE;
    let probe = Evaluation::new(frame, &(p + step * h), trig).residual;
    let mut along = Vector6::zeros();
    for ((top, bottom), s) in jac.iter().zip(step.iter()) {
        along += Vector6::new(top.x, top.y, top.z, bottom.x, bottom.y, bottom.z) * *s;
    }
    let second = ((probe - res) / h - along) * (2.0 / h);
    damped.solve(&(-gradient(jac, &second))) * 0.5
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
            let jac = jacobian(&f, &p);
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
    fn the_spd_solver_agrees_with_cholesky_and_refuses_indefinite_matrices() {
        let f = frame();
        for p in [Params::new(0.7, 0.4, 1.1, -2.0, 3.0), Params::new(3.1, 2.0, 4.5, 0.3, 1.5)] {
            let jac = jacobian(&f, &p);
            let b = Vector5::new(1.0, -2.0, 0.5, 3.0, -0.25);
            for lambda in [1e-12, 1e-6, 1e-2, 1.0] {
                let mut a = jac.transpose() * jac;
                for i in 0..5 {
                    a[(i, i)] += lambda * (a[(i, i)] + 1e-9);
                }
                let ours = solve_spd(&a, &b).expect("positive definite");
                let reference = a.cholesky().expect("positive definite").solve(&b);
                let residual = (a * ours - b).amax() / b.amax();
                assert!(residual < 1e-6, "lambda {lambda}: |a x - b| / |b| = {residual:e}");
                let scale = reference.amax();
                assert!(
                    (ours - reference).amax() <= 1e-6 * scale,
                    "lambda {lambda}: {ours:?} against Cholesky {reference:?}"
                );
            }
        }
        let mut indefinite = Matrix5::identity();
        indefinite[(3, 3)] = -1.0;
        assert!(solve_spd(&indefinite, &Vector5::repeat(1.0)).is_none());
        let mut singular = Matrix5::identity();
        singular[(2, 2)] = 0.0;
        assert!(solve_spd(&singular, &Vector5::repeat(1.0)).is_none());
        assert!(solve_spd(&(Matrix5::identity() * f64::NAN), &Vector5::repeat(1.0)).is_none());
    }

    /// The AVX2 build of the iteration converges to the same roots as the portable one, bit for
    /// bit, in the same number of iterations, and fails where it fails, from seeds all over the
    /// parameter space, with and without acceleration, and with the planes held.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_avx2_iteration_is_the_portable_iteration() {
        let Some(avx2) = Avx2::detect() else { return };
        let mut next = crate::solver::uniform(0x853c_49e6_748f_ea9b);
        let (mut roots, mut failures) = (0, 0);
        for case in 0..400 {
            let v = Vehicle::from_performance(12.0 + 10.0 * next(), 1.1 + 2.0 * next(), 9.81).unwrap();
            let mut unit = || Vector3::new(next() - 0.5, next() - 0.5, next() - 0.5).normalize();
            let (v1, v2, d) = (unit(), unit(), unit());
            let goal = d * v.vertical_radius() * (4.1 + 20.0 * next());
            let s = Pose::new(Vector3::zeros(), v1).unwrap();
            let f = Frame::new(&Problem::new(s, Pose::new(goal, v2).unwrap(), v).unwrap());
            let seed = Params::new(6.0 * next(), 6.0 * next(), 6.0 * next(), 6.0 * next(), 10.0 * next());
            let free = if case % 5 == 4 { [true, false, true, false, true] } else { [true; 5] };
            let accelerate = case % 2 == 1;
            let portable = polish(Portable, &f, seed, free, accelerate, |_| false);
            // SAFETY: an `Avx2` exists only where the processor has AVX2.
            let vector = unsafe { polish_avx2(avx2, &f, seed, free, accelerate, |_| false) };
            let bits = |r: &Option<Root>| {
                r.map(|r| {
                    (r.p.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), r.residual.to_bits(), r.iterations)
                })
            };
            assert_eq!(bits(&portable), bits(&vector), "case {case}, seed {seed:?}: portable, then AVX2");
            if portable.is_some() {
                roots += 1;
            } else {
                failures += 1;
            }
        }
        assert!(roots > 50 && failures > 20, "{roots} roots and {failures} failures: too few of either");
    }

    #[test]
    fn scaled_radius_law_is_the_vehicle_law_over_r_v() {
        let v = Vehicle::from_performance(15.0, 1.2002, 9.81).unwrap();
        let sv = v.law().scaled(v.vertical_radius());
        for s in [0.0, 0.25, 0.5, 1.0] {
            let expected = v.radius_from_sin(s) / v.vertical_radius();
            assert!((sv.radius(s) - expected).abs() < 1e-14, "s = {s}");
            // The slope against central differences of the law itself.
            let h = 1e-6;
            let numeric = (sv.radius(s + h) - sv.radius(s - h)) / (2.0 * h);
            assert!((sv.radius_and_slope(s).1 - numeric).abs() < 1e-8, "slope at s = {s}");
            assert_eq!(sv.radius_and_slope(s).0, sv.radius(s), "one law, one value at s = {s}");
        }
    }
}
