//! Tests of the SEA plant ([`SeaPlant`] over [`ReducedLinks`]) against references that do
//! not share its code: closed-form or fine-step RK4 solutions written here, conservation
//! laws evaluated with sea-dynamics' kinematics and CRBA, and the friction law evaluated
//! directly.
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
use sea_sim::{Actuation, LinkBackend, ReducedLinks, SeaPlant, SimError};
use sea_test_support::{allocations_in, CountingAllocator};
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

fn plant(model: &Arc<Model>, toml: &str, actuation: Actuation) -> SeaPlant<ReducedLinks> {
    let sea = resolve(model, toml);
    let links = ReducedLinks::new(model.clone(), &sea).unwrap();
    SeaPlant::new(sea, links, actuation).unwrap()
}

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
/// Measured, damped SEA (D_j = 100): at dt = 1e-4 max|Δθ| = 2.35e-3 rad, max|Δq| = 2.36e-3
/// rad (0.47 % of max|q| = 0.50 rad), max|Δτ_j| = 2.34e-2 N·m (0.49 % of max|τ_j| = 4.79);
/// error ratio dt = 1e-4 : 5e-5 = 2.00 for all three. Standard SEA (D_j = 0): max|Δq| =
/// 3.39e-4 rad, max|Δτ_j| = 0.223 N·m (2.3 % of 9.80 N·m, the undamped 5.8 Hz spring mode
/// loses amplitude to the implicit coupling), ratio 1.97.
#[test]
fn integrator_converges_at_first_order_on_the_rig() {
    let model = rig_model();
    let tau = |t: f64| 20.0 * (2.0 * PI * 3.0 * t).sin();
    const H_REF: f64 = 1e-6;
    const SAMPLE: f64 = 5e-5;
    // (D_j, bound on max|Δq| [rad], bound on max|Δτ_j| [N·m]) at dt = 1e-4
    for (damping, q_bound, tau_bound) in [(D_J, 3e-3, 0.03), (0.0, 4e-4, 0.25)] {
        let lin = Linear::rig(damping);
        let reference =
            lin.trajectory([0.0; 4], H_REF, (SAMPLE / H_REF).round() as usize, 1.0, tau);
        let run = |dt: f64| {
            let mut p = plant(&model, &rig_toml(damping, ""), Actuation::Sea);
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
            "D_j = {damping}: dt = 1e-4: max|Δθ| = {:.3e} rad, max|Δq| = {:.3e} rad ({:.2} % of {:.3}), \
             max|Δτ_j| = {:.3e} N·m ({:.2} % of {:.3}); ratios θ, q, τ_j = {:.3}, {:.3}, {:.3}",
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
                (1.6..=2.6).contains(&r),
                "D_j = {damping}: not first order: {ratios:?}"
            );
        }
        assert!(
            coarse.q < q_bound,
            "D_j = {damping}: max|Δq| = {}",
            coarse.q
        );
        assert!(
            coarse.theta < q_bound,
            "D_j = {damping}: max|Δθ| = {}",
            coarse.theta
        );
        assert!(
            coarse.tau_j < tau_bound,
            "D_j = {damping}: max|Δτ_j| = {}",
            coarse.tau_j
        );
    }
}

// ---------------------------------------------------------------------------------------
// 2. Stiff parameters
// ---------------------------------------------------------------------------------------

