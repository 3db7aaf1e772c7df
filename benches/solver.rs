//! Solver benchmarks. Ids are read by tooling; keep them exact:
//! - `plan/figure4`: one full plan of the paper's example (four candidates, verified geometry);
//! - `plan/figure4_deadline`: the same with a deadline that is looked at as the service does
//!   (`plan_until`, between the seeding charts and every few seeds), against `plan/figure4`;
//! - `plan/reference_mean`: each iteration plans the next case of the reference fixture, cycling;
//! - `plan/near_collinear_mean`, `plan/uturn_mean`: the same over [`FAMILY_CASES`] generated cases
//!   of the `nearcoll` and `uturn` families of `examples/support/families.rs` (seed 42, the
//!   `seeding_stress` example's first cases), the solver's two most expensive kinds of problem;
//! - `dubins2d/shortest`: the `dubins_paths` crate's shortest 2D path for the horizontal projection
//!   of the paper's example with radius `r_h`, as a side-by-side baseline from the same run;
//! - `table/30`: a 30-pose table (870 plans) on rayon's global pool (every core);
//! - `route/20_free`: a 20-waypoint route whose 18 intermediate directions are free;
//! - `table/30_wind`: the same 30-pose table in a wind of 0.3 times the airspeed;
//! - `trip/20`, `trip/50`, `trip/100`: roundtrips through 20, 50 and 100 targets with free
//!   directions, uniform in a square at 0.1 targets per `r_v^2`.
//!
//! The mission benches print their plan counts once, so that BENCHMARKS.md can state each as a
//! ratio to `plan/reference_mean` x its plan count from the same run.

#[path = "../examples/support/families.rs"]
mod families;

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use csc3d::deadline::Deadline;
use csc3d::mission::{Mission, RouteOptions, TripOptions, TripShape, Waypoint, route, table, table_of, trip};
use csc3d::model::{FlightLimits, Pose, Problem, Vehicle, Wind};
use csc3d::solver::wind::plan_in_wind;
use csc3d::solver::{plan, plan_until};
use dubins_paths::f64::{DubinsPath, PosRot};
use families::Rng;
use nalgebra::{Unit, Vector3};

/// 30 poses on a 6 x 5 grid 600 m apart (every pair farther than 4 r_v = 458 m of the paper's
/// vehicle), at random heights and in random directions.
fn table_poses() -> Vec<Pose> {
    let mut rng = Rng(30);
    (0..30)
        .map(|i| {
            let p = Vector3::new((i % 6) as f64 * 600.0, (i / 6) as f64 * 600.0, rng.next_f64() * 300.0);
            Pose::new(p, rng.unit()).unwrap()
        })
        .collect()
}

/// 20 waypoints, each 5 to 10 r_v from the one before, climbing or descending gently; the first
/// and last directions given, the 18 between them free.
fn free_mission(vehicle: Vehicle) -> Mission {
    let mut rng = Rng(20);
    let mut at = Vector3::zeros();
    let waypoints = (0..20)
        .map(|i| {
            if i > 0 {
                let mut step = rng.unit();
                step.z *= 0.3;
                at += step.normalize() * (5.0 + 5.0 * rng.next_f64()) * vehicle.vertical_radius();
            }
            let given = i == 0 || i == 19;
            Waypoint { position: at, direction: given.then(|| Unit::new_normalize(rng.unit())) }
        })
        .collect();
    Mission::new(waypoints, vehicle).unwrap()
}

/// `n` trip targets uniform in a square of side `r_v sqrt(n) / 0.1` (a density of 0.1 targets per
/// `r_v^2`), heights spread over `2 r_v`, every direction free.
fn trip_targets(vehicle: &Vehicle, n: usize) -> Vec<Waypoint> {
    let mut rng = Rng(n as u64);
    let side = vehicle.vertical_radius() * (n as f64).sqrt() / 0.1;
    (0..n)
        .map(|_| Waypoint {
            position: Vector3::new(
                rng.next_f64() * side,
                rng.next_f64() * side,
                rng.next_f64() * 2.0 * vehicle.vertical_radius(),
            ),
            direction: None,
        })
        .collect()
}

