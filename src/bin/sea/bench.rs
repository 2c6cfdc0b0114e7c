//! `sea bench URDF [--floating [--stance Q]] [--iters N] [--pinocchio BIN] [--mujoco PYTHON] [--sea SPEC]`
//!
//! With `--floating` the robot gets a free-flyer root: the rigid-body algorithms are timed
//! (against Pinocchio's `JointModelFreeFlyer`, `bench --floating`, with `--pinocchio`),
//! and the reduced backend's physics step of the robot standing on a ground plane in the
//! posture `--stance` (`sim_step_floating_contact_ns`, [`sea::timing::StandingCase`];
//! the controllers are fixed-base and not timed), with `--mujoco` against MuJoCo's step of
//! the same stand.

use crate::UrdfArgs;
use serde_json::{json, Map, Value};
use std::error::Error;
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::Command;

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    urdf: UrdfArgs,
    /// A free-flyer root joint: the rigid-body algorithms and the standing step (module doc).
    #[arg(long)]
    floating: bool,
    /// Calls per timed batch (25 batches; the median is reported).
    #[arg(long, default_value_t = 20000)]
    iters: usize,
    /// The Pinocchio reference binary built by tools/pinocchio-bench/build.sh: when
    /// given, it is run on the same URDF in the same run, and the ratios ours / Pinocchio's
    /// are reported under "ratio".
    #[arg(long)]
    pinocchio: Option<PathBuf>,
    /// A Python interpreter with the `mujoco` package (see tools/requirements-mujoco.txt):
    /// when given, tools/mujoco_reference.py times MuJoCo's step on its model of the same
    /// robot in the same run (the rig model for robots/sea_1dof/sea_1dof.urdf, the arm for
    /// robots/published/xarm7/xarm7.urdf; any other URDF is an error), adding the
    /// `mujoco_*_ns` keys and `ratio_*_vs_mujoco` (our physics step with the controller
    /// amortized, over MuJoCo's step). With `--floating`, any URDF: MuJoCo's step of the
    /// robot with a free joint in the same stand (`mujoco_floating*_step_ns`,
    /// `ratio_floating_contact_vs_mujoco*`).
    #[arg(long, value_name = "PYTHON")]
    mujoco: Option<PathBuf>,
    /// With `--floating`: the joint posture the robot stands in for
    /// `sim_step_floating_contact_ns`, one position per joint in the model's joint order
    /// (comma-separated, radians); by default the neutral configuration (all zero).
    #[arg(
        long,
        value_name = "Q",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    stance: Option<Vec<f64>>,
    /// SEA spec (TOML) of the robot's joints for `control_cycle*_ns` and `sim_step_*_ns`;
    /// by default one scaled to the link inertias (see `sea::timing::default_sea_spec`).
    #[arg(long, value_name = "SPEC")]
    sea: Option<PathBuf>,
}

/// Pinocchio's bench prints "name value" lines; map its names onto our keys.
fn run_pinocchio(
    bin: &PathBuf,
    urdf: &PathBuf,
    iters: usize,
    floating: bool,
) -> Result<Map<String, Value>, Box<dyn Error>> {
    let out = Command::new(bin)
        .arg(urdf)
        .arg(iters.to_string())
        .args(floating.then_some("--floating"))
        .output()
        .map_err(|e| format!("cannot run the Pinocchio bench '{}': {e}", bin.display()))?;
    if !out.status.success() {
        return Err(format!(
            "the Pinocchio bench '{}' failed: {}",
            bin.display(),
            String::from_utf8_lossy(&out.stderr)
        )
        .into());
    }
    let mut map = Map::new();
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let mut words = line.split_whitespace();
        let (Some(name), Some(value), None) = (words.next(), words.next(), words.next()) else {
            continue;
        };
        let key = match name {
            "coriolis_matrix" => "coriolis_ns".to_string(),
            other => format!("{other}_ns"),
        };
        if let Ok(x) = value.parse::<f64>() {
            map.insert(key, json!(x));
        }
    }
    Ok(map)
}

/// The MuJoCo reference script of this source tree.
const MUJOCO_SCRIPT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tools/mujoco_reference.py");

