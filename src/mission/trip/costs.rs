//! A trip's search state: each target's headings, and the cost matrices between the headings of
//! pairs of targets, planned when first needed (or ahead, in parallel) and kept; and the dynamic
//! programme that scores an order over them.

use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, Ordering};

use nalgebra::{Unit, Vector3};
use rayon::prelude::*;

use super::super::route::direction;
use super::super::{Waypoint, Work, any_direction};
use crate::deadline::Stopped;
use crate::model::{Problem, Vehicle};

/// Most headings a target may have in the order search (the programme's vectors live on the
/// stack).
pub(super) const MAX_HEADINGS: usize = 16;

/// The cost of a pair of targets to the local search.
#[derive(Debug, Clone, Copy)]
pub(super) enum Edge<'c> {
    /// The lengths between their headings, row-major in the first target's.
    Costs(&'c [f64]),
    /// Not planned: a lower bound of every entry.
    Bound(f64),
    /// The pair may not be consecutive.
    Never,
}

/// A trip's search state: the targets, their headings, and the pair costs planned so far.
pub(super) struct Costs<'a> {
    pub(super) targets: &'a [Waypoint],
    pub(super) vehicle: Vehicle,
    pub(super) headings: Vec<Vec<Unit<Vector3<f64>>>>,
    /// `pairs[i * n + j]`: the lengths between the headings of `i` and `j`, row-major in `i`'s.
    pub(super) pairs: Vec<OnceLock<Vec<f64>>>,
    /// Whether `i` and `j` may be consecutive (farther apart than `4 r_v`, within range).
    pub(super) valid: Vec<bool>,
    /// Whether a path flown backwards is as good as forwards (still air, climb limits symmetric):
    /// then the cost from heading `a` of `i` to heading `b` of `j` is the cost from the opposite
    /// of `b` at `j` to the opposite of `a` at `i`, and free pairs are planned one way only.
    pub(super) reversible: bool,
    /// The number of level headings (opposite headings are half of it apart when it is even).
    pub(super) level: usize,
    /// Whether pairs not planned yet are left unplanned when first needed (the local search of a
    /// large trip scores them by their chord and plans those of the moves that could win).
    pub(super) planned_only: AtomicBool,
    pub(super) work: Work<'a>,
}

impl<'a> Costs<'a> {
    pub(super) fn new(
        targets: &'a [Waypoint],
        vehicle: Vehicle,
        headings: usize,
        reversible: bool,
        work: Work<'a>,
    ) -> Self {
        let n = targets.len();
        let level: Vec<_> = (0..headings)
            .map(|k| direction(std::f64::consts::TAU * k as f64 / headings as f64, 0.0))
            .collect();
        let headings: Vec<Vec<_>> =
            targets.iter().map(|t| t.direction.map_or_else(|| level.clone(), |d| vec![d])).collect();
        let valid = (0..n * n)
            .map(|k| {
                let (i, j) = (k / n, k % n);
                i != j
                    && Problem::new(
                        any_direction(targets[i].position),
                        any_direction(targets[j].position),
                        vehicle,
                    )
                    .is_ok()
            })
            .collect();
        let level = level.len();
        let reversible = reversible && level.is_multiple_of(2);
        let pairs = (0..n * n).map(|_| OnceLock::new()).collect();
        Self {
            targets,
            vehicle,
            headings,
            pairs,
            valid,
            reversible,
            level,
            planned_only: AtomicBool::new(false),
            work,
        }
    }

    pub(super) fn n(&self) -> usize {
        self.targets.len()
    }

    /// The cost matrix from `i` to `j` (planned now if it was not yet, unless only planned pairs
    /// count); `None` for a pair that may not be consecutive, or is not planned and only planned
    /// pairs count.
    pub(super) fn pair(&self, i: usize, j: usize) -> Result<Option<&[f64]>, Stopped> {
        self.costs_of(i, j, !self.planned_only.load(Ordering::Relaxed))
    }

