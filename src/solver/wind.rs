//! Minimum-time paths in a uniform wind, composed of still-air plans (never a second closure
//! solver).
//!
//! Relative to the air mass nothing changes in a uniform wind `w`: the vehicle flies a CSC path
//! `q(s)` with the same radius law, and over the ground it is at `p(t) = X0 + q(V t) + w t`.
//! Arriving at the goal `Xf` at time `T` with its direction means that the air path ends at the
//! virtual goal `Xf - w T`, with the goal's direction, and is `V T` long. For one type let `L(T)`
//! be its shortest root's length to the virtual goal and `F(T) = L(T) - V T`. Every arrival of
//! the type at `T` has `V T >= L(T)`, so none comes before the first zero of `F`, and at that
//! zero the shortest path itself arrives: the type's minimum time is `F`'s first zero.
//!
//! The search ([`plan_in_wind`]):
//! 1. the bracket: `L(T) >= |Xf - X0 - w T| >= |Xf - X0| - |w| T`, so `F > 0` for
//!    `T < |Xf - X0| / (V + |w|)`; each arc turns at most once around a circle of radius at most
//!    `r_v` and the straight is at most `|D| + 4 r_v`, so `L(T) <= |Xf - X0 - w T| + (4 pi + 4) r_v`
//!    and `F < 0` beyond `(|Xf - X0| + (4 pi + 4) r_v) / (V - |w|)`, wherever the type exists;
//! 2. a scan of [`SCAN_STEPS`] + 1 equally spaced `T` over the bracket, one still-air plan each
//!    (all four types at once), skipping `T` whose virtual goal is within `4 r_v` of the start,
//!    and stopping once every type has its first zero;
//! 3. for each type, the first pair of consecutive scanned `T` where the type exists at both and
//!    `F` falls from positive to zero or below is refined by the Illinois method (regula falsi
//!    that halves a stale end's value) until the bracket is below `1e-13 T`;
//!    Where the type vanishes between two scanned `T` after a positive `F` (its root disappears, or
//!    the virtual goal comes within `4 r_v` of the start), `F` may reach zero just before: the
//!    edge is bisected ([`EDGE_STEPS`] plans) for a `T` with `F <= 0`;
//! 4. a converged bracket whose `|F|` is still above [`JUMP_TOLERANCE`] `V T` straddles a jump of
//!    `L` (a root that appears, disappears or changes branch), not a zero: the scan goes on past it.
//!
//! What it guarantees: each type's returned time is a zero of a continuous branch of `F` to
//! `1e-12 V T`, and no earlier sign change of `F` between scanned `T` exists. What it does not:
//! a zero between two scanned `T` where `F` is positive at both (it touched zero and rose again
//! within one step), or one closer than `2^-24` of a step to where the type vanishes.

use nalgebra::Vector3;

use super::{Candidate, CscPath, CscType, NoSolution, Plan, plan_until};
use crate::deadline::{Deadline, Stopped};
use crate::model::{Pose, Problem, Wind};

/// Intervals of the scan over the bracket of `T`.
pub const SCAN_STEPS: usize = 48;

/// Bisections of the edge where a type vanishes after a positive `F` ([`plan_in_wind`], step 3).
pub const EDGE_STEPS: usize = 24;

/// `|F|` at a converged bracket above this times `V T` is a jump of `L`, not a zero.
pub const JUMP_TOLERANCE: f64 = 1e-7;

/// The bound of the arcs' share of a path, in `r_v`: at most a full turn each (`2 pi r_v`), and
/// the straight at most `|D| + 4 r_v` ([`plan_in_wind`]).
const ARCS_BOUND: f64 = 4.0 * std::f64::consts::PI + 4.0;

/// How a type arrives in the wind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arrival {
    /// Flight time, seconds: the air path's length over the airspeed.
    pub duration: f64,
    /// Where the air path ends, in the air mass's frame (the ground frame at `t = 0`):
    /// `goal - w * duration`.
    pub virtual_goal: Vector3<f64>,
    /// Distance of the ground end (the air path's own end, evaluated on its final arc, moved by
    /// `w * duration`) from the goal, metres.
    pub ground_position_error: f64,
}

impl Arrival {
    /// The air path's own problem: from `problem`'s start to this virtual goal, with the goal's
    /// direction (what the air path was planned, built and verified for).
    pub fn air_problem(&self, problem: &Problem) -> Problem {
        let goal = Pose { position: self.virtual_goal, direction: problem.goal().direction };
        Problem::new(*problem.start(), goal, *problem.vehicle()).expect("the search planned it")
    }
}

/// The four minimum-time candidates in a wind: the air paths as a [`Plan`] (each to its own
/// virtual goal; `optimal` is the shortest, so the fastest) and how each found type arrives.
#[derive(Debug, Clone, PartialEq)]
pub struct WindPlan {
    /// The air paths, CSC1..CSC4; a type with no first zero of `F` is
    /// [`NoSolution::NoArrival`].
    pub plan: Plan,
    /// The arrival of each found type, CSC1..CSC4.
    pub arrivals: [Option<Arrival>; 4],
    /// Still-air plans made.
    pub plans: usize,
}

