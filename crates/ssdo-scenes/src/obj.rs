//! Wavefront OBJ through [`tobj`] (triangulated, single index), with errors that name the
//! file and the 1-based line.
//!
//! `v`, `vn`, `vt` and `f` with `v`, `v/vt`, `v//vn` and `v/vt/vn` references, negative
//! (relative) indices and polygons (fan-triangulated) are read by tobj. Comments, polylines
//! (`l`) and grouping or material statements (`o`, `g`, `s`, `usemtl`, `mtllib`, ...) add no
//! geometry; `.mtl` files are not read.
//!
//! tobj's errors carry no line, and it accepts some statements this loader refuses (a face
//! of one or two corners becomes a point or a line, `nan` is a number, a face may name a
//! vertex defined after it, `3//` reads as `3`). So one pass over the text (`check`) finds
//! the first such statement and its line, without building anything; where tobj itself
//! refuses a file, the line is the first at which tobj refuses the file cut short there.
//!
//! Vertices are the distinct (position, normal) pairs of the faces kept (texture coordinates
//! do not split them); corners without a usable `vn` get smooth, area-weighted normals.

use std::collections::HashMap;
use std::path::Path;

use glam::Vec3;
use serde::{Deserialize, Serialize};

use crate::error::{ObjErrorKind, SceneError};
use crate::mesh::{Mesh, is_degenerate, smooth_normals};

/// What loading a mesh found.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct LoadStats {
    /// Vertices in the resulting mesh (unique position/normal pairs).
    pub vertices: usize,
    /// Triangles kept.
    pub triangles: usize,
    /// Triangles dropped because they had zero area or repeated a vertex.
    pub degenerate_skipped: usize,
    /// Vertices whose normal was computed (no usable `vn` in the file).
    pub computed_normals: usize,
}

/// Reads and parses the OBJ file at `path`.
pub fn load_obj(path: impl AsRef<Path>) -> Result<(Mesh, LoadStats), SceneError> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|source| SceneError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_obj(&String::from_utf8_lossy(&bytes), path)
}

/// Parses OBJ `text`; `path` is only used to name the file in errors.
pub fn parse_obj(text: &str, path: &Path) -> Result<(Mesh, LoadStats), SceneError> {
    let err = |line, kind| SceneError::Obj {
        path: path.to_path_buf(),
        line,
        kind,
    };
    let lines = statements(text);
    let checked = check(&lines);
    match (checked, tobj_load(&lines.join("\n"))) {
        (Ok(normal_flags), Ok(models)) => build(&models, &normal_flags, path, lines.len()),
        (Err((line, kind)), Ok(_)) => Err(err(line, kind)),
        (checked, Err(_)) => {
            let (at, reason) = first_refused_line(&lines);
            match checked {
                Err((line, kind)) if line <= at => Err(err(line, kind)),
                _ => Err(err(at, ObjErrorKind::Refused { reason })),
            }
        }
    }
}

/// The lines as tobj is given them: comments cut off and polylines (`l`, which tobj would
/// read as faces) blanked, one entry per line of `text` so that line numbers carry over.
fn statements(text: &str) -> Vec<&str> {
    text.lines()
        .map(|raw| {
            let content = raw.split('#').next().unwrap_or("");
            match content.split_whitespace().next() {
                Some("l") => "",
                _ => content,
            }
        })
        .collect()
}

fn tobj_load(text: &str) -> Result<Vec<tobj::Model>, tobj::LoadError> {
    // `..Default::default()` covers the fields tobj's `merging` and `reordering` features add.
    #[allow(clippy::needless_update)]
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    // Materials are not read: every `mtllib` yields none.
    let (models, _) = tobj::load_obj_buf(&mut text.as_bytes(), &options, |_| {
        Ok((Vec::new(), HashMap::new()))
    })?;
    Ok(models)
}

/// The 1-based line at which tobj first refuses the file cut short after it, and why; the
/// whole of `lines` must be refused. Bisects, so a refused file costs O(n log n).
fn first_refused_line(lines: &[&str]) -> (usize, tobj::LoadError) {
    let refused = |k: usize| tobj_load(&lines[..k].join("\n")).err();
    let mut reason = refused(lines.len()).unwrap_or(tobj::LoadError::GenericFailure);
    // Invariant: the first `lo` lines load, the first `hi` do not.
    let (mut lo, mut hi) = (0, lines.len());
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        match refused(mid) {
            Some(e) => (hi, reason) = (mid, e),
            None => lo = mid,
        }
    }
    (hi, reason)
}

