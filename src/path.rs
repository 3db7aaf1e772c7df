//! Evaluating and sampling a built path by arc length.
//!
//! A path is parametrised by the distance flown, `s`, from `0` (the start pose) to its length (the
//! goal pose). Evaluation rotates about each arc's own axis, so the samples are an independent check
//! of the geometry too: consecutive samples are `step` apart along the path and the direction is
//! continuous at the tangent points.
//!
//! Flight data along a path lives here too: the climb angle of a direction, its exact extremes over
//! a path ([`climb_range`]), and which candidate is optimal within climb limits.

use std::f64::consts::{PI, TAU};

use nalgebra::Vector3;

use crate::model::{FlightLimits, Problem, Wind};
use crate::solver::{Arc, CscPath, CscType, Plan};

/// Two sample positions closer than this fraction of the path length are the same sample: it keeps
/// a step that divides the length exactly from producing a near-duplicate last sample.
pub const SAMPLE_MERGE_REL: f64 = 1e-9;

/// A point on a path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPose {
    /// Distance flown from the start, metres.
    pub s: f64,
    /// Position, metres.
    pub position: Vector3<f64>,
    /// Unit flight direction.
    pub direction: Vector3<f64>,
}

/// The pose after flying `s` metres along `path`; `s` is clamped to `[0, path.length]`.
///
/// A zero-length arc or straight is skipped, so a degenerate path still evaluates everywhere.
pub fn pose_at(path: &CscPath, s: f64) -> PathPose {
    let s = s.clamp(0.0, path.length);
    let l1 = path.initial.length;
    let l2 = l1 + path.straight.length;
    let (position, direction) = if s <= l1 && l1 > 0.0 {
        path.initial.pose_at(s)
    } else if s <= l2 || path.final_arc.length == 0.0 {
        let x = path.straight.direction.into_inner();
        (path.straight.start + x * (s - l1).clamp(0.0, path.straight.length), x)
    } else {
        path.final_arc.pose_at((s - l2).min(path.final_arc.length))
    };
    PathPose { s, position, direction }
}

/// How many samples [`sample`] returns for a path of `length` metres at `step` metres.
///
/// `step` must be positive; the count is `floor(length / step) + 1`, plus one for the goal when the
/// step does not divide the length.
pub fn sample_count(length: f64, step: f64) -> usize {
    let whole = (length / step).floor();
    let remainder = length - whole * step;
    let count = whole + if remainder <= SAMPLE_MERGE_REL * length { 1.0 } else { 2.0 };
    if count.is_finite() && count < usize::MAX as f64 { count as usize } else { usize::MAX }
}

/// Samples every `step` metres of path length: the first sample is the start pose at `s = 0`, then
/// `s = step, 2 step, ...`, and the last is exactly the goal pose at `s = length`.
///
/// The first and last samples take their position and direction from `problem` itself, so they are
/// the requested poses to the bit; the others are evaluated on the arcs and the straight.
pub fn sample(path: &CscPath, problem: &Problem, step: f64) -> Vec<PathPose> {
    let count = sample_count(path.length, step);
    let mut out = Vec::with_capacity(count);
    out.push(PathPose {
        s: 0.0,
        position: problem.start().position,
        direction: problem.start().direction.into_inner(),
    });
    for k in 1..count.saturating_sub(1) {
        out.push(pose_at(path, k as f64 * step));
    }
    out.push(PathPose {
        s: path.length,
        position: problem.goal().position,
        direction: problem.goal().direction.into_inner(),
    });
    out
}

