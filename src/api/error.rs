//! `ApiError`: every way a request can fail, and its RFC 9457 `application/problem+json` body.
//!
//! 4xx bodies say exactly what is wrong; 5xx bodies say nothing internal (the cause is logged).

use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};

use super::dto::{FieldError, ProblemDetails};

pub use crate::problem::PROBLEM_JSON;

/// `Retry-After` of a 503 for an overloaded compute pool, seconds.
pub const RETRY_AFTER_SECONDS: u32 = 1;

/// Largest problem body, bytes: whatever a request echoes, an error never amplifies it.
pub const MAX_PROBLEM_BYTES: usize = 16 * 1024;

/// Longest text a problem carries in one field (a detail, a pointer), characters; client text
/// echoed in it (an unknown key, a content type, a path) is cut to this.
pub const MAX_PROBLEM_TEXT: usize = 256;

/// A failed request.
#[derive(Debug, Clone, PartialEq)]
pub enum ApiError {
    /// The body is not valid JSON (400).
    MalformedJson(String),
    /// The body is larger than the configured limit in bytes (413).
    PayloadTooLarge(usize),
    /// The content type is not JSON (415).
    UnsupportedMediaType(Option<String>),
    /// Well-formed JSON that is not a valid request (422).
    Invalid(Vec<FieldError>),
    /// Start and goal fail the existence check `|Xf - X0| > 4 r_v` (422).
    InfeasibleDistance {
        /// `|Xf - X0|`, metres.
        distance: f64,
        /// `4 r_v`, metres.
        min_distance: f64,
    },
    /// The request would produce more samples than the limit (422).
    TooManySamples(FieldError),
    /// `?format=` names no format (400).
    UnknownFormat(String),
    /// No such path (404).
    NotFound(String),
    /// The path exists but not for this method (405).
    MethodNotAllowed(String),
    /// The request did not complete in time (503).
    Timeout,
    /// The compute pool is at capacity; try again shortly (503 with `Retry-After`).
    Overloaded,
    /// The service is shutting down: readiness is off (503 with `Retry-After`).
    ShuttingDown,
    /// The declared body length is over the limit in bytes: refused before the body is sent,
    /// so an `Expect: 100-continue` client uploads nothing (413).
    DeclaredTooLarge {
        /// The `Content-Length` the client declared.
        declared: u64,
        /// The configured limit.
        limit: usize,
    },
    /// The body's charset is not UTF-8 (415): JSON is UTF-8 (RFC 8259).
    Charset(String),
    /// No assignment of directions gives route leg `leg` a CSC path (422).
    NoRoute {
        /// The leg: waypoint `leg` to waypoint `leg + 1`.
        leg: usize,
        /// Whether both of the leg's directions were given (then no choice could have helped).
        given: bool,
    },
    /// No order of a trip's targets gives every leg a path; these targets are the trouble (422).
    NoTrip(Vec<usize>),
    /// Anything else with this status, such as a framework rejection (the generic problem for it).
    Status(StatusCode),
    /// A bug (500); the cause has been logged, the body reveals nothing.
    Internal,
}

impl ApiError {
    /// Whether this answers a request before its body was read whole (the content type, the
    /// declared length, or the length so far refused): such a response closes the connection, and
    /// the server lingers so that a client still sending reads it (`crate::server::Linger`).
    pub fn answers_early(&self) -> bool {
        matches!(
            self,
            Self::DeclaredTooLarge { .. }
                | Self::PayloadTooLarge(_)
                | Self::UnsupportedMediaType(_)
                | Self::Charset(_)
        )
    }

    /// A single-field validation error.
    pub fn field(pointer: impl Into<String>, detail: impl Into<String>) -> Self {
        Self::Invalid(vec![FieldError { pointer: pointer.into(), detail: detail.into() }])
    }

