//! Serving connections so that no client can hold the process: a cap on open connections, a
//! bound on each request head's size and on the time it may take to arrive, and a shutdown that
//! ends within its grace period whatever the clients do.
//!
//! hyper's HTTP/1 connection does the parsing; this module owns the accept loop around it:
//! - at most `max_connections` are served at once; past the cap, new connections wait in the
//!   kernel's accept queue (they are not refused, and open ones keep being served);
//! - a request head must arrive whole within `header_timeout` of the connection opening or of the
//!   previous response, so a slow-header client and an idle keep-alive connection are both closed
//!   then (hyper's header read timeout, which runs while a connection waits for a head);
//! - a head larger than `max_header_bytes` is a 431 and the connection is closed;
//! - a connection answered before its request body was read whole (a 413, 415, 431, a malformed
//!   head) is closed by lingering: its write side shut, what the client still sends read and
//!   discarded within [`Linger`]'s bounds, so that the client reads the answer;
//! - on shutdown, [`Lifecycle::ready`] turns false at once (`/readyz` answers 503), new
//!   connections are still accepted for `shutdown_delay` so that load balancers see the replica
//!   leave, then accepting stops (the connections already in the kernel's accept queue are still
//!   taken and served: closing the listener would reset them), idle connections close (one that
//!   has sent nothing yet gets half a second for its request), in-flight requests finish, and
//!   after `shutdown_grace` whatever is left is dropped and counted;
//! - a connection that wakes itself while being polled (hyper's body channel does, once or twice
//!   a request) is polled again at once rather than rescheduled ([`self_wakes`]).

use std::future::Future;
use std::io::IoSlice;
use std::pin::Pin;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::task::{Context, Poll, ready};
use std::time::Duration;

use axum::Router;

use hyper::server::conn::http1;
use hyper_util::rt::{TokioIo, TokioTimer};
use hyper_util::service::TowerToHyperService;
use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::{Semaphore, watch};
use tokio::task::JoinSet;

pub use crate::lifecycle::{InFlight, Lifecycle};
use crate::problem;
use self_wakes::SelfWakes;

mod self_wakes;

/// Default time a request head may take to arrive, and that an idle keep-alive connection stays open.
pub const DEFAULT_HEADER_TIMEOUT: Duration = Duration::from_secs(10);
/// Default cap on connections served at once.
pub const DEFAULT_MAX_CONNECTIONS: usize = 1024;
/// Default largest request head (request line and headers), bytes.
pub const DEFAULT_MAX_HEADER_BYTES: usize = 32 * 1024;
/// Smallest `max_header_bytes` hyper accepts.
pub const MIN_HEADER_BYTES: usize = 8192;
/// How long a connection that has sent nothing yet is kept once shutdown starts, for a request
/// already on its way.
const FIRST_REQUEST_GRACE: Duration = Duration::from_millis(500);

/// Default time in-flight requests get to finish after shutdown starts.
pub const DEFAULT_SHUTDOWN_GRACE: Duration = Duration::from_secs(10);
/// Default longest lingering close: how long a connection answered before its body was read is
/// still read from (and the bytes discarded) after the answer, so that the client reads it.
pub const DEFAULT_LINGER_TIME: Duration = Duration::from_secs(2);
/// Default most bytes a lingering close reads and discards.
pub const DEFAULT_LINGER_BYTES: u64 = 64 << 20;

/// How connections are served.
#[derive(Debug, Clone)]
pub struct ServerConfig {
    /// Time a request head may take to arrive whole (from the connection's start or the previous
    /// response); also how long an idle keep-alive connection is kept.
    pub header_timeout: Duration,
    /// Connections served at once; more wait to be accepted.
    pub max_connections: usize,
    /// Largest request head, bytes (at least [`MIN_HEADER_BYTES`]); a larger one is a 431.
    pub max_header_bytes: usize,
    /// After the shutdown signal: how long new connections are still accepted (with `/readyz` at
    /// 503) before accepting stops.
    pub shutdown_delay: Duration,
    /// After accepting stops: how long in-flight requests get before the process exits anyway.
    pub shutdown_grace: Duration,
    /// The bounds of a lingering close ([`Linger`]).
    pub linger: Linger,
}

