//! `POST /v1/plan`: the four candidates between two poses and the optimal one, as JSON or an
//! export.

use std::sync::Arc;

use axum::Extension;
use axum::extract::{RawQuery, State};
use axum::http::{HeaderValue, header};
use axum::response::{IntoResponse, Response};

use super::dto::{self, PlanRequest, ProblemDetails};
use super::error::ApiError;
use super::extract::JsonBody;
use super::metrics::Metrics;
use super::validate::PlanInput;
use super::{AppState, Arrival, Lane, Limits, formats, response};
use crate::deadline::Deadline;
use crate::export::Format;

/// Plan the four CSC candidates and the optimal one.
#[utoipa::path(
    post,
    path = "/v1/plan",
    tag = "planning",
    params(("format" = Option<dto::FormatParam>, Query, description = "The response's format: json (the default), or an export: geojson, kml, qgc, wpl (these need `origin`), csv")),
    request_body(content = PlanRequest, content_type = "application/json"),
    responses(
        (status = 200, description = "The four candidates, CSC1..CSC4, and the optimal one; with ?format=, the same as GeoJSON (one LineString per found candidate), KML (one Placemark per path), a QGC plan or WPL file (the optimal path as waypoints), or CSV (one row per point)", content(
            (dto::PlanOrQgc = "application/json"),
            (String = "application/geo+json"),
            (String = "application/vnd.google-earth.kml+xml"),
            (String = "text/plain"),
            (String = "text/csv"),
        )),
        (status = 400, description = "The body is not valid JSON, or ?format= names no format (type /problems/unknown-format)", body = ProblemDetails, content_type = "application/problem+json"),
        (status = 422, description = "Well-formed JSON but an invalid request: a geodetic format without origin (pointer /origin), a mission file over --max-mission-items waypoints (pointer /chord_tolerance), a missing, unknown or mistyped field, a bad vector, vehicle or sample_step, too many samples, a position coordinate beyond +-1e9 m, or start and goal closer than 4 r_v (type /problems/infeasible-distance) or farther apart than 1e7 r_v", body = ProblemDetails, content_type = "application/problem+json"),
        (status = 503, description = "The request did not complete within the configured timeout (the solve is stopped), or the plan queue is full (type /problems/overloaded, with Retry-After)", body = ProblemDetails, content_type = "application/problem+json"),
    )
)]
pub(super) async fn plan(
    State(state): State<Arc<AppState>>,
    Extension(arrival): Extension<Arrival>,
    RawQuery(query): RawQuery,
    JsonBody(req): JsonBody<PlanRequest>,
) -> Result<Response, ApiError> {
    let format = formats::format_of(query.as_deref())?;
    let body = if runs_inline(&req, format) && state.lifecycle.in_flight() <= INLINE_IN_FLIGHT {
        let deadline = state.deadline(arrival);
        plan_body(&state.limits, format, req, &deadline, &state.metrics)?
    } else {
        let (limits, metrics) = (state.limits, Arc::clone(&state.metrics));
        state
            .compute(Lane::Plans, arrival, move |deadline| {
                plan_body(&limits, format, req, deadline, &metrics)
            })
            .await??
    };
    Ok(([(header::CONTENT_TYPE, HeaderValue::from_static(format.content_type()))], body).into_response())
}

/// Requests in flight (this one included) up to which a plain plan is answered where it arrived.
///
/// Past it, the service is busy and plans go to the pool, so that a flood of costly plans never
/// queues `/healthz` behind them on tokio's workers: with every plain plan inline, a CI run with
/// 16 connections flooding near-collinear plans and 16 flooding routes measured `/healthz` p99 at
/// 49.4 ms against the 50 ms bar (22 to 30 ms in quieter runs). Under load the hop costs little
/// anyway: the throughput ratio of `scripts/loadtest.sh` moved from 0.537 to 0.550 with it.
pub const INLINE_IN_FLIGHT: usize = 4;

/// Whether a plan request can be answered on the thread that received it rather than on the
/// compute pool: a JSON plan without samples, whose whole work is the solve and a response of a
/// few KB (when the service is not busy, [`INLINE_IN_FLIGHT`]).
///
/// Such a plan costs at most a few hundred microseconds of CPU (the costliest valid one, a
/// near-collinear U-turn, about 0.2 ms; typical ones 5 to 50 us), less than the hop to the pool
/// and back cost a request that comes alone (about 45 us: waking a parked pool thread, then the
/// task), and the solver's own deadline stops it as it would on the pool. A request with samples
/// or an export can write tens of thousands of points, and a plan in a wind costs ten to twenty, so
/// those go to the pool, under `--plan-queue`.
fn runs_inline(req: &PlanRequest, format: Format) -> bool {
    // A plan in a wind costs ten to twenty still-air plans (the search over the flight time).
    let calm = req.wind.as_ref().is_none_or(|w| w.0 == [0.0; 3]);
    format == Format::Json && req.sample_step.is_none() && calm
}

/// The body of a `/v1/plan` response in `format`: validation, the solve under `deadline` and the
/// writer, with no HTTP in between (the handler's whole work, run on the compute pool, and what
/// `fuzz/` drives).
pub fn plan_body(
    limits: &Limits,
    format: Format,
    req: PlanRequest,
    deadline: &Deadline,
    metrics: &Metrics,
) -> Result<Vec<u8>, ApiError> {
    let input = PlanInput::try_from(req)?;
    let started = std::time::Instant::now();
    if let Some(wind) = input.wind {
        let in_wind = crate::solver::wind::plan_in_wind(&input.problem, &wind, deadline)
            .map_err(|_| ApiError::Timeout)?;
        metrics.observe_plan(&in_wind.plan, started.elapsed());
        if let Some(step) = input.sample_step {
            response::check_sample_count(&in_wind.plan, step, limits.max_samples)?;
        }
        return match format {
            Format::Json => Ok(response::wind_plan_response(&input, &in_wind).to_json()),
            other => formats::plan_export(
                other,
                &input,
                &in_wind.plan,
                &in_wind.arrivals,
                limits.max_mission_items,
            ),
        };
    }
    let (plan, roots) = if input.all_roots {
        let (plan, roots) =
            crate::solver::plan_with_roots_until(&input.problem, deadline).map_err(|_| ApiError::Timeout)?;
        (plan, Some(roots))
    } else {
        (crate::solver::plan_until(&input.problem, deadline).map_err(|_| ApiError::Timeout)?, None)
    };
    metrics.observe_plan(&plan, started.elapsed());
    if let Some(step) = input.sample_step {
        response::check_sample_count(&plan, step, limits.max_samples)?;
    }
    match format {
        // `to_json` writes the same bytes as `Json(..)` would, at a fraction of the cost (see json.rs).
        Format::Json => Ok(response::plan_response(&input, &plan, roots.as_ref()).to_json()),
        other => formats::plan_export(other, &input, &plan, &[None; 4], limits.max_mission_items),
    }
}
