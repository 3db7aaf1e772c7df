//! One regression test per degenerate case of MODEL.md section 4, named after the case, plus the
//! near-U-turn families checked against a much denser seeding search.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use approx::assert_relative_eq;
use csc3d::model::{Problem, Vehicle};
use csc3d::solver::{Plan, RINGS_ANGLE, SeedOptions, plan, plan_with};
use nalgebra::Vector3;

use crate::common::{Rng, paper_vehicle, problem};
use crate::solver_properties::assert_sane;

fn solve(x0: [f64; 3], v1: [f64; 3], xf: [f64; 3], v2: [f64; 3]) -> (Problem, Plan) {
    let p = problem(x0.into(), v1.into(), xf.into(), v2.into(), paper_vehicle());
    let plan = plan(&p);
    assert_sane(&p, &plan, &format!("{x0:?} {v1:?} -> {xf:?} {v2:?}"));
    (p, plan)
}

fn length(plan: &Plan, i: usize) -> Option<f64> {
    plan.candidates[i].path().map(|p| p.length)
}

fn r_h() -> f64 {
    paper_vehicle().horizontal_radius()
}

fn r_v() -> f64 {
    paper_vehicle().vertical_radius()
}

#[test]
fn straight_line_configuration_is_the_straight_segment_and_loops() {
    let (_, plan) = solve([0.0; 3], [1.0, 0.0, 0.0], [1000.0, 0.0, 0.0], [1.0, 0.0, 0.0]);
    let csc1 = plan.candidates[0].path().unwrap();
    assert_relative_eq!(csc1.length, 1000.0, epsilon = 1e-9);
    assert_eq!((csc1.initial.angle, csc1.final_arc.angle), (0.0, 0.0));
    // A long arc there is a full loop in the least inclined plane (horizontal: r_h).
    assert_relative_eq!(length(&plan, 1).unwrap(), 1000.0 + TAU * r_h(), epsilon = 1e-9);
    assert_relative_eq!(length(&plan, 2).unwrap(), 1000.0 + TAU * r_h(), epsilon = 1e-9);
    assert_relative_eq!(length(&plan, 3).unwrap(), 1000.0 + 2.0 * TAU * r_h(), epsilon = 1e-9);
    assert_eq!(plan.optimal_path().unwrap().kind, csc3d::solver::CscType::Csc1);
}

#[test]
fn straight_line_configuration_at_an_angle_loops_in_the_least_inclined_plane() {
    let d = Vector3::new(3.0, 4.0, 5.0).normalize();
    let xf = d * 900.0;
    let (_, plan) = solve([0.0; 3], d.into(), xf.into(), d.into());
    assert_relative_eq!(length(&plan, 0).unwrap(), 900.0, epsilon = 1e-9);
    // The least inclined plane through d is inclined by d's elevation.
    let loop_radius = paper_vehicle().radius(d.z.asin());
    assert_relative_eq!(length(&plan, 1).unwrap(), 900.0 + TAU * loop_radius, epsilon = 1e-8);
    let loop_arc = plan.candidates[1].path().unwrap().final_arc;
    assert_relative_eq!(loop_arc.inclination, d.z.asin(), epsilon = 1e-9);
}

#[test]
fn vertical_straight_line_configuration_loops_with_r_v() {
    let (_, plan) = solve([0.0; 3], [0.0, 0.0, 1.0], [0.0, 0.0, 1000.0], [0.0, 0.0, 1.0]);
    assert_relative_eq!(length(&plan, 0).unwrap(), 1000.0, epsilon = 1e-9);
    assert_relative_eq!(length(&plan, 1).unwrap(), 1000.0 + TAU * r_v(), epsilon = 1e-8);
}

#[test]
fn vertical_start_direction_gives_verified_finite_answers() {
    for v1 in [[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]] {
        let (_, plan) = solve([0.0; 3], v1, [300.0, 400.0, 500.0], [0.8270, -0.3678, 0.4252]);
        let path = plan.optimal_path().expect("a path");
        // Every plane through a vertical direction is vertical: the initial radius is r_v.
        assert_relative_eq!(path.initial.radius, r_v(), max_relative = 1e-12);
        assert_relative_eq!(path.initial.inclination, FRAC_PI_2, epsilon = 1e-9);
    }
}

#[test]
fn vertical_goal_direction_gives_verified_finite_answers() {
    for v2 in [[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]] {
        let (_, plan) = solve([0.0; 3], [0.0, 1.0, 0.0], [300.0, 400.0, 500.0], v2);
        let path = plan.optimal_path().expect("a path");
        assert_relative_eq!(path.final_arc.radius, r_v(), max_relative = 1e-12);
    }
}

