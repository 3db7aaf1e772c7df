//! Seeding: a coarse global search for every root of every CSC type.
//!
//! One Newton run from the straight-line guess misses roots near the U-turn singularity and all
//! but one root of types with several. Instead the tangent direction `x` is sampled on the sphere
//! in spherical coordinates about `v1` (polar angle `t` = the initial arc's turn, azimuth `b` = its
//! plane), where the initial arc is evaluated in arc-angle form, so the U-turn `x = -v1` is a whole
//! row of distinct samples rather than one singular point. The final arc's U-turn `x = -v2` and
//! its near-full loops `x = v2` are covered the same way by searching two polar caps of the
//! reversed problem (goal to start), whose initial arc is the forward final arc.
//!
//! For each sample and each type the merit is `sin^2(angle(x, W))` with
//! `W = D - s1 d1(x) - s2 d2(x)` (the closure equation solved for the straight segment); a root has
//! merit zero and `L = W . x > 0`. Local minima of the merit become seeds for [`super::closure`].
//!
//! Rows are uniform in the polar angle, plus rings converging on the U-turn pole.
//!
//! Only directions inside the cone that can hold a root are sampled. At a root `x` is parallel to
//! `W`, so `x x D = s1 (x x d1) + s2 (x x d2)`; an arc of radius `r` turning by `t` has a chord
//! `d` with `|x x d| = r (1 - cos t)`, its offset from the line of `x` (the chord bisects the arc's
//! end tangents). Hence `sin(angle(x, D)) <= (r1 (1 - cos t1) + r_v (1 - cos t2)) / |D|`, with the
//! arcs' own turn angles and an upper bound `r1` of the initial arc's radius over the cell,
//! widened by the cell's margin (half its diagonal: how far its directions are from its sample);
//! it is at most `4 r_v / |D|`, the cone of the whole search. (The bound `|d1| + |d2|` on
//! `|W - D|` is larger by `1 / sin(t / 2)` an arc, and kept a fifth more cells.) A cell's margin
//! is its row's: a column is `sin t` times narrower near the poles than at the equator, and the
//! U-turn cap's and rings' rows are closer together than the uniform ones.
//!
//! # The method, stage by stage
//! [`seeds`] searches one chart (the forward sphere, or a cap of the reversed problem's):
//! 1. [`cone`]: the chart's rows whose circle of directions can reach the cone that holds every
//!    root;
//! 2. [`bounds`]: within them, the cells that the cone bounds (per row, then per cell) cannot
//!    exclude;
//! 3. [`merit`]: the four types' merits at those cells (where the processor has AVX2, stages 2
//!    and 3 are one pass);
//! 4. [`minima`]: which cells are local minima of which types;
//! 5. [`pick`]: the best minima of each type, each moved to the minimum of the quadratic through
//!    its cell's merits and its neighbours', as closure parameters of the forward problem, and
//!    the straight-line seeds ([`straight_line_seeds`]).
//!
//! The grid they share, its rows, columns and cell margins, is [`tables`]; the arcs from a
//! tangent that the merits and seeds are made of, [`arcs`]; the density and caps, [`options`].

mod arcs;
mod bounds;
mod cone;
mod merit;
mod minima;
mod options;
mod pick;
mod tables;

use super::geometry::{Frame, Params};
use bounds::{Columns, Run};
use cone::Cone;

pub use options::{RINGS_ANGLE, SeedOptions};
pub(crate) use pick::straight_line_seeds;
pub(crate) use tables::Tables;

/// A seed for the closure iteration, in the forward problem's parameters.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Seed {
    pub p: Params,
}

/// `(initial short, final short)` for the four types CSC1..CSC4.
pub(crate) const TYPE_SIGNS: [(bool, bool); 4] = [(true, true), (true, false), (false, true), (false, false)];

/// The same as `(s1, s2)` of the closure equation: `+1` short, `-1` long.
const TYPE_SIGN_VALUES: [(f64, f64); 4] = [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)];

/// Which part of the sphere a search covers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Chart {
    /// The whole sphere about `v1` of the forward problem.
    Forward,
    /// The reversed problem's polar rows nearest its U-turn (`x` near `-v2`,
    /// [`SeedOptions::reversed_cap_rows`]), mapped back to forward parameters.
    ReversedCap,
    /// The cap of the reversed problem's polar rows nearest its pole (`x` near `v2`, where a long
    /// final arc is almost a full loop whose plane the final arc's own chart must seed), mapped
    /// back to forward parameters.
    ReversedLoopCap,
}

/// Seeds of all four types from one chart of `frame`, at most `cap` of each: the five stages of
/// the module's outline in order. `forward` is the problem the seeds are for (the same as `frame`
/// for [`Chart::Forward`]; for the reversed charts `frame` is the reversed problem's).
pub(crate) fn seeds(
    frame: &Frame,
    forward: &Frame,
    chart: Chart,
    opts: &SeedOptions,
    cap: usize,
    tables: &Tables,
    out: &mut [Vec<Seed>; 4],
) {
    let Some(cone) = Cone::new(frame, chart, tables) else { return };
    // Buffers are reused from plan to plan on this thread, so seeding does not allocate.
    let mut scratch = SCRATCH.take();
    cone.sample_cells(&mut scratch);
    let Scratch { merit, runs, minima, .. } = &mut scratch;
    cone.grid.minima(merit, runs, minima);
    cone.pick_seeds(forward, chart, opts, cap, &mut scratch, out);
    // Back to all infinite for the next search: cheaper than filling the grid anew.
    for run in &scratch.runs {
        for cells in run.segments() {
            scratch.merit[cells].fill([f32::INFINITY; 4]);
        }
    }
    SCRATCH.set(scratch);
}

/// Buffers of [`seeds`], kept per thread between plans.
#[derive(Default)]
struct Scratch {
    /// The merit grid ([`minima::Grid`]), all infinite between searches.
    merit: Vec<[f32; 4]>,
    /// The sampled cells, a [`Run`] for each row with any.
    runs: Vec<Run>,
    /// `(row, column, index in the grid)` of every sampled cell, for the portable build's stage 3
    /// (the AVX2 pass computes the merits as it bounds the cells).
    cells: Vec<(usize, usize, usize)>,
    /// `(row, column, index in the grid, bits)` of the cells of the runs that are a local minimum
    /// of some type: bit `t` is set where it is one of type `t`.
    minima: Vec<(usize, usize, usize, u8)>,
    /// What the cell bounds and merits need of each column.
    columns: Columns,
    found: Vec<(f32, usize, usize)>,
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::new(Scratch::default());
}

fn type_index(short1: bool, short2: bool) -> usize {
    TYPE_SIGNS.iter().position(|s| *s == (short1, short2)).expect("four types")
}
