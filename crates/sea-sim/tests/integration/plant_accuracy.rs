//! Accuracy of the plant step ([`SeaPlant`] over [`ReducedLinks`], both [`Integrator`]s)
//! against a converged reference of the same model: the motor side (25), the coupling (27)
//! and the link side (26) integrated here by classical RK4 at a step ten times smaller than
//! the plant's default (10 µs), with sea-dynamics' `forward_dynamics` for the links, the
//! friction law of `sea_sim::friction_torque`, the end stops' unilateral spring-damper and,
//! for the slider on the table, the compliant contact law written out for its four corner
//! points. Nothing of the plant's step is reused. The reference's own error is checked
//! against RK4 at 5 µs (`reference_is_converged`).
//!
//! The cases are those of issue 13 (open-loop motor torque held over each 1 ms control
//! period, 2 s): the rig (Table I, no friction, no end stop) with the damped and with the
//! standard SEA under a 20 N·m chirp 2 → 8 Hz; the xArm7 with an SEA on every joint
//! (B = 0.2–1 kg·m², K_j = B (2π·15 Hz)², D_j = 0.02 s·K_j, D_l = 0.05), springs preloaded
//! to g(q₀), τ_m = g(q₀) plus chirps on joints 2 and 4; plus the rig's motor sliding one way
//! against its friction (smooth), the rig's friction with velocity reversals (stick–slip),
//! the slider pressed onto a table through compliant contacts (smooth), and the damped rig
//! driven into its end stop (an impact). Errors are relative RMS errors over the samples
//! every 0.1 ms: of q and θ about their start values, of τ_j about zero. Observed order:
//! log₂ of the error ratio from h = 100 µs to 50 µs.
//!
//! `cargo test --release --test plant_accuracy -- --nocapture` prints the table that the
//! README's "How it is checked" and `docs/integrators.md` quote.

use nalgebra::DVector;
use sea_dynamics::{forward_dynamics, gravity, Model, SeaJoints, Workspace};
use sea_sim::{friction_torque, DEFAULT_REGULARIZATION_VELOCITY};
use sea_sim::{Actuation, ContactLaw, Integrator, LinkBackend, ReducedLinks, SeaPlant};
use std::f64::consts::PI;
use std::sync::{Arc, OnceLock};

use crate::common::{resolve, robots, slider, table};

/// The default physics step and the reference's.
const H: f64 = 1e-4;
const H_REFERENCE: f64 = 1e-5;
/// Samples compared, and the period over which τ_m is held.
const SAMPLE: f64 = 1e-4;
const CONTROL: f64 = 1e-3;
const DURATION: f64 = 2.0;

// ---------------------------------------------------------------------------------------
// The cases
// ---------------------------------------------------------------------------------------

/// One open-loop run: the robot, its SEAs, the obstacles' contact law (the slider only),
/// the start state and the motor torque τ_m(t), evaluated at the start of each control
/// period and held.
struct Case {
    name: &'static str,
    model: Arc<Model>,
    sea: SeaJoints,
    contact: Option<ContactLaw>,
    q0: DVector<f64>,
    preload: DVector<f64>,
    torque: Box<dyn Fn(f64) -> DVector<f64> + Send + Sync>,
    /// Whether the dynamics are smooth over the run (no impact, no stick–slip).
    smooth: bool,
}

/// A chirp of `amplitude` from `f0` to `f1` Hz over [`DURATION`].
fn chirp(amplitude: f64, f0: f64, f1: f64, t: f64) -> f64 {
    amplitude * (2.0 * PI * (f0 * t + 0.5 * (f1 - f0) * t * t / DURATION)).sin()
}

fn rig_model() -> Arc<Model> {
    Arc::new(Model::from_urdf_file(robots().join("sea_1dof/sea_1dof.urdf")).unwrap())
}

/// Table I for the rig with joint damping `damping` and the TOML `extra`.
fn rig_spec(model: &Model, damping: f64, extra: &str) -> SeaJoints {
    resolve(
        model,
        &format!(
            "[joints.joint]\nstiffness = 500.0\ndamping = {damping:?}\nmotor_inertia = 1.62\n\
             motor_torque_limit = 100.0\nlink_damping = 0.01\n{extra}"
        ),
    )
}