#[test]
fn exactly_reversed_headings_across_the_line_are_two_quarter_turns() {
    // Heading +y to a goal 1000 m along +x, arriving heading -y: right quarter turn, straight,
    // right quarter turn, all horizontal.
    let (_, plan) = solve([0.0; 3], [0.0, 1.0, 0.0], [1000.0, 0.0, 0.0], [0.0, -1.0, 0.0]);
    let best = plan.optimal_path().unwrap();
    assert_relative_eq!(best.length, PI * r_h() + 1000.0 - 2.0 * r_h(), epsilon = 1e-8);
    assert_relative_eq!(best.initial.angle, FRAC_PI_2, epsilon = 1e-9);
    assert_relative_eq!(best.initial.inclination, 0.0, epsilon = 1e-9);
}

#[test]
fn exactly_reversed_headings_along_the_line_give_finite_answers() {
    // Facing each other on the line: a continuum of planes carries a solution; the horizontal one
    // (least inclined) is the shortest, and it must be the same flown either way.
    let (p, plan) = solve([0.0; 3], [1.0, 0.0, 0.0], [1000.0, 0.0, 0.0], [-1.0, 0.0, 0.0]);
    let forward = plan.optimal_path().unwrap().length;
    let backward = csc3d::solver::plan(&p.reversed()).optimal_path().unwrap().length;
    assert_relative_eq!(forward, backward, max_relative = 1e-9);
    assert!(plan.optimal_path().unwrap().initial.inclination < 1e-9);
}

#[test]
fn goal_straight_behind_the_start_is_two_half_turns() {
    // Same heading, goal 1000 m straight behind: half turn, straight back, half turn.
    let (_, plan) = solve([0.0; 3], [1.0, 0.0, 0.0], [-1000.0, 0.0, 0.0], [1.0, 0.0, 0.0]);
    let best = plan.optimal_path().unwrap();
    assert_relative_eq!(best.length, 1000.0 + TAU * r_h(), epsilon = 1e-8);
    assert_relative_eq!(best.initial.angle, PI, epsilon = 1e-9);
    assert_relative_eq!(best.final_arc.angle, PI, epsilon = 1e-9);
}

#[test]
fn u_turn_behind_start_has_no_short_short() {
    // Goal behind the start, flying away from it: the first turn must exceed a half turn.
    let (_, plan) = solve([0.0; 3], [1.0, 0.0, 0.0], [-1000.0, 0.0, 0.0], [-1.0, 0.0, 0.0]);
    assert!(plan.candidates[0].path().is_none(), "CSC1 exists: {:?}", plan.candidates[0]);
    let csc3 = plan.candidates[2].path().expect("CSC3");
    assert!(csc3.initial.angle > PI, "{}", csc3.initial.angle);
}

#[test]
fn goal_almost_straight_behind_the_start_is_found() {
    // A hair off the line: the half turns tilt towards the offset; all found types verify and
    // agree with a dense search.
    let (p, plan) = solve([0.0; 3], [1.0, 0.0, 0.0], [-1000.0, 1.0, 0.5], [1.0, 0.0, 0.0]);
    assert!(plan.optimal_path().is_some());
    assert_agrees_with_dense_search(&p, &plan, "almost behind");
}

#[test]
fn tangent_parallel_to_the_start_direction_has_a_zero_initial_arc() {
    // Straight ahead 600 m, then a horizontal quarter turn left: the initial arc has angle 0.
    let r = r_h();
    let (_, plan) = solve([0.0; 3], [1.0, 0.0, 0.0], [600.0 + r, r, 0.0], [0.0, 1.0, 0.0]);
    let csc1 = plan.candidates[0].path().unwrap();
    assert_relative_eq!(csc1.length, 600.0 + FRAC_PI_2 * r, epsilon = 1e-7);
    assert!(csc1.initial.angle < 1e-7, "{}", csc1.initial.angle);
    assert!(csc1.initial.length.is_finite() && csc1.initial.radius.is_finite());
}

