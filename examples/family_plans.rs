//! Plans the first CASES cases of a family once each (or the paper's example CASES times), for
//! instruction counts that do not depend on the machine's load:
//!
//! ```text
//! cargo build --release --example family_plans
//! valgrind --tool=callgrind --callgrind-out-file=/tmp/cg target/release/examples/family_plans uturn 100
//! ```
//!
//! The instructions per plan are the total over CASES, less a run with CASES = 0 (start-up and
//! the generator). It also prints how many iterations the found candidates' roots took (counts for
//! 0, 1, ... and 12 or more). Families as in `seeding_stress`; `figure4` is the paper's example, and `fixture`
//! the reference fixture's configurations in order, cycling (the cases of `plan/reference_mean`).
//! `wind` is the minimum-time search of the first CASES fixture configurations (at most 100),
//! each in the wind `plan/wind_mean` gives it (seed 7): it prints the still-air plans and carried
//! roots the searches made.

#[path = "support/families.rs"]
mod families;

use csc3d::deadline::Deadline;
use csc3d::model::{Problem, Wind};
use csc3d::solver::plan;
use csc3d::solver::wind::plan_in_wind;

/// The searches of `plan/wind_mean` (benches/solver.rs): the first `cases` fixture configurations,
/// each in a wind of up to 0.7 times its airspeed in any direction (seed 7).
fn wind_searches(cases: usize) {
    let mut rng = families::Rng(7);
    let (mut plans, mut carried) = (0, 0);
    for p in families::fixture().iter().take(cases) {
        let airspeed = p.vehicle().airspeed();
        let wind =
            Wind::new(rng.unit() * airspeed * rng.range(0.0, 0.7), airspeed).expect("below the airspeed");
        let searched = plan_in_wind(std::hint::black_box(p), &wind, &Deadline::never()).expect("no deadline");
        (plans, carried) = (plans + searched.plans, carried + searched.carried);
    }
    println!("wind: {cases} searches, {plans} still-air plans, {carried} carried roots");
}

fn main() {
    let mut args = std::env::args().skip(1);
    let family = args.next().unwrap_or_else(|| "random".into());
    let cases: usize = args.next().and_then(|n| n.parse().ok()).unwrap_or(100);
    if family == "wind" {
        return wind_searches(cases.min(100));
    }
    let mut rng = families::Rng(42);
    let fixture = if family == "fixture" { families::fixture() } else { Vec::new() };
    let problems: Vec<Problem> = (0..cases)
        .map(|i| {
            if family == "fixture" {
                fixture[i % fixture.len()]
            } else if family == "figure4" {
                families::figure4()
            } else {
                families::case(&family, &mut rng).unwrap_or_else(|| {
                    eprintln!("unknown family `{family}`");
                    std::process::exit(2)
                })
            }
        })
        .collect();
    // How many Newton iterations the found candidates' roots took from their seeds: 0, 1, ...,
    // the last entry 12 or more.
    let mut iterations = [0usize; 13];
    for p in &problems {
        for path in plan(std::hint::black_box(p)).candidates.iter().filter_map(|c| c.path()) {
            iterations[path.iterations.min(12)] += 1;
        }
    }
    let found: usize = iterations.iter().sum();
    println!("{family}: {cases} plans, {found} candidates found, their iterations {iterations:?}");
}
