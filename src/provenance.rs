//! Which rheo produced a result: the crate version and the git commit it was built from.

/// The crate version.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The git commit the binary was built from (12 hex digits), or "unknown" outside a checkout.
pub const GIT_HASH: &str = env!("RHEO_GIT_HASH");

/// "0.1.0 (git 0123456789ab)".
pub fn describe() -> String {
    format!("{VERSION} (git {GIT_HASH})")
}
