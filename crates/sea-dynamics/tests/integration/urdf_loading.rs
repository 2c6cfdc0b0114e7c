//! What a loaded URDF becomes, on hand-written robots whose answer is computed by hand in
//! each test: the merge of fixed joints (lumped inertia, frames, collision placements),
//! joint kinds and metadata, coordinate order of a branching tree, and the dynamics of a
//! pendulum against its closed form.

use nalgebra::{DVector, Matrix3, Rotation3, Vector3};
use sea_dynamics::{
    frame_placements, gravity, mass_matrix, FrameKind, Geometry, JointKind, Mimic, Model,
    Placement, Workspace,
};
use std::f64::consts::{FRAC_1_SQRT_2, FRAC_PI_2, FRAC_PI_6};

const TOL: f64 = 1e-12;

fn assert_vec(got: &Vector3<f64>, expected: &Vector3<f64>, what: &str) {
    assert!(
        (got - expected).norm() < TOL,
        "{what}: got {got:?}, expected {expected:?}"
    );
}

fn assert_mat(got: &Matrix3<f64>, expected: &Matrix3<f64>, what: &str) {
    assert!(
        (got - expected).norm() < TOL,
        "{what}: got {got}, expected {expected}"
    );
}

fn assert_placement(got: &Placement, expected: &Placement, what: &str) {
    assert_mat(&got.rotation, &expected.rotation, what);
    assert_vec(&got.translation, &expected.translation, what);
}

fn rot_z(angle: f64) -> Matrix3<f64> {
    Rotation3::from_axis_angle(&Vector3::z_axis(), angle).into_inner()
}

/// A link with mass `m`, centre of mass `com` (the inertial origin, no rotation) and a
/// diagonal inertia about it.
fn link(name: &str, m: f64, com: [f64; 3], diag: [f64; 3]) -> String {
    format!(
        r#"<link name="{name}"><inertial><origin xyz="{} {} {}" rpy="0 0 0"/><mass value="{m}"/><inertia ixx="{}" ixy="0" ixz="0" iyy="{}" iyz="0" izz="{}"/></inertial></link>"#,
        com[0], com[1], com[2], diag[0], diag[1], diag[2]
    )
}

/// A unit-mass link with a valid inertia.
fn unit_link(name: &str) -> String {
    link(name, 1.0, [0.0; 3], [0.1, 0.1, 0.1])
}

fn revolute(name: &str, parent: &str, child: &str) -> String {
    format!(
        r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#
    )
}

fn fixed(name: &str, parent: &str, child: &str, origin: &str) -> String {
    format!(
        r#"<joint name="{name}" type="fixed"><parent link="{parent}"/><child link="{child}"/><origin {origin}/></joint>"#
    )
}

fn robot(parts: &[String]) -> String {
    format!("<robot name=\"r\">\n{}\n</robot>\n", parts.join("\n"))
}

fn frame<'m>(model: &'m Model, name: &str) -> &'m sea_dynamics::Frame {
    let f = model
        .frame_index(name)
        .unwrap_or_else(|| panic!("no frame '{name}'"));
    &model.frames()[f]
}

// ---------------------------------------------------------------------------------------
// Fixed joints are merged
// ---------------------------------------------------------------------------------------

