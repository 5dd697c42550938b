//! Every GPU test of the workspace, in one binary: each module's `tests()` declares its tests
//! with what they need and where they are known to fail (`harness.rs` says how they run), and
//! each runs on every adapter here, named with it:
//! `cargo test -p ssdo-tests --test gpu -- --list` lists them, `-- sat_props` runs a module.

// A test function left out of its module's `tests()` would never run: deny that.
#![deny(dead_code)]

mod harness;

mod bad_values;
mod cases;
mod external;
mod features;
mod gbuffer;
mod limits;
mod plan;
mod profile;
mod raster;
mod sat;
mod sat_props;
mod shader_path;
mod sky_boundary;
mod ssdo_a;
mod ssdo_b;
mod ssdo_c;

fn main() {
    harness::main(
        vec![
            // The longest first, so the other tests fill the other threads beside it.
            ("limits", limits::tests()),
            ("cases", cases::tests()),
            ("ssdo_c", ssdo_c::tests()),
            ("sat_props", sat_props::tests()),
            ("ssdo_b", ssdo_b::tests()),
            ("bad_values", bad_values::tests()),
            ("ssdo_a", ssdo_a::tests()),
            ("plan", plan::tests()),
            ("sat", sat::tests()),
            ("external", external::tests()),
            ("features", features::tests()),
            ("gbuffer", gbuffer::tests()),
            ("profile", profile::tests()),
            ("raster", raster::tests()),
            ("shader_path", shader_path::tests()),
            ("sky_boundary", sky_boundary::tests()),
        ],
        &[("limits", limits::child)],
    );
}
