//! A trip order's dynamic programme kept in both directions, so that a move of the local search
//! is scored in the few pairs it changes rather than over the whole order.
//!
//! For the current order the forward programme gives, at every position, the least cost of the
//! order's beginning up to each heading of its target, and the backward one the least cost from
//! each heading on to the end. A move keeps a beginning and an end of the order, so its score is
//! the forward vector before it, carried over the pairs it makes (and the part between them, in
//! its new direction), met with the backward vector after it: the same dynamic programme as
//! [`Costs::chain`] over the new order, as computed by it to rounding. A reversal carries a
//! heading-to-heading matrix of the reversed part along as the part grows.

use super::costs::{Costs, Edge, MAX_HEADINGS};
use crate::deadline::Stopped;

/// Costs of reaching (or leaving) each heading of one target.
pub(super) type Vector = [f64; MAX_HEADINGS];

const UNREACHED: Vector = [f64::INFINITY; MAX_HEADINGS];

/// Every heading reached at no cost (the free start or the free end of an open order).
pub(super) fn free(width: usize) -> Vector {
    let mut v = UNREACHED;
    v[..width].fill(0.0);
    v
}

/// The least cost of `v` (over `width` headings).
pub(super) fn least(v: &Vector, width: usize) -> f64 {
    v[..width].iter().copied().fold(f64::INFINITY, f64::min)
}

/// The least cost of the whole order through one target: its forward and backward costs met.
pub(super) fn meet(v: &Vector, w: &Vector, width: usize) -> f64 {
    v[..width].iter().zip(&w[..width]).map(|(a, b)| a + b).fold(f64::INFINITY, f64::min)
}

/// `v` over the `from` headings of a pair, carried forward over the pair to its `to` headings.
pub(super) fn forward(v: &Vector, from: usize, edge: Edge, to: usize) -> Vector {
    let mut next = UNREACHED;
    match edge {
        Edge::Never => {}
        Edge::Bound(bound) => next[..to].fill(least(v, from) + bound),
        Edge::Costs(costs) => {
            for (a, &so_far) in v[..from].iter().enumerate() {
                if !so_far.is_finite() {
                    continue;
                }
                for (slot, cost) in next[..to].iter_mut().zip(&costs[a * to..(a + 1) * to]) {
                    *slot = slot.min(so_far + cost);
                }
            }
        }
    }
    next
}

/// `w` over the `to` headings of a pair, carried back over the pair to its `from` headings.
pub(super) fn backward(from: usize, edge: Edge, to: usize, w: &Vector) -> Vector {
    let mut next = UNREACHED;
    match edge {
        Edge::Never => {}
        Edge::Bound(bound) => next[..from].fill(least(w, to) + bound),
        Edge::Costs(costs) => {
            for (a, slot) in next[..from].iter_mut().enumerate() {
                let row = &costs[a * to..(a + 1) * to];
                *slot = row.iter().zip(&w[..to]).map(|(c, x)| c + x).fold(f64::INFINITY, f64::min);
            }
        }
    }
    next
}

/// A heading-to-heading matrix of least costs through a part of an order, row-major, with room
/// to grow the part without allocating.
#[derive(Default)]
pub(super) struct Matrix {
    cells: Vec<f64>,
    spare: Vec<f64>,
    rows: usize,
    columns: usize,
}

impl Matrix {
    /// The matrix of one pair.
    pub(super) fn set(&mut self, edge: Edge, rows: usize, columns: usize) {
        self.cells.clear();
        match edge {
            Edge::Costs(costs) => self.cells.extend_from_slice(costs),
            Edge::Bound(bound) => self.cells.resize(rows * columns, bound),
            Edge::Never => self.cells.resize(rows * columns, f64::INFINITY),
        }
        (self.rows, self.columns) = (rows, columns);
    }

    /// Puts the pair `edge` (from `rows` headings to this matrix's rows) in front of the part.
    pub(super) fn prepend(&mut self, edge: Edge, rows: usize) {
        let (inner, columns) = (self.rows, self.columns);
        self.spare.clear();
        self.spare.resize(rows * columns, f64::INFINITY);
        for (h, out) in self.spare.chunks_exact_mut(columns).enumerate() {
            for k in 0..inner {
                let cost = match edge {
                    Edge::Costs(costs) => costs[h * inner + k],
                    Edge::Bound(bound) => bound,
                    Edge::Never => f64::INFINITY,
                };
                if !cost.is_finite() {
                    continue;
                }
                let row = &self.cells[k * columns..(k + 1) * columns];
                for (slot, x) in out.iter_mut().zip(row) {
                    *slot = slot.min(cost + x);
                }
            }
        }
        std::mem::swap(&mut self.cells, &mut self.spare);
        self.rows = rows;
    }

