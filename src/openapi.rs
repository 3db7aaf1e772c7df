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
