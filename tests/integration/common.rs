//! Shared helpers: the reference fixture (from `reference`) and problem construction.

use csc3d::model::{Pose, Problem, STANDARD_GRAVITY, Vehicle};
use nalgebra::Vector3;
use serde_json::Value;

pub use crate::reference::reference_cases;
use crate::reference::vec3;
pub use crate::rng::Rng;

/// A response, read whole.
pub struct Reply {
    pub status: u16,
    pub headers: axum::http::HeaderMap,
    pub text: String,
}

impl Reply {
    pub fn json(&self) -> Value {
        serde_json::from_str(&self.text).unwrap_or_else(|e| panic!("body is not JSON ({e}): {}", self.text))
    }

    pub fn content_type(&self) -> &str {
        self.headers.get("content-type").and_then(|v| v.to_str().ok()).unwrap_or("")
    }

    /// Asserts an RFC 9457 problem with this status and returns its body.
    pub fn problem(&self, status: u16) -> Value {
        assert_eq!(self.status, status, "status; body: {}", self.text);
        assert_eq!(self.content_type(), "application/problem+json", "content type; body: {}", self.text);
        let body = self.json();
        assert_eq!(body["status"], status, "problem status field: {body}");
        assert!(body["type"].as_str().is_some_and(|t| t.starts_with("/problems/")), "problem type: {body}");
        assert!(body["title"].as_str().is_some_and(|t| !t.is_empty()), "problem title: {body}");
        assert!(body["detail"].as_str().is_some_and(|t| !t.is_empty()), "problem detail: {body}");
        body
    }
}

/// Sends one request through the whole service, in process.
pub async fn send(
    app: axum::Router,
    method: &str,
    uri: &str,
    content_type: Option<&str>,
    body: impl Into<axum::body::Body>,
) -> Reply {
    use http_body_util::BodyExt;
    use tower::ServiceExt;
    let mut req = axum::http::Request::builder().method(method).uri(uri);
    if let Some(ct) = content_type {
        req = req.header("content-type", ct);
    }
    let response = app.oneshot(req.body(body.into()).unwrap()).await.unwrap();
    let status = response.status().as_u16();
    let headers = response.headers().clone();
    let bytes = response.into_body().collect().await.unwrap().to_bytes();
    Reply { status, headers, text: String::from_utf8_lossy(&bytes).into_owned() }
}

/// The service with its default configuration.
pub fn app() -> axum::Router {
    csc3d::api::app(&csc3d::api::AppConfig::default())
}

/// POSTs `body` as JSON to /v1/plan.
pub async fn plan(body: &Value) -> Reply {
    send(app(), "POST", "/v1/plan", Some("application/json"), body.to_string()).await
}

/// The paper's example (MODEL.md, Figure 4) as a request body.
pub fn figure4() -> Value {
    serde_json::json!({
        "start": {"position": [0, 0, 0], "direction": [0, 1, 0]},
        "goal": {"position": [300, 400, 500], "direction": [0.8270, -0.3678, 0.4252]},
        "vehicle": {"airspeed": 15.0, "max_load_factor": 1.2002, "gravity": 9.81}
    })
}

/// Three floats of a JSON vector.
pub fn v3(v: &Value) -> Vector3<f64> {
    vec3(v)
}

// What only the tests draw, beside the shared generator's own draws (`rng.rs`).
impl Rng {
    /// A vehicle like the fixture's: airspeed 10-40 m/s, load factor 1.1-3.0, standard gravity.
    pub fn vehicle(&mut self) -> Vehicle {
        Vehicle::from_performance(self.range(10.0, 40.0), self.range(1.1, 3.0), STANDARD_GRAVITY).unwrap()
    }

