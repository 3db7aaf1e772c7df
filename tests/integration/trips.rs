//! `/v1/trip`: the order and the directions chosen together. A trip is never longer than the route
//! in the request's order with the same ends, equals the best route over every order for small
//! trips (enumerated here), is the fastest in a wind against its own order's route, names the
//! targets no order can join, and is the route of its order in every field it shares with one.

use csc3d::api::AppConfig;
use csc3d::deadline::Deadline;
use csc3d::mission::{Mission, RouteOptions, Waypoint, route};
use csc3d::model::{Vehicle, Wind, unit_direction};
use nalgebra::Vector3;
use serde_json::{Value, json};

use crate::common::{Rng, send, v3};

async fn post(path: &str, body: &Value) -> crate::common::Reply {
    // Wind trips plan thousands of wind plans: more time than the default 10 s at the tests'
    // optimisation level, with the other tests running beside them. A trip the deadline cuts
    // short is the best found by then (`complete: false`), and the checks below are of whole ones.
    let config = AppConfig { request_timeout: std::time::Duration::from_secs(600), ..AppConfig::default() };
    send(csc3d::api::app(&config), "POST", path, Some("application/json"), body.to_string()).await
}

/// `n` targets: a random walk 4.5 to 10 r_v a step (so the input order is always flyable),
/// directions given where `given(i)`.
fn targets(rng: &mut Rng, vehicle: &Vehicle, n: usize, given: impl Fn(usize) -> bool) -> Vec<Waypoint> {
    let at = Vector3::new(rng.range(-500.0, 500.0), rng.range(-500.0, 500.0), rng.range(0.0, 300.0));
    rng.walk(vehicle, at, n, (4.5, 10.0), 0.5, |rng, i, position| Waypoint {
        position,
        // Normalised as the service normalises a direction it is given, so that the routes this
        // file plans itself fly exactly the service's directions.
        direction: given(i).then(|| {
            let mut d = rng.unit();
            d.z *= 0.3;
            unit_direction(d).unwrap()
        }),
    })
}

fn targets_json(targets: &[Waypoint]) -> Vec<Value> {
    targets
        .iter()
        .map(|t| match t.direction {
            Some(d) => {
                json!({"position": [t.position.x, t.position.y, t.position.z], "direction": [d.x, d.y, d.z]})
            }
            None => json!({"position": [t.position.x, t.position.y, t.position.z]}),
        })
        .collect()
}

fn vehicle_json(v: &Vehicle) -> Value {
    json!({"airspeed": v.airspeed(), "max_load_factor": v.load_factor(), "gravity": v.gravity()})
}

/// The route search's length through `targets` in `order` (closed for a roundtrip), by the library
/// itself; `None` when a consecutive pair cannot be a leg or a leg has no path.
fn route_length(
    targets: &[Waypoint],
    order: &[usize],
    vehicle: Vehicle,
    wind: Option<Wind>,
    roundtrip: bool,
) -> Option<f64> {
    let mut waypoints: Vec<Waypoint> = order.iter().map(|&i| targets[i]).collect();
    if roundtrip {
        waypoints.push(targets[order[0]]);
    }
    let mission = Mission::new(waypoints, vehicle).ok()?.with_wind(wind);
    let mission = if roundtrip { mission.closed() } else { mission };
    route(&mission, &RouteOptions::default(), &Deadline::never()).ok().map(|r| r.length)
}

/// The eight request shapes: roundtrip or not, start first or any, end last or any.
fn shape(m: usize) -> (bool, &'static str, &'static str) {
    (m.is_multiple_of(2), ["first", "any"][(m / 2) % 2], ["any", "last"][(m / 4) % 2])
}

