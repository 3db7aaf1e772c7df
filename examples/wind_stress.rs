//! Wind stress test: the wind search ([`plan_in_wind`]) against a scan of `T` eight times denser
//! (where the virtual goal comes within `CLOSE_DISTANCE` `r_v` of the start, eight times the
//! search's own finer steps there) with a full still-air plan at every scanned `T`, to every
//! virtual goal, within `4 r_v` of the start too ([`Problem::virtual_goal`]), over the solver's
//! adversarial families, each case in a wind of up to 0.7 times its airspeed in any direction.
//!
//! ```text
//! cargo run --release --example wind_stress -- FAMILY|all [CASES]
//! ```
//!
//! Families as in `seeding_stress` (`support/families.rs`); `all` runs every one. For every case
//! and type it reports where the dense scan finds an arrival the search does not (lost), or an
//! earlier one (later: the search's time more than `1e-9` relative after the scan's). Where the
//! search finds an earlier arrival than the scan, that arrival is checked on its own: a root of the
//! type to that time's virtual goal is `V T` long (`|L - V T| <= 1e-7 V T`), the type's shortest
//! (the full plan's path) or another of its roots (the full plan's every root: "by a longer
//! root", an arrival the scan of shortest roots cannot see); one with no such root counts as
//! wrong. It prints
//! per family the search's mean still-air plans, carried roots and fallbacks (`WindPlan`), and
//! its mean time against still-air plans of the same cases timed in the same run. The figures in
//! BENCHMARKS.md come from `all 100` (seed 42).

#[path = "support/families.rs"]
mod families;

use std::time::Instant;

use csc3d::deadline::Deadline;
use csc3d::model::{Pose, Problem, Wind};
use csc3d::solver::wind::{CLOSE_DISTANCE, CLOSE_SUBDIVISION, plan_in_wind, scan_steps};
use csc3d::solver::{CscType, plan, plan_with_roots_until};
use families::{FAMILIES, Rng, case};

/// How many times denser than the search's the reference scan is.
const DENSER: usize = 8;

/// The still-air problem to the virtual goal of `T = t`, where it is not refused.
fn virtual_problem(problem: &Problem, wind: &Wind, t: f64) -> Option<Problem> {
    let goal = Pose { position: problem.goal().position - wind.velocity() * t, ..*problem.goal() };
    Problem::virtual_goal(*problem.start(), goal, *problem.vehicle()).ok()
}

/// `F = L - V T` of each type at `T = t`: the full plan to the virtual goal.
fn f(problem: &Problem, wind: &Wind, t: f64) -> [Option<f64>; 4] {
    let Some(virtual_problem) = virtual_problem(problem, wind, t) else { return [None; 4] };
    let planned = plan(&virtual_problem);
    CscType::ALL.map(|k| planned.path(k).map(|p| p.length - wind.airspeed() * t))
}

/// How far from arriving at `T = t` the type comes: the least `|L - V t|` over every root of
/// `kind` that a full plan finds to the virtual goal (`None` where it has none). An arrival is a
/// root of length `V t` (docs/api.md), whichever of the type's roots it is.
fn arrival_error(problem: &Problem, wind: &Wind, kind: CscType, t: f64) -> Option<f64> {
    let virtual_problem = virtual_problem(problem, wind, t)?;
    let (_, roots) = plan_with_roots_until(&virtual_problem, &Deadline::never()).expect("no deadline");
    roots.of(kind).iter().map(|r| (r.length - wind.airspeed() * t).abs()).min_by(f64::total_cmp)
}

/// The scanned `T` of the reference: `steps` intervals over `(lo, hi)`, each one over which the
/// virtual goal comes within `CLOSE_DISTANCE` `r_v` of the start (checked at the interval's ends
/// and its closest point) cut into `CLOSE_SUBDIVISION`, as the search cuts its own.
fn reference_times(problem: &Problem, wind: &Wind, (lo, hi): (f64, f64), steps: usize) -> Vec<f64> {
    let d = problem.goal().position - problem.start().position;
    let w = wind.velocity();
    let close = CLOSE_DISTANCE * problem.vehicle().vertical_radius();
    let at = |i: usize| lo + (hi - lo) * i as f64 / steps as f64;
    let mut times = Vec::new();
    for i in 0..=steps {
        let (a, b) = (at(i), at(i + 1));
        let t_closest = (d.dot(&w) / w.norm_squared().max(f64::MIN_POSITIVE)).clamp(a, b);
        let near = i < steps && [a, b, t_closest].iter().any(|t| (d - w * *t).norm() <= close);
        let parts = if near { CLOSE_SUBDIVISION } else { 1 };
        times.extend((0..parts).map(|j| a + (b - a) * j as f64 / parts as f64));
    }
    times
}

