//! Compliant contacts for the reduced-coordinate link side ([`crate::ReducedLinks`]): the
//! robot's collision shapes against the world's obstacles, found by parry (rapier3d-f64's
//! collision detection), with a spring-damper normal force and regularised Coulomb friction
//! at every contact point, mapped to joint torques through the point's Jacobian and treated
//! implicitly in the link velocity like the SEA coupling and the end stops.
//!
//! At a contact point p on robot body b with penetration d ≥ 0 and unit normal n̂ (the
//! direction the obstacle pushes the robot), the point's velocity is v = J q̇, with J the
//! 3 × n translational Jacobian of p (column k: a_k × (p − o_k) for a revolute joint k on b's
//! chain with world axis a_k through o_k, a_k for a prismatic one, 0 off the chain; a
//! free-flying base's six columns are its world motion axes S_k, S_k.linear + S_k.angular × p,
//! the same rule). The
//! link step ([`crate::ReducedLinks`]) solves for one velocity u at which it takes the
//! contact force, with the positions at q + w u, and finds the contacts at a predicted
//! configuration q̂ = q + w₀ v̂ (backward Euler: w = h, w₀ = 0, v̂ = q̇; implicit midpoint:
//! w = w₀ = h/2, v̂ the predicted midpoint velocity). With the depth d̂ and J at q̂, the
//! depth at q + w u is d̂ + w₀ n̂·J v̂ − w n̂·J u to first order, so the force over the step is
//!
//! ```text
//!   f = k (d̂ + w₀ n̂·J v̂ − w n̂·J u) n̂ − c (n̂·J u) n̂ − μ_eff (I − n̂ n̂ᵀ) J u = k d_eff n̂ − A J u,
//!   A = (c + w k) n̂ n̂ᵀ + μ_eff (I − n̂ n̂ᵀ),   μ_eff = μ f_n / max(|v_t|, v_s),
//! ```
//!
//! with stiffness k, damping c, friction coefficient μ, stiction speed v_s, and the normal
//! force f_n = k d̂ − c n̂·J v̂ and the tangential speed |v_t| at (q̂, v̂). Below v_s the
//! friction is a stiff viscous damper (the point creeps at less than v_s under any load
//! inside the friction cone: Drake's "stiction tolerance"), above it the Coulomb force μ f_n
//! against the sliding direction (taken at v̂, so sliding keeps the order of the step only
//! while its speed changes little within the step). The generalized force Jᵀ f adds
//! h JᵀAJ (symmetric positive semi-definite) to the link side's system matrix and
//! h k d_eff Jᵀn̂ to its right-hand side: the step stays one SPD solve, stable for any k and
//! c. As for the end stops, a point whose normal force, predicted with u ≈ v̂, would pull is
//! left out of the step. Every contact point has the full k and c (a face contact of four
//! points is four springs).

use crate::contact::broad_phase::ShapeBound;
use crate::contact::collision::{
    CollisionWorld, ContactLog, SkippedMesh, DEFAULT_PENETRATION_BOUND,
};
use crate::convert;
use crate::error::SimError;
use crate::links::ContactForce;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query::{
    ContactManifold, DefaultQueryDispatcher, PersistentQueryDispatcher, TrackedContact, Unsupported,
};
use parry3d_f64::shape::{PackedFeatureId, PolygonalFeature, PolygonalFeatureMap, Shape};
use sea_dynamics::{Model, Placement, Workspace};

/// The compliant contact law of [`crate::ReducedLinks`] (per contact point).
#[derive(Clone, Debug, PartialEq)]
pub struct ContactLaw {
    /// Normal stiffness k [N/m].
    pub stiffness: f64,
    /// Normal damping c [N·s/m].
    pub damping: f64,
    /// Coulomb friction coefficient μ.
    pub friction: f64,
    /// Tangential speed below which friction is viscous, v_s [m/s].
    pub stiction_speed: f64,
    /// A robot body deeper than this in an obstacle stops the run with
    /// [`SimError::Penetration`] \[m\].
    pub penetration_bound: f64,
}

