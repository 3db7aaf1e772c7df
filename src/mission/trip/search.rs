//! The local search of a trip's order: Or-opt and 2-opt moves, each scored from the order's
//! programmes in both directions (`programmes`), so that a move costs the few pairs it changes
//! rather than the whole order; after a perturbation, only the moves near its new pairs
//! (don't-look bits).
//!
//! A pair that is not planned (beyond the full matrix) is scored by a lower bound of its costs,
//! its chord: a move whose bound beats the current score has its new pairs planned there and then,
//! and is taken when its exact score does.

use super::costs::{Costs, Edge};
use super::programmes::{Matrix, Programmes, backward, forward, free, meet, through};
use super::{TripShape, movable};
use crate::deadline::{Deadline, Stopped};

/// Whether `score` is lower than `current` by more than rounding; any finite score is better than
/// none (an order with a pair that may not be consecutive).
fn better(score: f64, current: f64) -> bool {
    if current.is_finite() { score < current - 1e-12 * current.abs() } else { score.is_finite() }
}

/// What a search found: the first move whose score beats the current one.
#[derive(Debug, Clone, Copy)]
enum Found {
    /// Reverse `order[a..=b]`.
    Reversal(usize, usize),
    /// Move `order[a..a + len]` to position `at` of what is left, reversed or not.
    Shift { a: usize, len: usize, at: usize, reversed: bool },
}

/// One search for a move: the order's programmes, its movable positions, which pairs are near,
/// and which targets are active (don't-look bits: only moves that change a pair of an active
/// target are tried).
struct Scan<'s, 'o> {
    costs: &'s Costs<'s>,
    p: &'s Programmes<'o>,
    lo: usize,
    hi: usize,
    is_near: &'s dyn Fn(usize, usize) -> bool,
    active: &'s [bool],
    /// Few targets are active: the searches start from them rather than skip the rest.
    sparse: bool,
}

impl Scan<'_, '_> {
    fn width(&self, target: usize) -> usize {
        self.costs.headings[target].len()
    }

    /// Whether the target at position `k` (when there is one) is active.
    fn touches(&self, k: usize) -> bool {
        k < self.p.ends() && self.active[self.p.at(k)]
    }

    /// Whether reversing `order[a..=b]` changes a pair of an active target at its start.
    fn starts_active(&self, a: usize) -> bool {
        (a > 0 && self.touches(a - 1)) || self.touches(a)
    }

    /// The score of reversing `order[a..=b]`, `part` being the reversed part heading to heading.
    fn reversal(&self, a: usize, b: usize, part: &Matrix) -> Result<f64, Stopped> {
        let order = self.p.order;
        let v = self.p.reach(self.costs, a.checked_sub(1), order[b])?;
        self.p.finish(self.costs, order[a], &part.carry(&v), b + 1)
    }

    /// Whether a reversal of `order[a..=b]` is worth scoring: it joins a near pair (or starts or
    /// ends the order, where it joins one pair only).
    fn reversal_near(&self, a: usize, b: usize) -> bool {
        let order = self.p.order;
        let before = a == 0 || (self.is_near)(order[a - 1], order[b]);
        let after = b + 1 == self.p.ends() || (self.is_near)(order[a], self.p.at(b + 1));
        before || after
    }

