//! POST /v1/route and POST /v1/table against the contract: routes are legs of plans, tables are
//! cells of plans, free directions are never worse than the 16 level azimuths, every bad input is
//! a problem with a pointer, and the compute pool stops work nobody waits for.

use std::time::Duration;

use csc3d::api::AppConfig;
use csc3d::deadline::Deadline;
use csc3d::mission::{Mission, RouteOptions, Waypoint, route};
use csc3d::model::Vehicle;
use csc3d::solver::plan;
use nalgebra::{Unit, Vector3};
use serde_json::{Value, json};

use crate::common::{Rng, best_through_level_azimuths, check_candidate, send, textbook_law, v3};

fn vehicle_json(v: &Vehicle) -> Value {
    json!({"airspeed": v.airspeed(), "max_load_factor": v.load_factor(), "gravity": v.gravity()})
}

async fn post(config: &AppConfig, path: &str, body: &Value) -> crate::common::Reply {
    send(csc3d::api::app(config), "POST", path, Some("application/json"), body.to_string()).await
}

async fn post_default(path: &str, body: &Value) -> crate::common::Reply {
    post(&AppConfig::default(), path, body).await
}

/// A random mission: `n` waypoints, each 4.5 to 10 r_v from the one before in a random direction
/// (climbing or descending at most about 35 degrees), directions given where `given(i)`.
fn mission(rng: &mut Rng, n: usize, given: impl Fn(usize) -> bool) -> (Vehicle, Vec<Waypoint>) {
    let vehicle = rng.vehicle();
    let at = Vector3::new(rng.range(-500.0, 500.0), rng.range(-500.0, 500.0), rng.range(0.0, 300.0));
    let waypoints = rng.walk(&vehicle, at, n, (4.5, 10.0), 0.6, |rng, i, position| Waypoint {
        position,
        direction: given(i).then(|| Unit::new_normalize(rng.unit())),
    });
    (vehicle, waypoints)
}

fn route_body(vehicle: &Vehicle, waypoints: &[Waypoint]) -> Value {
    let waypoints: Vec<Value> = waypoints
        .iter()
        .map(|w| match w.direction {
            Some(d) => {
                json!({"position": [w.position.x, w.position.y, w.position.z], "direction": [d.x, d.y, d.z]})
            }
            None => json!({"position": [w.position.x, w.position.y, w.position.z]}),
        })
        .collect();
    json!({"waypoints": waypoints, "vehicle": vehicle_json(vehicle)})
}

fn pose_json(p: &Vector3<f64>, d: &Vector3<f64>) -> Value {
    json!({"position": [p.x, p.y, p.z], "direction": [d.x, d.y, d.z]})
}

#[tokio::test]
async fn a_route_with_every_direction_given_is_its_legs_plans_added_up() {
    let mut rng = Rng(701);
    for m in 0..8 {
        let (vehicle, waypoints) = mission(&mut rng, 2 + m % 4, |_| true);
        let reply = post_default("/v1/route", &route_body(&vehicle, &waypoints)).await;
        assert_eq!(reply.status, 200, "mission {m}: {}", reply.text);
        let body = reply.json();
        let law = textbook_law(vehicle.airspeed(), vehicle.load_factor(), vehicle.gravity());
        let legs = body["legs"].as_array().unwrap();
        assert_eq!(legs.len(), waypoints.len() - 1, "mission {m}: one leg per pair");
        let mut total = 0.0;
        for (i, leg) in legs.iter().enumerate() {
            let (a, b) = (&waypoints[i], &waypoints[i + 1]);
            let (da, db) = (a.direction.unwrap().into_inner(), b.direction.unwrap().into_inner());
            let plan_body = json!({"start": pose_json(&a.position, &da), "goal": pose_json(&b.position, &db), "vehicle": vehicle_json(&vehicle)});
            let planned = post_default("/v1/plan", &plan_body).await.json();
            let what = format!("mission {m} leg {i}");
            assert_eq!(
                (leg["from"].as_u64(), leg["to"].as_u64()),
                (Some(i as u64), Some(i as u64 + 1)),
                "{what}"
            );
            assert_eq!(leg["optimal"], planned["optimal"], "{what}: the plan's optimal type");
            let optimal = planned["candidates"]
                .as_array()
                .unwrap()
                .iter()
                .find(|c| c["id"] == planned["optimal"])
                .unwrap();
            let (ours, theirs) = (leg["length"].as_f64().unwrap(), optimal["length"].as_f64().unwrap());
            assert!((ours - theirs).abs() <= 1e-9 * theirs, "{what}: {ours} against the plan's {theirs}");
            assert_eq!(leg["candidate"]["length"], leg["length"], "{what}");
            assert!(leg["candidate"]["verification"].is_object(), "{what}: verified by the service");
            check_candidate(&leg["candidate"], (a.position, da), (b.position, db), &law, &what);
            total += theirs;
        }
        let length = body["length"].as_f64().unwrap();
        assert!((length - total).abs() <= 1e-9 * total, "mission {m}: {length} against the legs' {total}");
        for (i, d) in body["directions"].as_array().unwrap().iter().enumerate() {
            assert!(
                (v3(d) - waypoints[i].direction.unwrap().into_inner()).norm() < 1e-15,
                "given directions stay"
            );
        }
    }
}

