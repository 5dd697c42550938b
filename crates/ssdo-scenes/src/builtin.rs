//! Built-in procedural scenes, each chosen to expose one SSDO behaviour.

use glam::{Mat4, Quat, Vec2, Vec3};

use crate::camera::Camera;
use crate::catalog::{CATALOG, View};
use crate::error::SceneError;
use crate::mesh::Mesh;
use crate::scene::{DirectionalLight, Object, Scene};
use crate::shapes::{box_on_floor, cuboid, cylinder, heightfield, quad, torus, uv_sphere};

/// Names accepted by [`builtin`], the default first, in [`CATALOG`] order.
pub const BUILTIN_NAMES: &[&str] = &NAMES;

/// [`CATALOG`]'s names, so the two lists cannot drift apart.
const NAMES: [&str; CATALOG.len()] = {
    let mut names = [""; CATALOG.len()];
    let mut i = 0;
    while i < names.len() {
        names[i] = CATALOG[i].name;
        i += 1;
    }
    names
};

/// The scene used when none is named.
pub const DEFAULT_SCENE: &str = "cornell";

/// Builds the built-in scene called `name`; an unknown name lists the valid ones.
pub fn builtin(name: &str) -> Result<Scene, SceneError> {
    match name {
        "cornell" => Ok(cornell()),
        "contact" => Ok(contact()),
        "colonnade" => Ok(colonnade()),
        "slats" => Ok(slats()),
        "terrain" => Ok(terrain()),
        "stairs" => Ok(stairs()),
        "cluster" => Ok(cluster()),
        "ground" => Ok(ground()),
        "floating" => Ok(floating()),
        "trellis" => Ok(trellis()),
        _ => Err(unknown_builtin(name)),
    }
}

/// The error for a built-in scene called `name` that does not exist.
pub(crate) fn unknown_builtin(name: &str) -> SceneError {
    SceneError::UnknownBuiltin {
        name: name.to_string(),
        valid: BUILTIN_NAMES.to_vec(),
    }
}

