//! The reference fixture, `tests/fixtures/reference_cases.json`: its cases as problems with their
//! oracle lengths. Shared by the integration tests (through `common`), the solver bench and the
//! examples (which include this file with `#[path]`), so that all read the fixture the same way.

use csc3d::model::{Pose, Problem, STANDARD_GRAVITY, Vehicle};
use nalgebra::Vector3;
use serde_json::Value;

/// One oracle case of `tests/fixtures/reference_cases.json`.
pub struct ReferenceCase {
    pub name: String,
    pub problem: Problem,
    /// Shortest valid length per type (CSC1..CSC4); `None` = no solution.
    pub lengths: [Option<f64>; 4],
}

/// A JSON array of three numbers as a vector.
pub fn vec3(v: &Value) -> Vector3<f64> {
    let a = v.as_array().expect("vector");
    Vector3::new(a[0].as_f64().unwrap(), a[1].as_f64().unwrap(), a[2].as_f64().unwrap())
}

/// Every case of the fixture, in its order.
pub fn reference_cases() -> Vec<ReferenceCase> {
    let text = include_str!("../fixtures/reference_cases.json");
    let doc: Value = serde_json::from_str(text).expect("fixture is JSON");
    doc["cases"]
        .as_array()
        .expect("cases")
        .iter()
        .map(|c| {
            let pose = |p: &Value| Pose::new(vec3(&p["position"]), vec3(&p["direction"])).unwrap();
            let veh = &c["vehicle"];
            let vehicle = Vehicle::from_performance(
                veh["airspeed"].as_f64().unwrap(),
                veh["max_load_factor"].as_f64().unwrap(),
                veh["gravity"].as_f64().unwrap_or(STANDARD_GRAVITY),
            )
            .unwrap();
            let lengths = std::array::from_fn(|i| c["lengths"][i].as_f64());
            ReferenceCase {
                name: c["name"].as_str().unwrap().to_owned(),
                problem: Problem::new(pose(&c["start"]), pose(&c["goal"]), vehicle).unwrap(),
                lengths,
            }
        })
        .collect()
}
