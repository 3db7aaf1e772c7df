//! Plans in a uniform wind: each type's flight time against a dense scan of the still-air solver
//! that this file writes itself, the air path flown through the wind integrated to the goal, a
//! calm wind leaving every response as it was, and every bad input a 422 with its pointer.

use csc3d::api::AppConfig;
use csc3d::deadline::Deadline;
use csc3d::model::{Pose, Problem, Wind};
use csc3d::solver::wind::{GOAL_STEP, SCAN_STEPS, plan_in_wind, scan_steps};
use csc3d::solver::{CscType, plan};
use nalgebra::{Unit, Vector3};
use serde_json::{Value, json};

use crate::common::{Rng, send, v3};

async fn post(body: &Value) -> crate::common::Reply {
    send(
        csc3d::api::app(&AppConfig::default()),
        "POST",
        "/v1/plan",
        Some("application/json"),
        body.to_string(),
    )
    .await
}

/// A random problem of one of three families (random, near-collinear, U-turn) and a wind of up to
/// 0.7 times the airspeed in any direction.
fn case(rng: &mut Rng, i: usize) -> (Problem, Wind) {
    let vehicle =
        csc3d::model::Vehicle::from_performance(rng.range(12.0, 25.0), rng.range(1.1, 1.8), 9.81).unwrap();
    let r_v = vehicle.vertical_radius();
    let d = rng.unit() * r_v * rng.range(5.0, 25.0);
    let line = Unit::new_normalize(d);
    let (v1, v2) = match i % 3 {
        0 => (Unit::new_normalize(rng.unit()), Unit::new_normalize(rng.unit())),
        1 => (
            Unit::new_normalize(line.into_inner() + rng.unit() * 0.02),
            Unit::new_normalize(line.into_inner() + rng.unit() * 0.02),
        ),
        _ => (
            Unit::new_normalize(-line.into_inner() + rng.unit() * 0.1),
            Unit::new_normalize(-line.into_inner() + rng.unit() * 0.1),
        ),
    };
    let start = Pose { position: Vector3::zeros(), direction: v1 };
    let goal = Pose { position: d, direction: v2 };
    let wind = Wind::new(rng.unit() * vehicle.airspeed() * rng.range(0.0, 0.7), vehicle.airspeed()).unwrap();
    (Problem::new(start, goal, vehicle).unwrap(), wind)
}

/// `F(T) = L(T) - V T` of `kind` to the virtual goal `goal - w T` (within `4 r_v` of the start
/// too, as the search plans it), or `None` where the type has no path there.
fn f(problem: &Problem, wind: &Wind, kind: CscType, t: f64) -> Option<f64> {
    let goal =
        Pose { position: problem.goal().position - wind.velocity() * t, direction: problem.goal().direction };
    let virtual_problem = Problem::virtual_goal(*problem.start(), goal, *problem.vehicle()).ok()?;
    plan(&virtual_problem).path(kind).map(|p| p.length - wind.airspeed() * t)
}

/// The first zero of `F` of `kind` by a scan of `steps` intervals over a bracket wider than the
/// service's, each sign change refined by bisection and kept only where `F` is continuous there.
fn scanned_first_zero(problem: &Problem, wind: &Wind, kind: CscType, steps: usize) -> Option<f64> {
    let (v, w) = (wind.airspeed(), wind.velocity().norm());
    let distance = problem.distance();
    let (lo, hi) =
        (0.9 * distance / (v + w), (distance + 20.0 * problem.vehicle().vertical_radius()) / (v - w));
    let mut previous: Option<(f64, f64)> = None;
    for i in 0..=steps {
        let t = lo + (hi - lo) * i as f64 / steps as f64;
        let value = f(problem, wind, kind, t);
        if let (Some((mut a, fa)), Some(fb)) = (previous, value)
            && fa > 0.0
            && fb <= 0.0
        {
            let mut b = t;
            let mut end = None;
            for _ in 0..60 {
                let m = 0.5 * (a + b);
                match f(problem, wind, kind, m) {
                    Some(fm) if fm > 0.0 => a = m,
                    Some(fm) => {
                        b = m;
                        end = Some(fm);
                    }
                    None => break,
                }
            }
            if end.is_some_and(|fe| fe.abs() <= 1e-6 * v * b) {
                return Some(b);
            }
        }
        previous = value.map(|fv| (t, fv));
    }
    None
}