const RIG_FRICTION: &str =
    "[joints.joint.friction]\ncoulomb = 2.0\nstatic = 3.0\nstribeck_velocity = 0.05\nviscous = 1.0\n";

fn rig_case(
    name: &'static str,
    damping: f64,
    extra: &str,
    torque: fn(f64) -> f64,
    smooth: bool,
) -> Case {
    let model = rig_model();
    Case {
        name,
        sea: rig_spec(&model, damping, extra),
        model,
        contact: None,
        q0: DVector::zeros(1),
        preload: DVector::zeros(1),
        torque: Box::new(move |t| DVector::from_element(1, torque(t))),
        smooth,
    }
}

/// The xArm7 of issue 13: B = 1, 1, 0.6, 0.6, 0.3, 0.3, 0.2 kg·m², K_j = B (2π·15 Hz)²,
/// D_j = 0.02 s·K_j (`damping_time`), D_l = 0.05.
fn xarm_spec(model: &Model, damping_time: f64) -> SeaJoints {
    let b = [1.0, 1.0, 0.6, 0.6, 0.3, 0.3, 0.2];
    let k = |b: f64| b * (2.0 * PI * 15.0f64).powi(2);
    let mut toml = String::new();
    for (name, b) in model.joint_names().zip(b) {
        toml += &format!(
            "[joints.{name}]\nstiffness = {:?}\ndamping = {:?}\nmotor_inertia = {b:?}\n\
             motor_torque_limit = 200.0\nlink_damping = 0.05\n",
            k(b),
            damping_time * k(b)
        );
    }
    resolve(model, &toml)
}

fn xarm_model() -> Arc<Model> {
    Arc::new(Model::from_urdf_file(robots().join("published/xarm7/xarm7.urdf")).unwrap())
}

/// A pose of the xArm7 away from its singularities.
fn xarm_pose() -> DVector<f64> {
    DVector::from_vec(vec![0.3, 0.5, -0.2, 1.0, 0.4, 0.8, -0.5])
}

fn xarm_case() -> Case {
    let model = xarm_model();
    let q0 = xarm_pose();
    let preload = gravity(&model, &mut Workspace::new(&model), &q0)
        .unwrap()
        .clone();
    let hold = preload.clone();
    Case {
        name: "xArm7, SEA on every joint",
        sea: xarm_spec(&model, 0.02),
        model,
        contact: None,
        q0,
        preload,
        torque: Box::new(move |t| {
            let mut tau = hold.clone();
            tau[1] += chirp(10.0, 2.0, 8.0, t);
            tau[3] += chirp(5.0, 2.0, 8.0, t);
            tau
        }),
        smooth: true,
    }
}

/// The 2 kg slider of `common::slider` on an SEA (K = 2000 N/m, D = 20 N·s/m, B = 1 kg),
/// resting on the table through its four corner springs (default law, friction idle: the
/// motion is normal to the table) and pressed by τ_m = −20 N + a 10 N chirp 2 → 8 Hz, so
/// that the contact never opens (the smooth contact case).
fn slider_case() -> Case {
    let model = Arc::new(Model::from_urdf_str(&slider()).unwrap());
    let sea = resolve(
        &model,
        "[joints.lift]\nstiffness = 2000.0\ndamping = 20.0\nmotor_inertia = 1.0\n\
         motor_torque_limit = 100.0\n",
    );
    let law = ContactLaw::default();
    // at rest the four springs carry the weight and the push: 4 k d = m g + 20
    let depth = (2.0 * 9.81 + 20.0) / (4.0 * law.stiffness);
    Case {
        name: "slider pressed on a table (compliant contact)",
        sea,
        model,
        contact: Some(law),
        q0: DVector::from_element(1, -0.05 - depth),
        preload: DVector::from_element(1, -20.0),
        torque: Box::new(|t| DVector::from_element(1, -20.0 + chirp(10.0, 2.0, 8.0, t))),
        smooth: true,
    }
}