#[test]
fn far_from_the_origin_and_far_apart_stays_exact() {
    let offset = Vector3::new(6.4e6, -3.1e6, 2.0e5);
    let (_, near) = solve([0.0; 3], [0.0, 1.0, 0.0], [300.0, 400.0, 500.0], [0.8270, -0.3678, 0.4252]);
    let xf = offset + Vector3::new(300.0, 400.0, 500.0);
    let (_, far) = solve(offset.into(), [0.0, 1.0, 0.0], xf.into(), [0.8270, -0.3678, 0.4252]);
    for i in 0..4 {
        assert_relative_eq!(length(&near, i).unwrap(), length(&far, i).unwrap(), max_relative = 1e-9);
    }
    // Hundreds of kilometres: CSC1 is the distance plus what the turns add.
    let (p, long) = solve([0.0; 3], [0.0, 1.0, 0.0], [3.0e5, 4.0e5, 1.0e3], [1.0, 0.0, 0.0]);
    let l = length(&long, 0).unwrap();
    assert!(l > p.distance() && l < p.distance() + PI * r_v(), "{l}");
}

/// The paper's example scaled down to 1e-300 m: every length scales with it. The plain norm of a
/// displacement that small underflows (its squares leave the normal range), which once made the
/// straight segment 0 m long and a path shorter than the straight line (found by the fuzzer).
#[test]
fn a_problem_near_1e_300_metres_is_the_same_problem_scaled() {
    let scale = 1e-300;
    let v = paper_vehicle();
    let tiny = Vehicle::from_radii(v.horizontal_radius() * scale, v.vertical_radius() * scale).unwrap();
    let (v1, v2) = (Vector3::new(0.0, 1.0, 0.0), Vector3::new(0.8270, -0.3678, 0.4252));
    let xf = Vector3::new(300.0, 400.0, 500.0);
    let ours = plan(&problem(Vector3::zeros(), v1, xf * scale, v2, tiny));
    let reference = plan(&problem(Vector3::zeros(), v1, xf, v2, v));
    for i in 0..4 {
        let (a, b) = (length(&ours, i).expect("found at 1e-300"), length(&reference, i).unwrap());
        assert_relative_eq!(a / scale, b, max_relative = 1e-9);
    }
    let straight = ours.path(csc3d::solver::CscType::ALL[0]).unwrap().straight.length;
    assert_relative_eq!(
        straight / scale,
        reference.path(csc3d::solver::CscType::ALL[0]).unwrap().straight.length,
        max_relative = 1e-9
    );
}

#[test]
fn a_vehicle_with_nearly_equal_radii_is_handled() {
    let v = Vehicle::from_radii(100.0, 100.0 * (1.0 + 1e-9)).unwrap();
    let p = problem(Vector3::zeros(), Vector3::y(), Vector3::new(300.0, 400.0, 500.0), Vector3::x(), v);
    let plan = plan(&p);
    assert_sane(&p, &plan, "nearly equal radii");
    assert!(plan.optimal_path().is_some());
}

fn dense() -> SeedOptions {
    SeedOptions::near_collinear()
}

/// The default search finds every type the dense one does, and a root no longer than it.
fn assert_agrees_with_dense_search(p: &Problem, ours: &Plan, label: &str) {
    assert_agrees_with(p, ours, &dense(), label);
}

/// The default search finds every type that the search with `options` finds, and a root no
/// longer than it.
fn assert_agrees_with(p: &Problem, ours: &Plan, options: &SeedOptions, label: &str) {
    let reference = plan_with(p, options);
    for i in 0..4 {
        match (length(ours, i), length(&reference, i)) {
            (Some(a), Some(b)) => {
                assert!(a <= b + 1e-6 * b, "{label} CSC{}: default {a}, dense {b}\n{p:?}", i + 1)
            }
            (None, Some(b)) => panic!("{label} CSC{}: default none, dense {b}\n{p:?}", i + 1),
            _ => {}
        }
    }
}

#[test]
fn near_u_turn_configurations_agree_with_a_dense_search() {
    let mut rng = Rng(7);
    for i in 0..120 {
        let vehicle = rng.vehicle();
        let rv = vehicle.vertical_radius();
        let dhat = rng.unit();
        let d = dhat * rng.range(4.05, 12.0) * rv;
        let x0 = Vector3::new(rng.range(-1e3, 1e3), rng.range(-1e3, 1e3), rng.range(-1e3, 1e3));
        let near_back =
            |rng: &mut Rng, spread: f64| (-dhat + rng.unit() * rng.range(0.0, spread)).normalize();
        // Start, goal or both heading close to straight away from the other end.
        let (v1, v2) = match i % 3 {
            0 => (near_back(&mut rng, 0.3), near_back(&mut rng, 0.3)),
            1 => (near_back(&mut rng, 0.05), rng.unit()),
            _ => (rng.unit(), near_back(&mut rng, 0.05)),
        };
        let p = problem(x0, v1, x0 + d, v2, vehicle);
        let ours = plan(&p);
        assert_sane(&p, &ours, &format!("near-U-turn case {i}"));
        assert_agrees_with_dense_search(&p, &ours, &format!("near-U-turn case {i}"));
    }
}

