//! Forward kinematics and end-link Jacobians against the `k` crate (0.32), an independent
//! implementation: it parses the URDF with its own urdf-rs (0.9), keeps every URDF joint
//! (fixed ones included) as a node with a quaternion rotation, and composes `Isometry3`s of
//! nalgebra 0.30, while we merge fixed joints into bodies and use rotation matrices of
//! nalgebra 0.35. Agreement to 1e-9 therefore checks the URDF origin/axis conventions, the
//! fixed-joint merge and the coordinate order (joints are matched by name).
//!
//! Differences in semantics, handled here:
//! - k ties a mimic joint to its leader (setting the follower through `set_joint_position`
//!   is ignored); we keep an independent coordinate (as Pinocchio). The tests give the
//!   follower q = multiplier · q_leader + offset in both (panda's second finger).
//! - k's checked setter rejects positions outside the joint limits; the random q in
//!   [-1.5, 1.5] often are, so positions are set with `set_joint_position_unchecked`.
//! - k's root node is a synthetic joint carrying the URDF root link at the identity, as our
//!   fixed base.

use crate::support::{proptest_config, urdf_path};
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;
use proptest::test_runner::{TestCaseError, TestRunner};
use sea_dynamics::*;

/// Every conversion between k's nalgebra 0.30 types and ours (nalgebra 0.35).
mod k_convert {
    use k::nalgebra as na30;
    use nalgebra::{DMatrix, Matrix3, Vector3};
    use sea_dynamics::Placement;

    /// A k world transform as our placement (rotation matrix from the unit quaternion).
    pub fn placement(iso: &na30::Isometry3<f64>) -> Placement {
        let r = iso.rotation.to_rotation_matrix();
        let r = r.matrix();
        let t = &iso.translation.vector;
        Placement::new(
            Matrix3::from_fn(|i, j| r[(i, j)]),
            Vector3::new(t[0], t[1], t[2]),
        )
    }

    /// A k dynamic matrix as ours.
    pub fn matrix(m: &na30::DMatrix<f64>) -> DMatrix<f64> {
        DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
    }
}

struct Pair {
    model: Model,
    chain: k::Chain<f64>,
}

fn load(robot: &str) -> Pair {
    // Allegro's fingertips break the triangle inequality (a warning); the rest is strict.
    let options = LoadOptions::strict().with_strict(robot != "allegro");
    let model = Model::from_urdf_file_with(urdf_path(robot), options).unwrap();
    let chain = k::Chain::<f64>::from_urdf_file(urdf_path(robot)).unwrap();
    Pair { model, chain }
}

impl Pair {
    /// Applies the mimic relations to `q` (see the module doc), then sets k's joints by name.
    fn set(&self, q: &mut DVector<f64>) -> Result<(), TestCaseError> {
        for (i, joint) in self.model.joints().iter().enumerate() {
            if let Some(m) = &joint.mimic {
                let leader = self.model.joint_index(&m.joint).unwrap();
                q[i] = m.multiplier * q[leader] + m.offset;
            }
        }
        let mut set = 0;
        for node in self.chain.iter() {
            let joint = node.joint();
            if !joint.is_movable() {
                continue;
            }
            let name = joint.name.clone();
            drop(joint);
            let i = self
                .model
                .joint_index(&name)
                .ok_or_else(|| TestCaseError::fail(format!("k joint {name} is not ours")))?;
            node.set_joint_position_unchecked(q[i]);
            set += 1;
        }
        prop_assert_eq!(set, self.model.nv(), "number of movable joints");
        self.chain.update_transforms();
        Ok(())
    }
}

fn within(what: &str, error: f64, tolerance: f64) -> Result<(), TestCaseError> {
    if error <= tolerance {
        Ok(())
    } else {
        Err(TestCaseError::fail(format!(
            "{what}: error {error:.3e} > tolerance {tolerance:.3e}"
        )))
    }
}

fn placement_error(a: &Placement, b: &Placement) -> f64 {
    (a.rotation - b.rotation)
        .amax()
        .max((a.translation - b.translation).amax())
}

fn run(
    robot: &str,
    property: impl Fn(&Pair, &mut Workspace, DVector<f64>) -> Result<(), TestCaseError>,
) {
    let pair = load(robot);
    let n = pair.model.nv();
    let ws = std::cell::RefCell::new(Workspace::new(&pair.model));
    let mut runner = TestRunner::new(proptest_config());
    let result = runner.run(&prop::collection::vec(-1.5f64..1.5, n), |q| {
        property(&pair, &mut ws.borrow_mut(), DVector::from_vec(q))
    });
    if let Err(e) = result {
        panic!("{robot}: {e}");
    }
}

