//! Routes, tables and exports in a uniform wind: a calm wind leaves every response as it was, a
//! route's legs are the wind plans of `/v1/plan` and its free directions are never slower than the
//! best through the 16 level azimuths, its samples and its mission files are over the ground (the
//! chord tolerance held against a ground track this file computes itself), and a table's cells
//! are the wind plans' fastest candidates.

use csc3d::api::AppConfig;
use csc3d::deadline::Deadline;
use csc3d::export::geodetic::{Geodetic, to_local};
use csc3d::model::{Origin, Vehicle, Wind};
use csc3d::solver::wind::plan_in_wind;
use nalgebra::{Rotation3, Unit, Vector3};
use serde_json::{Value, json};

use crate::common::{Rng, best_through_level_azimuths, send, v3};

async fn post(path: &str, body: &Value) -> crate::common::Reply {
    send(csc3d::api::app(&AppConfig::default()), "POST", path, Some("application/json"), body.to_string())
        .await
}

fn vehicle_json(v: &Vehicle) -> Value {
    json!({"airspeed": v.airspeed(), "max_load_factor": v.load_factor(), "gravity": v.gravity()})
}

fn vec_json(v: &Vector3<f64>) -> Value {
    json!([v.x, v.y, v.z])
}

/// A random mission: `n` waypoints 7 to 14 r_v apart, climbing or descending gently, directions
/// given where `given(i)`, and a wind of up to `0.6 V` with a small vertical part (short legs in a
/// strong tailwind have a test of their own).
fn mission(rng: &mut Rng, n: usize, given: impl Fn(usize) -> bool) -> (Vehicle, Vec<Value>, Wind) {
    let vehicle = rng.vehicle();
    let at = Vector3::new(rng.range(-300.0, 300.0), rng.range(-300.0, 300.0), rng.range(50.0, 300.0));
    let waypoints = rng.walk(&vehicle, at, n, (7.0, 14.0), 0.4, |rng, i, at| {
        let mut w = json!({"position": vec_json(&at)});
        if given(i) {
            let mut d = rng.unit();
            d.z *= 0.3;
            w["direction"] = vec_json(&d.normalize());
        }
        w
    });
    let mut w = rng.unit() * vehicle.airspeed() * rng.range(0.2, 0.6);
    w.z *= 0.2;
    (vehicle, waypoints, Wind::new(w, vehicle.airspeed()).unwrap())
}

/// The position and direction at `s` along a found candidate, from its geometry alone: each arc
/// turns its start about its axis through `s / r` radians.
fn air_pose(candidate: &Value, s: f64) -> (Vector3<f64>, Vector3<f64>) {
    let on_arc = |a: &Value, s: f64| {
        let (c, axis, r) =
            (v3(&a["center"]), Unit::new_normalize(v3(&a["axis"])), a["radius"].as_f64().unwrap());
        let p = Rotation3::from_axis_angle(&axis, s / r) * (v3(&a["start"]) - c);
        (c + p, axis.cross(&p) / r)
    };
    let (first, straight, last) =
        (&candidate["initial_turn"], &candidate["straight"], &candidate["final_turn"]);
    let (l1, ls) = (first["length"].as_f64().unwrap(), straight["length"].as_f64().unwrap());
    if s <= l1 {
        on_arc(first, s)
    } else if s <= l1 + ls {
        let d = v3(&straight["direction"]);
        (v3(&straight["start"]) + d * (s - l1), d)
    } else {
        on_arc(last, (s - l1 - ls).min(last["length"].as_f64().unwrap()))
    }
}

/// Where a candidate flown from its start through `wind` is over the ground after `s` metres of air
/// path: `q(s) + w s / V`.
fn over_ground(candidate: &Value, wind: &Wind, s: f64) -> Vector3<f64> {
    air_pose(candidate, s).0 + wind.velocity() * (s / wind.airspeed())
}

