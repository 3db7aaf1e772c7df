//! A horizontal-plane configuration is classic 2D Dubins with radius `r_h`: cross-check against the
//! `dubins_paths` crate, for the optimum and type by type.

use std::f64::consts::{PI, TAU};

use csc3d::model::{Problem, Vehicle};
use csc3d::solver::{ArcKind, CscPath, CscType, plan};
use dubins_paths::PathType;
use dubins_paths::f64::{DubinsPath, PosRot};
use nalgebra::Vector3;

use crate::common::{Rng, problem, virtual_problem};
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
    let Comparison { compared, .. } =
        compare_with_dubins(Rng(6), 1500, (4.05, 12.0), |x0, v1, xf, v2, vehicle| {
            problem(x0, v1, xf, v2, vehicle)
        });
    assert!(compared > 4000, "compared {compared} type lengths");
}

/// A virtual goal of the wind search may lie within `4 r_v` of the start
/// ([`Problem::virtual_goal`]), where the seeding's search region is the whole sphere and a type
/// may have no root. From `3 r_v` to `4 r_v` every type is its planar words' shortest (or, out of
/// the plane, shorter), and a type with neither is reported as no path, never a guess.
#[test]
fn horizontal_configurations_from_3_to_4_r_v_agree_with_2d_dubins_type_by_type() {
    let Comparison { compared, out_of_plane, .. } =
        compare_with_dubins(Rng(61), 1500, (3.0, 4.0), virtual_problem);
    println!("{compared} type lengths compared, {out_of_plane} of them shorter out of the plane");
    assert!(compared > 3000, "compared {compared} type lengths");
}

/// Closer than `3 r_v` the seeding is not complete (docs/model.md, "Virtual goals within
/// `4 r_v`"): some types come out longer than their planar word, or not at all. What is reported
/// is never wrong: every path passes the independent check, and none is shorter than its planar
/// words unless it leaves the plane.
#[test]
fn horizontal_configurations_closer_than_3_r_v_report_nothing_wrong() {
    let Comparison { compared, out_of_plane, missed } =
        compare_with_dubins(Rng(62), 1500, (0.05, 3.0), virtual_problem);
    println!(
        "{compared} type lengths as planar or shorter ({out_of_plane} out of the plane), {missed} missed"
    );
    assert!(compared > 2000, "compared {compared} type lengths");
}

/// `cases` random horizontal problems `range` (in `r_v`) long, made by `make`, each type against
/// the 2D Dubins words of its arc kinds: the number of type lengths compared, and of those, the
/// number shorter than their planar words (out of the plane, only below `4 r_v`).
fn compare_with_dubins(
    mut rng: Rng,
    cases: usize,
    (near, far): (f64, f64),
    make: impl Fn(Vector3<f64>, Vector3<f64>, Vector3<f64>, Vector3<f64>, Vehicle) -> Problem,
) -> Comparison {
    let (mut compared, mut out_of_plane, mut missed) = (0, 0, 0);
    // Below 4 r_v, where the planar words need not be the shortest of their type.
    let close = far <= 4.0;
    // Every planar word's type found, as long (or shorter out of the plane).
    let complete = near >= 3.0;
    for i in 0..cases {
        let vehicle = rng.vehicle();
        let r_h = vehicle.horizontal_radius();
        let heading = |rng: &mut Rng| rng.range(0.0, TAU);
        let (h1, h2, hd) = (heading(&mut rng), heading(&mut rng), heading(&mut rng));
        let dist = rng.range(near, far) * vehicle.vertical_radius();
        let z = rng.range(-500.0, 500.0);
        let x0 = Vector3::new(rng.range(-1e3, 1e3), rng.range(-1e3, 1e3), z);
        let xf = x0 + Vector3::new(hd.cos(), hd.sin(), 0.0) * dist;
        let dir = |h: f64| Vector3::new(h.cos(), h.sin(), 0.0);
        let p = make(x0, dir(h1), xf, dir(h2), vehicle);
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
            let found = ours.candidates[t].path();
            let what = format!("horizontal case {i} CSC{}", t + 1);
            match found.map(|p| p.length) {
                Some(got) if (got - want).abs() <= SAME * want => compared += 1,
                // Within 4 r_v a type's shortest root can leave the plane: shorter than its
                // planar words (or of a type none has), and then verified and out of the plane.
                Some(got) if close && got < *want => {
                    assert!(!planar(found.unwrap()), "{what}: ours {got}, planar, Dubins {want}\n{p:?}");
                    compared += 1;
                    out_of_plane += 1;
                }
                // Longer than its planar word, or none where one exists: a root not found.
                Some(_) | None if !complete && want.is_finite() => missed += 1,
                Some(got) => panic!("{what}: ours {got}, Dubins {want}\n{p:?}"),
                None => assert!(!want.is_finite(), "{what}: Dubins {want}, ours none\n{p:?}"),
            }
        }
        let dubins_best = DubinsPath::shortest_in(q0, q1, r_h, &PathType::CSC).unwrap().length();
        let our_best = ours.optimal_path().map_or(f64::INFINITY, |p| p.length);
        assert!(
            (our_best - dubins_best).abs() <= SAME * dubins_best
                || (close && our_best < dubins_best)
                || (!complete && our_best > dubins_best),
            "case {i}: {our_best} vs {dubins_best}"
        );
    }
    Comparison { compared, out_of_plane, missed }
}

/// What [`compare_with_dubins`] counted over its cases' types.
struct Comparison {
    /// Type lengths equal to their planar words', or shorter out of the plane.
    compared: usize,
    /// Of those, shorter out of the plane (only below `4 r_v`).
    out_of_plane: usize,
    /// Types longer than their planar word or not found although one exists (only where the
    /// comparison is not asked to be complete).
    missed: usize,
}

/// Whether both arcs of `path` turn in a level plane (their axes vertical).
fn planar(path: &CscPath) -> bool {
    [&path.initial, &path.final_arc].iter().all(|arc| arc.angle < 1e-9 || arc.axis.z.abs() > 1.0 - 1e-9)
}
