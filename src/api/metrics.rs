//! `GET /metrics`: the service's counters in the Prometheus text format (OpenMetrics 1.0).
//!
//! One registry per app (no global state: two apps in one process, as in the tests, count
//! apart). Requests are labelled by their route (one of a closed set), never by the raw path, so
//! a client cannot grow the label set; the rest are labelled by closed sets (candidate type, problem type).

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

use axum::http::{HeaderValue, header};
use axum::response::{IntoResponse, Response};
use prometheus_client::encoding::EncodeLabelSet;
use prometheus_client::metrics::counter::Counter;
use prometheus_client::metrics::family::Family;
use prometheus_client::metrics::gauge::Gauge;
use prometheus_client::metrics::histogram::{Histogram, exponential_buckets};
use prometheus_client::registry::{Registry, Unit};

use crate::lifecycle::Lifecycle;
use crate::solver::{Candidate, CscType, NoSolution, Plan};

/// The content type Prometheus asks for and gets.
pub const CONTENT_TYPE: &str = "application/openmetrics-text; version=1.0.0; charset=utf-8";

/// The problem type of an error response, put in its extensions for [`Metrics::observe_request`] to count.
#[derive(Debug, Clone, Copy)]
pub struct ProblemKind(pub &'static str);

#[derive(Debug, Clone, Hash, PartialEq, Eq, EncodeLabelSet)]
struct RequestLabels {
    route: &'static str,
    method: &'static str,
    status: u16,
}

#[derive(Debug, Clone, Hash, PartialEq, Eq, EncodeLabelSet)]
struct RouteLabels {
    route: &'static str,
}

#[derive(Debug, Clone, Hash, PartialEq, Eq, EncodeLabelSet)]
struct TypeLabels {
    r#type: &'static str,
}

#[derive(Debug, Clone, Hash, PartialEq, Eq, EncodeLabelSet)]
struct NotFoundLabels {
    r#type: &'static str,
    reason: &'static str,
}

#[derive(Debug, Clone, Hash, PartialEq, Eq, EncodeLabelSet)]
struct ProblemLabels {
    problem: &'static str,
}

type HistogramFamily<L> = Family<L, Histogram, fn() -> Histogram>;

/// Why a type has no path, as its `reason` label, in the order of [`reason_index`].
const REASONS: [&str; 3] = ["no-root", "unverified", "no-arrival"];

/// The index of `why` in [`REASONS`].
fn reason_index(why: &NoSolution) -> usize {
    match why {
        NoSolution::NoRoot => 0,
        NoSolution::Unverified(_) => 1,
        NoSolution::NoArrival => 2,
    }
}

/// Every metric the service exports, and the registry that renders them.
///
/// The series whose labels are closed sets known up front (the latency of each route, the
/// candidates of each type and reason) are made when the metrics are, and each request updates
/// its own directly: no label hashing or family lock on the request path, and every series is
/// exported from the start, at 0 until counted.
#[derive(Debug)]
pub struct Metrics {
    registry: Registry,
    requests: Family<RequestLabels, Counter>,
    /// The request-duration histogram of each of [`ROUTES`], by index.
    latency: [Histogram; ROUTES.len()],
    in_flight: Gauge,
    problems: Family<ProblemLabels, Counter>,
    plan_seconds: Histogram,
    /// By [`CscType::index`].
    found: [Counter; 4],
    /// By [`CscType::index`], then [`reason_index`].
    not_found: [[Counter; 3]; 4],
    mission_plans: HistogramFamily<RouteLabels>,
    log_lines_dropped: Counter,
    /// Where the dropped-line count is read at each scrape (the log writer's own counter).
    dropped_source: Option<tracing_appender::non_blocking::ErrorCounter>,
    dropped_seen: AtomicU64,
}

/// Request latency buckets, seconds: 50 us to about 13 s.
fn latency_histogram() -> Histogram {
    Histogram::new(exponential_buckets(50e-6, 2.0, 19))
}

/// Plans per route or table request: 1 to about 16 million.
fn plans_histogram() -> Histogram {
    Histogram::new(exponential_buckets(1.0, 4.0, 13))
}

impl Metrics {
    /// The metrics, registered; `dropped` is the log writer's count of lines it had to drop.
    pub fn new(dropped: Option<tracing_appender::non_blocking::ErrorCounter>) -> Self {
        let mut registry = Registry::with_prefix("csc3d");
        let requests = Family::default();
        registry.register(
            "http_requests",
            "HTTP requests by matched route, method and status",
            requests.clone(),
        );
        let latency_family = HistogramFamily::new_with_constructor(latency_histogram as fn() -> Histogram);
        registry.register_with_unit(
            "http_request_duration",
            "Time from request to response head, by matched route",
            Unit::Seconds,
            latency_family.clone(),
        );
        let latency = ROUTES.map(|route| latency_family.get_or_create(&RouteLabels { route }).clone());
        let in_flight = Gauge::default();
        registry.register("http_requests_in_flight", "Requests being handled now", in_flight.clone());
        let problems = Family::default();
        registry.register(
            "problems",
            "Error responses by problem type (overloaded: shed by admission control; timeout: past the request timeout)",
            problems.clone(),
        );
        let plan_seconds = Histogram::new(exponential_buckets(2e-6, 2.0, 18));
        registry.register_with_unit(
            "solver_plan_duration",
            "Solver time of each /v1/plan (seeding, polishing, building and verifying the four types)",
            Unit::Seconds,
            plan_seconds.clone(),
        );
        let found_family = Family::<TypeLabels, Counter>::default();
        registry.register(
            "solver_candidates_found",
            "Candidates found, by type, in /v1/plan",
            found_family.clone(),
        );
        let not_found_family = Family::<NotFoundLabels, Counter>::default();
        registry.register(
            "solver_candidates_not_found",
            "Candidates with no path, by type and reason (no-root, unverified, no-arrival), in /v1/plan",
            not_found_family.clone(),
        );
        let found =
            CscType::ALL.map(|kind| found_family.get_or_create(&TypeLabels { r#type: kind.id() }).clone());
        let not_found = CscType::ALL.map(|kind| {
            REASONS.map(|reason| {
                not_found_family.get_or_create(&NotFoundLabels { r#type: kind.id(), reason }).clone()
            })
        });
        let mission_plans = HistogramFamily::new_with_constructor(plans_histogram as fn() -> Histogram);
        registry.register(
            "mission_plans",
            "Plans made per /v1/route or /v1/table request",
            mission_plans.clone(),
        );
        let log_lines_dropped = Counter::default();
        registry.register(
            "log_lines_dropped",
            "Log lines dropped because the log writer's queue was full",
            log_lines_dropped.clone(),
        );
        Self {
            registry,
            requests,
            latency,
            in_flight,
            problems,
            plan_seconds,
            found,
            not_found,
            mission_plans,
            log_lines_dropped,
            dropped_source: dropped,
            dropped_seen: AtomicU64::new(0),
        }
    }

    /// Counts one plan of `/v1/plan`: its solver time and what each type came to.
    pub fn observe_plan(&self, plan: &Plan, solve: Duration) {
        self.plan_seconds.observe(solve.as_secs_f64());
        for candidate in &plan.candidates {
            let kind = candidate.kind().index();
            match candidate {
                Candidate::Found(_) => self.found[kind].inc(),
                Candidate::NotFound(_, why) => self.not_found[kind][reason_index(why)].inc(),
            };
        }
    }

    /// Counts the plans one route or table request made.
    pub fn observe_mission(&self, route: &'static str, plans: usize) {
        self.mission_plans.get_or_create(&RouteLabels { route }).observe(plans as f64);
    }

    /// The metrics as OpenMetrics text, the in-flight gauge and the dropped-line count read now.
    pub fn render(&self, lifecycle: &Lifecycle) -> String {
        self.in_flight.set(i64::try_from(lifecycle.in_flight()).unwrap_or(i64::MAX));
        if let Some(source) = &self.dropped_source {
            let now = source.dropped_lines() as u64;
            let before = self.dropped_seen.swap(now, Ordering::Relaxed);
            self.log_lines_dropped.inc_by(now.saturating_sub(before));
        }
        let mut text = String::new();
        prometheus_client::encoding::text::encode(&mut text, &self.registry).expect("writing to a String");
        text
    }
}

impl Metrics {
    /// Counts one request by route, method and status, times it, and counts an error response by
    /// its problem type (the [`ProblemKind`] its body was made with).
    pub fn observe_request(
        &self,
        route: Route,
        method: &'static str,
        response: &Response,
        elapsed: Duration,
    ) {
        let status = response.status().as_u16();
        self.latency[route.0].observe(elapsed.as_secs_f64());
        let route = route.label();
        self.requests.get_or_create(&RequestLabels { route, method, status }).inc();
        if let Some(ProblemKind(problem)) = response.extensions().get::<ProblemKind>() {
            self.problems.get_or_create(&ProblemLabels { problem }).inc();
        }
    }
}

/// The label of a method: the standard ones by name, any other (a client can invent methods) as
/// `other`, so the set is closed.
pub fn method_label(method: &axum::http::Method) -> &'static str {
    use axum::http::Method;
    const KNOWN: [(Method, &str); 9] = [
        (Method::GET, "GET"),
        (Method::POST, "POST"),
        (Method::HEAD, "HEAD"),
        (Method::PUT, "PUT"),
        (Method::DELETE, "DELETE"),
        (Method::PATCH, "PATCH"),
        (Method::OPTIONS, "OPTIONS"),
        (Method::CONNECT, "CONNECT"),
        (Method::TRACE, "TRACE"),
    ];
    KNOWN.iter().find(|(m, _)| m == method).map_or("other", |(_, name)| name)
}

/// The route labels: the service's own routes, the viewer's and the docs' pages (each under one
/// label), and `unmatched` last.
const ROUTES: [&str; 11] = [
    "/v1/plan",
    "/v1/route",
    "/v1/table",
    "/v1/trip",
    "/healthz",
    "/readyz",
    "/metrics",
    "/openapi.json",
    "/viewer",
    "/docs",
    "unmatched",
];

/// A request's route, as an index into [`ROUTES`]: the label set is closed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Route(usize);

impl Route {
    /// The route of a request's path: one of the service's own routes (the viewer's and the
    /// docs' pages each as one), or `unmatched`. The service's routes have no parameters, so the
    /// path names its route as the router's match would.
    pub fn of(path: &str) -> Self {
        let under = |prefix: &str| {
            path.strip_prefix(prefix).is_some_and(|rest| rest.is_empty() || rest.starts_with('/'))
        };
        let label = if under("/viewer") {
            "/viewer"
        } else if under("/docs") {
            "/docs"
        } else {
            path
        };
        Self(ROUTES[..ROUTES.len() - 1].iter().position(|r| *r == label).unwrap_or(ROUTES.len() - 1))
    }

    /// Its label in `/metrics`.
    pub fn label(self) -> &'static str {
        ROUTES[self.0]
    }
}

/// The label of a request's path ([`Route::of`]).
pub fn route_label(path: &str) -> &'static str {
    Route::of(path).label()
}

/// The `/metrics` response.
pub fn response(metrics: &Metrics, lifecycle: &Lifecycle) -> Response {
    ([(header::CONTENT_TYPE, HeaderValue::from_static(CONTENT_TYPE))], metrics.render(lifecycle))
        .into_response()
}