/// The ground end of a candidate integrated from its direction (`dp/dt = V u(V t) + w`, Simpson's
/// rule per step, which is exact for the straight and fourth order on the arcs), and its final
/// direction.
fn integrated_end(candidate: &Value, start: Vector3<f64>, wind: &Wind) -> (Vector3<f64>, Vector3<f64>) {
    let (v, w) = (wind.airspeed(), wind.velocity());
    let duration = candidate["duration"].as_f64().unwrap();
    let steps = 4000;
    let h = duration / steps as f64;
    let velocity = |t: f64| air_pose(candidate, v * t).1 * v + w;
    let mut p = start;
    for k in 0..steps {
        let t = k as f64 * h;
        p += (velocity(t) + velocity(t + 0.5 * h) * 4.0 + velocity(t + h)) * (h / 6.0);
    }
    (p, air_pose(candidate, v * duration).1)
}

#[tokio::test]
async fn a_calm_wind_leaves_routes_and_tables_byte_for_byte_as_in_still_air() {
    let mut rng = Rng(0xca13);
    for m in 0..200 {
        let n = 2 + m % 3;
        let (vehicle, waypoints, _) = mission(&mut rng, n, |i| m % 4 != 0 || i != 1);
        let mut route =
            json!({"waypoints": waypoints, "vehicle": vehicle_json(&vehicle), "sample_step": 40.0});
        let mut table = json!({"poses": [], "vehicle": vehicle_json(&vehicle)});
        table["poses"] = json!(
            waypoints
                .iter()
                .map(|w| json!({"position": w["position"], "direction": w.get("direction").cloned().unwrap_or(json!([1, 0, 0]))}))
                .collect::<Vec<_>>()
        );
        for (path, body) in [("/v1/route", &mut route), ("/v1/table", &mut table)] {
            let still = post(path, body).await;
            assert_eq!(still.status, 200, "{path} {m}: {}", still.text);
            body["wind"] = json!([0.0, 0.0, 0.0]);
            body["direction_frame"] = json!("ground");
            assert_eq!(post(path, body).await.text, still.text, "{path} {m}: {body}");
        }
    }
}

/// A route with every direction given: each leg is `/v1/plan`'s fastest candidate in the wind, the
/// total duration their sum, and each leg flown through the wind (integrated here) ends at its
/// waypoint in its direction.
#[tokio::test]
async fn a_wind_route_is_its_legs_wind_plans_and_each_leg_arrives_over_the_ground() {
    let mut rng = Rng(0x817d);
    for m in 0..10 {
        let (vehicle, waypoints, wind) = mission(&mut rng, 2 + m % 3, |_| true);
        let w = wind.velocity();
        let body = json!({"waypoints": waypoints, "vehicle": vehicle_json(&vehicle), "wind": vec_json(&w)});
        let reply = post("/v1/route", &body).await;
        assert_eq!(reply.status, 200, "mission {m}: {}", reply.text);
        let route = reply.json();
        let mut total = 0.0;
        for (i, leg) in route["legs"].as_array().unwrap().iter().enumerate() {
            let what = format!("mission {m} leg {i}");
            let plan = post(
                "/v1/plan",
                &json!({"start": waypoints[i], "goal": waypoints[i + 1], "vehicle": vehicle_json(&vehicle), "wind": vec_json(&w)}),
            )
            .await
            .json();
            assert_eq!(leg["optimal"], plan["optimal"], "{what}: the plan's fastest type");
            let fastest =
                plan["candidates"].as_array().unwrap().iter().find(|c| c["id"] == plan["optimal"]).unwrap();
            let (ours, theirs) = (leg["length"].as_f64().unwrap(), fastest["length"].as_f64().unwrap());
            assert!((ours - theirs).abs() <= 1e-9 * theirs, "{what}: {ours} against the plan's {theirs}");
            let candidate = &leg["candidate"];
            assert_eq!(candidate["virtual_goal"], fastest["virtual_goal"], "{what}");
            let (from, to) = (v3(&waypoints[i]["position"]), v3(&waypoints[i + 1]["position"]));
            let (end, direction) = integrated_end(candidate, from, &wind);
            assert!(
                (end - to).norm() <= 1e-6 * ours,
                "{what}: ends {} m from its waypoint",
                (end - to).norm()
            );
            let goal = v3(&waypoints[i + 1]["direction"]).normalize();
            assert!((direction - goal).norm() <= 1e-6, "{what}: arrives {} off", (direction - goal).norm());
            total += candidate["duration"].as_f64().unwrap();
        }
        let duration = route["duration"].as_f64().unwrap();
        assert!(
            (duration - total).abs() <= 1e-9 * total,
            "mission {m}: {duration} against the legs' {total}"
        );
        let length = route["length"].as_f64().unwrap();
        assert!(
            (length - duration * vehicle.airspeed()).abs() <= 1e-9 * length,
            "mission {m}: length is V T"
        );
    }
}