/// Every order of `0..n` that the shape allows.
fn orders(n: usize, roundtrip: bool, start: &str, end: &str) -> Vec<Vec<usize>> {
    fn permute(prefix: &mut Vec<usize>, rest: &mut Vec<usize>, out: &mut Vec<Vec<usize>>) {
        if rest.is_empty() {
            out.push(prefix.clone());
        }
        for k in 0..rest.len() {
            let x = rest.remove(k);
            prefix.push(x);
            permute(prefix, rest, out);
            prefix.pop();
            rest.insert(k, x);
        }
    }
    let mut out = Vec::new();
    permute(&mut Vec::new(), &mut (0..n).collect(), &mut out);
    out.retain(|o| {
        (!(roundtrip || start == "first") || o[0] == 0) && (roundtrip || end != "last" || o[n - 1] == n - 1)
    });
    out
}

/// The legs of a trip response join its order, every target is visited once, and the directions
/// are the given ones where given.
fn check_shape(
    what: &str,
    trip: &Value,
    targets: &[Waypoint],
    roundtrip: bool,
    start: &str,
    end: &str,
) -> Vec<usize> {
    let n = targets.len();
    let order: Vec<usize> =
        trip["order"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as usize).collect();
    let mut seen = order.clone();
    seen.sort_unstable();
    assert_eq!(seen, (0..n).collect::<Vec<_>>(), "{what}: the order visits each target once: {order:?}");
    if roundtrip || start == "first" {
        assert_eq!(order[0], 0, "{what}: starts at target 0");
    }
    if !roundtrip && end == "last" {
        assert_eq!(order[n - 1], n - 1, "{what}: ends at the last target");
    }
    assert_eq!(trip["complete"], true, "{what}: the search ran to its end");
    let legs = trip["legs"].as_array().unwrap();
    assert_eq!(legs.len(), if roundtrip { n } else { n - 1 }, "{what}: legs");
    for (k, leg) in legs.iter().enumerate() {
        assert_eq!(leg["from"], order[k], "{what}: leg {k}");
        assert_eq!(leg["to"], order[(k + 1) % n], "{what}: leg {k}");
        let start = v3(&leg["candidate"]["initial_turn"]["start"]);
        assert!((start - targets[order[k]].position).norm() <= 1e-9, "{what}: leg {k} starts at its target");
    }
    for (i, t) in targets.iter().enumerate() {
        if let Some(d) = t.direction {
            assert!(
                (v3(&trip["directions"][i]) - d.into_inner()).norm() <= 1e-12,
                "{what}: target {i}'s direction"
            );
        }
    }
    let total: f64 = legs.iter().map(|l| l["length"].as_f64().unwrap()).sum();
    assert!(
        (total - trip["length"].as_f64().unwrap()).abs() <= 1e-9 * total,
        "{what}: length is the legs' sum"
    );
    order
}

