//! `sea analyze SCENARIO --out DIR`: the model-based frequency analysis of a closed-loop
//! scenario (sea-analysis' `response`), linearised at its initial state. Writes to DIR,
//! committed together:
//!
//! - analysis.json: the torque loop's responses, bandwidths, peaks, margins and L_dob
//!   limits per joint; with a joint-compliance outer loop also the rendered impedance and
//!   its passivity, and (a damped SEA) the passivity against the damper D_j (scaled
//!   ×¼ … ×4); with
//!   `--measure` the measured ETF and coherence of every joint;
//! - bode_JOINT.png (τ_j/τ_d, τ_j/τ_ext, τ_j/τ_f, and the measured τ_j/τ_d with its
//!   coherence), loop_JOINT.png (loop gain at the motor), noise_JOINT.png (torque-sensor
//!   error to τ_j and τ_m), impedance_JOINT.png (S against K_d + D_d s, Re Z).
//!
//! Prints a summary as one JSON object.

use sea::analysis::analyze;
use sea::analysis::response::{
    bode_figure, damping_study, impedance, measure, Analysis, AnalyzeOptions, DampingCase,
    EmpiricalResponse, Impedance, JointAnalysis, LinkCondition, LoopSetup, MeasureOptions,
};
use sea::runs::figures::PanelSpec;
use sea::runs::sweep::parallel_map;
use sea::runs::{OutputDir, Scenario};
use serde::Serialize;
use serde_json::{json, Value};
use std::error::Error;
use std::path::PathBuf;
use std::time::Instant;

/// The link side in the linearisation.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum Link {
    /// Linearised at the initial state (engaged end stops included).
    Free,
    /// Held at its initial position.
    Blocked,
}

#[derive(clap::Args)]
pub struct Args {
    /// The scenario file (closed loop with a `damped_dob` or `sea_pd_dob` torque loop).
    scenario: PathBuf,
    /// Directory for analysis.json and the figures (created if missing).
    #[arg(long)]
    out: PathBuf,
    /// The link side of the torque-loop analysis.
    #[arg(long, value_enum, default_value_t = Link::Free)]
    link: Link,
    /// Lowest frequency [Hz].
    #[arg(long, default_value_t = 0.1)]
    low_hz: f64,
    /// Highest frequency [Hz] (default: 0.99 × the Nyquist frequency of the control rate).
    #[arg(long)]
    high_hz: Option<f64>,
    /// Frequencies on the logarithmic grid.
    #[arg(long, default_value_t = AnalyzeOptions::default().points)]
    points: usize,
    /// Skip the search for the largest stable L_dob.
    #[arg(long)]
    no_gain_search: bool,
    /// Also measure τ_j/τ_d of every joint by simulation (a chirp on its reference, the
    /// nonlinear plant as the scenario has it; one run per joint).
    #[arg(long)]
    measure: bool,
    /// Chirp amplitude of --measure [N·m].
    #[arg(long, default_value_t = MeasureOptions::default().amplitude)]
    measure_amplitude: f64,
    /// Chirp band of --measure [Hz], start and end.
    #[arg(long, num_args = 2, default_values_t = [MeasureOptions::default().f0, MeasureOptions::default().f1])]
    measure_band: Vec<f64>,
    /// Chirp length of --measure [s].
    #[arg(long, default_value_t = MeasureOptions::default().duration)]
    measure_duration: f64,
}

/// The factors on D_j of the passivity study.
const DAMPING_SCALES: [f64; 5] = [0.25, 0.5, 1.0, 2.0, 4.0];

/// analysis.json.
#[derive(Serialize)]
struct Report<'a> {
    scenario: &'a str,
    torque_loop: &'a Analysis,
    #[serde(skip_serializing_if = "Option::is_none")]
    impedance: Option<Vec<Impedance>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    damping_study: Option<Vec<DampingCase>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    measured: Option<Vec<MeasuredJoint>>,
}

#[derive(Serialize)]
struct MeasuredJoint {
    joint: String,
    tracking: EmpiricalResponse,
}