/// The damped rig from q = −0.1 pushed by 20 N·m into its end stop at q = 0 (Table I stop,
/// 10000 N·m/rad, 10 N·m·s/rad): one impact, then pressed against the stop.
fn impact_case() -> Case {
    let mut case = rig_case(
        "rig, damped SEA into its end stop (impact)",
        100.0,
        "[joints.joint.end_stops]\nlower = -3.14\nupper = 0.0\nstiffness = 10000.0\n\
         damping = 10.0\n",
        |_| 20.0,
        false,
    );
    case.q0[0] = -0.1;
    case
}

fn cases() -> Vec<Case> {
    vec![
        rig_case(
            "rig, damped SEA, 20 N·m chirp",
            100.0,
            "",
            |t| chirp(20.0, 2.0, 8.0, t),
            true,
        ),
        rig_case(
            "rig, standard SEA, 20 N·m chirp",
            0.0,
            "",
            |t| chirp(20.0, 2.0, 8.0, t),
            true,
        ),
        xarm_case(),
        // 8 N·m above the 3 N·m Stribeck peak: the motor slides one way throughout (its
        // speed stays above 0.5 rad/s after the first 0.1 s), the friction is smooth there
        rig_case(
            "rig, damped SEA, friction, sliding",
            100.0,
            RIG_FRICTION,
            |t| 8.0 + chirp(4.0, 2.0, 8.0, t),
            false,
        ),
        rig_case(
            "rig, damped SEA, friction, reversals (stick–slip)",
            100.0,
            RIG_FRICTION,
            |t| chirp(20.0, 2.0, 8.0, t),
            false,
        ),
        slider_case(),
        impact_case(),
    ]
}

// ---------------------------------------------------------------------------------------
// The reference: RK4 on the same model
// ---------------------------------------------------------------------------------------

/// θ, θ̇, q, q̇ and τ_j at one sample.
#[derive(Clone, Debug)]
struct Sample {
    theta: DVector<f64>,
    q: DVector<f64>,
    tau_j: DVector<f64>,
}

/// The continuous model of `case`, for RK4.
struct Reference<'a> {
    case: &'a Case,
    ws: Workspace,
}

/// x = (θ, θ̇, q, q̇), 4n entries.
type State = DVector<f64>;

impl<'a> Reference<'a> {
    fn new(case: &'a Case) -> Self {
        Self {
            ws: Workspace::new(&case.model),
            case,
        }
    }

    fn split(x: &State) -> [DVector<f64>; 4] {
        let n = x.len() / 4;
        [0, 1, 2, 3].map(|k| x.rows(k * n, n).into_owned())
    }

    /// τ_j = K (θ − q) + D (θ̇ − q̇), from the matrices.
    fn joint_torque(&self, x: &State) -> DVector<f64> {
        let [theta, omega, q, v] = Self::split(x);
        self.case.sea.stiffness() * (theta - q) + self.case.sea.damping() * (omega - v)
    }

    /// The end stops' torque, pushing only.
    fn stop_torque(&self, q: &DVector<f64>, v: &DVector<f64>) -> DVector<f64> {
        DVector::from_fn(q.len(), |i, _| match &self.case.sea.end_stops()[i] {
            Some(stop) => {
                let e = if q[i] > stop.upper {
                    q[i] - stop.upper
                } else if q[i] < stop.lower {
                    q[i] - stop.lower
                } else {
                    return 0.0;
                };
                let t = -stop.stiffness * e - stop.damping * v[i];
                if t * e <= 0.0 {
                    t
                } else {
                    0.0
                }
            }
            None => 0.0,
        })
    }

    /// The slider's contact: the table top at z = 0.4, the box bottom at 0.45 + q; four
    /// corner points, each k d − c ḋ while that pushes.
    fn contact_force(&self, q: &DVector<f64>, v: &DVector<f64>) -> DVector<f64> {
        let Some(law) = &self.case.contact else {
            return DVector::zeros(q.len());
        };
        let depth = 0.4 - (0.45 + q[0]);
        let force = law.stiffness * depth - law.damping * v[0];
        DVector::from_element(
            1,
            if depth > 0.0 {
                4.0 * force.max(0.0)
            } else {
                0.0
            },
        )
    }

