use csc3d::model::{Pose, Problem, Vehicle};
use csc3d::solver::plan;
use nalgebra::Vector3;
use serde_json::Value;
fn vec3(v: &Value) -> Vector3<f64> {
    Vector3::new(v[0].as_f64().unwrap(), v[1].as_f64().unwrap(), v[2].as_f64().unwrap())
}
fn main() {
    let doc: Value = serde_json::from_str(include_str!("../tests/fixtures/reference_cases.json")).unwrap();
    let ps: Vec<Problem> = doc["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            let pose = |p: &Value| Pose::new(vec3(&p["position"]), vec3(&p["direction"])).unwrap();
            let v = &c["vehicle"];
            let vehicle = Vehicle::from_performance(
                v["airspeed"].as_f64().unwrap(),
                v["max_load_factor"].as_f64().unwrap(),
                v["gravity"].as_f64().unwrap_or(9.80665),
            )
            .unwrap();
            Problem::new(pose(&c["start"]), pose(&c["goal"]), vehicle).unwrap()
        })
        .collect();
    let mode = std::env::args().nth(1).unwrap_or_default();
    if mode == "time" {
        let mut rounds: Vec<f64> = (0..40)
            .map(|_| {
                let s = std::time::Instant::now();
                for p in &ps {
                    std::hint::black_box(plan(std::hint::black_box(p)));
                }
                s.elapsed().as_secs_f64() * 1e6 / ps.len() as f64
            })
            .collect();
        rounds.sort_by(|a, b| a.total_cmp(b));
        let f4 = ps.len();
        let _ = f4;
        println!("cycled reference: median {:.3} us/plan (p10 {:.3})", rounds[20], rounds[4]);
        return;
    }
    if mode == "count" {
        for _ in 0..20 {
            for p in &ps {
                std::hint::black_box(plan(std::hint::black_box(p)));
            }
        }
        let n: usize = ps
            .iter()
            .map(|p| plan(std::hint::black_box(p)).candidates.iter().filter(|c| c.path().is_some()).count())
            .sum();
        println!("{n}");
        return;
    }
    let mut t: Vec<(f64, usize)> = ps
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let best = (0..7)
                .map(|_| {
                    let s = std::time::Instant::now();
                    std::hint::black_box(plan(std::hint::black_box(p)));
                    s.elapsed().as_secs_f64() * 1e6
                })
                .fold(f64::INFINITY, f64::min);
            (best, i)
        })
        .collect();
    let mean = t.iter().map(|x| x.0).sum::<f64>() / t.len() as f64;
    t.sort_by(|a, b| a.0.total_cmp(&b.0));
    println!("mean {mean:.2} median {:.2} p90 {:.2}", t[t.len() / 2].0, t[t.len() * 9 / 10].0);
    for (us, i) in t.iter().rev().take(12) {
        let p = &ps[*i];
        let d = (p.goal().position - p.start().position).norm() / p.vehicle().vertical_radius();
        println!(
            "case {i}: {us:.1} us, |D| {d:.2} r_v, v1.v2 {:.4}",
            p.start().direction.dot(&p.goal().direction)
        );
    }
    let total: f64 = t.iter().map(|x| x.0).sum();
    let top: f64 = t.iter().rev().take(40).map(|x| x.0).sum();
    println!("top 10% share {:.2}", top / total);
}
