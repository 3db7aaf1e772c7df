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

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use nalgebra::Vector3;

use super::geometry::{ArcBasis, Frame, Params, sin_inclination};
#[cfg(target_arch = "x86_64")]
use super::trig::Avx2;
use super::trig::atan2_seed;
use crate::model::Problem;

/// How densely the seeding search samples the tangent sphere, how many seeds it keeps, and when
/// a seed's polishing stops as a duplicate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeedOptions {
    /// Uniform polar rows over `[0, pi]` about `v1` (row 0 is the pole `x = v1`).
    pub polar_rows: usize,
    /// Azimuth columns over `[0, 2 pi)`.
    pub azimuth_columns: usize,
    /// Uniform rows of the polar cap around a U-turn: the reversed problem's search covers only
    /// these, and in both charts they are subdivided `cap_subdivision` times.
    pub cap_rows: usize,
    /// How many rows each uniform row of the U-turn cap becomes (1: no refinement). Near a half
    /// turn the other arc's chord turns fastest with `x`, and two roots can be a few degrees apart.
    /// Unlike the pole rings, this is needed whatever the directions: without it where their lines
    /// were more than 45 degrees apart, a `vplane` root in 500 was 1.8 m longer.
    pub cap_subdivision: usize,
    /// Extra rows between the last uniform row and the U-turn pole, at `pi - h f` for
    /// `f = 10^(-1/2), 10^(-1), ...` with `h` the uniform spacing. They resolve roots within a
    /// fraction of a degree of a half turn, where the other arc's plane turns fastest with `x`.
    ///
    /// That happens only where the pole (`x = -v1`, and `x = -v2` in the reversed chart) is near
    /// the other arc's singular directions (`x = +-v2`, `+-v1`), that is where the lines of the
    /// two directions are close: the default search takes only the rings a problem needs
    /// ([`RINGS_ANGLE`]); other options always search all of theirs.
    pub pole_rings: usize,
    /// Local minima with a larger merit (`sin^2` of the angle between `x` and `W`) are not seeds,
    /// nor are infinite ones (`W` behind `x`, or a cell not sampled).
    pub max_merit: f64,
    /// At most this many seeds per type and chart, best merit first.
    pub max_seeds_per_type: usize,
    /// [`SeedOptions::max_seeds_per_type`] for a near-collinear problem.
    ///
    /// A near-collinear type usually has one root at the end of a long, flat valley of the merit,
    /// with many local minima along it: over 100 `nearcoll` cases 24 seeds were polished a plan, 20
    /// of them dropped near a root found before, and those took 80 % of the plan's evaluations.
    /// The default search's best five minima of a type find what six find:
    /// `DENSE_SCALE=2 seeding_stress` `nearcoll` and `nearcoll5`, 3 000 cases each, and `all 500`
    /// at both densities: no type lost, no root longer. Four left a `nearcoll` root 6.98 m longer
    /// in 3 000 cases (case 1744, CSC4), three a `nearcoll5` root in 500. `family_plans nearcoll
    /// 50`: 414.1 K -> 397.0 K instructions a plan (-4.1 %).
    pub near_collinear_seeds_per_type: usize,
    /// How close (radians in each angle, `r_v` in `L`, the largest of the five differences) an
    /// iterate must come to a root already found for its seed to be dropped as heading for it.
    ///
    /// Most seeds of a near-U-turn or near-collinear problem end at a root another seed found
    /// first, and they took 78 % of the accepted iterations of 100 `nearcoll` plans at 1e-3. Over
    /// 300 cases of every `seeding_stress` family, the two closest distinct roots of one problem
    /// were 0.094 apart (`uturn`), and no seed that went on to a new root came within 0.03 of an
    /// earlier one (within 0.1, one did). The default, 0.03, drops those seeds 12 % of the
    /// accepted iterations earlier in `nearcoll` plans and 15 % in `uturn` ones. The dense search
    /// keeps 1e-3, where Newton's iterate is a step or two from the root, so that
    /// `seeding_stress` checks the wider basin against the narrow one.
    pub basin: f64,
}

/// The default options' [`SeedOptions::pole_rings`].
const DEFAULT_POLE_RINGS: usize = 6;

/// How close the lines of the two directions must be (11.25 degrees, twice the default grid's row
/// spacing `h`) for the default search to sample its first pole ring; ring `i`, at `h f_i` from
/// the pole (`f_i = 10^(-i/2)`), is sampled while they are closer than `2 h f_(i-1)`.
///
/// Farther apart, the other arc's chord is smooth on the scale of that ring, and the rows outside
/// it seed the roots there. Over 3 000 cases of each `seeding_stress` family, the search with only
/// these rings finds what it finds with all six: every type the 16 times denser search finds, and
/// the same few roots longer than that search's. At half these angles one more `vplane` root in
/// 3 000 cases was longer (0.58 m), at a quarter one in 500. Against all six rings it takes 13 %
/// of the instructions off a plan of the `random` family and 20 % off one of the `uturn` family
/// (BENCHMARKS.md, "Session 7").
pub const RINGS_ANGLE: f64 = 2.0 * PI / DEFAULT_POLAR_ROWS as f64;

/// How far from the U-turn pole ring `i` lies, `h f_i` with `f_i = 10^(-i/2)`, for the uniform row
/// spacing `h`; ring 0 is the last uniform row, a whole spacing away.
fn ring_distance(h: f64, i: usize) -> f64 {
    h * 10f64.powf(-0.5 * i as f64)
}

/// The default options' [`SeedOptions::polar_rows`].
const DEFAULT_POLAR_ROWS: usize = 32;

