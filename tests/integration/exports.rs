//! WGS-84 coordinates against an independent implementation, mission waypoints against their
//! chord tolerance, and the formats' HTTP contract. (Third-party parsers read every format back in
//! CI: scripts/check_exports.py.)

use csc3d::api::AppConfig;
use csc3d::export::geodetic::{Geodetic, to_geodetic, to_local};
use csc3d::model::Origin;
use csc3d::path::{mission_poses, pose_at};
use csc3d::solver::plan;
use nalgebra::Vector3;
use serde_json::{Value, json};

use crate::common::{Rng, figure4, reference_cases, send};

/// WGS-84, written out here.
const A: f64 = 6_378_137.0;
const F: f64 = 1.0 / 298.257_223_563;

fn e2() -> f64 {
    F * (2.0 - F)
}

/// Geodetic (degrees, metres) to Earth-centred Earth-fixed, in closed form.
fn ecef(lat: f64, lon: f64, h: f64) -> Vector3<f64> {
    let (lat, lon) = (lat.to_radians(), lon.to_radians());
    let n = A / (1.0 - e2() * lat.sin().powi(2)).sqrt();
    Vector3::new(
        (n + h) * lat.cos() * lon.cos(),
        (n + h) * lat.cos() * lon.sin(),
        (n * (1.0 - e2()) + h) * lat.sin(),
    )
}

/// East-north-up about an origin to ECEF: a rotation and a translation.
fn enu_to_ecef(origin: (f64, f64, f64), enu: &Vector3<f64>) -> Vector3<f64> {
    let (lat, lon) = (origin.0.to_radians(), origin.1.to_radians());
    let (e, n, u) = (enu.x, enu.y, enu.z);
    ecef(origin.0, origin.1, origin.2)
        + Vector3::new(
            -lon.sin() * e - lat.sin() * lon.cos() * n + lat.cos() * lon.cos() * u,
            lon.cos() * e - lat.sin() * lon.sin() * n + lat.cos() * lon.sin() * u,
            lat.cos() * n + lat.sin() * u,
        )
}

/// ECEF to geodetic by Heikkinen's closed form (no iteration): a second implementation, unrelated
/// to the one the service uses.
fn heikkinen(p: &Vector3<f64>) -> (f64, f64, f64) {
    let b = A * (1.0 - F);
    let (e2, ep2) = (e2(), e2() / (1.0 - e2()));
    let r = p.x.hypot(p.y);
    let f = 54.0 * b * b * p.z * p.z;
    let g = r * r + (1.0 - e2) * p.z * p.z - e2 * (A * A - b * b);
    let c = e2 * e2 * f * r * r / (g * g * g);
    let s = (1.0 + c + (c * c + 2.0 * c).sqrt()).cbrt();
    let k = s + 1.0 + 1.0 / s;
    let pp = f / (3.0 * k * k * g * g);
    let q = (1.0 + 2.0 * e2 * e2 * pp).sqrt();
    let r0 = -(pp * e2 * r) / (1.0 + q)
        + (A * A / 2.0 * (1.0 + 1.0 / q) - pp * (1.0 - e2) * p.z * p.z / (q * (1.0 + q)) - pp * r * r / 2.0)
            .sqrt();
    let u = ((r - e2 * r0).powi(2) + p.z * p.z).sqrt();
    let v = ((r - e2 * r0).powi(2) + (1.0 - e2) * p.z * p.z).sqrt();
    let z0 = b * b * p.z / (A * v);
    let h = u * (1.0 - b * b / (A * v));
    ((p.z + ep2 * z0).atan2(r).to_degrees(), p.y.atan2(p.x).to_degrees(), h)
}

#[test]
fn geodetic_coordinates_agree_with_an_independent_implementation_to_a_millimetre() {
    let mut rng = Rng(801);
    let (mut worst_m, mut worst_deg, mut worst_h) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..1000 {
        let (lat0, lon0, h0) = (rng.range(-85.0, 85.0), rng.range(-180.0, 180.0), rng.range(-100.0, 3000.0));
        let origin = Origin::new(lat0, lon0, h0).unwrap();
        // Within 100 km of the origin, up to 10 km above or below its tangent plane.
        let enu = Vector3::new(rng.range(-7e4, 7e4), rng.range(-7e4, 7e4), rng.range(-1e4, 1e4));
        let ours = to_geodetic(&origin, &enu);
        let (lat, lon, h) = heikkinen(&enu_to_ecef((lat0, lon0, h0), &enu));
        let dlon = (ours.longitude - lon + 540.0).rem_euclid(360.0) - 180.0;
        worst_deg = worst_deg.max((ours.latitude - lat).abs()).max(dlon.abs());
        worst_h = worst_h.max((ours.altitude - h).abs());
        // And back through the exact forward conversion: the metres that the degrees stand for.
        let back = ecef(ours.latitude, ours.longitude, ours.altitude);
        worst_m = worst_m.max((back - enu_to_ecef((lat0, lon0, h0), &enu)).norm());
        // The service's own inverse takes it home too.
        let local = to_local(&origin, &ours);
        worst_m = worst_m.max((local - enu).norm());
    }
    eprintln!(
        "geodetic over 1000 random points within 100 km of random origins: largest position error {worst_m:e} m, \
         latitude/longitude {worst_deg:e} deg, height {worst_h:e} m against Heikkinen's closed form"
    );
    assert!(worst_m < 1e-3, "position error {worst_m} m");
    assert!(worst_deg < 1e-3 / 111_000.0, "angle error {worst_deg} deg (a millimetre is about 9e-9 deg)");
    assert!(worst_h < 1e-3, "height error {worst_h} m");
}

