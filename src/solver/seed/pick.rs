//! Stage 5: seeds from the local minima. For each type, the best minima of the merit (at most a
//! cap of them, best first, ties to the earlier cell), each moved to the minimum of the quadratic
//! through its cell and the eight around it, become closure parameters of the forward problem,
//! mapped back from the reversed charts where the search ran on the reversed problem; and
//! the straight-line seeds, where the cone is narrower than a grid cell or the problem is
//! near-collinear.

use std::f64::consts::{PI, TAU};

use super::super::geometry::{Frame, Params};
use super::arcs::{chords, final_arc_params, initial_arc_params, seed_angle_of, short_arc_from_tangent};
use super::cone::Cone;
use super::options::SeedOptions;
use super::tables::column;
use super::{Chart, Scratch, Seed, TYPE_SIGN_VALUES, TYPE_SIGNS, type_index};

impl Cone<'_> {
    /// Stage 5: for each type, the local minima with merit at most `opts.max_merit`, best first,
    /// at most `cap` ([`SeedOptions::seeds_per_type`]), as closure parameters of the `forward`
    /// problem into `out`.
    #[inline]
    pub(super) fn pick_seeds(
        &self,
        forward: &Frame,
        chart: Chart,
        opts: &SeedOptions,
        cap: usize,
        scratch: &mut Scratch,
        out: &mut [Vec<Seed>; 4],
    ) {
        let Self { frame, tables, grid, .. } = self;
        let rows = &tables.rows;
        let v1 = frame.b1.v;
        let Scratch { merit, minima, found, columns, .. } = scratch;
        for (t, (short1, short2)) in TYPE_SIGNS.iter().enumerate() {
            // Near x = v2 a short final arc is a vanishing arc whose plane does not matter; the
            // forward chart seeds it. Only near-full loops (long, here the reversed initial arc)
            // need this cap.
            if chart == Chart::ReversedLoopCap && *short1 {
                continue;
            }
            found.clear();
            for &(j, k, index, bits) in minima.iter() {
                let m = merit[index][t];
                if bits & 1 << t != 0 && m.is_finite() && f64::from(m) <= opts.max_merit {
                    found.push((m, j, k));
                    // At the pole x = v1 the initial arc has angle 0 and its plane angle has no
                    // effect, so Newton from there cannot turn the plane towards a root just off the
                    // pole. Seed the best cell of the first row too: it carries the plane of
                    // steepest descent.
                    if j == 0 && grid.rows.len() > 1 {
                        let best = (0..grid.rows[1].width)
                            .map(|kk| (merit[grid.index(1, kk)][t], kk))
                            .min_by(|a, b| a.0.total_cmp(&b.0));
                        if let Some((m1, kk)) = best.filter(|(m1, _)| m1.is_finite()) {
                            found.push((m1.max(m), 1, kk));
                        }
                    }
                }
            }
            // Ties in merit go to the earlier cell, whatever order the cells were visited in.
            found.sort_by(|a, b| a.0.total_cmp(&b.0).then((a.1, a.2).cmp(&(b.1, b.2))));
            for &(_, j, k) in found.iter().take(cap) {
                let row = rows[j];
                let (theta, beta, st, ct, n1, r1) = match self.refined(merit, t, j, k) {
                    Some((du, dw)) => {
                        let (st, ct) = turned(row.st, row.ct, du);
                        let (sb, cb) = turned(tables.sin_b[k], tables.cos_b[k], dw);
                        let n1 = self.normal_at(sb, cb);
                        (row.theta + du, tables.azimuths[k] + dw, st, ct, n1, self.radius_at(sb, cb))
                    }
                    None => {
                        (row.theta, tables.azimuths[k], row.st, row.ct, self.normal(k), columns.radius[k])
                    }
                };
                let x = v1 * ct + n1 * st;
                let (d1, d2) = chords(frame, &x, st, ct, &n1, r1);
                let (s1, s2) = TYPE_SIGN_VALUES[t];
                let l = (frame.d - d1 * s1 - d2 * s2).dot(&x);
                // In this chart the initial arc is known exactly; the final one follows from x.
                let (a1, b1) = if *short1 { (theta, beta) } else { (TAU - theta, beta + PI) };
                let (target, p) = match chart {
                    Chart::Forward => {
                        let (a2, b2) = final_arc_params(&frame.b2, frame, &x, *short2);
                        (t, Params::new(a1, b1, a2, b2, l))
                    }
                    Chart::ReversedCap | Chart::ReversedLoopCap => {
                        // The reversed initial arc is the forward final arc (same angle and centre),
                        // the reversed final arc the forward initial one, and x is reversed.
                        let (n_rev, _) = frame.b1.normals(b1);
                        let (a1f, b1f) = initial_arc_params(&forward.b1, forward, &(-x), *short2);
                        let b2f = seed_angle_of(&forward.b2, &n_rev);
                        (type_index(*short2, *short1), Params::new(a1f, b1f, a1, b2f, l))
                    }
                };
                out[target].push(Seed { p });
            }
        }
    }

    /// Where within one cell of the local minimum `(j, k)` of type `t` the merit is least, as the
    /// steps `(du, dw)` from the cell's polar angle and azimuth: the minimum of the quadratic
    /// through the merits of the cell and its eight neighbours ([`quadratic_minimum`]). `None`
    /// where a neighbour was not sampled (or `W` is behind it), where the cell is in the pole's
    /// row, the row after it or the last row searched, or where the quadratic has no minimum
    /// within the cell's neighbours.
    ///
    /// A root's merit is `sin^2` of an angle that grows linearly with the distance from it, so
    /// near the root the merit is a quadratic form: the grid's cell is up to half a cell (three
    /// degrees) off the root, the quadratic's minimum a fraction of that, and the polish takes
    /// fewer iterations (BENCHMARKS.md, the log at this change).
    fn refined(&self, merit: &[[f32; 4]], t: usize, j: usize, k: usize) -> Option<(f64, f64)> {
        let Self { grid, tables, .. } = self;
        if j < 2 || j + 1 >= grid.rows.len() {
            return None;
        }
        let cols = grid.rows[j].width;
        let beside = [column(k + cols - 1, cols), k, column(k + 1, cols)];
        let mut values = [[0.0; 3]; 3];
        for (row, jj) in values.iter_mut().zip([j - 1, j, j + 1]) {
            for (value, kk) in row.iter_mut().zip(beside) {
                *value = f64::from(merit[grid.index(jj, kk)][t]);
            }
        }
        let rows = &tables.rows;
        let spacing = [rows[j].theta - rows[j - 1].theta, rows[j + 1].theta - rows[j].theta];
        quadratic_minimum(&values, spacing, TAU / cols as f64)
    }
}

