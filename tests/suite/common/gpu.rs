//! The one way GPU tests open an adapter: any adapter wgpu finds (lavapipe will do, as
//! `--backend gpu` takes it), or a loud skip.
//!
//! Without an adapter the test returns early and a line
//! `SKIPPED (no GPU adapter): <test>: <why>` goes straight to the terminal's stderr, past
//! libtest's output capture, so it shows in `cargo test`'s output beside the `... ok` of
//! the test that did not run. With `TCVT_REQUIRE_GPU=1` (CI, after installing lavapipe) it
//! panics instead.

use std::io::Write;
use tcvt::gpu::GpuContext;

/// The environment variable that turns a skip into a failure.
pub const REQUIRE_GPU: &str = "TCVT_REQUIRE_GPU";

/// A device on the best adapter there is, or `None` after the SKIPPED line.
pub fn context_or_skip(test: &str) -> Option<GpuContext> {
    match GpuContext::new() {
        Ok(c) => Some(c),
        Err(e) => {
            skip(test, &e.to_string());
            None
        }
    }
}

/// Say loudly that `test` did not run, or fail when [`REQUIRE_GPU`] is `1`.
pub fn skip(test: &str, why: &str) {
    if std::env::var(REQUIRE_GPU).as_deref() == Ok("1") {
        panic!("{test}: {REQUIRE_GPU}=1 but no GPU adapter: {why}");
    }
    let line = format!("SKIPPED (no GPU adapter): {test}: {why}; set {REQUIRE_GPU}=1 to make this a failure");
    // libtest captures eprintln!; a fresh handle on the process's stderr is not captured.
    match std::fs::OpenOptions::new().write(true).open("/dev/stderr") {
        Ok(mut f) => {
            let _ = writeln!(f, "\n*** {line} ***");
        }
        Err(_) => eprintln!("\n*** {line} ***"),
    }
}
