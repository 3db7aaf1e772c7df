//! Seeding stress test: the service's search against a 16x denser one, over adversarial families,
//! and the service's plan time on each family against the paper's example timed in the same run.
//!
//! ```text
//! cargo run --release --example seeding_stress -- FAMILY|all [CASES]
//! ```
//!
//! Families (see `support/families.rs`): `random`, `close`, `uturn`, `uturn1`, `uturn2`,
//! `reversed`, `vertical`, `planar`, `vplane`, `straight`, `nearvert`, `nearcoll`, `nearcoll5`;
//! `all` runs every one. For every case and type it reports where the dense search found a type the default
//! did not, or a root more than 1e-6 m shorter. Each case's plan time is the fastest of
//! [`TIMINGS`] runs; the family's mean, 99th percentile and slowest case are printed in
//! microseconds and as multiples of the paper's example (fastest of 200 runs, timed before each
//! family). The figures quoted in the solver's docs and in BENCHMARKS.md come from this tool (500
//! cases per family, seed 42). `DENSE_SCALE=2` doubles the dense search's density again (the
//! near-collinear figures in BENCHMARKS.md use it). `TIME_ONLY=1` skips the dense search (for
//! profiling).

#[path = "support/families.rs"]
mod families;

use std::time::{Duration, Instant};

use csc3d::solver::{SeedOptions, plan, plan_with};
use families::{FAMILIES, Rng, case, figure4};

/// Timings per case; the fastest counts (the others carry interrupts and cache misses).
const TIMINGS: usize = 5;

fn fastest(runs: usize, mut f: impl FnMut()) -> Duration {
    (0..runs)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed()
        })
        .min()
        .unwrap_or_default()
}

/// What one family's run found: (lost, longer, slowest case / figure 4).
fn run(family: &str, cases: usize, dense: Option<&SeedOptions>) -> (usize, usize, f64) {
    let reference_problem = figure4();
    let baseline = fastest(200, || {
        std::hint::black_box(plan(std::hint::black_box(&reference_problem)));
    });
    let mut rng = Rng(42);
    let (mut lost, mut longer, mut compared) = (0, 0, 0);
    let mut times: Vec<(Duration, usize)> = Vec::with_capacity(cases);
    for i in 0..cases {
        let Some(p) = case(family, &mut rng) else {
            eprintln!("unknown family `{family}`");
            std::process::exit(2);
        };
        let ours = plan(&p);
        let time = fastest(TIMINGS, || {
            std::hint::black_box(plan(std::hint::black_box(&p)));
        });
        times.push((time, i));
        let Some(dense) = dense else { continue };
        let reference = plan_with(&p, dense);
        for k in 0..4 {
            compared += 1;
            let (a, b) = (ours.candidates[k].path(), reference.candidates[k].path());
            match (a.map(|p| p.length), b.map(|p| p.length)) {
                (None, Some(b)) => {
                    lost += 1;
                    println!("{family} case {i} CSC{}: default none, dense {b}", k + 1);
                }
                (Some(a), Some(b)) if a > b + 1e-6 => {
                    longer += 1;
                    println!("{family} case {i} CSC{}: default {a}, dense {b} ({:.3e} m)", k + 1, a - b);
                }
                _ => {}
            }
        }
    }
    times.sort();
    let us = |d: Duration| d.as_secs_f64() * 1e6;
    let base = us(baseline);
    let mean = times.iter().map(|t| us(t.0)).sum::<f64>() / times.len().max(1) as f64;
    let p99 = times.get((times.len() * 99).div_ceil(100).saturating_sub(1)).map_or(0.0, |t| us(t.0));
    let (max, slowest) = times.last().map_or((0.0, 0), |t| (us(t.0), t.1));
    println!(
        "{family}: {compared} type-cases, {lost} lost, {longer} longer than the dense search; \
         plan mean {mean:.1} us ({:.1}x figure4), p99 {p99:.1} us ({:.1}x), max {max:.1} us ({:.1}x, case {slowest}); \
         figure4 {base:.2} us",
        mean / base,
        p99 / base,
        max / base,
    );
    (lost, longer, max / base)
}

fn main() {
    let mut args = std::env::args().skip(1);
    let family = args.next().unwrap_or_else(|| "random".into());
    let cases: usize = args.next().and_then(|n| n.parse().ok()).unwrap_or(300);
    // DENSE_SCALE=2 doubles the reference again.
    let scale: usize = std::env::var("DENSE_SCALE").ok().and_then(|s| s.parse().ok()).unwrap_or(1);
    let dense = SeedOptions::near_collinear().denser(scale);
    let families: Vec<&str> = if family == "all" { FAMILIES.to_vec() } else { vec![family.as_str()] };
    let (mut lost, mut longer, mut worst) = (0, 0, 0.0f64);
    for family in families {
        let (l, g, w) = run(family, cases, (std::env::var_os("TIME_ONLY").is_none()).then_some(&dense));
        (lost, longer, worst) = (lost + l, longer + g, worst.max(w));
    }
    println!("total: {lost} lost, {longer} longer; slowest case {worst:.1}x figure4");
}
