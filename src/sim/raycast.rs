//! Ray casting against the whole world: one parry3d `TriMesh` holds every triangle of every
//! solid under its BVH; rays walk that BVH best-first for the nearest hit.
//!
//! The walk uses parry's `Bvh::find_best` with node and triangle tests of our own: the ray's
//! inverse direction is computed once per ray (parry's generic f64 path divides at every
//! node) and the normal only for the winning triangle, which halves the cost of a frame.

use super::mesh::Mesh;
use super::world::World;
use nalgebra::{Point3, Vector3};
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::partitioning::BvhNode;
use parry3d_f64::query::{PointQuery, Ray, RayCast};
use parry3d_f64::shape::TriMesh;

/// The first surface a ray meets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Distance along the (unit) ray direction.
    pub distance: f64,
    /// Unit normal of the surface, facing the ray.
    pub normal: Vector3<f64>,
}

/// A triangle as the hit test wants it: one corner and the two edges leaving it.
#[derive(Debug, Clone, Copy)]
struct Edges {
    a: Point3<f64>,
    ab: Vector3<f64>,
    ac: Vector3<f64>,
}

pub struct Raycaster {
    trimesh: TriMesh,
    edges: Vec<Edges>,
}

impl Raycaster {
    /// Builds the BVH of a world; None for a world without triangles.
    pub fn new(world: &World) -> Option<Raycaster> {
        Raycaster::from_mesh(world.mesh())
    }

    pub fn from_mesh(mesh: Mesh) -> Option<Raycaster> {
        let edges = (0..mesh.triangles.len())
            .map(|i| {
                let [a, b, c] = mesh.corners(i);
                Edges {
                    a,
                    ab: b - a,
                    ac: c - a,
                }
            })
            .collect();
        let trimesh = TriMesh::new(mesh.vertices, mesh.triangles).ok()?;
        Some(Raycaster { trimesh, edges })
    }

    /// The nearest hit within `max_distance` of `origin` along the unit vector `direction`.
    /// Triangles have two sides: a sensor inside a box sees its inner faces.
    pub fn cast(
        &self,
        origin: &Point3<f64>,
        direction: &Vector3<f64>,
        max_distance: f64,
    ) -> Option<Hit> {
        // Zero components give ±inf; the NaN an inf can make in the slab test only widens
        // a node's interval, so nodes are never wrongly skipped.
        let inverse = direction.map(|d| 1.0 / d);
        let (triangle, distance) = self.trimesh.bvh().find_best(
            max_distance,
            |node: &BvhNode, best| entry_distance(node, origin, &inverse, best),
            |triangle, best| {
                hit_distance(&self.edges[triangle as usize], origin, direction)
                    .filter(|t| *t < best)
            },
        )?;
        let e = &self.edges[triangle as usize];
        let normal = e.ab.cross(&e.ac).normalize();
        let facing = if normal.dot(direction) > 0.0 {
            -normal
        } else {
            normal
        };
        Some(Hit {
            distance,
            normal: facing,
        })
    }

    /// The nearest hit by parry's own `RayCast` of the `TriMesh`: the reference that `cast`
    /// is tested against.
    pub fn cast_with_parry(
        &self,
        origin: &Point3<f64>,
        direction: &Vector3<f64>,
        max_distance: f64,
    ) -> Option<f64> {
        self.trimesh
            .cast_local_ray(&Ray::new(*origin, *direction), max_distance, false)
    }

    /// Distance from a point to the nearest surface of the world.
    pub fn distance_to_surface(&self, point: &Point3<f64>) -> f64 {
        let projection = self.trimesh.project_local_point(point, false);
        (projection.point - point).norm()
    }

    pub fn triangle_count(&self) -> usize {
        self.edges.len()
    }

    /// The box around the whole world.
    pub fn bounds(&self) -> Aabb {
        self.trimesh.local_aabb()
    }
}

