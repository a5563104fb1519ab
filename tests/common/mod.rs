//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// The workspace root (the folder holding `scripts/` and `aircraft/`).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("bridge/ has a parent")
        .to_path_buf()
}

/// A scripted flight of ours, by file name.
pub fn script(name: &str) -> PathBuf {
    workspace_root().join("scripts").join(name)
}