pub fn run(args: &Args) -> Result<Value, Box<dyn Error>> {
    let start = Instant::now();
    let scenario = Scenario::from_file(&args.scenario)?;
    let condition = match args.link {
        Link::Free => LinkCondition::Free,
        Link::Blocked => LinkCondition::Blocked,
    };
    let out = OutputDir::open(&args.out)?;
    let setup = LoopSetup::from_scenario(&scenario, condition)?;
    let options = AnalyzeOptions {
        low_hz: args.low_hz,
        high_hz: args.high_hz,
        points: args.points,
        observer_gain_search: !args.no_gain_search,
    };
    let analysis = analyze(&setup, &options)?;
    let grid = options.grid(setup.control_period)?;
    // The D_j study needs a damper to scale (a standard SEA has none).
    let damped = setup.damping.iter().any(|d| *d != 0.0);
    let (rendered, study) = match setup.compliance {
        Some(_) => (
            Some(impedance(&setup, &grid)?),
            match damped {
                true => Some(damping_study(&setup, &DAMPING_SCALES, &grid)?),
                false => None,
            },
        ),
        None => (None, None),
    };
    let measured = match args.measure {
        true => Some(measured_responses(args, &scenario, &setup)?),
        false => None,
    };
    let analysis_time = start.elapsed().as_secs_f64();
    let figures = JointFigures {
        out: &out,
        scenario: &scenario.name,
        link: match condition {
            LinkCondition::Free => "free",
            LinkCondition::Blocked => "blocked",
        },
        measured: measured.as_deref(),
        rendered: rendered.as_deref(),
    }
    .draw_all(&analysis)?;
    let mut summary = summary(args, &analysis, rendered.as_deref(), figures, analysis_time);
    out.write_json(
        "analysis.json",
        &Report {
            scenario: &scenario.name,
            torque_loop: &analysis,
            impedance: rendered,
            damping_study: study,
            measured,
        },
    )?;
    out.commit()?;
    summary["wall_time_s"] = json!(start.elapsed().as_secs_f64());
    Ok(summary)
}

/// With `--measure`: τ_j/τ_d of every joint measured by simulation.
fn measured_responses(
    args: &Args,
    scenario: &Scenario,
    setup: &LoopSetup,
) -> Result<Vec<MeasuredJoint>, Box<dyn Error>> {
    let options = MeasureOptions {
        amplitude: args.measure_amplitude,
        f0: args.measure_band[0],
        f1: args.measure_band[1],
        duration: args.measure_duration,
        ..MeasureOptions::default()
    };
    let mut joints = Vec::new();
    for (i, joint) in setup.joint_names.iter().enumerate() {
        joints.push(MeasuredJoint {
            joint: joint.clone(),
            tracking: measure(scenario, setup, i, &options)?,
        });
    }
    Ok(joints)
}

/// The printed summary: where analysis.json and the figures are, and per joint the
/// tracking, margins, L_dob limit and passivity.
fn summary(
    args: &Args,
    analysis: &Analysis,
    rendered: Option<&[Impedance]>,
    figures: Vec<String>,
    analysis_time_s: f64,
) -> Value {
    let joints: Vec<Value> = analysis
        .joints
        .iter()
        .enumerate()
        .map(|(i, j)| {
            json!({
                "joint": j.joint,
                "tracking": j.tracking,
                "margins": j.margins,
                "observer_gain": j.observer_gain,
                "passivity": rendered.map(|z| &z[i].passivity),
            })
        })
        .collect();
    json!({
        "analysis": args.out.join("analysis.json"),
        "figures": figures,
        "link": analysis.link,
        "torque_loop": analysis.torque_loop,
        "states": analysis.states,
        "spectral_radius": analysis.spectral_radius,
        "stable": analysis.stable,
        "joints": joints,
        "analysis_time_s": analysis_time_s,
    })
}

/// The figures of every joint, staged in `out`.
struct JointFigures<'a> {
    out: &'a OutputDir,
    /// The scenario's name, at the head of every title.
    scenario: &'a str,
    /// "free" or "blocked".
    link: &'a str,
    measured: Option<&'a [MeasuredJoint]>,
    rendered: Option<&'a [Impedance]>,
}

/// Why a figure could not be drawn (it crosses from the drawing threads).
type DrawError = Box<dyn Error + Send + Sync>;

