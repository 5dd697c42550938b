//! Device limits as a plain struct: filled from a real adapter at run time, or from a named
//! preset for offline code generation.

use serde::{Deserialize, Serialize};

/// What a device allows, in the terms the variant constraints need.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct DeviceLimits {
    /// Where these limits came from: a preset name or the adapter's name.
    pub source: String,
    /// `max_compute_invocations_per_workgroup`.
    pub max_invocations_per_workgroup: u32,
    /// `max_compute_workgroup_size_x`.
    pub max_workgroup_size_x: u32,
    /// `max_compute_workgroup_storage_size`, in bytes.
    pub max_workgroup_storage_bytes: u32,
    /// `max_compute_workgroups_per_dimension`.
    pub max_workgroups_per_dimension: u32,
    /// `max_texture_dimension_2d`.
    pub max_texture_dimension_2d: u32,
    /// `max_storage_buffer_binding_size`, in bytes.
    pub max_storage_buffer_binding_size: u64,
    /// `max_buffer_size`, in bytes.
    pub max_buffer_size: u64,
    /// `max_storage_buffers_per_shader_stage`.
    pub max_storage_buffers_per_shader_stage: u32,
    /// Whether subgroup operations in compute shaders are available (wgpu `Features::SUBGROUP`).
    pub subgroups: bool,
    /// Whether timestamp queries are available.
    pub timestamps: bool,
}

/// lavapipe's `max_storage_buffers_per_shader_stage` as wgpu reports it here (`ssdo adapters`).
pub const LAVAPIPE_STORAGE_BUFFERS: u32 = 32;

/// The named presets, for `--limits NAME`.
pub const PRESET_NAMES: &[&str] = &["webgpu", "lavapipe", "desktop"];

impl DeviceLimits {
    /// The WebGPU specification's default limits: what every conforming device offers.
    pub fn webgpu() -> Self {
        DeviceLimits {
            source: "preset webgpu".into(),
            max_invocations_per_workgroup: 256,
            max_workgroup_size_x: 256,
            max_workgroup_storage_bytes: 16 << 10,
            max_workgroups_per_dimension: 65535,
            max_texture_dimension_2d: 8192,
            max_storage_buffer_binding_size: 128 << 20,
            max_buffer_size: 256 << 20,
            max_storage_buffers_per_shader_stage: 8,
            subgroups: false,
            timestamps: false,
        }
    }

    /// Mesa lavapipe as measured on this project's machines (Vulkan 1.3, llvmpipe).
    pub fn lavapipe() -> Self {
        DeviceLimits {
            source: "preset lavapipe".into(),
            max_invocations_per_workgroup: 1024,
            max_workgroup_size_x: 1024,
            max_workgroup_storage_bytes: 32 << 10,
            max_workgroups_per_dimension: 65535,
            max_texture_dimension_2d: 16384,
            // As wgpu reports it here (`ssdo adapters`): 128 MiB, not the 2 GiB of a buffer.
            max_storage_buffer_binding_size: 128 << 20,
            max_buffer_size: (1 << 31) - 1,
            max_storage_buffers_per_shader_stage: LAVAPIPE_STORAGE_BUFFERS,
            subgroups: true,
            timestamps: true,
        }
    }

    /// A typical current desktop GPU (Vulkan on NVIDIA/AMD): 48 KiB or more of workgroup memory.
    pub fn desktop() -> Self {
        DeviceLimits {
            source: "preset desktop".into(),
            max_invocations_per_workgroup: 1024,
            max_workgroup_size_x: 1024,
            max_workgroup_storage_bytes: 48 << 10,
            max_workgroups_per_dimension: 65535,
            max_texture_dimension_2d: 32768,
            max_storage_buffer_binding_size: (1 << 32) - 1,
            max_buffer_size: 1 << 40,
            // Conservative: desktop Vulkan drivers report far more, and no variant needs over 10.
            max_storage_buffers_per_shader_stage: 64,
            subgroups: true,
            timestamps: true,
        }
    }

    /// A preset by name; the error lists the valid names.
    pub fn preset(name: &str) -> Result<Self, String> {
        match name {
            "webgpu" => Ok(Self::webgpu()),
            "lavapipe" => Ok(Self::lavapipe()),
            "desktop" => Ok(Self::desktop()),
            other => Err(format!(
                "unknown limits preset `{other}`; valid presets: {}",
                PRESET_NAMES.join(", ")
            )),
        }
    }

    /// Whether this device offers at least every limit and feature `narrower` does (its
    /// `source` aside). Every field is named, so a new limit cannot be left out.
    pub fn covers(&self, narrower: &DeviceLimits) -> bool {
        let DeviceLimits {
            source: _,
            max_invocations_per_workgroup,
            max_workgroup_size_x,
            max_workgroup_storage_bytes,
            max_workgroups_per_dimension,
            max_texture_dimension_2d,
            max_storage_buffer_binding_size,
            max_buffer_size,
            max_storage_buffers_per_shader_stage,
            subgroups,
            timestamps,
        } = narrower;
        self.max_invocations_per_workgroup >= *max_invocations_per_workgroup
            && self.max_workgroup_size_x >= *max_workgroup_size_x
            && self.max_workgroup_storage_bytes >= *max_workgroup_storage_bytes
            && self.max_workgroups_per_dimension >= *max_workgroups_per_dimension
            && self.max_texture_dimension_2d >= *max_texture_dimension_2d
            && self.max_storage_buffer_binding_size >= *max_storage_buffer_binding_size
            && self.max_buffer_size >= *max_buffer_size
            && self.max_storage_buffers_per_shader_stage >= *max_storage_buffers_per_shader_stage
            && (self.subgroups || !subgroups)
            && (self.timestamps || !timestamps)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_preset_covers_those_before_it_and_not_those_after() {
        let presets: Vec<DeviceLimits> = PRESET_NAMES
            .iter()
            .map(|n| DeviceLimits::preset(n).unwrap())
            .collect();
        for (i, p) in presets.iter().enumerate() {
            for (j, q) in presets.iter().enumerate() {
                assert_eq!(p.covers(q), i >= j, "{} covers {}", p.source, q.source);
            }
        }
        // One feature or one limit more is enough not to be covered.
        let webgpu = DeviceLimits::webgpu();
        let mut more = webgpu.clone();
        more.timestamps = true;
        assert!(more.covers(&webgpu) && !webgpu.covers(&more));
        let mut more = webgpu.clone();
        more.max_buffer_size += 1;
        assert!(more.covers(&webgpu) && !webgpu.covers(&more));
    }
}
