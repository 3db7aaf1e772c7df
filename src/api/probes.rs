//! What load balancers, scrapers and browsers poll: liveness, readiness, metrics, the OpenAPI
//! document, and the 404 of every other path.

use std::sync::Arc;

use axum::Json;
use axum::extract::State;
use axum::http::header;
use axum::response::{IntoResponse, Response};

use super::dto::{Health, ProblemDetails};
use super::error::ApiError;
use super::{AppState, metrics};

/// Readiness: 200 while serving, 503 from the moment shutdown starts (so that a load balancer
/// drains this replica before it stops).
#[utoipa::path(get, path = "/readyz", tag = "operations", responses(
    (status = 200, description = "The service takes requests", body = Health),
    (status = 503, description = "The service is shutting down (type /problems/shutting-down, with Retry-After)", body = ProblemDetails, content_type = "application/problem+json"),
))]
pub(super) async fn readyz(State(state): State<Arc<AppState>>) -> Result<Json<Health>, ApiError> {
    if state.lifecycle.ready() {
        Ok(Json(Health { status: "ready".into() }))
    } else {
        Err(ApiError::ShuttingDown)
    }
}

/// Metrics in the Prometheus text format (OpenMetrics 1.0): requests by route and status, latency
/// histograms, solver time and candidates per type, plans per mission request, problems by type
/// (requests shed, timed out), requests in flight and log lines dropped.
#[utoipa::path(get, path = "/metrics", tag = "operations", responses(
    (status = 200, description = "The metrics", body = String, content_type = "application/openmetrics-text; version=1.0.0; charset=utf-8"),
))]
pub(super) async fn metrics_text(State(state): State<Arc<AppState>>) -> Response {
    metrics::response(&state.metrics, &state.lifecycle)
}

/// Liveness: the process is up and serving.
#[utoipa::path(get, path = "/healthz", tag = "operations", responses((status = 200, description = "The service is up", body = Health)))]
pub(super) async fn healthz() -> Json<Health> {
    Json(Health { status: "ok".into() })
}

/// The OpenAPI document, byte for byte the checked-in `openapi/openapi.json`.
pub(super) async fn openapi_document(State(state): State<Arc<AppState>>) -> Response {
    ([(header::CONTENT_TYPE, "application/json")], state.openapi_json.clone()).into_response()
}

pub(super) async fn not_found(uri: axum::http::Uri) -> ApiError {
    ApiError::NotFound(uri.path().to_owned())
}
