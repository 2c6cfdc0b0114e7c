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
//! The cases run in parallel threads. Metrics per case ([`CaseMetrics`]) come from the
//! sea-sim metrics ([`RunMetrics`], [`rms_difference`], [`is_stable`]).

use nalgebra::DVector;
use sea_dynamics::{frame_placements, Model, Workspace};
use sea_sim::metrics::{is_stable, rms_difference, Stability};
use sea_sim::scenario::{
    CompensationChoice, ControlSection, OuterLoopSection, PerJoint, TorqueLoopSection,
};
use sea_sim::{Recording, RunMetrics, RunOutcome, Scenario};
use serde::Serialize;
use std::collections::BTreeMap;
use std::error::Error;
use std::path::{Path, PathBuf};

/// The scenario file of the damped case.
pub const SCENARIO: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/examples/scenarios/arm_7dof.toml"
);
/// The standard-SEA spec of the `"sea"` case.
pub const STANDARD_SEA: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/robots/iiwa14/sea_standard.toml"
);
/// L_nom,v of the standard-SEA loop (29)–(30), Table II.
pub const SEA_NOMINAL_VELOCITY: f64 = 10.0;
/// L_nom,p of the standard-SEA loop (29)–(30), Table II.
pub const SEA_NOMINAL_POSITION: f64 = 25.0;
/// "stable" ([`is_stable`]): completed, every state and joint torque finite and below 10⁴,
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

/// One of the three actuator / torque-loop cases.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Case {
    /// τ_j ≡ τ_d.
    Ideal,
    /// Standard SEA, PD+DOB (29)–(30).
    Sea,
    /// Damped SEA, DOB (20) corrected, (21).
    Damped,
}

impl Case {
    /// All cases, in the order they are reported.
    pub const ALL: [Case; 3] = [Case::Ideal, Case::Sea, Case::Damped];

    /// The key in metrics.json.
    pub fn name(self) -> &'static str {
        match self {
            Case::Ideal => "ideal",
            Case::Sea => "sea",
            Case::Damped => "damped",
        }
    }
}

/// The numbers metrics.json gives per case.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CaseMetrics {
    /// RMS over time and joints of τ_j − τ_d [N·m] ([`RunMetrics::torque_rms_error`]).
    pub torque_rms_error: f64,
    /// Share of control cycles with some motor torque at its limit.
    pub saturation_fraction: f64,
    /// Largest total contact force on a link [N].
    pub max_contact_force: f64,
    /// RMS distance of the probe's path from the ideal case's path [m] (0 for "ideal").
    pub ee_rms_deviation_from_ideal: f64,
    /// RMS of τ_m above 50 Hz over joints [N·m] (chattering).
    pub motor_torque_hf_rms: f64,
    /// Completed and at rest at the end ([`is_stable`] with [`REST`]).
    pub stable: bool,
}

/// One case's run.
#[derive(Debug)]
pub struct CaseRun {
    /// Which case.
    pub case: Case,
    /// The scenario as run.
    pub scenario: Scenario,
    /// The recording, and the error that stopped the run early, if any.
    pub outcome: RunOutcome,
    /// Joint names in coordinate order.
    pub joints: Vec<String>,
    /// `time`, `ee_x`, `ee_y`, `ee_z` (the controlled frame's world position [m], by
    /// forward kinematics of the recorded q) and `contact_force` (sum over links [N]).
    pub path: Recording,
    /// The sea-sim metrics of the recording.
    pub metrics: RunMetrics,
}