/// The views of built-in scene `name`: "main" (the scene's camera) first, then the others.
pub(crate) fn builtin_views(name: &str) -> Result<Vec<View>, SceneError> {
    let main = builtin(name)?.camera;
    let extra = match name {
        "cornell" => vec![
            View::new(
                "close",
                look(
                    Vec3::new(1.2, 1.5, 4.0),
                    Vec3::new(-0.4, 1.0, -0.5),
                    45.0,
                    0.1,
                    40.0,
                ),
            ),
            View::new(
                "corner",
                look(
                    Vec3::new(2.0, 4.6, 2.6),
                    Vec3::new(-1.8, 0.8, -2.2),
                    50.0,
                    0.05,
                    40.0,
                ),
            ),
        ],
        "contact" => vec![
            View::new(
                "low",
                look(
                    Vec3::new(-3.5, 0.6, 3.5),
                    Vec3::new(0.0, 0.5, -0.6),
                    40.0,
                    0.1,
                    60.0,
                ),
            ),
            View::new(
                "top",
                look(
                    Vec3::new(0.8, 7.5, 2.5),
                    Vec3::new(-0.2, 0.5, -0.6),
                    40.0,
                    0.1,
                    60.0,
                ),
            ),
        ],
        "colonnade" => vec![
            View::new(
                "close",
                look(
                    Vec3::new(1.6, 1.8, 1.2),
                    Vec3::new(-0.5, 2.0, -2.6),
                    50.0,
                    0.05,
                    80.0,
                ),
            ),
            View::new(
                "side",
                look(
                    Vec3::new(-9.5, 2.0, 4.0),
                    Vec3::new(0.0, 2.2, -2.4),
                    45.0,
                    0.1,
                    80.0,
                ),
            ),
        ],
        "slats" => vec![
            View::new(
                "close",
                look(
                    Vec3::new(0.35, 0.55, 0.95),
                    Vec3::new(0.0, 0.45, 0.25),
                    50.0,
                    0.02,
                    20.0,
                ),
            ),
            View::new(
                "side",
                look(
                    Vec3::new(-2.2, 0.9, 1.3),
                    Vec3::new(0.6, 0.5, 0.25),
                    45.0,
                    0.05,
                    20.0,
                ),
            ),
        ],
        "terrain" => {
            let at = |x: f32, z: f32, above: f32| Vec3::new(x, terrain_height(x, z) + above, z);
            vec![
                View::new(
                    "low",
                    look(at(-6.0, 5.0, 0.6), at(1.0, -2.0, 0.2), 50.0, 0.05, 60.0),
                ),
                View::new(
                    "top",
                    look(Vec3::new(1.0, 12.0, 3.0), Vec3::ZERO, 45.0, 0.1, 60.0),
                ),
            ]
        }
        "stairs" => vec![
            View::new(
                "down",
                look(
                    Vec3::new(0.0, 3.1, -3.0),
                    Vec3::new(0.0, 0.3, 0.8),
                    50.0,
                    0.05,
                    30.0,
                ),
            ),
            View::new(
                "close",
                look(
                    Vec3::new(0.35, 0.9, 0.6),
                    Vec3::new(-0.2, 0.45, -0.9),
                    50.0,
                    0.02,
                    30.0,
                ),
            ),
        ],
        "cluster" => vec![
            View::new(
                "low",
                look(
                    Vec3::new(-1.5, 0.25, 0.9),
                    Vec3::new(0.1, 0.08, -0.1),
                    45.0,
                    0.02,
                    20.0,
                ),
            ),
            View::new(
                "top",
                look(Vec3::new(0.2, 2.6, 0.5), Vec3::ZERO, 40.0, 0.05, 20.0),
            ),
        ],
        "ground" => vec![
            View::new(
                "low",
                look(
                    Vec3::new(-3.0, 0.12, 2.5),
                    Vec3::new(0.0, 0.15, 0.0),
                    40.0,
                    0.02,
                    150.0,
                ),
            ),
            View::new(
                "above",
                look(
                    Vec3::new(1.8, 2.2, 2.4),
                    Vec3::new(0.0, 0.2, 0.0),
                    40.0,
                    0.05,
                    150.0,
                ),
            ),
        ],
        "floating" => vec![View::new(
            "side",
            look(
                Vec3::new(-2.6, 1.3, 1.6),
                Vec3::new(0.0, 0.4, 0.0),
                40.0,
                0.05,
                60.0,
            ),
        )],
        "trellis" => vec![
            View::new(
                "close",
                look(
                    Vec3::new(-0.25, 0.7, 0.75),
                    Vec3::new(-0.45, 0.55, 0.05),
                    50.0,
                    0.02,
                    20.0,
                ),
            ),
            View::new(
                "low",
                look(
                    Vec3::new(1.6, 0.25, 1.9),
                    Vec3::new(0.2, 0.35, 0.3),
                    45.0,
                    0.02,
                    20.0,
                ),
            ),
        ],
        _ => return Err(unknown_builtin(name)),
    };
    Ok(std::iter::once(View::new("main", main))
        .chain(extra)
        .collect())
}

/// Thin geometry for training (the held-out `slats` is thin too, built otherwise): a garden
/// trellis of 1.2 cm laths in a 10 cm grid 8 cm before a wall, a slatted bench of 2 cm boards
/// with 1.5 cm gaps, and four 1 cm poles before them; radius 0.1 m.
pub fn trellis() -> Scene {
    let mut laths = Mesh::default();
    for i in 0..15 {
        let x = -1.2 + i as f32 * 0.1;
        laths.append(&cuboid(
            Vec3::new(x, 0.1, 0.08),
            Vec3::new(x + 0.03, 1.3, 0.092),
        ));
    }
    for j in 0..12 {
        let y = 0.15 + j as f32 * 0.1;
        laths.append(&cuboid(
            Vec3::new(-1.25, y, 0.092),
            Vec3::new(0.25, y + 0.03, 0.104),
        ));
    }
    let mut bench = Mesh::default();
    for k in 0..5 {
        let z = 0.55 + k as f32 * 0.075;
        bench.append(&cuboid(
            Vec3::new(0.4, 0.42, z),
            Vec3::new(1.6, 0.44, z + 0.06),
        ));
    }
    for x in [0.45, 1.5] {
        bench.append(&cuboid(
            Vec3::new(x, 0.0, 0.57),
            Vec3::new(x + 0.05, 0.42, 0.89),
        ));
    }
    let mut poles = Mesh::default();
    for (i, x) in [-0.9f32, -0.6, -0.3, 0.0].into_iter().enumerate() {
        poles.append(&cylinder(
            Vec3::new(x, 0.0, 0.6 + 0.08 * i as f32),
            0.01,
            1.1,
            10,
        ));
    }
    let objects = vec![
        object(
            "ground",
            quad(Vec3::new(-3.0, 0.0, 0.0), Vec3::Z * 4.0, Vec3::X * 6.0),
            Vec3::new(0.5, 0.55, 0.4),
        ),
        object(
            "wall",
            quad(Vec3::new(-3.0, 0.0, 0.0), Vec3::X * 6.0, Vec3::Y * 2.0),
            Vec3::new(0.7, 0.68, 0.62),
        ),
        object("laths", laths, Vec3::new(0.55, 0.38, 0.25)),
        object("bench", bench, Vec3::new(0.35, 0.5, 0.65)),
        object("poles", poles, Vec3::new(0.6, 0.6, 0.62)),
    ];
    Scene {
        name: "trellis".to_string(),
        objects,
        camera: look(
            Vec3::new(-0.2, 1.2, 2.4),
            Vec3::new(0.0, 0.55, 0.3),
            45.0,
            0.05,
            20.0,
        ),
        sun: DirectionalLight::new(Vec3::new(0.5, 0.8, 0.45), Vec3::new(2.5, 2.45, 2.3)),
        sky: Vec3::new(0.34, 0.4, 0.52),
        radius: Some(0.1),
    }
}