/// The default search samples only the pole rings a problem needs: all six when the lines of the
/// directions are within 0.036 degrees, none beyond `RINGS_ANGLE` (11.25 degrees); the dense one
/// always samples its own. Both arcs near a half turn is where the rings matter most.
#[test]
fn double_u_turns_with_only_the_rings_they_need_agree_with_a_dense_search() {
    let mut rng = Rng(31);
    for i in 0..80 {
        let vehicle = rng.vehicle();
        let rv = vehicle.vertical_radius();
        let dhat = rng.unit();
        let d = dhat * rng.range(4.05, 12.0) * rv;
        let v1 = (-dhat + rng.unit() * rng.range(0.0, 0.2)).normalize();
        // v2: v1 turned about an axis across it, by 1/1000 to 1.4 times RINGS_ANGLE (uniform in
        // its logarithm), so that every number of rings is taken.
        let axis = v1.cross(&rng.unit()).normalize();
        let angle = RINGS_ANGLE * 1.4 * 10f64.powf(-rng.range(0.0, 3.15));
        let v2 = v1 * angle.cos() + axis.cross(&v1) * angle.sin();
        let p = problem(Vector3::zeros(), v1, d, v2, vehicle);
        let ours = plan(&p);
        let label = format!("double U-turn case {i}, lines {:.4} degrees apart", angle.to_degrees());
        assert_sane(&p, &ours, &label);
        assert_agrees_with_dense_search(&p, &ours, &label);
    }
}

#[test]
fn goals_just_beyond_four_vertical_radii_agree_with_a_dense_search() {
    let mut rng = Rng(8);
    for i in 0..60 {
        let vehicle = rng.vehicle();
        let d = rng.unit() * rng.range(4.0001, 4.3) * vehicle.vertical_radius();
        let p = problem(Vector3::zeros(), rng.unit(), d, rng.unit(), vehicle);
        let ours = plan(&p);
        assert_sane(&p, &ours, &format!("close case {i}"));
        assert_agrees_with_dense_search(&p, &ours, &format!("close case {i}"));
    }
}

#[test]
fn near_full_loop_final_arc_is_found() {
    // Found by the reversal property: CSC4's final arc turns 2 pi - 0.035 rad (x within 2 degrees
    // of v2), where the loop's plane barely moves the chord; it is seeded from the reversed
    // problem's cap around its pole. Flown backwards the same root is CSC4's initial arc.
    let vehicle = Vehicle::from_performance(19.8984602633848, 2.115545576839887, 9.80665).unwrap();
    let p = problem(
        Vector3::new(527.7797061130336, 832.5129185277722, 191.4991627717493),
        Vector3::new(-0.42401744170884753, 0.02436335257646271, -0.9053262595207978),
        Vector3::new(485.4284111725468, 692.7363178926971, -172.20833295639653),
        Vector3::new(-0.0813183012453445, -0.34391127239147645, -0.9354744093798862),
        vehicle,
    );
    let plan = plan(&p);
    assert_sane(&p, &plan, "near full loop");
    let csc4 = plan.candidates[3].path().expect("CSC4 exists (834.6837 m flown backwards)");
    assert_relative_eq!(csc4.length, 834.6836925108, epsilon = 1e-6);
    assert!(csc4.final_arc.angle > TAU - 0.05, "{}", csc4.final_arc.angle);
    assert_agrees_with_dense_search(&p, &plan, "near full loop");
}

