//! The world model — oriented boxes, cylinders and triangle meshes in the `map` frame — and
//! the reading and validation of world files (YAML, metres, z up).
//!
//! A world file holds `boxes`, `cylinders` and `meshes`, and may start from a generated
//! `scene`; anything malformed is a one-line error naming the file and what was expected.

use super::error::{one_line, SimError};
use super::files::read_text;
use super::mesh::{read_mesh_file, Mesh};
use super::scenes;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// No coordinate in a world may be farther from the origin than this (metres): far beyond
/// any scene, and near enough that the float32 points of a cloud still resolve a centimetre.
pub const COORDINATE_LIMIT: f64 = 100_000.0;

/// A box of `half_extents` about its centre, posed by `world_from_block`.
#[derive(Debug, Clone, PartialEq)]
pub struct Block {
    pub world_from_block: Isometry3<f64>,
    pub half_extents: Vector3<f64>,
}

/// A cylinder about its local z axis, from -half_height to +half_height.
#[derive(Debug, Clone, PartialEq)]
pub struct Cylinder {
    pub world_from_cylinder: Isometry3<f64>,
    pub radius: f64,
    pub half_height: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Solid {
    Block(Block),
    Cylinder(Cylinder),
    Mesh(Mesh),
}

/// Everything a sensor can see, in the `map` frame.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct World {
    pub solids: Vec<Solid>,
}

impl Block {
    /// The axis-aligned box between two corners.
    pub fn from_min_max(min: [f64; 3], max: [f64; 3]) -> Block {
        let (min, max) = (Vector3::from(min), Vector3::from(max));
        Block {
            world_from_block: Isometry3::translation(
                (min.x + max.x) / 2.0,
                (min.y + max.y) / 2.0,
                (min.z + max.z) / 2.0,
            ),
            half_extents: (max - min) / 2.0,
        }
    }

    /// A box of full `size` centred at `centre`, turned by `yaw` radians about z.
    pub fn yawed(centre: [f64; 3], size: [f64; 3], yaw: f64) -> Block {
        Block::posed(
            centre,
            size,
            UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
        )
    }

    /// A box of full `size` centred at `centre` with any orientation (ramps are pitched).
    pub fn posed(centre: [f64; 3], size: [f64; 3], rotation: UnitQuaternion<f64>) -> Block {
        Block {
            world_from_block: Isometry3::from_parts(
                Translation3::from(Vector3::from(centre)),
                rotation,
            ),
            half_extents: Vector3::from(size) / 2.0,
        }
    }

    pub fn contains(&self, point_in_world: &Point3<f64>) -> bool {
        let p = self
            .world_from_block
            .inverse_transform_point(point_in_world);
        (0..3).all(|i| p[i].abs() <= self.half_extents[i])
    }
}

impl Cylinder {
    /// An upright cylinder over `centre` from z0 to z1.
    pub fn upright(centre: [f64; 2], radius: f64, z0: f64, z1: f64) -> Cylinder {
        Cylinder {
            world_from_cylinder: Isometry3::translation(centre[0], centre[1], (z0 + z1) / 2.0),
            radius,
            half_height: (z1 - z0) / 2.0,
        }
    }

    /// A cylinder whose axis runs from `a` to `b` (pipes, tanks lying down).
    pub fn between(a: [f64; 3], b: [f64; 3], radius: f64) -> Cylinder {
        let (a, b) = (Vector3::from(a), Vector3::from(b));
        let axis = b - a;
        let rotation = UnitQuaternion::rotation_between(&Vector3::z(), &axis)
            .unwrap_or_else(|| UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0));
        Cylinder {
            world_from_cylinder: Isometry3::from_parts(Translation3::from((a + b) / 2.0), rotation),
            radius,
            half_height: axis.norm() / 2.0,
        }
    }

    pub fn contains(&self, point_in_world: &Point3<f64>) -> bool {
        let p = self
            .world_from_cylinder
            .inverse_transform_point(point_in_world);
        p.z.abs() <= self.half_height && p.x.hypot(p.y) <= self.radius
    }
}

impl Solid {
    pub fn mesh(&self) -> Mesh {
        match self {
            Solid::Block(b) => Mesh::cuboid(&b.world_from_block, &b.half_extents),
            Solid::Cylinder(c) => Mesh::cylinder(&c.world_from_cylinder, c.radius, c.half_height),
            Solid::Mesh(m) => m.clone(),
        }
    }

