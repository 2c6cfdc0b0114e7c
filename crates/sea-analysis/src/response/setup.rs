//! What the linearisation needs from a scenario: the rates, the sensor delay, the SEA
//! parameters, the link-side dynamics linearised at the initial state, the estimator's
//! filters, the outer loop and the torque-loop gains — read from the same scenario
//! sections and resolved objects the simulator builds its run from.

use crate::error::AnalyzeError;
use nalgebra::{DMatrix, DVector};
use sea_control::{
    AccelerationSource, EstimatorConfig, GravityCompensation, LinkMotionCompensation,
};
use sea_dynamics::{forward_dynamics, gravity_and_rate, Model, Workspace};
use sea_runs::scenario::{ControlSection, OuterLoopSection, TorqueLoopSection};
use sea_runs::Scenario;
use sea_sim::Simulation;
use serde::Serialize;

/// What the link side does in the linearisation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LinkCondition {
    /// The link dynamics (26) linearised at the initial state: M(q₀), the gravity
    /// stiffness ∂g/∂q, the link damping D_l and the end stops the initial state touches
    /// (at or beyond a stop: its spring-damper is engaged).
    Free,
    /// The link held at q₀ (q̇ ≡ 0): the torque-control bench test, and the case in which
    /// the paper's transfer functions (9) and (18) hold exactly.
    Blocked,
}

/// The torque loop with its gains, per joint.
#[derive(Clone, Debug, PartialEq)]
pub enum TorqueLaw {
    /// The damped-SEA DOB loop (20) corrected, (21): L_nom, L_dob.
    DampedDob {
        /// L_nom [1/s].
        nominal: DVector<f64>,
        /// L_dob [1/s].
        observer: DVector<f64>,
    },
    /// The standard-SEA PD + DOB loop (29)–(30): L_nom,v, L_nom,p, L_dob.
    SeaPdDob {
        /// L_nom,v [1/s].
        nominal_velocity: DVector<f64>,
        /// L_nom,p [1/s²].
        nominal_position: DVector<f64>,
        /// L_dob [1/s].
        observer: DVector<f64>,
    },
}

impl TorqueLaw {
    /// The scenario key of the law.
    pub fn kind(&self) -> &'static str {
        match self {
            TorqueLaw::DampedDob { .. } => "damped_dob",
            TorqueLaw::SeaPdDob { .. } => "sea_pd_dob",
        }
    }

    /// L_dob of every joint.
    pub fn observer_gain(&self) -> &DVector<f64> {
        match self {
            TorqueLaw::DampedDob { observer, .. } | TorqueLaw::SeaPdDob { observer, .. } => {
                observer
            }
        }
    }

    /// L_dob of every joint, to change.
    pub fn observer_gain_mut(&mut self) -> &mut DVector<f64> {
        match self {
            TorqueLaw::DampedDob { observer, .. } | TorqueLaw::SeaPdDob { observer, .. } => {
                observer
            }
        }
    }
}

/// The joint compliance (31), linearised: τ_d = −K_d q − D_d q̇ (+ ∂g/∂q q with g at the
/// measured configuration; g(q_d) is constant while the target is).
#[derive(Clone, Debug, PartialEq)]
pub struct ComplianceLaw {
    /// K_d [N·m/rad].
    pub stiffness: DVector<f64>,
    /// D_d [N·m·s/rad].
    pub damping: DVector<f64>,
    /// Where g is evaluated.
    pub gravity: GravityCompensation,
    /// Where q̈ in τ̇_d comes from.
    pub acceleration: AccelerationSource,
}

/// The linearised link side at the initial state: q̈ = J_q Δq + J_v Δq̇ + J_τ Δτ from the
/// forward dynamics M⁻¹(τ − C q̇ − g) (sea-dynamics' [`forward_dynamics`], differentiated
/// numerically about (q₀, q̇₀, τ_j(0))), which the estimator's model acceleration also is.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkLinearisation {
    /// ∂q̈/∂q [1/s²].
    pub position: DMatrix<f64>,
    /// ∂q̈/∂q̇ [1/s].
    pub velocity: DMatrix<f64>,
    /// ∂q̈/∂τ = M(q₀)⁻¹.
    pub torque: DMatrix<f64>,
    /// ∂g/∂q at q₀ [N·m/rad].
    pub gravity_stiffness: DMatrix<f64>,
    /// D_l plus the damping of the engaged end stops [N·m·s/rad].
    pub damping: DVector<f64>,
    /// The stiffness of the engaged end stops [N·m/rad].
    pub stop_stiffness: DVector<f64>,
}

