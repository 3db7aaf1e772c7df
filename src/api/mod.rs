//! The HTTP layer: routes, middleware, and the mapping of every failure to problem+json.
//!
//! Thin by design: a handler parses the JSON body and hands the rest of its work ([`plan_body`],
//! [`route_body`], [`table_body`]: validation, the solve under the request's deadline, the
//! response's bytes) to a lane of the compute pool. Nothing here knows about root finding, and the
//! solver knows nothing about HTTP.

pub mod dto;
pub mod error;
pub mod extract;
pub mod formats;
pub mod json;
pub mod metrics;
pub mod response;
pub mod validate;
pub mod viewer;

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

use axum::extract::{DefaultBodyLimit, RawQuery, Request, State};
use axum::http::{HeaderName, HeaderValue, Method, StatusCode, header};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use axum::{Extension, Json, Router};
use tower_http::catch_panic::CatchPanicLayer;
use tower_http::cors::{AllowOrigin, CorsLayer};
use tower_http::request_id::{MakeRequestId, PropagateRequestIdLayer, RequestId, SetRequestIdLayer};
use tower_http::timeout::TimeoutLayer;
use tower_http::trace::TraceLayer;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use dto::{FieldError, Health, PlanRequest, ProblemDetails, RouteRequest, TableRequest, TableResponse};
use error::{ApiError, PROBLEM_JSON};
use extract::{BodyLimit, JsonBody};
use validate::PlanInput;

use crate::compute::{ComputeError, ComputePool};
use crate::deadline::Deadline;
use crate::export::Format;
use crate::mission::{RouteError, RouteOptions};
use crate::server::Lifecycle;
use metrics::Metrics;

/// Paths that load balancers and scrapers poll: not logged per request unless asked.
const PROBES: [&str; 3] = ["/healthz", "/readyz", "/metrics"];

/// Longest client-sent `x-request-id` that is kept (visible ASCII only); others are replaced.
pub const MAX_REQUEST_ID: usize = 128;

/// Longest request path written into a log line, characters.
const MAX_LOGGED_PATH: usize = 256;

/// Default request body limit: 1 MiB.
pub const DEFAULT_BODY_LIMIT: usize = 1 << 20;
/// Default request timeout.
pub const DEFAULT_REQUEST_TIMEOUT: Duration = Duration::from_secs(10);
/// Default cap on the number of samples in one response, over all candidates.
pub const DEFAULT_MAX_SAMPLES: usize = 20_000;
/// Default largest number of waypoints in one route.
pub const DEFAULT_MAX_WAYPOINTS: usize = 100;
/// Default largest number of cells (`n x n`) in one table: 100 poses.
pub const DEFAULT_MAX_TABLE_CELLS: usize = 10_000;
/// Default number of compute jobs (routes, tables) queued or running at once; past it, a 503.
pub const DEFAULT_COMPUTE_QUEUE: usize = 64;
/// Default number of plans queued or running at once; past it, a 503. A plan is at most a few
/// milliseconds of work, so a full queue drains in well under a second.
pub const DEFAULT_PLAN_QUEUE: usize = 256;
/// Default largest number of waypoints in a mission file (`qgc`, `wpl`): autopilot boards hold
/// about 500 to 700 items.
pub const DEFAULT_MAX_MISSION_ITEMS: usize = 500;
/// Largest `--max-mission-items` accepted at start-up.
pub const MAX_MISSION_ITEMS_LIMIT: usize = 100_000;
/// Largest `--max-waypoints` accepted at start-up.
pub const MAX_WAYPOINTS_LIMIT: usize = 10_000;
/// Largest `--max-table-cells` accepted at start-up (a 1000-pose table, about a million plans).
pub const MAX_TABLE_CELLS_LIMIT: usize = 1_000_000;
/// Largest `--compute-queue` and `--compute-threads` accepted at start-up.
pub const MAX_COMPUTE_LIMIT: usize = 4096;
/// Largest `--request-timeout` accepted at start-up: one day.
pub const MAX_REQUEST_TIMEOUT: Duration = Duration::from_secs(86_400);
/// Largest `--body-limit` accepted at start-up: 1 GiB.
pub const MAX_BODY_LIMIT: usize = 1 << 30;
/// Largest `--max-samples` accepted at start-up: ten million samples are about 1.5 GB of JSON.
pub const MAX_SAMPLES_LIMIT: usize = 10_000_000;