    pub fn contains(&self, point_in_world: &Point3<f64>) -> bool {
        match self {
            Solid::Block(b) => b.contains(point_in_world),
            Solid::Cylinder(c) => c.contains(point_in_world),
            Solid::Mesh(m) => m.encloses(point_in_world),
        }
    }

    fn kind(&self) -> &'static str {
        match self {
            Solid::Block(_) => "box",
            Solid::Cylinder(_) => "cylinder",
            Solid::Mesh(_) => "mesh",
        }
    }
}

impl World {
    /// All solids triangulated, in order: what the sensors see and `--world-only` writes.
    pub fn mesh(&self) -> Mesh {
        let mut all = Mesh::default();
        for solid in &self.solids {
            all.append(&solid.mesh());
        }
        all
    }

    /// The first solid holding the point, described as `box #3` (counted per kind, from 0).
    pub fn solid_containing(&self, point_in_world: &Point3<f64>) -> Option<String> {
        let index = self
            .solids
            .iter()
            .position(|s| s.contains(point_in_world))?;
        let kind = self.solids[index].kind();
        let nth = self.solids[..index]
            .iter()
            .filter(|s| s.kind() == kind)
            .count();
        Some(format!("{kind} #{nth}"))
    }

    pub fn push(&mut self, solid: impl Into<Solid>) {
        self.solids.push(solid.into());
    }
}

impl From<Block> for Solid {
    fn from(b: Block) -> Solid {
        Solid::Block(b)
    }
}

impl From<Cylinder> for Solid {
    fn from(c: Cylinder) -> Solid {
        Solid::Cylinder(c)
    }
}

/// A world given on the command line: a world file if the name looks like a path or names
/// a file, otherwise a scene with its default seed.
pub fn load_world(name_or_path: &str) -> Result<World, SimError> {
    load_world_in(Path::new(""), name_or_path)
}

/// Like [`load_world`], with a file's path relative to `base` (a manifest's folder).
pub fn load_world_in(base: &Path, name_or_path: &str) -> Result<World, SimError> {
    let path = base.join(name_or_path);
    let looks_like_path = path.is_file()
        || name_or_path.contains(['/', '\\'])
        || matches!(
            Path::new(name_or_path).extension().and_then(|e| e.to_str()),
            Some("yaml" | "yml")
        );
    if looks_like_path {
        read_world_file(&path)
    } else {
        scenes::generate(name_or_path, scenes::DEFAULT_SEED)
    }
}

