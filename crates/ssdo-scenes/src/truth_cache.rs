//! A disk cache of adaptive ground truths ([`ground_truth_adaptive`]).
//!
//! One file per key, `<key>.truth`, where the key is a SHA-256 of everything the result
//! depends on: [`TRACER_VERSION`], the scene's content (every triangle's positions, normals
//! and albedo, the sun and the sky; not its name), the camera, the size, the parameters, the
//! target noise and the sample cap. A file is one JSON header line (format, version, key,
//! size, samples, noise, payload length and SHA-256) followed by the buffers as
//! little-endian `f32`. Files are written to a temporary name and renamed, so a reader never
//! sees half a file; a file that is unreadable, truncated or corrupt is reported as
//! [`CacheOutcome::Rebuilt`] and rendered and written again.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use glam::Vec3;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::camera::Camera;
use crate::ground_truth::{
    AdaptiveTruth, GroundTruth, GroundTruthParams, Progress, TRACER_VERSION, Tracer,
    ground_truth_adaptive,
};
use crate::scene::Scene;

/// The `format` field of every cache file's header.
const FORMAT: &str = "ssdo-truth";
/// The header line must end within this many bytes.
const MAX_HEADER: usize = 4096;
/// `f32` values per pixel: depth, visibility, then six `Vec3` buffers.
const FLOATS_PER_PIXEL: usize = 2 + 6 * 3;

/// How [`TruthCache::get_or_render`] got its truth.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum CacheOutcome {
    /// Loaded from the cache.
    Hit,
    /// Not cached: rendered and written.
    Miss,
    /// A cache file existed but was unusable (`reason` says why): rendered and rewritten.
    Rebuilt {
        /// What was wrong with the file.
        reason: String,
    },
}

/// What can stop [`TruthCache::get_or_render`] (an unusable cache file cannot: it is rebuilt).
#[derive(Debug, thiserror::Error)]
pub enum TruthCacheError {
    /// The cache directory could not be created (checked before rendering).
    #[error("{}: cannot create the truth cache directory: {source}", path.display())]
    CreateDir {
        /// The directory.
        path: PathBuf,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The rendered truth could not be written.
    #[error("{}: cannot write the cached truth: {source}", path.display())]
    Write {
        /// The file being written.
        path: PathBuf,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },
}

/// A directory of cached ground truths.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TruthCache {
    dir: PathBuf,
}

/// The header line of a cache file.
#[derive(Debug, Serialize, Deserialize)]
struct Header {
    format: String,
    tracer_version: u32,
    key: String,
    width: u32,
    height: u32,
    samples: u32,
    noise: f32,
    reached: bool,
    payload_bytes: u64,
    payload_sha256: String,
}

impl TruthCache {
    /// A cache in `dir` (created on first use).
    pub fn new(dir: impl Into<PathBuf>) -> Self {
        TruthCache { dir: dir.into() }
    }

    /// The cache directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The file that holds the truth for `key`.
    pub fn path(&self, key: &str) -> PathBuf {
        self.dir.join(format!("{key}.truth"))
    }

