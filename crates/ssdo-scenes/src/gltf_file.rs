//! glTF 2.0 scenes (`.gltf` with its buffers, or a binary `.glb`): the triangle primitives of
//! the default scene's node tree, each in world space, and the first camera.
//!
//! A primitive's albedo is its material's base-colour factor times, where the material has a
//! base-colour texture, the texture's average colour: the PNG or JPEG (from a data URI, a file
//! beside the glTF or a `.glb` buffer view) decoded, its sRGB texels made linear, then
//! averaged. The file's first camera (`cameras[0]`, placed by the node of the scene's tree
//! that carries it), when perspective, becomes the scene's camera (see [`GltfScene`]).
//! Lights, animations and other textures are not read: the scene is lit as a bare `.obj` is
//! (`scene_file`). Errors name the file and what is wrong with it.

use std::collections::HashMap;
use std::path::Path;

use base64::Engine as _;
use glam::{Mat3, Mat4, Vec3};

use crate::aabb::Aabb;
use crate::camera::Camera;
use crate::error::SceneError;
use crate::mesh::{Mesh, is_degenerate, smooth_normals};
use crate::obj::LoadStats;
use crate::scene::Object;

/// What a glTF file holds for a scene.
#[derive(Debug, Clone, PartialEq)]
pub struct GltfScene {
    /// One object per triangle primitive, in world space.
    pub objects: Vec<Object>,
    /// What loading the meshes found.
    pub stats: LoadStats,
    /// The file's first camera, when it is a perspective one placed in the scene: the eye at
    /// its node's world-space origin, looking along the node's -Z (`target` one unit ahead)
    /// with the node's +Y up, `yfov` as the vertical field of view, `znear` as the near plane
    /// and `zfar` as the far plane (when the file gives none, far enough to hold the
    /// geometry). The aspect ratio is the render's, not the file's. `None` without a camera,
    /// for an orthographic first camera, or for one no node of the scene carries: the scene
    /// is then framed automatically, as a bare `.obj` is.
    pub camera: Option<Camera>,
}

fn error(path: &Path, message: impl Into<String>) -> SceneError {
    SceneError::Gltf {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// Reads a `.gltf` or `.glb` file: one object per triangle primitive, in world space.
pub fn load_gltf(path: impl AsRef<Path>) -> Result<(Vec<Object>, LoadStats), SceneError> {
    load_gltf_scene(path).map(|g| (g.objects, g.stats))
}

/// Reads a `.gltf` or `.glb` file: its objects and its first camera.
pub fn load_gltf_scene(path: impl AsRef<Path>) -> Result<GltfScene, SceneError> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|source| SceneError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_gltf_scene(&bytes, path)
}

/// The bytes of every buffer: the `.glb`'s binary chunk, a base64 data URI, or a file next
/// to the glTF.
fn buffers(doc: &gltf::Gltf, path: &Path) -> Result<Vec<Vec<u8>>, SceneError> {
    let base = path.parent().unwrap_or(Path::new("."));
    doc.buffers()
        .map(|b| {
            let data = match b.source() {
                gltf::buffer::Source::Bin => doc.blob.clone().ok_or_else(|| {
                    error(path, "buffer 0 refers to a binary chunk the file lacks")
                })?,
                gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
                    let (_, payload) = uri
                        .split_once(";base64,")
                        .ok_or_else(|| error(path, "a data URI that is not base64"))?;
                    base64::engine::general_purpose::STANDARD
                        .decode(payload)
                        .map_err(|e| {
                            error(path, format!("buffer {}: bad base64: {e}", b.index()))
                        })?
                }
                gltf::buffer::Source::Uri(uri) => {
                    let file = base.join(uri);
                    std::fs::read(&file).map_err(|source| SceneError::Io { path: file, source })?
                }
            };
            if data.len() < b.length() {
                return Err(error(
                    path,
                    format!(
                        "buffer {} holds {} bytes, fewer than the {} it declares (truncated?)",
                        b.index(),
                        data.len(),
                        b.length()
                    ),
                ));
            }
            Ok(data)
        })
        .collect()
}