/// A link of inertia 1e-4 kg·m² (inline URDF) on K_j = 500, D_j = 100, B = 1.62 at
/// dt = 1e-4: h D_j / M = 100, far outside explicit Euler's stability region (the fast
/// relative mode λ ≈ −D_j (1/M + 1/B) ≈ −1e6 s⁻¹; h λ ≈ −100). The test first shows that
/// explicit Euler on the same linear system blows up (|x| > 1e10 within 20 steps), then that
/// the plant, started with a 10 N·m preload (θ − q = 0.02 rad) and q̇ = θ̇ = 1 rad/s, stays
/// bounded and its relative motion decays along the slow mode e^{−(K/D) t} of the reference
/// (RK4 at 1 µs, h λ ≈ −1, inside RK4's stability region).
///
/// Measured: the deflection θ − q agrees with the reference within 0.13 % at t = 0.2, 0.5
/// and 1 s; after 1 s it is 0.67 % of the initial one (e^{−5}); |θ̇|, |q̇| ≤ 1.10 rad/s (the
/// light link overshoots the common velocity by (K/D)(θ − q) while the preload relaxes).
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
    let mut p = plant(&model, toml, Actuation::Sea);
    p.set_state(&v1(0.0), &v1(1.0), &v1(10.0)).unwrap();
    assert!((p.motor_position()[0] - 0.02).abs() < 1e-15);
    let reference = lin.trajectory(x0, 1e-6, 100, 1.0, |_| 0.0);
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
        "stiff: deflection(1 s) = {:.3e} rad ({:.3} % of 0.02), worst deviation from RK4 {:.2e}, \
         max speed {speed:.4} rad/s",
        deflection,
        100.0 * deflection / 0.02,
        worst
    );
    assert!(speed < 1.2, "not bounded: max speed {speed}");
    assert!(worst < 5e-3, "slow mode off the reference by {worst}");
    assert!(
        deflection.abs() < 0.01 * 0.02,
        "deflection did not decay: {deflection}"
    );
    // on the slow mode: θ̇ − q̇ = −(K/D)(θ − q)
    let slow = -K_J / D_J * deflection;
    assert!(
        (relative_velocity - slow).abs() < 0.01 * slow.abs(),
        "{relative_velocity} vs {slow}"
    );
}

/// The motor half step has two implementations: one scalar equation per joint when B, K_j
/// and D_j are diagonal, and the dense Cholesky solve otherwise. Both must integrate the
/// same equation (the scalar one is what sections 1, 4-6 check against independent
/// references). The xArm7 with friction on every motor (Stribeck slopes on and off) and
/// damped SEAs, driven by g(q₀) plus a sine for 0.5 s, once with its diagonal K_j and once
/// with K_j's (1, 2) entries set to 1e-300 (numerically nothing, but not zero, so the dense
/// path runs): θ, θ̇, q, q̇ and τ_j agree within 1e-9 (relative to their largest value), the
/// difference of two orderings of the same floating-point sums.
/// Measured: largest relative difference 1.4e-13.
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
    let mut plants = [diagonal, coupled].map(|sea| {
        let links = ReducedLinks::new(model.clone(), &sea).unwrap();
        let mut p = SeaPlant::new(sea, links, Actuation::Sea).unwrap();
        p.set_state(&q0, &DVector::zeros(7), &preload).unwrap();
        p
    });
    let signals = |p: &SeaPlant<ReducedLinks>| {
        [
            p.motor_position().clone(),
            p.motor_velocity().clone(),
            p.links().position().clone(),
            p.links().velocity().clone(),
            p.joint_torque().clone(),
        ]
    };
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
    println!("coupled vs uncoupled motor step: largest relative difference {worst:.1e}");
    assert!(worst <= 1e-9, "{worst:e}");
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

