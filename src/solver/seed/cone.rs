//! Stage 1, and the driver of stages 2 and 3: the rows of a chart that can reach the cone of
//! directions holding every root (`x` within `asin(4 r_v / |D|)` of `D`), and the pass over their
//! cells that bounds each ([`super::bounds`]) and computes the merits of those kept
//! ([`super::merit`]): in one AVX2 pass where the processor has it, in two portable ones elsewhere,
//! with the same cells and the same bits either way.

use std::f64::consts::{PI, TAU};

use nalgebra::Vector3;

use super::super::geometry::{Frame, sin_inclination};
#[cfg(target_arch = "x86_64")]
use super::super::trig::Avx2;
use super::super::trig::atan2_seed;
use super::bounds::{CellBound, Columns, RowBound, Sampling, acos_upper, floor_small, lateral};
use super::merit::{CellLanes, LANES, MeritConstants, merits_of};
use super::minima::Grid;
use super::tables::Tables;
use super::{Chart, Scratch};

/// One chart's search region: the rows that can reach the cone of directions holding every
/// root, and what the cell tests need of the frame.
pub(super) struct Cone<'a> {
    pub(super) frame: &'a Frame,
    pub(super) tables: &'a Tables,
    pub(super) grid: Grid<'a>,
    /// `|D|` and `D / |D|` (units of `r_v`).
    pub(super) dist: f64,
    pub(super) dhat: Vector3<f64>,
    /// `sin` and `cos` of the cone's half-angle (each row widens it by its cells' margin).
    pub(super) sin_half: f64,
    pub(super) cos_half: f64,
}

impl<'a> Cone<'a> {
    /// The rows of `chart` that can reach the cone, or `None` if none can.
    ///
    /// A root's `x` is within `asin(4 r_v / |D|)` of `D`; widened by the margin of a row's cells,
    /// the cell of a root at the cone's edge is still sampled. A row at polar angle `t` is at least
    /// `|t - g|` from `D`, with `g` the angle between `v1` and `D`: rows farther than the cone are
    /// skipped whole (those before the first row that reaches it and after the last).
    pub(super) fn new(frame: &'a Frame, chart: Chart, tables: &'a Tables) -> Option<Self> {
        let rows = &tables.rows;
        let (first_row, last_row) = match chart {
            Chart::Forward => (0, rows.len() - 1),
            Chart::ReversedCap => (tables.reversed_cap_start, rows.len() - 1),
            Chart::ReversedLoopCap => (0, tables.loop_cap_end),
        };
        let dist = frame.d.norm();
        let dhat = frame.d / dist;
        let sin_half = (4.0 / dist).min(1.0);
        let half_angle = sin_half.asin();
        let gamma = frame.b1.v.dot(&dhat).clamp(-1.0, 1.0).acos();
        let in_band = |j: &usize| (rows[*j].theta - gamma).abs() <= half_angle + rows[*j].margin;
        let lo = (first_row..=last_row).find(in_band)?;
        let hi = (lo..=last_row).rev().find(in_band).unwrap_or(lo);
        let grid = Grid { rows: &rows[..=hi], lo };
        let cos_half = (1.0 - sin_half * sin_half).sqrt();
        Some(Self { frame, tables, grid, dist, dhat, sin_half, cos_half })
    }

    /// The in-plane normal `n(b) = cos b e1 + sin b e2` of column `c`.
    pub(super) fn normal(&self, c: usize) -> Vector3<f64> {
        self.normal_at(self.tables.sin_b[c], self.tables.cos_b[c])
    }

    /// The in-plane normal `n(b)` of the plane angle with `sin b = sb` and `cos b = cb`.
    #[inline(always)]
    pub(super) fn normal_at(&self, sb: f64, cb: f64) -> Vector3<f64> {
        self.frame.b1.e1 * cb + self.frame.b1.e2 * sb
    }

    /// The initial arc's radius (units of `r_v`) in the column with `sin b = sb` and `cos b = cb`:
    /// the radius law of the plane with normal `u(b) = v x n(b) = cos b e2 - sin b e1`.
    #[inline(always)]
    pub(super) fn radius_at(&self, sb: f64, cb: f64) -> f64 {
        let b1 = &self.frame.b1;
        self.frame.vehicle.radius(sin_inclination(&(b1.e2 * cb - b1.e1 * sb)))
    }