/// Everything the sampled-data loop model is built from (see [`super::ClosedLoop`]).
#[derive(Clone, Debug, PartialEq)]
pub struct LoopSetup {
    /// Joint names, in coordinate order.
    pub joint_names: Vec<String>,
    /// The control period T \[s\].
    pub control_period: f64,
    /// Physics steps per control period.
    pub substeps: usize,
    /// Sensor delay in control samples.
    pub delay_samples: usize,
    /// B.
    pub motor_inertia: DMatrix<f64>,
    /// K_j.
    pub stiffness: DMatrix<f64>,
    /// D_j.
    pub damping: DMatrix<f64>,
    /// The viscous part b of the motor friction [N·m·s/rad]. Coulomb and Stribeck friction
    /// have no linearisation at rest (stiction): they are left out and enter as the
    /// motor-side disturbance τ_f instead.
    pub motor_viscous: DVector<f64>,
    /// The link side.
    pub link: LinkLinearisation,
    /// Free or blocked link.
    pub condition: LinkCondition,
    /// The estimator's filters.
    pub estimator: EstimatorConfig,
    /// The B q̈ term of the torque loop.
    pub compensation: LinkMotionCompensation,
    /// The torque loop and its gains.
    pub law: TorqueLaw,
    /// The outer loop when it is a joint compliance (31) (the impedance analysis needs it;
    /// the torque-loop responses cut it and drive τ_d directly).
    pub compliance: Option<ComplianceLaw>,
}

impl LoopSetup {
    /// The loop of `scenario` (relative paths from its directory), linearised at its initial state
    /// with the link `condition`. The scenario is built as `sea simulate` builds it, so
    /// every key is checked by the simulator's own code, but on the reduced-coordinate
    /// backend without obstacles: the link side is linearised from sea-dynamics' forward
    /// dynamics (which the reduced backend integrates), contacts with the world are not
    /// (the initial state is taken to be out of contact), and the physics step modelled
    /// is the implicit midpoint rule (a rapier scenario's split-Euler step differs from it
    /// by O(h) per step).
    pub fn from_scenario(
        scenario: &Scenario,
        condition: LinkCondition,
    ) -> Result<Self, AnalyzeError> {
        let ControlSection::ClosedLoop {
            estimator,
            outer_loop,
            torque_loop,
        } = &scenario.control
        else {
            return Err(AnalyzeError::Unsupported {
                key: "control.mode",
                reason: "an open-loop scenario has no feedback loop to analyse; use mode = \"closed_loop\"".into(),
            });
        };
        let mut reduced = scenario.clone();
        reduced.backend = sea_runs::scenario::BackendKind::Reduced;
        reduced.integrator = None;
        reduced.obstacles.clear();
        reduced.contact = Default::default();
        let simulation = reduced.build()?;
        let n = simulation.joint_names().len();
        let law = match torque_loop {
            TorqueLoopSection::DampedDob {
                nominal, observer, ..
            } => TorqueLaw::DampedDob {
                nominal: nominal.expand("control.torque_loop.nominal", n)?,
                observer: observer.expand("control.torque_loop.observer", n)?,
            },
            TorqueLoopSection::SeaPdDob {
                nominal_velocity,
                nominal_position,
                observer,
                ..
            } => TorqueLaw::SeaPdDob {
                nominal_velocity: nominal_velocity
                    .expand("control.torque_loop.nominal_velocity", n)?,
                nominal_position: nominal_position
                    .expand("control.torque_loop.nominal_position", n)?,
                observer: observer.expand("control.torque_loop.observer", n)?,
            },
            TorqueLoopSection::Ideal => {
                return Err(AnalyzeError::Unsupported {
                    key: "control.torque_loop.kind",
                    reason: "the ideal torque source has no torque dynamics (τ_j ≡ τ_d); analyse \"damped_dob\" or \"sea_pd_dob\"".into(),
                })
            }
        };
        let compensation = match torque_loop {
            TorqueLoopSection::DampedDob { compensation, .. }
            | TorqueLoopSection::SeaPdDob { compensation, .. } => (*compensation).into(),
            TorqueLoopSection::Ideal => LinkMotionCompensation::Off,
        };
        let compliance = match outer_loop.as_ref() {
            OuterLoopSection::JointCompliance {
                stiffness,
                damping,
                gravity,
                acceleration,
                ..
            } => Some(ComplianceLaw {
                stiffness: stiffness.expand("control.outer_loop.stiffness", n)?,
                damping: damping.expand("control.outer_loop.damping", n)?,
                gravity: (*gravity).into(),
                acceleration: (*acceleration).into(),
            }),
            OuterLoopSection::CartesianCompliance { .. }
            | OuterLoopSection::TorqueReference { .. } => None,
        };
        Self::from_simulation(
            &simulation,
            scenario.sensors.delay_samples,
            estimator.config()?,
            compensation,
            law,
            compliance,
            condition,
        )
    }

