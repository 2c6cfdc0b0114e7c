//! The rotation group SO(3) on rotation vectors φ = θ a (unit axis a, angle θ = |φ|):
//! exp(φ̂) is the rotation by θ about a (nalgebra's `Rotation3::new(φ)`), [`log`] its
//! inverse, and the left Jacobian J_l(φ) ([`left_jacobian`]) relates the rate of φ to the
//! world angular velocity ω of R = exp(φ̂) (Ṙ Rᵀ = ω̂): ω = J_l(φ) φ̇, so
//! φ̇ = J_l⁻¹(φ) ω ([`left_jacobian_inverse_times`]). J_l is also the translation factor V
//! of the SE(3) exponential, exp(ν) = (exp(ω̂), V(ω) v) (Sola et al., "A micro Lie theory
//! for state estimation in robotics", 2018, eq. 143–146 and 174).
//!
//! Used by the free-flyer's configuration space ([`crate::Model::integrate`],
//! [`crate::Model::difference`]) and by sea-control's Cartesian compliance (orientation
//! error and its rate).

use nalgebra::{Matrix3, Vector3};

/// log: SO(3) → so(3) as a rotation vector, angle in [0, π]: the φ with exp(φ̂) = `r`.
///
/// Accurate to rounding at every angle: θ = atan2(|s|, c) from s = vee(R − Rᵀ)/2 = sin θ·a
/// and c = (tr R − 1)/2; the axis from s while c > −½, and from the symmetric part
/// (R + Rᵀ)/2 − c I = (1 − c) a aᵀ beyond (θ > 2π/3), its sign from s. At θ = π the sign of
/// the axis is arbitrary.
pub fn log(r: &Matrix3<f64>) -> Vector3<f64> {
    let s = 0.5
        * Vector3::new(
            r[(2, 1)] - r[(1, 2)],
            r[(0, 2)] - r[(2, 0)],
            r[(1, 0)] - r[(0, 1)],
        );
    let c = (0.5 * (r.trace() - 1.0)).clamp(-1.0, 1.0);
    let sin = s.norm();
    let theta = sin.atan2(c);
    if c > -0.5 {
        // θ < 2π/3: log = θ / sin θ · s.
        let factor = if theta < 1e-4 {
            1.0 + theta * theta / 6.0
        } else {
            theta / sin
        };
        return factor * s;
    }
    // Near π: (R + Rᵀ)/2 − c I = (1 − c) a aᵀ; take its largest-diagonal column.
    let b = 0.5 * (r + r.transpose()) - Matrix3::from_diagonal_element(c);
    let k = (0..3)
        .max_by(|&i, &j| b[(i, i)].total_cmp(&b[(j, j)]))
        .unwrap_or(0);
    let mut axis: Vector3<f64> = b.column(k).into_owned();
    let norm = axis.norm();
    if norm == 0.0 {
        return Vector3::zeros();
    }
    axis /= norm;
    if axis.dot(&s) < 0.0 {
        axis = -axis;
    }
    theta * axis
}

/// Below this angle the coefficients of [`left_jacobian`] that cancel are taken from their
/// Taylor series (to θ⁴: the next terms are below 1e-12 of the first there).
const SERIES_BELOW: f64 = 0.1;

/// The left Jacobian J_l(φ) = I + (1 − cos θ)/θ² φ̂ + (θ − sin θ)/θ³ φ̂² (θ = |φ|;
/// 1 − cos θ as 2 sin²(θ/2)), also the SE(3) exponential's translation factor V(φ).
pub fn left_jacobian(phi: &Vector3<f64>) -> Matrix3<f64> {
    let theta2 = phi.norm_squared();
    let theta = theta2.sqrt();
    let a = if theta2 == 0.0 {
        0.5
    } else {
        2.0 * (0.5 * theta).sin().powi(2) / theta2
    };
    let b = if theta < SERIES_BELOW {
        1.0 / 6.0 - theta2 / 120.0 + theta2 * theta2 / 5040.0
    } else {
        (theta - theta.sin()) / (theta2 * theta)
    };
    let phi_x = phi.cross_matrix();
    Matrix3::identity() + phi_x * a + phi_x * phi_x * b
}

