//! SEA spec files: parsing, defaults, resolution into model-ordered matrices, the matrix
//! checks and the inverses of (20) and (29), the shipped files (the paper's Table I rig,
//! the examples of the module docs and of docs/sea-spec.md), and one test per
//! [`SeaSpecError`] variant, each checking that the message names the culprit.

use nalgebra::DMatrix;
use sea_dynamics::{EndStop, MotorFriction, SeaJoints, SeaSpec, SeaSpecError};
use std::path::Path;

const TWO: &str = r#"
    [defaults]
    motor_torque_limit = 100.0
    link_damping = 0.01

    [joints.joint1]
    stiffness = 500.0
    damping = 100.0
    motor_inertia = 1.62

    [joints.joint2]
    stiffness = 800.0
    damping = 50.0
    motor_inertia = 0.9
"#;

fn names(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

fn resolve(text: &str, joints: &[&str]) -> Result<SeaJoints, SeaSpecError> {
    SeaSpec::from_toml_str(text)?.resolve(&names(joints))
}

fn err(text: &str, joints: &[&str]) -> SeaSpecError {
    match resolve(text, joints) {
        Ok(j) => panic!("expected an error, got {j:?}"),
        Err(e) => e,
    }
}

fn assert_mentions(e: &SeaSpecError, words: &[&str]) {
    let msg = e.to_string();
    for w in words {
        assert!(msg.contains(w), "message {msg:?} does not mention {w:?}");
    }
}

/// `TWO` with `old` replaced by `new` (which must occur).
fn two_with(old: &str, new: &str) -> String {
    assert!(TWO.contains(old), "{old}");
    TWO.replacen(old, new, 1)
}

const J2_STIFFNESS: &str = "stiffness = 800.0";

/// The ```toml example of the module docs, with the `//! ` prefixes stripped.
fn module_doc_example() -> String {
    let source = include_str!("../../src/sea_spec/mod.rs");
    let mut lines = source
        .lines()
        .take_while(|l| l.starts_with("//!"))
        .map(|l| l.strip_prefix("//!").unwrap_or(l))
        .map(|l| l.strip_prefix(' ').unwrap_or(l))
        .skip_while(|l| *l != "```toml")
        .skip(1);
    let mut out = String::new();
    for line in lines.by_ref().take_while(|l| *l != "```") {
        out.push_str(line);
        out.push('\n');
    }
    out
}

#[test]
fn module_doc_example_resolves() {
    let text = module_doc_example();
    assert!(text.contains("[matrices]"), "{text}");
    let j = resolve(&text, &["joint1", "joint2"]).unwrap();
    // matrices.joints is joint2, joint1: the coupling -50 is symmetric either way, and
    // joint2's K = 800 lands at model index 1.
    assert_eq!(j.stiffness()[(1, 1)], 800.0);
    assert_eq!(j.stiffness()[(0, 1)], -50.0);
    assert_eq!(j.motor_inertia().diagonal().as_slice(), &[1.62, 0.9]);
    assert_eq!(j.motor_torque_limit().as_slice(), &[100.0, 100.0]);
    assert_eq!(j.link_damping().as_slice(), &[0.01, 0.01]);
    assert_eq!(j.friction()[0].static_friction, 0.8);
    assert!(j.end_stops()[0].is_some() && j.end_stops()[1].is_none());
    let e = j.damping_inverse().unwrap_err();
    assert!(
        matches!(&e, SeaSpecError::SingularDamping { joints } if joints == &names(&["joint2"]))
    );
    j.stiffness_inverse().unwrap();
}

/// The paper's Table I rig as shipped in `robots/sea_1dof/`.
fn table_i(file: &str) -> SeaJoints {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../robots/sea_1dof")
        .join(file);
    let spec = SeaSpec::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
    spec.resolve(&["joint"]).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
#[allow(clippy::approx_constant)] // lower = -3.14 is the file's literal, not π
fn table_i_rig_files_resolve() {
    for (file, d) in [("sea_damped.toml", 100.0), ("sea_standard.toml", 0.0)] {
        let j = table_i(file);
        assert_eq!(j.joint_names(), names(&["joint"]));
        assert_eq!(j.stiffness()[(0, 0)], 500.0, "{file}");
        assert_eq!(j.damping()[(0, 0)], d, "{file}");
        assert_eq!(j.motor_inertia()[(0, 0)], 1.62, "{file}");
        assert_eq!(j.motor_torque_limit()[0], 100.0, "{file}");
        assert_eq!(j.link_damping()[0], 0.01, "{file}");
        // The assumed harmonic-drive-like set of the rig (the paper gives no numbers).
        let friction = MotorFriction {
            coulomb: 2.0,
            static_friction: 3.0,
            stribeck_velocity: 0.05,
            viscous: 1.0,
        };
        assert_eq!(j.friction(), vec![friction], "{file}");
        let stop = EndStop {
            lower: -3.14,
            upper: 0.0,
            stiffness: 10000.0,
            damping: 10.0,
        };
        assert_eq!(j.end_stops(), vec![Some(stop)], "{file}");
        assert_eq!(j.stiffness_inverse().unwrap()[(0, 0)], 1.0 / 500.0);
    }
    let damped = table_i("sea_damped.toml");
    assert!(damped.is_damped());
    assert_eq!(damped.damping_inverse().unwrap()[(0, 0)], 1.0 / 100.0);
    let standard = table_i("sea_standard.toml");
    assert!(!standard.is_damped());
    let e = standard.damping_inverse().unwrap_err();
    assert!(matches!(&e, SeaSpecError::SingularDamping { joints } if joints == &names(&["joint"])));
}

/// Every ```toml block of `docs/sea-spec.md` that starts with `# model joints: a, b`
/// resolves against those joints.
fn doc_examples() -> Vec<(Vec<String>, SeaJoints)> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/sea-spec.md");
    let doc = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut out = Vec::new();
    for block in doc.split("```toml\n").skip(1) {
        let text = block.split("```").next().unwrap_or_default();
        let Some(list) = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("# model joints:"))
        else {
            continue;
        };
        let joints: Vec<String> = list.split(',').map(|s| s.trim().to_owned()).collect();
        let spec = SeaSpec::from_toml_str(text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        let resolved = spec
            .resolve(&joints)
            .unwrap_or_else(|e| panic!("{e}\n{text}"));
        out.push((joints, resolved));
    }
    out
}

#[test]
fn docs_examples_resolve() {
    let examples = doc_examples();
    assert_eq!(examples.len(), 2);
    let (_, rig) = &examples[0];
    assert_eq!(rig, &table_i("sea_damped.toml"));

    let (joints, j) = &examples[1];
    assert_eq!(joints, &names(&["shoulder", "elbow"]));
    let k = DMatrix::from_row_slice(2, 2, &[600.0, -80.0, -80.0, 400.0]);
    assert_eq!(*j.stiffness(), k);
    let d = DMatrix::from_row_slice(2, 2, &[60.0, -8.0, -8.0, 40.0]);
    assert_eq!(*j.damping(), d);
    assert_eq!(j.motor_inertia().diagonal().as_slice(), &[1.2, 0.8]);
    assert_eq!(j.motor_torque_limit().as_slice(), &[120.0, 80.0]);
    assert_eq!(j.link_damping().as_slice(), &[0.02, 0.02]);
    let shoulder = MotorFriction {
        coulomb: 0.4,
        static_friction: 0.4,
        stribeck_velocity: 0.0,
        viscous: 0.05,
    };
    let elbow = MotorFriction {
        viscous: 0.05,
        ..MotorFriction::ZERO
    };
    assert_eq!(j.friction(), vec![shoulder, elbow]);
    let stop = EndStop {
        lower: -2.0,
        upper: 2.0,
        stiffness: 5000.0,
        damping: 5.0,
    };
    assert_eq!(j.end_stops(), vec![None, Some(stop)]);
    assert!((j.damping() * j.damping_inverse().unwrap() - DMatrix::identity(2, 2)).amax() < 1e-12);
}

#[test]
fn defaults_are_applied() {
    let j = resolve(TWO, &["joint1", "joint2"]).unwrap();
    assert_eq!(j.motor_torque_limit().as_slice(), &[100.0, 100.0]);
    assert_eq!(j.link_damping().as_slice(), &[0.01, 0.01]);
    assert_eq!(j.friction(), vec![MotorFriction::ZERO; 2]);
    assert_eq!(j.end_stops(), vec![None, None]);
    assert!(j.is_damped());

    // A joint value wins over the default.
    let text = two_with(J2_STIFFNESS, "stiffness = 800.0\nmotor_torque_limit = 40");
    let j = resolve(&text, &["joint1", "joint2"]).unwrap();
    assert_eq!(j.motor_torque_limit().as_slice(), &[100.0, 40.0]);

    // A joint may be given entirely by defaults (no table of its own).
    let text = "[defaults]\nstiffness = 1\ndamping = 2\nmotor_inertia = 3\nmotor_torque_limit = 4";
    let j = resolve(text, &["a", "b"]).unwrap();
    assert_eq!(*j.stiffness(), DMatrix::identity(2, 2));
    assert_eq!(*j.damping(), DMatrix::identity(2, 2) * 2.0);
}

#[test]
fn nested_defaults_merge_field_by_field() {
    let text = format!(
        "{TWO}
        [defaults.friction]
        coulomb = 1.0
        viscous = 0.5
        [defaults.end_stops]
        stiffness = 10000.0
        damping = 10.0
        lower = -1.0
        [joints.joint1.friction]
        viscous = 0.2
        [joints.joint2.end_stops]
        upper = 0.5
        lower = -0.5
        [joints.joint1.end_stops]
        upper = 0.0
        "
    );
    let j = resolve(&text, &["joint1", "joint2"]).unwrap();
    let f = MotorFriction {
        coulomb: 1.0,
        static_friction: 1.0, // defaults to coulomb
        stribeck_velocity: 0.0,
        viscous: 0.2,
    };
    assert_eq!(j.friction()[0], f);
    assert_eq!(j.friction()[1].viscous, 0.5);
    let stop = |lower, upper| {
        Some(EndStop {
            lower,
            upper,
            stiffness: 10000.0,
            damping: 10.0,
        })
    };
    assert_eq!(j.end_stops(), vec![stop(-1.0, 0.0), stop(-0.5, 0.5)]);
}

#[test]
fn diagonal_is_built_in_model_order() {
    // TOML order joint1, joint2; model order joint2, joint1.
    let j = resolve(TWO, &["joint2", "joint1"]).unwrap();
    assert_eq!(j.joint_names(), names(&["joint2", "joint1"]));
    assert_eq!(
        *j.stiffness(),
        DMatrix::from_row_slice(2, 2, &[800.0, 0.0, 0.0, 500.0])
    );
    assert_eq!(j.damping().diagonal().as_slice(), &[50.0, 100.0]);
    assert_eq!(j.motor_inertia().diagonal().as_slice(), &[0.9, 1.62]);
    assert_eq!(j.joint_index("joint1"), Some(1));
    assert_eq!(j.dof(), 2);
}

#[test]
fn zero_joints_resolve_to_empty() {
    let none: [&str; 0] = [];
    let j = resolve("", &none).unwrap();
    assert_eq!(j.dof(), 0);
    assert_eq!(j.stiffness().shape(), (0, 0));
    assert_eq!(j.damping_inverse().unwrap().shape(), (0, 0));
    assert!(j.is_damped());
}

#[test]
fn integers_are_accepted_as_numbers() {
    let text =
        "[joints.j]\nstiffness = 500\ndamping = 100\nmotor_inertia = 2\nmotor_torque_limit = 100";
    let j = resolve(text, &["j"]).unwrap();
    assert_eq!(j.stiffness()[(0, 0)], 500.0);
}

const K3: &str = "[[300.0, 10.0, 0.0], [10.0, 100.0, 20.0], [0.0, 20.0, 200.0]]";
const D3: &str = "[[3.0, 0.0, 0.5], [0.0, 1.0, 0.0], [0.5, 0.0, 2.0]]";
const B3: &str = "[[3.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 2.0]]";

/// Three joints with full matrices given in the order c, a, b (model order a, b, c).
fn coupled(k: &str, d: &str, b: &str) -> String {
    format!(
        "[defaults]\nmotor_torque_limit = 100.0\n[matrices]\njoints = [\"c\", \"a\", \"b\"]\n\
         stiffness = {k}\ndamping = {d}\nmotor_inertia = {b}\n"
    )
}

#[test]
fn full_matrices_are_placed_in_model_order() {
    let j = resolve(&coupled(K3, D3, B3), &["a", "b", "c"]).unwrap();
    // Spec order c, a, b: (c, a) = 10 lands at model (2, 0); (a, b) = 20 at (0, 1).
    assert_eq!(j.stiffness()[(2, 0)], 10.0);
    assert_eq!(j.stiffness()[(0, 2)], 10.0);
    assert_eq!(j.stiffness()[(0, 1)], 20.0);
    assert_eq!(j.stiffness()[(1, 2)], 0.0);
    assert_eq!(j.stiffness().diagonal().as_slice(), &[100.0, 200.0, 300.0]);
    // (c, b) = 0.5 in D lands at (2, 1).
    assert_eq!(j.damping()[(2, 1)], 0.5);
    assert_eq!(j.damping()[(0, 1)], 0.0);
    assert_eq!(j.motor_inertia().diagonal().as_slice(), &[1.0, 2.0, 3.0]);

    let dinv = j.damping_inverse().unwrap();
    let id = j.damping() * &dinv;
    assert!((id - DMatrix::identity(3, 3)).amax() < 1e-12);
    let kinv = j.stiffness_inverse().unwrap();
    assert!((j.stiffness() * kinv - DMatrix::identity(3, 3)).amax() < 1e-12);
}

#[test]
fn matrix_overrides_per_joint_diagonal() {
    let text = format!(
        "{TWO}
        [matrices]
        joints = [\"joint2\", \"joint1\"]
        stiffness = [[900.0, -5.0], [-5.0, 600.0]]
        "
    );
    let j = resolve(&text, &["joint1", "joint2"]).unwrap();
    assert_eq!(
        *j.stiffness(),
        DMatrix::from_row_slice(2, 2, &[600.0, -5.0, -5.0, 900.0])
    );
    // Not given as a matrix: still the per-joint diagonal.
    assert_eq!(j.damping().diagonal().as_slice(), &[100.0, 50.0]);
}

#[test]
fn nearly_symmetric_matrix_is_symmetrized() {
    let text = r#"
        [defaults]
        motor_torque_limit = 1.0
        damping = 1.0
        motor_inertia = 1.0
        [matrices]
        joints = ["a", "b"]
        stiffness = [[100.0, 1.0], [1.00000000001, 100.0]]
    "#;
    let j = resolve(text, &["a", "b"]).unwrap();
    assert_eq!(j.stiffness()[(0, 1)], j.stiffness()[(1, 0)]);
}

#[test]
fn standard_sea_resolves_but_has_no_damping_inverse() {
    let text = two_with("damping = 50.0", "damping = 0.0");
    let j = resolve(&text, &["joint1", "joint2"]).unwrap();
    assert!(!j.is_damped());
    let e = j.damping_inverse().unwrap_err();
    assert!(
        matches!(&e, SeaSpecError::SingularDamping { joints } if joints == &names(&["joint2"]))
    );
    assert_mentions(&e, &["joint2", "damping"]);
    assert!(!e.to_string().contains("joint1"));
    assert!(j.require_invertible_damping().is_err());
    // K_j⁻¹ is fine (standard-SEA controller (29)).
    let kinv = j.stiffness_inverse().unwrap();
    assert_eq!(kinv.diagonal().as_slice(), &[1.0 / 500.0, 1.0 / 800.0]);
}

#[test]
fn damped_sea_has_exact_diagonal_inverse() {
    let j = resolve(TWO, &["joint1", "joint2"]).unwrap();
    j.require_invertible_damping().unwrap();
    let dinv = j.damping_inverse().unwrap();
    assert_eq!(
        dinv,
        DMatrix::from_row_slice(2, 2, &[1.0 / 100.0, 0.0, 0.0, 1.0 / 50.0])
    );
}

#[test]
fn singular_coupled_damping_names_its_block() {
    let text = r#"
        [defaults]
        motor_torque_limit = 1.0
        stiffness = 1.0
        motor_inertia = 1.0
        [matrices]
        joints = ["a", "b", "c"]
        damping = [[1.0, 1.0, 0.0], [1.0, 1.0, 0.0], [0.0, 0.0, 5.0]]
    "#;
    let j = resolve(text, &["a", "b", "c"]).unwrap();
    let e = j.damping_inverse().unwrap_err();
    assert!(
        matches!(&e, SeaSpecError::SingularDamping { joints } if joints == &names(&["a", "b"]))
    );
    assert_mentions(&e, &["'a'", "'b'", "damping"]);
    assert!(!e.to_string().contains("'c'"));
}

#[test]
fn round_trip() {
    let text = format!(
        "{}
        [joints.a]
        link_damping = 0.01
        [joints.a.friction]
        coulomb = 0.5
        static = 0.8
        stribeck_velocity = 0.05
        viscous = 0.1
        [joints.b.end_stops]
        lower = -1.0
        upper = 0.0
        stiffness = 10000.0
        damping = 10.0
        ",
        coupled(K3, D3, B3)
    );
    let spec = SeaSpec::from_toml_str(&text).unwrap();
    let out = toml::to_string(&spec).unwrap();
    assert!(out.contains("static = 0.8"), "{out}");
    let back = SeaSpec::from_toml_str(&out).unwrap();
    assert_eq!(spec, back);
    let order = ["a", "b", "c"];
    assert_eq!(spec.resolve(&order).unwrap(), back.resolve(&order).unwrap());
    assert_eq!(
        back.resolve(&order).unwrap().friction()[0].static_friction,
        0.8
    );

    let spec = SeaSpec::from_toml_str(TWO).unwrap();
    let back = SeaSpec::from_toml_str(&toml::to_string(&spec).unwrap()).unwrap();
    assert_eq!(spec, back);
}

#[test]
fn resolved_parameter_types_serialize() {
    let f = MotorFriction {
        coulomb: 1.0,
        static_friction: 2.0,
        stribeck_velocity: 0.1,
        viscous: 0.0,
    };
    let text = toml::to_string(&f).unwrap();
    assert!(text.contains("static = 2.0"));
    assert_eq!(toml::from_str::<MotorFriction>(&text).unwrap(), f);
    let s = EndStop {
        lower: -1.0,
        upper: 0.0,
        stiffness: 1e4,
        damping: 10.0,
    };
    assert_eq!(
        toml::from_str::<EndStop>(&toml::to_string(&s).unwrap()).unwrap(),
        s
    );
}

#[test]
fn resolve_accepts_str_slices() {
    let spec = SeaSpec::from_toml_str(TWO).unwrap();
    let j = spec.resolve(&["joint1", "joint2"]).unwrap();
    let v: Vec<&str> = vec!["joint1", "joint2"];
    assert_eq!(spec.resolve(&v).unwrap(), j);
}

// ---- one test per error variant ----

#[test]
fn err_io_names_the_file() {
    let path = Path::new("/nonexistent/dir/sea_missing.toml");
    let e = SeaSpec::from_file(path).unwrap_err();
    assert!(matches!(e, SeaSpecError::Io { .. }));
    assert_mentions(&e, &["sea_missing.toml"]);
    assert_eq!(e.path(), Some(path));
}

#[test]
fn err_parse_names_field_and_line() {
    let text = two_with(J2_STIFFNESS, "stifness = 800.0");
    let e = SeaSpec::from_toml_str(&text).unwrap_err();
    assert!(matches!(&e, SeaSpecError::Parse { path: None, .. }));
    assert_mentions(&e, &["stifness", "line 12"]);

    let e = SeaSpec::from_toml_str("[joints.j.friction]\nstatik = 1.0").unwrap_err();
    assert_mentions(&e, &["statik", "line 2"]);
    let e = SeaSpec::from_toml_str("[matrices]\njoint = []").unwrap_err();
    assert_mentions(&e, &["joint"]);
    let e = SeaSpec::from_toml_str("[joints.j]\nstiffness = \"hard\"").unwrap_err();
    assert_mentions(&e, &["stiffness", "line 2"]);
    let e = SeaSpec::from_toml_str("[joints.j\nstiffness = 1").unwrap_err();
    assert_mentions(&e, &["line 1"]);
}

#[test]
fn err_parse_and_resolution_name_the_file() {
    let dir = std::env::temp_dir().join(format!("sea_spec_test_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "[joints.j]\nstifness = 1.0\n").unwrap();
    let e = SeaSpec::from_file(&bad).unwrap_err();
    assert!(matches!(&e, SeaSpecError::Parse { path: Some(_), .. }));
    assert_mentions(&e, &["bad.toml", "stifness", "line 2"]);

    let good = dir.join("two.toml");
    std::fs::write(&good, TWO).unwrap();
    let spec = SeaSpec::from_file(&good).unwrap();
    assert_eq!(spec.source_path(), Some(good.as_path()));
    assert_eq!(spec, SeaSpec::from_toml_str(TWO).unwrap());
    let e = spec.resolve(&["joint1", "joint3"]).unwrap_err();
    assert!(matches!(&e, SeaSpecError::InFile { .. }));
    assert!(matches!(e.detail(), SeaSpecError::UnknownJoint { .. }));
    assert_mentions(&e, &["two.toml", "joint2"]);
    assert_eq!(e.path(), Some(good.as_path()));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn err_duplicate_model_joint() {
    let e = err(TWO, &["joint1", "joint2", "joint1"]);
    assert!(matches!(e, SeaSpecError::DuplicateModelJoint { .. }));
    assert_mentions(&e, &["joint1"]);
}

#[test]
fn err_unknown_joint() {
    let e = err(TWO, &["joint1", "joint3"]);
    assert!(matches!(&e, SeaSpecError::UnknownJoint { joint, .. } if joint == "joint2"));
    assert_mentions(&e, &["joint2", "joint1", "joint3", "did you mean"]);

    let many: Vec<String> = (0..20).map(|i| format!("other{i}")).collect();
    let spec = SeaSpec::from_toml_str(TWO).unwrap();
    let e = spec.resolve(&many).unwrap_err();
    assert_mentions(&e, &["joint1", "other0", "12 more"]);
}

#[test]
fn err_missing_joints() {
    let text = two_with(J2_STIFFNESS, "");
    let e = err(&text, &["joint1", "joint2"]);
    assert!(matches!(&e, SeaSpecError::MissingJoints { joints, field }
        if joints == &names(&["joint2"]) && field == "stiffness"));
    assert_mentions(&e, &["joint2", "stiffness"]);

    // A model joint without any table is missing everything.
    let e = err(TWO, &["joint1", "joint2", "joint3"]);
    assert_mentions(&e, &["joint3", "stiffness"]);
    assert!(!e.to_string().contains("joint1"));

    // Torque limit is required even with full matrices.
    let text = coupled(K3, D3, B3).replace("motor_torque_limit = 100.0", "");
    let e = err(&text, &["a", "b", "c"]);
    assert_mentions(&e, &["'a', 'b', 'c'", "motor_torque_limit"]);

    // End stops need lower, upper and stiffness.
    let text = format!("{TWO}\n[joints.joint1.end_stops]\nlower = -1.0\nupper = 0.0\n");
    let e = err(&text, &["joint1", "joint2"]);
    assert_mentions(&e, &["joint1", "end_stops.stiffness"]);
}

#[test]
fn err_not_finite() {
    let text = two_with(J2_STIFFNESS, "stiffness = nan");
    let e = err(&text, &["joint1", "joint2"]);
    assert!(matches!(e, SeaSpecError::NotFinite { .. }));
    assert_mentions(&e, &["joint2", "stiffness", "NaN"]);

    let text = format!("{TWO}\n[joints.joint2.friction]\nviscous = inf\n");
    let e = err(&text, &["joint1", "joint2"]);
    assert_mentions(&e, &["joint2", "friction.viscous"]);

    let text = coupled(K3, &D3.replace("[3.0, 0.0, 0.5]", "[3.0, inf, 0.5]"), B3);
    let e = err(&text, &["a", "b", "c"]);
    assert!(matches!(e, SeaSpecError::NotFinite { .. }));
    // Spec row c, column a.
    assert_mentions(&e, &["'c' / 'a'", "matrices.damping[0][1]"]);
}

#[test]
fn err_negative() {
    let text = two_with("damping = 50.0", "damping = -1.0");
    let e = err(&text, &["joint1", "joint2"]);
    assert!(matches!(e, SeaSpecError::Negative { .. }));
    assert_mentions(&e, &["joint2", "damping", "-1"]);

    let text = two_with(J2_STIFFNESS, "stiffness = -800.0");
    let e = err(&text, &["joint1", "joint2"]);
    assert!(matches!(e, SeaSpecError::Negative { .. }));
    assert_mentions(&e, &["joint2", "stiffness"]);

    for (table, field) in [
        ("friction", "coulomb"),
        ("friction", "static"),
        ("friction", "stribeck_velocity"),
        ("friction", "viscous"),
        ("end_stops", "stiffness"),
        ("end_stops", "damping"),
    ] {
        let mut table_text = format!("[joints.joint2.{table}]\n{field} = -2.0\n");
        if table == "end_stops" {
            table_text.push_str("lower = -1.0\nupper = 0.0\n");
            if field != "stiffness" {
                table_text.push_str("stiffness = 1.0\n");
            }
        }
        let e = err(&format!("{TWO}\n{table_text}"), &["joint1", "joint2"]);
        assert!(matches!(e, SeaSpecError::Negative { .. }), "{e}");
        assert_mentions(&e, &["joint2", &format!("{table}.{field}")]);
    }
}

#[test]
fn err_non_positive() {
    let text = two_with("motor_inertia = 0.9", "motor_inertia = 0.0");
    let e = err(&text, &["joint1", "joint2"]);
    assert!(matches!(e, SeaSpecError::NonPositive { .. }));
    assert_mentions(&e, &["joint2", "motor_inertia"]);

    let text = two_with(J2_STIFFNESS, "stiffness = 800.0\nmotor_torque_limit = 0");
    let e = err(&text, &["joint1", "joint2"]);
    assert!(matches!(e, SeaSpecError::NonPositive { .. }));
    assert_mentions(&e, &["joint2", "motor_torque_limit"]);

    let text = two_with(J2_STIFFNESS, "stiffness = 800.0\nmotor_torque_limit = -5");
    let e = err(&text, &["joint1", "joint2"]);
    assert!(matches!(e, SeaSpecError::NonPositive { .. }));

    let text = two_with(J2_STIFFNESS, "stiffness = 0.0");
    let e = err(&text, &["joint1", "joint2"]);
    assert!(matches!(e, SeaSpecError::NonPositive { .. }));
    assert_mentions(&e, &["joint2", "stiffness"]);
}

#[test]
fn err_invalid_friction() {
    let text = format!("{TWO}\n[joints.joint2.friction]\ncoulomb = 2.0\nstatic = 1.0\n");
    let e = err(&text, &["joint1", "joint2"]);
    assert!(matches!(e, SeaSpecError::InvalidFriction { .. }));
    assert_mentions(&e, &["joint2", "friction.static", "friction.coulomb"]);

    let text = format!("{TWO}\n[joints.joint2.friction]\ncoulomb = 1.0\nstatic = 2.0\n");
    let e = err(&text, &["joint1", "joint2"]);
    assert!(matches!(e, SeaSpecError::InvalidFriction { .. }));
    assert_mentions(&e, &["joint2", "friction.stribeck_velocity"]);

    // Coulomb alone is fine: static defaults to coulomb.
    let text = format!("{TWO}\n[joints.joint2.friction]\ncoulomb = 1.0\n");
    let j = resolve(&text, &["joint1", "joint2"]).unwrap();
    assert_eq!(j.friction()[1].static_friction, 1.0);
}

#[test]
fn err_invalid_end_stop() {
    let text =
        format!("{TWO}\n[joints.joint2.end_stops]\nlower = 0.5\nupper = 0.5\nstiffness = 1e4\n");
    let e = err(&text, &["joint1", "joint2"]);
    assert!(matches!(e, SeaSpecError::InvalidEndStop { .. }));
    assert_mentions(&e, &["joint2", "end_stops.lower", "end_stops.upper"]);
}

#[test]
fn err_matrix_shape() {
    let k = K3.replace("[0.0, 20.0, 200.0]]", "[0.0, 20.0]]");
    let e = err(&coupled(&k, D3, B3), &["a", "b", "c"]);
    assert!(matches!(
        &e,
        SeaSpecError::MatrixShape {
            expected: (3, 3),
            got: (3, 2),
            ..
        }
    ));
    assert_mentions(&e, &["matrices.stiffness", "3×3", "3×2"]);

    let b = "[[3.0, 0.0, 0.0], [0.0, 1.0, 0.0]]";
    let e = err(&coupled(K3, D3, b), &["a", "b", "c"]);
    assert!(
        matches!(&e, SeaSpecError::MatrixShape { got: (2, 3), .. }),
        "{e}"
    );
    assert_mentions(&e, &["matrices.motor_inertia"]);
}

#[test]
fn err_matrix_joints() {
    let cases = [
        (r#"["c", "a", "x"]"#, &["'x'", "not a movable joint"][..]),
        (r#"["c", "a", "a"]"#, &["'a'", "more than once"][..]),
        (r#"["c", "a"]"#, &["missing 'b'"][..]),
    ];
    for (list, words) in cases {
        let text = coupled(K3, D3, B3).replace(r#"["c", "a", "b"]"#, list);
        let e = err(&text, &["a", "b", "c"]);
        assert!(matches!(e, SeaSpecError::MatrixJoints { .. }), "{e}");
        assert_mentions(&e, words);
        assert_mentions(&e, &["matrices.joints"]);
    }
}

#[test]
fn err_not_symmetric_positive_definite() {
    // Not symmetric: spec (c, a) = 10 but (a, c) = 11.
    let k = K3.replace("[10.0, 100.0, 20.0]", "[11.0, 100.0, 20.0]");
    let e = err(&coupled(&k, D3, B3), &["a", "b", "c"]);
    assert!(
        matches!(&e, SeaSpecError::NotSymmetricPositiveDefinite { field, .. } if field == "stiffness")
    );
    assert_mentions(&e, &["stiffness", "'a'", "'c'", "not symmetric"]);

    // Symmetric but indefinite B block over a, b (spec rows a, b).
    let b = "[[3.0, 0.0, 0.0], [0.0, 1.0, 5.0], [0.0, 5.0, 2.0]]";
    let e = err(&coupled(K3, D3, b), &["a", "b", "c"]);
    assert!(
        matches!(&e, SeaSpecError::NotSymmetricPositiveDefinite { field, joints, .. }
        if field == "motor_inertia" && joints == &names(&["a", "b"]))
    );
    assert_mentions(&e, &["motor_inertia", "'a', 'b'", "positive definite"]);

    // Damping must be positive semi-definite: block c, b (spec rows c, b).
    let d = "[[3.0, 0.0, 0.5], [0.0, 1.0, 0.0], [0.5, 0.0, -2.0]]";
    let e = err(&coupled(K3, d, B3), &["a", "b", "c"]);
    assert!(
        matches!(&e, SeaSpecError::NotSymmetricPositiveDefinite { field, joints, .. }
        if field == "damping" && joints == &names(&["b", "c"]))
    );
    assert_mentions(&e, &["damping", "'b', 'c'", "semi-definite"]);

    // Semi-definite (singular) damping is accepted at resolution: c has no damper.
    let d = "[[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 2.0]]";
    let j = resolve(&coupled(K3, d, B3), &["a", "b", "c"]).unwrap();
    let e = j.damping_inverse().unwrap_err();
    assert!(matches!(&e, SeaSpecError::SingularDamping { joints } if joints == &names(&["c"])));
}

#[test]
fn err_singular_damping() {
    let text =
        two_with("damping = 100.0", "damping = 0.0").replace("damping = 50.0", "damping = 0");
    let j = resolve(&text, &["joint1", "joint2"]).unwrap();
    let e = j.damping_inverse().unwrap_err();
    assert_mentions(&e, &["'joint1', 'joint2'", "damping", "(20)", "(29)"]);
}