    /// The loop of a built `simulation` with the given controller settings.
    pub fn from_simulation(
        simulation: &Simulation,
        delay_samples: usize,
        estimator: EstimatorConfig,
        compensation: LinkMotionCompensation,
        law: TorqueLaw,
        compliance: Option<ComplianceLaw>,
        condition: LinkCondition,
    ) -> Result<Self, AnalyzeError> {
        let sea = simulation.sea_joints();
        let n = sea.dof();
        let links = simulation.plant().links();
        let q0 = links.position().clone();
        let v0 = links.velocity().clone();
        if let Some(i) = v0.iter().position(|v| *v != 0.0) {
            return Err(AnalyzeError::Unsupported {
                key: "initial.qd",
                reason: format!(
                    "joint '{}' starts moving ({} rad/s): the loop is linearised about a state at rest",
                    sea.joint_names()[i],
                    v0[i]
                ),
            });
        }
        let rates = simulation.rates();
        let mut link = linearise_links(simulation.model(), &q0, simulation.plant().joint_torque())?;
        for (i, stop) in sea.end_stops().iter().enumerate() {
            link.damping[i] += sea.link_damping()[i];
            if let Some(stop) = stop {
                if q0[i] >= stop.upper || q0[i] <= stop.lower {
                    link.stop_stiffness[i] = stop.stiffness;
                    link.damping[i] += stop.damping;
                }
            }
        }
        Ok(Self {
            joint_names: sea.joint_names().to_vec(),
            control_period: rates.control_period(),
            substeps: rates.substeps()?,
            delay_samples,
            motor_inertia: sea.motor_inertia().clone(),
            stiffness: sea.stiffness().clone(),
            damping: sea.damping().clone(),
            motor_viscous: DVector::from_iterator(n, sea.friction().iter().map(|f| f.viscous)),
            link,
            condition,
            estimator,
            compensation,
            law,
            compliance,
        })
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.joint_names.len()
    }

    /// Checks that the fields fit together: every matrix n × n and every vector of n entries
    /// (n the number of joints), all finite, a positive control period and at least one
    /// physics step per period. A setup built by [`LoopSetup::from_scenario`] always passes;
    /// the fields are public, so the loop model checks a hand-built one before using it.
    pub fn check(&self) -> Result<(), AnalyzeError> {
        let n = self.dof();
        let bad = |field: &'static str, reason: String| Err(AnalyzeError::Setup { field, reason });
        if !(self.control_period.is_finite() && self.control_period > 0.0) {
            return bad(
                "control_period",
                format!("{} s is not a positive time", self.control_period),
            );
        }
        if self.substeps == 0 {
            return bad(
                "substeps",
                "at least one physics step per control period".into(),
            );
        }
        let link = &self.link;
        let matrices = [
            ("motor_inertia", &self.motor_inertia),
            ("stiffness", &self.stiffness),
            ("damping", &self.damping),
            ("link.position", &link.position),
            ("link.velocity", &link.velocity),
            ("link.torque", &link.torque),
            ("link.gravity_stiffness", &link.gravity_stiffness),
        ];
        let mut vectors = vec![
            ("motor_viscous", &self.motor_viscous),
            ("link.damping", &link.damping),
            ("link.stop_stiffness", &link.stop_stiffness),
        ];
        match &self.law {
            TorqueLaw::DampedDob { nominal, observer } => {
                vectors.extend([("law.nominal", nominal), ("law.observer", observer)])
            }
            TorqueLaw::SeaPdDob {
                nominal_velocity,
                nominal_position,
                observer,
            } => vectors.extend([
                ("law.nominal_velocity", nominal_velocity),
                ("law.nominal_position", nominal_position),
                ("law.observer", observer),
            ]),
        }
        if let Some(c) = &self.compliance {
            vectors.extend([
                ("compliance.stiffness", &c.stiffness),
                ("compliance.damping", &c.damping),
            ]);
        }
        for (field, m) in matrices {
            if m.shape() != (n, n) {
                return bad(
                    field,
                    format!("{}×{} for {n} joint(s)", m.nrows(), m.ncols()),
                );
            }
            if let Some(x) = m.iter().find(|x| !x.is_finite()) {
                return bad(field, format!("{x} is not finite"));
            }
        }
        for (field, v) in vectors {
            if v.len() != n {
                return bad(field, format!("{} entries for {n} joint(s)", v.len()));
            }
            if let Some(x) = v.iter().find(|x| !x.is_finite()) {
                return bad(field, format!("{x} is not finite"));
            }
        }
        Ok(())
    }