#[tokio::test]
async fn free_directions_in_a_wind_are_never_slower_than_the_best_through_the_16_level_azimuths() {
    let mut rng = Rng(0x817e);
    let mut faster = 0;
    for m in 0..8 {
        let (vehicle, waypoints, wind) = mission(&mut rng, 3, |i| i != 1);
        let legs: Vec<_> =
            waypoints.iter().map(|w| (v3(&w["position"]), w.get("direction").map(v3))).collect();
        let baseline = best_through_level_azimuths(&vehicle, &legs, |p| {
            let in_wind = plan_in_wind(p, &wind, &Deadline::never()).unwrap();
            in_wind.plan.optimal_path().map_or(f64::INFINITY, |p| p.length / wind.airspeed())
        });
        let body = json!({"waypoints": waypoints, "vehicle": vehicle_json(&vehicle), "wind": vec_json(&wind.velocity())});
        let reply = post("/v1/route", &body).await;
        assert_eq!(reply.status, 200, "mission {m}: {}", reply.text);
        let duration = reply.json()["duration"].as_f64().unwrap();
        assert!(
            duration <= baseline * (1.0 + 1e-12),
            "mission {m}: the route takes {duration} s, the best through the level azimuths {baseline} s"
        );
        if duration < baseline * (1.0 - 1e-9) {
            faster += 1;
        }
    }
    assert!(faster >= 4, "the refinement beats the level azimuths in only {faster} of 8 wind missions");
}

#[tokio::test]
async fn wind_route_samples_are_over_the_ground_from_the_first_waypoint_to_the_last() {
    let mut rng = Rng(0x817f);
    let (vehicle, waypoints, wind) = mission(&mut rng, 4, |i| i != 2);
    let step = 5.0;
    let body = json!({"waypoints": waypoints, "vehicle": vehicle_json(&vehicle), "wind": vec_json(&wind.velocity()),
        "sample_step": step});
    let reply = post("/v1/route", &body).await;
    assert_eq!(reply.status, 200, "{}\n{body}", reply.text);
    let route = reply.json();
    let samples = route["samples"].as_array().unwrap();
    let legs = route["legs"].as_array().unwrap();
    let first = v3(&waypoints[0]["position"]);
    assert_eq!(v3(&samples[0]["position"]), first, "the first sample is the first waypoint");
    let last = v3(&samples.last().unwrap()["position"]);
    let goal = v3(&waypoints[3]["position"]);
    assert!(
        (last - goal).norm() <= 1e-6,
        "the last sample is {} m from the last waypoint",
        (last - goal).norm()
    );
    let mut offset = 0.0;
    let mut checked = 0;
    for (i, leg) in legs.iter().enumerate() {
        let candidate = &leg["candidate"];
        for sample in samples.iter().filter(|s| s["leg"] == i) {
            let s = sample["s"].as_f64().unwrap() - offset;
            // A leg's geometry is in the air mass's frame that coincides with the ground's as the
            // leg begins at its waypoint.
            let expected = over_ground(candidate, &wind, s);
            let position = v3(&sample["position"]);
            assert!(
                (position - expected).norm() <= 1e-6,
                "leg {i} at s {s}: {position:?}, expected {expected:?}"
            );
            let velocity = v3(&sample["ground_velocity"]);
            let flown = v3(&sample["direction"]) * wind.airspeed() + wind.velocity();
            assert!((velocity - flown).norm() <= 1e-9, "leg {i} at s {s}: ground velocity {velocity:?}");
            let t = sample["t"].as_f64().unwrap();
            assert!((t - sample["s"].as_f64().unwrap() / wind.airspeed()).abs() <= 1e-9 * t.max(1.0));
            checked += 1;
        }
        assert!((v3(&candidate["initial_turn"]["start"]) - v3(&waypoints[i]["position"])).norm() <= 1e-9);
        offset += leg["length"].as_f64().unwrap();
    }
    assert_eq!(checked, samples.len());
}