impl Default for SeedOptions {
    /// 32 x 48 cells (5.6 by 7.5 degrees), a 34-degree U-turn cap at twice the row density, and
    /// six rings down to 0.006 degrees from the U-turn (of which a problem's search takes those it
    /// needs, [`RINGS_ANGLE`]): checked against a grid 16 times finer on
    /// adversarial configurations (near-U-turn families: one difference, of 1e-6 m, in 8000
    /// type-cases; random, just-feasible, planar and vertical families: none in 4000 each).
    fn default() -> Self {
        Self {
            polar_rows: DEFAULT_POLAR_ROWS,
            azimuth_columns: 48,
            cap_rows: 6,
            cap_subdivision: 2,
            pole_rings: DEFAULT_POLE_RINGS,
            max_merit: 0.25,
            max_seeds_per_type: 6,
            near_collinear_seeds_per_type: 5,
            basin: 0.03,
        }
    }
}

impl SeedOptions {
    /// At most how many seeds of each type and chart a problem takes: `max_seeds_per_type`, or
    /// `near_collinear_seeds_per_type` for a `near_collinear` one.
    pub fn seeds_per_type(&self, near_collinear: bool) -> usize {
        if near_collinear { self.near_collinear_seeds_per_type } else { self.max_seeds_per_type }
    }

    /// Three times the density in both angles, every local minimum a seed: the reference that the
    /// near-collinear checks compare with (the tests use it at twice its density again). Until
    /// their seeds were polished with geodesic acceleration, near-collinear problems were searched
    /// at this density, at about 2.5 times the cost of the default search now.
    pub fn near_collinear() -> Self {
        Self {
            polar_rows: 96,
            azimuth_columns: 128,
            cap_rows: 16,
            cap_subdivision: 1,
            pole_rings: 10,
            max_merit: 1.0,
            max_seeds_per_type: 40,
            near_collinear_seeds_per_type: 40,
            basin: 1e-3,
        }
    }
}

/// One polar row of the grid.
#[derive(Debug, Clone, Copy)]
struct Row {
    theta: f64,
    st: f64,
    ct: f64,
    /// `sin(theta / 2)`: the initial chord is `2 r sin(theta / 2)`.
    half_sin: f64,
    /// Number of azimuth columns in this row.
    width: usize,
    /// How far a direction in one of the row's cells can be from the cell's sample (radians):
    /// half its diagonal ([`cell_margin`]), with its sine and cosine.
    margin: f64,
    sin_margin: f64,
    cos_margin: f64,
    /// Index of this row's first cell in a row-major grid of all the rows.
    offset: usize,
}

/// The grid's angles and their sines and cosines, computed once per set of options.
///
/// Every row but the pole has all the columns, although near `x = v1` they are closer in `x` than
/// at the equator: there the initial arc is a full loop (long type) whose plane is free, and its
/// plane angle must be seeded as finely as anywhere (a test case with a near-full-loop root was
/// missed with columns in proportion to the circumference).
#[derive(Debug, Clone)]
pub(crate) struct Tables {
    rows: Vec<Row>,
    /// Index of the first row of the reversed problem's U-turn cap.
    cap_start: usize,
    /// Index of the last row of the reversed problem's cap around its pole.
    loop_cap_end: usize,
    /// The azimuth `b` of each column, shared by every row (the pole uses column 0).
    azimuths: Vec<f64>,
    /// `sin b` and `cos b` of the columns, twice over and a few more ([`wrap`]), so that the AVX2
    /// pass reads a row's wrapped range of columns in order.
    sin_b: Vec<f64>,
    cos_b: Vec<f64>,
}

