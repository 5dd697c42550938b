//! ssdo-wgpu