    /// HTTP status.
    pub fn status(&self) -> StatusCode {
        match self {
            Self::MalformedJson(_) | Self::UnknownFormat(_) => StatusCode::BAD_REQUEST,
            Self::PayloadTooLarge(_) | Self::DeclaredTooLarge { .. } => StatusCode::PAYLOAD_TOO_LARGE,
            Self::UnsupportedMediaType(_) | Self::Charset(_) => StatusCode::UNSUPPORTED_MEDIA_TYPE,
            Self::Invalid(_)
            | Self::InfeasibleDistance { .. }
            | Self::TooManySamples(_)
            | Self::NoRoute { .. }
            | Self::NoTrip(_) => StatusCode::UNPROCESSABLE_ENTITY,
            Self::NotFound(_) => StatusCode::NOT_FOUND,
            Self::MethodNotAllowed(_) => StatusCode::METHOD_NOT_ALLOWED,
            Self::Timeout | Self::Overloaded | Self::ShuttingDown => StatusCode::SERVICE_UNAVAILABLE,
            Self::Status(s) => *s,
            Self::Internal => StatusCode::INTERNAL_SERVER_ERROR,
        }
    }

    /// The problem details body, every text field cut to [`MAX_PROBLEM_TEXT`] characters.
    pub fn problem(&self) -> ProblemDetails {
        self.kind_and_problem().1
    }

    /// The problem type's last segment (`overloaded`, `timeout`, ...) and the clipped problem.
    fn kind_and_problem(&self) -> (&'static str, ProblemDetails) {
        let (kind, mut problem) = self.unclipped_problem();
        clip(&mut problem.detail);
        for e in &mut problem.errors {
            clip(&mut e.pointer);
            clip(&mut e.detail);
        }
        (kind, problem)
    }

    fn unclipped_problem(&self) -> (&'static str, ProblemDetails) {
        let (kind, title, detail, errors): (&'static str, &str, String, Vec<FieldError>) = match self {
            Self::MalformedJson(d) => ("malformed-json", "The body is not valid JSON", d.clone(), vec![]),
            Self::PayloadTooLarge(limit) => (
                "payload-too-large",
                "The body is too large",
                format!("the request body exceeds the limit of {limit} bytes"),
                vec![],
            ),
            Self::DeclaredTooLarge { declared, limit } => (
                "payload-too-large",
                "The body is too large",
                format!("the declared content-length of {declared} bytes exceeds the limit of {limit} bytes"),
                vec![],
            ),
            Self::Charset(charset) => (
                "unsupported-media-type",
                "The body must be UTF-8 JSON",
                format!(
                    "charset `{charset}` is not supported: JSON is UTF-8; send `application/json` or `charset=utf-8`"
                ),
                vec![],
            ),
            Self::UnsupportedMediaType(got) => (
                "unsupported-media-type",
                "The body must be JSON",
                match got {
                    Some(t) => format!("content-type `{t}` is not supported; send `application/json`"),
                    None => "no content-type given; send `content-type: application/json`".to_owned(),
                },
                vec![],
            ),
            Self::Invalid(errors) => (
                "invalid-request",
                "The request is invalid",
                match errors.as_slice() {
                    [one] => format!("{}: {}", pointer_label(&one.pointer), one.detail),
                    many => format!("{} fields are invalid; see errors", many.len()),
                },
                errors.clone(),
            ),
            Self::InfeasibleDistance { distance, min_distance } => {
                let detail =
                    crate::model::ModelError::TooClose { distance: *distance, min_distance: *min_distance }
                        .to_string();
                (
                    "infeasible-distance",
                    "Start and goal are too close",
                    detail.clone(),
                    vec![FieldError { pointer: "/goal/position".into(), detail }],
                )
            }
            Self::TooManySamples(e) => {
                ("too-many-samples", "Too many samples requested", e.detail.clone(), vec![e.clone()])
            }
            Self::UnknownFormat(name) => (
                "unknown-format",
                "Unknown format",
                format!("format `{name}` is not one of json, geojson, kml, qgc, wpl, csv"),
                vec![],
            ),
            Self::NotFound(path) => {
                ("not-found", "No such resource", format!("no resource at `{path}`"), vec![])
            }
            Self::MethodNotAllowed(method) => (
                "method-not-allowed",
                "Method not allowed",
                format!("`{method}` is not allowed here; see the Allow header"),
                vec![],
            ),
            Self::Timeout => (
                "timeout",
                "The request took too long",
                "the request did not complete within the configured timeout".to_owned(),
                vec![],
            ),
            Self::Overloaded => (
                "overloaded",
                "The service is busy",
                format!("every compute slot is taken; retry in {RETRY_AFTER_SECONDS} s"),
                vec![],
            ),
            Self::ShuttingDown => (
                "shutting-down",
                "The service is shutting down",
                "this replica is draining; send new requests to another one".to_owned(),
                vec![],
            ),
            Self::NoRoute { leg, given } => {
                let detail = if *given {
                    format!(
                        "no CSC path of any type joins waypoint {leg} to waypoint {} with their given directions",
                        leg + 1
                    )
                } else {
                    format!(
                        "no choice of the free directions gives leg {leg} -> {} a CSC path; give other directions \
                         or move a waypoint",
                        leg + 1
                    )
                };
                let errors = [*leg, leg + 1]
                    .map(|i| FieldError { pointer: format!("/waypoints/{i}"), detail: detail.clone() })
                    .to_vec();
                ("no-path", "A leg has no path", detail, errors)
            }
            Self::NoTrip(targets) => {
                let detail = format!(
                    "no order of the targets gives every leg a CSC path: targets {targets:?} are within 4 r_v of \
                     others or have no path to them; move them apart or give other directions"
                );
                let errors = targets
                    .iter()
                    .map(|i| FieldError { pointer: format!("/targets/{i}"), detail: detail.clone() })
                    .collect();
                ("no-path", "A leg has no path", detail, errors)
            }
            Self::Status(status) => {
                let title = status.canonical_reason().unwrap_or("Error");
                ("http-error", title, format!("HTTP {}", status.as_u16()), vec![])
            }
            Self::Internal => (
                "internal",
                "Internal error",
                "the service failed to handle this request; it has been logged".to_owned(),
                vec![],
            ),
        };
        let problem = ProblemDetails {
            problem_type: format!("/problems/{kind}"),
            title: title.to_owned(),
            status: self.status().as_u16(),
            detail,
            errors,
        };
        (kind, problem)
    }
}