impl Tables {
    pub fn new(opts: &SeedOptions) -> Self {
        let polar = opts.polar_rows.max(2);
        let h = PI / polar as f64;
        let first_cap_row = polar - opts.cap_rows.clamp(1, polar - 1);
        let split = opts.cap_subdivision.max(1);
        let mut thetas: Vec<f64> = Vec::new();
        let mut cap_start = 0;
        for j in 0..polar {
            if j == first_cap_row {
                cap_start = thetas.len();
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
        Self { rows, cap_start, loop_cap_end, azimuths, sin_b, cos_b }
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
fn cell_span(thetas: &[f64], i: usize) -> (f64, f64) {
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
fn cell_margin(theta: f64, below: f64, above: f64, column: f64) -> f64 {
    if theta == 0.0 {
        return above;
    }
    let widest = if below <= FRAC_PI_2 && above >= FRAC_PI_2 { 1.0 } else { below.sin().max(above.sin()) };
    (theta - below).max(above - theta).hypot(0.5 * column * widest)
}

/// A seed for the closure iteration, in the forward problem's parameters.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Seed {
    pub p: Params,
}

/// `(initial short, final short)` for the four types CSC1..CSC4.
pub(crate) const TYPE_SIGNS: [(bool, bool); 4] = [(true, true), (true, false), (false, true), (false, false)];

/// The same as `(s1, s2)` of the closure equation: `+1` short, `-1` long.
const TYPE_SIGN_VALUES: [(f64, f64); 4] = [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)];

/// The displacement of a *short* arc turning from `v` to `x`, its turn angle `t` and its in-plane
/// normal (towards the centre), found from `x` alone. A long arc has displacement `-chord`, angle
/// `2 pi - t` and normal `-n`.
///
/// At `x = v` the plane is free and the least inclined one (`basis.e1`) is used; at `x = -v` it is
/// undefined and `basis.e1` is used too (the arc-angle charts cover that neighbourhood properly).
#[inline]
fn short_chord(basis: &ArcBasis, frame: &Frame, x: &Vector3<f64>) -> Vector3<f64> {
    let v = &basis.v;
    let c = v.dot(x).clamp(-1.0, 1.0);
    let rej = x - v * c;
    let s2 = rej.norm_squared();
    if s2 < 1e-24 {
        let r = frame.vehicle.radius(sin_inclination(&v.cross(&basis.e1)));
        return basis.e1 * ((1.0 - c) * r);
    }
    let inv = 1.0 / s2.sqrt();
    // The plane normal v x n = (v x x) / |rej|; only its horizontal part matters.
    let ux = v.y * x.z - v.z * x.y;
    let uy = v.z * x.x - v.x * x.z;
    let sin_psi = ((ux * ux + uy * uy).sqrt() * inv).min(1.0);
    let r = frame.vehicle.radius(sin_psi);
    // r [sin t v + (1 - cos t) n] with sin t = |rej| and n = rej / |rej|.
    (v * (s2 * inv) + rej * ((1.0 - c) * inv)) * r
}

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
    ((basis.v * s + n * (1.0 - c)) * r, atan2_seed(s, c), n)
}

/// The short chords of both arcs at grid point `x = cos t v1 + sin t n1`: the initial arc's in
/// arc-angle form (exact even on the U-turn row `t = pi`), the final arc's from `x` (its chord
/// `Xf - P2 = r2 tan(t2/2)(x + v2)` has the initial arc's form).
#[inline]
fn chords(
    frame: &Frame,
    x: &Vector3<f64>,
    st: f64,
    ct: f64,
    n1: &Vector3<f64>,
    r1: f64,
) -> (Vector3<f64>, Vector3<f64>) {
    ((frame.b1.v * st + n1 * (1.0 - ct)) * r1, short_chord(&frame.b2, frame, x))
}

/// Cells whose merits [`merits_of`] computes side by side.
const LANES: usize = 4;

/// What the merit of a cell needs of the frame, component by component.
struct MeritConstants {
    v1: [f64; 3],
    e1: [f64; 3],
    e2: [f64; 3],
    v2: [f64; 3],
    d: [f64; 3],
    /// The final chord at `x = +-v2` is `(1 - cos t2) r e1` of the final basis, with `r` the radius
    /// of its least inclined plane: `e1` times this radius.
    degenerate_chord: [f64; 3],
    law: crate::model::RadiusLaw,
}

impl MeritConstants {
    fn new(frame: &Frame) -> Self {
        let a = |v: &Vector3<f64>| [v.x, v.y, v.z];
        let b2 = &frame.b2;
        let r = frame.vehicle.radius(sin_inclination(&b2.v.cross(&b2.e1)));
        Self {
            v1: a(&frame.b1.v),
            e1: a(&frame.b1.e1),
            e2: a(&frame.b1.e2),
            v2: a(&b2.v),
            d: a(&frame.d),
            degenerate_chord: a(&(b2.e1 * r)),
            law: frame.vehicle,
        }
    }
}

/// [`LANES`] cells: polar and azimuth sines and cosines, and the initial arc's radius.
#[derive(Default)]
struct CellLanes {
    st: [f64; LANES],
    ct: [f64; LANES],
    sb: [f64; LANES],
    cb: [f64; LANES],
    r1: [f64; LANES],
}

/// `[f(0), .., f(LANES - 1)]`: one step of [`merits_of`] for every lane.
#[inline(always)]
fn lanes(f: impl Fn(usize) -> f64) -> [f64; LANES] {
    // Spelt out rather than `std::array::from_fn`, whose helpers the compiler does not always
    // inline: each step must stay one vector instruction inside the AVX2 build.
    const _: () = assert!(LANES == 4);
    [f(0), f(1), f(2), f(3)]
}

/// `[f(0), f(1), f(2)]`: the three components of a vector of lanes.
#[inline(always)]
fn components(f: impl Fn(usize) -> [f64; LANES]) -> [[f64; LANES]; 3] {
    [f(0), f(1), f(2)]
}

/// The four types' merits of [`LANES`] cells: [`chords`] and the merit, one lane per cell, each
/// step for all lanes at once.
#[inline(always)]
fn merits_of(k: &MeritConstants, c: &CellLanes) -> [[f32; 4]; LANES] {
    // n1 = cos b e1 + sin b e2; x = cos t v1 + sin t n1; d1 = r1 [sin t v1 + (1 - cos t) n1].
    let n = components(|i| lanes(|l| k.e1[i] * c.cb[l] + k.e2[i] * c.sb[l]));
    let x = components(|i| lanes(|l| k.v1[i] * c.ct[l] + n[i][l] * c.st[l]));
    let d1 = components(|i| lanes(|l| (k.v1[i] * c.st[l] + n[i][l] * (1.0 - c.ct[l])) * c.r1[l]));
    // The final arc's short chord from v2 to x, as `short_chord`.
    let v = &k.v2;
    let cos2 = lanes(|l| (v[0] * x[0][l] + v[1] * x[1][l] + v[2] * x[2][l]).clamp(-1.0, 1.0));
    let rej = components(|i| lanes(|l| x[i][l] - v[i] * cos2[l]));
    let s2 = lanes(|l| rej[0][l] * rej[0][l] + rej[1][l] * rej[1][l] + rej[2][l] * rej[2][l]);
    let inv = lanes(|l| 1.0 / s2[l].sqrt());
    let ux = lanes(|l| v[1] * x[2][l] - v[2] * x[1][l]);
    let uy = lanes(|l| v[2] * x[0][l] - v[0] * x[2][l]);
    let sin_psi = lanes(|l| ((ux[l] * ux[l] + uy[l] * uy[l]).sqrt() * inv[l]).min(1.0));
    let r2 = lanes(|l| k.law.radius(sin_psi[l]));
    let d2 = components(|i| {
        lanes(|l| {
            let chord = (v[i] * (s2[l] * inv[l]) + rej[i][l] * ((1.0 - cos2[l]) * inv[l])) * r2[l];
            if s2[l] < 1e-24 { k.degenerate_chord[i] * (1.0 - cos2[l]) } else { chord }
        })
    });
    let mut out = [[0.0f32; 4]; LANES];
    for (t, (s1, s2)) in TYPE_SIGN_VALUES.iter().enumerate() {
        let w = components(|i| lanes(|l| k.d[i] - d1[i][l] * *s1 - d2[i][l] * *s2));
        let along = lanes(|l| w[0][l] * x[0][l] + w[1][l] * x[1][l] + w[2][l] * x[2][l]);
        let norm2 = lanes(|l| w[0][l] * w[0][l] + w[1][l] * w[1][l] + w[2][l] * w[2][l]);
        for l in 0..LANES {
            let m = (1.0 - along[l] * along[l] / norm2[l]) as f32;
            out[l][t] = if along[l] > 0.0 { m } else { f32::INFINITY };
        }
    }
    out
}

/// [`merits_of`] in AVX2 instructions, written out, for cells whose polar and azimuth sines and
/// cosines and initial radius are the lanes of `st`, `ct`, `sb`, `cb` and `r1`: the four types'
/// merits of each cell, one vector per cell. The compiler vectorises the portable lanes' products
/// and quotients, but not their square roots, minima and clamps, which stayed four scalar
/// instructions each. The same IEEE operations in the same order (no fused multiply-add), so the
/// same bits; the tests of the cell merits compare the two.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn merits_avx2(
    k: &MeritConstants,
    [st, ct, sb, cb, r1]: [std::arch::x86_64::__m256d; 5],
) -> [std::arch::x86_64::__m128; LANES] {
    use std::arch::x86_64::*;
    const _: () = assert!(LANES == 4);
    let splat = |a: f64| _mm256_set1_pd(a);
    let (mul, add, sub) = (_mm256_mul_pd, _mm256_add_pd, _mm256_sub_pd);
    let one = splat(1.0);
    let one_minus_ct = sub(one, ct);
    // Loops rather than `array::map`: the compiler did not always inline a `map`'s closure here,
    // and then every vector went through memory (40 % more instructions a plan).
    let [mut x, mut d1, mut v, mut d] = [[one; 3]; 4];
    for i in 0..3 {
        let n = add(mul(splat(k.e1[i]), cb), mul(splat(k.e2[i]), sb));
        x[i] = add(mul(splat(k.v1[i]), ct), mul(n, st));
        d1[i] = mul(add(mul(splat(k.v1[i]), st), mul(n, one_minus_ct)), r1);
        (v[i], d[i]) = (splat(k.v2[i]), splat(k.d[i]));
    }
    let dot =
        |a: &[__m256d; 3], b: &[__m256d; 3]| add(add(mul(a[0], b[0]), mul(a[1], b[1])), mul(a[2], b[2]));
    // `clamp(-1, 1)`: `max(-1, q)` and `min(1, q)` return `q` where it is NaN, as `clamp` does.
    let cos2 = _mm256_min_pd(one, _mm256_max_pd(splat(-1.0), dot(&v, &x)));
    let mut rej = [one; 3];
    for i in 0..3 {
        rej[i] = sub(x[i], mul(v[i], cos2));
    }
    let s2 = dot(&rej, &rej);
    let inv = _mm256_div_pd(one, _mm256_sqrt_pd(s2));
    let ux = sub(mul(v[1], x[2]), mul(v[2], x[1]));
    let uy = sub(mul(v[2], x[0]), mul(v[0], x[2]));
    // `f64::min(q, 1)` is 1 where `q` is NaN; so is `min(q, 1)` here.
    let sin_psi = _mm256_min_pd(mul(_mm256_sqrt_pd(add(mul(ux, ux), mul(uy, uy))), inv), one);
    let (law_c, law_m) = k.law.coefficients();
    let r2 = mul(splat(law_c), add(sin_psi, _mm256_sqrt_pd(add(splat(law_m), mul(sin_psi, sin_psi)))));
    let one_minus_cos2 = sub(one, cos2);
    let degenerate = _mm256_cmp_pd::<_CMP_LT_OQ>(s2, splat(1e-24));
    let mut d2 = [one; 3];
    for i in 0..3 {
        let chord = mul(add(mul(v[i], mul(s2, inv)), mul(rej[i], mul(one_minus_cos2, inv))), r2);
        d2[i] = _mm256_blendv_pd(chord, mul(splat(k.degenerate_chord[i]), one_minus_cos2), degenerate);
    }
    let infinite = splat(f64::INFINITY);
    let mut types = [_mm_setzero_ps(); 4];
    for (merits, &(s1, s2)) in types.iter_mut().zip(&TYPE_SIGN_VALUES) {
        // `d - d1 s1 - d2 s2` with `s = +-1`: the products are exact, and `a - (-b)` is `a + b`.
        let mut w = [one; 3];
        for i in 0..3 {
            let partial = if s1 > 0.0 { sub(d[i], d1[i]) } else { add(d[i], d1[i]) };
            w[i] = if s2 > 0.0 { sub(partial, d2[i]) } else { add(partial, d2[i]) };
        }
        let along = dot(&w, &x);
        let merit = sub(one, _mm256_div_pd(mul(along, along), dot(&w, &w)));
        let ahead = _mm256_cmp_pd::<_CMP_GT_OQ>(along, _mm256_setzero_pd());
        *merits = _mm256_cvtpd_ps(_mm256_blendv_pd(infinite, merit, ahead));
    }
    // Lanes are cells, one vector per type: transpose to one vector per cell.
    let (lo01, hi01) = (_mm_unpacklo_ps(types[0], types[1]), _mm_unpackhi_ps(types[0], types[1]));
    let (lo23, hi23) = (_mm_unpacklo_ps(types[2], types[3]), _mm_unpackhi_ps(types[2], types[3]));
    [
        _mm_movelh_ps(lo01, lo23),
        _mm_movehl_ps(lo23, lo01),
        _mm_movelh_ps(hi01, hi23),
        _mm_movehl_ps(hi23, hi01),
    ]
}

/// The angle `b` at which `n(b)` of `basis` points along `n` (any vector normal to its `v`), to
/// within `3e-9` radians ([`atan2_seed`]): a seed's plane angle.
#[inline]
fn seed_angle_of(basis: &ArcBasis, n: &Vector3<f64>) -> f64 {
    atan2_seed(n.dot(&basis.e2), n.dot(&basis.e1))
}

/// Parameters `(a, b)` of an initial-type arc (`short` or long) ending with tangent `x`.
fn initial_arc_params(basis: &ArcBasis, frame: &Frame, x: &Vector3<f64>, short: bool) -> (f64, f64) {
    let (_, t, n) = short_arc_from_tangent(basis, frame, x);
    if short { (t, seed_angle_of(basis, &n)) } else { (TAU - t, seed_angle_of(basis, &(-n))) }
}

/// Parameters `(a, b)` of a final arc starting with tangent `x`.
///
/// The short final arc's chord `Xf - P2 = r2 tan(t2/2)(x + v2)` has the same form as the initial
/// arc's, but its centre lies on the other side: `n2 = -n`.
fn final_arc_params(basis: &ArcBasis, frame: &Frame, x: &Vector3<f64>, short: bool) -> (f64, f64) {
    let (_, t, n) = short_arc_from_tangent(basis, frame, x);
    if short { (t, seed_angle_of(basis, &(-n))) } else { (TAU - t, seed_angle_of(basis, &n)) }
}

/// Which part of the sphere a search covers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Chart {
    /// The whole sphere about `v1` of the forward problem.
    Forward,
    /// The cap of the reversed problem's polar rows nearest its U-turn (`x` near `-v2`), mapped
    /// back to forward parameters.
    ReversedCap,
    /// The cap of the reversed problem's polar rows nearest its pole (`x` near `v2`, where a long
    /// final arc is almost a full loop whose plane the final arc's own chart must seed), mapped
    /// back to forward parameters.
    ReversedLoopCap,
}