    /// The 2-opt moves that change a pair of an active target and join a near pair, from start
    /// position `from` on, each with its (bounded) score, in turn until `take` takes one.
    fn find_reversal(
        &self,
        from: usize,
        take: &mut dyn FnMut(Found, f64) -> bool,
        deadline: &Deadline,
    ) -> Result<Option<Found>, Stopped> {
        let (order, costs) = (self.p.order, self.costs);
        let mut part = Matrix::default();
        // By start: the reversed part order[b], ..., order[a] grows at its front.
        for a in from..self.hi {
            if self.sparse && !self.starts_active(a) {
                continue;
            }
            deadline.check()?;
            for b in a + 1..self.hi {
                let (first, next) = (order[b], order[b - 1]);
                let edge = costs.edge(first, next)?;
                if matches!(edge, Edge::Never) {
                    break;
                }
                if b == a + 1 {
                    part.set(edge, self.width(first), self.width(next));
                } else {
                    part.prepend(edge, self.width(first));
                }
                let active = self.starts_active(a) || self.touches(b) || self.touches(b + 1);
                if !active || !self.reversal_near(a, b) {
                    continue;
                }
                let found = Found::Reversal(a, b);
                if take(found, self.reversal(a, b, &part)?) {
                    return Ok(Some(found));
                }
            }
        }
        if !self.sparse {
            return Ok(None);
        }
        // By end, for the moves whose start is not active: the part grows at its back.
        for b in self.lo + 1..self.hi {
            if !(self.touches(b) || self.touches(b + 1)) {
                continue;
            }
            deadline.check()?;
            for a in (self.lo..b).rev() {
                let (last, next) = (order[a + 1], order[a]);
                let edge = costs.edge(last, next)?;
                if matches!(edge, Edge::Never) {
                    break;
                }
                if a + 1 == b {
                    part.set(edge, self.width(last), self.width(next));
                } else {
                    part.append(edge, self.width(next));
                }
                if self.starts_active(a) || !self.reversal_near(a, b) {
                    continue;
                }
                let found = Found::Reversal(a, b);
                if take(found, self.reversal(a, b, &part)?) {
                    return Ok(Some(found));
                }
            }
        }
        Ok(None)
    }

    /// The Or-opt moves (a part of 1 to 3 targets put elsewhere, either way round) that change a
    /// pair of an active target and join a near pair, from part length and position `from` on,
    /// each with its (bounded) score, in turn until `take` takes one. When few targets are active,
    /// only parts at or next to one are moved.
    fn find_shift(
        &self,
        from: (usize, usize),
        take: &mut dyn FnMut(Found, f64) -> bool,
        deadline: &Deadline,
    ) -> Result<Option<Found>, Stopped> {
        let (p, costs, lo, hi) = (self.p, self.costs, self.lo, self.hi);
        let order = p.order;
        let width = |t: usize| self.width(t);
        let mut segment = Vec::with_capacity(3);
        for len in from.0..=3 {
            let first_a = if len == from.0 { from.1.max(lo) } else { lo };
            for a in first_a..hi.saturating_sub(len - 1) {
                let part_active = (a > 0 && self.touches(a - 1)) || (a..=a + len).any(|k| self.touches(k));
                if self.sparse && !part_active {
                    continue;
                }
                deadline.check()?;
                for reversed in [false, true] {
                    if len == 1 && reversed {
                        continue;
                    }
                    segment.clear();
                    segment.extend_from_slice(&order[a..a + len]);
                    if reversed {
                        segment.reverse();
                    }
                    let (first, last) = (segment[0], segment[len - 1]);
                    let near_part = |x: usize| (self.is_near)(x, first) || (self.is_near)(x, last);
                    // Whether the part put between positions `x` and `y` is worth scoring.
                    let worth = |x: Option<usize>, y: usize| {
                        let at_x = x.is_some_and(|x| near_part(p.at(x)));
                        let at_y = y < p.ends() && near_part(p.at(y));
                        let active = part_active || x.is_some_and(|x| self.touches(x)) || self.touches(y);
                        active && (at_x || at_y)
                    };
                    // Later: the part goes after order[at + len - 1], for at in a + 1..=hi - len.
                    // `v`: the cost of the order up to that target with the part taken out.
                    let joined = a + len;
                    if joined < hi {
                        let mut v = p.reach(costs, a.checked_sub(1), p.at(joined))?;
                        for at in a + 1..=hi - len {
                            let x = p.at(at + len - 1);
                            if at > a + 1 {
                                let before = p.at(at + len - 2);
                                v = forward(&v, width(before), costs.edge(before, x)?, width(x));
                            }
                            if !worth(Some(at + len - 1), at + len) {
                                continue;
                            }
                            let into = forward(&v, width(x), costs.edge(x, first)?, width(first));
                            let out = through(costs, &segment, into)?;
                            let found = Found::Shift { a, len, at, reversed };
                            if take(found, p.finish(costs, last, &out, at + len)?) {
                                return Ok(Some(found));
                            }
                        }
                    }
                    // Earlier: the part goes before order[at], for at in lo..a. `w`: the cost from
                    // order[at] on to the end with the part taken out.
                    if a > lo {
                        let mut w = if joined == p.ends() {
                            free(width(order[a - 1]))
                        } else {
                            let next = p.at(joined);
                            let edge = costs.edge(order[a - 1], next)?;
                            backward(width(order[a - 1]), edge, width(next), &p.behind[joined])
                        };
                        for at in (lo..a).rev() {
                            if at < a - 1 {
                                let edge = costs.edge(order[at], order[at + 1])?;
                                w = backward(width(order[at]), edge, width(order[at + 1]), &w);
                            }
                            if !worth(at.checked_sub(1), at) {
                                continue;
                            }
                            let into = p.reach(costs, at.checked_sub(1), first)?;
                            let out = through(costs, &segment, into)?;
                            let edge = costs.edge(last, order[at])?;
                            let score = meet(
                                &forward(&out, width(last), edge, width(order[at])),
                                &w,
                                width(order[at]),
                            );
                            let found = Found::Shift { a, len, at, reversed };
                            if take(found, score) {
                                return Ok(Some(found));
                            }
                        }
                    }
                }
            }
        }
        Ok(None)
    }
}

