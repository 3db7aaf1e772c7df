//! `JsonBody<T>`: the JSON extractor whose every rejection is a precise problem.
//!
//! axum's own `Json` rejects with plain-text bodies and no field location. This one checks the
//! content type (415), buffers the body under the configured limit (413), parses (400 for broken
//! JSON) and deserialises with a JSON Pointer to the first offending field (422).

use axum::body::Bytes;
use axum::extract::{FromRequest, Request};
use axum::http::{StatusCode, header};
use serde::de::DeserializeOwned;

use super::dto::FieldError;
use super::error::ApiError;

/// A request body deserialised from JSON.
#[derive(Debug, Clone)]
pub struct JsonBody<T>(pub T);

impl<T, S> FromRequest<S> for JsonBody<T>
where
    T: DeserializeOwned,
    S: Send + Sync,
{
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &S) -> Result<Self, ApiError> {
        let content_type = req.headers().get(header::CONTENT_TYPE).map(|v| v.to_str().unwrap_or("?"));
        if !content_type.is_some_and(is_json) {
            return Err(ApiError::UnsupportedMediaType(content_type.map(str::to_owned)));
        }
        if let Some(charset) = content_type.and_then(charset).filter(|c| !c.eq_ignore_ascii_case("utf-8")) {
            return Err(ApiError::Charset(charset.to_owned()));
        }
        let configured = req.extensions().get::<BodyLimit>().map(|l| l.0);
        let limit = configured.unwrap_or(0);
        // Refused on the declared length, before the body is read: hyper sends `100 Continue` only
        // when the body is first read, so a client that asked for it uploads nothing.
        let declared =
            req.headers().get(header::CONTENT_LENGTH).and_then(|v| v.to_str().ok()?.parse::<u64>().ok());
        if let (Some(declared), Some(limit)) = (declared, configured)
            && declared > limit as u64
        {
            return Err(ApiError::DeclaredTooLarge { declared, limit });
        }
        let bytes = Bytes::from_request(req, state).await.map_err(|rejection| {
            if rejection.status() == StatusCode::PAYLOAD_TOO_LARGE {
                ApiError::PayloadTooLarge(limit)
            } else {
                ApiError::MalformedJson(format!("the body could not be read: {rejection}"))
            }
        })?;
        parse(&bytes).map(JsonBody)
    }
}

/// The configured body limit in bytes, made known to the extractor for its 413 message.
#[derive(Debug, Clone, Copy)]
pub struct BodyLimit(pub usize);

/// The `charset` parameter of a content type, without quotes, if it has one.
fn charset(content_type: &str) -> Option<&str> {
    content_type.split(';').skip(1).find_map(|param| {
        let (name, value) = param.split_once('=')?;
        name.trim().eq_ignore_ascii_case("charset").then(|| value.trim().trim_matches('"'))
    })
}

/// `application/json` or any `application/<x>+json`, with any parameters.
fn is_json(content_type: &str) -> bool {
    let essence = content_type.split(';').next().unwrap_or("").trim();
    let (kind, suffix) = ("application/", "+json");
    essence.eq_ignore_ascii_case("application/json")
        || (essence.len() >= kind.len() + suffix.len()
            && essence.is_char_boundary(kind.len())
            && essence.is_char_boundary(essence.len() - suffix.len())
            && essence[..kind.len()].eq_ignore_ascii_case(kind)
            && essence[essence.len() - suffix.len()..].eq_ignore_ascii_case(suffix))
}

/// Parses `bytes` as a `T`, locating the first problem.
///
/// Whether a failure is the client's JSON (400) or its content (422) is decided by the whole body:
/// `{} {}` fails as a `T` on its first value but is not JSON at all, while `[1, 2, 3, 4]` for a
/// three-vector is valid JSON that serde_json reports as "trailing characters".
///
/// A valid body is parsed once, without path tracking (it doubles the cost of parsing); only a
/// failing one is parsed again to locate the problem.
pub fn parse<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, ApiError> {
    serde_json::from_slice(bytes).or_else(|_| parse_located(bytes))
}

/// [`parse`] with the location of the first problem; `Ok` only if the fast path was wrong to fail.
fn parse_located<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, ApiError> {
    let mut de = serde_json::Deserializer::from_slice(bytes);
    let value: T = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let pointer = pointer(e.path());
        classify(bytes, e.into_inner(), pointer)
    })?;
    de.end().map_err(|e| ApiError::MalformedJson(format!("invalid JSON: {e}")))?;
    Ok(value)
}

