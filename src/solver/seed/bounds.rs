//! Stage 2: which cells of a row can hold a root. At a root `x` is parallel to `W`, so
//! `sin(angle(x, D)) <= (r1 (1 - cos t1) + r_v (1 - cos t2)) / |D|`, widened by the cell's margin
//! ([`super::tables`]). Within a row `x . D = A + B cos(b - phi)`, so the row's columns are first
//! cut to one arc of azimuths, then bounded cell by cell ([`CellBound::keeps`]); the cells kept in
//! a row form one [`Run`]. The AVX2 twin ([`CellBound::row_avx2`]) bounds four cells and computes
//! their merits in one pass.

use std::f64::consts::PI;

use super::merit::LANES;
#[cfg(target_arch = "x86_64")]
use super::merit::{MeritConstants, merits_avx2};
use super::tables::{column, wrap};

/// What [`Cone::sample_cells`] needs of each azimuth column of a chart, tabulated twice over
/// (and a few more, [`wrap`]), so that a row's range of columns, which may wrap past the last,
/// reads them in order, [`LANES`] at a time.
#[derive(Default)]
pub(super) struct Columns {
    /// The part of `x . D` (`D` a unit vector) that depends on the azimuth.
    pub(super) d: Vec<f64>,
    /// The part of `x . v2` that depends on the azimuth.
    pub(super) v2: Vec<f64>,
    /// The initial arc's radius bound over a cell (`r1 / r_v`, by which the row's offset bound is
    /// multiplied): `min(r1 + half a column, 1)`.
    pub(super) radius_bound: Vec<f64>,
    /// The initial arc's radius (`r / r_v`).
    pub(super) radius: Vec<f64>,
}

impl Columns {
    /// The tables of the columns with `sin b` and `cos b` in `sin` and `cos`, from
    /// `[d, v2, radius_bound, radius]` of each: one loop over the columns, which the compiler vectorises.
    #[inline(always)]
    pub(super) fn fill(&mut self, sin: &[f64], cos: &[f64], column: impl Fn(f64, f64) -> [f64; 4]) {
        let Self { d, v2, radius_bound, radius } = self;
        for table in [&mut *d, &mut *v2, &mut *radius_bound, &mut *radius] {
            table.clear();
            table.resize(sin.len(), 0.0);
        }
        let tables = d.iter_mut().zip(v2.iter_mut()).zip(radius_bound.iter_mut()).zip(radius.iter_mut());
        for ((((d, v2), radius_bound), radius), (&sb, &cb)) in tables.zip(sin.iter().zip(cos)) {
            [*d, *v2, *radius_bound, *radius] = column(sb, cb);
        }
        for table in [d, v2, radius_bound, radius] {
            wrap(table);
        }
    }
}

/// What the per-cell bound of [`Cone::sample_cells`] needs of the chart.
pub(super) struct CellBound<'a> {
    /// [`Tables`]' `sin b` and `cos b` of the columns, wrapped as [`Columns`] (for the merits of
    /// [`CellBound::row_avx2`]).
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    pub(super) sb: &'a [f64],
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    pub(super) cb: &'a [f64],
    /// `1 / |D|` (units of `r_v`).
    pub(super) inv_dist: f64,
}

/// What the per-cell bound needs of a row.
pub(super) struct RowBound {
    pub(super) j: usize,
    /// Index of the row's first cell in the grid.
    pub(super) offset: usize,
    pub(super) cols: usize,
    /// `sin t` and `cos t`.
    pub(super) st: f64,
    pub(super) ct: f64,
    /// The parts of `x . D` and `x . v2` that depend on the polar angle.
    pub(super) d: f64,
    pub(super) v2: f64,
    /// The bound of the initial arc's offset `r1 (1 - cos t1)` over the row's cells, over `r1`
    /// (units of `r_v`).
    pub(super) lateral1: f64,
    /// `cos` of the cone's half-angle widened by the row's cell margin.
    pub(super) cos_limit: f64,
    /// The row's cell margin ([`Row::margin`]), its sine and its cosine squared.
    pub(super) margin: f64,
    pub(super) sin_margin: f64,
    pub(super) cos_margin_squared: f64,
}

impl RowBound {
    /// The run of the row's columns `first..=last` (unwrapped).
    #[inline(always)]
    pub(super) fn run(&self, first: usize, last: usize) -> Run {
        Run { j: self.j, offset: self.offset, cols: self.cols, first, len: last + 1 - first }
    }
}

/// The sampled cells of one row: its columns from the first sampled to the last, in the order
/// visited, unwrapped as in [`Columns`] (`first + len` may pass the row's width, never by a whole
/// row). The cells between them that the bounds skipped keep their infinite merits; in a row
/// the sampled cells are nearly contiguous (on the reference fixture 120 cells a plan in runs
/// of 125).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Run {
    pub(super) j: usize,
    /// Index of the row's first cell in the grid.
    pub(super) offset: usize,
    pub(super) cols: usize,
    pub(super) first: usize,
    pub(super) len: usize,
}

