//! The binary refuses out-of-range settings at start-up: a message naming the setting and exit
//! code 2, never a panic, and never a bound socket.

use std::process::Command;

fn start_with(args: &[&str]) -> (Option<i32>, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_csc3d"))
        .args(args)
        .args(["--host", "127.0.0.1", "--port", "0"])
        .env_remove("RUST_LOG")
        .output()
        .expect("the binary runs");
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn out_of_range_settings_exit_2_with_a_message_naming_them() {
    for (args, named) in [
        (&["--request-timeout", "1e30"][..], "--request-timeout"),
        (&["--request-timeout", "0"], "--request-timeout"),
        (&["--request-timeout", "NaN"], "--request-timeout"),
        (&["--request-timeout", "inf"], "--request-timeout"),
        (&["--max-samples", "18446744073709551615"], "--max-samples"),
        (&["--max-samples", "0"], "--max-samples"),
        (&["--body-limit", "0"], "--body-limit"),
        (&["--body-limit", "18446744073709551615"], "--body-limit"),
    ] {
        let (code, stderr) = start_with(args);
        assert_eq!(code, Some(2), "{args:?}: exit code; stderr: {stderr}");
        assert!(stderr.contains(named), "{args:?}: the message names {named}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: no panic: {stderr}");
    }
}
