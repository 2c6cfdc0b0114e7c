//! Preallocated buffers for the algorithms (Pinocchio's `Data`, MuJoCo's `mjData`): created
//! once per model, then every algorithm runs without touching the heap.

use crate::inertia::Inertia;
use crate::model::Model;
use crate::placement::Placement;
use crate::spatial::{Force, Motion};
use nalgebra::{DMatrix, DVector, Matrix6, Vector3};

/// Where the robot is: the state-dependent quantities of one model.
#[derive(Clone, Debug)]
pub struct Workspace {
    /// Body frames in their parent body frames at the last `q` of the RNEA.
    pub(crate) local: Vec<Placement>,
    /// Body frames in the world at the last `q`.
    pub(crate) world: Vec<Placement>,
    /// Named frames in the world (after [`crate::frame_placements`]).
    pub(crate) frames_world: Vec<Placement>,
    /// Joint motion axes in world coordinates, one per velocity coordinate (the columns
    /// of every joint's S).
    pub(crate) axes: Vec<Motion>,
    /// Their time derivatives Ṡ = v_i × S (world), v_i the velocity of the joint's body.
    pub(crate) axis_rates: Vec<Motion>,
    /// Body spatial velocities (body coordinates after the RNEA, world coordinates after
    /// [`crate::gravity_and_rate`]).
    pub(crate) velocity: Vec<Motion>,
    pub(crate) acceleration: Vec<Motion>,
    pub(crate) force: Vec<Force>,
    /// Rates of the gravity wrenches' moments ([`crate::gravity_and_rate`]; their forces
    /// are constant).
    pub(crate) moment_rate: Vec<Vector3<f64>>,
    /// Body inertias in world coordinates, then composite (subtree) inertias.
    pub(crate) composite: Vec<Inertia>,
    /// Composite Coriolis matrices B_i (world, angular-first 6×6).
    pub(crate) coriolis_composite: Vec<Matrix6<f64>>,
    pub(crate) tau: DVector<f64>,
    pub(crate) gravity: DVector<f64>,
    pub(crate) gravity_rate: DVector<f64>,
    pub(crate) nle: DVector<f64>,
    pub(crate) ddq: DVector<f64>,
    pub(crate) mass_matrix: DMatrix<f64>,
    pub(crate) coriolis: DMatrix<f64>,
    pub(crate) factor: DMatrix<f64>,
    pub(crate) jacobian: DMatrix<f64>,
}

impl Workspace {
    /// Buffers sized for `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.nv();
        let bodies = model.nbodies();
        Self {
            local: vec![Placement::identity(); bodies],
            world: vec![Placement::identity(); bodies],
            frames_world: vec![Placement::identity(); model.frames().len()],
            axes: vec![Motion::zero(); n],
            axis_rates: vec![Motion::zero(); n],
            velocity: vec![Motion::zero(); bodies],
            acceleration: vec![Motion::zero(); bodies],
            force: vec![Force::zero(); bodies],
            moment_rate: vec![Vector3::zeros(); bodies],
            composite: vec![Inertia::zero(); bodies],
            coriolis_composite: vec![Matrix6::zeros(); bodies],
            tau: DVector::zeros(n),
            gravity: DVector::zeros(n),
            gravity_rate: DVector::zeros(n),
            nle: DVector::zeros(n),
            ddq: DVector::zeros(n),
            mass_matrix: DMatrix::zeros(n, n),
            coriolis: DMatrix::zeros(n, n),
            factor: DMatrix::zeros(n, n),
            jacobian: DMatrix::zeros(6, n),
        }
    }

    /// World placement of body `i` (joint `i`'s frame) after forward kinematics.
    pub fn body_placement(&self, i: usize) -> &Placement {
        &self.world[i]
    }

    /// World placement of frame `f` after [`crate::frame_placements`].
    pub fn frame_placement(&self, f: usize) -> &Placement {
        &self.frames_world[f]
    }

    /// World motion axis of velocity coordinate `i` (for a fixed base: of joint `i`) after
    /// [`crate::joint_jacobians`] (or any algorithm working in world coordinates).
    pub fn joint_axis(&self, i: usize) -> &Motion {
        &self.axes[i]
    }

    /// The rate Ṡ_i = v_i × S_i of joint `i`'s world motion axis after
    /// [`crate::gravity_and_rate`].
    pub fn joint_axis_rate(&self, i: usize) -> &Motion {
        &self.axis_rates[i]
    }

    /// The world spatial velocity of body `i` (angular velocity, and the linear velocity of
    /// the body point at the world origin) after [`crate::gravity_and_rate`].
    pub fn body_velocity(&self, i: usize) -> &Motion {
        &self.velocity[i]
    }
}
