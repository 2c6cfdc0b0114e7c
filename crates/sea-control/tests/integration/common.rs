//! Test-side plant and analytic references for the paper's 1-DOF rig (Table I) with the
//! link locked.
//!
//! With q = q̇ = q̈ = 0 the rig is the motor side alone, (19) with (12):
//!
//! ```text
//! B θ̈ + τ_j = τ_m + τ_f,      τ_j = K_j θ + D_j θ̇
//! ```
//!
//! integrated here with classical RK4 at a physics step of at most [`PHYSICS_STEP`], the
//! motor torque held constant over each control period (zero-order hold). The controllers
//! get [`JointState`]s built directly from the plant state: θ and θ̇ are the integrator's
//! state, τ_j is (12) evaluated on it, and τ̇_j = K_j θ̇ + D_j θ̈ (13) with θ̈ from (19) at
//! the sample instant using the torque held over the *previous* period (the left limit:
//! the new command is not applied yet when the sensors are read). For the standard SEA
//! (D_j = 0) τ̇_j = K_j θ̇ is continuous and exact; for the damped SEA τ̇_j jumps by
//! D_j B⁻¹ Δτ_m at each update, and no test here feeds that left limit through a non-zero
//! gain (the damped-SEA loop (20) does not read τ̇_j).

use nalgebra::DVector;
use sea_control::{JointState, TorqueLoop, TorqueReference};
use sea_dynamics::{SeaJoints, SeaSpec};
use std::path::PathBuf;

/// The control period of the tests: 10 kHz.
pub const CONTROL_PERIOD: f64 = 1e-4;
/// The largest RK4 step of the plant: 10 µs (10 steps per 10 kHz control period).
pub const PHYSICS_STEP: f64 = 1e-5;

/// `robots/sea_1dof/` of the workspace.
pub fn rig_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots/sea_1dof")
}

