//! glTF 2.0 scenes (`.gltf` with its buffers, or a binary `.glb`): the triangle primitives of
//! the default scene's node tree, each in world space with its material's base colour as the
//! albedo. Cameras, lights, textures and animations are not read: the scene is framed and lit
//! as a bare `.obj` is (`scene_file`). Errors name the file and what is wrong with it.

use std::path::Path;

use base64::Engine as _;
use glam::{Mat3, Mat4, Vec3};

use crate::error::SceneError;
use crate::mesh::{Mesh, is_degenerate, smooth_normals};
use crate::obj::LoadStats;
use crate::scene::Object;

fn error(path: &Path, message: impl Into<String>) -> SceneError {
    SceneError::Gltf {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// Reads a `.gltf` or `.glb` file: one object per triangle primitive, in world space.
pub fn load_gltf(path: impl AsRef<Path>) -> Result<(Vec<Object>, LoadStats), SceneError> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|source| SceneError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_gltf(&bytes, path)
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

/// Parses glTF or GLB `bytes`; `path` names the file in errors and anchors relative buffers.
pub fn parse_gltf(bytes: &[u8], path: &Path) -> Result<(Vec<Object>, LoadStats), SceneError> {
    let doc = gltf::Gltf::from_slice(bytes).map_err(|e| error(path, e.to_string()))?;
    let data = buffers(&doc, path)?;
    let scene = doc
        .default_scene()
        .or_else(|| doc.scenes().next())
        .ok_or_else(|| error(path, "no scene"))?;
    let mut objects = Vec::new();
    let mut stats = LoadStats::default();
    let mut stack: Vec<(gltf::Node, Mat4)> = scene.nodes().map(|n| (n, Mat4::IDENTITY)).collect();
    while let Some((node, parent)) = stack.pop() {
        let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        stack.extend(node.children().map(|c| (c, world)));
        let Some(mesh) = node.mesh() else { continue };
        for (k, prim) in mesh.primitives().enumerate() {
            if prim.mode() != gltf::mesh::Mode::Triangles {
                continue; // points, lines and strips occlude nothing the way triangles do
            }
            let name = format!("{}/{k}", mesh.name().unwrap_or("mesh"));
            if let Some(o) = object(&prim, &data, world, &name, path, &mut stats)? {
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
    Ok((objects, stats))
}

/// One triangle primitive in world space; `None` when every triangle is degenerate.
fn object(
    prim: &gltf::Primitive,
    data: &[Vec<u8>],
    world: Mat4,
    name: &str,
    path: &Path,
    stats: &mut LoadStats,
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
        let [r, g, b, _] = material.pbr_metallic_roughness().base_color_factor();
        Vec3::new(r, g, b).clamp(Vec3::ZERO, Vec3::ONE)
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
}
