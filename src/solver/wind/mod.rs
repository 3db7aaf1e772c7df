//! Minimum-time paths in a uniform wind, composed of still-air plans (never a second closure
//! solver).
//!
//! Relative to the air mass nothing changes in a uniform wind `w`: the vehicle flies a CSC path
//! `q(s)` with the same radius law, and over the ground it is at `p(t) = X0 + q(V t) + w t`.
//! Arriving at the goal `Xf` at time `T` with its direction means that the air path ends at the
//! virtual goal `Xf - w T`, with the goal's direction, and is `V T` long. For one type let `L(T)`
//! be its shortest root's length to the virtual goal and `F(T) = L(T) - V T`. An arrival of the
//! type at `T` is a root of length `V T`, whichever of its roots: every one has `V T >= L(T)`, so
//! none comes before `F` first reaches zero or below, and at a zero the shortest path itself
//! arrives. Where `F` is continuous up to its first zero, that zero is the type's minimum time.
//! Where it jumps below zero instead (a root appears already past its zero), the longer root
//! carried from before may still arrive before `F`'s next zero: that arrival is the earlier one.
//!
//! The search ([`plan_in_wind`]):
//! 1. the bracket: `L(T) >= |Xf - X0 - w T| >= |Xf - X0| - |w| T`, so `F > 0` for
//!    `T < |Xf - X0| / (V + |w|)`; each arc turns at most once around a circle of radius at most
//!    `r_v` and the straight is at most `|D| + 4 r_v`, so `L(T) <= |Xf - X0 - w T| + (4 pi + 4) r_v`
//!    and `F < 0` beyond `(|Xf - X0| + (4 pi + 4) r_v) / (V - |w|)`, wherever the type exists;
//! 2. a scan of equally spaced `T` over the bracket, [`SCAN_STEPS`] intervals or as many as keep
//!    the virtual goal within [`GOAL_STEP`] `r_v` of the last scanned `T`'s ([`scan_steps`]),
//!    going up in `T` for all four types at once and stopping once every type has its first
//!    zero. It starts at the last step below `t_min`, where the straight line to the virtual goal
//!    takes `T` itself at `V` (`F > 0` up to there). A `T` whose virtual goal is within `4 r_v`
//!    of the start is planned as any other ([`Problem::virtual_goal`]): the existence condition
//!    is the client's poses', not the virtual goal's, and there a type may have roots or none
//!    (only verified roots count, as everywhere; a tailwind on a short leg brings the virtual
//!    goal that close before any type arrives). There the arcs are most of a path and its roots
//!    change many times faster with the virtual goal than a long leg's: a step over which the
//!    virtual goal comes within [`CLOSE_DISTANCE`] `r_v` of the start is cut into
//!    [`CLOSE_SUBDIVISION`] scanned `T`, planned in full every [`CLOSE_FULL_EVERY`] of them (the
//!    `T` between a step's ends are skipped while no type still searched has a root to follow).
//!    Every [`FULL_EVERY`]-th scanned `T` is a full still-air plan, which
//!    keeps all the roots it finds; at the `T` between, those roots are carried by continuation
//!    ([`Carried`]: one Newton polish each, no seeding, from a seed on the line through the
//!    branch's last two roots), and each type's `F` is that of its shortest carried root. A `T`
//!    where a type still searched loses its carried root is planned in full;
//! 3. for each type, the first pair of consecutive scanned `T` where the type exists at both and
//!    `F` falls from positive to zero or below is refined by the Illinois method (regula falsi
//!    that halves a stale end's value) until the bracket is below `1e-13 T`, along the branch of
//!    the root at the pair's first `T`, carried (each seed on the line through the bracket's
//!    roots). The zero is then checked: no root of the type carried at the scanned `T` on either
//!    side may be shorter there (it may have arrived first), and the carried root's own path,
//!    polished once more, built and verified as a plan's roots are ([`Carried::path`]), must
//!    arrive (`|F| <= ` [`JUMP_TOLERANCE`] `V T`): it is the candidate. The fastest type's zero
//!    (the candidate routes, tables and trips fly) is confirmed by a full plan there as well: its
//!    shortest path of the type must be that root (the lengths within [`SAME_ROOT`]), and that
//!    plan's path is the candidate. Where that branch leaves the type by the pair's second `T`
//!    (an arc passing a half turn, so the root is another type's) or does not get there, it may
//!    reach zero before its edge: the edge is looked for as where a type vanishes (below), and
//!    so it is in the scan of full plans before the refinement by full plans, whose shortest
//!    root of the type can change sign more than once between the pair (regula falsi need not
//!    find the first).
//!    Where the type vanishes between two scanned `T` after a positive `F` (its root disappears,
//!    or the virtual goal comes onto the start), `F` may reach zero just before: the
//!    edge is bisected along the carried branch ([`EDGE_STEPS`] steps) for a `T` with `F <= 0`,
//!    refined and confirmed as above; where there is none, the full plan at the last `T` before
//!    the edge must have that root as its type's shortest. Where the type appears between two
//!    scanned `T` already past its zero (absent at the first, `F <= 0` at the second), `F` may be
//!    positive just after it appears: the edge is bisected along the second `T`'s root carried
//!    back, for a `T` with `F > 0`, and the zero between refined and confirmed as above (in the
//!    scan of full plans at every `T` as well). Where `F` is positive at both but the type's
//!    shortest root may have changed branch between them (the carried branch of the first did
//!    not reach the second, or `F` rose at a full plan, which along a branch it seldom does: `L`
//!    changes at about the virtual goal's speed `|w| < V`), the first one's branch may have
//!    reached zero before it ended: its edge is bisected as where a type vanishes;
//! 4. a converged bracket whose `|F|` is still above [`JUMP_TOLERANCE`] `V T` straddles a jump of
//!    `L` (a root that appears, disappears or changes branch), not a zero: the scan goes on past it.
//!
//! Continuation cannot see a root that appears between full plans. So wherever its answer could
//! differ from full plans at every scanned `T`, the search starts again with full plans at every
//! `T` and refines by full plans, each zero confirmed by a full plan ([`WindPlan::fell_back`]):
//! when the carried branch does not change sign where the shortest root does (a shorter root took
//! over), leaves its type, does not converge, is not confirmed (a carried root shorter at its
//! zero, or the fastest type's full plan has another shortest), or, before an edge, is not the
//! last plan's shortest; and when a full plan finds a type past its zero that the carried roots
//! did not have. On the 100 bench cases (`plan/wind_mean`) one search falls back, and every
//! duration is the full plans' to `1.9e-13`. `examples/wind_stress all 100` finds no miss and no
//! later arrival with continuation (and 2 arrivals by a longer root, before `F`'s first zero),
//! and 1 later arrival with full plans at every `T`, which cannot see a change of branch that
//! the carried roots show.
//!
//! What it guarantees: each type's returned time is a zero of a continuous branch of its roots'
//! lengths less `V T` to `1e-12 V T`, with a verified path of the type that arrives then; no root
//! of the type carried at the scanned `T` beside it is shorter there; the fastest type's path is
//! the full plan's shortest of the type there; and no earlier sign change of `F` between scanned
//! `T` exists. What it does not: a zero between two scanned `T` where `F` is positive at both and
//! no sign of a change of branch between them (it touched zero and rose again within one step),
//! one closer than `2^-24` of a step to where the type or its branch vanishes or appears, one of
//! a root that appeared and vanished again between two full plans, or, for a type other than the
//! fastest, one of a root that appeared since the last full plan and arrived first (1 of the
//! 15 600 type-cases of `examples/wind_stress all 300`).

