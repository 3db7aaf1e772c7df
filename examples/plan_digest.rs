//! A digest of what the solver returns: for CASES cases of every family (seed 42), at the default
//! and at the dense seeding options, every candidate's length (its bits) and iteration count,
//! hashed per family with FNV-1a. A refactoring that must not change behaviour leaves every line
//! the same:
//!
//! ```text
//! cargo run --release --example plan_digest -- 300 > before.txt
//! # change, rebuild
//! cargo run --release --example plan_digest -- 300 | diff before.txt -
//! ```

#[path = "support/families.rs"]
mod families;

use csc3d::solver::{Plan, SeedOptions, plan, plan_with};
use families::{FAMILIES, Rng, case};

/// FNV-1a over 64-bit words.
struct Fnv(u64);

impl Fnv {
    fn word(&mut self, w: u64) {
        for byte in w.to_le_bytes() {
            self.0 = (self.0 ^ u64::from(byte)).wrapping_mul(0x0100_0000_01b3);
        }
    }

    fn plan(&mut self, plan: &Plan) {
        for candidate in &plan.candidates {
            match candidate.path() {
                Some(path) => {
                    self.word(path.length.to_bits());
                    self.word(path.iterations as u64);
                }
                None => self.word(u64::MAX),
            }
        }
    }
}

fn main() {
    let cases: usize = std::env::args().nth(1).and_then(|n| n.parse().ok()).unwrap_or(300);
    let dense = SeedOptions::near_collinear();
    for family in FAMILIES {
        let mut rng = Rng(42);
        let (mut default, mut dense_digest) = (Fnv(0xcbf2_9ce4_8422_2325), Fnv(0xcbf2_9ce4_8422_2325));
        for _ in 0..cases {
            let problem = case(family, &mut rng).expect("a known family");
            default.plan(&plan(&problem));
            dense_digest.plan(&plan_with(&problem, &dense));
        }
        println!("{family:>10} {cases} cases: default {:016x}, dense {:016x}", default.0, dense_digest.0);
    }
}
