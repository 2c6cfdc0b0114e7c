//! The 7-DOF arm example (`cargo run --release --example arm_7dof -- --out DIR`): the
//! iiwa14 arm (`robots/iiwa14`) under Cartesian compliance reaches for a target 10 cm below
//! a table top, and its probe hits the table in rapier. One scenario file
//! (`examples/scenarios/arm_7dof.toml`, the damped SEA under the DOB loop (20) corrected,
//! (21)) gives three cases that differ only in the actuator and its torque loop:
//!
//! - `"damped"`: the file as it is, D_j > 0 (`sea_damped.toml`);
//! - `"sea"`: the standard SEA, D_j = 0 (`sea_standard.toml`), under the PD+DOB loop
//!   (29)–(30) with Table II's L_nom,v = 10, L_nom,p = 25 and **the same** L_dob as the
//!   damped case;
//! - `"ideal"`: the ideal torque source τ_j ≡ τ_d.
//!
//! The cases run side by side on the experiment harness ([`crate::harness`]); their
//! metrics ([`CaseMetrics`]) are the sea-runs metrics ([`sea_runs::RunMetrics`],
//! [`sea_runs::is_stable`]) and the probe's deviation from the ideal case
//! ([`rms_difference`]).

use nalgebra::DVector;
use sea_dynamics::{frame_placements, Model, Workspace};
use sea_runs::scenario::{
    CompensationChoice, ControlSection, OuterLoopSection, PerJoint, TorqueLoopSection,
};
use sea_runs::{rms_difference, OutputDir, Scenario, Stability};
use sea_sim::{Channel, Channels, CustomChannel, JointSignal, Recording};
use std::collections::BTreeMap;
use std::error::Error;
use std::path::Path;
use std::sync::Arc;

/// Where the repository keeps the damped case's scenario file, relative to its root.
pub const SCENARIO: &str = "examples/scenarios/arm_7dof.toml";
/// The standard-SEA spec of the `"sea"` case: this file name, next to the damped case's
/// spec.
pub const STANDARD_SEA_FILE: &str = "sea_standard.toml";
/// "stable" ([`sea_runs::is_stable`]): completed, every state and joint torque finite and below 10⁴,
/// and over the last 0.25 s no motor at its limit in more than 5 % of the cycles and every
/// link slower than 0.5 rad/s RMS. Not "at rest": pressed onto the table by the compliance, even the ideal torque
/// source keeps its wrist and elbow (joints a2, a4, a6) jittering at about 0.05–0.15 rad/s
/// RMS in rapier's contact.
pub const REST: Stability = Stability {
    window: 0.25,
    settled_speed: 0.5,
    bound: 1e4,
    saturated_share: 0.05,
};

use crate::harness::{case_metrics, case_run, report_table, run_cases, CaseRun, Prepared};
pub use crate::harness::{
    Case, CaseMetrics, CommonMetrics, SEA_NOMINAL_POSITION, SEA_NOMINAL_VELOCITY,
};

/// What the arm keeps of a case besides its run.
#[derive(Debug)]
pub struct ArmCase {
    /// The scenario as run.
    pub scenario: Scenario,
    /// `time`, `ee_x`, `ee_y`, `ee_z` (the controlled frame's world position \[m\], by
    /// forward kinematics of the recorded q) and `contact_force` (sum over links \[N\]).
    pub path: Recording,
}

/// All three cases.
#[derive(Debug)]
pub struct ArmRun {
    /// In [`Case::ROBOTS`] order.
    pub cases: Vec<CaseRun<ArmCase>>,
    /// The shared L_dob.
    pub observer: f64,
    /// Wall-clock time of the three runs \[s\].
    pub wall_time_s: f64,
}