/// Runs tools/mujoco_reference.py for `urdf` with interpreter `python`; its JSON object.
/// With `contact`, also MuJoCo's step with the same table under the same start pose.
fn run_mujoco(
    python: &PathBuf,
    urdf: &Path,
    contact: Option<&sea::timing::ContactCase>,
) -> Result<Map<String, Value>, Box<dyn Error>> {
    let mut args = vec!["--urdf".into(), urdf.as_os_str().to_owned()];
    if let Some(case) = contact {
        let q0: Vec<String> = case.q0.iter().map(|x| format!("{x:e}")).collect();
        // `=`: a negative value would read as an option
        args.extend(
            [
                format!("--q0={}", q0.join(",")),
                format!("--table-top={:e}", case.table_top),
                format!("--table-half-width={:e}", sea::timing::TABLE_HALF_WIDTH),
                format!("--table-depth={:e}", sea::timing::TABLE_DEPTH),
            ]
            .map(OsString::from),
        );
    }
    run_mujoco_script(python, &args)
}

/// Runs tools/mujoco_reference.py with `args` under interpreter `python`; its JSON object.
fn run_mujoco_script(
    python: &PathBuf,
    args: &[OsString],
) -> Result<Map<String, Value>, Box<dyn Error>> {
    let out = Command::new(python)
        .arg(MUJOCO_SCRIPT)
        .args(args)
        .output()
        .map_err(|e| {
            format!(
                "cannot run the MuJoCo reference '{}': {e}",
                python.display()
            )
        })?;
    if !out.status.success() {
        return Err(format!(
            "the MuJoCo reference ({} {MUJOCO_SCRIPT}) failed: {}",
            python.display(),
            String::from_utf8_lossy(&out.stderr).trim_end()
        )
        .into());
    }
    match serde_json::from_slice(&out.stdout) {
        Ok(Value::Object(map)) => Ok(map),
        _ => Err(format!(
            "the MuJoCo reference printed no JSON object: {}",
            String::from_utf8_lossy(&out.stdout)
        )
        .into()),
    }
}

/// The floating-base keys: the robot standing in `stance` ([`sea::timing::StandingCase`]),
/// `sim_step_floating_contact_ns`, `contact_share_floating`, `floating_contacts` (links on
/// the ground at rest), `floating_posture_error` (rad from the stance); with `mujoco`, the
/// MuJoCo reference's step of the same stand (tools/mujoco_reference.py `--stand`, its
/// report under `mujoco`): `mujoco_floating_step_ns` with elliptic friction cones (the feet
/// stay put, as ours do) and `mujoco_floating_default_cone_step_ns` with MuJoCo's default
/// pyramidal ones (the feet creep), and our step over each,
/// `ratio_floating_contact_vs_mujoco[_default_cone]`.
fn standing_step(
    model: &sea::dynamics::Model,
    urdf: &Path,
    joints: &sea::dynamics::SeaJoints,
    stance: &nalgebra::DVector<f64>,
    iters: usize,
    mujoco: Option<&PathBuf>,
) -> Result<Map<String, Value>, Box<dyn Error>> {
    let mut case = sea::timing::StandingCase::settle(model, joints, stance)?;
    let timing = case.time(iters)?;
    let stand = &case.stand;
    let mut out = Map::new();
    out.insert("sim_step_floating_contact_ns".into(), json!(timing.ns));
    out.insert("contact_share_floating".into(), json!(timing.contact_share));
    out.insert("floating_contacts".into(), json!(stand.contacts));
    out.insert("floating_posture_error".into(), json!(stand.posture_error));
    if let Some(python) = mujoco {
        let stand_json = serde_json::to_string(stand)?;
        let args = [
            "--urdf".into(),
            urdf.as_os_str().to_owned(),
            format!("--stand={stand_json}").into(),
        ];
        let reference = run_mujoco_script(python, &args)?;
        for (infix, suffix) in [("", ""), ("default_cone_", "_default_cone")] {
            let step = reference
                .get(&format!("{infix}step_ns"))
                .and_then(Value::as_f64)
                .ok_or_else(|| format!("the MuJoCo reference reported no {infix}step_ns"))?;
            out.insert(format!("mujoco_floating{suffix}_step_ns"), json!(step));
            out.insert(
                format!("ratio_floating_contact_vs_mujoco{suffix}"),
                json!(timing.ns / step),
            );
        }
        out.insert("mujoco".into(), Value::Object(reference));
    }
    Ok(out)
}