impl Default for ContactLaw {
    /// k = 10⁶ N/m (1 mm under 1 kN), c = 10³ N·s/m (damping ratio ≈ 0.5 for an effective
    /// mass of 1 kg, 0.16 for 10 kg), μ = 0.5 (the rapier backend's default), v_s = 10⁻⁴ m/s
    /// (Drake's default stiction tolerance), penetration bound 2 cm.
    fn default() -> Self {
        Self {
            stiffness: 1e6,
            damping: 1e3,
            friction: 0.5,
            stiction_speed: 1e-4,
            penetration_bound: DEFAULT_PENETRATION_BOUND,
        }
    }
}

impl ContactLaw {
    /// An error naming the first non-finite or out-of-range setting.
    pub fn check(&self) -> Result<(), SimError> {
        let fields = [
            ("contact.stiffness", self.stiffness, false),
            ("contact.damping", self.damping, true),
            ("contact.friction", self.friction, true),
            ("contact.stiction_speed", self.stiction_speed, false),
            ("contact.penetration_bound", self.penetration_bound, false),
        ];
        for (field, value, zero_allowed) in fields {
            let ok = value.is_finite() && (value > 0.0 || (zero_allowed && value == 0.0));
            if !ok {
                return Err(SimError::InvalidConfig {
                    field: field.into(),
                    reason: format!(
                        "must be finite and {}, got {value}",
                        if zero_allowed { "≥ 0" } else { "> 0" }
                    ),
                });
            }
        }
        Ok(())
    }
}

/// One (robot shape, obstacle) pair and its contact manifold, whose point list has its
/// capacity reserved at set-up ([`empty_manifold`]) so that no step allocates.
struct Pair {
    shape: usize,
    obstacle: usize,
    manifold: ContactManifold<(), ()>,
}

/// Most points a pair's manifold gets (two clipped quadrilaterals).
const MAX_PAIR_POINTS: usize = 8;

/// A manifold with room for [`MAX_PAIR_POINTS`], so that no contact ever allocates.
fn empty_manifold() -> ContactManifold<(), ()> {
    let mut manifold = ContactManifold::new();
    manifold.points.reserve(MAX_PAIR_POINTS);
    manifold
}

/// A contact point found at the start of a step.
#[derive(Clone, Copy, Debug)]
struct Point {
    body: usize,
    obstacle: usize,
    /// On the robot's surface, world frame.
    position: Vector3<f64>,
    /// The direction the obstacle pushes the robot (world).
    normal: Vector3<f64>,
    depth: f64,
    /// d_eff = d̂ + w₀ n̂·J v̂, the depth the step's spring starts from [m].
    effective_depth: f64,
    /// The implicit normal damping c + w k of the step [N·s/m].
    normal_damping: f64,
    /// The friction coefficient μ_eff of the step [N·s/m].
    viscous_friction: f64,
}

/// The robot's contacts with the world, for the reduced-coordinate link side.
pub(crate) struct CompliantContacts {
    world: CollisionWorld,
    law: ContactLaw,
    /// The broad-phase bound of each robot shape, and the inverse world placement of each
    /// obstacle.
    bounds: Vec<ShapeBound>,
    obstacle_inverses: Vec<Placement>,
    pairs: Vec<Pair>,
    /// Per body: the velocity coordinates that move it (its own joint's and its
    /// ancestors', a free-flying base's six included).
    chains: Vec<Vec<usize>>,
    /// The contact points of the current step (capacity kept between steps).
    points: Vec<Point>,
    /// Jacobian of one point, 3 × n (only the chain's columns are written and read).
    jacobian: DMatrix<f64>,
    log: ContactLog,
}

impl std::fmt::Debug for CompliantContacts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CompliantContacts")
            .field("law", &self.law)
            .field("obstacles", &self.world.obstacle_names)
            .field("shapes", &self.world.robot.len())
            .finish_non_exhaustive()
    }
}

/// By hand: a derived clone would copy the manifolds' point lists without their reserved
/// capacity, and the clone would allocate at its first contacts.
impl Clone for CompliantContacts {
    fn clone(&self) -> Self {
        Self {
            world: self.world.clone(),
            law: self.law.clone(),
            bounds: self.bounds.clone(),
            obstacle_inverses: self.obstacle_inverses.clone(),
            pairs: self
                .pairs
                .iter()
                .map(|p| Pair {
                    shape: p.shape,
                    obstacle: p.obstacle,
                    manifold: empty_manifold(),
                })
                .collect(),
            chains: self.chains.clone(),
            points: Vec::with_capacity(self.points.capacity()),
            jacobian: self.jacobian.clone(),
            log: self.log.clone(),
        }
    }
}

