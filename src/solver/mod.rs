//! The CSC solver: all four candidates (short/long initial arc x short/long final arc) with
//! verified geometry, and the optimal one.
//!
//! Pipeline for one [`Problem`]:
//! 1. [`seed`]: a coarse search of the tangent-direction sphere in arc-angle charts finds seeds
//!    for every root of every type, including roots beside the U-turn singularities and beside
//!    full loops (about `v1` for the initial arc, and about `-v2` and `v2` of the reversed flight
//!    for the final arc).
//! 2. [`closure`]: each seed is polished by damped Newton on the closure equations written in
//!    arc-angle / plane-angle form (no `tan(theta/2)`). A root is classified by the arc angles it
//!    actually converged to, whatever type its seed was for. A seed whose iterate enters the basin
//!    of a root already found ([`SeedOptions::basin`]) is dropped there. Near-collinear problems,
//!    whose roots sit in long curved valleys, are polished with geodesic acceleration.
//! 3. The root's geometry is built explicitly and [`verify`]d independently; only verified paths
//!    count. For each type the shortest verified root is reported; [`plan_with_roots_until`] also
//!    keeps every distinct one ([`Roots`]).
//!
//! The arc geometry that seeding and polishing share (the scaled [`geometry::Frame`], the bases of
//! plane angles) is in [`geometry`].
//!
//! Where the processor has AVX2 (checked at run time), the seeding's bounds, merits and
//! local-minimum tests run in explicit vector instructions and the iteration in a build compiled
//! for AVX2; elsewhere the same code runs in portable form. Both do the same IEEE operations in
//! the same order (no fused multiply-add), so both give the same plan, bit for bit.
//!
//! All of it happens in the problem's start-relative frame ([`Problem::relative_to_start`]): the
//! answer cannot depend on where the problem sits, and the geometry is as exact far from the
//! origin as at it. Only the verified paths are moved back into the caller's frame.
//!
//! # Degenerate inputs
//! - Straight-line configuration (`v1 = v2 = (Xf - X0)/|Xf - X0|`): CSC1 is the straight segment,
//!   both arcs of angle 0 and length 0 (reported with the radius of the least inclined plane through
//!   the direction). CSC2..CSC4 contain full loops.
//! - `x` parallel to `v` (arc angle 0 or a full loop of `2 pi`): the arc's plane is free; the least
//!   inclined plane through `v` (smallest radius) is reported. A zero-angle arc has length 0.
//! - Vertical `v1` or `v2`: every plane through it is vertical, radius `r_v`; answers are finite.
//! - Exactly reversed headings and a goal straight behind the start: the initial or final arc is
//!   (close to) a half turn; the arc-angle form handles it, and every type is either a verified path
//!   or "no solution". An arc of exactly `pi` is both short and long, so the same path can be
//!   reported for two types (the goal straight behind with the same heading: all four).
//! - Collinear configurations (both directions along the start-goal line): every plane through
//!   the line carries a 2D solution, a continuum of roots; the least inclined plane, with the
//!   smallest radii, is reported. Near-collinear ones (both within 5 degrees of the line) break the
//!   continuum into isolated roots in long, narrow, curved valleys beside it, where plain damped
//!   Newton creeps and runs out of iterations; their seeds are polished with geodesic
//!   acceleration, which follows the valleys, so the default grid finds their roots.
//! - Far goals (beyond about 40 `r_v`): the straight-line guess seeds every type; the service
//!   accepts up to 1e7 `r_v` ([`crate::model::MAX_DISTANCE_RATIO`]).
//! - A type may have no root although the existence check passes: it is reported as
//!   [`Candidate::NotFound`] with a reason, never as a guess.

mod closure;
pub mod continuation;
mod geometry;
mod seed;
mod trig;
pub mod verify;
pub mod wind;

use std::f64::consts::{PI, TAU};
use std::fmt;

use nalgebra::{Unit, Vector3};

use crate::deadline::{Deadline, Stopped};
use crate::model::{Problem, scaled_norm};
use closure::{Root, polish_unless};
use geometry::{Frame, Params, inclination, sin_inclination};
pub use seed::{RINGS_ANGLE, SeedOptions};
pub use verify::{Verification, VerifyError};