/// The minimum-time candidates of `problem` (its goal over the ground) in `wind`, under
/// `deadline`, as the module describes.
///
/// # Errors
/// [`Stopped`] when the deadline passes.
pub fn plan_in_wind(problem: &Problem, wind: &Wind, deadline: &Deadline) -> Result<WindPlan, Stopped> {
    let (v, w) = (wind.airspeed(), wind.velocity());
    let (start, goal) = (*problem.start(), *problem.goal());
    let vehicle = *problem.vehicle();
    let distance = (goal.position - start.position).norm();
    let t_lo = distance / (v + w.norm());
    let t_hi = (distance + ARCS_BOUND * vehicle.vertical_radius()) / (v - w.norm());
    let mut plans = 0;
    let mut at = |t: f64| -> Result<Option<Plan>, Stopped> {
        let target = Pose { position: goal.position - w * t, direction: goal.direction };
        match Problem::new(start, target, vehicle) {
            Ok(virtual_problem) => {
                plans += 1;
                plan_until(&virtual_problem, deadline).map(Some)
            }
            Err(_) => Ok(None),
        }
    };
    let times: Vec<f64> =
        (0..=SCAN_STEPS).map(|i| t_lo + (t_hi - t_lo) * i as f64 / SCAN_STEPS as f64).collect();
    let f = |plan: &Plan, kind: CscType, t: f64| plan.path(kind).map(|p| p.length - v * t);
    let mut found: [Option<(f64, CscPath)>; 4] = [None, None, None, None];
    // The scan goes up in `T` for all four types at once and stops when each has its first zero:
    // a type's zero depends only on the scan up to it, so the later `T` are not planned.
    let mut previous: [Option<(f64, f64)>; 4] = [None; 4];
    let mut done = [false; 4];
    for &t in &times {
        if done.iter().all(|d| *d) {
            break;
        }
        let plan = at(t)?;
        for kind in CscType::ALL {
            let k = kind.index();
            if done[k] {
                continue;
            }
            let value = plan.as_ref().and_then(|p| f(p, kind, t));
            let root = match (previous[k], value) {
                (Some((ta, fa)), Some(fb)) if fa > 0.0 && fb <= 0.0 => {
                    refine(&mut at, kind, v, (ta, fa), (t, fb))?
                }
                // The type vanishes (or the virtual goal comes within 4 r_v) after a positive F:
                // F may reach zero just before, so look there.
                (Some((ta, fa)), None) if fa > 0.0 => before_vanishing(&mut at, kind, v, (ta, fa), t)?,
                _ => None,
            };
            if root.is_some() {
                found[k] = root;
                done[k] = true;
            }
            previous[k] = value.map(|fv| (t, fv));
        }
    }
    let mut arrivals = [None; 4];
    let candidates = CscType::ALL.map(|kind| match found[kind.index()].take() {
        Some((t, path)) => {
            let duration = path.length / v;
            let end = path.final_arc.pose_at(path.final_arc.length).0;
            let ground = end + w * duration;
            arrivals[kind.index()] = Some(Arrival {
                duration,
                virtual_goal: goal.position - w * t,
                ground_position_error: (ground - goal.position).norm(),
            });
            Candidate::Found(path)
        }
        None => Candidate::NotFound(kind, NoSolution::NoArrival),
    });
    let optimal = candidates
        .iter()
        .filter_map(Candidate::path)
        .min_by(|a, b| a.length.total_cmp(&b.length))
        .map(|p| p.kind);
    Ok(WindPlan { plan: Plan { candidates, optimal }, arrivals, plans })
}

/// A zero of `F` of `kind` between `a` (`F > 0`) and `b`, where the type does not exist: the edge
/// of its existence is bisected (at most [`EDGE_STEPS`] plans), and the first `T` found with
/// `F <= 0` brackets a zero with the last one with `F > 0`.
fn before_vanishing(
    at: &mut impl FnMut(f64) -> Result<Option<Plan>, Stopped>,
    kind: CscType,
    v: f64,
    (mut ta, mut fa): (f64, f64),
    mut tb: f64,
) -> Result<Option<(f64, CscPath)>, Stopped> {
    for _ in 0..EDGE_STEPS {
        let t = 0.5 * (ta + tb);
        match at(t)?.and_then(|plan| plan.path(kind).map(|p| p.length - v * t)) {
            Some(ft) if ft <= 0.0 => return refine(at, kind, v, (ta, fa), (t, ft)),
            Some(ft) => (ta, fa) = (t, ft),
            None => tb = t,
        }
    }
    Ok(None)
}

/// The zero of `F` of `kind` between `a` (`F > 0`) and `b` (`F <= 0`) by the Illinois method, with
/// the path at the `T` of the smallest `|F|`; `None` when the bracket closes on a jump of `L` or
/// the type vanishes inside it.
fn refine(
    at: &mut impl FnMut(f64) -> Result<Option<Plan>, Stopped>,
    kind: CscType,
    v: f64,
    (mut ta, mut fa): (f64, f64),
    (mut tb, mut fb): (f64, f64),
) -> Result<Option<(f64, CscPath)>, Stopped> {
    let mut best: Option<(f64, f64, CscPath)> = None;
    let mut side = 0i8;
    for _ in 0..100 {
        if tb - ta <= 1e-13 * tb {
            break;
        }
        // Regula falsi, kept inside the bracket's middle 98 % so that it always shrinks.
        let t = (ta - fa * (tb - ta) / (fb - fa)).clamp(ta + 0.01 * (tb - ta), tb - 0.01 * (tb - ta));
        let Some(path) = at(t)?.and_then(|plan| plan.path(kind).copied()) else { return Ok(None) };
        let ft = path.length - v * t;
        if best.as_ref().is_none_or(|(_, fbest, _)| ft.abs() < fbest.abs()) {
            best = Some((t, ft, path));
        }
        if ft.abs() <= 1e-12 * v * t {
            break;
        }
        if ft > 0.0 {
            (ta, fa) = (t, ft);
            // Illinois: the end that stayed twice in a row counts half.
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        } else {
            (tb, fb) = (t, ft);
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        }
    }
    Ok(best.filter(|(t, ft, _)| ft.abs() <= JUMP_TOLERANCE * v * t).map(|(t, _, path)| (t, path)))
}