#[tokio::test]
async fn a_trip_is_never_longer_than_the_route_in_the_requests_order_with_the_same_ends() {
    let mut rng = Rng(0x7219);
    let (mut shorter, mut compared) = (0, 0);
    for m in 0..100 {
        let vehicle = rng.vehicle();
        let n = 3 + m % 7;
        let targets = targets(&mut rng, &vehicle, n, |i| m % 3 == 0 && i % 2 == 0);
        let (roundtrip, start, end) = shape(m);
        let body = json!({"targets": targets_json(&targets), "vehicle": vehicle_json(&vehicle),
            "roundtrip": roundtrip, "start": start, "end": end});
        let reply = post("/v1/trip", &body).await;
        assert_eq!(reply.status, 200, "trip {m}: {}\n{body}", reply.text);
        let trip = reply.json();
        let what = format!("trip {m} (n {n}, roundtrip {roundtrip}, start {start}, end {end})");
        check_shape(&what, &trip, &targets, roundtrip, start, end);
        let input_order: Vec<usize> = (0..n).collect();
        // A roundtrip's return to the first target can come within 4 r_v of it: no such route.
        let Some(baseline) = route_length(&targets, &input_order, vehicle, None, roundtrip) else { continue };
        let length = trip["length"].as_f64().unwrap();
        assert!(length <= baseline, "{what}: {length} m, longer than the request's order at {baseline} m");
        compared += 1;
        shorter += usize::from(length < baseline * (1.0 - 1e-6));
    }
    // Two large trips, whose search moves only along the pairs it planned ahead.
    for (k, roundtrip) in [true, false].into_iter().enumerate() {
        let vehicle = rng.vehicle();
        let targets = targets(&mut rng, &vehicle, 40, |_| false);
        let body = json!({"targets": targets_json(&targets), "vehicle": vehicle_json(&vehicle), "roundtrip": roundtrip});
        let reply = post("/v1/trip", &body).await;
        assert_eq!(reply.status, 200, "large trip {k}: {}", reply.text);
        let what = format!("large trip {k} (n 40, roundtrip {roundtrip})");
        check_shape(&what, &reply.json(), &targets, roundtrip, "first", "any");
        let input_order: Vec<usize> = (0..40).collect();
        if let Some(baseline) = route_length(&targets, &input_order, vehicle, None, roundtrip) {
            let length = reply.json()["length"].as_f64().unwrap();
            assert!(
                length < baseline,
                "{what}: {length} m, not shorter than the request's order at {baseline} m"
            );
        }
    }
    eprintln!("trips shorter than the request's order: {shorter} of {compared}");
    assert!(compared >= 80, "only {compared} of 100 requests' orders could be flown");
    assert!(shorter >= compared / 2, "the search should improve on most random orders, did on {shorter}");
}