/// Arc angles this close to `0` or `2 pi` are a zero-length arc or a full loop, whose plane is free.
pub const DEGENERATE_ANGLE: f64 = 1e-9;

/// Whether an arc turns the short way (by `theta <= pi`) or the long way (by `2 pi - theta`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ArcKind {
    /// Turns by `theta` in `[0, pi]`.
    Short,
    /// Turns by `2 pi - theta` in `[pi, 2 pi]`.
    Long,
}

/// The four CSC candidate types, in the fixed order of MODEL.md.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum CscType {
    /// Short initial arc, short final arc.
    Csc1,
    /// Short initial arc, long final arc.
    Csc2,
    /// Long initial arc, short final arc.
    Csc3,
    /// Long initial arc, long final arc.
    Csc4,
}

impl CscType {
    /// All four, in order.
    pub const ALL: [Self; 4] = [Self::Csc1, Self::Csc2, Self::Csc3, Self::Csc4];

    /// `"CSC1"` .. `"CSC4"`.
    pub fn id(self) -> &'static str {
        match self {
            Self::Csc1 => "CSC1",
            Self::Csc2 => "CSC2",
            Self::Csc3 => "CSC3",
            Self::Csc4 => "CSC4",
        }
    }

    /// The type with these arc kinds.
    pub fn from_kinds(initial: ArcKind, final_: ArcKind) -> Self {
        match (initial, final_) {
            (ArcKind::Short, ArcKind::Short) => Self::Csc1,
            (ArcKind::Short, ArcKind::Long) => Self::Csc2,
            (ArcKind::Long, ArcKind::Short) => Self::Csc3,
            (ArcKind::Long, ArcKind::Long) => Self::Csc4,
        }
    }

    /// Kind of the initial arc.
    pub fn initial(self) -> ArcKind {
        match self {
            Self::Csc1 | Self::Csc2 => ArcKind::Short,
            Self::Csc3 | Self::Csc4 => ArcKind::Long,
        }
    }

    /// Kind of the final arc.
    pub fn final_(self) -> ArcKind {
        match self {
            Self::Csc1 | Self::Csc3 => ArcKind::Short,
            Self::Csc2 | Self::Csc4 => ArcKind::Long,
        }
    }

    /// Position in the order CSC1..CSC4, 0 to 3.
    pub fn index(self) -> usize {
        self as usize
    }
}

impl fmt::Display for CscType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.id())
    }
}

/// A circular arc flown at constant radius in one plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arc {
    /// Centre of the circle, metres.
    pub center: Vector3<f64>,
    /// Radius, metres: the radius law of this arc's plane.
    pub radius: f64,
    /// Unit right-hand rotation axis (the plane's normal): rotating `start` about it through
    /// `center` by `angle` gives `end`; the flight direction at `p` is `axis x (p - center) / radius`.
    pub axis: Unit<Vector3<f64>>,
    /// Turn angle in `[0, 2 pi]`, radians.
    pub angle: f64,
    /// Inclination `psi` of the arc's plane to the horizontal, in `[0, pi/2]`, radians.
    pub inclination: f64,
    /// First point, metres.
    pub start: Vector3<f64>,
    /// Last point, metres.
    pub end: Vector3<f64>,
    /// `radius * angle`, metres.
    pub length: f64,
}

impl Arc {
    /// Position and unit direction after flying `s` metres along the arc (`0 <= s <= length`).
    pub fn pose_at(&self, s: f64) -> (Vector3<f64>, Vector3<f64>) {
        let w = self.start - self.center;
        let t0 = self.axis.cross(&w) / self.radius;
        let (sp, cp) = (s / self.radius).sin_cos();
        // Rotation of w about the axis (w is normal to it): cos(phi) w + sin(phi) axis x w.
        let position = self.center + w * cp + t0 * (sp * self.radius);
        let direction = (t0 * cp - w * (sp / self.radius)).normalize();
        (position, direction)
    }
}

impl Arc {
    fn translated(&self, by: &Vector3<f64>) -> Self {
        Self { center: self.center + by, start: self.start + by, end: self.end + by, ..*self }
    }
}