/// A lingering close (RFC 9112, section 9.6): after a response sent before the request's body
/// was read whole (a 413 on the declared length or while reading, a 415, hyper's own 400 and
/// 431), the server half-closes its side and reads and discards what the client still sends,
/// until the client closes, for at most `time` and `bytes`, and only then closes the socket.
///
/// Closing at once would leave the unread bytes in the socket, and the kernel answers them with a
/// reset, which destroys the response before a client that writes its whole body before reading
/// (Python's `http.client`, `requests`, many ground-station libraries) has read it: it sees a
/// broken pipe instead of the problem document. The connection keeps its place under the
/// connection cap while it lingers, and never past the bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Linger {
    /// Longest time spent reading after the response.
    pub time: Duration,
    /// Most bytes read and discarded after the response.
    pub bytes: u64,
}

impl Default for Linger {
    fn default() -> Self {
        Self { time: DEFAULT_LINGER_TIME, bytes: DEFAULT_LINGER_BYTES }
    }
}

impl Default for ServerConfig {
    fn default() -> Self {
        Self {
            header_timeout: DEFAULT_HEADER_TIMEOUT,
            max_connections: DEFAULT_MAX_CONNECTIONS,
            max_header_bytes: DEFAULT_MAX_HEADER_BYTES,
            shutdown_delay: Duration::ZERO,
            shutdown_grace: DEFAULT_SHUTDOWN_GRACE,
            linger: Linger::default(),
        }
    }
}

/// How serving ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Outcome {
    /// Requests still in flight when the grace period ran out (their connections were dropped).
    pub abandoned: usize,
}

/// Serves `app` on `listener` until `shutdown` resolves, then shuts down as the module says.
pub async fn serve(
    listener: TcpListener,
    app: Router,
    config: &ServerConfig,
    lifecycle: Arc<Lifecycle>,
    shutdown: impl Future<Output = ()>,
) -> Outcome {
    let slots = Arc::new(Semaphore::new(config.max_connections));
    let (closing, closing_rx) = watch::channel(false);
    let mut connections = JoinSet::new();
    let mut http = http1::Builder::new();
    http.timer(TokioTimer::new())
        .header_read_timeout(config.header_timeout)
        .max_header_size(config.max_header_bytes.max(MIN_HEADER_BYTES))
        .max_buf_size(config.max_header_bytes.max(MIN_HEADER_BYTES));

    let shutdown = async {
        shutdown.await;
        lifecycle.stop_being_ready();
        tracing::info!(delay_s = config.shutdown_delay.as_secs_f64(), "shutting down: /readyz is 503");
        tokio::time::sleep(config.shutdown_delay).await;
    };
    tokio::pin!(shutdown);
    loop {
        // A slot first: past the cap, connections wait in the accept queue.
        let slot = tokio::select! {
            slot = Arc::clone(&slots).acquire_owned() => slot.expect("the semaphore is never closed"),
            () = &mut shutdown => break,
        };
        let stream = tokio::select! {
            accepted = listener.accept() => match accepted {
                Ok((stream, _)) => stream,
                Err(e) => {
                    // Out of file descriptors, say: wait instead of spinning.
                    tracing::warn!(error = %e, "accept failed");
                    tokio::time::sleep(Duration::from_millis(50)).await;
                    continue;
                }
            },
            () = &mut shutdown => break,
        };
        spawn_connection(
            &mut connections,
            &http,
            stream,
            &app,
            config.linger,
            closing_rx.clone(),
            Some(slot),
        );
        // Reap finished connections so that the set does not grow with the process's age.
        while connections.try_join_next().is_some() {}
    }
    // Connections the kernel completed before accepting stopped are served too: closing the
    // listener would reset them, and their clients may have sent a request already. (Past the
    // cap: the accept queue is bounded by the listen backlog.)
    while let Ok(Ok((stream, _))) = tokio::time::timeout(Duration::ZERO, listener.accept()).await {
        spawn_connection(&mut connections, &http, stream, &app, config.linger, closing_rx.clone(), None);
    }
    drop(listener);
    let _ = closing.send(true);
    let open = connections.len();
    tracing::info!(open, grace_s = config.shutdown_grace.as_secs_f64(), "stopped accepting; draining");
    let drained = tokio::time::timeout(config.shutdown_grace, async {
        while connections.join_next().await.is_some() {}
    })
    .await;
    let abandoned = if drained.is_ok() { 0 } else { lifecycle.in_flight() };
    if drained.is_err() {
        tracing::warn!(
            abandoned,
            connections = connections.len(),
            "grace period over: dropping the connections left"
        );
        connections.abort_all();
    }
    Outcome { abandoned }
}

