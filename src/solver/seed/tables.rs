//! The grid of the tangent sphere: its polar rows (uniform, a denser U-turn cap, rings converging
//! on the U-turn pole) and azimuth columns with their sines and cosines, computed once per set of
//! options, and each row's cell margin, how far a direction in one of its cells can be from the
//! cell's sample. The margin is what makes the cone bounds of [`super::bounds`] safe: a cell is
//! skipped only when no direction in it can hold a root.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use super::merit::LANES;
use super::options::{DEFAULT_POLAR_ROWS, DEFAULT_POLE_RINGS, SeedOptions, ring_distance};
use crate::model::Problem;

/// One polar row of the grid.
#[derive(Debug, Clone, Copy)]
pub(super) struct Row {
    pub(super) theta: f64,
    pub(super) st: f64,
    pub(super) ct: f64,
    /// `sin(theta / 2)`: the initial chord is `2 r sin(theta / 2)`.
    pub(super) half_sin: f64,
    /// Number of azimuth columns in this row.
    pub(super) width: usize,
    /// How far a direction in one of the row's cells can be from the cell's sample (radians):
    /// half its diagonal ([`cell_margin`]), with its sine and cosine.
    pub(super) margin: f64,
    pub(super) sin_margin: f64,
    pub(super) cos_margin: f64,
    /// Index of this row's first cell in a row-major grid of all the rows.
    pub(super) offset: usize,
}

/// The grid's angles and their sines and cosines, computed once per set of options.
///
/// Every row but the pole has all the columns, although near `x = v1` they are closer in `x` than
/// at the equator: there the initial arc is a full loop (long type) whose plane is free, and its
/// plane angle must be seeded as finely as anywhere (a test case with a near-full-loop root was
/// missed with columns in proportion to the circumference).
#[derive(Debug, Clone)]
pub(crate) struct Tables {
    pub(super) rows: Vec<Row>,
    /// Index of the first row of the reversed problem's search around its U-turn
    /// ([`SeedOptions::reversed_cap_rows`]).
    pub(super) reversed_cap_start: usize,
    /// Index of the last row of the reversed problem's cap around its pole.
    pub(super) loop_cap_end: usize,
    /// The azimuth `b` of each column, shared by every row (the pole uses column 0).
    pub(super) azimuths: Vec<f64>,
    /// `sin b` and `cos b` of the columns, twice over and a few more ([`wrap`]), so that the AVX2
    /// pass reads a row's wrapped range of columns in order.
    pub(super) sin_b: Vec<f64>,
    pub(super) cos_b: Vec<f64>,
}

impl Tables {
    pub fn new(opts: &SeedOptions) -> Self {
        let polar = opts.polar_rows.max(2);
        let h = PI / polar as f64;
        let first_cap_row = polar - opts.cap_rows.clamp(1, polar - 1);
        let first_reversed_row = polar - opts.reversed_cap_rows.clamp(1, polar - 1);
        let split = opts.cap_subdivision.max(1);
        let mut thetas: Vec<f64> = Vec::new();
        let mut reversed_cap_start = 0;
        for j in 0..polar {
            if j == first_reversed_row {
                reversed_cap_start = thetas.len();
            }
            // Cap rows are split, except the last uniform row whose cell the rings refine.
            let parts = if j >= first_cap_row && j + 1 < polar { split } else { 1 };
            thetas.extend((0..parts).map(|i| h * (j as f64 + i as f64 / parts as f64)));
        }
        thetas.extend((1..=opts.pole_rings).map(|i| PI - ring_distance(h, i)));
        thetas.push(PI);
        let full = opts.azimuth_columns.max(3);
        let mut rows: Vec<Row> = Vec::with_capacity(thetas.len());
        for (i, &theta) in thetas.iter().enumerate() {
            let (st, ct) = theta.sin_cos();
            let width = if theta == 0.0 { 1 } else { full };
            let offset = rows.last().map_or(0, |r| r.offset + r.width);
            let (below, above) = cell_span(&thetas, i);
            let margin = cell_margin(theta, below, above, TAU / width as f64);
            let (sin_margin, cos_margin) = margin.sin_cos();
            let half_sin = (0.5 * theta).sin();
            rows.push(Row { theta, st, ct, half_sin, width, margin, sin_margin, cos_margin, offset });
        }
        let azimuths: Vec<f64> = (0..full).map(|k| TAU * k as f64 / full as f64).collect();
        let (mut sin_b, mut cos_b): (Vec<f64>, Vec<f64>) = azimuths.iter().map(|b| b.sin_cos()).unzip();
        wrap(&mut sin_b);
        wrap(&mut cos_b);
        // Half the U-turn cap suffices: only long final arcs need it, and their plane only
        // matters within a few degrees of the full loop.
        let loop_cap_end = opts.cap_rows.div_ceil(2).min(polar - 1);
        Self { rows, reversed_cap_start, loop_cap_end, azimuths, sin_b, cos_b }
    }

