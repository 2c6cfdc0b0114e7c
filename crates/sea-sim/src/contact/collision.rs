//! The collision world shared by the link backends that have contacts: the robot's URDF
//! collision geometry and the world's obstacles as parry shapes (rapier3d-f64's geometry
//! library), and the per-(body, obstacle) contact report.
//!
//! URDF primitives (box, cylinder, capsule, sphere) become the same parry primitives. A
//! `<mesh>` (STL, OBJ or COLLADA, read with `mesh-loader`) becomes the convex hull of all
//! the vertices of all its sub-meshes, scaled per axis by the URDF `scale` in the mesh
//! frame: a non-convex mesh collides as its hull. A mesh file not found on the search path
//! is listed in [`SkippedMesh`] (published robots ship without their mesh files); one that
//! is found but cannot be read or parsed, or whose vertices span no volume, is a
//! [`SimError::Mesh`].

use crate::convert;
use crate::error::SimError;
use crate::links::ContactForce;
use nalgebra::DVector;
use nalgebra::Vector3;
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::Pose;
use parry3d_f64::shape::SharedShape;
use sea_dynamics::{
    forward_kinematics, resolve_package_path, Geometry, Model, Placement, Workspace,
};
use std::path::{Path, PathBuf};

/// Default bound on the penetration of a robot body into an obstacle [m].
pub const DEFAULT_PENETRATION_BOUND: f64 = 0.02;

/// A fixed obstacle of the world.
#[derive(Clone, Debug, PartialEq)]
pub enum Obstacle {
    /// A box with full side lengths `size` \[m\], its centre and axes at `placement` (world).
    Box {
        /// Shown in contact reports and errors.
        name: String,
        /// Full side lengths \[m\].
        size: Vector3<f64>,
        /// Centre and axes (world).
        placement: Placement,
    },
    /// The half-space `n̂ · x ≤ offset` with `n̂ = normal / |normal|` (solid below the plane,
    /// its surface at signed distance `offset` from the origin along `n̂`); `normal` points
    /// out of the solid, into free space.
    Plane {
        /// Shown in contact reports and errors.
        name: String,
        /// Points out of the solid (any length but zero).
        normal: Vector3<f64>,
        /// Signed distance of the surface from the origin along n̂ \[m\].
        offset: f64,
    },
}

impl Obstacle {
    /// The obstacle's name (as reported in [`ContactForce::obstacle`]).
    pub fn name(&self) -> &str {
        match self {
            Obstacle::Box { name, .. } | Obstacle::Plane { name, .. } => name,
        }
    }

    /// Its parry shape and world pose; an error naming the obstacle for a degenerate one.
    fn shape(&self) -> Result<(SharedShape, Pose), SimError> {
        let invalid = |name: &str, reason: String| SimError::InvalidConfig {
            field: format!("obstacle '{name}'"),
            reason,
        };
        match self {
            Obstacle::Box {
                name,
                size,
                placement,
            } => {
                if !size.iter().all(|s| s.is_finite() && *s > 0.0) {
                    return Err(invalid(
                        name,
                        format!("box size {size:?} must be finite and positive"),
                    ));
                }
                Ok(
                    convert::primitive(&Geometry::Box { size: *size }, placement)
                        .expect("a box is a primitive"),
                )
            }
            Obstacle::Plane {
                name,
                normal,
                offset,
            } => {
                let norm = normal.norm();
                if !(norm.is_finite() && norm > 0.0 && offset.is_finite()) {
                    return Err(invalid(
                        name,
                        format!(
                            "plane normal {normal:?} / offset {offset} must be finite and non-zero"
                        ),
                    ));
                }
                Ok(convert::halfspace(&(normal / norm), *offset))
            }
        }
    }
}

/// Vertices within this fraction of a mesh's extent from one plane span no volume (the
/// vertices are single precision, relative resolution 6·10⁻⁸).
const FLAT_TOLERANCE: f64 = 1e-6;

/// A collision mesh that was not turned into a collider: its file is not on the search
/// path.
#[derive(Clone, Debug, PartialEq)]
pub struct SkippedMesh {
    /// The URDF link that declared it.
    pub link: String,
    /// The file name as written in the URDF.
    pub filename: String,
    /// Why (the directories searched).
    pub reason: String,
}

