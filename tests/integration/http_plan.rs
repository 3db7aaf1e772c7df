//! POST /v1/plan and the other endpoints, in process, against API.md.

use approx::assert_relative_eq;
use nalgebra::Vector3;
use serde_json::json;

use crate::common::{app, check_arc, check_candidate, figure4, paper_law, plan, reference_cases, send, v3};

const PAPER_LENGTHS: [f64; 4] = [742.1491, 1277.2233, 1367.9058, 1840.7200];

#[tokio::test]
async fn healthz_answers_ok() {
    let r = send(app(), "GET", "/healthz", None, "").await;
    assert_eq!(r.status, 200);
    assert_eq!(r.content_type(), "application/json");
    assert_eq!(r.json(), json!({"status": "ok"}));
}

#[tokio::test]
async fn the_paper_example_matches_the_contract_field_by_field() {
    let r = plan(&figure4()).await;
    assert_eq!(r.status, 200, "{}", r.text);
    assert_eq!(r.content_type(), "application/json");
    let body = r.json();
    assert_eq!(body["optimal"], "CSC1");
    assert_relative_eq!(body["distance"].as_f64().unwrap(), 707.1068, epsilon = 1e-4);
    assert_relative_eq!(body["turn_radius"]["horizontal"].as_f64().unwrap(), 34.558, epsilon = 1e-3);
    assert_relative_eq!(body["turn_radius"]["vertical"].as_f64().unwrap(), 114.564, epsilon = 1e-3);
    assert_relative_eq!(
        body["min_distance"].as_f64().unwrap(),
        4.0 * body["turn_radius"]["vertical"].as_f64().unwrap(),
        max_relative = 1e-15
    );
    let candidates = body["candidates"].as_array().unwrap();
    assert_eq!(candidates.len(), 4);
    let kinds = [("short", "short"), ("short", "long"), ("long", "short"), ("long", "long")];
    let v1 = Vector3::new(0.0, 1.0, 0.0);
    let v2 = Vector3::new(0.8270, -0.3678, 0.4252).normalize();
    for (i, c) in candidates.iter().enumerate() {
        let id = format!("CSC{}", i + 1);
        assert_eq!(c["id"], id.as_str());
        assert_eq!((c["initial_arc"].as_str().unwrap(), c["final_arc"].as_str().unwrap()), kinds[i], "{id}");
        assert_eq!(c["found"], true, "{id}");
        assert!(c.get("reason").is_none(), "{id}: a found candidate has no reason");
        let length = c["length"].as_f64().unwrap();
        assert!(
            (length - PAPER_LENGTHS[i]).abs() < 1e-4,
            "{id}: length {length}, paper {}",
            PAPER_LENGTHS[i]
        );
        let straight = &c["straight"];
        let x = v3(&straight["direction"]);
        assert_relative_eq!(x.norm(), 1.0, epsilon = 1e-12);
        check_arc(&c["initial_turn"], &v1, &x, &paper_law, &format!("{id} initial"));
        check_arc(&c["final_turn"], &x, &v2, &paper_law, &format!("{id} final"));
        assert_eq!(v3(&c["initial_turn"]["start"]), Vector3::zeros(), "{id}: starts at the start");
        assert_eq!(v3(&c["final_turn"]["end"]), Vector3::new(300.0, 400.0, 500.0), "{id}: ends at the goal");
        assert!((v3(&straight["start"]) - v3(&c["initial_turn"]["end"])).norm() < 1e-9, "{id}: P1");
        assert!((v3(&straight["end"]) - v3(&c["final_turn"]["start"])).norm() < 1e-9, "{id}: P2");
        let chord = v3(&straight["end"]) - v3(&straight["start"]);
        assert_relative_eq!(chord.norm(), straight["length"].as_f64().unwrap(), epsilon = 1e-9);
        let sum = c["initial_turn"]["length"].as_f64().unwrap()
            + straight["length"].as_f64().unwrap()
            + c["final_turn"]["length"].as_f64().unwrap();
        assert_relative_eq!(sum, length, epsilon = 1e-9);
        assert!(c.get("samples").is_none(), "{id}: no samples unless asked for");
    }
}

#[tokio::test]
async fn both_vehicle_forms_give_the_same_lengths() {
    let by_performance = plan(&figure4()).await.json();
    let mut req = figure4();
    req["vehicle"] = json!({
        "horizontal_turn_radius": by_performance["turn_radius"]["horizontal"],
        "vertical_turn_radius": by_performance["turn_radius"]["vertical"],
    });
    let by_radii = plan(&req).await.json();
    for i in 0..4 {
        let (a, b) = (&by_performance["candidates"][i]["length"], &by_radii["candidates"][i]["length"]);
        assert_relative_eq!(a.as_f64().unwrap(), b.as_f64().unwrap(), max_relative = 1e-9);
    }
}

