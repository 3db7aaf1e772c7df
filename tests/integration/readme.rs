//! Every `curl` example in README.md and docs/api.md, sent to the service in process with its own
//! body, prints what the page shows after it. Elisions: a `"...": "..."` member and a trailing `"..."`
//! array element in JSON; a `...` line, or a line ending in `...` (a prefix), in text.

use serde_json::Value;

use crate::common::{app, send};

/// What the README shows after an example.
enum Shown {
    Json(Value),
    Text(String),
}

/// One example: the path (with its query), the request body and what the README shows.
struct Example {
    path: String,
    body: String,
    shown: Shown,
}

fn examples() -> Vec<Example> {
    examples_in(include_str!("../../README.md"))
}

fn examples_in(page: &str) -> Vec<Example> {
    page.split("curl -s ")
        .skip(1)
        .filter_map(|after| after.trim_start_matches('\'').strip_prefix("localhost:8080"))
        .map(|after| {
            let path: String = after.chars().take_while(|c| !c.is_whitespace() && *c != '\'').collect();
            let body = after.split("-d '").nth(1).and_then(|b| b.split("'\n```").next()).expect("a -d body");
            // The first output block after the example.
            let rest = after.split("'\n```\n").nth(1).expect("the example's closing fence");
            let (lang, block) =
                rest.split_once("```").and_then(|(_, b)| b.split_once('\n')).expect("an output block");
            let block = block.split("\n```").next().expect("a closed block");
            let shown = if lang == "json" {
                Shown::Json(
                    serde_json::from_str(block)
                        .unwrap_or_else(|e| panic!("README's output for {path} is not JSON ({e}):\n{block}")),
                )
            } else {
                Shown::Text(block.to_owned())
            };
            Example { path, body: body.to_owned(), shown }
        })
        .collect()
}

/// Every line the README shows is a line of the output, in order (`...` lines skipped, a line
/// ending in `...` matched as a prefix).
fn assert_lines(shown: &str, actual: &str, at: &str) {
    let mut lines = actual.lines();
    for want in shown.lines().filter(|l| l.trim() != "...") {
        let matches = |line: &str| match want.strip_suffix("...") {
            Some(prefix) => line.starts_with(prefix),
            None => line == want,
        };
        assert!(
            lines.any(matches),
            "README.md is out of date at {at}: no line `{want}` (in order) in\n{actual}"
        );
    }
}

/// Every field the README shows (except its `"...": "..."` elisions) equals the live response.
fn assert_subset(shown: &Value, actual: &Value, at: &str) {
    match (shown, actual) {
        (Value::Object(s), Value::Object(a)) => {
            for (k, v) in s.iter().filter(|(k, _)| k.as_str() != "...") {
                let inner = a
                    .get(k)
                    .unwrap_or_else(|| panic!("README shows {at}/{k}, the service has no such field"));
                assert_subset(v, inner, &format!("{at}/{k}"));
            }
        }
        (Value::Array(s), Value::Array(a)) => {
            let trimmed = s.last().is_some_and(|v| v == "...");
            let shown = if trimmed { &s[..s.len() - 1] } else { &s[..] };
            if trimmed {
                assert!(
                    shown.len() <= a.len(),
                    "README shows {} items at {at}, there are {}",
                    shown.len(),
                    a.len()
                );
            } else {
                assert_eq!(s.len(), a.len(), "README shows {} items at {at}", s.len());
            }
            for (i, (v, w)) in shown.iter().zip(a).enumerate() {
                assert_subset(v, w, &format!("{at}/{i}"));
            }
        }
        _ => assert_eq!(shown, actual, "README.md is out of date at {at}"),
    }
}

/// Sends each example of `page` and checks that it prints what the page shows.
async fn check(page: &str, examples: &[Example]) {
    for example in examples {
        let reply = send(app(), "POST", &example.path, Some("application/json"), example.body.clone()).await;
        assert_eq!(reply.status, 200, "{page} {}: {}", example.path, reply.text);
        let at = format!("{page} {}", example.path);
        match &example.shown {
            Shown::Json(shown) => assert_subset(shown, &reply.json(), &at),
            Shown::Text(shown) => assert_lines(shown, &reply.text, &at),
        }
    }
}

#[tokio::test]
async fn every_readme_example_prints_what_the_readme_shows() {
    let examples = examples();
    let paths: Vec<&str> = examples.iter().map(|e| e.path.as_str()).collect();
    for expected in ["/v1/plan", "/v1/route", "/v1/table"] {
        assert!(paths.contains(&expected), "README has a curl example for {expected}: {paths:?}");
    }
    for format in ["geojson", "kml", "qgc", "wpl", "csv"] {
        let expected = format!("/v1/plan?format={format}");
        assert!(paths.contains(&expected.as_str()), "README has an example of {format}: {paths:?}");
    }
    check("README.md", &examples).await;
}

#[tokio::test]
async fn every_api_doc_example_prints_what_the_page_shows() {
    let examples = examples_in(include_str!("../../docs/api.md"));
    assert!(!examples.is_empty(), "docs/api.md has a curl example");
    check("docs/api.md", &examples).await;
}
