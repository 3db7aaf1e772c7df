//! `POST /v1/route` and `POST /v1/table`: missions, made of plans, run on the compute pool's
//! mission lane.

use std::sync::Arc;

use axum::Extension;
use axum::extract::{RawQuery, State};
use axum::http::{HeaderValue, header};
use axum::response::{IntoResponse, Response};

use super::dto::{self, ProblemDetails, RouteRequest, TableRequest, TableResponse};
use super::error::ApiError;
use super::extract::JsonBody;
use super::metrics::Metrics;
use super::{AppState, Arrival, Lane, Limits, formats, response, validate};
use crate::deadline::Deadline;
use crate::export::Format;
use crate::mission::{RouteError, RouteOptions};

/// The shortest route through waypoints, with the free directions chosen.
///
/// Each waypoint without a `direction` gets the one that makes the route shortest: the service
/// searches the level directions at 16 azimuths (and the chord through the neighbours) over the
/// whole route by dynamic programming, then refines each chosen direction in azimuth and climb.
/// Each leg is the optimal candidate `/v1/plan` gives for its two waypoints and their directions.
///
/// In a `wind` each leg is the fastest candidate of `/v1/plan` in that wind, the free directions
/// are chosen for the least total time, and the samples and export files follow the ground track
/// (where the aircraft is over the ground), with the chord tolerance held on that track.
#[utoipa::path(
    post,
    path = "/v1/route",
    tag = "missions",
    params(("format" = Option<dto::FormatParam>, Query, description = "The response's format: json (the default), or an export: geojson, kml, qgc, wpl (these need `origin`), csv")),
    request_body(content = RouteRequest, content_type = "application/json"),
    responses(
        (status = 200, description = "The route: total length, the direction at every waypoint, and one verified path per leg; with ?format=, the same as GeoJSON (a LineString for the route, a Point per waypoint), KML, a QGC plan or WPL file (the route as waypoints), or CSV", content(
            (dto::RouteOrQgc = "application/json"),
            (String = "application/geo+json"),
            (String = "application/vnd.google-earth.kml+xml"),
            (String = "text/plain"),
            (String = "text/csv"),
        )),
        (status = 400, description = "The body is not valid JSON, or ?format= names no format (type /problems/unknown-format)", body = ProblemDetails, content_type = "application/problem+json"),
        (status = 422, description = "Well-formed JSON but an invalid request: a geodetic format without origin (pointer /origin), a mission file over --max-mission-items waypoints (pointer /chord_tolerance), fewer than 2 or more than --max-waypoints waypoints, a bad field, consecutive waypoints no farther apart than 4 r_v (pointer /waypoints/i/position), too many samples, a wind without an airspeed (pointer /vehicle/airspeed) or not slower than it (pointer /wind), or a leg that no choice of directions can fly (type /problems/no-path, pointers to both waypoints)", body = ProblemDetails, content_type = "application/problem+json"),
        (status = 503, description = "The request did not complete within the configured timeout, or the compute pool is at capacity (type /problems/overloaded, with Retry-After)", body = ProblemDetails, content_type = "application/problem+json"),
    )
)]
pub(super) async fn route(
    State(state): State<Arc<AppState>>,
    Extension(arrival): Extension<Arrival>,
    RawQuery(query): RawQuery,
    JsonBody(req): JsonBody<RouteRequest>,
) -> Result<Response, ApiError> {
    let format = formats::format_of(query.as_deref())?;
    let input = validate::route_input(req, state.limits.max_waypoints)?;
    let (limits, metrics) = (state.limits, Arc::clone(&state.metrics));
    let body = state
        .compute(Lane::Missions, arrival, move |deadline| {
            route_body(&limits, format, &input, deadline, &metrics)
        })
        .await??;
    Ok(([(header::CONTENT_TYPE, HeaderValue::from_static(format.content_type()))], body).into_response())
}

/// The body of a `/v1/route` response in `format` for a validated route, planned under
/// `deadline` (run on the compute pool by the handler).
pub fn route_body(
    limits: &Limits,
    format: Format,
    input: &validate::RouteInput,
    deadline: &Deadline,
    metrics: &Metrics,
) -> Result<Vec<u8>, ApiError> {
    let route =
        crate::mission::route(&input.mission, &RouteOptions::default(), deadline).map_err(|e| match e {
            RouteError::NoPath { leg } => {
                let given = |i: usize| input.mission.waypoints()[i].direction.is_some();
                ApiError::NoRoute { leg, given: given(leg) && given(leg + 1) }
            }
            RouteError::Stopped(_) => ApiError::Timeout,
        })?;
    metrics.observe_mission("/v1/route", route.plans);
    if let Some(step) = input.sample_step {
        let count = response::route_sample_count(&route, step);
        response::check_samples(step, count, limits.max_samples, route.length, route.legs.len())?;
    }
    match format {
        Format::Json => {
            Ok(serde_json::to_vec(&response::route_response(input, &route)).expect("a route serialises"))
        }
        other => formats::route_export(other, input, &route, limits.max_mission_items),
    }
}

/// Optimal lengths between every ordered pair of poses.
///
/// `lengths[i][j]` is the optimal length `/v1/plan` gives from pose `i` to pose `j`, and
/// `optimal[i][j]` its type; both are null on the diagonal, for pairs no farther apart than
/// `4 r_v` (or farther than `1e7 r_v`), and where no candidate type exists. In a `wind` each cell
/// is the fastest candidate of `/v1/plan` in that wind: `lengths` its air length, `durations` its
/// flight time.
#[utoipa::path(
    post,
    path = "/v1/table",
    tag = "missions",
    request_body(content = TableRequest, content_type = "application/json"),
    responses(
        (status = 200, description = "The n x n tables of optimal lengths and types", body = TableResponse),
        (status = 400, description = "The body is not valid JSON", body = ProblemDetails, content_type = "application/problem+json"),
        (status = 422, description = "Well-formed JSON but an invalid request: no poses, more than --max-table-cells cells (pointer /poses), a wind without an airspeed (pointer /vehicle/airspeed) or not slower than it (pointer /wind), or a bad field", body = ProblemDetails, content_type = "application/problem+json"),
        (status = 503, description = "The request did not complete within the configured timeout, or the compute pool is at capacity (type /problems/overloaded, with Retry-After)", body = ProblemDetails, content_type = "application/problem+json"),
    )
)]
pub(super) async fn table(
    State(state): State<Arc<AppState>>,
    Extension(arrival): Extension<Arrival>,
    JsonBody(req): JsonBody<TableRequest>,
) -> Result<Response, ApiError> {
    let input = validate::table_input(req, state.limits.max_table_cells)?;
    let metrics = Arc::clone(&state.metrics);
    let body = state
        .compute(Lane::Missions, arrival, move |deadline| table_body(&input, deadline, &metrics))
        .await??;
    Ok(([(header::CONTENT_TYPE, HeaderValue::from_static("application/json"))], body).into_response())
}

/// The body of a `/v1/table` response for validated poses, computed under `deadline`.
pub fn table_body(
    input: &validate::TableInput,
    deadline: &Deadline,
    metrics: &Metrics,
) -> Result<Vec<u8>, ApiError> {
    let table = crate::mission::table_of(
        &input.poses,
        &input.sources,
        &input.destinations,
        &input.vehicle,
        input.wind,
        deadline,
    )
    .map_err(|_| ApiError::Timeout)?;
    metrics.observe_mission("/v1/table", table.plans);
    Ok(serde_json::to_vec(&response::table_response(&table, &input.vehicle, input.airspeed))
        .expect("a table serialises"))
}
