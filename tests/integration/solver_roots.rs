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
