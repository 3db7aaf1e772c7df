//! Independent geometric verification of a built path.
//!
//! This deliberately does not reuse the closure equations: it takes the path's own centres, axes,
//! radii and angles, rotates with [`nalgebra::Rotation3`], and checks that the result is a flyable
//! CSC path for the problem. A root the iteration accepted but that fails here (for example one that
//! slid onto the U-turn singularity) is never reported.

use std::f64::consts::{PI, TAU};

use nalgebra::{Rotation3, Vector3};
use thiserror::Error;

use super::{Arc, ArcKind, CscPath};
use crate::model::{Problem, Vehicle, scaled_norm};

/// Position tolerance relative to the problem's size `|Xf - X0| + r_v`.
pub const POSITION_REL_TOL: f64 = 1e-8;
/// Direction tolerance (radians, as the norm of the difference of unit vectors).
pub const DIRECTION_TOL: f64 = 1e-8;
/// Radius-law tolerance relative to `r_v`.
pub const RADIUS_REL_TOL: f64 = 1e-9;
/// Tolerance of the length bookkeeping (the pieces add up to the total), relative to the
/// problem's size.
pub const LENGTH_REL_TOL: f64 = 1e-12;
/// Rounding slack, in units of the start-goal offset's largest component: a position near the goal
/// carries a rounding error of a few ulps of it, and a direction computed from positions on an arc
/// of radius `r` the same divided by `r`.
pub const COORDINATE_ULPS: f64 = 64.0 * f64::EPSILON;
/// How far past a half turn a short arc may turn, and how far short of it a long one, radians: an
/// arc of exactly `pi` is both kinds.
pub const ARC_KIND_SLACK: f64 = 1e-9;
/// Tolerance of `sin(inclination)` against the axis' own inclination.
pub const INCLINATION_TOL: f64 = 1e-12;

/// The tolerances a path is held to. They depend on the problem's own scale (`|Xf - X0|`, the
/// radii), never on where the problem sits: the path is checked relative to the start pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// Positions, metres.
    pub position: f64,
    /// Unit directions (norm of the difference).
    pub direction: f64,
    /// Each arc's radius against the radius law of its plane, metres.
    pub radius: f64,
    /// The pieces' lengths against the total, metres.
    pub length: f64,
}

impl Tolerances {
    /// The tolerances for `problem`.
    pub fn for_problem(problem: &Problem) -> Self {
        let vehicle = problem.vehicle();
        let offset = problem.goal().position - problem.start().position;
        let scale = problem.distance() + vehicle.vertical_radius();
        let slack = COORDINATE_ULPS * offset.amax();
        Self {
            position: POSITION_REL_TOL * scale + slack,
            direction: DIRECTION_TOL + slack / vehicle.horizontal_radius(),
            radius: RADIUS_REL_TOL * vehicle.vertical_radius(),
            length: LENGTH_REL_TOL * scale,
        }
    }
}

/// Largest deviations found when checking a path (all within tolerance for a reported path).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Verification {
    /// Largest position mismatch, metres.
    pub position_error: f64,
    /// Largest direction mismatch (norm of the difference of unit vectors).
    pub direction_error: f64,
    /// Largest difference between an arc's radius and the radius law of its plane, metres.
    pub radius_error: f64,
    /// Largest length mismatch (an arc's length against radius x angle, the pieces against the
    /// total), metres.
    pub length_error: f64,
}

/// The first check a path failed.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{part}: {what}: error {value:e} exceeds tolerance {tolerance:e}")]
pub struct VerifyError {
    /// Which piece of the path: `path`, `straight`, `initial arc` or `final arc`.
    pub part: &'static str,
    /// Which check failed.
    pub what: &'static str,
    /// The measured deviation.
    pub value: f64,
    /// The tolerance it was held to.
    pub tolerance: f64,
}

type R = Result<(), VerifyError>;

struct Checker {
    tol: Tolerances,
    found: Verification,
}

/// What a deviation measures, and so which tolerance and record it uses.
#[derive(Clone, Copy)]
enum Measure {
    Position,
    Direction,
    Length,
}

impl Checker {
    fn position(&mut self, part: &'static str, what: &'static str, a: &Vector3<f64>, b: &Vector3<f64>) -> R {
        self.scalar(Measure::Position, part, what, scaled_norm(&(a - b)))
    }

    fn direction(&mut self, part: &'static str, what: &'static str, a: &Vector3<f64>, b: &Vector3<f64>) -> R {
        self.scalar(Measure::Direction, part, what, (a - b).norm())
    }

    fn scalar(&mut self, measure: Measure, part: &'static str, what: &'static str, value: f64) -> R {
        let (record, tolerance) = match measure {
            Measure::Position => (&mut self.found.position_error, self.tol.position),
            Measure::Direction => (&mut self.found.direction_error, self.tol.direction),
            Measure::Length => (&mut self.found.length_error, self.tol.length),
        };
        *record = record.max(value);
        within(part, what, value, tolerance)
    }
}

/// `Ok` when `value <= tolerance`; a NaN deviation fails.
fn within(part: &'static str, what: &'static str, value: f64, tolerance: f64) -> R {
    if value <= tolerance { Ok(()) } else { Err(VerifyError { part, what, value, tolerance }) }
}

/// The flight direction at `p` on `arc`: `axis x (p - center) / radius`.
fn direction_on(arc: &Arc, p: &Vector3<f64>) -> Vector3<f64> {
    arc.axis.cross(&(p - arc.center)) / arc.radius
}

