//! Seeding: a coarse global search for every root of every CSC type.
//!
//! One Newton run from the straight-line guess misses roots near the U-turn singularity and all
//! but one root of types with several. Instead the tangent direction `x` is sampled on the sphere
//! in spherical coordinates about `v1` (polar angle `t` = the initial arc's turn, azimuth `b` = its
//! plane), where the initial arc is evaluated in arc-angle form, so the U-turn `x = -v1` is a whole
//! row of distinct samples rather than one singular point. The final arc's U-turn `x = -v2` is
//! covered the same way by searching a polar cap of the reversed problem (goal to start), whose
//! initial arc is the forward final arc.
//!
//! For each sample and each type the merit is `1 - cos(angle(x, W))` with
//! `W = D - s1 d1(x) - s2 d2(x)` (the closure equation solved for the straight segment); a root has
//! merit zero and `L = W . x > 0`. Local minima of the merit become seeds for [`super::closure`].
//!
//! Only directions inside the cone that can hold a root are sampled: the chords of the arcs are at
//! most `2 r_v` each, so `W` lies within `4 r_v` of `D` and `angle(x, D) <= asin(4 r_v / |D|)`.

use std::f64::consts::{PI, TAU};

use nalgebra::Vector3;

use super::closure::{ArcBasis, Frame, Params, sin_inclination};

/// Polar rows over `[0, pi]` (row 0 is the pole `x = v1`).
pub const POLAR_ROWS: usize = 24;
/// Azimuth columns over `[0, 2 pi)`.
pub const AZIMUTH_COLUMNS: usize = 32;
/// Rows of the reversed problem's polar cap around its U-turn.
pub const CAP_ROWS: usize = 4;
/// Local minima with a merit above this (angle between `x` and `W` of about 60 degrees) are not seeds.
pub const MAX_SEED_MERIT: f64 = 0.5;
/// At most this many seeds per type and chart, best merit first.
pub const MAX_SEEDS_PER_TYPE: usize = 6;

/// A seed for the closure iteration, in the forward problem's parameters.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Seed {
    pub p: Params,
    pub merit: f64,
}

/// `(initial short, final short)` for the four types CSC1..CSC4.
pub(crate) const TYPE_SIGNS: [(bool, bool); 4] = [(true, true), (true, false), (false, true), (false, false)];

/// The displacement of a *short* arc turning from `v` to `x`, its turn angle `t` and its in-plane
/// normal (towards the centre), found from `x` alone. A long arc has displacement `-chord`, angle
/// `2 pi - t` and normal `-n`.
///
/// At `x = v` the plane is free and the least inclined one (`basis.e1`) is used; at `x = -v` it is
/// undefined and `basis.e1` is used too (the arc-angle charts cover that neighbourhood properly).
#[inline]
fn short_arc_from_tangent(
    basis: &ArcBasis,
    frame: &Frame,
    x: &Vector3<f64>,
) -> (Vector3<f64>, f64, Vector3<f64>) {
    let c = basis.v.dot(x).clamp(-1.0, 1.0);
    let rej = x - basis.v * c;
    let s = rej.norm();
    let n = if s > 1e-12 { rej / s } else { basis.e1 };
    let r = frame.vehicle.radius(sin_inclination(&basis.v.cross(&n)));
    ((basis.v * s + n * (1.0 - c)) * r, s.atan2(c), n)
}

/// Parameters `(a, b)` of an initial-type arc (`short` or long) ending with tangent `x`.
fn initial_arc_params(basis: &ArcBasis, frame: &Frame, x: &Vector3<f64>, short: bool) -> (f64, f64) {
    let (_, t, n) = short_arc_from_tangent(basis, frame, x);
    if short { (t, basis.angle_of(&n)) } else { (TAU - t, basis.angle_of(&(-n))) }
}

/// Parameters `(a, b)` of a final arc starting with tangent `x`.
///
/// The short final arc's chord `Xf - P2 = r2 tan(t2/2)(x + v2)` has the same form as the initial
/// arc's, but its centre lies on the other side: `n2 = -n`.
fn final_arc_params(basis: &ArcBasis, frame: &Frame, x: &Vector3<f64>, short: bool) -> (f64, f64) {
    let (_, t, n) = short_arc_from_tangent(basis, frame, x);
    if short { (t, basis.angle_of(&(-n))) } else { (TAU - t, basis.angle_of(&n)) }
}

/// Which part of the sphere a search covers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Chart {
    /// The whole sphere about `v1` of the forward problem.
    Forward,
    /// The cap of the reversed problem's polar rows nearest its U-turn, mapped back to forward
    /// parameters (`reversed` is the reversed problem's frame).
    ReversedCap,
}