/// `order` with its segment `a..a + len` moved to position `at` of what is left (reversed if
/// asked), written into `out`.
pub(super) fn moved(order: &[usize], a: usize, len: usize, at: usize, reversed: bool, out: &mut Vec<usize>) {
    out.clear();
    let segment = &order[a..a + len];
    let put = |out: &mut Vec<usize>| {
        if reversed {
            out.extend(segment.iter().rev());
        } else {
            out.extend_from_slice(segment);
        }
    };
    for (k, &x) in order[..a].iter().chain(&order[a + len..]).enumerate() {
        if k == at {
            put(out);
        }
        out.push(x);
    }
    if at == order.len() - len {
        put(out);
    }
}

/// The targets of the pairs `new` has and `old` has not, either way round (a closed order's
/// return included).
pub(super) fn new_pairs(old: &[usize], new: &[usize], closed: bool) -> Vec<usize> {
    let n = old.len();
    let mut next = vec![usize::MAX; n];
    let legs = if closed { n } else { n - 1 };
    for k in 0..legs {
        next[old[k]] = old[(k + 1) % n];
    }
    let mut out = Vec::new();
    for k in 0..legs {
        let (x, y) = (new[k], new[(k + 1) % n]);
        if next[x] != y && next[y] != x {
            out.extend([x, y]);
        }
    }
    out
}

/// How far from a changed pair the search looks again: a change moves the best headings of the
/// targets near it in the order too, so the targets within this many positions of one whose pair
/// changed are active in the next pass.
const REACH: usize = 4;

/// The targets of `order` within [`REACH`] positions of one of `targets`.
fn around(order: &[usize], targets: &[usize]) -> Vec<usize> {
    let n = order.len();
    let mut out = Vec::new();
    for (k, t) in order.iter().enumerate() {
        if targets.contains(t) {
            out.extend(order[k.saturating_sub(REACH)..(k + REACH + 1).min(n)].iter().copied());
        }
    }
    out
}