/// Poses along `path` at its ends, its tangent points, and along each arc so closely that no straight
/// line between consecutive poses strays more than `tolerance` metres from the arc: what an
/// autopilot that flies straight lines between mission waypoints needs.
///
/// A chord spanning `theta` radians of an arc of radius `r` strays `r (1 - cos(theta / 2))` from
/// it at its middle, so each arc is cut into `ceil(angle / theta_max)` equal pieces with
/// `theta_max = 2 acos(1 - tolerance / r)` (at most a quarter turn, so that a waypoint list always
/// shows which way the arc turns). A zero-length piece adds no pose.
pub fn mission_poses(path: &CscPath, problem: &Problem, tolerance: f64) -> Vec<PathPose> {
    poses_at_pieces(path, problem, |radius| {
        (2.0 * (1.0 - (tolerance / radius).min(1.0)).acos()).min(PI / 2.0)
    })
}

/// [`mission_poses`] of the ground track of `path` flown through `wind` (`problem` is the air
/// path's own, to its virtual goal): each pose at `s` moved by the wind over `s / V`, so that no
/// straight line between consecutive poses strays more than `tolerance` from the ground track.
///
/// Over the ground an arc becomes a trochoid, so the still-air bound does not apply. But the
/// ground position `p(t) = q(V t) + w t` has the air path's acceleration, `V^2 / r` on an arc of
/// radius `r` and zero on the straight, and a chord between `p(t0)` and `p(t1)` strays from the
/// curve by at most `max |p''| (t1 - t0)^2 / 8` (linear interpolation's error). With `t1 - t0 =
/// r theta / V` that is `r theta^2 / 8`, so arcs are cut at `theta_max = sqrt(8 tolerance / r)`
/// (never coarser than the still-air angle, nor than a quarter turn), whatever the wind.
pub fn mission_poses_in_wind(
    path: &CscPath,
    problem: &Problem,
    tolerance: f64,
    wind: &Wind,
) -> Vec<PathPose> {
    let still = |radius: f64| (2.0 * (1.0 - (tolerance / radius).min(1.0)).acos()).min(PI / 2.0);
    let poses = poses_at_pieces(path, problem, |radius| (8.0 * tolerance / radius).sqrt().min(still(radius)));
    over_ground(poses, wind)
}

/// Poses of an air path moved over the ground by `wind`: each at `s` by the wind over `s / V`.
pub fn over_ground(poses: Vec<PathPose>, wind: &Wind) -> Vec<PathPose> {
    poses.into_iter().map(|p| PathPose { position: wind.over_ground(&p.position, p.s), ..p }).collect()
}

/// Poses at the ends, the tangent points, and along each arc in equal pieces of at most
/// `piece_angle(radius)` radians.
fn poses_at_pieces(path: &CscPath, problem: &Problem, piece_angle: impl Fn(f64) -> f64) -> Vec<PathPose> {
    let mut out = vec![PathPose {
        s: 0.0,
        position: problem.start().position,
        direction: problem.start().direction.into_inner(),
    }];
    let arc_poses = |arc: &Arc, offset: f64, out: &mut Vec<PathPose>| {
        if arc.length <= 0.0 {
            return;
        }
        let pieces = (arc.angle / piece_angle(arc.radius)).ceil().max(1.0) as usize;
        for k in 1..=pieces {
            let s = arc.length * k as f64 / pieces as f64;
            let (position, direction) = arc.pose_at(s);
            out.push(PathPose { s: offset + s, position, direction });
        }
    };
    arc_poses(&path.initial, 0.0, &mut out);
    if path.straight.length > 0.0 {
        out.push(pose_at(path, path.initial.length + path.straight.length));
    }
    arc_poses(&path.final_arc, path.initial.length + path.straight.length, &mut out);
    // The goal exactly, in place of the last arc pose (or the straight's end) computed on the path.
    let goal = PathPose {
        s: path.length,
        position: problem.goal().position,
        direction: problem.goal().direction.into_inner(),
    };
    if out.len() > 1 {
        out.pop();
    }
    out.push(goal);
    out
}

/// The climb angle of a unit flight direction: `asin` of its z component, radians, in
/// `[-pi/2, pi/2]` (positive climbing).
pub fn climb_angle(direction: &Vector3<f64>) -> f64 {
    direction.z.clamp(-1.0, 1.0).asin()
}

