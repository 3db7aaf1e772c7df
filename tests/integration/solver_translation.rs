//! Where a problem sits changes nothing: every fixture configuration moved up to the coordinate
//! bound gives the same lengths and the same found pattern as where it is, and a position past the
//! bound is refused with a pointer to it; and the one check a virtual goal of the wind search is
//! spared.

use csc3d::model::{
    COINCIDENT_DISTANCE, End, MAX_COORDINATE, MAX_DISTANCE_RATIO, ModelError, Pose, Problem, Vehicle,
    coordinate_limit,
};
use csc3d::solver::verify::verify;
use csc3d::solver::{Candidate, CscType, plan};
use nalgebra::Vector3;
use serde_json::json;

use crate::common::{Rng, figure4, paper_vehicle, reference_cases};

/// Relative agreement required between a translated plan and the original.
const LENGTH_REL: f64 = 1e-9;

fn translated(p: &Problem, by: &Vector3<f64>) -> Problem {
    let moved = |pose: &Pose| Pose::new(pose.position + by, pose.direction.into_inner()).unwrap();
    Problem::new(moved(p.start()), moved(p.goal()), *p.vehicle()).unwrap()
}

/// How much a length may move per metre that the start-goal offset moves: the translated inputs
/// are rounded to the ulp of their coordinates (1.2e-7 m at 1e9 m), so the moved problem is not
/// exactly the fixture's, and the lengths answer that difference, not where the problem sits.
const LENGTH_PER_OFFSET: f64 = 4.0;