/// The three scenarios derived from the damped-case file at `path`.
pub fn scenarios(path: &Path) -> Result<Vec<(Case, Scenario)>, Box<dyn Error>> {
    let damped = Scenario::from_file(path)?;
    let ControlSection::ClosedLoop { torque_loop, .. } = &damped.control else {
        return Err(format!("'{}': needs mode = \"closed_loop\"", path.display()).into());
    };
    let TorqueLoopSection::DampedDob {
        observer,
        compensation,
        ..
    } = torque_loop
    else {
        return Err(format!(
            "'{}': the torque loop must be kind = \"damped_dob\" (the damped case)",
            path.display()
        )
        .into());
    };
    let (observer, compensation): (PerJoint, CompensationChoice) =
        (observer.clone(), *compensation);
    let with_loop = |base: &Scenario, tl: TorqueLoopSection| {
        let mut s = base.clone();
        if let ControlSection::ClosedLoop { torque_loop, .. } = &mut s.control {
            *torque_loop = tl;
        }
        s
    };
    let mut sea = with_loop(
        &damped,
        TorqueLoopSection::SeaPdDob {
            nominal_velocity: PerJoint::All(SEA_NOMINAL_VELOCITY),
            nominal_position: PerJoint::All(SEA_NOMINAL_POSITION),
            observer,
            compensation,
        },
    );
    sea.robot.sea = damped.robot.sea.with_file_name(STANDARD_SEA_FILE);
    sea.name = damped.name.replace("damped SEA", "standard SEA");
    let mut ideal = with_loop(&damped, TorqueLoopSection::Ideal);
    ideal.name = damped.name.replace("damped SEA", "ideal torque source");
    Ok(vec![
        (Case::IDEAL, ideal),
        (Case::SEA, sea),
        (Case::DAMPED, damped),
    ])
}

/// The L_dob of the damped case (one value for all joints), for the report.
fn observer_gain(s: &Scenario) -> f64 {
    match &s.control {
        ControlSection::ClosedLoop {
            torque_loop: TorqueLoopSection::DampedDob { observer, .. },
            ..
        } => match observer {
            PerJoint::All(x) => *x,
            PerJoint::Each(v) => v.iter().copied().fold(f64::NAN, f64::max),
        },
        _ => f64::NAN,
    }
}

/// The frame the outer loop controls.
fn controlled_frame(s: &Scenario) -> Result<String, Box<dyn Error>> {
    match &s.control {
        ControlSection::ClosedLoop { outer_loop, .. } => match outer_loop.as_ref() {
            OuterLoopSection::CartesianCompliance { frame, .. } => Ok(frame.clone()),
            _ => Err("the outer loop must be kind = \"cartesian_compliance\"".into()),
        },
        _ => Err("needs mode = \"closed_loop\"".into()),
    }
}

/// Runs the three cases of the scenario file `path` in parallel; `progress(case,
/// fraction)` is called from the runs' threads now and then.
pub fn run(path: &Path, progress: &(dyn Fn(Case, f64) + Sync)) -> Result<ArmRun, Box<dyn Error>> {
    let scenarios = scenarios(path)?;
    let observer = observer_gain(&scenarios[2].1);
    let start = std::time::Instant::now();
    let prepared = scenarios
        .into_iter()
        .map(|(case, scenario)| {
            Ok(Prepared {
                case,
                title: scenario.name.clone(),
                simulation: scenario.build()?,
                detail: scenario,
            })
        })
        .collect::<Result<Vec<_>, Box<dyn Error>>>()?;
    let results = run_cases(prepared, progress)?;
    let wall_time_s = start.elapsed().as_secs_f64();
    let mut cases = Vec::new();
    for (run, simulation) in results {
        let scenario = run.detail;
        let path = frame_path(
            simulation.model(),
            &controlled_frame(&scenario)?,
            &run.outcome.recording,
        )?;
        cases.push(CaseRun {
            detail: ArmCase { scenario, path },
            case: run.case,
            title: run.title,
            outcome: run.outcome,
            metrics: run.metrics,
        });
    }
    Ok(ArmRun {
        cases,
        observer,
        wall_time_s,
    })
}

/// One curve of an overlay figure: (legend label, time, values).
type Series<'a> = (&'a str, &'a [f64], &'a [f64]);

/// The world position of `frame` at every recorded q, and the total contact force.
fn frame_path(
    model: &Arc<Model>,
    frame: &str,
    recording: &Recording,
) -> Result<Recording, Box<dyn Error>> {
    let f = model
        .frame_index(frame)
        .ok_or_else(|| format!("the robot has no frame '{frame}'"))?;
    let n = recording.joints().len();
    let q_columns: Vec<&[f64]> = (0..n)
        .map(|j| recording.get(Channel::Joint(JointSignal::LinkPosition, j)))
        .collect::<Result<_, _>>()?;
    let contact: Vec<&[f64]> = (0..recording.channels().contact_links().len())
        .map(|c| recording.get(Channel::ContactForce(c)))
        .collect::<Result<_, _>>()?;
    let time = recording.time();
    let channels = Channels::custom_only(vec![
        CustomChannel::new("ee_x", "m"),
        CustomChannel::new("ee_y", "m"),
        CustomChannel::new("ee_z", "m"),
        CustomChannel::new("contact_force", "N"),
    ]);
    let mut out = Recording::new(channels, time.len());
    let mut ws = Workspace::new(model);
    let mut q = DVector::zeros(n);
    for (r, t) in time.iter().enumerate() {
        for (i, c) in q_columns.iter().enumerate() {
            q[i] = c[r];
        }
        frame_placements(model, &mut ws, &q)?;
        let p = ws.frame_placement(f).translation;
        let force: f64 = contact.iter().map(|c| c[r]).sum();
        out.push_row(&[*t, p.x, p.y, p.z, force]);
    }
    Ok(out)
}