impl PathPose {
    /// The climb angle here, radians.
    pub fn climb_angle(&self) -> f64 {
        climb_angle(&self.direction)
    }
}

/// The lowest and highest climb angle reached along a path, radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClimbRange {
    /// Steepest descent (or least climb), radians.
    pub min: f64,
    /// Steepest climb (or least descent), radians.
    pub max: f64,
}

/// The exact extremes of the climb angle over `path`, in closed form, not sampled.
///
/// On an arc the flight direction after turning by `phi` is `t0 cos(phi) - n0 sin(phi)`, with
/// `t0` the direction at the arc's start and `n0` the unit vector from the centre to the start, so
/// its vertical component is the sinusoid `A cos(phi + delta)`, `A = hypot(t0_z, n0_z)` (the sine
/// of the plane's inclination), `delta = atan2(n0_z, t0_z)`. Over `phi` in `[0, angle]` its
/// extremes are at the ends, or `+-A` where `phi + delta` is a multiple of `2 pi` (top) or an odd
/// multiple of `pi` (bottom) inside the range. The straight adds its own constant climb; since
/// `asin` is increasing, the climb angle's extremes are those of the vertical component. A
/// zero-length piece adds nothing but its direction.
pub fn climb_range(path: &CscPath) -> ClimbRange {
    let (lo1, hi1) = arc_vertical_range(&path.initial);
    let (lo2, hi2) = arc_vertical_range(&path.final_arc);
    let z = path.straight.direction.z;
    let lo = lo1.min(lo2).min(z);
    let hi = hi1.max(hi2).max(z);
    ClimbRange { min: lo.clamp(-1.0, 1.0).asin(), max: hi.clamp(-1.0, 1.0).asin() }
}

/// The range of the vertical component of the flight direction over `arc`: on the arc it is
/// `t0_z cos(phi) - n0_z sin(phi)` ([`climb_range`]), at its end `t1_z`.
fn arc_vertical_range(arc: &Arc) -> (f64, f64) {
    let n0 = (arc.start - arc.center) / arc.radius;
    let n1 = (arc.end - arc.center) / arc.radius;
    let (t0, t1) = (arc.axis.cross(&n0), arc.axis.cross(&n1));
    sinusoid_range(arc, &n0, &n1, t0.z, -n0.z, t1.z)
}

/// The range of `a cos(phi) + b sin(phi)` over the turn `phi` in `[0, arc.angle]` of `arc`, whose
/// unit vectors from the centre to its ends are `n0` and `n1`; `end` is its value at the end.
///
/// Without trigonometry: whether the top (or bottom) of the sinusoid lies inside the arc is a
/// comparison of two angles, the arc's turn and the top's, each known by its cosine and sine,
/// through the key `1 - cos` on `[0, pi]` and `3 + cos` on `(pi, 2 pi)`, which increases with the
/// angle. The top is at `(cos, sin) = (a, b) / A`, `A = hypot(a, b)`; the bottom half a turn on.
fn sinusoid_range(arc: &Arc, n0: &Vector3<f64>, n1: &Vector3<f64>, a: f64, b: f64, end: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (a.min(end), a.max(end));
    let amplitude = a.hypot(b);
    if amplitude == 0.0 {
        // Constant along the arc.
        return (lo, hi);
    }
    let key = |c: f64, s: f64| if s >= 0.0 { 1.0 - c } else { 3.0 + c };
    let covers = |c: f64, s: f64| {
        arc.angle >= TAU || key(c / amplitude, s / amplitude) <= key(n0.dot(n1), n0.cross(n1).dot(&arc.axis))
    };
    if covers(a, b) {
        hi = amplitude;
    }
    if covers(-a, -b) {
        lo = -amplitude;
    }
    (lo, hi)
}

/// The lowest and highest altitude (local `z`) reached along a path, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AltitudeRange {
    /// Lowest point, metres.
    pub min: f64,
    /// Highest point, metres.
    pub max: f64,
}