/// An island in the sky: crates stacked on a pallet, a ball and a ring in the creases at
/// their feet, grey but for faint tints, under a white sun, with open sky all around. From the
/// main camera the geometry covers about a quarter of the frame in a compact block (and its
/// tiles 30%): the scene the planner's `sky_tiles` rule is measured on; the side view sees a
/// ragged silhouette whose bounding window is half again as large as its geometry.
pub fn floating() -> Scene {
    let crate_albedo = |t: f32| Vec3::new(0.68 + t, 0.66, 0.64 - t);
    let objects = vec![
        object(
            "pallet",
            box_on_floor(Vec3::new(0.0, -0.15, 0.0), Vec3::new(1.7, 0.15, 1.1), 0.0),
            Vec3::splat(0.7),
        ),
        object(
            "crate_left",
            box_on_floor(
                Vec3::new(-0.42, 0.0, -0.05),
                Vec3::new(0.8, 0.62, 0.85),
                0.0,
            ),
            crate_albedo(0.02),
        ),
        object(
            "crate_right",
            box_on_floor(Vec3::new(0.43, 0.0, -0.1), Vec3::new(0.78, 0.56, 0.8), 0.05),
            crate_albedo(-0.02),
        ),
        object(
            "crate_top",
            box_on_floor(Vec3::new(0.0, 0.56, -0.1), Vec3::new(1.55, 0.5, 0.7), -0.02),
            crate_albedo(0.0),
        ),
        object(
            "ball",
            uv_sphere(Vec3::new(0.15, 0.14, 0.45), 0.14, 32, 16),
            Vec3::new(0.7, 0.69, 0.66),
        ),
        object(
            "ring",
            torus(Vec3::new(-0.45, 0.04, 0.45), 0.12, 0.04, 32, 12),
            Vec3::splat(0.62),
        ),
    ];
    Scene {
        name: "floating".to_string(),
        objects,
        camera: look(
            Vec3::new(0.38, 0.64, 3.3),
            Vec3::new(0.0, 0.45, 0.0),
            40.0,
            0.1,
            60.0,
        ),
        sun: DirectionalLight::new(Vec3::new(-0.35, 0.85, 0.4), Vec3::splat(2.5)),
        sky: Vec3::new(0.4, 0.45, 0.55),
        radius: Some(0.25),
    }
}

/// A camera with +y up and a vertical field of view in degrees.
fn look(eye: Vec3, target: Vec3, fov_deg: f32, near: f32, far: f32) -> Camera {
    Camera {
        eye,
        target,
        up: Vec3::Y,
        fov_y_radians: fov_deg.to_radians(),
        near,
        far,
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
        radius: Some(0.6),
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
        radius: Some(0.6),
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
        radius: Some(0.6),
    }
}