/// Finds the first statement this loader refuses, with its 1-based line. For a file it
/// accepts, returns for every corner of the triangulated faces, in file order (the order of
/// tobj's indices), whether that corner names a normal.
fn check(lines: &[&str]) -> Result<Vec<bool>, (usize, ObjErrorKind)> {
    let mut counts = Counts::default();
    let mut flags = Vec::new();
    for (i, content) in lines.iter().enumerate() {
        let line = i + 1;
        let mut tokens = content.split_whitespace();
        let Some(keyword) = tokens.next() else {
            continue;
        };
        let rest: Vec<&str> = tokens.collect();
        match keyword {
            "v" | "vn" | "vt" => {
                let min = if keyword == "vt" { 1 } else { 3 };
                numbers(keyword, &rest, min).map_err(|k| (line, k))?;
                match keyword {
                    "v" => counts.positions += 1,
                    "vn" => counts.normals += 1,
                    _ => counts.texcoords += 1,
                }
            }
            "f" => {
                if rest.len() < 3 {
                    return Err((line, too_few("f", 3, rest.len())));
                }
                let corners = rest
                    .iter()
                    .map(|t| counts.corner(t))
                    .collect::<Result<Vec<bool>, _>>()
                    .map_err(|k| (line, k))?;
                // tobj fans polygons from their first corner, as (0, k, k + 1).
                for k in 1..corners.len() - 1 {
                    flags.extend([corners[0], corners[k], corners[k + 1]]);
                }
            }
            // Grouping, smoothing, materials, points, free-form: not needed here.
            _ => {}
        }
    }
    Ok(flags)
}

fn too_few(keyword: &str, expected: usize, found: usize) -> ObjErrorKind {
    ObjErrorKind::TooFewValues {
        keyword: keyword.to_string(),
        expected,
        found,
    }
}

fn numbers(keyword: &str, tokens: &[&str], min: usize) -> Result<(), ObjErrorKind> {
    if tokens.len() < min {
        return Err(too_few(keyword, min, tokens.len()));
    }
    match tokens
        .iter()
        .find(|t| !t.parse::<f32>().is_ok_and(f32::is_finite))
    {
        Some(t) => Err(ObjErrorKind::BadNumber {
            token: t.to_string(),
        }),
        None => Ok(()),
    }
}

/// How many of each element the statements so far define.
#[derive(Default)]
struct Counts {
    positions: usize,
    texcoords: usize,
    normals: usize,
}

impl Counts {
    /// Checks one `v[/vt[/vn]]` corner; returns whether it names a normal.
    fn corner(&self, token: &str) -> Result<bool, ObjErrorKind> {
        let bad = || ObjErrorKind::BadFaceVertex {
            token: token.to_string(),
        };
        let parts: Vec<&str> = token.split('/').collect();
        if parts.len() > 3 || parts[0].is_empty() {
            return Err(bad());
        }
        index(parts[0], "vertex", self.positions)?;
        if let Some(&vt) = parts.get(1)
            && !vt.is_empty()
        {
            index(vt, "texcoord", self.texcoords)?;
        }
        match parts.get(2) {
            Some(&"") => Err(bad()),
            Some(vn) => index(vn, "normal", self.normals).map(|()| true),
            None => Ok(false),
        }
    }
}

/// Checks a 1-based (or negative, relative) OBJ index against the `count` elements so far.
fn index(token: &str, what: &'static str, count: usize) -> Result<(), ObjErrorKind> {
    let i: i64 = match token.parse() {
        Ok(i) if i != 0 => i,
        _ => {
            return Err(ObjErrorKind::BadIndex {
                token: token.to_string(),
            });
        }
    };
    let resolved = if i > 0 { i - 1 } else { count as i64 + i };
    if resolved < 0 || resolved >= count as i64 {
        return Err(ObjErrorKind::IndexOutOfRange {
            what,
            index: i,
            count,
        });
    }
    Ok(())
}