/// Seeds of all four types from one chart of `frame`; `forward` is the problem the seeds are for
/// (the same as `frame` for [`Chart::Forward`]).
pub(crate) fn seeds(frame: &Frame, forward: &Frame, chart: Chart, out: &mut [Vec<Seed>; 4]) {
    let rows = POLAR_ROWS + 1;
    let first_row = match chart {
        Chart::Forward => 0,
        Chart::ReversedCap => POLAR_ROWS - CAP_ROWS,
    };
    let dist = frame.d.norm();
    let dhat = frame.d / dist;
    // A root's x is within asin(4 r_v / |D|) of D; widen by one grid diagonal so the cells that
    // straddle the cone's edge are still sampled.
    let half_angle = (4.0 / dist).min(1.0).asin();
    let spacing = (PI / POLAR_ROWS as f64).hypot(TAU / AZIMUTH_COLUMNS as f64);
    let cos_limit = (half_angle + spacing).min(PI).cos();

    let mut merit = [[[f64::INFINITY; AZIMUTH_COLUMNS]; POLAR_ROWS + 1]; 4];
    let mut length = [[[0.0f64; AZIMUTH_COLUMNS]; POLAR_ROWS + 1]; 4];
    let columns: [(Vector3<f64>, f64); AZIMUTH_COLUMNS] = std::array::from_fn(|k| {
        let (n, u) = frame.b1.normals(TAU * k as f64 / AZIMUTH_COLUMNS as f64);
        (n, frame.vehicle.radius(sin_inclination(&u)))
    });
    let v1 = frame.b1.v;
    for j in first_row..rows {
        let (st, ct) = (PI * j as f64 / POLAR_ROWS as f64).sin_cos();
        // The pole x = v1 is one point whatever the azimuth.
        let width = if j == 0 { 1 } else { AZIMUTH_COLUMNS };
        for (k, (n1, r1)) in columns.iter().enumerate().take(width) {
            let x = v1 * ct + n1 * st;
            if x.dot(&dhat) < cos_limit {
                continue;
            }
            let d1 = (v1 * st + n1 * (1.0 - ct)) * *r1;
            // The short final arc's chord Xf - P2 = r2 tan(t2/2)(x + v2) has the initial arc's form.
            let (d2, _, _) = short_arc_from_tangent(&frame.b2, frame, &x);
            for (t, (short1, short2)) in TYPE_SIGNS.iter().enumerate() {
                let w = frame.d - if *short1 { d1 } else { -d1 } - if *short2 { d2 } else { -d2 };
                let wn = w.norm();
                merit[t][j][k] = 1.0 - w.dot(&x) / wn;
                length[t][j][k] = w.dot(&x);
            }
        }
    }

    for (t, (short1, short2)) in TYPE_SIGNS.iter().enumerate() {
        let mut found: Vec<(f64, usize, usize)> = Vec::new();
        for j in first_row..rows {
            let width = if j == 0 { 1 } else { AZIMUTH_COLUMNS };
            for k in 0..width {
                let m = merit[t][j][k];
                if !(m <= MAX_SEED_MERIT) || length[t][j][k] <= 0.0 {
                    continue;
                }
                if is_local_minimum(&merit[t], j, k, first_row) {
                    found.push((m, j, k));
                }
            }
        }
        found.sort_by(|a, b| a.0.total_cmp(&b.0));
        for &(m, j, k) in found.iter().take(MAX_SEEDS_PER_TYPE) {
            let theta = PI * j as f64 / POLAR_ROWS as f64;
            let beta = TAU * k as f64 / AZIMUTH_COLUMNS as f64;
            let (st, ct) = theta.sin_cos();
            let x = v1 * ct + columns[k].0 * st;
            let l = length[t][j][k];
            // In this chart the initial arc is known exactly; the final one follows from x.
            let (a1, b1) = if *short1 { (theta, beta) } else { (TAU - theta, beta + PI) };
            let p = match chart {
                Chart::Forward => {
                    let (a2, b2) = final_arc_params(&frame.b2, frame, &x, *short2);
                    Params::new(a1, b1, a2, b2, l)
                }
                Chart::ReversedCap => {
                    // The reversed initial arc is the forward final arc, and x is reversed.
                    let (n_rev, _) = frame.b1.normals(b1);
                    let fx = -x;
                    let (a1f, b1f) = initial_arc_params(&forward.b1, forward, &fx, *short2);
                    Params::new(a1f, b1f, a1, forward.b2.angle_of(&n_rev), l)
                }
            };
            // In the reversed chart the type's roles swap: the reversed initial arc is forward final.
            let target = match chart {
                Chart::Forward => t,
                Chart::ReversedCap => type_index(*short2, *short1),
            };
            out[target].push(Seed { p, merit: m });
        }
    }
}

fn type_index(short1: bool, short2: bool) -> usize {
    TYPE_SIGNS.iter().position(|s| *s == (short1, short2)).expect("four types")
}

/// Whether cell `(j, k)` is no worse than every sampled neighbour (azimuth wraps around; the pole
/// row 0 is a single point adjacent to every cell of row 1).
fn is_local_minimum(
    grid: &[[f64; AZIMUTH_COLUMNS]; POLAR_ROWS + 1],
    j: usize,
    k: usize,
    first_row: usize,
) -> bool {
    let m = grid[j][k];
    let value = |jj: usize, kk: usize| if jj == 0 { grid[0][0] } else { grid[jj][kk % AZIMUTH_COLUMNS] };
    if j == 0 {
        return (0..AZIMUTH_COLUMNS).all(|kk| grid[1][kk] >= m);
    }
    for dj in [-1i64, 0, 1] {
        let jj = j as i64 + dj;
        if jj < first_row as i64 || jj > POLAR_ROWS as i64 {
            continue;
        }
        for dk in [AZIMUTH_COLUMNS - 1, 0, 1] {
            if dj == 0 && dk == 0 {
                continue;
            }
            let other = value(jj as usize, k + dk);
            // Ties go to the earlier cell so a flat plateau yields one seed, not many.
            if other < m || (other == m && (jj as usize, (k + dk) % AZIMUTH_COLUMNS) < (j, k)) {
                return false;
            }
        }
    }
    true
}
