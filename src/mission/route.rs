//! The shortest route through waypoints in order, with the free directions chosen.
//!
//! The method of the Dubins literature (Le Ny, Feron and Frazzoli, "On the Dubins Traveling
//! Salesman Problem", IEEE TAC 2012), in two stages:
//! 1. **Layered graph.** Each free waypoint gets candidate directions: the level directions at
//!    azimuths `2 pi k / K` (K = [`RouteOptions::azimuths`], 16 by default; azimuth 0 is +x,
//!    turning toward +y) and the direction of the chord through its neighbours (which climbs
//!    with the mission). A given direction is its waypoint's only candidate. An edge is the optimal
//!    CSC length between two candidates of consecutive waypoints, and a dynamic programme over the
//!    layers finds the best assignment in `O(n K^2)` plans (pairs whose start is unreachable are
//!    not planned).
//! 2. **Refinement.** Each free direction is improved by a pattern search in azimuth and climb
//!    angle, its neighbours held fixed (Manyam and Rathinam show that refining a middle heading
//!    beats finer uniform grids). Waypoints of even and odd index alternate, so that those refined
//!    together never share a leg; a move is taken only if it shortens the two legs it touches.
//!
//! So the route is never longer than the best one through the candidate set, which contains the
//! `K` level azimuths. A leg is the optimal candidate of one `/v1/plan`: the route's length is the
//! sum of its legs' optimal lengths, each a verified path.

use std::f64::consts::{FRAC_PI_2, TAU};

use nalgebra::{Unit, Vector3};
use rayon::prelude::*;

use super::{LegPlan, Mission, Work};
use crate::deadline::{Deadline, Stopped};
use crate::model::Problem;
use crate::solver::wind::Arrival;
use crate::solver::{CscPath, CscType, Plan};

/// How free directions are searched.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RouteOptions {
    /// Level directions per free waypoint in the layered graph (at azimuths `2 pi k / azimuths`).
    pub azimuths: usize,
    /// Whether free directions are refined after the layered graph.
    pub refine: bool,
    /// The refinement stops when its step in azimuth and climb is below this, radians.
    pub refine_tolerance: f64,
    /// Most refinement sweeps over all free waypoints.
    pub max_sweeps: usize,
    /// Most local-cost evaluations (two plans each) per waypoint and sweep.
    pub max_evaluations: usize,
}

impl Default for RouteOptions {
    fn default() -> Self {
        Self { azimuths: 16, refine: true, refine_tolerance: 1e-3, max_sweeps: 4, max_evaluations: 120 }
    }
}

/// One leg of a route: its problem and its plan, whose optimal candidate (within the mission's
/// climb limits) is the leg.
#[derive(Debug, Clone, PartialEq)]
pub struct Leg {
    /// Waypoint `from` to waypoint `from + 1`, with the route's directions there.
    pub problem: Problem,
    /// The four candidates of the leg (in a wind, air paths to their virtual goals).
    pub plan: Plan,
    /// In a wind, how each found type arrives; all `None` in still air.
    pub arrivals: [Option<Arrival>; 4],
    /// The candidate flown.
    pub flown: CscType,
}

impl Leg {
    /// The leg's path: the candidate flown.
    pub fn path(&self) -> &CscPath {
        self.plan.path(self.flown).expect("a leg flies a found candidate")
    }

    /// In a wind, how the candidate flown arrives.
    pub fn arrival(&self) -> Option<Arrival> {
        self.arrivals[self.flown.index()]
    }

    /// The problem the leg's path was planned, built and verified for: [`Leg::problem`] in still
    /// air, and in a wind the air path's, to its virtual goal.
    pub fn air_problem(&self) -> Problem {
        self.arrival().map_or(self.problem, |a| a.air_problem(&self.problem))
    }
}

/// A route through a mission's waypoints.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    /// The direction through each waypoint: given, or chosen.
    pub directions: Vec<Unit<Vector3<f64>>>,
    /// One per consecutive pair of waypoints.
    pub legs: Vec<Leg>,
    /// The legs' lengths added up, metres.
    pub length: f64,
    /// How many plans the search made, the final legs' included.
    pub plans: usize,
}

