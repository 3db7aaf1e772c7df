//! Trips: the visiting order and the free directions chosen together (a 3D Dubins travelling
//! salesman problem, in a wind when there is one).
//!
//! A trip is a route through its targets in an order the search chooses: its answer is always
//! [`route`] of the chosen order, so every leg is a verified plan and the free directions are
//! chosen and refined as a route's are. The search, in three stages:
//! 1. **Headings and pair costs.** Each free target gets level headings at `K` azimuths (16 for
//!    small trips, 4 for larger ones, 8 in a wind; a given direction is its target's only
//!    heading). The cost of a pair of targets is the `K x K` matrix of optimal lengths (in a wind,
//!    air lengths, so times) between their headings, planned when first needed and kept. Targets
//!    within `4 r_v` of each other are never consecutive.
//! 2. **Orders.** An order is scored by the dynamic programme over the headings of its targets
//!    (a route's layered graph without the chord and the refinement): closed tours run one
//!    programme per heading of their first target. Up to [`TripOptions::exact_up_to`] targets,
//!    every order is scored. Beyond, local search from the input order and from a nearest-
//!    neighbour order: segment moves of 1 to 3 targets (Or-opt, either way round) and segment
//!    reversals (2-opt), tried where one of the pairs they make joins near neighbours, so order
//!    and headings move together. A move is scored from the order's programmes in both
//!    directions, in the few pairs it changes rather than the whole order (`search`). Beyond
//!    [`TripOptions::full_matrix_up_to`] targets, a pair not planned yet is scored by its chord, a
//!    lower bound of its costs, and planned when a move through it could win. Then
//!    perturbations (a double bridge of the best order, improved again from the targets near its
//!    new pairs), a fixed number for the trip's size ([`TripOptions::kick_budget`]), with fixed
//!    seeds: up to the full matrix in two chains side by side, one from each start's optimum.
//! 3. **Routes.** The input order and the best orders get the full route search, and the
//!    shortest route is the trip: so a trip is never longer than the route through its targets in
//!    input order with the same ends. For small trips, orders are routed best score first while
//!    their score is within [`TripOptions::exact_margin`] of the best route so far (a route is
//!    never longer than its order's score, and the refinement gains less than that margin on the
//!    missions measured), at most [`TripOptions::exact_routes`] ([`TripOptions::wind_routes`] in
//!    a wind); for larger trips the best order found is routed, its layered graph narrowed to the
//!    level directions next to the headings the order search chose and its refinement to
//!    [`TripOptions::route_sweeps`] sweeps (the later sweeps of a route gain little: at most
//!    8e-6 of the length over 60 trips of 20 targets).
//!
//! The search stops at a share of the deadline ([`TripOptions::search_share`]) with the best
//! order found so far and routes it in the rest; [`Trip::complete`] says whether it ran to its end.

mod costs;
mod programmes;
mod search;

use std::sync::atomic::Ordering;
use std::time::Instant;

use costs::{Costs, MAX_HEADINGS};
use search::{improve, new_pairs};

use super::route::route_near;
use super::{Mission, Route, RouteError, RouteOptions, Waypoint, Work};
use crate::deadline::{Deadline, Stopped};
use crate::model::{FlightLimits, Vehicle, Wind};

/// Where a trip starts and ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TripShape {
    /// The tour returns to its first target, with the same direction.
    pub roundtrip: bool,
    /// The trip starts at target 0 (otherwise at any target; a roundtrip's start does not change
    /// its length, so it starts at target 0).
    pub start_first: bool,
    /// An open trip ends at the last target (otherwise at any; ignored for a roundtrip).
    pub end_last: bool,
}

