//! Invariants of the solver over thousands of seeded random feasible configurations, each path
//! checked by a geometric test written here (not the solver's own verifier).

use csc3d::model::{Pose, Problem, Vehicle};
use csc3d::solver::{ArcKind, CscPath, CscType, Plan, plan};
use nalgebra::{Rotation3, Vector3};

use crate::common::{Rng, problem, virtual_problem};

/// Relative agreement required between lengths of equivalent problems.
const SAME_LENGTH: f64 = 1e-7;

/// The radius law in its textbook form, `va^2 / (g (-sin psi + sqrt(eta^2 + sin^2 psi - 1)))`.
fn textbook_radius(v: &Vehicle, sin_psi: f64) -> f64 {
    let eta = v.load_factor();
    v.airspeed().powi(2) / (v.gravity() * (-sin_psi + (eta * eta + sin_psi * sin_psi - 1.0).sqrt()))
}

/// Checks one path as a flyable CSC path for `p`, with its own arithmetic (Rodrigues rotation,
/// textbook radius law). Returns the first failure, naming it.
pub fn independent_check(p: &Problem, path: &CscPath) -> Result<(), String> {
    let scale = p.distance() + p.vehicle().vertical_radius();
    let coords = p.start().position.amax().max(p.goal().position.amax());
    let tol = 1e-7 * scale + 1e-13 * coords;
    let dtol = 1e-7 + 1e-13 * coords / p.vehicle().horizontal_radius();
    let x = path.straight.direction.into_inner();
    let check = |ok: bool, what: &str| if ok { Ok(()) } else { Err(what.to_owned()) };
    for (arc, kind, start, start_dir, end_dir, name) in [
        (
            &path.initial,
            path.kind.initial(),
            p.start().position,
            p.start().direction.into_inner(),
            x,
            "initial",
        ),
        (&path.final_arc, path.kind.final_(), path.straight.end, x, p.goal().direction.into_inner(), "final"),
    ] {
        let axis = arc.axis.into_inner();
        let w = arc.start - arc.center;
        let (s, c) = arc.angle.sin_cos();
        let end = arc.center + w * c + axis.cross(&w) * s + axis * axis.dot(&w) * (1.0 - c);
        let dir = |q: &Vector3<f64>| axis.cross(&(q - arc.center)) / arc.radius;
        check((arc.start - start).norm() < tol, &format!("{name} arc starts where it should"))?;
        check((w.norm() - arc.radius).abs() < tol, &format!("{name} arc start is on the circle"))?;
        check(w.dot(&axis).abs() < tol, &format!("{name} arc start is in the plane"))?;
        check((end - arc.end).norm() < tol, &format!("{name} arc: rotating start gives end"))?;
        check((dir(&arc.start) - start_dir).norm() < dtol, &format!("{name} arc: direction at start"))?;
        check((dir(&end) - end_dir).norm() < dtol, &format!("{name} arc: direction at end"))?;
        let sin_psi = axis.x.hypot(axis.y);
        check(
            (arc.radius - textbook_radius(p.vehicle(), sin_psi)).abs() < 1e-9 * scale,
            &format!("{name} arc: radius is r(psi) of its plane"),
        )?;
        let angle_ok = match kind {
            ArcKind::Short => arc.angle <= std::f64::consts::PI + 1e-9,
            ArcKind::Long => arc.angle >= std::f64::consts::PI - 1e-9,
        };
        check(
            angle_ok && arc.angle >= 0.0 && arc.angle <= std::f64::consts::TAU,
            &format!("{name} arc kind"),
        )?;
    }
    check((path.initial.end - path.straight.start).norm() < tol, "P1 joins")?;
    check((path.straight.start + x * path.straight.length - path.straight.end).norm() < tol, "straight")?;
    check((path.final_arc.end - p.goal().position).norm() < tol, "ends at the goal")?;
    let sum = path.initial.radius * path.initial.angle
        + (path.straight.end - path.straight.start).norm()
        + path.final_arc.radius * path.final_arc.angle;
    check((sum - path.length).abs() < tol, "lengths add up")?;
    check(path.length.is_finite(), "finite length")
}

/// Every found path is independently valid, the optimum is the minimum, and nothing is NaN.
pub fn assert_sane(p: &Problem, plan: &Plan, label: &str) {
    for (i, c) in plan.candidates.iter().enumerate() {
        assert_eq!(c.kind(), CscType::ALL[i], "{label}: order");
        if let Some(path) = c.path()
            && let Err(what) = independent_check(p, path)
        {
            panic!("{label} {}: {what}\n{p:?}\n{path:?}", c.kind());
        }
    }
    let min = plan.candidates.iter().filter_map(|c| c.path()).map(|p| p.length).fold(f64::INFINITY, f64::min);
    match plan.optimal_path() {
        Some(best) => assert_eq!(best.length, min, "{label}: optimal is the minimum"),
        None => assert!(min.is_infinite(), "{label}: no optimal although a path exists"),
    }
}

fn lengths(plan: &Plan) -> [Option<f64>; 4] {
    std::array::from_fn(|i| plan.candidates[i].path().map(|p| p.length))
}