/// BUG (reduced.rs, `ReducedLinks::step`): the step applies the full spring-damper
/// −k(e + h q̇⁺) − d q̇⁺ whenever q is past the stop, also while the link leaves it, where
/// the continuous law (and `end_stop_torque`) is max(0, ·): the stop damping then *pulls*
/// (up to d·|q̇|, for the last d/k = 1 ms of every contact, whatever dt).
///
/// Checked two ways on the standard rig's bounce: (a) the stop torque the step actually
/// applied, recovered from the link equation M (q̇⁺ − q̇)/h = τ_j⁺ − D_l q̇⁺ + τ_stop (g ≡ 0),
/// must not pull by more than 1 % of the peak push (measured now: pulls 12.5 N·m of 144,
/// 8.6 %); (b) the exit speed of the first bounce against the unilateral RK4 reference
/// (1 µs), independent of the plant: at dt = 1e-5 it must be within 0.6 % (measured now:
/// 1.4 %, and the error tends to ~1.1 % as dt → 0, an O(1) model error, not a
/// discretisation error; with the fix it is 0.30 %, halving with dt).
#[test]
fn end_stop_never_pulls_within_a_step() {
    let model = rig_model();
    let toml = rig_toml(0.0, &stop_toml(-PI, 0.0));
    // (a) applied stop torque over 3 s of bounces at dt = 1e-4
    let dt = 1e-4;
    let mut p = plant(&model, &toml, Actuation::Sea);
    p.set_state(&v1(-0.1), &v1(0.0), &v1(0.0)).unwrap();
    let (mut pull, mut push) = (0.0f64, 0.0f64);
    for _ in 0..30_000 {
        let (q, qd) = (p.links().position()[0], p.links().velocity()[0]);
        p.step(&v1(20.0), None, dt).unwrap();
        let qd1 = p.links().velocity()[0];
        let applied = M * (qd1 - qd) / dt - p.joint_torque()[0] + D_L * qd1;
        if q > 0.0 {
            pull = pull.max(applied);
            push = push.max(-applied);
        } else {
            assert!(applied.abs() < 1e-6, "stop torque {applied} out of contact");
        }
    }
    // (b) first bounce against the reference
    let lin = Linear {
        stop: Some((0.0, 1e4, 10.0)),
        ..Linear::rig(0.0)
    };
    let exit = |mut step: Box<dyn FnMut() -> (f64, f64)>| {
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
    let mut p = plant(&model, &toml, Actuation::Sea);
    p.set_state(&v1(-0.1), &v1(0.0), &v1(0.0)).unwrap();
    let simulated = exit(Box::new(move || {
        p.step(&v1(20.0), None, 1e-5).unwrap();
        (p.links().position()[0], p.links().velocity()[0])
    }));
    let error = (simulated / reference - 1.0).abs();
    eprintln!(
        "stop in the step: pulls up to {pull:.3} N·m (push {push:.1}); exit speed {simulated:.5} \
         vs reference {reference:.5} ({:.2} %)",
        100.0 * error
    );
    assert!(
        pull <= 0.01 * push,
        "the stop pulled with {pull} N·m (peak push {push})"
    );
    assert!(error < 6e-3, "exit speed off by {:.2} %", 100.0 * error);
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
fn passive_energy(actuation: Actuation, dt: f64, duration: f64) -> [f64; 5] {
    let model = xarm_model();
    let mut ws = Workspace::new(&model);
    let mut p = plant(&model, &xarm_toml(0.0, 0.0), actuation);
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
/// Ideal torque source, zero torque: the step is semi-implicit Euler with C q̇ + g and M
/// taken at the start of the step, which for a configuration-dependent M is not exactly
/// symplectic. Measured: max|E − E₀| = 0.32 J over the first second and 1.04 J over 2 s
/// (2.5 % of the peak kinetic energy 41 J); at dt = 5e-5 the first-second figure is 0.153 J
/// (ratio 2.07: an O(h) error). E(1) − E₀ = 0.30 J, E(2) − E(1) = 0.33 J: the drift over the
/// second second is not larger than over the first, roughly (ratio 1.1). (Over longer runs
/// the error wanders: −0.3 … +1.0 J over 8 s from this pose; from the near-upright pose
/// (0, 0.3, 0, 0.3, 0, 0.3, 0) it grows to +5 J (12 % of 42 J) in 8 s at dt = 1e-4, but only
/// to +1.2 J at 5e-5 and +0.24 J at 2.5e-5.)
///
/// SEA (D_j = 0, K_j = 1000, B = 0.5, no friction, zero motor torque), with the motor
/// kinetic and the spring energy: max|E − E₀| = 2.6e-2 J over 2 s, 0.16 % of the peak link
/// kinetic energy 16.3 J.
#[test]
fn passive_xarm7_conserves_energy() {
    let [first, second, e1, e2, kinetic] = passive_energy(Actuation::IdealTorque, 1e-4, 2.0);
    let [first_fine, ..] = passive_energy(Actuation::IdealTorque, 5e-5, 1.0);
    let worst = first.max(second);
    eprintln!(
        "ideal torque: max|ΔE| = {first:.3e} J (first s), {second:.3e} J (second s), \
         {:.2} % of max KE {kinetic:.2} J; E(1) − E0 = {e1:.3e}, E(2) − E(1) = {:.3e}; \
         first second at dt/2: {first_fine:.3e} (ratio {:.3})",
        100.0 * worst / kinetic,
        e2 - e1,
        first / first_fine
    );
    assert!(
        worst < 0.03 * kinetic,
        "energy error {worst} J, peak KE {kinetic} J"
    );
    assert!(
        (1.6..=2.6).contains(&(first / first_fine)),
        "energy error not O(h)"
    );
    assert!(
        (e2 - e1).abs() < 1.5 * e1.abs().max(0.01 * kinetic),
        "drift grows"
    );

    let [first, second, _, _, kinetic] = passive_energy(Actuation::Sea, 1e-4, 2.0);
    let worst = first.max(second);
    eprintln!(
        "SEA, D_j = 0: max|ΔE| = {worst:.3e} J over 2 s, {:.3} % of max link KE {kinetic:.2} J",
        100.0 * worst / kinetic
    );
    assert!(
        worst < 3e-3 * kinetic,
        "energy error {worst} J, peak KE {kinetic} J"
    );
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
/// clamped at ±τ_max): from random states of the xArm7 one step must give
/// (q̇⁺ − q̇)/h = `sea_dynamics::forward_dynamics`(q, q̇, τ − D_l q̇⁺) (the step is
/// semi-implicit Euler with the damping implicit, so this holds to rounding: bound 1e-8
/// relative; measured ≤ 4e-15), q⁺ = q + h q̇⁺, τ_j = clamp(τ), and the motor state is not
/// touched. Commands beyond the limit are included to check the clamp.
#[test]
fn ideal_torque_source_follows_forward_dynamics() {
    let model = xarm_model();
    let mut ws = Workspace::new(&model);
    let mut rng = SmallRng::seed_from_u64(7);
    let dt = 1e-4;
    let mut worst = 0.0f64;
    for link_damping in [0.0, 0.5] {
        for _ in 0..20 {
            let mut p = plant(
                &model,
                &xarm_toml(100.0, link_damping),
                Actuation::IdealTorque,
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
            let rhs = &clamped - p.sea().link_damping().component_mul(&v_next);
            let qdd = forward_dynamics(&model, &mut ws, &q, &v, &rhs).unwrap();
            let fd = (&v_next - &v) / dt;
            let rel = (&fd - qdd).norm() / qdd.norm();
            worst = worst.max(rel);
            assert!(rel < 1e-8, "q̈ off by {rel} (relative)");
            let q1 = &q + &v_next * dt;
            assert!((p.links().position() - q1).amax() < 1e-14);
            assert_eq!(p.motor_position(), &theta);
            assert_eq!(p.motor_velocity(), &omega);
        }
    }
    eprintln!("ideal torque source: worst relative q̈ error {worst:.2e}");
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
///   for real (the Coriolis terms overflow at the second step): `Diverged` at t = 2h, naming
///   a joint of the arm in its message (the first non-finite coordinate after the coupled
///   solve: joint1).
/// - An absurd but finite stiffness (K_j = 1e12 N·m/rad, h²K/B ≈ 6e3) does not diverge: the
///   coupling is implicit, so the rig just moves as one rigid body (θ − q ≈ 1e-11 rad).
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

    let mut p = plant(&model, &toml, Actuation::Sea);
    p.set_state(&xarm_pose(), &zero, &zero).unwrap();
    let mut external = zero.clone();
    external[2] = f64::MAX;
    p.step(&zero, Some(&external), dt).unwrap();
    let err = p.step(&zero, Some(&external), dt).unwrap_err();
    eprintln!("f64::MAX external torque: {err}");
    match &err {
        SimError::Diverged { time, joint, .. } => {
            assert!((time - 2.0 * dt).abs() < 1e-12, "{time}");
            assert!(model.joint_index(joint).is_some(), "{joint}");
            assert!(err.to_string().contains(&format!("'{joint}'")));
        }
        other => panic!("not Diverged: {other}"),
    }

    let rig = rig_model();
    let stiff = "[joints.joint]\nstiffness = 1e12\ndamping = 100.0\nmotor_inertia = 1.62\n\
                 motor_torque_limit = 100.0\nlink_damping = 0.01\n";
    let mut p = plant(&rig, stiff, Actuation::Sea);
    for k in 0..10_000 {
        let tau = 20.0 * (2.0 * PI * 3.0 * k as f64 * dt).sin();
        p.step(&v1(tau), None, dt).unwrap();
        assert!(p.links().position()[0].abs() < 1.0);
    }
    let deflection = p.motor_position()[0] - p.links().position()[0];
    eprintln!("K_j = 1e12: θ − q = {deflection:.2e} rad after 1 s");
    assert!(deflection.abs() < 1e-9);
}

/// BUG (plant.rs, `SeaPlant::step`): the external torque is not checked for finiteness
/// before the step starts. A NaN external torque on joint5 of the xArm7 is reported as
/// "link velocity of joint 'joint1' is NaN" (the coupled solve spreads the NaN, and the
/// first non-finite coordinate is named), and the motor state has already been advanced by
/// the motor half step (θ moved by 3e-8 rad) while the time has not.
#[test]
fn nan_external_torque_names_its_joint_and_leaves_the_state() {
    let model = xarm_model();
    let zero = DVector::zeros(7);
    let mut p = plant(&model, &xarm_toml(10.0, 0.0), Actuation::Sea);
    p.set_state(&xarm_pose(), &zero, &zero).unwrap();
    for _ in 0..10 {
        p.step(&zero, None, 1e-4).unwrap();
    }
    let before = snapshot(&p);
    let mut external = zero.clone();
    external[4] = f64::NAN;
    let err = p.step(&zero, Some(&external), 1e-4).unwrap_err();
    assert!(err.to_string().contains("'joint5'"), "{err}");
    assert_eq!(snapshot(&p), before, "a refused step changed the state");
}

/// BUG (plant.rs `SeaPlant::step_motors`, same pattern in reduced.rs `ReducedLinks::step`):
/// `dt` is not validated, and when the Cholesky factorisation fails the system matrix has
/// been swapped for a 0×0 one and is not restored, so after the `Diverged` error the next
/// (valid) step panics in nalgebra ("Unable to copy from a matrix with a different shape").
/// Reached with dt = −0.1 on the rig (B + h(hK + D) = 1.62 − 5 < 0).
#[test]
fn a_refused_step_leaves_a_usable_plant() {
    let mut p = plant(&rig_model(), &rig_toml(D_J, ""), Actuation::Sea);
    for bad in [-0.1, 0.0, f64::NAN, f64::INFINITY] {
        if bad != 0.0 {
            assert!(p.step(&v1(1.0), None, bad).is_err(), "dt = {bad} accepted");
        }
        p.step(&v1(1.0), None, 1e-4).unwrap();
    }
}

// ---------------------------------------------------------------------------------------
// 9. No allocation in the step
// ---------------------------------------------------------------------------------------

mod common;
use common::{resolve, robots};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

/// `SeaPlant::<ReducedLinks>::step` allocates nothing after warm-up: 1000 steps each of the
/// rig (friction on, link in its end stop) and of the xArm7 (SEA, friction on every motor,
/// joint2 and joint4 in their end stops, external torque given; and the ideal torque
/// source). The counter is checked to count first, so zero is not vacuous. Measured: 0.
#[test]
fn step_does_not_allocate_after_warm_up() {
    assert!(
        allocations_in(|| drop(std::hint::black_box(vec![1u8; 16]))) >= 1,
        "the counting allocator does not count"
    );
    let mut failures = vec![];

    let rig = rig_model();
    let mut p = plant(
        &rig,
        &rig_toml(D_J, &format!("{FRICTION_TOML}{}", stop_toml(-PI, 0.0))),
        Actuation::Sea,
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
    let mut arm = plant(&model, &toml, Actuation::Sea);
    let mut ideal = plant(&model, &toml, Actuation::IdealTorque);
    let zero = DVector::zeros(7);
    let arm_command = DVector::from_fn(7, |i, _| 5.0 * (i as f64 - 3.0));
    let external = DVector::from_fn(7, |i, _| 0.1 * i as f64);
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
        failures.push(format!("rig: {n} allocations in 1000 steps"));
    }
    let n = allocations_in(|| {
        for _ in 0..1000 {
            arm.step(&arm_command, Some(&external), 1e-4).unwrap();
        }
    });
    if n > 0 {
        failures.push(format!("xArm7 SEA: {n} allocations in 1000 steps"));
    }
    let n = allocations_in(|| {
        for _ in 0..1000 {
            ideal.step(&arm_command, None, 1e-4).unwrap();
        }
    });
    if n > 0 {
        failures.push(format!("xArm7 ideal torque: {n} allocations in 1000 steps"));
    }
    assert!(p.links().position()[0] > 0.0, "rig left its end stop");
    assert!(
        arm.friction_torque().iter().all(|f| *f != 0.0),
        "friction not active on every joint"
    );
    assert!(failures.is_empty(), "{failures:#?}");
}
