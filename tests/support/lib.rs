//! Helpers shared by the workspace-level end-to-end tests in `tests/`.

use std::path::PathBuf;

/// Path of the built `skinbot` binary, building it first if needed.
///
/// Integration tests of the root package cannot use `CARGO_BIN_EXE_*` for a binary that lives in
/// another package, so this asks cargo to build it once and returns `target/<profile>/skinbot`.
pub fn skinbot_bin() -> PathBuf {
    static BUILT: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    BUILT
        .get_or_init(|| {
            let root = workspace_root();
            let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
            let status = std::process::Command::new(cargo)
                .args(["build", "--quiet", "-p", "skinbot-cli", "--bin", "skinbot"])
                .current_dir(&root)
                .status()
                .expect("cargo build could not start");
            assert!(status.success(), "building the skinbot binary failed");
            let target = std::env::var_os("CARGO_TARGET_DIR")
                .map(PathBuf::from)
                .unwrap_or_else(|| root.join("target"));
            target
                .join("debug")
                .join(format!("skinbot{}", std::env::consts::EXE_SUFFIX))
        })
        .clone()
}

/// The workspace root (where the root `Cargo.toml` is).
pub fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}