/// The straight segment between the arcs' tangent points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Straight {
    /// Tangent point `P1`, metres.
    pub start: Vector3<f64>,
    /// Tangent point `P2`, metres.
    pub end: Vector3<f64>,
    /// Unit direction `x`.
    pub direction: Unit<Vector3<f64>>,
    /// `|P2 - P1|`, metres (may be 0).
    pub length: f64,
}

/// A verified CSC path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CscPath {
    /// Which of the four types this is.
    pub kind: CscType,
    /// The initial arc, from the start pose to `P1`.
    pub initial: Arc,
    /// The straight segment `P1 -> P2`.
    pub straight: Straight,
    /// The final arc, from `P2` to the goal pose.
    pub final_arc: Arc,
    /// Total length: the three pieces added up, metres.
    pub length: f64,
    /// What the independent geometric check measured.
    pub verification: Verification,
    /// Largest closure residual at the root, metres.
    pub residual: f64,
    /// Damped-Newton iterations the root took from its seed.
    pub iterations: usize,
}

impl CscPath {
    /// The path built for `local` (a [`Problem::relative_to_start`]) moved into `problem`'s frame;
    /// its ends are the problem's own start and goal positions, to the bit.
    fn into_frame_of(self, problem: &Problem) -> Self {
        let by = problem.start().position;
        let mut path = Self {
            initial: self.initial.translated(&by),
            straight: Straight {
                start: self.straight.start + by,
                end: self.straight.end + by,
                ..self.straight
            },
            final_arc: self.final_arc.translated(&by),
            ..self
        };
        path.initial.start = problem.start().position;
        path.final_arc.end = problem.goal().position;
        path
    }
}

/// Why a type has no path.
#[derive(Debug, Clone, PartialEq)]
pub enum NoSolution {
    /// No root of the closure equations of this type was found.
    NoRoot,
    /// Roots were found but none passed geometric verification (the first failure is kept).
    Unverified(VerifyError),
    /// In a wind: no path of this type reaches the goal (its air length never meets `V T` on a
    /// continuous branch, [`wind`]).
    NoArrival,
}

impl fmt::Display for NoSolution {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NoRoot => f.write_str("no tangent line closes this combination of arcs"),
            Self::Unverified(e) => {
                write!(f, "the only tangent lines found fail geometric verification ({e})")
            }
            Self::NoArrival => f.write_str("no path of this type reaches the goal in this wind"),
        }
    }
}

/// One of the four candidates.
// A plan holds exactly four candidates inline; boxing the path would cost an allocation per type.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum Candidate {
    /// The shortest verified path of this type.
    Found(CscPath),
    /// This type has no path, and why.
    NotFound(CscType, NoSolution),
}

impl Candidate {
    /// The candidate's type.
    pub fn kind(&self) -> CscType {
        match self {
            Self::Found(p) => p.kind,
            Self::NotFound(k, _) => *k,
        }
    }

    /// The path, if found.
    pub fn path(&self) -> Option<&CscPath> {
        match self {
            Self::Found(p) => Some(p),
            Self::NotFound(..) => None,
        }
    }
}

/// The solver's answer for one problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// CSC1..CSC4, in that order.
    pub candidates: [Candidate; 4],
    /// The shortest found candidate, if any.
    pub optimal: Option<CscType>,
}

impl Plan {
    /// The optimal path, if any.
    pub fn optimal_path(&self) -> Option<&CscPath> {
        self.optimal.and_then(|k| self.path(k))
    }

    /// The path of type `kind`, if found.
    pub fn path(&self, kind: CscType) -> Option<&CscPath> {
        self.candidates[kind.index()].path()
    }
}

/// Plans the four CSC candidates for `problem` with the default [`SeedOptions`]; when both
/// directions are within [`NEAR_COLLINEAR_ANGLE`] of the start-goal line, polishing is
/// accelerated (see the module's degenerate inputs).
///
/// Every returned path has passed [`verify::verify`]; a type without a verified path is
/// [`Candidate::NotFound`] with its reason.
pub fn plan(problem: &Problem) -> Plan {
    plan_checked(problem, None, None).expect("a plan without a deadline always completes")
}