/// Where the ray enters the node's box (0 if it starts inside), or `f64::MAX` if it misses
/// it or enters beyond `best`.
#[inline]
fn entry_distance(node: &BvhNode, origin: &Point3<f64>, inverse: &Vector3<f64>, best: f64) -> f64 {
    let (mins, maxs) = (node.mins(), node.maxs());
    let mut near = 0.0f64;
    let mut far = best;
    for i in 0..3 {
        let t1 = (mins[i] - origin[i]) * inverse[i];
        let t2 = (maxs[i] - origin[i]) * inverse[i];
        near = near.max(t1.min(t2));
        far = far.min(t1.max(t2));
    }
    if near <= far {
        near
    } else {
        f64::MAX
    }
}

/// Möller–Trumbore, both faces, edges included (a ray through a shared edge hits one of
/// the two triangles).
#[inline]
fn hit_distance(e: &Edges, origin: &Point3<f64>, direction: &Vector3<f64>) -> Option<f64> {
    let p = direction.cross(&e.ac);
    let det = e.ab.dot(&p);
    if det == 0.0 {
        return None;
    }
    let inv_det = 1.0 / det;
    let s = origin - e.a;
    let u = s.dot(&p) * inv_det;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(&e.ab);
    let v = direction.dot(&q) * inv_det;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e.ac.dot(&q) * inv_det;
    (t >= 0.0).then_some(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::noise::{stream, Purpose};
    use crate::sim::world::{Block, Cylinder};

    #[test]
    fn hits_the_near_face_of_a_box_from_outside_and_inside() {
        let mut world = World::default();
        world.push(Block::from_min_max([2.0, -1.0, -1.0], [4.0, 1.0, 1.0]));
        let caster = Raycaster::new(&world).unwrap();
        let outside = caster.cast(&Point3::origin(), &Vector3::x(), 10.0).unwrap();
        assert!((outside.distance - 2.0).abs() < 1e-12);
        assert_eq!(outside.normal, -Vector3::x());
        let inside = caster
            .cast(&Point3::new(3.0, 0.0, 0.0), &Vector3::x(), 10.0)
            .unwrap();
        assert!((inside.distance - 1.0).abs() < 1e-12);
        assert!(caster
            .cast(&Point3::origin(), &-Vector3::x(), 10.0)
            .is_none());
        assert!(caster.cast(&Point3::origin(), &Vector3::x(), 1.5).is_none());
        assert!((caster.distance_to_surface(&Point3::new(0.0, 0.0, 0.0)) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn agrees_with_parrys_own_ray_cast() {
        let mut world = World::default();
        let mut rng = stream(5, Purpose::SceneLayout, 0);
        for _ in 0..60 {
            let c = [
                rng.between(-20.0, 20.0),
                rng.between(-20.0, 20.0),
                rng.between(-3.0, 3.0),
            ];
            world.push(Block::yawed(
                c,
                [
                    rng.between(0.2, 4.0),
                    rng.between(0.2, 4.0),
                    rng.between(0.2, 4.0),
                ],
                rng.between(-3.0, 3.0),
            ));
            world.push(Cylinder::between(c, [c[0] + 3.0, c[1], c[2] + 1.0], 0.4));
        }
        let caster = Raycaster::new(&world).unwrap();
        for _ in 0..20_000 {
            let origin = Point3::new(
                rng.between(-25.0, 25.0),
                rng.between(-25.0, 25.0),
                rng.between(-4.0, 4.0),
            );
            let direction =
                Vector3::new(rng.gaussian(), rng.gaussian(), rng.gaussian()).normalize();
            let ours = caster.cast(&origin, &direction, 30.0).map(|h| h.distance);
            let parry = caster.cast_with_parry(&origin, &direction, 30.0);
            match (ours, parry) {
                (Some(a), Some(b)) => assert!((a - b).abs() < 1e-9, "{a} vs {b}"),
                (None, None) => {}
                other => panic!("from {origin} along {direction}: {other:?}"),
            }
        }
    }
}