/// How the search runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TripOptions {
    /// Level headings per free target in the order search, beyond `exact_up_to` targets.
    pub headings: usize,
    /// Refinement sweeps of a large trip's route (its layered graph narrowed to the order
    /// search's headings); small trips and the request's own order get the route's default.
    pub route_sweeps: usize,
    /// Level headings per free target up to `exact_up_to` targets.
    pub small_headings: usize,
    /// Up to this many targets every order is scored.
    pub exact_up_to: usize,
    /// Small trips: orders are routed, best score first, while their score is within this
    /// fraction of the best route found so far.
    pub exact_margin: f64,
    /// Small trips: at most this many orders get the full route search.
    pub exact_routes: usize,
    /// In a wind, where every plan is ten to twenty still-air plans: level headings per free target
    /// in the order search, and at most this many orders routed.
    pub wind_headings: usize,
    /// See [`TripOptions::wind_headings`].
    pub wind_routes: usize,
    /// Moves are tried next to this many nearest neighbours of each target.
    pub neighbours: usize,
    /// Up to this many targets every pair's costs are planned ahead of the search, in parallel;
    /// beyond, those of near neighbours (the rest when the search first needs them).
    pub full_matrix_up_to: usize,
    /// Perturbations of the best order after the first local optimum: this many divided by the
    /// number of targets (a perturbation's local search grows with it), within `min_kicks` and
    /// `max_kicks`.
    pub kick_budget: usize,
    /// See [`TripOptions::kick_budget`].
    pub min_kicks: usize,
    /// See [`TripOptions::kick_budget`].
    pub max_kicks: usize,
    /// The share of the time left to the deadline the order search may take.
    pub search_share: f64,
}

impl Default for TripOptions {
    fn default() -> Self {
        Self {
            headings: 4,
            route_sweeps: 1,
            small_headings: 16,
            exact_up_to: 7,
            exact_margin: 0.07,
            exact_routes: 24,
            wind_headings: 8,
            wind_routes: 3,
            neighbours: 10,
            full_matrix_up_to: 30,
            kick_budget: 2000,
            min_kicks: 20,
            max_kicks: 80,
            search_share: 0.6,
        }
    }
}

/// A trip: the order, the route through the targets in that order, and that route's mission.
#[derive(Debug, Clone, PartialEq)]
pub struct Trip {
    /// Target indices in visiting order (a roundtrip's return to `order[0]` is not repeated).
    pub order: Vec<usize>,
    /// The mission in visiting order (closed for a roundtrip), as a route request would give it.
    pub mission: Mission,
    /// The route through it.
    pub route: Route,
    /// Whether the search ran to its end; `false` when the deadline cut it short and the trip is
    /// the best found by then.
    pub complete: bool,
    /// How many still-air plans the search and its routes made.
    pub plans: usize,
}

/// Why there is no trip.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TripError {
    /// No order joins every consecutive pair of targets with a path: these targets are those of
    /// the legs that have none in the best order found.
    #[error("no order of the targets gives every leg a CSC path (targets {targets:?})")]
    NoOrder {
        /// The targets of the legs without a path, in increasing order.
        targets: Vec<usize>,
    },
    /// The deadline passed before any trip was found.
    #[error(transparent)]
    Stopped(#[from] Stopped),
}

/// The movable positions of an order of `n` targets: `lo..hi`.
fn movable(n: usize, shape: &TripShape) -> (usize, usize) {
    let lo = usize::from(shape.roundtrip || shape.start_first);
    let hi = if !shape.roundtrip && shape.end_last { n - 1 } else { n };
    (lo, hi)
}

/// The order that starts at target 0 and goes on to the nearest target that may follow, keeping
/// the last target last when it must be (the local search moves the start when it is free).
fn nearest_neighbour_order(costs: &Costs, shape: &TripShape) -> Vec<usize> {
    let n = costs.n();
    let (lo, hi) = movable(n, shape);
    let mut order: Vec<usize> = (0..n).collect();
    let distance = |a: usize, b: usize| (costs.targets[a].position - costs.targets[b].position).norm();
    for k in lo.max(1)..hi {
        let from = order[k - 1];
        let valid = |j: usize| costs.valid[from * n + j];
        let pick = (k..hi)
            .min_by(|&a, &b| {
                (!valid(order[a]), distance(from, order[a]))
                    .partial_cmp(&(!valid(order[b]), distance(from, order[b])))
                    .expect("finite distances")
            })
            .expect("a position left");
        order.swap(k, pick);
    }
    order
}

/// A small pseudo-random generator (SplitMix64) for the perturbations: fixed seed, so a trip is
/// the same for the same request.
struct SplitMix(u64);

impl SplitMix {
    fn below(&mut self, n: usize) -> usize {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) % n as u64) as usize
    }
}

