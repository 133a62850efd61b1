//! Wavefront OBJ files: the `v` and `f` lines of a mesh (polygons split into fans, negative
//! indices counted from the end); normals, texture coordinates and materials are ignored.

use super::error::SimError;
use super::files::read_text;
use super::mesh::{fan, Mesh};
use nalgebra::Point3;
use std::path::Path;

pub fn read_obj(path: &Path) -> Result<Mesh, SimError> {
    let text = read_text(path)?;
    parse_obj(&text).map_err(|reason| SimError::mesh(path, reason))
}

fn parse_obj(text: &str) -> Result<Mesh, String> {
    let mut mesh = Mesh::default();
    let mut polygon = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        let at = |what: String| format!("line {}: {what}", n + 1);
        match words.next() {
            Some("v") => {
                let mut xyz = [0.0; 3];
                for c in &mut xyz {
                    let word = words
                        .next()
                        .ok_or_else(|| at("a vertex needs x y z".into()))?;
                    *c = word
                        .parse()
                        .ok()
                        .filter(|v: &f64| v.is_finite())
                        .ok_or_else(|| at(format!("`{word}` is not a finite number")))?;
                }
                mesh.vertices.push(Point3::from(xyz));
            }
            Some("f") => {
                polygon.clear();
                for word in words {
                    polygon.push(vertex_index(word, mesh.vertices.len()).map_err(at)?);
                }
                if polygon.len() < 3 {
                    return Err(at("a face needs at least 3 vertices".into()));
                }
                mesh.triangles.extend(fan(&polygon));
            }
            _ => {}
        }
    }
    Ok(mesh)
}

/// The 0-based vertex of a face word `v`, `v/vt`, `v//vn` or `v/vt/vn`; negative counts back
/// from the vertices defined so far.
fn vertex_index(word: &str, defined: usize) -> Result<u32, String> {
    let first = word.split('/').next().unwrap_or("");
    let bad =
        || format!("face vertex `{word}` is not one of the {defined} vertices defined so far");
    let i: i64 = first.parse().map_err(|_| bad())?;
    let zero_based = match i {
        i if i > 0 => i - 1,
        i if i < 0 => defined as i64 + i,
        _ => return Err(bad()),
    };
    if zero_based < 0 || zero_based >= defined as i64 {
        return Err(bad());
    }
    Ok(zero_based as u32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quads_slashes_and_negative_indices() {
        let text = "# a square\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\n\
                    f 1//1 2//1 3//1 4//1\nf -4/1 -3/2 -1/3\n";
        let mesh = parse_obj(text).unwrap();
        assert_eq!(mesh.vertices.len(), 4);
        assert_eq!(mesh.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 1, 3]]);
    }

    #[test]
    fn bad_lines_name_the_line() {
        for (text, words) in [
            ("v 0 0\n", "line 1: a vertex needs"),
            ("v 0 0 nan\n", "`nan` is not a finite number"),
            ("v 0 0 0\nf 1 2 3\n", "line 2: face vertex `2`"),
            ("v 0 0 0\nv 1 0 0\nf 1 2\n", "at least 3"),
        ] {
            let err = parse_obj(text).unwrap_err();
            assert!(err.contains(words), "{err:?} should say {words:?}");
        }
    }
}