    /// The index of joint `name`.
    pub fn joint_index(&self, name: &str) -> Result<usize, AnalyzeError> {
        self.joint_names
            .iter()
            .position(|j| j == name)
            .ok_or_else(|| AnalyzeError::Joint {
                joint: name.into(),
                reason: format!(
                    "not a joint of the scenario's robot ({})",
                    self.joint_names.join(", ")
                ),
            })
    }
}

/// The forward dynamics linearised about (q₀, 0, τ₀) by central differences (step 10⁻⁶
/// relative), and ∂g/∂q from [`gravity_and_rate`] along each unit velocity (exact).
fn linearise_links(
    model: &Model,
    q0: &DVector<f64>,
    tau0: &DVector<f64>,
) -> Result<LinkLinearisation, AnalyzeError> {
    let n = q0.len();
    let mut ws = Workspace::new(model);
    let dynamics = |e: sea_dynamics::DynamicsError| AnalyzeError::Dynamics(e.to_string());
    let v0 = DVector::zeros(n);
    let mut jacobian = |which: usize, scale: f64| -> Result<DMatrix<f64>, AnalyzeError> {
        let mut out = DMatrix::zeros(n, n);
        for j in 0..n {
            let step = 1e-6 * scale;
            let mut eval = |sign: f64| -> Result<DVector<f64>, AnalyzeError> {
                let (mut q, mut v, mut t) = (q0.clone(), v0.clone(), tau0.clone());
                match which {
                    0 => q[j] += sign * step,
                    1 => v[j] += sign * step,
                    _ => t[j] += sign * step,
                }
                Ok(forward_dynamics(model, &mut ws, &q, &v, &t)
                    .map_err(dynamics)?
                    .clone())
            };
            let column = (eval(1.0)? - eval(-1.0)?) / (2.0 * step);
            out.set_column(j, &column);
        }
        Ok(out)
    };
    let position = jacobian(0, 1.0)?;
    let velocity = jacobian(1, 1.0)?;
    let torque = jacobian(2, 1.0 + tau0.amax())?;
    let mut gravity_stiffness = DMatrix::zeros(n, n);
    for j in 0..n {
        let mut e = DVector::zeros(n);
        e[j] = 1.0;
        let (_, rate) = gravity_and_rate(model, &mut ws, q0, &e)
            .map_err(|e| AnalyzeError::Dynamics(e.to_string()))?;
        gravity_stiffness.set_column(j, rate);
    }
    for (what, m) in [
        ("∂q̈/∂q", &position),
        ("∂q̈/∂q̇", &velocity),
        ("M⁻¹", &torque),
        ("∂g/∂q", &gravity_stiffness),
    ] {
        if let Some(x) = m.iter().find(|x| !x.is_finite()) {
            return Err(AnalyzeError::NotFinite {
                what: format!("the link-side linearisation {what}"),
                value: *x,
            });
        }
    }
    Ok(LinkLinearisation {
        position,
        velocity,
        torque,
        gravity_stiffness,
        damping: DVector::zeros(n),
        stop_stiffness: DVector::zeros(n),
    })
}

/// `Ok` if `joint` indexes one of `n` joints, else an error naming the index.
pub(crate) fn check_joint_index(joint: usize, n: usize) -> Result<(), AnalyzeError> {
    if joint < n {
        Ok(())
    } else {
        Err(AnalyzeError::InvalidOption {
            option: "joint",
            reason: format!("index {joint}, the loop has {n} joint(s)"),
        })
    }
}
