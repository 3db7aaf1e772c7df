//! `GET /viewer`: the 3D path viewer, one page and its scripts embedded in the binary.
//!
//! Nothing is fetched from elsewhere, so the page works on an air-gapped ground station. The page
//! (`src/viewer/index.html`, `viewer.js`) is plain HTML and one ES module; three.js is vendored
//! from npm at the version in `src/viewer/vendor/VERSION` by `scripts/vendor_three.sh`.

use axum::Router;
use axum::http::{HeaderValue, header};
use axum::response::{IntoResponse, Response};
use axum::routing::get;

/// One embedded file: its path under the service, content type and bytes.
struct Asset {
    path: &'static str,
    content_type: &'static str,
    bytes: &'static [u8],
}

const HTML: &str = "text/html; charset=utf-8";
const JS: &str = "text/javascript; charset=utf-8";

/// Every file the viewer serves.
const ASSETS: [Asset; 6] = [
    Asset { path: "/viewer", content_type: HTML, bytes: include_bytes!("../viewer/index.html") },
    Asset { path: "/viewer/viewer.js", content_type: JS, bytes: include_bytes!("../viewer/viewer.js") },
    Asset {
        path: "/viewer/three.module.min.js",
        content_type: JS,
        bytes: include_bytes!("../viewer/vendor/three.module.min.js"),
    },
    Asset {
        path: "/viewer/three.core.min.js",
        content_type: JS,
        bytes: include_bytes!("../viewer/vendor/three.core.min.js"),
    },
    Asset {
        path: "/viewer/OrbitControls.js",
        content_type: JS,
        bytes: include_bytes!("../viewer/vendor/OrbitControls.js"),
    },
    Asset {
        path: "/viewer/LICENSE-three.txt",
        content_type: "text/plain; charset=utf-8",
        bytes: include_bytes!("../viewer/vendor/LICENSE-three.txt"),
    },
];

/// The paths and bytes of every embedded file, for tests that check what the page can fetch.
pub fn assets() -> impl Iterator<Item = (&'static str, &'static [u8])> {
    ASSETS.iter().map(|a| (a.path, a.bytes))
}

/// The viewer's routes.
pub fn routes<S: Clone + Send + Sync + 'static>() -> Router<S> {
    ASSETS.iter().fold(Router::new(), |router, asset| {
        let (content_type, bytes) = (asset.content_type, asset.bytes);
        router.route(asset.path, get(move || async move { serve(content_type, bytes) }))
    })
}

fn serve(content_type: &'static str, bytes: &'static [u8]) -> Response {
    (
        [
            (header::CONTENT_TYPE, HeaderValue::from_static(content_type)),
            // The files change only with the binary; an hour keeps a reload after an upgrade honest.
            (header::CACHE_CONTROL, HeaderValue::from_static("public, max-age=3600")),
            (header::X_CONTENT_TYPE_OPTIONS, HeaderValue::from_static("nosniff")),
        ],
        bytes,
    )
        .into_response()
}