#[test]
fn each_types_time_is_the_first_zero_a_dense_scan_finds() {
    let mut rng = Rng(0x0007_17d0);
    let (mut compared, mut earlier, mut none, mut missed) = (0, 0, 0, Vec::new());
    for i in 0..300 {
        let (problem, wind) = case(&mut rng, i);
        let planned = plan_in_wind(&problem, &wind, &Deadline::never()).unwrap();
        for kind in CscType::ALL {
            let ours = planned.arrivals[kind.index()].map(|a| a.duration);
            // Eight times the search's intervals (and no fewer than 400).
            let scan = scanned_first_zero(&problem, &wind, kind, (8 * scan_steps(&problem, &wind)).max(400));
            match (ours, scan) {
                (Some(a), Some(b)) if (a - b).abs() <= 1e-9 * b => compared += 1,
                (None, None) => none += 1,
                (Some(a), scanned) if scanned.is_none_or(|b| a < b) => {
                    // Earlier than the scan found: the path at that time must arrive, checked
                    // on its own: F(a) = 0 for the type, to the search's tolerance.
                    let fa = f(&problem, &wind, kind, a).expect("the type exists at its time");
                    assert!(fa.abs() <= 1e-7 * wind.airspeed() * a, "case {i} {kind}: F({a}) = {fa}");
                    earlier += 1;
                }
                (ours, scanned) => {
                    missed.push(format!("case {i} {kind}: service {ours:?}, scan {scanned:?}"))
                }
            }
        }
    }
    assert!(
        missed.is_empty(),
        "{} of {} type-cases differ from the scan:\n{}",
        missed.len(),
        1200,
        missed.join("\n")
    );
    assert!(
        compared > 600,
        "only {compared} type-cases compared ({earlier} earlier than the scan, {none} with no arrival)"
    );
}

/// A level case whose CSC3 root reaches its zero 0.2 s before its initial arc passes a half turn
/// (the root becomes CSC1), between two scanned `T`: the search took a later zero of another CSC3
/// root, 0.8 s after. OMPL's `TrochoidStateSpace` (case 34 of `scripts/wind_vs_ompl.py`, seed 1)
/// flies the case in 68.91188616405849 s, a right turn of almost exactly pi, a straight and a
/// right turn.
#[test]
fn a_root_whose_arc_passes_a_half_turn_just_after_its_zero_arrives_at_that_zero() {
    let vehicle = csc3d::model::Vehicle::from_performance(15.0, 1.2002, 9.81).unwrap();
    let pose = |x: [f64; 3], d: [f64; 3]| Pose::new(Vector3::from(x), Vector3::from(d)).unwrap();
    let problem = Problem::new(
        pose([0.0, 0.0, 0.0], [-0.7493375651213736, -0.6621882009655345, 0.0]),
        pose([767.0205192392062, 379.9122065429887, 0.0], [0.19911645668253197, -0.9799758347419559, 0.0]),
        vehicle,
    )
    .unwrap();
    let wind = Wind::new(Vector3::new(1.6948800611770969, -3.1527215644594273, 0.0), 15.0).unwrap();
    let planned = plan_in_wind(&problem, &wind, &Deadline::never()).unwrap();
    let fastest = planned.arrivals.iter().flatten().map(|a| a.duration).fold(f64::INFINITY, f64::min);
    let ompl = 68.91188616405849;
    assert!(
        (fastest - ompl).abs() <= 1e-9 * ompl,
        "fastest {fastest} s, OMPL's {ompl} s: {:?}",
        planned.arrivals
    );
    assert_eq!(planned.plan.optimal, Some(CscType::Csc3));
}

#[test]
fn the_scan_moves_the_virtual_goal_at_most_goal_step_r_v_a_step() {
    let mut rng = Rng(0x5ca7_0f57);
    let mut finer = 0;
    for i in 0..300 {
        let (problem, wind) = case(&mut rng, i);
        let (v, w, r_v) = (wind.airspeed(), wind.velocity().norm(), problem.vehicle().vertical_radius());
        let d = problem.distance();
        // The bracket as docs/model.md gives it.
        let bracket = (d + (4.0 * std::f64::consts::PI + 4.0) * r_v) / (v - w) - d / (v + w);
        let steps = scan_steps(&problem, &wind);
        let moved = |n: usize| w * bracket / n as f64 / r_v;
        assert!(steps >= SCAN_STEPS, "case {i}: {steps} intervals, fewer than {SCAN_STEPS}");
        assert!(
            moved(steps) <= GOAL_STEP * (1.0 + 1e-12),
            "case {i} (wind {:.2} V): the virtual goal moves {:.3} r_v a step, more than {GOAL_STEP}",
            w / v,
            moved(steps)
        );
        if steps > SCAN_STEPS {
            finer += 1;
            assert!(
                moved(steps - 1) > GOAL_STEP,
                "case {i}: {steps} intervals where fewer keep within {GOAL_STEP} r_v"
            );
        }
    }
    assert!(finer > 30, "only {finer} of 300 winds need more than {SCAN_STEPS} intervals");
}