    /// Puts the pair `edge` (from this matrix's columns to `columns` headings) behind the part.
    pub(super) fn append(&mut self, edge: Edge, columns: usize) {
        let (rows, inner) = (self.rows, self.columns);
        self.spare.clear();
        self.spare.resize(rows * columns, f64::INFINITY);
        for (h, out) in self.spare.chunks_exact_mut(columns).enumerate() {
            for (k, &so_far) in self.cells[h * inner..(h + 1) * inner].iter().enumerate() {
                if !so_far.is_finite() {
                    continue;
                }
                match edge {
                    Edge::Costs(costs) => {
                        for (slot, cost) in out.iter_mut().zip(&costs[k * columns..(k + 1) * columns]) {
                            *slot = slot.min(so_far + cost);
                        }
                    }
                    Edge::Bound(bound) => out.iter_mut().for_each(|slot| *slot = slot.min(so_far + bound)),
                    Edge::Never => {}
                }
            }
        }
        std::mem::swap(&mut self.cells, &mut self.spare);
        self.columns = columns;
    }

    /// `v` over the rows carried through the matrix to its columns.
    pub(super) fn carry(&self, v: &Vector) -> Vector {
        let mut next = UNREACHED;
        for (a, &so_far) in v[..self.rows].iter().enumerate() {
            if !so_far.is_finite() {
                continue;
            }
            let row = &self.cells[a * self.columns..(a + 1) * self.columns];
            for (slot, x) in next[..self.columns].iter_mut().zip(row) {
                *slot = slot.min(so_far + x);
            }
        }
        next
    }
}

/// An order with its programmes in both directions. Positions run over the order and, when it is
/// closed, once more over its first target at the end (the return): `at(k)` is the target there.
pub(super) struct Programmes<'o> {
    pub(super) order: &'o [usize],
    /// `ahead[k]`: the least cost from the start to each heading of `at(k)`, for `k < n`.
    pub(super) ahead: Vec<Vector>,
    /// `behind[k]`: the least cost from each heading of `at(k)` to the end, for every position.
    pub(super) behind: Vec<Vector>,
}

impl<'o> Programmes<'o> {
    /// Both programmes of `order`: a closed one from heading `start` of its first target and back
    /// to it, an open one from and to any heading.
    pub(super) fn new(
        costs: &Costs,
        order: &'o [usize],
        closed: bool,
        start: Option<usize>,
    ) -> Result<Self, Stopped> {
        let n = order.len();
        let width = |k: usize| costs.headings[order[k % n]].len();
        let ends = if closed { n + 1 } else { n };
        let mut ahead = Vec::with_capacity(n);
        ahead.push(match start {
            Some(h) => {
                let mut v = UNREACHED;
                v[h] = 0.0;
                v
            }
            None => free(width(0)),
        });
        for k in 1..n {
            let edge = costs.edge(order[k - 1], order[k])?;
            ahead.push(forward(&ahead[k - 1], width(k - 1), edge, width(k)));
        }
        let mut behind = vec![UNREACHED; ends];
        behind[ends - 1] = match start {
            Some(h) if closed => {
                let mut v = UNREACHED;
                v[h] = 0.0;
                v
            }
            _ => free(width(ends - 1)),
        };
        for k in (0..ends - 1).rev() {
            let edge = costs.edge(order[k], order[(k + 1) % n])?;
            behind[k] = backward(width(k), edge, width(k + 1), &behind[k + 1]);
        }
        Ok(Self { order, ahead, behind })
    }

    /// The number of positions (the order's length, and one more for a closed order's return).
    pub(super) fn ends(&self) -> usize {
        self.behind.len()
    }

    /// The target at position `k`.
    pub(super) fn at(&self, k: usize) -> usize {
        self.order[k % self.order.len()]
    }

    /// The order's score.
    #[cfg(test)]
    pub(super) fn score(&self, costs: &Costs) -> f64 {
        meet(&self.ahead[0], &self.behind[0], costs.headings[self.order[0]].len())
    }

    /// The cost of reaching each heading of `target` when it follows the order's position `k`
    /// (`None`: `target` starts the order).
    pub(super) fn reach(&self, costs: &Costs, k: Option<usize>, target: usize) -> Result<Vector, Stopped> {
        let width = costs.headings[target].len();
        Ok(match k {
            None => free(width),
            Some(k) => {
                let from = self.at(k);
                forward(&self.ahead[k], costs.headings[from].len(), costs.edge(from, target)?, width)
            }
        })
    }

    /// The least cost of the order from `v` (over the headings of `target`) when `target` is
    /// followed by position `k` and the rest of the order (`k == ends`: `target` ends it).
    pub(super) fn finish(&self, costs: &Costs, target: usize, v: &Vector, k: usize) -> Result<f64, Stopped> {
        let width = costs.headings[target].len();
        if k == self.ends() {
            return Ok(least(v, width));
        }
        let next = self.at(k);
        let w = costs.headings[next].len();
        Ok(meet(&forward(v, width, costs.edge(target, next)?, w), &self.behind[k], w))
    }
}

/// `v` over the headings of `segment[0]` carried through `segment`, in its order.
pub(super) fn through(costs: &Costs, segment: &[usize], v: Vector) -> Result<Vector, Stopped> {
    let mut v = v;
    for pair in segment.windows(2) {
        let width = |t: usize| costs.headings[t].len();
        v = forward(&v, width(pair[0]), costs.edge(pair[0], pair[1])?, width(pair[1]));
    }
    Ok(v)
}
