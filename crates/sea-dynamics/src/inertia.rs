//! Spatial inertia of a rigid body, in the additive parameterization (mass, first moment,
//! rotational inertia about the frame origin) so that lumping bodies is addition.

use crate::placement::Placement;
use crate::spatial::{Force, Motion};
use nalgebra::{Matrix3, Matrix6, Vector3};

/// The spatial inertia of a body expressed in some frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Mass m \[kg\].
    pub mass: f64,
    /// First moment of mass h = m·c about the frame origin, c the centre of mass [kg·m].
    pub first_moment: Vector3<f64>,
    /// Rotational inertia about the frame origin (not about the centre of mass) [kg·m²].
    pub rotational: Matrix3<f64>,
}

/// `m ((c·c) I − c cᵀ)`: the rotational inertia of a point mass m at c about the origin.
#[inline]
fn parallel_axis(m: f64, c: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::from_diagonal_element(m * c.dot(c)) - (c * c.transpose()) * m
}

impl Inertia {
    /// The inertia of nothing.
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            first_moment: Vector3::zeros(),
            rotational: Matrix3::zeros(),
        }
    }

    /// From mass, centre of mass `com` and rotational inertia about the centre of mass, all in
    /// the frame the inertia is expressed in.
    pub fn from_mass_com_inertia(
        mass: f64,
        com: Vector3<f64>,
        inertia_at_com: Matrix3<f64>,
    ) -> Self {
        Self {
            mass,
            first_moment: com * mass,
            rotational: inertia_at_com + parallel_axis(mass, &com),
        }
    }

    /// The centre of mass (the origin for a massless body).
    pub fn com(&self) -> Vector3<f64> {
        if self.mass > 0.0 {
            self.first_moment / self.mass
        } else {
            Vector3::zeros()
        }
    }

    /// Rotational inertia about the centre of mass.
    pub fn inertia_at_com(&self) -> Matrix3<f64> {
        self.rotational - parallel_axis(self.mass, &self.com())
    }

    /// The momentum `I · m` of a body of this inertia moving with motion `m`:
    /// linear `m v + ω × h`, angular `I_O ω + h × v`.
    #[inline]
    pub fn mul_motion(&self, m: &Motion) -> Force {
        Force {
            angular: self.rotational * m.angular + self.first_moment.cross(&m.linear),
            linear: m.linear * self.mass + m.angular.cross(&self.first_moment),
        }
    }

    /// This inertia (given in a child frame) expressed in the parent frame of `x`.
    ///
    /// I' = R I Rᵀ + m((p·p)1 − p pᵀ) + 2(p·h')1 − p h'ᵀ − h' pᵀ with h' = R h (the
    /// parallel-axis shift by p), written with u = h' + m p / 2 as
    /// I' = R I Rᵀ + 2(p·u)1 − p uᵀ − u pᵀ. Every term is symmetric, so only the upper
    /// triangle is computed and mirrored (the rotational inertia is symmetric by definition).
    #[inline]
    pub fn transformed(&self, x: &Placement) -> Inertia {
        let r = &x.rotation;
        let p = &x.translation;
        let h = r * self.first_moment;
        let u = h + p * (0.5 * self.mass);
        let a = r * self.rotational;
        let diagonal = 2.0 * p.dot(&u);
        let mut rot = Matrix3::zeros();
        for j in 0..3 {
            for k in j..3 {
                let rir = a[(j, 0)] * r[(k, 0)] + a[(j, 1)] * r[(k, 1)] + a[(j, 2)] * r[(k, 2)];
                let shift = p[j] * u[k] + u[j] * p[k];
                let e = if j == k {
                    rir + diagonal - shift
                } else {
                    rir - shift
                };
                rot[(j, k)] = e;
                rot[(k, j)] = e;
            }
        }
        Inertia {
            mass: self.mass,
            first_moment: h + p * self.mass,
            rotational: rot,
        }
    }

    /// The 6×6 matrix in (angular, linear) order, `[[I_O, [h]ₓ], [−[h]ₓ, m 1]]`, so that
    /// `matrix() * (ω; v) = (n; f)` equals [`Inertia::mul_motion`].
    pub fn matrix(&self) -> Matrix6<f64> {
        let hx = self.first_moment.cross_matrix();
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotational);
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&hx);
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-hx));
        out.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&Matrix3::from_diagonal_element(self.mass));
        out
    }
}

impl std::ops::Add for Inertia {
    type Output = Inertia;
    #[inline]
    fn add(self, o: Inertia) -> Inertia {
        Inertia {
            mass: self.mass + o.mass,
            first_moment: self.first_moment + o.first_moment,
            rotational: self.rotational + o.rotational,
        }
    }
}

impl std::ops::AddAssign for Inertia {
    #[inline]
    fn add_assign(&mut self, o: Inertia) {
        self.mass += o.mass;
        self.first_moment += o.first_moment;
        self.rotational += o.rotational;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector6;

    fn body() -> Inertia {
        let ic = Matrix3::new(0.3, 0.01, -0.02, 0.01, 0.25, 0.03, -0.02, 0.03, 0.2);
        Inertia::from_mass_com_inertia(2.5, Vector3::new(0.1, -0.05, 0.2), ic)
    }

    /// Transforming an inertia must agree with the 6×6 congruence Xᵀ* I X⁻¹ written out
    /// from the motion transform (independent of the closed-form parallel-axis shift).
    #[test]
    fn transformed_matches_congruence() {
        let i = body();
        let x = Placement::from_xyz_rpy([0.4, 0.3, -0.6], [0.2, 0.9, -1.4]);
        let it = i.transformed(&x);
        // momentum in parent = X* (I (X⁻¹ m)) for every motion m
        for k in 0..6 {
            let mut e = Vector6::zeros();
            e[k] = 1.0;
            let m = Motion::new(e.fixed_rows::<3>(0).into(), e.fixed_rows::<3>(3).into());
            let expected = x.act_force(&i.mul_motion(&x.inverse_act_motion(&m)));
            let got = it.mul_motion(&m);
            assert!((expected.angular - got.angular).norm() < 1e-12);
            assert!((expected.linear - got.linear).norm() < 1e-12);
        }
        assert!(
            (it.inertia_at_com() - x.rotation * i.inertia_at_com() * x.rotation.transpose()).norm()
                < 1e-12
        );
    }

    #[test]
    fn matrix_matches_mul_motion() {
        let i = body();
        let m = Motion::new(Vector3::new(0.3, -0.1, 0.7), Vector3::new(-1.0, 0.4, 0.2));
        let f = i.mul_motion(&m);
        let v = Vector6::new(
            m.angular.x,
            m.angular.y,
            m.angular.z,
            m.linear.x,
            m.linear.y,
            m.linear.z,
        );
        let g = i.matrix() * v;
        assert!((g.fixed_rows::<3>(0) - f.angular).norm() < 1e-14);
        assert!((g.fixed_rows::<3>(3) - f.linear).norm() < 1e-14);
    }
}
