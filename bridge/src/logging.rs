//! Logging set-up for the binary and the tests.

use tracing_subscriber::EnvFilter;

/// Installs a `tracing` subscriber writing to stderr at `level`
/// (`RUST_LOG`, when set, wins). Calling it twice is harmless.
pub fn init(level: &str) {
    let filter = EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new(level));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_target(true)
        .try_init();
}
