//! Which scene, seen how: the `--scene`, `--view` and camera and light flags every command
//! that renders a scene shares, and loading a scene by name or path.

use crate::failure::Failure;
use crate::parse::parse_vec3;
use clap::Args;
use glam::Vec3;
use ssdo_scenes::{BUILTIN_NAMES, Scene};
use std::path::Path;

/// Which scene, seen how: shared by `ssdo render` and `ssdo bench`.
#[derive(Args, Clone)]
pub struct SceneArgs {
    /// A built-in scene (`ssdo scenes` lists them) or the path of an .obj or .toml scene file.
    #[arg(long, default_value = ssdo_scenes::DEFAULT_SCENE)]
    pub scene: String,
    /// A named camera view of a built-in scene (default: its first view).
    #[arg(long)]
    pub view: Option<String>,
    /// Put the scene on a ground plane under its bounds (for a single mesh).
    #[arg(long)]
    pub ground: bool,
    /// Camera eye `x,y,z` (default: the scene's camera, or a framing of its bounds).
    #[arg(long, value_parser = parse_vec3)]
    pub eye: Option<Vec3>,
    /// Camera target `x,y,z`.
    #[arg(long, value_parser = parse_vec3)]
    pub target: Option<Vec3>,
    /// Vertical field of view in degrees.
    #[arg(long)]
    pub fov: Option<f32>,
    /// Direction towards the sun `x,y,z`.
    #[arg(long, value_parser = parse_vec3)]
    pub sun_dir: Option<Vec3>,
    /// Sun colour `r,g,b` (linear).
    #[arg(long, value_parser = parse_vec3)]
    pub sun_color: Option<Vec3>,
    /// Sky colour `r,g,b` (linear).
    #[arg(long, value_parser = parse_vec3)]
    pub sky: Option<Vec3>,
}

/// Loads a scene by built-in name or path, printing the mesh loader's statistics.
pub fn load_scene(spec: &str) -> Result<Scene, Failure> {
    if BUILTIN_NAMES.contains(&spec) {
        return ssdo_scenes::builtin(spec).map_err(Failure::input);
    }
    let path = Path::new(spec);
    if path.extension().is_none() && !path.exists() {
        return Err(Failure::input(format!(
            "unknown scene `{spec}`; valid built-in scenes: {}, or the path of an .obj or .toml file",
            BUILTIN_NAMES.join(", ")
        )));
    }
    let (scene, stats) = ssdo_scenes::load_scene_with_stats(path).map_err(Failure::input)?;
    eprintln!(
        "loaded {}: {} triangles, {} degenerate triangles skipped",
        path.display(),
        scene.triangle_count(),
        stats.degenerate_skipped
    );
    Ok(scene)
}

impl SceneArgs {
    /// The scene with the command line's camera and light overrides applied.
    pub fn load(&self) -> Result<Scene, Failure> {
        let mut scene = load_scene(&self.scene)?;
        if self.ground {
            scene = scene.with_ground();
        }
        if let Some(view) = &self.view {
            if !BUILTIN_NAMES.contains(&self.scene.as_str()) {
                return Err(Failure::input(format!(
                    "--view {view}: only built-in scenes have named views; use --eye and --target for {}",
                    self.scene
                )));
            }
            let views = ssdo_scenes::views(&self.scene).map_err(Failure::input)?;
            let Some(v) = views.iter().find(|v| v.name == *view) else {
                let names: Vec<&str> = views.iter().map(|v| v.name.as_str()).collect();
                return Err(Failure::input(format!(
                    "unknown view `{view}` of {}; its views: {}",
                    self.scene,
                    names.join(", ")
                )));
            };
            scene.camera = v.camera;
        }
        apply_overrides(&mut scene, self)?;
        Ok(scene)
    }
}

/// Applies the command line's camera and light overrides.
pub fn apply_overrides(scene: &mut Scene, a: &SceneArgs) -> Result<(), Failure> {
    if let Some(e) = a.eye {
        scene.camera.eye = e;
    }
    if let Some(t) = a.target {
        scene.camera.target = t;
    }
    if let Some(f) = a.fov {
        if !(f > 1.0 && f < 170.0) {
            return Err(Failure::input(format!(
                "--fov {f}: must be in (1, 170) degrees"
            )));
        }
        scene.camera.fov_y_radians = f.to_radians();
    }
    if let Some(d) = a.sun_dir {
        scene.sun = ssdo_scenes::DirectionalLight::new(d, scene.sun.color);
    }
    if let Some(c) = a.sun_color {
        scene.sun.color = c;
    }
    if let Some(s) = a.sky {
        scene.sky = s;
    }
    scene.camera.validate(&scene.name).map_err(Failure::input)
}