/// The world placement of every URDF link and every URDF joint frame (k's node world
/// transform, which is the joint's child-link frame) equals our frame placement of the same
/// name, to 1e-9, on all six published robots (trees included: k's `Chain` is a tree).
#[test]
fn link_and_joint_placements_match_k() {
    for robot in ["xarm7", "panda", "ur5", "solo12", "allegro", "kinova"] {
        run(robot, |pair, ws, mut q| {
            pair.set(&mut q)?;
            frame_placements(&pair.model, ws, &q).unwrap();
            let mut compared = 0;
            for node in pair.chain.iter() {
                let world = k_convert::placement(&node.world_transform().unwrap());
                let joint_name = node.joint().name.clone();
                if joint_name != k::urdf::ROOT_JOINT_NAME {
                    let f = pair
                        .model
                        .frames()
                        .iter()
                        .position(|f| f.name == joint_name && f.kind != FrameKind::Link)
                        .ok_or_else(|| TestCaseError::fail(format!("no frame {joint_name}")))?;
                    within(
                        &format!("joint frame {joint_name}"),
                        placement_error(&world, ws.frame_placement(f)),
                        1e-9,
                    )?;
                    compared += 1;
                }
                if let Some(link) = node.link().as_ref() {
                    let f = pair.model.frame_index(&link.name).unwrap();
                    prop_assert_eq!(pair.model.frames()[f].kind, FrameKind::Link);
                    within(
                        &format!("link {}", link.name),
                        placement_error(&world, ws.frame_placement(f)),
                        1e-9,
                    )?;
                    compared += 1;
                }
            }
            // Every one of our frames (links + joints) was compared.
            prop_assert_eq!(compared, pair.model.frames().len());
            Ok(())
        });
    }
}

/// The Jacobian of the end of a serial chain, `k::jacobian`, against our LocalWorldAligned
/// frame Jacobian of the same link. k's rows are (a_i × (p_end − p_i); a_i) for a revolute
/// joint and (a_i; 0) for a prismatic one, all in world axes: the velocity of the end-link
/// origin, then the angular velocity — our LocalWorldAligned convention (asserted here from
/// the first three rows against central differences of k's own end position, so the row
/// convention is not taken on trust). k's columns are the chain's movable joints root to
/// end, mapped to ours by name; our columns of joints off the chain (panda's fingers) must
/// be zero. End links: xarm7 link_eef, ur5 tool0, panda panda_link8 and panda_hand (through
/// fixed joints), kinova j2s6s200_end_effector.
#[test]
fn end_link_jacobians_match_k() {
    let cases = [
        ("xarm7", "link_eef"),
        ("ur5", "tool0"),
        ("panda", "panda_link8"),
        ("panda", "panda_hand"),
        ("kinova", "j2s6s200_end_effector"),
    ];
    for (robot, end) in cases {
        run(robot, |pair, ws, mut q| {
            pair.set(&mut q)?;
            let n = pair.model.nv();
            let end_node = pair.chain.find_link(end).unwrap();
            let serial = k::SerialChain::from_end(end_node);
            let columns: Vec<usize> = serial
                .iter_joints()
                .map(|j| pair.model.joint_index(&j.name).unwrap())
                .collect();
            let jk = k_convert::matrix(&k::jacobian(&serial));
            prop_assert_eq!(jk.shape(), (6, columns.len()));

            // k's linear rows are d(end position)/dq, by k's own forward kinematics.
            let h = 1e-6;
            let end_position = |q: &DVector<f64>| -> Result<_, TestCaseError> {
                let mut q = q.clone();
                pair.set(&mut q)?;
                Ok(k_convert::placement(&serial.end_transform()).translation)
            };
            for (c, &i) in columns.iter().enumerate() {
                let mut dq = DVector::zeros(n);
                dq[i] = h;
                let fd = (end_position(&(&q + &dq))? - end_position(&(&q - &dq))?) / (2.0 * h);
                within(
                    "k's linear rows vs FD of k's end position",
                    (jk.fixed_view::<3, 1>(0, c) - fd).amax(),
                    1e-7,
                )?;
            }
            pair.set(&mut q)?;

            let f = pair.model.frame_index(end).unwrap();
            let ours =
                frame_jacobian(&pair.model, ws, &q, f, JacobianFrame::LocalWorldAligned).unwrap();
            let mut expected = DMatrix::<f64>::zeros(6, n);
            for (c, &i) in columns.iter().enumerate() {
                expected.set_column(i, &jk.column(c));
            }
            within(
                &format!("Jacobian of {end}"),
                (ours - &expected).amax(),
                1e-9,
            )?;
            // And the end placement itself.
            within(
                &format!("placement of {end}"),
                placement_error(
                    &k_convert::placement(&serial.end_transform()),
                    ws.frame_placement(f),
                ),
                1e-9,
            )
        });
    }
}
