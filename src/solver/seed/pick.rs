//! Stage 5: seeds from the local minima. For each type, the best minima of the merit (at most a
//! cap of them, best first, ties to the earlier cell) become closure parameters of the forward
//! problem, mapped back from the reversed charts where the search ran on the reversed problem; and
//! the straight-line seeds, where the cone is narrower than a grid cell or the problem is
//! near-collinear.

use std::f64::consts::{PI, TAU};

use super::super::geometry::{Frame, Params};
use super::arcs::{chords, final_arc_params, initial_arc_params, seed_angle_of, short_arc_from_tangent};
use super::cone::Cone;
use super::options::SeedOptions;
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
                let beta = tables.azimuths[k];
                let (n1, r1) = (self.normal(k), columns.radius[k]);
                let x = v1 * row.ct + n1 * row.st;
                let (d1, d2) = chords(frame, &x, row.st, row.ct, &n1, r1);
                let (s1, s2) = TYPE_SIGN_VALUES[t];
                let l = (frame.d - d1 * s1 - d2 * s2).dot(&x);
                // In this chart the initial arc is known exactly; the final one follows from x.
                let (a1, b1) = if *short1 { (row.theta, beta) } else { (TAU - row.theta, beta + PI) };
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
