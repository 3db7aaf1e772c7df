//! Continuation: a root of one problem carried to a nearby problem with the same start pose, goal
//! direction and vehicle (only the goal position moved), by polishing the root's own unknowns on
//! the new problem's closure equations instead of seeding a whole plan.
//!
//! The closure equations depend on the goal position only through `D = (Xf - X0) / r_v`
//! ([`Frame`]), and each root moves continuously with `D` until it meets another one and both
//! vanish. So a root of the old problem is a seed a few Newton steps from the same branch's root
//! of the new one. A carried root is neither built nor verified: it stands for its type's length
//! there, and what continuation cannot see is a root that the move makes appear. A caller that
//! needs the shortest verified path of a type confirms with a full [`super::plan_until`] (the wind
//! search does, [`super::wind`]).

use nalgebra::Vector3;

use super::geometry::{ArcBasis, Frame, Params, sin_inclination};
use super::verify::verify;
use super::{Arc, CscPath, CscType, NEAR_COLLINEAR_ANGLE, arc_variants, build, off_line, polish_unless};
use crate::model::{Problem, Vehicle};

/// A problem's closure equations, prepared once for every root carried to it.
pub struct Target {
    frame: Frame,
    near_collinear: bool,
    vehicle: Vehicle,
}

impl Target {
    /// The equations of `problem`, in its start-relative frame as a plan solves them.
    pub fn new(problem: &Problem) -> Self {
        let local = problem.relative_to_start();
        Self {
            frame: Frame::new(&local),
            near_collinear: off_line(&local) <= NEAR_COLLINEAR_ANGLE.sin(),
            vehicle: *problem.vehicle(),
        }
    }
}

/// A root of the closure equations, carried from problem to problem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Carried {
    /// The unknowns `(a1, b1, a2, b2, L / r_v)` ([`super::closure`]).
    p: Params,
    /// The type the root belongs to (of two, the one it was carried from, where it stands for
    /// both).
    pub kind: CscType,
    /// The path's length, metres.
    pub length: f64,
}

impl Carried {
    /// The root that built `path`, a verified path of `problem` ([`super::build_path`]): each
    /// arc's plane angle is that of its in-plane normal, from the arc's end at the pose it shares
    /// with the problem to its centre.
    pub fn of(problem: &Problem, path: &CscPath) -> Self {
        let plane = |basis: &ArcBasis, arc: &Arc, at: &Vector3<f64>| {
            let n = (arc.center - at) / arc.radius;
            n.dot(&basis.e2).atan2(n.dot(&basis.e1))
        };
        let (b1, b2) = (ArcBasis::new(&problem.start().direction), ArcBasis::new(&problem.goal().direction));
        let rv = problem.vehicle().vertical_radius();
        let p = Params::new(
            path.initial.angle,
            plane(&b1, &path.initial, &path.initial.start),
            path.final_arc.angle,
            plane(&b2, &path.final_arc, &path.final_arc.end),
            path.straight.length / rv,
        );
        Self { p, kind: path.kind, length: path.length }
    }

    /// A seed on the line through two roots of one branch: the unknowns the fraction `s` of the
    /// way from `self` to `other` (beyond `other` for `s > 1`), each angle the shorter way round;
    /// the kind and length are `other`'s. Not a root: a guess to carry ([`Carried::to`]).
    pub fn toward(&self, other: &Self, s: f64) -> Self {
        let mut p = other.p;
        for i in 0..5 {
            let d = other.p[i] - self.p[i];
            // The difference of two angles, the shorter way round (the straight's length as it is).
            let d = if i < 4 { shorter_way(d) } else { d };
            p[i] = self.p[i] + d * s;
        }
        Self { p, ..*other }
    }

    /// The verified path of this root on `problem`, the problem it was carried to, whose
    /// equations are `target` (polished there once more, built and verified as a plan does its
    /// roots); `None` where it does not converge, is no longer of its type or fails verification.
    pub fn path(&self, target: &Target, problem: &Problem) -> Option<CscPath> {
        let Target { frame, near_collinear, .. } = target;
        let root = polish_unless(frame, self.p, [true; 5], *near_collinear, |_| false)?;
        // Built and verified relative to the start, as a plan does.
        let local = problem.relative_to_start();
        let mut found = None;
        build(&local, frame, &root, |path| {
            if path.kind == self.kind && found.is_none() {
                found = verify(&local, &path).ok().map(|verification| CscPath { verification, ..path });
            }
        });
        found.map(|path| path.into_frame_of(problem))
    }

    /// This root carried to `target` (a problem with the same start pose, goal direction and
    /// vehicle as the one it was found for): the root the damped Newton iteration reaches from
    /// its unknowns, of its own type where the root still belongs to it, else of the type it
    /// moved to. `None` where the iteration does not converge or the straight comes out negative
    /// (as a plan drops such a root).
    pub fn to(&self, target: &Target) -> Option<Self> {
        let Target { frame, near_collinear, vehicle, .. } = target;
        let root = polish_unless(frame, self.p, [true; 5], *near_collinear, |_| false)?;
        let l = root.p[4];
        if l < -frame.tolerance() {
            return None;
        }
        let rv = vehicle.vertical_radius();
        // Each arc's kinds with their lengths, as the plan's build reads them.
        let arcs = |basis: &ArcBasis, a: f64, b: f64| {
            arc_variants(a, b).map(|variant| {
                variant.map(|(kind, a, b)| {
                    let (_, u) = basis.normals(b);
                    (kind, vehicle.radius_from_sin(sin_inclination(&u)) * a)
                })
            })
        };
        let (first, second) = (arcs(&frame.b1, root.p[0], root.p[1]), arcs(&frame.b2, root.p[2], root.p[3]));
        let mut carried: Option<Self> = None;
        for (k1, s1) in first.into_iter().flatten() {
            for (k2, s2) in second.into_iter().flatten() {
                let kind = CscType::from_kinds(k1, k2);
                if carried.is_none() || kind == self.kind {
                    carried = Some(Self { p: root.p, kind, length: s1 + l.max(0.0) * rv + s2 });
                }
            }
        }
        carried
    }
}

