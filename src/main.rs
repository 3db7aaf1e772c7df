//! The `csc3d` binary: configuration, logging, serving with graceful shutdown, and the `openapi`
//! and `healthcheck` subcommands.

use std::io::{IsTerminal, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::process::ExitCode;
use std::time::Duration;

use axum::http::HeaderValue;
use clap::{Parser, Subcommand, ValueEnum};
use csc3d::api::{self, AppConfig};
use csc3d::server::{self, ServerConfig};
use tracing_appender::non_blocking::{ErrorCounter, NonBlockingBuilder, WorkerGuard};
use tracing_subscriber::EnvFilter;

/// Log lines queued for the writer thread; past it, lines are dropped (and counted), never waited for.
const LOG_QUEUE_LINES: usize = 8192;

/// Shortest flyable 3D CSC paths for fixed-wing UAVs, over HTTP.
#[derive(Debug, Parser)]
#[command(version, about)]
struct Cli {
    /// Address to listen on.
    #[arg(long, env = "HOST", default_value = "0.0.0.0", global = true)]
    host: String,
    /// Port to listen on (and that `healthcheck` probes).
    #[arg(long, env = "PORT", default_value_t = 8080, global = true)]
    port: u16,
    /// Largest accepted request body, in bytes.
    #[arg(long, env = "BODY_LIMIT", default_value_t = api::DEFAULT_BODY_LIMIT)]
    body_limit: usize,
    /// Time a request may take, in seconds; slower ones get a 503 problem.
    #[arg(long, env = "REQUEST_TIMEOUT", default_value_t = api::DEFAULT_REQUEST_TIMEOUT.as_secs_f64())]
    request_timeout: f64,
    /// Largest number of path samples in one response (over all four candidates).
    #[arg(long, env = "MAX_SAMPLES", default_value_t = api::DEFAULT_MAX_SAMPLES)]
    max_samples: usize,
    /// Largest number of waypoints in one route.
    #[arg(long, env = "MAX_WAYPOINTS", default_value_t = api::DEFAULT_MAX_WAYPOINTS)]
    max_waypoints: usize,
    /// Largest number of targets in one trip.
    #[arg(long, env = "MAX_TRIP_TARGETS", default_value_t = api::DEFAULT_MAX_TRIP_TARGETS)]
    max_trip_targets: usize,
    /// Largest number of cells (n x n) in one table.
    #[arg(long, env = "MAX_TABLE_CELLS", default_value_t = api::DEFAULT_MAX_TABLE_CELLS)]
    max_table_cells: usize,
    /// Compute threads of each of the two lanes (plans; routes and tables); 0 means one per core.
    #[arg(long, env = "COMPUTE_THREADS", default_value_t = 0)]
    compute_threads: usize,
    /// Compute jobs (routes, tables) queued or running at once; past it, requests get a 503 with
    /// Retry-After.
    #[arg(long, env = "COMPUTE_QUEUE", default_value_t = api::DEFAULT_COMPUTE_QUEUE)]
    compute_queue: usize,
    /// Plans queued or running at once; past it, requests get a 503 with Retry-After.
    #[arg(long, env = "PLAN_QUEUE", default_value_t = api::DEFAULT_PLAN_QUEUE)]
    plan_queue: usize,
    /// Largest number of waypoints in one mission file (?format=qgc or wpl).
    #[arg(long, env = "MAX_MISSION_ITEMS", default_value_t = api::DEFAULT_MAX_MISSION_ITEMS)]
    max_mission_items: usize,
    /// Browser origins allowed by CORS, comma-separated (e.g. `https://gcs.example.org`). None by default.
    #[arg(long, env = "CORS_ORIGINS", value_delimiter = ',')]
    cors_origins: Vec<String>,
    /// Log line format on stderr.
    #[arg(long, env = "LOG_FORMAT", value_enum, default_value_t = LogFormat::Text)]
    log_format: LogFormat,
    /// Log every /healthz, /readyz and /metrics request too (by default probes are not logged).
    #[arg(long, env = "LOG_PROBES")]
    log_probes: bool,
    /// Seconds a request head may take to arrive whole; also how long an idle keep-alive
    /// connection stays open.
    #[arg(long, env = "HEADER_TIMEOUT", default_value_t = server::DEFAULT_HEADER_TIMEOUT.as_secs_f64())]
    header_timeout: f64,
    /// Connections served at once; more wait in the accept queue until one closes.
    #[arg(long, env = "MAX_CONNECTIONS", default_value_t = server::DEFAULT_MAX_CONNECTIONS)]
    max_connections: usize,
    /// Largest request head (request line and headers), in bytes; a larger one is a 431.
    #[arg(long, env = "MAX_HEADER_BYTES", default_value_t = server::DEFAULT_MAX_HEADER_BYTES)]
    max_header_bytes: usize,
    /// Seconds after SIGTERM during which /readyz is 503 but new connections are still served, so
    /// that load balancers see the replica leave before it stops accepting.
    #[arg(long, env = "SHUTDOWN_DELAY", default_value_t = 0.0)]
    shutdown_delay: f64,
    /// Seconds in-flight requests get to finish once accepting stops; then the process exits anyway.
    #[arg(long, env = "SHUTDOWN_GRACE", default_value_t = server::DEFAULT_SHUTDOWN_GRACE.as_secs_f64())]
    shutdown_grace: f64,
    /// Seconds a connection answered before its request body was read (a 413, 415, 431 or a
    /// malformed head) is still read from, the bytes discarded, so that a client still sending
    /// reads the answer instead of a reset; 0 closes at once.
    #[arg(long, env = "LINGER_TIME", default_value_t = server::DEFAULT_LINGER_TIME.as_secs_f64())]
    linger_time: f64,
    /// Most bytes read and discarded by such a lingering close.
    #[arg(long, env = "LINGER_BYTES", default_value_t = server::DEFAULT_LINGER_BYTES)]
    linger_bytes: u64,
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum LogFormat {
    /// Human-readable lines.
    Text,
    /// One JSON object per line.
    Json,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Print the OpenAPI document to stdout (regenerates openapi/openapi.json).
    Openapi,
    /// GET /healthz on 127.0.0.1:$PORT; exit 0 if it answers 200, 1 otherwise (for container
    /// health checks, where the image has no shell or curl).
    Healthcheck,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Some(Command::Openapi) => {
            print!("{}", api::openapi_json());
            ExitCode::SUCCESS
        }
        Some(Command::Healthcheck) => healthcheck(cli.port),
        None => serve(&cli),
    }
}

/// Logging to stderr through a writer thread: a request only queues its line, and when the queue
/// is full (stderr is a pipe nobody reads, say) the line is dropped and counted. The guard
/// flushes the queue when dropped, waiting a second at most.
fn init_logging(format: LogFormat) -> (WorkerGuard, ErrorCounter) {
    let (writer, guard) = NonBlockingBuilder::default()
        .lossy(true)
        .buffered_lines_limit(LOG_QUEUE_LINES)
        .thread_name("csc3d-log")
        .finish(std::io::stderr());
    let dropped = writer.error_counter();
    let filter = EnvFilter::try_from_env("RUST_LOG").unwrap_or_else(|_| EnvFilter::new("info"));
    let builder = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(writer)
        .with_ansi(std::io::stderr().is_terminal());
    match format {
        LogFormat::Text => builder.init(),
        LogFormat::Json => builder.json().with_current_span(true).with_span_list(false).init(),
    }
    (guard, dropped)
}

fn serve(cli: &Cli) -> ExitCode {
    let (_log, dropped) = init_logging(cli.log_format);
    let (config, server_config) = match config_from(cli) {
        Ok((config, server)) => (AppConfig { log_lines_dropped: Some(dropped), ..config }, server),
        Err(e) => {
            tracing::error!("invalid configuration: {e}");
            return ExitCode::from(2);
        }
    };
    // Named, so that a profile (and scripts/hostile.py) can tell them from the compute pool's.
    let runtime =
        match tokio::runtime::Builder::new_multi_thread().thread_name("csc3d-worker").enable_all().build() {
            Ok(r) => r,
            Err(e) => {
                tracing::error!("cannot start the runtime: {e}");
                return ExitCode::FAILURE;
            }
        };
    runtime.block_on(async {
        let addr = format!("{}:{}", cli.host, cli.port);
        let listener = match tokio::net::TcpListener::bind(&addr).await {
            Ok(l) => l,
            Err(e) => {
                tracing::error!("cannot listen on {addr}: {e}");
                return ExitCode::FAILURE;
            }
        };
        let local = listener.local_addr().map_or(addr, |a| a.to_string());
        tracing::info!(address = %local, "csc3d listening");
        let lifecycle = std::sync::Arc::clone(&config.lifecycle);
        let outcome =
            server::serve(listener, api::app(&config), &server_config, lifecycle, shutdown_signal()).await;
        if outcome.abandoned == 0 {
            tracing::info!("shut down cleanly");
        } else {
            tracing::warn!(abandoned = outcome.abandoned, "shut down with requests still in flight");
        }
        ExitCode::SUCCESS
    })
}

/// Every numeric setting checked against its documented range, so that an operator's typo is a
/// clear message and exit code 2 at start-up rather than a panic or an unbounded allocation later.
fn config_from(cli: &Cli) -> Result<(AppConfig, ServerConfig), String> {
    let max_timeout = api::MAX_REQUEST_TIMEOUT.as_secs_f64();
    let seconds = [
        ("--request-timeout", cli.request_timeout, false),
        ("--header-timeout", cli.header_timeout, false),
        ("--shutdown-delay", cli.shutdown_delay, true),
        ("--shutdown-grace", cli.shutdown_grace, true),
        ("--linger-time", cli.linger_time, true),
    ];
    for (flag, value, zero_allowed) in seconds {
        let low_ok = value > 0.0 || (zero_allowed && value == 0.0);
        if !(value.is_finite() && low_ok && value <= max_timeout) {
            let low = if zero_allowed { "[0" } else { "(0" };
            return Err(format!("{flag} must be a number of seconds in {low}, {max_timeout}], got {value}"));
        }
    }
    if !(1..=api::MAX_BODY_LIMIT).contains(&cli.body_limit) {
        return Err(format!(
            "--body-limit must be 1..={} bytes, got {}",
            api::MAX_BODY_LIMIT,
            cli.body_limit
        ));
    }
    let ranges = [
        ("--max-samples", cli.max_samples, 1, api::MAX_SAMPLES_LIMIT),
        ("--max-waypoints", cli.max_waypoints, 2, api::MAX_WAYPOINTS_LIMIT),
        ("--max-trip-targets", cli.max_trip_targets, 2, api::MAX_TRIP_TARGETS_LIMIT),
        ("--max-table-cells", cli.max_table_cells, 1, api::MAX_TABLE_CELLS_LIMIT),
        ("--compute-threads", cli.compute_threads, 0, api::MAX_COMPUTE_LIMIT),
        ("--compute-queue", cli.compute_queue, 1, api::MAX_COMPUTE_LIMIT),
        ("--plan-queue", cli.plan_queue, 1, api::MAX_COMPUTE_LIMIT),
        ("--max-mission-items", cli.max_mission_items, 2, api::MAX_MISSION_ITEMS_LIMIT),
        ("--max-connections", cli.max_connections, 1, MAX_CONNECTIONS_LIMIT),
        ("--max-header-bytes", cli.max_header_bytes, server::MIN_HEADER_BYTES, MAX_HEADER_BYTES_LIMIT),
    ];
    for (flag, value, lo, hi) in ranges {
        if !(lo..=hi).contains(&value) {
            return Err(format!("{flag} must be {lo}..={hi}, got {value}"));
        }
    }
    if cli.linger_bytes > MAX_LINGER_BYTES {
        return Err(format!("--linger-bytes must be 0..={MAX_LINGER_BYTES}, got {}", cli.linger_bytes));
    }
    let cors_origins = cli
        .cors_origins
        .iter()
        .filter(|o| !o.trim().is_empty())
        .map(|o| HeaderValue::from_str(o.trim()).map_err(|_| format!("invalid CORS origin `{o}`")))
        .collect::<Result<Vec<_>, _>>()?;
    let server = ServerConfig {
        header_timeout: Duration::from_secs_f64(cli.header_timeout),
        max_connections: cli.max_connections,
        max_header_bytes: cli.max_header_bytes,
        shutdown_delay: Duration::from_secs_f64(cli.shutdown_delay),
        shutdown_grace: Duration::from_secs_f64(cli.shutdown_grace),
        linger: server::Linger { time: Duration::from_secs_f64(cli.linger_time), bytes: cli.linger_bytes },
    };
    let app = AppConfig {
        body_limit: cli.body_limit,
        request_timeout: Duration::from_secs_f64(cli.request_timeout),
        cors_origins,
        max_samples: cli.max_samples,
        max_waypoints: cli.max_waypoints,
        max_trip_targets: cli.max_trip_targets,
        max_table_cells: cli.max_table_cells,
        compute_threads: cli.compute_threads,
        compute_queue: cli.compute_queue,
        plan_queue: cli.plan_queue,
        max_mission_items: cli.max_mission_items,
        lifecycle: std::sync::Arc::default(),
        log_probes: cli.log_probes,
        log_lines_dropped: None,
    };
    Ok((app, server))
}

/// Largest `--max-connections` accepted at start-up (each needs a file descriptor).
const MAX_CONNECTIONS_LIMIT: usize = 1_000_000;
/// Largest `--linger-bytes` accepted at start-up: 16 GiB.
const MAX_LINGER_BYTES: u64 = 16 << 30;
/// Largest `--max-header-bytes` accepted at start-up: 16 MiB.
const MAX_HEADER_BYTES_LIMIT: usize = 16 << 20;

/// Resolves on Ctrl-C or SIGTERM; the server then stops accepting and drains in-flight requests.
async fn shutdown_signal() {
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let terminate = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let terminate = std::future::pending::<()>();
    tokio::select! {
        () = ctrl_c => {},
        () = terminate => {},
    }
    tracing::info!("shutdown signal received");
}

/// A minimal HTTP/1.1 GET of `/healthz`: the runtime image has no curl.
fn healthcheck(port: u16) -> ExitCode {
    let addr = SocketAddr::from(([127, 0, 0, 1], port));
    let probe = || -> std::io::Result<bool> {
        let mut stream = TcpStream::connect_timeout(&addr, Duration::from_secs(2))?;
        stream.set_read_timeout(Some(Duration::from_secs(2)))?;
        stream.write_all(b"GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n")?;
        let mut response = String::new();
        stream.read_to_string(&mut response)?;
        Ok(response.starts_with("HTTP/1.1 200"))
    };
    match probe() {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => {
            eprintln!("healthcheck: /healthz did not answer 200");
            ExitCode::FAILURE
        }
        Err(e) => {
            eprintln!("healthcheck: {e}");
            ExitCode::FAILURE
        }
    }
}
