//! The one list of built-in scenes: which split each belongs to, what it exercises, and the
//! named camera views each is judged from.

use serde::Serialize;

use crate::camera::Camera;
use crate::error::SceneError;

/// Which set a built-in scene belongs to: fitting reads only `Train` scenes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Split {
    /// Scenes that fitting and tuning may read.
    Train,
    /// Scenes kept out of fitting, to judge how well the fit generalises.
    HeldOut,
}

/// One named camera of a built-in scene.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct View {
    /// Short view name ("main", "close", "side", "low", ...), unique within its scene.
    pub name: String,
    /// The camera.
    pub camera: Camera,
}

impl View {
    /// A view called `name` through `camera`.
    pub fn new(name: impl Into<String>, camera: Camera) -> View {
        View {
            name: name.into(),
            camera,
        }
    }
}

/// One built-in scene: its name, split and what it exercises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct CatalogEntry {
    /// The name [`crate::builtin()`] accepts.
    pub name: &'static str,
    /// Train or held-out.
    pub split: Split,
    /// One line on the SSDO behaviour the scene exposes.
    pub exercises: &'static str,
}

/// The one list of built-in scenes, the default first.
pub const CATALOG: &[CatalogEntry] = &[
    CatalogEntry {
        name: "cornell",
        split: Split::Train,
        exercises: "closed room: colour bleeding from red and green walls, room corners",
    },
    CatalogEntry {
        name: "contact",
        split: Split::Train,
        exercises: "contact shadows where spheres and boxes touch the floor and each other",
    },
    CatalogEntry {
        name: "colonnade",
        split: Split::HeldOut,
        exercises: "depth discontinuities: columns before a distant wall, step edges",
    },
    CatalogEntry {
        name: "slats",
        split: Split::HeldOut,
        exercises: "thin geometry: fence slats, louvres and rods a few cm thick before a wall",
    },
    CatalogEntry {
        name: "terrain",
        split: Split::Train,
        exercises: "smooth heightfield with valleys and ridges, rocks half sunk into it",
    },
    CatalogEntry {
        name: "stairs",
        split: Split::Train,
        exercises: "repeated concave step creases in a flight of stairs between walls",
    },
    CatalogEntry {
        name: "cluster",
        split: Split::Train,
        exercises: "dense clutter: dozens of small touching boxes, spheres and cylinders",
    },
    CatalogEntry {
        name: "ground",
        split: Split::HeldOut,
        exercises: "an object on a large ground plane seen at a grazing angle",
    },
    CatalogEntry {
        name: "floating",
        split: Split::HeldOut,
        exercises: "an island of geometry in open sky, about a quarter of the frame",
    },
    CatalogEntry {
        name: "trellis",
        split: Split::Train,
        exercises: "thin geometry for training: a lath trellis before a wall, a slatted bench, thin poles",
    },
];

/// The views of built-in scene `name` (at least two; `views[0].camera == builtin(name).camera`).
pub fn views(name: &str) -> Result<Vec<View>, SceneError> {
    crate::builtin::builtin_views(name)
}

/// The catalog entry of `name`.
pub fn entry(name: &str) -> Result<&'static CatalogEntry, SceneError> {
    CATALOG
        .iter()
        .find(|e| e.name == name)
        .ok_or_else(|| crate::builtin::unknown_builtin(name))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::builtin::{BUILTIN_NAMES, DEFAULT_SCENE, builtin};

    #[test]
    fn catalog_and_builtin_names_agree() {
        let names: Vec<&str> = CATALOG.iter().map(|e| e.name).collect();
        assert_eq!(names, BUILTIN_NAMES);
        assert_eq!(CATALOG[0].name, DEFAULT_SCENE);
        assert!(CATALOG.len() >= 8);
        for (i, e) in CATALOG.iter().enumerate() {
            assert!(!names[..i].contains(&e.name), "{} listed twice", e.name);
            assert!(!e.exercises.is_empty());
            assert_eq!(entry(e.name).unwrap(), e);
        }
        for split in [Split::Train, Split::HeldOut] {
            assert!(CATALOG.iter().any(|e| e.split == split), "{split:?} empty");
        }
        let held_out: Vec<&str> = CATALOG
            .iter()
            .filter(|e| e.split == Split::HeldOut)
            .map(|e| e.name)
            .collect();
        assert_eq!(held_out, ["colonnade", "slats", "ground", "floating"]);
        assert!(matches!(
            entry("nope"),
            Err(SceneError::UnknownBuiltin { .. })
        ));
    }

    #[test]
    fn every_scene_has_two_or_more_distinct_views_the_first_its_camera() {
        for e in CATALOG {
            let scene = builtin(e.name).unwrap();
            let views = views(e.name).unwrap();
            assert!(views.len() >= 2, "{}: {} views", e.name, views.len());
            assert_eq!(views[0].camera, scene.camera, "{}", e.name);
            assert_eq!(views[0].name, "main", "{}", e.name);
            for (i, v) in views.iter().enumerate() {
                v.camera
                    .validate(&format!("{}/{}", e.name, v.name))
                    .unwrap();
                assert!(!v.name.is_empty());
                for w in &views[..i] {
                    assert_ne!(w.name, v.name, "{}: duplicate view name", e.name);
                    assert!(
                        w.camera.eye.distance(v.camera.eye) > 1e-3
                            || w.camera.target.distance(v.camera.target) > 1e-3,
                        "{}: views {} and {} coincide",
                        e.name,
                        w.name,
                        v.name
                    );
                }
            }
        }
        let err = views("nope").unwrap_err().to_string();
        assert!(err.contains("nope") && err.contains("cornell"), "{err}");
    }
}