/// Local search of `order` within the movable positions: the 2-opt and then the Or-opt moves next
/// to a near neighbour (either of its new pairs) are tried in turn, each taken when it lowers the
/// score, pass after pass until a pass takes none, or the deadline. The first pass tries the moves
/// that change a pair of a target near one in `touched` (every target when `None`), each later
/// pass those of the targets near one whose pairs the pass before changed (don't-look bits, within
/// [`REACH`] positions). A closed order's moves
/// are scored with its first target's heading held at the one its best programme has (the first
/// target never moves); when the passes are over that heading is chosen again, and if it changed,
/// the passes start again with every target. Returns the order's full score.
pub(super) fn improve(
    costs: &Costs,
    order: &mut [usize],
    shape: &TripShape,
    near: &[Vec<usize>],
    touched: Option<&[usize]>,
    deadline: &Deadline,
) -> Result<f64, Stopped> {
    let closed = shape.roundtrip;
    let (lo, hi) = movable(order.len(), shape);
    let n = order.len();
    let mut near_pairs = vec![false; n * n];
    for (a, list) in near.iter().enumerate() {
        for &b in list {
            (near_pairs[a * n + b], near_pairs[b * n + a]) = (true, true);
        }
    }
    let is_near = |a: usize, b: usize| near_pairs[a * n + b];
    let mut candidate = Vec::with_capacity(n);
    costs.plan_order(order, closed)?;
    let mut held = None;
    let mut touched = touched;
    for _ in 0..4 {
        let start = if closed { Some(costs.best_start(order)?) } else { None };
        if held.is_some() && start == held {
            // The passes with this heading held found every move they could.
            break;
        }
        held = start;
        let mut active = vec![touched.is_none(); n];
        for t in touched.take().map(|t| around(order, t)).into_iter().flatten() {
            active[t] = true;
        }
        let mut current = costs.chain(order, closed, start)?;
        let mut moved_any = false;
        loop {
            let sparse = 4 * active.iter().filter(|&&a| a).count() < n;
            let mut changed = vec![false; n];
            let mut improved = false;
            // Each search resumes where its last move was found.
            let (mut reversal_from, mut shift_from) = (lo, (1, lo));
            loop {
                let p = Programmes::new(costs, order, closed, start)?;
                let scan = Scan { costs, p: &p, lo, hi, is_near: &is_near, active: &active, sparse };
                let mut take = |_: Found, score: f64| better(score, current);
                let found = match reversal_from < hi {
                    true => scan.find_reversal(reversal_from, &mut take, deadline)?,
                    false => None,
                };
                let found = match found {
                    Some(found) => Some(found),
                    None => {
                        reversal_from = hi;
                        scan.find_shift(shift_from, &mut take, deadline)?
                    }
                };
                let Some(found) = found else { break };
                candidate.clear();
                match found {
                    Found::Reversal(a, b) => {
                        candidate.extend_from_slice(order);
                        candidate[a..=b].reverse();
                        reversal_from = a;
                    }
                    Found::Shift { a, len, at, reversed } => {
                        moved(order, a, len, at, reversed, &mut candidate);
                        shift_from = (len, a);
                    }
                }
                // Its pairs planned (those scored by their bound), the move is taken when its
                // exact score is lower; otherwise the search goes on past it (at once when
                // nothing new was planned, as the move would be found again).
                let planned = costs.plan_order(&candidate, closed)?;
                let score = costs.chain(&candidate, closed, start)?;
                if better(score, current) {
                    for t in around(&candidate, &new_pairs(order, &candidate, closed)) {
                        (changed[t], active[t]) = (true, true);
                    }
                    order.copy_from_slice(&candidate);
                    (current, improved) = (score, true);
                } else if planned == 0 {
                    match found {
                        Found::Reversal(a, _) => reversal_from = a + 1,
                        Found::Shift { a, len, .. } => shift_from = (len, a + 1),
                    }
                }
            }
            if !improved {
                break;
            }
            moved_any = true;
            active = changed;
        }
        if !closed || !moved_any {
            break;
        }
    }
    costs.score(order, closed)
}

#[cfg(test)]
mod tests {
    use std::sync::atomic::Ordering;

    use nalgebra::{Unit, Vector3};

    use super::*;
    use crate::mission::{Waypoint, Work};
    use crate::model::{FlightLimits, Vehicle};

