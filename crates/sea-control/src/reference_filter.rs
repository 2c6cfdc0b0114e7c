//! The reference filter of the compliance laws: how a jump of the target enters τ_d
//! ([`ReferenceStep`]), and the critically damped second-order filter of the target,
//!
//! ```text
//! r̈ = ω² (r_t ⊖ r) − 2ω ṙ,   ω = 1/T,
//! ```
//!
//! integrated with semi-implicit Euler at the control period (ṙ ← ṙ + dt r̈, then r moves by
//! dt ṙ). `r_t ⊖ r` is the difference in the reference's own space: r_t − r for joint
//! positions and for a position ([`VectorReference`]); for an orientation
//! ([`OrientationReference`]) the rotation vector log(R_t R_rᵀ) from the filtered
//! orientation to the target, ṙ its world angular velocity and R_r ← exp(dt ω_r) R_r.
//! [`crate::JointCompliance`] filters q_d; [`crate::CartesianCompliance`] filters the pose
//! ([`PoseReference`]): the same filter on its position and on its orientation.

use crate::error::ControlError;
use nalgebra::allocator::Allocator;
use nalgebra::{
    DefaultAllocator, Dim, Matrix3, OVector, Rotation3, UnitQuaternion, Vector3, U1, U3,
};
use sea_dynamics::{so3, Placement};

/// How the target of a compliance law enters τ_d when it jumps (docs/paper.md: a step in q_d
/// puts an impulse into τ̇_d).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ReferenceStep {
    /// The target is used as given and treated as piecewise constant: τ_d jumps, and the
    /// impulse in τ̇_d (and τ̈_d) at the switch instant is dropped. The torque loop's
    /// integrator absorbs the jump. This is what the paper's simulation does.
    Ignore,
    /// The target passes through a critically damped second-order filter with time
    /// constant `time_constant` \[s\]: τ_d stays continuous and τ̇_d, τ̈_d include the
    /// filtered reference's velocity and acceleration.
    Filter {
        /// T \[s\].
        time_constant: f64,
    },
}

/// A filtered reference: its state and how the filter moves it.
pub(crate) trait Reference {
    /// What it follows.
    type Target: ?Sized;
    /// The reference is the target as given ([`ReferenceStep::Ignore`]).
    fn follow(&mut self, target: &Self::Target);
    /// At rest at the target (the filter's first update, and the first after a reset).
    fn start_at(&mut self, target: &Self::Target);
    /// One semi-implicit Euler step of length `dt` of the filter with ω = `omega`.
    fn advance(&mut self, target: &Self::Target, omega: f64, dt: f64);
}

/// The filter of a [`Reference`], run as [`ReferenceStep`] says: the target as given, or
/// the critically damped filter, started at rest at the target on the first update and
/// after [`ReferenceFilter::reset`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct ReferenceFilter<R> {
    mode: ReferenceStep,
    primed: bool,
    reference: R,
}

impl<R: Reference> ReferenceFilter<R> {
    /// `reference` filtered as `mode` says; a time constant that is not positive and
    /// finite is an error.
    pub fn new(mode: ReferenceStep, reference: R) -> Result<Self, ControlError> {
        if let ReferenceStep::Filter { time_constant } = mode {
            if !(time_constant.is_finite() && time_constant > 0.0) {
                return Err(ControlError::InvalidConfig {
                    field: "reference filter time_constant",
                    joint: None,
                    reason: format!("must be positive, got {time_constant} s"),
                });
            }
        }
        Ok(Self {
            mode,
            primed: false,
            reference,
        })
    }

    /// Whether the reference moves on its own ([`ReferenceStep::Filter`]): its rates then
    /// enter τ̇_d and τ̈_d; otherwise they are zero.
    pub fn moving(&self) -> bool {
        matches!(self.mode, ReferenceStep::Filter { .. })
    }

    /// Starts the filter at rest at the target on the next update.
    pub fn reset(&mut self) {
        self.primed = false;
    }

    /// Advances by `dt` towards `target`.
    pub fn update(&mut self, target: &R::Target, dt: f64) {
        match self.mode {
            ReferenceStep::Ignore => self.reference.follow(target),
            ReferenceStep::Filter { .. } if !self.primed => self.reference.start_at(target),
            ReferenceStep::Filter { time_constant } => {
                self.reference.advance(target, 1.0 / time_constant, dt)
            }
        }
        self.primed = true;
    }

    /// The reference after the last update.
    pub fn reference(&self) -> &R {
        &self.reference
    }
}

/// The filter's acceleration r̈ = ω² e − 2ω ṙ of one coordinate, for the error e = r_t ⊖ r
/// and the rate ṙ.
#[inline]
fn acceleration(omega: f64, error: f64, rate: f64) -> f64 {
    omega * omega * error - 2.0 * omega * rate
}

/// A reference in a vector space (joint positions q_r, or the position p_r of a frame),
/// with its velocity and acceleration.
#[derive(Clone, Debug)]
pub(crate) struct VectorReference<D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    pub position: OVector<f64, D>,
    pub velocity: OVector<f64, D>,
    pub acceleration: OVector<f64, D>,
}