/// The air path of a found candidate, flown at the airspeed through the wind (`dp/dt = V u + w`,
/// `u` the path's direction at `s = V t`), integrated here with the classical Runge-Kutta method
/// from the response's own geometry.
fn ground_end(
    candidate: &Value,
    start: Vector3<f64>,
    airspeed: f64,
    wind: Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    let arc = |a: &Value| {
        (
            v3(&a["center"]),
            v3(&a["axis"]),
            a["radius"].as_f64().unwrap(),
            v3(&a["start"]),
            a["length"].as_f64().unwrap(),
        )
    };
    let (c1, a1, r1, s1, l1) = arc(&candidate["initial_turn"]);
    let (c2, a2, r2, s2, l2) = arc(&candidate["final_turn"]);
    let x = v3(&candidate["straight"]["direction"]);
    let ls = candidate["straight"]["length"].as_f64().unwrap();
    let direction = |s: f64| -> Vector3<f64> {
        let on_arc = |c: Vector3<f64>, axis: Vector3<f64>, r: f64, from: Vector3<f64>, s: f64| {
            let rotation = nalgebra::Rotation3::from_axis_angle(&Unit::new_normalize(axis), s / r);
            axis.cross(&(rotation * (from - c))) / r
        };
        if s <= l1 {
            on_arc(c1, a1, r1, s1, s)
        } else if s <= l1 + ls {
            x
        } else {
            on_arc(c2, a2, r2, s2, (s - l1 - ls).min(l2))
        }
    };
    let duration = candidate["duration"].as_f64().unwrap();
    let steps = 4000;
    let h = duration / steps as f64;
    let velocity = |t: f64| direction(airspeed * t) * airspeed + wind;
    let mut p = start;
    for k in 0..steps {
        let t = k as f64 * h;
        let (k1, k2, k4) = (velocity(t), velocity(t + 0.5 * h), velocity(t + h));
        p += (k1 + k2 * 4.0 + k4) * (h / 6.0);
    }
    (p, direction(airspeed * duration))
}

#[tokio::test]
async fn the_air_path_flown_through_the_wind_ends_at_the_goal() {
    let mut rng = Rng(0x90_0d);
    let mut checked = 0;
    for i in 0..30 {
        let (problem, wind) = case(&mut rng, i);
        let pose = |p: &Pose| json!({"position": [p.position.x, p.position.y, p.position.z], "direction": [p.direction.x, p.direction.y, p.direction.z]});
        let v = problem.vehicle();
        let w = wind.velocity();
        let body = json!({"start": pose(problem.start()), "goal": pose(problem.goal()),
            "vehicle": {"airspeed": v.airspeed(), "max_load_factor": v.load_factor(), "gravity": v.gravity()},
            "wind": [w.x, w.y, w.z]});
        let reply = post(&body).await.json();
        for c in reply["candidates"].as_array().unwrap().iter().filter(|c| c["found"] == true) {
            let (end, direction) = ground_end(c, problem.start().position, v.airspeed(), w);
            let length = c["length"].as_f64().unwrap();
            let error = (end - problem.goal().position).norm();
            assert!(
                error <= 1e-6 * length,
                "case {i} {}: ends {error} m from the goal ({length} m)",
                c["id"]
            );
            let turned = (direction - problem.goal().direction.into_inner()).norm();
            assert!(turned <= 1e-6, "case {i} {}: arrives {turned} off the goal's direction", c["id"]);
            assert!(c["verification"]["ground_position_error"].as_f64().unwrap() <= 1e-6 * length);
            assert_eq!(c["duration"].as_f64().unwrap(), length / v.airspeed());
            checked += 1;
        }
    }
    assert!(checked > 60, "only {checked} candidates");
}

#[tokio::test]
async fn a_calm_wind_leaves_the_response_byte_for_byte_as_in_still_air() {
    let mut bodies = vec![crate::common::figure4()];
    let mut rng = Rng(0xca_1f);
    for _ in 0..40 {
        let p = rng.problem();
        let pose = |p: &Pose| json!({"position": [p.position.x, p.position.y, p.position.z], "direction": [p.direction.x, p.direction.y, p.direction.z]});
        let v = p.vehicle();
        bodies.push(json!({"start": pose(p.start()), "goal": pose(p.goal()), "sample_step": 50.0,
            "vehicle": {"airspeed": v.airspeed(), "max_load_factor": v.load_factor(), "gravity": v.gravity()}}));
    }
    for body in bodies {
        let still = post(&body).await.text;
        let mut calm = body.clone();
        calm["wind"] = json!([0.0, 0.0, 0.0]);
        assert_eq!(post(&calm).await.text, still, "{body}");
    }
}