#[test]
fn free_directions_are_never_longer_than_the_best_route_through_the_16_level_azimuths() {
    let mut rng = Rng(702);
    let (mut savings, mut strictly_shorter) = (Vec::new(), 0);
    for m in 0..50 {
        // 3 to 5 waypoints; the ends given in most missions, free in every fifth.
        let n = 3 + m % 3;
        let (vehicle, waypoints) = mission(&mut rng, n, |i| (i == 0 || i == n - 1) && m % 5 != 0);
        let legs: Vec<_> =
            waypoints.iter().map(|w| (w.position, w.direction.map(|d| d.into_inner()))).collect();
        let baseline = best_through_level_azimuths(&vehicle, &legs, |p| {
            plan(p).optimal_path().map_or(f64::INFINITY, |p| p.length)
        });
        let mission = Mission::new(waypoints.clone(), vehicle).unwrap();
        let found = route(&mission, &RouteOptions::default(), &Deadline::never()).unwrap();
        assert!(
            found.length <= baseline * (1.0 + 1e-12),
            "mission {m}: route {} is longer than the best through the level azimuths {baseline}",
            found.length
        );
        let legs: f64 = found.legs.iter().map(|l| l.path().length).sum();
        assert!((legs - found.length).abs() <= 1e-9 * legs, "mission {m}: the legs add up");
        for (i, w) in waypoints.iter().enumerate() {
            if let Some(d) = w.direction {
                assert_eq!(found.directions[i], d, "mission {m}: a given direction is kept");
            }
        }
        let saving = (baseline - found.length) / baseline;
        if saving > 1e-9 {
            strictly_shorter += 1;
        }
        savings.push(saving);
    }
    let mean = savings.iter().sum::<f64>() / savings.len() as f64;
    let worst = savings.iter().copied().fold(f64::INFINITY, f64::min);
    let most = savings.iter().copied().fold(0.0, f64::max);
    eprintln!(
        "free directions over 50 missions: mean saving {:.2} % against the 16 level azimuths (largest {:.2} %, \
         smallest {:.2e}); {strictly_shorter} of 50 strictly shorter",
        100.0 * mean,
        100.0 * most,
        worst
    );
    assert!(mean > 0.005, "the refinement measurably shortens routes on average: mean saving {mean}");
}