/// `arc` moved by `-origin`.
fn shifted(arc: &Arc, origin: &Vector3<f64>) -> Arc {
    Arc { center: arc.center - origin, start: arc.start - origin, end: arc.end - origin, ..*arc }
}

/// Checks `path` against `problem`, relative to the problem's start (so that where the problem
/// sits does not loosen or tighten anything), with [`Tolerances::for_problem`].
///
/// The solver builds and verifies paths with the start at the origin, where this is exact; a path
/// given far from the origin carries the rounding of its own coordinates into the check.
///
/// # Errors
/// The first failed check, in this order: the initial arc starts at the start; the initial arc
/// itself (start one radius from the centre and in the plane of the axis, rotating its start by
/// its angle gives its end, radius law, inclination, length, angle against its kind); it starts
/// along `v1` and ends along the straight (tangency at `P1`); the straight starts where the
/// initial arc ends, has a length that is not negative and ends at start + length x direction;
/// the final arc starts where the straight ends; the final arc itself; it starts along the
/// straight (tangency at `P2`) and ends along `v2` at the goal; the lengths add up.
pub fn verify(problem: &Problem, path: &CscPath) -> Result<Verification, VerifyError> {
    let vehicle = problem.vehicle();
    let mut c = Checker { tol: Tolerances::for_problem(problem), found: Verification::default() };
    let origin = problem.start().position;
    let (initial, final_arc) = (shifted(&path.initial, &origin), shifted(&path.final_arc, &origin));
    let (p1, p2) = (path.straight.start - origin, path.straight.end - origin);
    let (x0, xf) = (Vector3::zeros(), problem.goal().position - origin);
    let (v1, v2) = (problem.start().direction.into_inner(), problem.goal().direction.into_inner());
    let x = path.straight.direction.into_inner();

    c.position("path", "initial arc starts at the start", &initial.start, &x0)?;
    check_arc(&mut c, vehicle, &initial, path.kind.initial(), "initial arc")?;
    c.direction("path", "initial arc starts along v1", &direction_on(&initial, &initial.start), &v1)?;
    c.direction("path", "initial arc ends along the straight", &direction_on(&initial, &initial.end), &x)?;
    c.position("path", "straight starts where the initial arc ends", &p1, &initial.end)?;
    // A negative length with a reversed direction would place the end correctly and fly backwards.
    if path.straight.length.is_nan() || path.straight.length < 0.0 {
        return Err(VerifyError {
            part: "straight",
            what: "length is not negative",
            value: path.straight.length,
            tolerance: 0.0,
        });
    }
    c.position("straight", "ends at start + length * direction", &p2, &(p1 + x * path.straight.length))?;
    c.position("path", "final arc starts where the straight ends", &final_arc.start, &p2)?;
    check_arc(&mut c, vehicle, &final_arc, path.kind.final_(), "final arc")?;
    c.direction(
        "path",
        "final arc starts along the straight",
        &direction_on(&final_arc, &final_arc.start),
        &x,
    )?;
    c.direction("path", "final arc ends along v2", &direction_on(&final_arc, &final_arc.end), &v2)?;
    c.position("path", "final arc ends at the goal", &final_arc.end, &xf)?;

    let sum = path.initial.length + path.straight.length + path.final_arc.length;
    c.scalar(Measure::Length, "path", "lengths add up", (sum - path.length).abs())?;
    Ok(c.found)
}

/// Whether an arc turning by `angle` can be of `kind`: short arcs turn by at most `pi`, long ones
/// by at least `pi` (each with [`ARC_KIND_SLACK`]), none by less than nothing or more than a full
/// loop.
pub fn angle_fits(kind: ArcKind, angle: f64) -> bool {
    let (lo, hi) = match kind {
        ArcKind::Short => (0.0, PI + ARC_KIND_SLACK),
        ArcKind::Long => (PI - ARC_KIND_SLACK, TAU),
    };
    angle >= lo && angle <= hi
}

fn check_arc(c: &mut Checker, vehicle: &Vehicle, arc: &Arc, kind: ArcKind, name: &'static str) -> R {
    let radial = arc.start - arc.center;
    let off_circle = (scaled_norm(&radial) - arc.radius).abs();
    c.scalar(Measure::Position, name, "start is one radius from the centre", off_circle)?;
    c.scalar(Measure::Position, name, "start lies in the plane of the axis", radial.dot(&arc.axis).abs())?;
    let end = Rotation3::from_axis_angle(&arc.axis, arc.angle) * radial + arc.center;
    c.position(name, "rotating start by angle gives end", &end, &arc.end)?;

    let s = arc.axis.x.hypot(arc.axis.y).min(1.0);
    let radius_error = (vehicle.radius_from_sin(s) - arc.radius).abs();
    c.found.radius_error = c.found.radius_error.max(radius_error);
    within(name, "radius is the radius law of its plane", radius_error, c.tol.radius)?;
    within(name, "inclination matches the axis", (arc.inclination.sin() - s).abs(), INCLINATION_TOL)?;
    c.scalar(Measure::Length, name, "length is radius * angle", (arc.length - arc.radius * arc.angle).abs())?;
    if !angle_fits(kind, arc.angle) {
        return Err(VerifyError {
            part: name,
            what: "angle fits the arc kind",
            value: arc.angle,
            tolerance: if kind == ArcKind::Short { PI + ARC_KIND_SLACK } else { PI - ARC_KIND_SLACK },
        });
    }
    Ok(())
}