/// A collision shape of the robot.
#[derive(Clone)]
pub(crate) struct RobotShape {
    /// The moving body it is attached to (`None`: the fixed base).
    pub body: Option<usize>,
    pub shape: SharedShape,
    /// Its pose in the body frame.
    pub local: Pose,
}

/// An obstacle as a parry shape.
#[derive(Clone)]
pub(crate) struct ObstacleShape {
    pub shape: SharedShape,
    /// Its world pose.
    pub pose: Pose,
    /// Its bounding box in its own frame.
    pub local_aabb: Aabb,
}

/// The robot's collision shapes and the world's obstacles.
#[derive(Clone)]
pub(crate) struct CollisionWorld {
    pub robot: Vec<RobotShape>,
    pub obstacles: Vec<ObstacleShape>,
    pub obstacle_names: Vec<String>,
    pub skipped: Vec<SkippedMesh>,
    /// The child links of the moving bodies that have a shape, if there are obstacles (the
    /// links that can report contacts), in body order.
    pub contact_links: Vec<String>,
}

impl CollisionWorld {
    /// The collision geometry of `model` (mesh files resolved against `mesh_search_path`,
    /// the ones not found listed as skipped) among `obstacles`.
    pub fn new(
        model: &Model,
        obstacles: &[Obstacle],
        mesh_search_path: &[PathBuf],
    ) -> Result<Self, SimError> {
        let mut robot = Vec::new();
        let mut skipped = Vec::new();
        for c in model.collisions() {
            let (shape, local) = match &c.geometry {
                Geometry::Mesh { filename, scale } => {
                    match resolve_package_path(filename, mesh_search_path) {
                        Ok(path) => mesh_hull(&c.link, &path, scale, &c.placement)?,
                        Err(not_found) => {
                            skipped.push(SkippedMesh {
                                link: c.link.clone(),
                                filename: filename.clone(),
                                reason: not_found.to_string(),
                            });
                            continue;
                        }
                    }
                }
                primitive => {
                    check_primitive(&c.link, primitive)?;
                    convert::primitive(primitive, &c.placement).expect("not a mesh: a primitive")
                }
            };
            robot.push(RobotShape {
                body: c.body,
                shape,
                local,
            });
        }
        let obstacles_shapes = obstacles
            .iter()
            .map(|o| {
                o.shape().map(|(shape, pose)| ObstacleShape {
                    local_aabb: shape.compute_local_aabb(),
                    shape,
                    pose,
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let contact_links = if obstacles.is_empty() {
            Vec::new()
        } else {
            (0..model.nbodies())
                .filter(|&b| robot.iter().any(|s| s.body == Some(b)))
                .map(|b| model.body_link(b).to_string())
                .collect()
        };
        Ok(Self {
            contact_links,
            robot,
            obstacles: obstacles_shapes,
            obstacle_names: obstacles.iter().map(|o| o.name().to_string()).collect(),
            skipped,
        })
    }
}

/// The largest collision size accepted [m]: beyond it a shape is a typo, not a robot part
/// (and its bounding boxes overflow).
pub const MAX_COLLISION_SIZE: f64 = 1e6;

/// A URDF primitive's sizes: finite, positive (a capsule's cylinder part may be 0, a
/// sphere), at most [`MAX_COLLISION_SIZE`]; the error names the link and the size.
fn check_primitive(link: &str, geometry: &Geometry) -> Result<(), SimError> {
    let sizes: Vec<(&str, f64, bool)> = match geometry {
        Geometry::Box { size } => vec![
            ("box size x", size.x, false),
            ("box size y", size.y, false),
            ("box size z", size.z, false),
        ],
        Geometry::Cylinder { radius, length } => vec![
            ("cylinder radius", *radius, false),
            ("cylinder length", *length, false),
        ],
        Geometry::Capsule { radius, length } => vec![
            ("capsule radius", *radius, false),
            ("capsule length", *length, true),
        ],
        Geometry::Sphere { radius } => vec![("sphere radius", *radius, false)],
        Geometry::Mesh { .. } => Vec::new(),
    };
    for (what, value, zero_allowed) in sizes {
        let positive = value > 0.0 || (zero_allowed && value == 0.0);
        if !(value.is_finite() && positive && value <= MAX_COLLISION_SIZE) {
            return Err(SimError::InvalidConfig {
                field: format!("collision {what} of link '{link}'"),
                reason: format!(
                    "must be finite, {} and at most {MAX_COLLISION_SIZE:e} m, got {value}",
                    if zero_allowed { "≥ 0" } else { "> 0" }
                ),
            });
        }
    }
    Ok(())
}

/// The collision meshes of `model` that are not found on `mesh_search_path` (the robot would
/// collide without them); an error naming the link and the file for a mesh that is found
/// but cannot be read or spans no volume.
pub fn skipped_meshes(
    model: &Model,
    mesh_search_path: &[PathBuf],
) -> Result<Vec<SkippedMesh>, SimError> {
    Ok(CollisionWorld::new(model, &[], mesh_search_path)?.skipped)
}

/// The lowest world height (z) of the moving bodies' collision shapes at the pose `q`
/// (meshes resolved against `mesh_search_path`), `None` when no moving body has a shape.
pub fn lowest_point(
    model: &Model,
    q: &DVector<f64>,
    mesh_search_path: &[PathBuf],
) -> Result<Option<f64>, SimError> {
    let world = CollisionWorld::new(model, &[], mesh_search_path)?;
    let mut ws = Workspace::new(model);
    forward_kinematics(model, &mut ws, q)?;
    Ok(world
        .robot
        .iter()
        .filter_map(|s| {
            let pose = convert::pose(ws.body_placement(s.body?)) * s.local;
            Some(s.shape.compute_aabb(&pose).mins.z)
        })
        .reduce(f64::min))
}

/// The convex hull of the collision mesh file `path` of `link` (all vertices of all its
/// sub-meshes, scaled per axis by `scale` in the mesh frame) at `placement` in the body
/// frame; an error naming the link and the file if it cannot be read or parsed or its
/// vertices span no volume.
fn mesh_hull(
    link: &str,
    path: &Path,
    scale: &Vector3<f64>,
    placement: &Placement,
) -> Result<(SharedShape, Pose), SimError> {
    let error = |reason: String| SimError::Mesh {
        link: link.to_string(),
        file: path.to_path_buf(),
        reason,
    };
    if !scale.iter().all(|x| x.is_finite()) {
        return Err(error(format!("mesh scale {scale:?} is not finite")));
    }
    let points: Vec<Vector3<f64>> = mesh_vertices(path)
        .map_err(error)?
        .into_iter()
        .map(|v| v.component_mul(scale))
        .collect();
    spans_volume(&points).map_err(error)?;
    convert::convex_hull(&points, placement)
        .ok_or_else(|| error("parry found no convex hull of its vertices".into()))
}

/// Every vertex of every sub-mesh of the mesh file `path`.
#[cfg(feature = "meshes")]
fn mesh_vertices(path: &Path) -> Result<Vec<Vector3<f64>>, String> {
    let scene = crate::contact::mesh_file::load_mesh(path).map_err(|e| e.to_string())?;
    Ok(scene
        .meshes
        .iter()
        .flat_map(|m| &m.vertices)
        .map(|v| Vector3::new(v[0].into(), v[1].into(), v[2].into()))
        .collect())
}

/// Without the `meshes` feature no mesh file is read.
#[cfg(not(feature = "meshes"))]
fn mesh_vertices(_path: &Path) -> Result<Vec<Vector3<f64>>, String> {
    Err("this build of sea-sim has no mesh loader (feature `meshes`)".into())
}

/// Whether `points` have at least 4 points that are not coplanar: with `a` the point
/// farthest from the first one `p₀` (the extent), `b` the one farthest from the line p₀a,
/// the points must reach farther than [`FLAT_TOLERANCE`] × extent from the plane p₀ab (a
/// flat set stays within rounding of it; a solid one reaches at least half its thinnest
/// width from any plane). The reason if not.
fn spans_volume(points: &[Vector3<f64>]) -> Result<(), String> {
    let Some(&p0) = points.first() else {
        return Err("it has no vertices".into());
    };
    if let Some(p) = points.iter().find(|p| !p.iter().all(|x| x.is_finite())) {
        return Err(format!("vertex {p:?} (scaled) is not finite"));
    }
    let farthest = |distance: &dyn Fn(&Vector3<f64>) -> f64| {
        points
            .iter()
            .map(|p| (distance(p), *p))
            .fold((0.0, p0), |best, x| if x.0 > best.0 { x } else { best })
    };
    let (extent, a) = farthest(&|p| (p - p0).norm());
    let along = (a - p0) / extent;
    let (_, b) = farthest(&|p| (p - p0).cross(&along).norm());
    let normal = (a - p0).cross(&(b - p0)).normalize();
    let (thickness, _) = farthest(&|p| normal.dot(&(p - p0)).abs());
    if thickness > FLAT_TOLERANCE * extent {
        return Ok(());
    }
    Err(format!(
        "its {} vertices (scaled) span no volume: all within {thickness:e} m of one plane, \
         extent {extent:e} m (a convex hull needs 4 points that are not coplanar)",
        points.len()
    ))
}

/// The contacts of one step, one entry per touching (moving body, obstacle) pair, without
/// allocating: every pair has a preallocated [`ContactForce`], and the active ones are
/// swapped to the front in (body, obstacle) order.
#[derive(Clone, Debug)]
pub(crate) struct ContactLog {
    pool: Vec<ContactForce>,
    /// Per pair (body · n_obstacles + obstacle): accumulated force, deepest depth, touched.
    accumulator: Vec<(Vector3<f64>, f64, bool)>,
    /// The pair whose entry is at each pool slot, and the slot of each pair.
    pair_at_slot: Vec<usize>,
    slot_of_pair: Vec<usize>,
    n_obstacles: usize,
    active: usize,
    penetration_bound: f64,
}

impl ContactLog {
    /// A log for the moving bodies of `model` (reported under their child links) against
    /// `obstacle_names`; a depth beyond `penetration_bound` ends a step with an error.
    pub fn new(model: &Model, obstacle_names: &[String], penetration_bound: f64) -> Self {
        let n_obstacles = obstacle_names.len();
        let pairs = model.nbodies() * n_obstacles;
        let pool = (0..pairs)
            .map(|p| ContactForce {
                link: model.body_link(p / n_obstacles).to_string(),
                obstacle: obstacle_names[p % n_obstacles].clone(),
                force: Vector3::zeros(),
                depth: 0.0,
            })
            .collect();
        Self {
            pool,
            accumulator: vec![(Vector3::zeros(), 0.0, false); pairs],
            pair_at_slot: (0..pairs).collect(),
            slot_of_pair: (0..pairs).collect(),
            n_obstacles,
            active: 0,
            penetration_bound,
        }
    }

    /// Starts a step: no pair touching.
    pub fn clear(&mut self) {
        for a in self.accumulator.iter_mut() {
            *a = (Vector3::zeros(), 0.0, false);
        }
        self.active = 0;
    }

    /// Body `body` touches obstacle `obstacle` with `force` (world, on the body) at
    /// penetration `depth` (≥ 0); forces of several points add, the deepest depth is kept.
    pub fn add(&mut self, body: usize, obstacle: usize, force: Vector3<f64>, depth: f64) {
        let a = &mut self.accumulator[body * self.n_obstacles + obstacle];
        a.0 += force;
        a.1 = a.1.max(depth);
        a.2 = true;
    }

    /// Ends a step at `time`: the touching pairs become the reported contacts; the first
    /// one deeper than the bound is an error.
    pub fn finish(&mut self, time: f64) -> Result<(), SimError> {
        let mut k = 0;
        for p in 0..self.accumulator.len() {
            let (force, depth, touched) = self.accumulator[p];
            if !touched {
                continue;
            }
            let slot = self.slot_of_pair[p];
            if slot != k {
                let other = self.pair_at_slot[k];
                self.pool.swap(slot, k);
                self.pair_at_slot.swap(slot, k);
                self.slot_of_pair[p] = k;
                self.slot_of_pair[other] = slot;
            }
            let entry = &mut self.pool[k];
            entry.force = force;
            entry.depth = depth;
            k += 1;
        }
        self.active = k;
        for c in &self.pool[..k] {
            if c.depth > self.penetration_bound {
                return Err(SimError::Penetration {
                    time,
                    body: c.link.clone(),
                    obstacle: c.obstacle.clone(),
                    depth: c.depth,
                    bound: self.penetration_bound,
                });
            }
        }
        Ok(())
    }

    /// The contacts of the last step.
    pub fn active(&self) -> &[ContactForce] {
        &self.pool[..self.active]
    }
}