    /// The tables for `problem` with `opts`: for the default options, shared tables with the
    /// pole rings the problem needs ([`RINGS_ANGLE`]); for others, all their rings, built afresh.
    pub fn for_problem(opts: &SeedOptions, problem: &Problem) -> std::borrow::Cow<'static, Tables> {
        static DEFAULT: [std::sync::OnceLock<Tables>; DEFAULT_POLE_RINGS + 1] =
            [const { std::sync::OnceLock::new() }; DEFAULT_POLE_RINGS + 1];
        if *opts != SeedOptions::default() {
            return std::borrow::Cow::Owned(Tables::new(opts));
        }
        let cos = problem.start().direction.dot(&problem.goal().direction).abs();
        let apart = cos.min(1.0).acos();
        let rings = (1..=DEFAULT_POLE_RINGS)
            .take_while(|&i| apart < 2.0 * ring_distance(PI / DEFAULT_POLAR_ROWS as f64, i - 1))
            .count();
        let tables = DEFAULT[rings]
            .get_or_init(|| Tables::new(&SeedOptions { pole_rings: rings, ..SeedOptions::default() }));
        std::borrow::Cow::Borrowed(tables)
    }
}

/// The polar angles `below..above` that the cells of row `i` (of the rows at `thetas`) cover:
/// halfway to the rows on either side; the first row's reach to the pole, because `pick_seeds`
/// seeds the first row's best cell for a minimum at the pole, whose plane is free, so it must be
/// sampled near any root in the pole's cell.
pub(super) fn cell_span(thetas: &[f64], i: usize) -> (f64, f64) {
    let theta = thetas[i];
    let below = match i {
        0 => theta,
        1 => 0.0,
        _ => 0.5 * (theta + thetas[i - 1]),
    };
    (below, thetas.get(i + 1).map_or(theta, |next| 0.5 * (theta + next)))
}

/// Half the diagonal of the cell at polar angle `theta` that spans `below..above` in the polar angle
/// and `column` in the azimuth: how far (radians) a direction in the cell can be from its sample.
/// Along the polar angle it is the larger half of the span; along the azimuth a column is
/// `sin(t) column` wide at polar angle `t`, at most `sin` of the span's polar angle nearest the
/// equator. (The pole's cell, one sample for every azimuth, is the cap `t <= above`.)
pub(super) fn cell_margin(theta: f64, below: f64, above: f64, column: f64) -> f64 {
    if theta == 0.0 {
        return above;
    }
    let widest = if below <= FRAC_PI_2 && above >= FRAC_PI_2 { 1.0 } else { below.sin().max(above.sin()) };
    (theta - below).max(above - theta).hypot(0.5 * column * widest)
}

/// The column of a row of `cols` columns at unwrapped index `kk` (below `2 cols`, [`wrap`]).
#[inline(always)]
pub(super) fn column(kk: usize, cols: usize) -> usize {
    if kk >= cols { kk - cols } else { kk }
}