impl Run {
    /// The grid indices of the run's cells: one range, or two where it wraps past the row's
    /// last column.
    pub(super) fn segments(self) -> [std::ops::Range<usize>; 2] {
        let end = self.first + self.len;
        let wrapped = end.saturating_sub(self.cols);
        [
            self.offset + self.first.min(self.cols)..self.offset + end.min(self.cols),
            self.offset..self.offset + wrapped,
        ]
    }

    /// `(column, index in the grid)` of each cell of the run, in order.
    #[inline(always)]
    pub(super) fn cells(self) -> impl Iterator<Item = (usize, usize)> {
        (self.first..self.first + self.len).map(move |kk| {
            let k = column(kk, self.cols);
            (k, self.offset + k)
        })
    }
}

/// Where the cells of a row go: [`Scratch`]'s runs, cells and merits.
pub(super) struct Sampling<'s> {
    pub(super) runs: &'s mut Vec<Run>,
    pub(super) cells: &'s mut Vec<(usize, usize, usize)>,
    pub(super) merit: &'s mut [[f32; 4]],
}

impl CellBound<'_> {
    /// Whether the cell of `row` in the column with the given table entries can hold a root.
    ///
    /// A root has `sin(angle(x, D)) <= (r1 (1 - cos t1) + r_v (1 - cos t2)) / |D|` with
    /// `t2 = angle(v2, x)` (the module's comment); the row's margin of slack is allowed in `x`,
    /// and `2 sin(t2/2)` grows by at most as much ([`lateral`]). The cell is skipped when
    /// `angle(x, D) > asin(bound) + margin`, that is when
    /// `along_d + bound sin(margin) < sqrt(1 - bound^2) cos(margin)`, tested squared. At the pole
    /// the plane is free and only `r1 <= r_v` holds.
    #[inline(always)]
    pub(super) fn keeps(&self, row: &RowBound, col_d: f64, col_v2: f64, col_radius_bound: f64) -> bool {
        let along_d = row.d + row.st * col_d;
        if along_d < row.cos_limit {
            return false;
        }
        let lateral1 = if row.cols == 1 { row.lateral1 } else { row.lateral1 * col_radius_bound };
        let chord2 = 2.0 * (0.5 * (1.0 - (row.v2 + row.st * col_v2))).max(0.0).sqrt();
        let bound = (lateral1 + lateral(chord2 + row.margin)) * self.inv_dist;
        let lhs = along_d + bound * row.sin_margin;
        !(bound < 1.0 && (lhs < 0.0 || lhs * lhs < (1.0 - bound * bound) * row.cos_margin_squared))
    }

    /// The cells of `row` in the columns `range` (unwrapped: up to twice the row's width) that
    /// [`CellBound::keeps`], into `cells`, and the row's [`Run`] of them into `runs`.
    pub(super) fn row(
        &self,
        row: &RowBound,
        columns: &Columns,
        range: std::ops::Range<usize>,
        runs: &mut Vec<Run>,
        cells: &mut Vec<(usize, usize, usize)>,
    ) {
        let mut extent = None;
        for kk in range {
            if self.keeps(row, columns.d[kk], columns.v2[kk], columns.radius_bound[kk]) {
                let k = column(kk, row.cols);
                cells.push((row.j, k, row.offset + k));
                extent = Some((extent.map_or(kk, |(first, _)| first), kk));
            }
        }
        if let Some((first, last)) = extent {
            runs.push(row.run(first, last));
        }
    }

    /// [`CellBound::row`] and [`Cone::cell_merits`] four cells at a time, in AVX2 instructions:
    /// the same operations as [`CellBound::keeps`] and [`merits_of`] in the same order, so the
    /// same cells and the same merits, stored into `merit`. The merits of four neighbouring
    /// columns cost one pass of [`merits_avx2`] whether one or four of them are sampled, and need
    /// no gathering of the cells' sines and cosines, which cost more than the merits themselves.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(super) fn row_avx2(
        &self,
        row: &RowBound,
        columns: &Columns,
        range: std::ops::Range<usize>,
        runs: &mut Vec<Run>,
        merit: &mut [[f32; 4]],
        constants: &MeritConstants,
    ) {
        use std::arch::x86_64::*;
        const _: () = assert!(LANES == 4);
        let splat = |a: f64| _mm256_set1_pd(a);
        let (mul, add, sub, lt) = (_mm256_mul_pd, _mm256_add_pd, _mm256_sub_pd, _mm256_cmp_pd::<_CMP_LT_OQ>);
        let (st, ct, row_d, row_v2) = (splat(row.st), splat(row.ct), splat(row.d), splat(row.v2));
        let (one, zero) = (splat(1.0), _mm256_setzero_pd());
        let (cos_limit, inv_dist, margin) = (splat(row.cos_limit), splat(self.inv_dist), splat(row.margin));
        let (sin_margin, cos_margin_squared) = (splat(row.sin_margin), splat(row.cos_margin_squared));
        let tables: [&[f64]; 6] =
            [&columns.d, &columns.v2, &columns.radius_bound, &columns.radius, self.sb, self.cb];
        let tables = tables.map(<[f64]>::len).into_iter().min().unwrap_or(0);
        assert!(range.end + LANES - 1 <= tables, "columns {range:?} of tables of {tables}");
        // SAFETY: kk < range.end, and each table holds range.end + LANES - 1 entries or more,
        // checked above.
        let load = |table: &[f64], kk: usize| unsafe { _mm256_loadu_pd(table.as_ptr().add(kk)) };
        // The first column sampled (unwrapped), and the last group of columns with any, with its
        // lanes sampled.
        let (mut first, mut last) = (usize::MAX, (0, 0));
        let mut kk = range.start;
        while kk < range.end {
            let along_d = add(row_d, mul(st, load(&columns.d, kk)));
            // At the pole the plane is free, and the offset's bound is the row's.
            let lateral1 = if row.cols == 1 {
                splat(row.lateral1)
            } else {
                mul(splat(row.lateral1), load(&columns.radius_bound, kk))
            };
            // `max(q, 0)` is 0 where `q` is NaN, as `f64::max(q, 0)` is.
            let inner =
                _mm256_max_pd(mul(splat(0.5), sub(one, add(row_v2, mul(st, load(&columns.v2, kk))))), zero);
            // `lateral`: `min(c, 2)` is 2 where `c` is NaN, as `f64::min(c, 2)` is.
            let chord2 = _mm256_min_pd(add(mul(splat(2.0), _mm256_sqrt_pd(inner)), margin), splat(2.0));
            let bound = mul(add(lateral1, mul(mul(chord2, chord2), splat(0.5))), inv_dist);
            let lhs = add(along_d, mul(bound, sin_margin));
            let behind = _mm256_or_pd(
                lt(lhs, zero),
                lt(mul(lhs, lhs), mul(sub(one, mul(bound, bound)), cos_margin_squared)),
            );
            let skipped = _mm256_or_pd(lt(along_d, cos_limit), _mm256_and_pd(lt(bound, one), behind));
            let lanes = (range.end - kk).min(LANES);
            let mut kept = !_mm256_movemask_pd(skipped) as u32 & ((1 << lanes) - 1);
            if kept != 0 {
                let cells = [st, ct, load(self.sb, kk), load(self.cb, kk), load(&columns.radius, kk)];
                let merits = merits_avx2(constants, cells);
                if first == usize::MAX {
                    first = kk + kept.trailing_zeros() as usize;
                }
                last = (kk, kept);
                while kept != 0 {
                    let lane = kept.trailing_zeros() as usize;
                    let k = column(kk + lane, row.cols);
                    let index = row.offset + k;
                    // SAFETY: stores the four f32 of one cell into its `[f32; 4]`.
                    unsafe { _mm_storeu_ps(merit[index].as_mut_ptr(), merits[lane]) };
                    kept &= kept - 1;
                }
            }
            kk += LANES;
        }
        if first != usize::MAX {
            runs.push(row.run(first, last.0 + (31 - last.1.leading_zeros()) as usize));
        }
    }
}