/// Decodes base64 data URIs (`data:...;base64,...`); `None` for any other URI.
fn data_uri(uri: &str) -> Option<Result<Vec<u8>, String>> {
    let rest = uri.strip_prefix("data:")?;
    Some(match rest.split_once(";base64,") {
        Some((_, payload)) => base64::engine::general_purpose::STANDARD
            .decode(payload)
            .map_err(|e| format!("bad base64: {e}")),
        None => Err("a data URI that is not base64".to_string()),
    })
}

/// sRGB-encoded `c` in `[0, 1]` to linear.
fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The linear average colour of image `image`: its texels decoded as sRGB, made linear, then
/// averaged (alpha is not used).
fn average_color(image: &gltf::Image, data: &[Vec<u8>], path: &Path) -> Result<Vec3, SceneError> {
    let what = match image.name() {
        Some(name) => format!("image {} (`{name}`)", image.index()),
        None => format!("image {}", image.index()),
    };
    let owned;
    let (bytes, from): (&[u8], String) = match image.source() {
        gltf::image::Source::View { view, .. } => {
            let buffer = data
                .get(view.buffer().index())
                .map(Vec::as_slice)
                .unwrap_or(&[]);
            let bytes = buffer
                .get(view.offset()..view.offset() + view.length())
                .ok_or_else(|| {
                    error(
                        path,
                        format!("{what}: buffer view {} lies past its buffer", view.index()),
                    )
                })?;
            (bytes, format!("buffer view {}", view.index()))
        }
        gltf::image::Source::Uri { uri, .. } => match data_uri(uri) {
            Some(decoded) => {
                owned = decoded.map_err(|e| error(path, format!("{what}: {e}")))?;
                (&owned[..], "a data URI".to_string())
            }
            None => {
                let file = path.parent().unwrap_or(Path::new(".")).join(uri);
                owned = std::fs::read(&file).map_err(|e| {
                    error(
                        path,
                        format!("{what}: cannot read image file {}: {e}", file.display()),
                    )
                })?;
                (&owned[..], format!("image file {}", file.display()))
            }
        },
    };
    let decoded = image::load_from_memory(bytes)
        .map_err(|e| error(path, format!("{what}: cannot decode {from}: {e}")))?;
    let texels = decoded.width() as f64 * decoded.height() as f64;
    if texels == 0.0 {
        return Err(error(
            path,
            format!("{what}: the image from {from} is empty"),
        ));
    }
    let mut sum = [0.0f64; 3];
    if decoded.color().bytes_per_pixel() / decoded.color().channel_count() == 1 {
        let lut: Vec<f64> = (0..=255u8)
            .map(|v| srgb_to_linear(v as f32 / 255.0) as f64)
            .collect();
        for p in decoded.to_rgb8().pixels() {
            for (s, &v) in sum.iter_mut().zip(&p.0) {
                *s += lut[v as usize];
            }
        }
    } else {
        for p in decoded.to_rgb32f().pixels() {
            for (s, &v) in sum.iter_mut().zip(&p.0) {
                *s += srgb_to_linear(v.clamp(0.0, 1.0)) as f64;
            }
        }
    }
    Ok(Vec3::from_array(sum.map(|s| (s / texels) as f32)))
}

/// `camera` placed by a node's `world` transform, with a far plane that holds `bounds` where
/// the file gives none; `None` for an orthographic camera.
fn camera_of(camera: &gltf::Camera, world: Mat4, bounds: &Aabb) -> Option<Camera> {
    let gltf::camera::Projection::Perspective(p) = camera.projection() else {
        return None;
    };
    let eye = world.transform_point3(Vec3::ZERO);
    let forward = world.transform_vector3(Vec3::NEG_Z).normalize_or_zero();
    let up = world.transform_vector3(Vec3::Y).normalize_or_zero();
    let near = p.znear();
    let far = p.zfar().unwrap_or_else(|| {
        let radius = (bounds.diagonal() * 0.5).max(1e-3);
        let reach = if bounds.is_empty() {
            radius
        } else {
            eye.distance(bounds.center()) + radius * 3.0
        };
        reach.max(near * 2.0)
    });
    Some(Camera {
        eye,
        target: eye + forward,
        up,
        fov_y_radians: p.yfov(),
        near,
        far,
    })
}

