//! The service over a real TCP socket on 127.0.0.1:0, served by the production accept loop
//! (`csc3d::server::serve`): a smoke test, hundreds of simultaneous requests, hostile bytes that
//! must not hurt the process, readiness during shutdown, and graceful shutdown.

use std::net::SocketAddr;
use std::sync::Arc;
use std::time::{Duration, Instant};

use csc3d::api::AppConfig;
use csc3d::server::{Outcome, ServerConfig};

use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;

use crate::common::figure4;

/// Serves the app on an ephemeral port until the returned sender is dropped or fired.
async fn serve() -> (SocketAddr, tokio::sync::oneshot::Sender<()>, tokio::task::JoinHandle<Outcome>) {
    serve_with(AppConfig::default(), ServerConfig::default()).await
}

async fn serve_with(
    config: AppConfig,
    server: ServerConfig,
) -> (SocketAddr, tokio::sync::oneshot::Sender<()>, tokio::task::JoinHandle<Outcome>) {
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let addr = listener.local_addr().unwrap();
    let (tx, rx) = tokio::sync::oneshot::channel::<()>();
    let lifecycle = Arc::clone(&config.lifecycle);
    let task = tokio::spawn(async move {
        csc3d::server::serve(listener, csc3d::api::app(&config), &server, lifecycle, async move {
            let _ = rx.await;
        })
        .await
    });
    (addr, tx, task)
}

/// One HTTP/1.1 exchange with `Connection: close`; returns the status code and the body.
async fn exchange(addr: SocketAddr, raw: &[u8]) -> (u16, String) {
    let mut stream = TcpStream::connect(addr).await.unwrap();
    stream.write_all(raw).await.unwrap();
    let mut response = Vec::new();
    stream.read_to_end(&mut response).await.unwrap();
    let text = String::from_utf8_lossy(&response).into_owned();
    let status = text.get(9..12).and_then(|s| s.parse().ok()).unwrap_or(0);
    let body = text.split_once("\r\n\r\n").map_or("", |(_, b)| b).to_owned();
    (status, body)
}

fn post(body: &str) -> Vec<u8> {
    format!(
        "POST /v1/plan HTTP/1.1\r\nHost: test\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
        body.len()
    )
    .into_bytes()
}

const HEALTHZ: &[u8] = b"GET /healthz HTTP/1.1\r\nHost: test\r\nConnection: close\r\n\r\n";