/// Which of a tobj model's vertices came with a normal, and that normal. tobj's single-index
/// mesh lists a normal only for the vertices whose corner named one, so where a model mixes
/// corners with and without normals, `flags` (from `check`, one per corner of `indices`)
/// says which vertices they belong to: a vertex is numbered where it first appears.
fn model_normals(mesh: &tobj::Mesh, flags: &[bool]) -> Vec<Option<Vec3>> {
    let count = mesh.positions.len() / 3;
    let normal = |k: usize| Vec3::from_slice(&mesh.normals[3 * k..3 * k + 3]);
    if mesh.normals.len() == mesh.positions.len() {
        return (0..count).map(|k| Some(normal(k))).collect();
    }
    if mesh.normals.is_empty() || flags.len() != mesh.indices.len() {
        return vec![None; count];
    }
    let mut has = vec![false; count];
    let mut seen = 0;
    for (&i, &flag) in mesh.indices.iter().zip(flags) {
        if i as usize == seen && seen < count {
            has[seen] = flag;
            seen += 1;
        }
    }
    if has.iter().filter(|&&h| h).count() * 3 != mesh.normals.len() {
        debug_assert!(
            false,
            "tobj's normals do not match the corners that name one"
        );
        return vec![None; count];
    }
    let mut next = 0;
    has.iter()
        .map(|&h| {
            h.then(|| {
                next += 1;
                normal(next - 1)
            })
        })
        .collect()
}

/// A vertex as welded: the bits of its position and of the normal the file gave it.
type VertexKey = ([u32; 3], Option<[u32; 3]>);

