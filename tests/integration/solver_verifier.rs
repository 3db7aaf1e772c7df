//! The verifier says no: every check it makes, fed a path corrupted just past its tolerance (it
//! must fail, naming that check) and just inside it (it must pass, or for the three checks that
//! cannot be isolated, fail only at a later check).
//!
//! Each corruption keeps the rest of the path consistent, so that it is the named check and no
//! other that sees it: moving a tangent point along its arc tilts the tangent without moving the
//! straight off its line; changing a radius scales the arc about its fixed end; moving a centre
//! along the axis leaves every rotation unchanged.

use std::f64::consts::PI;

use csc3d::model::{Pose, Problem};
use csc3d::solver::verify::{ARC_KIND_SLACK, INCLINATION_TOL, Tolerances, angle_fits, verify};
use csc3d::solver::{Arc, ArcKind, CscPath, CscType, plan};
use nalgebra::{Rotation3, Vector3};

use crate::common::{paper_vehicle, problem};

/// Just past and just inside a tolerance.
const PAST: f64 = 1.01;
const INSIDE: f64 = 0.99;

fn paper() -> Problem {
    problem(
        Vector3::zeros(),
        Vector3::y(),
        Vector3::new(300.0, 400.0, 500.0),
        Vector3::new(0.8270, -0.3678, 0.4252),
        paper_vehicle(),
    )
}

/// The paper example's verified CSC1 path.
fn csc1(p: &Problem) -> CscPath {
    *plan(p).candidates[0].path().expect("the paper's CSC1")
}

/// The check `path` fails first, or `None` when it passes.
fn failure(p: &Problem, path: &CscPath) -> Option<&'static str> {
    verify(p, path).err().map(|e| e.what)
}

/// What went wrong over a test's checks, asserted once at the end so that a broken verifier is
/// reported check by check, not only at its first.
#[derive(Default)]
struct Report(Vec<String>);

impl Report {
    fn expect(&mut self, ok: bool, message: impl FnOnce() -> String) {
        if !ok {
            self.0.push(message());
        }
    }

    /// `corrupt(PAST)` must fail `what`, and `corrupt(INSIDE)` must pass.
    fn rejects_just_past(&mut self, what: &str, corrupt: impl Fn(f64) -> (Problem, CscPath)) {
        let (problem, path) = corrupt(PAST);
        let past = failure(&problem, &path);
        self.expect(past == Some(what), || format!("{PAST} x tolerance must fail `{what}`, got {past:?}"));
        let (problem, path) = corrupt(INSIDE);
        let inside = failure(&problem, &path);
        self.expect(inside.is_none(), || {
            format!("{INSIDE} x tolerance of `{what}` must pass, got {inside:?}")
        });
    }

    /// `corrupt(PAST)` must fail `what`, and `corrupt(INSIDE)` must not fail it (a later check
    /// may: these corruptions cannot be isolated).
    fn rejects_past_passes_inside(&mut self, what: &str, corrupt: impl Fn(f64) -> (Problem, CscPath)) {
        let (problem, path) = corrupt(PAST);
        let past = failure(&problem, &path);
        self.expect(past == Some(what), || format!("{PAST} x tolerance must fail `{what}`, got {past:?}"));
        let (problem, path) = corrupt(INSIDE);
        let inside = failure(&problem, &path);
        self.expect(inside != Some(what), || format!("{INSIDE} x tolerance of `{what}` must pass it"));
    }

    fn assert_none(self) {
        assert!(self.0.is_empty(), "{} check(s) misjudged:\n{}", self.0.len(), self.0.join("\n"));
    }
}

/// A unit vector normal to `v`.
fn normal_to(v: &Vector3<f64>) -> Vector3<f64> {
    v.cross(&Vector3::new(0.3, -0.5, 0.8)).normalize()
}

/// `v` turned by `angle` (so that `|v' - v| = 2 sin(angle / 2)`) about a normal of it.
fn turned(v: &Vector3<f64>, angle: f64) -> Vector3<f64> {
    let w = normal_to(v);
    *v * angle.cos() + w * angle.sin()
}

/// The angle whose chord `|v' - v|` is `d`.
fn chord_angle(d: f64) -> f64 {
    2.0 * (d / 2.0).asin()
}

fn rotate(arc: &Arc, angle: f64, point: &Vector3<f64>) -> Vector3<f64> {
    Rotation3::from_axis_angle(&arc.axis, angle) * (point - arc.center) + arc.center
}