/// `direction_frame: ground` on a route: the given ground courses are flown over the ground, and
/// the response's directions are ground courses (the given ones as given).
#[tokio::test]
async fn a_routes_directions_can_be_ground_courses() {
    let mut rng = Rng(0x8180);
    let (vehicle, waypoints, wind) = mission(&mut rng, 3, |i| i != 1);
    let body = json!({"waypoints": waypoints, "vehicle": vehicle_json(&vehicle), "wind": vec_json(&wind.velocity()),
        "direction_frame": "ground"});
    let reply = post("/v1/route", &body).await;
    assert_eq!(reply.status, 200, "{}", reply.text);
    let route = reply.json();
    let directions = route["directions"].as_array().unwrap();
    for i in [0, 2] {
        let given = v3(&waypoints[i]["direction"]).normalize();
        assert!(
            (v3(&directions[i]) - given).norm() <= 1e-12,
            "waypoint {i}: {} against {given:?}",
            directions[i]
        );
    }
    // The last leg's final air direction flies the last ground course.
    let last = &route["legs"][1]["candidate"];
    let (_, air) = air_pose(last, last["length"].as_f64().unwrap());
    let ground = (air * wind.airspeed() + wind.velocity()).normalize();
    assert!((ground - v3(&directions[2])).norm() <= 1e-9, "arrives on course {ground:?}");
    // The chosen middle direction, a ground course too: the first leg's end flies it.
    let first = &route["legs"][0]["candidate"];
    let (_, air) = air_pose(first, first["length"].as_f64().unwrap());
    let ground = (air * wind.airspeed() + wind.velocity()).normalize();
    assert!((ground - v3(&directions[1])).norm() <= 1e-9, "the chosen course {} is flown", directions[1]);
}