/// Why there is no route.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum RouteError {
    /// No assignment of the candidate directions gives leg `leg` (waypoint `leg` to `leg + 1`) a
    /// CSC path, given the legs before it.
    #[error("no CSC path joins waypoint {leg} to waypoint {}", leg + 1)]
    NoPath {
        /// The leg's index.
        leg: usize,
    },
    /// The deadline passed.
    #[error(transparent)]
    Stopped(#[from] Stopped),
}

/// A unit direction at `azimuth` (from +x toward +y) and `climb` (above the horizontal).
pub fn direction(azimuth: f64, climb: f64) -> Unit<Vector3<f64>> {
    let (sa, ca) = azimuth.sin_cos();
    let (sc, cc) = climb.sin_cos();
    Unit::new_normalize(Vector3::new(cc * ca, cc * sa, sc))
}

/// Azimuth and climb of a unit direction.
fn angles(d: &Unit<Vector3<f64>>) -> (f64, f64) {
    (d.y.atan2(d.x), d.z.clamp(-1.0, 1.0).asin())
}

/// The candidate directions of waypoint `i`: its given direction, or `azimuths` level ones and
/// the chord through its neighbours; with a `hint`, only the level ones within one spacing of the
/// hint's azimuth, and the chord.
fn candidates(
    mission: &Mission,
    i: usize,
    options: &RouteOptions,
    hint: Option<Unit<Vector3<f64>>>,
) -> Vec<Unit<Vector3<f64>>> {
    let waypoints = mission.waypoints();
    if let Some(d) = waypoints[i].direction {
        return vec![d];
    }
    let k = options.azimuths.max(1);
    let spacing = TAU / k as f64;
    let near_hint = |j: usize| {
        hint.is_none_or(|h| {
            let apart = (TAU * j as f64 / k as f64 - angles(&h).0).rem_euclid(TAU);
            apart.min(TAU - apart) <= spacing * (1.0 + 1e-9)
        })
    };
    let mut out: Vec<_> =
        (0..k).filter(|&j| near_hint(j)).map(|j| direction(TAU * j as f64 / k as f64, 0.0)).collect();
    let last = waypoints.len() - 1;
    // A closed tour's ends are one waypoint, between the second and the last but one.
    let (before, after) = match (mission.is_closed(), i) {
        (true, 0) => (last - 1, 1),
        (true, i) if i == last => (last - 1, 1),
        _ => (i.saturating_sub(1), (i + 1).min(last)),
    };
    // Consecutive waypoints are more than 4 r_v apart, so the chord is never zero (in a closed
    // tour of two targets it is that one leg's chord, reversed at the other end).
    let chord = waypoints[after].position - waypoints[before].position;
    out.push(Unit::new_normalize(if chord.norm() > 0.0 {
        chord
    } else {
        waypoints[1].position - waypoints[0].position
    }));
    out
}

/// Plans the shortest route through `mission` found by the layered graph and the refinement.
///
/// # Errors
/// [`RouteError::NoPath`] naming the first leg that no assignment of candidates can fly;
/// [`RouteError::Stopped`] when `deadline` passes.
pub fn route(mission: &Mission, options: &RouteOptions, deadline: &Deadline) -> Result<Route, RouteError> {
    route_near(mission, options, None, deadline)
}

/// [`route`], with each free waypoint's layered graph narrowed to the level directions within one
/// spacing of its `hints` entry (a direction found by a coarser search, as a trip's order search
/// gives), and the chord through its neighbours.
///
/// # Errors
/// As [`route`].
pub(crate) fn route_near(
    mission: &Mission,
    options: &RouteOptions,
    hints: Option<&[Unit<Vector3<f64>>]>,
    deadline: &Deadline,
) -> Result<Route, RouteError> {
    let work = Work::new(deadline, mission.limits(), mission.wind());
    let mut directions = layered_search(mission, options, hints, &work)?;
    if options.refine {
        refine(mission, options, &work, &mut directions)?;
    }
    let legs = (0..directions.len() - 1)
        .into_par_iter()
        .map(|leg| {
            let problem = mission.leg_problem(leg, directions[leg], directions[leg + 1]);
            let LegPlan { plan, arrivals } = work.plan(&problem)?;
            // The directions were chosen from these very plans: every leg has its candidate.
            let flown = work.optimal(&plan).expect("the search chose directions with a path for every leg");
            Ok(Leg { plan, arrivals, problem, flown })
        })
        .collect::<Result<Vec<_>, Stopped>>()?;
    // The directions were chosen from these very plans' lengths: every leg has its path.
    let length = legs.iter().map(|l| l.path().length).sum();
    Ok(Route { directions, legs, length, plans: work.plans() })
}