/// A picket fence of slats 2.5 cm thick, a louvre of tilted 1.5 cm blades and three 3 cm rods
/// in front of a terracotta wall, on a floor: thin occluders close to a receiver, striped
/// sun shadows, and gaps a few times narrower than the radius.
pub fn slats() -> Scene {
    let paint = Vec3::new(0.45, 0.65, 0.6);
    let mut fence = Mesh::default();
    for i in 0..20 {
        let x = -1.2 + i as f32 * 0.12;
        fence.append(&cuboid(
            Vec3::new(x, 0.0, 0.3),
            Vec3::new(x + 0.06, 1.0, 0.325),
        ));
    }
    for y in [0.2, 0.75] {
        fence.append(&cuboid(
            Vec3::new(-1.25, y, 0.325),
            Vec3::new(1.25, y + 0.06, 0.365),
        ));
    }
    for x in [-1.32, 1.25] {
        fence.append(&cuboid(
            Vec3::new(x, 0.0, 0.29),
            Vec3::new(x + 0.07, 1.15, 0.36),
        ));
    }
    let mut louvre = Mesh::default();
    for k in 0..16 {
        let y = 0.2 + k as f32 * 0.09;
        let blade = Mat4::from_rotation_translation(
            Quat::from_rotation_x(-35f32.to_radians()),
            Vec3::new(1.95, y, 0.12),
        );
        louvre.append(
            &cuboid(
                Vec3::new(-0.43, -0.0075, -0.05),
                Vec3::new(0.43, 0.0075, 0.05),
            )
            .transformed(blade),
        );
    }
    for x in [1.47, 2.43] {
        louvre.append(&cuboid(
            Vec3::new(x - 0.02, 0.0, 0.04),
            Vec3::new(x + 0.02, 1.7, 0.2),
        ));
    }
    let mut rods = Mesh::default();
    for (i, x) in [-2.1f32, -1.9, -1.7].into_iter().enumerate() {
        rods.append(&cylinder(
            Vec3::new(x, 0.0, 0.55 + 0.1 * i as f32),
            0.015,
            1.3,
            12,
        ));
    }
    let objects = vec![
        object(
            "floor",
            quad(Vec3::new(-3.0, 0.0, 0.0), Vec3::Z * 4.0, Vec3::X * 6.0),
            Vec3::new(0.62, 0.6, 0.56),
        ),
        object(
            "wall",
            quad(Vec3::new(-3.0, 0.0, 0.0), Vec3::X * 6.0, Vec3::Y * 2.2),
            Vec3::new(0.75, 0.42, 0.3),
        ),
        object("fence", fence, paint),
        object("louvre", louvre, Vec3::new(0.8, 0.65, 0.25)),
        object("rods", rods, Vec3::new(0.25, 0.3, 0.6)),
    ];
    Scene {
        name: "slats".to_string(),
        objects,
        camera: look(
            Vec3::new(0.6, 1.1, 2.6),
            Vec3::new(0.1, 0.65, 0.2),
            45.0,
            0.05,
            20.0,
        ),
        sun: DirectionalLight::new(Vec3::new(-0.4, 0.75, 0.55), Vec3::new(2.6, 2.5, 2.3)),
        sky: Vec3::new(0.32, 0.38, 0.5),
        radius: Some(0.1),
    }
}

/// Height of the `terrain` scene at `(x, z)`: a few sines, broad ridges and valleys with
/// finer ripples on them.
pub fn terrain_height(x: f32, z: f32) -> f32 {
    1.1 * (0.42 * x + 0.3).sin() * (0.35 * z - 0.4).cos()
        + 0.55 * (0.8 * x + 1.1 * z + 1.0).sin()
        + 0.28 * (1.9 * x - 1.4 * z + 0.5).sin()
        + 0.12 * (3.3 * x + 2.6 * z + 2.0).sin()
}

