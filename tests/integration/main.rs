//! Integration tests, one binary (as zero2prod does): solver against the oracle and its invariants,
//! and the HTTP service driven in-process and over a real socket.

mod common;
mod solver_reference;