/// Short legs (4.05 to 6 `r_v`) in a tailwind of 0.4 to 0.7 V: the virtual goal `goal - w T` of
/// each leg passes within `4 r_v` of its start before any type arrives. The route flies (each leg
/// integrated through the wind ends at its waypoint in its direction), and every cell of the
/// table over the same poses is a number, the fastest of its plan.
#[tokio::test]
async fn short_legs_in_a_strong_tailwind_fly_as_routes_and_table_cells() {
    let mut rng = Rng(0x7a11);
    let vehicle = Vehicle::from_performance(15.0, 1.2002, 9.81).unwrap();
    let r_v = vehicle.vertical_radius();
    for m in 0..6 {
        let course = rng.range(0.0, std::f64::consts::TAU);
        let along = Vector3::new(course.cos(), course.sin(), 0.0);
        let mut at = Vector3::new(0.0, 0.0, 100.0);
        let mut waypoints = Vec::new();
        for _ in 0..3 {
            let h = rng.range(0.0, std::f64::consts::TAU);
            waypoints.push(json!({"position": vec_json(&at), "direction": [h.cos(), h.sin(), 0.0]}));
            let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), rng.range(-0.3, 0.3));
            at += turn * along * rng.range(4.05, 6.0) * r_v;
        }
        let wind = Wind::new(along * vehicle.airspeed() * rng.range(0.4, 0.7), vehicle.airspeed()).unwrap();
        let w = vec_json(&wind.velocity());
        let route =
            post("/v1/route", &json!({"waypoints": waypoints, "vehicle": vehicle_json(&vehicle), "wind": w}))
                .await;
        assert_eq!(route.status, 200, "mission {m}: {}", route.text);
        for (i, leg) in route.json()["legs"].as_array().unwrap().iter().enumerate() {
            let (from, to) = (v3(&waypoints[i]["position"]), v3(&waypoints[i + 1]["position"]));
            let (end, direction) = integrated_end(&leg["candidate"], from, &wind);
            let length = leg["length"].as_f64().unwrap();
            assert!(
                (end - to).norm() <= 1e-6 * length,
                "mission {m} leg {i}: ends {} m off",
                (end - to).norm()
            );
            let goal = v3(&waypoints[i + 1]["direction"]);
            assert!(
                (direction - goal).norm() <= 1e-6,
                "mission {m} leg {i}: arrives {} off",
                (direction - goal).norm()
            );
        }
        let table =
            post("/v1/table", &json!({"poses": waypoints, "vehicle": vehicle_json(&vehicle), "wind": w}))
                .await;
        assert_eq!(table.status, 200, "mission {m}: {}", table.text);
        let table = table.json();
        for i in 0..3 {
            for j in (0..3).filter(|j| *j != i) {
                let plan = post(
                    "/v1/plan",
                    &json!({"start": waypoints[i], "goal": waypoints[j], "vehicle": vehicle_json(&vehicle), "wind": w}),
                )
                .await;
                if plan.status == 422 {
                    // Poses within 4 r_v of each other (two legs apart, they can be): no problem.
                    assert!(table["lengths"][i][j].is_null(), "mission {m} cell {i} {j}");
                    continue;
                }
                let plan = plan.json();
                let fastest =
                    plan["candidates"].as_array().unwrap().iter().find(|c| c["id"] == plan["optimal"]);
                let fastest =
                    fastest.unwrap_or_else(|| panic!("mission {m} cell {i} {j}: no optimal: {plan}"));
                assert_eq!(table["lengths"][i][j], fastest["length"], "mission {m} cell {i} {j}");
                assert_eq!(table["durations"][i][j], fastest["duration"], "mission {m} cell {i} {j}");
            }
        }
    }
}

#[tokio::test]
async fn a_wind_table_is_the_fastest_wind_plan_of_each_cell_with_its_duration() {
    let mut rng = Rng(0x8181);
    let (vehicle, waypoints, wind) = mission(&mut rng, 4, |_| true);
    let w = vec_json(&wind.velocity());
    let body = json!({"poses": waypoints, "vehicle": vehicle_json(&vehicle), "wind": w});
    let table = post("/v1/table", &body).await.json();
    for i in 0..4 {
        for j in 0..4 {
            let (length, duration) = (&table["lengths"][i][j], &table["durations"][i][j]);
            if i == j {
                assert!(length.is_null() && duration.is_null());
                continue;
            }
            let plan = post(
                "/v1/plan",
                &json!({"start": waypoints[i], "goal": waypoints[j], "vehicle": vehicle_json(&vehicle), "wind": w}),
            )
            .await;
            if plan.status == 422 {
                assert!(length.is_null(), "cell {i} {j}: no valid problem, yet {length}");
                continue;
            }
            let plan = plan.json();
            assert_eq!(table["optimal"][i][j], plan["optimal"], "cell {i} {j}");
            let fastest = plan["candidates"].as_array().unwrap().iter().find(|c| c["id"] == plan["optimal"]);
            let fastest = fastest.unwrap_or_else(|| panic!("cell {i} {j}: {plan}"));
            assert_eq!(*length, fastest["length"], "cell {i} {j}");
            assert_eq!(*duration, fastest["duration"], "cell {i} {j}");
        }
    }
    // Ground courses: the same table as with the air directions that fly them.
    let mut ground = body.clone();
    ground["direction_frame"] = json!("ground");
    let mut converted = body.clone();
    for (k, pose) in converted["poses"].as_array_mut().unwrap().iter_mut().enumerate() {
        let course = Unit::new_normalize(v3(&waypoints[k]["direction"]));
        pose["direction"] = vec_json(&wind.air_direction(&course));
    }
    // The conversion is done here and in the service with different rounding: the cells agree to
    // 1e-9 relative, not to the bit.
    let (ground, converted) =
        (post("/v1/table", &ground).await.json(), post("/v1/table", &converted).await.json());
    for key in ["lengths", "durations"] {
        for i in 0..4 {
            for j in 0..4 {
                let (a, b) = (&ground[key][i][j], &converted[key][i][j]);
                match (a.as_f64(), b.as_f64()) {
                    (Some(a), Some(b)) => {
                        assert!((a - b).abs() <= 1e-9 * a.abs(), "{key} {i} {j}: {a} vs {b}")
                    }
                    _ => assert_eq!(a, b, "{key} {i} {j}"),
                }
            }
        }
    }
    assert_eq!(ground["optimal"], converted["optimal"]);
}