    /// A random walk of `n` waypoints from `at`: each `lo` to `hi` times `r_v` from the one before,
    /// in a random direction whose vertical part is scaled by `climb` first; `each(rng, i, p)`
    /// makes waypoint `i` at `p` (drawing what else it needs from the generator).
    pub fn walk<T>(
        &mut self,
        vehicle: &Vehicle,
        mut at: Vector3<f64>,
        n: usize,
        (lo, hi): (f64, f64),
        climb: f64,
        mut each: impl FnMut(&mut Rng, usize, Vector3<f64>) -> T,
    ) -> Vec<T> {
        (0..n)
            .map(|i| {
                if i > 0 {
                    let mut step = self.unit();
                    step.z *= climb;
                    at += step.normalize() * self.range(lo, hi) * vehicle.vertical_radius();
                }
                each(self, i, at)
            })
            .collect()
    }

    /// A random feasible problem with the goal 4.05-12 r_v away.
    pub fn problem(&mut self) -> Problem {
        let vehicle = self.vehicle();
        let x0 = Vector3::new(self.range(-1e3, 1e3), self.range(-1e3, 1e3), self.range(-1e3, 1e3));
        let d = self.unit() * self.range(4.05, 12.0) * vehicle.vertical_radius();
        let (v1, v2) = (self.unit(), self.unit());
        problem(x0, v1, x0 + d, v2, vehicle)
    }
}

/// A problem from raw parts (panics if infeasible: tests build feasible ones).
pub fn problem(
    x0: Vector3<f64>,
    v1: Vector3<f64>,
    xf: Vector3<f64>,
    v2: Vector3<f64>,
    vehicle: Vehicle,
) -> Problem {
    Problem::new(Pose::new(x0, v1).unwrap(), Pose::new(xf, v2).unwrap(), vehicle).unwrap()
}

/// A problem from raw parts whose goal may be within `4 r_v` of the start, as a virtual goal of
/// the wind search may ([`Problem::virtual_goal`]; panics on the start itself).
pub fn virtual_problem(
    x0: Vector3<f64>,
    v1: Vector3<f64>,
    xf: Vector3<f64>,
    v2: Vector3<f64>,
    vehicle: Vehicle,
) -> Problem {
    Problem::virtual_goal(Pose::new(x0, v1).unwrap(), Pose::new(xf, v2).unwrap(), vehicle).unwrap()
}

/// The paper's vehicle.
pub fn paper_vehicle() -> Vehicle {
    Vehicle::from_performance(15.0, 1.2002, 9.81).unwrap()
}

/// The radius law `r(psi)` written as MODEL.md prints it, for a vehicle `(va, eta, g)`: independent
/// of the service's cancellation-free form.
pub fn textbook_law(va: f64, eta: f64, g: f64) -> impl Fn(f64) -> f64 {
    move |sin_psi: f64| va * va / (g * (-sin_psi + (eta * eta + sin_psi * sin_psi - 1.0).sqrt()))
}

/// The paper's vehicle's radius law, for [`check_arc`].
pub fn paper_law(sin_psi: f64) -> f64 {
    textbook_law(15.0, 1.2002, 9.81)(sin_psi)
}

/// Independent check of one arc object of a response against API.md's definition: unit axis,
/// angle and inclination in range, length = radius x angle, rotating `start` about `axis` through
/// `center` by `angle` gives `end` (Rodrigues, written out here), the flight directions at both
/// ends, and the radius equal to `law(sin(inclination))`.
pub fn check_arc(
    arc: &Value,
    start_dir: &Vector3<f64>,
    end_dir: &Vector3<f64>,
    law: &dyn Fn(f64) -> f64,
    what: &str,
) {
    let center = vec3(&arc["center"]);
    let axis = vec3(&arc["axis"]);
    let (start, end) = (vec3(&arc["start"]), vec3(&arc["end"]));
    let radius = arc["radius"].as_f64().unwrap();
    let angle = arc["angle"].as_f64().unwrap();
    let inclination = arc["inclination"].as_f64().unwrap();
    assert!((axis.norm() - 1.0).abs() < 1e-12, "{what}: axis norm {}", axis.norm());
    assert!((0.0..=std::f64::consts::TAU).contains(&angle), "{what}: angle {angle}");
    assert!((0.0..=std::f64::consts::FRAC_PI_2).contains(&inclination), "{what}: inclination {inclination}");
    let length = arc["length"].as_f64().unwrap();
    assert!((length - radius * angle).abs() <= 1e-9 * length.max(1.0), "{what}: length {length}");
    let w = start - center;
    let rotated =
        center + w * angle.cos() + axis.cross(&w) * angle.sin() + axis * axis.dot(&w) * (1.0 - angle.cos());
    assert!((rotated - end).norm() < 1e-6, "{what}: rotated start {rotated:?} != end {end:?}");
    let dir_at = |p: &Vector3<f64>| axis.cross(&(p - center)) / radius;
    assert!((dir_at(&start) - start_dir).norm() < 1e-6, "{what}: direction at start");
    assert!((dir_at(&end) - end_dir).norm() < 1e-6, "{what}: direction at end");
    let expected = law(inclination.sin());
    assert!((radius - expected).abs() <= 1e-9 * expected, "{what}: radius {radius}, law {expected}");
}