/// Seeds of all four types from one chart of `frame`, at most `cap` of each ([`Cone::pick_seeds`]);
/// `forward` is the problem the seeds are for
/// (the same as `frame` for [`Chart::Forward`]; for the reversed charts `frame` is the reversed
/// problem's).
///
/// The search runs in stages, each below with its own function:
/// 1. [`Cone::new`]: the chart's rows whose circle of directions can reach the cone that holds
///    every root;
/// 2. [`CellBound::row`]: within them, the cells that the cone bounds (per row, then per cell)
///    cannot exclude;
/// 3. [`Cone::cell_merits`]: the four types' merits at those cells (where the processor has AVX2,
///    stages 2 and 3 are one pass, [`CellBound::row_avx2`]);
/// 4. [`Grid::minima`]: which cells are local minima of which types;
/// 5. [`Cone::pick_seeds`]: the best minima of each type as closure parameters of the forward
///    problem.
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

/// One chart's search region: the rows that can reach the cone of directions holding every
/// root, and what the cell tests need of the frame.
struct Cone<'a> {
    frame: &'a Frame,
    tables: &'a Tables,
    grid: Grid<'a>,
    /// `|D|` and `D / |D|` (units of `r_v`).
    dist: f64,
    dhat: Vector3<f64>,
    /// `sin` and `cos` of the cone's half-angle (each row widens it by its cells' margin).
    sin_half: f64,
    cos_half: f64,
}