/// The exact extremes of the altitude over `path`, in closed form, not sampled.
///
/// After turning by `phi` an arc is at `c + r (n0 cos(phi) + t0 sin(phi))`, so its height is
/// `c_z + r (n0_z cos(phi) + t0_z sin(phi))`, a sinusoid of the turn whose top and bottom count
/// where they fall inside the arc ([`sinusoid_range`]); the straight's extremes are its ends. The
/// ends of the pieces are the path's own points, so the range holds the start and the goal.
pub fn altitude_range(path: &CscPath) -> AltitudeRange {
    let arc_range = |arc: &Arc| {
        let n0 = (arc.start - arc.center) / arc.radius;
        let n1 = (arc.end - arc.center) / arc.radius;
        let t0 = arc.axis.cross(&n0);
        let (lo, hi) = sinusoid_range(arc, &n0, &n1, n0.z, t0.z, n1.z);
        // The ends exactly as built; the sinusoid's top or bottom from the centre.
        let ends = (arc.start.z.min(arc.end.z), arc.start.z.max(arc.end.z));
        let lo = if lo < n0.z.min(n1.z) { arc.center.z + arc.radius * lo } else { ends.0 };
        let hi = if hi > n0.z.max(n1.z) { arc.center.z + arc.radius * hi } else { ends.1 };
        (lo.min(ends.0), hi.max(ends.1))
    };
    let (lo1, hi1) = arc_range(&path.initial);
    let (lo2, hi2) = arc_range(&path.final_arc);
    let (s0, s1) = (path.straight.start.z, path.straight.end.z);
    AltitudeRange { min: lo1.min(lo2).min(s0.min(s1)), max: hi1.max(hi2).max(s0.max(s1)) }
}

/// The altitude range over the ground of `path` flown through a wind that rises `drift` metres
/// per metre flown (`w_z / V`): the height at `s` is the air path's plus `drift s`, and on an arc
/// `c_z + r (n0_z cos(phi) + t0_z sin(phi)) + drift (s0 + r phi)`, stationary where
/// `sin(phi - delta) = drift / A` (`A = hypot(n0_z, t0_z)`, `delta = atan2(t0_z, n0_z)`). With no
/// drift, [`altitude_range`] exactly.
pub fn altitude_range_drifting(path: &CscPath, drift: f64) -> AltitudeRange {
    if drift == 0.0 {
        return altitude_range(path);
    }
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut see = |z: f64| {
        lo = lo.min(z);
        hi = hi.max(z);
    };
    let (l1, l2) = (path.initial.length, path.initial.length + path.straight.length);
    see(path.initial.start.z);
    see(path.initial.end.z + drift * l1);
    see(path.straight.end.z + drift * l2);
    see(path.final_arc.end.z + drift * path.length);
    for (arc, offset) in [(&path.initial, 0.0), (&path.final_arc, l2)] {
        let n0 = (arc.start - arc.center) / arc.radius;
        let t0 = arc.axis.cross(&n0);
        let amplitude = n0.z.hypot(t0.z);
        if arc.length <= 0.0 || amplitude <= drift.abs() {
            continue;
        }
        let (delta, base) = (t0.z.atan2(n0.z), (drift / amplitude).asin());
        for root in [delta + base, delta + PI - base] {
            let mut phi = root.rem_euclid(TAU);
            while phi <= arc.angle {
                let (sin, cos) = phi.sin_cos();
                see(arc.center.z
                    + arc.radius * (n0.z * cos + t0.z * sin)
                    + drift * (offset + arc.radius * phi));
                phi += TAU;
            }
        }
    }
    AltitudeRange { min: lo, max: hi }
}

/// Whether `path` keeps to every limit of `limits`: its climb angles and its altitudes.
pub fn within(path: &CscPath, limits: &FlightLimits) -> bool {
    within_drifting(path, limits, 0.0)
}

