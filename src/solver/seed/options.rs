//! The seeding search's options: how densely it samples the tangent sphere, how many seeds it
//! keeps, and when a seed's polishing stops as a duplicate. Every default is a measured trade
//! between the cost of a plan and the roots a 16 times denser search finds
//! (`examples/seeding_stress.rs`); the doc of each field says which measurement set it.

use std::f64::consts::PI;

/// How densely the seeding search samples the tangent sphere, how many seeds it keeps, and when
/// a seed's polishing stops as a duplicate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeedOptions {
    /// Uniform polar rows over `[0, pi]` about `v1` (row 0 is the pole `x = v1`).
    pub polar_rows: usize,
    /// Azimuth columns over `[0, 2 pi)`.
    pub azimuth_columns: usize,
    /// Uniform rows of the polar cap around a U-turn, subdivided `cap_subdivision` times in both
    /// charts.
    pub cap_rows: usize,
    /// Uniform rows nearest the U-turn pole that the reversed problem's search covers (with their
    /// subdivision where they are in the cap, and the pole rings): the chart about `x = -v2`, where
    /// the final arc's plane turns faster with `x` than the forward chart's cells resolve.
    ///
    /// Most of what it seeds the forward chart has found already: over the reference fixture at 6
    /// rows (34 degrees) it ran in 144 of 401 plans, where its seeding cost 26 K instructions (the
    /// forward chart's, 23 K), and of its 519 seeds 9 ended at a root not found before. At 4 rows
    /// (22.5 degrees) the search finds the same roots over 3 000 cases of every `seeding_stress`
    /// family, at the dense density and at twice it (0 lost; the same 9 and 10 cases longer than
    /// the dense search as at 6), and a fixture plan takes 5 % fewer instructions. At 3 rows a
    /// `vplane` root in 3 000 was 82 m longer and a `nearcoll5` one 6.9 m; with no reversed cap,
    /// six roots in 500 (up to 58 m).
    pub reversed_cap_rows: usize,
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
pub(super) const DEFAULT_POLE_RINGS: usize = 6;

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
/// (BENCHMARKS.md, the log at `RINGS_ANGLE`).
pub const RINGS_ANGLE: f64 = 2.0 * PI / DEFAULT_POLAR_ROWS as f64;

/// How far from the U-turn pole ring `i` lies, `h f_i` with `f_i = 10^(-i/2)`, for the uniform row
/// spacing `h`; ring 0 is the last uniform row, a whole spacing away.
pub(super) fn ring_distance(h: f64, i: usize) -> f64 {
    h * 10f64.powf(-0.5 * i as f64)
}

/// The default options' [`SeedOptions::polar_rows`].
pub(super) const DEFAULT_POLAR_ROWS: usize = 32;

impl Default for SeedOptions {
    /// 32 x 48 cells (5.6 by 7.5 degrees), a 34-degree U-turn cap at twice the row density (the
    /// reversed problem's search covers its 22.5 degrees nearest the pole), and
    /// six rings down to 0.006 degrees from the U-turn (of which a problem's search takes those it
    /// needs, [`RINGS_ANGLE`]): checked against a grid 16 times finer on
    /// adversarial configurations (near-U-turn families: one difference, of 1e-6 m, in 8000
    /// type-cases; random, just-feasible, planar and vertical families: none in 4000 each).
    fn default() -> Self {
        Self {
            polar_rows: DEFAULT_POLAR_ROWS,
            azimuth_columns: 48,
            cap_rows: 6,
            reversed_cap_rows: 4,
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

    /// These options with `scale` times the rows and columns in each angle, the U-turn caps
    /// covering as many degrees as before: the dense references of the tests and of
    /// `seeding_stress` at twice their density.
    pub fn denser(self, scale: usize) -> Self {
        Self {
            polar_rows: self.polar_rows * scale,
            azimuth_columns: self.azimuth_columns * scale,
            cap_rows: self.cap_rows * scale,
            reversed_cap_rows: self.reversed_cap_rows * scale,
            ..self
        }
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
            reversed_cap_rows: 16,
            cap_subdivision: 1,
            pole_rings: 10,
            max_merit: 1.0,
            max_seeds_per_type: 40,
            near_collinear_seeds_per_type: 40,
            basin: 1e-3,
        }
    }
}
