//! Built-in procedural scenes, each chosen to expose one SSDO behaviour.

use glam::Vec3;

use crate::camera::Camera;
use crate::error::SceneError;
use crate::mesh::Mesh;
use crate::scene::{DirectionalLight, Object, Scene};
use crate::shapes::{box_on_floor, cuboid, cylinder, quad, uv_sphere};

/// Names accepted by [`builtin`], the default first.
pub const BUILTIN_NAMES: &[&str] = &["cornell", "contact", "colonnade"];

/// The scene used when none is named.
pub const DEFAULT_SCENE: &str = "cornell";

/// Builds the built-in scene called `name`; an unknown name lists the valid ones.
pub fn builtin(name: &str) -> Result<Scene, SceneError> {
    match name {
        "cornell" => Ok(cornell()),
        "contact" => Ok(contact()),
        "colonnade" => Ok(colonnade()),
        _ => Err(SceneError::UnknownBuiltin {
            name: name.to_string(),
            valid: BUILTIN_NAMES.to_vec(),
        }),
    }
}

fn object(name: &str, mesh: Mesh, albedo: Vec3) -> Object {
    Object {
        name: name.to_string(),
        mesh,
        albedo,
    }
}

/// Cornell-style room, open towards the camera: red left wall, green right wall, white
/// floor, ceiling and back wall, a tall and a short box. The sun shines in through the
/// opening onto the red wall and the floor, so red light bleeds onto the floor and the
/// tall box (colour bleeding, indirect bounce).
pub fn cornell() -> Scene {
    const S: f32 = 5.5;
    const H: f32 = S / 2.0;
    let white = Vec3::new(0.73, 0.73, 0.73);
    let red = Vec3::new(0.63, 0.065, 0.05);
    let green = Vec3::new(0.14, 0.45, 0.091);
    let corner = Vec3::new(-H, 0.0, -H);
    let objects = vec![
        object("floor", quad(corner, Vec3::Z * S, Vec3::X * S), white),
        object(
            "ceiling",
            quad(Vec3::new(-H, S, -H), Vec3::X * S, Vec3::Z * S),
            white,
        ),
        object("back", quad(corner, Vec3::X * S, Vec3::Y * S), white),
        object("left", quad(corner, Vec3::Y * S, Vec3::Z * S), red),
        object(
            "right",
            quad(Vec3::new(H, 0.0, -H), Vec3::Z * S, Vec3::Y * S),
            green,
        ),
        object(
            "tall_box",
            box_on_floor(Vec3::new(-0.95, 0.0, -0.85), Vec3::new(1.6, 3.3, 1.6), 0.3),
            white,
        ),
        object(
            "short_box",
            box_on_floor(Vec3::new(0.95, 0.0, 0.75), Vec3::splat(1.6), -0.3),
            white,
        ),
    ];
    Scene {
        name: "cornell".to_string(),
        objects,
        camera: Camera {
            eye: Vec3::new(0.0, 2.75, 8.3),
            target: Vec3::new(0.0, 2.6, 0.0),
            up: Vec3::Y,
            fov_y_radians: 45f32.to_radians(),
            near: 0.1,
            far: 40.0,
        },
        sun: DirectionalLight::new(Vec3::new(0.5, 0.7, 1.0), Vec3::new(2.6, 2.45, 2.2)),
        sky: Vec3::new(0.25, 0.32, 0.45),
    }
}

/// Spheres and boxes resting on a floor, touching each other: contact occlusion at the
/// sphere-floor contact points and in the creases between boxes, spheres and floor.
pub fn contact() -> Scene {
    let floor = quad(Vec3::new(-12.0, 0.0, -12.0), Vec3::Z * 24.0, Vec3::X * 24.0);
    let objects = vec![
        object("floor", floor, Vec3::splat(0.75)),
        object(
            "big_sphere",
            uv_sphere(Vec3::new(0.0, 1.0, 0.0), 1.0, 48, 24),
            Vec3::new(0.8, 0.3, 0.25),
        ),
        object(
            "small_sphere",
            uv_sphere(Vec3::new(1.9, 0.5, 0.6), 0.5, 40, 20),
            Vec3::new(0.3, 0.5, 0.8),
        ),
        object(
            "cube",
            box_on_floor(Vec3::new(-2.0, 0.0, -0.5), Vec3::splat(1.4), 0.4),
            Vec3::new(0.75, 0.7, 0.55),
        ),
        object(
            "sphere_on_cube",
            uv_sphere(Vec3::new(-2.0, 1.85, -0.5), 0.45, 40, 20),
            Vec3::new(0.35, 0.7, 0.35),
        ),
        object(
            "slab",
            box_on_floor(Vec3::new(0.6, 0.0, -2.2), Vec3::new(3.0, 1.2, 0.8), 0.0),
            Vec3::new(0.7, 0.7, 0.72),
        ),
        object(
            "sphere_at_slab",
            uv_sphere(Vec3::new(0.6, 0.6, -1.2), 0.6, 40, 20),
            Vec3::new(0.85, 0.75, 0.3),
        ),
    ];
    Scene {
        name: "contact".to_string(),
        objects,
        camera: Camera {
            eye: Vec3::new(4.5, 3.6, 6.5),
            target: Vec3::new(-0.2, 0.6, -0.6),
            up: Vec3::Y,
            fov_y_radians: 40f32.to_radians(),
            near: 0.1,
            far: 60.0,
        },
        sun: DirectionalLight::new(Vec3::new(-0.4, 0.85, 0.35), Vec3::new(2.6, 2.5, 2.3)),
        sky: Vec3::new(0.35, 0.42, 0.55),
    }
}