/// `table` of a row's columns followed by itself and by its first [`LANES`] entries (or all, if
/// fewer): a range of columns starting in the row and shorter than it can be read in order, and
/// [`LANES`] at a time from any of them.
pub(super) fn wrap(table: &mut Vec<f64>) {
    let cols = table.len();
    table.extend_from_within(..);
    table.extend_from_within(..LANES.min(cols));
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::*;

    /// Every direction of a cell is within the row's margin of the cell's sample: at the corners
    /// and random points of every cell's span ([`cell_span`], half a column either side), for the
    /// default tables and the dense ones.
    #[test]
    fn a_cells_directions_are_within_its_margin_of_its_sample() {
        let mut next = crate::solver::uniform(0x51_7cc1_b727_220a);
        let direction = |t: f64, b: f64| Vector3::new(t.sin() * b.cos(), t.sin() * b.sin(), t.cos());
        let mut checked = 0;
        for opts in [SeedOptions::default(), SeedOptions::near_collinear()] {
            let tables = Tables::new(&opts);
            let rows = &tables.rows;
            let column = TAU / opts.azimuth_columns as f64;
            let mut tightest = 0.0f64;
            let thetas: Vec<f64> = rows.iter().map(|row| row.theta).collect();
            for (i, row) in rows.iter().enumerate() {
                let (below, above) = cell_span(&thetas, i);
                let sample = direction(row.theta, 0.0);
                // The span's corners first, then random points.
                for n in 0..2004 {
                    let (u, w) = if n < 4 { ((n / 2) as f64, (n % 2) as f64) } else { (next(), next()) };
                    let t = below + (above - below) * u;
                    let b = if row.width == 1 { TAU * w } else { (w - 0.5) * column };
                    let apart = direction(t, b).angle(&sample);
                    assert!(
                        apart <= row.margin * (1.0 + 1e-12),
                        "row {i} at {}: ({t}, {b}) is {apart} from its sample, margin {}",
                        row.theta,
                        row.margin
                    );
                    tightest = tightest.max(apart / row.margin);
                    checked += 1;
                }
            }
            assert!(tightest > 0.95, "no point within 5 % of a margin ({tightest}): are they loose?");
        }
        assert!(checked > 100_000, "only {checked} points");
    }

    /// The reversed problem's U-turn search starts `reversed_cap_rows` uniform spacings from the
    /// pole and covers every row from there on, the cap's subdivided rows and the rings included;
    /// [`SeedOptions::denser`] keeps its degrees.
    #[test]
    fn the_reversed_u_turn_search_covers_its_rows_nearest_the_pole() {
        let dense = SeedOptions::near_collinear();
        for opts in [SeedOptions::default(), dense, dense.denser(2)] {
            let tables = Tables::new(&opts);
            let h = PI / opts.polar_rows as f64;
            let first = tables.rows[tables.reversed_cap_start].theta;
            let expected = PI - h * opts.reversed_cap_rows as f64;
            assert!((first - expected).abs() < 1e-12, "{opts:?}: starts at {first}, expected {expected}");
            let before = tables.rows[tables.reversed_cap_start - 1].theta;
            assert!(before < expected - 0.1 * h, "{opts:?}: the row before it, {before}, is not outside it");
        }
        // A denser search's reversed chart covers as many degrees as the search it refines.
        let start = |opts: &SeedOptions| {
            let tables = Tables::new(opts);
            tables.rows[tables.reversed_cap_start].theta
        };
        assert!((start(&dense.denser(2)) - start(&dense)).abs() < 1e-12);
        // 4 uniform rows of the default's 6-row cap, each split in two but the last, and the pole.
        let tables = Tables::new(&SeedOptions { pole_rings: 0, ..SeedOptions::default() });
        assert_eq!(tables.rows.len() - tables.reversed_cap_start, 3 * 2 + 1 + 1);
    }
}