#[test]
fn up_is_the_normal_of_the_tangent_plane_not_altitude() {
    // 10 km east along the tangent plane, the ellipsoid has dropped away by about d^2 / (2 R).
    let origin = Origin::new(47.397742, 8.545594, 488.0).unwrap();
    let g: Geodetic = to_geodetic(&origin, &Vector3::new(10_000.0, 0.0, 0.0));
    let rise = g.altitude - 488.0;
    assert!((7.5..8.2).contains(&rise), "10 km out on the plane z = 0 is {rise} m above the ellipsoid");
}

#[test]
fn mission_waypoints_keep_every_chord_within_the_tolerance_and_start_and_end_at_the_poses() {
    let mut worst: f64 = 0.0;
    for case in reference_cases().into_iter().take(120) {
        for path in plan(&case.problem).candidates.iter().filter_map(|c| c.path()) {
            for tolerance in [0.5, 5.0, 25.0] {
                let poses = mission_poses(path, &case.problem, tolerance);
                let what = format!("{} {} at {tolerance} m", case.name, path.kind);
                assert_eq!(poses[0].position, case.problem.start().position, "{what}: first at the start");
                assert_eq!(
                    poses.last().unwrap().position,
                    case.problem.goal().position,
                    "{what}: last at the goal"
                );
                for pair in poses.windows(2) {
                    let (a, b) = (&pair[0], &pair[1]);
                    assert!(b.s > a.s, "{what}: waypoints run forward");
                    // The path between two waypoints, against the straight line an autopilot flies.
                    let chord = b.position - a.position;
                    for k in 1..200 {
                        let p = pose_at(path, a.s + (b.s - a.s) * k as f64 / 200.0).position;
                        let along = (p - a.position).dot(&chord) / chord.norm_squared();
                        let off = (p - (a.position + chord * along.clamp(0.0, 1.0))).norm();
                        worst = worst.max(off / tolerance);
                        assert!(
                            off <= tolerance * (1.0 + 1e-9),
                            "{what}: the path strays {off} m from a chord"
                        );
                    }
                }
            }
        }
    }
    eprintln!("mission waypoints: the largest stray is {:.3} of the tolerance", worst);
}

fn origin() -> Value {
    json!({"latitude": 47.397742, "longitude": 8.545594, "altitude": 488.0})
}

async fn post(config: &AppConfig, path: &str, body: &Value) -> crate::common::Reply {
    send(csc3d::api::app(config), "POST", path, Some("application/json"), body.to_string()).await
}

#[tokio::test]
async fn each_format_has_its_content_type_and_the_geodetic_ones_need_an_origin() {
    let config = AppConfig::default();
    let mut with_origin = figure4();
    with_origin["origin"] = origin();
    for (format, content_type, geodetic) in [
        ("json", "application/json", false),
        ("geojson", "application/geo+json", true),
        ("kml", "application/vnd.google-earth.kml+xml", true),
        ("qgc", "application/json", true),
        ("wpl", "text/plain; charset=utf-8", true),
        ("csv", "text/csv; charset=utf-8", false),
    ] {
        for path in ["/v1/plan", "/v1/route"] {
            let body = |with: bool| {
                let plan = if with { with_origin.clone() } else { figure4() };
                if path == "/v1/plan" {
                    plan
                } else {
                    let mut route =
                        json!({"waypoints": [plan["start"], plan["goal"]], "vehicle": plan["vehicle"]});
                    if with {
                        route["origin"] = origin();
                    }
                    route
                }
            };
            let uri = format!("{path}?format={format}");
            let reply = post(&config, &uri, &body(true)).await;
            assert_eq!(reply.status, 200, "{uri}: {}", reply.text);
            assert_eq!(reply.content_type(), content_type, "{uri}");
            let without = post(&config, &uri, &body(false)).await;
            if geodetic {
                assert_eq!(
                    without.problem(422)["errors"][0]["pointer"],
                    "/origin",
                    "{uri} without an origin"
                );
            } else {
                assert_eq!(without.status, 200, "{uri} needs no origin: {}", without.text);
            }
        }
    }
    let reply = post(&config, "/v1/plan?format=gpx", &figure4()).await;
    assert_eq!(reply.problem(400)["type"], "/problems/unknown-format");
    // CSV without an origin has no geodetic columns; with one it has.
    let csv = post(&config, "/v1/plan?format=csv", &figure4()).await.text;
    assert!(csv.starts_with("candidate,s,t,x,y,z,dx,dy,dz,climb_angle\n"), "{csv}");
    let csv = post(&config, "/v1/plan?format=csv", &with_origin).await.text;
    assert!(
        csv.starts_with("candidate,s,t,x,y,z,dx,dy,dz,climb_angle,latitude,longitude,altitude\n"),
        "{csv}"
    );
}

