//! Motor-side friction that emulates a harmonic drive: Coulomb + Stribeck + viscous,
//! regularised at zero velocity so that an implicit step stays well-behaved there, with
//! stiction up to the Stribeck peak.
//!
//! τ_f(θ̇) = −[τ_c + (τ_s − τ_c) e^{−(θ̇/ω_s)²}] tanh(θ̇/ω_ε) − b θ̇
//!
//! acts on the motor (19)/(25), opposing its velocity (τ_f = −f(θ̇),
//! docs/paper.md#the-other-corrections). Near rest the tanh makes the law a steep viscous
//! one of slope τ_s/ω_ε: a load below the Stribeck peak τ_s is held with a creep velocity
//! of about ω_ε·artanh(load/τ_s) (≈ 5·10⁻⁴ rad/s at half the peak for the default ω_ε),
//! which is how stiction appears. The simulator integrates
//! the friction implicitly (linearised about the current velocity), so the steep slope
//! costs no stability.

use sea_dynamics::MotorFriction;

/// Default regularisation velocity ω_ε [rad/s of θ̇].
pub const DEFAULT_REGULARIZATION_VELOCITY: f64 = 1e-3;

/// τ_f at velocity `v` and its derivative dτ_f/dθ̇ (positive only on the falling branch of
/// the Stribeck curve), for friction parameters `p` and
/// regularisation velocity `regularization` (> 0).
#[inline]
pub fn friction_torque(p: &MotorFriction, v: f64, regularization: f64) -> (f64, f64) {
    let (x, ws) = (v / regularization, p.stribeck_velocity);
    let (level, level_rate) = if ws > 0.0 && p.static_friction > p.coulomb {
        let e = (-(v / ws).powi(2)).exp();
        let excess = p.static_friction - p.coulomb;
        (p.coulomb + excess * e, excess * e * (-2.0 * v / (ws * ws)))
    } else {
        (p.coulomb, 0.0)
    };
    let t = x.tanh();
    let dt = (1.0 - t * t) / regularization;
    let torque = -(level * t) - p.viscous * v;
    let derivative = -(level_rate * t + level * dt) - p.viscous;
    (torque, derivative)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hd() -> MotorFriction {
        MotorFriction {
            coulomb: 2.0,
            static_friction: 3.0,
            stribeck_velocity: 0.05,
            viscous: 5.0,
        }
    }

    /// Far from zero velocity the law is Coulomb + viscous (Stribeck term decayed), at zero
    /// it is zero, it opposes motion, and just above ω_ε it reaches the Stribeck peak.
    #[test]
    fn shape() {
        let p = hd();
        let (t, _) = friction_torque(&p, 1.0, 1e-3);
        assert!((t - (-2.0 - 5.0)).abs() < 1e-9);
        assert_eq!(friction_torque(&p, 0.0, 1e-3).0, 0.0);
        for v in [-0.3, -1e-4, 1e-4, 0.02, 2.0] {
            assert!(friction_torque(&p, v, 1e-3).0 * v < 0.0);
        }
        let (peak, _) = friction_torque(&p, 5e-3, 1e-3);
        assert!(peak < -2.9 && peak > -3.1, "{peak}");
    }

    /// The published friction model of the Franka Emika Panda's harmonic-drive joints
    /// (Gaz, Cognetti, Oliva, Robuffo Giordano, De Luca, "Dynamic identification of the
    /// Franka Emika Panda robot with retrieval of feasible parameters using penalty-based
    /// optimization", IEEE RA-L 4(4), 2019; the per-joint values of their "Panda Dynamic
    /// Model v1.0"): τ_F(v) = A/(1 + e^{−α(v+φ)}) − A/(1 + e^{−αφ}), the torque the joint
    /// must supply. Since 1/(1 + e^{−x}) = (1 + tanh(x/2))/2, its symmetric part (φ = 0) is
    /// this module's law with τ_c = τ_s = A/2, b = 0 and ω_ε = 2/α, with the opposite sign
    /// (τ_f acts on the motor, τ_F is what the motor supplies). That is the mapping
    /// docs/sea-spec.md gives for the set; checked here against the published formula.
    #[test]
    fn reproduces_the_published_panda_friction_model() {
        const A: [f64; 7] = [0.54615, 0.87224, 0.64068, 1.2794, 0.83904, 0.30301, 0.56489];
        const ALPHA: [f64; 7] = [5.1181, 9.0657, 10.136, 5.5903, 8.3469, 17.133, 10.336];
        for (a, alpha) in A.into_iter().zip(ALPHA) {
            let p = MotorFriction {
                coulomb: a / 2.0,
                static_friction: a / 2.0,
                stribeck_velocity: 0.0,
                viscous: 0.0,
            };
            for v in [-2.0, -0.3, -0.05, 0.0, 0.01, 0.2, 1.5] {
                let published = a / (1.0 + (-alpha * v).exp()) - a / 2.0;
                let (ours, _) = friction_torque(&p, v, 2.0 / alpha);
                assert!((ours + published).abs() < 1e-12, "A = {a}, v = {v}");
            }
        }
    }

    /// The derivative matches a central difference everywhere (the implicit step uses it).
    #[test]
    fn derivative_matches_finite_difference() {
        let p = hd();
        for v in [-0.2, -0.01, -1e-3, 0.0, 2e-4, 3e-3, 0.04, 0.5] {
            let h = 1e-8;
            let fd = (friction_torque(&p, v + h, 1e-3).0 - friction_torque(&p, v - h, 1e-3).0)
                / (2.0 * h);
            let (_, d) = friction_torque(&p, v, 1e-3);
            assert!(
                (fd - d).abs() <= 1e-5 * d.abs().max(1.0),
                "v = {v}: {d} vs {fd}"
            );
        }
    }
}
