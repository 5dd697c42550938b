//! Scene files: a bare `.obj`, a glTF 2.0 `.gltf` / `.glb` (`gltf_file`; its first perspective
//! camera is the scene's camera, otherwise the bounds are framed), or a small TOML file naming
//! a mesh plus camera and lights. A bare `.obj` is framed automatically (`Camera::frame`).
//!
//! ```toml
//! mesh = "bunny.obj"          # relative to this file
//! name = "bunny"              # optional, defaults to the file stem
//! albedo = [0.75, 0.75, 0.75] # optional, linear RGB
//! sky = [0.3, 0.38, 0.5]      # optional, linear RGB radiance
//! ground = true               # optional: add a floor quad under the mesh
//! ground_albedo = [0.6, 0.6, 0.6]
//! radius = 0.25              # optional: occlusion radius to judge it with (finite, > 0)
//!
//! [camera]                    # optional; missing fields come from framing the bounds
//! eye = [3.0, 2.0, 4.0]
//! target = [0.0, 0.5, 0.0]
//! up = [0.0, 1.0, 0.0]
//! fov_deg = 45.0
//! near = 0.05
//! far = 50.0
//!
//! [sun]                       # optional
//! direction = [0.4, 1.0, 0.3] # towards the light; normalised on load
//! color = [3.0, 2.9, 2.7]
//! ```

use std::path::Path;

use glam::Vec3;
use serde::Deserialize;

use crate::aabb::Aabb;
use crate::builtin::{BUILTIN_NAMES, builtin};
use crate::camera::{Camera, DEFAULT_FOV_Y_RADIANS};
use crate::error::SceneError;
use crate::obj::{LoadStats, load_obj};
use crate::scene::{DirectionalLight, Object, Scene};
use crate::shapes::quad;

/// Albedo given to loaded meshes when the scene file names none.
pub const DEFAULT_ALBEDO: Vec3 = Vec3::splat(0.75);
/// Sky colour for loaded scenes when the scene file names none.
pub const DEFAULT_SKY: Vec3 = Vec3::new(0.3, 0.38, 0.5);
/// Sun colour for loaded scenes when the scene file names none.
pub const DEFAULT_SUN_COLOR: Vec3 = Vec3::new(3.0, 2.9, 2.7);
/// Un-normalised direction towards the sun for loaded scenes when the file names none.
pub const DEFAULT_SUN_DIRECTION: Vec3 = Vec3::new(0.4, 1.0, 0.3);

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    mesh: String,
    name: Option<String>,
    albedo: Option<[f32; 3]>,
    sky: Option<[f32; 3]>,
    ground: Option<bool>,
    ground_albedo: Option<[f32; 3]>,
    radius: Option<f32>,
    camera: Option<CameraSection>,
    sun: Option<SunSection>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraSection {
    eye: Option<[f32; 3]>,
    target: Option<[f32; 3]>,
    up: Option<[f32; 3]>,
    fov_deg: Option<f32>,
    near: Option<f32>,
    far: Option<f32>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct SunSection {
    direction: Option<[f32; 3]>,
    color: Option<[f32; 3]>,
}

/// Loads a `.obj`, `.gltf`, `.glb` or `.toml` scene file (see the module docs); the result is
/// validated.
pub fn load_scene(path: impl AsRef<Path>) -> Result<Scene, SceneError> {
    load_scene_with_stats(path).map(|(scene, _)| scene)
}

/// Like [`load_scene`], also returning the mesh loader's statistics.
pub fn load_scene_with_stats(path: impl AsRef<Path>) -> Result<(Scene, LoadStats), SceneError> {
    let path = path.as_ref();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scene".to_string());
    let (scene, stats) = match ext.as_deref() {
        Some("obj") => {
            let (mesh, stats) = load_obj(path)?;
            let bounds = mesh.bounds();
            let scene = Scene {
                name: name.clone(),
                objects: vec![Object {
                    name,
                    mesh,
                    albedo: DEFAULT_ALBEDO,
                }],
                camera: Camera::frame(&bounds, DEFAULT_FOV_Y_RADIANS),
                sun: DirectionalLight::new(DEFAULT_SUN_DIRECTION, DEFAULT_SUN_COLOR),
                sky: DEFAULT_SKY,
                radius: None,
            };
            (scene, stats)
        }
        Some("gltf" | "glb") => {
            let gltf = crate::gltf_file::load_gltf_scene(path)?;
            let (objects, stats) = (gltf.objects, gltf.stats);
            let bounds = objects
                .iter()
                .fold(crate::aabb::Aabb::EMPTY, |b, o| b.union(o.mesh.bounds()));
            // The file's own (perspective) camera, or the bounds framed as for a bare `.obj`.
            let camera = gltf
                .camera
                .unwrap_or_else(|| Camera::frame(&bounds, DEFAULT_FOV_Y_RADIANS));
            let scene = Scene {
                name,
                objects,
                camera,
                sun: DirectionalLight::new(DEFAULT_SUN_DIRECTION, DEFAULT_SUN_COLOR),
                sky: DEFAULT_SKY,
                radius: None,
            };
            (scene, stats)
        }
        Some("toml") => {
            let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
                path: path.to_path_buf(),
                source,
            })?;
            parse_scene_toml(&text, path, &name)?
        }
        _ => {
            return Err(SceneError::UnsupportedExtension {
                path: path.to_path_buf(),
            });
        }
    };
    scene.validate()?;
    Ok((scene, stats))
}