#[tokio::test]
async fn a_mission_over_the_item_limit_is_a_422_naming_the_tolerance() {
    let config = AppConfig { max_mission_items: 6, ..AppConfig::default() };
    let mut body = figure4();
    body["origin"] = origin();
    body["chord_tolerance"] = json!(0.01);
    for format in ["qgc", "wpl"] {
        let reply = post(&config, &format!("/v1/plan?format={format}"), &body).await;
        let problem = reply.problem(422);
        assert_eq!(problem["errors"][0]["pointer"], "/chord_tolerance", "{problem}");
        assert!(problem["detail"].as_str().unwrap().contains("limit of 6"), "{problem}");
    }
    body["chord_tolerance"] = json!(1000.0);
    let reply = post(&config, "/v1/plan?format=qgc", &body).await;
    assert_eq!(reply.status, 200, "{}", reply.text);
    let qgc = reply.json();
    let items = qgc["mission"]["items"].as_array().unwrap();
    assert!(items.len() <= 6 && items.len() >= 3, "{} items", items.len());
    // The first item is the start (the origin itself), the last the goal, altitudes relative to home.
    assert_eq!(items[0]["params"][4], 47.397742);
    assert!(items[0]["params"][6].as_f64().unwrap().abs() < 1e-6);
    let last = items.last().unwrap();
    assert!((last["params"][6].as_f64().unwrap() - 500.0).abs() < 0.1, "the goal is 500 m up: {last}");
    assert_eq!(qgc["mission"]["plannedHomePosition"], json!([47.397742, 8.545594, 488.0]));
}

#[tokio::test]
async fn an_origin_off_the_earth_or_a_bad_tolerance_is_a_422_at_its_field() {
    let config = AppConfig::default();
    for (origin, tolerance, pointer) in [
        (json!({"latitude": 91.0, "longitude": 0.0, "altitude": 0.0}), json!(5.0), "/origin"),
        (json!({"latitude": 0.0, "longitude": -180.5, "altitude": 0.0}), json!(5.0), "/origin"),
        (json!({"latitude": 0.0, "longitude": 0.0, "altitude": 2e7}), json!(5.0), "/origin"),
        (origin(), json!(0.0), "/chord_tolerance"),
        (origin(), json!(-1.0), "/chord_tolerance"),
    ] {
        let mut body = figure4();
        body["origin"] = origin.clone();
        body["chord_tolerance"] = tolerance.clone();
        let problem = post(&config, "/v1/plan", &body).await.problem(422);
        assert_eq!(problem["errors"][0]["pointer"], pointer, "{origin} {tolerance}: {problem}");
    }
    // The corners of the accepted range are accepted.
    for (lat, lon) in [(90.0, 180.0), (-90.0, -180.0)] {
        assert!(Origin::new(lat, lon, 1e7).is_ok() && Origin::new(lat, lon, -1e7).is_ok());
    }
}

#[tokio::test]
async fn a_route_within_climb_limits_flies_every_leg_within_them_with_geodetic_samples() {
    let limits = 0.3;
    let body = json!({
        "waypoints": [
            {"position": [0, 0, 0], "direction": [1, 0, 0]},
            {"position": [700, 300, 80]},
            {"position": [1400, -100, 160]},
            {"position": [2100, 300, 200], "direction": [1, 0, 0]}
        ],
        "vehicle": {"airspeed": 15.0, "max_load_factor": 1.2002, "gravity": 9.81},
        "climb_angle_limits": {"min": -limits, "max": limits},
        "origin": origin(),
        "sample_step": 50.0
    });
    let reply = post(&AppConfig::default(), "/v1/route", &body).await;
    assert_eq!(reply.status, 200, "{}", reply.text);
    let route = reply.json();
    for leg in route["legs"].as_array().unwrap() {
        let c = &leg["candidate"];
        assert_eq!(c["within_limits"], true, "leg {}: {}", leg["from"], c["climb_angle"]);
        let (lo, hi) = (c["climb_angle"]["min"].as_f64().unwrap(), c["climb_angle"]["max"].as_f64().unwrap());
        assert!(lo >= -limits && hi <= limits, "leg {}: climb {lo}..{hi}", leg["from"]);
    }
    for s in route["samples"].as_array().unwrap() {
        let g = s["geodetic"].as_array().expect("a geodetic sample");
        assert!((47.3..47.5).contains(&g[0].as_f64().unwrap()), "{s}");
        assert!(s["t"].as_f64().unwrap() >= 0.0 && s["climb_angle"].as_f64().unwrap().abs() <= limits + 1e-9);
    }
}
