//! Plans the first CASES cases of a family once each (or the paper's example CASES times), for
//! instruction counts that do not depend on the machine's load:
//!
//! ```text
//! cargo build --release --example family_plans
//! valgrind --tool=callgrind --callgrind-out-file=/tmp/cg target/release/examples/family_plans uturn 100
//! ```
//!
//! The instructions per plan are the total over CASES, less a run with CASES = 0 (start-up and
//! the generator). Families as in `seeding_stress`; `figure4` is the paper's example.

#[path = "support/families.rs"]
mod families;

use csc3d::model::{Pose, Problem, STANDARD_GRAVITY, Vehicle};
use csc3d::solver::plan;
use nalgebra::Vector3;

fn main() {
    let mut args = std::env::args().skip(1);
    let family = args.next().unwrap_or_else(|| "random".into());
    let cases: usize = args.next().and_then(|n| n.parse().ok()).unwrap_or(100);
    let mut rng = families::Rng(42);
    let figure4 = || {
        let vehicle = Vehicle::from_performance(15.0, 1.2002, STANDARD_GRAVITY).expect("valid vehicle");
        let start = Pose::new(Vector3::zeros(), Vector3::new(0.3, 1.0, 0.2)).expect("valid pose");
        let goal = Pose::new(Vector3::new(300.0, 400.0, 500.0), Vector3::new(0.827, -0.3678, 0.4252))
            .expect("valid pose");
        Problem::new(start, goal, vehicle).expect("valid problem")
    };
    let problems: Vec<Problem> = (0..cases)
        .map(|_| {
            if family == "figure4" {
                figure4()
            } else {
                families::case(&family, &mut rng).unwrap_or_else(|| {
                    eprintln!("unknown family `{family}`");
                    std::process::exit(2)
                })
            }
        })
        .collect();
    let found: usize = problems
        .iter()
        .map(|p| plan(std::hint::black_box(p)).candidates.iter().filter(|c| c.path().is_some()).count())
        .sum();
    println!("{family}: {cases} plans, {found} candidates found");
}