    fn rate(&mut self, x: &State, tau_m: &DVector<f64>) -> State {
        let n = x.len() / 4;
        let [_, omega, q, v] = Self::split(x);
        let sea = &self.case.sea;
        let tau_j = self.joint_torque(x);
        let friction = DVector::from_fn(n, |i, _| {
            friction_torque(
                &sea.friction()[i],
                omega[i],
                DEFAULT_REGULARIZATION_VELOCITY,
            )
            .0
        });
        let motor = sea
            .motor_inertia()
            .clone()
            .cholesky()
            .unwrap()
            .solve(&(tau_m + friction - &tau_j));
        let link = &tau_j - sea.link_damping().component_mul(&v)
            + self.stop_torque(&q, &v)
            + self.contact_force(&q, &v);
        let qdd = forward_dynamics(&self.case.model, &mut self.ws, &q, &v, &link)
            .unwrap()
            .clone();
        let mut dx = State::zeros(4 * n);
        dx.rows_mut(0, n).copy_from(&omega);
        dx.rows_mut(n, n).copy_from(&motor);
        dx.rows_mut(2 * n, n).copy_from(&v);
        dx.rows_mut(3 * n, n).copy_from(&qdd);
        dx
    }

    /// Samples every [`SAMPLE`] over [`DURATION`], RK4 steps of `h`.
    fn run(&mut self, h: f64) -> Vec<Sample> {
        let n = self.case.q0.len();
        let mut x = State::zeros(4 * n);
        let theta0 =
            &self.case.q0 + self.case.sea.stiffness_inverse().unwrap() * &self.case.preload;
        x.rows_mut(0, n).copy_from(&theta0);
        x.rows_mut(2 * n, n).copy_from(&self.case.q0);
        let per_sample = (SAMPLE / h).round() as usize;
        let per_control = (CONTROL / h).round() as usize;
        let steps = (DURATION / h).round() as usize;
        let mut samples = vec![self.sample(&x)];
        let mut tau = (self.case.torque)(0.0);
        for k in 0..steps {
            if k % per_control == 0 {
                tau = (self.case.torque)(k as f64 * h);
            }
            let k1 = self.rate(&x, &tau);
            let k2 = self.rate(&(&x + &k1 * (h / 2.0)), &tau);
            let k3 = self.rate(&(&x + &k2 * (h / 2.0)), &tau);
            let k4 = self.rate(&(&x + &k3 * h), &tau);
            x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
            if (k + 1) % per_sample == 0 {
                samples.push(self.sample(&x));
            }
        }
        samples
    }

    fn sample(&self, x: &State) -> Sample {
        let [theta, _, q, _] = Self::split(x);
        Sample {
            theta,
            q,
            tau_j: self.joint_torque(x),
        }
    }
}

/// The plant on `case` with `integrator` and step `h`, sampled every `sample` (a whole
/// number of steps).
fn simulate(case: &Case, integrator: Integrator, h: f64, sample: f64) -> Vec<Sample> {
    let obstacles: Vec<_> = case.contact.iter().map(|_| table()).collect();
    let law = case.contact.clone().unwrap_or_default();
    let links =
        ReducedLinks::with_obstacles(case.model.clone(), &case.sea, &obstacles, law, &[]).unwrap();
    let mut plant = SeaPlant::new(case.sea.clone(), links, Actuation::Sea).unwrap();
    plant.set_integrator(integrator).unwrap();
    let n = case.q0.len();
    plant
        .set_state(&case.q0, &DVector::zeros(n), &case.preload)
        .unwrap();
    let per_sample = (sample / h).round() as usize;
    let per_control = (CONTROL / h).round() as usize;
    let sample = |p: &SeaPlant<ReducedLinks>| Sample {
        theta: p.motor_position().clone(),
        q: p.links().position().clone(),
        tau_j: p.joint_torque().clone(),
    };
    let mut samples = vec![sample(&plant)];
    let mut tau = (case.torque)(0.0);
    for k in 0..(DURATION / h).round() as usize {
        if k % per_control == 0 {
            tau = (case.torque)(k as f64 * h);
        }
        plant.step(&tau, None, h).unwrap();
        if (k + 1) % per_sample == 0 {
            samples.push(sample(&plant));
        }
    }
    samples
}

