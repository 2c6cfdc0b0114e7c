//! Reading a URDF document into plain descriptions of its links and joints, with roxmltree.
//!
//! What is read follows urdfdom (the parser behind ROS and Pinocchio): only top-level
//! `<link>` and `<joint>` elements, and in them only the URDF elements; of an element that
//! may appear once (`<origin>`, `<axis>`, `<limit>`, `<inertial>`, …) the first counts, as
//! in urdfdom. Everything else — `<visual>` (materials, textures, colours, visual meshes),
//! `<transmission>`, `<gazebo>`, unknown elements — is skipped unread, so it can never
//! refuse a robot. A number is invalid when it does not parse; where the model needs a
//! finite value (placements, axes, inertias, geometry) NaN and ±∞ are invalid too, while a
//! limit may be ±∞ ("no limit").

use crate::error::UrdfError;
use crate::model::{Geometry, Mimic};
use crate::placement::Placement;
use nalgebra::Vector3;

/// Documents nested deeper than this are refused before anything is read (a URDF is about
/// six elements deep; the bound keeps pathological input from costing more than reading).
pub(crate) const MAX_DEPTH: usize = 256;

/// A `<robot>`: its name and its top-level links and joints, in file order.
pub(crate) struct RobotDescription {
    pub name: String,
    pub links: Vec<LinkDescription>,
    pub joints: Vec<JointDescription>,
}

pub(crate) struct LinkDescription {
    pub name: String,
    pub inertial: Option<InertialDescription>,
    pub collisions: Vec<CollisionDescription>,
}

/// `<inertial>`: the centre-of-mass frame, the mass and the six inertia entries about it.
pub(crate) struct InertialDescription {
    pub origin: Placement,
    pub mass: f64,
    /// ixx, ixy, ixz, iyy, iyz, izz.
    pub inertia: [f64; 6],
}

pub(crate) struct CollisionDescription {
    pub origin: Placement,
    pub geometry: Geometry,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum JointType {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
    Floating,
    Planar,
    Spherical,
}

impl JointType {
    pub fn as_str(self) -> &'static str {
        match self {
            JointType::Revolute => "revolute",
            JointType::Continuous => "continuous",
            JointType::Prismatic => "prismatic",
            JointType::Fixed => "fixed",
            JointType::Floating => "floating",
            JointType::Planar => "planar",
            JointType::Spherical => "spherical",
        }
    }
}

/// `<limit>`; `lower` and `upper` default to 0 as in urdfdom, `velocity` to +∞ from URDF
/// 1.2 on.
pub(crate) struct LimitDescription {
    pub lower: f64,
    pub upper: f64,
    pub effort: f64,
    pub velocity: f64,
}

pub(crate) struct JointDescription {
    pub name: String,
    pub joint_type: JointType,
    pub origin: Placement,
    pub parent: String,
    pub child: String,
    /// `<axis xyz>`, (1, 0, 0) when absent (urdfdom's default).
    pub axis: Vector3<f64>,
    pub limit: Option<LimitDescription>,
    pub damping: f64,
    pub friction: f64,
    pub mimic: Option<Mimic>,
}

/// Parses `xml` and reads the robot.
pub(crate) fn read(xml: &str, source_name: &str) -> Result<RobotDescription, UrdfError> {
    let reader = Reader { source_name };
    let doc = roxmltree::Document::parse(xml).map_err(|e| reader.malformed(e.to_string()))?;
    reader.check_depth(&doc)?;
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(reader.malformed(format!(
            "the root element is <{}>, expected <robot>",
            root.tag_name().name()
        )));
    }
    // URDF 1.2 made <limit velocity> optional.
    let version = root.attribute("version").and_then(|v| {
        let (major, minor) = v.trim().split_once('.')?;
        Some((major.parse::<u32>().ok()?, minor.parse::<u32>().ok()?))
    });
    let limit_needs_velocity = version.is_none_or(|v| v < (1, 2));
    let mut robot = RobotDescription {
        name: root.attribute("name").unwrap_or("").to_string(),
        links: Vec::new(),
        joints: Vec::new(),
    };
    for node in root.children().filter(|n| n.is_element()) {
        match node.tag_name().name() {
            "link" => robot.links.push(reader.link(node)?),
            "joint" => robot.joints.push(reader.joint(node, limit_needs_velocity)?),
            _ => {}
        }
    }
    Ok(robot)
}