/// Physics step of the reduced (or rapier) backend with the control cycle amortized over
/// the physics steps of one control period (1 kHz control, 10 kHz physics: a tenth).
fn step_with_control(out: &Map<String, Value>, step: &str, control: &str) -> Option<f64> {
    let substeps = sea::timing::CONTROL_PERIOD / sea::timing::PHYSICS_STEP;
    Some(out.get(step)?.as_f64()? + out.get(control)?.as_f64()? / substeps)
}

pub fn run(args: &Args) -> Result<Value, Box<dyn Error>> {
    let model = args.urdf.load_with(args.floating, false)?;
    let reference = match &args.pinocchio {
        Some(bin) => Some(run_pinocchio(
            bin,
            &args.urdf.urdf,
            args.iters,
            args.floating,
        )?),
        None => None,
    };
    let out = if args.floating {
        floating_base(args, &model)?
    } else {
        fixed_base(args, &model)?
    };
    Ok(finish(&model, args.iters, out, reference))
}

/// The timings of every rigid-body algorithm, as the first keys of the report.
fn dynamics_keys(
    model: &sea::dynamics::Model,
    iters: usize,
) -> Result<Map<String, Value>, Box<dyn Error>> {
    let timings = sea::timing::time_dynamics(model, iters);
    let Value::Object(out) = serde_json::to_value(&timings)? else {
        unreachable!("timings serialize to an object")
    };
    Ok(out)
}

/// The SEA spec of `--sea`, or the default one scaled to `model`'s link inertias, and its
/// name for the report.
fn sea_spec(
    args: &Args,
    model: &sea::dynamics::Model,
) -> Result<(sea::dynamics::SeaSpec, String), Box<dyn Error>> {
    Ok(match &args.sea {
        Some(path) => (
            sea::dynamics::SeaSpec::from_file(path)?,
            path.display().to_string(),
        ),
        None => (
            sea::timing::default_sea_spec(model),
            "default (scaled to the link inertias)".to_string(),
        ),
    })
}

/// The report of a floating-base robot: the algorithms and the physics step standing on
/// the ground ([`standing_step`]; a failure of the latter goes under `errors`).
fn floating_base(
    args: &Args,
    model: &sea::dynamics::Model,
) -> Result<Map<String, Value>, Box<dyn Error>> {
    let mut out = dynamics_keys(model, args.iters)?;
    out.insert("floating".into(), json!(true));
    // The SEA spec from --sea or scaled to the fixed-base model's link inertias (the same
    // joints).
    let fixed = args.urdf.load_with(false, false)?;
    let (spec, _) = sea_spec(args, &fixed)?;
    let names: Vec<&str> = model.joint_names().collect();
    let joints = spec.resolve(&names)?;
    let n = names.len();
    let stance = match &args.stance {
        Some(q) if q.len() == n => nalgebra::DVector::from_column_slice(q),
        Some(q) => {
            return Err(format!(
                "--stance: {} positions given, the robot has {n} joints",
                q.len()
            )
            .into())
        }
        None => nalgebra::DVector::zeros(n),
    };
    match standing_step(
        model,
        &args.urdf.urdf,
        &joints,
        &stance,
        args.iters,
        args.mujoco.as_ref(),
    ) {
        Ok(standing) => out.extend(standing),
        Err(e) => {
            eprintln!("error: sim_step_floating_contact_ns: {e}");
            let errors = json!({ "sim_step_floating_contact_ns": e.to_string() });
            out.insert("errors".into(), errors);
        }
    }
    Ok(out)
}

/// The parts of a report that fail: each under its key in `errors` (and to stderr), while
/// every other figure is still measured and printed.
#[derive(Default)]
struct Failures(Map<String, Value>);

impl Failures {
    fn add(&mut self, key: &str, message: String) {
        eprintln!("error: {key}: {message}");
        self.0.insert(key.into(), json!(message));
    }
}

