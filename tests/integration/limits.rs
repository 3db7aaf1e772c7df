//! Altitude limits, total durations and table subsets: the altitude range of a path against the
//! path's own dense samples, limits that change the optimal candidate and the route, a route's
//! duration as its legs', and `sources`/`destinations` tables cell for cell against the full one.

use csc3d::api::AppConfig;
use csc3d::path::{altitude_range, pose_at};
use csc3d::solver::{CscPath, plan};
use serde_json::{Value, json};

use crate::common::{Rng, send};

async fn post(config: &AppConfig, path: &str, body: &Value) -> crate::common::Reply {
    send(csc3d::api::app(config), "POST", path, Some("application/json"), body.to_string()).await
}

/// The lowest and highest altitude of `path` found by sampling it every `length / 4000` metres
/// with the path's own evaluation (rotation about each arc's axis), each extreme then refined by
/// golden-section search between its neighbouring samples.
fn sampled_altitude(path: &CscPath) -> (f64, f64) {
    let n = 4000;
    let z = |s: f64| pose_at(path, s).position.z;
    let step = path.length / n as f64;
    let refine = |sign: f64| {
        let best =
            (0..=n).max_by(|&a, &b| (sign * z(a as f64 * step)).total_cmp(&(sign * z(b as f64 * step))));
        let k = best.unwrap() as f64;
        let (mut lo, mut hi) = (((k - 1.0) * step).max(0.0), ((k + 1.0) * step).min(path.length));
        let ratio = (5f64.sqrt() - 1.0) / 2.0;
        for _ in 0..80 {
            let (a, b) = (hi - ratio * (hi - lo), lo + ratio * (hi - lo));
            if sign * z(a) > sign * z(b) { hi = b } else { lo = a }
        }
        let candidates = [z(lo), z(hi), z(k * step)];
        candidates.into_iter().map(|v| sign * v).fold(f64::NEG_INFINITY, f64::max) * sign
    };
    (refine(-1.0), refine(1.0))
}

#[test]
fn the_altitude_range_is_the_paths_own_extremes_on_300_random_plans() {
    let mut rng = Rng(0x0a17_1702);
    let (mut paths, mut interior) = (0, 0);
    for case in 0..300 {
        let problem = rng.problem();
        for path in plan(&problem).candidates.iter().filter_map(|c| c.path()) {
            let range = altitude_range(path);
            let (lo, hi) = sampled_altitude(path);
            let scale = path.length.max(path.initial.start.z.abs()).max(path.final_arc.end.z.abs());
            let tolerance = 1e-9 * scale;
            assert!(
                (range.min - lo).abs() <= tolerance && (range.max - hi).abs() <= tolerance,
                "case {case} {}: altitude {:?}, sampled [{lo}, {hi}] (tolerance {tolerance:e})",
                path.kind,
                range
            );
            let ends = path.initial.start.z.min(path.final_arc.end.z);
            interior += usize::from(range.min < ends - 1.0);
            paths += 1;
        }
    }
    assert!(
        paths > 1000 && interior > 100,
        "only {paths} paths, {interior} with a low point between the ends"
    );
}

/// The paper's example without limits, and the found candidates' ranges.
async fn figure4_with(extra: Value) -> Value {
    let mut body = crate::common::figure4();
    for (k, v) in extra.as_object().unwrap() {
        body[k] = v.clone();
    }
    post(&AppConfig::default(), "/v1/plan", &body).await.json()
}

