//! Each method's default variant per kind of device, until a tuned profile overrides it: its
//! Medium quality preset, or the nearest class it has (`crate::quality`, chosen on lavapipe's
//! measured front), in the kind's form.
//!
//! lavapipe (a CPU) and a GPU pay for opposite things: on a CPU a workgroup barrier is dear
//! and a scattered load cheap; on a GPU, loads that adjacent invocations issue to adjacent
//! addresses coalesce into one transaction and barriers are cheap. Only the SAT builder has
//! knobs whose cost turns over between the two, so only SSDO-B (and `ssdo sat`) differ:
//!
//! - **CPU**: rows and columns scanned serially, one invocation walking each line, no
//!   barrier at all: the fastest scheme on lavapipe in `cargo xtask bench` (`docs/history/runs.md`).
//! - **GPU** (integrated or discrete): [`SatVariant::coalesced`]: a workgroup per row with its
//!   invocations across x (the Blelloch tile loads element `lid + j * WORKGROUP_SIZE`, so
//!   adjacent invocations read adjacent texels), then columns with one invocation per column
//!   (adjacent invocations again read adjacent texels of a row). A serial row scan on a GPU
//!   has adjacent invocations walking adjacent *rows*: every load of a warp touches a
//!   different row, none coalesce. Chosen by that reasoning; no GPU has measured it yet.
//!
//! SSDO-A's and SSDO-C's knobs (samples, kernel taps, mips) trade work against error the same
//! way on both kinds, so their presets are the same everywhere.

use crate::ssdo_b::BVariant;
use crate::{ColumnPass, Method, SatVariant, ScanAlgorithm, Variant};
use serde::{Deserialize, Serialize};

/// The kind of device a default is chosen for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DeviceKind {
    /// A CPU driver (lavapipe, SwiftShader, WARP): dear barriers, cheap scattered loads.
    Cpu,
    /// A GPU, integrated or discrete (or one whose type the driver does not say): coalesced
    /// loads, cheap barriers.
    Gpu,
}

impl DeviceKind {
    /// Both kinds.
    pub const ALL: [DeviceKind; 2] = [DeviceKind::Cpu, DeviceKind::Gpu];

    /// `cpu` or `gpu`.
    pub fn token(self) -> &'static str {
        match self {
            DeviceKind::Cpu => "cpu",
            DeviceKind::Gpu => "gpu",
        }
    }
}

impl SatVariant {
    /// The coalesced SAT builder for GPUs: Blelloch tiles of 256 texels (128 invocations,
    /// 2 elements each) across each row, serial columns with invocations across x, no bank
    /// padding. The tile is the largest whose tree fits WebGPU's 16 KiB of workgroup memory
    /// with two inputs (256 entries x 16 bytes x 2 = 8 KiB; 512 would need 16 KiB plus the
    /// carries), so the default runs wherever wgpu does.
    pub fn coalesced(self) -> SatVariant {
        SatVariant {
            tile: 256,
            per_invocation: 2,
            scan: ScanAlgorithm::Blelloch,
            padding: crate::BankPadding::None,
            columns: ColumnPass::Serial,
            single_tile: false,
            ..self
        }
    }

    /// The SAT builder `ssdo sat` starts from on a kind of device.
    pub fn default_for(kind: DeviceKind) -> SatVariant {
        match kind {
            DeviceKind::Cpu => SatVariant::default(),
            DeviceKind::Gpu => SatVariant::default().coalesced(),
        }
    }
}

impl BVariant {
    /// [`BVariant::default`] (B's most accurate form, not its default: that is its preset,
    /// [`default_variant`]) with the kind's SAT builder.
    pub fn default_for(kind: DeviceKind) -> BVariant {
        let b = BVariant::default();
        match kind {
            DeviceKind::Cpu => b,
            DeviceKind::Gpu => BVariant {
                sat: b.sat.coalesced(),
                ..b
            },
        }
    }
}

/// A method's default variant on a kind of device: its Medium preset, or the nearest class it
/// has ([`crate::quality::default_quality`]; `None` for the baseline, which has no passes).
pub fn default_variant(method: Method, kind: DeviceKind) -> Option<Variant> {
    let q = crate::quality::default_quality(method)?;
    crate::quality::preset(method, q, kind).map(|p| p.variant)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::DeviceLimits;

    /// Every default fits WebGPU's default limits, so it runs wherever wgpu does.
    #[test]
    fn every_default_fits_webgpu() {
        let webgpu = DeviceLimits::preset("webgpu").expect("the preset");
        for kind in DeviceKind::ALL {
            for m in Method::ALL {
                if let Some(v) = default_variant(m, kind) {
                    assert_eq!(v.check(&webgpu), Ok(()), "{} on {kind:?}", v.name());
                }
            }
            let sat = Variant::Sat(SatVariant::default_for(kind));
            assert_eq!(sat.check(&webgpu), Ok(()), "{}", sat.name());
        }
    }

    #[test]
    fn only_the_sat_builder_differs_between_kinds() {
        let cpu = BVariant::default_for(DeviceKind::Cpu);
        let gpu = BVariant::default_for(DeviceKind::Gpu);
        assert_eq!(cpu, BVariant::default());
        assert_ne!(cpu.sat, gpu.sat);
        assert_eq!(
            BVariant {
                sat: cpu.sat,
                ..gpu
            },
            cpu
        );
        assert_eq!(gpu.sat.scan, ScanAlgorithm::Blelloch);
        assert_eq!(gpu.sat.columns, ColumnPass::Serial);
        for m in [Method::A, Method::C] {
            assert_eq!(
                default_variant(m, DeviceKind::Cpu),
                default_variant(m, DeviceKind::Gpu)
            );
        }
        let (Some(Variant::B(cpu)), Some(Variant::B(gpu))) = (
            default_variant(Method::B, DeviceKind::Cpu),
            default_variant(Method::B, DeviceKind::Gpu),
        ) else {
            panic!("B has a default on both kinds");
        };
        assert_eq!(
            BVariant {
                sat: cpu.sat,
                ..gpu
            },
            cpu
        );
        assert_eq!(gpu.sat, cpu.sat.coalesced());
    }
}
