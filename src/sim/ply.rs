//! PLY files: reading vertices (and faces) from ASCII and binary files of either byte order,
//! and writing a world mesh as binary little-endian PLY.
//!
//! Element counts in a header are never trusted for allocation: every value read consumes
//! bytes of the file, so a lying header fails at end of file instead of exhausting memory.

use super::error::SimError;
use super::files::{read_bytes, write_atomically};
use super::mesh::{fan, Mesh};
use nalgebra::Point3;
use std::path::Path;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Format {
    Ascii,
    Binary { big_endian: bool },
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }
}

#[derive(Debug, Clone)]
enum Property {
    Scalar {
        name: String,
        ty: Scalar,
    },
    List {
        name: String,
        count: Scalar,
        item: Scalar,
    },
}

#[derive(Debug, Clone)]
struct Element {
    name: String,
    count: u64,
    properties: Vec<Property>,
}

struct Header {
    format: Format,
    elements: Vec<Element>,
    body_start: usize,
}

/// The vertices' x, y, z of a PLY file (ASCII or binary), in file order.
pub fn read_ply_points(path: impl AsRef<Path>) -> Result<Vec<[f64; 3]>, SimError> {
    let path = path.as_ref();
    Ok(read_ply(path, false)?.points)
}

/// The triangles of a PLY file's `face` element over its vertices.
pub fn read_ply_mesh(path: &Path) -> Result<Mesh, SimError> {
    let Contents { points, triangles } = read_ply(path, true)?;
    let count = points.len() as u64;
    if let Some(bad) = triangles.iter().flatten().find(|&&i| u64::from(i) >= count) {
        return Err(SimError::mesh(
            path,
            format!("face refers to vertex {bad}, but there are {count} vertices"),
        ));
    }
    Ok(Mesh {
        vertices: points.iter().map(|p| Point3::from(*p)).collect(),
        triangles,
    })
}

/// What a PLY file holds that we use.
struct Contents {
    points: Vec<[f64; 3]>,
    triangles: Vec<[u32; 3]>,
}

fn read_ply(path: &Path, want_faces: bool) -> Result<Contents, SimError> {
    let bytes = read_bytes(path)?;
    let fail = |reason: String| SimError::mesh(path, reason);
    let header = parse_header(&bytes).map_err(fail)?;
    let body = &bytes[header.body_start..];
    let mut values: Box<dyn ValueSource> = match header.format {
        Format::Ascii => Box::new(AsciiValues::new(body)),
        Format::Binary { big_endian } => Box::new(BinaryValues {
            bytes: body,
            at: 0,
            big_endian,
        }),
    };
    let mut points = Vec::new();
    let mut triangles = Vec::new();
    for element in &header.elements {
        let is_vertex = element.name == "vertex";
        let is_face = want_faces && element.name == "face";
        if is_vertex {
            points.reserve(element.count.min(1 << 20) as usize);
        }
        let mut polygon = Vec::new();
        for index in 0..element.count {
            let mut xyz = [f64::NAN; 3];
            for property in &element.properties {
                let at = || format!("{} {index}", element.name);
                match property {
                    Property::Scalar { name, ty } => {
                        let v = values
                            .next(*ty)
                            .map_err(|e| fail(format!("{}: {e}", at())))?;
                        if let (true, Some(axis)) = (is_vertex, axis_of(name)) {
                            xyz[axis] = v;
                        }
                    }
                    Property::List { name, count, item } => {
                        let n = values
                            .next(*count)
                            .map_err(|e| fail(format!("{}: {e}", at())))?;
                        let keep = is_face && (name == "vertex_indices" || name == "vertex_index");
                        polygon.clear();
                        for _ in 0..n.max(0.0) as u64 {
                            let v = values
                                .next(*item)
                                .map_err(|e| fail(format!("{}: {e}", at())))?;
                            if keep {
                                if !(0.0..=f64::from(u32::MAX)).contains(&v) || v.fract() != 0.0 {
                                    return Err(fail(format!(
                                        "{}: vertex index {v} is not a valid index",
                                        at()
                                    )));
                                }
                                polygon.push(v as u32);
                            }
                        }
                        if keep {
                            triangles.extend(fan(&polygon));
                        }
                    }
                }
            }
            if is_vertex {
                points.push(xyz);
            }
        }
    }
    Ok(Contents { points, triangles })
}

fn axis_of(name: &str) -> Option<usize> {
    ["x", "y", "z"].iter().position(|a| *a == name)
}