#[tokio::test]
async fn every_found_candidate_carries_its_altitude_range_and_limits_choose_the_optimal() {
    let plain = figure4_with(json!({})).await;
    let ranges: Vec<(String, f64, f64, f64)> = plain["candidates"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            let a = &c["altitude"];
            (
                c["id"].as_str().unwrap().to_owned(),
                c["length"].as_f64().unwrap(),
                a["min"].as_f64().unwrap(),
                a["max"].as_f64().unwrap(),
            )
        })
        .collect();
    // CSC2 climbs above the goal's 500 m and CSC3 dives below the start (the problem's own shape).
    assert!(ranges[1].3 > 600.0 && ranges[2].2 < -150.0, "{ranges:?}");
    assert!(plain["candidates"][0].get("within_limits").is_none(), "no limits, no within_limits");
    // A floor of -100 m and a ceiling of 600 m: CSC1 and CSC4 (if it stays inside) remain.
    let limited = figure4_with(json!({"altitude_limits": {"min": -100.0, "max": 600.0}})).await;
    for (c, (id, _, lo, hi)) in limited["candidates"].as_array().unwrap().iter().zip(&ranges) {
        let inside = *lo >= -100.0 && *hi <= 600.0;
        assert_eq!(c["within_limits"], json!(inside), "{id}: [{lo}, {hi}]");
    }
    assert_eq!(limited["optimal"], "CSC1");
    // A band that no found candidate keeps to: no optimal, and the reason names the limits.
    let none = figure4_with(json!({"altitude_limits": {"min": 10.0, "max": 600.0}})).await;
    assert_eq!(none["optimal"], Value::Null);
    assert!(none["reason"].as_str().unwrap().contains("altitude_limits"), "{}", none["reason"]);
}

#[tokio::test]
async fn a_ceiling_the_still_air_optimal_breaks_makes_another_candidate_optimal() {
    let mut rng = Rng(0xce11);
    for case in 0..500 {
        let problem = rng.problem();
        let plan = plan(&problem);
        let found: Vec<&CscPath> = plan.candidates.iter().filter_map(|c| c.path()).collect();
        let Some(optimal) = plan.optimal_path() else { continue };
        let top = altitude_range(optimal).max;
        // Another candidate that stays lower than the optimal climbs.
        let Some(other) = found
            .iter()
            .filter(|p| p.kind != optimal.kind && altitude_range(p).max < top - 1.0)
            .min_by(|a, b| a.length.total_cmp(&b.length))
        else {
            continue;
        };
        let ceiling = altitude_range(other).max.max(
            found
                .iter()
                .filter(|p| altitude_range(p).max < top - 1.0)
                .map(|p| altitude_range(p).max)
                .fold(f64::MIN, f64::max),
        );
        let ceiling = (ceiling + top) / 2.0;
        let pose = |p: &csc3d::model::Pose| json!({"position": [p.position.x, p.position.y, p.position.z], "direction": [p.direction.x, p.direction.y, p.direction.z]});
        let v = problem.vehicle();
        let body = json!({
            "start": pose(problem.start()), "goal": pose(problem.goal()),
            "vehicle": {"horizontal_turn_radius": v.horizontal_radius(), "vertical_turn_radius": v.vertical_radius()},
            "altitude_limits": {"min": -1e9, "max": ceiling},
        });
        let reply = post(&AppConfig::default(), "/v1/plan", &body).await.json();
        let expected = found
            .iter()
            .filter(|p| altitude_range(p).max <= ceiling)
            .min_by(|a, b| a.length.total_cmp(&b.length))
            .unwrap();
        assert_ne!(expected.kind, optimal.kind);
        assert_eq!(
            reply["optimal"],
            expected.kind.id(),
            "case {case}: ceiling {ceiling}, optimal climbs to {top}"
        );
        return;
    }
    panic!("no case in 500 where the optimal climbs above another candidate");
}