fn mission_benches(c: &mut Criterion) {
    let vehicle = *families::fixture()[0].vehicle();
    let poses = table_poses();
    let mission = free_mission(vehicle);
    let never = Deadline::never();
    let plans = table(&poses, &vehicle, &never).unwrap().plans;
    let route_plans = route(&mission, &RouteOptions::default(), &never).unwrap().plans;
    eprintln!("mission benches: table/30 makes {plans} plans, route/20_free {route_plans}");
    c.benchmark_group("table")
        .sample_size(20)
        .bench_function("30", |b| b.iter(|| table(black_box(&poses), black_box(&vehicle), &never).unwrap()));
    c.benchmark_group("route").sample_size(10).bench_function("20_free", |b| {
        b.iter(|| route(black_box(&mission), &RouteOptions::default(), &never).unwrap())
    });
    // The same 30 poses in a wind of 0.3 times the airspeed, across the grid and slightly rising.
    let wind = Wind::new(Vector3::new(3.6, 2.7, 0.3), vehicle.airspeed()).unwrap();
    let all: Vec<usize> = (0..poses.len()).collect();
    c.benchmark_group("table").sample_size(10).bench_function("30_wind", |b| {
        b.iter(|| table_of(black_box(&poses), &all, &all, &vehicle, Some(wind), &never).unwrap())
    });
    let roundtrip = TripShape { roundtrip: true, start_first: true, end_last: false };
    let mut group = c.benchmark_group("trip");
    group.sample_size(10);
    for n in [20, 50, 100] {
        let targets = trip_targets(&vehicle, n);
        let options = TripOptions::default();
        group.bench_function(n.to_string(), |b| {
            b.iter(|| {
                trip(black_box(&targets), vehicle, FlightLimits::default(), None, roundtrip, &options, &never)
                    .unwrap()
            })
        });
    }
}

/// Cases per generated family bench.
const FAMILY_CASES: usize = 100;

/// The first [`FAMILY_CASES`] cases of `family`, as `seeding_stress` draws them.
fn family_problems(family: &str) -> Vec<Problem> {
    let mut rng = Rng(42);
    (0..FAMILY_CASES).map(|_| families::case(family, &mut rng).expect("a known family")).collect()
}

/// Benches `plan` cycling through `problems`, one plan per iteration.
fn bench_cycle(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    id: &str,
    problems: &[Problem],
) {
    let mut next = 0;
    group.bench_function(id, |b| {
        b.iter(|| {
            let p = &problems[next];
            next = (next + 1) % problems.len();
            plan(black_box(p))
        })
    });
}

fn benches(c: &mut Criterion) {
    let problems = families::fixture();
    let figure4 = problems[0];
    let mut group = c.benchmark_group("plan");
    group.bench_function("figure4", |b| b.iter(|| plan(black_box(&figure4))));
    let deadline = Deadline::after(std::time::Duration::from_secs(3600));
    group.bench_function("figure4_deadline", |b| b.iter(|| plan_until(black_box(&figure4), &deadline)));
    bench_cycle(&mut group, "reference_mean", &problems);
    bench_cycle(&mut group, "near_collinear_mean", &family_problems("nearcoll"));
    bench_cycle(&mut group, "uturn_mean", &family_problems("uturn"));
    // 100 fixture problems, each with a wind of up to 0.7 times its airspeed in any direction
    // (seed 7): the minimum-time search over the flight time.
    let mut rng = Rng(7);
    let winds: Vec<(Problem, Wind)> = problems
        .iter()
        .take(FAMILY_CASES)
        .map(|p| {
            let airspeed = p.vehicle().airspeed();
            (
                *p,
                Wind::new(rng.unit() * airspeed * rng.range(0.0, 0.7), airspeed).expect("below the airspeed"),
            )
        })
        .collect();
    let mut next = 0;
    group.bench_function("wind_mean", |b| {
        b.iter(|| {
            let (p, w) = &winds[next];
            next = (next + 1) % winds.len();
            plan_in_wind(black_box(p), black_box(w), &Deadline::never()).unwrap()
        })
    });
    group.finish();

    let r_h = figure4.vehicle().horizontal_radius();
    let (s, g) = (figure4.start(), figure4.goal());
    let heading = |d: &Vector3<f64>| d.y.atan2(d.x);
    let q0 = PosRot::from_floats(s.position.x, s.position.y, heading(&s.direction));
    let q1 = PosRot::from_floats(g.position.x, g.position.y, heading(&g.direction));
    c.benchmark_group("dubins2d").bench_function("shortest", |b| {
        b.iter(|| DubinsPath::shortest_from(black_box(q0), black_box(q1), black_box(r_h)))
    });
}

criterion_group!(solver, benches, mission_benches);
criterion_main!(solver);
