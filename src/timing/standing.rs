//! The floating-base robot standing on the ground, settled and then timed.

use super::plant::timed_steps;
use super::{PlantTiming, PHYSICS_STEP};
use nalgebra::DVector;
use sea_dynamics::{Model, SeaJoints};
use serde::Serialize;
use std::sync::Arc;

/// K_p of the `MotorHold` per unit K_j.
pub const HOLD_STIFFNESS_PER_SPRING: f64 = 5.0;
/// Simulated time of one settling round of [`StandingCase::settle`] \[s\].
pub const SETTLE_ROUND: f64 = 0.5;
/// Number of settling rounds of [`StandingCase::settle`].
pub const SETTLE_ROUNDS: usize = 3;
/// A stand is at rest when no joint moves faster than this [rad/s] and the base slower
/// than this in m/s and rad/s.
pub const REST_SPEED: f64 = 1e-3;

/// A PD on the motor side: τ_m = K_p (θ_d − θ) − K_v θ̇ per joint, K_p =
/// [`HOLD_STIFFNESS_PER_SPRING`] K_j, K_v = 2 √((K_p + K_j) B) (the motor critically
/// damped against a link held still; K_j and B the diagonal of the spec's). A PD on the
/// collocated motor is passive: with the springs it holds a posture at the series
/// stiffness K_p K_j / (K_p + K_j) and never drives the plant unstable.
#[derive(Clone, Debug)]
struct MotorHold {
    /// θ_d.
    target: DVector<f64>,
    /// K_p, K_v, and the springs' K_j.
    stiffness: DVector<f64>,
    damping: DVector<f64>,
    spring: DVector<f64>,
}

impl MotorHold {
    fn new(sea: &SeaJoints, target: DVector<f64>) -> Self {
        let spring = sea.stiffness().diagonal();
        let stiffness = &spring * HOLD_STIFFNESS_PER_SPRING;
        let damping = DVector::from_fn(spring.len(), |i, _| {
            2.0 * ((stiffness[i] + spring[i]) * sea.motor_inertia()[(i, i)]).sqrt()
        });
        Self {
            target,
            stiffness,
            damping,
            spring,
        }
    }

    /// The joints' stiffness of the hold in series with the springs, K_p K_j / (K_p + K_j).
    fn series_stiffness(&self) -> DVector<f64> {
        self.stiffness
            .zip_map(&self.spring, |kp, kj| kp * kj / (kp + kj))
    }

    /// τ_m for the motor state of `plant` into `out` (no allocation).
    fn command<L: sea_sim::LinkBackend>(
        &self,
        plant: &sea_sim::SeaPlant<L>,
        out: &mut DVector<f64>,
    ) {
        let (theta, theta_dot) = (plant.motor_position(), plant.motor_velocity());
        for i in 0..out.len() {
            out[i] =
                self.stiffness[i] * (self.target[i] - theta[i]) - self.damping[i] * theta_dot[i];
        }
    }
}

/// The settled state of a [`StandingCase`]: what the MuJoCo reference starts from.
#[derive(Clone, Debug, Serialize)]
pub struct Stand {
    /// Base position \[m\].
    pub base_position: [f64; 3],
    /// Base orientation (quaternion w, x, y, z).
    pub base_quaternion_wxyz: [f64; 4],
    /// Per joint: its position q \[rad\], the torque τ_j it carries [N·m] and the stiffness
    /// kp that holds it [N·m/rad] (the hold's series stiffness, `MotorHold`).
    pub joints: serde_json::Map<String, serde_json::Value>,
    /// The most a joint moved away from the stance while settling \[rad\].
    #[serde(skip)]
    pub posture_error: f64,
    /// The links touching the ground at rest.
    #[serde(skip)]
    pub contacts: usize,
}

/// The case of `sim_step_floating_contact_ns`: a floating-base robot standing on a ground
/// plane z = 0 in the joint posture `stance` (the reduced backend with the default
/// [`sea_sim::ContactLaw`], the implicit-midpoint plant step, every URDF collision shape),
/// held by a `MotorHold` (computed every physics step, inside the timing).
pub struct StandingCase {
    plant: sea_sim::SeaPlant<sea_sim::ReducedLinks>,
    hold: MotorHold,
    /// The settled state.
    pub stand: Stand,
}