#[test]
fn translating_any_fixture_case_up_to_the_coordinate_bound_changes_no_length() {
    let mut rng = Rng(1313);
    let mut failures = Vec::new();
    let (mut compared, mut beyond_rel, mut worst_rel) = (0, 0, 0.0f64);
    for case in reference_cases() {
        let here = plan(&case.problem);
        let offset = case.problem.goal().position - case.problem.start().position;
        let extent = [case.problem.start().position, case.problem.goal().position]
            .iter()
            .map(|p| p.amax())
            .fold(0.0, f64::max);
        for magnitude in [1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9] {
            // A random direction; at 1e9 the largest coordinate lands within a metre of the bound.
            let u = rng.unit();
            let by = if magnitude < MAX_COORDINATE {
                u * magnitude
            } else {
                u * ((MAX_COORDINATE - extent - 1.0) / u.amax())
            };
            let moved = translated(&case.problem, &by);
            let there = plan(&moved);
            // The moved problem exactly as it is, brought to the origin: its own offset.
            let moved_offset = moved.goal().position - moved.start().position;
            let at_origin = Problem::new(
                Pose::new(Vector3::zeros(), moved.start().direction.into_inner()).unwrap(),
                Pose::new(moved_offset, moved.goal().direction.into_inner()).unwrap(),
                *moved.vehicle(),
            )
            .unwrap();
            let same = plan(&at_origin);
            let rounding = (moved_offset - offset).norm();
            let rows = here.candidates.iter().zip(&there.candidates).zip(&same.candidates);
            for (kind, ((a, b), c)) in CscType::ALL.iter().zip(rows) {
                compared += 1;
                let context = format!("{} {kind} moved {magnitude:e} m", case.name);
                match (a.path(), b.path(), c.path()) {
                    (Some(a), Some(b), Some(c)) => {
                        let rel = (a.length - b.length).abs() / a.length;
                        worst_rel = worst_rel.max(rel);
                        if rel > LENGTH_REL {
                            beyond_rel += 1;
                        }
                        if (b.length - c.length).abs() > LENGTH_REL * c.length {
                            failures
                                .push(format!("{context}: {} there, {} at the origin", b.length, c.length));
                        }
                        if (a.length - b.length).abs() > LENGTH_REL * a.length + LENGTH_PER_OFFSET * rounding
                        {
                            failures.push(format!(
                                "{context}: {} at the fixture's position, {} moved (the inputs' rounding moved \
                                 the offset by {rounding:e} m)",
                                a.length, b.length
                            ));
                        }
                    }
                    (None, None, None) => {}
                    (a, b, c) => failures.push(format!(
                        "{context}: found {} at the fixture's position, {} moved, {} at the origin",
                        a.is_some(),
                        b.is_some(),
                        c.is_some()
                    )),
                }
            }
            assert_eq!(here.optimal, there.optimal, "{}: optimal moved {magnitude:e} m", case.name);
        }
    }
    eprintln!(
        "{compared} type-cases; {beyond_rel} beyond {LENGTH_REL:e} relative of the fixture's position (largest \
         {worst_rel:e}), each within what the rounding of its moved inputs explains"
    );
    assert!(
        failures.is_empty(),
        "{} of {compared} type-cases differ:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn a_position_just_past_the_bound_is_refused_with_its_pose() {
    let past = MAX_COORDINATE * (1.0 + 4.0 * f64::EPSILON);
    let v = paper_vehicle();
    let pose = |x: f64| Pose::new(Vector3::new(x, 0.0, 0.0), Vector3::y()).unwrap();
    let inside = Problem::new(pose(MAX_COORDINATE - 1000.0), pose(MAX_COORDINATE), v);
    assert!(inside.is_ok(), "on the bound is inside it: {inside:?}");
    match Problem::new(pose(past), pose(past + 1000.0), v) {
        Err(ModelError::OutOfRange { end: End::Start, coordinate, .. }) => {
            assert!(coordinate > MAX_COORDINATE)
        }
        other => panic!("expected the start out of range, got {other:?}"),
    }
    match Problem::new(pose(MAX_COORDINATE - 1000.0), pose(past), v) {
        Err(ModelError::OutOfRange { end: End::Goal, .. }) => {}
        other => panic!("expected the goal out of range, got {other:?}"),
    }
}

#[tokio::test]
async fn the_service_refuses_a_position_past_the_bound_with_a_pointer_to_it() {
    for (which, pointer) in [("start", "/start/position"), ("goal", "/goal/position")] {
        let mut body = figure4();
        body[which]["position"] = json!([0, -1.000000001e9, 0]);
        if which == "start" {
            body["goal"]["position"] = json!([300, -1.000000001e9 + 400.0, 500]);
        }
        let reply = crate::common::plan(&body).await;
        let problem = reply.problem(422);
        assert_eq!(problem["errors"][0]["pointer"], pointer, "{problem}");
        let detail = problem["errors"][0]["detail"].as_str().unwrap();
        assert!(detail.contains("-1.0000e9") && detail.contains("1e9"), "the true magnitudes: {detail}");
    }
}

#[test]
fn distances_far_below_and_far_above_the_limits_are_reported_as_they_are() {
    let v = paper_vehicle();
    let pose = |x: f64| Pose::new(Vector3::new(x, 0.0, 0.0), Vector3::y()).unwrap();
    let tiny = Problem::new(pose(0.0), pose(1e-300), v).unwrap_err().to_string();
    assert!(tiny.contains("distance 1.0000e-300 m") && tiny.contains("458.257 m"), "{tiny}");
    let huge = Problem::new(pose(0.0), pose(1e160), v).unwrap_err().to_string();
    assert!(huge.contains("distance 1.0000e160 m") && huge.contains("1.1456e9 m"), "{huge}");
    // Components whose squares overflow or underflow, on all three axes.
    let pose3 = |x: f64| Pose::new(Vector3::new(x, -x, x), Vector3::y()).unwrap();
    let huge = Problem::new(pose3(0.0), pose3(1e300), v).unwrap_err().to_string();
    assert!(huge.contains("distance 1.7321e300 m"), "{huge}");
    let tiny = Problem::new(pose3(0.0), pose3(3e-310), v).unwrap_err().to_string();
    assert!(tiny.contains("distance 5.1962e-310 m"), "{tiny}");
}

#[tokio::test]
async fn the_service_reports_tiny_and_huge_distances_with_their_magnitudes() {
    for (goal, expected) in [(1e-300, "distance 1.0000e-300 m"), (1e160, "distance 1.0000e160 m")] {
        let mut body = figure4();
        body["goal"]["position"] = json!([goal, 0, 0]);
        let reply = crate::common::plan(&body).await;
        let problem = reply.problem(422);
        assert!(problem["detail"].as_str().unwrap().contains(expected), "{problem}");
    }
}

/// Found by `cargo fuzz run solver`: turn radii of 2e-11 m, 1000 m from the origin. There the
/// caller's coordinates round each point by about 1e-13 m, half a percent of a radius, so the
/// path (verified relative to its start) could not be written in the caller's frame: its numbers
/// failed verification as the caller reads them. Such a frame is refused with its bound; the same
/// problem near the origin is solved, and every path verifies there in the caller's frame.
#[test]
fn a_frame_too_coarse_for_the_turn_radius_is_refused() {
    let vehicle = Vehicle::from_performance(2.55e-10, 11.48977152, 2.55e-10).unwrap();
    let start = Pose::new(
        Vector3::new(1.184807328180753e-303, 0.0, -1000.0),
        Vector3::new(-0.0007812304504103363, -0.007031074053693026, -0.9999749765252304),
    )
    .unwrap();
    let goal = Pose::new(
        Vector3::new(1.6777215e-5, -4.6289887048143715e-299, -1000.0),
        Vector3::new(-1.528888345105455e-5, -0.999999999883125, 8.305e-320),
    )
    .unwrap();
    let limit = coordinate_limit(&vehicle);
    assert!(limit < 1.0, "a 2e-11 m turn allows coordinates of {limit} m");
    match Problem::new(start, goal, vehicle) {
        Err(e @ ModelError::OutOfRange { end: End::Start, coordinate, .. }) => {
            assert_eq!(coordinate, -1000.0);
            assert!(e.to_string().contains("move the frame's origin nearer"), "{e}");
        }
        other => panic!("expected the start refused as out of range for the vehicle, got {other:?}"),
    }
    let up = Vector3::new(0.0, 0.0, 1000.0);
    let near = Problem::new(
        Pose { position: start.position + up, ..start },
        Pose { position: goal.position + up, ..goal },
        vehicle,
    )
    .unwrap();
    let plan = plan(&near);
    assert!(plan.candidates.iter().any(|c| c.path().is_some()), "near the origin the tiny vehicle has paths");
    for path in plan.candidates.iter().filter_map(Candidate::path) {
        if let Err(e) = verify(&near, path) {
            panic!("{} fails verification in the caller's frame: {e}", path.kind);
        }
    }
}

#[test]
fn a_virtual_goal_may_be_within_4_r_v_but_not_on_the_start() {
    let v = Vehicle::from_performance(15.0, 1.2002, 9.81).unwrap();
    let rv = v.vertical_radius();
    let pose = |x: f64| Pose::new(Vector3::new(x, 0.0, 0.0), Vector3::x()).unwrap();
    assert!(matches!(Problem::new(pose(0.0), pose(2.0 * rv), v), Err(ModelError::TooClose { .. })));
    let close = Problem::virtual_goal(pose(0.0), pose(2.0 * rv), v).unwrap();
    assert_eq!(close.distance(), 2.0 * rv);
    for on_start in [0.0, 0.5 * COINCIDENT_DISTANCE * rv] {
        let refused = Problem::virtual_goal(pose(0.0), pose(on_start), v);
        assert!(matches!(refused, Err(ModelError::TooClose { .. })), "{on_start}: {refused:?}");
    }
    // The other checks stand.
    let far = MAX_DISTANCE_RATIO * rv * 2.0;
    assert!(matches!(Problem::virtual_goal(pose(0.0), pose(far), v), Err(ModelError::TooFar { .. })));
}