#[tokio::test]
async fn route_samples_run_from_the_first_waypoint_to_exactly_the_last_through_every_waypoint() {
    let mut rng = Rng(703);
    let (vehicle, waypoints) = mission(&mut rng, 4, |i| i != 1);
    let mut body = route_body(&vehicle, &waypoints);
    let step = 20.0;
    body["sample_step"] = json!(step);
    let reply = post_default("/v1/route", &body).await;
    assert_eq!(reply.status, 200, "{}", reply.text);
    let body = reply.json();
    let samples = body["samples"].as_array().unwrap();
    let length = body["length"].as_f64().unwrap();
    assert_eq!(samples[0]["s"], 0.0);
    assert_eq!(v3(&samples[0]["position"]), waypoints[0].position, "the first sample is the first waypoint");
    let last = samples.last().unwrap();
    assert_eq!(v3(&last["position"]), waypoints[3].position, "the last sample is exactly the last waypoint");
    assert!((last["s"].as_f64().unwrap() - length).abs() <= 1e-9 * length);
    let directions = body["directions"].as_array().unwrap();
    for (i, w) in waypoints.iter().enumerate() {
        let at = samples.iter().find(|s| v3(&s["position"]) == w.position);
        let at = at.unwrap_or_else(|| panic!("waypoint {i} is a sample"));
        assert!(
            (v3(&at["direction"]) - v3(&directions[i])).norm() < 1e-12,
            "waypoint {i} flown in its direction"
        );
        assert_eq!(at["leg"].as_u64().unwrap() as usize, i.min(2), "waypoint {i} starts the leg after it");
    }
    for pair in samples.windows(2) {
        let (a, b) = (pair[0]["s"].as_f64().unwrap(), pair[1]["s"].as_f64().unwrap());
        assert!(b > a && b - a <= step * (1.0 + 1e-9), "s runs forward by at most the step: {a} -> {b}");
        let chord = (v3(&pair[1]["position"]) - v3(&pair[0]["position"])).norm();
        assert!(
            chord <= (b - a) * (1.0 + 1e-9),
            "no chord is longer than the path between: {chord} > {}",
            b - a
        );
    }
}

#[tokio::test]
async fn every_bad_route_or_table_is_a_problem_with_a_pointer() {
    let v = json!({"airspeed": 15.0, "max_load_factor": 1.2002, "gravity": 9.81});
    let wp = |x: f64| json!({"position": [x, 0, 0]});
    let cases: Vec<(&str, Value, &str)> = vec![
        ("/v1/route", json!({"waypoints": [wp(0.0)], "vehicle": v}), "/waypoints"),
        ("/v1/route", json!({"waypoints": [], "vehicle": v}), "/waypoints"),
        (
            "/v1/route",
            json!({"waypoints": (0..101).map(|i| wp(500.0 * i as f64)).collect::<Vec<_>>(), "vehicle": v}),
            "/waypoints",
        ),
        (
            "/v1/route",
            json!({"waypoints": [wp(0.0), wp(600.0), wp(900.0)], "vehicle": v}),
            "/waypoints/2/position",
        ),
        (
            "/v1/route",
            json!({"waypoints": [wp(0.0), {"position": [600, 0, 0], "heading": 1}], "vehicle": v}),
            "/waypoints/1/heading",
        ),
        (
            "/v1/route",
            json!({"waypoints": [wp(0.0), {"position": [600, 0, 0], "direction": [0, 0, 0]}], "vehicle": v}),
            "/waypoints/1/direction",
        ),
        (
            "/v1/route",
            json!({"waypoints": [wp(0.0), {"position": [600, 0]}], "vehicle": v}),
            "/waypoints/1/position",
        ),
        ("/v1/route", json!({"waypoints": [wp(0.0), wp(2e9)], "vehicle": v}), "/waypoints/1/position"),
        (
            "/v1/route",
            json!({"waypoints": [wp(0.0), wp(600.0)], "vehicle": v, "sample_step": 0}),
            "/sample_step",
        ),
        (
            "/v1/route",
            json!({"waypoints": [wp(0.0), wp(600.0)], "vehicle": v, "sample_step": 1e-6}),
            "/sample_step",
        ),
        ("/v1/route", json!({"waypoints": [wp(0.0), wp(600.0)]}), "/vehicle"),
        ("/v1/table", json!({"poses": [], "vehicle": v}), "/poses"),
        (
            "/v1/table",
            json!({"poses": (0..101).map(|i| json!({"position": [500.0 * i as f64, 0, 0], "direction": [1, 0, 0]})).collect::<Vec<_>>(), "vehicle": v}),
            "/poses",
        ),
        ("/v1/table", json!({"poses": [{"position": [0, 0, 0]}], "vehicle": v}), "/poses/0/direction"),
        (
            "/v1/table",
            json!({"poses": [{"position": [0, 0, 0], "direction": [1, 0, 0], "extra": 1}], "vehicle": v}),
            "/poses/0/extra",
        ),
        (
            "/v1/table",
            json!({"poses": [{"position": [0, 0, 1e10], "direction": [1, 0, 0]}], "vehicle": v}),
            "/poses/0/position",
        ),
    ];
    for (path, body, pointer) in cases {
        let reply = post_default(path, &body).await;
        let problem = reply.problem(422);
        let pointers: Vec<&str> =
            problem["errors"].as_array().unwrap().iter().filter_map(|e| e["pointer"].as_str()).collect();
        assert!(pointers.contains(&pointer), "{path} {body}: pointers {pointers:?}, expected {pointer}");
    }
    // Every too-close pair is reported, not just the first.
    let reply = post_default(
        "/v1/route",
        &json!({"waypoints": [wp(0.0), wp(100.0), wp(700.0), wp(800.0)], "vehicle": v}),
    )
    .await;
    let problem = reply.problem(422);
    let pointers: Vec<&str> =
        problem["errors"].as_array().unwrap().iter().filter_map(|e| e["pointer"].as_str()).collect();
    assert_eq!(pointers, ["/waypoints/1/position", "/waypoints/3/position"], "{problem}");
    let detail = problem["errors"][0]["detail"].as_str().unwrap();
    assert!(detail.contains("leg 0 -> 1") && detail.contains("458.257"), "{detail}");
    // The size limit is named.
    let reply = post_default("/v1/table", &json!({"poses": (0..101).map(|i| json!({"position": [500.0 * i as f64, 0, 0], "direction": [1, 0, 0]})).collect::<Vec<_>>(), "vehicle": v})).await;
    assert!(reply.problem(422)["detail"].as_str().unwrap().contains("10000"), "{}", reply.text);
}

