//! Missions: routes through many waypoints, and tables of pair costs. Both are compositions of
//! [`crate::solver::plan`], never a second solver.
//!
//! - [`route`]: the shortest route through waypoints in order, choosing the directions the caller
//!   left free (a layered graph over candidate headings, then a local refinement).
//! - [`table`]: the optimal CSC length between every ordered pair of poses, for a mission planner
//!   that orders its targets itself.
//!
//! Pure and synchronous, like the solver; the work is parallel over plans with rayon (on the pool
//! the caller runs it in) and checks a [`Deadline`] between plans.

pub mod route;
pub mod table;

use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::{Unit, Vector3};

use crate::deadline::{Deadline, Stopped};
use crate::model::{End, FlightLimits, ModelError, Pose, Problem, Vehicle};

pub use route::{Leg, Route, RouteError, RouteOptions, route};
pub use table::{Table, table, table_of};

/// A waypoint: a position, and a direction unless the route may choose it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Waypoint {
    /// Position in metres.
    pub position: Vector3<f64>,
    /// The flight direction through the waypoint, or `None` to let the route choose it.
    pub direction: Option<Unit<Vector3<f64>>>,
}

/// A consecutive pair of waypoints that cannot be a leg, whatever the directions.
#[derive(Debug, Clone, PartialEq)]
pub struct LegError {
    /// The leg's index: waypoint `leg` to waypoint `leg + 1`.
    pub leg: usize,
    /// Why ([`ModelError::TooClose`], [`ModelError::TooFar`], [`ModelError::OutOfRange`]).
    pub error: ModelError,
}

impl LegError {
    /// The index of the waypoint the error is about: the second of the pair, except for a start
    /// coordinate out of range.
    pub fn waypoint(&self) -> usize {
        match self.error {
            ModelError::OutOfRange { end: End::Start, .. } => self.leg,
            _ => self.leg + 1,
        }
    }
}

/// A validated mission: at least two waypoints, each consecutive pair a feasible leg for the
/// vehicle (`4 r_v < distance <= 1e7 r_v`, coordinates in range) whatever its directions.
#[derive(Debug, Clone, PartialEq)]
pub struct Mission {
    waypoints: Vec<Waypoint>,
    vehicle: Vehicle,
    limits: FlightLimits,
}

/// A direction for checking what does not depend on directions.
fn any_direction(position: Vector3<f64>) -> Pose {
    Pose { position, direction: Vector3::x_axis() }
}

impl Mission {
    /// Checks every consecutive pair.
    ///
    /// # Errors
    /// Every leg that fails, in order (an empty list means fewer than two waypoints).
    pub fn new(waypoints: Vec<Waypoint>, vehicle: Vehicle) -> Result<Self, Vec<LegError>> {
        if waypoints.len() < 2 {
            return Err(Vec::new());
        }
        let errors: Vec<LegError> = waypoints
            .windows(2)
            .enumerate()
            .filter_map(|(leg, pair)| {
                Problem::new(any_direction(pair[0].position), any_direction(pair[1].position), vehicle)
                    .err()
                    .map(|error| LegError { leg, error })
            })
            .collect();
        if errors.is_empty() {
            Ok(Self { waypoints, vehicle, limits: FlightLimits::default() })
        } else {
            Err(errors)
        }
    }

    /// The same mission flown within `limits`: every leg is the shortest candidate whose climb
    /// angles and altitudes stay within them (a direction outside the climb limits, or a waypoint
    /// outside the altitude limits, makes every leg through it infeasible).
    pub fn with_limits(self, limits: FlightLimits) -> Self {
        Self { limits, ..self }
    }

    /// The limits every leg keeps to.
    pub fn limits(&self) -> FlightLimits {
        self.limits
    }

    /// The waypoints, in order.
    pub fn waypoints(&self) -> &[Waypoint] {
        &self.waypoints
    }

    /// The vehicle.
    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }

    /// The problem of leg `leg` with these end directions (always valid: [`Mission::new`] checked
    /// everything that does not depend on directions).
    pub(crate) fn leg_problem(
        &self,
        leg: usize,
        from: Unit<Vector3<f64>>,
        to: Unit<Vector3<f64>>,
    ) -> Problem {
        let pose = |i: usize, direction| Pose { position: self.waypoints[i].position, direction };
        Problem::new(pose(leg, from), pose(leg + 1, to), self.vehicle)
            .expect("Mission::new checked every leg's positions")
    }
}

/// The work of one mission request: its deadline, the limits its legs keep to, and how many
/// plans it has made.
#[derive(Debug)]
pub(crate) struct Work<'a> {
    deadline: &'a Deadline,
    limits: FlightLimits,
    plans: AtomicUsize,
}

impl<'a> Work<'a> {
    pub fn new(deadline: &'a Deadline, limits: FlightLimits) -> Self {
        Self { deadline, limits, plans: AtomicUsize::new(0) }
    }

    /// The candidate a leg flies: the shortest found within the limits.
    pub fn optimal(&self, plan: &crate::solver::Plan) -> Option<crate::solver::CscType> {
        crate::path::optimal_within(plan, &self.limits)
    }

    /// Plans `problem` under the deadline (checked first, and inside the plan).
    pub fn plan(&self, problem: &Problem) -> Result<crate::solver::Plan, Stopped> {
        self.deadline.check()?;
        self.plans.fetch_add(1, Ordering::Relaxed);
        crate::solver::plan_until(problem, self.deadline)
    }

    /// The optimal length of `problem` within the limits (`None` when no candidate is).
    pub fn optimal_length(&self, problem: &Problem) -> Result<Option<f64>, Stopped> {
        let plan = self.plan(problem)?;
        Ok(self.optimal(&plan).and_then(|k| plan.path(k)).map(|p| p.length))
    }

    /// Plans made so far.
    pub fn plans(&self) -> usize {
        self.plans.load(Ordering::Relaxed)
    }
}