/// Relative RMS errors of θ and q (of the motion about the start) and of τ_j.
#[derive(Clone, Copy, Debug)]
struct Errors {
    theta: f64,
    q: f64,
    tau_j: f64,
}

impl Errors {
    fn of(run: &[Sample], reference: &[Sample]) -> Self {
        assert_eq!(run.len(), reference.len());
        let relative = |get: fn(&Sample) -> &DVector<f64>, about_start: bool| {
            let start = get(&reference[0]);
            let (mut error, mut size) = (0.0, 0.0);
            for (a, r) in run.iter().zip(reference) {
                error += (get(a) - get(r)).norm_squared();
                size += if about_start {
                    (get(r) - start).norm_squared()
                } else {
                    get(r).norm_squared()
                };
            }
            (error / size).sqrt()
        };
        Self {
            theta: relative(|s| &s.theta, true),
            q: relative(|s| &s.q, true),
            tau_j: relative(|s| &s.tau_j, false),
        }
    }

    fn worst(&self) -> f64 {
        self.theta.max(self.q).max(self.tau_j)
    }

    /// log₂ of the ratio of each error to `finer`'s (the step halved).
    fn order(&self, finer: &Errors) -> [f64; 3] {
        [
            (self.theta / finer.theta).log2(),
            (self.q / finer.q).log2(),
            (self.tau_j / finer.tau_j).log2(),
        ]
    }
}

/// Every case: the reference, and the errors of both integrators at 100 µs and 50 µs.
struct Measured {
    name: &'static str,
    smooth: bool,
    midpoint: [Errors; 2],
    split: [Errors; 2],
}