/// Where an arc is a near-full loop, or the directions are near-collinear, the closure residual
/// hardly constrains some plane angle, and the tolerance alone left the length free within
/// 1e-6 to 1e-5 m: the default and the dense searches converged to the same root with lengths
/// that far apart. Converged roots there are pinned with a Gauss-Newton step more, and the two
/// searches now agree to 1e-7 m. (Cases 109 of `seeding_stress straight` and 1075 of
/// `seeding_stress nearcoll`, whose dense search was at twice the usual density.)
#[test]
fn ill_conditioned_roots_have_the_same_length_from_any_search() {
    let cases = [
        (
            "near-full final loop",
            (13.637995629158556, 2.4841824980215663),
            [-892.81615057297, 285.8762500723892, 224.82309307187734],
            [0.7585450488043384, -0.6452537275409582, -0.09086823443273608],
            [-790.5870316713558, 198.9355775086243, 212.5104136491297],
            [0.7585843464254315, -0.6451373356586642, -0.09136524228359968],
            1,
        ),
        (
            "near-collinear",
            (35.1588632925383, 1.2310093540112044),
            [-942.2158450430818, 777.3352258332193, -118.28560480652288],
            [-0.45069048123593425, -0.7703954161945246, -0.45096451393628234],
            [-2048.0284672777357, -1054.3564873858058, -1212.9885484121392],
            [0.45977652789811213, 0.7624332783907738, 0.4553032400458547],
            2,
        ),
    ];
    for (label, (airspeed, load_factor), x0, v1, xf, v2, scale) in cases {
        let vehicle =
            Vehicle::from_performance(airspeed, load_factor, csc3d::model::STANDARD_GRAVITY).unwrap();
        let p = problem(x0.into(), v1.into(), xf.into(), v2.into(), vehicle);
        let ours = plan(&p);
        assert_sane(&p, &ours, label);
        let reference = plan_with(&p, &dense().denser(scale));
        let csc4 = |plan: &Plan| plan.candidates[3].path().map(|path| path.length);
        let (a, b) = (csc4(&ours).expect("CSC4 by default"), csc4(&reference).expect("CSC4 densely"));
        assert!((a - b).abs() < 1e-7, "{label} CSC4: default {a}, dense {b} ({:.3e} m apart)", a - b);
    }
}

#[test]
fn far_goals_find_every_type_up_to_the_distance_limit() {
    // Up to MAX_DISTANCE_RATIO r_v, where the cone that can hold a root is far narrower than a
    // grid cell and the straight-line seeds carry the search; every type exists and verifies.
    // The poses sit at -d/2 and d/2 (halving is exact, so the goal is exactly d from the start):
    // 9.9e6 r_v of this vehicle is 1.1e9 m, beyond the coordinate bound from a start at the origin.
    let v = paper_vehicle();
    let mut rng = Rng(9);
    for ratio in [50.0, 1e3, 1e5, 9.9e6] {
        for i in 0..10 {
            let d = rng.unit() * ratio * v.vertical_radius();
            let p = problem(-d / 2.0, rng.unit(), d / 2.0, rng.unit(), v);
            let plan = plan(&p);
            assert_sane(&p, &plan, &format!("far case {i} at {ratio} r_v"));
            for c in &plan.candidates {
                let path = c.path().unwrap_or_else(|| panic!("far case {i} at {ratio} r_v: {:?}", c));
                // The turns add at most two full loops and the detours they cause.
                assert!(path.length - p.distance() < 4.0 * TAU * v.vertical_radius(), "{}", path.length);
            }
        }
    }
}

#[test]
fn vertical_plane_configurations_agree_with_a_dense_search() {
    // Everything in the plane y = 0. Roots just off the pole x = v1 (an initial arc of a few
    // degrees) were missed while the pole cell alone seeded them: its plane angle is inert.
    let mut rng = Rng(10);
    for i in 0..150 {
        let vehicle = rng.vehicle();
        let angle = |rng: &mut Rng| rng.range(0.0, TAU);
        let dir = |a: f64| Vector3::new(a.cos(), 0.0, a.sin());
        let (a1, a2, ad) = (angle(&mut rng), angle(&mut rng), angle(&mut rng));
        let d = dir(ad) * rng.range(4.05, 12.0) * vehicle.vertical_radius();
        let p = problem(Vector3::zeros(), dir(a1), d, dir(a2), vehicle);
        let ours = plan(&p);
        assert_sane(&p, &ours, &format!("vertical-plane case {i}"));
        assert_agrees_with_dense_search(&p, &ours, &format!("vertical-plane case {i}"));
    }
}

