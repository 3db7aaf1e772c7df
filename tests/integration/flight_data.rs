//! Flight data along a path: the exact climb-angle extremes against the path's own sampled
//! directions, time along the path, and climb limits choosing the optimal candidate.

use csc3d::path::{climb_range, pose_at};
use csc3d::solver::{CscPath, plan};

use crate::common::reference_cases;

/// The climb angle's extreme over `path` found by sampling and refining, independently of the
/// closed form: `sign` 1 for the maximum, -1 for the minimum.
fn sampled_extreme(path: &CscPath, sign: f64) -> f64 {
    let climb = |s: f64| sign * pose_at(path, s).direction.z.clamp(-1.0, 1.0).asin();
    let n = 4000;
    let step = path.length / n as f64;
    let best = (0..=n).map(|k| k as f64 * step).max_by(|a, b| climb(*a).total_cmp(&climb(*b))).unwrap();
    // Golden-section search within a step of the best sample: the climb angle is smooth on each
    // piece, and the tangent points are continuous in direction.
    let (mut lo, mut hi) = ((best - step).max(0.0), (best + step).min(path.length));
    let g = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..100 {
        let (a, b) = (hi - g * (hi - lo), lo + g * (hi - lo));
        if climb(a) > climb(b) {
            hi = b;
        } else {
            lo = a;
        }
    }
    sign * climb(best).max(climb((lo + hi) / 2.0))
}

#[test]
fn climb_angle_extremes_equal_those_of_the_sampled_directions_on_every_fixture_path() {
    let mut worst: f64 = 0.0;
    let mut checked = 0;
    for case in reference_cases() {
        for c in plan(&case.problem).candidates.iter().filter_map(|c| c.path()) {
            let exact = climb_range(c);
            let (lo, hi) = (sampled_extreme(c, -1.0), sampled_extreme(c, 1.0));
            let error = (exact.min - lo).abs().max((exact.max - hi).abs());
            worst = worst.max(error);
            checked += 1;
            assert!(
                error <= 1e-6,
                "{} {}: exact climb range [{}, {}], sampled [{lo}, {hi}]",
                case.name,
                c.kind,
                exact.min,
                exact.max
            );
        }
    }
    eprintln!(
        "climb-angle extremes of {checked} fixture paths: largest difference from sampling {worst:e} rad"
    );
}

mod over_http {
    use serde_json::{Value, json};

    use crate::common::{figure4, plan};

    fn candidates(body: &Value) -> &Vec<Value> {
        body["candidates"].as_array().unwrap()
    }

    fn climb(c: &Value) -> (f64, f64) {
        (c["climb_angle"]["min"].as_f64().unwrap(), c["climb_angle"]["max"].as_f64().unwrap())
    }

    #[tokio::test]
    async fn samples_carry_time_and_climb_angle_and_candidates_their_duration() {
        let mut req = figure4();
        req["sample_step"] = json!(25.0);
        let body = plan(&req).await.json();
        for c in candidates(&body) {
            let length = c["length"].as_f64().unwrap();
            assert_eq!(
                c["duration"].as_f64().unwrap(),
                length / 15.0,
                "{}: duration = length / airspeed",
                c["id"]
            );
            for s in c["samples"].as_array().unwrap() {
                let (t, at) = (s["t"].as_f64().unwrap(), s["s"].as_f64().unwrap());
                assert_eq!(t, at / 15.0, "t = s / airspeed");
                let z = s["direction"][2].as_f64().unwrap();
                assert_eq!(s["climb_angle"].as_f64().unwrap(), z.asin(), "climb angle = asin(direction z)");
                let (lo, hi) = climb(c);
                let angle = s["climb_angle"].as_f64().unwrap();
                assert!(
                    lo - 1e-12 <= angle && angle <= hi + 1e-12,
                    "{}: a sample within the exact range",
                    c["id"]
                );
            }
        }
        // The radii form knows no airspeed unless it is given: then no time at all.
        let r = &body["turn_radius"];
        req["vehicle"] =
            json!({"horizontal_turn_radius": r["horizontal"], "vertical_turn_radius": r["vertical"]});
        let radii = plan(&req).await.json();
        assert!(
            candidates(&radii).iter().all(|c| c.get("duration").is_none()),
            "no duration without airspeed"
        );
        assert!(candidates(&radii)[0]["samples"][1].get("t").is_none(), "no t without airspeed");
        req["vehicle"]["airspeed"] = json!(20.0);
        let timed = plan(&req).await.json();
        let c = &candidates(&timed)[0];
        assert_eq!(c["duration"].as_f64().unwrap(), c["length"].as_f64().unwrap() / 20.0);
        // A bad airspeed in the radii form points at it.
        req["vehicle"]["airspeed"] = json!(-1.0);
        let problem = plan(&req).await.problem(422);
        assert_eq!(problem["errors"][0]["pointer"], "/vehicle/airspeed", "{problem}");
    }