/// The best assignment of candidate directions, by dynamic programming over the layers. A closed
/// tour runs one programme per candidate of its first waypoint (its last is the same waypoint with
/// the same direction), over the same plans.
fn layered_search(
    mission: &Mission,
    options: &RouteOptions,
    hints: Option<&[Unit<Vector3<f64>>]>,
    work: &Work,
) -> Result<Vec<Unit<Vector3<f64>>>, RouteError> {
    let n = mission.waypoints().len();
    let mut layers: Vec<_> = (0..n).map(|i| candidates(mission, i, options, hints.map(|h| h[i]))).collect();
    if mission.is_closed() {
        layers[n - 1] = layers[0].clone();
    }
    let starts = layers[0].len();
    // One programme ("thread") per start candidate in a closed tour, one over all of them in an
    // open route. best[t][a]: the shortest route of thread t to candidate a of the current layer;
    // back[t][leg][b]: the candidate of waypoint `leg` on thread t's shortest route to candidate b
    // of waypoint `leg + 1`.
    let mut best: Vec<Vec<f64>> = if mission.is_closed() {
        (0..starts).map(|t| (0..starts).map(|a| if a == t { 0.0 } else { f64::INFINITY }).collect()).collect()
    } else {
        vec![vec![0.0; starts]]
    };
    let mut back: Vec<Vec<Vec<usize>>> = vec![Vec::with_capacity(n - 1); best.len()];
    for leg in 0..n - 1 {
        let (from, to) = (&layers[leg], &layers[leg + 1]);
        let reached: Vec<bool> = (0..from.len()).map(|a| best.iter().any(|b| b[a].is_finite())).collect();
        let costs = (0..from.len() * to.len())
            .into_par_iter()
            .map(|k| {
                let (a, b) = (k / to.len(), k % to.len());
                if !reached[a] {
                    return Ok(None);
                }
                work.optimal_length(&mission.leg_problem(leg, from[a], to[b]))
            })
            .collect::<Result<Vec<_>, Stopped>>()?;
        for (thread, arrows) in best.iter_mut().zip(back.iter_mut()) {
            let mut next = vec![f64::INFINITY; to.len()];
            let mut arg = vec![0; to.len()];
            for (k, cost) in costs.iter().enumerate() {
                let (a, b) = (k / to.len(), k % to.len());
                if let Some(total) = cost.map(|c| thread[a] + c)
                    && total < next[b]
                {
                    next[b] = total;
                    arg[b] = a;
                }
            }
            arrows.push(arg);
            *thread = next;
        }
        if !best.iter().flatten().any(|c| c.is_finite()) {
            return Err(RouteError::NoPath { leg });
        }
    }
    // The best end: anywhere in an open route, thread t's own start candidate in a closed tour.
    let ends: Vec<(usize, usize, f64)> = if mission.is_closed() {
        (0..starts).map(|t| (t, t, best[t][t])).collect()
    } else {
        (0..best[0].len()).map(|b| (0, b, best[0][b])).collect()
    };
    let (thread, mut choice, total) =
        ends.into_iter().min_by(|x, y| x.2.total_cmp(&y.2)).expect("a layer has candidates");
    if !total.is_finite() {
        return Err(RouteError::NoPath { leg: n - 2 });
    }
    let mut chosen = vec![layers[n - 1][choice]];
    for leg in (0..n - 1).rev() {
        choice = back[thread][leg][choice];
        chosen.push(layers[leg][choice]);
    }
    chosen.reverse();
    Ok(chosen)
}

