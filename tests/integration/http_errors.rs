//! Every bad-input class of API.md: status, problem+json, pointer, a readable detail.

use serde_json::{Value, json};

use crate::common::{app, figure4, plan, send};

/// Asserts a 422 whose errors include `pointer`, with a detail containing `needle`.
async fn rejects(body: Value, pointer: &str, needle: &str) -> Value {
    let r = plan(&body).await;
    let problem = r.problem(422);
    let errors = problem["errors"].as_array().unwrap_or_else(|| panic!("errors[] in {problem}"));
    let hit = errors.iter().find(|e| e["pointer"] == pointer);
    let hit = hit.unwrap_or_else(|| panic!("expected an error at {pointer}, got {problem}"));
    let detail = hit["detail"].as_str().unwrap();
    assert!(detail.contains(needle), "detail at {pointer} should mention `{needle}`: {detail}");
    problem
}

fn with(path: &[&str], value: Value) -> Value {
    let mut body = figure4();
    let mut at = &mut body;
    for key in &path[..path.len() - 1] {
        at = &mut at[*key];
    }
    at[path[path.len() - 1]] = value;
    body
}

#[tokio::test]
async fn a_body_that_is_not_json_is_a_400() {
    for body in ["{\"start\": ", "not json", "", "{} {}"] {
        let r = send(app(), "POST", "/v1/plan", Some("application/json"), body).await;
        let p = r.problem(400);
        assert_eq!(p["type"], "/problems/malformed-json", "{body:?}");
    }
}

#[tokio::test]
async fn a_body_over_the_limit_is_a_413() {
    let big = format!("{{\"pad\": \"{}\"}}", "x".repeat(2 << 20));
    let r = send(app(), "POST", "/v1/plan", Some("application/json"), big).await;
    let p = r.problem(413);
    assert!(p["detail"].as_str().unwrap().contains("1048576"), "{p}");
}

#[tokio::test]
async fn a_content_type_that_is_not_json_is_a_415() {
    for ct in [Some("text/plain"), Some("application/x-www-form-urlencoded"), None] {
        let r = send(app(), "POST", "/v1/plan", ct, figure4().to_string()).await;
        r.problem(415);
    }
    let r =
        send(app(), "POST", "/v1/plan", Some("application/json; charset=utf-8"), figure4().to_string()).await;
    assert_eq!(r.status, 200, "JSON with a charset is JSON");
}

#[tokio::test]
async fn a_missing_field_is_a_422_pointing_at_it() {
    let mut body = figure4();
    body.as_object_mut().unwrap().remove("goal");
    rejects(body, "/goal", "missing field").await;
    let mut body = figure4();
    body["start"].as_object_mut().unwrap().remove("direction");
    rejects(body, "/start/direction", "missing field").await;
}

#[tokio::test]
async fn an_unknown_field_anywhere_is_a_422_so_a_typo_never_becomes_a_default() {
    rejects(with(&["sample_stp"], json!(5)), "/sample_stp", "unknown field").await;
    rejects(with(&["goal", "heading"], json!([1, 0, 0])), "/goal/heading", "unknown field").await;
    rejects(with(&["vehicle", "gravty"], json!(9.8)), "/vehicle/gravty", "unknown field").await;
}

#[tokio::test]
async fn a_wrongly_typed_field_is_a_422_pointing_at_it() {
    rejects(with(&["vehicle", "airspeed"], json!("fast")), "/vehicle/airspeed", "invalid type").await;
    rejects(with(&["start", "position"], json!({"x": 0})), "/start/position", "invalid type").await;
    rejects(with(&["sample_step"], json!(true)), "/sample_step", "invalid type").await;
    let r = send(app(), "POST", "/v1/plan", Some("application/json"), "[1, 2, 3]").await;
    r.problem(422);
}

#[tokio::test]
async fn a_vector_must_be_exactly_three_finite_numbers() {
    rejects(with(&["start", "position"], json!([0, 0])), "/start/position", "length").await;
    rejects(with(&["goal", "direction"], json!([1, 0, 0, 0])), "/goal/direction", "length").await;
    rejects(with(&["goal", "position"], json!([300, "400", 500])), "/goal/position/1", "invalid type").await;
    let body = figure4().to_string().replace("[300,400,500]", "[300,1e999,500]");
    let r = send(app(), "POST", "/v1/plan", Some("application/json"), body).await;
    let p = r.problem(422);
    assert!(p["detail"].as_str().unwrap().contains("finite"), "{p}");
}

#[tokio::test]
async fn a_zero_direction_is_rejected_with_a_pointer_to_the_field() {
    rejects(with(&["start", "direction"], json!([0, 0, 0])), "/start/direction", "norm").await;
    rejects(with(&["goal", "direction"], json!([1e-12, 0, 0])), "/goal/direction", "1e-9").await;
    rejects(with(&["goal", "direction"], json!([0, 0, 5e-324])), "/goal/direction", "norm").await;
    // A large direction is only a direction.
    let r = plan(&with(&["goal", "direction"], json!([8.27e300, -3.678e300, 4.252e300]))).await;
    assert_eq!(r.status, 200, "{}", r.text);
}

#[tokio::test]
async fn vehicle_parameters_out_of_range_are_422s_at_their_field() {
    rejects(with(&["vehicle", "airspeed"], json!(0)), "/vehicle/airspeed", "airspeed").await;
    rejects(with(&["vehicle", "airspeed"], json!(-15)), "/vehicle/airspeed", "> 0").await;
    rejects(with(&["vehicle", "max_load_factor"], json!(1.0)), "/vehicle/max_load_factor", "> 1").await;
    rejects(with(&["vehicle", "gravity"], json!(0)), "/vehicle/gravity", "> 0").await;
    let radii =
        |h: f64, v: f64| with(&["vehicle"], json!({"horizontal_turn_radius": h, "vertical_turn_radius": v}));
    rejects(radii(50.0, 50.0), "/vehicle/vertical_turn_radius", "0 < horizontal").await;
    rejects(radii(60.0, 50.0), "/vehicle/vertical_turn_radius", "0 < horizontal").await;
    rejects(radii(0.0, 50.0), "/vehicle/horizontal_turn_radius", "0 < horizontal").await;
    rejects(radii(-1.0, 50.0), "/vehicle/horizontal_turn_radius", "0 < horizontal").await;
}