fn classify(bytes: &[u8], e: serde_json::Error, pointer: String) -> ApiError {
    let message = e.to_string();
    let invalid = |detail: String| ApiError::Invalid(vec![FieldError { pointer: pointer.clone(), detail }]);
    // A number too large for a double (such as 1e999) is well-formed JSON but not finite.
    if message.starts_with("number out of range") {
        return invalid("numbers must be finite (within the range of a 64-bit float)".into());
    }
    if let Err(syntax) = serde_json::from_slice::<serde::de::IgnoredAny>(bytes) {
        return ApiError::MalformedJson(format!("invalid JSON: {syntax}"));
    }
    if message.starts_with("trailing characters") {
        return invalid("too many elements: expected an array of length 3".into());
    }
    // serde names a missing field in the message, at its parent's path: point at the field.
    let pointer = match message.strip_prefix("missing field `").and_then(|m| m.split('`').next()) {
        Some(field) => format!("{pointer}/{}", escape(field)),
        None => pointer.clone(),
    };
    ApiError::Invalid(vec![FieldError { pointer, detail: strip_position(&message) }])
}

/// serde_json appends " at line L column C"; the pointer says where, better.
fn strip_position(message: &str) -> String {
    match message.rfind(" at line ") {
        Some(i) => message[..i].to_owned(),
        None => message.to_owned(),
    }
}

/// An RFC 6901 JSON Pointer for a serde path.
fn pointer(path: &serde_path_to_error::Path) -> String {
    use serde_path_to_error::Segment;
    let mut out = String::new();
    for segment in path.iter() {
        match segment {
            Segment::Seq { index } => out.push_str(&format!("/{index}")),
            Segment::Map { key } => out.push_str(&format!("/{}", escape(key))),
            Segment::Enum { variant } => out.push_str(&format!("/{}", escape(variant))),
            Segment::Unknown => {}
        }
    }
    out
}

fn escape(token: &str) -> String {
    token.replace('~', "~0").replace('/', "~1")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::api::dto::PlanRequest;

    fn pointer_of(body: &str) -> (u16, Vec<FieldError>) {
        match parse::<PlanRequest>(body.as_bytes()) {
            Ok(_) => (200, vec![]),
            Err(e) => {
                let status = e.status().as_u16();
                (status, e.problem().errors)
            }
        }
    }

    const GOOD: &str = r#"{"start":{"position":[0,0,0],"direction":[0,1,0]},
        "goal":{"position":[300,400,500],"direction":[1,0,0]},"vehicle":{"airspeed":15,"max_load_factor":1.2}}"#;

    #[test]
    fn content_types_that_count_as_json() {
        assert!(is_json("application/json"));
        assert!(is_json("Application/JSON; charset=utf-8"));
        assert!(is_json("application/merge-patch+json"));
        assert!(!is_json("text/plain"));
        assert!(!is_json("application/jsonx"));
        assert!(is_json(" APPLICATION/VND.API+JSON ; q=1"));
        assert!(!is_json("application/json-seq"));
        assert!(!is_json("text/+json"));
        assert!(!is_json("+json"));
        assert!(!is_json(""));
    }

    #[test]
    fn a_good_body_parses() {
        assert_eq!(pointer_of(GOOD).0, 200);
    }

    #[test]
    fn a_missing_field_points_at_the_field() {
        let (status, errors) = pointer_of(r#"{"start":{"position":[0,0,0]},"goal":{},"vehicle":{}}"#);
        assert_eq!(status, 422);
        assert_eq!(errors[0].pointer, "/start/direction", "{errors:?}");
    }

    #[test]
    fn a_short_vector_points_at_the_vector() {
        let body = GOOD.replace("[0,1,0]", "[0,1]");
        let (status, errors) = pointer_of(&body);
        assert_eq!(status, 422);
        assert_eq!(errors[0].pointer, "/start/direction", "{errors:?}");
    }

    #[test]
    fn an_unknown_field_is_rejected_with_its_pointer() {
        let body = GOOD.replace(r#""airspeed":15"#, r#""airsped":15"#);
        let (status, errors) = pointer_of(&body);
        assert_eq!(status, 422);
        assert!(errors[0].pointer.starts_with("/vehicle"), "{errors:?}");
        assert!(errors[0].detail.contains("airsped"), "{errors:?}");
    }

    #[test]
    fn a_huge_number_is_a_422_not_a_400() {
        let body = GOOD.replace("[300,400,500]", "[300,1e999,500]");
        let (status, errors) = pointer_of(&body);
        assert_eq!(status, 422, "{errors:?}");
    }

    #[test]
    fn broken_json_is_a_400() {
        assert_eq!(pointer_of("{\"start\":").0, 400);
        assert_eq!(pointer_of(&format!("{GOOD} trailing")).0, 400);
    }

    #[test]
    fn pointers_escape_tilde_and_slash() {
        assert_eq!(escape("a/b~c"), "a~1b~0c");
    }
}