/// What the service is built with.
#[derive(Debug, Clone)]
pub struct AppConfig {
    /// Largest accepted request body, bytes.
    pub body_limit: usize,
    /// Time a request may take, from its first byte to its response.
    pub request_timeout: Duration,
    /// Browser origins allowed by CORS; empty (the default) sends no CORS headers at all.
    pub cors_origins: Vec<HeaderValue>,
    /// Largest number of samples one response may carry, over all candidates.
    pub max_samples: usize,
    /// Largest number of waypoints in one route.
    pub max_waypoints: usize,
    /// Largest number of cells (`n x n`) in one table.
    pub max_table_cells: usize,
    /// Compute threads of each lane (plans; routes and tables); 0 is one per core.
    pub compute_threads: usize,
    /// Route and table jobs queued or running at once before requests get a 503 with `Retry-After`.
    pub compute_queue: usize,
    /// Plans queued or running at once before requests get a 503 with `Retry-After`.
    pub plan_queue: usize,
    /// Largest number of waypoints in one mission file.
    pub max_mission_items: usize,
    /// Readiness and requests in flight, shared with the server ([`crate::server`]).
    pub lifecycle: Arc<Lifecycle>,
    /// Log each `/healthz`, `/readyz` and `/metrics` request too (off: probes would drown the log).
    pub log_probes: bool,
    /// The log writer's count of dropped lines, exported by `/metrics`.
    pub log_lines_dropped: Option<tracing_appender::non_blocking::ErrorCounter>,
}

impl Default for AppConfig {
    fn default() -> Self {
        Self {
            body_limit: DEFAULT_BODY_LIMIT,
            request_timeout: DEFAULT_REQUEST_TIMEOUT,
            cors_origins: Vec::new(),
            max_samples: DEFAULT_MAX_SAMPLES,
            max_waypoints: DEFAULT_MAX_WAYPOINTS,
            max_table_cells: DEFAULT_MAX_TABLE_CELLS,
            compute_threads: 0,
            compute_queue: DEFAULT_COMPUTE_QUEUE,
            plan_queue: DEFAULT_PLAN_QUEUE,
            max_mission_items: DEFAULT_MAX_MISSION_ITEMS,
            lifecycle: Arc::default(),
            log_probes: false,
            log_lines_dropped: None,
        }
    }
}

/// The size limits a request is held to (from [`AppConfig`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Largest number of samples one response may carry, over all candidates.
    pub max_samples: usize,
    /// Largest number of waypoints in one route.
    pub max_waypoints: usize,
    /// Largest number of cells (`n x n`) in one table.
    pub max_table_cells: usize,
    /// Largest number of waypoints in one mission file.
    pub max_mission_items: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Self::from(&AppConfig::default())
    }
}

impl From<&AppConfig> for Limits {
    fn from(config: &AppConfig) -> Self {
        Self {
            max_samples: config.max_samples,
            max_waypoints: config.max_waypoints,
            max_table_cells: config.max_table_cells,
            max_mission_items: config.max_mission_items,
        }
    }
}

/// Shared, read-only state of the handlers.
#[derive(Debug)]
struct AppState {
    limits: Limits,
    lifecycle: Arc<Lifecycle>,
    metrics: Arc<Metrics>,
    request_timeout: Duration,
    /// The compute pool's two lanes: plans, each a few milliseconds at most, do not wait behind
    /// routes and tables, which can take seconds (the OS shares the cores between the lanes).
    plans: ComputePool,
    missions: ComputePool,
    openapi_json: String,
}

/// Which lane of the compute pool a job runs on.
#[derive(Debug, Clone, Copy)]
enum Lane {
    Plans,
    Missions,
}

