//! The middleware every request passes: a request id (a client's, if usable, else a generated
//! one), tracing, the in-flight count, CORS when configured, metrics, the net that gives every bare
//! error response its problem body, the timeout, catch-panic and the body limit.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

use std::convert::Infallible;
use std::future::Future;
use std::pin::Pin;
use std::task::{Context, Poll};
use std::time::Instant;

use axum::body::{Body, Bytes};
use axum::extract::{DefaultBodyLimit, Request};
use axum::http::{HeaderName, HeaderValue, Method, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::{Extension, Router};
use tower::{Service, ServiceBuilder};
use tower_http::catch_panic::CatchPanicLayer;
use tower_http::cors::{AllowOrigin, CorsLayer};
use tower_http::request_id::{MakeRequestId, PropagateRequestIdLayer, RequestId, SetRequestIdLayer};
use tower_http::trace::TraceLayer;

use super::error::{ApiError, PROBLEM_JSON};
use super::extract::BodyLimit;
use super::metrics::{self, Metrics};
use super::{AppConfig, Arrival, MAX_REQUEST_ID};
use crate::lifecycle::Lifecycle;

/// Paths that load balancers and scrapers poll: not logged per request unless asked.
const PROBES: [&str; 3] = ["/healthz", "/readyz", "/metrics"];

/// Longest request path written into a log line, characters.
const MAX_LOGGED_PATH: usize = 256;

/// [`with_middleware`], counting into `metrics`.
///
/// The stack wraps the router as a whole, as concrete tower services, not route by route: axum's
/// `Router::layer` puts every layer around every route, and each request then clones and boxes
/// the route's whole stack again (with `from_fn` middleware, once per layer): about 30 K of the
/// 52 K instructions a `/healthz` request took. Outermost first.
pub(super) fn layered(router: Router, config: &AppConfig, metrics: Arc<Metrics>) -> Router {
    let x_request_id = HeaderName::from_static("x-request-id");
    let cors = (!config.cors_origins.is_empty()).then(|| {
        CorsLayer::new()
            .allow_origin(AllowOrigin::list(config.cors_origins.clone()))
            .allow_methods([Method::GET, Method::POST])
            .allow_headers([header::CONTENT_TYPE, x_request_id.clone()])
            .expose_headers([x_request_id.clone()])
            .max_age(Duration::from_secs(600))
    });
    let log_probes = config.log_probes;
    let trace = TraceLayer::new_for_http()
        .make_span_with(move |req: &Request| {
            let path = req.uri().path();
            // The span's fields are built only where a request's log line would be written.
            if !tracing::enabled!(tracing::Level::INFO) || (!log_probes && PROBES.contains(&path)) {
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
        });
    let stack = ServiceBuilder::new()
        .map_request(drop_unusable_request_id)
        .layer(SetRequestIdLayer::new(x_request_id.clone(), RequestIds::default()))
        .layer(trace)
        .layer(PropagateRequestIdLayer::new(x_request_id))
        .option_layer(cors)
        .layer_fn(|inner| Observe {
            inner,
            lifecycle: Arc::clone(&config.lifecycle),
            metrics: Arc::clone(&metrics),
            timeout: config.request_timeout,
        })
        .layer(CatchPanicLayer::custom(panic_response))
        .layer(Extension(BodyLimit(config.body_limit)))
        .layer(DefaultBodyLimit::max(config.body_limit))
        .service(router);
    Router::new().fallback_service(stack)
}

/// A client's `x-request-id` is kept (echoed and logged) only if it is 1 to [`MAX_REQUEST_ID`]
/// visible ASCII characters; otherwise it is removed, and a generated one takes its place.
fn drop_unusable_request_id(mut req: Request) -> Request {
    let usable = |v: &HeaderValue| {
        (1..=MAX_REQUEST_ID).contains(&v.len()) && v.as_bytes().iter().all(|b| b.is_ascii_graphic())
    };
    if req.headers().get("x-request-id").is_some_and(|v| !usable(v)) {
        req.headers_mut().remove("x-request-id");
    }
    req
}

/// The service around each request that the rest of the app relies on: it notes when the request
/// arrived ([`Arrival`], where its deadline counts from), counts it in flight (for the shutdown's
/// report), answers a bare 503 once `timeout` has passed since the arrival (dropping the work
/// below, which stops a solve or a pool job), gives any bare error response from below its problem
/// body ([`problem_for_bare_error`]), and counts and times the request in `/metrics` by route,
/// method, status and problem type.
///
/// The timeout polls the request first and arms its timer only when the request is not answered
/// at once: a plan answered in its first poll never touches tokio's timer wheel. tower-http's
/// `TimeoutLayer` arms it before the first poll, so that every request inserted an entry into the
/// wheel, removed it again, and woke the thread parked on the I/O driver to reset its wake-up.
#[derive(Clone)]
struct Observe<S> {
    inner: S,
    lifecycle: Arc<Lifecycle>,
    metrics: Arc<Metrics>,
    timeout: Duration,
}

impl<S, B> Service<Request> for Observe<S>
where
    S: Service<Request, Response = axum::http::Response<B>, Error = Infallible> + Clone + Send + 'static,
    S::Future: Send,
    B: axum::body::HttpBody<Data = Bytes> + Send + 'static,
    B::Error: Into<axum::BoxError>,
{
    type Response = Response;
    type Error = Infallible;
    type Future = Pin<Box<dyn Future<Output = Result<Response, Infallible>> + Send>>;

    fn poll_ready(&mut self, cx: &mut Context<'_>) -> Poll<Result<(), Infallible>> {
        self.inner.poll_ready(cx)
    }

    fn call(&mut self, mut req: Request) -> Self::Future {
        // The service that was made ready takes the request; a clone stays for the next one.
        let ready = self.inner.clone();
        let mut inner = std::mem::replace(&mut self.inner, ready);
        let (lifecycle, metrics, timeout) =
            (Arc::clone(&self.lifecycle), Arc::clone(&self.metrics), self.timeout);
        Box::pin(async move {
            let _in_flight = lifecycle.request();
            let (route, method) = (metrics::Route::of(req.uri().path()), req.method().clone());
            let started = Instant::now();
            let arrival = Arrival(started);
            req.extensions_mut().insert(arrival);
            let call = inner.call(req);
            let response = match arrival.expiry(timeout) {
                Some(at) => match tokio::time::timeout_at(at.into(), call).await {
                    Ok(Ok(response)) => response.map(Body::new),
                    Err(_) => StatusCode::SERVICE_UNAVAILABLE.into_response(),
                },
                None => {
                    let Ok(response) = call.await;
                    response.map(Body::new)
                }
            };
            let response = problem_for_bare_error(response, &method);
            metrics.observe_request(route, metrics::method_label(&method), &response, started.elapsed());
            Ok(response)
        })
    }
}

/// An error response produced below without a problem body (axum's 405, the timeout's 503, a
/// rejection from a layer) gets the problem for its status; its headers (such as `Allow`) stay.
fn problem_for_bare_error(response: Response, method: &Method) -> Response {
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
    /// `{prefix:016x}-{n:08x}`, written without the formatting machinery (a sixth of a
    /// `/healthz` request's instructions went to `format!` here).
    fn make_request_id<B>(&mut self, _: &axum::http::Request<B>) -> Option<RequestId> {
        let n = self.next.fetch_add(1, Ordering::Relaxed);
        let mut id = [0u8; 33];
        hex(&mut id[..16], self.prefix);
        id[16] = b'-';
        // At least 8 digits, as `{n:08x}`, and as many more as `n` has.
        let digits = (16 - n.leading_zeros() as usize / 4).max(8);
        hex(&mut id[17..17 + digits], n);
        HeaderValue::from_bytes(&id[..17 + digits]).ok().map(RequestId::new)
    }
}

/// The last `out.len()` hexadecimal digits of `n`, lower case, into `out`.
fn hex(out: &mut [u8], mut n: u64) {
    for digit in out.iter_mut().rev() {
        *digit = b"0123456789abcdef"[(n & 0xf) as usize];
        n >>= 4;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The generated ids are those of `format!("{prefix:016x}-{n:08x}")`, however many digits the
    /// counter has.
    #[test]
    fn request_ids_are_the_prefix_and_the_counter_in_hexadecimal() {
        let request = axum::http::Request::new(());
        for (prefix, n) in
            [(0, 0), (0x0123_4567_89ab_cdef, 1), (u64::MAX, 0xffff_ffff), (7, 1 << 32), (1, u64::MAX)]
        {
            let mut ids = RequestIds { prefix, next: Arc::new(AtomicU64::new(n)) };
            let id = ids.make_request_id(&request).expect("an id");
            assert_eq!(
                id.header_value().to_str().unwrap(),
                format!("{prefix:016x}-{n:08x}"),
                "counter {n:#x}"
            );
        }
    }
}