impl<D: Dim> VectorReference<D>
where
    DefaultAllocator: Allocator<D>,
{
    /// At the origin, at rest, with `dim` coordinates.
    pub fn zeros(dim: D) -> Self {
        Self {
            position: OVector::zeros_generic(dim, U1),
            velocity: OVector::zeros_generic(dim, U1),
            acceleration: OVector::zeros_generic(dim, U1),
        }
    }
}

/// A fixed-size reference is plain data (the pose filter is copied each cycle, and committed
/// only when the cycle succeeds).
impl Copy for VectorReference<U3> {}

impl<D: Dim> Reference for VectorReference<D>
where
    DefaultAllocator: Allocator<D>,
{
    type Target = OVector<f64, D>;

    fn follow(&mut self, target: &Self::Target) {
        self.position.copy_from(target);
    }

    fn start_at(&mut self, target: &Self::Target) {
        self.position.copy_from(target);
        self.velocity.fill(0.0);
        self.acceleration.fill(0.0);
    }

    fn advance(&mut self, target: &Self::Target, omega: f64, dt: f64) {
        for i in 0..target.len() {
            self.acceleration[i] =
                acceleration(omega, target[i] - self.position[i], self.velocity[i]);
            self.velocity[i] += dt * self.acceleration[i];
            self.position[i] += dt * self.velocity[i];
        }
    }
}

/// A reference orientation R_r with its world angular velocity ω_r and acceleration ω̇_r;
/// the state is a unit quaternion, R_r its rotation matrix.
#[derive(Clone, Copy, Debug)]
pub(crate) struct OrientationReference {
    orientation: UnitQuaternion<f64>,
    pub rotation: Matrix3<f64>,
    pub angular_velocity: Vector3<f64>,
    pub angular_acceleration: Vector3<f64>,
}

impl OrientationReference {
    /// At the identity, at rest.
    pub fn identity() -> Self {
        Self {
            orientation: UnitQuaternion::identity(),
            rotation: Matrix3::identity(),
            angular_velocity: Vector3::zeros(),
            angular_acceleration: Vector3::zeros(),
        }
    }
}

impl Reference for OrientationReference {
    type Target = Matrix3<f64>;

    fn follow(&mut self, target: &Matrix3<f64>) {
        self.rotation = *target;
    }

    fn start_at(&mut self, target: &Matrix3<f64>) {
        self.orientation =
            UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*target));
        self.rotation = self.orientation.to_rotation_matrix().into_inner();
        self.angular_velocity = Vector3::zeros();
        self.angular_acceleration = Vector3::zeros();
    }

    /// ω̇_r = ω² log(R_t R_rᵀ) − 2ω ω_r, ω_r ← ω_r + dt ω̇_r, R_r ← exp(dt ω_r) R_r.
    fn advance(&mut self, target: &Matrix3<f64>, omega: f64, dt: f64) {
        let error = so3::log(&(target * self.rotation.transpose()));
        for i in 0..3 {
            self.angular_acceleration[i] = acceleration(omega, error[i], self.angular_velocity[i]);
            self.angular_velocity[i] += dt * self.angular_acceleration[i];
        }
        self.orientation =
            UnitQuaternion::from_scaled_axis(dt * self.angular_velocity) * self.orientation;
        self.orientation.renormalize_fast();
        self.rotation = self.orientation.to_rotation_matrix().into_inner();
    }
}

/// The reference pose (p_r, R_r) of a frame: the filter on its position and on its
/// orientation.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PoseReference {
    pub position: VectorReference<U3>,
    pub orientation: OrientationReference,
}

impl PoseReference {
    /// At the identity placement, at rest.
    pub fn identity() -> Self {
        Self {
            position: VectorReference::zeros(U3),
            orientation: OrientationReference::identity(),
        }
    }

    /// The reference at t + h along its motion (second-order Taylor path):
    /// p_r + h ṗ_r + ½h² p̈_r and exp(h ω_r + ½h² ω̇_r) R_r.
    pub fn probe(&self, h: f64) -> (Vector3<f64>, Matrix3<f64>) {
        let h2 = 0.5 * h * h;
        let (p, r) = (&self.position, &self.orientation);
        let position = p.position + h * p.velocity + h2 * p.acceleration;
        let turn = h * r.angular_velocity + h2 * r.angular_acceleration;
        let rotation = Rotation3::new(turn).into_inner() * r.rotation;
        (position, rotation)
    }
}

impl Reference for PoseReference {
    type Target = Placement;

    fn follow(&mut self, target: &Placement) {
        self.position.follow(&target.translation);
        self.orientation.follow(&target.rotation);
    }

    fn start_at(&mut self, target: &Placement) {
        self.position.start_at(&target.translation);
        self.orientation.start_at(&target.rotation);
    }

    fn advance(&mut self, target: &Placement, omega: f64, dt: f64) {
        self.position.advance(&target.translation, omega, dt);
        self.orientation.advance(&target.rotation, omega, dt);
    }
}