/// Recomputes the straight from its (moved) ends and the total from the pieces.
fn rejoin(mut path: CscPath) -> CscPath {
    path.straight.length = (path.straight.end - path.straight.start).norm();
    path.length = path.initial.length + path.straight.length + path.final_arc.length;
    path
}

fn with_start(p: &Problem, position: Vector3<f64>, direction: Vector3<f64>) -> Problem {
    Problem::new(Pose::new(position, direction).unwrap(), *p.goal(), *p.vehicle()).unwrap()
}

fn with_goal(p: &Problem, position: Vector3<f64>, direction: Vector3<f64>) -> Problem {
    Problem::new(*p.start(), Pose::new(position, direction).unwrap(), *p.vehicle()).unwrap()
}

#[test]
fn the_paper_path_passes_with_its_tolerances() {
    let p = paper();
    let tol = Tolerances::for_problem(&p);
    let found = verify(&p, &csc1(&p)).expect("verified");
    assert!(found.position_error < tol.position * 1e-3, "{found:?} against {tol:?}");
    assert!(found.direction_error < tol.direction * 1e-3, "{found:?} against {tol:?}");
    assert!(found.radius_error <= tol.radius * 1e-3, "{found:?} against {tol:?}");
    assert!(found.length_error <= tol.length * 1e-1, "{found:?} against {tol:?}");
}

#[test]
fn the_tolerances_are_the_documented_ones() {
    // Written out from their definitions, so that the rejection tests' thresholds (taken from
    // Tolerances::for_problem) cannot drift with the function they test.
    let p = paper();
    let (d, rv, rh) = (p.distance(), p.vehicle().vertical_radius(), p.vehicle().horizontal_radius());
    let slack = 64.0 * f64::EPSILON * 500.0; // the start-goal offset's largest component
    let expected = Tolerances {
        position: 1e-8 * (d + rv) + slack,
        direction: 1e-8 + slack / rh,
        radius: 1e-9 * rv,
        length: 1e-12 * (d + rv),
    };
    assert_eq!(Tolerances::for_problem(&p), expected);
}

#[test]
fn an_endpoint_off_the_start_or_the_goal_is_rejected() {
    let p = paper();
    let mut report = Report::default();
    let tol = Tolerances::for_problem(&p).position;
    let e = normal_to(&Vector3::y());
    report.rejects_just_past("initial arc starts at the start", |k| {
        (with_start(&p, e * (k * tol), Vector3::y()), csc1(&p))
    });
    let goal = p.goal();
    report.rejects_just_past("final arc ends at the goal", |k| {
        (with_goal(&p, goal.position + e * (k * tol), goal.direction.into_inner()), csc1(&p))
    });
    report.assert_none();
}

#[test]
fn a_wrong_direction_at_the_start_or_the_goal_is_rejected() {
    let p = paper();
    let mut report = Report::default();
    let tol = Tolerances::for_problem(&p).direction;
    report.rejects_just_past("initial arc starts along v1", |k| {
        (with_start(&p, Vector3::zeros(), turned(&Vector3::y(), chord_angle(k * tol))), csc1(&p))
    });
    let goal = p.goal();
    report.rejects_just_past("final arc ends along v2", |k| {
        let v2 = turned(&goal.direction, chord_angle(k * tol));
        (with_goal(&p, goal.position, v2), csc1(&p))
    });
    report.assert_none();
}

#[test]
fn a_kink_at_either_tangent_point_is_rejected() {
    let p = paper();
    let mut report = Report::default();
    let tol = Tolerances::for_problem(&p).direction;
    // P1 slides forward along the initial arc: the arc's end direction turns away from x.
    report.rejects_just_past("initial arc ends along the straight", |k| {
        let mut path = csc1(&p);
        let da = chord_angle(k * tol);
        path.initial.angle += da;
        path.initial.end = rotate(&path.initial, path.initial.angle, &path.initial.start);
        path.initial.length = path.initial.radius * path.initial.angle;
        path.straight.start = path.initial.end;
        (p, rejoin(path))
    });
    // P2 slides back along the final arc.
    report.rejects_just_past("final arc starts along the straight", |k| {
        let mut path = csc1(&p);
        let da = chord_angle(k * tol);
        path.final_arc.start = rotate(&path.final_arc, -da, &path.final_arc.start);
        path.final_arc.angle += da;
        path.final_arc.length = path.final_arc.radius * path.final_arc.angle;
        path.straight.end = path.final_arc.start;
        (p, rejoin(path))
    });
    report.assert_none();
}

