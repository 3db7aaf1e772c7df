//! The solver on arbitrary finite configurations: every problem the model accepts is planned,
//! and every path it reports verifies in the caller's frame, starts and ends at the requested
//! positions, is no shorter than the straight line, and the optimal one is the shortest.
//!
//! Paths are verified relative to their start; in the caller's frame each coordinate is rounded
//! to an ulp of its magnitude, which turns directions by up to `4 |x| eps / r_h` (bounded by the
//! model at `FRAME_ROUNDING`). The caller's-frame verification is asserted wherever that rounding
//! is below a sixteenth of the direction tolerance, which covers every ordinary frame.
#![no_main]

use arbitrary::Arbitrary;
use csc3d::model::{Pose, Problem, Vehicle, scaled_norm};
use csc3d::solver::verify::DIRECTION_TOL;
use csc3d::solver::{plan, verify};
use libfuzzer_sys::fuzz_target;
use nalgebra::Vector3;

/// A number: raw bits (NaN, infinities and subnormals included) or a decimal of any magnitude.
#[derive(Debug, Arbitrary)]
enum Number {
    Raw(f64),
    Scaled(i32, u8),
}

impl Number {
    fn value(&self) -> f64 {
        match *self {
            Self::Raw(x) => x,
            Self::Scaled(mantissa, exponent) => {
                f64::from(mantissa) * 10f64.powi(i32::from(exponent % 24) - 12)
            }
        }
    }
}

#[derive(Debug, Arbitrary)]
enum VehicleInput {
    Radii(Number, Number),
    Performance(Number, Number, Number),
}

#[derive(Debug, Arbitrary)]
struct Input {
    start: [Number; 3],
    start_direction: [Number; 3],
    goal: [Number; 3],
    goal_direction: [Number; 3],
    vehicle: VehicleInput,
}

fn vector(v: &[Number; 3]) -> Vector3<f64> {
    Vector3::new(v[0].value(), v[1].value(), v[2].value())
}

fuzz_target!(|input: Input| {
    let vehicle = match &input.vehicle {
        VehicleInput::Radii(h, v) => Vehicle::from_radii(h.value(), v.value()),
        VehicleInput::Performance(a, n, g) => Vehicle::from_performance(a.value(), n.value(), g.value()),
    };
    let (Ok(vehicle), Ok(start), Ok(goal)) = (
        vehicle,
        Pose::new(vector(&input.start), vector(&input.start_direction)),
        Pose::new(vector(&input.goal), vector(&input.goal_direction)),
    ) else {
        return;
    };
    let Ok(problem) = Problem::new(start, goal, vehicle) else { return };
    let plan = plan(&problem);
    let distance = scaled_norm(&(goal.position - start.position));
    let reach = start.position.amax().max(goal.position.amax());
    let frame_rounding = 4.0 * reach * f64::EPSILON / vehicle.horizontal_radius();
    let mut shortest: Option<(f64, _)> = None;
    for path in plan.candidates.iter().filter_map(|c| c.path()) {
        if frame_rounding <= DIRECTION_TOL / 16.0
            && let Err(e) = verify::verify(&problem, path)
        {
            panic!("{} of {problem:?} fails verification: {e}", path.kind);
        }
        assert_eq!(path.initial.start, start.position, "{} starts at the start", path.kind);
        assert_eq!(path.final_arc.end, goal.position, "{} ends at the goal", path.kind);
        assert!(
            path.length.is_finite() && path.length >= distance * (1.0 - 1e-12),
            "{}: {} m",
            path.kind,
            path.length
        );
        if shortest.is_none_or(|(l, _)| path.length < l) {
            shortest = Some((path.length, path.kind));
        }
    }
    assert_eq!(plan.optimal, shortest.map(|(_, k)| k), "the optimal candidate is the shortest");
});