impl AppState {
    /// Runs `job` on the compute pool's `lane` under the request's deadline.
    async fn compute<T, F>(&self, lane: Lane, job: F) -> Result<T, ApiError>
    where
        F: FnOnce(&Deadline) -> T + Send + 'static,
        T: Send + 'static,
    {
        let pool = match lane {
            Lane::Plans => &self.plans,
            Lane::Missions => &self.missions,
        };
        pool.run(Deadline::after(self.request_timeout), job).await.map_err(|e| match e {
            ComputeError::Busy => ApiError::Overloaded,
            ComputeError::Dropped => ApiError::Internal,
        })
    }
}

/// The OpenAPI document, built from the same routes the server serves.
pub fn openapi() -> utoipa::openapi::OpenApi {
    routes_and_doc().1
}

/// The OpenAPI document as served at `/openapi.json` and checked in as `openapi/openapi.json`.
pub fn openapi_json() -> String {
    let mut text = openapi().to_pretty_json().expect("the OpenAPI document serialises");
    text.push('\n');
    text
}

fn routes_and_doc() -> (Router<Arc<AppState>>, utoipa::openapi::OpenApi) {
    let (router, mut doc) = OpenApiRouter::with_openapi(crate::openapi::base())
        .routes(routes!(plan))
        .routes(routes!(route))
        .routes(routes!(table))
        .routes(routes!(healthz))
        .routes(routes!(readyz))
        .routes(routes!(metrics_text))
        .split_for_parts();
    crate::openapi::add_common_responses(&mut doc);
    (router, doc)
}

/// The whole service: routes, docs, and middleware.
pub fn app(config: &AppConfig) -> Router {
    let (routes, _) = routes_and_doc();
    let lane = |queue| ComputePool::new(config.compute_threads, queue).expect("the compute threads start");
    let metrics = Arc::new(Metrics::new(config.log_lines_dropped.clone()));
    let state = Arc::new(AppState {
        limits: Limits::from(config),
        lifecycle: Arc::clone(&config.lifecycle),
        metrics: Arc::clone(&metrics),
        request_timeout: config.request_timeout,
        plans: lane(config.plan_queue),
        missions: lane(config.compute_queue),
        openapi_json: openapi_json(),
    });
    let routes = routes
        .route("/openapi.json", axum::routing::get(openapi_document))
        .merge(viewer::routes())
        .with_state(state)
        .merge(
            utoipa_swagger_ui::SwaggerUi::new("/docs")
                .config(utoipa_swagger_ui::Config::from("/openapi.json")),
        )
        .fallback(not_found);
    layered(routes, config, metrics)
}

/// Wraps `router` in the service's middleware: request id, tracing, catch-panic, timeout, body
/// limit, CORS, and the net that turns any bare error response into problem+json. Public so that
/// tests can put a deliberately failing route behind exactly the production stack.
pub fn with_middleware(router: Router, config: &AppConfig) -> Router {
    layered(router, config, Arc::new(Metrics::new(None)))
}

/// [`with_middleware`], counting into `metrics`.
fn layered(router: Router, config: &AppConfig, metrics: Arc<Metrics>) -> Router {
    let x_request_id = HeaderName::from_static("x-request-id");
    let router = router
        .layer(DefaultBodyLimit::max(config.body_limit))
        .layer(Extension(BodyLimit(config.body_limit)))
        .layer(TimeoutLayer::with_status_code(StatusCode::SERVICE_UNAVAILABLE, config.request_timeout))
        .layer(CatchPanicLayer::custom(panic_response))
        .layer(middleware::from_fn(problem_for_bare_errors))
        .layer(middleware::from_fn_with_state(metrics, metrics::track));
    let router = if config.cors_origins.is_empty() {
        router
    } else {
        router.layer(
            CorsLayer::new()
                .allow_origin(AllowOrigin::list(config.cors_origins.clone()))
                .allow_methods([Method::GET, Method::POST])
                .allow_headers([header::CONTENT_TYPE, x_request_id.clone()])
                .expose_headers([x_request_id.clone()])
                .max_age(Duration::from_secs(600)),
        )
    };
    let log_probes = config.log_probes;
    router
        .layer(middleware::from_fn_with_state(Arc::clone(&config.lifecycle), count_in_flight))
        .layer(PropagateRequestIdLayer::new(x_request_id.clone()))
        .layer(
            TraceLayer::new_for_http()
                .make_span_with(move |req: &Request| {
                    let path = req.uri().path();
                    if !log_probes && PROBES.contains(&path) {
                        return tracing::Span::none();
                    }
                    let id = req.headers().get("x-request-id").and_then(|v| v.to_str().ok()).unwrap_or("-");
                    // Debug formatting quotes and escapes: a client's text cannot forge fields.
                    let path: String = path.chars().take(MAX_LOGGED_PATH).collect();
                    tracing::info_span!("request", method = %req.method(), path = ?path, request_id = %id)
                })
                .on_request(())
                .on_response(|response: &Response, latency: Duration, span: &tracing::Span| {
                    if !span.is_disabled() {
                        let status = response.status().as_u16();
                        tracing::info!(
                            status,
                            latency_us = latency.as_micros() as u64,
                            "finished processing request"
                        );
                    }
                }),
        )
        .layer(SetRequestIdLayer::new(x_request_id, RequestIds::default()))
        .layer(middleware::from_fn(drop_unusable_request_id))
}