impl ArmRun {
    /// The case `case`.
    pub fn case(&self, case: Case) -> &CaseRun<ArmCase> {
        case_run(&self.cases, case)
    }

    /// metrics.json's content: `{CASE: CaseMetrics}`, the deviation being the probe's
    /// (`ee_rms_deviation_from_ideal` \[m\]).
    pub fn metrics(&self) -> BTreeMap<&'static str, CaseMetrics> {
        case_metrics(
            &self.cases,
            &REST,
            "ee_rms_deviation_from_ideal",
            |c, ideal| {
                rms_difference(
                    (c.case.key(), &c.detail.path),
                    ("ideal", &ideal.detail.path),
                    &["ee_x", "ee_y", "ee_z"],
                )
                .ok()
            },
        )
    }

    /// Writes `metrics.json`, `report.md`, per case `CASE/run.csv`, `CASE/path.csv` and
    /// its run figures, and the comparison figures `ee_height.png`, `ee_reach.png`,
    /// `contact_force.png` into `out`; they take their place in the directory when `out` is
    /// committed.
    pub fn write(&self, out: &OutputDir) -> Result<(), Box<dyn Error>> {
        for c in &self.cases {
            let sub = c.case.key();
            out.write_csv(format!("{sub}/run.csv"), &c.outcome.recording)?;
            out.write_csv(format!("{sub}/path.csv"), &c.detail.path)?;
            sea_runs::figures::write_run_figures(&c.outcome.recording, &c.title, &out.file(sub)?)?;
        }
        let series = |column: &str| -> Result<Vec<Series<'_>>, Box<dyn Error>> {
            self.cases
                .iter()
                .map(|c| {
                    let path = &c.detail.path;
                    Ok((c.case.key(), path.time(), path.column(column)?))
                })
                .collect()
        };
        for (file, title, label, column) in [
            (
                "ee_height.png",
                "probe height (table top at 0.20 m + 0.03 m probe radius)",
                "z [m]",
                "ee_z",
            ),
            ("ee_reach.png", "probe reach", "x [m]", "ee_x"),
            (
                "contact_force.png",
                "total contact force",
                "|F| [N]",
                "contact_force",
            ),
        ] {
            sea_runs::figures::overlay(&out.file(file)?, title, label, &series(column)?)?;
        }
        let metrics = self.metrics();
        out.write_json("metrics.json", &metrics)?;
        out.write("report.md", self.report(&metrics).as_bytes())?;
        Ok(())
    }

    /// report.md: the set-up, the metrics table and the errors of runs that stopped.
    fn report(&self, metrics: &BTreeMap<&'static str, CaseMetrics>) -> String {
        let d = &self.case(Case::DAMPED).detail.scenario;
        let mut s = format!(
            "# {}\n\nThe iiwa14 arm (robots/iiwa14) under Cartesian compliance of its probe \
             reaches for a target 10 cm below a table top (rapier contacts). Duration {} s, \
             control {} Hz, physics {} Hz. Cases: `ideal` (τ_j ≡ τ_d), `sea` (standard SEA, \
             D_j = 0, PD+DOB (29)–(30), L_nom,v = {}, L_nom,p = {}), `damped` (damped SEA, \
             DOB (20)–(21)); both SEA cases at L_dob = {}. Wall time of the three runs \
             (parallel): {:.1} s.\n\n",
            d.name.replace(", damped SEA", ""),
            d.duration,
            d.rates.control_hz,
            d.rates.physics_hz,
            SEA_NOMINAL_VELOCITY,
            SEA_NOMINAL_POSITION,
            self.observer,
            self.wall_time_s,
        );
        s += &report_table(
            "probe RMS deviation from ideal [m]",
            metrics,
            &REST,
            &self.cases,
        );
        s += "\nFigures: `ee_height.png`, `ee_reach.png`, `contact_force.png`; per case \
              `CASE/torque_tracking.png` (τ_j and τ_d per joint), `CASE/motor_torque.png`, \
              `CASE/joint_positions.png`, `CASE/contact_forces.png`. Data: `CASE/run.csv`, \
              `CASE/path.csv`.\n";
        s
    }
}
