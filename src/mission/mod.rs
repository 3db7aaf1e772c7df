//! Missions: routes through many waypoints, and tables of pair costs. Both are compositions of
//! [`crate::solver::plan`], never a second solver.
//!
//! - [`route`]: the shortest route through waypoints in order, choosing the directions the caller
//!   left free (a layered graph over candidate headings, then a local refinement).
//! - [`table`]: the optimal CSC length between every ordered pair of poses, for a mission planner
//!   that orders its targets itself.
//! - [`trip`]: the order of a set of targets and their free directions chosen together, routed.
//!
//! Pure and synchronous, like the solver; the work is parallel over plans with rayon (on the pool
//! the caller runs it in) and checks a [`Deadline`] between plans.

pub mod route;
pub mod table;
pub mod trip;

use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::{Unit, Vector3};

use crate::deadline::{Deadline, Stopped};
use crate::model::{End, FlightLimits, ModelError, Pose, Problem, Vehicle, Wind};
use crate::solver::wind::{Arrival, plan_in_wind};
use crate::solver::{CscType, Plan};

pub use route::{Leg, Route, RouteError, RouteOptions, route};
pub use table::{Table, table, table_of};
pub use trip::{Trip, TripError, TripOptions, TripShape, trip};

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
    wind: Option<Wind>,
    closed: bool,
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
            Ok(Self { waypoints, vehicle, limits: FlightLimits::default(), wind: None, closed: false })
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

    /// The same mission flown through `wind`: every leg is then the minimum-time candidate
    /// ([`plan_in_wind`]), and the route's length, the sum of its legs' air lengths, is the
    /// airspeed times its duration, so the shortest route is the fastest.
    pub fn with_wind(self, wind: Option<Wind>) -> Self {
        Self { wind, ..self }
    }

    /// The wind every leg is flown through (`None`: still air).
    pub fn wind(&self) -> Option<Wind> {
        self.wind
    }

    /// The same mission as a closed tour: its last waypoint is its first again, flown with the same
    /// direction, so a free first direction is chosen once for both ends.
    ///
    /// # Panics
    /// If the last waypoint is not the first (a caller's error, not a request's).
    pub fn closed(self) -> Self {
        assert_eq!(self.waypoints.first(), self.waypoints.last(), "a closed mission ends where it starts");
        Self { closed: true, ..self }
    }

    /// Whether the last waypoint is the first again, with the same direction.
    pub fn is_closed(&self) -> bool {
        self.closed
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

/// The candidates of one leg: a still-air plan, or in a wind the minimum-time candidates (air
/// paths, each to its own virtual goal) and how each arrives.
#[derive(Debug, Clone, PartialEq)]
pub struct LegPlan {
    /// The four candidates; in a wind, air paths whose length is the airspeed times the duration.
    pub plan: Plan,
    /// In a wind, the arrival of each found type (CSC1..CSC4); all `None` in still air.
    pub arrivals: [Option<Arrival>; 4],
}

/// The work of one mission request: its deadline, the limits its legs keep to, the wind they are
/// flown through, and how many still-air plans it has made.
#[derive(Debug)]
pub(crate) struct Work<'a> {
    deadline: &'a Deadline,
    limits: FlightLimits,
    wind: Option<Wind>,
    plans: AtomicUsize,
}

impl<'a> Work<'a> {
    pub fn new(deadline: &'a Deadline, limits: FlightLimits, wind: Option<Wind>) -> Self {
        Self { deadline, limits, wind, plans: AtomicUsize::new(0) }
    }

    /// The candidate a leg flies: the shortest (in a wind, the fastest) found within the limits,
    /// altitudes over the ground.
    pub fn optimal(&self, plan: &Plan) -> Option<CscType> {
        let drift = self.wind.map_or(0.0, |w| w.velocity().z / w.airspeed());
        crate::path::optimal_within_drifting(plan, &self.limits, drift)
    }

    /// Plans `problem` under the deadline (checked first, and inside the plan): in a wind, its
    /// minimum-time candidates.
    pub fn plan(&self, problem: &Problem) -> Result<LegPlan, Stopped> {
        self.deadline.check()?;
        match &self.wind {
            None => {
                self.plans.fetch_add(1, Ordering::Relaxed);
                let plan = crate::solver::plan_until(problem, self.deadline)?;
                Ok(LegPlan { plan, arrivals: [None; 4] })
            }
            Some(wind) => {
                let in_wind = plan_in_wind(problem, wind, self.deadline)?;
                self.plans.fetch_add(in_wind.plans, Ordering::Relaxed);
                Ok(LegPlan { plan: in_wind.plan, arrivals: in_wind.arrivals })
            }
        }
    }

    /// The optimal length of `problem` within the limits (`None` when no candidate is); in a wind,
    /// the air length, the airspeed times the flight time.
    pub fn optimal_length(&self, problem: &Problem) -> Result<Option<f64>, Stopped> {
        let leg = self.plan(problem)?;
        Ok(self.optimal(&leg.plan).and_then(|k| leg.plan.path(k)).map(|p| p.length))
    }

    /// Plans made so far.
    pub fn plans(&self) -> usize {
        self.plans.load(Ordering::Relaxed)
    }
}