/// Asks for the trip through `targets` with these ends, and checks it against the best route over
/// every order the shape allows, which this file enumerates and routes itself (1e-9 relative).
async fn check_best_over_every_order(
    what: &str,
    targets: &[Waypoint],
    vehicle: Vehicle,
    (roundtrip, start, end): (bool, &str, &str),
) {
    let body = json!({"targets": targets_json(targets), "vehicle": vehicle_json(&vehicle),
        "roundtrip": roundtrip, "start": start, "end": end});
    let reply = post("/v1/trip", &body).await;
    assert_eq!(reply.status, 200, "{what}: {}", reply.text);
    let trip = reply.json();
    let order = check_shape(what, &trip, targets, roundtrip, start, end);
    let all = orders(targets.len(), roundtrip, start, end);
    let (best_order, best) = all
        .iter()
        .filter_map(|o| route_length(targets, o, vehicle, None, roundtrip).map(|l| (o.clone(), l)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    let length = trip["length"].as_f64().unwrap();
    assert!(
        (length - best).abs() <= 1e-9 * best,
        "{what}: {length} m in order {order:?}, the best of {} orders is {best} m in order {best_order:?}",
        all.len()
    );
}

#[tokio::test]
async fn a_small_trip_is_the_best_route_over_every_order() {
    let mut rng = Rng(0x7220);
    for m in 0..16 {
        let vehicle = rng.vehicle();
        let n = [4, 5, 6, 5][m % 4];
        let targets = targets(&mut rng, &vehicle, n, |i| m % 3 == 1 && i == 1);
        let (roundtrip, start, end) = shape(m);
        let what = format!("trip {m} (n {n}, roundtrip {roundtrip}, start {start}, end {end})");
        check_best_over_every_order(&what, &targets, vehicle, (roundtrip, start, end)).await;
    }
}

/// Seven targets, the most every order of which is scored: a roundtrip (720 orders from target 0)
/// and an open trip from the first target to the last (120), each equal to the best route over
/// every order.
#[tokio::test]
async fn a_seven_target_trip_is_the_best_route_over_every_order() {
    let mut rng = Rng(0x7227);
    for (roundtrip, start, end) in [(true, "first", "any"), (false, "first", "last")] {
        let vehicle = rng.vehicle();
        let targets = targets(&mut rng, &vehicle, 7, |_| false);
        let what = format!("7-target trip (roundtrip {roundtrip}, start {start}, end {end})");
        check_best_over_every_order(&what, &targets, vehicle, (roundtrip, start, end)).await;
    }
}

#[tokio::test]
async fn a_wind_trip_is_never_slower_than_the_route_in_its_own_order_through_the_wind() {
    let mut rng = Rng(0x7221);
    for m in 0..20 {
        let vehicle = rng.vehicle();
        // Few targets: a wind plan is dozens of still-air plans, and a wind route thousands.
        let n = 3 + m % 2;
        // Wider steps than in still air: a short leg in a strong tailwind can have no path.
        let at = Vector3::new(rng.range(-500.0, 500.0), rng.range(-500.0, 500.0), rng.range(50.0, 300.0));
        let targets: Vec<Waypoint> = rng
            .walk(&vehicle, at, n, (7.0, 14.0), 0.4, |_, _, position| Waypoint { position, direction: None });
        let mut w = rng.unit() * vehicle.airspeed() * rng.range(0.2, 0.5);
        w.z *= 0.2;
        let wind = Wind::new(w, vehicle.airspeed()).unwrap();
        let (roundtrip, start, end) = shape(m);
        let body = json!({"targets": targets_json(&targets), "vehicle": vehicle_json(&vehicle),
            "roundtrip": roundtrip, "start": start, "end": end, "wind": [w.x, w.y, w.z]});
        let reply = post("/v1/trip", &body).await;
        assert_eq!(reply.status, 200, "wind trip {m}: {}\n{body}", reply.text);
        let trip = reply.json();
        let what = format!("wind trip {m} (n {n}, roundtrip {roundtrip}, start {start}, end {end})");
        let order = check_shape(&what, &trip, &targets, roundtrip, start, end);
        // Lengths in a wind are air lengths, the airspeed times the durations: the least length is
        // the least time (compared as lengths, which the routes below give unrounded by a division).
        let length = trip["length"].as_f64().unwrap();
        let duration = trip["duration"].as_f64().unwrap();
        assert!(
            (duration * vehicle.airspeed() - length).abs() <= 1e-9 * length,
            "{what}: duration {duration} s"
        );
        // Its own order's route through the wind: the trip is that route, to the bit.
        let own = route_length(&targets, &order, vehicle, Some(wind), roundtrip).unwrap();
        assert_eq!(length, own, "{what}: the trip is its order's wind route");
        // The still-air choice of order and directions, flown through the wind, is not faster.
        let mut calm = body.clone();
        calm.as_object_mut().unwrap().remove("wind");
        let calm_order =
            check_shape(&what, &post("/v1/trip", &calm).await.json(), &targets, roundtrip, start, end);
        if let Some(l) = route_length(&targets, &calm_order, vehicle, Some(wind), roundtrip) {
            assert!(
                length <= l,
                "{what}: {length} m of air in order {order:?} (complete: {}), the still-air order {calm_order:?} flies {l} m",
                trip["complete"]
            );
        }
        let input: Vec<usize> = (0..n).collect();
        if let Some(l) = route_length(&targets, &input, vehicle, Some(wind), roundtrip) {
            assert!(
                length <= l,
                "{what}: {length} m of air in order {order:?} (complete: {}), the request's order flies {l} m",
                trip["complete"]
            );
        }
    }
}

#[tokio::test]
async fn targets_no_order_can_join_are_named() {
    let vehicle = Vehicle::from_performance(15.0, 1.2002, 9.81).unwrap();
    let r = 4.0 * vehicle.vertical_radius();
    // Three targets within 4 r_v of each other and one far away: at most two legs can avoid the
    // crowd, and an open trip through four targets needs three.
    let targets = json!([
        {"position": [0.0, 0.0, 0.0]}, {"position": [0.3 * r, 0.0, 0.0]}, {"position": [0.0, 0.3 * r, 0.0]},
        {"position": [3.0 * r, 0.0, 0.0]}
    ]);
    let reply =
        post("/v1/trip", &json!({"targets": targets, "vehicle": vehicle_json(&vehicle), "roundtrip": false}))
            .await;
    assert_eq!(reply.status, 422, "{}", reply.text);
    let problem = reply.json();
    assert_eq!(problem["type"], "/problems/no-path", "{problem}");
    let pointers: Vec<&str> =
        problem["errors"].as_array().unwrap().iter().map(|e| e["pointer"].as_str().unwrap()).collect();
    assert!(!pointers.is_empty() && pointers.iter().all(|p| p.starts_with("/targets/")), "{pointers:?}");
    // Spread out, the same four are a trip that never flies the close pair consecutively.
    let spread = json!([
        {"position": [0.0, 0.0, 0.0]}, {"position": [0.5 * r, 0.0, 0.0]}, {"position": [3.0 * r, 3.0 * r, 0.0]},
        {"position": [3.0 * r, 0.0, 0.0]}
    ]);
    let reply =
        post("/v1/trip", &json!({"targets": spread, "vehicle": vehicle_json(&vehicle), "roundtrip": true}))
            .await;
    assert_eq!(reply.status, 200, "{}", reply.text);
    let order: Vec<u64> =
        reply.json()["order"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap()).collect();
    for k in 0..4 {
        let (a, b) = (order[k], order[(k + 1) % 4]);
        assert!(!matches!((a, b), (0, 1) | (1, 0)), "targets 0 and 1 are flown consecutively in {order:?}");
    }
}

#[tokio::test]
async fn a_large_trip_whose_request_order_and_nearest_neighbours_are_unflyable_is_found() {
    // Twenty targets at 0.1 per r_v^2 (r_v = 114.6 m): several pairs are within 4 r_v, the
    // request's order flies some of them consecutively, and so does the nearest-neighbour order by
    // its end. The search starts from orders with no score and must find one that has.
    let vehicle = Vehicle::from_performance(15.0, 1.2002, 9.81).unwrap();
    let positions = [
        [4376.1, 4067.7, 91.6],
        [2757.4, 3323.7, 52.5],
        [2424.4, 5056.7, 44.0],
        [2347.0, 2840.9, 323.4],
        [2781.5, 3774.1, 137.8],
        [2244.9, 5084.3, 104.6],
        [4576.5, 2740.4, 334.2],
        [3444.8, 1535.7, 262.1],
        [3980.3, 856.8, 4.8],
        [591.6, 2914.8, 34.1],
        [3476.3, 3473.2, 342.5],
        [2037.9, 3362.7, 18.0],
        [1576.7, 4120.8, 128.9],
        [4906.3, 2324.7, 163.6],
        [3220.1, 4956.5, 152.0],
        [158.3, 4604.4, 20.0],
        [2584.7, 997.6, 100.4],
        [2620.7, 1841.1, 194.7],
        [2768.2, 2695.1, 166.0],
        [4688.7, 4098.3, 326.4],
    ];
    let targets: Vec<Waypoint> =
        positions.iter().map(|p| Waypoint { position: Vector3::from(*p), direction: None }).collect();
    let close = |a: usize, b: usize| {
        (targets[a].position - targets[b].position).norm() <= 4.0 * vehicle.vertical_radius()
    };
    assert!(close(0, 19) && close(2, 5), "the case keeps its close pairs");
    for roundtrip in [true, false] {
        let body = json!({"targets": targets_json(&targets), "vehicle": vehicle_json(&vehicle), "roundtrip": roundtrip});
        let reply = post("/v1/trip", &body).await;
        assert_eq!(reply.status, 200, "roundtrip {roundtrip}: {}", reply.text);
        let what = format!("close pairs, roundtrip {roundtrip}");
        let order = check_shape(&what, &reply.json(), &targets, roundtrip, "first", "any");
        for k in 0..if roundtrip { 20 } else { 19 } {
            let (a, b) = (order[k], order[(k + 1) % 20]);
            assert!(!close(a, b), "{what}: {a} and {b}, within 4 r_v, are flown consecutively in {order:?}");
        }
    }
}

#[tokio::test]
async fn bad_trip_requests_are_422s_with_pointers() {
    let vehicle = json!({"airspeed": 15.0, "max_load_factor": 1.2002, "gravity": 9.81});
    let far = |k: usize| json!({"position": [k as f64 * 500.0, 0.0, 0.0]});
    let cases = [
        (json!({"targets": [far(0)], "vehicle": vehicle}), "/targets"),
        (json!({"targets": (0..101).map(far).collect::<Vec<_>>(), "vehicle": vehicle}), "/targets"),
        (json!({"targets": [far(0), far(1)], "vehicle": vehicle, "start": "last"}), "/start"),
        (json!({"targets": [far(0), far(1)], "vehicle": vehicle, "end": "first"}), "/end"),
        (
            json!({"targets": [far(0), {"position": [1.0, "x", 0.0]}], "vehicle": vehicle}),
            "/targets/1/position/1",
        ),
        (
            json!({"targets": [far(0), {"position": [500.0, 0.0, 0.0], "direction": [0.0, 0.0, 0.0]}], "vehicle": vehicle}),
            "/targets/1/direction",
        ),
        (json!({"targets": [far(0), far(1)], "vehicle": vehicle, "wind": [20.0, 0.0, 0.0]}), "/wind"),
        (json!({"targets": [far(0), far(1)], "vehicle": vehicle, "roundtrip": "yes"}), "/roundtrip"),
    ];
    for (body, pointer) in cases {
        let reply = post("/v1/trip", &body).await;
        assert_eq!(reply.status, 422, "{pointer}: {}", reply.text);
        let problem = reply.json();
        let pointers: Vec<&str> =
            problem["errors"].as_array().unwrap().iter().map(|e| e["pointer"].as_str().unwrap()).collect();
        assert!(pointers.contains(&pointer), "expected {pointer}, got {pointers:?}");
    }
}

#[tokio::test]
async fn a_trips_exports_are_its_routes() {
    let mut rng = Rng(0x7222);
    let vehicle = rng.vehicle();
    let targets = targets(&mut rng, &vehicle, 6, |_| false);
    let origin = json!({"latitude": 47.397742, "longitude": 8.545594, "altitude": 488.0});
    let body = json!({"targets": targets_json(&targets), "vehicle": vehicle_json(&vehicle), "origin": origin,
        "sample_step": 20.0});
    let trip = post("/v1/trip", &body).await.json();
    let order: Vec<usize> =
        trip["order"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as usize).collect();
    // The route request of the trip's order, with its chosen directions given: the same legs.
    let mut waypoints: Vec<Value> = order
        .iter()
        .map(|&i| json!({"position": targets_json(&targets)[i]["position"], "direction": trip["directions"][i]}))
        .collect();
    waypoints.push(waypoints[0].clone());
    let route_body = json!({"waypoints": waypoints, "vehicle": vehicle_json(&vehicle), "origin": origin, "sample_step": 20.0});
    let route = post("/v1/route", &route_body).await.json();
    assert!(
        (route["length"].as_f64().unwrap() - trip["length"].as_f64().unwrap()).abs()
            <= 1e-9 * route["length"].as_f64().unwrap()
    );
    assert_eq!(route["samples"].as_array().unwrap().len(), trip["samples"].as_array().unwrap().len());
    for format in ["geojson", "kml", "qgc", "wpl", "csv"] {
        let from_trip = post(&format!("/v1/trip?format={format}"), &body).await;
        assert_eq!(from_trip.status, 200, "{format}: {}", from_trip.text);
        let from_route = post(&format!("/v1/route?format={format}"), &route_body).await;
        assert_eq!(from_trip.content_type(), from_route.content_type(), "{format}");
        assert!(!from_trip.text.is_empty(), "{format}");
    }
}
