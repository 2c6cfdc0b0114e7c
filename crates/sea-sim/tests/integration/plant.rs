//! Tests of the SEA plant ([`SeaPlant`] over [`ReducedLinks`], both [`Integrator`]s)
//! against references that do not share its code: closed-form or fine-step RK4 solutions
//! written here, conservation laws evaluated with sea-dynamics' kinematics and CRBA, and the
//! friction law evaluated directly. (The accuracy of each integrator against a converged
//! reference of the full model: `plant_accuracy.rs`.)
//!
//! Figures measured on the reference machine (release build) are stated next to each bound;
//! `cargo test -p sea-sim --release --test plant -- --nocapture` prints them again.

use nalgebra::DVector;
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};
use sea_dynamics::{
    forward_dynamics, forward_kinematics, mass_matrix, Model, MotorFriction, Workspace,
};
use sea_sim::{friction_torque, DEFAULT_REGULARIZATION_VELOCITY};
use sea_sim::{Actuation, Integrator, LinkBackend, ReducedLinks, SeaPlant, SimError};
use sea_test_support::allocations_in;
use std::f64::consts::PI;
use std::sync::Arc;

// ---------------------------------------------------------------------------------------
// Models, specs and plants
// ---------------------------------------------------------------------------------------

/// The 1-DOF rig: link inertia M = 0.5 kg·m² about z, g(q) ≡ 0.
fn rig_model() -> Arc<Model> {
    Arc::new(Model::from_urdf_file(robots().join("sea_1dof/sea_1dof.urdf")).unwrap())
}

fn xarm_model() -> Arc<Model> {
    Arc::new(Model::from_urdf_file(robots().join("published/xarm7/xarm7.urdf")).unwrap())
}

/// A one-joint disc (joint `joint`, axis z, centre of mass on the axis) of inertia `izz`.
fn disc_model(izz: f64) -> Arc<Model> {
    let urdf = format!(
        r#"<robot name="disc">
  <link name="base"/>
  <link name="disc">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="{i:e}" ixy="0" ixz="0" iyy="{i:e}" iyz="0" izz="{izz:e}"/>
    </inertial>
  </link>
  <joint name="joint" type="revolute">
    <parent link="base"/>
    <child link="disc"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="100" velocity="10"/>
  </joint>
</robot>"#,
        i = 0.6 * izz
    );
    Arc::new(Model::from_urdf_str(&urdf).unwrap())
}

/// The plant with the default integrator (the implicit midpoint rule).
fn plant(model: &Arc<Model>, toml: &str, actuation: Actuation) -> SeaPlant<ReducedLinks> {
    plant_with(model, toml, actuation, Integrator::ImplicitMidpoint)
}

fn plant_with(
    model: &Arc<Model>,
    toml: &str,
    actuation: Actuation,
    integrator: Integrator,
) -> SeaPlant<ReducedLinks> {
    let sea = resolve(model, toml);
    let links = ReducedLinks::new(model.clone(), &sea).unwrap();
    let mut plant = SeaPlant::new(sea, links, actuation).unwrap();
    assert_eq!(
        plant.integrator(),
        Integrator::ImplicitMidpoint,
        "the default"
    );
    plant.set_integrator(integrator).unwrap();
    plant
}

const INTEGRATORS: [Integrator; 2] = [Integrator::ImplicitMidpoint, Integrator::SplitEuler];

/// Table I for the rig's joint, with joint damping `damping`, no friction, no end stops,
/// plus the TOML `extra` (friction / end-stop tables).
fn rig_toml(damping: f64, extra: &str) -> String {
    format!(
        "[joints.joint]\nstiffness = 500.0\ndamping = {damping:?}\nmotor_inertia = 1.62\n\
         motor_torque_limit = 100.0\nlink_damping = 0.01\n{extra}"
    )
}

/// Table I end stop, upper = 0 (the wall of Sec. III), lower `lower`.
fn stop_toml(lower: f64, upper: f64) -> String {
    format!(
        "[joints.joint.end_stops]\nlower = {lower:?}\nupper = {upper:?}\n\
         stiffness = 10000.0\ndamping = 10.0\n"
    )
}

/// DLR-like harmonic-drive friction (reflected to the link side).
const FRICTION: MotorFriction = MotorFriction {
    coulomb: 2.0,
    static_friction: 3.0,
    stribeck_velocity: 0.05,
    viscous: 5.0,
};

const FRICTION_TOML: &str =
    "[joints.joint.friction]\ncoulomb = 2.0\nstatic = 3.0\nstribeck_velocity = 0.05\nviscous = 5.0\n";

fn v1(x: f64) -> DVector<f64> {
    DVector::from_element(1, x)
}

/// Table I, 1-DOF, M = 0.5 kg·m².
const K_J: f64 = 500.0;
const D_J: f64 = 100.0;
const B: f64 = 1.62;
const M: f64 = 0.5;
const D_L: f64 = 0.01;

// ---------------------------------------------------------------------------------------
// Independent reference: the linear 1-DOF SEA, classical RK4
// ---------------------------------------------------------------------------------------

/// x = (θ, q, θ̇, q̇); ẋ = A x + b τ_m(t) for
/// B θ̈ = τ_m − τ_j,  M q̈ = τ_j − D_l q̇ + τ_stop,  τ_j = K (θ − q) + D (θ̇ − q̇),
/// with an optional unilateral end stop at q = `upper`: τ_stop = min(0, −k e − d q̇), e > 0.
#[derive(Clone, Copy)]
struct Linear {
    k: f64,
    d: f64,
    b: f64,
    m: f64,
    dl: f64,
    stop: Option<(f64, f64, f64)>,
}

type State = [f64; 4];

impl Linear {
    fn rig(d: f64) -> Self {
        Self {
            k: K_J,
            d,
            b: B,
            m: M,
            dl: D_L,
            stop: None,
        }
    }

    fn joint_torque(&self, x: &State) -> f64 {
        self.k * (x[0] - x[1]) + self.d * (x[2] - x[3])
    }

    fn rate(&self, x: &State, tau: f64) -> State {
        let tj = self.joint_torque(x);
        let mut link = tj - self.dl * x[3];
        if let Some((upper, ks, ds)) = self.stop {
            let e = x[1] - upper;
            if e > 0.0 {
                link += (-ks * e - ds * x[3]).min(0.0);
            }
        }
        [x[2], x[3], (tau - tj) / self.b, link / self.m]
    }