/// [`plan`], stopped at `deadline`: its cancellation flag is looked at before each seed is
/// polished, its time between the seeding charts and every [`SEEDS_PER_CLOCK_CHECK`] seeds, so a
/// cancelled plan stops within one seed's polishing (never inside Newton's iteration, whose cost
/// it would add to) and a timed-out one within a few more. The service's request timeout
/// cancels, so a request's plan stops within one seed of its timeout.
///
/// # Errors
/// [`Stopped`] when the deadline passed or was cancelled before the plan was complete.
pub fn plan_until(problem: &Problem, deadline: &Deadline) -> Result<Plan, Stopped> {
    plan_checked(problem, Some(deadline), None)
}

/// Every distinct verified root of each type that a plan found, shortest first: the first of a
/// found type is its candidate's path.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Roots([Vec<CscPath>; 4]);

impl Roots {
    /// The roots of type `kind`, shortest first (empty when the type has no path).
    pub fn of(&self, kind: CscType) -> &[CscPath] {
        &self.0[kind.index()]
    }

    /// Adds `path` (verified) unless it is the same root as one already kept, that is when both
    /// tangent points and the length agree within twice `tolerance` (each copy is within it of
    /// the exact root); of two copies the shorter is kept, as [`search`] keeps the shorter best.
    fn insert(&mut self, path: CscPath, tolerance: f64) {
        let same = |q: &CscPath| {
            (q.straight.start - path.straight.start).norm() <= 2.0 * tolerance
                && (q.straight.end - path.straight.end).norm() <= 2.0 * tolerance
                && (q.length - path.length).abs() <= 2.0 * tolerance
        };
        let kept = &mut self.0[path.kind.index()];
        match kept.iter_mut().find(|q| same(q)) {
            Some(q) if path.length < q.length => *q = path,
            Some(_) => {}
            None => kept.push(path),
        }
    }
}

/// [`plan_until`], also keeping every distinct verified root of each type ([`Roots`]).
///
/// # Errors
/// [`Stopped`] as [`plan_until`].
pub fn plan_with_roots_until(problem: &Problem, deadline: &Deadline) -> Result<(Plan, Roots), Stopped> {
    let mut roots = Roots::default();
    let plan = plan_checked(problem, Some(deadline), Some(&mut roots))?;
    Ok((plan, roots))
}

fn plan_checked(
    problem: &Problem,
    deadline: Option<&Deadline>,
    roots: Option<&mut Roots>,
) -> Result<Plan, Stopped> {
    plan_local(problem, &problem.relative_to_start(), &SeedOptions::default(), deadline, roots)
}

/// Seeds polished between two looks at the deadline's clock; the cancellation flag is looked at
/// before every seed. Measured (callgrind, `request_profile solve` against `solve_deadline`, the
/// paper's example): the deadline costs 171 instructions of a plan's 57 K (0.3 %); at 16 seeds
/// it cost 95. At 16 seeds a near-collinear plan of 0.3 ms ran up to half its work past a
/// 0.1 ms deadline (of its 34 seeds, the clock was looked at after the 16th): `scripts/hostile.py`
/// (`flood`, medians of 5 batches) measured 0.18-0.25 ms of CPU per request with that timeout
/// against 0.35-0.38 ms without, in three runs; at 4 seeds, 0.07-0.12 ms against 0.35-0.40 ms.
pub const SEEDS_PER_CLOCK_CHECK: usize = 4;

/// Directions within this angle (radians, 5 degrees) of the start-goal line, forwards or
/// backwards, make a configuration near-collinear.
pub const NEAR_COLLINEAR_ANGLE: f64 = 5.0 * PI / 180.0;

/// The larger of the two directions' distances from the start-goal line, forwards or backwards,
/// as the sine of the angle (`|v x line|`): 0 for a collinear configuration.
fn off_line(problem: &Problem) -> f64 {
    // Scaled first: the plain norm of a displacement near 1e-300 underflows to 0.
    let displacement = problem.goal().position - problem.start().position;
    let line = displacement / scaled_norm(&displacement);
    let off = |v: &Unit<Vector3<f64>>| v.cross(&line).norm();
    off(&problem.start().direction).max(off(&problem.goal().direction))
}

/// [`plan`] with a chosen seeding density (a denser search is slower and finds the same roots on
/// every configuration we have tested; it exists to test exactly that).
pub fn plan_with(problem: &Problem, options: &SeedOptions) -> Plan {
    plan_local(problem, &problem.relative_to_start(), options, None, None).expect("no deadline, no stop")
}