/// All three cases.
#[derive(Debug)]
pub struct ArmRun {
    /// In [`Case::ALL`] order.
    pub cases: Vec<CaseRun>,
    /// The shared L_dob.
    pub observer: f64,
    /// Wall-clock time of the three runs [s].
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
    sea.robot.sea = PathBuf::from(STANDARD_SEA);
    sea.name = damped.name.replace("damped SEA", "standard SEA");
    let mut ideal = with_loop(&damped, TorqueLoopSection::Ideal);
    ideal.name = damped.name.replace("damped SEA", "ideal torque source");
    Ok(vec![
        (Case::Ideal, ideal),
        (Case::Sea, sea),
        (Case::Damped, damped),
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
    let base = path.parent().map(PathBuf::from).unwrap_or_default();
    let scenarios = scenarios(path)?;
    let observer = observer_gain(&scenarios[2].1);
    let start = std::time::Instant::now();
    let mut built = Vec::new();
    for (case, scenario) in scenarios {
        let simulation = scenario.build(&base)?;
        built.push((case, scenario, simulation));
    }
    let results: Vec<_> = std::thread::scope(|scope| {
        let handles: Vec<_> = built
            .into_iter()
            .map(|(case, scenario, mut simulation)| {
                scope.spawn(move || {
                    let outcome = simulation.run(|f| progress(case, f));
                    (case, scenario, simulation.joint_names().to_vec(), outcome)
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a simulation thread panicked"))
            .collect()
    });
    let wall_time_s = start.elapsed().as_secs_f64();
    let mut cases = Vec::new();
    for (case, scenario, joints, outcome) in results {
        let model = Model::from_urdf_file(base.join(&scenario.robot.urdf))?;
        let path = frame_path(
            &model,
            &controlled_frame(&scenario)?,
            &outcome.recording,
            &joints,
        )?;
        let metrics = RunMetrics::compute(
            &outcome.recording,
            &joints,
            scenario.rates.control_hz,
            outcome.error.is_none(),
        );
        cases.push(CaseRun {
            case,
            scenario,
            outcome,
            joints,
            path,
            metrics,
        });
    }
    cases.sort_by_key(|c| c.case);
    Ok(ArmRun {
        cases,
        observer,
        wall_time_s,
    })
}

/// The world position of `frame` at every recorded q, and the total contact force.
fn frame_path(
    model: &Model,
    frame: &str,
    recording: &Recording,
    joints: &[String],
) -> Result<Recording, Box<dyn Error>> {
    let f = model
        .frame_index(frame)
        .ok_or_else(|| format!("the robot has no frame '{frame}'"))?;
    let q_columns: Vec<&[f64]> = joints
        .iter()
        .map(|j| {
            recording
                .column(&format!("q[{j}]"))
                .ok_or("q column missing")
        })
        .collect::<Result<_, _>>()?;
    let contact: Vec<&[f64]> = recording
        .names()
        .iter()
        .filter(|n| n.starts_with("contact_force["))
        .filter_map(|n| recording.column(n))
        .collect();
    let time = recording.column("time").ok_or("time column missing")?;
    let names = ["time", "ee_x", "ee_y", "ee_z", "contact_force"];
    let mut out = Recording::new(names.iter().map(|s| s.to_string()).collect(), time.len());
    let mut ws = Workspace::new(model);
    let mut q = DVector::zeros(joints.len());
    for (r, t) in time.iter().enumerate() {
        for (i, c) in q_columns.iter().enumerate() {
            q[i] = c[r];
        }
        frame_placements(model, &mut ws, &q)?;
        let p = ws.frame_placement(f).translation;
        let force: f64 = contact.iter().map(|c| c[r]).sum();
        out.push(&[*t, p.x, p.y, p.z, force]);
    }
    Ok(out)
}

impl ArmRun {
    /// The case `case`.
    pub fn case(&self, case: Case) -> &CaseRun {
        self.cases
            .iter()
            .find(|c| c.case == case)
            .expect("every case is run")
    }

    /// metrics.json's content: `{CASE: CaseMetrics}`.
    pub fn metrics(&self) -> BTreeMap<&'static str, CaseMetrics> {
        let ideal = &self.case(Case::Ideal).path;
        self.cases
            .iter()
            .map(|c| {
                let m = &c.metrics;
                let deviation = rms_difference(
                    (c.case.name(), &c.path),
                    ("ideal", ideal),
                    &["ee_x", "ee_y", "ee_z"],
                )
                .unwrap_or(f64::NAN);
                (
                    c.case.name(),
                    CaseMetrics {
                        torque_rms_error: m.torque_rms_error,
                        saturation_fraction: m.saturation_fraction,
                        max_contact_force: m.max_contact_force,
                        ee_rms_deviation_from_ideal: deviation,
                        motor_torque_hf_rms: m.motor_torque_hf_rms,
                        stable: is_stable(
                            &c.outcome.recording,
                            &c.joints,
                            c.outcome.error.is_none(),
                            &REST,
                        ),
                    },
                )
            })
            .collect()
    }

    /// Writes `dir/metrics.json`, `dir/report.md`, per case `dir/CASE/run.csv`,
    /// `dir/CASE/path.csv` and its run figures, and the comparison figures
    /// `dir/ee_height.png`, `dir/ee_reach.png`, `dir/contact_force.png`,
    /// `dir/torque_error.png`; returns the paths written.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>, Box<dyn Error>> {
        let io = |p: &Path, e: std::io::Error| format!("cannot write '{}': {e}", p.display());
        std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
        let mut written = Vec::new();
        for c in &self.cases {
            let sub = dir.join(c.case.name());
            std::fs::create_dir_all(&sub).map_err(|e| io(&sub, e))?;
            for (name, rec) in [("run.csv", &c.outcome.recording), ("path.csv", &c.path)] {
                let p = sub.join(name);
                rec.write_csv(&p).map_err(|e| io(&p, e))?;
                written.push(p);
            }
            written.extend(sea_sim::figures::write_run_figures(
                &c.outcome.recording,
                &c.joints,
                &c.scenario.name,
                &sub,
            )?);
        }
        let series = |column: &str| -> Vec<(&str, &[f64], &[f64])> {
            self.cases
                .iter()
                .map(|c| {
                    (
                        c.case.name(),
                        c.path.column("time").unwrap_or(&[]),
                        c.path.column(column).unwrap_or(&[]),
                    )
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
            let p = dir.join(file);
            sea_sim::figures::overlay(&p, title, label, &series(column))?;
            written.push(p);
        }
        let metrics = self.metrics();
        let p = dir.join("metrics.json");
        std::fs::write(&p, serde_json::to_string_pretty(&metrics)?).map_err(|e| io(&p, e))?;
        written.push(p);
        let p = dir.join("report.md");
        std::fs::write(&p, self.report(&metrics)).map_err(|e| io(&p, e))?;
        written.push(p);
        Ok(written)
    }

    /// report.md: the set-up, the metrics table and the errors of runs that stopped.
    fn report(&self, metrics: &BTreeMap<&'static str, CaseMetrics>) -> String {
        let d = &self.case(Case::Damped).scenario;
        let mut s = format!(
            "# {}\n\nThe iiwa14 arm (robots/iiwa14) under Cartesian compliance of its probe \
             reaches for a target 10 cm below a table top (rapier contacts). Duration {} s, \
             control {} Hz, physics {} Hz. Cases: `ideal` (τ_j ≡ τ_d), `sea` (standard SEA, \
             D_j = 0, PD+DOB (29)–(30), L_nom,v = {}, L_nom,p = {}), `damped` (damped SEA, \
             DOB (20)–(21)); both SEA cases at L_dob = {}. Wall time of the three runs \
             (parallel): {:.1} s.\n\n\
             | case | torque RMS error [N·m] | saturation fraction | max contact force [N] \
             | probe RMS deviation from ideal [m] | τ_m RMS > 50 Hz [N·m] | stable |\n\
             |---|---|---|---|---|---|---|\n",
            d.name.replace(", damped SEA", ""),
            d.duration,
            d.rates.control_hz,
            d.rates.physics_hz,
            SEA_NOMINAL_VELOCITY,
            SEA_NOMINAL_POSITION,
            self.observer,
            self.wall_time_s,
        );
        for c in Case::ALL {
            let m = &metrics[c.name()];
            s += &format!(
                "| {} | {:.3} | {:.3} | {:.1} | {:.4} | {:.3} | {} |\n",
                c.name(),
                m.torque_rms_error,
                m.saturation_fraction,
                m.max_contact_force,
                m.ee_rms_deviation_from_ideal,
                m.motor_torque_hf_rms,
                m.stable
            );
        }
        s += &format!(
            "\n\"stable\": the run completed with every state and joint torque below {:e} \
             in magnitude, and over the last {} s no motor torque was at its limit in more \
             than {} % of the cycles and every link's RMS velocity was below {} rad/s.\n",
            REST.bound,
            REST.window,
            100.0 * REST.saturated_share,
            REST.settled_speed
        );
        for c in &self.cases {
            if let Some(e) = &c.outcome.error {
                s += &format!("\n`{}` stopped early: {e}\n", c.case.name());
            }
        }
        s += "\nFigures: `ee_height.png`, `ee_reach.png`, `contact_force.png`; per case \
              `CASE/torque_tracking.png` (τ_j and τ_d per joint), `CASE/motor_torque.png`, \
              `CASE/joint_positions.png`, `CASE/contact_forces.png`. Data: `CASE/run.csv`, \
              `CASE/path.csv`.\n";
        s
    }
}