/// The perturbation chains' seeds.
const SEEDS: [u64; 2] = [0x7269_7073, 0x6b69_636b];

/// The best of scored orders (the first of equal ones).
fn best_of(orders: Vec<(f64, Vec<usize>)>) -> Option<(f64, Vec<usize>)> {
    orders.into_iter().reduce(|best, o| if o.0 < best.0 { o } else { best })
}

/// `kicks` perturbations of the best order so far, from `(score, order)`, a local optimum: each a
/// double bridge (the movable part cut in four, its middle two swapped) improved again from the
/// targets near its new pairs, and kept when it beats the best. Returns the best order, and
/// whether the deadline stopped the chain.
fn perturb(
    costs: &Costs,
    (score, order): (f64, Vec<usize>),
    kicks: usize,
    seed: u64,
    shape: &TripShape,
    near: &[Vec<usize>],
    deadline: &Deadline,
) -> ((f64, Vec<usize>), Result<(), Stopped>) {
    let (mut best_score, mut best_order) = (score, order);
    let (lo, hi) = movable(best_order.len(), shape);
    // A double bridge needs a movable part of at least 8 targets.
    let kicks = if hi - lo < 8 { 0 } else { kicks };
    let mut rng = SplitMix(seed);
    for _ in 0..kicks {
        let mut cuts = [
            lo + 1 + rng.below(hi - lo - 1),
            lo + 1 + rng.below(hi - lo - 1),
            lo + 1 + rng.below(hi - lo - 1),
        ];
        cuts.sort_unstable();
        let [p, q, r] = cuts;
        if p == q || q == r {
            continue;
        }
        let mut order: Vec<usize> = best_order[..p].to_vec();
        order.extend_from_slice(&best_order[q..r]);
        order.extend_from_slice(&best_order[p..q]);
        order.extend_from_slice(&best_order[r..]);
        let touched = new_pairs(&best_order, &order, shape.roundtrip);
        match improve(costs, &mut order, shape, near, Some(&touched), deadline) {
            Ok(score) if score < best_score => (best_score, best_order) = (score, order),
            Ok(_) => {}
            Err(stopped) => return ((best_score, best_order), Err(stopped)),
        }
    }
    ((best_score, best_order), Ok(()))
}

