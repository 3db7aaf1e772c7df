//! The grid of flight times the wind search scans ([`super::plan_in_wind`], steps 1 and 2): the
//! bracket of `T`, how many steps cover it, and where the steps are cut finer because the
//! virtual goal comes close to the start.

use nalgebra::Vector3;

use crate::model::{Problem, Wind};

/// The fewest intervals of the scan over the bracket of `T` ([`scan_steps`]).
pub const SCAN_STEPS: usize = 48;

/// How far, in `r_v`, the virtual goal may move between two scanned `T` ([`scan_steps`]).
pub const GOAL_STEP: f64 = 0.7;

/// The most intervals of a scan ([`scan_steps`]), reached only in a wind within a few parts in a
/// thousand of the airspeed, where the bracket grows without bound.
pub const MAX_SCAN_STEPS: usize = 100_000;

/// Of the scanned `T`, every this many is planned in full; the ones between carry the last full
/// plan's roots there ([`crate::solver::continuation::Carried`]). (A scan reaches its last zero
/// within about 20 `T`, so most searches plan in full only where they start and where a type
/// loses its carried root; BENCHMARKS.md has `examples/wind_stress` at 8, 16, 24 and 32.)
pub const FULL_EVERY: usize = 24;

/// Where the virtual goal comes within this many `r_v` of the start, a step of the scan is cut
/// into [`CLOSE_SUBDIVISION`]: there the arcs are most of a path, and its roots and their lengths
/// change with the virtual goal many times faster than a long leg's.
pub const CLOSE_DISTANCE: f64 = 4.0;

/// How many scanned `T` a step of the scan has where the virtual goal is close
/// ([`CLOSE_DISTANCE`]).
pub const CLOSE_SUBDIVISION: usize = 8;

/// Of the scanned `T` where the virtual goal is close ([`CLOSE_DISTANCE`]), every this many is
/// planned in full ([`FULL_EVERY`] elsewhere): there roots appear between full plans more often.
pub const CLOSE_FULL_EVERY: usize = 8;

/// The bound of the arcs' share of a path, in `r_v`: at most a full turn each (`2 pi r_v`), and
/// the straight at most `|D| + 4 r_v` ([`super::plan_in_wind`]).
const ARCS_BOUND: f64 = 4.0 * std::f64::consts::PI + 4.0;

/// One scanned `T` ([`times`]): how many scanned `T` apart its full plans are, and whether
/// it is between the ends of a step cut into [`CLOSE_SUBDIVISION`].
pub(super) struct Scanned {
    pub(super) t: f64,
    pub(super) full_every: usize,
    pub(super) between: bool,
}

/// The bracket of `T` (module, step 1): `F > 0` below its first end, and `F < 0` beyond its
/// second wherever the type exists.
fn bracket(problem: &Problem, v: f64, w: &Vector3<f64>) -> (f64, f64) {
    let distance = problem.distance();
    let t_lo = distance / (v + w.norm());
    let t_hi = (distance + ARCS_BOUND * problem.vehicle().vertical_radius()) / (v - w.norm());
    (t_lo, t_hi)
}

/// Intervals of the scan over the bracket of `T` for `problem` in `wind`: [`SCAN_STEPS`], or as
/// many as keep the virtual goal within [`GOAL_STEP`] `r_v` of where it was at the scanned `T`
/// before (at most [`MAX_SCAN_STEPS`]). A type's roots and lengths change with the virtual
/// goal's position, on the scale of a turn's radius, and it moves `|w|` times the step: in a wind
/// of `0.7 V` a bracket of 48 steps let it move up to 3 `r_v`, which is how a type that existed
/// for less than one step was missed. The scan walks only from the straight line's time to the
/// last zero, a few `r_v` of the goal's movement, so the count costs little beyond the
/// bracket's minimum.
pub fn scan_steps(problem: &Problem, wind: &Wind) -> usize {
    let w = wind.velocity();
    steps_over(problem, &w, bracket(problem, wind.airspeed(), &w))
}

/// [`scan_steps`] over the bracket `(t_lo, t_hi)` of `problem` in a wind `w`.
fn steps_over(problem: &Problem, w: &Vector3<f64>, (t_lo, t_hi): (f64, f64)) -> usize {
    let moves = w.norm() * (t_hi - t_lo) / (GOAL_STEP * problem.vehicle().vertical_radius());
    // No wind moves the goal by 0; `as` saturates.
    (moves.ceil().min(MAX_SCAN_STEPS as f64) as usize).max(SCAN_STEPS)
}

/// The least distance from the start of the virtual goal `D - w T` (`D` the goal from the start)
/// over `T` in `(a, b)`: `|D - w T|` is convex in `T`, least at `T = D . w / |w|^2`.
fn closest(d: &Vector3<f64>, w: &Vector3<f64>, (a, b): (f64, f64)) -> f64 {
    let w2 = w.norm_squared();
    let t = if w2 > 0.0 { (d.dot(w) / w2).clamp(a, b) } else { a };
    (d - w * t).norm()
}

/// The scanned `T`: [`scan_steps`] + 1 equally spaced over the bracket, less those more than
/// one step below `t_min`, where the straight line to the virtual goal, flown at `V`, takes
/// `T` itself: `|Xf - X0 - w T| = V T`. Every path is at least that line, so `F > 0` up to
/// `t_min`, and a scan that starts at the last step below it finds what the whole scan finds.
/// A step over which the virtual goal comes within [`CLOSE_DISTANCE`] `r_v` of the start is
/// cut into [`CLOSE_SUBDIVISION`], planned in full every [`CLOSE_FULL_EVERY`] scanned `T`.
pub(super) fn times(problem: &Problem, v: f64, w: Vector3<f64>) -> impl Iterator<Item = Scanned> + use<> {
    let d = problem.goal().position - problem.start().position;
    let distance = d.norm();
    let (t_lo, t_hi) = bracket(problem, v, &w);
    // (V^2 - w^2) T^2 + 2 (D . w) T - |D|^2 = 0, its positive root.
    let (a, b) = (v * v - w.norm_squared(), d.dot(&w));
    let t_min = distance * distance / (b + (b * b + a * distance * distance).sqrt());
    let steps = steps_over(problem, &w, (t_lo, t_hi));
    let step = (t_hi - t_lo) / steps as f64;
    let first = (((t_min - t_lo) / step).floor() as usize).saturating_sub(1).min(steps);
    let at = move |i: usize| t_lo + (t_hi - t_lo) * i as f64 / steps as f64;
    let close = CLOSE_DISTANCE * problem.vehicle().vertical_radius();
    (first..=steps).flat_map(move |i| {
        let (a, b) = (at(i), at(i + 1));
        // Within `CLOSE_DISTANCE` r_v somewhere in the interval up to the next `T`: finer.
        let near = i < steps && closest(&d, &w, (a, b)) <= close;
        let (parts, every) = if near { (CLOSE_SUBDIVISION, CLOSE_FULL_EVERY) } else { (1, FULL_EVERY) };
        (0..parts).map(move |j| Scanned {
            t: a + (b - a) * j as f64 / parts as f64,
            full_every: every,
            between: j > 0,
        })
    })
}