impl CompliantContacts {
    /// The contacts of `model`'s moving bodies with the obstacles of `world` under `law`.
    pub fn new(model: &Model, world: CollisionWorld, law: ContactLaw) -> Result<Self, SimError> {
        law.check()?;
        let n = model.nv();
        let bounds = world.robot.iter().map(ShapeBound::new).collect();
        let obstacle_inverses = world
            .obstacles
            .iter()
            .map(|o| convert::placement(&o.pose).inverse())
            .collect();
        let pairs: Vec<Pair> = world
            .robot
            .iter()
            .enumerate()
            .filter(|(_, s)| s.body.is_some())
            .flat_map(|(shape, _)| {
                (0..world.obstacles.len()).map(move |obstacle| Pair {
                    shape,
                    obstacle,
                    manifold: empty_manifold(),
                })
            })
            .collect();
        let log = ContactLog::new(model, &world.obstacle_names, law.penetration_bound);
        Ok(Self {
            bounds,
            obstacle_inverses,
            chains: (0..model.nbodies())
                .map(|i| {
                    std::iter::successors(Some(i), |&k| model.parent(k))
                        .flat_map(|b| model.body_velocity_range(b))
                        .collect()
                })
                .collect(),
            points: Vec::with_capacity(MAX_PAIR_POINTS * pairs.len()),
            pairs,
            jacobian: DMatrix::zeros(3, n),
            world,
            law,
            log,
        })
    }

    /// The links that can report contacts.
    pub fn links(&self) -> &[String] {
        &self.world.contact_links
    }

    /// The collision meshes not found.
    pub fn skipped_meshes(&self) -> &[SkippedMesh] {
        &self.world.skipped
    }

    /// The contacts of the last step.
    pub fn active(&self) -> &[ContactForce] {
        self.log.active()
    }

    /// Finds the contact points at the placements in `ws` (q̂, after an algorithm that
    /// updated the world placements and axes, e.g. `mass_matrix_and_nonlinear_effects`) and
    /// adds their implicit terms to the link side's `system` (h JᵀAJ) and `rhs`
    /// (h k d_eff Jᵀn̂), for the predicted velocity `qd` (v̂), the spring weight `spring` (w)
    /// and the prediction weight `prediction` (w₀) of a step of length `h` (module doc).
    #[allow(clippy::too_many_arguments)]
    pub fn assemble(
        &mut self,
        ws: &Workspace,
        qd: &DVector<f64>,
        spring: f64,
        prediction: f64,
        h: f64,
        system: &mut DMatrix<f64>,
        rhs: &mut DVector<f64>,
    ) -> Result<(), SimError> {
        self.points.clear();
        for pair in self.pairs.iter_mut() {
            let shape = &self.world.robot[pair.shape];
            let body = shape.body.expect("pairs are built for moving bodies only");
            let obstacle = &self.world.obstacles[pair.obstacle];
            let placement = ws.body_placement(body);
            if !self.bounds[pair.shape].may_touch(
                shape,
                placement,
                obstacle,
                &self.obstacle_inverses[pair.obstacle],
            ) {
                continue;
            }
            let pose = convert::pose(placement) * shape.local;
            let pos12 = pose.inv_mul(&obstacle.pose);
            contact_points(&pos12, &*shape.shape, &*obstacle.shape, &mut pair.manifold).map_err(
                |_| SimError::InvalidConfig {
                    field: format!("obstacle '{}'", self.world.obstacle_names[pair.obstacle]),
                    reason: "parry has no contact query for this shape pair".into(),
                },
            )?;
            let normal = -convert::vector_from(pose.rotation * pair.manifold.local_n1);
            for c in pair.manifold.points.iter().filter(|c| c.dist < 0.0) {
                self.points.push(Point {
                    body,
                    obstacle: pair.obstacle,
                    position: convert::vector_from(pose.transform_point(c.local_p1)),
                    normal,
                    depth: -c.dist,
                    effective_depth: 0.0,
                    normal_damping: 0.0,
                    viscous_friction: 0.0,
                });
            }
        }
        let ContactLaw {
            stiffness: k,
            damping: c,
            friction: mu,
            stiction_speed,
            ..
        } = self.law;
        let mut kept = 0;
        for i in 0..self.points.len() {
            let mut point = self.points[i];
            let chain = &self.chains[point.body];
            point_jacobian(ws, chain, &point.position, &mut self.jacobian);
            let v = point_velocity(&self.jacobian, chain, qd);
            let v_n = point.normal.dot(&v);
            point.effective_depth = point.depth + prediction * v_n;
            point.normal_damping = c + spring * k;
            // the stop rule: drop a point whose implicit normal force would pull
            if k * point.effective_depth - point.normal_damping * v_n <= 0.0 {
                continue;
            }
            let f_n = (k * point.depth - c * v_n).max(0.0);
            let v_t = (v - point.normal * v_n).norm();
            point.viscous_friction = mu * f_n / v_t.max(stiction_speed);
            let a = damping_matrix(&point);
            let f0 = point.normal * (k * point.effective_depth);
            for &col in chain {
                let j_col = self.jacobian.fixed_view::<3, 1>(0, col);
                let a_j = a * j_col;
                rhs[col] += h * j_col.dot(&f0);
                for &row in chain {
                    system[(row, col)] += h * self.jacobian.fixed_view::<3, 1>(0, row).dot(&a_j);
                }
            }
            self.points[kept] = point;
            kept += 1;
        }
        self.points.truncate(kept);
        Ok(())
    }

