//! Every root of a type (`plan_with_roots_until`): distinct, each verified independently, sorted
//! by length, the first the candidate itself; and planning with them changes nothing else.

use csc3d::deadline::Deadline;
use csc3d::solver::{CscType, plan, plan_with_roots_until, verify::verify};
use nalgebra::Vector3;

use crate::common::{Rng, paper_vehicle, problem, reference_cases};

/// Heading east, the goal 480 m east and 90 m up heading back west and a little north: CSC2 and
/// CSC4 each have two tangent lines (of 743.98 and 841.53 m, and of 1041.30 and 1453.80 m).
fn two_root_problem() -> csc3d::model::Problem {
    problem(
        Vector3::zeros(),
        Vector3::x(),
        Vector3::new(480.0, 0.0, 90.0),
        Vector3::new(-1.0, 0.2, 0.0),
        paper_vehicle(),
    )
}

#[test]
fn a_type_with_several_roots_gets_them_all_verified_distinct_and_shortest_first() {
    let p = two_root_problem();
    let (with_roots, roots) = plan_with_roots_until(&p, &Deadline::never()).unwrap();
    assert_eq!(with_roots, plan(&p), "asking for the roots changes the plan");
    for (kind, expected) in [(CscType::Csc2, [743.98, 841.53]), (CscType::Csc4, [1041.30, 1453.80])] {
        let r = roots.of(kind);
        let lengths: Vec<f64> = r.iter().map(|path| path.length).collect();
        assert_eq!(r.len(), 2, "{kind}: roots of lengths {lengths:?}, expected {expected:?}");
        for (path, want) in r.iter().zip(expected) {
            assert!((path.length - want).abs() < 0.01, "{kind}: lengths {lengths:?}, expected {expected:?}");
            assert_eq!(path.kind, kind, "{kind}: a root of another type");
            verify(&p, path).unwrap_or_else(|e| panic!("{kind} root of length {}: {e}", path.length));
        }
        assert_eq!(Some(&r[0]), with_roots.path(kind), "{kind}: the first root is not the candidate");
        assert!(
            (r[0].straight.start - r[1].straight.start).norm() > 1.0,
            "{kind}: the two roots share their tangent point P1"
        );
    }
    for kind in [CscType::Csc1, CscType::Csc3] {
        assert!(with_roots.path(kind).is_none() && roots.of(kind).is_empty(), "{kind}: no path, no roots");
    }
}

/// On the reference cases and random ones: a found type's first root is its candidate, the roots
/// are sorted, verified and pairwise distinct, and a type without a path has none.
#[test]
fn roots_agree_with_the_candidates_everywhere() {
    let mut problems: Vec<_> = reference_cases().iter().map(|c| c.problem).collect();
    let mut rng = Rng(7);
    problems.extend((0..200).map(|_| rng.problem()));
    let mut several = 0;
    for (i, p) in problems.iter().enumerate() {
        let (plan, roots) = plan_with_roots_until(p, &Deadline::never()).unwrap();
        for kind in CscType::ALL {
            let r = roots.of(kind);
            match plan.path(kind) {
                None => assert!(r.is_empty(), "case {i} {kind}: {} roots without a candidate", r.len()),
                Some(path) => assert_eq!(r.first(), Some(path), "case {i} {kind}: first root"),
            }
            several += usize::from(r.len() > 1);
            for (a, b) in r.iter().zip(r.iter().skip(1)) {
                assert!(a.length <= b.length, "case {i} {kind}: {} before {}", a.length, b.length);
            }
            for (j, a) in r.iter().enumerate() {
                verify(p, a).unwrap_or_else(|e| panic!("case {i} {kind} root {j}: {e}"));
                for b in &r[..j] {
                    let apart = (a.straight.start - b.straight.start).norm()
                        + (a.straight.end - b.straight.end).norm();
                    assert!(apart > 1e-6, "case {i} {kind}: root {j} repeats an earlier one");
                }
            }
        }
    }
    assert!(several > 10, "only {several} type-cases with several roots: the test would miss their handling");
}

/// The seeding skips a direction `x` of the straight segment unless
/// `|x x D| <= r1 (1 - cos t1) + r_v (1 - cos t2)` can hold near it (`D = Xf - X0`, `ri` and `ti`
/// the arcs' radii and angles): at a root `x x D` is the sum of the arcs' own `x x chord`, whose
/// lengths are `ri (1 - cos ti)`. Every verified root, of the fixture and of random, near-U-turn
/// and near-collinear configurations, satisfies it; and some nearly reach it, so the bound is
/// not loose.
#[test]
fn every_root_is_inside_the_seeding_cone() {
    let mut problems: Vec<_> = reference_cases().iter().map(|c| c.problem).collect();
    let mut rng = Rng(11);
    problems.extend((0..300).map(|_| rng.problem()));
    for _ in 0..200 {
        // Near-U-turns: the goal heading within a few degrees of the start heading's reverse.
        let p = rng.problem();
        let v2 = -(p.start().direction.into_inner() + rng.unit() * rng.range(0.0, 0.1));
        problems.push(problem(
            p.start().position,
            p.start().direction.into_inner(),
            p.goal().position,
            v2,
            *p.vehicle(),
        ));
    }
    for _ in 0..200 {
        // Near-collinear: both headings within a few degrees of the line between the positions.
        let p = rng.problem();
        let d = (p.goal().position - p.start().position).normalize();
        let (v1, v2) = (d + rng.unit() * rng.range(0.0, 0.05), d + rng.unit() * rng.range(0.0, 0.05));
        problems.push(problem(p.start().position, v1, p.goal().position, v2, *p.vehicle()));
    }
    let (mut roots, mut tightest) = (0, 0.0f64);
    for (i, p) in problems.iter().enumerate() {
        let d = p.goal().position - p.start().position;
        let (_, all) = plan_with_roots_until(p, &Deadline::never()).unwrap();
        for kind in CscType::ALL {
            for path in all.of(kind) {
                let lateral = |arc: &csc3d::solver::Arc| arc.radius * (1.0 - arc.angle.cos());
                let (a1, a2) = (&path.initial, &path.final_arc);
                let (across, bound) = (path.straight.direction.cross(&d).norm(), lateral(a1) + lateral(a2));
                assert!(
                    across <= bound + 1e-9 * d.norm(),
                    "case {i} {kind} root of {:.3} m: |x x D| = {across} m, over the bound {bound} m \
                     (arcs of {:.4} and {:.4} rad)",
                    path.length,
                    a1.angle,
                    a2.angle
                );
                assert!(
                    a1.radius <= p.vehicle().vertical_radius() * (1.0 + 1e-12)
                        && a2.radius <= p.vehicle().vertical_radius() * (1.0 + 1e-12),
                    "case {i} {kind}: a radius above r_v"
                );
                tightest = tightest.max(across / bound);
                roots += 1;
            }
        }
    }
    assert!(roots > 2000, "only {roots} roots checked");
    assert!(tightest > 0.99, "no root within 1 % of the bound (the closest at {tightest}): is it loose?");
}
