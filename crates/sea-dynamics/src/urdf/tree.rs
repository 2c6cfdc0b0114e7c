//! The kinematic tree of a read URDF: validation with errors that name the culprit, the
//! root joint, the merge of fixed joints into their parent body, and the warnings of
//! lenient loading.

use super::xml::{JointDescription, JointType, LinkDescription, RobotDescription};
use super::{LoadOptions, RootJoint};
use crate::error::UrdfError;
use crate::inertia::Inertia;
use crate::joint::JointModel;
use crate::model::{CollisionShape, Frame, FrameKind, JointInfo, JointKind, JointLimits, Model};
use crate::placement::Placement;
use crate::warning::ModelWarning;
use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use std::collections::HashMap;

/// Pinocchio's name for a free-flyer it adds above the root link.
const ADDED_ROOT_JOINT: &str = "root_joint";

pub(super) fn build(
    robot: &RobotDescription,
    source: &str,
    options: LoadOptions,
) -> Result<Model, UrdfError> {
    let mut model = Builder::new(robot, source)?.build(options)?;
    if options.strict {
        if let Some(w) = model.warnings.first() {
            return Err(w.clone().into_error(source));
        }
    }
    // A coordinate is massless when it moves no inertia at all: M's diagonal at the
    // neutral configuration (exactly zero for a massless finger, rounding-level for a point
    // mass on its own axis).
    let diagonal = neutral_mass_diagonal(&model);
    let scale = diagonal.iter().copied().fold(0.0, f64::max);
    let offset = model.nv() - model.joints.len();
    let massless: Vec<(String, String)> = model
        .joints
        .iter()
        .zip(&diagonal[offset..])
        .filter(|(_, &m)| m <= 1e-14 * scale)
        .map(|(info, _)| (info.name.clone(), info.child_link.clone()))
        .collect();
    for (joint, link) in massless {
        // The massless-body warning of the same link says less.
        model
            .warnings
            .retain(|w| !matches!(w, ModelWarning::MasslessBody { joint: j, .. } if *j == joint));
        let warning = ModelWarning::MasslessCoordinate { joint, link };
        if options.strict {
            return Err(warning.into_error(source));
        }
        model.warnings.push(warning);
    }
    Ok(model)
}

/// The diagonal of M at the neutral configuration in O(n) memory (no n × n workspace at
/// load): the composite inertia of each body's subtree in its own frame,
/// I^c_i = I_i + Σ_children X_c I^c_c, and M_kk = S_kᵀ I^c_i S_k (RBDA §6.2).
fn neutral_mass_diagonal(model: &Model) -> Vec<f64> {
    let q = model.neutral_configuration();
    let mut composite = model.inertias.clone();
    for i in (0..model.nbodies()).rev() {
        if let Some(p) = model.parents[i] {
            let q_joint = &q.as_slice()[model.idx_q[i]..];
            let local = model.joint_models[i].local_placement(&model.joint_placements[i], q_joint);
            let moved = composite[i].transformed(&local);
            composite[p] += moved;
        }
    }
    let mut diagonal = vec![0.0; model.nv()];
    for (i, jm) in model.joint_models.iter().enumerate() {
        for k in 0..jm.nv() {
            let mut unit = [0.0; 6];
            unit[k] = 1.0;
            let s = jm.motion(&unit);
            diagonal[model.idx_v[i] + k] = s.dot(&composite[i].mul_motion(&s));
        }
    }
    diagonal
}

struct Builder<'a> {
    robot: &'a RobotDescription,
    source: &'a str,
    link_index: HashMap<&'a str, usize>,
    /// Joints whose parent is each link, in file order.
    children: Vec<Vec<usize>>,
    parents: Vec<Option<usize>>,
    joints: Vec<JointInfo>,
    body_joint_names: Vec<String>,
    /// The link each body's joint moves (its first link).
    body_links: Vec<String>,
    joint_models: Vec<JointModel>,
    joint_placements: Vec<Placement>,
    inertias: Vec<Inertia>,
    frames: Vec<Frame>,
    collisions: Vec<CollisionShape>,
    warnings: Vec<ModelWarning>,
}