    /// Records the force of every point of the step at the step's velocity `qd_step` (u;
    /// same placements as [`CompliantContacts::assemble`]); the first penetration beyond the
    /// bound at `time` as an error.
    pub fn report(
        &mut self,
        ws: &Workspace,
        qd_step: &DVector<f64>,
        time: f64,
    ) -> Result<(), SimError> {
        self.log.clear();
        let k = self.law.stiffness;
        for point in &self.points {
            let chain = &self.chains[point.body];
            point_jacobian(ws, chain, &point.position, &mut self.jacobian);
            let v = point_velocity(&self.jacobian, chain, qd_step);
            let force = point.normal * (k * point.effective_depth) - damping_matrix(point) * v;
            self.log.add(point.body, point.obstacle, force, point.depth);
        }
        self.log.finish(time)
    }
}

/// The contact points of the robot shape `g1` and the obstacle `g2` (its pose in `g1`'s
/// frame: `pos12`) into `manifold`, reusing the capacity of its point list. parry's own
/// contact manifolds allocate in steps with a contact: against a half-space they replace the
/// point list on every call, and between convex shapes they copy it whenever they recompute
/// (measured: one allocation per step for a box resting on a plane; with parry's GJK/EPA and
/// feature clipping instead, 11 per step for the iiwa14 lying on a table). The obstacles are
/// half-spaces and boxes, so:
///
/// - a half-space: its normal, and the vertices of `g1`'s support feature toward it (face,
///   edge or vertex of parry's polygonal feature map) that lie below the plane;
/// - a box: the normal of the box face the robot shape penetrates least (the separating-axis
///   test on the box's three face axes, with `g1`'s support points: none penetrated means no
///   contact), then parry's clipping of `g1`'s support feature against that face; the
///   deepest support point alone if clipping gives no point. An edge of the robot against an
///   edge of the box gets the face normal, not the edge–edge one (exact for the face
///   contacts a table or a wall makes);
/// - a ball on either side: parry's own query (it keeps the list).
///
/// Border radii (capsules, rounded shapes) are added to the core shape's points.
fn contact_points(
    pos12: &Pose,
    g1: &dyn Shape,
    g2: &dyn Shape,
    manifold: &mut ContactManifold<(), ()>,
) -> Result<(), Unsupported> {
    if g1.as_ball().is_some() || g2.as_ball().is_some() {
        return DefaultQueryDispatcher
            .contact_manifold_convex_convex(pos12, g1, g2, None, None, 0.0, manifold);
    }
    let (pfm1, radius1) = g1.as_polygonal_feature_map().ok_or(Unsupported)?;
    manifold.clear();
    let mut feature1 = PolygonalFeature::default();
    if let Some(half_space) = g2.as_halfspace() {
        // the plane through pos12.translation with outward normal n (g1's frame)
        let n = pos12.rotation * half_space.normal;
        pfm1.local_support_feature(-n, &mut feature1);
        for i in 0..feature1.num_vertices {
            let p1 = feature1.vertices[i] - n * radius1;
            let dist = (p1 - pos12.translation).dot(n);
            if dist <= 0.0 {
                manifold.points.push(TrackedContact::new(
                    p1,
                    pos12.inverse_transform_point(p1 - n * dist),
                    feature1.vids[i],
                    PackedFeatureId::face(0),
                    dist,
                ));
            }
        }
        manifold.local_n1 = -n;
        manifold.local_n2 = half_space.normal;
        return Ok(());
    }
    let cuboid = g2.as_cuboid().ok_or(Unsupported)?;
    // Least-penetrated face: outward normal n2 (box frame), depth, g1's deepest point there.
    let mut least: Option<(Vector, f64, Vector)> = None;
    for axis in 0..3 {
        for sign in [1.0, -1.0] {
            let mut n2 = Vector::ZERO;
            n2[axis] = sign;
            let n = pos12.rotation * n2; // out of the box, g1's frame
            let deepest1 = pfm1.local_support_point(-n) - n * radius1;
            let depth =
                cuboid.half_extents[axis] - sign * pos12.inverse_transform_point(deepest1)[axis];
            if depth <= 0.0 {
                return Ok(()); // a separating face axis
            }
            if least.is_none_or(|(_, d, _)| depth < d) {
                least = Some((n2, depth, deepest1));
            }
        }
    }
    let (n2, depth, deepest1) = least.expect("six faces tried");
    let n1 = -(pos12.rotation * n2); // out of g1, toward the box
    let mut feature2 = PolygonalFeature::default();
    pfm1.local_support_feature(n1, &mut feature1);
    cuboid.local_support_feature(n2, &mut feature2);
    PolygonalFeature::contacts(
        pos12,
        &pos12.inverse(),
        n1,
        n2,
        &feature1,
        &feature2,
        manifold,
        false,
    );
    for c in &mut manifold.points {
        c.local_p1 += n1 * radius1;
        c.dist -= radius1;
    }
    if manifold.points.iter().all(|c| c.dist >= 0.0) {
        manifold.points.clear();
        manifold.points.push(TrackedContact::new(
            deepest1,
            pos12.inverse_transform_point(deepest1 - n1 * depth),
            PackedFeatureId::UNKNOWN,
            PackedFeatureId::UNKNOWN,
            -depth,
        ));
    }
    manifold.local_n1 = n1;
    manifold.local_n2 = n2;
    Ok(())
}

