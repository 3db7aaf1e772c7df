//! Seeding stress test: the service's search against a 16x denser one, over adversarial families.
//!
//! ```text
//! cargo run --release --example seeding_stress -- FAMILY [CASES]
//! ```
//!
//! Families: `random`, `close` (4.0001-4.3 r_v), `uturn` (both directions near straight away from
//! the other end), `uturn1` / `uturn2` (start / goal only), `reversed` (v2 = -v1), `vertical`
//! (vertical start), `planar` (horizontal), `vplane` (a vertical plane), `straight` (nearly the
//! straight-line configuration), `nearvert`, `nearcoll` (both within about a degree of the line,
//! either way). For every case and type it reports where the dense search found a type the
//! default did not, or a root more than 1e-6 m shorter. The figures quoted in the solver's docs
//! and in BENCHMARKS.md come from this tool (500 cases per family, seed 42). Near-collinear
//! problems are themselves planned at the reference density; compare those with
//! `DENSE_SCALE=2`.

use std::f64::consts::TAU;
use std::time::{Duration, Instant};

use csc3d::model::{Pose, Problem, STANDARD_GRAVITY, Vehicle};
use csc3d::solver::{SeedOptions, plan, plan_with};
use nalgebra::Vector3;

/// SplitMix64, as in the tests.
struct Rng(u64);

impl Rng {
    fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }

    fn unit(&mut self) -> Vector3<f64> {
        loop {
            let v = Vector3::new(self.range(-1.0, 1.0), self.range(-1.0, 1.0), self.range(-1.0, 1.0));
            let n = v.norm();
            if n > 0.1 && n <= 1.0 {
                return v / n;
            }
        }
    }

    fn sign(&mut self) -> f64 {
        if self.next_f64() < 0.5 { 1.0 } else { -1.0 }
    }
}

/// One case of `family`, or `None` for an unknown family.
fn case(family: &str, rng: &mut Rng) -> Option<Problem> {
    let vehicle =
        Vehicle::from_performance(rng.range(10.0, 40.0), rng.range(1.1, 3.0), STANDARD_GRAVITY).ok()?;
    let rv = vehicle.vertical_radius();
    let ratio = if family == "close" { rng.range(4.0001, 4.3) } else { rng.range(4.05, 12.0) };
    let x0 = Vector3::new(rng.range(-1e3, 1e3), rng.range(-1e3, 1e3), rng.range(-1e3, 1e3));
    let mut dhat = rng.unit();
    let horizontal = |a: f64| Vector3::new(a.cos(), a.sin(), 0.0);
    let in_xz = |a: f64| Vector3::new(a.cos(), 0.0, a.sin());
    let near =
        |rng: &mut Rng, v: Vector3<f64>, spread: f64| (v + rng.unit() * rng.range(0.0, spread)).normalize();
    let (v1, v2) = match family {
        "random" | "close" => (rng.unit(), rng.unit()),
        "uturn" => (near(rng, -dhat, 0.3), near(rng, -dhat, 0.3)),
        "uturn1" => (near(rng, -dhat, 0.05), rng.unit()),
        "uturn2" => (rng.unit(), near(rng, -dhat, 0.05)),
        "reversed" => {
            let v = rng.unit();
            (v, -v)
        }
        "vertical" => (Vector3::z() * rng.sign(), rng.unit()),
        "planar" => {
            dhat = horizontal(rng.range(0.0, TAU));
            (horizontal(rng.range(0.0, TAU)), horizontal(rng.range(0.0, TAU)))
        }
        "vplane" => {
            dhat = in_xz(rng.range(0.0, TAU));
            (in_xz(rng.range(0.0, TAU)), in_xz(rng.range(0.0, TAU)))
        }
        "straight" => (near(rng, dhat, 1e-3), near(rng, dhat, 1e-3)),
        "nearvert" => {
            let z = Vector3::z() * rng.sign();
            (near(rng, z, 0.02), near(rng, -z, 0.02))
        }
        "nearcoll" => {
            let (s1, s2) = (rng.sign(), rng.sign());
            (near(rng, dhat * s1, 0.02), near(rng, dhat * s2, 0.02))
        }
        _ => return None,
    };
    let start = Pose::new(x0, v1).ok()?;
    let goal = Pose::new(x0 + dhat * ratio * rv, v2).ok()?;
    Problem::new(start, goal, vehicle).ok()
}

fn main() {
    let mut args = std::env::args().skip(1);
    let family = args.next().unwrap_or_else(|| "random".into());
    let cases: usize = args.next().and_then(|n| n.parse().ok()).unwrap_or(300);
    // DENSE_SCALE=2 doubles the reference again (near-collinear problems already use 96 x 128).
    let scale: usize = std::env::var("DENSE_SCALE").ok().and_then(|s| s.parse().ok()).unwrap_or(1);
    let dense = SeedOptions {
        polar_rows: 96 * scale,
        azimuth_columns: 128 * scale,
        cap_rows: 16 * scale,
        cap_subdivision: 1,
        pole_rings: 10,
        max_merit: 1.0,
        max_seeds_per_type: 40,
    };
    let mut rng = Rng(42);
    let (mut lost, mut longer, mut compared) = (0, 0, 0);
    let mut elapsed = Duration::ZERO;
    for i in 0..cases {
        let Some(p) = case(&family, &mut rng) else {
            eprintln!("unknown family `{family}`");
            std::process::exit(2);
        };
        let t = Instant::now();
        let ours = plan(&p);
        elapsed += t.elapsed();
        let reference = plan_with(&p, &dense);
        for k in 0..4 {
            compared += 1;
            let (a, b) = (ours.candidates[k].path(), reference.candidates[k].path());
            match (a.map(|p| p.length), b.map(|p| p.length)) {
                (None, Some(b)) => {
                    lost += 1;
                    println!("case {i} CSC{}: default none, dense {b}", k + 1);
                }
                (Some(a), Some(b)) if a > b + 1e-6 => {
                    longer += 1;
                    println!("case {i} CSC{}: default {a}, dense {b} ({:.3e} m)", k + 1, a - b);
                }
                _ => {}
            }
        }
    }
    println!(
        "{family}: {compared} type-cases, {lost} lost, {longer} longer than the dense search; {:?} per plan",
        elapsed / cases.max(1) as u32
    );
}