/// The report of a fixed-base robot: the algorithms, the control cycles
/// ([`control_cycles`]), the physics steps free and on a table ([`plant_steps`]), the
/// ratios between them and, with `--mujoco`, to MuJoCo's ([`derived_keys`]).
fn fixed_base(
    args: &Args,
    model: &sea::dynamics::Model,
) -> Result<Map<String, Value>, Box<dyn Error>> {
    let contact = sea::timing::ContactCase::new(model)?;
    let mujoco = match &args.mujoco {
        Some(python) => Some(run_mujoco(python, &args.urdf.urdf, contact.as_ref())?),
        None => None,
    };
    let names: Vec<&str> = model.joint_names().collect();
    let (spec, spec_name) = sea_spec(args, model)?;
    let joints = spec.resolve(&names)?;
    let mut out = dynamics_keys(model, args.iters)?;
    let mut failures = Failures::default();
    control_cycles(
        model,
        &joints,
        args.iters,
        &spec_name,
        &mut out,
        &mut failures,
    );
    plant_steps(
        model,
        &joints,
        args.iters,
        contact.as_ref(),
        &spec_name,
        &mut out,
        &mut failures,
    );
    let derived = derived_keys(&out, mujoco)?;
    out.extend(derived);
    out.insert(
        "control_frame".into(),
        json!(sea::timing::control_frame(model)),
    );
    out.insert("sea_spec".into(), json!(spec_name));
    if !failures.0.is_empty() {
        out.insert("errors".into(), Value::Object(failures.0));
    }
    Ok(out)
}

/// The `control_cycle*_ns` keys: one control cycle under each outer loop.
fn control_cycles(
    model: &sea::dynamics::Model,
    joints: &sea::dynamics::SeaJoints,
    iters: usize,
    spec_name: &str,
    out: &mut Map<String, Value>,
    failures: &mut Failures,
) {
    use sea::timing::BenchOuterLoop;
    for (key, outer) in [
        ("control_cycle_ns", BenchOuterLoop::Cartesian),
        (
            "control_cycle_null_space_ns",
            BenchOuterLoop::CartesianNullSpace,
        ),
        ("control_cycle_joint_ns", BenchOuterLoop::Joint),
    ] {
        match sea::timing::time_control_cycle(model, joints, iters, outer) {
            Ok(ns) => {
                out.insert(key.into(), json!(ns));
            }
            Err(e) => failures.add(key, format!("control cycle with SEA spec {spec_name}: {e}")),
        }
    }
}

/// The `sim_step_*_ns` keys: one physics step of each backend and scheme, free and, when
/// the robot has collision shapes, falling onto the table (`*_contact_ns`, with the share
/// of steps in contact).
fn plant_steps(
    model: &sea::dynamics::Model,
    joints: &sea::dynamics::SeaJoints,
    iters: usize,
    contact: Option<&sea::timing::ContactCase>,
    spec_name: &str,
    out: &mut Map<String, Value>,
    failures: &mut Failures,
) {
    use sea::sim::Integrator;
    use sea::timing::PlantScheme;
    for (backend, scheme) in [
        (
            "reduced",
            PlantScheme::Reduced(Integrator::ImplicitMidpoint),
        ),
        (
            "reduced_split_euler",
            PlantScheme::Reduced(Integrator::SplitEuler),
        ),
        ("rapier", PlantScheme::Rapier),
    ] {
        for case in std::iter::once(None).chain(contact.map(Some)) {
            let key = match case {
                None => format!("sim_step_{backend}_ns"),
                Some(_) => format!("sim_step_{backend}_contact_ns"),
            };
            match sea::timing::time_plant_step(model, joints, iters, scheme, case) {
                Ok(timing) => {
                    out.insert(key, json!(timing.ns));
                    if case.is_some() {
                        out.insert(
                            format!("contact_share_{backend}"),
                            json!(timing.contact_share),
                        );
                    }
                }
                Err(e) => failures.add(&key, format!("plant step with SEA spec {spec_name}: {e}")),
            }
        }
    }
}