use nalgebra::Vector3;

mod grid;

use grid::Scanned;
pub use grid::{
    CLOSE_DISTANCE, CLOSE_FULL_EVERY, CLOSE_SUBDIVISION, FULL_EVERY, GOAL_STEP, MAX_SCAN_STEPS, SCAN_STEPS,
    scan_steps,
};

use super::continuation::{Carried, Target};
use super::{Candidate, CscPath, CscType, NoSolution, Plan, Roots, plan_until, plan_with_roots_until};
use crate::deadline::{Deadline, Stopped};
use crate::model::{Pose, Problem, Wind};

/// Bisections of the edge where a type vanishes after a positive `F` ([`plan_in_wind`], step 3).
pub const EDGE_STEPS: usize = 24;

/// `|F|` at a converged bracket above this times `V T` is a jump of `L`, not a zero.
pub const JUMP_TOLERANCE: f64 = 1e-7;

/// A carried root and a full plan's shortest of the same type are the same root when their
/// lengths agree to this, relatively (roots converge to `1e-12`; distinct roots of a type differ
/// by far more).
const SAME_ROOT: f64 = 1e-9;

/// How a type arrives in the wind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arrival {
    /// Flight time, seconds: the air path's length over the airspeed.
    pub duration: f64,
    /// Where the air path ends, in the air mass's frame (the ground frame at `t = 0`):
    /// `goal - w * duration`.
    pub virtual_goal: Vector3<f64>,
    /// Distance of the ground end (the air path's own end, evaluated on its final arc, moved by
    /// `w * duration`) from the goal, metres.
    pub ground_position_error: f64,
}