/// Counts the request in flight (for the shutdown's report) while the inner service handles it.
async fn count_in_flight(State(lifecycle): State<Arc<Lifecycle>>, req: Request, next: Next) -> Response {
    let _in_flight = lifecycle.request();
    next.run(req).await
}

/// A client's `x-request-id` is echoed and logged only if it is 1 to [`MAX_REQUEST_ID`] visible
/// ASCII characters; otherwise it is removed, and a generated one takes its place.
async fn drop_unusable_request_id(mut req: Request, next: Next) -> Response {
    let usable = |v: &HeaderValue| {
        (1..=MAX_REQUEST_ID).contains(&v.len()) && v.as_bytes().iter().all(|b| b.is_ascii_graphic())
    };
    if req.headers().get("x-request-id").is_some_and(|v| !usable(v)) {
        req.headers_mut().remove("x-request-id");
    }
    next.run(req).await
}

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
async fn plan(
    State(state): State<Arc<AppState>>,
    RawQuery(query): RawQuery,
    JsonBody(req): JsonBody<PlanRequest>,
) -> Result<Response, ApiError> {
    let format = formats::format_of(query.as_deref())?;
    let (limits, metrics) = (state.limits, Arc::clone(&state.metrics));
    let body = state
        .compute(Lane::Plans, move |deadline| plan_body(&limits, format, req, deadline, &metrics))
        .await??;
    Ok(([(header::CONTENT_TYPE, HeaderValue::from_static(format.content_type()))], body).into_response())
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
    let (plan, roots) = if input.all_roots {
        let (plan, roots) =
            crate::solver::plan_with_roots_until(&input.problem, deadline).map_err(|_| ApiError::Timeout)?;
        (plan, Some(roots))
    } else {
        (crate::solver::plan_until(&input.problem, deadline).map_err(|_| ApiError::Timeout)?, None)
    };
    metrics.observe_plan(&plan, started.elapsed());
    if let Some(step) = input.sample_step {
        check_sample_count(&plan, step, limits.max_samples)?;
    }
    match format {
        // `to_json` writes the same bytes as `Json(..)` would, at a fraction of the cost (see json.rs).
        Format::Json => Ok(response::plan_response(&input, &plan, roots.as_ref()).to_json()),
        other => formats::plan_export(other, &input, &plan, limits.max_mission_items),
    }
}