/// Serves one connection until it ends or, once `closing` turns true, until its request in flight
/// (if any) is answered; `slot` is its place under the connection cap.
fn spawn_connection(
    connections: &mut JoinSet<()>,
    http: &http1::Builder,
    stream: TcpStream,
    app: &Router,
    linger: Linger,
    mut closing: watch::Receiver<bool>,
    slot: Option<tokio::sync::OwnedSemaphorePermit>,
) {
    let _ = stream.set_nodelay(true);
    let io = ServedStream::new(stream, linger);
    let heard = Arc::clone(&io.heard);
    let connection = http.serve_connection(TokioIo::new(io), TowerToHyperService::new(app.clone()));
    let mut connection = SelfWakes::new(connection);
    connections.spawn(async move {
        let _slot = slot;
        tokio::select! {
            _ = &mut connection => return,
            _ = closing.wait_for(|&c| c) => {}
        }
        // hyper closes a connection that has read nothing yet at once on graceful shutdown; one
        // accepted in the last instant may have its request on the way, so it gets a moment.
        let mut waited = Duration::ZERO;
        while !heard.load(Ordering::Relaxed) && waited < FIRST_REQUEST_GRACE {
            tokio::select! {
                _ = &mut connection => return,
                () = tokio::time::sleep(Duration::from_millis(10)) => waited += Duration::from_millis(10),
            }
        }
        // Closes the connection once idle; a request in flight finishes first.
        connection.inner().graceful_shutdown();
        let _ = connection.await;
    });
}

/// A connection's socket as hyper sees it, with two duties of its own.
///
/// Bodiless error responses from hyper itself (a request head it cannot parse is a 400, one over
/// the size limit a 431, a request line too long a 414: no request exists yet, so no handler
/// answers them) are given the problem+json body every other error has. hyper writes such a
/// response as one head with `content-length: 0` and no content type and then closes the
/// connection; every response of the service's own has a content type. So a write that is exactly
/// such a head is replaced, whole, by the head and body of the problem.
///
/// And a connection that ends with a client error it closes (`connection: close` in a 4xx head:
/// the early responses, which the service and the replaced heads mark so) is closed by lingering
/// ([`Linger`]) instead of at once.
struct ServedStream {
    stream: TcpStream,
    /// Whether the client has sent anything yet.
    heard: Arc<AtomicBool>,
    /// The replacement being written, how much of it is out, and the length of the write it
    /// stands for (reported once all of it is out).
    replacing: Option<(Vec<u8>, usize, usize)>,
    linger: Linger,
    closing: Closing,
}

/// How the socket is to be closed when hyper shuts the connection down.
enum Closing {
    /// At once (no early response was sent).
    AtOnce,
    /// By lingering, once the write side is shut.
    Linger,
    /// Lingering: reading and discarding until the client closes, the deadline passes or `left`
    /// more bytes have been read.
    Draining { deadline: Pin<Box<tokio::time::Sleep>>, left: u64 },
}