#[tokio::test]
async fn plans_over_a_real_socket() {
    let (addr, stop, server) = serve().await;
    let (status, body) = exchange(addr, &post(&figure4().to_string())).await;
    assert_eq!(status, 200, "{body}");
    assert!(body.contains("\"optimal\":\"CSC1\""), "{body}");
    stop.send(()).unwrap();
    assert_eq!(server.await.unwrap(), Outcome { abandoned: 0 });
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn hundreds_of_simultaneous_requests_all_succeed() {
    let (addr, stop, server) = serve().await;
    let body = figure4().to_string();
    let tasks: Vec<_> = (0..300)
        .map(|i| {
            let raw = if i % 3 == 0 { HEALTHZ.to_vec() } else { post(&body) };
            tokio::spawn(async move { exchange(addr, &raw).await })
        })
        .collect();
    let mut ok = 0;
    for t in tasks {
        let (status, body) = t.await.unwrap();
        assert_eq!(status, 200, "{body}");
        ok += 1;
    }
    assert_eq!(ok, 300);
    stop.send(()).unwrap();
    assert_eq!(server.await.unwrap(), Outcome { abandoned: 0 });
}

#[tokio::test]
async fn hostile_bytes_leave_the_service_healthy() {
    let (addr, stop, server) = serve().await;
    let hostile: Vec<Vec<u8>> = vec![
        b"\x00\x01\x02garbage\r\n\r\n".to_vec(),
        b"POST /v1/plan HTTP/1.1\r\nHost: t\r\nContent-Length: 99999999999\r\nConnection: close\r\n\r\n{".to_vec(),
        b"POST /v1/plan HTTP/1.1\r\nHost: t\r\nContent-Type: application/json\r\nContent-Length: 5\r\nConnection: close\r\n\r\n\xff\xfe\xfd\xfc\xfb".to_vec(),
        post(&"[".repeat(100_000)),
        post(r#"{"start":{"position":[1e308,1e308,1e308],"direction":[1,0,0]},"goal":{"position":[-1e308,-1e308,-1e308],"direction":[1,0,0]},"vehicle":{"airspeed":15,"max_load_factor":1.2}}"#),
        post(r#"{"start":{"position":[0,0,0],"direction":[1,0,0]},"goal":{"position":[1e6,0,0],"direction":[1,0,0]},"vehicle":{"horizontal_turn_radius":1e-300,"vertical_turn_radius":2e-300}}"#),
        post(r#"{"start":{"position":[0,0,0],"direction":[1,0,0]},"goal":{"position":[1000,0,0],"direction":[-1,0,0]},"vehicle":{"airspeed":1e200,"max_load_factor":1.0000001}}"#),
    ];
    for raw in hostile {
        let (status, body) = exchange(addr, &raw).await;
        assert!(status == 0 || (400..500).contains(&status), "hostile input got {status}: {body}");
    }
    let (status, _) = exchange(addr, HEALTHZ).await;
    assert_eq!(status, 200, "still healthy");
    let (status, _) = exchange(addr, &post(&figure4().to_string())).await;
    assert_eq!(status, 200, "still planning");
    stop.send(()).unwrap();
    assert_eq!(server.await.unwrap(), Outcome { abandoned: 0 });
}

/// Shutdown as a load balancer sees it: `/readyz` turns 503 at once while a request already in
/// flight (a route of many free waypoints) still completes with 200, and serving ends with
/// nothing abandoned.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn readiness_turns_off_at_shutdown_while_in_flight_requests_finish() {
    let server = ServerConfig { shutdown_delay: Duration::from_millis(500), ..ServerConfig::default() };
    let (addr, stop, task) = serve_with(AppConfig::default(), server).await;
    assert_eq!(exchange(addr, b"GET /readyz HTTP/1.1\r\nHost: t\r\nConnection: close\r\n\r\n").await.0, 200);
    let waypoints: Vec<_> = (0..40)
        .map(|i| serde_json::json!({"position": [600.0 * f64::from(i), 300.0 * f64::from(i % 2), 0.0]}))
        .collect();
    let route =
        serde_json::json!({"waypoints": waypoints, "vehicle": {"airspeed": 15.0, "max_load_factor": 1.2}});
    let raw = format!(
        "POST /v1/route HTTP/1.1\r\nHost: t\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{route}",
        route.to_string().len()
    );
    let in_flight = tokio::spawn(async move { exchange(addr, raw.as_bytes()).await });
    tokio::time::sleep(Duration::from_millis(30)).await;
    assert!(!in_flight.is_finished(), "the route should still be planning when shutdown starts");
    stop.send(()).unwrap();
    let signalled = Instant::now();
    let not_ready = loop {
        let (status, body) =
            exchange(addr, b"GET /readyz HTTP/1.1\r\nHost: t\r\nConnection: close\r\n\r\n").await;
        if status == 503 {
            assert!(body.contains("/problems/shutting-down"), "{body}");
            break signalled.elapsed();
        }
        assert!(
            signalled.elapsed() < Duration::from_millis(400),
            "/readyz still {status} after shutdown began"
        );
    };
    assert!(not_ready < Duration::from_millis(100), "/readyz turned 503 after {not_ready:?}");
    let (status, body) = in_flight.await.unwrap();
    assert_eq!(status, 200, "the in-flight route completes: {body}");
    assert_eq!(task.await.unwrap(), Outcome { abandoned: 0 });
}

/// What hyper answers before any request exists (a head it cannot parse, one over the size limit)
/// is a problem like every other error, and the connection is closed.
#[tokio::test]
async fn the_parsers_own_errors_are_problems_too() {
    let (addr, stop, server) = serve().await;
    let big = format!("GET /healthz HTTP/1.1\r\nHost: t\r\nX-Big: {}\r\n\r\n", "a".repeat(40_000));
    for (raw, status, kind) in [
        (b"GARBAGE\r\n\r\n".to_vec(), 400_u16, "/problems/malformed-request"),
        (big.into_bytes(), 431, "/problems/header-too-large"),
    ] {
        let mut stream = TcpStream::connect(addr).await.unwrap();
        stream.write_all(&raw).await.unwrap();
        let mut response = Vec::new();
        stream.read_to_end(&mut response).await.unwrap();
        let text = String::from_utf8_lossy(&response);
        assert!(text.starts_with(&format!("HTTP/1.1 {status} ")), "{text}");
        assert!(text.to_ascii_lowercase().contains("content-type: application/problem+json"), "{text}");
        let body: serde_json::Value = serde_json::from_str(text.split_once("\r\n\r\n").unwrap().1).unwrap();
        assert_eq!(
            (body["status"].as_u64(), body["type"].as_str()),
            (Some(u64::from(status)), Some(kind)),
            "{text}"
        );
    }
    stop.send(()).unwrap();
    assert_eq!(server.await.unwrap(), Outcome { abandoned: 0 });
}

/// A client that writes its whole body before it reads (as Python's `http.client` does) reads the
/// early 413, 415 and 431, whatever the body's size: the server lingers after those answers
/// instead of resetting the connection under the unread bytes.
#[tokio::test]
async fn a_client_that_writes_its_whole_body_first_reads_the_early_answer() {
    let (addr, _stop, _task) = serve().await;
    let body = " ".repeat(8 << 20);
    let cases = [
        ("content-type: application/json", String::new(), 413),
        ("content-type: text/plain", String::new(), 415),
        ("content-type: application/json", format!("x-big: {}\r\n", "a".repeat(64 << 10)), 431),
    ];
    for (content_type, extra, expected) in cases {
        let head = format!(
            "POST /v1/plan HTTP/1.1\r\nHost: test\r\n{content_type}\r\n{extra}content-length: {}\r\n\r\n",
            body.len()
        );
        let mut stream = TcpStream::connect(addr).await.unwrap();
        stream.write_all(head.as_bytes()).await.unwrap();
        stream
            .write_all(body.as_bytes())
            .await
            .unwrap_or_else(|e| panic!("{expected}: writing the body: {e}"));
        let mut response = Vec::new();
        stream
            .read_to_end(&mut response)
            .await
            .unwrap_or_else(|e| panic!("{expected}: reading the answer: {e}"));
        let text = String::from_utf8_lossy(&response);
        assert!(text.starts_with(&format!("HTTP/1.1 {expected}")), "expected {expected}, got {text:.200}");
        assert!(text.contains("application/problem+json"), "{expected} without its problem: {text:.400}");
    }
}

/// The request timeout counts from the request's head: a body that stops halfway is answered
/// with the timeout's 503 problem once the timeout has passed, not held until the client gives up.
/// (A request answered in its first poll never arms the timer; this one cannot be.)
#[tokio::test]
async fn a_body_that_stops_halfway_is_answered_at_the_timeout() {
    let timeout = Duration::from_millis(200);
    let config = AppConfig { request_timeout: timeout, ..AppConfig::default() };
    let (addr, _stop, _task) = serve_with(config, ServerConfig::default()).await;
    let body = figure4().to_string();
    let head = format!(
        "POST /v1/plan HTTP/1.1\r\nHost: test\r\ncontent-type: application/json\r\ncontent-length: {}\r\n\r\n",
        body.len()
    );
    let mut stream = TcpStream::connect(addr).await.unwrap();
    let sent = Instant::now();
    stream.write_all(head.as_bytes()).await.unwrap();
    stream.write_all(&body.as_bytes()[..body.len() / 2]).await.unwrap();
    // The answer's first bytes time it; the rest is read until the problem's type is in (the
    // head and the body may come in separate reads) or the server closes.
    let mut response = Vec::new();
    let mut chunk = [0u8; 4096];
    let mut waited = None;
    while !String::from_utf8_lossy(&response).contains("/problems/timeout") {
        let read = tokio::time::timeout(Duration::from_secs(5), stream.read(&mut chunk))
            .await
            .expect("an answer within 5 s")
            .unwrap();
        waited.get_or_insert_with(|| sent.elapsed());
        if read == 0 {
            break;
        }
        response.extend_from_slice(&chunk[..read]);
    }
    let waited = waited.expect("read at least once");
    let text = String::from_utf8_lossy(&response);
    assert!(text.starts_with("HTTP/1.1 503"), "expected the timeout's 503, got {text:.300}");
    assert!(text.contains("/problems/timeout"), "503 without the timeout's problem: {text:.400}");
    assert!(
        waited >= timeout && waited < timeout + Duration::from_secs(2),
        "answered after {waited:?}, with a timeout of {timeout:?}"
    );
}

/// A client that keeps sending after an early answer and never reads is let go within the
/// lingering close's bounds: here 0.3 s and 1 MiB.
#[tokio::test]
async fn a_client_that_never_reads_is_let_go_within_the_lingering_bounds() {
    let linger = csc3d::server::Linger { time: Duration::from_millis(300), bytes: 1 << 20 };
    for (bound, body_bytes) in [("time", 0), ("bytes", 1usize << 30)] {
        let (addr, _stop, _task) =
            serve_with(AppConfig::default(), ServerConfig { linger, ..ServerConfig::default() }).await;
        let mut stream = TcpStream::connect(addr).await.unwrap();
        let head = "POST /v1/plan HTTP/1.1\r\nHost: test\r\ncontent-type: application/json\r\ncontent-length: 1000000000\r\n\r\n";
        stream.write_all(head.as_bytes()).await.unwrap();
        let started = Instant::now();
        let chunk = vec![b' '; 64 << 10];
        let mut sent = 0usize;
        // The time bound: send nothing more and wait; the bytes bound: send until let go.
        let ended = tokio::time::timeout(Duration::from_secs(10), async {
            if body_bytes == 0 {
                // The answer and the server's half-close come at once; then a byte every 20 ms
                // is read and discarded until the time bound closes the socket (a write fails).
                let mut answer = Vec::new();
                stream.read_to_end(&mut answer).await.unwrap();
                assert!(answer.starts_with(b"HTTP/1.1 413"), "{}", String::from_utf8_lossy(&answer));
                while stream.write(b" ").await.is_ok() {
                    tokio::time::sleep(Duration::from_millis(20)).await;
                }
            } else {
                while sent < body_bytes {
                    match stream.write(&chunk).await {
                        Ok(n) => sent += n,
                        Err(_) => break,
                    }
                }
            }
        })
        .await;
        let elapsed = started.elapsed();
        assert!(ended.is_ok(), "{bound} bound: still connected after 10 s");
        assert!(elapsed < Duration::from_secs(2), "{bound} bound: let go after {elapsed:?}");
        if body_bytes > 0 {
            assert!(sent < (1 << 20) + (32 << 20), "bytes bound: {sent} bytes taken before it let go");
        } else {
            assert!(
                elapsed >= Duration::from_millis(300),
                "time bound: let go after {elapsed:?}, before the bound"
            );
        }
    }
}