fn parse_header(bytes: &[u8]) -> Result<Header, String> {
    const END: &[u8] = b"end_header";
    if !bytes.starts_with(b"ply") {
        return Err("not a PLY file (expected `ply` on the first line)".into());
    }
    let end = bytes
        .windows(END.len())
        .position(|w| w == END)
        .ok_or("no `end_header` line")?;
    let mut body_start = end + END.len();
    // The header ends at the newline after end_header (\n or \r\n).
    if bytes.get(body_start) == Some(&b'\r') {
        body_start += 1;
    }
    if bytes.get(body_start) == Some(&b'\n') {
        body_start += 1;
    }
    let text = std::str::from_utf8(&bytes[..end]).map_err(|_| "header is not text")?;
    let mut format = None;
    let mut elements: Vec<Element> = Vec::new();
    for (n, line) in text.lines().enumerate().skip(1) {
        let words: Vec<&str> = line.split_whitespace().collect();
        let bad = || format!("header line {}: cannot read `{}`", n + 1, line.trim());
        match words.as_slice() {
            [] | ["comment", ..] | ["obj_info", ..] => {}
            ["format", f, _version] => {
                format = Some(match *f {
                    "ascii" => Format::Ascii,
                    "binary_little_endian" => Format::Binary { big_endian: false },
                    "binary_big_endian" => Format::Binary { big_endian: true },
                    _ => {
                        return Err(format!(
                            "unknown format `{f}` (expected ascii or binary_*_endian)"
                        ))
                    }
                });
            }
            ["element", name, count] => elements.push(Element {
                name: name.to_string(),
                count: count.parse().map_err(|_| bad())?,
                properties: Vec::new(),
            }),
            ["property", "list", count, item, name] => {
                let (Some(count), Some(item)) = (Scalar::parse(count), Scalar::parse(item)) else {
                    return Err(bad());
                };
                let element = elements.last_mut().ok_or_else(bad)?;
                element.properties.push(Property::List {
                    name: name.to_string(),
                    count,
                    item,
                });
            }
            ["property", ty, name] => {
                let ty = Scalar::parse(ty).ok_or_else(bad)?;
                let element = elements.last_mut().ok_or_else(bad)?;
                element.properties.push(Property::Scalar {
                    name: name.to_string(),
                    ty,
                });
            }
            _ => return Err(bad()),
        }
    }
    let format = format.ok_or("no `format` line in the header")?;
    if let Some(vertex) = elements.iter().find(|e| e.name == "vertex") {
        for axis in ["x", "y", "z"] {
            let has = vertex
                .properties
                .iter()
                .any(|p| matches!(p, Property::Scalar { name, .. } if name == axis));
            if !has {
                return Err(format!(
                    "vertex has no scalar property `{axis}` (expected x, y and z)"
                ));
            }
        }
    } else {
        return Err("no `vertex` element (expected vertices with x, y and z)".into());
    }
    Ok(Header {
        format,
        elements,
        body_start,
    })
}

trait ValueSource {
    fn next(&mut self, ty: Scalar) -> Result<f64, String>;
}

struct BinaryValues<'a> {
    bytes: &'a [u8],
    at: usize,
    big_endian: bool,
}

impl ValueSource for BinaryValues<'_> {
    fn next(&mut self, ty: Scalar) -> Result<f64, String> {
        let size = ty.size();
        let raw = self
            .bytes
            .get(self.at..self.at + size)
            .ok_or("file ends early (the header promises more data)")?;
        self.at += size;
        let mut b = [0u8; 8];
        b[..size].copy_from_slice(raw);
        if self.big_endian {
            b[..size].reverse();
        }
        Ok(match ty {
            Scalar::I8 => f64::from(b[0] as i8),
            Scalar::U8 => f64::from(b[0]),
            Scalar::I16 => f64::from(i16::from_le_bytes([b[0], b[1]])),
            Scalar::U16 => f64::from(u16::from_le_bytes([b[0], b[1]])),
            Scalar::I32 => f64::from(i32::from_le_bytes([b[0], b[1], b[2], b[3]])),
            Scalar::U32 => f64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]])),
            Scalar::F32 => f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]])),
            Scalar::F64 => f64::from_le_bytes(b),
        })
    }
}

struct AsciiValues<'a> {
    words: std::str::SplitAsciiWhitespace<'a>,
}

