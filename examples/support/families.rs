//! Generated configurations of the adversarial families, shared by the `seeding_stress` example
//! and the solver benchmarks (included with `#[path]`), so that both draw the same cases from the
//! same seed.
//!
//! Families: `random`, `close` (4.0001-4.3 r_v), `uturn` (both directions near straight away from
//! the other end), `uturn1` / `uturn2` (start / goal only), `reversed` (v2 = -v1), `vertical`
//! (vertical start), `planar` (horizontal), `vplane` (a vertical plane), `straight` (nearly the
//! straight-line configuration), `nearvert`, `nearcoll` (both within about a degree of the line,
//! either way), `nearcoll5` (both within about 4.6 degrees, still under the solver's 5-degree
//! near-collinear threshold).

#![allow(dead_code)]

use std::f64::consts::TAU;

use csc3d::model::{Pose, Problem, STANDARD_GRAVITY, Vehicle};
use nalgebra::Vector3;

#[path = "../../tests/integration/reference.rs"]
mod reference;
#[path = "../../tests/integration/rng.rs"]
mod rng;

pub use rng::Rng;

/// Every family, in the order the stress test reports them.
pub const FAMILIES: [&str; 13] = [
    "random",
    "close",
    "uturn",
    "uturn1",
    "uturn2",
    "reversed",
    "vertical",
    "planar",
    "vplane",
    "straight",
    "nearvert",
    "nearcoll",
    "nearcoll5",
];

impl Rng {
    /// `1` or `-1`, evenly.
    pub fn sign(&mut self) -> f64 {
        if self.next_f64() < 0.5 { 1.0 } else { -1.0 }
    }
}

/// The paper's example (Figure 4), the baseline the families are timed against.
pub fn figure4() -> Problem {
    let vehicle = Vehicle::from_performance(15.0, 1.2002, STANDARD_GRAVITY).expect("valid vehicle");
    let start = Pose::new(Vector3::zeros(), Vector3::new(0.3, 1.0, 0.2)).expect("valid pose");
    let goal = Pose::new(Vector3::new(300.0, 400.0, 500.0), Vector3::new(0.827, -0.3678, 0.4252))
        .expect("valid pose");
    Problem::new(start, goal, vehicle).expect("valid problem")
}

/// The reference fixture's configurations (`tests/fixtures/reference_cases.json`), in its order.
pub fn fixture() -> Vec<Problem> {
    reference::reference_cases().into_iter().map(|case| case.problem).collect()
}

/// One case of `family`, or `None` for an unknown family.
pub fn case(family: &str, rng: &mut Rng) -> Option<Problem> {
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
        "nearcoll5" => {
            // atan(0.08) = 4.6 degrees at most off the line.
            let (s1, s2) = (rng.sign(), rng.sign());
            (near(rng, dhat * s1, 0.08), near(rng, dhat * s2, 0.08))
        }
        _ => return None,
    };
    let start = Pose::new(x0, v1).ok()?;
    let goal = Pose::new(x0 + dhat * ratio * rv, v2).ok()?;
    Problem::new(start, goal, vehicle).ok()
}