/// [`plan_with`] for `problem`, solved, built and verified as `local` (its start-relative form);
/// the found paths are then moved into `problem`'s frame. Stops with [`Stopped`] once `deadline`
/// (if any) has passed. With `roots`, every distinct verified root is kept there too.
fn plan_local(
    original: &Problem,
    local: &Problem,
    options: &SeedOptions,
    deadline: Option<&Deadline>,
    roots: Option<&mut Roots>,
) -> Result<Plan, Stopped> {
    let problem = local;
    let frame = Frame::new(problem);
    let reversed = Frame::new(&problem.reversed());
    let check = |seed: Option<usize>| match deadline {
        None => Ok(()),
        Some(d) if seed.is_some_and(|i| i % SEEDS_PER_CLOCK_CHECK != SEEDS_PER_CLOCK_CHECK - 1) => {
            if d.cancelled() { Err(Stopped) } else { Ok(()) }
        }
        Some(d) => d.check(),
    };
    // The seed lists and the roots found are kept per thread between plans, so planning does not
    // allocate for them.
    let mut buffers = BUFFERS.take();
    buffers.seeds.iter_mut().for_each(Vec::clear);
    buffers.found.clear();
    let result = search(original, problem, &frame, &reversed, options, &check, &mut buffers, roots);
    BUFFERS.set(buffers);
    result
}

/// Seeds, polishes, builds and verifies: the plan of [`plan_local`] with its buffers.
#[allow(clippy::too_many_arguments)]
fn search(
    original: &Problem,
    problem: &Problem,
    frame: &Frame,
    reversed: &Frame,
    options: &SeedOptions,
    check: &impl Fn(Option<usize>) -> Result<(), Stopped>,
    buffers: &mut Buffers,
    mut roots: Option<&mut Roots>,
) -> Result<Plan, Stopped> {
    let Buffers { seeds, found } = buffers;
    let tables = seed::Tables::for_problem(options, problem);
    let off_line = off_line(problem);
    let near_collinear = off_line <= NEAR_COLLINEAR_ANGLE.sin();
    let cap = options.seeds_per_type(near_collinear);
    seed::seeds(frame, frame, seed::Chart::Forward, options, cap, &tables, seeds);
    check(None)?;
    seed::seeds(reversed, frame, seed::Chart::ReversedCap, options, cap, &tables, seeds);
    seed::seeds(reversed, frame, seed::Chart::ReversedLoopCap, options, cap, &tables, seeds);
    check(None)?;
    seed::straight_line_seeds(frame, options, near_collinear, seeds);
    // Both directions along the line: the problem is symmetric under rotation about it.
    let collinear = off_line < COLLINEAR_TOL;

    // `found` holds every root converged to so far: a seed whose iterate comes within
    // `options.basin` of one is heading for it and is dropped there, before its last iterations,
    // its build and its check.
    let mut best: [Option<CscPath>; 4] = [None; 4];
    let tolerance = verify::Tolerances::for_problem(problem).position;
    let mut failure: [Option<VerifyError>; 4] = Default::default();
    for (i, seed) in seeds.iter().flatten().enumerate() {
        check(Some(i))?;
        let planar = collinear.then(|| {
            // Every plane through the common line carries a 2D solution (a continuum of roots);
            // the least inclined plane (b = 0 or pi) has the smallest radii, so the shortest paths.
            let mut p = seed.p;
            for b in [1, 3] {
                p[b] = if p[b].cos() >= 0.0 { 0.0 } else { PI };
            }
            polish_unless(frame, p, [true, false, true, false, true], near_collinear, |_| false)
        });
        let polished = polish_unless(frame, seed.p, [true; 5], near_collinear, |p| {
            found.iter().any(|q| same_root(p, q, options.basin))
        });
        if let Some(root) = &polished {
            found.push(root.p);
        }
        for root in [polished, planar.flatten()].iter().flatten() {
            build(problem, frame, root, |path| {
                let slot = path.kind.index();
                match verify::verify(problem, &path) {
                    Ok(verification) => {
                        let path = CscPath { verification, ..path };
                        if best[slot].is_none_or(|b| path.length < b.length) {
                            best[slot] = Some(path);
                        }
                        if let Some(roots) = roots.as_deref_mut() {
                            roots.insert(path, tolerance);
                        }
                    }
                    Err(e) => failure[slot] = Some(e),
                }
            });
        }
    }

    if let Some(roots) = roots {
        for kept in &mut roots.0 {
            // Stable: of equal lengths the first found stays first, as it does as the best.
            kept.sort_by(|a, b| a.length.total_cmp(&b.length));
            kept.iter_mut().for_each(|path| *path = path.into_frame_of(original));
        }
    }
    let candidates = CscType::ALL.map(|kind| match best[kind.index()] {
        Some(path) => Candidate::Found(path.into_frame_of(original)),
        None => Candidate::NotFound(
            kind,
            failure[kind.index()].take().map_or(NoSolution::NoRoot, NoSolution::Unverified),
        ),
    });
    let optimal = candidates
        .iter()
        .filter_map(Candidate::path)
        .min_by(|a, b| a.length.total_cmp(&b.length))
        .map(|p| p.kind);
    Ok(Plan { candidates, optimal })
}

