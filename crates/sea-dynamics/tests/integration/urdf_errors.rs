//! Every way a URDF can be rejected: each test builds a small URDF (as a string, or as a temp
//! file for the file errors), checks the [`UrdfError`] variant and that the message names
//! the culprit — the joint, link or file at fault, and the file path when loaded from a file.

use sea_dynamics::{resolve_package_path, LoadOptions, Model, ModelWarning, UrdfError};
use std::path::{Path, PathBuf};

// ---------------------------------------------------------------------------------------
// URDF builders
// ---------------------------------------------------------------------------------------

/// A link with mass 1 and a valid diagonal inertia.
fn link(name: &str) -> String {
    inertial_link(
        name,
        "1",
        r#"ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1""#,
    )
}

/// A link with the given mass value and `<inertia>` attributes.
fn inertial_link(name: &str, mass: &str, inertia: &str) -> String {
    format!(
        r#"<link name="{name}"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="{mass}"/><inertia {inertia}/></inertial></link>"#
    )
}

/// A joint of the given type about z, with limits.
fn joint(name: &str, joint_type: &str, parent: &str, child: &str) -> String {
    joint_with(name, joint_type, parent, child, r#"<axis xyz="0 0 1"/>"#)
}

/// A joint with extra content (axis, origin, ...).
fn joint_with(name: &str, joint_type: &str, parent: &str, child: &str, extra: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{joint_type}"><parent link="{parent}"/><child link="{child}"/>{extra}<limit lower="-1" upper="1" effort="10" velocity="1"/></joint>"#
    )
}

fn robot(parts: &[String]) -> String {
    format!("<robot name=\"r\">\n{}\n</robot>\n", parts.join("\n"))
}

/// The error of loading `xml` from a string with [`LoadOptions::strict`], which must fail.
fn strict_err(xml: &str) -> UrdfError {
    Model::from_urdf_str_with(xml, LoadOptions::strict()).expect_err("strict loading must fail")
}

/// The warnings of loading `xml` by default, which must succeed; each message must name
/// `culprits`.
fn warnings_naming(xml: &str, culprits: &[&str]) -> Vec<ModelWarning> {
    let model = Model::from_urdf_str(xml).expect("lenient loading must succeed");
    let warnings = model.warnings().to_vec();
    assert!(!warnings.is_empty(), "no warning");
    for w in &warnings {
        let message = w.to_string();
        for c in culprits {
            assert!(message.contains(c), "'{message}' does not name '{c}'");
        }
    }
    warnings
}

/// The error of loading `xml` from a string, which must fail.
fn load_err(xml: &str) -> UrdfError {
    match Model::from_urdf_str(xml) {
        Ok(_) => panic!("expected an error, the URDF loaded:\n{xml}"),
        Err(e) => e,
    }
}

/// Asserts that the message names every string in `culprits`.
fn assert_names(err: &UrdfError, culprits: &[&str]) {
    let message = err.to_string();
    for c in culprits {
        assert!(
            message.contains(c),
            "message does not name '{c}': {message}"
        );
    }
}

/// A temp file (or dir) path unique to this process and test; removed on drop.
struct TempPath(PathBuf);

impl TempPath {
    fn new(tag: &str) -> Self {
        let name = format!("sea_urdf_errors_{}_{tag}", std::process::id());
        let path = std::env::temp_dir().join(name);
        let _ = std::fs::remove_dir_all(&path);
        let _ = std::fs::remove_file(&path);
        TempPath(path)
    }

    fn write(tag: &str, text: &str) -> Self {
        let t = Self::new(&format!("{tag}.urdf"));
        std::fs::write(&t.0, text).unwrap();
        t
    }
}

impl Drop for TempPath {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
        let _ = std::fs::remove_file(&self.0);
    }
}

/// Loads `xml` from a temp file, which must fail, and checks that the message names the file.
fn file_err(tag: &str, xml: &str) -> UrdfError {
    let file = TempPath::write(tag, xml);
    let err = match Model::from_urdf_file(&file.0) {
        Ok(_) => panic!("expected an error, the URDF loaded:\n{xml}"),
        Err(e) => e,
    };
    assert_names(&err, &[&file.0.display().to_string()]);
    err
}

/// A valid two-link arm, to check the builders themselves.
fn arm() -> String {
    robot(&[link("base"), link("a"), joint("j", "revolute", "base", "a")])
}

#[test]
fn builders_make_a_valid_urdf() {
    let model = Model::from_urdf_str(&arm()).unwrap();
    assert_eq!(model.nv(), 1);
}

// ---------------------------------------------------------------------------------------
// Files and XML
// ---------------------------------------------------------------------------------------

#[test]
fn missing_file_is_io_error_naming_the_path() {
    let path = TempPath::new("does_not_exist.urdf");
    let err = Model::from_urdf_file(&path.0).unwrap_err();
    assert!(matches!(err, UrdfError::Io { .. }), "{err:?}");
    assert_names(&err, &[&path.0.display().to_string()]);
}

#[test]
fn unclosed_tag_is_malformed() {
    let xml = "<robot name=\"r\">\n<link name=\"base\">\n</robot>\n";
    let err = load_err(xml);
    assert!(matches!(err, UrdfError::Malformed { .. }), "{err:?}");
    assert_names(&err, &["<string>"]);
    // From a file, the message names the file.
    let err = file_err("unclosed", xml);
    assert!(matches!(err, UrdfError::Malformed { .. }), "{err:?}");
}

