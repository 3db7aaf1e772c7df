//! The OpenAPI document's fixed parts. The paths and schemas come from the routes themselves
//! ([`crate::api::openapi`]), so the document cannot drift from what the server serves.

use utoipa::OpenApi;

use crate::api::dto::{FormatParam, ProblemDetails, Vec3};

#[derive(OpenApi)]
#[openapi(
    info(
        title = "csc3d",
        description = "Shortest flyable 3D CSC paths (arc, straight, arc) for a fixed-wing UAV whose minimum \
turn radius depends on the inclination of the turn's plane: r(psi) = va^2 / (g (-sin psi + sqrt(eta^2 + sin^2 psi - 1))). \
A plan returns the four CSC candidates (short/long initial arc x short/long final arc) with verified \
geometry, and the optimal one; a route chains optimal plans through waypoints, choosing the directions left free; \
a table gives the optimal length between every ordered pair of poses. SI units throughout (metres, seconds, radians); z is up. Errors are RFC 9457 \
problem details (application/problem+json). To see a plan or a route in 3D, open the [path viewer](/viewer) served by \
the same binary.",
        license(name = "MIT OR Apache-2.0")
    ),
    tags(
        (name = "planning", description = "Path planning"),
        (name = "missions", description = "Routes through waypoints, and tables of pair costs"),
        (name = "operations", description = "Health and documentation")
    ),
    components(schemas(ProblemDetails, Vec3, FormatParam))
)]
struct ApiDoc;

/// The document before the routes add their paths.
pub fn base() -> utoipa::openapi::OpenApi {
    ApiDoc::openapi()
}

/// The statuses any operation can answer whatever it does, added to each operation that does not
/// document them itself: a request the HTTP parser rejects (400, 431), another method on the path
/// (405), a request past the timeout (503, type `/problems/timeout`) and a bug (500). All are
/// problem+json.
const COMMON_RESPONSES: [(&str, &str); 5] = [
    (
        "400",
        "The request line or a header is not HTTP (type /problems/malformed-request); the connection is closed",
    ),
    (
        "431",
        "The request head is over --max-header-bytes or has more than 100 headers (type /problems/header-too-large); the connection is closed",
    ),
    (
        "405",
        "The path does not take this method (type /problems/method-not-allowed); the Allow header lists those it takes",
    ),
    ("500", "A bug: the cause is logged, the body reveals nothing (type /problems/internal)"),
    ("503", "The request did not complete within the configured timeout (type /problems/timeout)"),
];

/// What every operation that takes a JSON body can answer about the body itself, before its
/// content is looked at (the extractor's checks, `src/api/extract.rs`).
const BODY_RESPONSES: [(&str, &str); 2] = [
    (
        "413",
        "The body, or the Content-Length it declares, is over the configured limit (default 1 MiB); a declared length over it is refused before the body is read, so a client that sent Expect: 100-continue uploads nothing",
    ),
    ("415", "The content type is not JSON, or names a charset other than UTF-8"),
];

/// Adds the common responses (400, 405, 431, 500, 503) to every operation of `doc`, and 413 and
/// 415 to every operation with a request body.
pub fn add_common_responses(doc: &mut utoipa::openapi::OpenApi) {
    use utoipa::openapi::{ContentBuilder, Ref, ResponseBuilder};
    for item in doc.paths.paths.values_mut() {
        for operation in [&mut item.get, &mut item.post].into_iter().flatten() {
            let body = if operation.request_body.is_some() { &BODY_RESPONSES[..] } else { &[] };
            for &(status, description) in COMMON_RESPONSES.iter().chain(body) {
                operation.responses.responses.entry(status.to_owned()).or_insert_with(|| {
                    let content =
                        ContentBuilder::new().schema(Some(Ref::from_schema_name("ProblemDetails"))).build();
                    ResponseBuilder::new()
                        .description(description)
                        .content("application/problem+json", content)
                        .into()
                });
            }
        }
    }
}
