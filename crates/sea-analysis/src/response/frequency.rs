//! Frequency responses of a [`ClosedLoop`]: for z = e^{jωT},
//! H(ω) = C (zI − A)⁻¹ b(ω) + D(ω), where a sample-rate input's column is the
//! combination its signal makes (τ_d e^{jωt} comes with τ̇_d = jω τ_d and τ̈_d = −ω² τ_d),
//! and a physics-step disturbance's is b(ω) = Σ_s Ψ_s e^{jωsh}. A is reduced to upper
//! Hessenberg form once (A = Q H Qᵀ), so each frequency costs one O(n²) elimination.
//! Stability: the spectral radius of A.

use super::closed_loop::{ClosedLoop, Disturbance, Output, SampleInput};
use crate::error::AnalyzeError;
use nalgebra::{Complex, DMatrix, DVector};
use serde::Serialize;

/// A complex response on a frequency grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Response {
    /// f \[Hz\].
    pub frequency_hz: Vec<f64>,
    /// H(j2πf).
    pub value: Vec<Complex<f64>>,
}

/// A response as written to JSON and drawn: magnitude in dB, phase in degrees (unwrapped
/// along the grid, starting in (−180°, 180°]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BodeData {
    /// f \[Hz\].
    pub frequency_hz: Vec<f64>,
    /// 20 log₁₀ |H|.
    pub magnitude_db: Vec<f64>,
    /// ∠H \[deg\].
    pub phase_deg: Vec<f64>,
}

impl Response {
    /// Magnitude and unwrapped phase.
    pub fn bode(&self) -> BodeData {
        let mut phase = Vec::with_capacity(self.value.len());
        let mut previous: Option<f64> = None;
        for h in &self.value {
            let mut p = h.arg().to_degrees();
            if let Some(last) = previous {
                p += 360.0 * ((last - p) / 360.0).round();
            }
            phase.push(p);
            previous = Some(p);
        }
        BodeData {
            frequency_hz: self.frequency_hz.clone(),
            magnitude_db: self.value.iter().map(|h| 20.0 * h.norm().log10()).collect(),
            phase_deg: phase,
        }
    }
}

/// Which input drives a response.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Excitation {
    /// A torque reference τ_d(t) = e^{jωt} with the rates the reference path reads: τ̇_d,
    /// and τ̈_d when `with_acceleration`.
    Reference {
        /// Include τ̈_d = −ω² τ_d (a `torque_reference` signal gives it; (9) assumes none).
        with_acceleration: bool,
    },
    /// A torque added to the motor command.
    MotorCommand,
    /// An error of the torque sensor's reading.
    TorqueSensorNoise,
    /// A plant disturbance evaluated at every physics step.
    Plant(Disturbance),
}

/// log-spaced frequencies from `low` to `high` \[Hz\], `count` of them (≥ 2).
pub fn log_grid(low: f64, high: f64, count: usize) -> Vec<f64> {
    let (a, b) = (low.ln(), high.ln());
    (0..count)
        .map(|k| (a + (b - a) * k as f64 / (count - 1) as f64).exp())
        .collect()
}

/// The Hessenberg form of a loop's A, reused for every frequency.
pub struct FrequencySolver<'a> {
    system: &'a ClosedLoop,
    q: DMatrix<f64>,
    h: DMatrix<f64>,
    /// C Q.
    cq: DMatrix<f64>,
}

impl<'a> FrequencySolver<'a> {
    /// Reduces `system`'s A.
    pub fn new(system: &'a ClosedLoop) -> Self {
        let (q, h) = nalgebra::linalg::Hessenberg::new(system.a.clone()).unpack();
        let cq = &system.c * &q;
        Self { system, q, h, cq }
    }