/// A 16 m square heightfield ([`terrain_height`], 96x96 quads, smooth normals) with rocks
/// half sunk into it: curved receivers, occlusion in valleys and at the rock bases, and no
/// walls to bound the view.
pub fn terrain() -> Scene {
    let ground = heightfield(Vec2::splat(-8.0), Vec2::splat(16.0), 96, 96, terrain_height);
    let mut objects = vec![object("terrain", ground, Vec3::new(0.42, 0.5, 0.3))];
    let rocks = [
        (-1.5, 1.0, 0.5, Vec3::new(0.62, 0.3, 0.2)),
        (0.8, -0.6, 0.35, Vec3::new(0.55, 0.53, 0.5)),
        (2.4, 1.8, 0.45, Vec3::new(0.62, 0.3, 0.2)),
        (-3.2, -2.5, 0.3, Vec3::new(0.55, 0.53, 0.5)),
        (0.2, 3.1, 0.25, Vec3::new(0.7, 0.6, 0.35)),
    ];
    for (i, (x, z, r, albedo)) in rocks.into_iter().enumerate() {
        let center = Vec3::new(x, terrain_height(x, z) + 0.4 * r, z);
        objects.push(object(
            &format!("rock_{i}"),
            uv_sphere(center, r, 24, 12),
            albedo,
        ));
    }
    Scene {
        name: "terrain".to_string(),
        objects,
        camera: look(
            Vec3::new(7.5, 5.0, 9.0),
            Vec3::new(0.0, 0.0, 0.0),
            45.0,
            0.1,
            60.0,
        ),
        sun: DirectionalLight::new(Vec3::new(0.6, 0.55, -0.45), Vec3::new(2.6, 2.45, 2.2)),
        sky: Vec3::new(0.3, 0.37, 0.48),
        radius: Some(1.0),
    }
}

/// A flight of eight steps (0.18 m rise, 0.28 m run) up to a landing, between a blue and an
/// ochre wall, with a floor in front: repeated concave creases and wall-step corners.
pub fn stairs() -> Scene {
    const RISE: f32 = 0.18;
    const RUN: f32 = 0.28;
    const STEPS: usize = 8;
    const HALF_WIDTH: f32 = 0.6;
    let mut steps = Mesh::default();
    for k in 0..STEPS {
        let z1 = -(k as f32) * RUN;
        steps.append(&cuboid(
            Vec3::new(-HALF_WIDTH, 0.0, z1 - RUN),
            Vec3::new(HALF_WIDTH, (k + 1) as f32 * RISE, z1),
        ));
    }
    let back = -(STEPS as f32) * RUN - 1.2;
    let landing = cuboid(
        Vec3::new(-HALF_WIDTH, 0.0, back),
        Vec3::new(HALF_WIDTH, (STEPS + 1) as f32 * RISE, -(STEPS as f32) * RUN),
    );
    let wall = |x0: f32| cuboid(Vec3::new(x0, 0.0, back), Vec3::new(x0 + 0.1, 3.2, 0.6));
    let objects = vec![
        object(
            "floor",
            quad(Vec3::new(-3.0, 0.0, -4.0), Vec3::Z * 7.0, Vec3::X * 6.0),
            Vec3::new(0.6, 0.6, 0.6),
        ),
        object("steps", steps, Vec3::new(0.72, 0.6, 0.46)),
        object("landing", landing, Vec3::new(0.72, 0.6, 0.46)),
        object(
            "back_wall",
            quad(
                Vec3::new(-HALF_WIDTH - 0.1, 0.0, back),
                Vec3::X * (2.0 * HALF_WIDTH + 0.2),
                Vec3::Y * 3.6,
            ),
            Vec3::splat(0.75),
        ),
        object(
            "left_wall",
            wall(-HALF_WIDTH - 0.1),
            Vec3::new(0.3, 0.4, 0.68),
        ),
        object("right_wall", wall(HALF_WIDTH), Vec3::new(0.78, 0.6, 0.32)),
    ];
    Scene {
        name: "stairs".to_string(),
        objects,
        camera: look(
            Vec3::new(0.3, 1.5, 2.4),
            Vec3::new(0.0, 0.9, -1.4),
            45.0,
            0.05,
            30.0,
        ),
        sun: DirectionalLight::new(Vec3::new(0.35, 0.85, 0.45), Vec3::new(2.6, 2.5, 2.3)),
        sky: Vec3::new(0.33, 0.4, 0.52),
        radius: Some(0.25),
    }
}

/// A deterministic pseudo-random number in `[0, 1)` from `(cell, salt)` (splitmix64).
fn hash01(cell: u32, salt: u32) -> f32 {
    let mut z = (u64::from(cell) << 32 | u64::from(salt)).wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 40) as f32 / (1u64 << 24) as f32
}

