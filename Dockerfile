# syntax=docker/dockerfile:1
# csc3d: multi-stage build. The dependency layer is cached by cargo-chef, so a source change
# rebuilds only the crate itself; the runtime image is distroless (no shell, no curl) and runs
# as a numeric non-root user. The health check is the binary's own `healthcheck` subcommand.

FROM rust:1.95-slim-bookworm AS chef
RUN cargo install cargo-chef --locked --version 0.1.78
WORKDIR /app

FROM chef AS planner
COPY . .
RUN cargo chef prepare --recipe-path recipe.json

FROM chef AS builder
COPY --from=planner /app/recipe.json recipe.json
RUN cargo chef cook --release --locked --recipe-path recipe.json
COPY . .
RUN cargo build --release --locked --bin csc3d

FROM gcr.io/distroless/cc-debian12:nonroot AS runtime
COPY --from=builder /app/target/release/csc3d /usr/local/bin/csc3d
USER 65532:65532
ENV HOST=0.0.0.0 \
    PORT=8080 \
    LOG_FORMAT=json
EXPOSE 8080
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
    CMD ["/usr/local/bin/csc3d", "healthcheck"]
ENTRYPOINT ["/usr/local/bin/csc3d"]
