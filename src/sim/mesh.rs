//! A plain triangle mesh (vertex and index buffers) and the triangulation of the world's
//! solids into it; mesh files are read here by extension (PLY or OBJ).

use super::error::SimError;
use super::{obj, ply};
use nalgebra::{Isometry3, Point3, Vector3};
use std::path::Path;

/// Triangles over a shared vertex buffer, in the `map` frame once placed in a world.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    pub vertices: Vec<Point3<f64>>,
    pub triangles: Vec<[u32; 3]>,
}

/// Sides of a cylinder's polygon: enough that a 30 m LiDAR cannot tell a tank is faceted
/// by more than a few centimetres, few enough that a factory of tanks stays small.
pub fn cylinder_sides(radius: f64) -> u32 {
    // Chord error r·(1 - cos(π/n)) ≤ 2 cm, between 12 and 96 sides.
    let n = std::f64::consts::PI / (1.0 - 0.02 / radius.max(0.02)).acos();
    (n.ceil() as u32).clamp(12, 96)
}

impl Mesh {
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// Adds `other`'s triangles after this mesh's.
    pub fn append(&mut self, other: &Mesh) {
        let base = self.vertices.len() as u32;
        self.vertices.extend_from_slice(&other.vertices);
        self.triangles
            .extend(other.triangles.iter().map(|t| t.map(|i| i + base)));
    }

    /// The three corners of triangle `i`.
    pub fn corners(&self, i: usize) -> [Point3<f64>; 3] {
        self.triangles[i].map(|v| self.vertices[v as usize])
    }

    /// A box of `half_extents` about its centre, placed by `world_from_box`; outward faces.
    pub fn cuboid(world_from_box: &Isometry3<f64>, half_extents: &Vector3<f64>) -> Mesh {
        let h = half_extents;
        let vertices = (0..8)
            .map(|i| {
                let sign = |bit: u32| if i & (1 << bit) != 0 { 1.0 } else { -1.0 };
                world_from_box * Point3::new(sign(0) * h.x, sign(1) * h.y, sign(2) * h.z)
            })
            .collect();
        // Corner i has x from bit 0, y from bit 1, z from bit 2; each face is two triangles
        // wound counter-clockwise seen from outside.
        let quads: [[u32; 4]; 6] = [
            [0, 2, 3, 1], // z-
            [4, 5, 7, 6], // z+
            [0, 1, 5, 4], // y-
            [2, 6, 7, 3], // y+
            [0, 4, 6, 2], // x-
            [1, 3, 7, 5], // x+
        ];
        let triangles = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        Mesh {
            vertices,
            triangles,
        }
    }

    /// A closed prism approximating a cylinder along the local z axis, from -half_height to
    /// +half_height, placed by `world_from_cylinder`.
    pub fn cylinder(world_from_cylinder: &Isometry3<f64>, radius: f64, half_height: f64) -> Mesh {
        let sides = cylinder_sides(radius);
        let mut vertices = Vec::with_capacity(2 * sides as usize);
        for i in 0..sides {
            let a = std::f64::consts::TAU * f64::from(i) / f64::from(sides);
            for z in [-half_height, half_height] {
                let local = Point3::new(radius * a.cos(), radius * a.sin(), z);
                vertices.push(world_from_cylinder * local);
            }
        }
        let mut triangles = Vec::with_capacity(4 * sides as usize);
        for i in 0..sides {
            let (b0, t0) = (2 * i, 2 * i + 1);
            let j = (i + 1) % sides;
            let (b1, t1) = (2 * j, 2 * j + 1);
            triangles.push([b0, b1, t1]);
            triangles.push([b0, t1, t0]);
        }
        // Caps as fans around vertex 0's column.
        for i in 1..sides - 1 {
            triangles.push([0, 2 * (i + 1), 2 * i]);
            triangles.push([1, 2 * i + 1, 2 * (i + 1) + 1]);
        }
        Mesh {
            vertices,
            triangles,
        }
    }