/// An arc's offset from the line of `x`, `r (1 - cos t) = r c^2 / 2` (over `r`), from a bound `c`
/// of its chord over `r`, `2 sin(t / 2)`; at most 2.
#[inline(always)]
pub(super) fn lateral(chord: f64) -> f64 {
    let c = chord.min(2.0);
    c * c * 0.5
}

/// An upper bound of `acos(q)` for `q` in `[-1, 1]`, within 1e-4 of it: Abramowitz and Stegun
/// 4.4.45 (error at most 6.7e-5), widened by that error. The column range it sets only needs to
/// cover the cells that qualify, and a row's range costs a libm call less this way.
#[inline]
pub(super) fn acos_upper(q: f64) -> f64 {
    let a = q.abs();
    let poly =
        (1.0 - a).max(0.0).sqrt() * (1.570_728_8 + a * (-0.212_114_4 + a * (0.074_261 - a * 0.018_729_3)));
    let acos_a = poly + 6.8e-5;
    if q >= 0.0 { acos_a } else { PI - acos_a + 1.36e-4 }
}

/// `floor(x)` for `|x|` far below `2^52`, without a libm call (SSE2 has no rounding instruction).
#[inline]
pub(super) fn floor_small(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x { t - 1 } else { t }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn acos_upper_bounds_acos_within_2e_4() {
        for i in 0..=200_000 {
            let q = -1.0 + f64::from(i) * 1e-5;
            let (bound, exact) = (acos_upper(q.min(1.0)), q.min(1.0).acos());
            assert!(bound >= exact && bound <= exact + 2e-4, "q = {q}: bound {bound}, acos {exact}");
        }
    }

    #[test]
    fn floor_small_is_floor() {
        for x in
            [-3.5, -3.0, -2.9999999999999996, -0.5, -0.0, 0.0, 0.25, 1.0, 1.9999999999999998, 47.5, 1e9 + 0.5]
        {
            assert_eq!(floor_small(x), x.floor() as i64, "floor({x})");
            assert_eq!(-floor_small(-x), x.ceil() as i64, "ceil({x})");
        }
    }
}