/// Whether `p` is within `radius` of root `q` in every unknown (angles modulo `2 pi`).
fn same_root(p: &Params, q: &Params, radius: f64) -> bool {
    // L first: it tells most roots apart, and needs no reduction modulo 2 pi.
    (p[4] - q[4]).abs() < radius && (0..4).all(|i| angle_apart(p[i], q[i]) < radius)
}

/// `|a - b|` modulo `2 pi`, in `[0, pi]` (up to rounding), for angles within a million turns:
/// without `rem_euclid`, whose `fmod` costs more than the rest of a comparison.
#[inline]
fn angle_apart(a: f64, b: f64) -> f64 {
    let d = (a - b).abs();
    // d >= 0, so the cast (truncation) of d / 2pi + 1/2 rounds to the nearest whole turn.
    let turns = (d * (1.0 / TAU) + 0.5) as i64 as f64;
    (d - TAU * turns).abs()
}

/// Uniform numbers in `[0, 1)` from a xorshift64 generator seeded with `state` (not 0), for the
/// solver's unit tests.
#[cfg(test)]
pub(crate) fn uniform(mut state: u64) -> impl FnMut() -> f64 {
    move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// What [`search`] fills and empties on every plan, kept per thread.
#[derive(Default)]
struct Buffers {
    /// The seeds of each type.
    seeds: [Vec<seed::Seed>; 4],
    /// Every root converged to so far in the plan.
    found: Vec<Params>,
}

thread_local! {
    static BUFFERS: std::cell::Cell<Buffers> = std::cell::Cell::new(Buffers::default());
}

/// Directions closer than this (norm of the cross product) to the start-goal line count as on it.
pub const COLLINEAR_TOL: f64 = 1e-9;

/// Builds the explicit geometry of a root and hands it to `each`, once for each type it belongs
/// to: a root whose arc turns by exactly `pi` is both short and long, and one whose arc turns by
/// `0 (mod 2 pi)` is both a zero-length short arc and a full-loop long arc. Nothing for a negative
/// straight.
fn build(problem: &Problem, frame: &Frame, root: &Root, mut each: impl FnMut(CscPath)) {
    let l = root.p[4];
    if l < -frame.tolerance() {
        return;
    }
    for (k1, a1, b1) in arc_variants(root.p[0], root.p[1]).into_iter().flatten() {
        for (k2, a2, b2) in arc_variants(root.p[2], root.p[3]).into_iter().flatten() {
            let kind = CscType::from_kinds(k1, k2);
            each(build_path(problem, frame, kind, [a1, b1, a2, b2], root));
        }
    }
}

/// The explicit geometry for arc angles and plane angles `[a1, b1, a2, b2]`: the straight joins
/// the two arcs' tangent points.
fn build_path(problem: &Problem, frame: &Frame, kind: CscType, p: [f64; 4], root: &Root) -> CscPath {
    let [a1, _, a2, _] = p;
    let rv = problem.vehicle().vertical_radius();
    // One pass for the four sines and cosines (within 3e-16 of libm's; verification does its own).
    let (sin, cos) = trig::sincos4(p);
    let (n1, u1) = frame.b1.normals_from(sin[1], cos[1]);
    let (n2, u2) = frame.b2.normals_from(sin[3], cos[3]);
    let v1 = frame.b1.v;
    let vehicle = problem.vehicle();
    let (s1, s2) = (sin_inclination(&u1), sin_inclination(&u2));
    let (r1, r2) = (vehicle.radius_from_sin(s1), vehicle.radius_from_sin(s2));
    let x0 = problem.start().position;
    let xf = problem.goal().position;

    let (sa1, ca1) = (sin[0], cos[0]);
    let x = Unit::new_normalize(v1 * ca1 + n1 * sa1);
    // P1 = X0 + r1 [sin a1 v1 + (1 - cos a1) n1]; centre X0 + r1 n1.
    let p1 = x0 + (v1 * sa1 + n1 * (1.0 - ca1)) * r1;
    // P2 from the goal's side, Xf - r2 [sin a2 v2 - (1 - cos a2) n2], so that the final arc is
    // exactly tangent where it starts; the closure residual then shows as the straight's tiny
    // deviation from x over its whole length, not as a kink at P2.
    let (sa2, ca2) = (sin[2], cos[2]);
    let p2 = xf - (frame.b2.v * sa2 - n2 * (1.0 - ca2)) * r2;
    let initial = Arc {
        center: x0 + n1 * r1,
        radius: r1,
        axis: Unit::new_normalize(u1),
        angle: a1,
        inclination: inclination(s1, &u1),
        start: x0,
        end: p1,
        length: r1 * a1,
    };
    // Final arc centre Xf + r2 n2. It is declared to end at the goal; whether rotating its start
    // really lands there is what verification checks.
    let final_arc = Arc {
        center: xf + n2 * r2,
        radius: r2,
        axis: Unit::new_normalize(u2),
        angle: a2,
        inclination: inclination(s2, &u2),
        start: p2,
        end: xf,
        length: r2 * a2,
    };
    // Scaled: the plain norm of a straight near 1e-300 long underflows to 0.
    let straight_length = scaled_norm(&(p2 - p1));
    CscPath {
        kind,
        initial,
        straight: Straight { start: p1, end: p2, direction: x, length: straight_length },
        final_arc,
        length: initial.length + straight_length + final_arc.length,
        verification: Verification::default(),
        residual: root.residual * rv,
        iterations: root.iterations,
    }
}

/// The arcs a converged `(a, b)` stands for, as `(kind, angle in [0, 2 pi], plane angle)`.
///
/// The closure equations are `2 pi`-periodic in `a`, so `a = 0 (mod 2 pi)` is at once a zero-length
/// short arc and a full-loop long arc; both get the least inclined plane (`b = 0`, the smallest
/// radius), which leaves the path's closure unchanged. `a = pi` is both kinds too.
fn arc_variants(a: f64, b: f64) -> [Option<(ArcKind, f64, f64)>; 2] {
    let a = a.rem_euclid(TAU);
    if !(DEGENERATE_ANGLE..=TAU - DEGENERATE_ANGLE).contains(&a) {
        [Some((ArcKind::Short, 0.0, 0.0)), Some((ArcKind::Long, TAU, 0.0))]
    } else if (a - PI).abs() <= DEGENERATE_ANGLE {
        [Some((ArcKind::Short, a, b)), Some((ArcKind::Long, a, b))]
    } else if a < PI {
        [Some((ArcKind::Short, a, b)), None]
    } else {
        [Some((ArcKind::Long, a, b)), None]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angle_apart_is_the_distance_modulo_two_pi() {
        let mut next = uniform(0x2545_f491_4f6c_dd1d);
        for case in 0..100_000 {
            let a = (next() - 0.5) * 200.0;
            // Every tenth pair is a whole number of turns apart, give or take a little.
            let b = if case % 10 == 0 {
                a + TAU * ((next() - 0.5) * 20.0).round() + (next() - 0.5) * 1e-9
            } else {
                (next() - 0.5) * 200.0
            };
            let expected = ((a - b + PI).rem_euclid(TAU) - PI).abs();
            let got = angle_apart(a, b);
            assert!((got - expected).abs() <= 1e-12, "angle_apart({a}, {b}) = {got}, expected {expected}");
        }
    }
}