/// A = (c + h k) n̂ n̂ᵀ + μ_eff (I − n̂ n̂ᵀ) of the point.
#[inline]
fn damping_matrix(point: &Point) -> Matrix3<f64> {
    let nn = point.normal * point.normal.transpose();
    nn * point.normal_damping + (Matrix3::identity() - nn) * point.viscous_friction
}

/// The translational Jacobian of the world point `p` of the body whose joint chain is
/// `chain`, into the chain's columns of `jacobian` (3 × n): S_k.linear + S_k.angular × p,
/// the velocity of p under unit q̇_k (the world motion axes S_k are Plücker vectors about
/// the world origin).
#[inline]
fn point_jacobian(ws: &Workspace, chain: &[usize], p: &Vector3<f64>, jacobian: &mut DMatrix<f64>) {
    for &k in chain {
        let s = ws.joint_axis(k);
        let column = s.linear + s.angular.cross(p);
        jacobian.fixed_view_mut::<3, 1>(0, k).copy_from(&column);
    }
}

/// J q̇ over the chain's columns.
#[inline]
fn point_velocity(jacobian: &DMatrix<f64>, chain: &[usize], qd: &DVector<f64>) -> Vector3<f64> {
    chain.iter().fold(Vector3::zeros(), |v, &k| {
        v + jacobian.fixed_view::<3, 1>(0, k) * qd[k]
    })
}