impl<'a> Cone<'a> {
    /// The rows of `chart` that can reach the cone, or `None` if none can.
    ///
    /// A root's `x` is within `asin(4 r_v / |D|)` of `D`; widened by the margin of a row's cells,
    /// the cell of a root at the cone's edge is still sampled. A row at polar angle `t` is at least
    /// `|t - g|` from `D`, with `g` the angle between `v1` and `D`: rows farther than the cone are
    /// skipped whole (those before the first row that reaches it and after the last).
    fn new(frame: &'a Frame, chart: Chart, tables: &'a Tables) -> Option<Self> {
        let rows = &tables.rows;
        let (first_row, last_row) = match chart {
            Chart::Forward => (0, rows.len() - 1),
            Chart::ReversedCap => (tables.cap_start, rows.len() - 1),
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
    fn normal(&self, c: usize) -> Vector3<f64> {
        let (sb, cb) = (self.tables.sin_b[c], self.tables.cos_b[c]);
        self.frame.b1.e1 * cb + self.frame.b1.e2 * sb
    }

    /// The initial arc's radius (units of `r_v`) in the column with `sin b = sb` and `cos b = cb`:
    /// the radius law of the plane with normal `u(b) = v x n(b) = cos b e2 - sin b e1`.
    #[inline(always)]
    fn radius_at(&self, sb: f64, cb: f64) -> f64 {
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
    fn sample_cells(&self, scratch: &mut Scratch) {
        #[cfg(target_arch = "x86_64")]
        if let Some(avx2) = Avx2::detect() {
            // SAFETY: an `Avx2` exists only where the processor has AVX2.
            unsafe { self.sample_cells_avx2(avx2, scratch) };
            return;
        }
        self.sample_cells_portable(scratch);
    }

    /// [`Cone::sample_cells`] without AVX2: stage 2, then stage 3.
    fn sample_cells_portable(&self, scratch: &mut Scratch) {
        self.sample_cells_with(scratch, |bound, row, columns, range, out| {
            bound.row(row, columns, range, out.runs, out.cells)
        });
        self.cell_merits(scratch);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn sample_cells_avx2(&self, _avx2: Avx2, scratch: &mut Scratch) {
        let constants = MeritConstants::new(self.frame);
        self.sample_cells_with(scratch, |bound, row, columns, range, out| {
            bound.row_avx2(row, columns, range, out.runs, out.merit, &constants)
        });
    }

    /// Stage 2 with `cells_of_row` for the cells of each row, [`CellBound::row`] or
    /// [`CellBound::row_avx2`] (which is given the merit grid).
    #[inline(always)]
    fn sample_cells_with(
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
    fn cell_merits(&self, scratch: &mut Scratch) {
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

    /// Stage 5: for each type, the local minima with merit at most `opts.max_merit`, best first,
    /// at most `cap` ([`SeedOptions::seeds_per_type`]), as closure parameters of the `forward`
    /// problem into `out`.
    fn pick_seeds(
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

/// What [`Cone::sample_cells`] needs of each azimuth column of a chart, tabulated twice over
/// (and a few more, [`wrap`]), so that a row's range of columns, which may wrap past the last,
/// reads them in order, [`LANES`] at a time.
#[derive(Default)]
struct Columns {
    /// The part of `x . D` (`D` a unit vector) that depends on the azimuth.
    d: Vec<f64>,
    /// The part of `x . v2` that depends on the azimuth.
    v2: Vec<f64>,
    /// The initial arc's radius bound over a cell (`r1 / r_v`, by which the row's offset bound is
    /// multiplied): `min(r1 + half a column, 1)`.
    radius_bound: Vec<f64>,
    /// The initial arc's radius (`r / r_v`).
    radius: Vec<f64>,
}

impl Columns {
    /// The tables of the columns with `sin b` and `cos b` in `sin` and `cos`, from
    /// `[d, v2, radius_bound, radius]` of each: one loop over the columns, which the compiler vectorises.
    #[inline(always)]
    fn fill(&mut self, sin: &[f64], cos: &[f64], column: impl Fn(f64, f64) -> [f64; 4]) {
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

/// The column of a row of `cols` columns at unwrapped index `kk` (below `2 cols`, [`wrap`]).
#[inline(always)]
fn column(kk: usize, cols: usize) -> usize {
    if kk >= cols { kk - cols } else { kk }
}

/// `table` of a row's columns followed by itself and by its first [`LANES`] entries (or all, if
/// fewer): a range of columns starting in the row and shorter than it can be read in order, and
/// [`LANES`] at a time from any of them.
fn wrap(table: &mut Vec<f64>) {
    let cols = table.len();
    table.extend_from_within(..);
    table.extend_from_within(..LANES.min(cols));
}

/// What the per-cell bound of [`Cone::sample_cells`] needs of the chart.
struct CellBound<'a> {
    /// [`Tables`]' `sin b` and `cos b` of the columns, wrapped as [`Columns`] (for the merits of
    /// [`CellBound::row_avx2`]).
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    sb: &'a [f64],
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    cb: &'a [f64],
    /// `1 / |D|` (units of `r_v`).
    inv_dist: f64,
}

/// What the per-cell bound needs of a row.
struct RowBound {
    j: usize,
    /// Index of the row's first cell in the grid.
    offset: usize,
    cols: usize,
    /// `sin t` and `cos t`.
    st: f64,
    ct: f64,
    /// The parts of `x . D` and `x . v2` that depend on the polar angle.
    d: f64,
    v2: f64,
    /// The bound of the initial arc's offset `r1 (1 - cos t1)` over the row's cells, over `r1`
    /// (units of `r_v`).
    lateral1: f64,
    /// `cos` of the cone's half-angle widened by the row's cell margin.
    cos_limit: f64,
    /// The row's cell margin ([`Row::margin`]), its sine and its cosine squared.
    margin: f64,
    sin_margin: f64,
    cos_margin_squared: f64,
}

impl RowBound {
    /// The run of the row's columns `first..=last` (unwrapped).
    #[inline(always)]
    fn run(&self, first: usize, last: usize) -> Run {
        Run { j: self.j, offset: self.offset, cols: self.cols, first, len: last + 1 - first }
    }
}

/// The sampled cells of one row: its columns from the first sampled to the last, in the order
/// visited, unwrapped as in [`Columns`] (`first + len` may pass the row's width, never by a whole
/// row). The cells between them that the bounds skipped keep their infinite merits; in a row
/// the sampled cells are nearly contiguous (on the reference fixture 120 cells a plan in runs
/// of 125).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Run {
    j: usize,
    /// Index of the row's first cell in the grid.
    offset: usize,
    cols: usize,
    first: usize,
    len: usize,
}

impl Run {
    /// The grid indices of the run's cells: one range, or two where it wraps past the row's
    /// last column.
    fn segments(self) -> [std::ops::Range<usize>; 2] {
        let end = self.first + self.len;
        let wrapped = end.saturating_sub(self.cols);
        [
            self.offset + self.first.min(self.cols)..self.offset + end.min(self.cols),
            self.offset..self.offset + wrapped,
        ]
    }

    /// `(column, index in the grid)` of each cell of the run, in order.
    #[inline(always)]
    fn cells(self) -> impl Iterator<Item = (usize, usize)> {
        (self.first..self.first + self.len).map(move |kk| {
            let k = column(kk, self.cols);
            (k, self.offset + k)
        })
    }
}

/// Where the cells of a row go: [`Scratch`]'s runs, cells and merits.
struct Sampling<'s> {
    runs: &'s mut Vec<Run>,
    cells: &'s mut Vec<(usize, usize, usize)>,
    merit: &'s mut [[f32; 4]],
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
    fn keeps(&self, row: &RowBound, col_d: f64, col_v2: f64, col_radius_bound: f64) -> bool {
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
    fn row(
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
    fn row_avx2(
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
fn lateral(chord: f64) -> f64 {
    let c = chord.min(2.0);
    c * c * 0.5
}

/// An upper bound of `acos(q)` for `q` in `[-1, 1]`, within 1e-4 of it: Abramowitz and Stegun
/// 4.4.45 (error at most 6.7e-5), widened by that error. The column range it sets only needs to
/// cover the cells that qualify, and a row's range costs a libm call less this way.
#[inline]
fn acos_upper(q: f64) -> f64 {
    let a = q.abs();
    let poly =
        (1.0 - a).max(0.0).sqrt() * (1.570_728_8 + a * (-0.212_114_4 + a * (0.074_261 - a * 0.018_729_3)));
    let acos_a = poly + 6.8e-5;
    if q >= 0.0 { acos_a } else { PI - acos_a + 1.36e-4 }
}

/// `floor(x)` for `|x|` far below `2^52`, without a libm call (SSE2 has no rounding instruction).
#[inline]
fn floor_small(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x { t - 1 } else { t }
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

/// Buffers of [`seeds`], kept per thread between plans.
#[derive(Default)]
struct Scratch {
    /// The merit grid ([`Grid`]), all infinite between searches.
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

/// Layout of the merit grid: every row of the tables (of varying width), row after row, the four
/// types side by side in each cell; the search uses rows `lo..rows.len()`, and cells it does not
/// sample (outside the cone) stay infinite.
struct Grid<'a> {
    rows: &'a [Row],
    lo: usize,
}

impl Grid<'_> {
    /// Cells up to the end of the last row searched.
    fn cells(&self) -> usize {
        let last = self.rows[self.rows.len() - 1];
        last.offset + last.width
    }

    #[inline]
    fn index(&self, j: usize, k: usize) -> usize {
        self.rows[j].offset + k
    }

    /// Stage 4: the cells of the `runs` that are a local minimum of some type
    /// ([`Grid::local_minima`]), into `minima`, in the order sampled. A cell the bounds skipped
    /// between sampled ones is infinite, and a minimum only of types whose merit is infinite,
    /// which [`Cone::pick_seeds`] never takes.
    ///
    /// Where the processor has AVX2 (checked at run time), two neighbouring cells of a row away
    /// from its ends and from the first and last rows are compared with their neighbours at once
    /// ([`Grid::pair_minima_avx2`]): their merits and each neighbour's are eight consecutive
    /// values of the grid. The comparisons are the same, so are the minima.
    fn minima(&self, merit: &[[f32; 4]], runs: &[Run], minima: &mut Vec<(usize, usize, usize, u8)>) {
        minima.clear();
        #[cfg(target_arch = "x86_64")]
        if let Some(avx2) = Avx2::detect() {
            // SAFETY: an `Avx2` exists only where the processor has AVX2.
            unsafe { self.minima_avx2(avx2, merit, runs, minima) };
            return;
        }
        for run in runs {
            for (k, index) in run.cells() {
                let bits = self.local_minima(merit, run.j, k, index);
                if bits != 0 {
                    minima.push((run.j, k, index, bits));
                }
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn minima_avx2(
        &self,
        _avx2: Avx2,
        merit: &[[f32; 4]],
        runs: &[Run],
        minima: &mut Vec<(usize, usize, usize, u8)>,
    ) {
        let hi = self.rows.len() - 1;
        for &Run { j, offset, cols, first, len } in runs {
            // Rows whose neighbours above and below are whole rows: not the pole's, not the last.
            let inner_row = j >= 2 && j < hi;
            let (mut kk, end) = (first, first + len);
            while kk < end {
                let k = column(kk, cols);
                let index = offset + k;
                // Both cells and all their neighbours in the row's interior: no wrapping.
                // A run's last cell is paired with the next cell of its row too; that one's bits
                // are not taken.
                if inner_row && k >= 1 && k + 2 < cols {
                    let bits = self.pair_minima_avx2(merit, index, cols);
                    let second = if kk + 1 < end { bits >> 4 } else { 0 };
                    for (cell, bits) in [(0, bits & 0b1111), (1, second)] {
                        if bits != 0 {
                            minima.push((j, k + cell, index + cell, bits));
                        }
                    }
                    kk += 2;
                } else {
                    let bits = self.local_minima(merit, j, k, index);
                    if bits != 0 {
                        minima.push((j, k, index, bits));
                    }
                    kk += 1;
                }
            }
        }
    }

    /// [`Grid::local_minima`] of the cells at `index` and `index + 1`, neighbours in a row of
    /// `cols` columns, neither at its ends nor in the first, second or last row: bits 0-3 for the
    /// first cell, 4-7 for the second.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn pair_minima_avx2(&self, merit: &[[f32; 4]], index: usize, cols: usize) -> u8 {
        use std::arch::x86_64::*;
        assert!(
            index > cols && index + cols + 2 < merit.len(),
            "cell {index} of {} in rows of {cols}",
            merit.len()
        );
        let base = merit.as_ptr().cast::<f32>();
        // SAFETY: every cell read, index - cols - 1 to index + cols + 2, is in the grid (checked
        // above), and a cell is four f32 followed by the next cell's.
        let pair = |cell: usize| unsafe { _mm256_loadu_ps(base.add(4 * cell)) };
        let m = pair(index);
        let (up, down) = (index - cols, index + cols);
        // Earlier cells (left, and the row above) must be larger, later ones no smaller. Most cells
        // are beaten in their own row already: those two first. (Loops, as in `merits_avx2`.)
        let mut all = _mm256_and_ps(
            _mm256_cmp_ps::<_CMP_GT_OQ>(pair(index - 1), m),
            _mm256_cmp_ps::<_CMP_GE_OQ>(pair(index + 1), m),
        );
        if _mm256_movemask_ps(all) == 0 {
            return 0;
        }
        for i in [up - 1, up, up + 1] {
            all = _mm256_and_ps(all, _mm256_cmp_ps::<_CMP_GT_OQ>(pair(i), m));
        }
        for i in [down - 1, down, down + 1] {
            all = _mm256_and_ps(all, _mm256_cmp_ps::<_CMP_GE_OQ>(pair(i), m));
        }
        _mm256_movemask_ps(all) as u8
    }

    /// For each of the four types, whether cell `(j, k)` (at `index`) is no worse than every
    /// sampled neighbour (the azimuth wraps around; the pole is adjacent to every cell of row 1):
    /// bit `t` is set where it is a minimum of type `t`. Ties go to the earlier cell, so a flat
    /// plateau yields one seed rather than many. The four types are compared side by side
    /// ([`not_beaten`]).
    ///
    /// Every row but the pole (row 0, one cell, just before row 1) has the same width, so the
    /// neighbours in the rows above and below are one width away.
    fn local_minima(&self, merit: &[[f32; 4]], j: usize, k: usize, index: usize) -> u8 {
        let m = &merit[index];
        // A neighbour beats (j, k) if it is smaller, or equal and earlier in row-major order.
        let compare =
            |minimum: &mut u8, i: usize, earlier: bool| *minimum &= not_beaten(&merit[i], m, earlier);
        let mut minimum = 0b1111;
        let hi = self.rows.len() - 1;
        if j == 0 {
            if hi >= 1 {
                for kk in 0..self.rows[1].width {
                    compare(&mut minimum, self.index(1, kk), false);
                }
            }
            return minimum;
        }
        let cols = self.rows[j].width;
        let row_start = index - k;
        let left = if k == 0 { cols - 1 } else { k - 1 };
        let right = if k + 1 == cols { 0 } else { k + 1 };
        compare(&mut minimum, row_start + left, left < k);
        compare(&mut minimum, row_start + right, right < k);
        // Most cells are beaten in their own row for every type already.
        if minimum == 0 {
            return minimum;
        }
        if j > self.lo {
            if j == 1 {
                // The pole cell, just before row 1.
                compare(&mut minimum, row_start - 1, true);
            } else {
                let up = row_start - cols;
                for kk in [left, k, right] {
                    compare(&mut minimum, up + kk, true);
                }
            }
        }
        if j < hi {
            let down = row_start + cols;
            for kk in [left, k, right] {
                compare(&mut minimum, down + kk, false);
            }
        }
        minimum
    }
}

/// Bit `t` set where `other`'s merit of type `t` does not beat `m`'s: is larger, or, unless
/// `other` comes `earlier`, equal. (Merits are never NaN: infinite where not sampled, else in
/// `[0, 1]`.) On x86-64 one SSE comparison of the four types; elsewhere [`not_beaten_by_type`].
#[inline(always)]
fn not_beaten(other: &[f32; 4], m: &[f32; 4], earlier: bool) -> u8 {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_cmpge_ps, _mm_cmpgt_ps, _mm_loadu_ps, _mm_movemask_ps};
        // SAFETY: SSE is part of x86-64 (every build enables it), and each load reads the four
        // f32 of a `[f32; 4]`.
        unsafe {
            let (o, m) = (_mm_loadu_ps(other.as_ptr()), _mm_loadu_ps(m.as_ptr()));
            let not_beaten = if earlier { _mm_cmpgt_ps(o, m) } else { _mm_cmpge_ps(o, m) };
            _mm_movemask_ps(not_beaten) as u8
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    not_beaten_by_type(other, m, earlier)
}

/// [`not_beaten`], type by type.
#[cfg(any(test, not(target_arch = "x86_64")))]
fn not_beaten_by_type(other: &[f32; 4], m: &[f32; 4], earlier: bool) -> u8 {
    (0..4).fold(0, |bits, t| {
        let kept = if earlier { other[t] > m[t] } else { other[t] >= m[t] };
        bits | u8::from(kept) << t
    })
}

fn type_index(short1: bool, short2: bool) -> usize {
    TYPE_SIGNS.iter().position(|s| *s == (short1, short2)).expect("four types")
}

#[cfg(test)]
mod tests {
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

    #[test]
    fn one_comparison_of_the_four_types_is_four_comparisons() {
        let values = [0.0, 1e-7, 0.25, 0.25, 1.0, f32::INFINITY];
        let mut cases = 0;
        for a in values {
            for b in values {
                for earlier in [false, true] {
                    let other = [a, b, a, f32::INFINITY];
                    let m = [b, b, 0.25, a];
                    assert_eq!(
                        not_beaten(&other, &m, earlier),
                        not_beaten_by_type(&other, &m, earlier),
                        "{other:?} against {m:?}, earlier {earlier}"
                    );
                    cases += 1;
                }
            }
        }
        assert_eq!(cases, 72);
    }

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
