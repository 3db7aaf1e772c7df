//! The viewer's page and scripts as the binary serves them: every file the page refers to is
//! served, nothing refers outside the service, and the embedded files stay small. The page's
//! behaviour in a browser is `scripts/viewer_test.py` (Chromium, run by `.ci/run`).

use crate::common::{app, send};

/// XML namespace names: identifiers that three.js passes to `createElementNS`, never fetched.
const NAMESPACES: [&str; 1] = ["http://www.w3.org/"];

/// Where a URL in JavaScript, HTML or CSS ends.
const URL_END: [char; 5] = ['"', '\'', ' ', ')', '`'];

/// Every `/viewer/...` path named in `text` (script src, import map, imports).
fn referenced(text: &str) -> Vec<String> {
    text.match_indices("/viewer/")
        .map(|(at, _)| {
            let rest = &text[at..];
            let end = rest.find(URL_END).unwrap_or(rest.len());
            rest[..end].to_owned()
        })
        .collect()
}

#[tokio::test]
async fn the_page_has_its_editor_legend_and_error_box() {
    let r = send(app(), "GET", "/viewer", None, "").await;
    assert_eq!(r.status, 200, "{}", r.text);
    assert_eq!(r.content_type(), "text/html; charset=utf-8");
    for id in ["id=\"request\"", "id=\"plan\"", "id=\"legend\"", "id=\"error\"", "id=\"scene\""] {
        assert!(r.text.contains(id), "the page has no element {id}");
    }
}

#[tokio::test]
async fn every_file_the_page_refers_to_is_served_as_javascript() {
    let mut pending: Vec<String> = referenced(&send(app(), "GET", "/viewer", None, "").await.text);
    let mut seen = Vec::new();
    while let Some(path) = pending.pop() {
        if seen.contains(&path) {
            continue;
        }
        let r = send(app(), "GET", &path, None, "").await;
        assert_eq!(r.status, 200, "{path} is referred to but not served");
        assert_eq!(r.content_type(), "text/javascript; charset=utf-8", "{path}");
        pending.extend(referenced(&r.text));
        seen.push(path);
    }
    for script in ["/viewer/viewer.js", "/viewer/three.module.min.js", "/viewer/OrbitControls.js"] {
        assert!(seen.iter().any(|p| p == script), "{script} not reached from the page; reached {seen:?}");
    }
    // three.module.min.js imports its core by a relative path.
    let module = send(app(), "GET", "/viewer/three.module.min.js", None, "").await.text;
    assert!(
        module.contains("from\"./three.core.min.js\""),
        "three.module.min.js imports ./three.core.min.js"
    );
    assert_eq!(send(app(), "GET", "/viewer/three.core.min.js", None, "").await.status, 200);
}

#[test]
fn no_embedded_file_refers_outside_the_service() {
    for (path, bytes) in csc3d::api::viewer::assets() {
        let text = String::from_utf8_lossy(bytes);
        for (at, _) in text.match_indices("://") {
            let from = text[..at].rfind(|c: char| !c.is_ascii_alphanumeric()).map_or(0, |i| i + 1);
            let url: String = text[from..].chars().take_while(|c| !URL_END.contains(c)).collect();
            let licence = path.ends_with(".txt");
            assert!(
                licence || NAMESPACES.iter().any(|ns| url.starts_with(ns)),
                "{path} refers to {url}: the page must work with no network"
            );
        }
        // Protocol-relative URLs in markup and styles: src="//host", url(//host).
        for pattern in ["\"//", "'//", "(//"] {
            assert!(
                !path.ends_with("viewer") || !text.contains(pattern),
                "{path} has a protocol-relative URL"
            );
        }
    }
}

#[test]
fn the_embedded_files_are_under_one_and_a_half_megabytes() {
    let total: usize = csc3d::api::viewer::assets().map(|(_, bytes)| bytes.len()).sum();
    assert!(total < 1_500_000, "the viewer embeds {total} bytes");
}
