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
use crate::model::Problem;

/// Position tolerance relative to the problem's size `|Xf - X0| + r_v`.
pub const POSITION_REL_TOL: f64 = 1e-8;
/// Direction tolerance (radians, as the norm of the difference of unit vectors).
pub const DIRECTION_TOL: f64 = 1e-8;
/// Radius-law tolerance relative to `r_v`.
pub const RADIUS_REL_TOL: f64 = 1e-9;
/// Slack for rounding in absolute coordinates, in units of the largest coordinate magnitude.
pub const COORDINATE_ULPS: f64 = 64.0 * f64::EPSILON;

/// Largest deviations found when checking a path (all within tolerance for a reported path).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Verification {
    /// Largest position mismatch, metres.
    pub position_error: f64,
    /// Largest direction mismatch (norm of the difference of unit vectors).
    pub direction_error: f64,
    /// Largest difference between an arc's radius and the radius law of its plane, metres.
    pub radius_error: f64,
}

/// The first check a path failed.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{part}: {what}: error {value:e} exceeds tolerance {tolerance:e}")]
pub struct VerifyError {
    /// Which piece of the path: `path`, `initial arc` or `final arc`.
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
    pos_tol: f64,
    dir_tol: f64,
    radius_tol: f64,
    found: Verification,
}

/// What a distance between two vectors measures, and so which tolerance and record it uses.
#[derive(Clone, Copy)]
enum Measure {
    Position,
    Direction,
}

impl Checker {
    fn position(&mut self, part: &'static str, what: &'static str, a: &Vector3<f64>, b: &Vector3<f64>) -> R {
        self.distance(Measure::Position, part, what, a, b)
    }

    fn direction(&mut self, part: &'static str, what: &'static str, a: &Vector3<f64>, b: &Vector3<f64>) -> R {
        self.distance(Measure::Direction, part, what, a, b)
    }

    fn distance(
        &mut self,
        measure: Measure,
        part: &'static str,
        what: &'static str,
        a: &Vector3<f64>,
        b: &Vector3<f64>,
    ) -> R {
        let value = (a - b).norm();
        let (record, tolerance) = match measure {
            Measure::Position => (&mut self.found.position_error, self.pos_tol),
            Measure::Direction => (&mut self.found.direction_error, self.dir_tol),
        };
        *record = record.max(value);
        within(part, what, value, tolerance)
    }

    fn scalar(
        &mut self,
        part: &'static str,
        what: &'static str,
        value: f64,
        tolerance: f64,
    ) -> Result<(), VerifyError> {
        self.found.position_error = self.found.position_error.max(value);
        within(part, what, value, tolerance)
    }
}

fn within(part: &'static str, what: &'static str, value: f64, tolerance: f64) -> Result<(), VerifyError> {
    if value <= tolerance { Ok(()) } else { Err(VerifyError { part, what, value, tolerance }) }
}

/// The flight direction at `p` on `arc`: `axis x (p - center) / radius`.
fn direction_on(arc: &Arc, p: &Vector3<f64>) -> Vector3<f64> {
    arc.axis.cross(&(p - arc.center)) / arc.radius
}

