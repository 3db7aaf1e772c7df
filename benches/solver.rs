//! Solver benchmarks. Ids are read by tooling; keep them exact:
//! - `plan/figure4`: one full plan of the paper's example (four candidates, verified geometry);
//! - `plan/reference_mean`: each iteration plans the next case of the reference fixture, cycling;
//! - `dubins2d/shortest`: the `dubins_paths` crate's shortest 2D path for the horizontal projection
//!   of the paper's example with radius `r_h`, as a side-by-side baseline from the same run.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use csc3d::model::{Pose, Problem, STANDARD_GRAVITY, Vehicle};
use csc3d::solver::plan;
use dubins_paths::f64::{DubinsPath, PosRot};
use nalgebra::Vector3;
use serde_json::Value;

fn vec3(v: &Value) -> Vector3<f64> {
    Vector3::new(v[0].as_f64().unwrap(), v[1].as_f64().unwrap(), v[2].as_f64().unwrap())
}

fn reference_problems() -> Vec<Problem> {
    let doc: Value = serde_json::from_str(include_str!("../tests/fixtures/reference_cases.json")).unwrap();
    doc["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            let pose = |p: &Value| Pose::new(vec3(&p["position"]), vec3(&p["direction"])).unwrap();
            let v = &c["vehicle"];
            let vehicle = Vehicle::from_performance(
                v["airspeed"].as_f64().unwrap(),
                v["max_load_factor"].as_f64().unwrap(),
                v["gravity"].as_f64().unwrap_or(STANDARD_GRAVITY),
            )
            .unwrap();
            Problem::new(pose(&c["start"]), pose(&c["goal"]), vehicle).unwrap()
        })
        .collect()
}

fn benches(c: &mut Criterion) {
    let problems = reference_problems();
    let figure4 = problems[0];
    let mut group = c.benchmark_group("plan");
    group.bench_function("figure4", |b| b.iter(|| plan(black_box(&figure4))));
    let mut next = 0;
    group.bench_function("reference_mean", |b| {
        b.iter(|| {
            let p = &problems[next];
            next = (next + 1) % problems.len();
            plan(black_box(p))
        })
    });
    group.finish();

    let r_h = figure4.vehicle().horizontal_radius();
    let (s, g) = (figure4.start(), figure4.goal());
    let heading = |d: &Vector3<f64>| d.y.atan2(d.x);
    let q0 = PosRot::from_floats(s.position.x, s.position.y, heading(&s.direction));
    let q1 = PosRot::from_floats(g.position.x, g.position.y, heading(&g.direction));
    c.benchmark_group("dubins2d").bench_function("shortest", |b| {
        b.iter(|| DubinsPath::shortest_from(black_box(q0), black_box(q1), black_box(r_h)))
    });
}

criterion_group!(solver, benches);
criterion_main!(solver);