/// Resolves a scene spec: a built-in name, or a path to a `.obj`, `.gltf`, `.glb` or `.toml` file.
pub fn scene_from_spec(spec: &str) -> Result<Scene, SceneError> {
    if BUILTIN_NAMES.contains(&spec) {
        return builtin(spec);
    }
    let path = Path::new(spec);
    if path.extension().is_some() || path.exists() {
        load_scene(path)
    } else {
        builtin(spec)
    }
}

fn file_error(path: &Path, message: impl Into<String>) -> SceneError {
    SceneError::SceneFile {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

fn color(path: &Path, what: &str, c: Option<[f32; 3]>, default: Vec3) -> Result<Vec3, SceneError> {
    let v = c.map(Vec3::from_array).unwrap_or(default);
    if !(v.is_finite() && v.min_element() >= 0.0) {
        return Err(file_error(
            path,
            format!("`{what}` must be finite and >= 0"),
        ));
    }
    Ok(v)
}

/// Parses the TOML scene `text` read from `path` (mesh paths resolve relative to it).
pub fn parse_scene_toml(
    text: &str,
    path: &Path,
    default_name: &str,
) -> Result<(Scene, LoadStats), SceneError> {
    let file: SceneFile = toml::from_str(text).map_err(|e| file_error(path, e.to_string()))?;
    let base = path.parent().unwrap_or(Path::new(""));
    let (mesh, stats) = load_obj(base.join(&file.mesh))?;
    let name = file
        .name
        .clone()
        .unwrap_or_else(|| default_name.to_string());
    let albedo = color(path, "albedo", file.albedo, DEFAULT_ALBEDO)?;
    if albedo.max_element() > 1.0 {
        return Err(file_error(path, "`albedo` must lie in [0, 1]"));
    }
    let sky = color(path, "sky", file.sky, DEFAULT_SKY)?;
    if let Some(r) = file.radius
        && !(r.is_finite() && r > 0.0)
    {
        return Err(file_error(
            path,
            format!("`radius` must be finite and > 0, found {r}"),
        ));
    }
    let mesh_bounds = mesh.bounds();
    let mut objects = vec![Object {
        name: name.clone(),
        mesh,
        albedo,
    }];
    if file.ground.unwrap_or(false) {
        let ground_albedo = color(path, "ground_albedo", file.ground_albedo, Vec3::splat(0.6))?;
        if ground_albedo.max_element() > 1.0 {
            return Err(file_error(path, "`ground_albedo` must lie in [0, 1]"));
        }
        let s = mesh_bounds.size();
        let half = s.x.max(s.z).max(s.y) * 1.5;
        let c = mesh_bounds.center();
        let origin = Vec3::new(c.x - half, mesh_bounds.min.y, c.z - half);
        objects.push(Object {
            name: "ground".to_string(),
            mesh: quad(origin, Vec3::Z * 2.0 * half, Vec3::X * 2.0 * half),
            albedo: ground_albedo,
        });
    }
    let bounds = objects
        .iter()
        .fold(Aabb::EMPTY, |b, o| b.union(o.mesh.bounds()));
    let camera = camera_from(path, file.camera.unwrap_or_default(), &bounds)?;
    let sun_section = file.sun.unwrap_or_default();
    let direction = sun_section
        .direction
        .map(Vec3::from_array)
        .unwrap_or(DEFAULT_SUN_DIRECTION);
    if !direction.is_finite() || direction.length() < 1e-6 {
        return Err(file_error(
            path,
            "`sun.direction` must be a non-zero vector",
        ));
    }
    let sun_color = color(path, "sun.color", sun_section.color, DEFAULT_SUN_COLOR)?;
    let scene = Scene {
        name,
        objects,
        camera,
        sun: DirectionalLight::new(direction, sun_color),
        sky,
        radius: file.radius,
    };
    Ok((scene, stats))
}

fn camera_from(path: &Path, c: CameraSection, bounds: &Aabb) -> Result<Camera, SceneError> {
    let fov = match c.fov_deg {
        Some(f) if f.is_finite() && f > 0.0 && f < 180.0 => f.to_radians(),
        Some(_) => return Err(file_error(path, "`camera.fov_deg` must lie in (0, 180)")),
        None => DEFAULT_FOV_Y_RADIANS,
    };
    let framed = Camera::frame(bounds, fov);
    let eye = c.eye.map(Vec3::from_array).unwrap_or(framed.eye);
    let target = c.target.map(Vec3::from_array).unwrap_or(framed.target);
    let up = c.up.map(Vec3::from_array).unwrap_or(Vec3::Y);
    // Clip planes that enclose the bounds as seen from the (possibly overridden) eye.
    let radius = (bounds.diagonal() * 0.5).max(1e-3);
    let dist = eye.distance(bounds.center());
    let near = c
        .near
        .unwrap_or_else(|| (dist - radius * 1.5).max(radius * 2e-3));
    let far = c.far.unwrap_or(dist + radius * 3.0);
    let camera = Camera {
        eye,
        target,
        up,
        fov_y_radians: fov,
        near,
        far,
    };
    camera
        .validate(&path.display().to_string())
        .map_err(|e| file_error(path, e.to_string()))?;
    Ok(camera)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ground_truth::{GroundTruthParams, ground_truth};
    use crate::test_util::temp_dir;

    const CUBE_OBJ: &str = "\
v -1 0 -1\nv 1 0 -1\nv 1 2 -1\nv -1 2 -1\nv -1 0 1\nv 1 0 1\nv 1 2 1\nv -1 2 1
f 1 4 3 2\nf 5 6 7 8\nf 1 5 8 4\nf 2 3 7 6\nf 4 8 7 3\nf 1 2 6 5
";

    fn sees_geometry(scene: &Scene) -> bool {
        let gt = ground_truth(
            scene,
            24,
            16,
            &GroundTruthParams {
                samples: 4,
                ..Default::default()
            },
        );
        !gt.has_non_finite() && gt.hit_count() > 24 && gt.hit_count() < 24 * 16
    }

    #[test]
    fn bare_obj_is_framed_automatically() {
        let dir = temp_dir("bare");
        let path = dir.join("cube.obj");
        std::fs::write(&path, CUBE_OBJ).unwrap();
        let (scene, stats) = load_scene_with_stats(&path).unwrap();
        assert_eq!(scene.name, "cube");
        assert_eq!(stats.triangles, 12);
        assert_eq!(scene.objects[0].albedo, DEFAULT_ALBEDO);
        assert_eq!(scene.radius, None);
        assert!(sees_geometry(&scene));
        assert!(scene_from_spec(path.to_str().unwrap()).is_ok());
    }

    #[test]
    fn toml_scene_resolves_mesh_relative_and_applies_settings() {
        let dir = temp_dir("toml");
        std::fs::create_dir_all(dir.join("meshes")).unwrap();
        std::fs::write(dir.join("meshes/cube.obj"), CUBE_OBJ).unwrap();
        let path = dir.join("scene.toml");
        std::fs::write(
            &path,
            r#"
mesh = "meshes/cube.obj"
albedo = [0.2, 0.4, 0.6]
sky = [0.1, 0.1, 0.2]
ground = true

[camera]
eye = [4.0, 3.0, 5.0]
target = [0.0, 1.0, 0.0]
fov_deg = 50

[sun]
direction = [0.0, 2.0, 0.0]
color = [1.0, 1.0, 1.0]
"#,
        )
        .unwrap();
        let scene = load_scene(&path).unwrap();
        assert_eq!(scene.name, "scene");
        assert_eq!(scene.objects.len(), 2);
        assert_eq!(scene.objects[0].albedo, Vec3::new(0.2, 0.4, 0.6));
        assert_eq!(scene.camera.eye, Vec3::new(4.0, 3.0, 5.0));
        assert!((scene.camera.fov_y_radians - 50f32.to_radians()).abs() < 1e-6);
        assert_eq!(scene.sun.direction, Vec3::Y);
        assert_eq!(scene.sky, Vec3::new(0.1, 0.1, 0.2));
        assert!(sees_geometry(&scene));

        // Without a [camera] the mesh is framed.
        let framed = dir.join("framed.toml");
        std::fs::write(&framed, "mesh = \"meshes/cube.obj\"\n").unwrap();
        let scene = load_scene(&framed).unwrap();
        assert!(sees_geometry(&scene));
        assert_eq!(scene.radius, None);

        // An optional occlusion radius.
        let radius = dir.join("radius.toml");
        std::fs::write(&radius, "mesh = \"meshes/cube.obj\"\nradius = 0.25\n").unwrap();
        let scene = load_scene(&radius).unwrap();
        assert_eq!(scene.radius, Some(0.25));
        assert_eq!(scene.reach(), (0.25, crate::scene::ReachSource::Scene));
        let radius = dir.join("radius_int.toml");
        std::fs::write(&radius, "mesh = \"meshes/cube.obj\"\nradius = 2\n").unwrap();
        assert_eq!(load_scene(&radius).unwrap().radius, Some(2.0));
    }

    #[test]
    fn scene_file_errors_name_the_file() {
        let dir = temp_dir("errors");
        std::fs::write(dir.join("cube.obj"), CUBE_OBJ).unwrap();
        let cases = [
            ("syntax.toml", "mesh = \"cube.obj\"\nsky = [0.1, 0.2\n"),
            ("typo.toml", "mesh = \"cube.obj\"\nskye = [0.1, 0.2, 0.3]\n"),
            ("nomesh.toml", "sky = [0.1, 0.2, 0.3]\n"),
            ("fov.toml", "mesh = \"cube.obj\"\n[camera]\nfov_deg = 0\n"),
            (
                "sun.toml",
                "mesh = \"cube.obj\"\n[sun]\ndirection = [0, 0, 0]\n",
            ),
            ("radius0.toml", "mesh = \"cube.obj\"\nradius = 0.0\n"),
            ("radius_neg.toml", "mesh = \"cube.obj\"\nradius = -0.5\n"),
            ("radius_nan.toml", "mesh = \"cube.obj\"\nradius = nan\n"),
            ("radius_inf.toml", "mesh = \"cube.obj\"\nradius = inf\n"),
            ("radius_str.toml", "mesh = \"cube.obj\"\nradius = \"big\"\n"),
            (
                "cam.toml",
                "mesh = \"cube.obj\"\n[camera]\neye = [0, 1, 0]\ntarget = [0, 1, 0]\n",
            ),
        ];
        for (name, text) in cases {
            let path = dir.join(name);
            std::fs::write(&path, text).unwrap();
            let err = load_scene(&path).unwrap_err();
            assert!(matches!(err, SceneError::SceneFile { .. }), "{name}: {err}");
            assert!(err.to_string().contains(name), "{name}: {err}");
            if name.starts_with("radius") {
                assert!(err.to_string().contains("radius"), "{name}: {err}");
            }
        }
        let path = dir.join("radius_neg.toml");
        let err = load_scene(&path).unwrap_err().to_string();
        assert!(err.contains("-0.5"), "{err}");
        // A broken mesh reports the OBJ file and its line.
        std::fs::write(dir.join("broken.obj"), "v 0 0 0\nf 1 2 3\n").unwrap();
        let path = dir.join("broken.toml");
        std::fs::write(&path, "mesh = \"broken.obj\"\n").unwrap();
        let err = load_scene(&path).unwrap_err();
        assert!(
            matches!(err, SceneError::Obj { line: 2, .. })
                && err.to_string().contains("broken.obj"),
            "{err}"
        );
        // Missing mesh file.
        let path = dir.join("missing.toml");
        std::fs::write(&path, "mesh = \"nowhere.obj\"\n").unwrap();
        let err = load_scene(&path).unwrap_err();
        assert!(err.to_string().contains("nowhere.obj"), "{err}");
    }

    #[test]
    fn unsupported_extension_and_spec_resolution() {
        let err = load_scene("scene.fbx").unwrap_err();
        assert!(matches!(err, SceneError::UnsupportedExtension { .. }));
        assert!(err.to_string().contains(".gltf, .glb"), "{err}");
        // glTF is supported: a missing one is a read error naming the file.
        let err = load_scene("missing-scene.glb").unwrap_err();
        assert!(matches!(err, SceneError::Io { .. }), "{err}");
        assert!(err.to_string().contains("missing-scene.glb"), "{err}");
        assert_eq!(scene_from_spec("colonnade").unwrap().name, "colonnade");
        assert!(matches!(
            scene_from_spec("bogus"),
            Err(SceneError::UnknownBuiltin { .. })
        ));
    }
}