impl<'a> Builder<'a> {
    fn new(robot: &'a RobotDescription, source: &'a str) -> Result<Self, UrdfError> {
        let mut link_index = HashMap::new();
        for (i, link) in robot.links.iter().enumerate() {
            if link_index.insert(link.name.as_str(), i).is_some() {
                return Err(UrdfError::DuplicateName {
                    source_name: source.to_string(),
                    kind: "link",
                    name: link.name.clone(),
                });
            }
        }
        let mut joint_names = HashMap::new();
        let mut children = vec![Vec::new(); robot.links.len()];
        for (j, joint) in robot.joints.iter().enumerate() {
            if joint_names.insert(joint.name.as_str(), j).is_some() {
                return Err(UrdfError::DuplicateName {
                    source_name: source.to_string(),
                    kind: "joint",
                    name: joint.name.clone(),
                });
            }
            let find = |role: &'static str, link: &str| {
                link_index
                    .get(link)
                    .copied()
                    .ok_or_else(|| UrdfError::MissingLink {
                        source_name: source.to_string(),
                        joint: joint.name.clone(),
                        role,
                        link: link.to_string(),
                    })
            };
            let parent = find("parent", &joint.parent)?;
            find("child", &joint.child)?;
            children[parent].push(j);
        }
        Ok(Self {
            robot,
            source,
            link_index,
            children,
            parents: Vec::new(),
            joints: Vec::new(),
            body_joint_names: Vec::new(),
            body_links: Vec::new(),
            joint_models: Vec::new(),
            joint_placements: Vec::new(),
            inertias: Vec::new(),
            frames: Vec::new(),
            collisions: Vec::new(),
            warnings: Vec::new(),
        })
    }

    fn err_loop(&self, link: &str, detail: String) -> UrdfError {
        UrdfError::Loop {
            source_name: self.source.to_string(),
            link: link.to_string(),
            detail,
        }
    }

    fn floating(&self, joint: &JointDescription, reason: &'static str) -> UrdfError {
        UrdfError::FloatingBase {
            source_name: self.source.to_string(),
            joint: joint.name.clone(),
            joint_type: joint.joint_type.as_str().to_string(),
            reason,
        }
    }

    /// The unique root link, after checking that every link has at most one parent joint.
    fn root(&self) -> Result<usize, UrdfError> {
        if self.robot.links.is_empty() {
            return Err(UrdfError::NoLinks {
                source_name: self.source.to_string(),
            });
        }
        let mut parent_joint: Vec<Option<&str>> = vec![None; self.robot.links.len()];
        for joint in &self.robot.joints {
            let child = self.link_index[joint.child.as_str()];
            if let Some(first) = parent_joint[child] {
                return Err(self.err_loop(
                    &joint.child,
                    format!(
                        "it is the child of both joint '{first}' and joint '{}'",
                        joint.name
                    ),
                ));
            }
            parent_joint[child] = Some(&joint.name);
        }
        let roots: Vec<usize> = (0..self.robot.links.len())
            .filter(|&l| parent_joint[l].is_none())
            .collect();
        match roots.as_slice() {
            [root] => Ok(*root),
            [] => Err(self.err_loop(
                &self.robot.links[0].name,
                "every link has a parent joint, so the joints form a cycle".into(),
            )),
            _ => Err(UrdfError::MultipleRoots {
                source_name: self.source.to_string(),
                roots: roots
                    .iter()
                    .map(|&l| self.robot.links[l].name.clone())
                    .collect(),
            }),
        }
    }

    /// The URDF's own free-flyer: a `type="floating"` joint from the root link (at most
    /// one). Floating joints elsewhere and planar joints are refused.
    fn floating_root_joint(&self, root: usize) -> Result<Option<usize>, UrdfError> {
        let mut found = None;
        for (j, joint) in self.robot.joints.iter().enumerate() {
            match joint.joint_type {
                JointType::Planar => {
                    return Err(self.floating(joint, "planar joints are not supported"))
                }
                JointType::Floating if self.link_index[joint.parent.as_str()] != root => {
                    return Err(self.floating(
                        joint,
                        "a floating joint is supported only from the root link (as the \
                         free-flyer base)",
                    ))
                }
                JointType::Floating if found.is_some() => {
                    return Err(self.floating(
                        joint,
                        "the root link has a second floating joint; one free-flyer base is \
                         supported",
                    ))
                }
                JointType::Floating => found = Some(j),
                _ => {}
            }
        }
        Ok(found)
    }

    /// The link's inertia in its own frame; checked only if a joint moves it (`moving`).
    fn link_inertia(&mut self, link: &LinkDescription, moving: bool) -> Result<Inertia, UrdfError> {
        let Some(inertial) = &link.inertial else {
            return Ok(Inertia::zero());
        };
        let mass = inertial.mass;
        if mass < 0.0 {
            return Err(UrdfError::InvalidMass {
                source_name: self.source.to_string(),
                link: link.name.clone(),
                mass,
                reason: "mass must not be negative".into(),
            });
        }
        let [ixx, ixy, ixz, iyy, iyz, izz] = inertial.inertia;
        let mut at_com = Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
        // A massless link may have no rotational inertia; any it has is lumped into its body,
        // so it must be valid too.
        if moving && (mass > 0.0 || at_com != Matrix3::zeros()) {
            at_com = self.check_inertia(&link.name, mass, at_com)?;
        }
        let frame = &inertial.origin;
        let rotated = frame.rotation * at_com * frame.rotation.transpose();
        Ok(Inertia::from_mass_com_inertia(
            mass,
            frame.translation,
            rotated,
        ))
    }

    /// Refuses a clearly negative principal moment; warns of a zero one (point mass, thin
    /// rod; a rounding-level negative one is set to zero) and of a broken triangle
    /// inequality. "Rounding level" is 1e-9 of the body's scale, the larger of the moments'
    /// sum and m · (1 mm)².
    fn check_inertia(
        &mut self,
        link: &str,
        mass: f64,
        at_com: Matrix3<f64>,
    ) -> Result<Matrix3<f64>, UrdfError> {
        let eigen = SymmetricEigen::new(at_com);
        let mut m: [f64; 3] = eigen.eigenvalues.into();
        m.sort_by(f64::total_cmp);
        let scale = (m[0].abs() + m[1].abs() + m[2].abs()).max(mass * 1e-6);
        let tol = 1e-9 * scale;
        if m[0] < -tol {
            return Err(UrdfError::InertiaNotPositiveDefinite {
                source_name: self.source.to_string(),
                link: link.to_string(),
                moments: m,
            });
        }
        let mut out = at_com;
        if m[0] <= tol {
            let clamped = m[0] < 0.0;
            if clamped {
                let moments = eigen.eigenvalues.map(|x| x.max(0.0));
                out = eigen.eigenvectors
                    * Matrix3::from_diagonal(&moments)
                    * eigen.eigenvectors.transpose();
            }
            self.warnings.push(ModelWarning::SingularInertia {
                link: link.to_string(),
                moments: m,
                clamped,
            });
        }
        if m[0] + m[1] < m[2] - tol {
            self.warnings.push(ModelWarning::TriangleInequality {
                link: link.to_string(),
                moments: m,
            });
        }
        Ok(out)
    }

    fn add_collisions(
        &mut self,
        link: &LinkDescription,
        body: Option<usize>,
        link_in_body: &Placement,
    ) {
        for c in &link.collisions {
            self.collisions.push(CollisionShape {
                link: link.name.clone(),
                body,
                placement: link_in_body.compose(&c.origin),
                geometry: c.geometry.clone(),
            });
        }
    }

    fn joint_kind(&self, joint: &JointDescription) -> Result<Option<JointKind>, UrdfError> {
        match joint.joint_type {
            JointType::Revolute => Ok(Some(JointKind::Revolute)),
            JointType::Continuous => Ok(Some(JointKind::Continuous)),
            JointType::Prismatic => Ok(Some(JointKind::Prismatic)),
            JointType::Fixed => Ok(None),
            JointType::Floating | JointType::Planar => {
                unreachable!("checked by floating_root_joint")
            }
            JointType::Spherical => Err(UrdfError::UnsupportedJoint {
                source_name: self.source.to_string(),
                joint: joint.name.clone(),
            }),
        }
    }

    fn joint_info(
        &mut self,
        joint: &JointDescription,
        kind: JointKind,
    ) -> Result<JointInfo, UrdfError> {
        let norm = joint.axis.norm();
        if norm < 1e-12 {
            return Err(UrdfError::ZeroAxis {
                source_name: self.source.to_string(),
                joint: joint.name.clone(),
            });
        }
        let limit = match (&joint.limit, kind) {
            (Some(l), _) => JointLimits {
                lower: l.lower,
                upper: l.upper,
                effort: l.effort,
                velocity: l.velocity,
            },
            (None, JointKind::Continuous) => JointLimits {
                lower: 0.0,
                upper: 0.0,
                effort: 0.0,
                velocity: 0.0,
            },
            (None, _) => {
                return Err(UrdfError::MissingLimit {
                    source_name: self.source.to_string(),
                    joint: joint.name.clone(),
                    joint_type: kind.as_str(),
                })
            }
        };
        let (lower, upper) = match kind {
            JointKind::Continuous => (f64::NEG_INFINITY, f64::INFINITY),
            _ => (limit.lower, limit.upper),
        };
        if lower > upper {
            self.warnings.push(ModelWarning::LimitsReversed {
                joint: joint.name.clone(),
                lower,
                upper,
            });
        }
        if let Some(m) = &joint.mimic {
            let reason = if m.joint == joint.name {
                Some("is itself")
            } else if !self.robot.joints.iter().any(|j| j.name == m.joint) {
                Some("does not exist")
            } else {
                None
            };
            if let Some(reason) = reason {
                self.warnings.push(ModelWarning::InvalidMimic {
                    joint: joint.name.clone(),
                    mimicked: m.joint.clone(),
                    reason,
                });
            }
        }
        Ok(JointInfo {
            name: joint.name.clone(),
            kind,
            axis: joint.axis / norm,
            parent_link: joint.parent.clone(),
            child_link: joint.child.clone(),
            limits: JointLimits {
                lower,
                upper,
                ..limit
            },
            damping: joint.damping,
            friction: joint.friction,
            mimic: joint.mimic.clone(),
        })
    }

    /// A new body moved by `joint_model` (named `joint_name`, moving `link`) under `parent`.
    fn add_body(
        &mut self,
        parent: Option<usize>,
        (joint_name, link): (&str, &str),
        joint_model: JointModel,
        placement: Placement,
    ) -> usize {
        self.parents.push(parent);
        self.body_joint_names.push(joint_name.to_string());
        self.body_links.push(link.to_string());
        self.joint_models.push(joint_model);
        self.joint_placements.push(placement);
        self.inertias.push(Inertia::zero());
        self.parents.len() - 1
    }

    /// Adds a link's frame, collisions and inertia to `body`, then queues its child joints
    /// (`first`, the URDF's floating root joint, to be taken first).
    fn visit_link(
        &mut self,
        l: usize,
        body: Option<usize>,
        link_in_body: Placement,
        pending: &mut Vec<(usize, Option<usize>, Placement)>,
        first: Option<usize>,
    ) -> Result<(), UrdfError> {
        let link = &self.robot.links[l];
        self.frames.push(Frame {
            name: link.name.clone(),
            kind: FrameKind::Link,
            body,
            placement: link_in_body,
        });
        self.add_collisions(link, body, &link_in_body);
        let inertia = self.link_inertia(link, body.is_some())?;
        if let Some(b) = body {
            self.inertias[b] += inertia.transformed(&link_in_body);
        }
        let order = self.children[l]
            .iter()
            .rev()
            .filter(|&&j| Some(j) != first)
            .chain(first.iter().filter(|j| self.children[l].contains(j)));
        pending.extend(order.map(|&j| (j, body, link_in_body)));
        Ok(())
    }

    fn build(mut self, options: LoadOptions) -> Result<Model, UrdfError> {
        let robot = self.robot;
        let root = self.root()?;
        let urdf_free_flyer = self.floating_root_joint(root)?;
        let root_joint = if urdf_free_flyer.is_some() {
            RootJoint::FreeFlyer
        } else {
            options.root
        };
        // Depth-first pre-order over joints, children in file order: every subtree of bodies
        // is then a contiguous index range. Entries: joint, parent body, parent link placement.
        let mut pending = Vec::new();
        let mut visited = vec![false; robot.links.len()];
        visited[root] = true;
        let root_body = match (root_joint, urdf_free_flyer) {
            (RootJoint::FreeFlyer, None) => Some(self.add_body(
                None,
                (ADDED_ROOT_JOINT, &robot.links[root].name),
                JointModel::FreeFlyer,
                Placement::identity(),
            )),
            _ => None,
        };
        if let Some(b) = root_body {
            self.frames.push(Frame {
                name: ADDED_ROOT_JOINT.to_string(),
                kind: FrameKind::Joint,
                body: Some(b),
                placement: Placement::identity(),
            });
        }
        self.visit_link(
            root,
            root_body,
            Placement::identity(),
            &mut pending,
            urdf_free_flyer,
        )?;
        while let Some((j, parent_body, parent_in_body)) = pending.pop() {
            let joint = &robot.joints[j];
            let child = self.link_index[joint.child.as_str()];
            visited[child] = true;
            let child_in_parent_body = parent_in_body.compose(&joint.origin);
            let (body, link_in_body, kind) = if Some(j) == urdf_free_flyer {
                let b = self.add_body(
                    parent_body,
                    (&joint.name, &joint.child),
                    JointModel::FreeFlyer,
                    child_in_parent_body,
                );
                (Some(b), Placement::identity(), FrameKind::Joint)
            } else {
                match self.joint_kind(joint)? {
                    Some(kind) => {
                        let info = self.joint_info(joint, kind)?;
                        let model = JointModel::from_info(&info);
                        let b = self.add_body(
                            parent_body,
                            (&joint.name, &joint.child),
                            model,
                            child_in_parent_body,
                        );
                        self.joints.push(info);
                        (Some(b), Placement::identity(), FrameKind::Joint)
                    }
                    None => (parent_body, child_in_parent_body, FrameKind::FixedJoint),
                }
            };
            self.frames.push(Frame {
                name: joint.name.clone(),
                kind,
                body,
                placement: link_in_body,
            });
            self.visit_link(child, body, link_in_body, &mut pending, None)?;
        }
        if let Some(l) = visited.iter().position(|v| !v) {
            return Err(self.err_loop(
                &robot.links[l].name,
                "it is not reachable from the root link, so its joints form a cycle".into(),
            ));
        }
        self.check_moving_masses();
        let n = self.parents.len();
        let mut subtree_end: Vec<usize> = (0..n).collect();
        for i in (0..n).rev() {
            if let Some(p) = self.parents[i] {
                subtree_end[p] = subtree_end[p].max(subtree_end[i]);
            }
        }
        // Coordinates in body order; a joint's DOFs form a chain in the DOF tree.
        let (mut idx_q, mut idx_v, mut dof_parent) = (Vec::new(), Vec::new(), Vec::new());
        let mut nq = 0;
        for (b, jm) in self.joint_models.iter().enumerate() {
            idx_q.push(nq);
            idx_v.push(dof_parent.len());
            nq += jm.nq();
            let parent_dof = self.parents[b].map(|p| idx_v[p] + self.joint_models[p].nv() - 1);
            for k in 0..jm.nv() {
                let v = dof_parent.len();
                dof_parent.push(if k == 0 { parent_dof } else { Some(v - 1) });
            }
        }
        let root_link = match urdf_free_flyer {
            Some(j) => robot.joints[j].child.clone(),
            None => robot.links[root].name.clone(),
        };
        Ok(Model {
            name: robot.name.clone(),
            root_link,
            root_joint,
            parents: self.parents,
            joints: self.joints,
            body_joint_names: self.body_joint_names,
            joint_models: self.joint_models,
            joint_placements: self.joint_placements,
            inertias: self.inertias,
            idx_q,
            idx_v,
            dof_parent,
            nq,
            frames: self.frames,
            collisions: self.collisions,
            gravity: Vector3::new(0.0, 0.0, -9.81),
            subtree_end,
            warnings: self.warnings,
        })
    }

    /// A moving body without mass (with the links fixed to it) is doubtful; whether its
    /// coordinate moves any mass at all is checked on the built model.
    fn check_moving_masses(&mut self) {
        for b in 0..self.parents.len() {
            if self.inertias[b].mass <= 0.0 {
                self.warnings.push(ModelWarning::MasslessBody {
                    link: self.body_links[b].clone(),
                    joint: self.body_joint_names[b].clone(),
                });
            }
        }
    }
}
