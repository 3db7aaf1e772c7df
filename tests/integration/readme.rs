//! Every `curl` example in README.md, sent to the service in process with the README's own body,
//! prints what the README shows after it (its `"...": "..."` elisions aside).

use serde_json::Value;

use crate::common::{app, send};

/// One example: the path, the request body and the JSON the README shows.
struct Example {
    path: String,
    body: String,
    shown: Value,
}

fn examples() -> Vec<Example> {
    let readme = include_str!("../../README.md");
    readme
        .split("curl -s localhost:8080")
        .skip(1)
        .map(|after| {
            let path = after.split_whitespace().next().expect("a path after the host").to_owned();
            let body = after.split("-d '").nth(1).and_then(|b| b.split("'\n```").next()).expect("a -d body");
            let block =
                after.split("```json").nth(1).and_then(|b| b.split("```").next()).expect("a json block");
            let shown = serde_json::from_str(block)
                .unwrap_or_else(|e| panic!("README's output for {path} is not JSON ({e}):\n{block}"));
            Example { path, body: body.to_owned(), shown }
        })
        .collect()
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
            assert_eq!(s.len(), a.len(), "README shows {} items at {at}", s.len());
            for (i, (v, w)) in s.iter().zip(a).enumerate() {
                assert_subset(v, w, &format!("{at}/{i}"));
            }
        }
        _ => assert_eq!(shown, actual, "README.md is out of date at {at}"),
    }
}

#[tokio::test]
async fn every_readme_example_prints_what_the_readme_shows() {
    let examples = examples();
    let paths: Vec<&str> = examples.iter().map(|e| e.path.as_str()).collect();
    for expected in ["/v1/plan", "/v1/route", "/v1/table"] {
        assert!(paths.contains(&expected), "README has a curl example for {expected}: {paths:?}");
    }
    for example in &examples {
        let reply = send(app(), "POST", &example.path, Some("application/json"), example.body.clone()).await;
        assert_eq!(reply.status, 200, "{}: {}", example.path, reply.text);
        assert_subset(&example.shown, &reply.json(), &example.path);
    }
}