struct Reader<'s> {
    source_name: &'s str,
}

/// An element inside a link or joint, for messages: "joint 'elbow' <axis>"; an `<origin>`
/// is qualified by its parent ("link 'hand' <collision> <origin>"), since several elements
/// have one.
#[derive(Clone, Copy)]
struct Element<'a> {
    owner: &'a str,
    owner_name: &'a str,
    parent: Option<&'a str>,
    tag: &'a str,
}

impl std::fmt::Display for Element<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} '{}'", self.owner, self.owner_name)?;
        if let Some(p) = self.parent {
            write!(f, " <{p}>")?;
        }
        if self.tag != self.owner {
            write!(f, " <{}>", self.tag)?;
        }
        Ok(())
    }
}

impl<'s> Reader<'s> {
    fn malformed(&self, message: String) -> UrdfError {
        UrdfError::Malformed {
            source_name: self.source_name.to_string(),
            message,
        }
    }

    /// Refuses documents nested deeper than [`MAX_DEPTH`] (nodes are in document order, so
    /// a node's parent is seen before it).
    fn check_depth(&self, doc: &roxmltree::Document) -> Result<(), UrdfError> {
        let mut depth = vec![0usize; doc.descendants().count() + 1];
        for node in doc.descendants() {
            let d = node.parent().map_or(0, |p| depth[p.id().get_usize()] + 1);
            depth[node.id().get_usize()] = d;
            if d > MAX_DEPTH {
                return Err(UrdfError::TooDeep {
                    source_name: self.source_name.to_string(),
                    element: node.tag_name().name().to_string(),
                    limit: MAX_DEPTH,
                });
            }
        }
        Ok(())
    }

    fn missing(&self, element: Element, part: &str) -> UrdfError {
        self.malformed(format!("{element} is missing `{part}`"))
    }

    fn invalid(&self, element: Element, attribute: &str, text: &str) -> UrdfError {
        UrdfError::InvalidNumber {
            source_name: self.source_name.to_string(),
            element: element.to_string(),
            attribute: attribute.to_string(),
            text: text.to_string(),
        }
    }

    /// The numbers of attribute `name` (whitespace-separated, exactly `N`), `None` if absent.
    fn numbers<const N: usize>(
        &self,
        node: roxmltree::Node,
        element: Element,
        name: &str,
        finite: bool,
    ) -> Result<Option<[f64; N]>, UrdfError> {
        let Some(text) = node.attribute(name) else {
            return Ok(None);
        };
        let mut out = [0.0; N];
        let mut tokens = text.split_whitespace();
        for x in out.iter_mut() {
            *x = tokens
                .next()
                .and_then(|t| t.parse::<f64>().ok())
                .filter(|x| !x.is_nan() && (!finite || x.is_finite()))
                .ok_or_else(|| self.invalid(element, name, text))?;
        }
        if tokens.next().is_some() {
            return Err(self.invalid(element, name, text));
        }
        Ok(Some(out))
    }

    fn number(
        &self,
        node: roxmltree::Node,
        element: Element,
        name: &str,
        finite: bool,
    ) -> Result<Option<f64>, UrdfError> {
        Ok(self.numbers::<1>(node, element, name, finite)?.map(|[x]| x))
    }

    fn required_number(
        &self,
        node: roxmltree::Node,
        element: Element,
        name: &str,
        finite: bool,
    ) -> Result<f64, UrdfError> {
        self.number(node, element, name, finite)?
            .ok_or_else(|| self.missing(element, name))
    }

    /// `<origin xyz rpy>` under `parent`, the identity when absent.
    fn origin(&self, parent: roxmltree::Node, owner: Element) -> Result<Placement, UrdfError> {
        let Some(node) = first_child(parent, "origin") else {
            return Ok(Placement::identity());
        };
        let element = Element {
            parent: (owner.tag != owner.owner).then_some(owner.tag),
            tag: "origin",
            ..owner
        };
        let xyz = self.numbers::<3>(node, element, "xyz", true)?;
        let rpy = self.numbers::<3>(node, element, "rpy", true)?;
        Ok(Placement::from_xyz_rpy(
            xyz.unwrap_or_default(),
            rpy.unwrap_or_default(),
        ))
    }