/// Bytes a lingering close reads at a time (on the stack: a lingering connection holds no buffer).
const DRAIN_CHUNK: usize = 16 * 1024;

/// Whether `head` is the head of a client error after which the connection closes.
fn closes_after_client_error(head: &[u8]) -> bool {
    if !head.starts_with(b"HTTP/1.1 4") {
        return false;
    }
    let end = head.windows(4).position(|w| w == b"\r\n\r\n").unwrap_or(head.len());
    head[..end].windows(19).any(|w| w.eq_ignore_ascii_case(b"\r\nconnection: close"))
}

impl ServedStream {
    fn new(stream: TcpStream, linger: Linger) -> Self {
        Self {
            stream,
            heard: Arc::new(AtomicBool::new(false)),
            replacing: None,
            linger,
            closing: Closing::AtOnce,
        }
    }

    /// Notes an early response about to be written, so that the close lingers.
    fn note_head(&mut self, head: &[u8]) {
        if matches!(self.closing, Closing::AtOnce) && closes_after_client_error(head) {
            self.closing = Closing::Linger;
        }
    }

    /// Writes out the replacement; `Ready(Ok(n))` with the replaced write's length when done.
    fn poll_replacing(&mut self, cx: &mut Context<'_>) -> Poll<std::io::Result<usize>> {
        let Some((bytes, written, stands_for)) = &mut self.replacing else { return Poll::Ready(Ok(0)) };
        while *written < bytes.len() {
            let n = ready!(Pin::new(&mut self.stream).poll_write(cx, &bytes[*written..]))?;
            if n == 0 {
                return Poll::Ready(Err(std::io::ErrorKind::WriteZero.into()));
            }
            *written += n;
        }
        let done = *stands_for;
        self.replacing = None;
        Poll::Ready(Ok(done))
    }
}

/// The problem+json response for hyper's own bodiless `head`, if it is one.
fn problem_for_bare_head(head: &[u8]) -> Option<Vec<u8>> {
    let text = std::str::from_utf8(head).ok()?;
    let status =
        axum::http::StatusCode::from_bytes(text.strip_prefix("HTTP/1.1 ")?.get(..3)?.as_bytes()).ok()?;
    let lower = text.to_ascii_lowercase();
    let bare = text.ends_with("\r\n\r\n")
        && lower.contains("\r\ncontent-length: 0\r\n")
        && !lower.contains("\r\ncontent-type:");
    if !bare {
        return None;
    }
    let body = serde_json::to_string(&problem::head_rejection(status)?).expect("a problem serialises");
    let reason = text.lines().next()?.get(13..).unwrap_or("");
    Some(
        format!(
            "HTTP/1.1 {} {reason}\r\nconnection: close\r\ncontent-type: {}\r\ncontent-length: {}\r\n\r\n{body}",
            status.as_u16(),
            problem::PROBLEM_JSON,
            body.len()
        )
        .into_bytes(),
    )
}

impl AsyncRead for ServedStream {
    fn poll_read(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &mut ReadBuf<'_>,
    ) -> Poll<std::io::Result<()>> {
        let before = buf.filled().len();
        let read = Pin::new(&mut self.stream).poll_read(cx, buf);
        if buf.filled().len() > before && !self.heard.load(Ordering::Relaxed) {
            self.heard.store(true, Ordering::Relaxed);
        }
        read
    }
}

impl AsyncWrite for ServedStream {
    fn poll_write(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &[u8],
    ) -> Poll<std::io::Result<usize>> {
        if self.replacing.is_none() {
            if let Some(problem) = problem_for_bare_head(buf) {
                self.note_head(&problem);
                self.replacing = Some((problem, 0, buf.len()));
            } else {
                self.note_head(buf);
            }
        }
        if self.replacing.is_some() {
            return self.poll_replacing(cx);
        }
        Pin::new(&mut self.stream).poll_write(cx, buf)
    }