/// The shortest route through waypoints, with the free directions chosen.
///
/// Each waypoint without a `direction` gets the one that makes the route shortest: the service
/// searches the level directions at 16 azimuths (and the chord through the neighbours) over the
/// whole route by dynamic programming, then refines each chosen direction in azimuth and climb.
/// Each leg is the optimal candidate `/v1/plan` gives for its two waypoints and their directions.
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
        (status = 422, description = "Well-formed JSON but an invalid request: a geodetic format without origin (pointer /origin), a mission file over --max-mission-items waypoints (pointer /chord_tolerance), fewer than 2 or more than --max-waypoints waypoints, a bad field, consecutive waypoints no farther apart than 4 r_v (pointer /waypoints/i/position), too many samples, or a leg that no choice of directions can fly (type /problems/no-path, pointers to both waypoints)", body = ProblemDetails, content_type = "application/problem+json"),
        (status = 503, description = "The request did not complete within the configured timeout, or the compute pool is at capacity (type /problems/overloaded, with Retry-After)", body = ProblemDetails, content_type = "application/problem+json"),
    )
)]
async fn route(
    State(state): State<Arc<AppState>>,
    RawQuery(query): RawQuery,
    JsonBody(req): JsonBody<RouteRequest>,
) -> Result<Response, ApiError> {
    let format = formats::format_of(query.as_deref())?;
    let input = validate::route_input(req, state.limits.max_waypoints)?;
    let (limits, metrics) = (state.limits, Arc::clone(&state.metrics));
    let body = state
        .compute(Lane::Missions, move |deadline| route_body(&limits, format, &input, deadline, &metrics))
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
        check_samples(step, count, limits.max_samples, route.length, route.legs.len())?;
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
/// `4 r_v` (or farther than `1e7 r_v`), and where no candidate type exists.
#[utoipa::path(
    post,
    path = "/v1/table",
    tag = "missions",
    request_body(content = TableRequest, content_type = "application/json"),
    responses(
        (status = 200, description = "The n x n tables of optimal lengths and types", body = TableResponse),
        (status = 400, description = "The body is not valid JSON", body = ProblemDetails, content_type = "application/problem+json"),
        (status = 422, description = "Well-formed JSON but an invalid request: no poses, more than --max-table-cells cells (pointer /poses), or a bad field", body = ProblemDetails, content_type = "application/problem+json"),
        (status = 503, description = "The request did not complete within the configured timeout, or the compute pool is at capacity (type /problems/overloaded, with Retry-After)", body = ProblemDetails, content_type = "application/problem+json"),
    )
)]
async fn table(
    State(state): State<Arc<AppState>>,
    JsonBody(req): JsonBody<TableRequest>,
) -> Result<Response, ApiError> {
    let input = validate::table_input(req, state.limits.max_table_cells)?;
    let metrics = Arc::clone(&state.metrics);
    let body =
        state.compute(Lane::Missions, move |deadline| table_body(&input, deadline, &metrics)).await??;
    Ok(([(header::CONTENT_TYPE, HeaderValue::from_static("application/json"))], body).into_response())
}

/// The body of a `/v1/table` response for validated poses, computed under `deadline`.
pub fn table_body(
    input: &validate::TableInput,
    deadline: &Deadline,
    metrics: &Metrics,
) -> Result<Vec<u8>, ApiError> {
    let table =
        crate::mission::table(&input.poses, &input.vehicle, deadline).map_err(|_| ApiError::Timeout)?;
    metrics.observe_mission("/v1/table", table.plans);
    Ok(serde_json::to_vec(&response::table_response(&table, &input.vehicle)).expect("a table serialises"))
}

/// `Ok` when `total` samples (over paths of `length` metres in all, in `pieces` sampled pieces)
/// are within `limit`; otherwise the 422 naming the smallest step that fits. A saturated count is
/// over any limit, even one set to `usize::MAX` by a library user.
fn check_samples(step: f64, total: usize, limit: usize, length: f64, pieces: usize) -> Result<(), ApiError> {
    if total <= limit && total < usize::MAX {
        return Ok(());
    }
    // sample_count(l, step) <= l / step + 2 for each piece, so this step always fits.
    let budget = limit.saturating_sub(2 * pieces).max(1) as f64;
    let smallest = length / budget;
    Err(ApiError::TooManySamples(FieldError {
        pointer: "/sample_step".into(),
        detail: format!(
            "sample_step {step} m would give {total} samples, more than the limit of {limit}; use sample_step >= \
             {smallest:.6} m"
        ),
    }))
}

/// Refuses a `sample_step` that would put more than `limit` samples in the response.
fn check_sample_count(plan: &crate::solver::Plan, step: f64, limit: usize) -> Result<(), ApiError> {
    let lengths: Vec<f64> = plan.candidates.iter().filter_map(|c| c.path().map(|p| p.length)).collect();
    let total: usize =
        lengths.iter().map(|&l| crate::path::sample_count(l, step)).fold(0, usize::saturating_add);
    check_samples(step, total, limit, lengths.iter().sum(), lengths.len())
}