#[tokio::test]
async fn gravity_defaults_to_standard_gravity() {
    let mut req = figure4();
    req["vehicle"] = json!({"airspeed": 15.0, "max_load_factor": 1.2002});
    let implicit = plan(&req).await.json();
    req["vehicle"]["gravity"] = json!(9.80665);
    let explicit = plan(&req).await.json();
    assert_eq!(implicit, explicit);
    let r_h = implicit["turn_radius"]["horizontal"].as_f64().unwrap();
    assert_relative_eq!(r_h, 225.0 / (9.80665 * (1.2002f64.powi(2) - 1.0).sqrt()), max_relative = 1e-12);
}

#[tokio::test]
async fn samples_start_at_the_start_end_at_the_goal_and_are_step_apart() {
    let step = 10.0;
    let mut req = figure4();
    req["sample_step"] = json!(step);
    let body = plan(&req).await.json();
    for c in body["candidates"].as_array().unwrap() {
        let id = c["id"].as_str().unwrap();
        let samples = c["samples"].as_array().unwrap_or_else(|| panic!("{id} has samples"));
        let length = c["length"].as_f64().unwrap();
        let expected = (length / step).floor() as usize + 2;
        assert_eq!(samples.len(), expected, "{id}: count for length {length}");
        let first = &samples[0];
        assert_eq!(first["s"], 0.0);
        assert_eq!(v3(&first["position"]), Vector3::zeros(), "{id}: first sample is the start");
        assert_eq!(v3(&first["direction"]), Vector3::new(0.0, 1.0, 0.0), "{id}: first direction is v1");
        let last = samples.last().unwrap();
        assert_eq!(last["s"].as_f64().unwrap(), length, "{id}: last s is the length");
        assert_eq!(v3(&last["position"]), Vector3::new(300.0, 400.0, 500.0), "{id}: last sample is the goal");
        let v2 = Vector3::new(0.8270, -0.3678, 0.4252).normalize();
        assert!((v3(&last["direction"]) - v2).norm() < 1e-15, "{id}: last direction is v2");
        for (k, pair) in samples.windows(2).enumerate() {
            let ds = pair[1]["s"].as_f64().unwrap() - pair[0]["s"].as_f64().unwrap();
            let chord = (v3(&pair[1]["position"]) - v3(&pair[0]["position"])).norm();
            let turn = (v3(&pair[1]["direction"]) - v3(&pair[0]["direction"])).norm();
            if k + 2 < samples.len() {
                assert_relative_eq!(ds, step, epsilon = 1e-9);
            } else {
                assert!(ds > 0.0 && ds <= step + 1e-9, "{id}: last gap {ds}");
            }
            // A chord is never longer than its arc and, at radius >= r_h, not much shorter; the
            // direction turns by at most ds / r_h (G1: no jumps at the tangent points).
            assert!(chord <= ds + 1e-9 && chord >= ds * 0.99, "{id} sample {k}: chord {chord} for ds {ds}");
            assert!(turn <= ds / 34.5 + 1e-9, "{id} sample {k}: direction jumps by {turn}");
        }
        for s in samples {
            assert_relative_eq!(v3(&s["direction"]).norm(), 1.0, epsilon = 1e-12);
        }
    }
}

#[tokio::test]
async fn a_type_without_a_path_says_why_and_carries_no_geometry() {
    let case = reference_cases().into_iter().find(|c| c.lengths.iter().any(Option::is_none)).expect("a case");
    let (s, g, v) = (case.problem.start(), case.problem.goal(), case.problem.vehicle());
    let req = json!({
        "start": {"position": s.position.as_slice(), "direction": s.direction.as_slice()},
        "goal": {"position": g.position.as_slice(), "direction": g.direction.as_slice()},
        "vehicle": {"airspeed": v.airspeed(), "max_load_factor": v.load_factor(), "gravity": v.gravity()},
        "sample_step": 50.0
    });
    let body = plan(&req).await.json();
    for (i, want) in case.lengths.iter().enumerate() {
        let c = &body["candidates"][i];
        match want {
            None => {
                assert_eq!(c["found"], false, "{}: CSC{}", case.name, i + 1);
                assert!(c["reason"].as_str().is_some_and(|r| !r.is_empty()), "{c}");
                for field in ["length", "initial_turn", "straight", "final_turn", "samples"] {
                    assert!(c.get(field).is_none(), "{}: not-found CSC{} has {field}", case.name, i + 1);
                }
            }
            Some(len) => assert_relative_eq!(c["length"].as_f64().unwrap(), *len, epsilon = 1e-4),
        }
    }
    let found: Vec<f64> =
        body["candidates"].as_array().unwrap().iter().filter_map(|c| c["length"].as_f64()).collect();
    let best = found.iter().copied().fold(f64::INFINITY, f64::min);
    let optimal = body["optimal"].as_str().unwrap();
    let optimal_index = optimal[3..].parse::<usize>().unwrap() - 1;
    assert_eq!(body["candidates"][optimal_index]["length"].as_f64().unwrap(), best);
}