impl Arrival {
    /// The air path's own problem: from `problem`'s start to this virtual goal, with the goal's
    /// direction (what the air path was planned, built and verified for).
    pub fn air_problem(&self, problem: &Problem) -> Problem {
        let goal = Pose { position: self.virtual_goal, direction: problem.goal().direction };
        Problem::virtual_goal(*problem.start(), goal, *problem.vehicle()).expect("the search planned it")
    }
}

/// The four minimum-time candidates in a wind: the air paths as a [`Plan`] (each to its own
/// virtual goal; `optimal` is the shortest, so the fastest) and how each found type arrives.
#[derive(Debug, Clone, PartialEq)]
pub struct WindPlan {
    /// The air paths, CSC1..CSC4; a type with no first zero of `F` is
    /// [`NoSolution::NoArrival`].
    pub plan: Plan,
    /// The arrival of each found type, CSC1..CSC4.
    pub arrivals: [Option<Arrival>; 4],
    /// Still-air plans made.
    pub plans: usize,
    /// Roots carried to another `T` by continuation (each one Newton polish, no seeding).
    pub carried: usize,
    /// Whether the search fell back to full plans at every `T` (the module's steps without
    /// continuation).
    pub fell_back: bool,
}

/// Each type's first zero of `F`, as its `T` and the path there.
type Zeros = [Option<(f64, CscPath)>; 4];

/// The minimum-time candidates of `problem` (its goal over the ground) in `wind`, under
/// `deadline`, as the module describes.
///
/// # Errors
/// [`Stopped`] when the deadline passes.
pub fn plan_in_wind(problem: &Problem, wind: &Wind, deadline: &Deadline) -> Result<WindPlan, Stopped> {
    let (v, w) = (wind.airspeed(), wind.velocity());
    let mut search =
        Search { problem, v, w, deadline, plans: 0, carried: 0, known: Vec::new(), carrying: true };
    let carried = match search.scan(true)? {
        Some(found) => search.confirm_fastest(found)?,
        None => None,
    };
    let (mut found, fell_back) = match carried {
        Some(found) => (found, false),
        None => (search.scan(false)?.expect("a scan of full plans always ends"), true),
    };
    let goal = problem.goal().position;
    let mut arrivals = [None; 4];
    let candidates = CscType::ALL.map(|kind| match found[kind.index()].take() {
        Some((t, path)) => {
            let duration = path.length / v;
            let end = path.final_arc.pose_at(path.final_arc.length).0;
            let ground = end + w * duration;
            arrivals[kind.index()] = Some(Arrival {
                duration,
                virtual_goal: goal - w * t,
                ground_position_error: (ground - goal).norm(),
            });
            Candidate::Found(path)
        }
        None => Candidate::NotFound(kind, NoSolution::NoArrival),
    });
    let optimal = candidates
        .iter()
        .filter_map(Candidate::path)
        .min_by(|a, b| a.length.total_cmp(&b.length))
        .map(|p| p.kind);
    let Search { plans, carried, .. } = search;
    Ok(WindPlan { plan: Plan { candidates, optimal }, arrivals, plans, carried, fell_back })
}

/// Whether roots of one type `length` and `other` long are the same root ([`SAME_ROOT`]).
fn same_root(length: f64, other: f64) -> bool {
    (length - other).abs() <= SAME_ROOT * other
}

/// The shortest path of each type of `plan`.
fn shortest(plan: &Plan) -> [Option<CscPath>; 4] {
    CscType::ALL.map(|kind| plan.path(kind).copied())
}

