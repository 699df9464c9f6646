//! Helpers shared by the end-to-end tests of the `kinrel` binary: the paths of the bundled
//! examples and of the test data, running the binary and reading its exit status, stderr and JSON
//! output, temporary folders, and the size of a PNG figure.
//!
//! Each test binary compiles its own copy of this module (`mod common;`) and calls only some of
//! the helpers, so the ones a binary leaves unused must not warn.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

/// A file of the workspace's `examples/` folder.
pub fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples").join(name)
}

/// A file of this crate's `tests/data/` folder.
pub fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(name)
}

/// Runs the built binary with `args` and the extra environment variables `env`.
pub fn kinrel_env(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_kinrel"));
    c.args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("the binary runs")
}

/// Runs the built binary with `args`.
pub fn kinrel(args: &[&str]) -> Output {
    kinrel_env(args, &[])
}

/// Runs `args` and expects success (stderr in the message otherwise).
pub fn ok(args: &[&str]) -> Output {
    let out = kinrel(args);
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    out
}

/// Runs `args` with the environment `env`, expects success and one JSON document on stdout.
pub fn json_env(args: &[&str], env: &[(&str, &str)]) -> Value {
    let out = kinrel_env(args, env);
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("one JSON document")
}

/// Runs `args`, expects success and one JSON document on stdout.
pub fn json(args: &[&str]) -> Value {
    json_env(args, &[])
}

/// Runs `args`, expects a non-zero exit, no panic, and every needle in stderr.
pub fn fails_with(args: &[&str], needles: &[&str]) {
    let out = kinrel(args);
    assert!(!out.status.success(), "{args:?} should fail");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: `{n}` missing from: {err}");
    }
}

/// The numbers of a JSON list.
pub fn numbers(v: &Value) -> Vec<f64> {
    v.as_array().expect("a list").iter().map(|x| x.as_f64().expect("a number")).collect()
}

/// A fresh, empty temporary folder for one test, named after the test binary (the crate name
/// cargo compiles it as) and the process, so concurrent test binaries do not share it.
pub fn tmp(test: &str) -> PathBuf {
    let binary = env!("CARGO_CRATE_NAME").replace('_', "-");
    let d = std::env::temp_dir().join(format!("kinrel-{binary}-{}-{test}", std::process::id()));
    if d.exists() {
        std::fs::remove_dir_all(&d).unwrap();
    }
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The width and height in a PNG's IHDR chunk (PNG specification §11.2.2).
pub fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    assert_eq!(&bytes[12..16], b"IHDR");
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    (w, h)
}