/// Cuts `text` to [`MAX_PROBLEM_TEXT`] characters, marking the cut.
fn clip(text: &mut String) {
    if let Some((at, _)) = text.char_indices().nth(MAX_PROBLEM_TEXT) {
        text.truncate(at);
        text.push_str("...");
    }
}

/// The problem's JSON within [`MAX_PROBLEM_BYTES`]: per-field errors past what fits are dropped,
/// and the detail says how many.
fn bounded_json(mut problem: ProblemDetails) -> Vec<u8> {
    let mut body = serde_json::to_vec(&problem).expect("a problem serialises");
    let listed = problem.errors.len();
    while body.len() > MAX_PROBLEM_BYTES && !problem.errors.is_empty() {
        let keep = problem.errors.len() / 2;
        problem.errors.truncate(keep);
        let mut detail = problem.detail.clone();
        detail.push_str(&format!(" ({} more errors not listed)", listed - keep));
        body =
            serde_json::to_vec(&ProblemDetails { detail, ..problem.clone() }).expect("a problem serialises");
    }
    body
}

fn pointer_label(pointer: &str) -> &str {
    if pointer.is_empty() { "body" } else { pointer }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let (kind, problem) = self.kind_and_problem();
        let body = bounded_json(problem);
        let mut response =
            (self.status(), [(header::CONTENT_TYPE, HeaderValue::from_static(PROBLEM_JSON))], body)
                .into_response();
        response.extensions_mut().insert(super::metrics::ProblemKind(kind));
        if self.answers_early() {
            response.headers_mut().insert(header::CONNECTION, HeaderValue::from_static("close"));
        }
        if matches!(self, ApiError::Overloaded | ApiError::ShuttingDown) {
            response.headers_mut().insert(header::RETRY_AFTER, HeaderValue::from(RETRY_AFTER_SECONDS));
        }
        response
    }
}
