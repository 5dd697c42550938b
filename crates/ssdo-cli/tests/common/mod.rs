//! What the CLI's test binaries share: the built `ssdo` and the adapter rule.
// Each test binary compiles this module on its own and uses only some of it.
#![allow(dead_code)]

use assert_cmd::Command;
use assert_cmd::cargo::cargo_bin_cmd;

/// The built `ssdo`, with Mesa's runtime folder set.
pub fn ssdo() -> Command {
    let mut c = cargo_bin_cmd!("ssdo");
    c.env("XDG_RUNTIME_DIR", std::env::temp_dir());
    c
}

/// Whether `ssdo adapters` finds an adapter; with `SSDO_REQUIRE_ADAPTER` set (CI, `cargo
/// xtask test`) a missing one fails the test instead of skipping it.
pub fn has_adapter() -> bool {
    let ok = ssdo()
        .arg("adapters")
        .output()
        .expect("ssdo runs")
        .status
        .success();
    if !ok && std::env::var_os("SSDO_REQUIRE_ADAPTER").is_some() {
        panic!("SSDO_REQUIRE_ADAPTER is set but `ssdo adapters` found none");
    }
    ok
}