/// Parses glTF or GLB `bytes`; `path` names the file in errors and anchors relative buffers.
pub fn parse_gltf(bytes: &[u8], path: &Path) -> Result<(Vec<Object>, LoadStats), SceneError> {
    parse_gltf_scene(bytes, path).map(|g| (g.objects, g.stats))
}

/// Parses glTF or GLB `bytes` into objects and the first camera; `path` names the file in
/// errors and anchors relative buffers and images.
pub fn parse_gltf_scene(bytes: &[u8], path: &Path) -> Result<GltfScene, SceneError> {
    let doc = gltf::Gltf::from_slice(bytes).map_err(|e| error(path, e.to_string()))?;
    let data = buffers(&doc, path)?;
    let scene = doc
        .default_scene()
        .or_else(|| doc.scenes().next())
        .ok_or_else(|| error(path, "no scene"))?;
    let mut objects = Vec::new();
    let mut stats = LoadStats::default();
    let mut textures = Textures {
        data: &data,
        path,
        averages: HashMap::new(),
    };
    // The node placing the first camera (the first one found, should several carry it).
    let mut camera_node: Option<(gltf::Camera, Mat4)> = None;
    let mut stack: Vec<(gltf::Node, Mat4)> = scene.nodes().map(|n| (n, Mat4::IDENTITY)).collect();
    while let Some((node, parent)) = stack.pop() {
        let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        stack.extend(node.children().map(|c| (c, world)));
        if let Some(c) = node.camera()
            && c.index() == 0
            && camera_node.is_none()
        {
            camera_node = Some((c, world));
        }
        let Some(mesh) = node.mesh() else { continue };
        for (k, prim) in mesh.primitives().enumerate() {
            if prim.mode() != gltf::mesh::Mode::Triangles {
                continue; // points, lines and strips occlude nothing the way triangles do
            }
            let name = format!("{}/{k}", mesh.name().unwrap_or("mesh"));
            if let Some(o) = object(&prim, &data, world, &name, path, &mut stats, &mut textures)? {
                objects.push(o);
            }
        }
    }
    if objects.is_empty() {
        return Err(SceneError::EmptyMesh {
            path: path.to_path_buf(),
            degenerate_skipped: stats.degenerate_skipped,
        });
    }
    let bounds = objects
        .iter()
        .fold(Aabb::EMPTY, |b, o| b.union(o.mesh.bounds()));
    let camera = match camera_node {
        Some((c, world)) => camera_of(&c, world, &bounds),
        None => None,
    };
    if let Some(c) = &camera {
        c.validate(&path.display().to_string())
            .map_err(|e| error(path, format!("camera 0: {e}")))?;
    }
    Ok(GltfScene {
        objects,
        stats,
        camera,
    })
}

/// Each image's average colour, decoded once however many materials use it.
struct Textures<'a> {
    data: &'a [Vec<u8>],
    path: &'a Path,
    averages: HashMap<usize, Vec3>,
}

impl Textures<'_> {
    fn average(&mut self, image: &gltf::Image) -> Result<Vec3, SceneError> {
        if let Some(&c) = self.averages.get(&image.index()) {
            return Ok(c);
        }
        let c = average_color(image, self.data, self.path)?;
        self.averages.insert(image.index(), c);
        Ok(c)
    }
}

