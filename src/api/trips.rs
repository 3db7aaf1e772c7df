//! `POST /v1/trip`: the order of a set of targets and their free directions chosen together, run
//! on the compute pool's mission lane. A trip's answer is the route through its targets in the
//! chosen order, so its JSON and its exports are a route's.

use std::sync::Arc;

use axum::Extension;
use axum::extract::{RawQuery, State};
use axum::http::{HeaderValue, header};
use axum::response::{IntoResponse, Response};

use super::dto::{self, ProblemDetails, TripRequest};
use super::error::ApiError;
use super::extract::JsonBody;
use super::metrics::Metrics;
use super::{AppState, Arrival, Lane, Limits, formats, response, validate};
use crate::deadline::Deadline;
use crate::export::Format;
use crate::mission::{TripError, TripOptions};

/// The shortest trip through targets: the visiting order and the free directions chosen together.
///
/// Small trips (up to 7 targets) score every order; larger ones search orders and directions
/// together by local search (segment moves and reversals, each scored over sampled headings),
/// and the best orders then get the route's own search. The answer is the route through the
/// targets in the chosen order, never longer than the route in the request's order with the same
/// ends. In a `wind` everything is chosen for the least total time. When the request's deadline
/// cuts the search short the best trip found by then is returned (`complete: false`).
#[utoipa::path(
    post,
    path = "/v1/trip",
    tag = "missions",
    params(("format" = Option<dto::FormatParam>, Query, description = "The response's format: json (the default), or an export of the trip's route: geojson, kml, qgc, wpl (these need `origin`), csv")),
    request_body(content = TripRequest, content_type = "application/json"),
    responses(
        (status = 200, description = "The trip: the visiting order, total length, the direction at every target, and one verified path per leg; with ?format=, the trip's route as GeoJSON, KML, a QGC plan or WPL file, or CSV", content(
            (dto::TripResponse = "application/json"),
            (String = "application/geo+json"),
            (String = "application/vnd.google-earth.kml+xml"),
            (String = "text/plain"),
            (String = "text/csv"),
        )),
        (status = 400, description = "The body is not valid JSON, or ?format= names no format (type /problems/unknown-format)", body = ProblemDetails, content_type = "application/problem+json"),
        (status = 422, description = "Well-formed JSON but an invalid request: fewer than 2 or more than --max-trip-targets targets (pointer /targets), a bad field (a `start` or `end` other than first/any or last/any among them), a geodetic format without origin, a wind without an airspeed or not slower than it, or targets that no order can join (type /problems/no-path, pointers to the targets)", body = ProblemDetails, content_type = "application/problem+json"),
        (status = 503, description = "No trip was found within the configured timeout, or the compute pool is at capacity (type /problems/overloaded, with Retry-After)", body = ProblemDetails, content_type = "application/problem+json"),
    )
)]
pub(super) async fn trip(
    State(state): State<Arc<AppState>>,
    Extension(arrival): Extension<Arrival>,
    RawQuery(query): RawQuery,
    JsonBody(req): JsonBody<TripRequest>,
) -> Result<Response, ApiError> {
    let format = formats::format_of(query.as_deref())?;
    let input = validate::trip_input(req, state.limits.max_trip_targets)?;
    let (limits, metrics) = (state.limits, Arc::clone(&state.metrics));
    let body = state
        .compute(Lane::Missions, arrival, move |deadline| {
            trip_body(&limits, format, &input, deadline, &metrics)
        })
        .await??;
    Ok(([(header::CONTENT_TYPE, HeaderValue::from_static(format.content_type()))], body).into_response())
}

/// The body of a `/v1/trip` response in `format` for a validated trip, searched under `deadline`
/// (run on the compute pool by the handler).
pub fn trip_body(
    limits: &Limits,
    format: Format,
    input: &validate::TripInput,
    deadline: &Deadline,
    metrics: &Metrics,
) -> Result<Vec<u8>, ApiError> {
    let trip = crate::mission::trip(
        &input.targets,
        input.vehicle,
        input.limits,
        input.wind,
        input.shape,
        &TripOptions::default(),
        deadline,
    )
    .map_err(|e| match e {
        TripError::NoOrder { targets } => ApiError::NoTrip(targets),
        TripError::Stopped(_) => ApiError::Timeout,
    })?;
    metrics.observe_mission("/v1/trip", trip.plans);
    let route_input = input.route_input(trip.mission.clone());
    if let Some(step) = input.sample_step {
        let count = response::route_sample_count(&trip.route, step);
        response::check_samples(step, count, limits.max_samples, trip.route.length, trip.route.legs.len())?;
    }
    match format {
        Format::Json => {
            Ok(serde_json::to_vec(&response::trip_response(&route_input, &trip)).expect("a trip serialises"))
        }
        other => formats::route_export(other, &route_input, &trip.route, limits.max_mission_items),
    }
}
