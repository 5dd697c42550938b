//! What the G-buffer raster pass takes: flat triangles and one frame's camera and lights, as
//! plain arrays (the scenes crate builds them; an engine may build its own).

use crate::settings::FrameInfo;
use crate::uniforms::RasterParams;

/// Flat buffers ready for a GPU raster pass: per-vertex attributes and a `u32` index list.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MeshData {
    /// Vertex positions.
    pub positions: Vec<[f32; 3]>,
    /// Unit vertex normals.
    pub normals: Vec<[f32; 3]>,
    /// Linear-RGB albedo per vertex.
    pub albedo: Vec<[f32; 3]>,
    /// Triangle list indices (three per triangle, counter-clockwise).
    pub indices: Vec<u32>,
}

impl MeshData {
    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }
}

/// The camera and lights of one frame, for the raster pass and for the methods.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneFrame {
    /// The raster pass's uniforms.
    pub raster: RasterParams,
    /// What the methods need (projection, view-space light, sky).
    pub info: FrameInfo,
}

impl SceneFrame {
    /// The sky colour the raster pass clears to.
    pub fn sky(&self) -> [f32; 3] {
        self.info.sky_color
    }
}