    /// The cached truth for these inputs, or a fresh [`ground_truth_adaptive`] render of
    /// `scene` from `camera` (written to the cache before it is returned).
    #[allow(clippy::too_many_arguments)]
    pub fn get_or_render(
        &self,
        scene: &Scene,
        camera: &Camera,
        width: u32,
        height: u32,
        params: &GroundTruthParams,
        target_noise: f32,
        max_samples: u32,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> Result<(AdaptiveTruth, CacheOutcome), TruthCacheError> {
        std::fs::create_dir_all(&self.dir).map_err(|source| TruthCacheError::CreateDir {
            path: self.dir.clone(),
            source,
        })?;
        let key = cache_key(
            scene,
            camera,
            width,
            height,
            params,
            target_noise,
            max_samples,
        );
        let path = self.path(&key);
        let outcome = match load(&path, &key, width, height) {
            Ok(Some(truth)) => return Ok((truth, CacheOutcome::Hit)),
            Ok(None) => CacheOutcome::Miss,
            Err(reason) => CacheOutcome::Rebuilt { reason },
        };
        let tracer = Tracer::new(scene);
        let truth = ground_truth_adaptive(
            &tracer,
            camera,
            width,
            height,
            params,
            target_noise,
            max_samples,
            progress,
        );
        store(&path, &key, &truth).map_err(|source| TruthCacheError::Write {
            path: path.clone(),
            source,
        })?;
        Ok((truth, outcome))
    }
}

/// SHA-256 of the scene's content: every triangle's positions, normals and albedo (as from
/// [`Scene::triangles`]), the sun's direction and colour, and the sky.
pub fn scene_hash(scene: &Scene) -> [u8; 32] {
    let mut h = Sha256::new();
    h.update(b"ssdo-scene-content\0");
    let triangles = scene.triangles();
    h.update((triangles.len() as u64).to_le_bytes());
    let mut bytes = Vec::with_capacity(21 * 4);
    for t in &triangles {
        bytes.clear();
        for v in t.positions.iter().chain(&t.normals).chain([&t.albedo]) {
            push_vec3(&mut bytes, *v);
        }
        h.update(&bytes);
    }
    bytes.clear();
    push_vec3(&mut bytes, scene.sun.direction);
    push_vec3(&mut bytes, scene.sun.color);
    push_vec3(&mut bytes, scene.sky);
    h.update(&bytes);
    h.finalize().into()
}

/// The cache key (64 hex digits) of everything a cached truth depends on.
pub fn cache_key(
    scene: &Scene,
    camera: &Camera,
    width: u32,
    height: u32,
    params: &GroundTruthParams,
    target_noise: f32,
    max_samples: u32,
) -> String {
    let mut b = Vec::with_capacity(128);
    b.extend_from_slice(b"ssdo-truth-key\0");
    b.extend_from_slice(&TRACER_VERSION.to_le_bytes());
    b.extend_from_slice(&scene_hash(scene));
    for v in [camera.eye, camera.target, camera.up] {
        push_vec3(&mut b, v);
    }
    for f in [camera.fov_y_radians, camera.near, camera.far] {
        b.extend_from_slice(&f.to_le_bytes());
    }
    b.extend_from_slice(&width.to_le_bytes());
    b.extend_from_slice(&height.to_le_bytes());
    b.extend_from_slice(&params.radius.to_le_bytes());
    b.extend_from_slice(&params.seed.to_le_bytes());
    b.push(params.shadowed_sun as u8);
    b.push(params.unbounded_sky_occlusion as u8);
    b.extend_from_slice(&params.samples.to_le_bytes());
    b.extend_from_slice(&target_noise.to_le_bytes());
    b.extend_from_slice(&max_samples.to_le_bytes());
    hex(&Sha256::digest(&b))
}

fn push_vec3(out: &mut Vec<u8>, v: Vec3) {
    for c in v.to_array() {
        out.extend_from_slice(&c.to_le_bytes());
    }
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The buffers of `truth` as little-endian `f32`, in the file's order.
fn payload(truth: &GroundTruth) -> Vec<u8> {
    let n = truth.depth.len();
    let mut out = Vec::with_capacity(n * FLOATS_PER_PIXEL * 4);
    for s in [&truth.depth, &truth.visibility] {
        for f in s {
            out.extend_from_slice(&f.to_le_bytes());
        }
    }
    for buf in vec3_buffers(truth) {
        for v in buf {
            push_vec3(&mut out, *v);
        }
    }
    out
}

fn vec3_buffers(truth: &GroundTruth) -> [&Vec<Vec3>; 6] {
    [
        &truth.normal,
        &truth.albedo,
        &truth.direct,
        &truth.indirect,
        &truth.color,
        &truth.direct_gbuffer,
    ]
}

/// Writes `truth` under `path` via a temporary file in the same directory and a rename.
fn store(path: &Path, key: &str, truth: &AdaptiveTruth) -> std::io::Result<()> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let body = payload(&truth.truth);
    let header = Header {
        format: FORMAT.into(),
        tracer_version: TRACER_VERSION,
        key: key.into(),
        width: truth.truth.width,
        height: truth.truth.height,
        samples: truth.samples,
        noise: truth.noise,
        reached: truth.reached,
        payload_bytes: body.len() as u64,
        payload_sha256: hex(&Sha256::digest(&body)),
    };
    let line = serde_json::to_string(&header).map_err(std::io::Error::other)?;
    let tmp = path.with_file_name(format!(
        ".{key}.truth.tmp-{}-{}",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    let write = || -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(line.as_bytes())?;
        f.write_all(b"\n")?;
        f.write_all(&body)?;
        f.sync_all()?;
        drop(f);
        std::fs::rename(&tmp, path)
    };
    let result = write();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// The truth cached at `path`: `Ok(None)` when there is no file, `Err(reason)` when the file
/// is unreadable or does not hold the truth for `key` at `width` x `height`.
fn load(path: &Path, key: &str, width: u32, height: u32) -> Result<Option<AdaptiveTruth>, String> {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(format!("cannot read {}: {e}", path.display())),
    };
    let end = bytes
        .iter()
        .take(MAX_HEADER)
        .position(|&b| b == b'\n')
        .ok_or_else(|| {
            format!(
                "no header line in the first {} of {} bytes (truncated or not a truth file)",
                MAX_HEADER.min(bytes.len()),
                bytes.len()
            )
        })?;
    let header: Header = serde_json::from_slice(&bytes[..end])
        .map_err(|e| format!("bad header (not a truth file?): {e}"))?;
    if header.format != FORMAT {
        return Err(format!("bad header: format `{}`", header.format));
    }
    if header.tracer_version != TRACER_VERSION {
        return Err(format!(
            "written by tracer version {}, this is version {TRACER_VERSION}",
            header.tracer_version
        ));
    }
    if header.key != key {
        return Err(format!(
            "header key {} does not match the file name",
            header.key
        ));
    }
    if (header.width, header.height) != (width, height) {
        return Err(format!(
            "header size {}x{} does not match {width}x{height}",
            header.width, header.height
        ));
    }
    let body = &bytes[end + 1..];
    let n = width as u64 * height as u64;
    let expected = n * (FLOATS_PER_PIXEL as u64 * 4);
    if header.payload_bytes != expected || body.len() as u64 != expected {
        return Err(format!(
            "truncated or wrong length: {} payload bytes (header says {}), expected {expected}",
            body.len(),
            header.payload_bytes
        ));
    }
    if hex(&Sha256::digest(body)) != header.payload_sha256 {
        return Err("payload checksum mismatch (corrupt file)".into());
    }
    let n = n as usize;
    let mut floats = body
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]));
    let mut scalars = |count: usize| -> Vec<f32> { floats.by_ref().take(count).collect() };
    let depth = scalars(n);
    let visibility = scalars(n);
    let mut vec3s = || -> Vec<Vec3> {
        scalars(3 * n)
            .chunks_exact(3)
            .map(Vec3::from_slice)
            .collect()
    };
    let (normal, albedo, direct, indirect, color, direct_gbuffer) =
        (vec3s(), vec3s(), vec3s(), vec3s(), vec3s(), vec3s());
    Ok(Some(AdaptiveTruth {
        truth: GroundTruth {
            width,
            height,
            depth,
            normal,
            albedo,
            visibility,
            direct,
            indirect,
            color,
            direct_gbuffer,
        },
        samples: header.samples,
        noise: header.noise,
        reached: header.reached,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::temp_dir;
    use std::sync::atomic::AtomicU32;

    const W: u32 = 16;
    const H: u32 = 12;

    fn params() -> GroundTruthParams {
        GroundTruthParams {
            samples: 4,
            radius: 0.5,
            ..Default::default()
        }
    }

    fn get(
        cache: &TruthCache,
        scene: &Scene,
        camera: &Camera,
        params: &GroundTruthParams,
    ) -> (AdaptiveTruth, CacheOutcome) {
        cache
            .get_or_render(scene, camera, W, H, params, 0.05, 32, &|_| {})
            .expect("cache works")
    }

    fn truth_files(dir: &Path) -> Vec<PathBuf> {
        let mut files: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        files.sort();
        files
    }

    #[test]
    fn second_call_hits_with_identical_buffers_and_creates_the_dir() {
        let dir = temp_dir("truth-cache").join("not/yet/there");
        assert!(!dir.exists());
        let cache = TruthCache::new(&dir);
        let scene = crate::builtin("contact").unwrap();
        let rows = AtomicU32::new(0);
        let count = |_: Progress| {
            rows.fetch_add(1, Ordering::Relaxed);
        };
        let p = params();
        let (a, first) = cache
            .get_or_render(&scene, &scene.camera, W, H, &p, 0.05, 32, &count)
            .unwrap();
        assert_eq!(first, CacheOutcome::Miss);
        assert!(dir.is_dir());
        assert!(rows.load(Ordering::Relaxed) >= H, "progress was reported");
        rows.store(0, Ordering::Relaxed);
        let (b, second) = cache
            .get_or_render(&scene, &scene.camera, W, H, &p, 0.05, 32, &count)
            .unwrap();
        assert_eq!(second, CacheOutcome::Hit);
        assert_eq!(rows.load(Ordering::Relaxed), 0, "a hit renders nothing");
        assert_eq!(a, b);
        assert!(a.samples > 4, "the adaptive loop ran: {}", a.samples);
        // Only the final file is left: no temporary files.
        let key = cache_key(&scene, &scene.camera, W, H, &p, 0.05, 32);
        assert_eq!(truth_files(&dir), vec![cache.path(&key)]);
        // The key is content-based: a renamed copy of the scene hits too.
        let mut renamed = scene.clone();
        renamed.name = "another name".into();
        assert_eq!(
            get(&cache, &renamed, &scene.camera, &p).1,
            CacheOutcome::Hit
        );
    }

    #[test]
    fn changed_inputs_miss() {
        let dir = temp_dir("truth-cache-miss");
        let cache = TruthCache::new(&dir);
        let scene = crate::builtin("contact").unwrap();
        let p = params();
        assert_eq!(get(&cache, &scene, &scene.camera, &p).1, CacheOutcome::Miss);
        let radius = GroundTruthParams { radius: 0.6, ..p };
        assert_eq!(
            get(&cache, &scene, &scene.camera, &radius).1,
            CacheOutcome::Miss
        );
        let mut camera = scene.camera;
        camera.eye.x += 0.01;
        assert_eq!(get(&cache, &scene, &camera, &p).1, CacheOutcome::Miss);
        let mut brighter = scene.clone();
        brighter.objects[1].albedo *= 0.9;
        assert_eq!(
            get(&cache, &brighter, &scene.camera, &p).1,
            CacheOutcome::Miss
        );
        let shadowed = GroundTruthParams {
            shadowed_sun: true,
            ..p
        };
        assert_eq!(
            get(&cache, &scene, &scene.camera, &shadowed).1,
            CacheOutcome::Miss
        );
        assert_eq!(truth_files(&dir).len(), 5);
        // And each is a hit the second time.
        assert_eq!(
            get(&cache, &brighter, &scene.camera, &p).1,
            CacheOutcome::Hit
        );
        assert_eq!(get(&cache, &scene, &camera, &p).1, CacheOutcome::Hit);
    }

    #[test]
    fn truncated_garbage_and_corrupt_files_are_rebuilt_with_a_reason() {
        let dir = temp_dir("truth-cache-bad");
        let cache = TruthCache::new(&dir);
        let scene = crate::builtin("contact").unwrap();
        let p = params();
        let (good, _) = get(&cache, &scene, &scene.camera, &p);
        let path = cache.path(&cache_key(&scene, &scene.camera, W, H, &p, 0.05, 32));
        let bytes = std::fs::read(&path).unwrap();

        let expect_rebuilt = |bad: &[u8], mention: &str| {
            std::fs::write(&path, bad).unwrap();
            let (t, outcome) = get(&cache, &scene, &scene.camera, &p);
            match outcome {
                CacheOutcome::Rebuilt { reason } => {
                    assert!(
                        reason.contains(mention),
                        "`{reason}` should mention `{mention}`"
                    )
                }
                other => panic!("expected a rebuild, got {other:?}"),
            }
            assert_eq!(t, good);
            assert_eq!(std::fs::read(&path).unwrap(), bytes, "rewritten");
            assert_eq!(get(&cache, &scene, &scene.camera, &p).1, CacheOutcome::Hit);
        };
        expect_rebuilt(&bytes[..bytes.len() - 7], "truncated");
        expect_rebuilt(&bytes[..bytes.len() / 2], "truncated");
        expect_rebuilt(&bytes[..20], "header");
        expect_rebuilt(b"", "header");
        expect_rebuilt(&[0xAB; 5000], "header");
        expect_rebuilt(b"{\"not\": \"a header\"}\ngarbage", "header");
        let mut flipped = bytes.clone();
        let last = flipped.len() - 1;
        flipped[last] ^= 0x40;
        expect_rebuilt(&flipped, "checksum");
        // A valid file for another key under this key's name.
        let other = GroundTruthParams { seed: 9, ..p };
        get(&cache, &scene, &scene.camera, &other);
        let other_path = cache.path(&cache_key(&scene, &scene.camera, W, H, &other, 0.05, 32));
        let other_bytes = std::fs::read(other_path).unwrap();
        expect_rebuilt(&other_bytes, "key");
        // A version from another tracer.
        let text =
            String::from_utf8_lossy(&bytes[..bytes.iter().position(|&b| b == b'\n').unwrap()])
                .replace(
                    &format!("\"tracer_version\":{TRACER_VERSION}"),
                    "\"tracer_version\":1",
                );
        let mut old = text.into_bytes();
        old.extend_from_slice(&bytes[old.len()..]);
        expect_rebuilt(&old, "version");
    }

    #[test]
    fn an_uncreatable_dir_is_an_error() {
        let file = temp_dir("truth-cache-file").join("a-file");
        std::fs::write(&file, "x").unwrap();
        let cache = TruthCache::new(file.join("sub"));
        let scene = crate::builtin("contact").unwrap();
        let err = cache
            .get_or_render(&scene, &scene.camera, W, H, &params(), 0.05, 32, &|_| {})
            .unwrap_err();
        assert!(matches!(err, TruthCacheError::CreateDir { .. }), "{err}");
    }
}
