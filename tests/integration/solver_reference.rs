//! The solver against the oracle fixture, case by case.

use csc3d::solver::{CscType, plan};

use crate::common::reference_cases;
use crate::solver_properties::assert_sane;

/// Oracle lengths are given to about 1e-6 m; the contract asks for 1e-4 m.
const LENGTH_TOL: f64 = 1e-4;

#[test]
fn every_reference_case_matches_the_oracle_type_by_type() {
    let mut failures = Vec::new();
    let mut shorter = Vec::new();
    for case in reference_cases() {
        let plan = plan(&case.problem);
        // Every path, including one shorter than the oracle's, passes the test's own geometric check.
        assert_sane(&case.problem, &plan, &case.name);
        for kind in CscType::ALL {
            let i = kind as usize;
            let got = plan.candidates[i].path().map(|p| p.length);
            match (case.lengths[i], got) {
                (Some(want), Some(got)) if (got - want).abs() <= LENGTH_TOL => {}
                (Some(want), Some(got)) if got < want => {
                    shorter.push(format!("{} {kind}: {got} < oracle {want}", case.name))
                }
                (None, None) => {}
                (want, got) => failures.push(format!("{} {kind}: expected {want:?}, got {got:?}", case.name)),
            }
        }
    }
    for s in &shorter {
        eprintln!("shorter verified root than the oracle: {s}");
    }
    // Known: the oracle's direction sampling misses a CSC4 root whose final arc turns 0.4 degrees
    // past a half turn (616.1269 m against 688.2305 m). Anything else shorter is news.
    assert!(shorter.len() <= 1 && shorter.iter().all(|s| s.starts_with("random-3-21 CSC4")), "{shorter:?}");
    assert!(failures.is_empty(), "{} mismatches:\n{}", failures.len(), failures.join("\n"));
}
