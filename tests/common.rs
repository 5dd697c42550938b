//! Shared helpers of the integration tests.

use ssdo_wgpu::GpuContext;

/// Environment variable that makes GPU tests fail instead of skipping without an adapter
/// (`cargo xtask test` and CI set it).
pub const REQUIRE: &str = "SSDO_REQUIRE_ADAPTER";

/// The first adapter; `None` (test skipped, with a note) when there is none and
/// `SSDO_REQUIRE_ADAPTER` is unset; a panic when it is set.
pub fn gpu() -> Option<GpuContext> {
    match GpuContext::new(None) {
        Ok(ctx) => Some(ctx),
        Err(e) if std::env::var_os(REQUIRE).is_some() => panic!("{REQUIRE} is set but: {e}"),
        Err(e) => {
            eprintln!("skipping GPU test (set {REQUIRE}=1 to fail instead): {e}");
            None
        }
    }
}