    /// The input column b(ω) and feed-through d(ω) of `excitation` on `joint`.
    fn input(
        &self,
        excitation: Excitation,
        joint: usize,
        omega: f64,
    ) -> (DVector<Complex<f64>>, DVector<Complex<f64>>) {
        let s = self.system;
        let real = |m: &DMatrix<f64>, col: usize| m.column(col).map(|x| Complex::new(x, 0.0));
        match excitation {
            Excitation::Reference { with_acceleration } => {
                let mut b = DVector::zeros(s.states());
                let mut d = DVector::zeros(s.d.nrows());
                let mut terms = vec![
                    (SampleInput::Torque, Complex::new(1.0, 0.0)),
                    (SampleInput::TorqueRate, Complex::new(0.0, omega)),
                ];
                if with_acceleration {
                    terms.push((
                        SampleInput::TorqueAcceleration,
                        Complex::new(-omega * omega, 0.0),
                    ));
                }
                for (input, factor) in terms {
                    let col = s.input_column(input, joint);
                    b += real(&s.b, col) * factor;
                    d += real(&s.d, col) * factor;
                }
                (b, d)
            }
            Excitation::MotorCommand | Excitation::TorqueSensorNoise => {
                let input = if excitation == Excitation::MotorCommand {
                    SampleInput::MotorCommand
                } else {
                    SampleInput::TorqueSensorNoise
                };
                let col = s.input_column(input, joint);
                (real(&s.b, col), real(&s.d, col))
            }
            Excitation::Plant(kind) => {
                let col = s.disturbance_column(kind, joint);
                let mut b = DVector::zeros(s.states());
                for (step, psi) in s.disturbance_steps.iter().enumerate() {
                    let phase = Complex::from_polar(1.0, omega * step as f64 * s.physics_step);
                    b += real(psi, col) * phase;
                }
                (b, DVector::zeros(s.d.nrows()))
            }
        }
    }

    /// Every output's response y(ω)/u(ω) to each of `inputs` (excitation, joint) on the
    /// grid: `result[k][i]` is the output vector (rows as [`ClosedLoop::output_row`]) at
    /// frequency k for input i. One elimination per frequency serves all inputs.
    pub fn responses(
        &self,
        inputs: &[(Excitation, usize)],
        frequency_hz: &[f64],
    ) -> Result<Vec<Vec<DVector<Complex<f64>>>>, AnalyzeError> {
        for (_, joint) in inputs {
            self.system.check_joint(*joint)?;
        }
        let qt = self.q.transpose().map(|x| Complex::new(x, 0.0));
        let cq = self.cq.map(|x| Complex::new(x, 0.0));
        let mut out = Vec::with_capacity(frequency_hz.len());
        for &f in frequency_hz {
            let omega = 2.0 * std::f64::consts::PI * f;
            let z = Complex::from_polar(1.0, omega * self.system.period);
            let mut rhs = DMatrix::zeros(self.system.states(), inputs.len());
            let mut feedthrough = Vec::with_capacity(inputs.len());
            for (i, (excitation, joint)) in inputs.iter().enumerate() {
                let (b, d) = self.input(*excitation, *joint, omega);
                rhs.set_column(i, &(&qt * b));
                feedthrough.push(d);
            }
            let y = solve_shifted_hessenberg(&self.h, z, rhs).ok_or_else(|| {
                AnalyzeError::NotFinite {
                    what: format!("the response at {f} Hz (a pole on the unit circle)"),
                    value: f64::INFINITY,
                }
            })?;
            let at_f: Vec<DVector<Complex<f64>>> = feedthrough
                .into_iter()
                .enumerate()
                .map(|(i, d)| &cq * y.column(i) + d)
                .collect();
            if let Some(v) = at_f
                .iter()
                .flat_map(|v| v.iter())
                .find(|h| !(h.re.is_finite() && h.im.is_finite()))
            {
                return Err(AnalyzeError::NotFinite {
                    what: format!("the response at {f} Hz"),
                    value: v.norm(),
                });
            }
            out.push(at_f);
        }
        Ok(out)
    }