/// The keys derived from the timings `out`: the implicit-midpoint step against the
/// split-Euler one, the real-time factors, and with a MuJoCo reference [`mujoco_keys`].
fn derived_keys(
    out: &Map<String, Value>,
    mujoco: Option<Map<String, Value>>,
) -> Result<Map<String, Value>, Box<dyn Error>> {
    // Real-time factor of the reduced backend with the controller amortized: simulated time
    // per wall time, 1e5 ns of simulated time per physics step.
    let mut derived = Map::new();
    // The implicit-midpoint step (the default) against the split-Euler step, same run.
    for (key, ours, split) in [
        (
            "ratio_reduced_vs_split_euler",
            "sim_step_reduced_ns",
            "sim_step_reduced_split_euler_ns",
        ),
        (
            "ratio_reduced_contact_vs_split_euler",
            "sim_step_reduced_contact_ns",
            "sim_step_reduced_split_euler_contact_ns",
        ),
    ] {
        if let (Some(a), Some(b)) = (
            out.get(ours).and_then(Value::as_f64),
            out.get(split).and_then(Value::as_f64),
        ) {
            derived.insert(key.into(), json!(a / b));
        }
    }
    for (key, control) in [
        ("real_time_factor_reduced", "control_cycle_ns"),
        ("real_time_factor_reduced_joint", "control_cycle_joint_ns"),
    ] {
        if let Some(ns) = step_with_control(out, "sim_step_reduced_ns", control) {
            derived.insert(key.into(), json!(sea::timing::PHYSICS_STEP * 1e9 / ns));
        }
    }
    if let Some(reference) = mujoco {
        derived.extend(mujoco_keys(out, reference)?);
    }
    Ok(derived)
}

/// With a MuJoCo `reference`: its timings (`mujoco_*_ns`), our steps with the control cycle
/// amortized over theirs (`ratio_*_vs_mujoco`, free and onto the same table), and its
/// report under `mujoco`.
fn mujoco_keys(
    out: &Map<String, Value>,
    reference: Map<String, Value>,
) -> Result<Map<String, Value>, Box<dyn Error>> {
    let mut keys = Map::new();
    for (key, value) in &reference {
        if let Some(name) = key.strip_suffix("_ns") {
            keys.insert(format!("mujoco_{name}_ns"), value.clone());
        }
    }
    let mujoco_step = reference
        .get("step_ns")
        .and_then(Value::as_f64)
        .ok_or("the MuJoCo reference reported no step_ns")?;
    for (key, step, control) in [
        (
            "ratio_reduced_vs_mujoco",
            "sim_step_reduced_ns",
            "control_cycle_ns",
        ),
        (
            "ratio_reduced_joint_vs_mujoco",
            "sim_step_reduced_ns",
            "control_cycle_joint_ns",
        ),
        (
            "ratio_rapier_vs_mujoco",
            "sim_step_rapier_ns",
            "control_cycle_ns",
        ),
    ] {
        if let Some(ns) = step_with_control(out, step, control) {
            keys.insert(key.into(), json!(ns / mujoco_step));
        }
    }
    // With contacts: against MuJoCo's step of the same fall onto the same table.
    if let Some(share) = reference.get("contact_share") {
        keys.insert("mujoco_contact_share".into(), share.clone());
    }
    if let Some(mujoco_contact) = reference.get("contact_step_ns").and_then(Value::as_f64) {
        for (key, step) in [
            (
                "ratio_reduced_contact_vs_mujoco",
                "sim_step_reduced_contact_ns",
            ),
            (
                "ratio_rapier_contact_vs_mujoco",
                "sim_step_rapier_contact_ns",
            ),
        ] {
            if let Some(ns) = step_with_control(out, step, "control_cycle_ns") {
                keys.insert(key.into(), json!(ns / mujoco_contact));
            }
        }
    }
    keys.insert("mujoco".into(), Value::Object(reference));
    Ok(keys)
}

/// The report: robot, sizes and iterations first, then the timings `out` and, with a
/// Pinocchio reference, its timings and the ratios ours / Pinocchio's.
fn finish(
    model: &sea::dynamics::Model,
    iters: usize,
    mut out: Map<String, Value>,
    reference: Option<Map<String, Value>>,
) -> Value {
    if let Some(reference) = reference {
        let mut ratio = Map::new();
        for (key, ours) in &out {
            if let (Some(o), Some(p)) = (ours.as_f64(), reference.get(key).and_then(Value::as_f64))
            {
                ratio.insert(key.clone(), json!(o / p));
            }
        }
        out.insert("pinocchio".into(), Value::Object(reference));
        out.insert("ratio".into(), Value::Object(ratio));
    }
    let mut head = Map::new();
    head.insert("robot".into(), json!(model.name()));
    head.insert("nq".into(), json!(model.nq()));
    head.insert("nv".into(), json!(model.nv()));
    head.insert("iters".into(), json!(iters));
    head.extend(out);
    Value::Object(head)
}