/// The QGroundControl file of a wind route: its waypoints lie on the ground track, which this test
/// computes from the legs' geometry, and that track strays no more than the chord tolerance from
/// the straight lines between them.
#[tokio::test]
async fn a_wind_routes_mission_file_is_on_the_ground_track_within_the_chord_tolerance() {
    let mut rng = Rng(0x8182);
    let origin = Origin::new(47.397742, 8.545594, 488.0).unwrap();
    for (m, tolerance) in [2.0, 5.0, 15.0].into_iter().enumerate() {
        let (vehicle, waypoints, wind) = mission(&mut rng, 3, |i| i != 1);
        let body = json!({"waypoints": waypoints, "vehicle": vehicle_json(&vehicle),
            "wind": vec_json(&wind.velocity()), "chord_tolerance": tolerance,
            "origin": {"latitude": 47.397742, "longitude": 8.545594, "altitude": 488.0}});
        let route = post("/v1/route", &body).await.json();
        let file = post("/v1/route?format=qgc", &body).await;
        assert_eq!(file.status, 200, "{}", file.text);
        let items = file.json()["mission"]["items"].as_array().unwrap().clone();
        let points: Vec<Vector3<f64>> = items
            .iter()
            .map(|item| {
                let p = &item["params"];
                let g = Geodetic {
                    latitude: p[4].as_f64().unwrap(),
                    longitude: p[5].as_f64().unwrap(),
                    altitude: p[6].as_f64().unwrap() + origin.altitude(),
                };
                to_local(&origin, &g)
            })
            .collect();
        // The ground track, densely: every leg from its waypoint, 0.1 m of air path apart.
        let mut track = Vec::new();
        for leg in route["legs"].as_array().unwrap() {
            let candidate = &leg["candidate"];
            let length = candidate["length"].as_f64().unwrap();
            let n = (length / 0.1).ceil() as usize;
            track.extend((0..=n).map(|k| over_ground(candidate, &wind, length * k as f64 / n as f64)));
        }
        let on_track = |p: &Vector3<f64>| track.iter().map(|q| (q - p).norm()).fold(f64::INFINITY, f64::min);
        for (k, p) in points.iter().enumerate() {
            // Within the track's spacing, and the file's rounding (1e-7 degrees is about 1 cm).
            assert!(
                on_track(p) <= 0.06,
                "tolerance {tolerance} m: waypoint {k} is {} m off the track",
                on_track(p)
            );
        }
        let mut worst: f64 = 0.0;
        for pair in points.windows(2) {
            let chord = pair[1] - pair[0];
            let index = |p: &Vector3<f64>| {
                (0..track.len())
                    .min_by(|&a, &b| (track[a] - p).norm().total_cmp(&(track[b] - p).norm()))
                    .unwrap()
            };
            let (a, b) = (index(&pair[0]), index(&pair[1]));
            for q in &track[a..=b] {
                let along = ((q - pair[0]).dot(&chord) / chord.norm_squared()).clamp(0.0, 1.0);
                worst = worst.max((q - (pair[0] + chord * along)).norm());
            }
        }
        assert!(
            worst <= tolerance + 0.02,
            "mission {m}: the ground track strays {worst} m from a chord ({tolerance} m)"
        );
        eprintln!(
            "wind mission file at {tolerance} m: {} waypoints, the ground track strays at most {worst:.3} m",
            points.len()
        );
    }
}
