//! The RFC 9457 problem document (`application/problem+json`) every error of the service is
//! written as, and the problems the connection layer answers on its own before any request exists
//! (a head that is not HTTP, a URI or head over the limit). It sits below [`crate::api`], which
//! builds every other problem, and [`crate::server`], which writes these: neither imports the
//! other.

use axum::http::StatusCode;
use serde::Serialize;
use utoipa::ToSchema;

/// Media type of every error body.
pub const PROBLEM_JSON: &str = "application/problem+json";

/// One offending field of a request.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct FieldError {
    /// JSON Pointer (RFC 6901) into the request; empty for the whole body.
    #[schema(example = "/goal/position")]
    pub pointer: String,
    /// What is wrong and what is allowed.
    pub detail: String,
}

/// An RFC 9457 problem details body (`application/problem+json`).
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct ProblemDetails {
    /// URI reference identifying the problem type, such as `/problems/infeasible-distance`.
    #[serde(rename = "type")]
    #[schema(example = "/problems/infeasible-distance")]
    pub problem_type: String,
    /// Short summary of the problem type.
    #[schema(example = "Start and goal are too close")]
    pub title: String,
    /// HTTP status code.
    #[schema(example = 422)]
    pub status: u16,
    /// What went wrong with this request.
    #[schema(example = "distance 300.000 m must exceed 4*r_v = 458.240 m")]
    pub detail: String,
    /// The offending fields, for request validation problems.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub errors: Vec<FieldError>,
}

/// The problem document for a request head the HTTP parser itself refused with `status` (400: not
/// HTTP, 414: URI too long, 431: head over the limit); `None` for any other status.
pub fn head_rejection(status: StatusCode) -> Option<ProblemDetails> {
    let (kind, title, detail) = match status.as_u16() {
        400 => (
            "malformed-request",
            "The request is not HTTP",
            "the request line or a header could not be parsed",
        ),
        414 => ("uri-too-long", "The request line is too long", "the request's URI is over the limit"),
        431 => (
            "header-too-large",
            "The request head is too large",
            "the request line and headers are over the limit (--max-header-bytes) or too many",
        ),
        _ => return None,
    };
    Some(ProblemDetails {
        problem_type: format!("/problems/{kind}"),
        title: title.to_owned(),
        status: status.as_u16(),
        detail: detail.to_owned(),
        errors: Vec::new(),
    })
}