    /// The cost of the pair from `i` to `j` for the local search: its matrix when it is planned
    /// (or may be planned now), otherwise a lower bound of every entry.
    pub(super) fn edge(&self, i: usize, j: usize) -> Result<Edge<'_>, Stopped> {
        if !self.valid[i * self.n() + j] {
            return Ok(Edge::Never);
        }
        Ok(match self.pair(i, j)? {
            Some(costs) => Edge::Costs(costs),
            None => Edge::Bound(self.chord_bound(i, j)),
        })
    }

    /// A lower bound of every cost from `i` to `j`: no path is shorter than its chord, and in a
    /// wind an air length `L` has `L >= |D| - |w| L / V`.
    pub(super) fn chord_bound(&self, i: usize, j: usize) -> f64 {
        let shrink = self.work.wind.map_or(1.0, |w| w.airspeed() / (w.airspeed() + w.velocity().norm()));
        (self.targets[j].position - self.targets[i].position).norm() * shrink
    }

    /// Plans every consecutive pair of `order` (back to its first target when `closed`) that is
    /// not planned yet, in parallel, whether or not only planned pairs count; returns how many.
    pub(super) fn plan_order(&self, order: &[usize], closed: bool) -> Result<usize, Stopped> {
        let n = order.len();
        let legs = if closed { n } else { n - 1 };
        let pairs: Vec<(usize, usize)> = (0..legs)
            .map(|k| (order[k], order[(k + 1) % n]))
            .filter(|&(i, j)| self.valid[i * self.n() + j] && self.pairs[i * self.n() + j].get().is_none())
            .collect();
        pairs.par_iter().try_for_each(|&(i, j)| self.costs_of(i, j, true).map(|_| ()))?;
        Ok(pairs.len())
    }

    /// The cost matrix from `i` to `j`: kept, mirrored from the reverse pair when that is kept,
    /// or planned now when `plan` says so.
    fn costs_of(&self, i: usize, j: usize, plan: bool) -> Result<Option<&[f64]>, Stopped> {
        let k = i * self.n() + j;
        if !self.valid[k] {
            return Ok(None);
        }
        if let Some(costs) = self.pairs[k].get() {
            return Ok(Some(costs));
        }
        if self.mirrored(i, j) {
            let h = self.level;
            let Some(back) = self.costs_of(j, i, plan)? else { return Ok(None) };
            let opposite = |a: usize| (a + h / 2) % h;
            let costs = (0..h * h).map(|k| back[opposite(k % h) * h + opposite(k / h)]).collect();
            return Ok(Some(self.pairs[k].get_or_init(|| costs)));
        }
        if !plan {
            return Ok(None);
        }
        let (from, to) = (&self.headings[i], &self.headings[j]);
        let mut costs = Vec::with_capacity(from.len() * to.len());
        for a in from {
            for b in to {
                let pose =
                    |t: usize, d| crate::model::Pose { position: self.targets[t].position, direction: d };
                let problem = Problem::new(pose(i, *a), pose(j, *b), self.vehicle).expect("a valid pair");
                costs.push(self.work.optimal_length(&problem)?.unwrap_or(f64::INFINITY));
            }
        }
        Ok(Some(self.pairs[k].get_or_init(|| costs)))
    }

    /// Whether the costs from `i` to `j` are those from `j` to `i` reversed: both targets free in
    /// a reversible trip, and `i` the later one.
    pub(super) fn mirrored(&self, i: usize, j: usize) -> bool {
        let free = |t: usize| self.targets[t].direction.is_none();
        self.reversible && i > j && free(i) && free(j)
    }

    /// Plans the pairs `(i, j)` in parallel ahead of the search (the mirrored ones after, from
    /// their reverses).
    pub(super) fn plan_pairs(&self, pairs: &[(usize, usize)]) -> Result<(), Stopped> {
        let (mirrored, planned): (Vec<_>, Vec<_>) = pairs.iter().partition(|&&(i, j)| self.mirrored(i, j));
        planned.par_iter().try_for_each(|&(i, j)| self.costs_of(i, j, true).map(|_| ()))?;
        mirrored.iter().try_for_each(|&(i, j)| self.costs_of(i, j, true).map(|_| ()))
    }

    /// The score of visiting `order`: the least total cost over the targets' headings, by dynamic
    /// programming (infinite when a consecutive pair may not be consecutive or has no path). A
    /// `closed` order returns to its first target with the same heading: one programme per
    /// heading of that target.
    pub(super) fn score(&self, order: &[usize], closed: bool) -> Result<f64, Stopped> {
        if closed { self.best_closed(order).map(|(score, _)| score) } else { self.chain(order, false, None) }
    }

    /// The heading of a closed order's first target in its best programme.
    pub(super) fn best_start(&self, order: &[usize]) -> Result<usize, Stopped> {
        self.best_closed(order).map(|(_, start)| start)
    }

    /// A closed order's best programme over the headings of its first target: its score, and the
    /// first heading that gives it.
    fn best_closed(&self, order: &[usize]) -> Result<(f64, usize), Stopped> {
        let mut best = (f64::INFINITY, 0);
        for start in 0..self.headings[order[0]].len() {
            let score = self.chain(order, true, Some(start))?;
            if score < best.0 {
                best = (score, start);
            }
        }
        Ok(best)
    }

    /// One dynamic programme over `order`'s headings: from heading `start` of its first target
    /// (every heading when `None`), and for a `closed` order back to that same heading.
    pub(super) fn chain(&self, order: &[usize], closed: bool, start: Option<usize>) -> Result<f64, Stopped> {
        let mut best = [f64::INFINITY; MAX_HEADINGS];
        let mut width = self.headings[order[0]].len();
        match start {
            Some(h) => best[h] = 0.0,
            None => best[..width].fill(0.0),
        }
        let legs = order.len() - usize::from(!closed);
        for k in 0..legs {
            let (i, j) = (order[k], order[(k + 1) % order.len()]);
            let Some(costs) = self.pair(i, j)? else { return Ok(f64::INFINITY) };
            let next_width = self.headings[j].len();
            let mut next = [f64::INFINITY; MAX_HEADINGS];
            for (a, &so_far) in best[..width].iter().enumerate() {
                if !so_far.is_finite() {
                    continue;
                }
                let row = &costs[a * next_width..(a + 1) * next_width];
                for (slot, cost) in next[..next_width].iter_mut().zip(row) {
                    *slot = slot.min(so_far + cost);
                }
            }
            (best, width) = (next, next_width);
        }
        Ok(match (closed, start) {
            (true, Some(h)) => best[h],
            _ => best[..width].iter().copied().fold(f64::INFINITY, f64::min),
        })
    }

    /// The headings (indices into each target's) of `order`'s best programme, one per target of
    /// the order: for a `closed` order the programme from its first target's best heading back to
    /// it. `None` when the order has no finite score.
    pub(super) fn best_headings(&self, order: &[usize], closed: bool) -> Result<Option<Vec<usize>>, Stopped> {
        let n = order.len();
        let start = if closed { Some(self.best_start(order)?) } else { None };
        let width = |k: usize| self.headings[order[k % n]].len();
        let mut best = [f64::INFINITY; MAX_HEADINGS];
        match start {
            Some(h) => best[h] = 0.0,
            None => best[..width(0)].fill(0.0),
        }
        // back[k][b]: the heading of order[k] on the best way to heading b of the next target.
        let legs = if closed { n } else { n - 1 };
        let mut back = Vec::with_capacity(legs);
        for k in 0..legs {
            let Some(costs) = self.pair(order[k], order[(k + 1) % n])? else { return Ok(None) };
            let (from, to) = (width(k), width(k + 1));
            let mut next = [f64::INFINITY; MAX_HEADINGS];
            let mut arg = [0; MAX_HEADINGS];
            for a in 0..from {
                for b in 0..to {
                    let total = best[a] + costs[a * to + b];
                    if total < next[b] {
                        (next[b], arg[b]) = (total, a);
                    }
                }
            }
            back.push(arg);
            best = next;
        }
        let mut h = match start {
            Some(h) => h,
            None => (0..width(n - 1)).min_by(|&a, &b| best[a].total_cmp(&best[b])).expect("a heading"),
        };
        if !best[h].is_finite() {
            return Ok(None);
        }
        let mut out = vec![0; n];
        for k in (0..legs).rev() {
            out[(k + 1) % n] = h;
            h = back[k][h];
        }
        out[0] = h;
        Ok(Some(out))
    }

    /// Each target's nearest other targets that may follow it, by distance.
    pub(super) fn nearest(&self, count: usize) -> Vec<Vec<usize>> {
        let n = self.n();
        (0..n)
            .map(|i| {
                let mut others: Vec<usize> = (0..n).filter(|&j| self.valid[i * n + j]).collect();
                let distance = |j: usize| (self.targets[j].position - self.targets[i].position).norm();
                others.sort_by(|&a, &b| distance(a).total_cmp(&distance(b)));
                others.truncate(count);
                others
            })
            .collect()
    }
}