pub fn read_world_file(path: &Path) -> Result<World, SimError> {
    let text = read_text(path)?;
    parse_world(path, &text)
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a world: a mapping with boxes, cylinders, meshes or a scene"
)]
struct WorldFile {
    scene: Option<String>,
    scene_seed: Option<u64>,
    #[serde(default)]
    boxes: Vec<BoxSpec>,
    #[serde(default)]
    cylinders: Vec<CylinderSpec>,
    #[serde(default)]
    meshes: Vec<MeshSpec>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct BoxSpec {
    min: [f64; 3],
    max: [f64; 3],
    /// Degrees about the box's vertical axis through its centre.
    #[serde(default)]
    yaw: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CylinderSpec {
    #[serde(alias = "center")]
    centre: [f64; 2],
    radius: f64,
    /// Bottom and top.
    z: [f64; 2],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MeshSpec {
    /// OBJ or PLY, relative to the world file.
    path: PathBuf,
    #[serde(default)]
    translation: [f64; 3],
    /// Roll, pitch, yaw in degrees (applied after scaling, before translation).
    #[serde(default)]
    rotation: [f64; 3],
    #[serde(default = "unit_scale")]
    scale: f64,
}

fn unit_scale() -> f64 {
    1.0
}

/// Parses and validates a world file's text; `path` is for messages and relative mesh paths.
pub fn parse_world(path: &Path, text: &str) -> Result<World, SimError> {
    let fail = |reason: String| SimError::world(path, reason);
    if text.trim().is_empty() {
        return Err(fail(
            "empty file (expected boxes, cylinders, meshes or a scene)".into(),
        ));
    }
    let file: WorldFile = serde_yaml::from_str(text)
        .map_err(|e| fail(format!("not a valid world file: {}", one_line(e))))?;
    let mut world = match &file.scene {
        Some(name) => scenes::generate(name, file.scene_seed.unwrap_or(scenes::DEFAULT_SEED))?,
        None if file.scene_seed.is_some() => {
            return Err(fail(
                "scene_seed without a scene (expected `scene: NAME` too)".into(),
            ))
        }
        None => World::default(),
    };
    for (i, b) in file.boxes.iter().enumerate() {
        world.push(box_from_spec(b).map_err(|e| fail(format!("boxes[{i}]: {e}")))?);
    }
    for (i, c) in file.cylinders.iter().enumerate() {
        world.push(cylinder_from_spec(c).map_err(|e| fail(format!("cylinders[{i}]: {e}")))?);
    }
    let base = path.parent().unwrap_or(Path::new(""));
    for (i, m) in file.meshes.iter().enumerate() {
        let mesh = mesh_from_spec(m, base).map_err(|e| match e {
            MeshProblem::Spec(reason) => fail(format!("meshes[{i}]: {reason}")),
            MeshProblem::File(e) => e,
        })?;
        world.push(Solid::Mesh(mesh));
    }
    if world.solids.is_empty() {
        return Err(fail(
            "holds no obstacles (expected boxes, cylinders, meshes or a scene)".into(),
        ));
    }
    Ok(world)
}

fn check_coordinates(what: &str, values: &[f64]) -> Result<(), String> {
    match values
        .iter()
        .find(|v| !v.is_finite() || v.abs() > COORDINATE_LIMIT)
    {
        Some(v) => Err(format!(
            "{what} has {v} (expected finite metres within ±{COORDINATE_LIMIT})"
        )),
        None => Ok(()),
    }
}

fn box_from_spec(b: &BoxSpec) -> Result<Block, String> {
    check_coordinates("min", &b.min)?;
    check_coordinates("max", &b.max)?;
    if !b.yaw.is_finite() {
        return Err(format!("yaw is {} (expected degrees)", b.yaw));
    }
    if let Some(axis) = (0..3).find(|&i| b.min[i] >= b.max[i]) {
        return Err(format!(
            "min {:?} is not below max {:?} in {} (expected min < max in every axis)",
            b.min,
            b.max,
            ["x", "y", "z"][axis]
        ));
    }
    let centre = std::array::from_fn(|i| (b.min[i] + b.max[i]) / 2.0);
    let size = std::array::from_fn(|i| b.max[i] - b.min[i]);
    Ok(Block::yawed(centre, size, b.yaw.to_radians()))
}

fn cylinder_from_spec(c: &CylinderSpec) -> Result<Cylinder, String> {
    check_coordinates("centre", &c.centre)?;
    check_coordinates("z", &c.z)?;
    if !(c.radius.is_finite() && c.radius > 0.0 && c.radius <= COORDINATE_LIMIT) {
        return Err(format!(
            "radius is {} (expected a positive number of metres)",
            c.radius
        ));
    }
    if c.z[0] >= c.z[1] {
        return Err(format!(
            "z {:?} is not [bottom, top] with bottom < top",
            c.z
        ));
    }
    Ok(Cylinder::upright(c.centre, c.radius, c.z[0], c.z[1]))
}

enum MeshProblem {
    Spec(String),
    File(SimError),
}

fn mesh_from_spec(m: &MeshSpec, base: &Path) -> Result<Mesh, MeshProblem> {
    let spec = |reason: String| MeshProblem::Spec(reason);
    check_coordinates("translation", &m.translation).map_err(spec)?;
    if m.rotation.iter().any(|r| !r.is_finite()) {
        return Err(spec(format!(
            "rotation is {:?} (expected roll, pitch, yaw in degrees)",
            m.rotation
        )));
    }
    if !(m.scale.is_finite() && m.scale > 0.0) {
        return Err(spec(format!(
            "scale is {} (expected a positive number)",
            m.scale
        )));
    }
    let file = base.join(&m.path);
    let mesh = read_mesh_file(&file).map_err(MeshProblem::File)?;
    let [roll, pitch, yaw] = m.rotation.map(f64::to_radians);
    let world_from_mesh = Isometry3::from_parts(
        Translation3::from(Vector3::from(m.translation)),
        UnitQuaternion::from_euler_angles(roll, pitch, yaw),
    );
    let placed = mesh.placed(&world_from_mesh, m.scale);
    for v in &placed.vertices {
        check_coordinates("a vertex", v.coords.as_slice()).map_err(|e| {
            MeshProblem::File(SimError::mesh(
                &file,
                format!("placed by the world file, {e}"),
            ))
        })?;
    }
    Ok(placed)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<World, String> {
        parse_world(Path::new("w.yaml"), text).map_err(|e| e.to_string())
    }

    #[test]
    fn boxes_only_world_is_valid() {
        let w = parse("boxes:\n  - {min: [0, 0, 0], max: [1, 2, 3]}\n  - {min: [5, 5, 0], max: [6, 6, 1], yaw: 30}\n").unwrap();
        assert_eq!(w.solids.len(), 2);
        assert!(w.solids[0].contains(&Point3::new(0.5, 1.0, 1.5)));
        assert_eq!(
            w.solid_containing(&Point3::new(5.5, 5.5, 0.5)).as_deref(),
            Some("box #1")
        );
        assert_eq!(w.solid_containing(&Point3::new(3.0, 3.0, 0.5)), None);
    }

    #[test]
    fn a_scene_can_be_extended_by_the_file() {
        let scene = scenes::generate("mini", 4).unwrap();
        let w = parse("scene: mini\nscene_seed: 4\nboxes: [{min: [1, 1, 0], max: [2, 2, 1]}]\n")
            .unwrap();
        assert_eq!(w.solids.len(), scene.solids.len() + 1);
        assert!(w.solids[..scene.solids.len()] == scene.solids[..]);
    }

    #[test]
    fn yawed_box_turns_about_its_centre() {
        let b = Block::yawed([0.0, 0.0, 0.0], [4.0, 1.0, 1.0], 90f64.to_radians());
        assert!(b.contains(&Point3::new(0.0, 1.9, 0.0)));
        assert!(!b.contains(&Point3::new(1.9, 0.0, 0.0)));
    }

    #[test]
    fn cylinders_upright_and_lying() {
        let w = parse("cylinders:\n  - {centre: [1, 1], radius: 0.5, z: [0, 2]}\n").unwrap();
        assert!(w.solids[0].contains(&Point3::new(1.3, 1.0, 1.9)));
        let pipe = Cylinder::between([0.0, 0.0, 5.0], [10.0, 0.0, 5.0], 0.3);
        assert!(pipe.contains(&Point3::new(9.0, 0.2, 5.1)));
        assert!(!pipe.contains(&Point3::new(10.5, 0.0, 5.0)));
    }

    #[test]
    fn malformed_worlds_say_what_was_expected() {
        for (text, words) in [
            ("", "empty file"),
            ("boxes: [", "not a valid world file"),
            ("- 1\n- 2\n", "expected a world"),
            ("boxes:\n  - {min: [0, 0], max: [1, 1, 1]}\n", "boxes[0]"),
            (
                "boxes:\n  - {min: [0, 0, 0], max: [1, -1, 1]}\n",
                "not below max [1.0, -1.0, 1.0] in y",
            ),
            (
                "boxes:\n  - {min: [0, 0, .nan], max: [1, 1, 1]}\n",
                "expected finite metres",
            ),
            (
                "boxes:\n  - {min: [0, 0, 0], max: [1, 1, 1], colour: red}\n",
                "unknown field `colour`",
            ),
            (
                "cylinders:\n  - {centre: [0, 0], radius: -1, z: [0, 1]}\n",
                "radius is -1",
            ),
            (
                "cylinders:\n  - {centre: [0, 0], radius: 1, z: [2, 1]}\n",
                "bottom < top",
            ),
            (
                "meshes:\n  - {path: nowhere.obj}\n",
                "nowhere.obj: no such file",
            ),
            ("meshes:\n  - {path: x.obj, scale: 0}\n", "scale is 0"),
            ("boxes: []\n", "holds no obstacles"),
            ("scene: atlantis\n", "unknown scene `atlantis`"),
            (
                "scene_seed: 3\nboxes: [{min: [0,0,0], max: [1,1,1]}]\n",
                "scene_seed without a scene",
            ),
        ] {
            let err = parse(text).unwrap_err();
            assert!(err.contains(words), "{err:?} should say {words:?}");
            assert!(!err.contains('\n'), "{err:?} is one line");
        }
    }
}