/// Readiness: 200 while serving, 503 from the moment shutdown starts (so that a load balancer
/// drains this replica before it stops).
#[utoipa::path(get, path = "/readyz", tag = "operations", responses(
    (status = 200, description = "The service takes requests", body = Health),
    (status = 503, description = "The service is shutting down (type /problems/shutting-down, with Retry-After)", body = ProblemDetails, content_type = "application/problem+json"),
))]
async fn readyz(State(state): State<Arc<AppState>>) -> Result<Json<Health>, ApiError> {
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
async fn metrics_text(State(state): State<Arc<AppState>>) -> Response {
    metrics::response(&state.metrics, &state.lifecycle)
}

/// Liveness: the process is up and serving.
#[utoipa::path(get, path = "/healthz", tag = "operations", responses((status = 200, description = "The service is up", body = Health)))]
async fn healthz() -> Json<Health> {
    Json(Health { status: "ok".into() })
}

/// The OpenAPI document, byte for byte the checked-in `openapi/openapi.json`.
async fn openapi_document(State(state): State<Arc<AppState>>) -> Response {
    ([(header::CONTENT_TYPE, "application/json")], state.openapi_json.clone()).into_response()
}

async fn not_found(uri: axum::http::Uri) -> ApiError {
    ApiError::NotFound(uri.path().to_owned())
}

/// Any error response produced below without a problem body (axum's 405, the timeout's 503, a
/// rejection from a layer) gets the problem for its status; its headers (such as `Allow`) stay.
async fn problem_for_bare_errors(req: Request, next: Next) -> Response {
    let method = req.method().clone();
    let response = next.run(req).await;
    let status = response.status();
    let is_problem =
        response.headers().get(header::CONTENT_TYPE).is_some_and(|v| v.as_bytes() == PROBLEM_JSON.as_bytes());
    if !(status.is_client_error() || status.is_server_error()) || is_problem {
        return response;
    }
    let error = match status {
        StatusCode::METHOD_NOT_ALLOWED => ApiError::MethodNotAllowed(method.to_string()),
        StatusCode::SERVICE_UNAVAILABLE => ApiError::Timeout,
        StatusCode::PAYLOAD_TOO_LARGE => ApiError::PayloadTooLarge(0),
        other => ApiError::Status(other),
    };
    let (mut parts, _) = response.into_parts();
    let fresh = error.into_response();
    if let Some(kind) = fresh.extensions().get::<metrics::ProblemKind>() {
        parts.extensions.insert(*kind);
    }
    parts.headers.remove(header::CONTENT_LENGTH);
    parts.headers.insert(header::CONTENT_TYPE, HeaderValue::from_static(PROBLEM_JSON));
    Response::from_parts(parts, fresh.into_body())
}

/// A panic in a handler: logged with its message, answered as a bare 500 problem.
fn panic_response(panic: Box<dyn std::any::Any + Send + 'static>) -> Response {
    let message = panic
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "non-string panic payload".into());
    tracing::error!(panic = %message, "handler panicked");
    ApiError::Internal.into_response()
}

/// Request ids: a per-process random-enough prefix and a counter, unique across restarts in
/// practice without a UUID dependency.
#[derive(Clone)]
struct RequestIds {
    prefix: u64,
    next: Arc<AtomicU64>,
}

impl Default for RequestIds {
    fn default() -> Self {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos() as u64);
        Self { prefix: nanos ^ (u64::from(std::process::id()) << 32), next: Arc::new(AtomicU64::new(1)) }
    }
}

impl MakeRequestId for RequestIds {
    fn make_request_id<B>(&mut self, _: &axum::http::Request<B>) -> Option<RequestId> {
        let n = self.next.fetch_add(1, Ordering::Relaxed);
        HeaderValue::from_str(&format!("{:016x}-{n:08x}", self.prefix)).ok().map(RequestId::new)
    }
}