    fn poll_write_vectored(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        bufs: &[IoSlice<'_>],
    ) -> Poll<std::io::Result<usize>> {
        // A bare error head comes as one slice; anything else goes straight through (a head
        // first, which is noted).
        if self.replacing.is_some() || (bufs.len() == 1 && problem_for_bare_head(&bufs[0]).is_some()) {
            return self.poll_write(cx, &bufs[0]);
        }
        if let Some(head) = bufs.first() {
            self.note_head(head);
        }
        Pin::new(&mut self.stream).poll_write_vectored(cx, bufs)
    }

    fn is_write_vectored(&self) -> bool {
        self.stream.is_write_vectored()
    }

    fn poll_flush(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<std::io::Result<()>> {
        Pin::new(&mut self.stream).poll_flush(cx)
    }

    /// Shuts the write side; after an early response, then lingers ([`Linger`]) before hyper
    /// drops the socket.
    fn poll_shutdown(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<std::io::Result<()>> {
        let Self { stream, closing, linger, .. } = self.get_mut();
        loop {
            match closing {
                Closing::AtOnce => return Pin::new(stream).poll_shutdown(cx),
                Closing::Linger => {
                    // The FIN goes out after the response; the client reads both.
                    ready!(Pin::new(&mut *stream).poll_shutdown(cx))?;
                    let deadline = Box::pin(tokio::time::sleep(linger.time));
                    *closing = Closing::Draining { deadline, left: linger.bytes };
                }
                Closing::Draining { deadline, left } => {
                    if deadline.as_mut().poll(cx).is_ready() {
                        return Poll::Ready(Ok(()));
                    }
                    // tokio's cooperative budget makes a fast sender yield this task now and then.
                    let mut chunk = [std::mem::MaybeUninit::<u8>::uninit(); DRAIN_CHUNK];
                    loop {
                        let mut buf = ReadBuf::uninit(&mut chunk);
                        match Pin::new(&mut *stream).poll_read(cx, &mut buf) {
                            Poll::Pending => return Poll::Pending,
                            // A reset or an error: nothing is left to protect.
                            Poll::Ready(Err(_)) => return Poll::Ready(Ok(())),
                            Poll::Ready(Ok(())) => {
                                let n = buf.filled().len() as u64;
                                // End of stream: the client has read the response and closed.
                                if n == 0 || n >= *left {
                                    return Poll::Ready(Ok(()));
                                }
                                *left -= n;
                            }
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::problem_for_bare_head;

    #[test]
    fn only_hypers_own_bodiless_error_heads_are_replaced() {
        let bare = b"HTTP/1.1 431 Request Header Fields Too Large\r\nconnection: close\r\ncontent-length: 0\r\ndate: x\r\n\r\n";
        let replaced = String::from_utf8(problem_for_bare_head(bare).unwrap()).unwrap();
        assert!(replaced.starts_with("HTTP/1.1 431 Request Header Fields Too Large\r\n"), "{replaced}");
        assert!(replaced.contains("content-type: application/problem+json"), "{replaced}");
        let body = replaced.split_once("\r\n\r\n").unwrap().1;
        let problem: serde_json::Value = serde_json::from_str(body).unwrap();
        assert_eq!(problem["status"], 431);
        assert!(replaced.contains(&format!("content-length: {}\r\n", body.len())));
        let ours = b"HTTP/1.1 400 Bad Request\r\ncontent-type: application/problem+json\r\ncontent-length: 0\r\n\r\n";
        assert!(problem_for_bare_head(ours).is_none(), "a response of the service's own is left alone");
        assert!(problem_for_bare_head(b"HTTP/1.1 200 OK\r\ncontent-length: 0\r\n\r\n").is_none());
        assert!(problem_for_bare_head(b"HTTP/1.1 404 Not Found\r\ncontent-length: 0\r\n\r\n").is_none());
    }
}