/// Poses on a grid `spacing` metres apart, in random directions.
fn grid_poses(rng: &mut Rng, n: usize, spacing: f64) -> Vec<Value> {
    let side = (n as f64).sqrt().ceil() as usize;
    (0..n)
        .map(|i| {
            let p =
                Vector3::new((i % side) as f64 * spacing, (i / side) as f64 * spacing, rng.range(0.0, 200.0));
            pose_json(&p, &rng.unit())
        })
        .collect()
}

#[tokio::test]
async fn table_cells_are_the_plans_optimal_lengths_and_null_exactly_where_the_contract_says() {
    let mut rng = Rng(704);
    let (mut nulls, mut cells) = (0, 0);
    for t in 0..20 {
        let vehicle = rng.vehicle();
        let rv = vehicle.vertical_radius();
        // 4 to 7 poses; some pairs closer than 4 r_v.
        let n = 4 + t % 4;
        let poses: Vec<Value> = (0..n)
            .map(|_| {
                let p = Vector3::new(rng.range(0.0, 9.0), rng.range(0.0, 9.0), rng.range(0.0, 2.0)) * rv;
                pose_json(&p, &rng.unit())
            })
            .collect();
        let reply =
            post_default("/v1/table", &json!({"poses": poses, "vehicle": vehicle_json(&vehicle)})).await;
        assert_eq!(reply.status, 200, "table {t}: {}", reply.text);
        let body = reply.json();
        for i in 0..n {
            for j in 0..n {
                cells += 1;
                let (length, optimal) = (&body["lengths"][i][j], &body["optimal"][i][j]);
                let what = format!("table {t} cell [{i}][{j}]");
                let planned = post_default(
                    "/v1/plan",
                    &json!({"start": poses[i], "goal": poses[j], "vehicle": vehicle_json(&vehicle)}),
                )
                .await;
                let expected = if i == j || planned.status == 422 {
                    None
                } else {
                    let plan = planned.json();
                    plan["candidates"]
                        .as_array()
                        .unwrap()
                        .iter()
                        .find(|c| c["id"] == plan["optimal"])
                        .cloned()
                };
                match expected {
                    None => {
                        nulls += 1;
                        assert!(
                            length.is_null() && optimal.is_null(),
                            "{what}: null expected, got {length} {optimal}"
                        );
                        if i != j {
                            let d = (v3(&poses[i]["position"]) - v3(&poses[j]["position"])).norm();
                            assert!(
                                d <= 4.0 * rv,
                                "{what}: only a pair no farther apart than 4 r_v is null here"
                            );
                        }
                    }
                    Some(c) => {
                        assert_eq!(length, &c["length"], "{what}: the plan's optimal length, to the bit");
                        assert_eq!(optimal, &c["id"], "{what}: the plan's optimal type");
                    }
                }
            }
        }
    }
    assert!(nulls > 20 * 4 && nulls < cells, "the tables mix nulls ({nulls}) and lengths ({cells} cells)");
}