/// A route over a ridge: waypoints at 0, 300, 0 and 300 m, 600 m apart, every direction free.
/// Without limits its legs overshoot the ridge (by about a centimetre: the shortest legs arrive
/// still climbing); with a ceiling halfway between the ridge and that overshoot every leg stays
/// inside, sample by sample.
#[tokio::test]
async fn a_route_within_altitude_limits_flies_every_leg_inside_them() {
    let waypoints: Vec<Value> = (0..4)
        .map(|i| json!({"position": [600.0 * f64::from(i), 0.0, if i % 2 == 1 { 300.0 } else { 0.0 }]}))
        .collect();
    let vehicle = json!({"airspeed": 15.0, "max_load_factor": 1.2002, "gravity": 9.81});
    let body = json!({"waypoints": waypoints, "vehicle": vehicle, "sample_step": 0.5});
    let free = post(&AppConfig::default(), "/v1/route", &body).await.json();
    let heights = |route: &Value| -> Vec<f64> {
        route["samples"].as_array().unwrap().iter().map(|s| s["position"][2].as_f64().unwrap()).collect()
    };
    let top = heights(&free).into_iter().fold(f64::MIN, f64::max);
    assert!(top > 300.001, "the free route does not overshoot the ridge: top {top}");
    let (floor, ceiling) = (-50.0, (top + 300.0) / 2.0);
    let mut limited_body = body.clone();
    limited_body["altitude_limits"] = json!({"min": floor, "max": ceiling});
    let limited = post(&AppConfig::default(), "/v1/route", &limited_body).await.json();
    assert!(limited["length"].as_f64().is_some(), "{limited}");
    let z = heights(&limited);
    let (lo, hi) = (z.iter().copied().fold(f64::MAX, f64::min), z.iter().copied().fold(f64::MIN, f64::max));
    assert!(lo >= floor - 1e-9 && hi <= ceiling + 1e-9, "samples [{lo}, {hi}] outside [{floor}, {ceiling}]");
    for leg in limited["legs"].as_array().unwrap() {
        let c = &leg["candidate"];
        assert_eq!(c["within_limits"], true, "leg {}", leg["from"]);
        assert!(
            c["altitude"]["min"].as_f64().unwrap() >= floor
                && c["altitude"]["max"].as_f64().unwrap() <= ceiling
        );
    }
    assert!(limited["length"].as_f64().unwrap() >= free["length"].as_f64().unwrap());
}

#[tokio::test]
async fn a_routes_duration_is_its_legs_durations_added_up() {
    let mut rng = Rng(0xd0_7a7e);
    for case in 0..20 {
        let n = 2 + (rng.next_f64() * 5.0) as usize;
        let mut at = [0.0f64, 0.0, 100.0];
        let waypoints: Vec<Value> = (0..n)
            .map(|_| {
                at = [
                    at[0] + rng.range(500.0, 900.0),
                    at[1] + rng.range(-400.0, 400.0),
                    at[2] + rng.range(-50.0, 50.0),
                ];
                json!({"position": at})
            })
            .collect();
        let airspeed = rng.range(10.0, 18.0);
        let body = json!({"waypoints": waypoints, "vehicle": {"airspeed": airspeed, "max_load_factor": 1.3}});
        let route = post(&AppConfig::default(), "/v1/route", &body).await.json();
        let legs: f64 = route["legs"]
            .as_array()
            .unwrap()
            .iter()
            .map(|l| l["candidate"]["duration"].as_f64().unwrap())
            .sum();
        assert_eq!(route["duration"].as_f64(), Some(legs), "case {case}");
        let expected = route["length"].as_f64().unwrap() / airspeed;
        assert!((legs - expected).abs() <= 1e-9 * expected, "case {case}: {legs} s against {expected} s");
    }
    // The radii form without an airspeed: no durations anywhere.
    let body = json!({"waypoints": [{"position": [0, 0, 0]}, {"position": [800, 0, 0]}],
                      "vehicle": {"horizontal_turn_radius": 30, "vertical_turn_radius": 90}});
    let route = post(&AppConfig::default(), "/v1/route", &body).await.json();
    assert!(route.get("duration").is_none(), "{route}");
}

/// `n` random poses within a few hundred metres.
fn poses(rng: &mut Rng, n: usize) -> Vec<Value> {
    (0..n)
        .map(|_| {
            let d = rng.unit();
            json!({"position": [rng.range(-900.0, 900.0), rng.range(-900.0, 900.0), rng.range(0.0, 200.0)],
                   "direction": [d.x, d.y, d.z]})
        })
        .collect()
}

