//! The middleware every request passes: a request id (a client's, if usable, else a generated
//! one), tracing, the in-flight count, CORS when configured, metrics, the net that gives every bare
//! error response its problem body, catch-panic, the timeout and the body limit.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

use axum::extract::{DefaultBodyLimit, Request, State};
use axum::http::{HeaderName, HeaderValue, Method, StatusCode, header};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use axum::{Extension, Router};
use tower_http::catch_panic::CatchPanicLayer;
use tower_http::cors::{AllowOrigin, CorsLayer};
use tower_http::request_id::{MakeRequestId, PropagateRequestIdLayer, RequestId, SetRequestIdLayer};
use tower_http::timeout::TimeoutLayer;
use tower_http::trace::TraceLayer;

use super::error::{ApiError, PROBLEM_JSON};
use super::extract::BodyLimit;
use super::metrics::{self, Metrics};
use super::{AppConfig, MAX_REQUEST_ID};
use crate::lifecycle::Lifecycle;

/// Paths that load balancers and scrapers poll: not logged per request unless asked.
const PROBES: [&str; 3] = ["/healthz", "/readyz", "/metrics"];

/// Longest request path written into a log line, characters.
const MAX_LOGGED_PATH: usize = 256;

/// [`with_middleware`], counting into `metrics`.
pub(super) fn layered(router: Router, config: &AppConfig, metrics: Arc<Metrics>) -> Router {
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
    if let Some(close) = fresh.headers().get(header::CONNECTION) {
        parts.headers.insert(header::CONNECTION, close.clone());
    }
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