    /// The mesh with every vertex scaled about the origin, then moved by `world_from_mesh`.
    pub fn placed(&self, world_from_mesh: &Isometry3<f64>, scale: f64) -> Mesh {
        Mesh {
            vertices: self
                .vertices
                .iter()
                .map(|v| world_from_mesh * Point3::from(v.coords * scale))
                .collect(),
            triangles: self.triangles.clone(),
        }
    }

    /// Whether `p` is inside the closed surface, by the parity of crossings along one ray.
    /// The ray's direction is deliberately irrational so it does not run along edges of
    /// axis-aligned geometry. Meaningless for meshes that are not closed.
    pub fn encloses(&self, p: &Point3<f64>) -> bool {
        let dir = Vector3::new(0.267_261_2, 0.534_522_5, 0.801_783_7);
        let crossings = (0..self.triangles.len())
            .filter(|&i| ray_crosses_triangle(p, &dir, &self.corners(i)))
            .count();
        crossings % 2 == 1
    }

    /// Calls `visit` with points on every triangle that reaches into the box [lo, hi]: a
    /// lattice over each triangle fine enough that every point of its surface is within
    /// `spacing` of one, so a voxel grid a little coarser marks the whole surface.
    pub fn surface_points(
        &self,
        spacing: f64,
        lo: &Point3<f64>,
        hi: &Point3<f64>,
        mut visit: impl FnMut(&Point3<f64>),
    ) {
        for triangle in 0..self.triangles.len() {
            let [a, b, c] = self.corners(triangle);
            let (t_lo, t_hi) = (a.inf(&b).inf(&c), a.sup(&b).sup(&c));
            if (0..3).any(|k| t_hi[k] < lo[k] || t_lo[k] > hi[k]) {
                continue;
            }
            let longest = (b - a).norm().max((c - a).norm()).max((c - b).norm());
            // Lattice steps along both sides from a; the farthest a surface point can be
            // from a lattice point is under one step.
            let steps = (longest / spacing).ceil().max(1.0) as usize;
            let (ab, ac) = ((b - a) / steps as f64, (c - a) / steps as f64);
            for i in 0..=steps {
                for j in 0..=steps - i {
                    visit(&(a + ab * i as f64 + ac * j as f64));
                }
            }
        }
    }

    /// Lowest and highest corner over all vertices, or None for an empty mesh.
    pub fn bounds(&self) -> Option<(Point3<f64>, Point3<f64>)> {
        let first = *self.vertices.first()?;
        Some(
            self.vertices
                .iter()
                .fold((first, first), |(lo, hi), v| (lo.inf(v), hi.sup(v))),
        )
    }
}

/// Möller–Trumbore, counting only hits in front of the origin.
fn ray_crosses_triangle(
    origin: &Point3<f64>,
    dir: &Vector3<f64>,
    [a, b, c]: &[Point3<f64>; 3],
) -> bool {
    let (ab, ac) = (b - a, c - a);
    let p = dir.cross(&ac);
    let det = ab.dot(&p);
    if det.abs() < 1e-15 {
        return false;
    }
    let to_origin = origin - a;
    let u = to_origin.dot(&p) / det;
    if !(0.0..=1.0).contains(&u) {
        return false;
    }
    let q = to_origin.cross(&ab);
    let v = dir.dot(&q) / det;
    if v < 0.0 || u + v > 1.0 {
        return false;
    }
    ac.dot(&q) / det > 0.0
}

/// Reads a triangle mesh from a `.ply` or `.obj` file; polygons are split into fans.
pub fn read_mesh_file(path: &Path) -> Result<Mesh, SimError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let mesh = match ext.as_deref() {
        Some("ply") => ply::read_ply_mesh(path)?,
        Some("obj") => obj::read_obj(path)?,
        _ => {
            return Err(SimError::mesh(
                path,
                "unknown mesh format (expected a .ply or .obj file)",
            ))
        }
    };
    if mesh.triangles.is_empty() {
        return Err(SimError::mesh(
            path,
            "holds no faces (expected a triangle mesh)",
        ));
    }
    Ok(mesh)
}