impl<'a> AsciiValues<'a> {
    fn new(body: &'a [u8]) -> Self {
        // Anything after the last valid UTF-8 byte cannot hold numbers we could read anyway.
        let text = match std::str::from_utf8(body) {
            Ok(t) => t,
            Err(e) => std::str::from_utf8(&body[..e.valid_up_to()]).unwrap_or(""),
        };
        AsciiValues {
            words: text.split_ascii_whitespace(),
        }
    }
}

impl ValueSource for AsciiValues<'_> {
    fn next(&mut self, _ty: Scalar) -> Result<f64, String> {
        let word = self
            .words
            .next()
            .ok_or("file ends early (the header promises more values)")?;
        word.parse()
            .map_err(|_| format!("`{word}` is not a number"))
    }
}

/// The mesh as binary little-endian PLY bytes: float32 vertices, triangle faces.
pub fn ply_bytes(mesh: &Mesh) -> Vec<u8> {
    let header = format!(
        "ply\nformat binary_little_endian 1.0\ncomment airfar world mesh, map frame, metres\n\
         element vertex {}\nproperty float x\nproperty float y\nproperty float z\n\
         element face {}\nproperty list uchar uint vertex_indices\nend_header\n",
        mesh.vertices.len(),
        mesh.triangles.len()
    );
    let mut out = header.into_bytes();
    out.reserve(mesh.vertices.len() * 12 + mesh.triangles.len() * 13);
    for v in &mesh.vertices {
        for c in [v.x, v.y, v.z] {
            out.extend_from_slice(&(c as f32).to_le_bytes());
        }
    }
    for t in &mesh.triangles {
        out.push(3);
        for i in t {
            out.extend_from_slice(&i.to_le_bytes());
        }
    }
    out
}

/// Writes the mesh as binary PLY through a temporary file.
pub fn write_ply(path: &Path, mesh: &Mesh) -> Result<(), SimError> {
    write_atomically(path, &ply_bytes(mesh))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Isometry3, Vector3};

    fn temp_file(name: &str, bytes: &[u8]) -> (tempfile::TempDir, std::path::PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(name);
        std::fs::write(&path, bytes).unwrap();
        (dir, path)
    }

    #[test]
    fn written_mesh_reads_back() {
        let mesh = Mesh::cuboid(
            &Isometry3::translation(1.0, 2.0, 3.0),
            &Vector3::new(0.5, 0.25, 2.0),
        );
        let (_dir, path) = temp_file("m.ply", &ply_bytes(&mesh));
        let back = read_ply_mesh(&path).unwrap();
        assert_eq!(back, mesh);
    }

    #[test]
    fn ascii_with_extra_properties_and_quads() {
        let text = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n\
                    property float z\nproperty uchar red\nelement face 1\n\
                    property list uchar int vertex_indices\nend_header\n\
                    0 0 0 9\n1 0 0 9\n1 1 0 9\n0 1 0 9\n4 0 1 2 3\n";
        let (_dir, path) = temp_file("a.ply", text.as_bytes());
        let mesh = read_ply_mesh(&path).unwrap();
        assert_eq!(mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(read_ply_points(&path).unwrap()[2], [1.0, 1.0, 0.0]);
    }

    #[test]
    fn big_endian_doubles() {
        let mut bytes = b"ply\nformat binary_big_endian 1.0\nelement vertex 1\nproperty double z\n\
                          property double y\nproperty double x\nend_header\n"
            .to_vec();
        for v in [3.0f64, 2.0, 1.0] {
            bytes.extend_from_slice(&v.to_be_bytes());
        }
        let (_dir, path) = temp_file("b.ply", &bytes);
        assert_eq!(read_ply_points(&path).unwrap(), vec![[1.0, 2.0, 3.0]]);
    }

    #[test]
    fn lying_and_broken_files_are_one_line_errors() {
        let cases: [(&[u8], &str); 6] = [
            (b"solid cube\n", "not a PLY file"),
            (b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", "end_header"),
            (
                b"ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n\0\0\0\0",
                "file ends early",
            ),
            (
                b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n1 2\n",
                "no scalar property `z`",
            ),
            (
                b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 oops\n",
                "`oops` is not a number",
            ),
            (
                b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n3 0 0 7\n",
                "refers to vertex 7",
            ),
        ];
        for (bytes, words) in cases {
            let (_dir, path) = temp_file("bad.ply", bytes);
            let err = read_ply_mesh(&path).unwrap_err().to_string();
            assert!(err.contains(words), "{err:?} should say {words:?}");
            assert!(!err.contains('\n'), "{err:?} is one line");
        }
    }
}
