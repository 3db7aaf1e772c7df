use csc3d::model::{Pose, Problem, STANDARD_GRAVITY, Vehicle};
use nalgebra::Vector3;
use serde_json::Value;
fn v(x: &Value) -> Vector3<f64> {
    Vector3::new(x[0].as_f64().unwrap(), x[1].as_f64().unwrap(), x[2].as_f64().unwrap())
}
fn main() {
    let doc: Value = serde_json::from_str(include_str!("../tests/fixtures/reference_cases.json")).unwrap();
    let mut rows = vec![];
    for c in doc["cases"].as_array().unwrap() {
        let pose = |p: &Value| Pose::new(v(&p["position"]), v(&p["direction"])).unwrap();
        let ve = &c["vehicle"];
        let vehicle = Vehicle::from_performance(
            ve["airspeed"].as_f64().unwrap(),
            ve["max_load_factor"].as_f64().unwrap(),
            ve["gravity"].as_f64().unwrap_or(STANDARD_GRAVITY),
        )
        .unwrap();
        let p = Problem::new(pose(&c["start"]), pose(&c["goal"]), vehicle).unwrap();
        let t = (0..20)
            .map(|_| {
                let t = std::time::Instant::now();
                std::hint::black_box(csc3d::solver::plan(&p));
                t.elapsed().as_secs_f64() * 1e6
            })
            .fold(f64::MAX, f64::min);
        let d = p.distance() / vehicle.vertical_radius();
        let line = (p.goal().position - p.start().position).normalize();
        let off = p.start().direction.cross(&line).norm().max(p.goal().direction.cross(&line).norm());
        rows.push((
            t,
            c["name"].as_str().unwrap_or("").to_string(),
            d,
            off,
            p.start().direction.dot(&line),
            p.goal().direction.dot(&line),
        ));
    }
    let total: f64 = rows.iter().map(|r| r.0).sum();
    rows.sort_by(|a, b| b.0.total_cmp(&a.0));
    println!("mean {:.2} us over {}", total / rows.len() as f64, rows.len());
    for r in rows.iter().take(25) {
        println!(
            "{:8.1} us  {:30} d/rv {:7.2} off {:.4} v1.l {:+.3} v2.l {:+.3}",
            r.0, r.1, r.2, r.3, r.4, r.5
        );
    }
    let mut acc = 0.0;
    for (i, r) in rows.iter().enumerate() {
        acc += r.0;
        if i == 9 || i == 39 || i == 99 {
            println!("top {}: {:.0}% of total", i + 1, 100.0 * acc / total);
        }
    }
}
