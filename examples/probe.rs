use csc3d::model::*;
use csc3d::solver::*;
use nalgebra::Vector3;
fn main() {
    let v = Vehicle::from_performance(15.0, 1.2002, 9.81).unwrap();
    let s = Pose::new(Vector3::zeros(), Vector3::new(0.0, 1.0, 0.0)).unwrap();
    let g = Pose::new(Vector3::new(300.0, 400.0, 500.0), Vector3::new(0.827, -0.3678, 0.4252)).unwrap();
    let p = Problem::new(s, g, v).unwrap();
    let pl = plan(&p);
    for c in &pl.candidates {
        match c {
            Candidate::Found(p) => println!(
                "{} {:.4} {:?} r1={:.3} a1={:.4} r2={:.3} a2={:.4} psi1={:.3}",
                p.kind,
                p.length,
                p.verification,
                p.initial.radius,
                p.initial.angle,
                p.final_arc.radius,
                p.final_arc.angle,
                p.initial.inclination
            ),
            Candidate::NotFound(k, r) => println!("{k} none {r}"),
        }
    }
    let t = std::time::Instant::now();
    for _ in 0..1000 {
        std::hint::black_box(plan(std::hint::black_box(&p)));
    }
    println!("{:?} per plan", t.elapsed() / 1000);
}
