//! What operators and hostile clients see in-process: `/metrics` counting what was asked, a
//! problem body bounded whatever the request, client text that cannot reach the log unchecked,
//! charsets and declared lengths refused before the body, and every status documented.

use serde_json::{Value, json};

use crate::common::{app, figure4, send};

/// The value of the sample `name{labels}` in an OpenMetrics text, 0 if absent.
fn sample(text: &str, name: &str, labels: &str) -> f64 {
    let key = if labels.is_empty() { name.to_owned() } else { format!("{name}{{{labels}}}") };
    text.lines()
        .find_map(|line| line.strip_prefix(&key).and_then(|rest| rest.strip_prefix(' ')))
        .map_or(0.0, |v| v.parse().unwrap_or_else(|_| panic!("{key}: not a number: {v}")))
}

#[tokio::test]
async fn metrics_count_requests_by_route_and_status_plans_and_problems() {
    let app = app();
    let body = figure4().to_string();
    for _ in 0..2 {
        assert_eq!(
            send(app.clone(), "POST", "/v1/plan", Some("application/json"), body.clone()).await.status,
            200
        );
    }
    let mut close = figure4();
    close["goal"]["position"] = json!([1, 1, 1]);
    assert_eq!(
        send(app.clone(), "POST", "/v1/plan", Some("application/json"), close.to_string()).await.status,
        422
    );
    assert_eq!(send(app.clone(), "GET", "/no/such/path", None, "").await.status, 404);
    assert_eq!(send(app.clone(), "FROBNICATE", "/v1/plan", None, "").await.status, 405);
    let r = send(app.clone(), "GET", "/metrics", None, "").await;
    assert_eq!(r.status, 200);
    assert_eq!(r.content_type(), "application/openmetrics-text; version=1.0.0; charset=utf-8");
    let text = &r.text;
    let expect = [
        ("csc3d_http_requests_total", r#"route="/v1/plan",method="POST",status="200""#, 2.0),
        ("csc3d_http_requests_total", r#"route="/v1/plan",method="POST",status="422""#, 1.0),
        ("csc3d_http_requests_total", r#"route="unmatched",method="GET",status="404""#, 1.0),
        ("csc3d_solver_plan_duration_seconds_count", "", 2.0),
        ("csc3d_solver_candidates_found_total", r#"type="CSC1""#, 2.0),
        ("csc3d_problems_total", r#"problem="infeasible-distance""#, 1.0),
        ("csc3d_problems_total", r#"problem="not-found""#, 1.0),
        ("csc3d_http_requests_in_flight", "", 1.0),
        ("csc3d_http_requests_total", r#"route="/v1/plan",method="other",status="405""#, 1.0),
    ];
    for (name, labels, want) in expect {
        assert_eq!(sample(text, name, labels), want, "{name}{{{labels}}} in:\n{text}");
    }
    // The series of closed label sets are there before anything is counted in them.
    for series in [
        r#"csc3d_solver_candidates_not_found_total{type="CSC4",reason="no-arrival"} 0"#,
        r#"csc3d_http_request_duration_seconds_count{route="/v1/trip"} 0"#,
    ] {
        assert!(text.lines().any(|line| line == series), "{series} in:\n{text}");
    }
    assert!(text.ends_with("# EOF\n"), "OpenMetrics ends with # EOF");
    assert!(!text.contains("/no/such/path"), "raw paths never become labels");
    assert!(!text.contains("FROBNICATE"), "invented methods never become labels");
}

#[test]
fn every_documented_path_is_its_own_metrics_label() {
    let doc = csc3d::api::openapi();
    let paths: Vec<&String> = doc.paths.paths.keys().collect();
    assert!(paths.len() >= 7, "documented paths: {paths:?}");
    for path in paths.into_iter().chain([&"/openapi.json".to_owned()]) {
        assert_eq!(csc3d::api::metrics::route_label(path), path, "the metrics label of {path}");
    }
}

#[tokio::test]
async fn an_unknown_key_of_a_megabyte_is_a_small_422() {
    let mut body = figure4();
    body["k".repeat(1_000_000)] = json!(1);
    let r = send(app(), "POST", "/v1/plan", Some("application/json"), body.to_string()).await;
    let problem = r.problem(422);
    assert!(r.text.len() <= 16 * 1024, "a {} byte problem for a 1 MB key", r.text.len());
    assert!(problem["detail"].as_str().unwrap().ends_with("..."), "the echoed key is cut: {problem}");
}

#[tokio::test]
async fn a_charset_other_than_utf8_is_a_415_and_utf8_in_any_spelling_is_json() {
    for ct in ["application/json; charset=latin1", "application/json; charset=\"ISO-8859-1\""] {
        let p = send(app(), "POST", "/v1/plan", Some(ct), figure4().to_string()).await.problem(415);
        assert!(p["detail"].as_str().unwrap().contains("UTF-8"), "{ct}: {p}");
    }
    for ct in ["application/json; charset=UTF-8", "application/json;charset=\"utf-8\""] {
        assert_eq!(
            send(app(), "POST", "/v1/plan", Some(ct), figure4().to_string()).await.status,
            200,
            "{ct}"
        );
    }
}

#[tokio::test]
async fn a_declared_length_over_the_limit_is_refused_before_the_body() {
    use tower::ServiceExt;
    // The body never comes: a stream that would hang if it were read.
    let body = axum::body::Body::new(never::Body);
    let req = axum::http::Request::post("/v1/plan")
        .header("content-type", "application/json")
        .header("content-length", "2000000")
        .header("expect", "100-continue")
        .body(body)
        .unwrap();
    let response = tokio::time::timeout(std::time::Duration::from_secs(5), app().oneshot(req))
        .await
        .expect("answered without reading the body")
        .unwrap();
    assert_eq!(response.status(), 413);
}

/// A body that never yields a byte: that of a client waiting for `100 Continue`.
mod never {
    use std::pin::Pin;
    use std::task::{Context, Poll};

    pub struct Body;

    impl http_body::Body for Body {
        type Data = axum::body::Bytes;
        type Error = std::io::Error;
        fn poll_frame(
            self: Pin<&mut Self>,
            _: &mut Context<'_>,
        ) -> Poll<Option<Result<http_body::Frame<Self::Data>, Self::Error>>> {
            Poll::Pending
        }
    }
}

#[tokio::test]
async fn a_long_or_unprintable_request_id_is_replaced_and_a_short_one_echoed() {
    use tower::ServiceExt;
    for (id, kept) in
        [("abc-123_X", true), (&*"a".repeat(129), false), ("two words", false), ("x\tstatus=500", false)]
    {
        let req = axum::http::Request::get("/healthz")
            .header("x-request-id", id)
            .body(axum::body::Body::empty())
            .unwrap();
        let response = app().oneshot(req).await.unwrap();
        let echoed = response.headers()["x-request-id"].to_str().unwrap().to_owned();
        assert_eq!(echoed == id, kept, "id {id:?} came back as {echoed:?}");
        assert!(echoed.len() <= 128 && echoed.bytes().all(|b| b.is_ascii_graphic()), "{echoed:?}");
    }
}

#[test]
fn every_operation_documents_the_statuses_any_request_can_get() {
    let doc: Value = serde_json::from_str(&csc3d::api::openapi_json()).unwrap();
    for (path, item) in doc["paths"].as_object().unwrap() {
        for (method, operation) in item.as_object().unwrap() {
            for status in ["400", "405", "431", "500", "503"] {
                let response = &operation["responses"][status];
                assert!(
                    response["content"]["application/problem+json"].is_object(),
                    "{method} {path} does not document {status} as problem+json"
                );
            }
        }
    }
}