/// The lengths of the (at most two) legs that touch waypoint `i` when it has direction `d`
/// (in a closed tour the first waypoint touches the first and the last leg); infinite where a leg
/// has no path.
fn local_cost(
    mission: &Mission,
    directions: &[Unit<Vector3<f64>>],
    i: usize,
    d: Unit<Vector3<f64>>,
    work: &Work,
) -> Result<f64, Stopped> {
    let mut cost = 0.0;
    let last = directions.len() - 1;
    // A closed tour's first waypoint is its last as well: it ends the last leg.
    if i > 0 || mission.is_closed() {
        let before = if i == 0 { last } else { i };
        cost += work
            .optimal_length(&mission.leg_problem(before - 1, directions[before - 1], d))?
            .unwrap_or(f64::INFINITY);
    }
    if i < last {
        cost += work.optimal_length(&mission.leg_problem(i, d, directions[i + 1]))?.unwrap_or(f64::INFINITY);
    }
    Ok(cost)
}

/// Pattern search of waypoint `i`'s direction with its neighbours fixed: the best of four probes
/// (azimuth and climb, each way) is taken if it is shorter, otherwise the step halves.
fn refine_one(
    mission: &Mission,
    directions: &[Unit<Vector3<f64>>],
    i: usize,
    options: &RouteOptions,
    work: &Work,
) -> Result<(Unit<Vector3<f64>>, f64), Stopped> {
    let mut current = directions[i];
    let mut cost = local_cost(mission, directions, i, current, work)?;
    let before = cost;
    // Half the spacing of the level candidates: the search starts inside the chosen cell.
    let mut step = TAU / options.azimuths.max(1) as f64 / 2.0;
    let mut evaluations = 0;
    while step >= options.refine_tolerance && evaluations + 4 <= options.max_evaluations {
        let (azimuth, climb) = angles(&current);
        let probes = [(step, 0.0), (-step, 0.0), (0.0, step), (0.0, -step)]
            .map(|(da, dc)| direction(azimuth + da, (climb + dc).clamp(-FRAC_PI_2, FRAC_PI_2)));
        let mut best: Option<(Unit<Vector3<f64>>, f64)> = None;
        for probe in probes {
            let c = local_cost(mission, directions, i, probe, work)?;
            evaluations += 1;
            if c < best.map_or(cost, |b| b.1) {
                best = Some((probe, c));
            }
        }
        match best {
            Some((probe, c)) => (current, cost) = (probe, c),
            None => step /= 2.0,
        }
    }
    Ok((current, before - cost))
}

/// Refines every free direction, alternating waypoints of even and odd index, until a sweep
/// gains less than a nanometre per metre of route or [`RouteOptions::max_sweeps`].
fn refine(
    mission: &Mission,
    options: &RouteOptions,
    work: &Work,
    directions: &mut [Unit<Vector3<f64>>],
) -> Result<(), Stopped> {
    let last = directions.len() - 1;
    // A closed tour's last waypoint is its first: refined as the first, on its own (it touches
    // the first and the last leg, which waypoints of either parity share).
    let tied = mission.is_closed() && mission.waypoints()[0].direction.is_none();
    let free: Vec<usize> = (0..directions.len())
        .filter(|&i| {
            mission.waypoints()[i].direction.is_none() && !(mission.is_closed() && (i == 0 || i == last))
        })
        .collect();
    let scale: f64 = mission.waypoints().windows(2).map(|w| (w[1].position - w[0].position).norm()).sum();
    for _ in 0..options.max_sweeps {
        let mut gained = 0.0;
        for parity in [0, 1] {
            let moves = free
                .par_iter()
                .filter(|&&i| i % 2 == parity)
                .map(|&i| refine_one(mission, directions, i, options, work).map(|(d, gain)| (i, d, gain)))
                .collect::<Result<Vec<_>, Stopped>>()?;
            for (i, d, gain) in moves {
                directions[i] = d;
                gained += gain;
            }
        }
        if tied {
            let (d, gain) = refine_one(mission, directions, 0, options, work)?;
            (directions[0], directions[last]) = (d, d);
            gained += gain;
        }
        if gained <= 1e-9 * scale {
            break;
        }
    }
    Ok(())
}