/// Every order of the movable positions, scored, best first.
fn every_order(costs: &Costs, shape: &TripShape) -> Result<Vec<(f64, Vec<usize>)>, Stopped> {
    let n = costs.n();
    let (lo, hi) = movable(n, shape);
    let mut order: Vec<usize> = (0..n).collect();
    let mut out = Vec::new();
    // Heap's algorithm over order[lo..hi].
    let m = hi - lo;
    let mut c = vec![0; m];
    out.push((costs.score(&order, shape.roundtrip)?, order.clone()));
    let mut i = 0;
    while i < m {
        if c[i] < i {
            if i % 2 == 0 {
                order.swap(lo, lo + i);
            } else {
                order.swap(lo + c[i], lo + i);
            }
            out.push((costs.score(&order, shape.roundtrip)?, order.clone()));
            c[i] += 1;
            i = 0;
        } else {
            c[i] = 0;
            i += 1;
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(out)
}

/// The mission of `targets` visited in `order`: closed for a roundtrip. `None` when a consecutive
/// pair is too close or too far to be a leg.
fn mission_of(
    targets: &[Waypoint],
    order: &[usize],
    vehicle: Vehicle,
    limits: FlightLimits,
    wind: Option<Wind>,
    roundtrip: bool,
) -> Option<Mission> {
    let mut waypoints: Vec<Waypoint> = order.iter().map(|&i| targets[i]).collect();
    if roundtrip {
        waypoints.push(targets[order[0]]);
    }
    let mission = Mission::new(waypoints, vehicle).ok()?.with_limits(limits).with_wind(wind);
    Some(if roundtrip { mission.closed() } else { mission })
}

/// A deadline a `share` of the way from now to `deadline`, cancelled with it.
fn share_of(deadline: &Deadline, share: f64) -> Deadline {
    match deadline.remaining() {
        Some(left) => deadline.sooner(Instant::now() + left.mul_f64(share)),
        None => deadline.clone(),
    }
}

/// The best trip through `targets` found by the search above.
///
/// The order search takes [`TripOptions::search_share`] of the time left to `deadline` (when it
/// has one); the routes take the rest.
///
/// # Errors
/// [`TripError::NoOrder`] when no order the search found gives every leg a path;
/// [`TripError::Stopped`] when the deadline passes before any trip is routed.
pub fn trip(
    targets: &[Waypoint],
    vehicle: Vehicle,
    limits: FlightLimits,
    wind: Option<Wind>,
    shape: TripShape,
    options: &TripOptions,
    deadline: &Deadline,
) -> Result<Trip, TripError> {
    let n = targets.len();
    let small = n <= options.exact_up_to;
    let search_deadline = share_of(deadline, options.search_share);
    let work = Work::new(&search_deadline, limits, wind);
    let headings = match (wind, small) {
        (Some(_), _) => options.wind_headings,
        (None, true) => options.small_headings,
        (None, false) => options.headings,
    };
    let routes = if wind.is_some() { options.wind_routes } else { options.exact_routes };
    let reversible = wind.is_none() && limits.climb.is_none_or(|c| c.symmetric());
    let costs = Costs::new(targets, vehicle, headings.clamp(1, MAX_HEADINGS), reversible, work);
    let near = costs.nearest(options.neighbours.max(1));
    let identity: Vec<usize> = (0..n).collect();
    // The orders to route, with their scores, best first (the input order is routed as well).
    let mut chosen: Vec<(f64, Vec<usize>)> = Vec::new();
    let mut complete = true;
    let searched: Result<(), Stopped> = (|| {
        if small {
            let all: Vec<(usize, usize)> = (0..n * n).map(|k| (k / n, k % n)).collect();
            costs.plan_pairs(&all)?;
            let scored = every_order(&costs, &shape)?;
            chosen.extend(scored.into_iter().take_while(|(s, _)| s.is_finite()).take(routes));
            return Ok(());
        }
        // Every pair of a trip of up to `full_matrix_up_to` targets (the search reaches most of them
        // anyway, and planned together they use every core); the near ones' of a larger one.
        let pairs: Vec<(usize, usize)> = if n <= options.full_matrix_up_to {
            (0..n * n).map(|k| (k / n, k % n)).collect()
        } else {
            (0..n).flat_map(|i| near[i].iter().flat_map(move |&j| [(i, j), (j, i)])).collect()
        };
        let starts = [nearest_neighbour_order(&costs, &shape), identity.clone()];
        let mut pairs = pairs;
        // The start orders' own pairs too, so that both have a score to improve on.
        for order in &starts {
            let legs = if shape.roundtrip { n } else { n - 1 };
            pairs.extend(
                (0..legs).flat_map(|k| [(order[k], order[(k + 1) % n]), (order[(k + 1) % n], order[k])]),
            );
        }
        pairs.sort_unstable();
        pairs.dedup();
        costs.plan_pairs(&pairs)?;
        // Beyond the full matrix, the pairs not planned yet are scored by their chord.
        costs.planned_only.store(n > options.full_matrix_up_to, Ordering::Relaxed);
        // Each start's local optimum.
        let mut optima: Vec<(f64, Vec<usize>)> = Vec::with_capacity(starts.len());
        for start in starts {
            let mut order = start;
            let improved = improve(&costs, &mut order, &shape, &near, None, &search_deadline);
            // When stopped, the order as it stands is at least as good as the start.
            let score = improved.as_ref().copied().or_else(|_| costs.score(&order, shape.roundtrip));
            optima.push((score.unwrap_or(f64::INFINITY), order));
            if let Err(stopped) = improved {
                chosen.extend(best_of(optima));
                return Err(stopped);
            }
        }
        // The perturbations. When every pair is planned ahead, the chains change nothing they
        // share: two run side by side, one from each start's optimum, half of the perturbations
        // each. Beyond, a chain plans pairs that another would then see, and what it saw would
        // depend on timing: one chain, from the better optimum, so that a trip is the same for
        // the same request.
        let kicks =
            (options.kick_budget / n).clamp(options.min_kicks, options.max_kicks.max(options.min_kicks));
        let parallel = n <= options.full_matrix_up_to;
        let per_chain = if parallel { kicks.div_ceil(2) } else { kicks };
        let chain = |seed: u64, (score, order): (f64, Vec<usize>)| {
            perturb(&costs, (score, order), per_chain, seed, &shape, &near, &search_deadline)
        };
        let (found, stopped) = if parallel {
            let mut optima = optima.into_iter();
            let (first, second) = (optima.next().expect("two starts"), optima.next().expect("two starts"));
            let (first, second) = rayon::join(|| chain(SEEDS[0], first), || chain(SEEDS[1], second));
            (best_of(vec![first.0, second.0]), first.1.and(second.1))
        } else {
            let (found, stopped) = chain(SEEDS[0], best_of(optima).expect("two starts"));
            (Some(found), stopped)
        };
        chosen.extend(found);
        stopped
    })();
    if searched.is_err() {
        complete = false;
    }
    // The routes, on the whole deadline: the chosen orders best first, those of a small trip while
    // their score is within the margin of the best route so far (a route is never longer than its
    // order's score, and its refinement rarely gains more); then the input order, unless even its
    // straight lines are longer than the best route (a leg is never shorter than its chord; in a
    // wind, an air length `L` has `L >= |D| - |w| L / V`).
    chosen.retain(|(_, order)| *order != identity);
    let legs = if shape.roundtrip { n } else { n - 1 };
    let straight: f64 = (0..legs).map(|k| costs.chord_bound(k, (k + 1) % n)).sum();
    let orders = chosen.into_iter().map(|(score, order)| (score, order, false));
    let orders = orders.chain(std::iter::once((f64::NEG_INFINITY, identity, true)));
    let mut best: Option<(Route, Mission, Vec<usize>)> = None;
    let mut no_path: Option<Vec<usize>> = None;
    let mut plans = costs.work.plans();
    for (score, order, input) in orders {
        let length = best.as_ref().map_or(f64::INFINITY, |b| b.0.length);
        if (input && straight >= length) || (!input && small && score > length * (1.0 + options.exact_margin))
        {
            continue;
        }
        let Some(mission) = mission_of(targets, &order, vehicle, limits, wind, shape.roundtrip) else {
            continue;
        };
        // A large trip's order is routed with its layered graph narrowed to the order search's
        // headings and fewer refinement sweeps (the input order, and every order of a small trip,
        // gets the full route search).
        let hints = if small || input {
            None
        } else {
            costs.best_headings(&order, shape.roundtrip).ok().flatten().map(|h| {
                let mut d: Vec<_> = order.iter().zip(&h).map(|(&t, &k)| costs.headings[t][k]).collect();
                if shape.roundtrip {
                    d.push(d[0]);
                }
                d
            })
        };
        let sweeps = if hints.is_some() { options.route_sweeps } else { RouteOptions::default().max_sweeps };
        let route_options = RouteOptions { max_sweeps: sweeps, ..RouteOptions::default() };
        match route_near(&mission, &route_options, hints.as_deref(), deadline) {
            Ok(r) => {
                plans += r.plans;
                if best.as_ref().is_none_or(|b| r.length < b.0.length) {
                    best = Some((r, mission, order));
                }
            }
            Err(RouteError::NoPath { leg }) => {
                let at = |k: usize| order[k % order.len()];
                no_path.get_or_insert_with(|| vec![at(leg), at(leg + 1)]);
            }
            Err(RouteError::Stopped(s)) => {
                if best.is_none() {
                    return Err(TripError::Stopped(s));
                }
                complete = false;
                break;
            }
        }
    }
    match best {
        Some((route, mission, order)) => Ok(Trip { order, mission, route, complete, plans }),
        None => {
            let mut targets = no_path.unwrap_or_else(|| unorderable(&costs));
            targets.sort_unstable();
            targets.dedup();
            Err(TripError::NoOrder { targets })
        }
    }
}

/// The targets that crowd the others out: those within `4 r_v` of another target.
fn unorderable(costs: &Costs) -> Vec<usize> {
    let n = costs.n();
    (0..n).filter(|&i| (0..n).any(|j| j != i && !costs.valid[i * n + j])).collect()
}
