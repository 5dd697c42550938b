//! Scenes for the SSDO toolkit: a scene model, built-in procedural scenes, OBJ and TOML
//! scene loading, and a CPU ray tracer that produces the ground truth SSDO approximates.
//!
//! ```
//! let scene = ssdo_scenes::builtin(ssdo_scenes::DEFAULT_SCENE).unwrap();
//! let gt = ssdo_scenes::ground_truth(&scene, 16, 9, &ssdo_scenes::GroundTruthParams {
//!     samples: 4,
//!     ..Default::default()
//! });
//! assert!(gt.hit_count() > 0);
//! ```

#![warn(missing_docs)]

pub mod aabb;
pub mod builtin;
pub mod bvh;
pub mod camera;
pub mod catalog;
pub mod error;
pub mod gltf_file;
pub mod ground_truth;
pub mod mesh;
pub mod obj;
pub mod sampling;
pub mod scene;
pub mod scene_file;
pub mod shapes;
pub mod truth_cache;

pub use aabb::Aabb;
pub use builtin::{BUILTIN_NAMES, DEFAULT_SCENE, builtin};
pub use bvh::{Bvh, Hit, Ray};
pub use camera::Camera;
pub use catalog::{CATALOG, CatalogEntry, Split, View, views};
pub use error::{ObjErrorKind, SceneError};
pub use gltf_file::{GltfScene, load_gltf, load_gltf_scene, parse_gltf, parse_gltf_scene};
pub use ground_truth::{
    AdaptiveTruth, DEFAULT_TARGET_NOISE, Progress, TRACER_VERSION, ground_truth_adaptive,
    visibility_noise,
};
pub use ground_truth::{
    GroundTruth, GroundTruthParams, HemisphereResult, SurfaceHit, Tracer, ground_truth, to_srgb8,
};
pub use mesh::{Mesh, Triangle};
pub use obj::{LoadStats, load_obj, parse_obj};
pub use scene::{
    DEFAULT_RADIUS_FRACTION, DirectionalLight, GROUND_EXTENT, Object, ReachSource, Scene,
};
pub use scene_file::{load_scene, load_scene_with_stats, scene_from_spec};
pub use ssdo_core::{MeshData, SceneFrame};
pub use truth_cache::{CacheOutcome, TruthCache, TruthCacheError};

#[cfg(test)]
pub(crate) mod test_util {
    use std::path::PathBuf;
    use std::sync::atomic::{AtomicUsize, Ordering};

    static COUNTER: AtomicUsize = AtomicUsize::new(0);

    /// A fresh, unique directory under the system temp dir.
    pub fn temp_dir(tag: &str) -> PathBuf {
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos())
            .unwrap_or(0);
        let dir = std::env::temp_dir().join(format!(
            "ssdo-scenes-{}-{nanos}-{n}-{tag}",
            std::process::id()
        ));
        std::fs::create_dir_all(&dir).expect("create temp dir");
        dir
    }

    /// Writes `text` to `name` inside a fresh temp dir and returns the file's path.
    pub fn temp_file(name: &str, text: &str) -> PathBuf {
        let path = temp_dir(name).join(name);
        std::fs::write(&path, text).expect("write temp file");
        path
    }
}