fn assert_same_lengths(a: [Option<f64>; 4], b: [Option<f64>; 4], label: &str) {
    for i in 0..4 {
        match (a[i], b[i]) {
            (Some(x), Some(y)) => {
                assert!((x - y).abs() <= SAME_LENGTH * x.max(1.0), "{label} CSC{}: {x} vs {y}", i + 1)
            }
            (None, None) => {}
            (x, y) => panic!("{label} CSC{}: found pattern differs: {x:?} vs {y:?}", i + 1),
        }
    }
}

/// The wind search plans virtual goals within `4 r_v` of the start too
/// ([`Problem::virtual_goal`]): there the seeding searches the whole sphere of tangents (its cone,
/// `asin(4 r_v / |D|)`, is clamped to a half turn) and a type may have no root. Every path
/// reported passes the independent check, and types with no root are reported as no path: both
/// happen.
#[test]
fn every_path_to_a_goal_within_4_r_v_passes_an_independent_check_and_some_types_have_none() {
    let mut rng = Rng(41);
    let (mut found, mut none) = (0, 0);
    for i in 0..2000 {
        let vehicle = rng.vehicle();
        let x0 = Vector3::new(rng.range(-1e3, 1e3), rng.range(-1e3, 1e3), rng.range(-1e3, 1e3));
        let d = rng.unit() * rng.range(0.01, 4.0) * vehicle.vertical_radius();
        let p = virtual_problem(x0, rng.unit(), x0 + d, rng.unit(), vehicle);
        let planned = plan(&p);
        assert_sane(&p, &planned, &format!("case {i} at {} r_v", d.norm() / vehicle.vertical_radius()));
        for c in &planned.candidates {
            if c.path().is_some() { found += 1 } else { none += 1 }
        }
    }
    assert!(found > 5000 && none > 0, "{found} types found, {none} with no path");
}

#[test]
fn every_reported_path_passes_an_independent_check_over_random_configurations() {
    let mut rng = Rng(1);
    for i in 0..3000 {
        let p = rng.problem();
        assert_sane(&p, &plan(&p), &format!("random case {i}"));
    }
}

#[test]
fn translation_leaves_every_length_unchanged() {
    let mut rng = Rng(2);
    for i in 0..1000 {
        let p = rng.problem();
        let shift = rng.unit() * rng.range(0.0, 1e5);
        let moved = Problem::new(
            Pose { position: p.start().position + shift, ..*p.start() },
            Pose { position: p.goal().position + shift, ..*p.goal() },
            *p.vehicle(),
        )
        .unwrap();
        let plan_moved = plan(&moved);
        assert_sane(&moved, &plan_moved, &format!("translated case {i}"));
        assert_same_lengths(lengths(&plan(&p)), lengths(&plan_moved), &format!("translated case {i}"));
    }
}

#[test]
fn rotation_about_the_vertical_leaves_every_length_unchanged() {
    let mut rng = Rng(3);
    for i in 0..1000 {
        let p = rng.problem();
        let r = Rotation3::from_axis_angle(&Vector3::z_axis(), rng.range(0.0, std::f64::consts::TAU));
        let turn = |pose: &Pose| problem_pose(r * pose.position, r * pose.direction.into_inner());
        let rotated = Problem::new(turn(p.start()), turn(p.goal()), *p.vehicle()).unwrap();
        let plan_rotated = plan(&rotated);
        assert_sane(&rotated, &plan_rotated, &format!("rotated case {i}"));
        assert_same_lengths(lengths(&plan(&p)), lengths(&plan_rotated), &format!("rotated case {i}"));
    }
}

fn problem_pose(position: Vector3<f64>, direction: Vector3<f64>) -> Pose {
    Pose::new(position, direction).unwrap()
}

#[test]
fn flying_the_problem_backwards_gives_the_same_lengths_with_the_arcs_swapped() {
    let mut rng = Rng(4);
    for i in 0..1000 {
        let p = rng.problem();
        let forward = lengths(&plan(&p));
        let backward = plan(&p.reversed());
        assert_sane(&p.reversed(), &backward, &format!("reversed case {i}"));
        let b = lengths(&backward);
        // Reversed, the final arc is flown first: CSC2 (short, long) becomes CSC3 (long, short).
        assert_same_lengths(forward, [b[0], b[2], b[1], b[3]], &format!("reversed case {i}"));
    }
}

#[test]
fn scaling_positions_and_radii_scales_every_length() {
    let mut rng = Rng(5);
    for i in 0..1000 {
        let p = rng.problem();
        let k = rng.range(0.01, 100.0);
        let v = p.vehicle();
        let scaled_vehicle = Vehicle::from_radii(v.horizontal_radius() * k, v.vertical_radius() * k).unwrap();
        let scaled = problem(
            p.start().position * k,
            p.start().direction.into_inner(),
            p.goal().position * k,
            p.goal().direction.into_inner(),
            scaled_vehicle,
        );
        let plan_scaled = plan(&scaled);
        assert_sane(&scaled, &plan_scaled, &format!("scaled case {i}"));
        let expected = lengths(&plan(&p)).map(|l| l.map(|l| l * k));
        assert_same_lengths(expected, lengths(&plan_scaled), &format!("scaled case {i} (k = {k})"));
    }
}