    fn link(&self, node: roxmltree::Node) -> Result<LinkDescription, UrdfError> {
        let name = node
            .attribute("name")
            .ok_or_else(|| self.malformed("<link> is missing `name`".into()))?;
        let element = |tag| Element {
            owner: "link",
            owner_name: name,
            parent: None,
            tag,
        };
        let inertial = match first_child(node, "inertial") {
            Some(n) => Some(self.inertial(n, element("inertial"))?),
            None => None,
        };
        let collisions = children(node, "collision")
            .map(|c| {
                let owner = element("collision");
                let geometry =
                    first_child(c, "geometry").ok_or_else(|| self.missing(owner, "geometry"))?;
                Ok(CollisionDescription {
                    origin: self.origin(c, owner)?,
                    geometry: self.geometry(geometry, element)?,
                })
            })
            .collect::<Result<_, UrdfError>>()?;
        Ok(LinkDescription {
            name: name.to_string(),
            inertial,
            collisions,
        })
    }

    fn inertial(
        &self,
        node: roxmltree::Node,
        element: Element,
    ) -> Result<InertialDescription, UrdfError> {
        let mass_node = first_child(node, "mass").ok_or_else(|| self.missing(element, "mass"))?;
        let mass_element = Element {
            tag: "mass",
            ..element
        };
        let mass = self.required_number(mass_node, mass_element, "value", true)?;
        let inertia_node =
            first_child(node, "inertia").ok_or_else(|| self.missing(element, "inertia"))?;
        let inertia_element = Element {
            tag: "inertia",
            ..element
        };
        let mut inertia = [0.0; 6];
        for (x, name) in inertia
            .iter_mut()
            .zip(["ixx", "ixy", "ixz", "iyy", "iyz", "izz"])
        {
            *x = self.required_number(inertia_node, inertia_element, name, true)?;
        }
        Ok(InertialDescription {
            origin: self.origin(node, element)?,
            mass,
            inertia,
        })
    }

    fn geometry<'a>(
        &self,
        node: roxmltree::Node<'a, '_>,
        element: impl Fn(&'a str) -> Element<'a>,
    ) -> Result<Geometry, UrdfError> {
        const SHAPES: [&str; 5] = ["box", "cylinder", "capsule", "sphere", "mesh"];
        let shape = node
            .children()
            .find(|c| c.is_element() && SHAPES.contains(&c.tag_name().name()))
            .ok_or_else(|| {
                self.malformed(format!(
                    "{} has no <box>, <cylinder>, <capsule>, <sphere> or <mesh>",
                    element("geometry")
                ))
            })?;
        let tag = shape.tag_name().name();
        let e = element(tag);
        let scalar = |name| self.required_number(shape, e, name, true);
        Ok(match tag {
            "box" => Geometry::Box {
                size: Vector3::from(
                    self.numbers::<3>(shape, e, "size", true)?
                        .ok_or_else(|| self.missing(e, "size"))?,
                ),
            },
            "cylinder" => Geometry::Cylinder {
                radius: scalar("radius")?,
                length: scalar("length")?,
            },
            "capsule" => Geometry::Capsule {
                radius: scalar("radius")?,
                length: scalar("length")?,
            },
            "sphere" => Geometry::Sphere {
                radius: scalar("radius")?,
            },
            _ => Geometry::Mesh {
                filename: shape
                    .attribute("filename")
                    .ok_or_else(|| self.missing(e, "filename"))?
                    .to_string(),
                scale: Vector3::from(
                    self.numbers::<3>(shape, e, "scale", true)?
                        .unwrap_or([1.0; 3]),
                ),
            },
        })
    }