/// The minimum `(du, dw)` of the quadratic in `(u, w)` through `values[i][l]`, the function at
/// `u = (-below, 0, above)[i]` and `w = (-h, 0, h)[l]`, where the quadratic is convex and its
/// minimum lies strictly inside that stencil; `None` otherwise (a value not finite included).
///
/// The gradient and the diagonal of the Hessian are the three-point differences along each axis
/// through the centre (unequal steps in `u`, as the grid's rows are in the U-turn cap), and the cross
/// term is the difference of the corners' differences: all exact for a quadratic.
fn quadratic_minimum(values: &[[f64; 3]; 3], [below, above]: [f64; 2], h: f64) -> Option<(f64, f64)> {
    let [[dl, dc, dr], [cl, c, cr], [ul, uc, ur]] = *values;
    if !values.as_flattened().iter().all(|v| v.is_finite()) {
        return None;
    }
    let (a, b) = (below, above);
    let span = a * b * (a + b);
    let gu = (a * a * uc - b * b * dc - (a * a - b * b) * c) / span;
    let huu = 2.0 * (a * uc + b * dc - (a + b) * c) / span;
    let gw = (cr - cl) / (2.0 * h);
    let hww = (cr - 2.0 * c + cl) / (h * h);
    let huw = ((ur - ul) - (dr - dl)) / (2.0 * h * (a + b));
    let det = huu * hww - huw * huw;
    if !(huu > 0.0 && det > 0.0) {
        return None;
    }
    let du = (huw * gw - hww * gu) / det;
    let dw = (huw * gu - huu * gw) / det;
    (du > -a && du < b && dw.abs() < h).then_some((du, dw))
}

/// `sin` and `cos` of `angle + d` from those of `angle`, by their series to `d^4`: a refined seed
/// moves by less than a cell, at most 0.14 radians, where this is within 5e-7 of libm's (the seed
/// only has to be near its root) and costs a tenth of a libm call.
#[inline(always)]
fn turned(s: f64, c: f64, d: f64) -> (f64, f64) {
    let d2 = d * d;
    let (cos_d, sin_d) = (1.0 - 0.5 * d2 + d2 * d2 / 24.0, d * (1.0 - d2 / 6.0));
    (s * cos_d + c * sin_d, c * cos_d - s * sin_d)
}