/// One wind search: the problem, the airspeed `v`, the wind `w`, and what it has cost.
struct Search<'a> {
    problem: &'a Problem,
    v: f64,
    w: Vector3<f64>,
    deadline: &'a Deadline,
    plans: usize,
    carried: usize,
    /// The roots being carried at the last two scanned `T` (every root of the last full plan
    /// carried there): what a zero found between them is checked against.
    known: Vec<Carried>,
    /// Whether the scan carries roots between full plans (else every scanned `T` is a full plan,
    /// and so is each zero's confirmation).
    carrying: bool,
}

impl Search<'_> {
    /// The still-air problem to the virtual goal of `T = t` ([`Problem::virtual_goal`]: within
    /// `4 r_v` of the start too); `None` only where the virtual goal is on the start.
    fn virtual_problem(&self, t: f64) -> Option<Problem> {
        let goal = self.problem.goal();
        let target = Pose { position: goal.position - self.w * t, direction: goal.direction };
        Problem::virtual_goal(*self.problem.start(), target, *self.problem.vehicle()).ok()
    }

    /// `found` with the fastest type's zero confirmed by a full plan there ([`Search::planned`])
    /// and that plan's path in its place; `None` where it is not confirmed.
    fn confirm_fastest(&mut self, mut found: Zeros) -> Result<Option<Zeros>, Stopped> {
        let fastest = found.iter_mut().flatten().min_by(|a, b| a.0.total_cmp(&b.0));
        let Some((t, path)) = fastest else { return Ok(Some(found)) };
        let Some(planned) = self.planned(path.kind, *t, path.length)? else { return Ok(None) };
        *path = planned;
        Ok(Some(found))
    }

    /// Whether `path`, of a root `length` long at `T = t`, is that root (the lengths within
    /// [`SAME_ROOT`]) and arrives (`|F| <= ` [`JUMP_TOLERANCE`] `V T`).
    fn arrives(&self, path: &CscPath, t: f64, length: f64) -> bool {
        same_root(path.length, length) && (path.length - self.v * t).abs() <= JUMP_TOLERANCE * self.v * t
    }

    /// The full plan's shortest path of `kind` at `T = t`, where it is the root `length` long
    /// there and arrives ([`Search::arrives`]).
    fn planned(&mut self, kind: CscType, t: f64, length: f64) -> Result<Option<CscPath>, Stopped> {
        let path = self.plan(t)?.and_then(|plan| plan.path(kind).copied());
        Ok(path.filter(|p| self.arrives(p, t, length)))
    }

    /// The full plan at `T = t`.
    fn plan(&mut self, t: f64) -> Result<Option<Plan>, Stopped> {
        let Some(problem) = self.virtual_problem(t) else { return Ok(None) };
        self.plans += 1;
        plan_until(&problem, self.deadline).map(Some)
    }

    /// `roots` made every root of a full plan, to carry (none carried yet, so without an
    /// earlier root).
    fn carry_from(&self, all: &Roots, roots: &mut Vec<(Carried, Option<Carried>)>) {
        let of = |path: &CscPath| (Carried::of(self.problem, path), None);
        roots.clear();
        roots.extend(CscType::ALL.iter().flat_map(|k| all.of(*k).iter().map(of)));
    }

    /// A root of type `kind` carried to `T = t` from the seed `seed`, else (where that does not
    /// converge and `root` is another seed) from `root`, the root the seed was extrapolated
    /// from; if it stays of the type.
    fn carry(&mut self, t: f64, seed: &Carried, root: &Carried, kind: CscType) -> Option<Carried> {
        let target = Target::new(&self.virtual_problem(t)?);
        self.carried += 1;
        let again = || (seed != root).then(|| root.to(&target)).flatten();
        seed.to(&target).or_else(again).filter(|r| r.kind == kind)
    }

    /// Steps 2 to 4 of the module: each type's first zero. With `carry`, only every
    /// [`FULL_EVERY`]-th scanned `T` is a full plan and the roots are carried between, each zero
    /// is refined along its carried branch and checked against the other carried roots
    /// ([`Search::refine_carried`]); `None` when anything is not as continuation expects (a
    /// branch that changes type, does not converge, or is not confirmed), for the caller to scan
    /// again without it.
    fn scan(&mut self, carry: bool) -> Result<Option<Zeros>, Stopped> {
        let v = self.v;
        self.carrying = carry;
        let mut found: Zeros = [None; 4];
        // Each type's `(T, F, root)` at the last scanned `T`; whether its first zero is known.
        let mut previous: [Option<(f64, f64, Carried)>; 4] = [None; 4];
        let mut done = [false; 4];
        // Every root being carried, at `roots_at`, each with the same branch's root at the
        // scanned `T` before (`earlier_at`) once it has been carried: its two last roots make the
        // next one's seed, on the line through them.
        let mut roots: Vec<(Carried, Option<Carried>)> = Vec::new();
        // The roots carried to `t`, kept to be the next `roots` (one buffer for every `T`).
        let mut moved: Vec<(Carried, Option<Carried>)> = Vec::new();
        let (mut roots_at, mut earlier_at) = (0.0, 0.0);
        // Whether the last scanned `T` was a full plan's, and how many `T` since the last one.
        let (mut last_full, mut since_full) = (true, 0);
        // The scanned `T` before this one.
        let mut t_before: Option<f64> = None;
        // The scan stops when each type has its first zero: a type's zero depends only on the
        // scan up to it, so the later `T` are not planned.
        for Scanned { t, full_every, between } in grid::times(self.problem, v, self.w) {
            if done.iter().all(|d| *d) {
                break;
            }
            // Between a close step's ends with no type still searched present at the last `T`:
            // nothing to follow, and a type's appearance is looked for at the steps' own `T` (its
            // edge bisected there, `Search::after_appearing`), as on a long leg.
            if between && (0..4).all(|k| done[k] || previous[k].is_none()) {
                continue;
            }
            // The roots at the scanned `T` before this one, then those at `t` too.
            self.known.clear();
            self.known.extend(roots.iter().map(|(r, _)| *r));
            // Each type's shortest root at `t`, and, from a full plan, its verified path.
            let mut lengths: Option<[Option<Carried>; 4]> = None;
            // Set where continuation shows a type's shortest root changed branch by `t`.
            let mut gone = [false; 4];
            let mut planned: [Option<CscPath>; 4] = [None; 4];
            let problem = self.virtual_problem(t);
            if carry && since_full % full_every != 0 && !roots.is_empty() {
                self.deadline.check()?;
                if let Some(problem) = &problem {
                    // Roots of the types whose zero is known are not carried on.
                    roots.retain(|(r, _)| !done[r.kind.index()]);
                    self.carried += roots.len();
                    let target = Target::new(problem);
                    let ahead = (t - earlier_at) / (roots_at - earlier_at);
                    moved.clear();
                    moved.extend(roots.iter().filter_map(|(r, earlier)| {
                        let seeded = earlier.and_then(|e| e.toward(r, ahead).to(&target));
                        seeded.or_else(|| r.to(&target)).map(|m| (m, Some(*r)))
                    }));
                    let mut carried: [Option<Carried>; 4] = [None; 4];
                    for (root, _) in &moved {
                        let slot = &mut carried[root.kind.index()];
                        if slot.is_none_or(|s| root.length < s.length) {
                            *slot = Some(*root);
                        }
                    }
                    // The types whose shortest root at the last `T` has no branch reaching `t`
                    // as a root of its type.
                    gone = [0, 1, 2, 3].map(|k| {
                        previous[k].is_some_and(|(_, _, r)| {
                            !moved.iter().any(|(m, from)| *from == Some(r) && m.kind == r.kind)
                        })
                    });
                    // A type still searched that loses its root here: a full plan decides.
                    if (0..4).all(|k| done[k] || previous[k].is_none() || carried[k].is_some()) {
                        lengths = Some(carried);
                        std::mem::swap(&mut roots, &mut moved);
                        (earlier_at, roots_at) = (roots_at, t);
                    }
                }
            }
            let full = lengths.is_none();
            since_full = if full { 1 } else { since_full + 1 };
            let lengths = match lengths {
                Some(lengths) => lengths,
                None => {
                    match problem {
                        Some(problem) if carry => {
                            self.plans += 1;
                            let (plan, all) = plan_with_roots_until(&problem, self.deadline)?;
                            self.carry_from(&all, &mut roots);
                            roots_at = t;
                            planned = shortest(&plan);
                        }
                        Some(problem) => {
                            self.plans += 1;
                            planned = shortest(&plan_until(&problem, self.deadline)?);
                        }
                        None => roots.clear(),
                    }
                    planned.map(|p| p.map(|path| Carried::of(self.problem, &path)))
                }
            };
            self.known.extend(roots.iter().map(|(r, _)| *r));
            for kind in CscType::ALL {
                let k = kind.index();
                if done[k] {
                    continue;
                }
                let value = lengths[k].map(|r| (r.length - v * t, r));
                // A type that a full plan finds past its zero, where the carried roots had none
                // of it: a root that appeared between full plans, whose zero may lie between.
                if carry
                    && full
                    && !last_full
                    && previous[k].is_none()
                    && value.is_some_and(|(f, _)| f <= 0.0)
                {
                    return Ok(None);
                }
                let root = match (previous[k], value) {
                    (Some(a), Some((fb, _))) if a.1 > 0.0 && fb <= 0.0 => {
                        // Along the branch of the root at the first T. Where it leaves the type
                        // by `t` (an arc passing a half turn) or does not get there, it may reach
                        // zero before its edge, looked for as where a type vanishes. Else, with
                        // continuation, the zero is refined along the branch if it changes sign
                        // by `t` (if not, another root did); by full plans, the refinement takes
                        // the shortest root of the type, which can change sign more than once.
                        let moved = self.carry(t, &a.2, &a.2, kind);
                        let edge = match moved {
                            None => self.before_vanishing_carried(kind, a, t)?.flatten(),
                            Some(_) => None,
                        };
                        match (edge, moved) {
                            (Some(root), _) => Some(root),
                            (None, Some(rb)) if carry && rb.length - v * t <= 0.0 => {
                                match self.refine_carried(kind, a, (t, rb.length - v * t, rb))? {
                                    Some(root) => Some(root),
                                    None => return Ok(None),
                                }
                            }
                            (None, _) if carry => return Ok(None),
                            (None, _) => self.refine(kind, (a.0, a.1, None), (t, fb, planned[k]))?,
                        }
                    }
                    // The type appears already past its zero at `t`: F may be positive just
                    // after the edge, so look there, along the branch of the root at `t` carried
                    // back (a zero found is checked as any other, `Search::refine_carried`; where
                    // none is, the scan goes on).
                    (None, Some((fb, rb))) if fb <= 0.0 => match t_before {
                        Some(ta) => self.after_appearing(kind, ta, (t, fb, rb))?,
                        None => None,
                    },
                    // The type's shortest root at the last `T` may not be the one at `t` (its
                    // branch did not reach `t`, or, at a full plan, `F` rose, which along a
                    // branch it seldom does: `L` changes at about the virtual goal's speed
                    // `|w| < V`), and `F` is positive at both: it may reach zero on that branch
                    // just before the branch ends, so look there, along it (a zero found is
                    // checked as any other, `Search::refine_carried`; where none is, the scan
                    // goes on).
                    (Some(a), Some((fb, _))) if a.1 > 0.0 && fb > 0.0 && (gone[k] || (full && fb > a.1)) => {
                        self.before_vanishing_carried(kind, a, t)?.flatten()
                    }
                    // The type vanishes (or the virtual goal comes onto the start) after a positive
                    // F: F may reach zero just before, so look there.
                    (Some(a), None) if a.1 > 0.0 => {
                        if carry {
                            match self.before_vanishing_carried(kind, a, t)? {
                                Some(root) => root,
                                None => return Ok(None),
                            }
                        } else {
                            self.before_vanishing(kind, (a.0, a.1), t)?
                        }
                    }
                    _ => None,
                };
                if root.is_some() {
                    found[k] = root;
                    done[k] = true;
                }
                previous[k] = value.map(|(fv, r)| (t, fv, r));
            }
            last_full = full;
            t_before = Some(t);
        }
        Ok(Some(found))
    }

    /// A zero of `F` of `kind` between `a` (`F > 0`) and `b`, where the type does not exist: the
    /// edge of its existence is bisected (at most [`EDGE_STEPS`] plans), and the first `T` found
    /// with `F <= 0` brackets a zero with the last one with `F > 0`.
    fn before_vanishing(
        &mut self,
        kind: CscType,
        (mut ta, mut fa): (f64, f64),
        mut tb: f64,
    ) -> Result<Option<(f64, CscPath)>, Stopped> {
        for _ in 0..EDGE_STEPS {
            let t = 0.5 * (ta + tb);
            match self.plan(t)?.and_then(|plan| plan.path(kind).copied()) {
                Some(p) if p.length - self.v * t <= 0.0 => {
                    return self.refine(kind, (ta, fa, None), (t, p.length - self.v * t, Some(p)));
                }
                Some(p) => (ta, fa) = (t, p.length - self.v * t),
                None => tb = t,
            }
        }
        Ok(None)
    }

    /// A zero of `F` of `kind` between `ta`, where the type does not exist, and `b` (`F <= 0`,
    /// with its root): the edge where `b`'s branch appears is bisected along it, carried back (at
    /// most [`EDGE_STEPS`] carried roots), and the first `T` found with `F > 0` brackets a zero
    /// with the last one with `F <= 0`, refined and confirmed as [`Search::refine_carried`] does.
    fn after_appearing(
        &mut self,
        kind: CscType,
        mut ta: f64,
        (mut tb, mut fb, mut rb): (f64, f64, Carried),
    ) -> Result<Option<(f64, CscPath)>, Stopped> {
        let v = self.v;
        for _ in 0..EDGE_STEPS {
            let t = 0.5 * (ta + tb);
            match self.carry(t, &rb, &rb, kind) {
                Some(r) if r.length - v * t > 0.0 => {
                    return self.refine_carried(kind, (t, r.length - v * t, r), (tb, fb, rb));
                }
                Some(r) => (tb, fb, rb) = (t, r.length - v * t, r),
                None => ta = t,
            }
        }
        Ok(None)
    }

    /// The zero of `F` of `kind` between `a` (`F > 0`) and `b` (`F <= 0`) by full plans
    /// ([`illinois`]); `None` when the bracket closes on a jump of `L` or the type vanishes
    /// inside it.
    fn refine(
        &mut self,
        kind: CscType,
        a: (f64, f64, Option<CscPath>),
        b: (f64, f64, Option<CscPath>),
    ) -> Result<Option<(f64, CscPath)>, Stopped> {
        let best = illinois(
            self.v,
            a,
            b,
            |p: &CscPath| p.length,
            |t, _, _| Ok(self.plan(t)?.and_then(|plan| plan.path(kind).copied())),
        )?;
        Ok(best.filter(|(t, ft, _)| ft.abs() <= JUMP_TOLERANCE * self.v * t).map(|(t, _, path)| (t, path)))
    }

    /// [`Search::before_vanishing`] along the branch of `ra`, the type's root at `ta`, carried:
    /// `Some` of what it finds, where a zero is confirmed ([`Search::refine_carried`]) or, where
    /// none is found, the full plan at the last `T` before the edge has that root as its
    /// shortest; `None` otherwise.
    fn before_vanishing_carried(
        &mut self,
        kind: CscType,
        (mut ta, mut fa, mut ra): (f64, f64, Carried),
        mut tb: f64,
    ) -> Result<Option<Option<(f64, CscPath)>>, Stopped> {
        let v = self.v;
        for _ in 0..EDGE_STEPS {
            let t = 0.5 * (ta + tb);
            match self.carry(t, &ra, &ra, kind) {
                Some(r) if r.length - v * t <= 0.0 => {
                    return Ok(self.refine_carried(kind, (ta, fa, ra), (t, r.length - v * t, r))?.map(Some));
                }
                Some(r) => (ta, fa, ra) = (t, r.length - v * t, r),
                None => tb = t,
            }
        }
        let planned = self.plan(ta)?.and_then(|plan| plan.path(kind).map(|p| p.length));
        Ok(planned.is_some_and(|length| same_root(length, ra.length)).then_some(None))
    }

    /// The zero of `F` of `kind` between `a` (`F > 0`) and `b` (`F <= 0`), each `(T, F, root)`,
    /// along the branch of `a`'s root carried by continuation (`b`'s root is that branch's), and
    /// the carried root's own verified path there ([`Carried::path`]), which must arrive. No root
    /// of the type carried at the scanned `T` on either side may be shorter at the zero: such a
    /// root may have arrived first. (In the scan of full plans, a full plan at the zero must
    /// have the carried root as its shortest of the type instead, and its path is returned.)
    /// `None` where the branch leaves the type, does not converge, or is not confirmed.
    fn refine_carried(
        &mut self,
        kind: CscType,
        (ta, fa, ra): (f64, f64, Carried),
        (tb, fb, rb): (f64, f64, Carried),
    ) -> Result<Option<(f64, CscPath)>, Stopped> {
        let v = self.v;
        let best = illinois(
            v,
            (ta, fa, Some(ra)),
            (tb, fb, Some(rb)),
            |r: &Carried| r.length,
            |t, (ta, ra), (tb, rb)| {
                // Seeded on the line through the bracket's roots, both of the branch.
                let (Some(ra), Some(rb)) = (ra, rb) else { return Ok(None) };
                let near = if t - ta < tb - t { ra } else { rb };
                Ok(self.carry(t, &ra.toward(rb, (t - ta) / (tb - ta)), near, kind))
            },
        )?;
        let Some((t, _, carried)) = best.filter(|(t, ft, _)| ft.abs() <= JUMP_TOLERANCE * v * t) else {
            return Ok(None);
        };
        if !self.carrying {
            // The scan of full plans: the type's shortest path at the zero, by a full plan.
            return Ok(self.planned(kind, t, carried.length)?.map(|p| (t, p)));
        }
        let Some(problem) = self.virtual_problem(t) else { return Ok(None) };
        // No root of the type known at the scanned `T` on either side is shorter at the zero
        // (the branch's own roots there, the bracket's ends, need not be carried to see it).
        let target = Target::new(&problem);
        let mut others = self
            .known
            .iter()
            .filter(|r| r.kind == kind && !same_root(r.length, ra.length) && !same_root(r.length, rb.length));
        let shorter = others.any(|known| {
            self.carried += 1;
            known.to(&target).is_some_and(|r| r.kind == kind && r.length < carried.length * (1.0 - SAME_ROOT))
        });
        if shorter {
            return Ok(None);
        }
        let path = carried.path(&target, &problem).filter(|p| self.arrives(p, t, carried.length));
        Ok(path.map(|p| (t, p)))
    }
}