    fn joint(
        &self,
        node: roxmltree::Node,
        limit_needs_velocity: bool,
    ) -> Result<JointDescription, UrdfError> {
        let name = node
            .attribute("name")
            .ok_or_else(|| self.malformed("<joint> is missing `name`".into()))?;
        let element = |tag| Element {
            owner: "joint",
            owner_name: name,
            parent: None,
            tag,
        };
        let type_text = node.attribute("type").unwrap_or("");
        let joint_type = match type_text {
            "revolute" => JointType::Revolute,
            "continuous" => JointType::Continuous,
            "prismatic" => JointType::Prismatic,
            "fixed" => JointType::Fixed,
            "floating" => JointType::Floating,
            "planar" => JointType::Planar,
            "spherical" => JointType::Spherical,
            other => {
                return Err(UrdfError::UnknownJointType {
                    source_name: self.source_name.to_string(),
                    joint: name.to_string(),
                    joint_type: other.to_string(),
                })
            }
        };
        let link_of = |role| {
            let e = element(role);
            let n = first_child(node, role).ok_or_else(|| self.missing(element("joint"), role))?;
            n.attribute("link")
                .map(str::to_string)
                .ok_or_else(|| self.missing(e, "link"))
        };
        let parent = link_of("parent")?;
        let child = link_of("child")?;
        let axis = match first_child(node, "axis") {
            Some(n) => Vector3::from(
                self.numbers::<3>(n, element("axis"), "xyz", true)?
                    .ok_or_else(|| self.missing(element("axis"), "xyz"))?,
            ),
            None => Vector3::x(),
        };
        let limit = match first_child(node, "limit") {
            Some(n) => Some(self.limit(n, element("limit"), limit_needs_velocity)?),
            None => None,
        };
        let (mut damping, mut friction) = (0.0, 0.0);
        if let Some(n) = first_child(node, "dynamics") {
            let e = element("dynamics");
            damping = self.number(n, e, "damping", true)?.unwrap_or(0.0);
            friction = self.number(n, e, "friction", true)?.unwrap_or(0.0);
        }
        let mimic = match first_child(node, "mimic") {
            Some(n) => {
                let e = element("mimic");
                Some(Mimic {
                    joint: n
                        .attribute("joint")
                        .ok_or_else(|| self.missing(e, "joint"))?
                        .to_string(),
                    multiplier: self.number(n, e, "multiplier", true)?.unwrap_or(1.0),
                    offset: self.number(n, e, "offset", true)?.unwrap_or(0.0),
                })
            }
            None => None,
        };
        // Read for their numbers only (what urdfdom checks), not kept.
        if let Some(n) = first_child(node, "calibration") {
            for a in ["rising", "falling"] {
                self.number(n, element("calibration"), a, false)?;
            }
        }
        if let Some(n) = first_child(node, "safety_controller") {
            let e = element("safety_controller");
            self.required_number(n, e, "k_velocity", false)?;
            for a in ["k_position", "soft_lower_limit", "soft_upper_limit"] {
                self.number(n, e, a, false)?;
            }
        }
        Ok(JointDescription {
            name: name.to_string(),
            joint_type,
            origin: self.origin(node, element("joint"))?,
            parent,
            child,
            axis,
            limit,
            damping,
            friction,
            mimic,
        })
    }

    fn limit(
        &self,
        node: roxmltree::Node,
        element: Element,
        needs_velocity: bool,
    ) -> Result<LimitDescription, UrdfError> {
        let lower = self.number(node, element, "lower", false)?.unwrap_or(0.0);
        let upper = self.number(node, element, "upper", false)?.unwrap_or(0.0);
        let effort = self.required_number(node, element, "effort", false)?;
        let velocity = match self.number(node, element, "velocity", false)? {
            Some(v) => v,
            None if needs_velocity => return Err(self.missing(element, "velocity")),
            None => f64::INFINITY,
        };
        Ok(LimitDescription {
            lower,
            upper,
            effort,
            velocity,
        })
    }
}

fn children<'a, 'i>(
    node: roxmltree::Node<'a, 'i>,
    tag: &'static str,
) -> impl Iterator<Item = roxmltree::Node<'a, 'i>> {
    node.children()
        .filter(move |c| c.is_element() && c.tag_name().name() == tag)
}

fn first_child<'a, 'i>(
    node: roxmltree::Node<'a, 'i>,
    tag: &'static str,
) -> Option<roxmltree::Node<'a, 'i>> {
    children(node, tag).next()
}