/// The SEA spec `file` of the rig (`sea_damped.toml` or `sea_standard.toml`), resolved for
/// the rig's single joint `joint`.
pub fn rig_sea(file: &str) -> SeaJoints {
    let path = rig_dir().join(file);
    SeaSpec::from_file(&path)
        .and_then(|spec| spec.resolve(&["joint"]))
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The motor side of the rig with the link locked.
#[derive(Clone, Debug)]
pub struct LockedRig {
    /// K_j [N·m/rad].
    pub stiffness: f64,
    /// D_j [N·m·s/rad].
    pub damping: f64,
    /// B [kg·m²].
    pub motor_inertia: f64,
    /// θ [rad].
    pub theta: f64,
    /// θ̇ [rad/s].
    pub theta_dot: f64,
    /// τ_m held over the last period.
    held_motor_torque: f64,
    /// τ_f at the end of the last period.
    held_friction: f64,
}

impl LockedRig {
    /// At rest with τ_j = 0, from the resolved spec of the 1-DOF rig.
    pub fn new(sea: &SeaJoints) -> Self {
        Self {
            stiffness: sea.stiffness()[(0, 0)],
            damping: sea.damping()[(0, 0)],
            motor_inertia: sea.motor_inertia()[(0, 0)],
            theta: 0.0,
            theta_dot: 0.0,
            held_motor_torque: 0.0,
            held_friction: 0.0,
        }
    }

    /// At rest in equilibrium with joint torque `torque` (θ = τ/K_j, τ_m = τ).
    pub fn at_rest_with_torque(mut self, torque: f64) -> Self {
        self.theta = torque / self.stiffness;
        self.theta_dot = 0.0;
        self.held_motor_torque = torque;
        self
    }

    /// τ_j = K_j θ + D_j θ̇ (12).
    pub fn joint_torque(&self) -> f64 {
        self.stiffness * self.theta + self.damping * self.theta_dot
    }

    /// θ̈ = B⁻¹ (τ_m + τ_f − τ_j) (19).
    fn acceleration(&self, theta: f64, theta_dot: f64, motor_torque: f64, friction: f64) -> f64 {
        let joint_torque = self.stiffness * theta + self.damping * theta_dot;
        (motor_torque + friction - joint_torque) / self.motor_inertia
    }

    /// τ̇_j = K_j θ̇ + D_j θ̈ (13) at the current state if `motor_torque` and `friction`
    /// act now (the right limit when they are this period's).
    pub fn torque_rate_with(&self, motor_torque: f64, friction: f64) -> f64 {
        self.stiffness * self.theta_dot
            + self.damping * self.acceleration(self.theta, self.theta_dot, motor_torque, friction)
    }

    /// τ̇_j at the current sample with the torques of the previous period (left limit).
    pub fn torque_rate(&self) -> f64 {
        self.torque_rate_with(self.held_motor_torque, self.held_friction)
    }

    /// Holds `motor_torque` for `period` seconds, with the friction law τ_f(θ̇)
    /// `friction` evaluated at every RK4 stage; RK4 steps of at most [`PHYSICS_STEP`].
    pub fn advance(&mut self, motor_torque: f64, period: f64, friction: &dyn Fn(f64) -> f64) {
        let steps = (period / PHYSICS_STEP).ceil().max(1.0) as usize;
        let h = period / steps as f64;
        let f = |x: f64, v: f64| (v, self.acceleration(x, v, motor_torque, friction(v)));
        let (mut x, mut v) = (self.theta, self.theta_dot);
        for _ in 0..steps {
            let (k1x, k1v) = f(x, v);
            let (k2x, k2v) = f(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
            let (k3x, k3v) = f(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
            let (k4x, k4v) = f(x + h * k3x, v + h * k3v);
            x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
            v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        }
        self.theta = x;
        self.theta_dot = v;
        self.held_motor_torque = motor_torque;
        self.held_friction = friction(v);
    }
}

/// The [`JointState`] of cycle `k` at period `dt`, built directly from the plant (link
/// locked: q, q̇, q̈, q⃛ and the model acceleration are 0; period 0 on the first cycle,
/// as the estimator reports it).
pub fn joint_state(rig: &LockedRig, k: usize, dt: f64) -> JointState {
    let mut s = JointState::zeros(1);
    s.time = k as f64 * dt;
    s.period = if k == 0 { 0.0 } else { dt };
    s.motor_position[0] = rig.theta;
    s.motor_velocity[0] = rig.theta_dot;
    s.joint_torque[0] = rig.joint_torque();
    s.joint_torque_rate[0] = rig.torque_rate();
    s
}

/// A 1-joint torque reference.
pub fn reference(torque: f64, rate: f64, acceleration: f64) -> TorqueReference {
    TorqueReference {
        torque: DVector::from_element(1, torque),
        torque_rate: DVector::from_element(1, rate),
        torque_acceleration: DVector::from_element(1, acceleration),
    }
}

/// One control cycle of a closed-loop run.
#[derive(Clone, Debug)]
pub struct Cycle {
    /// t_k [s].
    pub time: f64,
    /// What the controller got.
    pub state: JointState,
    pub reference: TorqueReference,
    /// τ_m it returned (saturated).
    pub motor_torque: f64,
    /// `saturated()[0]` after the call.
    pub saturated: bool,
}

impl Cycle {
    /// e_τ = τ_j − τ_d.
    pub fn error(&self) -> f64 {
        self.state.joint_torque[0] - self.reference.torque[0]
    }
}

/// Runs `controller` on `rig` for `cycles` control periods of `dt`: at t_k = k dt the state
/// is sampled, τ_m computed from it and `reference(k)`, then held over [t_k, t_k+1) while
/// the plant moves with friction `friction(t_k, θ̇)`. `inspect` sees the controller after
/// each call (for its internal signals).
pub fn run<C: TorqueLoop>(
    controller: &mut C,
    rig: &mut LockedRig,
    cycles: usize,
    dt: f64,
    reference: impl Fn(usize) -> TorqueReference,
    friction: impl Fn(f64, f64) -> f64,
    mut inspect: impl FnMut(&C, &Cycle),
) -> Vec<Cycle> {
    let mut out = Vec::with_capacity(cycles);
    for k in 0..cycles {
        let time = k as f64 * dt;
        let state = joint_state(rig, k, dt);
        let reference = reference(k);
        let motor_torque = controller
            .motor_torque(&state, &reference)
            .unwrap_or_else(|e| panic!("cycle {k}: {e}"))[0];
        let cycle = Cycle {
            time,
            saturated: controller.saturated()[0],
            state,
            reference,
            motor_torque,
        };
        inspect(controller, &cycle);
        rig.advance(motor_torque, dt, &|v| friction(time, v));
        out.push(cycle);
    }
    out
}

/// No friction.
pub fn no_friction(_t: f64, _theta_dot: f64) -> f64 {
    0.0
}

/// A smooth harmonic-drive-like friction opposing θ̇: τ_f = −(τ_c tanh(θ̇/ω_ε) + b θ̇).
pub fn smooth_friction(coulomb: f64, viscous: f64, smoothing: f64) -> impl Fn(f64, f64) -> f64 {
    move |_t, v| -(coulomb * (v / smoothing).tanh() + viscous * v)
}

/// Step response y(t)/A of the unit-DC-gain second-order transfer function
/// (b₁ s + a₀)/(s² + a₁ s + a₀), derived by hand:
///
/// the error E = Y − A/s = −A (s + c)/(s² + a₁ s + a₀) with c = a₁ − b₁ (put the two terms
/// over s (s² + a₁ s + a₀): (b₁ s + a₀) − (s² + a₁ s + a₀) = −s (s + a₁ − b₁)), so
/// y/A = 1 − h(t) with h the impulse response of (s + c)/(s² + a₁ s + a₀):
///
/// - complex poles −σ ± iω (a₁² < 4 a₀, σ = a₁/2, ω = √(a₀ − σ²)):
///   h = e^{−σt} (cos ωt + (c − σ)/ω · sin ωt);
/// - real poles −p₁, −p₂ (a₁² > 4 a₀): partial fractions,
///   h = (c − p₁)/(p₂ − p₁) e^{−p₁t} + (c − p₂)/(p₁ − p₂) e^{−p₂t};
/// - a double pole −σ (a₁² = 4 a₀): h = e^{−σt} (1 + (c − σ) t).
pub fn second_order_step(b1: f64, a1: f64, a0: f64, t: f64) -> f64 {
    let c = a1 - b1;
    let sigma = 0.5 * a1;
    let disc = sigma * sigma - a0;
    let h = if disc < -1e-12 * a0 {
        let w = (-disc).sqrt();
        (-sigma * t).exp() * ((w * t).cos() + (c - sigma) / w * (w * t).sin())
    } else if disc > 1e-12 * a0 {
        let r = disc.sqrt();
        let (p1, p2) = (sigma - r, sigma + r);
        (c - p1) / (p2 - p1) * (-p1 * t).exp() + (c - p2) / (p1 - p2) * (-p2 * t).exp()
    } else {
        (-sigma * t).exp() * (1.0 + (c - sigma) * t)
    };
    1.0 - h
}

/// The poles of s² + a₁ s + a₀, as (real parts, |imaginary part|).
pub fn poles(a1: f64, a0: f64) -> [(f64, f64); 2] {
    let sigma = 0.5 * a1;
    let disc = sigma * sigma - a0;
    if disc < 0.0 {
        let w = (-disc).sqrt();
        [(-sigma, w), (-sigma, w)]
    } else {
        let r = disc.sqrt();
        [(-sigma + r, 0.0), (-sigma - r, 0.0)]
    }
}