/// The zero of `F = L - v T` between `a` (`F > 0`) and `b` (`F <= 0`), each `(T, F, path there)`,
/// by the Illinois method (regula falsi that halves a stale end's value) until the bracket is below
/// `1e-13 T` or `|F|` below `1e-12 v T`: `(T, F, path)` of the smallest `|F|` met, or `None` where
/// `path_at(T, (T, path) at the bracket's lower end, the same at its upper end)` has no path.
fn illinois<P: Copy>(
    v: f64,
    (mut ta, mut fa, mut pa): (f64, f64, Option<P>),
    (mut tb, mut fb, mut pb): (f64, f64, Option<P>),
    length: impl Fn(&P) -> f64,
    mut path_at: impl FnMut(f64, (f64, Option<&P>), (f64, Option<&P>)) -> Result<Option<P>, Stopped>,
) -> Result<Option<(f64, f64, P)>, Stopped> {
    let mut best: Option<(f64, f64, P)> = None;
    let mut side = 0i8;
    for _ in 0..100 {
        if tb - ta <= 1e-13 * tb {
            break;
        }
        // Regula falsi, kept inside the bracket's middle 98 % so that it always shrinks.
        let t = (ta - fa * (tb - ta) / (fb - fa)).clamp(ta + 0.01 * (tb - ta), tb - 0.01 * (tb - ta));
        let Some(path) = path_at(t, (ta, pa.as_ref()), (tb, pb.as_ref()))? else { return Ok(None) };
        let ft = length(&path) - v * t;
        if best.as_ref().is_none_or(|(_, fbest, _)| ft.abs() < fbest.abs()) {
            best = Some((t, ft, path));
        }
        if ft.abs() <= 1e-12 * v * t {
            break;
        }
        if ft > 0.0 {
            (ta, fa, pa) = (t, ft, Some(path));
            // Illinois: the end that stayed twice in a row counts half.
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        } else {
            (tb, fb, pb) = (t, ft, Some(path));
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        }
    }
    Ok(best)
}