#[test]
fn a_radius_off_the_law_of_its_plane_is_rejected_for_either_arc() {
    let p = paper();
    let mut report = Report::default();
    let tol = Tolerances::for_problem(&p).radius;
    // The initial arc scaled about its start: same start, start direction and end direction.
    report.rejects_just_past("radius is the radius law of its plane", |k| {
        let mut path = csc1(&p);
        let arc = &mut path.initial;
        let r = arc.radius + k * tol;
        arc.center = arc.start + (arc.center - arc.start) * (r / arc.radius);
        arc.radius = r;
        arc.end = rotate(arc, arc.angle, &arc.start);
        arc.length = r * arc.angle;
        path.straight.start = path.initial.end;
        (p, rejoin(path))
    });
    // The final arc scaled about its end, the goal.
    report.rejects_just_past("radius is the radius law of its plane", |k| {
        let mut path = csc1(&p);
        let arc = &mut path.final_arc;
        let r = arc.radius + k * tol;
        arc.center = arc.end + (arc.center - arc.end) * (r / arc.radius);
        arc.radius = r;
        arc.start = rotate(arc, -arc.angle, &arc.end);
        arc.length = r * arc.angle;
        path.straight.end = path.final_arc.start;
        let path = rejoin(path);
        let failed = verify(&p, &path).err().map(|e| e.part);
        assert!(failed.is_none() || failed == Some("final arc"), "{failed:?}");
        (p, path)
    });
    report.assert_none();
}

#[test]
fn an_arc_turning_the_wrong_way_round_for_its_kind_is_rejected() {
    let p = paper();
    // CSC1's arcs turn by less than pi: labelled long, either arc is wrong.
    let mut report = Report::default();
    for (kind, part) in [(CscType::Csc3, "initial arc"), (CscType::Csc2, "final arc")] {
        let path = CscPath { kind, ..csc1(&p) };
        let angle = if part == "initial arc" { path.initial.angle } else { path.final_arc.angle };
        let failed = verify(&p, &path).err().map(|e| (e.part, e.what, e.value, e.tolerance));
        // The error says what was measured and the bound it missed: a long arc turns by at least pi.
        let expected = (part, "angle fits the arc kind", angle, PI - ARC_KIND_SLACK);
        report.expect(failed == Some(expected), || {
            format!("{kind}: a short {part} labelled long must fail {expected:?}, got {failed:?}")
        });
    }
    // And a long arc labelled short: the bound it missed is pi from above.
    let csc4 = *plan(&p).candidates[3].path().unwrap();
    let failed =
        verify(&p, &CscPath { kind: CscType::Csc2, ..csc4 }).err().map(|e| (e.part, e.what, e.tolerance));
    report.expect(failed == Some(("initial arc", "angle fits the arc kind", PI + ARC_KIND_SLACK)), || {
        format!("a long initial arc labelled short: got {failed:?}")
    });
    report.assert_none();
    // The boundary is a half turn with ARC_KIND_SLACK either way.
    for (kind, inside, past) in [
        (ArcKind::Short, PI + INSIDE * ARC_KIND_SLACK, PI + PAST * ARC_KIND_SLACK),
        (ArcKind::Long, PI - INSIDE * ARC_KIND_SLACK, PI - PAST * ARC_KIND_SLACK),
    ] {
        assert!(angle_fits(kind, inside), "{kind:?} at {inside}");
        assert!(!angle_fits(kind, past), "{kind:?} at {past}");
    }
    assert!(angle_fits(ArcKind::Short, 0.0) && !angle_fits(ArcKind::Short, -1e-300));
    assert!(
        angle_fits(ArcKind::Long, std::f64::consts::TAU)
            && !angle_fits(ArcKind::Long, std::f64::consts::TAU + 1e-12)
    );
    assert!(!angle_fits(ArcKind::Short, f64::NAN) && !angle_fits(ArcKind::Long, f64::NAN));
}

#[test]
fn lengths_that_do_not_add_up_are_rejected() {
    let p = paper();
    let mut report = Report::default();
    let tol = Tolerances::for_problem(&p);
    report.rejects_just_past("lengths add up", |k| {
        let mut path = csc1(&p);
        path.length += k * tol.length;
        (p, path)
    });
    // An arc's length against radius x angle, the total kept consistent with it.
    report.rejects_just_past("length is radius * angle", |k| {
        let mut path = csc1(&p);
        path.final_arc.length += k * tol.length;
        path.length += k * tol.length;
        (p, path)
    });
    report.assert_none();
}