/// When the parser fails on a document whose root is not `<robot>`, that is what is reported.
#[test]
fn root_element_other_than_robot_is_malformed() {
    let err = load_err("<model name=\"r\"><link name=\"base\"><inertial><mass value=\"x\"/></inertial></link></model>");
    assert!(matches!(err, UrdfError::Malformed { .. }), "{err:?}");
    assert_names(&err, &["<model>"]);
    // Also when the rest would parse: urdf-rs alone accepts any root element.
    let err = load_err("<model name=\"r\"><link name=\"base\"/></model>");
    assert!(matches!(err, UrdfError::Malformed { .. }), "{err:?}");
    assert_names(&err, &["<model>", "<robot>"]);
}

/// Required parts that are missing: urdf-rs says only "missing field `child`"; the message
/// must say whose.
#[test]
fn missing_required_parts_name_the_element() {
    let cases = [
        (
            r#"<joint name="no_child" type="revolute"><parent link="base"/><axis xyz="0 0 1"/></joint>"#,
            &["joint 'no_child'", "child"][..],
        ),
        (
            r#"<joint name="no_velocity" type="revolute"><parent link="base"/><child link="a"/><limit lower="-1" upper="1" effort="1"/></joint>"#,
            &["joint 'no_velocity' <limit>", "velocity"][..],
        ),
        (
            r#"<joint name="j" type="revolute"><parent/><child link="a"/></joint>"#,
            &["joint 'j' <parent>", "link"][..],
        ),
    ];
    for (joint, culprits) in cases {
        let xml = robot(&[link("base"), link("a"), joint.to_string()]);
        let err = load_err(&xml);
        assert!(matches!(err, UrdfError::Malformed { .. }), "{err:?}");
        assert_names(&err, culprits);
    }
    let links = [
        (
            r#"<link name="no_mass"><inertial><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>"#,
            &["link 'no_mass' <inertial>", "mass"][..],
        ),
        (
            r#"<link name="no_izz"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0"/></inertial></link>"#,
            &["link 'no_izz' <inertia>", "izz"][..],
        ),
        (
            r#"<link name="no_shape"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial><collision><geometry><cone radius="1"/></geometry></collision></link>"#,
            &["link 'no_shape' <geometry>"][..],
        ),
        (
            r#"<link name="no_radius"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial><collision><geometry><cylinder length="1"/></geometry></collision></link>"#,
            &["link 'no_radius' <cylinder>", "radius"][..],
        ),
    ];
    for (a, culprits) in links {
        // The parser fails before the tree is built, so no joint is needed.
        let xml = robot(&[link("base"), a.to_string()]);
        let err = load_err(&xml);
        assert!(matches!(err, UrdfError::Malformed { .. }), "{err:?}");
        assert_names(&err, culprits);
    }
}

// ---------------------------------------------------------------------------------------
// Numbers
// ---------------------------------------------------------------------------------------

#[test]
fn mass_that_is_not_a_number_names_the_link() {
    let xml = robot(&[
        link("base"),
        inertial_link(
            "upper_arm",
            "abc",
            r#"ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1""#,
        ),
        joint("j", "revolute", "base", "upper_arm"),
    ]);
    let err = load_err(&xml);
    assert!(matches!(err, UrdfError::InvalidNumber { .. }), "{err:?}");
    assert_names(&err, &["upper_arm", "mass", "abc"]);
}

