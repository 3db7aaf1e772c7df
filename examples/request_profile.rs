//! One request path, in process and without a socket, for profiling and for the per-stage costs
//! quoted in BENCHMARKS.md.
//!
//! ```text
//! cargo run --release --example request_profile -- [plan|healthz|parse|solve|solve_deadline|respond|respond_serde] [ITERATIONS]
//! valgrind --tool=callgrind target/release/examples/request_profile plan 2000
//! ```
//!
//! `plan` and `healthz` go through the whole router and middleware stack (`csc3d::api::app`) with
//! the paper's example; `parse`, `solve` and `respond` time one stage of `/v1/plan` on its own
//! (JSON to validated input, the solver (`solve_deadline`: under a deadline, as the service
//! plans), plan to JSON body; `respond_serde` the same through
//! serde_json, for comparison). It prints the median time
//! per request over 15 batches.

use std::time::Instant;

use axum::body::Body;
use axum::http::{Request, header};
use csc3d::api::validate::PlanInput;
use csc3d::api::{AppConfig, app, dto::PlanRequest, extract::parse, response::plan_response};
use http_body_util::BodyExt;
use tower::ServiceExt;

const BODY: &str = r#"{"start":{"position":[0,0,0],"direction":[0,1,0]},"goal":{"position":[300,400,500],"direction":[0.8270,-0.3678,0.4252]},"vehicle":{"airspeed":15.0,"max_load_factor":1.2002,"gravity":9.81}}"#;

fn main() {
    let mut args = std::env::args().skip(1);
    let stage = args.next().unwrap_or_else(|| "plan".into());
    let iterations: usize = args.next().map_or(20_000, |s| s.parse().expect("ITERATIONS is a number"));
    let runtime = tokio::runtime::Builder::new_current_thread().enable_all().build().expect("runtime");
    let router = app(&AppConfig::default());
    let input =
        || PlanInput::try_from(parse::<PlanRequest>(BODY.as_bytes()).expect("parses")).expect("valid");

    let mut run_once: Box<dyn FnMut() -> usize> = match stage.as_str() {
        "plan" | "healthz" => {
            let plan = stage == "plan";
            Box::new(move || {
                let request = if plan {
                    Request::post("/v1/plan")
                        .header(header::CONTENT_TYPE, "application/json")
                        .body(Body::from(BODY))
                } else {
                    Request::get("/healthz").body(Body::empty())
                };
                let response =
                    runtime.block_on(router.clone().oneshot(request.expect("request"))).expect("infallible");
                assert!(response.status().is_success(), "status {}", response.status());
                runtime.block_on(response.into_body().collect()).expect("body").to_bytes().len()
            })
        }
        "parse" => Box::new(move || input().sample_step.is_none() as usize),
        "solve" => {
            let problem = input().problem;
            Box::new(move || csc3d::solver::plan(std::hint::black_box(&problem)).candidates.len())
        }
        "solve_deadline" => {
            let problem = input().problem;
            let deadline = csc3d::deadline::Deadline::after(std::time::Duration::from_secs(3600));
            Box::new(move || {
                csc3d::solver::plan_until(std::hint::black_box(&problem), &deadline)
                    .expect("in time")
                    .candidates
                    .len()
            })
        }
        "respond" => {
            let input = input();
            let plan = csc3d::solver::plan(&input.problem);
            Box::new(move || plan_response(&input, &plan, None).to_json().len())
        }
        "respond_serde" => {
            let input = input();
            let plan = csc3d::solver::plan(&input.problem);
            Box::new(move || {
                serde_json::to_vec(&plan_response(&input, &plan, None)).expect("serialises").len()
            })
        }
        other => panic!(
            "unknown stage {other:?}: plan, healthz, parse, solve, solve_deadline, respond or respond_serde"
        ),
    };

    let batch = (iterations / 15).max(1);
    let mut per_request: Vec<f64> = (0..15)
        .map(|_| {
            let start = Instant::now();
            let bytes: usize = (0..batch).map(|_| std::hint::black_box(run_once())).sum();
            std::hint::black_box(bytes);
            start.elapsed().as_secs_f64() * 1e6 / batch as f64
        })
        .collect();
    per_request.sort_by(f64::total_cmp);
    println!("{stage}: median {:.2} us per request over 15 batches of {batch}", per_request[7]);
}