/// Seven by seven small boxes, spheres and cylinders (5-30 cm) packed 22 cm apart on a
/// floor, some topped by a ball: dozens of touching and nearly touching occluders.
pub fn cluster() -> Scene {
    let palette = [
        Vec3::new(0.8, 0.25, 0.2),
        Vec3::new(0.25, 0.55, 0.3),
        Vec3::new(0.25, 0.35, 0.75),
        Vec3::new(0.85, 0.7, 0.25),
        Vec3::new(0.75, 0.73, 0.7),
        Vec3::new(0.55, 0.3, 0.6),
    ];
    let mut objects = vec![object(
        "floor",
        quad(Vec3::new(-3.0, 0.0, -3.0), Vec3::Z * 6.0, Vec3::X * 6.0),
        Vec3::new(0.7, 0.7, 0.68),
    )];
    const N: u32 = 7;
    const PITCH: f32 = 0.22;
    for cell in 0..N * N {
        let h = |salt| hash01(cell, salt);
        let (i, j) = (cell % N, cell / N);
        let x = (i as f32 - 3.0) * PITCH + (h(0) - 0.5) * 0.06;
        let z = (j as f32 - 3.0) * PITCH + (h(1) - 0.5) * 0.06;
        let albedo = palette[(h(2) * palette.len() as f32) as usize % palette.len()];
        let kind = h(3);
        let name = format!("item_{cell:02}");
        if kind < 0.4 {
            let size = Vec3::new(0.12 + 0.09 * h(4), 0.08 + 0.22 * h(5), 0.12 + 0.09 * h(6));
            let yaw = h(7) * std::f32::consts::PI;
            objects.push(object(
                &name,
                box_on_floor(Vec3::new(x, 0.0, z), size, yaw),
                albedo,
            ));
            if h(8) < 0.35 {
                let r = 0.035 + 0.025 * h(9);
                let ball = uv_sphere(Vec3::new(x, size.y + r, z), r, 16, 8);
                let top = palette[(h(10) * palette.len() as f32) as usize % palette.len()];
                objects.push(object(&format!("{name}_ball"), ball, top));
            }
        } else if kind < 0.75 {
            let r = 0.06 + 0.05 * h(4);
            objects.push(object(
                &name,
                uv_sphere(Vec3::new(x, r, z), r, 20, 10),
                albedo,
            ));
        } else {
            let r = 0.04 + 0.04 * h(4);
            let height = 0.1 + 0.2 * h(5);
            objects.push(object(
                &name,
                cylinder(Vec3::new(x, 0.0, z), r, height, 16),
                albedo,
            ));
        }
    }
    Scene {
        name: "cluster".to_string(),
        objects,
        camera: look(
            Vec3::new(1.4, 1.2, 1.9),
            Vec3::new(0.0, 0.05, 0.0),
            40.0,
            0.05,
            20.0,
        ),
        sun: DirectionalLight::new(Vec3::new(0.45, 0.8, 0.35), Vec3::new(2.6, 2.5, 2.3)),
        sky: Vec3::new(0.32, 0.4, 0.52),
        radius: Some(0.1),
    }
}

