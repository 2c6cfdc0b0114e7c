//! An SEA spec for any fixed-base robot, scaled to the link inertias its joints drive: the
//! spec `sea bench` uses when none is given, so that every URDF gets plausible actuators.

use crate::error::DimensionError;
use crate::model::Model;
use crate::sea_spec::{EndStopSpec, JointSpec, SeaSpec};
use crate::workspace::Workspace;
use crate::{gravity, mass_matrix};
use nalgebra::DVector;
use std::f64::consts::TAU;

/// Frequency of the scaled spring with the link locked \[Hz\].
pub const SCALED_SPRING_HZ: f64 = 20.0;
/// Frequency of the scaled end stop on the link inertia \[Hz\].
pub const SCALED_END_STOP_HZ: f64 = 100.0;

/// The scaled spec of `model`. Per joint j, with I_j = M(0)_jj (the inertia of the subtree
/// about joint j's axis at q = 0, the rest of the arm locked; at least 1e-6 kg·m²),
/// ω = 2π · [`SCALED_SPRING_HZ`] and ω_s = 2π · [`SCALED_END_STOP_HZ`]:
///
/// - B_j = I_j: reflected motor inertia comparable to the link it drives;
/// - K_j = I_j ω²: the spring with the link (motor locked) at 20 Hz;
/// - D_j = 2 · 0.7 · √(K_j B_j) = 1.4 I_j ω: damping ratio 0.7 of the motor on the
///   spring-damper with the link locked;
/// - τ_max = the URDF effort limit when it is positive and finite, else
///   10 · max |g_j(q)| over `configurations` (at least 1 N·m);
/// - end stops at the URDF position limits when both are finite and lower < upper, of
///   stiffness I_j ω_s² and damping 2 I_j ω_s (critically damped on the link inertia):
///   without them a joint of a passive or driven robot runs through its limits, and a
///   prismatic finger on a swinging hand is flung out without bound (the Panda's fingers
///   reached 3·10⁵ m after 39 s, until its mass matrix could no longer be factored).
pub fn scaled_sea_spec(
    model: &Model,
    configurations: &[DVector<f64>],
) -> Result<SeaSpec, DimensionError> {
    let n = model.nv();
    let mut ws = Workspace::new(model);
    let inertia = mass_matrix(model, &mut ws, &DVector::zeros(n))?.diagonal();
    let mut max_gravity = DVector::<f64>::zeros(n);
    for q in configurations {
        let g = gravity(model, &mut ws, q)?;
        max_gravity = max_gravity.zip_map(g, |m, g| m.max(g.abs()));
    }
    let (omega, omega_stop) = (TAU * SCALED_SPRING_HZ, TAU * SCALED_END_STOP_HZ);
    let mut spec = SeaSpec::default();
    for (j, joint) in model.joints().iter().enumerate() {
        let i = inertia[j].max(1e-6);
        let effort = joint.limits.effort;
        let limit = if effort.is_finite() && effort > 0.0 {
            effort
        } else {
            (10.0 * max_gravity[j]).max(1.0)
        };
        let (lower, upper) = (joint.limits.lower, joint.limits.upper);
        let end_stops =
            (lower.is_finite() && upper.is_finite() && lower < upper).then_some(EndStopSpec {
                lower: Some(lower),
                upper: Some(upper),
                stiffness: Some(i * omega_stop * omega_stop),
                damping: Some(2.0 * i * omega_stop),
            });
        spec.joints.insert(
            joint.name.clone(),
            JointSpec {
                stiffness: Some(i * omega * omega),
                damping: Some(1.4 * i * omega),
                motor_inertia: Some(i),
                motor_torque_limit: Some(limit),
                end_stops,
                ..JointSpec::default()
            },
        );
    }
    Ok(spec)
}