/// [`within`] for a path flown through a wind that rises `drift` metres per metre flown: the
/// climb angles are the air path's, the altitudes over the ground ([`altitude_range_drifting`]).
pub fn within_drifting(path: &CscPath, limits: &FlightLimits, drift: f64) -> bool {
    limits.climb.is_none_or(|l| {
        let r = climb_range(path);
        l.allow(r.min, r.max)
    }) && limits.altitude.is_none_or(|l| {
        let r = altitude_range_drifting(path, drift);
        l.allow(r.min, r.max)
    })
}

/// The shortest found candidate of `plan` that keeps to `limits` ([`within`]; every found one
/// when no limit is set).
pub fn optimal_within(plan: &Plan, limits: &FlightLimits) -> Option<CscType> {
    optimal_within_drifting(plan, limits, 0.0)
}

/// [`optimal_within`] for paths flown through a wind that rises `drift` metres per metre flown.
pub fn optimal_within_drifting(plan: &Plan, limits: &FlightLimits, drift: f64) -> Option<CscType> {
    plan.candidates
        .iter()
        .filter_map(|c| c.path())
        .filter(|p| !limits.any() || within_drifting(p, limits, drift))
        .min_by(|a, b| a.length.total_cmp(&b.length))
        .map(|p| p.kind)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Pose, Vehicle};
    use crate::solver::plan;

    fn problem(v1: Vector3<f64>, xf: Vector3<f64>, v2: Vector3<f64>) -> Problem {
        let vehicle = Vehicle::from_performance(15.0, 1.2002, 9.81).unwrap();
        Problem::new(Pose::new(Vector3::zeros(), v1).unwrap(), Pose::new(xf, v2).unwrap(), vehicle).unwrap()
    }

    #[test]
    fn sample_count_merges_a_step_that_divides_the_length() {
        assert_eq!(sample_count(100.0, 10.0), 11);
        assert_eq!(sample_count(100.5, 10.0), 12);
        assert_eq!(sample_count(5.0, 10.0), 2);
        assert_eq!(sample_count(100.0, 1e-300), usize::MAX);
    }

    #[test]
    fn pose_is_continuous_across_the_tangent_points() {
        let p =
            problem(Vector3::y(), Vector3::new(300.0, 400.0, 500.0), Vector3::new(0.827, -0.3678, 0.4252));
        for candidate in plan(&p).candidates.iter().filter_map(|c| c.path()) {
            for s in [candidate.initial.length, candidate.initial.length + candidate.straight.length] {
                let (before, after) = (pose_at(candidate, s - 1e-9), pose_at(candidate, s + 1e-9));
                assert!(
                    (before.position - after.position).norm() < 1e-6,
                    "{}: position jumps at {s}",
                    candidate.kind
                );
                assert!(
                    (before.direction - after.direction).norm() < 1e-6,
                    "{}: direction jumps at {s}",
                    candidate.kind
                );
            }
            let end = pose_at(candidate, candidate.length);
            assert!((end.position - p.goal().position).norm() < 1e-6, "{}: ends at the goal", candidate.kind);
            assert_eq!(pose_at(candidate, -5.0).s, 0.0, "s is clamped");
        }
    }

    #[test]
    fn a_straight_line_path_samples_along_the_line() {
        let p = problem(Vector3::x(), Vector3::new(1000.0, 0.0, 0.0), Vector3::x());
        let plan = plan(&p);
        let straight = plan.candidates[0].path().unwrap();
        let samples = sample(straight, &p, 100.0);
        assert_eq!(samples.len(), 11);
        for (k, s) in samples.iter().enumerate() {
            assert!(
                (s.position - Vector3::new(100.0 * k as f64, 0.0, 0.0)).norm() < 1e-9,
                "sample {k}: {s:?}"
            );
            assert!((s.direction - Vector3::x()).norm() < 1e-12);
        }
    }
}