/// J_l⁻¹(φ) x, with J_l⁻¹(φ) = I − ½ φ̂ + (1/θ² − (1 + cos θ)/(2 θ sin θ)) φ̂² the inverse of
/// the [`left_jacobian`] (θ = |φ| < π): the rate φ̇ of the rotation vector of
/// R(t) = exp(φ̂(t)) for the world angular velocity x = ω of R. Near θ = 0 the coefficient
/// is its series 1/12 + θ²/720.
pub fn left_jacobian_inverse_times(phi: &Vector3<f64>, x: &Vector3<f64>) -> Vector3<f64> {
    let theta = phi.norm();
    let coefficient = if theta < 1e-4 {
        1.0 / 12.0 + theta * theta / 720.0
    } else {
        1.0 / (theta * theta) - (1.0 + theta.cos()) / (2.0 * theta * theta.sin())
    };
    let phi_x = phi.cross(x);
    x - 0.5 * phi_x + coefficient * phi.cross(&phi_x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, UnitQuaternion, Vector4};
    use std::f64::consts::PI;

    /// exp as nalgebra computes it (Rodrigues' formula), the independent reference.
    fn exp(phi: &Vector3<f64>) -> Matrix3<f64> {
        Rotation3::new(*phi).into_inner()
    }

    /// Pseudo-random numbers in [−1, 1] from a fixed seed (an LCG: no dependency).
    fn uniform(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }

    fn unit_vector(seed: &mut u64) -> Vector3<f64> {
        Vector3::new(uniform(seed), uniform(seed), uniform(seed)).normalize()
    }

    /// log is the inverse of exp at every angle, including at and next to π.
    #[test]
    fn log_inverts_exp_up_to_pi() {
        let axes = [
            Vector3::new(0.3, -0.5, 0.8).normalize(),
            Vector3::x(),
            Vector3::new(-1.0, 1.0, 1e-3).normalize(),
        ];
        for axis in axes {
            for theta in [
                0.0,
                1e-12,
                1e-5,
                0.3,
                2.0,
                2.0943,
                2.0945,
                3.0,
                PI - 1e-4,
                PI - 1e-8,
                PI - 1e-12,
            ] {
                let phi = log(&exp(&(theta * axis)));
                assert!(
                    (phi - theta * axis).norm() < 1e-12,
                    "θ = {theta}: {phi} vs {}",
                    theta * axis
                );
            }
            // At π the axis sign is arbitrary, but the result must be a valid log.
            let r = exp(&(PI * axis));
            let phi = log(&r);
            assert!((phi.norm() - PI).abs() < 1e-12);
            assert!((exp(&phi) - r).amax() < 1e-12);
        }
    }

    /// exp(log R) = R on random rotations: uniform ones (unit quaternions of a uniform
    /// direction in 4-D) and ones by angles next to 0 and next to π about random axes; the
    /// angle of the log is in [0, π].
    #[test]
    fn exp_of_log_is_the_identity_on_random_rotations() {
        let mut seed = 11u64;
        let mut rotations = Vec::new();
        for _ in 0..200 {
            let q = Vector4::new(
                uniform(&mut seed),
                uniform(&mut seed),
                uniform(&mut seed),
                uniform(&mut seed),
            );
            rotations.push(
                *UnitQuaternion::from_quaternion(q.into())
                    .to_rotation_matrix()
                    .matrix(),
            );
        }
        for theta in [1e-14, 1e-9, 1e-5, 1e-3, PI - 1e-3, PI - 1e-6, PI - 1e-9, PI] {
            for _ in 0..20 {
                rotations.push(exp(&(theta * unit_vector(&mut seed))));
            }
        }
        for r in &rotations {
            let phi = log(r);
            assert!(phi.norm() <= PI + 1e-15, "{phi}");
            assert!((exp(&phi) - r).amax() < 1e-12, "R = {r}, log = {phi}");
        }
    }

    /// J_l against a central difference of log: exp((φ + δ)^) = exp((J_l(φ) δ)^) exp(φ̂) to
    /// first order in δ, so J_l(φ) d = (log(exp((φ + h d)^) exp(φ̂)ᵀ) − log(exp((φ − h d)^)
    /// exp(φ̂)ᵀ)) / 2h up to O(h²); on both sides of the series switch and up to near π.
    #[test]
    fn left_jacobian_is_the_derivative_of_exp() {
        let mut seed = 5u64;
        let h = 1e-5;
        for scale in [0.0, 1e-6, 0.0999, 0.1001, 0.5, 2.0, 3.0] {
            for _ in 0..10 {
                let phi = scale * unit_vector(&mut seed);
                let d = unit_vector(&mut seed);
                let back = exp(&phi).transpose();
                let numeric = (log(&(exp(&(phi + h * d)) * back))
                    - log(&(exp(&(phi - h * d)) * back)))
                    / (2.0 * h);
                let analytic = left_jacobian(&phi) * d;
                assert!(
                    (numeric - analytic).norm() < 1e-8,
                    "{scale}: {numeric} vs {analytic}"
                );
            }
        }
    }

    /// J_l(φ) φ = φ, and J_l⁻¹ inverts J_l: the matrix [J_l⁻¹ e_1, J_l⁻¹ e_2, J_l⁻¹ e_3]
    /// times J_l is I, on both sides of the series switches (1e-4 for J_l⁻¹, 0.1 for J_l)
    /// and up to near π.
    #[test]
    fn left_jacobian_fixes_its_axis_and_its_inverse_inverts_it() {
        for scale in [
            0.0, 1e-6, 0.99e-4, 1.01e-4, 1e-3, 0.0999, 0.1001, 0.5, 2.0, 3.0, 3.1,
        ] {
            let phi = Vector3::new(0.3, -0.8, 0.5).normalize() * scale;
            assert!((left_jacobian(&phi) * phi - phi).norm() < 1e-15);
            let inverse = Matrix3::from_columns(&[
                left_jacobian_inverse_times(&phi, &Vector3::x()),
                left_jacobian_inverse_times(&phi, &Vector3::y()),
                left_jacobian_inverse_times(&phi, &Vector3::z()),
            ]);
            let product = left_jacobian(&phi) * inverse;
            assert!((product - Matrix3::identity()).norm() < 1e-12, "{scale}");
        }
    }

    /// φ̇ = J_l⁻¹(φ) ω against a central difference of φ(t) = log(exp(t ω̂) R) at t = 0, R =
    /// exp(φ̂) (the orientation error's rate in the Cartesian law), at random φ and ω.
    #[test]
    fn left_jacobian_inverse_gives_the_rate_of_log() {
        let mut seed = 3u64;
        let h = 1e-6;
        for scale in [
            0.0, 1e-6, 0.99e-4, 1.01e-4, 1e-3, 0.0999, 0.1001, 0.5, 2.0, 3.0, 3.1,
        ] {
            for _ in 0..10 {
                let phi = scale * unit_vector(&mut seed);
                let w = unit_vector(&mut seed);
                let r = exp(&phi);
                let numeric = (log(&(exp(&(h * w)) * r)) - log(&(exp(&(-h * w)) * r))) / (2.0 * h);
                let analytic = left_jacobian_inverse_times(&phi, &w);
                let tolerance = 1e-8 * (1.0 + analytic.norm());
                assert!(
                    (numeric - analytic).norm() < tolerance,
                    "{scale}: {numeric} vs {analytic}"
                );
            }
        }
    }
}