#[tokio::test]
async fn sources_and_destinations_give_the_full_tables_cells_to_the_bit() {
    let mut rng = Rng(0x0500_7ce5);
    let vehicle = json!({"airspeed": 15.0, "max_load_factor": 1.2002, "gravity": 9.81});
    for case in 0..20 {
        let n = 2 + (rng.next_f64() * 7.0) as usize;
        let poses = poses(&mut rng, n);
        let full = post(&AppConfig::default(), "/v1/table", &json!({"poses": poses, "vehicle": vehicle}))
            .await
            .json();
        let pick = |rng: &mut Rng| -> Vec<usize> {
            let k = 1 + (rng.next_f64() * (n + 2) as f64) as usize;
            (0..k).map(|_| (rng.next_f64() * n as f64) as usize).collect()
        };
        let (sources, destinations) = (pick(&mut rng), pick(&mut rng));
        let body =
            json!({"poses": poses, "vehicle": vehicle, "sources": sources, "destinations": destinations});
        let part = post(&AppConfig::default(), "/v1/table", &body).await.json();
        for key in ["lengths", "durations", "optimal"] {
            assert_eq!(part[key].as_array().unwrap().len(), sources.len(), "case {case} {key}");
            for (a, &i) in sources.iter().enumerate() {
                for (b, &j) in destinations.iter().enumerate() {
                    assert_eq!(
                        part[key][a][b], full[key][i][j],
                        "case {case} {key}[{a}][{b}] = pose {i} -> {j}"
                    );
                }
            }
        }
        for (row, lengths) in
            full["durations"].as_array().unwrap().iter().zip(full["lengths"].as_array().unwrap())
        {
            for (d, l) in row.as_array().unwrap().iter().zip(lengths.as_array().unwrap()) {
                assert_eq!(d.as_f64(), l.as_f64().map(|l| l / 15.0), "case {case}");
            }
        }
    }
}

#[tokio::test]
async fn bad_sources_and_destinations_are_422s_with_pointers() {
    let mut rng = Rng(7);
    let three = poses(&mut rng, 3);
    let vehicle = json!({"horizontal_turn_radius": 30, "vertical_turn_radius": 90});
    let cases = [
        (json!({"sources": [0, 3]}), "/sources/1"),
        (json!({"destinations": [5]}), "/destinations/0"),
        (json!({"sources": []}), "/sources"),
        (json!({"destinations": []}), "/destinations"),
        (json!({"sources": [-1]}), "/sources/0"),
        (json!({"sources": [0, 1, 2, 0, 1], "destinations": [0, 1, 2]}), "/sources"),
    ];
    let small = AppConfig { max_table_cells: 12, ..AppConfig::default() };
    for (extra, pointer) in cases {
        let mut body = json!({"poses": three, "vehicle": vehicle});
        for (k, v) in extra.as_object().unwrap() {
            body[k] = v.clone();
        }
        let problem = post(&small, "/v1/table", &body).await.problem(422);
        let pointers: Vec<&str> =
            problem["errors"].as_array().unwrap().iter().map(|e| e["pointer"].as_str().unwrap()).collect();
        assert!(pointers.contains(&pointer), "{extra}: pointers {pointers:?}, expected {pointer}");
    }
    // Within the cap with rows chosen, even though the full table would not be.
    let body = json!({"poses": poses(&mut rng, 5), "vehicle": vehicle, "sources": [4, 0]});
    let reply = post(&small, "/v1/table", &body).await;
    assert_eq!(reply.status, 200, "{}", reply.json());
}

#[tokio::test]
async fn bad_altitude_limits_are_422s_with_pointers() {
    for (limits, pointer) in [
        (r#"{"min": 100.0, "max": 50.0}"#, "/altitude_limits/max"),
        (r#"{"min": 1e999, "max": 50.0}"#, "/altitude_limits/min"),
        (r#"{"min": 0.0}"#, "/altitude_limits"),
        (r#"{"min": 0.0, "max": 10.0, "ceiling": 1}"#, "/altitude_limits"),
    ] {
        let mut body = crate::common::figure4();
        body["altitude_limits"] = json!("LIMITS");
        let text = body.to_string().replace("\"LIMITS\"", limits);
        let reply =
            send(csc3d::api::app(&AppConfig::default()), "POST", "/v1/plan", Some("application/json"), text)
                .await;
        let problem = reply.problem(422);
        let pointers: Vec<&str> =
            problem["errors"].as_array().unwrap().iter().map(|e| e["pointer"].as_str().unwrap()).collect();
        assert!(
            pointers.iter().any(|p| p.starts_with(pointer)),
            "{limits}: pointers {pointers:?}, expected {pointer}"
        );
    }
}