fn measured() -> &'static [Measured] {
    static MEASURED: OnceLock<Vec<Measured>> = OnceLock::new();
    MEASURED.get_or_init(|| {
        let cases = cases();
        let results: Vec<Measured> = std::thread::scope(|s| {
            let handles: Vec<_> = cases
                .iter()
                .map(|case| {
                    s.spawn(move || {
                        let reference = Reference::new(case).run(H_REFERENCE);
                        let errors = |integrator| {
                            [H, H / 2.0].map(|h| Errors::of(&simulate(case, integrator, h, SAMPLE), &reference))
                        };
                        Measured {
                            name: case.name,
                            smooth: case.smooth,
                            midpoint: errors(Integrator::ImplicitMidpoint),
                            split: errors(Integrator::SplitEuler),
                        }
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        eprintln!(
            "| case | integrator | θ error | q error | τ_j error | order θ / q / τ_j (100 → 50 µs) |"
        );
        eprintln!("|---|---|---|---|---|---|");
        for m in &results {
            for (label, e) in [("implicit_midpoint", &m.midpoint), ("split_euler", &m.split)] {
                let [a, b, c] = e[0].order(&e[1]);
                eprintln!(
                    "| {} | {label} | {:.2e} | {:.2e} | {:.2e} | {a:.2} / {b:.2} / {c:.2} |",
                    m.name, e[0].theta, e[0].q, e[0].tau_j
                );
            }
        }
        results
    })
}

// ---------------------------------------------------------------------------------------
// The claims
// ---------------------------------------------------------------------------------------

/// The reference is converged: RK4 at 10 µs against RK4 at 5 µs on the two cases with the
/// fastest modes (the standard rig's undamped spring, the xArm7's light wrist links), all
/// three errors below 1e-7 — four orders below what the plant is held to. Measured: see
/// the printed figures.
#[test]
fn reference_is_converged() {
    for case in [cases().swap_remove(1), xarm_case()] {
        let coarse = Reference::new(&case).run(H_REFERENCE);
        let fine = Reference::new(&case).run(H_REFERENCE / 2.0);
        let e = Errors::of(&coarse, &fine);
        eprintln!("{}: RK4 10 µs against 5 µs: {e:?}", case.name);
        assert!(e.worst() < 1e-7, "{}: {e:?}", case.name);
    }
}

/// Issue 13's targets on every smooth case with the implicit midpoint rule: relative RMS
/// errors of θ, q and τ_j at the default 10 kHz at most 1e-3, and the observed order from
/// halving the step at least 1.9 for each.
#[test]
fn implicit_midpoint_is_second_order_and_accurate_on_smooth_cases() {
    for m in measured().iter().filter(|m| m.smooth) {
        let [coarse, fine] = &m.midpoint;
        let order = coarse.order(fine);
        assert!(coarse.worst() <= 1e-3, "{}: {coarse:?}", m.name);
        assert!(
            order.iter().all(|p| *p >= 1.9),
            "{}: order {order:?}",
            m.name
        );
    }
}

/// The split-Euler option is first order on the same smooth cases (orders 0.9–1.1) and its
/// errors are larger than the midpoint rule's on every case; the figures are what the
/// documentation of [`Integrator::SplitEuler`] states.
#[test]
fn split_euler_is_first_order() {
    for m in measured().iter().filter(|m| m.smooth) {
        let [coarse, fine] = &m.split;
        let order = coarse.order(fine);
        assert!(
            order.iter().all(|p| (0.9..=1.1).contains(p)),
            "{}: order {order:?}",
            m.name
        );
        assert!(coarse.worst() > m.midpoint[0].worst(), "{}", m.name);
    }
}

/// On the non-smooth cases (friction sliding with its start from rest, stick–slip
/// reversals, the impact) both integrators converge (the error falls when the step is
/// halved) and the midpoint rule's errors at 10 kHz are below split Euler's; the measured
/// orders are printed (see `docs/integrators.md` for what limits them).
#[test]
fn both_converge_on_non_smooth_cases() {
    for m in measured().iter().filter(|m| !m.smooth) {
        for e in [&m.midpoint, &m.split] {
            assert!(e[1].worst() < e[0].worst(), "{}: {e:?}", m.name);
        }
        assert!(m.midpoint[0].worst() < m.split[0].worst(), "{}", m.name);
    }
}

/// The error against the step size, for the error-against-cost figure of
/// `docs/integrators.md`: the standard-SEA rig and the xArm7 at h = 25 … 500 µs (τ_m still
/// held over 1 ms), compared every 1 ms. Checked: under each integrator every error falls
/// when the step is made smaller, and at every step the midpoint rule's worst error is below
/// split Euler's. The rows printed (`case,integrator,h,theta,q,tau_j`) are
/// `docs/integrators/error_vs_step.csv`.
#[test]
fn error_against_step_size() {
    const STEPS: [f64; 6] = [5e-4, 2.5e-4, 2e-4, 1e-4, 5e-5, 2.5e-5];
    const EVERY: f64 = 1e-3;
    let cases = [cases().swap_remove(1), xarm_case()];
    let rows: Vec<(&str, [[Errors; 6]; 2])> = std::thread::scope(|s| {
        let handles: Vec<_> = cases
            .iter()
            .map(|case| {
                s.spawn(move || {
                    let stride = (EVERY / SAMPLE).round() as usize;
                    let reference: Vec<Sample> = Reference::new(case)
                        .run(H_REFERENCE)
                        .into_iter()
                        .step_by(stride)
                        .collect();
                    let errors = |integrator| {
                        STEPS.map(|h| Errors::of(&simulate(case, integrator, h, EVERY), &reference))
                    };
                    (
                        case.name,
                        [
                            errors(Integrator::ImplicitMidpoint),
                            errors(Integrator::SplitEuler),
                        ],
                    )
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    eprintln!("case,integrator,h,theta,q,tau_j");
    for (name, [midpoint, split]) in &rows {
        for (label, errors) in [("implicit_midpoint", midpoint), ("split_euler", split)] {
            for (h, e) in STEPS.iter().zip(errors) {
                eprintln!(
                    "\"{name}\",{label},{h:e},{:.4e},{:.4e},{:.4e}",
                    e.theta, e.q, e.tau_j
                );
            }
            for pair in errors.windows(2) {
                for (coarse, fine) in [
                    (pair[0].theta, pair[1].theta),
                    (pair[0].q, pair[1].q),
                    (pair[0].tau_j, pair[1].tau_j),
                ] {
                    assert!(fine < coarse, "{name}, {label}: {errors:?}");
                }
            }
        }
        for (m, s) in midpoint.iter().zip(split) {
            assert!(m.worst() < s.worst(), "{name}: {m:?} vs {s:?}");
        }
    }
}