/// Independent check of a found candidate of a response from `(x0, v1)` to `(xf, v2)`: both arcs
/// ([`check_arc`]), the ends at the poses, the straight joining the tangent points along its
/// direction, and the lengths adding up.
pub fn check_candidate(
    c: &Value,
    (x0, v1): (Vector3<f64>, Vector3<f64>),
    (xf, v2): (Vector3<f64>, Vector3<f64>),
    law: &dyn Fn(f64) -> f64,
    what: &str,
) {
    let straight = &c["straight"];
    let x = vec3(&straight["direction"]);
    assert!((x.norm() - 1.0).abs() < 1e-12, "{what}: straight direction");
    check_arc(&c["initial_turn"], &v1, &x, law, &format!("{what} initial"));
    check_arc(&c["final_turn"], &x, &v2, law, &format!("{what} final"));
    assert!((vec3(&c["initial_turn"]["start"]) - x0).norm() < 1e-9, "{what}: starts at the start");
    assert!((vec3(&c["final_turn"]["end"]) - xf).norm() < 1e-9, "{what}: ends at the goal");
    let (p1, p2) = (vec3(&straight["start"]), vec3(&straight["end"]));
    assert!((p1 - vec3(&c["initial_turn"]["end"])).norm() < 1e-9, "{what}: P1");
    assert!((p2 - vec3(&c["final_turn"]["start"])).norm() < 1e-9, "{what}: P2");
    let l = straight["length"].as_f64().unwrap();
    assert!((p1 + x * l - p2).norm() < 1e-6, "{what}: the straight runs from P1 along its direction to P2");
    let sum = c["initial_turn"]["length"].as_f64().unwrap() + l + c["final_turn"]["length"].as_f64().unwrap();
    let length = c["length"].as_f64().unwrap();
    assert!((sum - length).abs() <= 1e-9 * length, "{what}: pieces {sum} against length {length}");
}

/// The least total cost through waypoints (positions, with a direction where given) when each free
/// one flies one of the 16 level azimuths, by a dynamic programme over `cost` of each leg's problem
/// (infinite where a leg has no path): the baseline the route's search must never do worse than.
pub fn best_through_level_azimuths(
    vehicle: &Vehicle,
    waypoints: &[(Vector3<f64>, Option<Vector3<f64>>)],
    cost: impl Fn(&Problem) -> f64,
) -> f64 {
    let level = |k: usize| {
        let a = std::f64::consts::TAU * k as f64 / 16.0;
        Vector3::new(a.cos(), a.sin(), 0.0)
    };
    let options = |d: &Option<Vector3<f64>>| -> Vec<Vector3<f64>> {
        d.map_or_else(|| (0..16).map(level).collect(), |d| vec![d])
    };
    let mut best = vec![0.0; options(&waypoints[0].1).len()];
    for pair in waypoints.windows(2) {
        let ((a, from), (b, to)) = (&pair[0], &pair[1]);
        best = options(to)
            .iter()
            .map(|db| {
                options(from)
                    .iter()
                    .zip(&best)
                    .map(|(da, so_far)| {
                        let p =
                            Problem::new(Pose::new(*a, *da).unwrap(), Pose::new(*b, *db).unwrap(), *vehicle)
                                .unwrap();
                        so_far + cost(&p)
                    })
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
    }
    best.into_iter().fold(f64::INFINITY, f64::min)
}