/// A row of columns on a platform with steps in front, under a beam, before a back wall:
/// many depth discontinuities (column silhouettes against a distant wall, step edges).
pub fn colonnade() -> Scene {
    let stone = Vec3::new(0.8, 0.78, 0.72);
    let mut columns = Mesh::default();
    for i in -3..=3 {
        let x = i as f32 * 2.0;
        columns.append(&cylinder(Vec3::new(x, 1.0, -2.6), 0.4, 4.5, 32));
    }
    let mut steps = Mesh::default();
    for k in 1..=3 {
        let z0 = -1.5 + (3 - k) as f32 * 0.4;
        steps.append(&cuboid(
            Vec3::new(-7.5, 0.0, z0),
            Vec3::new(7.5, 0.25 * k as f32, z0 + 0.4),
        ));
    }
    let objects = vec![
        object(
            "floor",
            quad(Vec3::new(-15.0, 0.0, -4.0), Vec3::Z * 20.0, Vec3::X * 30.0),
            Vec3::splat(0.5),
        ),
        object(
            "back_wall",
            quad(Vec3::new(-12.0, 0.0, -4.0), Vec3::X * 24.0, Vec3::Y * 9.0),
            Vec3::new(0.7, 0.65, 0.6),
        ),
        object(
            "platform",
            cuboid(Vec3::new(-7.5, 0.0, -4.0), Vec3::new(7.5, 1.0, -1.5)),
            Vec3::new(0.65, 0.62, 0.58),
        ),
        object("steps", steps, Vec3::new(0.65, 0.62, 0.58)),
        object("columns", columns, stone),
        object(
            "beam",
            cuboid(Vec3::new(-6.8, 5.5, -3.2), Vec3::new(6.8, 6.1, -2.0)),
            stone,
        ),
    ];
    Scene {
        name: "colonnade".to_string(),
        objects,
        camera: Camera {
            eye: Vec3::new(5.5, 2.8, 9.0),
            target: Vec3::new(-0.5, 2.6, -2.5),
            up: Vec3::Y,
            fov_y_radians: 45f32.to_radians(),
            near: 0.1,
            far: 80.0,
        },
        sun: DirectionalLight::new(Vec3::new(-0.55, 0.8, 0.6), Vec3::new(2.8, 2.5, 2.0)),
        sky: Vec3::new(0.3, 0.38, 0.5),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ground_truth::{GroundTruthParams, ground_truth};

    #[test]
    fn every_builtin_is_valid_and_its_camera_sees_geometry() {
        assert_eq!(BUILTIN_NAMES[0], DEFAULT_SCENE);
        for name in BUILTIN_NAMES {
            let scene = builtin(name).unwrap();
            assert_eq!(scene.name, *name);
            scene.validate().unwrap();
            assert!(scene.triangle_count() > 10);
            let data = scene.mesh_data();
            assert_eq!(data.triangle_count(), scene.triangle_count());
            assert_eq!(data.normals.len(), data.vertex_count());
            assert_eq!(data.albedo.len(), data.vertex_count());
            assert!(
                data.indices
                    .iter()
                    .all(|&i| (i as usize) < data.vertex_count())
            );
            assert!(!scene.bounds().is_empty());
            let gt = ground_truth(
                &scene,
                32,
                18,
                &GroundTruthParams {
                    samples: 16,
                    ..Default::default()
                },
            );
            assert_eq!(gt.depth.len(), 32 * 18);
            let hits = gt.hit_count();
            assert!(hits > 32 * 18 / 3, "{name}: only {hits} hit pixels");
            assert!(!gt.has_non_finite(), "{name}: non-finite output");
            let lit = (0..gt.depth.len())
                .filter(|&i| gt.is_hit(i) && gt.direct[i].max_element() > 0.0)
                .count();
            assert_eq!(lit, hits, "{name}: every visible surface gets some light");
            let occluded = (0..gt.depth.len())
                .filter(|&i| gt.is_hit(i) && gt.visibility[i] < 0.9)
                .count();
            assert!(occluded > 0, "{name}: shows no occlusion");
        }
    }

    #[test]
    fn cornell_shows_red_bleeding() {
        let scene = builtin("cornell").unwrap();
        let gt = ground_truth(
            &scene,
            48,
            27,
            &GroundTruthParams {
                samples: 32,
                ..Default::default()
            },
        );
        // Somewhere a white surface receives clearly reddish indirect light.
        let reddish = (0..gt.depth.len()).any(|i| {
            let (a, ind) = (gt.albedo[i], gt.indirect[i]);
            a.x == a.y && ind.x > 0.01 && ind.x > 2.0 * ind.y
        });
        assert!(reddish);
    }

    #[test]
    fn unknown_name_lists_valid_names() {
        let err = builtin("nope").unwrap_err();
        let msg = err.to_string();
        for name in BUILTIN_NAMES {
            assert!(msg.contains(name), "{msg}");
        }
        assert!(msg.contains("nope"));
    }
}