    /// y(ω)/u(ω) of `output` on joint `out_joint` for `excitation` on joint `in_joint`, on
    /// the grid `frequency_hz`.
    pub fn response(
        &self,
        excitation: Excitation,
        in_joint: usize,
        output: Output,
        out_joint: usize,
        frequency_hz: &[f64],
    ) -> Result<Response, AnalyzeError> {
        self.system.check_joint(in_joint)?;
        self.system.check_joint(out_joint)?;
        let row = self.system.output_row(output, out_joint);
        let mut value = Vec::with_capacity(frequency_hz.len());
        for &f in frequency_hz {
            let omega = 2.0 * std::f64::consts::PI * f;
            let z = Complex::from_polar(1.0, omega * self.system.period);
            let (b, d) = self.input(excitation, in_joint, omega);
            let rhs = DMatrix::from_column_slice(
                b.len(),
                1,
                (self.q.transpose().map(|x| Complex::new(x, 0.0)) * b).as_slice(),
            );
            let y = solve_shifted_hessenberg(&self.h, z, rhs).ok_or_else(|| {
                AnalyzeError::NotFinite {
                    what: format!("the response at {f} Hz (a pole on the unit circle)"),
                    value: f64::INFINITY,
                }
            })?;
            let mut h = d[row];
            for (k, yk) in y.column(0).iter().enumerate() {
                h += *yk * self.cq[(row, k)];
            }
            if !(h.re.is_finite() && h.im.is_finite()) {
                return Err(AnalyzeError::NotFinite {
                    what: format!("the response at {f} Hz"),
                    value: h.norm(),
                });
            }
            value.push(h);
        }
        Ok(Response {
            frequency_hz: frequency_hz.to_vec(),
            value,
        })
    }
}

/// Solves (z I − H) Y = rhs for upper Hessenberg H by Gaussian elimination with partial
/// pivoting between neighbouring rows (O(n²) per column); `None` if singular.
fn solve_shifted_hessenberg(
    h: &DMatrix<f64>,
    z: Complex<f64>,
    mut rhs: DMatrix<Complex<f64>>,
) -> Option<DMatrix<Complex<f64>>> {
    let n = h.nrows();
    let mut w: DMatrix<Complex<f64>> = h.map(|x| Complex::new(-x, 0.0));
    for i in 0..n {
        w[(i, i)] += z;
    }
    for k in 0..n.saturating_sub(1) {
        if w[(k + 1, k)].norm() > w[(k, k)].norm() {
            w.swap_rows(k, k + 1);
            rhs.swap_rows(k, k + 1);
        }
        let pivot = w[(k, k)];
        if pivot.norm() == 0.0 {
            return None;
        }
        let l = w[(k + 1, k)] / pivot;
        if l.norm() != 0.0 {
            for j in k..n {
                let wk = w[(k, j)];
                w[(k + 1, j)] -= l * wk;
            }
            for c in 0..rhs.ncols() {
                let rk = rhs[(k, c)];
                rhs[(k + 1, c)] -= l * rk;
            }
        }
    }
    for c in 0..rhs.ncols() {
        for k in (0..n).rev() {
            let mut sum = rhs[(k, c)];
            for j in k + 1..n {
                sum -= w[(k, j)] * rhs[(j, c)];
            }
            if w[(k, k)].norm() == 0.0 {
                return None;
            }
            rhs[(k, c)] = sum / w[(k, k)];
        }
    }
    Some(rhs)
}

/// The spectral radius of A (the loop is asymptotically stable iff it is < 1).
pub fn spectral_radius(a: &DMatrix<f64>) -> Result<f64, AnalyzeError> {
    let schur =
        nalgebra::linalg::Schur::try_new(a.clone(), f64::EPSILON, 100_000).ok_or_else(|| {
            AnalyzeError::NotFinite {
                what: "the closed-loop eigenvalues (the Schur iteration did not converge)".into(),
                value: f64::NAN,
            }
        })?;
    let radius = schur
        .complex_eigenvalues()
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max);
    if !radius.is_finite() {
        return Err(AnalyzeError::NotFinite {
            what: "the closed-loop spectral radius".into(),
            value: radius,
        });
    }
    Ok(radius)
}