    fn rk4(&self, x: &State, t: f64, h: f64, tau: &impl Fn(f64) -> f64) -> State {
        let add = |a: &State, k: &State, s: f64| -> State {
            [
                a[0] + s * k[0],
                a[1] + s * k[1],
                a[2] + s * k[2],
                a[3] + s * k[3],
            ]
        };
        let k1 = self.rate(x, tau(t));
        let k2 = self.rate(&add(x, &k1, h / 2.0), tau(t + h / 2.0));
        let k3 = self.rate(&add(x, &k2, h / 2.0), tau(t + h / 2.0));
        let k4 = self.rate(&add(x, &k3, h), tau(t + h));
        let mut y = *x;
        for i in 0..4 {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        y
    }

    /// States at t = i·`every` for i = 0..=T/every, from RK4 steps of `h`.
    fn trajectory(
        &self,
        x0: State,
        h: f64,
        every: usize,
        duration: f64,
        tau: impl Fn(f64) -> f64,
    ) -> Vec<State> {
        let steps = (duration / h).round() as usize;
        let mut out = Vec::with_capacity(steps / every + 1);
        let mut x = x0;
        out.push(x);
        for k in 0..steps {
            x = self.rk4(&x, k as f64 * h, h, &tau);
            if (k + 1) % every == 0 {
                out.push(x);
            }
        }
        out
    }
}

// ---------------------------------------------------------------------------------------
// 1. Accuracy and first-order convergence
// ---------------------------------------------------------------------------------------

/// Max errors of θ, q, τ_j over a run, and the largest |q|, |τ_j| of the reference.
struct Errors {
    theta: f64,
    q: f64,
    tau_j: f64,
    q_max: f64,
    tau_j_max: f64,
}

/// The rig (Table I, no friction, no end stops) open loop under τ_m = 20 sin(2π·3 t) for
/// 1 s, against the linear 4-state model (θ, q, θ̇, q̇) integrated here with classical RK4
/// at 1 µs (its error, ~(hω)⁴, is below 1e-12 rad; nothing of the plant is reused). The
/// plant gets the torque sampled mid-step (its own discretisation error is measured, not a
/// zero-order-hold delay; sampling at the step start changes the figures by < 10 %).
///
/// Measured, split Euler, damped SEA (D_j = 100): at dt = 1e-4 max|Δθ| = 2.35e-3 rad,
/// max|Δq| = 2.36e-3 rad (0.47 % of max|q| = 0.50 rad), max|Δτ_j| = 2.34e-2 N·m (0.49 % of
/// max|τ_j| = 4.79); error ratio dt = 1e-4 : 5e-5 = 2.00 for all three. Standard SEA
/// (D_j = 0): max|Δq| = 3.39e-4 rad, max|Δτ_j| = 0.223 N·m (2.3 % of 9.80 N·m, the
/// undamped 5.8 Hz spring mode loses amplitude to the implicit coupling), ratio 1.97.
/// Implicit midpoint: damped max|Δq| = 7.43e-8 rad, max|Δτ_j| = 7.11e-6 N·m; standard
/// max|Δq| = 2.66e-7 rad, max|Δτ_j| = 1.29e-4 N·m; ratio 4.00 for all (second order).
#[test]
fn integrators_converge_at_their_order_on_the_rig() {
    let model = rig_model();
    let tau = |t: f64| 20.0 * (2.0 * PI * 3.0 * t).sin();
    const H_REF: f64 = 1e-6;
    const SAMPLE: f64 = 5e-5;
    // (integrator, D_j, bound on max|Δq| and max|Δθ| [rad], bound on max|Δτ_j| [N·m] at
    // dt = 1e-4, the range of the error ratio from halving dt)
    for (integrator, damping, q_bound, tau_bound, ratio) in [
        (Integrator::SplitEuler, D_J, 3e-3, 0.03, 1.6..=2.6),
        (Integrator::SplitEuler, 0.0, 4e-4, 0.25, 1.6..=2.6),
        (Integrator::ImplicitMidpoint, D_J, 1e-7, 1e-5, 3.6..=4.4),
        (Integrator::ImplicitMidpoint, 0.0, 4e-7, 4e-4, 3.6..=4.4),
    ] {
        let lin = Linear::rig(damping);
        let reference =
            lin.trajectory([0.0; 4], H_REF, (SAMPLE / H_REF).round() as usize, 1.0, tau);
        let run = |dt: f64| {
            let mut p = plant_with(&model, &rig_toml(damping, ""), Actuation::Sea, integrator);
            let stride = (dt / SAMPLE).round() as usize;
            let mut e = Errors {
                theta: 0.0,
                q: 0.0,
                tau_j: 0.0,
                q_max: 0.0,
                tau_j_max: 0.0,
            };
            for k in 0..(1.0 / dt).round() as usize {
                p.step(&v1(tau((k as f64 + 0.5) * dt)), None, dt).unwrap();
                let r = &reference[(k + 1) * stride];
                e.theta = e.theta.max((p.motor_position()[0] - r[0]).abs());
                e.q = e.q.max((p.links().position()[0] - r[1]).abs());
                e.tau_j = e
                    .tau_j
                    .max((p.joint_torque()[0] - lin.joint_torque(r)).abs());
                e.q_max = e.q_max.max(r[1].abs());
                e.tau_j_max = e.tau_j_max.max(lin.joint_torque(r).abs());
            }
            e
        };
        let (coarse, fine) = (run(1e-4), run(5e-5));
        let ratios = [
            coarse.theta / fine.theta,
            coarse.q / fine.q,
            coarse.tau_j / fine.tau_j,
        ];
        eprintln!(
            "{integrator:?}, D_j = {damping}: dt = 1e-4: max|Δθ| = {:.3e} rad, max|Δq| = {:.3e} rad \
             ({:.2e} % of {:.3}), max|Δτ_j| = {:.3e} N·m ({:.2e} % of {:.3}); ratios θ, q, τ_j = \
             {:.3}, {:.3}, {:.3}",
            coarse.theta,
            coarse.q,
            100.0 * coarse.q / coarse.q_max,
            coarse.q_max,
            coarse.tau_j,
            100.0 * coarse.tau_j / coarse.tau_j_max,
            coarse.tau_j_max,
            ratios[0],
            ratios[1],
            ratios[2]
        );
        for r in ratios {
            assert!(
                ratio.contains(&r),
                "{integrator:?}, D_j = {damping}: error ratios {ratios:?}"
            );
        }
        for (what, e) in [("Δq", coarse.q), ("Δθ", coarse.theta)] {
            assert!(
                e < q_bound,
                "{integrator:?}, D_j = {damping}: max|{what}| = {e}"
            );
        }
        assert!(
            coarse.tau_j < tau_bound,
            "{integrator:?}, D_j = {damping}: max|Δτ_j| = {}",
            coarse.tau_j
        );
    }
}

// ---------------------------------------------------------------------------------------
// 2. Stiff parameters
// ---------------------------------------------------------------------------------------

/// A link of inertia 1e-4 kg·m² (inline URDF) on K_j = 500, D_j = 100, B = 1.62 at
/// dt = 1e-4: D_j / M = 10⁶ s⁻¹, h D_j / M = 100, far outside explicit Euler's stability
/// region (the fast relative mode λ ≈ −D_j (1/M + 1/B) ≈ −1e6 s⁻¹; h λ ≈ −100). The test
/// first shows that explicit Euler on the same linear system blows up (|x| > 1e10 within 20
/// steps), then that the plant under either integrator, started with a 10 N·m preload
/// (θ − q = 0.02 rad) and q̇ = θ̇ = 1 rad/s, stays bounded and its relative motion decays
/// along the slow mode e^{−(K/D) t} of the reference (RK4 at 1 µs, h λ ≈ −1, inside RK4's
/// stability region). The midpoint rule is A- but not L-stable: its fast mode decays by
/// |(1 + hλ/2)/(1 − hλ/2)| ≈ 0.96 per step, alternating in sign (gone after ~0.05 s here).
///
/// Measured: split Euler, the deflection θ − q agrees with the reference within 0.13 % at
/// t = 0.2, 0.5 and 1 s; implicit midpoint within 1.1e-7. After 1 s it is 0.67 % of the
/// initial one (e^{−5}); |θ̇|, |q̇| ≤ 1.10 rad/s (split) and 1.196 rad/s (midpoint: the
/// light link overshoots the common velocity by (K/D)(θ − q) while the preload relaxes, and
/// the ringing fast mode adds to it in the first steps).
#[test]
fn implicit_coupling_is_stable_for_stiff_damping() {
    const IZZ: f64 = 1e-4;
    const DT: f64 = 1e-4;
    let lin = Linear {
        k: K_J,
        d: D_J,
        b: B,
        m: IZZ,
        dl: 0.0,
        stop: None,
    };
    let x0: State = [0.02, 0.0, 1.0, 1.0];
    // explicit Euler diverges
    let mut x = x0;
    for _ in 0..20 {
        let r = lin.rate(&x, 0.0);
        for i in 0..4 {
            x[i] += DT * r[i];
        }
    }
    let size = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(
        size > 1e10,
        "explicit Euler should blow up here, |x| = {size}"
    );

    let model = disc_model(IZZ);
    let toml = "[joints.joint]\nstiffness = 500.0\ndamping = 100.0\nmotor_inertia = 1.62\n\
                motor_torque_limit = 100.0\n";
    let reference = lin.trajectory(x0, 1e-6, 100, 1.0, |_| 0.0);
    for integrator in INTEGRATORS {
        let mut p = plant_with(&model, toml, Actuation::Sea, integrator);
        p.set_state(&v1(0.0), &v1(1.0), &v1(10.0)).unwrap();
        assert!((p.motor_position()[0] - 0.02).abs() < 1e-15);
        let zero = v1(0.0);
        let mut worst = 0.0f64;
        let mut speed = 0.0f64;
        for (k, r) in reference.iter().enumerate().skip(1) {
            p.step(&zero, None, DT).unwrap();
            speed = speed
                .max(p.motor_velocity()[0].abs())
                .max(p.links().velocity()[0].abs());
            if [2000, 5000, 10_000].contains(&k) {
                let deflection = p.motor_position()[0] - p.links().position()[0];
                let rel = (deflection / (r[0] - r[1]) - 1.0).abs();
                worst = worst.max(rel);
            }
        }
        let deflection = p.motor_position()[0] - p.links().position()[0];
        let relative_velocity = p.motor_velocity()[0] - p.links().velocity()[0];
        eprintln!(
            "stiff, {integrator:?}: deflection(1 s) = {:.3e} rad ({:.3} % of 0.02), worst \
             deviation from RK4 {:.2e}, max speed {speed:.4} rad/s",
            deflection,
            100.0 * deflection / 0.02,
            worst
        );
        assert!(
            speed < 1.2,
            "{integrator:?}: not bounded: max speed {speed}"
        );
        assert!(
            worst < 5e-3,
            "{integrator:?}: slow mode off the reference by {worst}"
        );
        assert!(
            deflection.abs() < 0.01 * 0.02,
            "{integrator:?}: deflection did not decay: {deflection}"
        );
        // on the slow mode: θ̇ − q̇ = −(K/D)(θ − q)
        let slow = -K_J / D_J * deflection;
        assert!(
            (relative_velocity - slow).abs() < 0.01 * slow.abs(),
            "{integrator:?}: {relative_velocity} vs {slow}"
        );
    }
}

/// A spring of K_j = 10⁹ N·m/rad on the rig (B = 1.62, M = 0.5; the two-mass mode at
/// ω = √(K (1/B + 1/M)) = 5.1e4 rad/s, h ω = 5.1 at dt = 1e-4), undamped and with
/// D_j = 100, under τ_m = 20 sin(2π·3 t) for 1 s: motor and link move as one rigid inertia
/// B + M, which the reference integrates (RK4 at 1 µs of (B + M) q̈ = τ_m − D_l q̇, written
/// here). Both integrators stay bounded, with the deflection below 3 τ_max/K. Under the
/// midpoint rule the relative RMS error of q against the rigid reference is at most 1e-6;
/// the split step is stable but wrong by O(1) here (its motor half step takes the link
/// velocity from the start of the step, so for h K ≫ B/h the motor is slaved to the old
/// link velocity and τ_m reaches the link late): asserted above 10 %, to state it.
///
/// Measured: midpoint 8.7e-9 (D_j = 0) and 8.7e-9 (D_j = 100), max |θ − q| 4.7e-9 rad;
/// split Euler 0.82 and 0.82.
#[test]
fn very_stiff_springs_move_motor_and_link_together() {
    let model = rig_model();
    let tau = |t: f64| 20.0 * (2.0 * PI * 3.0 * t).sin();
    let dt = 1e-4;
    let steps = 10_000;
    // the rigid reference (q, q̇), RK4 at 1 µs with the torque mid-step as the plant gets it
    let mut reference = vec![0.0];
    let (mut x, h) = ([0.0f64; 2], 1e-6);
    for k in 0..steps {
        let t_mid = (k as f64 + 0.5) * dt;
        for _ in 0..100 {
            // hold τ at the plant's mid-step sample
            let f = |x: [f64; 2]| [x[1], (tau(t_mid) - D_L * x[1]) / (B + M)];
            let k1 = f(x);
            let k2 = f([x[0] + h / 2.0 * k1[0], x[1] + h / 2.0 * k1[1]]);
            let k3 = f([x[0] + h / 2.0 * k2[0], x[1] + h / 2.0 * k2[1]]);
            let k4 = f([x[0] + h * k3[0], x[1] + h * k3[1]]);
            for i in 0..2 {
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        reference.push(x[0]);
    }
    for damping in [0.0, D_J] {
        let toml = format!(
            "[joints.joint]\nstiffness = 1e9\ndamping = {damping:?}\nmotor_inertia = 1.62\n\
             motor_torque_limit = 100.0\nlink_damping = 0.01\n"
        );
        for integrator in INTEGRATORS {
            let mut p = plant_with(&model, &toml, Actuation::Sea, integrator);
            let (mut error, mut size, mut deflection) = (0.0, 0.0, 0.0f64);
            for k in 0..steps {
                p.step(&v1(tau((k as f64 + 0.5) * dt)), None, dt).unwrap();
                let q = p.links().position()[0];
                error += (q - reference[k + 1]).powi(2);
                size += reference[k + 1].powi(2);
                deflection = deflection.max((p.motor_position()[0] - q).abs());
            }
            let error = (error / size).sqrt();
            eprintln!(
                "K_j = 1e9, D_j = {damping}, {integrator:?}: relative RMS error of q against \
                 the rigid reference {error:.2e}, max |θ − q| = {deflection:.2e} rad"
            );
            match integrator {
                Integrator::ImplicitMidpoint => {
                    assert!(error < 1e-6, "{integrator:?}, D_j = {damping}: {error}")
                }
                Integrator::SplitEuler => {
                    assert!(error > 0.1, "{integrator:?}, D_j = {damping}: {error}")
                }
            }
            assert!(
                deflection < 3.0 * 100.0 / 1e9,
                "{integrator:?}: {deflection}"
            );
        }
    }
}

/// The motor side of each integrator has two implementations: one scalar equation per
/// joint when B, K_j and D_j are diagonal, and the dense Cholesky solves otherwise (the
/// split step's motor half step, the midpoint step's motor elimination). Both must
/// integrate the same equation (the scalar one is what sections 1, 4-6 and
/// plant_accuracy.rs check against independent references). The xArm7 with friction on every motor (Stribeck slopes on and off) and
/// damped SEAs, driven by g(q₀) plus a sine for 0.5 s, once with its diagonal K_j and once
/// with K_j's (1, 2) entries set to 1e-300 (numerically nothing, but not zero, so the dense
/// path runs): θ, θ̇, q, q̇ and τ_j agree within 1e-9 (relative to their largest value), the
/// difference of two orderings of the same floating-point sums.
/// Measured: largest relative difference 1.4e-13 (split Euler), 7.1e-13 (midpoint).
#[test]
fn coupled_and_uncoupled_motor_steps_agree() {
    let model = xarm_model();
    let toml = format!(
        "{}[defaults.friction]\ncoulomb = 2.0\nstatic = 3.0\nstribeck_velocity = 0.05\n\
         viscous = 5.0\n",
        xarm_toml(100.0, 0.01)
    );
    let diagonal = resolve(&model, &toml);
    let names: Vec<String> = model.joint_names().map(|j| format!("{j:?}")).collect();
    let rows: Vec<String> = (0..7)
        .map(|i| {
            let row: Vec<&str> = (0..7)
                .map(|j| match (i, j) {
                    _ if i == j => "1000.0",
                    (0, 1) | (1, 0) => "1e-300",
                    _ => "0.0",
                })
                .collect();
            format!("[{}]", row.join(", "))
        })
        .collect();
    let coupled = resolve(
        &model,
        &format!(
            "{toml}[matrices]\njoints = [{}]\nstiffness = [{}]\n",
            names.join(", "),
            rows.join(", ")
        ),
    );
    assert!(!coupled.is_uncoupled() && diagonal.is_uncoupled());
    let q0 = xarm_pose();
    let preload = sea_dynamics::gravity(&model, &mut Workspace::new(&model), &q0)
        .unwrap()
        .clone();
    let signals = |p: &SeaPlant<ReducedLinks>| {
        [
            p.motor_position().clone(),
            p.motor_velocity().clone(),
            p.links().position().clone(),
            p.links().velocity().clone(),
            p.joint_torque().clone(),
        ]
    };
    for integrator in INTEGRATORS {
        let mut plants = [&diagonal, &coupled].map(|sea| {
            let links = ReducedLinks::new(model.clone(), sea).unwrap();
            let mut p = SeaPlant::new(sea.clone(), links, Actuation::Sea).unwrap();
            p.set_integrator(integrator).unwrap();
            p.set_state(&q0, &DVector::zeros(7), &preload).unwrap();
            p
        });
        let mut worst = 0.0f64;
        for k in 0..5000 {
            let s = (2.0 * PI * 2.0 * k as f64 * 1e-4).sin();
            let command = preload.map(|g| g + 20.0 * s);
            for p in &mut plants {
                p.step(&command, None, 1e-4).unwrap();
            }
            let [a, b] = [signals(&plants[0]), signals(&plants[1])];
            for (x, y) in a.iter().zip(&b) {
                let scale = x.amax().max(1e-3);
                worst = worst.max((x - y).amax() / scale);
            }
        }
        println!(
            "{integrator:?}: coupled vs uncoupled motor step: largest relative difference \
             {worst:.1e}"
        );
        assert!(worst <= 1e-9, "{integrator:?}: {worst:e}");
    }
}

// ---------------------------------------------------------------------------------------
// 3. End stops
// ---------------------------------------------------------------------------------------

/// The damped rig (Table I) with its end stop (10000 N·m/rad, 10 N·m·s/rad, upper = 0),
/// released at q = −0.1 and pushed by τ_m = 20 N·m into the wall for 3 s. Static
/// equilibrium of the springs in series, independent of any dynamics: at rest τ_j = τ_m
/// (motor side) and k_stop e = τ_j (link side), so q = upper + τ_m / k_stop = 2e-3 rad and
/// θ − q = τ_m / K_j = 0.04 rad. Measured: q = 2.000e-3 rad (error < 1e-7 relative).
#[test]
fn end_stop_holds_the_link_at_the_static_deflection() {
    let model = rig_model();
    let mut p = plant(&model, &rig_toml(D_J, &stop_toml(-PI, 0.0)), Actuation::Sea);
    p.set_state(&v1(-0.1), &v1(0.0), &v1(0.0)).unwrap();
    let tau = 20.0;
    for _ in 0..30_000 {
        p.step(&v1(tau), None, 1e-4).unwrap();
    }
    let q = p.links().position()[0];
    let deflection = p.motor_position()[0] - q;
    eprintln!("end stop: q = {q:.7e} (static 2e-3), θ − q = {deflection:.7e} (static 0.04)");
    assert!((q - tau / 1e4).abs() < 0.01 * tau / 1e4, "q = {q}");
    assert!(
        (deflection - tau / K_J).abs() < 0.01 * tau / K_J,
        "θ − q = {deflection}"
    );
    assert!((p.joint_torque()[0] - tau).abs() < 0.01 * tau);
    assert!((p.links().end_stop_torque(0) + tau).abs() < 0.01 * tau);
}

/// The standard rig (D_j = 0, so the link bounces: the stop alone has damping ratio
/// 10 / (2√(10000·0.5)) ≈ 0.07) driven into the upper stop (+20 N·m, upper = 0) and into the
/// lower stop (−20 N·m, lower = −0.05): over 3 s of bounces (≥ 5 separate contacts, at up
/// to 1.6 rad/s) the reported stop torque `ReducedLinks::end_stop_torque` is on the correct
/// side at every step (≤ 0 at the upper stop, ≥ 0 at the lower one, zero out of contact),
/// i.e. it never pulls the link back towards the wall while it leaves. (The sign convention
/// is the joint torque's; the method's doc "positive pushes towards the allowed range" is
/// only true at the lower stop.)
#[test]
fn end_stop_torque_only_pushes_over_a_bounce() {
    let model = rig_model();
    for (tau, lower, upper, q0) in [(20.0, -PI, 0.0, -0.1), (-20.0, -0.05, 0.0, -0.02)] {
        let mut p = plant(
            &model,
            &rig_toml(0.0, &stop_toml(lower, upper)),
            Actuation::Sea,
        );
        p.set_state(&v1(q0), &v1(0.0), &v1(0.0)).unwrap();
        let (mut contacts, mut in_contact, mut pushed) = (0, false, 0.0f64);
        for _ in 0..30_000 {
            p.step(&v1(tau), None, 1e-4).unwrap();
            let q = p.links().position()[0];
            let t = p.links().end_stop_torque(0);
            let contact = q > upper || q < lower;
            if contact && !in_contact {
                contacts += 1;
            }
            in_contact = contact;
            if !contact {
                assert_eq!(t, 0.0, "stop torque {t} out of contact at q = {q}");
            } else if q > upper {
                assert!(t <= 0.0, "upper stop pulls: {t} at q = {q}");
            } else {
                assert!(t >= 0.0, "lower stop pulls: {t} at q = {q}");
            }
            pushed = pushed.max(t.abs());
        }
        eprintln!("bounce (τ_m = {tau}): {contacts} contacts, max |stop torque| {pushed:.1} N·m");
        assert!(
            contacts >= 5,
            "only {contacts} contacts: no bounce to check"
        );
        assert!(pushed > 50.0, "the stop hardly pushed: {pushed} N·m");
    }
}

/// The end stop only pushes within a step too: the continuous law (and `end_stop_torque`)
/// is max(0, ·) of the spring-damper, so the stop damping must not pull the link back while
/// it leaves the stop (it would, by up to d·|q̇| over the last d/k = 1 ms of every contact,
/// if the step applied the full spring-damper whenever the link is past the stop).
///
/// Checked two ways on the standard rig's bounce, for both integrators: (a) the stop torque
/// the step actually applied, recovered from the step's link equation (g ≡ 0; split Euler:
/// M (q̇⁺ − q̇)/h = τ_j⁺ − D_l q̇⁺ + τ_stop; implicit midpoint: M (q̇⁺ − q̇)/h = τ̄_j −
/// D_l q̇̄ + τ_stop with τ̄_j = (τ_j + τ_j⁺)/2, the coupling being linear), must not pull by
/// more than 1 % of the peak push, and must be zero in steps that start and end out of
/// contact; (b) the exit speed of the first bounce against the unilateral RK4 reference
/// (1 µs), independent of the plant: at dt = 1e-5 within 0.6 %. Measured: pulls 0.000 N·m
/// of a 145 N·m push under both; exit speed 0.29 % off (split Euler, halving with dt) and
/// 0.03 % (midpoint).
#[test]
fn end_stop_never_pulls_within_a_step() {
    let model = rig_model();
    let toml = rig_toml(0.0, &stop_toml(-PI, 0.0));
    // the first bounce of the reference
    let lin = Linear {
        stop: Some((0.0, 1e4, 10.0)),
        ..Linear::rig(0.0)
    };
    let exit = |mut step: Box<dyn FnMut() -> (f64, f64) + '_>| {
        let mut contact = false;
        loop {
            let (q, qd) = step();
            contact |= q > 0.0;
            if contact && q < 0.0 {
                return qd;
            }
        }
    };
    let mut x: State = [-0.1, -0.1, 0.0, 0.0];
    let mut t = 0.0;
    let reference = exit(Box::new(move || {
        x = lin.rk4(&x, t, 1e-6, &|_| 20.0);
        t += 1e-6;
        (x[1], x[3])
    }));
    for integrator in INTEGRATORS {
        // (a) applied stop torque over 3 s of bounces at dt = 1e-4
        let dt = 1e-4;
        let mut p = plant_with(&model, &toml, Actuation::Sea, integrator);
        p.set_state(&v1(-0.1), &v1(0.0), &v1(0.0)).unwrap();
        let (mut pull, mut push) = (0.0f64, 0.0f64);
        for _ in 0..30_000 {
            let (q, qd, tau_j) = (
                p.links().position()[0],
                p.links().velocity()[0],
                p.joint_torque()[0],
            );
            p.step(&v1(20.0), None, dt).unwrap();
            let (q1, qd1, tau_j1) = (
                p.links().position()[0],
                p.links().velocity()[0],
                p.joint_torque()[0],
            );
            let applied = match integrator {
                Integrator::SplitEuler => M * (qd1 - qd) / dt - tau_j1 + D_L * qd1,
                Integrator::ImplicitMidpoint => {
                    M * (qd1 - qd) / dt - 0.5 * (tau_j + tau_j1) + D_L * 0.5 * (qd + qd1)
                }
            };
            if q > 0.0 || q1 > 0.0 {
                pull = pull.max(applied);
                push = push.max(-applied);
            } else {
                assert!(
                    applied.abs() < 1e-6,
                    "{integrator:?}: stop torque {applied} out of contact"
                );
            }
        }
        // (b) first bounce against the reference
        let mut p = plant_with(&model, &toml, Actuation::Sea, integrator);
        p.set_state(&v1(-0.1), &v1(0.0), &v1(0.0)).unwrap();
        let simulated = exit(Box::new(move || {
            p.step(&v1(20.0), None, 1e-5).unwrap();
            (p.links().position()[0], p.links().velocity()[0])
        }));
        let error = (simulated / reference - 1.0).abs();
        eprintln!(
            "stop in the step, {integrator:?}: pulls up to {pull:.3} N·m (push {push:.1}); exit \
             speed {simulated:.5} vs reference {reference:.5} ({:.2} %)",
            100.0 * error
        );
        assert!(
            pull <= 0.01 * push,
            "{integrator:?}: the stop pulled with {pull} N·m (peak push {push})"
        );
        assert!(
            error < 6e-3,
            "{integrator:?}: exit speed off by {:.2} %",
            100.0 * error
        );
    }
}

// ---------------------------------------------------------------------------------------
// 4. Friction
// ---------------------------------------------------------------------------------------

/// Coulomb 2, Stribeck peak 3 N·m at 0.05 rad/s, viscous 5 N·m·s/rad on the rig's motor
/// (D_j = 100), link locked (a disc of 1e6 kg·m²) or free (the rig, M = 0.5), from rest.
///
/// - Below the peak (τ_m = 1.5, 2.5, 2.9 N·m) the motor is held for 1 s: its speed never
///   exceeds the creep bound of the regularised law, ω_ε artanh(τ_m/τ_s) (the velocity at
///   which τ_s tanh(v/ω_ε) balances the load; 0.55, 1.2, 2.0 ·10⁻³ rad/s), so it drifts by
///   less than that times 1 s. Measured: free rig 5.48e-4, 1.193e-3, 1.998e-3 rad/s.
/// - Above it (3.5 N·m) the free rig breaks away (0.26 rad/s after 1 s, > 100× creep) and
///   after 6 s slides steadily at the v that solves
///   τ_m = τ_c + (τ_s − τ_c) e^{−(v/ω_s)²} + b v + D_l v (found here by bisection;
///   v = 0.29940 rad/s); there the friction the plant reports equals `friction_torque` at
///   the motor velocity, i.e. −(τ_c + b v) up to the Stribeck remainder (e^{−36}, nil) and
///   the tanh (1 − tanh(300), nil).
#[test]
fn friction_holds_below_the_stribeck_peak_and_slides_above() {
    let eps = DEFAULT_REGULARIZATION_VELOCITY;
    let toml = rig_toml(D_J, FRICTION_TOML);
    for (name, model) in [("locked", disc_model(1e6)), ("free", rig_model())] {
        for tau in [1.5, 2.5, 2.9] {
            let bound = eps * (tau / FRICTION.static_friction).atanh();
            let mut p = plant(&model, &toml, Actuation::Sea);
            let mut speed = 0.0f64;
            for _ in 0..10_000 {
                p.step(&v1(tau), None, 1e-4).unwrap();
                speed = speed.max(p.motor_velocity()[0].abs());
            }
            let drift = p.motor_position()[0];
            eprintln!(
                "friction, {name} link, τ_m = {tau}: max θ̇ = {speed:.3e} rad/s (creep bound \
                 {bound:.3e}), θ(1 s) = {drift:.3e} rad"
            );
            assert!(
                speed <= 1.001 * bound,
                "{name}, τ_m = {tau}: θ̇ = {speed} > {bound}"
            );
            assert!(drift.abs() <= bound, "{name}, τ_m = {tau}: drift {drift}");
        }
    }

    let tau = 3.5;
    let mut p = plant(&rig_model(), &toml, Actuation::Sea);
    for _ in 0..10_000 {
        p.step(&v1(tau), None, 1e-4).unwrap();
    }
    let breakaway = p.motor_velocity()[0];
    assert!(breakaway > 0.1, "no breakaway at 3.5 N·m: θ̇ = {breakaway}");
    let mut before = 0.0;
    for _ in 0..50_000 {
        before = p.motor_velocity()[0];
        p.step(&v1(tau), None, 1e-4).unwrap();
    }
    let v = p.motor_velocity()[0];
    // τ_m = −τ_f(v) + D_l v at steady sliding (τ_j = D_l q̇, q̇ = θ̇)
    let residual = |v: f64| tau + friction_torque(&FRICTION, v, eps).0 - D_L * v;
    let (mut lo, mut hi) = (0.1, 1.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if residual(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let v_ss = 0.5 * (lo + hi);
    let reported = p.friction_torque()[0];
    let (expected, _) = friction_torque(&FRICTION, before, eps);
    let coulomb_viscous = -(FRICTION.coulomb + FRICTION.viscous * v);
    eprintln!(
        "sliding: θ̇ = {v:.6} rad/s (steady state {v_ss:.6}), τ_f = {reported:.6} N·m, \
         −(τ_c + b v) = {coulomb_viscous:.6}, τ_m + τ_f − τ_j = {:.2e}",
        tau + reported - p.joint_torque()[0]
    );
    assert!(
        (v / v_ss - 1.0).abs() < 1e-4,
        "θ̇ = {v}, steady state {v_ss}"
    );
    assert!((p.links().velocity()[0] - v).abs() < 1e-4 * v);
    assert_eq!(
        reported, expected,
        "reported friction is not τ_f(θ̇) at the step start"
    );
    assert!(
        (reported - coulomb_viscous).abs() < 1e-4,
        "{reported} vs {coulomb_viscous}"
    );
}

// ---------------------------------------------------------------------------------------
// 5. Energy
// ---------------------------------------------------------------------------------------

/// ½ q̇ᵀ M(q) q̇ + U(q), U = −Σ m_i gᵀ c_i, c_i the world centre of mass of body i (from
/// forward kinematics and the body inertias; the integrator uses neither U nor this M).
fn link_energy(
    model: &Model,
    ws: &mut Workspace,
    q: &DVector<f64>,
    v: &DVector<f64>,
) -> (f64, f64) {
    let m = mass_matrix(model, ws, q).unwrap();
    let kinetic = 0.5 * v.dot(&(m * v));
    forward_kinematics(model, ws, q).unwrap();
    let g = model.gravity();
    let potential: f64 = (0..model.nv())
        .map(|i| {
            let inertia = model.body_inertia(i);
            let c = ws.body_placement(i).transform_point(&inertia.com());
            -inertia.mass * g.dot(&c)
        })
        .sum();
    (kinetic + potential, kinetic)
}

/// Link energy plus motor kinetic energy ½ θ̇ᵀ B θ̇ and spring energy ½ (θ−q)ᵀ K (θ−q).
fn plant_energy(model: &Model, ws: &mut Workspace, p: &SeaPlant<ReducedLinks>) -> (f64, f64) {
    let (links, kinetic) = link_energy(model, ws, p.links().position(), p.links().velocity());
    let (s, w) = (p.sea(), p.motor_velocity());
    let d = p.motor_position() - p.links().position();
    (
        links + 0.5 * w.dot(&(s.motor_inertia() * w)) + 0.5 * d.dot(&(s.stiffness() * &d)),
        kinetic,
    )
}

fn xarm_toml(damping: f64, link_damping: f64) -> String {
    format!(
        "[defaults]\nstiffness = 1000.0\ndamping = {damping:?}\nmotor_inertia = 0.5\n\
         motor_torque_limit = 100.0\nlink_damping = {link_damping:?}\n"
    )
}

/// A non-equilibrium pose of the xArm7 (it falls and whips under gravity).
fn xarm_pose() -> DVector<f64> {
    DVector::from_vec(vec![0.3, 0.5, -0.2, 1.0, 0.4, 0.8, -0.5])
}

/// Energy samples of a passive run: (max |E − E₀| over [0, 1 s], over (1 s, T], E(1) − E₀,
/// E(T) − E₀, max link kinetic energy).
fn passive_energy(
    actuation: Actuation,
    integrator: Integrator,
    dt: f64,
    duration: f64,
) -> [f64; 5] {
    let model = xarm_model();
    let mut ws = Workspace::new(&model);
    let mut p = plant_with(&model, &xarm_toml(0.0, 0.0), actuation, integrator);
    let zero = DVector::zeros(7);
    p.set_state(&xarm_pose(), &zero, &zero).unwrap();
    let mut energy = |p: &SeaPlant<ReducedLinks>| match actuation {
        Actuation::Sea => plant_energy(&model, &mut ws, p),
        // the motor state is not used (and not moved) by the ideal torque source
        Actuation::IdealTorque => {
            link_energy(&model, &mut ws, p.links().position(), p.links().velocity())
        }
    };
    let (e0, _) = energy(&p);
    let mut out = [0.0f64; 5];
    let n = (duration / dt).round() as usize;
    let one = (1.0 / dt).round() as usize;
    for k in 1..=n {
        p.step(&zero, None, dt).unwrap();
        let (e, kinetic) = energy(&p);
        let de = e - e0;
        let slot = if k <= one { 0 } else { 1 };
        out[slot] = out[slot].max(de.abs());
        if k == one {
            out[2] = de;
        }
        out[3] = de;
        out[4] = out[4].max(kinetic);
    }
    out
}

/// The passive xArm7 (gravity on, no link damping, no end stops), released from rest at a
/// non-equilibrium pose, 2 s at dt = 1e-4. The energy is evaluated independently of the
/// integrator (CRBA mass matrix and centres of mass from forward kinematics; RK4 on
/// `forward_dynamics` at the same step conserves this E to 2e-9 J, checked while writing
/// this test).
///
/// Split Euler, ideal torque source, zero torque: the step is semi-implicit Euler with
/// C q̇ + g and M taken at the start of the step, which for a configuration-dependent M is
/// not exactly symplectic. Measured: max|E − E₀| = 0.32 J over the first second and 1.04 J
/// over 2 s (2.5 % of the peak kinetic energy 41 J); at dt = 5e-5 the first-second figure
/// is 0.153 J (ratio 2.07: an O(h) error). E(1) − E₀ = 0.30 J, E(2) − E(1) = 0.33 J: the
/// drift over the second second is not larger than over the first, roughly (ratio 1.1).
/// (Over longer runs the error wanders: −0.3 … +1.0 J over 8 s from this pose; from the
/// near-upright pose (0, 0.3, 0, 0.3, 0, 0.3, 0) it grows to +5 J (12 % of 42 J) in 8 s at
/// dt = 1e-4, but only to +1.2 J at 5e-5 and +0.24 J at 2.5e-5.) SEA (D_j = 0, K_j = 1000,
/// B = 0.5, no friction, zero motor torque), with the motor kinetic and the spring energy:
/// max|E − E₀| = 2.6e-2 J over 2 s, 0.16 % of the peak link kinetic energy 16.3 J.
///
/// Implicit midpoint, ideal torque source: max|E − E₀| = 2.1e-3 J over the first second,
/// 2.7e-3 J over 2 s (0.007 % of 39.9 J), ratio 4.00 at dt/2 (an O(h²) error); SEA: see
/// the printed figure (10 s runs: `undamped_sea_chains_keep_their_energy`).
#[test]
fn passive_xarm7_conserves_energy() {
    // (integrator, bound on max|ΔE| / max KE, range of the first-second ratio at dt/2)
    for (integrator, bound, ratio) in [
        (Integrator::SplitEuler, 0.03, 1.6..=2.6),
        (Integrator::ImplicitMidpoint, 2e-4, 3.6..=4.4),
    ] {
        let [first, second, e1, e2, kinetic] =
            passive_energy(Actuation::IdealTorque, integrator, 1e-4, 2.0);
        let [first_fine, ..] = passive_energy(Actuation::IdealTorque, integrator, 5e-5, 1.0);
        let worst = first.max(second);
        eprintln!(
            "{integrator:?}, ideal torque: max|ΔE| = {first:.3e} J (first s), {second:.3e} J \
             (second s), {:.3} % of max KE {kinetic:.2} J; E(1) − E0 = {e1:.3e}, \
             E(2) − E(1) = {:.3e}; first second at dt/2: {first_fine:.3e} (ratio {:.3})",
            100.0 * worst / kinetic,
            e2 - e1,
            first / first_fine
        );
        assert!(
            worst < bound * kinetic,
            "{integrator:?}: energy error {worst} J, peak KE {kinetic} J"
        );
        assert!(
            ratio.contains(&(first / first_fine)),
            "{integrator:?}: energy error not of the integrator's order"
        );
        assert!(
            (e2 - e1).abs() < 1.5 * e1.abs().max(0.01 * kinetic),
            "{integrator:?}: drift grows"
        );
    }

    for (integrator, bound) in [
        (Integrator::SplitEuler, 3e-3),
        (Integrator::ImplicitMidpoint, 1e-4),
    ] {
        let [first, second, _, _, kinetic] = passive_energy(Actuation::Sea, integrator, 1e-4, 2.0);
        let worst = first.max(second);
        eprintln!(
            "{integrator:?}, SEA, D_j = 0: max|ΔE| = {worst:.3e} J over 2 s, {:.4} % of max \
             link KE {kinetic:.2} J",
            100.0 * worst / kinetic
        );
        assert!(
            worst < bound * kinetic,
            "{integrator:?}: energy error {worst} J, peak KE {kinetic} J"
        );
    }
}

/// A chain of [`undamped_sea_chains_keep_their_energy`]: name, model, SEA spec (TOML), q₀,
/// q̇₀ and the spring preload.
type Chain<'a> = (
    &'a str,
    &'a Arc<Model>,
    String,
    DVector<f64>,
    DVector<f64>,
    DVector<f64>,
);

/// Issue 13: a passive, undamped, frictionless SEA chain keeps its energy within 1e-3 of
/// its peak kinetic energy over 10 s at the default step, with no drift, under the
/// implicit midpoint rule. Two chains: the rig (Table I with D_j = 0 and D_l = 0, no end
/// stop; g ≡ 0, so the chain is linear), started with a 20 N·m spring preload and the link
/// at 1 rad/s; and the xArm7 of `xarm_toml` with D_j = 0, D_l = 0, released from rest at a
/// non-equilibrium pose without preload (it falls and whips; motor kinetic and spring
/// energy included). "No drift": the mean of E − E₀ over the last second is at most a
/// quarter of the bound (the error does not accumulate). Split Euler, run on the same
/// chains, loses 20 % of the rig's energy (the check can fail).
///
/// Measured: rig, midpoint max|E − E₀| = 1.7e-11 of the peak kinetic energy 1.46 J
/// (rounding: the chain is linear and the midpoint rule conserves its quadratic energy);
/// split Euler 0.20. xArm7, midpoint 9.4e-5 of 39.1 J, mean E − E₀ over the last second
/// 1.5e-5 of it; split Euler 1.1e-3.
#[test]
fn undamped_sea_chains_keep_their_energy() {
    const DT: f64 = 1e-4;
    const STEPS: usize = 100_000;
    let rig = rig_model();
    let xarm = xarm_model();
    let chains: [Chain<'_>; 2] = [
        (
            "rig",
            &rig,
            "[joints.joint]\nstiffness = 500.0\ndamping = 0.0\nmotor_inertia = 1.62\n\
             motor_torque_limit = 100.0\n"
                .into(),
            v1(0.0),
            v1(1.0),
            v1(20.0),
        ),
        (
            "xArm7",
            &xarm,
            xarm_toml(0.0, 0.0),
            xarm_pose(),
            DVector::zeros(7),
            DVector::zeros(7),
        ),
    ];
    for (name, model, toml, q0, qd0, preload) in &chains {
        let mut ws = Workspace::new(model);
        for integrator in INTEGRATORS {
            let mut p = plant_with(model, toml, Actuation::Sea, integrator);
            p.set_state(q0, qd0, preload).unwrap();
            let zero = DVector::zeros(q0.len());
            let (e0, _) = plant_energy(model, &mut ws, &p);
            let (mut worst, mut kinetic, mut first, mut last) = (0.0f64, 0.0f64, 0.0, 0.0);
            let second = (1.0 / DT) as usize;
            for k in 1..=STEPS {
                p.step(&zero, None, DT).unwrap();
                let (e, _) = plant_energy(model, &mut ws, &p);
                let w = p.motor_velocity();
                let motor = 0.5 * w.dot(&(p.sea().motor_inertia() * w));
                let (_, links) =
                    link_energy(model, &mut ws, p.links().position(), p.links().velocity());
                kinetic = kinetic.max(links + motor);
                worst = worst.max((e - e0).abs());
                if k <= second {
                    first += (e - e0) / second as f64;
                } else if k > STEPS - second {
                    last += (e - e0) / second as f64;
                }
            }
            eprintln!(
                "{name}, {integrator:?}: over 10 s max|E − E₀| = {worst:.3e} J = {:.2e} of the \
                 peak kinetic energy {kinetic:.3} J; mean E − E₀ over the first second \
                 {first:.2e} J, over the last {last:.2e} J",
                worst / kinetic
            );
            match integrator {
                Integrator::ImplicitMidpoint => {
                    assert!(worst <= 1e-3 * kinetic, "{name}: {worst} J of {kinetic} J");
                    assert!(last.abs() <= 0.25e-3 * kinetic, "{name}: drift {last} J");
                }
                // the rig's undamped spring mode loses a fifth of its energy in 10 s; on
                // the xArm7 (whose energy is mostly in the rigid-body swing) the split step
                // is near the bound, and its figure is printed only
                Integrator::SplitEuler if *name == "rig" => {
                    assert!(
                        worst > 1e-2 * kinetic,
                        "{name}: split Euler kept its energy"
                    )
                }
                Integrator::SplitEuler => {}
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// 6. Energy balance with damping
// ---------------------------------------------------------------------------------------

/// With D_j > 0 (friction off) the energy change over a run must equal the work of the
/// motor ∫ τ_m θ̇ dt minus the dissipation ∫ (θ̇−q̇)ᵀ D_j (θ̇−q̇) dt + ∫ q̇ᵀ D_l q̇ dt, the
/// integrals taken by the trapezoidal rule on the plant's states and E evaluated as in the
/// energy test: a check of the signs and sizes of the coupling and damping terms that does
/// not use the plant's equations.
///
/// Measured: the driven rig (D_j = 100, τ_m = 20 sin(2π·3t), 1 s):
/// mismatch |ΔE − (W − Diss)| = 2.0 % of Diss at dt = 1e-4 (1.0 % at 5e-5, first order); the passive
/// xArm7 falling under gravity (D_j = 100, K_j = 1000, B = 0.5, D_l = 0.05, 2 s; 3.6 J
/// dissipated): 2.3 % (1.1 % at 5e-5); with D_j = 10: 0.2 %.
#[test]
fn energy_balance_with_damping() {
    // the rig, driven
    let model = rig_model();
    let mut ws = Workspace::new(&model);
    let mut mismatches = vec![];
    for dt in [1e-4f64, 5e-5] {
        let mut p = plant(&model, &rig_toml(D_J, ""), Actuation::Sea);
        let (e0, _) = plant_energy(&model, &mut ws, &p);
        let (mut work, mut dissipated) = (0.0, 0.0);
        let power = |p: &SeaPlant<ReducedLinks>| {
            let rel = p.motor_velocity()[0] - p.links().velocity()[0];
            D_J * rel * rel + D_L * p.links().velocity()[0].powi(2)
        };
        for k in 0..(1.0 / dt).round() as usize {
            let tau = 20.0 * (2.0 * PI * 3.0 * (k as f64 + 0.5) * dt).sin();
            let (w0, d0) = (p.motor_velocity()[0], power(&p));
            p.step(&v1(tau), None, dt).unwrap();
            work += dt * tau * 0.5 * (w0 + p.motor_velocity()[0]);
            dissipated += dt * 0.5 * (d0 + power(&p));
        }
        let (e, _) = plant_energy(&model, &mut ws, &p);
        let mismatch = (e - e0 - (work - dissipated)).abs() / dissipated;
        eprintln!(
            "rig, dt = {dt}: ΔE = {:.5} J, W = {work:.5} J, Diss = {dissipated:.5} J, \
             mismatch {:.2} % of Diss",
            e - e0,
            100.0 * mismatch
        );
        mismatches.push(mismatch);
    }
    assert!(
        mismatches[0] < 0.03,
        "rig: energy balance off by {:.2} %",
        100.0 * mismatches[0]
    );
    assert!(mismatches[1] < 0.6 * mismatches[0]);

    // the xArm7, falling
    let model = xarm_model();
    let mut ws = Workspace::new(&model);
    let zero = DVector::zeros(7);
    for (damping, bound) in [(D_J, 0.03), (10.0, 0.005)] {
        let link_damping = 0.05;
        let mut p = plant(&model, &xarm_toml(damping, link_damping), Actuation::Sea);
        p.set_state(&xarm_pose(), &zero, &zero).unwrap();
        let (e0, _) = plant_energy(&model, &mut ws, &p);
        let power = |p: &SeaPlant<ReducedLinks>| {
            let rel = p.motor_velocity() - p.links().velocity();
            rel.dot(&(p.sea().damping() * &rel))
                + p.links()
                    .velocity()
                    .dot(&p.sea().link_damping().component_mul(p.links().velocity()))
        };
        let dt = 1e-4;
        let mut dissipated = 0.0;
        for _ in 0..20_000 {
            let d0 = power(&p);
            p.step(&zero, None, dt).unwrap();
            dissipated += dt * 0.5 * (d0 + power(&p));
        }
        let (e, _) = plant_energy(&model, &mut ws, &p);
        let mismatch = (e - e0 + dissipated).abs() / dissipated;
        eprintln!(
            "xArm7, D_j = {damping}: ΔE = {:.4} J, Diss = {dissipated:.4} J, mismatch {:.2} %",
            e - e0,
            100.0 * mismatch
        );
        assert!(
            mismatch < bound,
            "xArm7, D_j = {damping}: off by {:.2} %",
            100.0 * mismatch
        );
    }
}

// ---------------------------------------------------------------------------------------
// 7. Ideal torque source
// ---------------------------------------------------------------------------------------

/// With `Actuation::IdealTorque` the links obey M q̈ + C q̇ + g + D_l q̇ = τ (τ_j ≡ τ_m,
/// clamped at ±τ_max): from random states of the xArm7 one step must give, with split Euler,
/// (q̇⁺ − q̇)/h = `sea_dynamics::forward_dynamics`(q, q̇, τ − D_l q̇⁺) and q⁺ = q + h q̇⁺
/// (semi-implicit Euler with the damping implicit), and with the implicit midpoint rule
/// (q̇⁺ − q̇)/h = forward_dynamics(q + (h/2) q̇, q̇, τ − D_l q̇̄) and q⁺ = q + h q̇̄,
/// q̇̄ = (q̇ + q̇⁺)/2 (the first step after a state is set predicts the midpoint velocity by
/// q̇). Both hold to rounding: bound 1e-8 relative; measured ≤ 4e-15. Also τ_j = clamp(τ),
/// and the motor state is not touched. Commands beyond the limit are included to check the
/// clamp.
#[test]
fn ideal_torque_source_follows_forward_dynamics() {
    let model = xarm_model();
    let mut ws = Workspace::new(&model);
    let mut rng = SmallRng::seed_from_u64(7);
    let dt = 1e-4;
    for integrator in INTEGRATORS {
        let mut worst = 0.0f64;
        for link_damping in [0.0, 0.5] {
            for _ in 0..20 {
                let mut p = plant_with(
                    &model,
                    &xarm_toml(100.0, link_damping),
                    Actuation::IdealTorque,
                    integrator,
                );
                let q = DVector::from_fn(7, |_, _| rng.random_range(-1.5..1.5));
                let v = DVector::from_fn(7, |_, _| rng.random_range(-2.0..2.0));
                let tau = DVector::from_fn(7, |_, _| rng.random_range(-150.0..150.0));
                p.set_state(&q, &v, &DVector::zeros(7)).unwrap();
                let (theta, omega) = (p.motor_position().clone(), p.motor_velocity().clone());
                p.step(&tau, None, dt).unwrap();
                let clamped = tau.map(|t| t.clamp(-100.0, 100.0));
                assert_eq!(p.joint_torque(), &clamped);
                assert_eq!(p.motor_torque(), &clamped);
                let v_next = p.links().velocity().clone();
                let (at, damped, advance) = match integrator {
                    Integrator::SplitEuler => (q.clone(), v_next.clone(), v_next.clone()),
                    Integrator::ImplicitMidpoint => {
                        let mid = (&v + &v_next) / 2.0;
                        (&q + &v * (dt / 2.0), mid.clone(), mid)
                    }
                };
                let rhs = &clamped - p.sea().link_damping().component_mul(&damped);
                let qdd = forward_dynamics(&model, &mut ws, &at, &v, &rhs).unwrap();
                let fd = (&v_next - &v) / dt;
                let rel = (&fd - qdd).norm() / qdd.norm();
                worst = worst.max(rel);
                assert!(rel < 1e-8, "{integrator:?}: q̈ off by {rel} (relative)");
                let q1 = &q + &advance * dt;
                assert!((p.links().position() - q1).amax() < 1e-14);
                assert_eq!(p.motor_position(), &theta);
                assert_eq!(p.motor_velocity(), &omega);
            }
        }
        eprintln!("ideal torque source, {integrator:?}: worst relative q̈ error {worst:.2e}");
    }
}

// ---------------------------------------------------------------------------------------
// 8. Diverging runs
// ---------------------------------------------------------------------------------------

fn snapshot(p: &SeaPlant<ReducedLinks>) -> Vec<DVector<f64>> {
    vec![
        p.motor_position().clone(),
        p.motor_velocity().clone(),
        p.links().position().clone(),
        p.links().velocity().clone(),
        p.joint_torque().clone(),
        DVector::from_element(1, p.time()),
    ]
}

/// - A NaN motor torque command for joint3 of the xArm7 is `SimError::Diverged` naming
///   joint3, the signal and the plant time, and leaves the whole plant state unchanged.
/// - A finite but absurd external torque (f64::MAX on joint3) makes the state non-finite
///   for real (the Coriolis terms overflow at the second step): `Diverged` in the second
///   step, naming a joint of the arm in its message (split Euler: t = 2h, the first
///   non-finite coordinate after the coupled solve, joint1; implicit midpoint: t = h, the
///   system matrix at the predicted midpoint is NaN), under either integrator.
/// - An absurd but finite stiffness (K_j = 1e12 N·m/rad, h²K/B ≈ 6e3) does not diverge: the
///   coupling is implicit, so the rig just moves as one rigid body (θ − q ≈ 1e-11 rad),
///   under either integrator.
#[test]
fn diverging_runs_are_reported_with_joint_and_time() {
    let model = xarm_model();
    let toml = xarm_toml(10.0, 0.0);
    let dt = 1e-4;
    let zero = DVector::zeros(7);
    let mut p = plant(&model, &toml, Actuation::Sea);
    p.set_state(&xarm_pose(), &zero, &zero).unwrap();
    for _ in 0..10 {
        p.step(&zero, None, dt).unwrap();
    }
    let before = snapshot(&p);
    let mut command = zero.clone();
    command[2] = f64::NAN;
    let err = p.step(&command, None, dt).unwrap_err();
    match &err {
        SimError::Diverged {
            time,
            joint,
            signal,
            value,
        } => {
            assert_eq!(joint, "joint3");
            assert!(signal.contains("motor torque"), "{signal}");
            assert!((time - 10.0 * dt).abs() < 1e-12, "{time}");
            assert!(value.is_nan());
        }
        other => panic!("not Diverged: {other}"),
    }
    let message = err.to_string();
    assert!(
        message.contains("'joint3'") && message.contains("t = 0.001000"),
        "{message}"
    );
    assert_eq!(snapshot(&p), before, "a refused step changed the state");

    for integrator in INTEGRATORS {
        let mut p = plant_with(&model, &toml, Actuation::Sea, integrator);
        p.set_state(&xarm_pose(), &zero, &zero).unwrap();
        let mut external = zero.clone();
        external[2] = f64::MAX;
        p.step(&zero, Some(&external), dt).unwrap();
        let err = p.step(&zero, Some(&external), dt).unwrap_err();
        eprintln!("f64::MAX external torque, {integrator:?}: {err}");
        match &err {
            SimError::Diverged { time, joint, .. } => {
                // the start of the failing step (a singular system) or its end (a
                // non-finite result)
                assert!(
                    (time - dt).abs() < 1e-12 || (time - 2.0 * dt).abs() < 1e-12,
                    "{time}"
                );
                assert!(model.joint_index(joint).is_some(), "{joint}");
                assert!(err.to_string().contains(&format!("'{joint}'")));
            }
            other => panic!("not Diverged: {other}"),
        }

        let rig = rig_model();
        let stiff = "[joints.joint]\nstiffness = 1e12\ndamping = 100.0\nmotor_inertia = 1.62\n\
                     motor_torque_limit = 100.0\nlink_damping = 0.01\n";
        let mut p = plant_with(&rig, stiff, Actuation::Sea, integrator);
        for k in 0..10_000 {
            let tau = 20.0 * (2.0 * PI * 3.0 * k as f64 * dt).sin();
            p.step(&v1(tau), None, dt).unwrap();
            assert!(p.links().position()[0].abs() < 1.0);
        }
        let deflection = p.motor_position()[0] - p.links().position()[0];
        eprintln!("K_j = 1e12, {integrator:?}: θ − q = {deflection:.2e} rad after 1 s");
        assert!(deflection.abs() < 1e-9);
    }
}

/// A NaN external torque on joint5 of the xArm7 is refused before the step starts, under
/// either integrator: the error names joint5 (not the first non-finite coordinate the
/// coupled solve would spread the NaN to), and no part of the state has moved (a motor half
/// step run before the check would have moved θ by 3e-8 rad while the time had not).
#[test]
fn nan_external_torque_names_its_joint_and_leaves_the_state() {
    let model = xarm_model();
    let zero = DVector::zeros(7);
    for integrator in INTEGRATORS {
        let mut p = plant_with(&model, &xarm_toml(10.0, 0.0), Actuation::Sea, integrator);
        p.set_state(&xarm_pose(), &zero, &zero).unwrap();
        for _ in 0..10 {
            p.step(&zero, None, 1e-4).unwrap();
        }
        let before = snapshot(&p);
        let mut external = zero.clone();
        external[4] = f64::NAN;
        let err = p.step(&zero, Some(&external), 1e-4).unwrap_err();
        assert!(
            err.to_string().contains("'joint5'"),
            "{integrator:?}: {err}"
        );
        assert_eq!(
            snapshot(&p),
            before,
            "{integrator:?}: a refused step changed the state"
        );
    }
}

/// An invalid `dt` (negative, zero, NaN, infinite) is refused and the plant stays usable:
/// the next valid step succeeds, under either integrator (a failed factorisation must not
/// leave the buffers in a state that breaks the next step; dt = −0.1 on the rig would make
/// B + h(hK + D) = 1.62 − 5 < 0).
#[test]
fn a_refused_step_leaves_a_usable_plant() {
    for integrator in INTEGRATORS {
        let mut p = plant_with(&rig_model(), &rig_toml(D_J, ""), Actuation::Sea, integrator);
        for bad in [-0.1, 0.0, f64::NAN, f64::INFINITY] {
            if bad != 0.0 {
                assert!(p.step(&v1(1.0), None, bad).is_err(), "dt = {bad} accepted");
            }
            p.step(&v1(1.0), None, 1e-4).unwrap();
        }
    }
}

// ---------------------------------------------------------------------------------------
// 9. No allocation in the step
// ---------------------------------------------------------------------------------------

use crate::common::{resolve, robots};

/// `SeaPlant::<ReducedLinks>::step` allocates nothing after warm-up, under either
/// integrator: 1000 steps each of the rig (friction on, link in its end stop), of the
/// xArm7 (SEA, friction on every motor, joint2 and joint4 in their end stops, external
/// torque given; and the ideal torque source) and of the xArm7 with coupled K_j and B (the
/// dense motor paths). The counter is checked to count first, so zero is not vacuous.
/// Measured: 0.
#[test]
fn step_does_not_allocate_after_warm_up() {
    assert!(
        allocations_in(|| drop(std::hint::black_box(vec![1u8; 16]))) >= 1,
        "the counting allocator does not count"
    );
    let failures: Vec<String> = INTEGRATORS.into_iter().flat_map(allocations).collect();
    assert!(failures.is_empty(), "{failures:#?}");
}

/// A 7 × 7 matrix of `diagonal` with `neighbour` between consecutive joints, as TOML rows
/// (symmetric positive definite for |neighbour| < diagonal / 2).
fn coupled_rows(diagonal: f64, neighbour: f64) -> String {
    let rows: Vec<String> = (0..7usize)
        .map(|i| {
            let row: Vec<String> = (0..7usize)
                .map(|j| match i.abs_diff(j) {
                    0 => format!("{diagonal:?}"),
                    1 => format!("{neighbour:?}"),
                    _ => "0.0".into(),
                })
                .collect();
            format!("[{}]", row.join(", "))
        })
        .collect();
    rows.join(", ")
}

/// The allocations of 1000 steps of each plant of [`step_does_not_allocate_after_warm_up`]
/// under `integrator`, as messages (none: empty).
fn allocations(integrator: Integrator) -> Vec<String> {
    let mut failures = vec![];

    let rig = rig_model();
    let mut p = plant_with(
        &rig,
        &rig_toml(D_J, &format!("{FRICTION_TOML}{}", stop_toml(-PI, 0.0))),
        Actuation::Sea,
        integrator,
    );
    p.set_state(&v1(0.001), &v1(0.5), &v1(5.0)).unwrap();
    let command = v1(20.0);

    let model = xarm_model();
    let toml = format!(
        "{}[defaults.friction]\ncoulomb = 2.0\nstatic = 3.0\nstribeck_velocity = 0.05\n\
         viscous = 5.0\n[joints.joint2.end_stops]\nlower = -1.0\nupper = 0.4\nstiffness = 10000.0\n\
         damping = 10.0\n[joints.joint4.end_stops]\nlower = 1.05\nupper = 2.0\n\
         stiffness = 10000.0\ndamping = 10.0\n",
        xarm_toml(100.0, 0.01)
    );
    let mut arm = plant_with(&model, &toml, Actuation::Sea, integrator);
    let mut ideal = plant_with(&model, &toml, Actuation::IdealTorque, integrator);
    // coupled K_j and B: the dense motor paths
    let coupled_toml = format!(
        "{}[matrices]\njoints = [{}]\nstiffness = [{}]\nmotor_inertia = [{}]\n",
        xarm_toml(100.0, 0.01),
        model
            .joint_names()
            .map(|j| format!("{j:?}"))
            .collect::<Vec<_>>()
            .join(", "),
        coupled_rows(1000.0, -50.0),
        coupled_rows(0.5, 0.1),
    );
    let mut coupled = plant_with(&model, &coupled_toml, Actuation::Sea, integrator);
    let zero = DVector::zeros(7);
    let arm_command = DVector::from_fn(7, |i, _| 5.0 * (i as f64 - 3.0));
    let external = DVector::from_fn(7, |i, _| 0.1 * i as f64);
    coupled.set_state(&xarm_pose(), &zero, &zero).unwrap();
    for _ in 0..10 {
        coupled.step(&arm_command, None, 1e-4).unwrap();
    }
    let n = allocations_in(|| {
        for _ in 0..1000 {
            coupled.step(&arm_command, None, 1e-4).unwrap();
        }
    });
    if n > 0 {
        failures.push(format!(
            "{integrator:?}, xArm7 coupled SEA: {n} allocations in 1000 steps"
        ));
    }
    for robot in [&mut arm, &mut ideal] {
        robot
            .set_state(&xarm_pose(), &DVector::from_element(7, 0.3), &zero)
            .unwrap();
    }

    for _ in 0..10 {
        p.step(&command, None, 1e-4).unwrap();
        arm.step(&arm_command, Some(&external), 1e-4).unwrap();
        ideal.step(&arm_command, None, 1e-4).unwrap();
    }
    assert!(p.links().position()[0] > 0.0, "rig not in its end stop");
    let q = arm.links().position();
    assert!(q[1] > 0.4 && q[3] < 1.05, "xArm7 not in its end stops: {q}");

    let n = allocations_in(|| {
        for _ in 0..1000 {
            p.step(&command, None, 1e-4).unwrap();
        }
    });
    if n > 0 {
        failures.push(format!(
            "{integrator:?}, rig: {n} allocations in 1000 steps"
        ));
    }
    let n = allocations_in(|| {
        for _ in 0..1000 {
            arm.step(&arm_command, Some(&external), 1e-4).unwrap();
        }
    });
    if n > 0 {
        failures.push(format!(
            "{integrator:?}, xArm7 SEA: {n} allocations in 1000 steps"
        ));
    }
    let n = allocations_in(|| {
        for _ in 0..1000 {
            ideal.step(&arm_command, None, 1e-4).unwrap();
        }
    });
    if n > 0 {
        failures.push(format!(
            "{integrator:?}, xArm7 ideal torque: {n} allocations in 1000 steps"
        ));
    }
    assert!(p.links().position()[0] > 0.0, "rig left its end stop");
    assert!(
        arm.friction_torque().iter().all(|f| *f != 0.0),
        "friction not active on every joint"
    );
    failures
}