#[tokio::test]
async fn a_ground_course_is_flown_over_the_ground() {
    let mut body = crate::common::figure4();
    body["wind"] = json!([6.0, -2.0, 0.5]);
    body["direction_frame"] = json!("ground");
    body["sample_step"] = json!(10.0);
    let reply = post(&body).await.json();
    let optimal =
        reply["candidates"].as_array().unwrap().iter().find(|c| c["id"] == reply["optimal"]).unwrap();
    let samples = optimal["samples"].as_array().unwrap();
    for (sample, given) in
        [(&samples[0], &body["start"]["direction"]), (samples.last().unwrap(), &body["goal"]["direction"])]
    {
        let ground = v3(&sample["ground_velocity"]).normalize();
        let course = v3(given).normalize();
        assert!((ground - course).norm() < 1e-9, "ground velocity {ground:?} against the course {course:?}");
    }
    let last = v3(&samples.last().unwrap()["position"]);
    assert!(
        (last - v3(&body["goal"]["position"])).norm() < 1e-6,
        "the last sample is {last:?} over the ground"
    );
}

#[tokio::test]
async fn bad_winds_are_422s_with_pointers() {
    let radii = json!({"horizontal_turn_radius": 30, "vertical_turn_radius": 90});
    let cases: Vec<(Value, &str, &str)> = vec![
        (json!({"wind": [3, 0, 0], "vehicle": radii}), "", "/vehicle/airspeed"),
        (json!({"wind": [15, 0, 0]}), "", "/wind"),
        (json!({"wind": [12, 9, 0]}), "", "/wind"),
        (json!({"wind": [1, 0]}), "", "/wind"),
        (json!({"wind": [3, 0, 0], "all_roots": true}), "", "/all_roots"),
        (json!({"wind": [3, 0, 0]}), "?format=geojson", "/origin"),
    ];
    for (extra, query, pointer) in cases {
        let mut body = crate::common::figure4();
        for (k, v) in extra.as_object().unwrap() {
            body[k] = v.clone();
        }
        let app = csc3d::api::app(&AppConfig::default());
        let reply =
            send(app, "POST", &format!("/v1/plan{query}"), Some("application/json"), body.to_string()).await;
        let problem = reply.problem(422);
        let pointers: Vec<&str> =
            problem["errors"].as_array().unwrap().iter().map(|e| e["pointer"].as_str().unwrap()).collect();
        assert!(
            pointers.iter().any(|p| p.starts_with(pointer)),
            "{extra}: pointers {pointers:?}, expected {pointer}"
        );
    }
    let mut body = crate::common::figure4();
    body["wind"] = json!("WIND");
    let text = body.to_string().replace("\"WIND\"", "[1e999, 0, 0]");
    let reply =
        send(csc3d::api::app(&AppConfig::default()), "POST", "/v1/plan", Some("application/json"), text)
            .await;
    let problem = reply.problem(422);
    assert_eq!(problem["errors"][0]["pointer"], "/wind/0", "{problem}");
}

/// In a wind with a vertical component the altitude range is over the ground: the ground samples'
/// heights stay inside it and reach its ends (to the sampling's own error), and a ceiling applies
/// to them.
#[tokio::test]
async fn in_a_rising_or_sinking_wind_the_altitude_range_is_over_the_ground() {
    for wz in [3.0, -4.0] {
        let mut body = crate::common::figure4();
        body["wind"] = json!([2.0, -1.0, wz]);
        body["sample_step"] = json!(0.4);
        let reply = post(&body).await.json();
        for c in reply["candidates"].as_array().unwrap().iter().filter(|c| c["found"] == true) {
            let z: Vec<f64> =
                c["samples"].as_array().unwrap().iter().map(|s| s["position"][2].as_f64().unwrap()).collect();
            let (lo, hi) =
                (z.iter().copied().fold(f64::MAX, f64::min), z.iter().copied().fold(f64::MIN, f64::max));
            let (min, max) = (c["altitude"]["min"].as_f64().unwrap(), c["altitude"]["max"].as_f64().unwrap());
            // A sample misses an extreme by at most r (1 - cos(step / 2r)) < 1e-3 m here.
            assert!(
                lo >= min - 1e-9 && hi <= max + 1e-9,
                "wz {wz} {}: samples [{lo}, {hi}], altitude [{min}, {max}]",
                c["id"]
            );
            assert!(
                lo - min < 1e-3 && max - hi < 1e-3,
                "wz {wz} {}: samples [{lo}, {hi}], altitude [{min}, {max}]",
                c["id"]
            );
        }
    }
}