    /// Fixture cases whose optimal candidate climbs more steeply than a longer one, as request
    /// bodies with a climb limit halfway between the two.
    fn steep_optimal_cases() -> Vec<(String, Value, f64)> {
        let mut out = Vec::new();
        for case in crate::common::reference_cases() {
            let plan = csc3d::solver::plan(&case.problem);
            let Some(best) = plan.optimal_path() else { continue };
            let steepest = csc3d::path::climb_range(best).max;
            let gentler = plan
                .candidates
                .iter()
                .filter_map(|c| c.path())
                .map(|p| csc3d::path::climb_range(p).max)
                .filter(|m| *m < steepest - 2e-3)
                .fold(f64::NEG_INFINITY, f64::max);
            if gentler.is_finite() {
                let p = &case.problem;
                let pose = |x: &csc3d::model::Pose| json!({"position": [x.position.x, x.position.y, x.position.z], "direction": [x.direction.x, x.direction.y, x.direction.z]});
                let v = p.vehicle();
                let body = json!({"start": pose(p.start()), "goal": pose(p.goal()),
                    "vehicle": {"airspeed": v.airspeed(), "max_load_factor": v.load_factor(), "gravity": v.gravity()}});
                out.push((case.name, body, (steepest + gentler) / 2.0));
            }
        }
        out
    }

    #[tokio::test]
    async fn climb_limits_mark_the_candidates_and_choose_the_optimal_one() {
        let cases = steep_optimal_cases();
        assert!(
            cases.len() >= 10,
            "the fixture has cases whose shortest candidate climbs steepest: {}",
            cases.len()
        );
        for (name, mut req, limit) in cases.into_iter().take(10) {
            let free = plan(&req).await.json();
            req["climb_angle_limits"] = json!({"min": -std::f64::consts::FRAC_PI_2, "max": limit});
            let limited = plan(&req).await.json();
            let expected = candidates(&limited)
                .iter()
                .filter(|c| c["found"] == true && climb(c).1 <= limit)
                .min_by(|a, b| a["length"].as_f64().unwrap().total_cmp(&b["length"].as_f64().unwrap()))
                .map(|c| c["id"].clone())
                .unwrap();
            assert_ne!(
                limited["optimal"], free["optimal"],
                "{name}: the limit changes the optimal candidate"
            );
            assert_eq!(limited["optimal"], expected, "{name}: the shortest candidate within the limits");
            for c in candidates(&limited).iter().filter(|c| c["found"] == true) {
                assert_eq!(c["within_limits"], json!(climb(c).1 <= limit), "{name} {}", c["id"]);
            }
            assert_eq!(candidates(&limited).len(), 4, "{name}: all four candidates are still returned");
        }
        let free = plan(&figure4()).await.json();
        assert!(
            candidates(&free).iter().all(|c| c.get("within_limits").is_none()),
            "no marks without limits"
        );
        let mut req = figure4();
        // Limits nothing satisfies: no optimal, and a reason.
        req["climb_angle_limits"] = json!({"min": -0.01, "max": 0.01});
        let none = plan(&req).await.json();
        assert!(none["optimal"].is_null() && none["reason"].as_str().unwrap().contains("climb"), "{none}");
        // Invalid limits point at the wrong bound.
        for (limits, pointer) in [
            (json!({"min": 0.1, "max": 0.2}), "/climb_angle_limits/min"),
            (json!({"min": -0.1, "max": -0.05}), "/climb_angle_limits/max"),
            (json!({"min": -0.1, "max": 2.0}), "/climb_angle_limits/max"),
            (json!({"min": -0.1}), "/climb_angle_limits/max"),
        ] {
            req["climb_angle_limits"] = limits.clone();
            let problem = plan(&req).await.problem(422);
            assert_eq!(problem["errors"][0]["pointer"], pointer, "{limits}: {problem}");
        }
    }
}