impl StandingCase {
    /// Puts the robot at rest with the base level, its lowest collision point on the ground
    /// and the springs undeflected, and lets it settle: [`SETTLE_ROUNDS`] rounds of
    /// [`SETTLE_ROUND`], after each the hold's target moved by the posture's sag (θ_d +=
    /// stance − q), so that it ends standing in `stance` up to the last round's sag. An
    /// error if the robot has no collision shape or is not at rest at the end
    /// ([`REST_SPEED`]).
    pub fn settle(
        model: &Model,
        sea: &SeaJoints,
        stance: &DVector<f64>,
    ) -> Result<Self, sea_sim::SimError> {
        use sea_sim::{Actuation, BaseState, ContactLaw, LinkBackend, Obstacle, ReducedLinks};
        let model = Arc::new(model.clone());
        let n = model.joints().len();
        let invalid = |reason: String| sea_sim::SimError::InvalidConfig {
            field: "stance".into(),
            reason,
        };
        if stance.len() != n || !stance.iter().all(|x| x.is_finite()) {
            return Err(invalid(format!(
                "needs {n} finite joint positions, got {:?}",
                stance.as_slice()
            )));
        }
        let mut q = model.neutral_configuration();
        q.rows_mut(model.nq() - n, n).copy_from(stance);
        let lowest = sea_sim::lowest_point(&model, &q, &[])?
            .ok_or_else(|| invalid("no moving body has a collision shape to stand on".into()))?;
        let ground = Obstacle::Plane {
            name: "ground".into(),
            normal: nalgebra::Vector3::z(),
            offset: 0.0,
        };
        let mut links = ReducedLinks::with_obstacles(
            model.clone(),
            sea,
            &[ground],
            ContactLaw::default(),
            &[],
        )?;
        links.set_base(&BaseState::at_rest(
            nalgebra::Vector3::new(0.0, 0.0, -lowest),
            nalgebra::UnitQuaternion::identity(),
        ))?;
        let mut plant = sea_sim::SeaPlant::new(sea.clone(), links, Actuation::Sea)?;
        let zero = DVector::zeros(n);
        plant.set_state(stance, &zero, &zero)?;
        let mut hold = MotorHold::new(sea, stance.clone());
        let mut torque = zero.clone();
        let steps = (SETTLE_ROUND / PHYSICS_STEP).round() as usize;
        for _ in 0..SETTLE_ROUNDS {
            for _ in 0..steps {
                hold.command(&plant, &mut torque);
                plant.step(&torque, None, PHYSICS_STEP)?;
            }
            hold.target += stance - plant.links().position();
        }
        let links = plant.links();
        let base = links.base().expect("a floating model has a base");
        let joint_speed = links.velocity().amax();
        let base_speed = base
            .linear_velocity
            .norm()
            .max(base.angular_velocity.norm());
        if joint_speed > REST_SPEED || base_speed > REST_SPEED {
            return Err(invalid(format!(
                "the robot is not at rest after {} s standing (fastest joint {joint_speed:.2e} \
                 rad/s, base {base_speed:.2e}); it does not stand in this posture",
                SETTLE_ROUNDS as f64 * SETTLE_ROUND
            )));
        }
        let q = base.orientation.quaternion();
        let kp = hold.series_stiffness();
        let joints = model
            .joint_names()
            .enumerate()
            .map(|(i, name)| {
                let joint = serde_json::json!({
                    "q": links.position()[i],
                    "tau": plant.joint_torque()[i],
                    "kp": kp[i],
                });
                (name.to_string(), joint)
            })
            .collect();
        let stand = Stand {
            base_position: base.position.into(),
            base_quaternion_wxyz: [q.w, q.i, q.j, q.k],
            joints,
            posture_error: (links.position() - stance).amax(),
            contacts: links.contacts().len(),
        };
        Ok(Self { plant, hold, stand })
    }

    /// Median ns of one physics step of the standing robot, the hold's τ_m computed in each
    /// (without a controller), from the settled state on through all batches.
    pub fn time(&mut self, iters: usize) -> Result<PlantTiming, sea_sim::SimError> {
        let hold = &self.hold;
        timed_steps(&mut self.plant, iters, |_, plant, out| {
            hold.command(plant, out)
        })
    }
}