/// Each type's first zero of `F` by a scan of `DENSER` times as many intervals as the search's
/// (`scan_steps`, and where the virtual goal is close, `CLOSE_SUBDIVISION` times as many again)
/// over a bracket a little wider than the search's, each sign change bisected and kept where `F`
/// is continuous.
fn scanned(problem: &Problem, wind: &Wind) -> [Option<f64>; 4] {
    let (v, w) = (wind.airspeed(), wind.velocity().norm());
    let distance = problem.distance();
    let lo = 0.9 * distance / (v + w);
    let hi = (distance + 20.0 * problem.vehicle().vertical_radius()) / (v - w);
    let steps = DENSER * scan_steps(problem, wind);
    let mut zeros = [None; 4];
    let mut previous: [Option<(f64, f64)>; 4] = [None; 4];
    for t in reference_times(problem, wind, (lo, hi), steps) {
        if zeros.iter().all(Option::is_some) {
            break;
        }
        let values = f(problem, wind, t);
        for k in 0..4 {
            if zeros[k].is_some() {
                continue;
            }
            if let (Some((mut a, fa)), Some(fb)) = (previous[k], values[k])
                && fa > 0.0
                && fb <= 0.0
            {
                let (mut b, mut end) = (t, fb);
                for _ in 0..60 {
                    let m = 0.5 * (a + b);
                    match f(problem, wind, m)[k] {
                        Some(fm) if fm > 0.0 => a = m,
                        Some(fm) => (b, end) = (m, fm),
                        None => break,
                    }
                }
                if end.abs() <= 1e-6 * v * b {
                    zeros[k] = Some(b);
                }
            }
            previous[k] = values[k].map(|fv| (t, fv));
        }
    }
    zeros
}

/// What one family's run found: (lost, later, wrong, earlier by a longer root).
fn run(family: &str, cases: usize) -> (usize, usize, usize, usize) {
    let mut rng = Rng(42);
    let (mut lost, mut later, mut wrong, mut earlier, mut compared) = (0, 0, 0, 0, 0);
    // Earlier arrivals by a root of the type that is not its shortest there.
    let mut longer = 0;
    let (mut plans, mut carried, mut fell_back) = (0, 0, 0);
    let (mut wind_time, mut still_time) = (0.0, 0.0);
    for i in 0..cases {
        let Some(p) = case(family, &mut rng) else {
            eprintln!("unknown family `{family}`");
            std::process::exit(2);
        };
        let airspeed = p.vehicle().airspeed();
        let wind =
            Wind::new(rng.unit() * airspeed * rng.range(0.0, 0.7), airspeed).expect("below the airspeed");
        let clock = Instant::now();
        let ours = plan_in_wind(&p, &wind, &Deadline::never()).expect("no deadline");
        wind_time += clock.elapsed().as_secs_f64();
        let clock = Instant::now();
        std::hint::black_box(plan(std::hint::black_box(&p)));
        still_time += clock.elapsed().as_secs_f64();
        (plans, carried, fell_back) =
            (plans + ours.plans, carried + ours.carried, fell_back + ours.fell_back as usize);
        let reference = scanned(&p, &wind);
        for kind in CscType::ALL {
            compared += 1;
            let k = kind.index();
            match (ours.arrivals[k].map(|a| a.duration), reference[k]) {
                (None, Some(b)) => {
                    lost += 1;
                    println!(
                        "{family} case {i} {kind}: search none, scan {b} (fell back: {})",
                        ours.fell_back
                    );
                }
                (Some(a), Some(b)) if a > b * (1.0 + 1e-9) => {
                    later += 1;
                    println!("{family} case {i} {kind}: search {a}, scan {b}");
                }
                (Some(a), b) if b.is_none_or(|b| a < b * (1.0 - 1e-9)) => {
                    earlier += 1;
                    let tolerance = 1e-7 * airspeed * a;
                    if f(&p, &wind, a)[k].is_none_or(|fa| fa.abs() > tolerance) {
                        // Not the type's shortest root there: another of its roots must arrive.
                        let error = arrival_error(&p, &wind, kind, a);
                        if error.is_some_and(|e| e <= tolerance) {
                            longer += 1;
                        } else {
                            wrong += 1;
                            println!(
                                "{family} case {i} {kind}: search {a} (|L - V T| {error:?}), scan {b:?}"
                            );
                        }
                    }
                }
                _ => {}
            }
        }
    }
    let n = cases.max(1) as f64;
    println!(
        "{family}: {compared} type-cases, {lost} lost, {later} later, {earlier} earlier ({longer} by a longer \
         root, {wrong} wrong); \
         per search {:.1} plans, {:.1} carried roots, {fell_back} fell back; time {:.1}x a still-air plan",
        plans as f64 / n,
        carried as f64 / n,
        wind_time / still_time,
    );
    (lost, later, wrong, longer)
}

fn main() {
    let mut args = std::env::args().skip(1);
    let family = args.next().unwrap_or_else(|| "random".into());
    let cases: usize = args.next().and_then(|n| n.parse().ok()).unwrap_or(100);
    let families: Vec<&str> = if family == "all" { FAMILIES.to_vec() } else { vec![family.as_str()] };
    let (mut lost, mut later, mut wrong, mut longer) = (0, 0, 0, 0);
    for family in families {
        let (l, g, w, o) = run(family, cases);
        (lost, later, wrong, longer) = (lost + l, later + g, wrong + w, longer + o);
    }
    println!("total: {lost} lost, {later} later, {wrong} wrong; {longer} earlier by a longer root");
}