/// The angle `d` less its nearest whole number of turns, in `[-pi, pi]`: the difference of two
/// angles the shorter way round, signed (for angles within a million turns, rounded as
/// [`super::angle_apart`] rounds, without `fmod` or a sine for the sign).
fn shorter_way(d: f64) -> f64 {
    let turns = (d.abs() * (1.0 / std::f64::consts::TAU) + 0.5) as i64 as f64;
    let apart = d.abs() - std::f64::consts::TAU * turns;
    if d < 0.0 { -apart } else { apart }
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::*;
    use crate::model::{Pose, Vehicle};
    use crate::solver::angle_apart;
    use crate::solver::plan;

    fn problem(goal: Vector3<f64>) -> Problem {
        let vehicle = Vehicle::from_performance(15.0, 1.2002, 9.80665).unwrap();
        let start = Pose::new(Vector3::new(10.0, -20.0, 5.0), Vector3::new(0.3, 1.0, 0.2)).unwrap();
        let goal = Pose::new(goal, Vector3::new(0.827, -0.3678, 0.4252)).unwrap();
        Problem::new(start, goal, vehicle).unwrap()
    }

    #[test]
    fn a_root_carried_to_its_own_problem_keeps_its_type_and_length() {
        let p = problem(Vector3::new(300.0, 400.0, 500.0));
        for path in plan(&p).candidates.iter().filter_map(|c| c.path()) {
            let carried = Carried::of(&p, path).to(&Target::new(&p)).expect("a root is its own continuation");
            assert_eq!(carried.kind, path.kind);
            assert!(
                (carried.length - path.length).abs() <= 1e-9 * path.length,
                "{}: carried {} m, planned {} m",
                path.kind,
                carried.length,
                path.length
            );
        }
    }

    #[test]
    fn a_carried_roots_path_is_the_plans_path_of_that_root() {
        let from = problem(Vector3::new(300.0, 400.0, 500.0));
        let to = problem(Vector3::new(306.0, 396.0, 502.0));
        let after = plan(&to);
        for path in plan(&from).candidates.iter().filter_map(|c| c.path()) {
            let kind = path.kind;
            let carried = Carried::of(&from, path)
                .to(&Target::new(&to))
                .unwrap_or_else(|| panic!("{kind} not carried"));
            let built =
                carried.path(&Target::new(&to), &to).unwrap_or_else(|| panic!("{kind}: no verified path"));
            let planned = after.path(kind).unwrap_or_else(|| panic!("{kind} not planned"));
            assert_eq!(built.kind, kind);
            for (what, got, want) in [
                ("length", built.length, planned.length),
                ("initial arc", built.initial.length, planned.initial.length),
                ("final arc", built.final_arc.length, planned.final_arc.length),
            ] {
                assert!(
                    (got - want).abs() <= 1e-9 * planned.length,
                    "{kind} {what}: built {got} m, planned {want} m"
                );
            }
            assert!(
                (built.final_arc.end - to.goal().position).norm() <= 1e-9 * planned.length,
                "{kind}: the built path ends at {:?}, not at the goal",
                built.final_arc.end
            );
        }
    }

    #[test]
    fn a_seed_between_two_roots_goes_the_shorter_way_round_each_angle() {
        use std::f64::consts::{PI, TAU};
        let a =
            Carried { p: Params::new(0.1, TAU - 0.1, 1.0, -3.0, 2.0), kind: CscType::ALL[0], length: 1.0 };
        let b = Carried { p: Params::new(TAU - 0.1, 0.1, 1.2, 3.0, 4.0), ..a };
        let seed = a.toward(&b, 0.5);
        for (i, want) in [0.0, 0.0, 1.1, -PI, 3.0].into_iter().enumerate() {
            let got = seed.p[i];
            assert!(angle_apart(got, want) <= 1e-12, "unknown {i}: {got}, expected {want} (mod 2 pi)");
        }
        assert!((seed.p[4] - 3.0).abs() <= 1e-12, "the straight is not an angle: {}", seed.p[4]);
    }

    #[test]
    fn a_root_carried_a_little_way_is_the_plan_of_the_moved_goal() {
        let from = problem(Vector3::new(300.0, 400.0, 500.0));
        let to = problem(Vector3::new(303.0, 398.0, 501.0));
        let (before, after) = (plan(&from), plan(&to));
        for kind in CscType::ALL {
            let (Some(a), Some(b)) = (before.path(kind), after.path(kind)) else { continue };
            let carried =
                Carried::of(&from, a).to(&Target::new(&to)).unwrap_or_else(|| panic!("{kind} not carried"));
            assert_eq!(carried.kind, kind);
            assert!(
                (carried.length - b.length).abs() <= 1e-9 * b.length,
                "{kind}: carried {} m, planned {} m",
                carried.length,
                b.length
            );
        }
    }
}
