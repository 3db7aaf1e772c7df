//! The optimal CSC length between every ordered pair of poses: the cost matrix a mission planner
//! orders its targets with (as a routing engine's `table` service is to its `route`).

use rayon::prelude::*;

use super::Work;
use crate::deadline::{Deadline, Stopped};
use crate::model::{Pose, Problem, Vehicle};
use crate::solver::CscType;

/// One cell: the optimal length from pose `i` to pose `j` and its type.
pub type Cell = Option<(f64, CscType)>;

/// An `n x n` table, row `i` from pose `i`.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// `cells[i][j]`: what `/v1/plan` gives as optimal from pose `i` to pose `j`; `None` on the
    /// diagonal, for pairs that are not a valid problem (no farther apart than `4 r_v`, farther
    /// than `1e7 r_v`), and where no type exists.
    pub cells: Vec<Vec<Cell>>,
    /// How many plans it took: one per ordered pair that is a valid problem.
    pub plans: usize,
}

/// The table of `poses` for `vehicle`, one plan per ordered pair, in parallel.
///
/// # Errors
/// [`Stopped`] when `deadline` passes.
pub fn table(poses: &[Pose], vehicle: &Vehicle, deadline: &Deadline) -> Result<Table, Stopped> {
    let n = poses.len();
    let work = Work::new(deadline, None);
    let flat = (0..n * n)
        .into_par_iter()
        .map(|k| {
            let (i, j) = (k / n, k % n);
            if i == j {
                return Ok(None);
            }
            let Ok(problem) = Problem::new(poses[i], poses[j], *vehicle) else { return Ok(None) };
            Ok(work.plan(&problem)?.optimal_path().map(|p| (p.length, p.kind)))
        })
        .collect::<Result<Vec<Cell>, Stopped>>()?;
    Ok(Table { cells: flat.chunks(n.max(1)).map(<[Cell]>::to_vec).collect(), plans: work.plans() })
}