#[tokio::test]
async fn the_served_openapi_document_is_the_checked_in_one() {
    let r = send(app(), "GET", "/openapi.json", None, "").await;
    assert_eq!(r.status, 200);
    assert_eq!(r.content_type(), "application/json");
    let checked_in = include_str!("../../openapi/openapi.json");
    assert!(
        r.text == checked_in,
        "openapi/openapi.json is out of date: regenerate it with `cargo run -- openapi > openapi/openapi.json`"
    );
    assert_eq!(r.json()["openapi"], "3.1.0");
}

#[tokio::test]
async fn the_docs_page_is_served_from_the_binary() {
    let r = send(app(), "GET", "/docs/", None, "").await;
    assert_eq!(r.status, 200);
    assert!(r.content_type().starts_with("text/html"), "{}", r.content_type());
    assert!(r.text.contains("swagger"), "{}", r.text);
    let script = send(app(), "GET", "/docs/swagger-initializer.js", None, "").await;
    assert_eq!(script.status, 200);
    assert!(script.text.contains("/openapi.json"), "the UI loads our document: {}", script.text);
    let redirect = send(app(), "GET", "/docs", None, "").await;
    assert!(redirect.status / 100 == 3, "GET /docs redirects to /docs/, got {}", redirect.status);
}

#[tokio::test]
async fn a_request_id_is_set_when_absent_and_echoed_when_given() {
    let r = send(app(), "GET", "/healthz", None, "").await;
    assert!(r.headers.get("x-request-id").is_some_and(|v| !v.is_empty()), "an id is set");
    let req = axum::http::Request::builder()
        .uri("/healthz")
        .header("x-request-id", "gcs-42")
        .body(axum::body::Body::empty());
    let response = tower::ServiceExt::oneshot(app(), req.unwrap()).await.unwrap();
    assert_eq!(response.headers()["x-request-id"], "gcs-42");
}

#[tokio::test]
async fn cors_is_off_by_default_and_allows_only_listed_origins() {
    let preflight = |app: axum::Router, origin: &'static str| async move {
        let req = axum::http::Request::builder()
            .method("OPTIONS")
            .uri("/v1/plan")
            .header("origin", origin)
            .header("access-control-request-method", "POST")
            .body(axum::body::Body::empty())
            .unwrap();
        tower::ServiceExt::oneshot(app, req).await.unwrap()
    };
    let off = preflight(app(), "https://gcs.example.org").await;
    assert!(off.headers().get("access-control-allow-origin").is_none());
    let config = csc3d::api::AppConfig {
        cors_origins: vec!["https://gcs.example.org".parse().unwrap()],
        ..Default::default()
    };
    let on = preflight(csc3d::api::app(&config), "https://gcs.example.org").await;
    assert_eq!(on.headers()["access-control-allow-origin"], "https://gcs.example.org");
    let other = preflight(csc3d::api::app(&config), "https://evil.example").await;
    assert!(other.headers().get("access-control-allow-origin").is_none());
}

#[tokio::test]
async fn every_reference_case_through_the_api_matches_the_oracle() {
    let mut mismatches = Vec::new();
    for case in reference_cases() {
        let (s, g, v) = (case.problem.start(), case.problem.goal(), case.problem.vehicle());
        let req = json!({
            "start": {"position": s.position.as_slice(), "direction": s.direction.as_slice()},
            "goal": {"position": g.position.as_slice(), "direction": g.direction.as_slice()},
            "vehicle": {"airspeed": v.airspeed(), "max_load_factor": v.load_factor(), "gravity": v.gravity()},
        });
        let body = plan(&req).await.json();
        for (i, want) in case.lengths.iter().enumerate() {
            let got = body["candidates"][i]["length"].as_f64();
            // A shorter root than the oracle's is acceptable when it is a verified path (the solver
            // test checks those independently); random-3-21 CSC4 has one beside a half turn.
            let ok = match (want, got) {
                (Some(w), Some(g)) => (w - g).abs() <= 1e-4 || g < *w,
                (None, None) => body["candidates"][i]["found"] == false,
                _ => false,
            };
            if !ok {
                mismatches.push(format!("{} CSC{}: oracle {want:?}, API {got:?}", case.name, i + 1));
            }
        }
    }
    assert!(mismatches.is_empty(), "{} mismatches:\n{}", mismatches.len(), mismatches.join("\n"));
}

