//! The `sea` command end to end: output shape, agreement with the Pinocchio fixtures, and
//! errors that name the culprit.

use crate::common::sea;
use serde_json::Value;

/// A JSON fixture of the repository.
fn fixture(path: &str) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Numbers as the comma-separated list the commands take, at full precision.
fn csv(values: &[f64]) -> String {
    values
        .iter()
        .map(|x| format!("{x:e}"))
        .collect::<Vec<_>>()
        .join(",")
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// `sea dynamics` at a fixture state prints what Pinocchio computed there (the xArm7 has
/// the same joint order in both, checked through `joint_names`).
#[test]
fn dynamics_matches_pinocchio_fixture() {
    let fixture = fixture("tests/fixtures/pinocchio/xarm7.json");
    let state = &fixture["states"][2];
    let arg = |key: &str| csv(&numbers(&state[key]));
    let (ok, out, err) = sea(&[
        "dynamics",
        "robots/published/xarm7/xarm7.urdf",
        "--q",
        &arg("q"),
        "--v",
        &arg("v"),
        "--a",
        &arg("a"),
    ]);
    assert!(ok, "{err}");
    let json: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(json["joint_names"], fixture["joint_names"]);
    for (ours, theirs) in [
        ("tau", "tau"),
        ("gravity", "gravity"),
        ("nonlinear_effects", "nle"),
    ] {
        for (a, b) in numbers(&json[ours]).iter().zip(numbers(&state[theirs])) {
            assert!(
                (a - b).abs() <= 1e-9 * b.abs().max(1.0),
                "{ours}: {a} vs {b}"
            );
        }
    }
    for key in ["mass_matrix", "coriolis_matrix"] {
        let rows = json[key].as_array().unwrap();
        assert_eq!(rows.len(), 7);
        for (r, row) in rows.iter().enumerate() {
            for (a, b) in numbers(row).iter().zip(numbers(&state[key][r])) {
                assert!(
                    (a - b).abs() <= 1e-9 * b.abs().max(1.0),
                    "{key}[{r}]: {a} vs {b}"
                );
            }
        }
    }
}

/// Vectors not given are zeros: with q = v = a = 0, τ equals g(0).
#[test]
fn dynamics_defaults_to_zeros() {
    let (ok, out, err) = sea(&["dynamics", "robots/published/ur5/ur5.urdf"]);
    assert!(ok, "{err}");
    let json: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(numbers(&json["q"]), vec![0.0; 6]);
    for (t, g) in numbers(&json["tau"]).iter().zip(numbers(&json["gravity"])) {
        assert!(
            (t - g).abs() <= 1e-9 * g.abs().max(1.0),
            "tau {t} vs gravity {g}"
        );
    }
}

#[test]
fn dynamics_rejects_bad_vectors_naming_them() {
    let urdf = "robots/published/xarm7/xarm7.urdf";
    let (ok, _, err) = sea(&["dynamics", urdf, "--v", "1,2,3"]);
    assert!(
        !ok && err.contains("--v") && err.contains("7 coordinates") && err.contains("joint1"),
        "{err}"
    );
    let (ok, _, err) = sea(&["dynamics", urdf, "--a", "0,0,0,zero,0,0,0"]);
    assert!(
        !ok && err.contains("--a") && err.contains("'zero'"),
        "{err}"
    );
    let (ok, _, err) = sea(&["dynamics", urdf, "--q", "0,0,0,NaN,0,0,0"]);
    assert!(
        !ok && err.contains("--q") && err.contains("entry 4"),
        "{err}"
    );
}

#[test]
fn dynamics_names_a_bad_urdf() {
    let (ok, _, err) = sea(&["dynamics", "does/not/exist.urdf"]);
    assert!(!ok && err.contains("does/not/exist.urdf"), "{err}");
    // The Allegro fingertips break the triangle inequality: loaded with one warning per
    // link on stderr (once), refused with --strict naming the link; the old flag is
    // accepted as the default it now is.
    let allegro = "robots/published/allegro/allegro.urdf";
    let (ok, _, err) = sea(&["dynamics", allegro]);
    assert!(ok, "{err}");
    assert_eq!(err.matches("warning:").count(), 4, "{err}");
    assert_eq!(err.matches("'link_3.0'").count(), 1, "{err}");
    assert!(
        err.contains("triangle inequality") && err.contains(allegro),
        "{err}"
    );
    let (ok, _, err) = sea(&["dynamics", allegro, "--strict"]);
    assert!(
        !ok && err.contains("link_3.0") && err.contains("triangle"),
        "{err}"
    );
    let (ok, _, err) = sea(&["dynamics", allegro, "--allow-nonphysical-inertia"]);
    assert!(ok, "{err}");
}

/// A result that overflows (a joint origin of 1e308) is an error naming the quantity,
/// never a JSON null with exit status 0.
#[test]
fn dynamics_refuses_non_finite_results() {
    let dir = std::env::temp_dir().join(format!("sea-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("far.urdf");
    std::fs::write(
        &path,
        r#"<robot name="far"><link name="base"/><link name="a"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link><joint name="j" type="revolute"><parent link="base"/><child link="a"/><origin xyz="1e308 1e308 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#,
    )
    .unwrap();
    let (ok, out, err) = sea(&["dynamics", path.to_str().unwrap()]);
    std::fs::remove_dir_all(&dir).ok();
    assert!(!ok && out.is_empty(), "{out}");
    assert!(err.contains("is inf") || err.contains("is NaN"), "{err}");
    assert!(
        err.contains("tau[0]") || err.contains("gravity[0]"),
        "{err}"
    );
}

/// `sea dynamics --floating`: Pinocchio's free-flyer layout (`--q` with nq = nv + 1
/// numbers, the base first), checked against the committed free-flyer fixture of Solo-12;
/// a non-unit quaternion is normalised, a zero one refused, a wrong count names the base
/// coordinates.
#[test]
fn dynamics_floating_matches_the_free_flyer_fixture() {
    let fixture = fixture("tests/fixtures/pinocchio/floating/solo12.json");
    let state = &fixture["states"][1];
    let mut q = numbers(&state["q"]);
    q[3..7].iter_mut().for_each(|x| *x *= 2.0);
    let urdf = "robots/published/solo12/solo12.urdf";
    // Twice the quaternion: normalised to the same rotation.
    let (ok, out, err) = sea(&[
        "dynamics",
        urdf,
        "--floating",
        "--q",
        &csv(&q),
        "--v",
        &csv(&numbers(&state["v"])),
        "--a",
        &csv(&numbers(&state["a"])),
    ]);
    assert!(ok, "{err}");
    let json: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(json["root_joint"], "free_flyer");
    assert_eq!(numbers(&json["q"]).len(), 19);
    // solo12's joints are in Pinocchio's order, after the base.
    let ours = numbers(&json["tau"]);
    let theirs = numbers(&state["tau"]);
    let scale = theirs.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    for (a, b) in ours.iter().zip(&theirs) {
        assert!((a - b).abs() <= 1e-9 * scale, "tau {a} vs {b}");
    }
    let zero_quaternion = "0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0";
    let (ok, _, err) = sea(&["dynamics", urdf, "--floating", "--q", zero_quaternion]);
    assert!(!ok && err.contains("quaternion"), "{err}");
    let (ok, _, err) = sea(&["dynamics", urdf, "--floating", "--q", "0,0,0,1"]);
    assert!(
        !ok && err.contains("19 coordinates") && err.contains("qw"),
        "{err}"
    );
}

/// `sea bench --floating` times the algorithms with a free-flyer root (nq = nv + 1).
#[test]
fn bench_floating_times_the_algorithms() {
    let (ok, out, err) = sea(&[
        "bench",
        "robots/published/anymal_c/anymal_c.urdf",
        "--floating",
        "--iters",
        "20",
    ]);
    assert!(ok, "{err}");
    let json: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(
        (json["nq"].as_u64(), json["nv"].as_u64()),
        (Some(19), Some(18))
    );
    for key in [
        "rnea_ns",
        "crba_ns",
        "gravity_ns",
        "nle_ns",
        "coriolis_ns",
        "aba_ns",
        "fk_ns",
        "jacobians_ns",
    ] {
        let t = json[key]
            .as_f64()
            .unwrap_or_else(|| panic!("{key} missing"));
        assert!(t > 0.0 && t.is_finite(), "{key} = {t}");
    }
}

/// `sea bench` prints every key the issue names, each a positive time.
#[test]
fn bench_prints_every_key() {
    let (ok, out, err) = sea(&[
        "bench",
        "robots/published/xarm7/xarm7.urdf",
        "--iters",
        "20",
    ]);
    assert!(ok, "{err}");
    let json: Value = serde_json::from_str(&out).unwrap();
    for key in [
        "rnea_ns",
        "crba_ns",
        "gravity_ns",
        "nle_ns",
        "coriolis_ns",
        "aba_ns",
        "fk_ns",
        "jacobians_ns",
        "control_cycle_ns",
        "control_cycle_null_space_ns",
        "control_cycle_joint_ns",
        "sim_step_reduced_ns",
        "sim_step_rapier_ns",
    ] {
        let t = json[key]
            .as_f64()
            .unwrap_or_else(|| panic!("{key} missing"));
        assert!(t > 0.0 && t.is_finite(), "{key} = {t}");
    }
    // simulated time per wall time: 100 µs per physics step + a tenth of a control cycle
    for (key, control) in [
        ("real_time_factor_reduced", "control_cycle_ns"),
        ("real_time_factor_reduced_joint", "control_cycle_joint_ns"),
    ] {
        let ns =
            json["sim_step_reduced_ns"].as_f64().unwrap() + json[control].as_f64().unwrap() / 10.0;
        let factor = json[key]
            .as_f64()
            .unwrap_or_else(|| panic!("{key} missing"));
        assert!(
            (factor - 1e5 / ns).abs() <= 1e-9 * factor,
            "{key} = {factor}, expected {}",
            1e5 / ns
        );
    }
}

/// `sea bench` with a part that fails reports it as an error entry for its key and still
/// prints every other figure: a spec with coupled springs (an off-diagonal K_j entry), which
/// the rapier backend refuses (it needs diagonal matrices) and the reduced backend steps.
#[test]
fn bench_reports_a_failing_part_and_prints_the_rest() {
    let dir = std::env::temp_dir().join(format!("sea-bench-errors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let spec = dir.join("coupled.toml");
    let mut toml = String::from(
        "[defaults]\nstiffness = 1000.0\ndamping = 10.0\nmotor_inertia = 0.5\n\
         motor_torque_limit = 50.0\n[matrices]\n",
    );
    let names: Vec<String> = (1..=7).map(|i| format!("\"joint{i}\"")).collect();
    toml += &format!("joints = [{}]\nstiffness = [\n", names.join(", "));
    for r in 0..7 {
        let row: Vec<String> = (0..7)
            .map(|c| match (r, c) {
                _ if r == c => "1000.0".to_string(),
                (0, 1) | (1, 0) => "100.0".to_string(),
                _ => "0.0".to_string(),
            })
            .collect();
        toml += &format!("  [{}],\n", row.join(", "));
    }
    toml += "]\n";
    std::fs::write(&spec, toml).unwrap();
    let (ok, out, err) = sea(&[
        "bench",
        "robots/published/xarm7/xarm7.urdf",
        "--iters",
        "20",
        "--sea",
        spec.to_str().unwrap(),
    ]);
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(ok, "{err}");
    let json: Value = serde_json::from_str(&out).unwrap();
    for key in ["rnea_ns", "control_cycle_ns", "sim_step_reduced_ns"] {
        assert!(json[key].as_f64().is_some_and(|t| t > 0.0), "{key}: {out}");
    }
    // (the xArm7 ships without its meshes: no contact case, so no `*_contact_ns` keys)
    let key = "sim_step_rapier_ns";
    assert!(json.get(key).is_none(), "{key}: {out}");
    let message = json["errors"][key].as_str().unwrap_or_default();
    assert!(
        message.contains("joint1") && message.contains("joint2"),
        "{key}: {out}"
    );
    assert!(err.contains(key), "{err}");
    assert_eq!(
        json["errors"].as_object().map(|e| e.len()),
        Some(1),
        "{out}"
    );
}

/// `sea bench --mujoco PYTHON` with an interpreter that cannot run fails naming it, before
/// any timing (the MuJoCo reference itself is optional and not needed by the tests).
#[test]
fn bench_names_a_missing_mujoco_interpreter() {
    let (ok, _, err) = sea(&[
        "bench",
        "robots/sea_1dof/sea_1dof.urdf",
        "--mujoco",
        "/nonexistent/python",
    ]);
    assert!(!ok);
    assert!(
        err.contains("cannot run the MuJoCo reference '/nonexistent/python'"),
        "{err}"
    );
}

/// `sea check` on the iiwa14 arm: the summary's numbers are the spec's, and the two-mass
/// frequency is √(K (1/B + 1/M_jj)) / 2π with M_jj from `sea dynamics`' mass matrix at the
/// same q — an independent evaluation of the same formula from the two commands' outputs.
#[test]
fn check_summarises_robot_and_sea_spec() {
    let urdf = "robots/iiwa14/iiwa14.urdf";
    let q = "0,0.4,0,-1.6,0,1.15,0";
    let (ok, out, err) = sea(&[
        "check",
        urdf,
        "--sea",
        "robots/iiwa14/sea_damped.toml",
        "--q",
        q,
    ]);
    assert!(ok, "{err}");
    let json: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(json["coordinates"], 7);
    assert!((json["total_mass"].as_f64().unwrap() - 25.91).abs() < 1e-9);
    let (ok, dynamics, err) = sea(&["dynamics", urdf, "--q", q]);
    assert!(ok, "{err}");
    let m: Value = serde_json::from_str(&dynamics).unwrap();
    let joints = json["sea"]["joints"].as_array().unwrap();
    assert_eq!(joints.len(), 7);
    for (i, j) in joints.iter().enumerate() {
        let (k, d, b) = (
            j["stiffness"].as_f64().unwrap(),
            j["damping"].as_f64().unwrap(),
            j["motor_inertia"].as_f64().unwrap(),
        );
        let mjj = m["mass_matrix"][i][i].as_f64().unwrap();
        let f = (k * (1.0 / b + 1.0 / mjj)).sqrt() / (2.0 * std::f64::consts::PI);
        let got = j["two_mass"]["frequency_hz"].as_f64().unwrap();
        assert!((got - f).abs() < 1e-9 * f, "joint {i}: {got} vs {f}");
        let zeta_locked = d / (2.0 * (k * b).sqrt());
        let got = j["link_locked"]["damping_ratio"].as_f64().unwrap();
        assert!((got - zeta_locked).abs() < 1e-12, "joint {i}");
    }
    assert_eq!(joints[0]["joint"], "joint_a1");
    assert_eq!(joints[0]["stiffness"], 3000.0);
    assert_eq!(json["sea"]["damped"], true);
    // iiwa14.urdf: a cylinder per link (base and links 1–7), the probe's stick and sphere
    let collision = &json["collision"];
    assert_eq!(collision["shapes"].as_array().unwrap().len(), 10);
    assert_eq!(collision["shapes"][9]["geometry"]["kind"], "sphere");
    assert_eq!(collision["skipped_meshes"].as_array().unwrap().len(), 0);
}

/// `sea check --floating` on ANYmal C. Its trunk becomes a body of its own: `total_mass` is
/// every `<mass>` of the URDF summed (read here from the file, not through our loader),
/// the fixed-base total plus `base.mass`. The joints and the SEA spec stay the 12 actuated
/// ones with their own bodies' masses. Each joint's M_jj at a turned and moved base equals
/// the fixed-base robot's at the same joint positions (the joint block of the mass matrix
/// is the kinetic energy with the base held, whatever its pose), so the two-mass
/// frequencies agree to rounding; reading a base entry instead (the index off by six)
/// would give the trunk's 26 kg. A `--q` with the joints' numbers only is refused, naming
/// the 19 coordinates it needs.
#[test]
fn check_handles_a_floating_base() {
    let urdf = "robots/published/anymal_c/anymal_c.urdf";
    let spec = "robots/anymal_c/sea_damped.toml";
    let joints_q = "0.1,0.4,-0.8,0,-0.4,0.8,-0.1,0.3,-0.9,0,-0.5,0.7";
    // base at (0.3, -0.2, 0.5), turned by a unit quaternion (x y z w)
    let (x, y, z, w) = (0.1, -0.2, 0.3, (1.0f64 - 0.01 - 0.04 - 0.09).sqrt());
    let floating_q = format!("0.3,-0.2,0.5,{x},{y},{z},{w},{joints_q}");
    let run = |args: &[&str]| -> Value {
        let (ok, out, err) = sea(args);
        assert!(ok, "{err}");
        serde_json::from_str(&out).unwrap()
    };
    let floating = run(&[
        "check",
        urdf,
        "--floating",
        "--sea",
        spec,
        "--q",
        &floating_q,
    ]);
    let fixed = run(&["check", urdf, "--sea", spec, "--q", joints_q]);
    let text = std::fs::read_to_string(urdf).unwrap();
    let urdf_mass: f64 = text
        .split("<mass value=\"")
        .skip(1)
        .map(|rest| rest.split('"').next().unwrap().parse::<f64>().unwrap())
        .sum();
    let total = floating["total_mass"].as_f64().unwrap();
    let base = floating["base"]["mass"].as_f64().unwrap();
    assert!((total - urdf_mass).abs() < 1e-9, "{total} vs {urdf_mass}");
    assert!((fixed["total_mass"].as_f64().unwrap() + base - total).abs() < 1e-9);
    assert_eq!(floating["floating"], true);
    assert_eq!(floating["base"]["link"], "base");
    assert_eq!(floating["coordinates"], 18);
    assert_eq!(floating["joints"], fixed["joints"]);
    let (a, b) = (
        floating["sea"]["joints"].as_array().unwrap(),
        fixed["sea"]["joints"].as_array().unwrap(),
    );
    assert_eq!(a.len(), 12);
    for (f, g) in a.iter().zip(b) {
        assert_eq!(f["joint"], g["joint"]);
        for (x, y) in [
            (&f["link_inertia_at_q0"], &g["link_inertia_at_q0"]),
            (
                &f["two_mass"]["frequency_hz"],
                &g["two_mass"]["frequency_hz"],
            ),
        ] {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!((x - y).abs() < 1e-12 * y, "{}: {x} vs {y}", f["joint"]);
        }
    }
    let (ok, _, err) = sea(&["check", urdf, "--floating", "--sea", spec, "--q", joints_q]);
    assert!(!ok && err.contains("19 coordinates"), "{err}");
}

/// `sea check` on the published xArm7, whose URDF names eight `package://` meshes that are
/// not shipped: each is listed as skipped with its link and the directories searched.
#[test]
fn check_lists_the_meshes_it_cannot_find() {
    let (ok, out, err) = sea(&["check", "robots/published/xarm7/xarm7.urdf"]);
    assert!(ok, "{err}");
    let json: Value = serde_json::from_str(&out).unwrap();
    let skipped = json["collision"]["skipped_meshes"].as_array().unwrap();
    assert_eq!(skipped.len(), 8, "{skipped:?}");
    assert_eq!(skipped[0]["link"], "link_base");
    let reason = skipped[0]["reason"].as_str().unwrap();
    assert!(
        reason.contains("not found") && reason.contains("robots/published/xarm7"),
        "{reason}"
    );
}

/// Bad input: a spec naming a joint the URDF lacks, a spec with a negative stiffness, a
/// missing URDF, and collision cylinders with a negative, zero or absurd (1e308 m) size each
/// exit non-zero with the culprit in the message.
#[test]
fn check_names_the_culprit() {
    let dir = std::env::temp_dir().join(format!("sea-check-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let spec = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_string_lossy().into_owned()
    };
    let base = "[defaults]\nstiffness = 100.0\ndamping = 1.0\nmotor_inertia = 1.0\nmotor_torque_limit = 10.0\n";
    let unknown = spec(
        "unknown.toml",
        &format!("{base}[joints.elbow_typo]\nstiffness = 5.0\n"),
    );
    let negative = spec(
        "negative.toml",
        &format!("{base}[joints.joint_a4]\nstiffness = -5.0\n"),
    );
    let urdf = "robots/iiwa14/iiwa14.urdf";
    let iiwa = std::fs::read_to_string(urdf).unwrap();
    let original = "<cylinder radius=\"0.09\" length=\"0.15\"/>";
    assert!(iiwa.contains(original));
    let with_cylinder = |name: &str, radius: &str, length: &str| {
        let cylinder = format!("<cylinder radius=\"{radius}\" length=\"{length}\"/>");
        spec(name, &iiwa.replacen(original, &cylinder, 1))
    };
    let (negative_radius, zero_length, huge_radius) = (
        with_cylinder("negative.urdf", "-0.09", "0.15"),
        with_cylinder("zero.urdf", "0.09", "0"),
        with_cylinder("huge.urdf", "1e308", "0.15"),
    );
    for (args, culprit) in [
        (vec!["check", urdf, "--sea", unknown.as_str()], "elbow_typo"),
        (vec!["check", urdf, "--sea", negative.as_str()], "joint_a4"),
        (vec!["check", "robots/iiwa14/missing.urdf"], "missing.urdf"),
        (
            vec!["check", negative_radius.as_str()],
            "collision cylinder radius of link",
        ),
        (
            vec!["check", zero_length.as_str()],
            "collision cylinder length of link",
        ),
        (
            vec!["check", huge_radius.as_str()],
            "collision cylinder radius of link",
        ),
    ] {
        let (ok, _, err) = sea(&args);
        assert!(!ok, "{args:?} succeeded");
        assert!(err.contains(culprit), "{args:?}: {err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// `sea check` lists the load warnings (not on stderr: they are its output) and the mimic
/// joints: Panda's second finger mimics the first; the Allegro fingertips' inertias break
/// the triangle inequality.
#[test]
fn check_lists_warnings_and_mimic_joints() {
    let (ok, out, err) = sea(&["check", "robots/published/panda/panda.urdf"]);
    assert!(ok, "{err}");
    let json: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(
        json["mimic_joints"],
        serde_json::json!(["panda_finger_joint2"])
    );
    let finger = json["joints"]
        .as_array()
        .unwrap()
        .iter()
        .find(|j| j["name"] == "panda_finger_joint2")
        .unwrap();
    assert_eq!(finger["mimic"]["joint"], "panda_finger_joint1");
    let (ok, out, err) = sea(&["check", "robots/published/allegro/allegro.urdf"]);
    assert!(ok, "{err}");
    assert!(!err.contains("warning"), "{err}");
    let json: Value = serde_json::from_str(&out).unwrap();
    let warnings: Vec<&str> = json["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_str().unwrap())
        .collect();
    assert_eq!(warnings.len(), 4, "{warnings:?}");
    assert!(warnings
        .iter()
        .any(|w| w.contains("link_15.0") && w.contains("triangle")));
}

/// `sea sweep` takes its axes in the order given on the command line, whichever option
/// (`--set` or `--log`) each is: the first is results.csv's first parameter column (and the
/// heat maps' horizontal axis). Checked by reading the header the command wrote, both ways.
#[test]
fn sweep_axes_keep_the_command_line_order() {
    let scenario = "examples/scenarios/paper_1dof/collision_damped.toml";
    let (set, log) = (
        "robot.damping_per_stiffness=0.1,0.2",
        "control.torque_loop.observer=100:1000:2",
    );
    for (first, second, header) in [
        (
            "--log",
            "--set",
            "control.torque_loop.observer,robot.damping_per_stiffness,",
        ),
        (
            "--set",
            "--log",
            "robot.damping_per_stiffness,control.torque_loop.observer,",
        ),
    ] {
        let out = std::env::temp_dir().join(format!("sea-cli-axes{first}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        let value = |option| if option == "--set" { set } else { log };
        let (ok, _, err) = sea(&[
            "sweep",
            scenario,
            first,
            value(first),
            second,
            value(second),
            "--workers",
            "1",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(ok, "{err}");
        let results = std::fs::read_to_string(out.join("results.csv")).unwrap();
        assert!(results.starts_with(header), "{first} first: {results}");
        std::fs::remove_dir_all(&out).unwrap();
    }
}

/// `sea analyze` on the damped rig's collision scenario (joint compliance (31)): writes
/// analysis.json with the torque loop's per-joint summary, the impedance and the D_j
/// study, and the four figures of the joint; an open-loop scenario is refused naming
/// control.mode, and nothing is written for it.
#[test]
fn analyze_writes_the_analysis_and_refuses_an_open_loop() {
    let dir = std::env::temp_dir().join(format!("sea-cli-analyze-{}", std::process::id()));
    let out = dir.to_str().unwrap();
    let (ok, stdout, stderr) = sea(&[
        "analyze",
        "examples/scenarios/collision_1dof_damped.toml",
        "--out",
        out,
        "--link",
        "blocked",
    ]);
    assert!(ok, "{stderr}");
    let summary: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(summary["torque_loop"], "damped_dob");
    assert_eq!(summary["stable"], true);
    let analysis = fixture(dir.join("analysis.json").to_str().unwrap());
    let joint = &analysis["torque_loop"]["joints"][0];
    assert_eq!(joint["joint"], "joint");
    assert!(joint["observer_gain"]["largest_stable"].as_f64().unwrap() > 1000.0);
    assert!(analysis["impedance"][0]["passivity"]["min_real_part"].is_number());
    assert_eq!(analysis["damping_study"].as_array().unwrap().len(), 5);
    for figure in [
        "bode_joint.png",
        "loop_joint.png",
        "noise_joint.png",
        "impedance_joint.png",
    ] {
        assert!(dir.join(figure).is_file(), "{figure}");
    }
    let refused = std::env::temp_dir().join(format!("sea-cli-analyze-open-{}", std::process::id()));
    let (ok, _, stderr) = sea(&[
        "analyze",
        "examples/scenarios/open_loop_1dof_chirp.toml",
        "--out",
        refused.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(stderr.contains("control.mode"), "{stderr}");
    assert!(!refused.join("analysis.json").exists());
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&refused);
}