/// Seeds at the straight-line guess `x = D / |D|`, one per type, when the cone that can hold a
/// root is narrower than a grid cell (the goal is more than about 40 `r_v` away): there the grid's
/// nearest cells are several degrees off a root that lies within `asin(4 r_v / |D|)` of `D`,
/// while the map `x -> W(x)/|W(x)|` is a contraction and Newton from `D` converges.
///
/// Near-collinear configurations get them too: their roots beside the straight line (both arcs
/// within hundredths of a degree of zero or a full loop) sit between the pole and the first row.
pub(crate) fn straight_line_seeds(
    frame: &Frame,
    opts: &SeedOptions,
    near_collinear: bool,
    out: &mut [Vec<Seed>; 4],
) {
    let dist = frame.d.norm();
    let spacing = PI / opts.polar_rows.max(2) as f64;
    if !near_collinear && (4.0 / dist).min(1.0).asin() >= spacing {
        return;
    }
    let x = frame.d / dist;
    let d1 = short_arc_from_tangent(&frame.b1, frame, &x).0;
    let d2 = short_arc_from_tangent(&frame.b2, frame, &x).0;
    for (t, (short1, short2)) in TYPE_SIGNS.iter().enumerate() {
        let (s1, s2) = TYPE_SIGN_VALUES[t];
        let (a1, b1) = initial_arc_params(&frame.b1, frame, &x, *short1);
        let (a2, b2) = final_arc_params(&frame.b2, frame, &x, *short2);
        let l = (frame.d - d1 * s1 - d2 * s2).dot(&x);
        out[t].push(Seed { p: Params::new(a1, b1, a2, b2, l) });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A convex quadratic sampled on a stencil of unequal polar steps: its minimum, to rounding.
    #[test]
    fn the_quadratic_minimum_of_a_quadratic_is_its_minimum() {
        let (below, above, h) = (0.09, 0.05, 0.13);
        for (u0, w0, cross) in [(0.01, -0.02, 0.0), (-0.08, 0.12, 0.6), (0.049, 0.0, -0.9), (0.0, 0.0, 0.3)] {
            let f = |u: f64, w: f64| {
                let (du, dw) = (u - u0, w - w0);
                1e-3 + 2.0 * du * du + 2.0 * cross * du * dw + 1.5 * dw * dw
            };
            let values = [-below, 0.0, above].map(|u| [-h, 0.0, h].map(|w| f(u, w)));
            let (du, dw) = quadratic_minimum(&values, [below, above], h).expect("a minimum inside");
            assert!(
                (du - u0).abs() < 1e-12 && (dw - w0).abs() < 1e-12,
                "minimum at ({u0}, {w0}), cross term {cross}: found ({du}, {dw})"
            );
        }
    }

    /// No minimum where the quadratic is not convex, where its minimum is outside the stencil, or
    /// where a neighbour is infinite (not sampled, or `W` behind `x`).
    #[test]
    fn no_quadratic_minimum_outside_the_stencil_or_without_convexity() {
        let (below, above, h) = (0.1, 0.1, 0.1);
        let sample =
            |f: &dyn Fn(f64, f64) -> f64| [-below, 0.0, above].map(|u| [-h, 0.0, h].map(|w| f(u, w)));
        let saddle = sample(&|u, w| 1.0 + u * u - w * w);
        let outside = sample(&|u, w| (u - 0.15) * (u - 0.15) + w * w);
        let valley = sample(&|u, w| (u - w) * (u - w));
        let mut unsampled = sample(&|u, w| u * u + w * w);
        unsampled[2][0] = f64::INFINITY;
        for (name, values) in
            [("saddle", saddle), ("outside", outside), ("valley", valley), ("unsampled", unsampled)]
        {
            let found = quadratic_minimum(&values, [below, above], h);
            assert_eq!(found, None, "{name}: {values:?}");
        }
    }

    /// `turned` is the sine and cosine of the sum within 5e-7 for steps up to a cell.
    #[test]
    fn turned_is_the_sum_s_sine_and_cosine() {
        for i in 0..=400 {
            let (angle, d) = (f64::from(i) * 0.0157, -0.14 + f64::from(i % 29) * 0.01);
            let (s, c) = turned(angle.sin(), angle.cos(), d);
            let err = (s - (angle + d).sin()).abs().max((c - (angle + d).cos()).abs());
            assert!(err < 5e-7, "angle {angle}, step {d}: error {err:e}");
        }
    }
}
