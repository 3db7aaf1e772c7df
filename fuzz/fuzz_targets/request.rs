//! The request path without the socket: bytes -> JSON -> validated input -> plan, route, table or trip
//! -> response body in every format. Asserts no panic, and that each answer is either a body
//! whose paths hold together (ends at the requested positions, pieces joined, no shorter than the
//! straight line) or a problem with a client-error or timeout status.
#![no_main]

use csc3d::api::dto::{PlanRequest, RouteRequest, TableRequest, TripRequest};
use csc3d::api::error::ApiError;
use csc3d::api::extract::parse;
use csc3d::api::metrics::Metrics;
use csc3d::api::{Limits, plan_body, route_body, table_body, trip_body, validate};
use csc3d::deadline::Deadline;
use csc3d::export::Format;
use libfuzzer_sys::fuzz_target;
use serde_json::Value;
use std::time::Duration;

const FORMATS: [Format; 6] =
    [Format::Json, Format::GeoJson, Format::Kml, Format::Qgc, Format::Wpl, Format::Csv];

/// Small enough that one input runs in milliseconds, large enough to reach every limit's check.
const LIMITS: Limits = Limits {
    max_samples: 2_000,
    max_waypoints: 6,
    max_trip_targets: 6,
    max_table_cells: 36,
    max_mission_items: 50,
};

fuzz_target!(|data: &[u8]| {
    let Some((&selector, body)) = data.split_first() else { return };
    let format = FORMATS[usize::from(selector) % FORMATS.len()];
    let deadline = Deadline::after(Duration::from_secs(2));
    let metrics = Metrics::new(None);
    let result = match (selector / 6) % 4 {
        0 => parse::<PlanRequest>(body).and_then(|req| {
            let given = req.clone();
            plan_body(&LIMITS, format, req, &deadline, &metrics)
                .inspect(|out| check_plan(&given, format, out))
        }),
        1 => parse::<RouteRequest>(body).and_then(|req| {
            let input = validate::route_input(req, LIMITS.max_waypoints)?;
            route_body(&LIMITS, format, &input, &deadline, &metrics)
        }),
        2 => parse::<TableRequest>(body).and_then(|req| {
            let input = validate::table_input(req, LIMITS.max_table_cells)?;
            table_body(&input, &deadline, &metrics)
        }),
        _ => parse::<TripRequest>(body).and_then(|req| {
            let input = validate::trip_input(req, LIMITS.max_trip_targets)?;
            trip_body(&LIMITS, format, &input, &deadline, &metrics)
        }),
    };
    match result {
        Ok(out) => check_body(format, &out),
        Err(error) => check_problem(&error),
    }
});

/// A body in `format` is well-formed: JSON formats parse, text formats are UTF-8.
fn check_body(format: Format, out: &[u8]) {
    match format {
        Format::Json | Format::GeoJson | Format::Qgc => {
            serde_json::from_slice::<Value>(out).expect("a JSON body parses");
        }
        _ => {
            std::str::from_utf8(out).expect("a text body is UTF-8");
        }
    }
}

/// A problem: a status the API documents for a client's request, and a body that says it.
fn check_problem(error: &ApiError) {
    let status = error.status().as_u16();
    assert!(matches!(status, 400 | 413 | 415 | 422 | 503), "undocumented status {status} for {error:?}");
    let problem = error.problem();
    assert_eq!(problem.status, status, "the problem's status field");
    serde_json::to_vec(&problem).expect("a problem serialises");
}

/// The JSON plan's paths hold together, independently of the solver's own verifier.
fn check_plan(req: &PlanRequest, format: Format, out: &[u8]) {
    if format != Format::Json {
        return;
    }
    let plan: Value = serde_json::from_slice(out).expect("a plan parses");
    let start: [f64; 3] = req.start.position.0;
    let goal: [f64; 3] = req.goal.position.0;
    let distance = plan["distance"].as_f64().expect("distance");
    let mut shortest: Option<(f64, String)> = None;
    for candidate in plan["candidates"].as_array().expect("candidates") {
        if candidate["found"] != Value::Bool(true) {
            assert!(candidate.get("roots").is_none(), "{}: roots without a path", candidate["id"]);
            continue;
        }
        let id = candidate["id"].as_str().expect("id").to_owned();
        let length = check_path(candidate, &id, start, goal, distance);
        // With all_roots: every root a path of the poses, shortest first, the first the candidate's.
        if let Some(roots) = candidate.get("roots") {
            let roots = roots.as_array().expect("roots");
            let lengths: Vec<f64> = roots
                .iter()
                .enumerate()
                .map(|(i, r)| check_path(r, &format!("{id} root {i}"), start, goal, distance))
                .collect();
            assert_eq!(lengths.first(), Some(&length), "{id}: the first root is the candidate");
            assert!(lengths.windows(2).all(|w| w[0] <= w[1]), "{id}: roots not shortest first: {lengths:?}");
        }
        if shortest.as_ref().is_none_or(|(l, _)| length < *l) {
            shortest = Some((length, id));
        }
    }
    if plan.get("climb_angle_limits").is_none() && req.climb_angle_limits.is_none() {
        assert_eq!(
            plan["optimal"].as_str(),
            shortest.as_ref().map(|(_, id)| id.as_str()),
            "optimal is the shortest"
        );
    }
}

/// A found candidate's or a root's path holds together: it starts at the start and ends at the
/// goal, its pieces join and add up to its length, and it is no shorter than the straight line.
/// Returns its length.
fn check_path(path: &Value, id: &str, start: [f64; 3], goal: [f64; 3], distance: f64) -> f64 {
    let point = |v: &Value| -> [f64; 3] { serde_json::from_value(v.clone()).expect("a point") };
    let (initial, straight, last) = (&path["initial_turn"], &path["straight"], &path["final_turn"]);
    assert_eq!(point(&initial["start"]), start, "{id}: starts at the start");
    assert_eq!(point(&last["end"]), goal, "{id}: ends at the goal");
    assert_eq!(point(&initial["end"]), point(&straight["start"]), "{id}: initial arc meets the line");
    assert_eq!(point(&straight["end"]), point(&last["start"]), "{id}: the line meets the final arc");
    let length = path["length"].as_f64().expect("length");
    let pieces: f64 = [initial, straight, last].iter().map(|p| p["length"].as_f64().expect("a piece")).sum();
    assert!((length - pieces).abs() <= 1e-9 * length, "{id}: length {length} != pieces {pieces}");
    assert!(length >= distance * (1.0 - 1e-12), "{id}: {length} m is shorter than the {distance} m line");
    length
}
