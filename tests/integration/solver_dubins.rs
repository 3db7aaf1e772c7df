//! A horizontal-plane configuration is classic 2D Dubins with radius `r_h`: cross-check against the
//! `dubins_paths` crate, for the optimum and type by type.

use std::f64::consts::{PI, TAU};

use csc3d::solver::{ArcKind, CscType, plan};
use dubins_paths::PathType;
use dubins_paths::f64::{DubinsPath, PosRot};
use nalgebra::Vector3;

use crate::common::{Rng, problem};
use crate::solver_properties::assert_sane;

/// Lengths agree to this relative precision (both sides are exact constructions).
const SAME: f64 = 1e-9;

/// The kind a 2D arc of `angle` radians belongs to (an angle of exactly 0 is both a zero short arc
/// and a full loop; of exactly pi, both kinds).
fn kinds(angle: f64) -> Vec<(ArcKind, f64)> {
    let mut out = Vec::new();
    if angle <= PI + 1e-12 {
        out.push((ArcKind::Short, angle));
    }
    if angle >= PI - 1e-12 {
        out.push((ArcKind::Long, angle));
    }
    if angle < 1e-12 {
        out.push((ArcKind::Long, TAU));
    }
    out
}

#[test]
fn horizontal_configurations_agree_with_2d_dubins_type_by_type() {
    let mut rng = Rng(6);
    let mut compared = 0;
    for i in 0..1500 {
        let vehicle = rng.vehicle();
        let r_h = vehicle.horizontal_radius();
        let heading = |rng: &mut Rng| rng.range(0.0, TAU);
        let (h1, h2, hd) = (heading(&mut rng), heading(&mut rng), heading(&mut rng));
        let dist = rng.range(4.05, 12.0) * vehicle.vertical_radius();
        let z = rng.range(-500.0, 500.0);
        let x0 = Vector3::new(rng.range(-1e3, 1e3), rng.range(-1e3, 1e3), z);
        let xf = x0 + Vector3::new(hd.cos(), hd.sin(), 0.0) * dist;
        let dir = |h: f64| Vector3::new(h.cos(), h.sin(), 0.0);
        let p = problem(x0, dir(h1), xf, dir(h2), vehicle);
        let ours = plan(&p);
        assert_sane(&p, &ours, &format!("horizontal case {i}"));

        // Every CSC word of 2D Dubins, assigned to the 3D type of its arc angles.
        let q0 = PosRot::from_floats(x0.x, x0.y, h1);
        let q1 = PosRot::from_floats(xf.x, xf.y, h2);
        let mut best = [f64::INFINITY; 4];
        for word in PathType::CSC {
            let Ok(path) = DubinsPath::new(q0, q1, r_h, word) else { continue };
            let (a1, s, a2) = (path.param[0], path.param[1] * r_h, path.param[2]);
            for (k1, t1) in kinds(a1) {
                for (k2, t2) in kinds(a2) {
                    let t = CscType::from_kinds(k1, k2) as usize;
                    best[t] = best[t].min(r_h * t1 + s + r_h * t2);
                }
            }
        }
        for (t, want) in best.iter().enumerate() {
            let got = ours.candidates[t].path().map(|p| p.length);
            match got {
                Some(got) if want.is_finite() => {
                    assert!(
                        (got - want).abs() <= SAME * want,
                        "horizontal case {i} CSC{}: ours {got}, Dubins {want}\n{p:?}",
                        t + 1
                    );
                    compared += 1;
                }
                // A 3D path shorter than every planar word of its type would be a surprise too.
                Some(got) => {
                    panic!("horizontal case {i} CSC{}: ours {got}, no Dubins word of this type", t + 1)
                }
                None => {
                    assert!(!want.is_finite(), "horizontal case {i} CSC{}: Dubins {want}, ours none", t + 1)
                }
            }
        }
        let dubins_best = DubinsPath::shortest_in(q0, q1, r_h, &PathType::CSC).unwrap().length();
        let our_best = ours.optimal_path().unwrap().length;
        assert!(
            (our_best - dubins_best).abs() <= SAME * dubins_best,
            "case {i}: {our_best} vs {dubins_best}"
        );
    }
    assert!(compared > 4000, "compared {compared} type lengths");
}