fn build(
    models: &[tobj::Model],
    flags: &[bool],
    path: &Path,
    line_count: usize,
) -> Result<(Mesh, LoadStats), SceneError> {
    let mut stats = LoadStats::default();
    let mut vertex_of: HashMap<VertexKey, u32> = HashMap::new();
    let mut positions: Vec<Vec3> = Vec::new();
    let mut given: Vec<Option<Vec3>> = Vec::new();
    let mut indices: Vec<[u32; 3]> = Vec::new();
    let mut corner = 0;
    for model in models {
        let mesh = &model.mesh;
        let n = mesh.indices.len();
        let model_flags = flags.get(corner..corner + n).unwrap_or(&[]);
        corner += n;
        let normals = model_normals(mesh, model_flags);
        let position = |k: usize| Vec3::from_slice(&mesh.positions[3 * k..3 * k + 3]);
        for tri in mesh.indices.chunks_exact(3) {
            let ks = [tri[0], tri[1], tri[2]].map(|i| i as usize);
            let [a, b, c] = ks.map(position);
            if is_degenerate(a, b, c) {
                stats.degenerate_skipped += 1;
                continue;
            }
            let mut out = [0u32; 3];
            for (o, k) in out.iter_mut().zip(ks) {
                let p = position(k);
                let n = normals.get(k).copied().flatten();
                let key = (
                    p.to_array().map(f32::to_bits),
                    n.map(|n| n.to_array().map(f32::to_bits)),
                );
                *o = match vertex_of.get(&key) {
                    Some(&v) => v,
                    None => {
                        let v = u32::try_from(positions.len()).map_err(|_| SceneError::Obj {
                            path: path.to_path_buf(),
                            line: line_count,
                            kind: ObjErrorKind::TooManyVertices,
                        })?;
                        vertex_of.insert(key, v);
                        positions.push(p);
                        given.push(n.and_then(Vec3::try_normalize));
                        v
                    }
                };
            }
            indices.push(out);
        }
    }
    if indices.is_empty() {
        return Err(SceneError::EmptyMesh {
            path: path.to_path_buf(),
            degenerate_skipped: stats.degenerate_skipped,
        });
    }
    let existing: Vec<Vec3> = given.iter().map(|n| n.unwrap_or(Vec3::Y)).collect();
    let normals = smooth_normals(&positions, &indices, |i| given[i].is_none(), &existing);
    stats.vertices = positions.len();
    stats.triangles = indices.len();
    stats.computed_normals = given.iter().filter(|n| n.is_none()).count();
    Ok((
        Mesh {
            positions,
            normals,
            indices,
        },
        stats,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::temp_file;
    use std::path::PathBuf;

    fn parse_err(text: &str) -> (SceneError, PathBuf) {
        let path = temp_file("bad.obj", text);
        (load_obj(&path).expect_err("should fail"), path)
    }

    #[test]
    fn parses_small_file_with_all_face_forms() {
        let text = "\
# a unit quad, a polygon and a triangle with normals
o thing
g group
usemtl stone
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
vt 0 0
vt 1 0
vt 1 1
vn 0 0 1
f 1 2 3 4
f 1/1 2/2 3/3
f 1//1 2//1 3//1
f -4/1/1 -3/2/1 -2/3/1   # negative indices: vertices 1, 2, 3
s off
f 1 3 4\r
";
        let path = temp_file("small.obj", text);
        let (mesh, stats) = load_obj(&path).unwrap();
        assert_eq!(stats.triangles, 2 + 1 + 1 + 1 + 1);
        assert_eq!(stats.degenerate_skipped, 0);
        assert_eq!(mesh.triangle_count(), 6);
        // Unique (position, normal) pairs: 4 without normals, 3 with.
        assert_eq!(stats.vertices, 7);
        assert_eq!(stats.computed_normals, 4);
        for n in &mesh.normals {
            assert!((*n - Vec3::Z).length() < 1e-6, "normal {n}");
        }
        mesh.validate("small").unwrap();
    }

    #[test]
    fn missing_file_names_the_file() {
        let path = std::env::temp_dir().join("ssdo-scenes-definitely-missing-xyz.obj");
        let err = load_obj(&path).unwrap_err();
        assert!(matches!(err, SceneError::Io { .. }));
        assert!(
            err.to_string()
                .contains("ssdo-scenes-definitely-missing-xyz.obj")
        );
    }

    #[test]
    fn truncated_face_line_names_file_and_line() {
        let (err, path) = parse_err("v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2");
        let msg = err.to_string();
        assert!(matches!(err, SceneError::Obj { line: 5, .. }), "{msg}");
        assert!(msg.contains(&format!("{}:5:", path.display())), "{msg}");
    }

    #[test]
    fn truncated_vertex_at_end_of_file_names_the_line() {
        let (err, _) = parse_err("v 0 0 0\nv 1 0 0\nv 0 1");
        assert!(
            matches!(
                &err,
                SceneError::Obj {
                    line: 3,
                    kind: ObjErrorKind::TooFewValues { .. },
                    ..
                }
            ),
            "{err}"
        );
    }

    #[test]
    fn out_of_range_index_names_the_line() {
        let (err, path) = parse_err("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 4\n");
        let msg = err.to_string();
        assert!(
            matches!(
                &err,
                SceneError::Obj {
                    line: 5,
                    kind: ObjErrorKind::IndexOutOfRange {
                        index: 4,
                        count: 3,
                        ..
                    },
                    ..
                }
            ),
            "{msg}"
        );
        assert!(msg.contains(&format!("{}:5:", path.display())), "{msg}");
        let (err, _) = parse_err("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 2 3\n");
        assert!(matches!(err, SceneError::Obj { line: 4, .. }), "{err}");
        let (err, _) = parse_err("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//2 2//1 3//1\n");
        assert!(matches!(err, SceneError::Obj { line: 5, .. }), "{err}");
    }

    #[test]
    fn non_number_names_file_line_and_token() {
        let (err, path) = parse_err("v 0 0 0\nv 1 zero 0\n");
        let msg = err.to_string();
        assert!(msg.contains(&path.display().to_string()), "{msg}");
        assert!(msg.contains(":2:"), "{msg}");
        assert!(msg.contains("`zero`"), "{msg}");
        let (err, _) = parse_err("v 0 0 nan\n");
        assert!(err.to_string().contains("`nan`"), "{err}");
        let (err, _) = parse_err("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n");
        assert!(err.to_string().contains("`x`"), "{err}");
        let (err, _) = parse_err("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n");
        assert!(matches!(err, SceneError::Obj { line: 4, .. }), "{err}");
        let (err, _) = parse_err("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3//\n");
        assert!(matches!(err, SceneError::Obj { line: 4, .. }), "{err}");
    }

    #[test]
    fn degenerate_triangles_are_counted_and_skipped() {
        let text = "\
v 0 0 0
v 1 0 0
v 0 1 0
v 2 0 0
f 1 2 3
f 1 2 4
f 1 1 3
f 3 3 3
";
        let path = temp_file("degenerate.obj", text);
        let (mesh, stats) = load_obj(&path).unwrap();
        assert_eq!(stats.triangles, 1);
        assert_eq!(stats.degenerate_skipped, 3);
        assert_eq!(mesh.triangle_count(), 1);
        let only_degenerate = temp_file("only.obj", "v 0 0 0\nv 1 0 0\nf 1 2 1\n");
        assert!(matches!(
            load_obj(&only_degenerate),
            Err(SceneError::EmptyMesh {
                degenerate_skipped: 1,
                ..
            })
        ));
    }

    #[test]
    fn missing_normals_are_smooth_and_area_weighted() {
        // A roof: two equal slopes sharing the ridge edge 2-5; ridge vertices get the average.
        let text = "v -1 0 0\nv 0 1 0\nv 1 0 0\nv -1 0 -1\nv 0 1 -1\nv 1 0 -1\n\
                    f 1 2 5\nf 2 3 5\n";
        let (mesh, stats) = parse_obj(text, Path::new("roof.obj")).unwrap();
        assert_eq!(stats.computed_normals, 4);
        let left = mesh.positions.iter().position(|p| p.x == -1.0).unwrap();
        assert!((mesh.normals[left] - Vec3::new(-1.0, 1.0, 0.0).normalize()).length() < 1e-5);
        let ridge = mesh
            .positions
            .iter()
            .position(|p| *p == Vec3::new(0.0, 1.0, 0.0))
            .unwrap();
        assert!((mesh.normals[ridge] - Vec3::Y).length() < 1e-5);
        mesh.validate("roof").unwrap();
    }

    #[test]
    fn what_tobj_alone_refuses_names_the_line_too() {
        // A homogeneous w of zero, a one-value `vt`, a `v` with five values.
        for (text, line) in [
            ("v 0 0 0\nv 1 0 0\nv 0 1 0 0\nf 1 2 3\n", 3),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\n# uv\nvt 0.5\nf 1 2 3\n", 5),
            ("v 0 0 0\nv 1 0 0 1 1\nv 0 1 0\nf 1 2 3\n", 2),
        ] {
            let (err, path) = parse_err(text);
            let msg = err.to_string();
            assert!(
                matches!(
                    &err,
                    SceneError::Obj { line: l, kind: ObjErrorKind::Refused { .. }, .. } if *l == line
                ),
                "{text:?}: {msg}"
            );
            assert!(
                msg.contains(&format!("{}:{line}:", path.display())),
                "{msg}"
            );
        }
        // The earlier of the two kinds of error is the one reported.
        let (err, _) = parse_err("v 0 0 0 0\nv 1 zero 0\n");
        assert!(matches!(err, SceneError::Obj { line: 1, .. }), "{err}");
        let (err, _) = parse_err("v 0 0 0\nv 1 zero 0\nv 0 0 0 0\n");
        assert!(matches!(err, SceneError::Obj { line: 2, .. }), "{err}");
    }

    #[test]
    fn groups_polylines_w_and_mixed_normals_read_as_before() {
        // Two groups sharing vertices, a polyline (no geometry), a w of 2 (halves the point),
        // and a group mixing corners with and without normals.
        let text = "\
v 0 0 0
v 2 0 0 2
v 0 1 0
v 1 1 0
vn 0 0 2
o first
f 1 2 3
l 1 2 3 4
g second
f 2//1 4//1 3//1
f 1 2 4
";
        let (mesh, stats) = parse_obj(text, Path::new("groups.obj")).unwrap();
        assert_eq!(stats.triangles, 3);
        assert_eq!(mesh.triangle_count(), 3);
        // (1), (2), (3), (4) without normals; (2), (4), (3) with: seven vertices.
        assert_eq!(stats.vertices, 7);
        assert_eq!(stats.computed_normals, 4);
        assert!(mesh.positions.contains(&Vec3::new(1.0, 0.0, 0.0)));
        assert!(!mesh.positions.contains(&Vec3::new(2.0, 0.0, 0.0)));
        for n in &mesh.normals {
            assert!((*n - Vec3::Z).length() < 1e-6, "normal {n}");
        }
        mesh.validate("groups").unwrap();
        // A face that names a vertex defined after it is refused, as before.
        let (err, _) = parse_err("v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\n");
        assert!(
            matches!(
                err,
                SceneError::Obj {
                    line: 3,
                    kind: ObjErrorKind::IndexOutOfRange { .. },
                    ..
                }
            ),
            "{err}"
        );
    }
}