    /// Ten targets on a jittered grid about 5 r_v apart, two of them within 4 r_v of each other
    /// (a pair that may never be consecutive), one with a given direction.
    fn targets(vehicle: &Vehicle) -> Vec<Waypoint> {
        let r = vehicle.vertical_radius();
        let mut state = 7u64;
        let mut next = move || {
            state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut out: Vec<Waypoint> = (0..9)
            .map(|i| Waypoint {
                position: Vector3::new(
                    (i % 3) as f64 * 5.0 * r + next() * r,
                    (i / 3) as f64 * 5.0 * r + next() * r,
                    next() * r,
                ),
                direction: None,
            })
            .collect();
        out.push(Waypoint {
            position: out[4].position + Vector3::new(2.0 * r, 0.5 * r, 0.0),
            direction: None,
        });
        out[2].direction = Some(Unit::new_normalize(Vector3::new(0.3, -1.0, 0.2)));
        out
    }

    /// Every move's score from the programmes against [`Costs::chain`] of the moved order: equal
    /// to rounding where every pair of the moved order is planned, and never above it where some
    /// were scored by their bound (after which they are planned and the moved order scored).
    fn check_every_move(costs: &Costs, order: &[usize], shape: &TripShape) -> usize {
        let closed = shape.roundtrip;
        let start = closed.then(|| costs.best_start(order).unwrap());
        let p = Programmes::new(costs, order, closed, start).unwrap();
        let exact = costs.chain(order, closed, start).unwrap();
        assert!(
            (p.score(costs) - exact).abs() <= 1e-9 * exact,
            "order {order:?}: {} against {exact}",
            p.score(costs)
        );
        let (lo, hi) = movable(order.len(), shape);
        let mut moves = Vec::new();
        let mut all = |found: Found, score: f64| {
            moves.push((found, score));
            false
        };
        let deadline = Deadline::never();
        let active = vec![true; order.len()];
        let scan = Scan { costs, p: &p, lo, hi, is_near: &|_, _| true, active: &active, sparse: false };
        scan.find_reversal(lo, &mut all, &deadline).unwrap();
        scan.find_shift((1, lo), &mut all, &deadline).unwrap();
        // Which moved orders have a pair scored by its bound, all decided before any is planned.
        let moved_orders: Vec<(Found, f64, Vec<usize>, bool)> = moves
            .iter()
            .map(|&(found, score)| {
                let mut candidate = Vec::new();
                match found {
                    Found::Reversal(a, b) => {
                        candidate.extend_from_slice(order);
                        candidate[a..=b].reverse();
                    }
                    Found::Shift { a, len, at, reversed } => {
                        moved(order, a, len, at, reversed, &mut candidate)
                    }
                }
                let n = candidate.len();
                let legs = if closed { n } else { n - 1 };
                let bounded = (0..legs).any(|k| {
                    let (i, j) = (candidate[k], candidate[(k + 1) % n]);
                    costs.valid[i * n + j] && costs.pair(i, j).unwrap().is_none()
                });
                (found, score, candidate, bounded)
            })
            .collect();
        for (found, score, candidate, bounded) in &moved_orders {
            costs.plan_order(candidate, closed).unwrap();
            let truth = costs.chain(candidate, closed, start).unwrap();
            let what =
                format!("order {order:?}, move {found:?} to {candidate:?}: score {score}, chain {truth}");
            if *bounded {
                assert!(*score <= truth * (1.0 + 1e-12), "{what}: a bounded score above the exact one");
            } else if truth.is_finite() {
                assert!((score - truth).abs() <= 1e-9 * truth, "{what}");
            } else {
                assert!(score.is_infinite(), "{what}");
            }
        }
        moves.len()
    }

    #[test]
    fn a_move_scores_as_the_programme_over_its_order() {
        let vehicle = Vehicle::from_performance(15.0, 1.2002, 9.81).unwrap();
        let targets = targets(&vehicle);
        let deadline = Deadline::never();
        let shapes = [
            TripShape { roundtrip: true, start_first: true, end_last: false },
            TripShape { roundtrip: false, start_first: false, end_last: false },
            TripShape { roundtrip: false, start_first: true, end_last: false },
            TripShape { roundtrip: false, start_first: true, end_last: true },
        ];
        let orders = [vec![0, 1, 2, 3, 4, 5, 6, 7, 8, 9], vec![0, 4, 8, 1, 9, 6, 3, 2, 7, 5]];
        for reversible in [true, false] {
            for planned_only in [false, true] {
                for shape in &shapes {
                    let work = Work::new(&deadline, FlightLimits::default(), None);
                    let costs = Costs::new(&targets, vehicle, 4, reversible, work);
                    if planned_only {
                        // Only the first order's pairs and those of target 0: the rest by bound.
                        costs.plan_order(&orders[0], true).unwrap();
                        costs
                            .plan_pairs(&(1..10).flat_map(|j| [(0, j), (j, 0)]).collect::<Vec<_>>())
                            .unwrap();
                        costs.planned_only.store(true, Ordering::Relaxed);
                    }
                    for order in &orders {
                        let moves = check_every_move(&costs, order, shape);
                        assert!(moves > 100, "{shape:?}: {moves} moves");
                    }
                }
            }
        }
    }
}
