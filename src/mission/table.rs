//! The optimal CSC length between every ordered pair of poses: the cost matrix a mission planner
//! orders its targets with (as a routing engine's `table` service is to its `route`).

use rayon::prelude::*;

use super::Work;
use crate::deadline::{Deadline, Stopped};
use crate::model::{FlightLimits, Pose, Problem, Vehicle, Wind};
use crate::solver::CscType;

/// One cell: the optimal length from pose `i` to pose `j` and its type (in a wind, the fastest
/// candidate's air length, the airspeed times its duration).
pub type Cell = Option<(f64, CscType)>;

/// A table: row `a` from pose `sources[a]`, column `b` to pose `destinations[b]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// `cells[a][b]`: what `/v1/plan` gives as optimal from pose `sources[a]` to pose
    /// `destinations[b]`; `None` from a pose to itself, for pairs that are not a valid problem (no
    /// farther apart than `4 r_v`, farther than `1e7 r_v`), and where no type exists.
    pub cells: Vec<Vec<Cell>>,
    /// How many still-air plans it took: one per cell that is a valid problem (in a wind, those of
    /// each cell's search over the flight time).
    pub plans: usize,
}

/// The `n x n` table of `poses` for `vehicle`, one plan per ordered pair, in parallel.
///
/// # Errors
/// [`Stopped`] when `deadline` passes.
pub fn table(poses: &[Pose], vehicle: &Vehicle, deadline: &Deadline) -> Result<Table, Stopped> {
    let all: Vec<usize> = (0..poses.len()).collect();
    table_of(poses, &all, &all, vehicle, None, deadline)
}

/// The rows `sources` and columns `destinations` (indices into `poses`) of the table of `poses`,
/// one plan per cell, in parallel: every cell is the full table's cell, to the bit. In a `wind`,
/// each cell is the minimum-time candidate of [`crate::solver::wind::plan_in_wind`].
///
/// # Errors
/// [`Stopped`] when `deadline` passes.
///
/// # Panics
/// If an index is out of range (the validator refuses such requests).
pub fn table_of(
    poses: &[Pose],
    sources: &[usize],
    destinations: &[usize],
    vehicle: &Vehicle,
    wind: Option<Wind>,
    deadline: &Deadline,
) -> Result<Table, Stopped> {
    let columns = destinations.len();
    let work = Work::new(deadline, FlightLimits::default(), wind);
    let flat = (0..sources.len() * columns)
        .into_par_iter()
        .map(|k| {
            let (i, j) = (sources[k / columns], destinations[k % columns]);
            if i == j {
                return Ok(None);
            }
            let Ok(problem) = Problem::new(poses[i], poses[j], *vehicle) else { return Ok(None) };
            Ok(work.plan(&problem)?.plan.optimal_path().map(|p| (p.length, p.kind)))
        })
        .collect::<Result<Vec<Cell>, Stopped>>()?;
    Ok(Table { cells: flat.chunks(columns.max(1)).map(<[Cell]>::to_vec).collect(), plans: work.plans() })
}