#[test]
fn near_collinear_configurations_agree_with_a_twice_denser_search() {
    // Both directions within about a degree of the start-goal line, forwards or backwards (facing,
    // behind, nearly straight): the collinear continuum of roots breaks up into isolated roots in
    // narrow valleys, which the solver's seeds follow with geodesic acceleration. The reference
    // is twice as dense again as the other tests' (SeedOptions::near_collinear).
    let reference = dense().denser(2);
    let mut rng = Rng(11);
    for i in 0..25 {
        let vehicle = rng.vehicle();
        let dhat = rng.unit();
        let d = dhat * rng.range(4.05, 12.0) * vehicle.vertical_radius();
        let sign = |rng: &mut Rng| if rng.next_f64() < 0.5 { 1.0 } else { -1.0 };
        let (s1, s2) = (sign(&mut rng), sign(&mut rng));
        let v1 = (dhat * s1 + rng.unit() * rng.range(0.0, 0.02)).normalize();
        let v2 = (dhat * s2 + rng.unit() * rng.range(0.0, 0.02)).normalize();
        let p = problem(Vector3::zeros(), v1, d, v2, vehicle);
        let ours = plan(&p);
        assert_sane(&p, &ours, &format!("near-collinear case {i}"));
        let dense = plan_with(&p, &reference);
        for t in 0..4 {
            match (length(&ours, t), length(&dense, t)) {
                (Some(a), Some(b)) => {
                    assert!(a <= b + 1e-6 * b, "near-collinear case {i} CSC{}: {a} vs {b}", t + 1)
                }
                (None, Some(b)) => panic!("near-collinear case {i} CSC{}: none, denser search {b}", t + 1),
                _ => {}
            }
        }
    }
}

/// The default search finds every type that a search with 32 times its cells
/// (`SeedOptions::near_collinear` at twice its density) finds, and a root no longer than it.
fn assert_agrees_with_a_twice_denser_search(p: &Problem, ours: &Plan, label: &str) {
    let reference = dense().denser(2);
    assert_agrees_with(p, ours, &reference, label);
}

#[test]
fn opposite_headings_up_to_five_degrees_off_the_line_agree_with_a_twice_denser_search() {
    // One direction forwards along the start-goal line, the other backwards, each up to 4.6
    // degrees off it: the band up to the 5-degree threshold where the solver polishes with
    // acceleration instead of searching a dense grid.
    let mut rng = Rng(29);
    for i in 0..20 {
        let vehicle = rng.vehicle();
        let dhat = rng.unit();
        let d = dhat * rng.range(4.05, 12.0) * vehicle.vertical_radius();
        let s1 = if i % 2 == 0 { 1.0 } else { -1.0 };
        let v1 = (dhat * s1 + rng.unit() * rng.range(0.0, 0.08)).normalize();
        let v2 = (-dhat * s1 + rng.unit() * rng.range(0.0, 0.08)).normalize();
        let p = problem(Vector3::zeros(), v1, d, v2, vehicle);
        let ours = plan(&p);
        let label = format!("opposite headings case {i} (v1 {v1:?}, v2 {v2:?})");
        assert_sane(&p, &ours, &label);
        assert_agrees_with_a_twice_denser_search(&p, &ours, &label);
    }
}

#[test]
fn near_collinear_types_that_plain_damped_newton_misses_are_found() {
    // Two configurations (from `seeding_stress nearcoll`, cases 163 and 480) where the default
    // grid's seeds, polished by plain damped Newton, found no CSC4 (and, in the second, no CSC2):
    // one direction forwards along the line, the other backwards, both within a degree of it.
    // Their roots lie in long curved valleys; polished with geodesic acceleration, the same seeds
    // find every type that a search with 32 times the cells finds, no longer.
    let cases = [
        (
            [0.15297480713461564, 0.9712628431973287, -0.18233814139221804],
            [-34.24582951033972, -217.3740238717494, 40.76093289894868],
            [-0.15495873070151694, -0.970825665441251, 0.18298994261960608],
            (16.348478833317085, 52.59518484300015),
        ),
        (
            [-0.8114296956672175, 0.58168578844542, -0.05677580919755219],
            [-320.8484113839874, 231.6847093358498, -19.619932904189245],
            [0.8100241427717116, -0.5843088875050644, 0.04943695085204631],
            (38.55727965852146, 60.51589210102087),
        ),
    ];
    for (i, (v1, goal, v2, (rh, rv))) in cases.into_iter().enumerate() {
        let vehicle = Vehicle::from_radii(rh, rv).unwrap();
        let p = problem(Vector3::zeros(), Vector3::from(v1), Vector3::from(goal), Vector3::from(v2), vehicle);
        let ours = plan(&p);
        let label = format!("near-collinear case {i}");
        assert_sane(&p, &ours, &label);
        assert!(length(&ours, 3).is_some(), "{label}: CSC4 found");
        assert_agrees_with_a_twice_denser_search(&p, &ours, &label);
    }
}