#[test]
fn a_straight_that_does_not_join_the_arcs_is_rejected() {
    let p = paper();
    let mut report = Report::default();
    let tol = Tolerances::for_problem(&p).position;
    // P1 moved off the initial arc's end along the arc's axis (normal to the straight).
    report.rejects_just_past("straight starts where the initial arc ends", |k| {
        let mut path = csc1(&p);
        path.straight.start += path.initial.axis.into_inner() * (k * tol);
        (p, path)
    });
    // The straight's declared length (and the total with it) off its ends' distance.
    report.rejects_just_past("ends at start + length * direction", |k| {
        let mut path = csc1(&p);
        path.straight.length += k * tol;
        path.length += k * tol;
        (p, path)
    });
    // P2 moved along the straight, away from the final arc's start.
    report.rejects_just_past("final arc starts where the straight ends", |k| {
        let mut path = csc1(&p);
        path.straight.end += path.straight.direction.into_inner() * (k * tol);
        path.straight.length += k * tol;
        path.length += k * tol;
        (p, path)
    });
    // A negative length: the straight would be flown backwards.
    report.rejects_past_passes_inside("length is not negative", |k| {
        let mut path = csc1(&p);
        path.straight.length = if k > 1.0 { -f64::MIN_POSITIVE } else { 0.0 };
        (p, path)
    });
    report.assert_none();
}

#[test]
fn an_arc_that_is_not_a_circle_about_its_axis_is_rejected() {
    let p = paper();
    let mut report = Report::default();
    let tol = Tolerances::for_problem(&p).position;
    // The centre moved along the axis: every rotation and direction is unchanged, but the start
    // is no longer in the plane of the circle.
    report.rejects_just_past("start lies in the plane of the axis", |k| {
        let mut path = csc1(&p);
        path.initial.center += path.initial.axis.into_inner() * (k * tol);
        (p, path)
    });
    // The end moved along the axis (the straight with it): directions are unchanged, but rotating
    // the start no longer gives the end.
    report.rejects_just_past("rotating start by angle gives end", |k| {
        let mut path = csc1(&p);
        let shift = path.initial.axis.into_inner() * (k * tol);
        path.initial.end += shift;
        path.straight.start += shift;
        (p, path)
    });
    // The centre moved towards the start in the plane: the start is no longer one radius away.
    // This moves the directions too, so just inside, a direction check may be the one that fails.
    report.rejects_past_passes_inside("start is one radius from the centre", |k| {
        let mut path = csc1(&p);
        let radial = (path.initial.start - path.initial.center).normalize();
        path.initial.center += radial * (k * tol);
        (p, path)
    });
    // The declared inclination off the axis' own.
    report.rejects_just_past("inclination matches the axis", |k| {
        let mut path = csc1(&p);
        let psi = path.final_arc.inclination;
        // d(sin psi) = cos psi d(psi): the sine moves by k x the tolerance.
        path.final_arc.inclination = psi + k * INCLINATION_TOL / psi.cos();
        (p, path)
    });
    report.assert_none();
}

#[test]
fn verification_ignores_where_the_problem_sits() {
    // The same path and problem moved 0.9e9 m: the same figures to rounding, the same tolerances.
    let p = paper();
    let path = csc1(&p);
    let by = Vector3::new(0.9e9, -0.6e9, 0.3e9);
    let moved =
        problem(by, Vector3::y(), p.goal().position + by, p.goal().direction.into_inner(), paper_vehicle());
    let (near, far) = (Tolerances::for_problem(&p), Tolerances::for_problem(&moved));
    assert!((far.position - near.position).abs() <= 1e-9 * near.position, "{near:?} {far:?}");
    assert!((far.direction - near.direction).abs() <= 1e-9 * near.direction, "{near:?} {far:?}");
    let moved_path = plan(&moved).candidates[0].path().copied().unwrap();
    assert!((moved_path.length - path.length).abs() <= 1e-9 * path.length);
    assert_eq!(moved_path.initial.start, moved.start().position, "the path starts at the start, exactly");
    assert_eq!(moved_path.final_arc.end, moved.goal().position, "and ends at the goal, exactly");
}