/// A red torus lying on a 120 m ground quad with a blue ball resting in its hole and a box
/// beside it, seen from 35 cm above the ground: grazing receivers, where depth changes fast
/// across the screen.
pub fn ground() -> Scene {
    let objects = vec![
        object(
            "ground",
            quad(
                Vec3::new(-60.0, 0.0, -60.0),
                Vec3::Z * 120.0,
                Vec3::X * 120.0,
            ),
            Vec3::new(0.55, 0.55, 0.5),
        ),
        object(
            "torus",
            torus(Vec3::new(0.0, 0.18, 0.0), 0.55, 0.18, 48, 24),
            Vec3::new(0.75, 0.3, 0.2),
        ),
        object(
            "ball",
            uv_sphere(Vec3::new(0.0, 0.36, 0.0), 0.36, 40, 20),
            Vec3::new(0.3, 0.5, 0.8),
        ),
        object(
            "box",
            box_on_floor(Vec3::new(1.3, 0.0, -0.6), Vec3::splat(0.5), 0.5),
            Vec3::new(0.8, 0.75, 0.5),
        ),
    ];
    Scene {
        name: "ground".to_string(),
        objects,
        camera: look(
            Vec3::new(2.6, 0.35, 3.6),
            Vec3::new(0.0, 0.1, 0.0),
            40.0,
            0.05,
            150.0,
        ),
        sun: DirectionalLight::new(Vec3::new(-0.5, 0.7, 0.4), Vec3::new(2.6, 2.5, 2.3)),
        sky: Vec3::new(0.32, 0.4, 0.52),
        radius: Some(0.2),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::catalog::views;
    use crate::ground_truth::{GroundTruthParams, ground_truth};
    use crate::scene::ReachSource;

    #[test]
    fn every_builtin_is_valid_and_every_view_sees_geometry() {
        assert_eq!(BUILTIN_NAMES[0], DEFAULT_SCENE);
        assert_eq!(BUILTIN_NAMES.len(), 10);
        for name in BUILTIN_NAMES {
            let scene = builtin(name).unwrap();
            assert_eq!(scene.name, *name);
            scene.validate().unwrap();
            let tris = scene.triangle_count();
            assert!(tris > 10 && tris < 30_000, "{name}: {tris} triangles");
            let data = scene.mesh_data();
            assert_eq!(data.triangle_count(), scene.triangle_count());
            assert_eq!(data.normals.len(), data.vertex_count());
            assert_eq!(data.albedo.len(), data.vertex_count());
            assert!(
                data.indices
                    .iter()
                    .all(|&i| (i as usize) < data.vertex_count())
            );
            let bounds = scene.bounds();
            assert!(!bounds.is_empty());
            // Lights like the original three; some coloured albedo, so colour bleeds.
            assert!(
                (2.0..=3.0).contains(&scene.sun.color.max_element()),
                "{name}"
            );
            assert!(scene.sun.color.min_element() >= 1.8, "{name}");
            assert!(
                scene.sky.min_element() >= 0.2 && scene.sky.max_element() <= 0.6,
                "{name}"
            );
            assert!(scene.sky.z > scene.sky.x, "{name}: sky not blue-ish");
            // (The colonnade, kept as it was, is all stone; the floating scene is grey so that
            // the planner's weak_indirect rule has a scene to fire on.)
            assert!(
                *name == "colonnade"
                    || *name == "floating"
                    || scene
                        .objects
                        .iter()
                        .any(|o| o.albedo.max_element() - o.albedo.min_element() > 0.2),
                "{name}: no coloured object"
            );
            // A radius hint well below the scene's size.
            let (radius, source) = scene.reach();
            assert_eq!(source, ReachSource::Scene, "{name}");
            assert!(
                radius > 0.0 && radius < bounds.diagonal() / 5.0,
                "{name}: {radius}"
            );
            let params = GroundTruthParams {
                samples: 16,
                radius,
                ..Default::default()
            };
            for (v, view) in views(name).unwrap().iter().enumerate() {
                let what = format!("{name}/{}", view.name);
                let cam = view.camera;
                let mut seen = scene.clone();
                seen.camera = cam;
                seen.validate().unwrap();
                // The far plane holds the whole scene, the near plane no visible surface.
                for i in 0..8 {
                    let corner = Vec3::select(
                        glam::BVec3::new(i & 1 == 0, i & 2 == 0, i & 4 == 0),
                        bounds.min,
                        bounds.max,
                    );
                    let d = -cam.view().transform_point3(corner).z;
                    assert!(d < cam.far, "{what}: corner {corner} at depth {d} past far");
                }
                let (w, h) = (32, 18);
                let gt = ground_truth(&seen, w, h, &params);
                assert_eq!(gt.depth.len(), (w * h) as usize);
                let hits = gt.hit_count();
                // The main view at least half (the GPU tests ask that), the others a third; the
                // floating scene is an island in the sky by design (a quarter: a fifth here).
                let need = match (name, v) {
                    (&"floating", _) => w * h / 5,
                    (_, 0) => w * h / 2,
                    _ => w * h / 3,
                };
                assert!(hits > need as usize, "{what}: only {hits} hit pixels");
                assert!(!gt.has_non_finite(), "{what}: non-finite output");
                let hit: Vec<usize> = (0..gt.depth.len()).filter(|&i| gt.is_hit(i)).collect();
                let nearest = hit
                    .iter()
                    .map(|&i| gt.depth[i])
                    .fold(f32::INFINITY, f32::min);
                assert!(
                    nearest > cam.near * 2.0,
                    "{what}: surface at {nearest}, near {}",
                    cam.near
                );
                let lit = hit
                    .iter()
                    .filter(|&&i| gt.direct[i].max_element() > 0.0)
                    .count();
                // Every visible surface gets some light; in another view than the main one a
                // crease in shadow may see all 16 of its rays blocked within the radius.
                let dark = if v == 0 { 0 } else { hits / 100 };
                assert!(
                    hits - lit <= dark,
                    "{what}: {} of {hits} pixels unlit",
                    hits - lit
                );
                let occluded = hit.iter().filter(|&&i| gt.visibility[i] < 0.9).count();
                assert!(occluded > 0, "{what}: shows no occlusion");
                assert!(
                    hit.iter().any(|&i| gt.indirect[i].element_sum() > 1e-3),
                    "{what}: no bounce"
                );
            }
        }
    }

    #[test]
    fn original_scenes_keep_their_cameras() {
        let cams = [
            (
                "cornell",
                Vec3::new(0.0, 2.75, 8.3),
                Vec3::new(0.0, 2.6, 0.0),
                45f32,
                0.1,
                40.0,
            ),
            (
                "contact",
                Vec3::new(4.5, 3.6, 6.5),
                Vec3::new(-0.2, 0.6, -0.6),
                40.0,
                0.1,
                60.0,
            ),
            (
                "colonnade",
                Vec3::new(5.5, 2.8, 9.0),
                Vec3::new(-0.5, 2.6, -2.5),
                45.0,
                0.1,
                80.0,
            ),
        ];
        for (name, eye, target, fov, near, far) in cams {
            let c = builtin(name).unwrap().camera;
            assert_eq!(
                c,
                Camera {
                    eye,
                    target,
                    up: Vec3::Y,
                    fov_y_radians: fov.to_radians(),
                    near,
                    far,
                },
                "{name}"
            );
            assert_eq!(builtin(name).unwrap().radius, Some(0.6));
        }
        assert_eq!(builtin("cornell").unwrap().triangle_count(), 34);
    }

    #[test]
    fn new_scenes_have_their_features() {
        // slats: occluders a few cm thick, a few cm from each other and from the wall.
        let slats = builtin("slats").unwrap();
        let fence = slats.objects.iter().find(|o| o.name == "fence").unwrap();
        let b = fence.mesh.bounds();
        assert!(b.size().z < 0.1 && b.size().x > 2.0, "{b:?}");
        // terrain: a grid of 64x64 to 96x96 quads, ridges and valleys, smooth normals.
        let terrain = builtin("terrain").unwrap();
        let grid = &terrain.objects[0].mesh;
        assert!((2 * 64 * 64..=2 * 96 * 96).contains(&grid.triangle_count()));
        let ys: Vec<f32> = grid.positions.iter().map(|p| p.y).collect();
        let (lo, hi) = ys
            .iter()
            .fold((f32::MAX, f32::MIN), |(a, b), &y| (a.min(y), b.max(y)));
        assert!(hi - lo > 2.0, "relief {lo}..{hi}");
        let flat = grid.normals.iter().filter(|n| n.y > 0.9999).count();
        assert!(flat < grid.normals.len() / 10, "normals are not smooth");
        // stairs: step tops at multiples of the rise.
        let stairs = builtin("stairs").unwrap();
        let steps = stairs.objects.iter().find(|o| o.name == "steps").unwrap();
        let tops: std::collections::BTreeSet<i32> = steps
            .mesh
            .positions
            .iter()
            .map(|p| (p.y / 0.18).round() as i32)
            .collect();
        assert_eq!(tops.len(), 9, "{tops:?}");
        // cluster: 30 to 60 small objects, many within 2 cm of a neighbour.
        let cluster = builtin("cluster").unwrap();
        let items: Vec<_> = cluster.objects[1..]
            .iter()
            .map(|o| o.mesh.bounds())
            .collect();
        assert!((30..=60).contains(&items.len()), "{}", items.len());
        assert!(items.iter().all(|b| b.diagonal() < 0.5));
        let gap = |a: &crate::aabb::Aabb, b: &crate::aabb::Aabb| {
            (a.min - b.max).max(b.min - a.max).max(Vec3::ZERO).length()
        };
        let close = (0..items.len())
            .filter(|&i| (0..items.len()).any(|j| j != i && gap(&items[i], &items[j]) < 0.02))
            .count();
        assert!(close > items.len() / 2, "only {close} items near another");
        assert_eq!(
            cluster,
            builtin("cluster").unwrap(),
            "placement is deterministic"
        );
        // ground: the main camera is low and looks almost along the ground.
        let ground = builtin("ground").unwrap();
        let cam = ground.camera;
        assert!(cam.eye.y < 0.5 && cam.forward().y.abs() < 0.1, "{cam:?}");
        assert!(ground.objects[0].mesh.bounds().size().x > 50.0);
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
