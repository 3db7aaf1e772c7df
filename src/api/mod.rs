//! The HTTP layer: routes, middleware, and the mapping of every failure to problem+json.
//!
//! Thin by design: a handler parses the JSON body and hands the rest of its work ([`plan_body`],
//! [`route_body`], [`table_body`], [`trip_body`]: validation, the solve under the request's deadline, the
//! response's bytes) to a lane of the compute pool. Nothing here knows about root finding, and the
//! solver knows nothing about HTTP.

pub mod dto;
pub mod error;
pub mod extract;
pub mod formats;
pub mod json;
mod layers;
pub mod metrics;
mod missions;
mod plan;
mod probes;
pub mod response;
mod trips;
pub mod validate;
pub mod viewer;

pub use missions::{route_body, table_body};
pub use plan::plan_body;
pub use trips::trip_body;

use std::sync::Arc;
use std::time::Duration;

use axum::Router;
use axum::http::HeaderValue;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use error::ApiError;
use metrics::Metrics;

use crate::compute::{ComputeError, ComputePool};
use crate::deadline::Deadline;
use crate::lifecycle::Lifecycle;

/// Longest client-sent `x-request-id` that is kept (visible ASCII only); others are replaced.
pub const MAX_REQUEST_ID: usize = 128;

/// Default request body limit: 1 MiB.
pub const DEFAULT_BODY_LIMIT: usize = 1 << 20;
/// Default request timeout.
pub const DEFAULT_REQUEST_TIMEOUT: Duration = Duration::from_secs(10);
/// Default cap on the number of samples in one response, over all candidates.
pub const DEFAULT_MAX_SAMPLES: usize = 20_000;
/// Default largest number of waypoints in one route.
pub const DEFAULT_MAX_WAYPOINTS: usize = 100;
/// Default largest number of targets in one trip.
pub const DEFAULT_MAX_TRIP_TARGETS: usize = 100;
/// Largest `--max-trip-targets` accepted at start-up.
pub const MAX_TRIP_TARGETS_LIMIT: usize = 2_000;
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
    /// Largest number of targets in one trip.
    pub max_trip_targets: usize,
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
            max_trip_targets: DEFAULT_MAX_TRIP_TARGETS,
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
    /// Largest number of targets in one trip.
    pub max_trip_targets: usize,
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
            max_trip_targets: config.max_trip_targets,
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

/// When a request arrived (its first look by the middleware): put in its extensions, so that its
/// work's deadline counts from there.
#[derive(Debug, Clone, Copy)]
pub struct Arrival(pub std::time::Instant);

impl Arrival {
    /// When a request that arrived then is out of time with `timeout`: the instant both the
    /// middleware's timeout and the work's deadline use. `None` past what `Instant` can hold (no
    /// timeout).
    pub fn expiry(self, timeout: std::time::Duration) -> Option<std::time::Instant> {
        self.0.checked_add(timeout)
    }
}

/// Which lane of the compute pool a job runs on.
#[derive(Debug, Clone, Copy)]
enum Lane {
    Plans,
    Missions,
}

impl AppState {
    /// Runs `job` on the compute pool's `lane` under the deadline of the request that arrived at
    /// `arrival`.
    /// The deadline of a request that arrived at `arrival`: `--request-timeout` after it, as the
    /// timeout layer counts, so the work stops when the request's time is up, not a timeout
    /// after the handler began.
    fn deadline(&self, arrival: Arrival) -> Deadline {
        arrival.expiry(self.request_timeout).map_or_else(Deadline::never, Deadline::at)
    }

    async fn compute<T, F>(&self, lane: Lane, arrival: Arrival, job: F) -> Result<T, ApiError>
    where
        F: FnOnce(&Deadline) -> T + Send + 'static,
        T: Send + 'static,
    {
        let pool = match lane {
            Lane::Plans => &self.plans,
            Lane::Missions => &self.missions,
        };
        pool.run(self.deadline(arrival), job).await.map_err(|e| match e {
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
        .routes(routes!(plan::plan))
        .routes(routes!(missions::route))
        .routes(routes!(missions::table))
        .routes(routes!(trips::trip))
        .routes(routes!(probes::healthz))
        .routes(routes!(probes::readyz))
        .routes(routes!(probes::metrics_text))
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
        .route("/openapi.json", axum::routing::get(probes::openapi_document))
        .merge(viewer::routes())
        .with_state(state)
        .merge(
            utoipa_swagger_ui::SwaggerUi::new("/docs")
                .config(utoipa_swagger_ui::Config::from("/openapi.json")),
        )
        .fallback(probes::not_found);
    layers::layered(routes, config, metrics)
}

/// Wraps `router` in the service's middleware: request id, tracing, catch-panic, timeout, body
/// limit, CORS, and the net that turns any bare error response into problem+json. Public so that
/// tests can put a deliberately failing route behind exactly the production stack.
pub fn with_middleware(router: Router, config: &AppConfig) -> Router {
    layers::layered(router, config, Arc::new(Metrics::new(None)))
}