#[tokio::test]
async fn both_vehicle_forms_at_once_or_neither_is_a_422() {
    let both = json!({"airspeed": 15, "max_load_factor": 1.2, "horizontal_turn_radius": 30, "vertical_turn_radius": 100});
    rejects(with(&["vehicle"], both), "/vehicle", "not both").await;
    rejects(with(&["vehicle"], json!({})), "/vehicle", "not neither").await;
    rejects(with(&["vehicle"], json!({"airspeed": 15})), "/vehicle/max_load_factor", "required").await;
    rejects(
        with(&["vehicle"], json!({"vertical_turn_radius": 100})),
        "/vehicle/horizontal_turn_radius",
        "required",
    )
    .await;
}

#[tokio::test]
async fn sample_step_must_be_positive_and_within_the_sample_limit() {
    rejects(with(&["sample_step"], json!(0)), "/sample_step", "> 0").await;
    rejects(with(&["sample_step"], json!(-1)), "/sample_step", "> 0").await;
    let p = rejects(with(&["sample_step"], json!(0.01)), "/sample_step", "limit").await;
    assert_eq!(p["type"], "/problems/too-many-samples");
    // The smallest step the message suggests does fit.
    let detail = p["errors"][0]["detail"].as_str().unwrap();
    let suggested: f64 = detail.rsplit(">= ").next().unwrap().trim_end_matches(" m").parse().unwrap();
    assert_eq!(plan(&with(&["sample_step"], json!(suggested))).await.status, 200, "{detail}");
    assert_eq!(plan(&with(&["sample_step"], Value::Null)).await.status, 200, "null is absent");
}

#[tokio::test]
async fn start_and_goal_closer_than_four_vertical_radii_are_infeasible_with_both_numbers() {
    let p = rejects(with(&["goal", "position"], json!([300, 0, 0])), "/goal/position", "4*r_v").await;
    assert_eq!(p["type"], "/problems/infeasible-distance");
    let detail = p["detail"].as_str().unwrap();
    assert!(detail.contains("300.000") && detail.contains("458.257"), "{detail}");
    // The check is strict: exactly 4 r_v is not enough.
    let four_rv = 4.0 * 225.0 / (9.81 * 0.2002);
    rejects(with(&["goal", "position"], json!([four_rv, 0, 0])), "/goal/position", "must exceed").await;
    rejects(with(&["goal", "position"], json!([0, 0, 0])), "/goal/position", "must exceed").await;
}

#[tokio::test]
async fn a_goal_beyond_the_distance_limit_is_a_422_that_says_so() {
    let far = 1.01e7 * 225.0 / (9.81 * 0.2002);
    rejects(with(&["goal", "position"], json!([far, 0, 0])), "/goal/position", "exceeds").await;
    // A distance that overflows to infinity is refused the same way, not planned.
    let mut body = with(&["goal", "position"], json!([1e308, 0, 0]));
    body["start"]["position"] = json!([-1e308, 0, 0]);
    rejects(body, "/goal/position", "exceeds").await;
}

#[tokio::test]
async fn several_bad_fields_are_all_reported() {
    let mut body = with(&["start", "direction"], json!([0, 0, 0]));
    body["vehicle"]["airspeed"] = json!(-1);
    body["sample_step"] = json!(-2);
    let p = plan(&body).await.problem(422);
    let pointers: Vec<&str> =
        p["errors"].as_array().unwrap().iter().map(|e| e["pointer"].as_str().unwrap()).collect();
    assert_eq!(pointers, ["/start/direction", "/vehicle/airspeed", "/sample_step"], "{p}");
}

#[tokio::test]
async fn unknown_paths_and_wrong_methods_are_problems_too() {
    let r = send(app(), "GET", "/v2/plan", None, "").await;
    r.problem(404);
    let r = send(app(), "GET", "/v1/plan", None, "").await;
    r.problem(405);
    assert_eq!(r.headers["allow"], "POST");
    let r = send(app(), "DELETE", "/healthz", None, "").await;
    r.problem(405);
}

#[tokio::test]
async fn a_panic_is_a_500_problem_that_reveals_nothing_internal() {
    let router = axum::Router::new().route(
        "/boom",
        axum::routing::get(|| async {
            panic!("secret internal state 0xdeadbeef");
            #[allow(unreachable_code)]
            ""
        }),
    );
    let app = csc3d::api::with_middleware(router, &csc3d::api::AppConfig::default());
    let r = send(app, "GET", "/boom", None, "").await;
    let p = r.problem(500);
    assert!(!r.text.contains("secret") && !r.text.contains("deadbeef"), "{p}");
}

#[tokio::test]
async fn a_slow_request_times_out_as_a_503_problem() {
    let router = axum::Router::new().route(
        "/slow",
        axum::routing::get(|| async {
            tokio::time::sleep(std::time::Duration::from_secs(5)).await;
            "late"
        }),
    );
    let config =
        csc3d::api::AppConfig { request_timeout: std::time::Duration::from_millis(50), ..Default::default() };
    let r = send(csc3d::api::with_middleware(router, &config), "GET", "/slow", None, "").await;
    let p = r.problem(503);
    assert_eq!(p["type"], "/problems/timeout");
}