    /// Stages 2 and 3: the cells of the cone's rows that the cone bounds cannot exclude, as one
    /// [`Run`] a row into `scratch.runs` (the other cells' merits stay infinite), and their merits
    /// into `scratch.merit`.
    ///
    /// Within a row, `x . D = A + B cos(b - phi)`: the sampled columns are one arc of azimuths,
    /// bounded first for the row as a whole, then cell by cell ([`CellBound::keeps`]). Where the
    /// processor has AVX2 (checked once, at run time) the cells of a row are bounded and their
    /// merits computed four at a time, in one pass ([`CellBound::row_avx2`]); elsewhere the cells
    /// are bounded one by one and then their merits computed ([`Cone::cell_merits`]). The two do
    /// the same IEEE operations in the same order (no fused multiply-add), so the same cells are
    /// sampled, their merits are the same bits, and so are the seeds, on every machine.
    pub(super) fn sample_cells(&self, scratch: &mut Scratch) {
        #[cfg(target_arch = "x86_64")]
        if let Some(avx2) = Avx2::detect() {
            // SAFETY: an `Avx2` exists only where the processor has AVX2.
            unsafe { self.sample_cells_avx2(avx2, scratch) };
            return;
        }
        self.sample_cells_portable(scratch);
    }

    /// [`Cone::sample_cells`] without AVX2: stage 2, then stage 3.
    pub(super) fn sample_cells_portable(&self, scratch: &mut Scratch) {
        self.sample_cells_with(scratch, |bound, row, columns, range, out| {
            bound.row(row, columns, range, out.runs, out.cells)
        });
        self.cell_merits(scratch);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    pub(super) fn sample_cells_avx2(&self, _avx2: Avx2, scratch: &mut Scratch) {
        let constants = MeritConstants::new(self.frame);
        self.sample_cells_with(scratch, |bound, row, columns, range, out| {
            bound.row_avx2(row, columns, range, out.runs, out.merit, &constants)
        });
    }

    /// Stage 2 with `cells_of_row` for the cells of each row, [`CellBound::row`] or
    /// [`CellBound::row_avx2`] (which is given the merit grid).
    #[inline(always)]
    pub(super) fn sample_cells_with(
        &self,
        scratch: &mut Scratch,
        cells_of_row: impl Fn(&CellBound, &RowBound, &Columns, std::ops::Range<usize>, &mut Sampling),
    ) {
        let Self { frame, tables, dist, dhat, sin_half, cos_half, .. } = *self;
        let rows = &tables.rows;
        let (v1, e1, e2) = (frame.b1.v, frame.b1.e1, frame.b1.e2);
        let (de1, de2) = (e1.dot(&dhat), e2.dot(&dhat));
        let phi = atan2_seed(de2, de1).rem_euclid(TAU);
        let spread = de1.hypot(de2);
        let Scratch { merit, runs, cells: kept, columns, .. } = scratch;
        // Every cell is infinite between searches (`seeds` resets the ones it sampled), so only a
        // larger table needs new cells.
        let cells = self.grid.cells();
        if merit.len() < cells {
            merit.resize(cells, [f32::INFINITY; 4]);
        }
        runs.clear();
        kept.clear();
        let v2 = frame.b2.v;
        // x . D and x . v2 within a row are `ct (v1 . w) + st (cos b (e1 . w) + sin b (e2 . w))`;
        // the per-column parts are tabulated once, so a cell is tested without building x.
        let (v1_d, v1_v2) = (v1.dot(&dhat), v1.dot(&v2));
        let (e1_v2, e2_v2) = (e1.dot(&v2), e2.dot(&v2));
        let cols = tables.azimuths.len();
        let half_column = PI / cols as f64;
        columns.fill(&tables.sin_b[..cols], &tables.cos_b[..cols], |sb, cb| {
            let radius = self.radius_at(sb, cb);
            // The initial arc's offset is r1 (1 - cos t1), r1 the radius of its plane. Within a
            // cell the plane angle moves by at most half a column, and the radius (in units of
            // r_v) by at most as much, since dr/ds <= 1 and |ds/db| <= 1 for s = sin(psi).
            [cb * de1 + sb * de2, cb * e1_v2 + sb * e2_v2, (radius + half_column).min(1.0), radius]
        });
        let bound = CellBound { sb: &tables.sin_b, cb: &tables.cos_b, inv_dist: 1.0 / dist };
        for (j, row) in rows.iter().enumerate().take(self.grid.rows.len()).skip(self.grid.lo) {
            let cols = row.width;
            let (margin, cos_margin, sin_margin) = (row.margin, row.cos_margin, row.sin_margin);
            // cos(half angle + margin), or -1 where the sum passes a half turn (its sine < 0).
            let cos_limit = if sin_half * cos_margin + cos_half * sin_margin < 0.0 {
                -1.0
            } else {
                cos_half * cos_margin - sin_half * sin_margin
            };
            // The initial arc's offset is at most r_v (1 - cos t), and 2 sin(t/2) grows by at most
            // margin across half a cell.
            let lateral1 = lateral(2.0 * row.half_sin + margin);
            // Every cell of this row is also skipped by the per-cell bound below when x . D is under
            // its value for the largest final offset (2 r_v, slightly widened for rounding), so the
            // row's columns can be limited by that as well: the same cells are sampled, fewer visited.
            let widest = (lateral1 + 2.0 * (1.0 + 1e-12)) / dist;
            let row_limit = if widest < 1.0 {
                cos_limit.max((1.0 - widest * widest).sqrt() * cos_margin - widest * sin_margin - 1e-9)
            } else {
                cos_limit
            };
            let q = (row_limit - row.ct * v1.dot(&dhat)) / (row.st * spread);
            let range = if cols == 1 || q <= -1.0 || !q.is_finite() {
                0..cols
            } else if q > 1.0 {
                0..0
            } else {
                // Columns within acos(q) of phi (one column of slack each side), unwrapped.
                let step = TAU / cols as f64;
                let half = acos_upper(q) / step + 1.0;
                let first = floor_small(phi / step - half);
                let last = -floor_small(-(phi / step + half));
                if last - first + 1 >= cols as i64 {
                    0..cols
                } else {
                    // Shift into non-negative indices; the columns' tables wrap them.
                    let start = first.rem_euclid(cols as i64) as usize;
                    start..start + (last - first + 1) as usize
                }
            };
            let (d, v2) = (row.ct * v1_d, row.ct * v1_v2);
            let row_bound = RowBound {
                j,
                offset: row.offset,
                cols,
                st: row.st,
                ct: row.ct,
                d,
                v2,
                lateral1,
                cos_limit,
                margin,
                sin_margin,
                cos_margin_squared: cos_margin * cos_margin,
            };
            let mut out = Sampling { runs, cells: kept, merit };
            cells_of_row(&bound, &row_bound, columns, range, &mut out);
        }
    }

    /// Stage 3: the merit `sin^2(angle(x, W))` of each sampled cell (`scratch.cells`) for the four
    /// types (infinite where `W` is behind `x`), into `scratch.merit`: the cells go [`LANES`] at a
    /// time through
    /// [`merits_of`], written lane by lane so that the compiler turns most steps into vector
    /// instructions.
    pub(super) fn cell_merits(&self, scratch: &mut Scratch) {
        let Scratch { merit, cells: sampled, columns, .. } = scratch;
        let constants = MeritConstants::new(self.frame);
        for chunk in sampled.chunks(LANES) {
            // A short last chunk repeats its last cell; only the real ones are stored.
            let cell = |l: usize| chunk[l.min(chunk.len() - 1)];
            let mut cells = CellLanes::default();
            for l in 0..LANES {
                let (j, k, _) = cell(l);
                let row = &self.tables.rows[j];
                cells.st[l] = row.st;
                cells.ct[l] = row.ct;
                cells.sb[l] = self.tables.sin_b[k];
                cells.cb[l] = self.tables.cos_b[k];
                cells.r1[l] = columns.radius[k];
            }
            let merits = merits_of(&constants, &cells);
            for (l, &(_, _, index)) in chunk.iter().enumerate() {
                merit[index] = merits[l];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::super::super::geometry::Frame;
    #[cfg(target_arch = "x86_64")]
    use super::super::super::trig::Avx2;
    use super::super::arcs::chords;
    use super::super::bounds::Run;
    use super::super::options::SeedOptions;
    use super::super::{Chart, Scratch, TYPE_SIGN_VALUES};
    use super::*;

    /// `(row, column, index in the grid)` of every cell of `runs`, in order.
    fn run_cells(runs: &[Run]) -> Vec<(usize, usize, usize)> {
        runs.iter().flat_map(|run| run.cells().map(move |(k, index)| (run.j, k, index))).collect()
    }

    /// The merits of the vector code are those of the scalar formulas (`chords`, then
    /// `1 - (W . x)^2 / |W|^2`), and the AVX2 build of the grid's merits is the portable one, bit
    /// for bit.
    #[test]
    fn lane_merits_are_the_scalar_merits_on_every_build() {
        use crate::model::{Pose, Problem, Vehicle};
        let mut next = crate::solver::uniform(0x9e37_79b9_7f4a_7c15u64);
        let tables = Tables::new(&SeedOptions::default());
        let mut compared = 0;
        for case in 0..200 {
            let mut unit = || Vector3::new(next() - 0.5, next() - 0.5, next() - 0.5).normalize();
            let (d, v1, v2) = (unit(), unit(), unit());
            let vehicle = Vehicle::from_performance(12.0, 1.1 + next(), 9.81).unwrap();
            let d = d * vehicle.vertical_radius() * (4.01 + 30.0 * next());
            let start = Pose::new(Vector3::zeros(), if case == 0 { Vector3::z() } else { v1 }).unwrap();
            let problem = Problem::new(start, Pose::new(d, v2).unwrap(), vehicle).unwrap();
            let frame = Frame::new(&problem);
            let Some(cone) = Cone::new(&frame, Chart::Forward, &tables) else { continue };
            let mut scratch = Scratch::default();
            cone.sample_cells_portable(&mut scratch);
            for &(j, k, index) in &scratch.cells {
                let row = &tables.rows[j];
                let n1 = cone.normal(k);
                let x = frame.b1.v * row.ct + n1 * row.st;
                let (d1, d2) =
                    chords(&frame, &x, row.st, row.ct, &n1, cone.radius_at(tables.sin_b[k], tables.cos_b[k]));
                for (t, (s1, s2)) in TYPE_SIGN_VALUES.iter().enumerate() {
                    let w = frame.d - d1 * *s1 - d2 * *s2;
                    let along = w.dot(&x);
                    let expected = if along > 0.0 {
                        (1.0 - along * along / w.norm_squared()) as f32
                    } else {
                        f32::INFINITY
                    };
                    let got = scratch.merit[index][t];
                    compared += 1;
                    assert!(
                        got == expected || (got - expected).abs() <= 1e-6,
                        "case {case}, cell ({j}, {k}), type {t}: lanes {got}, scalar {expected}"
                    );
                }
            }
            #[cfg(target_arch = "x86_64")]
            if let Some(token) = Avx2::detect() {
                let mut avx2 = Scratch::default();
                // SAFETY: an `Avx2` exists only where the processor has AVX2.
                unsafe { cone.sample_cells_avx2(token, &mut avx2) };
                assert_eq!(scratch.runs, avx2.runs, "case {case}: the cells sampled, portable then AVX2");
                for (j, k, index) in run_cells(&scratch.runs) {
                    let (a, b) = (scratch.merit[index], avx2.merit[index]);
                    assert!(
                        a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()),
                        "case {case}, cell ({j}, {k}): portable {a:?}, AVX2 {b:?}"
                    );
                }
            }
        }
        assert!(compared > 20_000, "only {compared} merits compared");
    }

    /// Where `x` is `v2` or `-v2` the final chord takes its degenerate form: on the pole row when
    /// both directions are the same, on the U-turn row when they are opposite. Both builds agree
    /// there too, bit for bit. (With `v1` along an axis, the pole's `x` is `v2` exactly, and the
    /// general formula would be NaN there.)
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx2_merits_are_the_portable_ones_where_the_final_chord_degenerates() {
        use crate::model::{Pose, Problem, Vehicle};
        let Some(token) = Avx2::detect() else {
            return;
        };
        let tables = Tables::new(&SeedOptions::default());
        let vehicle = Vehicle::from_performance(12.0, 1.6, 9.81).unwrap();
        let v1 = Vector3::x();
        let mut degenerate = 0;
        let across = v1.cross(&Vector3::z()).normalize();
        // Goals on or near the line of v2, so that the pole and the U-turn row are sampled.
        for (v2, goal) in [(v1, v1 * 4.5), (-v1, -v1 * 4.5 + across)] {
            let goal = goal * vehicle.vertical_radius();
            let start = Pose::new(Vector3::zeros(), v1).unwrap();
            let problem = Problem::new(start, Pose::new(goal, v2).unwrap(), vehicle).unwrap();
            let frame = Frame::new(&problem);
            let cone = Cone::new(&frame, Chart::Forward, &tables).expect("rows within the cone");
            let mut scratch = Scratch::default();
            cone.sample_cells_portable(&mut scratch);
            let portable = scratch.merit.clone();
            // SAFETY: an `Avx2` exists only where the processor has AVX2.
            unsafe { cone.sample_cells_avx2(token, &mut scratch) };
            for (j, k, index) in run_cells(&scratch.runs) {
                let row = &tables.rows[j];
                let x = frame.b1.v * row.ct + cone.normal(k) * row.st;
                degenerate += usize::from((x - frame.b2.v * frame.b2.v.dot(&x)).norm_squared() < 1e-24);
                let (a, b) = (portable[index], scratch.merit[index]);
                assert!(
                    a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()),
                    "v2 = {v2:?}, cell ({j}, {k}): portable {a:?}, AVX2 {b:?}"
                );
            }
        }
        assert!(degenerate >= 2, "only {degenerate} cells with x = +-v2");
    }

    /// The AVX2 pass samples the cells the portable bounds do, in the same order, with the same
    /// merits, and the paired local-minimum test finds the minima of the one-by-one test, on
    /// random configurations and in every chart.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx2_cell_bounds_sample_the_cells_of_the_portable_ones() {
        use crate::model::{Pose, Problem, Vehicle};
        let Some(token) = Avx2::detect() else {
            return;
        };
        let mut next = crate::solver::uniform(0x2545_f491_4f6c_dd1d);
        let tables = Tables::new(&SeedOptions::default());
        let (mut sampled, mut searches, mut minima) = (0, 0, 0);
        for case in 0..400 {
            let mut unit = || Vector3::new(next() - 0.5, next() - 0.5, next() - 0.5).normalize();
            let (d, v1, v2) = (unit(), unit(), unit());
            let vehicle = Vehicle::from_performance(12.0, 1.1 + next(), 9.81).unwrap();
            let d = d * vehicle.vertical_radius() * (4.01 + 60.0 * next() * next());
            let start = Pose::new(Vector3::zeros(), v1).unwrap();
            let problem = Problem::new(start, Pose::new(d, v2).unwrap(), vehicle).unwrap();
            let (frame, reversed) = (Frame::new(&problem), Frame::new(&problem.reversed()));
            for (frame, chart) in [
                (&frame, Chart::Forward),
                (&reversed, Chart::ReversedCap),
                (&reversed, Chart::ReversedLoopCap),
            ] {
                let Some(cone) = Cone::new(frame, chart, &tables) else { continue };
                let (mut portable, mut avx2) = (Scratch::default(), Scratch::default());
                cone.sample_cells_portable(&mut portable);
                // SAFETY: an `Avx2` exists only where the processor has AVX2.
                unsafe { cone.sample_cells_avx2(token, &mut avx2) };
                assert_eq!(portable.runs, avx2.runs, "case {case}, {chart:?}: portable, then AVX2");
                let in_runs = run_cells(&portable.runs);
                assert!(
                    portable.cells.iter().all(|cell| in_runs.contains(cell)),
                    "case {case}, {chart:?}: a sampled cell outside the runs"
                );
                for cell @ &(j, k, index) in &in_runs {
                    let skipped = !portable.cells.contains(cell);
                    assert!(
                        !skipped || avx2.merit[index] == [f32::INFINITY; 4],
                        "case {case}, {chart:?}: cell ({j}, {k}) of a run was skipped but has merits {:?}",
                        avx2.merit[index]
                    );
                }
                let (mut scalar, mut paired) = (Vec::new(), Vec::new());
                for &(j, k, index) in &in_runs {
                    let bits = cone.grid.local_minima(&portable.merit, j, k, index);
                    if bits != 0 {
                        scalar.push((j, k, index, bits));
                    }
                }
                // SAFETY: an `Avx2` exists only where the processor has AVX2.
                unsafe { cone.grid.minima_avx2(token, &avx2.merit, &avx2.runs, &mut paired) };
                assert_eq!(scalar, paired, "case {case}, {chart:?}: local minima one by one, then in pairs");
                minima += scalar.len();
                for &(j, k, index) in &in_runs {
                    let (a, b) = (portable.merit[index], avx2.merit[index]);
                    assert!(
                        a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()),
                        "case {case}, {chart:?}, cell ({j}, {k}): portable {a:?}, AVX2 {b:?}"
                    );
                }
                sampled += portable.cells.len();
                searches += 1;
            }
        }
        assert!(
            sampled > 30_000 && searches > 400 && minima > 1_000,
            "only {sampled} cells and {minima} minima in {searches} searches"
        );
    }
}