impl JointFigures<'_> {
    /// Every joint's figures, the joints in parallel (drawing is most of the time); the
    /// file names in joint order.
    fn draw_all(&self, analysis: &Analysis) -> Result<Vec<String>, Box<dyn Error>> {
        let items: Vec<(usize, &JointAnalysis)> = analysis.joints.iter().enumerate().collect();
        let mut figures = Vec::new();
        for drawn in parallel_map(&items, None, &|| false, |&(i, j)| self.draw(i, j))? {
            let drawn = drawn.expect("nothing stops the drawing");
            figures.extend(drawn.map_err(|e| -> Box<dyn Error> { e })?);
        }
        Ok(figures)
    }

    /// Joint `i`'s figures: bode_, loop_, noise_ and (with a compliance law) impedance_.
    fn draw(&self, i: usize, joint: &JointAnalysis) -> Result<Vec<String>, DrawError> {
        let mut names = vec![
            self.tracking(i, joint)?,
            self.loop_gain(joint)?,
            self.noise(joint)?,
        ];
        if let Some(z) = self.rendered.map(|z| &z[i]) {
            names.push(self.impedance(joint, z)?);
        }
        Ok(names)
    }

    /// bode_JOINT.png: τ_j/τ_d, τ_j/τ_ext, τ_j/τ_f, and the measured τ_j/τ_d with its
    /// coherence.
    fn tracking(&self, i: usize, joint: &JointAnalysis) -> Result<String, DrawError> {
        let r = &joint.responses;
        let (tracking, motor, link) = (
            r.tracking.bode(),
            r.motor_torque.bode(),
            r.link_torque.as_ref().map(|l| l.bode()),
        );
        let mut curves = vec![("τ_j/τ_d (tracking)", &tracking)];
        if let Some(l) = &link {
            curves.push(("τ_j/τ_ext (link-side torque)", l));
        }
        curves.push(("τ_j/τ_f (motor-side torque)", &motor));
        let measured_joint = self.measured.map(|m| &m[i].tracking);
        let measured_bode = measured_joint.map(|m| sea::analysis::response::BodeData {
            frequency_hz: m.frequency_hz.clone(),
            magnitude_db: m.magnitude_db.clone(),
            phase_deg: m.phase_deg.clone(),
        });
        if let Some(m) = &measured_bode {
            curves.push(("τ_j/τ_d measured (ETF, free link)", m));
        }
        let coherence_series: Vec<(&str, &[f64], &[f64])> = measured_joint
            .map(|m| {
                vec![(
                    "γ² of the ETF",
                    m.frequency_hz.as_slice(),
                    m.coherence.as_slice(),
                )]
            })
            .unwrap_or_default();
        let extra: Vec<PanelSpec> = if coherence_series.is_empty() {
            Vec::new()
        } else {
            vec![PanelSpec {
                caption: "(c) coherence of the measurement",
                y_label: "γ²",
                series: &coherence_series,
                saturation: None,
            }]
        };
        let name = format!("bode_{}.png", joint.joint);
        bode_figure(
            &self.out.file(&name)?,
            &format!(
                "{}: joint {}, {} link",
                self.scenario, joint.joint, self.link
            ),
            &curves,
            &extra,
        )?;
        Ok(name)
    }

    /// loop_JOINT.png: the loop gain at the motor.
    fn loop_gain(&self, joint: &JointAnalysis) -> Result<String, DrawError> {
        let r = &joint.responses;
        let loop_gain = r.loop_gain.bode();
        let name = format!("loop_{}.png", joint.joint);
        bode_figure(
            &self.out.file(&name)?,
            &format!(
                "{}: loop gain at the motor of {}",
                self.scenario, joint.joint
            ),
            &[("L = −τ_m/u (loop broken at the motor)", &loop_gain)],
            &[],
        )?;
        Ok(name)
    }

    /// noise_JOINT.png: the torque-sensor error to τ_j and to τ_m.
    fn noise(&self, joint: &JointAnalysis) -> Result<String, DrawError> {
        let r = &joint.responses;
        let (to_joint, to_motor) = (
            r.noise_to_joint_torque.bode(),
            r.noise_to_motor_torque.bode(),
        );
        let name = format!("noise_{}.png", joint.joint);
        bode_figure(
            &self.out.file(&name)?,
            &format!(
                "{}: torque-sensor error at joint {}",
                self.scenario, joint.joint
            ),
            &[
                ("τ_j/n (true joint torque)", &to_joint),
                ("τ_m/n (motor command)", &to_motor),
            ],
            &[],
        )?;
        Ok(name)
    }

    /// impedance_JOINT.png: the stiffness S rendered by (31) against K_d + D_d s, and
    /// Re Z, passive where ≥ 0.
    fn impedance(&self, joint: &JointAnalysis, z: &Impedance) -> Result<String, DrawError> {
        let (s, target) = (z.stiffness.bode(), z.target_stiffness.bode());
        let target_real: Vec<f64> = z.target_impedance.value.iter().map(|v| v.re).collect();
        let f = z.impedance.frequency_hz.as_slice();
        let real = [
            ("Re Z (rendered damping)", f, z.real_part.as_slice()),
            ("D_d (target)", f, target_real.as_slice()),
        ];
        let name = format!("impedance_{}.png", joint.joint);
        bode_figure(
            &self.out.file(&name)?,
            &format!(
                "{}: impedance rendered at joint {} by (31)",
                self.scenario, joint.joint
            ),
            &[
                ("S = −τ_j/q (rendered)", &s),
                ("K_d + D_d s (target)", &target),
            ],
            &[PanelSpec {
                caption: "(c) Re Z = Re(S/jω): passive where ≥ 0",
                y_label: "Re Z [N·m·s/rad]",
                series: &real,
                saturation: None,
            }],
        )?;
        Ok(name)
    }
}