/// One triangle primitive in world space; `None` when every triangle is degenerate.
fn object(
    prim: &gltf::Primitive,
    data: &[Vec<u8>],
    world: Mat4,
    name: &str,
    path: &Path,
    stats: &mut LoadStats,
    textures: &mut Textures,
) -> Result<Option<Object>, SceneError> {
    let reader = prim.reader(|b| data.get(b.index()).map(|d| d.as_slice()));
    let positions: Vec<Vec3> = reader
        .read_positions()
        .ok_or_else(|| error(path, format!("{name}: no POSITION attribute")))?
        .map(|p| world.transform_point3(Vec3::from_array(p)))
        .collect();
    if !positions.iter().all(|p| p.is_finite()) {
        return Err(error(path, format!("{name}: a position is not finite")));
    }
    let normal_matrix = Mat3::from_mat4(world).inverse().transpose();
    let given: Option<Vec<Vec3>> = reader.read_normals().map(|ns| {
        ns.map(|n| (normal_matrix * Vec3::from_array(n)).normalize_or_zero())
            .collect()
    });
    let flat: Vec<u32> = match reader.read_indices() {
        Some(ix) => ix.into_u32().collect(),
        None => (0..positions.len() as u32).collect(),
    };
    if !flat.len().is_multiple_of(3) {
        return Err(error(
            path,
            format!(
                "{name}: {} indices, not a whole number of triangles",
                flat.len()
            ),
        ));
    }
    if let Some(&bad) = flat.iter().find(|&&i| i as usize >= positions.len()) {
        return Err(error(
            path,
            format!("{name}: index {bad} past its {} vertices", positions.len()),
        ));
    }
    // A mirroring transform turns the winding over; keep triangles counter-clockwise.
    let mirrored = world.determinant() < 0.0;
    let mut indices = Vec::with_capacity(flat.len() / 3);
    for t in flat.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]];
        if is_degenerate(
            positions[a as usize],
            positions[b as usize],
            positions[c as usize],
        ) {
            stats.degenerate_skipped += 1;
            continue;
        }
        indices.push(if mirrored { [a, c, b] } else { [a, b, c] });
    }
    if indices.is_empty() {
        return Ok(None);
    }
    let usable = |n: &Vec3| n.length_squared() > 0.5;
    let normals = match &given {
        Some(ns) if ns.len() == positions.len() && ns.iter().all(usable) => ns.clone(),
        _ => {
            let existing = given.unwrap_or_default();
            let wanted = |i: usize| existing.get(i).is_none_or(|n| !usable(n));
            stats.computed_normals += (0..positions.len()).filter(|&i| wanted(i)).count();
            smooth_normals(&positions, &indices, wanted, &existing)
        }
    };
    stats.vertices += positions.len();
    stats.triangles += indices.len();
    let material = prim.material();
    let albedo = if material.index().is_none() {
        crate::scene_file::DEFAULT_ALBEDO // glTF's default material is white; ours is grey
    } else {
        let pbr = material.pbr_metallic_roughness();
        let [r, g, b, _] = pbr.base_color_factor();
        let texture = match pbr.base_color_texture() {
            Some(info) => textures.average(&info.texture().source())?,
            None => Vec3::ONE,
        };
        (Vec3::new(r, g, b) * texture).clamp(Vec3::ZERO, Vec3::ONE)
    };
    Ok(Some(Object {
        name: name.to_string(),
        mesh: Mesh {
            positions,
            normals,
            indices,
        },
        albedo,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit quad in the xz-plane (two triangles, u16 indices, no normals) as a buffer.
    fn quad_buffer() -> Vec<u8> {
        let mut b = Vec::new();
        for p in [
            [0.0f32, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 0.0, -1.0],
            [0.0, 0.0, -1.0],
        ] {
            for v in p {
                b.extend_from_slice(&v.to_le_bytes());
            }
        }
        for i in [0u16, 1, 2, 0, 2, 3] {
            b.extend_from_slice(&i.to_le_bytes());
        }
        b
    }

    /// The glTF JSON of the quad under a node translated by (0, 2, 0) and scaled by 3, with a
    /// red material; `buffer_uri` None means the GLB binary chunk.
    fn quad_json(buffer_uri: Option<String>, len: usize) -> String {
        let uri = buffer_uri.map_or(String::new(), |u| format!(r#""uri": "{u}","#));
        format!(
            r#"{{
  "asset": {{"version": "2.0"}},
  "scene": 0,
  "scenes": [{{"nodes": [0]}}],
  "nodes": [{{"mesh": 0, "translation": [0, 2, 0], "scale": [3, 3, 3]}}],
  "meshes": [{{"name": "quad", "primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 1, "material": 0}}]}}],
  "materials": [{{"pbrMetallicRoughness": {{"baseColorFactor": [0.8, 0.1, 0.1, 1.0]}}}}],
  "buffers": [{{{uri} "byteLength": {len}}}],
  "bufferViews": [
    {{"buffer": 0, "byteOffset": 0, "byteLength": 48}},
    {{"buffer": 0, "byteOffset": 48, "byteLength": 12}}
  ],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, -1], "max": [1, 0, 0]}},
    {{"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"}}
  ]
}}"#
        )
    }

    /// A GLB container of `json` and `bin` (both padded to 4 bytes).
    fn glb(json: &str, bin: &[u8]) -> Vec<u8> {
        let mut j = json.as_bytes().to_vec();
        while !j.len().is_multiple_of(4) {
            j.push(b' ');
        }
        let mut b = bin.to_vec();
        while !b.len().is_multiple_of(4) {
            b.push(0);
        }
        let total = 12 + 8 + j.len() + 8 + b.len();
        let mut out = Vec::new();
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(j.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&j);
        out.extend_from_slice(&(b.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&b);
        out
    }

    fn check_quad(objects: &[Object], stats: &LoadStats) {
        assert_eq!(objects.len(), 1);
        let o = &objects[0];
        assert_eq!(o.name, "quad/0");
        assert_eq!(stats.triangles, 2);
        assert_eq!(stats.computed_normals, 4);
        // The node's transform: scaled by 3, lifted by 2.
        let b = o.mesh.bounds();
        assert!((b.min - Vec3::new(0.0, 2.0, -3.0)).length() < 1e-6, "{b:?}");
        assert!((b.max - Vec3::new(3.0, 2.0, 0.0)).length() < 1e-6, "{b:?}");
        // Counter-clockwise seen from above: the computed normals face +y.
        assert!(
            o.mesh
                .normals
                .iter()
                .all(|n| (*n - Vec3::Y).length() < 1e-5)
        );
        assert!((o.albedo - Vec3::new(0.8, 0.1, 0.1)).length() < 1e-6);
    }

    #[test]
    fn a_gltf_with_a_data_uri_and_a_glb_give_the_same_world_space_quad() {
        let bin = quad_buffer();
        let uri = format!(
            "data:application/octet-stream;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(&bin)
        );
        let json = quad_json(Some(uri), bin.len());
        let (objects, stats) = parse_gltf(json.as_bytes(), Path::new("quad.gltf")).unwrap();
        check_quad(&objects, &stats);
        let file = glb(&quad_json(None, bin.len()), &bin);
        let (objects, stats) = parse_gltf(&file, Path::new("quad.glb")).unwrap();
        check_quad(&objects, &stats);
    }

    #[test]
    fn an_external_buffer_loads_beside_the_file_and_a_missing_one_names_it() {
        let dir = std::env::temp_dir().join(format!("ssdo-gltf-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bin = quad_buffer();
        std::fs::write(dir.join("quad.bin"), &bin).unwrap();
        let path = dir.join("quad.gltf");
        std::fs::write(&path, quad_json(Some("quad.bin".into()), bin.len())).unwrap();
        let (objects, stats) = load_gltf(&path).unwrap();
        check_quad(&objects, &stats);
        let scene = crate::load_scene(&path).unwrap();
        assert_eq!(scene.triangle_count(), 2);
        std::fs::remove_file(dir.join("quad.bin")).unwrap();
        let e = load_gltf(&path).unwrap_err().to_string();
        assert!(e.contains("quad.bin"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn truncated_and_broken_files_are_errors_that_name_the_problem() {
        let bin = quad_buffer();
        let file = glb(&quad_json(None, bin.len()), &bin);
        for cut in [0, 11, 30, file.len() - 20] {
            let e = parse_gltf(&file[..cut], Path::new("cut.glb"));
            let e = e.map(|_| ()).unwrap_err().to_string();
            assert!(e.starts_with("cut.glb:"), "{cut}: {e}");
        }
        // An index past the vertices.
        let mut bad = bin.clone();
        bad[48..50].copy_from_slice(&9u16.to_le_bytes());
        let e = parse_gltf(
            &glb(&quad_json(None, bad.len()), &bad),
            Path::new("bad.glb"),
        )
        .map(|_| ())
        .unwrap_err()
        .to_string();
        assert!(e.contains("index 9 past its 4 vertices"), "{e}");
        let e = parse_gltf(b"{ not json", Path::new("x.gltf"))
            .map(|_| ())
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("x.gltf:"), "{e}");
    }

    /// A 2x2 PNG of sRGB texels red, green, blue and grey 188, and its linear average.
    fn texture_png() -> (Vec<u8>, Vec3) {
        let texels = [[255u8, 0, 0], [0, 255, 0], [0, 0, 255], [188, 188, 188]];
        let mut img = image::RgbImage::new(2, 2);
        for (p, t) in img.pixels_mut().zip(texels) {
            p.0 = t;
        }
        let mut png = Vec::new();
        img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
            .unwrap();
        // sRGB 188/255 in linear light, from the sRGB transfer function.
        let grey = ((188.0f32 / 255.0 + 0.055) / 1.055).powf(2.4);
        assert!((grey - 0.5029).abs() < 1e-3, "{grey}");
        (png, Vec3::splat((1.0 + grey) / 4.0))
    }

    /// The quad (as in `quad_json`) with a base-colour factor and texture from `image` (the
    /// JSON of images[0]), and a camera node: the child, translated by (0, 0, 4) and turned
    /// 90 degrees about +y, of a node translated by (1, 2, 0). `camera` is cameras[0]'s JSON.
    fn textured_json(buffer_uri: Option<String>, len: usize, image: &str, camera: &str) -> String {
        let uri = buffer_uri.map_or(String::new(), |u| format!(r#""uri": "{u}","#));
        let h = std::f32::consts::FRAC_1_SQRT_2;
        format!(
            r#"{{
  "asset": {{"version": "2.0"}},
  "scene": 0,
  "scenes": [{{"nodes": [0, 1]}}],
  "nodes": [
    {{"mesh": 0}},
    {{"translation": [1, 2, 0], "children": [2]}},
    {{"camera": 0, "translation": [0, 0, 4], "rotation": [0, {h}, 0, {h}]}}
  ],
  "cameras": [{camera}],
  "meshes": [{{"name": "quad", "primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 1, "material": 0}}]}}],
  "materials": [{{"pbrMetallicRoughness": {{"baseColorFactor": [0.8, 0.5, 1.0, 1.0], "baseColorTexture": {{"index": 0}}}}}}],
  "textures": [{{"source": 0}}],
  "images": [{image}],
  "buffers": [{{{uri} "byteLength": {len}}}],
  "bufferViews": [
    {{"buffer": 0, "byteOffset": 0, "byteLength": 48}},
    {{"buffer": 0, "byteOffset": 48, "byteLength": 12}},
    {{"buffer": 0, "byteOffset": 60, "byteLength": {png_len}}}
  ],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, -1], "max": [1, 0, 0]}},
    {{"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"}}
  ]
}}"#,
            png_len = len.saturating_sub(60).max(1)
        )
    }

    const PERSPECTIVE: &str =
        r#"{"type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.05, "zfar": 100}}"#;
    const INFINITE: &str = r#"{"type": "perspective", "perspective": {"yfov": 0.9, "znear": 0.1}}"#;

    fn data_uri_of(mime: &str, bytes: &[u8]) -> String {
        format!(
            "data:{mime};base64,{}",
            base64::engine::general_purpose::STANDARD.encode(bytes)
        )
    }

    fn check_camera(c: &Camera, fov: f32) {
        assert!((c.eye - Vec3::new(1.0, 2.0, 4.0)).length() < 1e-5, "{c:?}");
        // -Z turned 90 degrees about +y is -x.
        assert!(
            (c.target - Vec3::new(0.0, 2.0, 4.0)).length() < 1e-5,
            "{c:?}"
        );
        assert!((c.up - Vec3::Y).length() < 1e-5, "{c:?}");
        assert_eq!(c.fov_y_radians, fov);
        c.validate("camera").unwrap();
    }

    #[test]
    fn the_first_camera_and_the_texture_average_from_data_uris_and_a_glb() {
        let (png, average) = texture_png();
        let expected = Vec3::new(0.8, 0.5, 1.0) * average;
        // Linear averaging, not an average of the sRGB values.
        assert!((expected.x - 0.8 * (1.0 + 188.0 / 255.0) / 4.0).abs() > 0.03);

        let bin = quad_buffer();
        let image = format!(r#"{{"uri": "{}"}}"#, data_uri_of("image/png", &png));
        let json = textured_json(
            Some(data_uri_of("application/octet-stream", &bin)),
            bin.len(),
            &image,
            PERSPECTIVE,
        );
        let g = parse_gltf_scene(json.as_bytes(), Path::new("textured.gltf")).unwrap();
        assert_eq!(g.objects.len(), 1);
        assert!(
            (g.objects[0].albedo - expected).length() < 1e-5,
            "{}",
            g.objects[0].albedo
        );
        let c = g.camera.expect("a camera");
        check_camera(&c, 0.7);
        assert_eq!((c.near, c.far), (0.05, 100.0));

        // The same in a .glb, the PNG in a buffer view, with no far plane.
        let mut glb_bin = bin.clone();
        glb_bin.extend_from_slice(&png);
        let image = r#"{"bufferView": 2, "mimeType": "image/png"}"#;
        let file = glb(
            &textured_json(None, glb_bin.len(), image, INFINITE),
            &glb_bin,
        );
        let g = parse_gltf_scene(&file, Path::new("textured.glb")).unwrap();
        assert!(
            (g.objects[0].albedo - expected).length() < 1e-5,
            "{}",
            g.objects[0].albedo
        );
        let c = g.camera.expect("a camera");
        check_camera(&c, 0.9);
        // Far enough to hold the quad (at most about 6 units from the eye).
        assert!(c.near == 0.1 && c.far > 6.0, "{c:?}");

        // load_scene: the file's camera, not a framed one.
        let dir = crate::test_util::temp_dir("gltf-camera");
        let path = dir.join("textured.glb");
        std::fs::write(&path, &file).unwrap();
        let scene = crate::load_scene(&path).unwrap();
        assert_eq!(scene.camera, c);
        assert!((scene.objects[0].albedo - expected).length() < 1e-5);
    }

    #[test]
    fn an_orthographic_or_no_camera_is_framed_and_an_external_image_loads() {
        let (png, average) = texture_png();
        let dir = crate::test_util::temp_dir("gltf-ortho");
        let bin = quad_buffer();
        std::fs::write(dir.join("quad.bin"), &bin).unwrap();
        std::fs::write(dir.join("tex.png"), &png).unwrap();
        let ortho = r#"{"type": "orthographic", "orthographic": {"xmag": 1, "ymag": 1, "znear": 0.1, "zfar": 10}}"#;
        let path = dir.join("ortho.gltf");
        let json = textured_json(
            Some("quad.bin".into()),
            bin.len(),
            r#"{"uri": "tex.png"}"#,
            ortho,
        );
        std::fs::write(&path, json).unwrap();
        let g = load_gltf_scene(&path).unwrap();
        assert_eq!(g.camera, None);
        assert!((g.objects[0].albedo - Vec3::new(0.8, 0.5, 1.0) * average).length() < 1e-5);
        let scene = crate::load_scene(&path).unwrap();
        let framed = Camera::frame(&scene.bounds(), crate::camera::DEFAULT_FOV_Y_RADIANS);
        assert_eq!(scene.camera, framed);
        // The first test file has no camera at all.
        let (_, stats) = load_gltf(&path).unwrap();
        assert_eq!(stats.triangles, 2);
        let plain = parse_gltf_scene(
            quad_json(
                Some(data_uri_of("application/octet-stream", &bin)),
                bin.len(),
            )
            .as_bytes(),
            Path::new("plain.gltf"),
        )
        .unwrap();
        assert_eq!(plain.camera, None);
    }

    #[test]
    fn a_missing_or_undecodable_image_names_the_file_and_the_problem() {
        let dir = crate::test_util::temp_dir("gltf-bad-image");
        let bin = quad_buffer();
        let buffer = Some(data_uri_of("application/octet-stream", &bin));
        let path = dir.join("missing.gltf");
        let json = textured_json(
            buffer.clone(),
            bin.len(),
            r#"{"uri": "nowhere.png"}"#,
            PERSPECTIVE,
        );
        std::fs::write(&path, json).unwrap();
        let e = load_gltf_scene(&path).unwrap_err().to_string();
        assert!(
            e.contains("missing.gltf") && e.contains("nowhere.png"),
            "{e}"
        );
        assert!(e.contains("cannot read image file"), "{e}");

        let garbage = format!(
            r#"{{"uri": "{}"}}"#,
            data_uri_of("image/png", b"not a png at all")
        );
        let json = textured_json(buffer, bin.len(), &garbage, PERSPECTIVE);
        let e = parse_gltf_scene(json.as_bytes(), Path::new("garbage.gltf"))
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("garbage.gltf:") && e.contains("image 0: cannot decode"),
            "{e}"
        );
    }
}
