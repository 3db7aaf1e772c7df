//! The `csc3d` binary: configuration, logging, serving with graceful shutdown, and the `openapi`
//! and `healthcheck` subcommands.

use std::io::{IsTerminal, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::process::ExitCode;
use std::time::Duration;

use axum::http::HeaderValue;
use clap::{Parser, Subcommand, ValueEnum};
use csc3d::api::{self, AppConfig};
use tracing_subscriber::EnvFilter;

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
    /// Largest number of cells (n x n) in one table.
    #[arg(long, env = "MAX_TABLE_CELLS", default_value_t = api::DEFAULT_MAX_TABLE_CELLS)]
    max_table_cells: usize,
    /// Compute threads for routes and tables; 0 means one per core.
    #[arg(long, env = "COMPUTE_THREADS", default_value_t = 0)]
    compute_threads: usize,
    /// Compute jobs (routes, tables) queued or running at once; past it, requests get a 503 with
    /// Retry-After.
    #[arg(long, env = "COMPUTE_QUEUE", default_value_t = api::DEFAULT_COMPUTE_QUEUE)]
    compute_queue: usize,
    /// Largest number of waypoints in one mission file (?format=qgc or wpl).
    #[arg(long, env = "MAX_MISSION_ITEMS", default_value_t = api::DEFAULT_MAX_MISSION_ITEMS)]
    max_mission_items: usize,
    /// Browser origins allowed by CORS, comma-separated (e.g. `https://gcs.example.org`). None by default.
    #[arg(long, env = "CORS_ORIGINS", value_delimiter = ',')]
    cors_origins: Vec<String>,
    /// Log line format on stderr.
    #[arg(long, env = "LOG_FORMAT", value_enum, default_value_t = LogFormat::Text)]
    log_format: LogFormat,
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

fn init_logging(format: LogFormat) {
    let filter = EnvFilter::try_from_env("RUST_LOG").unwrap_or_else(|_| EnvFilter::new("info"));
    let builder = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(std::io::stderr().is_terminal());
    match format {
        LogFormat::Text => builder.init(),
        LogFormat::Json => builder.json().with_current_span(true).with_span_list(false).init(),
    }
}

fn serve(cli: &Cli) -> ExitCode {
    init_logging(cli.log_format);
    let config = match config_from(cli) {
        Ok(c) => c,
        Err(e) => {
            tracing::error!("invalid configuration: {e}");
            return ExitCode::from(2);
        }
    };
    let runtime = match tokio::runtime::Builder::new_multi_thread().enable_all().build() {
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
        match axum::serve(listener, api::app(&config)).with_graceful_shutdown(shutdown_signal()).await {
            Ok(()) => {
                tracing::info!("shut down cleanly");
                ExitCode::SUCCESS
            }
            Err(e) => {
                tracing::error!("server error: {e}");
                ExitCode::FAILURE
            }
        }
    })
}

/// Every numeric setting checked against its documented range, so that an operator's typo is a
/// clear message and exit code 2 at start-up rather than a panic or an unbounded allocation later.
fn config_from(cli: &Cli) -> Result<AppConfig, String> {
    let max_timeout = api::MAX_REQUEST_TIMEOUT.as_secs_f64();
    if !(cli.request_timeout.is_finite() && cli.request_timeout > 0.0 && cli.request_timeout <= max_timeout) {
        return Err(format!(
            "--request-timeout must be a number of seconds in (0, {max_timeout}], got {}",
            cli.request_timeout
        ));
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
        ("--max-table-cells", cli.max_table_cells, 1, api::MAX_TABLE_CELLS_LIMIT),
        ("--compute-threads", cli.compute_threads, 0, api::MAX_COMPUTE_LIMIT),
        ("--compute-queue", cli.compute_queue, 1, api::MAX_COMPUTE_LIMIT),
        ("--max-mission-items", cli.max_mission_items, 2, api::MAX_MISSION_ITEMS_LIMIT),
    ];
    for (flag, value, lo, hi) in ranges {
        if !(lo..=hi).contains(&value) {
            return Err(format!("{flag} must be {lo}..={hi}, got {value}"));
        }
    }
    let cors_origins = cli
        .cors_origins
        .iter()
        .filter(|o| !o.trim().is_empty())
        .map(|o| HeaderValue::from_str(o.trim()).map_err(|_| format!("invalid CORS origin `{o}`")))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(AppConfig {
        body_limit: cli.body_limit,
        request_timeout: Duration::from_secs_f64(cli.request_timeout),
        cors_origins,
        max_samples: cli.max_samples,
        max_waypoints: cli.max_waypoints,
        max_table_cells: cli.max_table_cells,
        compute_threads: cli.compute_threads,
        compute_queue: cli.compute_queue,
        max_mission_items: cli.max_mission_items,
    })
}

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
    tracing::info!("shutdown signal received; draining in-flight requests");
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
