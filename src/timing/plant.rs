//! One physics step of the SEA plant, free or falling onto a table, timed.

use super::within_limits;
use super::{median_ns, random_states, STATES};
use nalgebra::DVector;
use sea_dynamics::{self as dynamics, Model, SeaJoints, Workspace};
use std::sync::Arc;

/// Physics step of the simulator \[s\] (the default 10 kHz physics rate).
pub const PHYSICS_STEP: f64 = 1e-4;

/// The contact case of the `sim_step_*_contact_ns` keys: the robot at a fixed random pose
/// ([`random_states`], seed 7, [`within_limits`]), motor torques zero, above a table whose top is 5 cm below
/// the lowest point of its moving collision shapes: the robot falls onto the table and lies
/// on it. The MuJoCo reference (`tools/mujoco_reference.py --q0 --table-top`) builds the
/// same table under the same pose.
#[derive(Clone, Debug)]
pub struct ContactCase {
    /// The start pose.
    pub q0: DVector<f64>,
    /// Height of the table top \[m\].
    pub table_top: f64,
}

/// Depth of the table [`ContactCase::table`] \[m\].
pub const TABLE_DEPTH: f64 = 1.0;
/// Half-width of the square top of the table [`ContactCase::table`] \[m\].
pub const TABLE_HALF_WIDTH: f64 = 2.0;

impl ContactCase {
    /// The case for `model`, `None` when no moving body has a collision shape.
    pub fn new(model: &Model) -> Result<Option<Self>, sea_sim::SimError> {
        let q0 = within_limits(model, random_states(model.nv(), 7).swap_remove(0));
        Ok(sea_sim::lowest_point(model, &q0, &[])?.map(|lowest| Self {
            q0,
            table_top: lowest - 0.05,
        }))
    }

    /// The table: a box of 4 × 4 × 1 m centred under the base.
    pub fn table(&self) -> sea_sim::Obstacle {
        sea_sim::Obstacle::Box {
            name: "table".into(),
            size: nalgebra::Vector3::new(
                2.0 * TABLE_HALF_WIDTH,
                2.0 * TABLE_HALF_WIDTH,
                TABLE_DEPTH,
            ),
            placement: dynamics::Placement::new(
                nalgebra::Matrix3::identity(),
                nalgebra::Vector3::new(0.0, 0.0, self.table_top - TABLE_DEPTH / 2.0),
            ),
        }
    }
}

/// A plant step timing: median ns, and the share of the timed steps with a contact.
#[derive(Clone, Copy, Debug)]
pub struct PlantTiming {
    /// Median time of one physics step \[ns\].
    pub ns: f64,
    /// Share of the timed steps with a contact.
    pub contact_share: f64,
}

/// The link backend and time-stepping scheme of a timed plant step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlantScheme {
    /// The reduced-coordinate backend with this integrator.
    Reduced(sea_sim::Integrator),
    /// The rapier3d backend (split Euler, its only scheme).
    Rapier,
}

/// Median ns of one physics step of the SEA plant (motor side, coupling, link side) by
/// `scheme` (the reduced-coordinate backend with an integrator, or rapier), without the
/// controller (add `control_cycle_ns / 10` for the controller amortized at the default
/// 1 kHz control and 10 kHz physics rates). The plant starts at rest at a random pose
/// ([`within_limits`]) with
/// the springs preloaded by g(q) and is driven by that preload plus a 1 Hz sine of 5 % of
/// each torque limit; the simulation runs on through all batches. With `contact`, it starts
/// at [`ContactCase::q0`] among [`ContactCase::table`] with zero motor torque (it falls onto
/// the table), the reduced backend with the default [`sea_sim::ContactLaw`].
pub fn time_plant_step(
    model: &Model,
    sea: &SeaJoints,
    iters: usize,
    scheme: PlantScheme,
    contact: Option<&ContactCase>,
) -> Result<PlantTiming, sea_sim::SimError> {
    use sea_sim::{
        Actuation, ContactLaw, LinkBackend, RapierLinks, RapierOptions, ReducedLinks, SeaPlant,
    };
    let n = model.nv();
    let model = Arc::new(model.clone());
    let obstacles: Vec<_> = contact.iter().map(|c| c.table()).collect();
    let links: Box<dyn LinkBackend + Send> = if scheme == PlantScheme::Rapier {
        let options = RapierOptions::default();
        Box::new(RapierLinks::with_obstacles(
            model.clone(),
            sea,
            &obstacles,
            options,
            &[],
        )?)
    } else {
        Box::new(ReducedLinks::with_obstacles(
            model.clone(),
            sea,
            &obstacles,
            ContactLaw::default(),
            &[],
        )?)
    };
    let mut plant = SeaPlant::new(sea.clone(), links, Actuation::Sea)?;
    if let PlantScheme::Reduced(integrator) = scheme {
        plant.set_integrator(integrator)?;
    }
    let q0 = match contact {
        Some(case) => case.q0.clone(),
        None => within_limits(&model, random_states(n, 1).swap_remove(0)),
    };
    let preload = dynamics::gravity(&model, &mut Workspace::new(&model), &q0)?.clone();
    let torques: Vec<DVector<f64>> = match contact {
        Some(_) => vec![DVector::zeros(n)],
        None => (0..STATES)
            .map(|k| {
                let s = (std::f64::consts::TAU * k as f64 / STATES as f64).sin();
                DVector::from_fn(n, |i, _| {
                    preload[i] + 0.05 * sea.motor_torque_limit()[i] * s
                })
            })
            .collect(),
    };
    plant.set_state(&q0, &DVector::zeros(n), &preload)?;
    timed_steps(&mut plant, iters, |i, _, out| {
        out.copy_from(&torques[(i / 100) % torques.len()])
    })
}

/// [`median_ns`] of `plant`'s physics step under the motor torques `command(i, plant, τ_m)`
/// writes for call `i` (into a buffer of the joints' size), and the share of the steps with
/// a contact; the first failed step is the error.
pub(super) fn timed_steps<L: sea_sim::LinkBackend>(
    plant: &mut sea_sim::SeaPlant<L>,
    iters: usize,
    mut command: impl FnMut(usize, &sea_sim::SeaPlant<L>, &mut DVector<f64>),
) -> Result<PlantTiming, sea_sim::SimError> {
    let mut torque = DVector::zeros(plant.sea().dof());
    let mut failure = None;
    let (mut steps, mut touching) = (0usize, 0usize);
    let ns = median_ns(iters, |i| {
        if failure.is_none() {
            command(i, plant, &mut torque);
            match plant.step(&torque, None, PHYSICS_STEP) {
                Ok(()) => {
                    steps += 1;
                    touching += usize::from(!plant.links().contacts().is_empty());
                }
                Err(e) => failure = Some(e),
            }
        }
    });
    match failure {
        Some(e) => Err(e),
        None => Ok(PlantTiming {
            ns,
            contact_share: touching as f64 / steps.max(1) as f64,
        }),
    }
}