/// base —(revolute `j`, origin (0, 0, 1))→ A —(fixed `fix_ab`, xyz (0.2, 0, 0), yaw 90°)→ B.
///
/// A: m = 2, com (0, 0, 0.1), I_com = diag(0.01, 0.02, 0.03) in A's axes.
/// B: m = 1, com (0.1, 0, 0) in B's frame, I_com = diag(0.004, 0.005, 0.006) in B's axes.
fn two_link_chain() -> String {
    robot(&[
        unit_link("base"),
        link("A", 2.0, [0.0, 0.0, 0.1], [0.01, 0.02, 0.03]),
        link("B", 1.0, [0.1, 0.0, 0.0], [0.004, 0.005, 0.006]),
        r#"<joint name="j" type="revolute"><origin xyz="0 0 1"/><parent link="base"/><child link="A"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#.into(),
        fixed("fix_ab", "A", "B", r#"xyz="0.2 0 0" rpy="0 0 1.5707963267948966""#),
    ])
}

#[test]
fn fixed_joint_is_merged_into_the_parent_body() {
    let model = Model::from_urdf_str(&two_link_chain()).unwrap();
    // One movable joint → one coordinate and one body (A with B lumped in).
    assert_eq!(model.nv(), 1);
    assert_eq!(model.joint_names().collect::<Vec<_>>(), ["j"]);
    assert_eq!(model.parent(0), None);
    assert_placement(
        model.joint_placement(0),
        &Placement::new(Matrix3::identity(), Vector3::new(0.0, 0.0, 1.0)),
        "joint placement",
    );

    // By hand, in A's frame (= body 0's frame). B's frame in A: p = (0.2, 0, 0), R = Rz(90°)
    // (x_B = y_A, y_B = −x_A), so B's com is p + R (0.1, 0, 0) = (0.2, 0.1, 0), and its
    // inertia in A's axes is R diag(0.004, 0.005, 0.006) Rᵀ = diag(0.005, 0.004, 0.006).
    // Total mass 3; com c = (2 (0, 0, 0.1) + 1 (0.2, 0.1, 0)) / 3 = (0.2, 0.1, 0.2) / 3.
    let inertia = model.body_inertia(0);
    assert!((inertia.mass - 3.0).abs() < TOL);
    let c = Vector3::new(0.2, 0.1, 0.2) / 3.0;
    assert_vec(&inertia.com(), &c, "com");
    // About c, each part adds m ((d·d) 1 − d dᵀ) with d its com minus c:
    //   A: d = (−2, −1, 1)/30, m = 2: (2/900) (6·1 − [[4, 2, −2], [2, 1, −1], [−2, −1, 1]])
    //        = (1/900) [[4, −4, 4], [−4, 10, 2], [4, 2, 10]]
    //   B: d = (4, 2, −2)/30, m = 1: (1/900) (24·1 − [[16, 8, −8], [8, 4, −4], [−8, −4, 4]])
    //        = (1/900) [[8, −8, 8], [−8, 20, 4], [8, 4, 20]]
    // (m_A d_A + m_B d_B = 0, as it must about the com.)
    let shift = Matrix3::new(12.0, -12.0, 12.0, -12.0, 30.0, 6.0, 12.0, 6.0, 30.0) / 900.0;
    let own = Matrix3::from_diagonal(&Vector3::new(0.01 + 0.005, 0.02 + 0.004, 0.03 + 0.006));
    assert_mat(
        &inertia.inertia_at_com(),
        &(own + shift),
        "inertia about the com",
    );
    assert!((model.total_mass() - 3.0).abs() < TOL);

    // Frames: the root link on the base; the joint and A at body 0's origin; the fixed joint
    // and B at B's placement in A.
    let b_in_a = Placement::new(rot_z(FRAC_PI_2), Vector3::new(0.2, 0.0, 0.0));
    let expect = [
        ("base", FrameKind::Link, None, Placement::identity()),
        ("j", FrameKind::Joint, Some(0), Placement::identity()),
        ("A", FrameKind::Link, Some(0), Placement::identity()),
        ("fix_ab", FrameKind::FixedJoint, Some(0), b_in_a),
        ("B", FrameKind::Link, Some(0), b_in_a),
    ];
    assert_eq!(model.frames().len(), expect.len());
    for (name, kind, body, placement) in expect {
        let f = frame(&model, name);
        assert_eq!(f.kind, kind, "{name}");
        assert_eq!(f.body, body, "{name}");
        assert_placement(&f.placement, &placement, name);
    }

    // And at q = 0.5 the world placement of B is (0, 0, 1) ∘ Rz(0.5) ∘ b_in_a.
    let mut ws = Workspace::new(&model);
    frame_placements(&model, &mut ws, &DVector::from_element(1, 0.5)).unwrap();
    let world_b = ws.frame_placement(model.frame_index("B").unwrap());
    let expected = Placement::new(rot_z(0.5), Vector3::new(0.0, 0.0, 1.0)).compose(&b_in_a);
    assert_placement(world_b, &expected, "world placement of B");
    assert_vec(
        &world_b.translation,
        &Vector3::new(0.2 * 0.5f64.cos(), 0.2 * 0.5f64.sin(), 1.0),
        "world position of B",
    );
}

/// A chain of two fixed joints composes their origins: base → j → A ⇒(0.2, 0, 0, yaw 90°)⇒
/// B ⇒(0, 0.3, 0)⇒ C, so C sits at (0.2, 0, 0) + Rz(90°) (0, 0.3, 0) = (−0.1, 0, 0) in A,
/// with its 1 kg point-like mass there.
#[test]
fn chained_fixed_joints_compose() {
    let xml = robot(&[
        unit_link("base"),
        link("A", 1.0, [0.0; 3], [0.1, 0.1, 0.1]),
        link("B", 0.0, [0.0; 3], [0.0; 3]),
        link("C", 1.0, [0.0; 3], [0.1, 0.1, 0.1]),
        revolute("j", "base", "A"),
        fixed(
            "f1",
            "A",
            "B",
            r#"xyz="0.2 0 0" rpy="0 0 1.5707963267948966""#,
        ),
        fixed("f2", "B", "C", r#"xyz="0 0.3 0""#),
    ]);
    let model = Model::from_urdf_str(&xml).unwrap();
    assert_eq!(model.nv(), 1);
    let c = frame(&model, "C");
    assert_eq!(c.body, Some(0));
    assert_vec(&c.placement.translation, &Vector3::new(-0.1, 0.0, 0.0), "C");
    assert_mat(&c.placement.rotation, &rot_z(FRAC_PI_2), "C rotation");
    // Masses 1 at 0 and 1 at (−0.1, 0, 0): com (−0.05, 0, 0).
    assert_vec(
        &model.body_inertia(0).com(),
        &Vector3::new(-0.05, 0.0, 0.0),
        "com",
    );
}

/// Links fixed to the root link are part of the fixed base: no coordinate, no mass.
#[test]
fn links_fixed_to_the_root_are_the_base() {
    let xml = robot(&[
        r#"<link name="world"/>"#.into(),
        unit_link("pedestal"),
        unit_link("a"),
        fixed("to_world", "world", "pedestal", r#"xyz="0 0 0.5""#),
        r#"<joint name="j" type="revolute"><origin xyz="0 0 0.25"/><parent link="pedestal"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#.into(),
    ]);
    let model = Model::from_urdf_str(&xml).unwrap();
    assert_eq!(model.nv(), 1);
    assert_eq!(model.root_link(), "world");
    assert!((model.total_mass() - 1.0).abs() < TOL);
    assert_eq!(frame(&model, "pedestal").body, None);
    // The joint placement is in the base frame (the root link): (0, 0, 0.5 + 0.25).
    assert_vec(
        &model.joint_placement(0).translation,
        &Vector3::new(0.0, 0.0, 0.75),
        "joint placement",
    );
}

/// An `<inertial><origin rpy>` rotates the principal axes. Roll θ = 30° about x turns
/// diag(a, b, c) into R diag(a, b, c) Rᵀ with R = Rx(θ), cos θ = √3/2, sin θ = 1/2:
///   ixx = a,  iyy = b cos²θ + c sin²θ,  izz = b sin²θ + c cos²θ,  iyz = (b − c) sin θ cos θ.
/// For (a, b, c) = (0.03, 0.02, 0.04): iyy = 0.015 + 0.01 = 0.025, izz = 0.005 + 0.03 =
/// 0.035, iyz = −0.02 · √3/4 = −0.005 √3. Link `rotated` says it with rpy, link `by_hand`
/// with the rotated tensor written out; both have com (0.1, −0.2, 0.3).
#[test]
fn inertial_origin_rpy_is_honoured() {
    let rotated = format!(
        r#"<link name="rotated"><inertial><origin xyz="0.1 -0.2 0.3" rpy="{FRAC_PI_6} 0 0"/><mass value="1.5"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.04"/></inertial></link>"#
    );
    let iyz = -0.005 * 3f64.sqrt();
    let by_hand = format!(
        r#"<link name="by_hand"><inertial><origin xyz="0.1 -0.2 0.3"/><mass value="1.5"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.025" iyz="{iyz}" izz="0.035"/></inertial></link>"#
    );
    let xml = robot(&[
        unit_link("base"),
        rotated,
        by_hand,
        revolute("j_rotated", "base", "rotated"),
        revolute("j_by_hand", "base", "by_hand"),
    ]);
    let model = Model::from_urdf_str(&xml).unwrap();
    let (a, b) = (model.body_inertia(0), model.body_inertia(1));
    assert!((a.mass - b.mass).abs() < TOL);
    assert_vec(&a.first_moment, &b.first_moment, "first moment");
    assert_mat(&a.rotational, &b.rotational, "rotational inertia");
    let expected = Matrix3::new(0.03, 0.0, 0.0, 0.0, 0.025, iyz, 0.0, iyz, 0.035);
    assert_mat(&a.inertia_at_com(), &expected, "inertia about the com");
    assert_vec(&a.com(), &Vector3::new(0.1, -0.2, 0.3), "com");
}

// ---------------------------------------------------------------------------------------
// Joint kinds
// ---------------------------------------------------------------------------------------

/// A continuous joint is one angle (not cos/sin), without position limits even when its
/// `<limit>` gives some (URDF says they are ignored).
#[test]
fn continuous_joint_is_one_unbounded_coordinate() {
    let xml = robot(&[
        unit_link("base"),
        unit_link("wheel"),
        r#"<joint name="spin" type="continuous"><parent link="base"/><child link="wheel"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="5" velocity="20"/></joint>"#.into(),
    ]);
    let model = Model::from_urdf_str(&xml).unwrap();
    assert_eq!(model.nv(), 1);
    let info = &model.joints()[0];
    assert_eq!(info.kind, JointKind::Continuous);
    assert!(info.kind.is_rotational());
    assert_eq!(info.limits.lower, f64::NEG_INFINITY);
    assert_eq!(info.limits.upper, f64::INFINITY);
    assert_eq!(model.lower_limits()[0], f64::NEG_INFINITY);
    assert_eq!(model.upper_limits()[0], f64::INFINITY);
    // effort and velocity limits are kept.
    assert_eq!((info.limits.effort, info.limits.velocity), (5.0, 20.0));
    // One full turn brings the wheel back.
    let mut ws = Workspace::new(&model);
    let f = model.frame_index("wheel").unwrap();
    frame_placements(&model, &mut ws, &DVector::from_element(1, 0.4)).unwrap();
    let once = *ws.frame_placement(f);
    frame_placements(
        &model,
        &mut ws,
        &DVector::from_element(1, 0.4 + 2.0 * std::f64::consts::PI),
    )
    .unwrap();
    assert_placement(ws.frame_placement(f), &once, "after a full turn");
}

/// A prismatic joint translates its body along its (normalised) axis, expressed in the
/// joint frame. Joint origin: xyz (0, 0, 0.5), yaw 90°; axis "1 1 0" → (1, 1, 0)/√2 in the
/// joint frame = Rz(90°)(1, 1, 0)/√2 = (−1, 1, 0)/√2 in the world. At q = 0.3 the body is at
/// (0, 0, 0.5) + 0.3 (−1, 1, 0)/√2, with the orientation of the joint frame, Rz(90°).
#[test]
fn prismatic_joint_moves_the_body_along_its_axis() {
    let xml = robot(&[
        unit_link("base"),
        unit_link("slider"),
        r#"<joint name="slide" type="prismatic"><origin xyz="0 0 0.5" rpy="0 0 1.5707963267948966"/><parent link="base"/><child link="slider"/><axis xyz="1 1 0"/><limit lower="-0.1" upper="0.4" effort="100" velocity="0.5"/></joint>"#.into(),
    ]);
    let model = Model::from_urdf_str(&xml).unwrap();
    assert_eq!(model.nv(), 1);
    let info = &model.joints()[0];
    assert_eq!(info.kind, JointKind::Prismatic);
    assert!(!info.kind.is_rotational());
    assert_vec(
        &info.axis,
        &Vector3::new(FRAC_1_SQRT_2, FRAC_1_SQRT_2, 0.0),
        "unit axis",
    );
    assert_eq!((info.limits.lower, info.limits.upper), (-0.1, 0.4));
    let mut ws = Workspace::new(&model);
    frame_placements(&model, &mut ws, &DVector::from_element(1, 0.3)).unwrap();
    let expected = Placement::new(
        rot_z(FRAC_PI_2),
        Vector3::new(0.0, 0.0, 0.5) + Vector3::new(-1.0, 1.0, 0.0) * (0.3 * FRAC_1_SQRT_2),
    );
    assert_placement(ws.body_placement(0), &expected, "body");
    let f = model.frame_index("slider").unwrap();
    assert_placement(ws.frame_placement(f), &expected, "slider frame");
}

// ---------------------------------------------------------------------------------------
// Coordinate order
// ---------------------------------------------------------------------------------------

/// ```text
///           base
///          /    \
///       j_b      j_a
///        b        a ── f_a (fixed) ── a_tool
///        |       / \                    |
///      j_b1  j_a1   j_a2               j_t
///       b1    a1     a2                 t
/// ```
/// Joints in the file: j_a1, j_b, j_a, f_a, j_b1, j_a2, j_t (and the root link is declared
/// last). Depth first with children in file order: base's children are j_b (2nd in the
/// file) then j_a (3rd); a's are j_a1, f_a, j_a2, and f_a leads on to j_t. So the coordinates
/// are j_b, j_b1, j_a, j_a1, j_t, j_a2 with parents −, 0, −, 2, 2, 2 (t's parent body is a's,
/// the fixed joint being merged).
#[test]
fn branching_tree_is_depth_first_in_file_order() {
    let xml = robot(&[
        unit_link("a"),
        unit_link("b"),
        unit_link("a1"),
        unit_link("a2"),
        unit_link("b1"),
        unit_link("a_tool"),
        unit_link("t"),
        unit_link("base"),
        revolute("j_a1", "a", "a1"),
        revolute("j_b", "base", "b"),
        revolute("j_a", "base", "a"),
        fixed("f_a", "a", "a_tool", r#"xyz="0 0 0.1""#),
        revolute("j_b1", "b", "b1"),
        revolute("j_a2", "a", "a2"),
        revolute("j_t", "a_tool", "t"),
    ]);
    let model = Model::from_urdf_str(&xml).unwrap();
    assert_eq!(model.root_link(), "base");
    let names: Vec<&str> = model.joint_names().collect();
    assert_eq!(names, ["j_b", "j_b1", "j_a", "j_a1", "j_t", "j_a2"]);
    let parents: Vec<Option<usize>> = (0..model.nv()).map(|i| model.parent(i)).collect();
    assert_eq!(parents, [None, Some(0), None, Some(2), Some(2), Some(2)]);
    for (i, name) in names.iter().enumerate() {
        assert_eq!(model.joint_index(name), Some(i));
        assert_eq!(model.joints()[i].name, *name);
    }
    assert_eq!(model.joints()[4].parent_link, "a_tool");
    assert_eq!(model.joints()[4].child_link, "t");
    // is_ancestor(i, k): i is k or on k's path to the base.
    let ancestors_of: [&[usize]; 6] = [&[0], &[0, 1], &[2], &[2, 3], &[2, 4], &[2, 5]];
    for (k, ancestors) in ancestors_of.iter().enumerate() {
        for i in 0..model.nv() {
            assert_eq!(
                model.is_ancestor(i, k),
                ancestors.contains(&i),
                "is_ancestor({i}, {k})"
            );
        }
    }
    // j_t's placement in a's body frame is f_a's origin (the joint's own origin is zero).
    assert_vec(
        &model.joint_placement(4).translation,
        &Vector3::new(0.0, 0.0, 0.1),
        "j_t placement",
    );
}

// ---------------------------------------------------------------------------------------
// Joint metadata
// ---------------------------------------------------------------------------------------

/// Mimic joints keep their own coordinate (as Pinocchio's default) and report the relation.
#[test]
fn mimic_joints_are_independent_and_reported() {
    let xml = robot(&[
        unit_link("base"),
        unit_link("left"),
        unit_link("right"),
        unit_link("third"),
        revolute("finger", "base", "left"),
        r#"<joint name="finger_mirror" type="revolute"><parent link="base"/><child link="right"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="finger" multiplier="-2" offset="0.1"/></joint>"#.into(),
        r#"<joint name="finger_copy" type="revolute"><parent link="base"/><child link="third"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="finger"/></joint>"#.into(),
    ]);
    let model = Model::from_urdf_str(&xml).unwrap();
    assert_eq!(model.nv(), 3);
    assert_eq!(model.joints()[0].mimic, None);
    assert_eq!(
        model.joints()[1].mimic,
        Some(Mimic {
            joint: "finger".into(),
            multiplier: -2.0,
            offset: 0.1,
        })
    );
    // Without multiplier and offset: 1 and 0.
    assert_eq!(
        model.joints()[2].mimic,
        Some(Mimic {
            joint: "finger".into(),
            multiplier: 1.0,
            offset: 0.0,
        })
    );
    // Independent: moving the mimicked joint does not move the mimic's body.
    let mut ws = Workspace::new(&model);
    let right = model.frame_index("right").unwrap();
    frame_placements(&model, &mut ws, &DVector::from_vec(vec![0.7, 0.0, 0.0])).unwrap();
    assert_placement(
        ws.frame_placement(right),
        &Placement::identity(),
        "mimic body",
    );
    frame_placements(&model, &mut ws, &DVector::from_vec(vec![0.0, 0.3, 0.0])).unwrap();
    assert_mat(
        &ws.frame_placement(right).rotation,
        &rot_z(0.3),
        "mimic body",
    );
}

/// `<dynamics>` and `<limit>` are kept as written; a joint without `<dynamics>` has 0, 0.
#[test]
fn dynamics_and_limits_are_kept() {
    let xml = robot(&[
        unit_link("base"),
        unit_link("a"),
        unit_link("b"),
        r#"<joint name="damped" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 -1"/><limit lower="-1.5" upper="2" effort="30" velocity="4"/><dynamics damping="0.7" friction="0.2"/></joint>"#.into(),
        r#"<joint name="plain" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 2 0"/><limit lower="-0.5" upper="0.25" effort="12" velocity="3"/></joint>"#.into(),
    ]);
    let model = Model::from_urdf_str(&xml).unwrap();
    let d = &model.joints()[0];
    assert_eq!(d.kind, JointKind::Revolute);
    assert_eq!((d.damping, d.friction), (0.7, 0.2));
    assert_eq!(
        (
            d.limits.lower,
            d.limits.upper,
            d.limits.effort,
            d.limits.velocity
        ),
        (-1.5, 2.0, 30.0, 4.0)
    );
    assert_vec(&d.axis, &Vector3::new(0.0, 0.0, -1.0), "axis");
    assert_eq!(
        (d.parent_link.as_str(), d.child_link.as_str()),
        ("base", "a")
    );
    let p = &model.joints()[1];
    assert_eq!((p.damping, p.friction), (0.0, 0.0));
    assert_eq!(
        (
            p.limits.lower,
            p.limits.upper,
            p.limits.effort,
            p.limits.velocity
        ),
        (-0.5, 0.25, 12.0, 3.0)
    );
    // The axis is normalised.
    assert_vec(&p.axis, &Vector3::new(0.0, 1.0, 0.0), "axis");
    assert_eq!(model.lower_limits().as_slice(), [-1.5, -0.5]);
    assert_eq!(model.upper_limits().as_slice(), [2.0, 0.25]);
}

/// Collision geometry is kept, placed in the frame of the body it moves with.
///
/// - `arm` (body 0): a box at xyz (0, 0, 0.1), and a cylinder at rpy (90°, 0, 0).
/// - `tool`, fixed to `arm` at xyz (0.2, 0, 0), yaw 90°: a sphere at xyz (0.1, 0, 0) in the
///   tool frame, i.e. at (0.2, 0, 0) + Rz(90°)(0.1, 0, 0) = (0.2, 0.1, 0) in arm's frame,
///   rotated by Rz(90°); and a mesh with a scale at the tool origin, i.e. at (0.2, 0, 0).
/// - `base` (the fixed base): a mesh without scale (scale 1), on no body.
#[test]
fn collision_geometry_is_kept_in_the_body_frame() {
    let xml = robot(&[
        r#"<link name="base"><collision><origin xyz="0 0 -0.05"/><geometry><mesh filename="package://my_robot/meshes/base.stl"/></geometry></collision></link>"#.into(),
        r#"<link name="arm"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
             <visual><geometry><box size="9 9 9"/></geometry></visual>
             <collision><origin xyz="0 0 0.1"/><geometry><box size="0.1 0.2 0.3"/></geometry></collision>
             <collision><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.05" length="0.4"/></geometry></collision></link>"#.into(),
        r#"<link name="tool"><inertial><mass value="0.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
             <collision><origin xyz="0.1 0 0"/><geometry><sphere radius="0.03"/></geometry></collision>
             <collision><geometry><mesh filename="package://my_robot/meshes/tool.stl" scale="0.001 0.002 0.003"/></geometry></collision></link>"#.into(),
        revolute("j", "base", "arm"),
        fixed("tool_mount", "arm", "tool", r#"xyz="0.2 0 0" rpy="0 0 1.5707963267948966""#),
    ]);
    let model = Model::from_urdf_str(&xml).unwrap();
    let c = model.collisions();
    // Visual geometry is not collision geometry.
    assert_eq!(c.len(), 5);

    assert_eq!((c[0].link.as_str(), c[0].body), ("base", None));
    assert_eq!(
        c[0].geometry,
        Geometry::Mesh {
            filename: "package://my_robot/meshes/base.stl".into(),
            scale: Vector3::repeat(1.0),
        }
    );
    assert_vec(
        &c[0].placement.translation,
        &Vector3::new(0.0, 0.0, -0.05),
        "base mesh",
    );

    assert_eq!((c[1].link.as_str(), c[1].body), ("arm", Some(0)));
    assert_eq!(
        c[1].geometry,
        Geometry::Box {
            size: Vector3::new(0.1, 0.2, 0.3)
        }
    );
    assert_placement(
        &c[1].placement,
        &Placement::new(Matrix3::identity(), Vector3::new(0.0, 0.0, 0.1)),
        "box",
    );

    assert_eq!(
        c[2].geometry,
        Geometry::Cylinder {
            radius: 0.05,
            length: 0.4
        }
    );
    let rx = Rotation3::from_axis_angle(&Vector3::x_axis(), FRAC_PI_2).into_inner();
    assert_placement(
        &c[2].placement,
        &Placement::new(rx, Vector3::zeros()),
        "cylinder",
    );

    assert_eq!((c[3].link.as_str(), c[3].body), ("tool", Some(0)));
    assert_eq!(c[3].geometry, Geometry::Sphere { radius: 0.03 });
    assert_placement(
        &c[3].placement,
        &Placement::new(rot_z(FRAC_PI_2), Vector3::new(0.2, 0.1, 0.0)),
        "sphere on the merged link",
    );

    assert_eq!((c[4].link.as_str(), c[4].body), ("tool", Some(0)));
    match &c[4].geometry {
        Geometry::Mesh { filename, scale } => {
            assert_eq!(filename, "package://my_robot/meshes/tool.stl");
            assert_vec(scale, &Vector3::new(0.001, 0.002, 0.003), "mesh scale");
        }
        other => panic!("expected a mesh, got {other:?}"),
    }
    assert_placement(
        &c[4].placement,
        &Placement::new(rot_z(FRAC_PI_2), Vector3::new(0.2, 0.0, 0.0)),
        "mesh on the merged link",
    );
}

// ---------------------------------------------------------------------------------------
// Dynamics of a pendulum
// ---------------------------------------------------------------------------------------

/// A pendulum of mass m = 1.5 whose centre of mass hangs l = 0.4 below the pivot at q = 0,
/// with moment of inertia I about the com about the joint axis.
///
/// Axis y, gravity (0, 0, −g): the com is at R_y(q)(0, 0, −l) = (−l sin q, 0, −l cos q), so
/// the potential is V = −m g l cos q and the gravity torque g(q) = ∂V/∂q = m g l sin q;
/// the kinetic energy ½ (I_yy + m l²) q̇² gives M = I_yy + m l².
///
/// Axis z with gravity (0, −g, 0) is the same pendulum in the x–y plane, with the com at
/// R_z(q)(0, −l, 0) = (l sin q, −l cos q, 0): V = −m g l cos q again, M = I_zz + m l².
#[test]
fn pendulum_matches_the_closed_form() {
    let (m, l, g0) = (1.5, 0.4, 9.81);
    let (ixx, iyy, izz) = (0.011, 0.02, 0.013);
    let cases = [
        ("0 1 0", [0.0, 0.0, -l], Vector3::new(0.0, 0.0, -g0), iyy),
        ("0 0 1", [0.0, -l, 0.0], Vector3::new(0.0, -g0, 0.0), izz),
    ];
    for (axis, com, gravity_vector, i_axis) in cases {
        let xml = robot(&[
            r#"<link name="world"/>"#.into(),
            link("bob", m, com, [ixx, iyy, izz]),
            format!(
                r#"<joint name="pivot" type="continuous"><origin xyz="0.3 -0.2 1.0"/><parent link="world"/><child link="bob"/><axis xyz="{axis}"/></joint>"#
            ),
        ]);
        let model = Model::from_urdf_str(&xml)
            .unwrap()
            .with_gravity(gravity_vector);
        let mut ws = Workspace::new(&model);
        for q in [0.0, 0.3, -1.1, 2.5, std::f64::consts::PI] {
            let q = DVector::from_element(1, q);
            let tau = gravity(&model, &mut ws, &q).unwrap()[0];
            let expected = m * g0 * l * q[0].sin();
            assert!(
                (tau - expected).abs() < 1e-12,
                "axis {axis}, q = {}: g = {tau}, expected {expected}",
                q[0]
            );
            let mm = mass_matrix(&model, &mut ws, &q).unwrap()[(0, 0)];
            let expected = i_axis + m * l * l;
            assert!(
                (mm - expected).abs() < 1e-12,
                "axis {axis}, q = {}: M = {mm}, expected {expected}",
                q[0]
            );
        }
    }
}

// ---------------------------------------------------------------------------------------
// Transmissions
// ---------------------------------------------------------------------------------------

/// `<transmission>` blocks name joints with nested `<joint>` elements; they are not joints.
/// Here one names a real joint and one a joint that does not exist, and a `<gazebo>` block
/// is thrown in. Only the two top-level joints count, as urdf-rs (which drops everything at
/// the top level but links, joints and materials) reads it.
#[test]
fn joints_nested_in_transmissions_are_ignored() {
    let xml = robot(&[
        unit_link("base"),
        unit_link("a"),
        unit_link("b"),
        revolute("j1", "base", "a"),
        r#"<transmission name="t1"><type>transmission_interface/SimpleTransmission</type>
             <joint name="j1"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
             <actuator name="m1"><mechanicalReduction>50</mechanicalReduction></actuator></transmission>"#.into(),
        r#"<transmission name="t_ghost"><type>transmission_interface/SimpleTransmission</type>
             <joint name="ghost_joint"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
             <actuator name="m2"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>"#.into(),
        r#"<gazebo reference="a"><material>Gazebo/Grey</material></gazebo>"#.into(),
        revolute("j2", "a", "b"),
    ]);
    let model = Model::from_urdf_str(&xml).unwrap();
    assert_eq!(model.joint_names().collect::<Vec<_>>(), ["j1", "j2"]);
    assert!(model.frame_index("ghost_joint").is_none());
    // urdf-rs reads the same two joints.
    let parsed = urdf_rs::read_from_string(&xml).unwrap();
    let names: Vec<&str> = parsed.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["j1", "j2"]);
}

/// The same on a published robot: UR5 has six `<transmission>` blocks; its coordinates are
/// exactly urdf-rs's movable top-level joints, and its frames are urdf-rs's links and joints.
#[test]
fn published_ur5_with_transmissions_matches_urdf_rs() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../robots/published/ur5/ur5.urdf");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.matches("<transmission").count() >= 6);
    let model = Model::from_urdf_file(&path).unwrap();
    let parsed = urdf_rs::read_file(&path).unwrap();
    let mut movable: Vec<&str> = parsed
        .joints
        .iter()
        .filter(|j| j.joint_type != urdf_rs::JointType::Fixed)
        .map(|j| j.name.as_str())
        .collect();
    let mut ours: Vec<&str> = model.joint_names().collect();
    movable.sort_unstable();
    ours.sort_unstable();
    assert_eq!(ours, movable);
    assert_eq!(
        model.frames().len(),
        parsed.links.len() + parsed.joints.len()
    );
}
