//! SplitMix64: the small seeded generator of every generated case, so that each case is fixed by
//! its seed. The tests use it as a module; the examples and the benches include this file with
//! `#[path]` (through `examples/support/families.rs`), so that all of them draw the same numbers.

use nalgebra::Vector3;

/// SplitMix64's state.
pub struct Rng(pub u64);

impl Rng {
    /// Uniform in `[0, 1)`, on a grid of `2^-53`.
    pub fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[lo, hi)`.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }

    /// A uniformly random unit vector (a point of the unit ball's shell `0.1 < |v| <= 1`,
    /// normalised).
    pub fn unit(&mut self) -> Vector3<f64> {
        loop {
            let v = Vector3::new(self.range(-1.0, 1.0), self.range(-1.0, 1.0), self.range(-1.0, 1.0));
            let n = v.norm();
            if n > 0.1 && n <= 1.0 {
                return v / n;
            }
        }
    }
}