#[test]
fn axis_with_a_letter_names_the_joint() {
    let xml = robot(&[
        link("base"),
        link("a"),
        joint_with("elbow", "revolute", "base", "a", r#"<axis xyz="1 x 0"/>"#),
    ]);
    let err = load_err(&xml);
    assert!(matches!(err, UrdfError::InvalidNumber { .. }), "{err:?}");
    assert_names(&err, &["elbow", "axis", "1 x 0"]);
}

/// A vector with too few numbers (urdf-rs: "Wrong vector element count").
#[test]
fn axis_with_two_numbers_names_the_joint() {
    let xml = robot(&[
        link("base"),
        link("a"),
        joint_with("knee", "revolute", "base", "a", r#"<axis xyz="0 1"/>"#),
    ]);
    let err = load_err(&xml);
    assert!(matches!(err, UrdfError::InvalidNumber { .. }), "{err:?}");
    assert_names(&err, &["knee", "axis", "0 1"]);
}

/// Numbers in the less common joint elements are diagnosed too.
#[test]
fn safety_controller_that_is_not_a_number_names_the_joint() {
    let xml = robot(&[
        link("base"),
        link("a"),
        joint_with(
            "hip",
            "revolute",
            "base",
            "a",
            r#"<axis xyz="0 0 1"/><safety_controller k_velocity="fast"/>"#,
        ),
    ]);
    let err = load_err(&xml);
    assert!(matches!(err, UrdfError::InvalidNumber { .. }), "{err:?}");
    assert_names(&err, &["hip", "k_velocity", "fast"]);
}

#[test]
fn nan_in_a_joint_origin_names_the_joint() {
    let xml = robot(&[
        link("base"),
        link("a"),
        joint_with(
            "shoulder",
            "revolute",
            "base",
            "a",
            r#"<origin xyz="0 NaN 0" rpy="0 0 0"/><axis xyz="0 0 1"/>"#,
        ),
    ]);
    let err = load_err(&xml);
    assert!(matches!(err, UrdfError::InvalidNumber { .. }), "{err:?}");
    assert_names(&err, &["shoulder", "origin", "NaN"]);
}

/// NaN limits are rejected (∞ is "no limit" and accepted: see
/// `limit_without_velocity_depends_on_the_urdf_version`).
#[test]
fn nan_in_a_limit_names_the_joint() {
    for attribute in ["lower", "upper", "effort", "velocity"] {
        let limit = format!(r#"{attribute}="0.5""#);
        let xml = robot(&[
            link("base"),
            link("a"),
            joint("lim", "revolute", "base", "a"),
        ])
        .replace(
            r#"effort="10" velocity="1""#,
            r#"effort="0.5" velocity="0.5""#,
        )
        .replace(r#"lower="-1" upper="1""#, r#"lower="0.5" upper="0.5""#)
        .replace(&limit, &format!(r#"{attribute}="NaN""#));
        let err = load_err(&xml);
        assert!(matches!(err, UrdfError::InvalidNumber { .. }), "{err:?}");
        assert_names(&err, &["joint 'lim' <limit>", attribute]);
    }
    let xml = robot(&[
        link("base"),
        link("a"),
        joint("lim", "revolute", "base", "a"),
    ])
    .replace(r#"velocity="1""#, r#"velocity="inf""#);
    let model = Model::from_urdf_str(&xml).unwrap();
    assert_eq!(model.joints()[0].limits.velocity, f64::INFINITY);
}

#[test]
fn nan_in_an_inertial_origin_names_the_link() {
    let xml = robot(&[
        link("base"),
        r#"<link name="forearm"><inertial><origin xyz="0 0 0" rpy="NaN 0 0"/><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>"#.to_string(),
        joint("j", "revolute", "base", "forearm"),
    ]);
    let err = load_err(&xml);
    assert!(matches!(err, UrdfError::InvalidNumber { .. }), "{err:?}");
    assert_names(&err, &["forearm", "rpy"]);
}

#[test]
fn nan_in_a_collision_origin_names_the_link() {
    let xml = robot(&[
        link("base"),
        r#"<link name="hand"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial><collision><origin xyz="nan 0 0"/><geometry><sphere radius="0.1"/></geometry></collision></link>"#.to_string(),
        joint("j", "revolute", "base", "hand"),
    ]);
    let err = load_err(&xml);
    assert!(matches!(err, UrdfError::InvalidNumber { .. }), "{err:?}");
    assert_names(&err, &["hand", "collision"]);
}

// ---------------------------------------------------------------------------------------
// Masses and inertias
// ---------------------------------------------------------------------------------------

#[test]
fn zero_mass_on_a_moving_link_names_link_and_joint() {
    let xml = robot(&[
        link("base"),
        inertial_link(
            "ghost",
            "0",
            r#"ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0""#,
        ),
        joint("wrist", "revolute", "base", "ghost"),
    ]);
    // Loads (RNEA, gravity, M, C are defined), with a warning that its coordinate moves no
    // mass; strict loading refuses it as before.
    let warnings = warnings_naming(&xml, &["ghost", "wrist"]);
    assert!(matches!(
        warnings[..],
        [ModelWarning::MasslessCoordinate { .. }]
    ));
    let err = strict_err(&xml);
    assert!(matches!(err, UrdfError::InvalidMass { .. }), "{err:?}");
    assert_names(&err, &["ghost", "wrist"]);
}

/// A link without an `<inertial>` at all has zero mass too.
#[test]
fn moving_link_without_inertial_moves_no_mass() {
    let xml = robot(&[
        link("base"),
        r#"<link name="bare"/>"#.to_string(),
        joint("wrist", "revolute", "base", "bare"),
    ]);
    warnings_naming(&xml, &["bare", "wrist", "moves no mass"]);
    let err = strict_err(&xml);
    assert!(matches!(err, UrdfError::InvalidMass { .. }), "{err:?}");
    assert_names(&err, &["bare", "wrist"]);
}

/// A massless link moved by a joint that carries massive moving links (the "virtual"
/// links of a multi-axis hip) is accepted with a warning; its coordinate has inertia.
#[test]
fn massless_intermediate_link_is_a_warning() {
    let xml = robot(&[
        link("pelvis"),
        r#"<link name="hip_virtual"/>"#.to_string(),
        link("thigh"),
        joint("hip_z", "revolute", "pelvis", "hip_virtual"),
        joint_with(
            "hip_x",
            "revolute",
            "hip_virtual",
            "thigh",
            r#"<origin xyz="0 0 -0.1"/><axis xyz="1 0 0"/>"#,
        ),
    ]);
    let warnings = warnings_naming(&xml, &["hip_virtual", "hip_z"]);
    assert!(matches!(warnings[..], [ModelWarning::MasslessBody { .. }]));
    let err = strict_err(&xml);
    assert!(matches!(err, UrdfError::InvalidMass { .. }), "{err:?}");
    assert_names(&err, &["hip_virtual", "hip_z"]);
}

/// The mass of a moving body is that of its link plus the links fixed to it: a massless
/// link carrying a massive link through a fixed joint is a valid body.
#[test]
fn massless_moving_link_with_a_massive_fixed_child_is_accepted() {
    let xml = robot(&[
        link("base"),
        inertial_link(
            "flange",
            "0",
            r#"ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0""#,
        ),
        inertial_link(
            "tool",
            "2",
            r#"ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1""#,
        ),
        joint("wrist", "revolute", "base", "flange"),
        joint_with(
            "tool_mount",
            "fixed",
            "flange",
            "tool",
            r#"<origin xyz="0 0 0.1"/>"#,
        ),
    ]);
    let model = Model::from_urdf_str(&xml).unwrap();
    assert_eq!(model.nv(), 1);
    assert_eq!(model.body_inertia(0).mass, 2.0);
}

/// A massless root link is the fixed base: no mass needed.
#[test]
fn massless_root_link_is_accepted() {
    let xml = robot(&[
        r#"<link name="world"/>"#.to_string(),
        link("a"),
        joint("j", "revolute", "world", "a"),
    ]);
    assert_eq!(Model::from_urdf_str(&xml).unwrap().nv(), 1);
}

#[test]
fn negative_mass_is_rejected_on_any_link() {
    let neg = |name: &str| {
        inertial_link(
            name,
            "-0.5",
            r#"ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1""#,
        )
    };
    // The root link (which never moves), a moving link and a link fixed to a moving one.
    let cases = [
        robot(&[
            neg("base_neg"),
            link("a"),
            joint("j", "revolute", "base_neg", "a"),
        ]),
        robot(&[
            link("base"),
            neg("arm_neg"),
            joint("j", "revolute", "base", "arm_neg"),
        ]),
        robot(&[
            link("base"),
            link("a"),
            neg("tool_neg"),
            joint("j", "revolute", "base", "a"),
            joint("f", "fixed", "a", "tool_neg"),
        ]),
    ];
    for (xml, culprit) in cases.iter().zip(["base_neg", "arm_neg", "tool_neg"]) {
        let err = load_err(xml);
        assert!(matches!(err, UrdfError::InvalidMass { .. }), "{err:?}");
        assert_names(&err, &[culprit, "-0.5"]);
    }
}

#[test]
fn negative_moment_of_inertia_is_not_positive_definite() {
    let xml = robot(&[
        link("base"),
        inertial_link(
            "link_neg_i",
            "1",
            r#"ixx="-1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1""#,
        ),
        joint("j", "revolute", "base", "link_neg_i"),
    ]);
    let err = load_err(&xml);
    assert!(
        matches!(err, UrdfError::InertiaNotPositiveDefinite { .. }),
        "{err:?}"
    );
    assert_names(&err, &["link_neg_i"]);
}

/// A singular inertia (a principal moment of zero: a point mass, a thin rod) is accepted
/// with a warning, also when the zero moment is about an axis that is not a coordinate
/// axis; strict loading refuses it as not positive definite.
#[test]
fn rank_deficient_inertia_is_a_warning() {
    let singular = [
        // diag(1, 1, 0): a thin rod along z
        r#"ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="0""#,
        // [[1, 1, 0], [1, 1, 0], [0, 0, 2]]: eigenvalues 0, 2, 2 (null vector (1, -1, 0))
        r#"ixx="1" ixy="1" ixz="0" iyy="1" iyz="0" izz="2""#,
        // [[1, 1, 1], [1, 1, 1], [1, 1, 1]]: rank 1, eigenvalues 0, 0, 3
        r#"ixx="1" ixy="1" ixz="1" iyy="1" iyz="1" izz="1""#,
        // A thin rod along n = (4, 4, 7)/9: 81 (1 − n nᵀ), eigenvalues 0, 81, 81. Rounding
        // gives the zero moment as +1.4e-14, so a sign test alone would accept it.
        r#"ixx="65" ixy="-16" ixz="-28" iyy="65" iyz="-28" izz="32""#,
        // Rows summing to zero: null vector (1, 1, 1), eigenvalues 0, 7, 9 (computed
        // +1.3e-15); it also breaks the triangle inequality, but is reported as singular.
        r#"ixx="5" ixy="-2" ixz="-3" iyy="5" iyz="-3" izz="6""#,
        // A point mass.
        r#"ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0""#,
    ];
    for inertia in singular {
        let xml = robot(&[
            link("base"),
            inertial_link("rod", "1", inertia),
            joint("j", "revolute", "base", "rod"),
        ]);
        let warnings = warnings_naming(&xml, &["rod"]);
        assert!(
            matches!(warnings[0], ModelWarning::SingularInertia { .. }),
            "{warnings:?}"
        );
        let err = strict_err(&xml);
        assert!(
            matches!(err, UrdfError::InertiaNotPositiveDefinite { .. }),
            "{inertia}: {err:?}"
        );
        assert_names(&err, &["rod"]);
    }
}

/// Rounding-level negative moments (as on published root links: [-2.2e-22, 0, 3e-6]) are
/// set to zero with a warning; a negative moment beyond rounding of the body's scale is
/// refused (see `negative_moment_of_inertia_is_not_positive_definite`).
#[test]
fn rounding_level_negative_moment_is_clamped() {
    let xml = robot(&[
        link("base"),
        inertial_link(
            "camera",
            "0.1",
            r#"ixx="-2.2e-22" ixy="0" ixz="0" iyy="0" iyz="0" izz="3e-6""#,
        ),
        joint("j", "revolute", "base", "camera"),
    ]);
    // Also a triangle-inequality warning: 0 + 0 < 3e-6.
    let warnings = warnings_naming(&xml, &["camera"]);
    assert!(matches!(
        warnings[0],
        ModelWarning::SingularInertia { clamped: true, .. }
    ));
    assert!(warnings[0].to_string().contains("set to zero"));
    let model = Model::from_urdf_str(&xml).unwrap();
    let inertia = model.body_inertia(0).inertia_at_com();
    assert_eq!(inertia[(0, 0)], 0.0);
    assert_eq!(inertia[(2, 2)], 3e-6);
    // Twice the body's moments in the negative is not rounding.
    let xml = xml.replace("-2.2e-22", "-6e-6");
    let err = load_err(&xml);
    assert!(
        matches!(err, UrdfError::InertiaNotPositiveDefinite { .. }),
        "{err:?}"
    );
    assert_names(&err, &["camera"]);
}

/// Links that no joint moves (the fixed base) never enter the dynamics and are not checked.
#[test]
fn links_no_joint_moves_are_not_checked() {
    let xml = robot(&[
        inertial_link(
            "base",
            "1",
            r#"ixx="-1" ixy="0" ixz="0" iyy="1" iyz="0" izz="5""#,
        ),
        link("a"),
        joint("j", "revolute", "base", "a"),
    ]);
    let model = Model::from_urdf_str(&xml).unwrap();
    assert!(model.warnings().is_empty(), "{:?}", model.warnings());
}

/// A massless link may carry no inertia, but not a negative one: it would be lumped into
/// the body it is fixed to.
#[test]
fn massless_link_with_negative_inertia_is_rejected() {
    let xml = robot(&[
        link("base"),
        link("a"),
        inertial_link(
            "sensor",
            "0",
            r#"ixx="-1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1""#,
        ),
        joint("j", "revolute", "base", "a"),
        joint("sensor_mount", "fixed", "a", "sensor"),
    ]);
    let err = load_err(&xml);
    assert!(
        matches!(err, UrdfError::InertiaNotPositiveDefinite { .. }),
        "{err:?}"
    );
    assert_names(&err, &["sensor"]);
}

#[test]
fn triangle_inequality_is_a_warning_and_refused_when_strict() {
    // Principal moments 1, 1, 3: 1 + 1 < 3, which no mass distribution has.
    let xml = robot(&[
        link("base"),
        inertial_link(
            "fingertip",
            "1",
            r#"ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="3""#,
        ),
        joint("j", "revolute", "base", "fingertip"),
    ]);
    let err = strict_err(&xml);
    assert!(
        matches!(err, UrdfError::TriangleInequality { .. }),
        "{err:?}"
    );
    assert_names(&err, &["fingertip"]);
    let warnings = warnings_naming(&xml, &["fingertip", "triangle"]);
    assert!(matches!(
        warnings[..],
        [ModelWarning::TriangleInequality { .. }]
    ));
    let lenient = LoadOptions::default();
    // Positive definiteness is still required with the lenient options.
    let xml = robot(&[
        link("base"),
        inertial_link(
            "fingertip",
            "1",
            r#"ixx="-1" ixy="0" ixz="0" iyy="1" iyz="0" izz="3""#,
        ),
        joint("j", "revolute", "base", "fingertip"),
    ]);
    let err = Model::from_urdf_str_with(&xml, lenient).unwrap_err();
    assert!(
        matches!(err, UrdfError::InertiaNotPositiveDefinite { .. }),
        "{err:?}"
    );
}

/// The equality case (1, 1, 2: a flat plate) is a real body and is accepted.
#[test]
fn triangle_inequality_equality_is_accepted() {
    let xml = robot(&[
        link("base"),
        inertial_link(
            "plate",
            "1",
            r#"ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="2""#,
        ),
        joint("j", "revolute", "base", "plate"),
    ]);
    assert_eq!(Model::from_urdf_str(&xml).unwrap().nv(), 1);
}

// ---------------------------------------------------------------------------------------
// Joints
// ---------------------------------------------------------------------------------------

#[test]
fn zero_axis_names_the_joint() {
    for joint_type in ["revolute", "continuous", "prismatic"] {
        let xml = robot(&[
            link("base"),
            link("a"),
            joint_with("slider", joint_type, "base", "a", r#"<axis xyz="0 0 0"/>"#),
        ]);
        let err = load_err(&xml);
        assert!(matches!(err, UrdfError::ZeroAxis { .. }), "{err:?}");
        assert_names(&err, &["slider"]);
    }
}

/// A fixed joint's axis is never used: a zero axis there is harmless.
#[test]
fn zero_axis_on_a_fixed_joint_is_accepted() {
    let xml = robot(&[
        link("base"),
        link("a"),
        link("b"),
        joint("j", "revolute", "base", "a"),
        joint_with("f", "fixed", "a", "b", r#"<axis xyz="0 0 0"/>"#),
    ]);
    assert_eq!(Model::from_urdf_str(&xml).unwrap().nv(), 1);
}

#[test]
fn unknown_joint_type_names_joint_and_type() {
    let xml = robot(&[
        link("base"),
        link("a"),
        joint("odd_joint", "weird", "base", "a"),
    ]);
    let err = load_err(&xml);
    assert!(matches!(err, UrdfError::UnknownJointType { .. }), "{err:?}");
    assert_names(&err, &["odd_joint", "weird"]);
}

/// A planar joint, and a floating joint that is not at the root, are refused naming the
/// joint (a floating root joint is a free-flyer: `tests/floating_base.rs`).
#[test]
fn planar_joints_and_floating_joints_below_the_root_are_refused() {
    let xml = robot(&[
        link("world"),
        link("torso"),
        joint("slide", "planar", "world", "torso"),
    ]);
    let err = load_err(&xml);
    assert!(matches!(err, UrdfError::FloatingBase { .. }), "{err:?}");
    assert_names(&err, &["slide", "planar", "not supported"]);
    let xml = robot(&[
        link("world"),
        link("torso"),
        link("drone"),
        joint("hip", "revolute", "world", "torso"),
        joint("free", "floating", "torso", "drone"),
    ]);
    let err = load_err(&xml);
    assert!(matches!(err, UrdfError::FloatingBase { .. }), "{err:?}");
    assert_names(&err, &["free", "floating", "only from the root link"]);
}

#[test]
fn spherical_joint_is_unsupported() {
    let xml = robot(&[
        link("base"),
        link("a"),
        joint("ball", "spherical", "base", "a"),
    ]);
    let err = load_err(&xml);
    assert!(matches!(err, UrdfError::UnsupportedJoint { .. }), "{err:?}");
    assert_names(&err, &["ball", "spherical"]);
}

#[test]
fn joint_referencing_an_undefined_link_names_joint_and_link() {
    // Undefined child.
    let xml = robot(&[link("base"), joint("j1", "revolute", "base", "nowhere")]);
    let err = load_err(&xml);
    assert!(
        matches!(err, UrdfError::MissingLink { role: "child", .. }),
        "{err:?}"
    );
    assert_names(&err, &["j1", "nowhere", "child"]);
    // Undefined parent.
    let xml = robot(&[link("a"), joint("j2", "revolute", "phantom", "a")]);
    let err = load_err(&xml);
    assert!(
        matches!(err, UrdfError::MissingLink { role: "parent", .. }),
        "{err:?}"
    );
    assert_names(&err, &["j2", "phantom", "parent"]);
}

// ---------------------------------------------------------------------------------------
// Tree structure and names
// ---------------------------------------------------------------------------------------

#[test]
fn link_that_is_the_child_of_two_joints_is_a_loop() {
    let xml = robot(&[
        link("base"),
        link("a"),
        link("b"),
        link("closing"),
        joint("ja", "revolute", "base", "a"),
        joint("jb", "revolute", "base", "b"),
        joint("close_a", "revolute", "a", "closing"),
        joint("close_b", "revolute", "b", "closing"),
    ]);
    let err = load_err(&xml);
    assert!(matches!(err, UrdfError::Loop { .. }), "{err:?}");
    assert_names(&err, &["closing", "close_a", "close_b"]);
}

#[test]
fn cycle_without_a_root_is_a_loop() {
    let xml = robot(&[
        link("a"),
        link("b"),
        joint("ab", "revolute", "a", "b"),
        joint("ba", "revolute", "b", "a"),
    ]);
    let err = load_err(&xml);
    assert!(matches!(err, UrdfError::Loop { .. }), "{err:?}");
    assert_names(&err, &["cycle"]);
    assert!(
        err.to_string().contains("'a'") || err.to_string().contains("'b'"),
        "{err}"
    );
}

/// A cycle beside a proper tree: the tree has the one root, the cycle is unreachable.
#[test]
fn cycle_detached_from_the_root_is_a_loop() {
    let xml = robot(&[
        link("base"),
        link("a"),
        link("c1"),
        link("c2"),
        joint("j", "revolute", "base", "a"),
        joint("c12", "revolute", "c1", "c2"),
        joint("c21", "revolute", "c2", "c1"),
    ]);
    let err = load_err(&xml);
    assert!(matches!(err, UrdfError::Loop { .. }), "{err:?}");
    assert!(
        err.to_string().contains("'c1'") || err.to_string().contains("'c2'"),
        "{err}"
    );
}

#[test]
fn several_roots_are_named() {
    let xml = robot(&[
        link("base"),
        link("a"),
        link("stray_one"),
        link("stray_two"),
        joint("j", "revolute", "base", "a"),
    ]);
    let err = load_err(&xml);
    assert!(matches!(err, UrdfError::MultipleRoots { .. }), "{err:?}");
    assert_names(&err, &["base", "stray_one", "stray_two"]);
}

#[test]
fn duplicate_link_names_are_named() {
    let xml = robot(&[
        link("base"),
        link("twin"),
        link("twin"),
        joint("j", "revolute", "base", "twin"),
    ]);
    let err = load_err(&xml);
    assert!(
        matches!(err, UrdfError::DuplicateName { kind: "link", .. }),
        "{err:?}"
    );
    assert_names(&err, &["twin", "link"]);
}

#[test]
fn duplicate_joint_names_are_named() {
    let xml = robot(&[
        link("base"),
        link("a"),
        link("b"),
        joint("same", "revolute", "base", "a"),
        joint("same", "revolute", "a", "b"),
    ]);
    let err = load_err(&xml);
    assert!(
        matches!(err, UrdfError::DuplicateName { kind: "joint", .. }),
        "{err:?}"
    );
    assert_names(&err, &["same", "joint"]);
}

#[test]
fn urdf_without_links_is_rejected() {
    let err = load_err("<robot name=\"empty\"></robot>");
    assert!(matches!(err, UrdfError::NoLinks { .. }), "{err:?}");
    assert_names(&err, &["<string>", "no links"]);
}

// ---------------------------------------------------------------------------------------
// Diagnosis of parser errors
// ---------------------------------------------------------------------------------------

/// A `<transmission>` has nested `<joint>` elements without a type; they are not joints
/// and must not be blamed when something else is wrong.
#[test]
fn joints_nested_in_a_transmission_are_not_blamed() {
    let transmission = r#"<transmission name="t"><type>transmission_interface/SimpleTransmission</type><joint name="j"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint><actuator name="m"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>"#;
    let xml = robot(&[
        link("base"),
        inertial_link(
            "a",
            "heavy",
            r#"ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1""#,
        ),
        transmission.to_string(),
        joint("j", "revolute", "base", "a"),
    ]);
    let err = load_err(&xml);
    assert!(matches!(err, UrdfError::InvalidNumber { .. }), "{err:?}");
    assert_names(&err, &["link 'a'", "heavy"]);
}

/// Elements urdf-rs ignores (`<gazebo>`, `<transmission>`) must not be blamed either: here a
/// gazebo plugin parameter has a non-numeric `value`, and the real fault is elsewhere.
#[test]
fn ignored_elements_are_not_blamed() {
    let gazebo = r#"<gazebo><plugin name="p" filename="libp.so"><param name="use_sim" value="true"/></plugin></gazebo>"#;
    let xml = robot(&[
        gazebo.to_string(),
        link("base"),
        link("a"),
        joint_with("elbow", "revolute", "base", "a", r#"<axis xyz="0 0 one"/>"#),
    ]);
    let err = load_err(&xml);
    assert!(matches!(err, UrdfError::InvalidNumber { .. }), "{err:?}");
    assert_names(&err, &["elbow", "one"]);
    // And with the gazebo block alone the URDF loads.
    let xml = robot(&[
        gazebo.to_string(),
        link("base"),
        link("a"),
        joint("elbow", "revolute", "base", "a"),
    ]);
    assert_eq!(Model::from_urdf_str(&xml).unwrap().nv(), 1);
}

/// From URDF 1.2 on a `<limit>` without `velocity` is valid (no limit); when something else
/// is wrong, that limit is not blamed. Before 1.2 it is required, and named.
#[test]
fn limit_without_velocity_depends_on_the_urdf_version() {
    let no_velocity = r#"<joint name="free" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1"/></joint>"#;
    let v12 = |parts: &[String]| {
        robot(parts).replace("<robot name=\"r\">", "<robot name=\"r\" version=\"1.2\">")
    };
    let xml = v12(&[link("base"), link("a"), no_velocity.to_string()]);
    let model = Model::from_urdf_str(&xml).unwrap();
    assert_eq!(model.joints()[0].limits.velocity, f64::INFINITY);
    let bad_mass = inertial_link(
        "b",
        "lots",
        r#"ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1""#,
    );
    let xml = v12(&[
        link("base"),
        link("a"),
        no_velocity.to_string(),
        bad_mass.clone(),
    ]);
    let err = load_err(&xml);
    assert!(matches!(err, UrdfError::InvalidNumber { .. }), "{err:?}");
    assert_names(&err, &["link 'b'", "lots"]);
    let xml = robot(&[link("base"), link("a"), no_velocity.to_string()]);
    let err = load_err(&xml);
    assert!(matches!(err, UrdfError::Malformed { .. }), "{err:?}");
    assert_names(&err, &["joint 'free' <limit>", "velocity"]);
}

/// Unknown elements inside a link or joint are ignored by the parser, so not blamed.
#[test]
fn unknown_elements_inside_links_and_joints_are_not_blamed() {
    let xml = robot(&[
        link("base"),
        r#"<link name="a"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial><sensor_info value="camera"/></link>"#.to_string(),
        joint_with(
            "j",
            "revolute",
            "base",
            "a",
            r#"<axis xyz="0 0 1"/><vendor_extension lower="soft"/>"#,
        ),
    ]);
    assert_eq!(Model::from_urdf_str(&xml).unwrap().nv(), 1);
    let xml = xml.replace(r#"<axis xyz="0 0 1"/>"#, r#"<axis xyz="0 0 z"/>"#);
    let err = load_err(&xml);
    assert!(matches!(err, UrdfError::InvalidNumber { .. }), "{err:?}");
    assert_names(&err, &["joint 'j' <axis>", "0 0 z"]);
}

// ---------------------------------------------------------------------------------------
// From a file, every message names the file
// ---------------------------------------------------------------------------------------

#[test]
fn errors_in_a_file_name_the_file_and_the_culprit() {
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "zero_axis",
            robot(&[
                link("base"),
                link("a"),
                joint_with("jz", "revolute", "base", "a", r#"<axis xyz="0 0 0"/>"#),
            ]),
            "jz",
        ),
        (
            "unknown_type",
            robot(&[link("base"), link("a"), joint("jw", "weird", "base", "a")]),
            "jw",
        ),
        (
            "bad_mass",
            robot(&[
                link("base"),
                inertial_link(
                    "la",
                    "abc",
                    r#"ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1""#,
                ),
                joint("j", "revolute", "base", "la"),
            ]),
            "la",
        ),
        (
            "missing_link",
            robot(&[link("base"), joint("jm", "revolute", "base", "nowhere")]),
            "nowhere",
        ),
        ("no_links", "<robot name=\"r\"/>".to_string(), "no links"),
    ];
    for (tag, xml, culprit) in cases {
        let err = file_err(tag, &xml);
        assert_names(&err, &[culprit]);
    }
}

// ---------------------------------------------------------------------------------------
// Mesh paths
// ---------------------------------------------------------------------------------------

/// A tree `root/share/my_robot/meshes/link.stl` with `root/other/` as a decoy.
fn mesh_tree(tag: &str) -> (TempPath, PathBuf) {
    let root = TempPath::new(tag);
    let meshes = root.0.join("share/my_robot/meshes");
    std::fs::create_dir_all(&meshes).unwrap();
    std::fs::create_dir_all(root.0.join("other")).unwrap();
    let mesh = meshes.join("link.stl");
    std::fs::write(&mesh, b"solid empty\nendsolid empty\n").unwrap();
    (root, mesh)
}

fn same_file(a: &Path, b: &Path) -> bool {
    a.canonicalize().unwrap() == b.canonicalize().unwrap()
}

#[test]
fn package_path_resolves_against_the_search_path() {
    let (root, mesh) = mesh_tree("mesh_tree_ok");
    let name = "package://my_robot/meshes/link.stl";
    // A directory containing the package directory, after a decoy without it.
    let search = [root.0.join("other"), root.0.join("share")];
    let found = resolve_package_path(name, &search).unwrap();
    assert!(same_file(&found, &mesh), "{}", found.display());
    // The package directory itself.
    let found = resolve_package_path(name, &[root.0.join("share/my_robot")]).unwrap();
    assert!(same_file(&found, &mesh), "{}", found.display());
    // A relative path, against the search path.
    let found = resolve_package_path("my_robot/meshes/link.stl", &[root.0.join("share")]).unwrap();
    assert!(same_file(&found, &mesh), "{}", found.display());
    // file:// with an absolute path needs no search path.
    let url = format!("file://{}", mesh.display());
    let found = resolve_package_path(&url, &[]).unwrap();
    assert!(same_file(&found, &mesh), "{}", found.display());
}

#[test]
fn missing_mesh_is_mesh_not_found_naming_the_file() {
    let (root, _) = mesh_tree("mesh_tree_missing");
    let search = [root.0.join("other"), root.0.join("share")];
    let name = "package://my_robot/meshes/missing_part.stl";
    let err = resolve_package_path(name, &search).unwrap_err();
    assert!(matches!(err, UrdfError::MeshNotFound { .. }), "{err:?}");
    assert_names(
        &err,
        &[
            name,
            &search[0].display().to_string(),
            &search[1].display().to_string(),
        ],
    );
    // A package that is not on the search path at all.
    let err = resolve_package_path("package://other_robot/meshes/link.stl", &search).unwrap_err();
    assert!(matches!(err, UrdfError::MeshNotFound { .. }), "{err:?}");
    assert_names(&err, &["other_robot/meshes/link.stl"]);
    // An empty search path.
    let err = resolve_package_path("meshes/link.stl", &[]).unwrap_err();
    assert!(matches!(err, UrdfError::MeshNotFound { .. }), "{err:?}");
    assert_names(&err, &["meshes/link.stl"]);
}

// ---------------------------------------------------------------------------------------
// What urdfdom refuses, doubts or accepts
// ---------------------------------------------------------------------------------------

/// A revolute or prismatic joint without `<limit>` is refused (as urdfdom refuses it);
/// a continuous joint needs none.
#[test]
fn movable_joint_without_limit_names_the_joint() {
    for joint_type in ["revolute", "prismatic"] {
        let xml = robot(&[
            link("base"),
            link("a"),
            format!(
                r#"<joint name="no_limit" type="{joint_type}"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/></joint>"#
            ),
        ]);
        let err = load_err(&xml);
        assert!(matches!(err, UrdfError::MissingLimit { .. }), "{err:?}");
        assert_names(&err, &["no_limit", joint_type, "<limit>"]);
    }
    let xml = robot(&[
        link("base"),
        link("a"),
        r#"<joint name="wheel" type="continuous"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/></joint>"#.into(),
    ]);
    assert_eq!(Model::from_urdf_str(&xml).unwrap().nv(), 1);
}

/// `lower > upper` loads (urdfdom 6 and Pinocchio accept it) with a warning naming the
/// joint and both limits; strict loading refuses it.
#[test]
fn reversed_limits_are_a_warning() {
    let xml = robot(&[
        link("base"),
        link("a"),
        joint("backwards", "revolute", "base", "a"),
    ])
    .replace(r#"lower="-1" upper="1""#, r#"lower="1" upper="-1""#);
    let warnings = warnings_naming(&xml, &["backwards", "lower 1", "upper -1"]);
    assert!(matches!(
        warnings[..],
        [ModelWarning::LimitsReversed { .. }]
    ));
    let err = strict_err(&xml);
    assert!(matches!(err, UrdfError::LimitsReversed { .. }), "{err:?}");
    assert_names(&err, &["backwards", "<string>"]);
}

/// A `<mimic>` of a joint that does not exist (published in alex_psyonic_hands, which
/// Pinocchio loads) or of itself loads with a warning naming both joints; strict loading
/// refuses it.
#[test]
fn mimic_of_a_missing_joint_or_of_itself_is_a_warning() {
    for (mimicked, reason) in [("nowhere", "does not exist"), ("copy", "is itself")] {
        let xml = robot(&[
            link("base"),
            link("a"),
            joint_with(
                "copy",
                "revolute",
                "base",
                "a",
                &format!(r#"<axis xyz="0 0 1"/><mimic joint="{mimicked}"/>"#),
            ),
        ]);
        let warnings = warnings_naming(&xml, &["copy", mimicked, reason]);
        assert!(matches!(warnings[..], [ModelWarning::InvalidMimic { .. }]));
        let err = strict_err(&xml);
        assert!(matches!(err, UrdfError::InvalidMimic { .. }), "{err:?}");
        assert_names(&err, &["copy", mimicked, reason]);
    }
}

/// Visual-only content never refuses a robot: an empty `<texture/>` (icub, romeo), a
/// material without a name, a colour that is not a number, a visual mesh without a file.
#[test]
fn visual_content_never_refuses() {
    let visual = r#"<visual><origin xyz="0 0 nan"/><geometry><mesh/></geometry><material><texture/><color rgba="red"/></material></visual>"#;
    let xml = robot(&[
        link("base"),
        format!(
            r#"<link name="a"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>{visual}</link>"#
        ),
        joint("j", "revolute", "base", "a"),
        r#"<material name=""><texture/></material>"#.into(),
    ]);
    let model = Model::from_urdf_str(&xml).unwrap();
    assert_eq!(model.nv(), 1);
    assert!(model.warnings().is_empty());
}

/// Files urdfdom accepts and urdf-rs's serde parsing refused: an element given twice
/// (urdfdom reads the first), an element closed with its own closing tag, numbers
/// separated by several spaces or tabs.
#[test]
fn what_urdfdom_accepts_loads() {
    let xml = robot(&[
        link("base"),
        link("a"),
        r#"<joint name="j" type="revolute"><parent link="base"/><child link="a"></child><origin xyz="0 0 1"/><origin xyz="5 5 5"/><axis xyz="0  0	1"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"></limit></joint>"#.into(),
    ]);
    let model = Model::from_urdf_str(&xml).unwrap();
    assert_eq!(model.joints()[0].axis, nalgebra::Vector3::z());
    assert_eq!(model.joint_placement(0).translation, nalgebra::Vector3::z());
    // A real XML error (an attribute given twice) is refused, as by urdfdom (TinyXML2).
    let err = load_err(&xml.replace(
        r#"<axis xyz="1 0 0"/>"#,
        r#"<axis xyz="1 0 0" xyz="0 1 0"/>"#,
    ));
    assert!(matches!(err, UrdfError::Malformed { .. }), "{err:?}");
}

/// A document nested 20,000 elements deep (which overflowed the stack through urdf-rs) is
/// refused with an error naming the limit, in a gazebo block or anywhere.
#[test]
fn deeply_nested_document_is_refused() {
    let n = 20_000;
    let xml = format!(
        r#"<robot name="r"><link name="base"/><gazebo>{}{}</gazebo></robot>"#,
        "<a>".repeat(n),
        "</a>".repeat(n)
    );
    let err = load_err(&xml);
    assert!(matches!(err, UrdfError::TooDeep { .. }), "{err:?}");
    assert_names(&err, &["<string>", "256", "<a>"]);
}