fn big_table(rng: &mut Rng) -> Value {
    json!({"poses": grid_poses(rng, 100, 500.0), "vehicle": {"airspeed": 15.0, "max_load_factor": 1.2002, "gravity": 9.81}})
}

#[tokio::test]
async fn a_timeout_stops_the_computation_itself_and_frees_its_slot() {
    // One compute slot: if the timed-out table were still computing, the next request would be
    // refused as overloaded.
    let config =
        AppConfig { request_timeout: Duration::from_millis(30), compute_queue: 1, ..AppConfig::default() };
    let app = csc3d::api::app(&config);
    let mut rng = Rng(705);
    let started = std::time::Instant::now();
    let reply =
        send(app.clone(), "POST", "/v1/table", Some("application/json"), big_table(&mut rng).to_string())
            .await;
    reply.problem(503);
    assert!(
        started.elapsed() < Duration::from_millis(500),
        "answered at the timeout: {:?}",
        started.elapsed()
    );
    let small = json!({"poses": grid_poses(&mut rng, 2, 600.0), "vehicle": {"airspeed": 15.0, "max_load_factor": 1.2002}});
    let mut freed = None;
    for attempt in 0..50 {
        tokio::time::sleep(Duration::from_millis(10)).await;
        let reply = send(app.clone(), "POST", "/v1/table", Some("application/json"), small.to_string()).await;
        if reply.status == 200 {
            freed = Some(attempt);
            break;
        }
        assert_eq!(reply.problem(503)["type"], "/problems/overloaded");
    }
    // A whole 100-pose table takes seconds here; a stopped one frees its slot within one plan.
    let freed = freed.expect("the slot was freed within 500 ms of the timeout");
    eprintln!("the timed-out table's slot was free after {} ms", 10 * (freed + 1));
}

#[tokio::test]
async fn past_the_compute_queue_a_request_gets_a_quick_503_with_retry_after() {
    let config = AppConfig { compute_queue: 1, ..AppConfig::default() };
    let app = csc3d::api::app(&config);
    let mut rng = Rng(706);
    let big = big_table(&mut rng).to_string();
    let busy = tokio::spawn(send(app.clone(), "POST", "/v1/table", Some("application/json"), big));
    tokio::time::sleep(Duration::from_millis(50)).await;
    let started = std::time::Instant::now();
    let small = json!({"poses": grid_poses(&mut rng, 2, 600.0), "vehicle": {"airspeed": 15.0, "max_load_factor": 1.2002}});
    let reply = send(app.clone(), "POST", "/v1/table", Some("application/json"), small.to_string()).await;
    let problem = reply.problem(503);
    assert_eq!(problem["type"], "/problems/overloaded");
    assert_eq!(reply.headers.get("retry-after").and_then(|v| v.to_str().ok()), Some("1"));
    assert!(started.elapsed() < Duration::from_millis(100), "refused at once: {:?}", started.elapsed());
    assert_eq!(busy.await.unwrap().status, 200, "the admitted table completes");
}