/// The handler writes its body with `PlanResponse::to_json`, not serde; over every reference case,
/// with and without samples, that is byte for byte what serde_json makes of the same DTO.
#[test]
fn the_direct_response_writer_matches_serde_on_every_reference_case() {
    use csc3d::api::{dto::PlanRequest, extract::parse, response::plan_response, validate::PlanInput};
    for (n, case) in reference_cases().iter().enumerate() {
        let (s, g, v) = (case.problem.start(), case.problem.goal(), case.problem.vehicle());
        let mut req = json!({
            "start": {"position": s.position.as_slice(), "direction": s.direction.as_slice()},
            "goal": {"position": g.position.as_slice(), "direction": g.direction.as_slice()},
            "vehicle": {"horizontal_turn_radius": v.horizontal_radius(), "vertical_turn_radius": v.vertical_radius()},
        });
        if n % 2 == 1 {
            req["sample_step"] = json!(37.5);
        }
        let input = PlanInput::try_from(parse::<PlanRequest>(req.to_string().as_bytes()).unwrap()).unwrap();
        let response = plan_response(&input, &csc3d::solver::plan(&input.problem), None);
        let (ours, serde) = (response.to_json(), serde_json::to_vec(&response).unwrap());
        assert!(
            ours == serde,
            "{}: the direct writer differs from serde_json\n ours: {}\nserde: {}",
            case.name,
            String::from_utf8_lossy(&ours),
            String::from_utf8_lossy(&serde)
        );
    }
}

/// `all_roots: true` adds each found type's roots, shortest first, the first the candidate's own
/// path, each a verified CSC path of the poses; without it (or false) the body is unchanged.
#[tokio::test]
async fn all_roots_lists_every_root_of_a_type_shortest_first() {
    let body = json!({
        "start": {"position": [0, 0, 0], "direction": [1, 0, 0]},
        "goal": {"position": [480, 0, 90], "direction": [-1, 0.2, 0]},
        "vehicle": {"airspeed": 15.0, "max_load_factor": 1.2002, "gravity": 9.81}
    });
    let plain = plan(&body).await;
    assert_eq!(plain.status, 200, "{}", plain.text);
    let mut asked = body.clone();
    asked["all_roots"] = json!(false);
    assert_eq!(plan(&asked).await.text, plain.text, "all_roots: false changes the response");
    assert!(!plain.text.contains("\"roots\""), "roots without all_roots");

    asked["all_roots"] = json!(true);
    let r = plan(&asked).await;
    assert_eq!(r.status, 200, "{}", r.text);
    let with = r.json();
    let without = plain.json();
    let ends = |p: &str| (v3(&body[p]["position"]), v3(&body[p]["direction"]).normalize());
    let law = paper_law;
    for (i, c) in with["candidates"].as_array().unwrap().iter().enumerate() {
        let mut bare = c.clone();
        let roots = bare.as_object_mut().unwrap().remove("roots");
        assert_eq!(bare, without["candidates"][i], "CSC{}: all_roots changes the candidate", i + 1);
        let Some(roots) = roots else {
            assert_eq!(c["found"], false, "CSC{}: a found candidate without roots", i + 1);
            continue;
        };
        let roots = roots.as_array().unwrap();
        let lengths: Vec<f64> = roots.iter().map(|r| r["length"].as_f64().unwrap()).collect();
        let expected = if i == 1 || i == 3 { 2 } else { 1 };
        assert_eq!(roots.len(), expected, "CSC{}: root lengths {lengths:?}", i + 1);
        assert!(lengths.windows(2).all(|w| w[0] < w[1]), "CSC{}: not shortest first: {lengths:?}", i + 1);
        for key in ["length", "climb_angle", "initial_turn", "straight", "final_turn", "verification"] {
            assert_eq!(roots[0][key], c[key], "CSC{}: the first root's {key} is not the candidate's", i + 1);
        }
        for (j, root) in roots.iter().enumerate() {
            check_candidate(root, ends("start"), ends("goal"), &law, &format!("CSC{} root {j}", i + 1));
        }
    }
}