/// Splits a polygon given by vertex indices into a triangle fan.
pub(crate) fn fan(polygon: &[u32]) -> impl Iterator<Item = [u32; 3]> + '_ {
    (1..polygon.len().saturating_sub(1)).map(move |i| [polygon[0], polygon[i], polygon[i + 1]])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cuboid_encloses_its_centre_and_not_outside() {
        let m = Mesh::cuboid(
            &Isometry3::translation(1.0, 2.0, 3.0),
            &Vector3::new(1.0, 2.0, 0.5),
        );
        assert_eq!(m.triangle_count(), 12);
        assert!(m.encloses(&Point3::new(1.0, 2.0, 3.0)));
        assert!(m.encloses(&Point3::new(1.9, 0.1, 3.4)));
        assert!(!m.encloses(&Point3::new(2.1, 2.0, 3.0)));
        assert!(!m.encloses(&Point3::new(1.0, 2.0, 3.6)));
        let (lo, hi) = m.bounds().unwrap();
        assert_eq!(
            (lo, hi),
            (Point3::new(0.0, 0.0, 2.5), Point3::new(2.0, 4.0, 3.5))
        );
    }

    #[test]
    fn cuboid_faces_point_outwards() {
        let m = Mesh::cuboid(&Isometry3::identity(), &Vector3::new(1.0, 1.0, 1.0));
        for i in 0..m.triangle_count() {
            let [a, b, c] = m.corners(i);
            let normal = (b - a).cross(&(c - a));
            let centre = (a.coords + b.coords + c.coords) / 3.0;
            assert!(normal.dot(&centre) > 0.0, "triangle {i} faces inwards");
        }
    }

    #[test]
    fn cylinder_is_closed_and_encloses_its_axis() {
        let m = Mesh::cylinder(&Isometry3::translation(0.0, 0.0, 1.0), 2.0, 1.0);
        let sides = cylinder_sides(2.0) as usize;
        assert_eq!(m.triangle_count(), 2 * sides + 2 * (sides - 2));
        assert!(m.encloses(&Point3::new(0.3, -0.2, 1.5)));
        assert!(!m.encloses(&Point3::new(0.0, 0.0, 2.1)));
        assert!(!m.encloses(&Point3::new(2.1, 0.0, 1.0)));
    }

    #[test]
    fn sides_grow_with_radius_within_bounds() {
        assert_eq!(cylinder_sides(0.05), 12);
        assert!(cylinder_sides(3.0) > cylinder_sides(0.5));
        assert_eq!(cylinder_sides(1e6), 96);
    }

    #[test]
    fn surface_points_cover_the_faces_in_the_box_and_nothing_else() {
        let m = Mesh::cuboid(&Isometry3::identity(), &Vector3::new(2.0, 1.0, 0.5));
        let spacing = 0.1;
        let mut samples = Vec::new();
        let (lo, hi) = (Point3::new(-5.0, -5.0, -5.0), Point3::new(5.0, 5.0, 5.0));
        m.surface_points(spacing, &lo, &hi, |p| samples.push(*p));
        let on_surface = |p: &Point3<f64>| {
            let d = [2.0 - p.x.abs(), 1.0 - p.y.abs(), 0.5 - p.z.abs()];
            d.iter().all(|&v| v > -1e-9) && d.iter().any(|&v| v.abs() < 1e-9)
        };
        assert!(samples.iter().all(on_surface));
        // A fixed scatter of surface points, each near a sample.
        for k in 0..200 {
            let (u, v) = ((k * 37 % 101) as f64 / 100.0, (k * 53 % 97) as f64 / 96.0);
            for p in [
                Point3::new(4.0 * u - 2.0, 2.0 * v - 1.0, 0.5),
                Point3::new(2.0, 2.0 * u - 1.0, v - 0.5),
                Point3::new(4.0 * v - 2.0, -1.0, u - 0.5),
            ] {
                let nearest = samples
                    .iter()
                    .map(|s| (s - p).norm())
                    .fold(f64::INFINITY, f64::min);
                assert!(nearest <= spacing, "{p} is {nearest} m from every sample");
            }
        }
        // Triangles wholly outside the box give nothing.
        let mut none = 0;
        let far = Point3::new(10.0, 10.0, 10.0);
        m.surface_points(spacing, &far, &(far + Vector3::new(1.0, 1.0, 1.0)), |_| {
            none += 1
        });
        assert_eq!(none, 0);
    }
}
