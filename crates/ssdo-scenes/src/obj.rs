//! A small Wavefront OBJ reader whose errors name the file and the 1-based line.
//!
//! Supports `v`, `vn`, `vt` and `f` with `v`, `v/vt`, `v//vn` and `v/vt/vn` references,
//! negative (relative) indices and polygons (fan-triangulated). Comments and grouping or
//! material statements (`o`, `g`, `s`, `usemtl`, `mtllib`, ...) are ignored.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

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
    let mut p = Parser {
        path: path.to_path_buf(),
        positions: Vec::new(),
        normals: Vec::new(),
        texcoords: 0,
        vertex_of: HashMap::new(),
        keys: Vec::new(),
        indices: Vec::new(),
        stats: LoadStats::default(),
    };
    for (i, raw) in text.lines().enumerate() {
        p.line(i + 1, raw)?;
    }
    p.finish()
}

/// A face corner: position index and optional normal index (both 0-based).
type Corner = (u32, Option<u32>);

struct Parser {
    path: PathBuf,
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    texcoords: usize,
    vertex_of: HashMap<Corner, u32>,
    keys: Vec<Corner>,
    indices: Vec<[u32; 3]>,
    stats: LoadStats,
}

impl Parser {
    fn err(&self, line: usize, kind: ObjErrorKind) -> SceneError {
        SceneError::Obj {
            path: self.path.clone(),
            line,
            kind,
        }
    }

    fn line(&mut self, line: usize, raw: &str) -> Result<(), SceneError> {
        let content = raw.split('#').next().unwrap_or("");
        let mut tokens = content.split_whitespace();
        let Some(keyword) = tokens.next() else {
            return Ok(());
        };
        let rest: Vec<&str> = tokens.collect();
        match keyword {
            "v" | "vn" => {
                let values = self.numbers(line, keyword, &rest, 3)?;
                let v = Vec3::new(values[0], values[1], values[2]);
                if keyword == "v" {
                    self.positions.push(v);
                } else {
                    self.normals.push(v);
                }
            }
            "vt" => {
                self.numbers(line, keyword, &rest, 1)?;
                self.texcoords += 1;
            }
            "f" => self.face(line, &rest)?,
            // Grouping, smoothing, materials, lines, points, free-form: not needed here.
            _ => {}
        }
        Ok(())
    }

    fn numbers(
        &self,
        line: usize,
        keyword: &str,
        tokens: &[&str],
        min: usize,
    ) -> Result<Vec<f32>, SceneError> {
        if tokens.len() < min {
            return Err(self.err(
                line,
                ObjErrorKind::TooFewValues {
                    keyword: keyword.to_string(),
                    expected: min,
                    found: tokens.len(),
                },
            ));
        }
        tokens
            .iter()
            .map(|t| match t.parse::<f32>() {
                Ok(x) if x.is_finite() => Ok(x),
                _ => Err(self.err(
                    line,
                    ObjErrorKind::BadNumber {
                        token: t.to_string(),
                    },
                )),
            })
            .collect()
    }

    /// Resolves a 1-based (or negative, relative) OBJ index against `count` elements.
    fn index(
        &self,
        line: usize,
        token: &str,
        what: &'static str,
        count: usize,
    ) -> Result<u32, SceneError> {
        let i: i64 = match token.parse() {
            Ok(i) if i != 0 => i,
            _ => {
                return Err(self.err(
                    line,
                    ObjErrorKind::BadIndex {
                        token: token.to_string(),
                    },
                ));
            }
        };
        let resolved = if i > 0 { i - 1 } else { count as i64 + i };
        if resolved < 0 || resolved >= count as i64 {
            return Err(self.err(
                line,
                ObjErrorKind::IndexOutOfRange {
                    what,
                    index: i,
                    count,
                },
            ));
        }
        Ok(resolved as u32)
    }

    fn corner(&self, line: usize, token: &str) -> Result<Corner, SceneError> {
        let bad = || {
            self.err(
                line,
                ObjErrorKind::BadFaceVertex {
                    token: token.to_string(),
                },
            )
        };
        let parts: Vec<&str> = token.split('/').collect();
        if parts.len() > 3 || parts[0].is_empty() {
            return Err(bad());
        }
        let v = self.index(line, parts[0], "vertex", self.positions.len())?;
        if let Some(&vt) = parts.get(1)
            && !vt.is_empty()
        {
            self.index(line, vt, "texcoord", self.texcoords)?;
        }
        let vn = match parts.get(2) {
            Some(&"") => return Err(bad()),
            Some(vn) => Some(self.index(line, vn, "normal", self.normals.len())?),
            None => None,
        };
        Ok((v, vn))
    }

    fn vertex(&mut self, line: usize, c: Corner) -> Result<u32, SceneError> {
        if let Some(&i) = self.vertex_of.get(&c) {
            return Ok(i);
        }
        let i = u32::try_from(self.keys.len())
            .map_err(|_| self.err(line, ObjErrorKind::TooManyVertices))?;
        self.vertex_of.insert(c, i);
        self.keys.push(c);
        Ok(i)
    }

    fn face(&mut self, line: usize, tokens: &[&str]) -> Result<(), SceneError> {
        if tokens.len() < 3 {
            return Err(self.err(
                line,
                ObjErrorKind::TooFewValues {
                    keyword: "f".to_string(),
                    expected: 3,
                    found: tokens.len(),
                },
            ));
        }
        let corners = tokens
            .iter()
            .map(|t| self.corner(line, t))
            .collect::<Result<Vec<_>, _>>()?;
        for k in 1..corners.len() - 1 {
            let tri = [corners[0], corners[k], corners[k + 1]];
            let [a, b, c] = tri.map(|(v, _)| v);
            let degenerate = a == b
                || b == c
                || a == c
                || is_degenerate(
                    self.positions[a as usize],
                    self.positions[b as usize],
                    self.positions[c as usize],
                );
            if degenerate {
                self.stats.degenerate_skipped += 1;
                continue;
            }
            let mut out = [0u32; 3];
            for (o, corner) in out.iter_mut().zip(tri) {
                *o = self.vertex(line, corner)?;
            }
            self.indices.push(out);
        }
        Ok(())
    }

    fn finish(mut self) -> Result<(Mesh, LoadStats), SceneError> {
        if self.indices.is_empty() {
            return Err(SceneError::EmptyMesh {
                path: self.path,
                degenerate_skipped: self.stats.degenerate_skipped,
            });
        }
        let positions: Vec<Vec3> = self
            .keys
            .iter()
            .map(|&(v, _)| self.positions[v as usize])
            .collect();
        // Normals from the file, normalised; `None` where missing or unusable.
        let given: Vec<Option<Vec3>> = self
            .keys
            .iter()
            .map(|&(_, vn)| vn.and_then(|n| self.normals[n as usize].try_normalize()))
            .collect();
        let existing: Vec<Vec3> = given.iter().map(|n| n.unwrap_or(Vec3::Y)).collect();
        let normals = smooth_normals(&positions, &self.indices, |i| given[i].is_none(), &existing);
        self.stats.vertices = positions.len();
        self.stats.triangles = self.indices.len();
        self.stats.computed_normals = given.iter().filter(|n| n.is_none()).count();
        Ok((
            Mesh {
                positions,
                normals,
                indices: self.indices,
            },
            self.stats,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::temp_file;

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
}