/// Checks `path` against `problem`.
///
/// # Errors
/// The first failed check: endpoints and their directions, tangent continuity at `P1` and `P2`,
/// each arc's radius against the radius law of its plane, arc angles against the arc kinds, and
/// that the lengths add up.
pub fn verify(problem: &Problem, path: &CscPath) -> Result<Verification, VerifyError> {
    let vehicle = problem.vehicle();
    let scale = problem.distance() + vehicle.vertical_radius();
    let coordinates =
        [problem.start().position, problem.goal().position].iter().map(|p| p.amax()).fold(0.0, f64::max);
    let slack = COORDINATE_ULPS * coordinates;
    let mut c = Checker {
        pos_tol: POSITION_REL_TOL * scale + slack,
        dir_tol: DIRECTION_TOL + slack / vehicle.horizontal_radius(),
        radius_tol: RADIUS_REL_TOL * vehicle.vertical_radius(),
        found: Verification::default(),
    };
    let (v1, v2) = (problem.start().direction.into_inner(), problem.goal().direction.into_inner());
    let x = path.straight.direction.into_inner();

    c.position("path", "initial arc starts at the start", &path.initial.start, &problem.start().position)?;
    check_arc(&mut c, vehicle, &path.initial, path.kind.initial(), "initial arc")?;
    c.direction(
        "path",
        "initial arc starts along v1",
        &direction_on(&path.initial, &path.initial.start),
        &v1,
    )?;
    c.direction(
        "path",
        "initial arc ends along the straight",
        &direction_on(&path.initial, &path.initial.end),
        &x,
    )?;
    c.position(
        "path",
        "straight starts where the initial arc ends",
        &path.straight.start,
        &path.initial.end,
    )?;
    c.position(
        "straight",
        "ends at start + length * direction",
        &path.straight.end,
        &(path.straight.start + x * path.straight.length),
    )?;
    if path.straight.length < 0.0 {
        return Err(VerifyError {
            part: "straight",
            what: "length is not negative",
            value: path.straight.length,
            tolerance: 0.0,
        });
    }
    c.position(
        "path",
        "final arc starts where the straight ends",
        &path.final_arc.start,
        &path.straight.end,
    )?;
    check_arc(&mut c, vehicle, &path.final_arc, path.kind.final_(), "final arc")?;
    c.direction(
        "path",
        "final arc starts along the straight",
        &direction_on(&path.final_arc, &path.final_arc.start),
        &x,
    )?;
    c.direction("path", "final arc ends along v2", &direction_on(&path.final_arc, &path.final_arc.end), &v2)?;
    c.position("path", "final arc ends at the goal", &path.final_arc.end, &problem.goal().position)?;

    let sum = path.initial.length + path.straight.length + path.final_arc.length;
    c.scalar("path", "lengths add up", (sum - path.length).abs(), 1e-12 * scale)?;
    Ok(c.found)
}

fn check_arc(
    c: &mut Checker,
    vehicle: &crate::model::Vehicle,
    arc: &Arc,
    kind: ArcKind,
    name: &'static str,
) -> Result<(), VerifyError> {
    let radial = arc.start - arc.center;
    c.scalar(name, "start is one radius from the centre", (radial.norm() - arc.radius).abs(), c.pos_tol)?;
    c.scalar(name, "start lies in the plane of the axis", radial.dot(&arc.axis).abs(), c.pos_tol)?;
    let end = Rotation3::from_axis_angle(&arc.axis, arc.angle) * radial + arc.center;
    c.position(name, "rotating start by angle gives end", &end, &arc.end)?;

    let s = arc.axis.x.hypot(arc.axis.y).min(1.0);
    let law = vehicle.radius_from_sin(s);
    let radius_error = (law - arc.radius).abs();
    c.found.radius_error = c.found.radius_error.max(radius_error);
    within(name, "radius is the radius law of its plane", radius_error, c.radius_tol)?;
    within(name, "inclination matches the axis", (arc.inclination.sin() - s).abs(), 1e-12)?;
    within(name, "length is radius * angle", (arc.length - arc.radius * arc.angle).abs(), c.pos_tol)?;

    // Short arcs turn by at most pi, long ones by at least pi, none by more than a full loop.
    let slack = 1e-9;
    let (lo, hi) = match kind {
        ArcKind::Short => (0.0, PI + slack),
        ArcKind::Long => (PI - slack, TAU),
    };
    if !(arc.angle >= lo && arc.angle <= hi) {
        return Err(VerifyError {
            part: name,
            what: "angle fits the arc kind",
            value: arc.angle,
            tolerance: hi,
        });
    }
    Ok(())
}
