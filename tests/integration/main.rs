//! Integration tests, one binary (as zero2prod does): the solver against the oracle, its
//! invariants and degenerate cases, and the HTTP service driven in-process and over a socket.

mod cli_settings;
mod common;
mod docs_links;
mod exports;
mod flight_data;
mod http_errors;
mod http_missions;
mod http_ops;
mod http_plan;
mod http_socket;
mod layout;
mod limits;
mod readme;
mod reference;
mod rng;
mod solver_degenerate;
mod solver_dubins;
mod solver_properties;
mod solver_reference;
mod solver_roots;
mod solver_translation;
mod solver_verifier;
mod trips;
mod viewer;
mod wind;
mod wind_missions;
