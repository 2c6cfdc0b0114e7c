//! The paper's claims on its 1-DOF rig (Table I), checked against closed-loop simulation.
//!
//! All tests lock the link (q = q̇ = q̈ = 0), so the plant is the motor side only,
//! `B θ̈ + τ_j = τ_m + τ_f`, `τ_j = K_j θ + D_j θ̇` (19), (12), with B = 1.62 kg·m²,
//! K_j = 500 N·m/rad and D_j = 100 N·m·s/rad (damped, `sea_damped.toml`) or 0 (standard,
//! `sea_standard.toml`), ±100 N·m motor saturation. The plant is integrated by RK4 at a
//! 10 µs step, τ_m is held over each control period (zero-order hold) and the loop runs at
//! 10 kHz unless a test says otherwise (see `common.rs` for how each signal of the
//! `JointState` is obtained from the plant). Numbers measured on the reference machine are
//! quoted in each test's doc comment; each test prints its own with `--nocapture`.

use crate::common;

use common::{
    joint_state, poles, reference, rig_dir, rig_sea, run, second_order_step, smooth_friction,
    Cycle, LockedRig, CONTROL_PERIOD as DT,
};
use nalgebra::DVector;
use sea_control::{
    ControlError, DampedSeaDob, DampedSeaDobGains, EstimatorConfig, JointState,
    LinkMotionCompensation, Measurement, SeaPdDob, SeaPdDobGains, StateEstimator, TorqueLoop,
    TorqueReference, VelocitySource,
};
use sea_dynamics::{gravity, mass_matrix, Model, SeaSpec, Workspace};

/// Table II, physically damped SEA: L_nom = 10 1/s, L_dob = 1000 1/s.
const L_NOM: f64 = 10.0;
const L_DOB: f64 = 1000.0;
/// Table I: motor saturation ±100 N·m.
const TAU_MAX: f64 = 100.0;

fn damped_dob(l_nom: f64, l_dob: f64) -> DampedSeaDob {
    DampedSeaDob::new(
        &rig_sea("sea_damped.toml"),
        DampedSeaDobGains::uniform(1, l_nom, l_dob),
        LinkMotionCompensation::Numeric,
        DT,
    )
    .unwrap()
}

fn sea_pd(file: &str, l_v: f64, l_p: f64, l_dob: f64, dt: f64) -> SeaPdDob {
    SeaPdDob::new(
        &rig_sea(file),
        SeaPdDobGains::uniform(1, l_v, l_p, l_dob),
        LinkMotionCompensation::Numeric,
        dt,
    )
    .unwrap()
}

/// max_k |f(cycle_k)| over the cycles with t in [from, to].
fn max_abs(log: &[Cycle], from: f64, to: f64, f: impl Fn(&Cycle) -> f64) -> f64 {
    log.iter()
        .filter(|c| c.time >= from - 1e-12 && c.time <= to + 1e-12)
        .map(|c| f(c).abs())
        .fold(0.0, f64::max)
}

fn assert_unsaturated(log: &[Cycle], what: &str) {
    let peak = max_abs(log, 0.0, f64::INFINITY, |c| c.motor_torque);
    assert!(
        log.iter().all(|c| !c.saturated) && peak < TAU_MAX,
        "{what}: the motor saturated (peak |τ_m| = {peak} N·m)"
    );
}

// ---------------------------------------------------------------------------------------
// The rig itself
// ---------------------------------------------------------------------------------------

/// The rig's model and specs are Table I: `sea_1dof.urdf` loads with one revolute joint
/// named `joint` (the key of both SEA specs, which resolve against the model's joint list),
/// M(q) = 0.5 kg·m² for every q and g(q) = 0 (vertical axis, horizontal disc as in Fig. 3),
/// and the specs carry K_j = 500, D_j = 100 / 0, B = 1.62, ±100 N·m, D_l = 0.01 and the
/// end stop 10000 N·m/rad, 10 N·m·s/rad.
#[test]
fn rig_model_and_specs_are_table_i() {
    let model = Model::from_urdf_file(rig_dir().join("sea_1dof.urdf")).unwrap();
    let names: Vec<&str> = model.joint_names().collect();
    assert_eq!(names, ["joint"]);
    let mut ws = Workspace::new(&model);
    for q in [-3.0, -1.0, 0.0, 0.3, 2.5] {
        let q = DVector::from_element(1, q);
        let m = mass_matrix(&model, &mut ws, &q).unwrap()[(0, 0)];
        assert!((m - 0.5).abs() < 1e-12, "M({q}) = {m}");
        let g = gravity(&model, &mut ws, &q).unwrap()[0];
        assert!(g.abs() < 1e-12, "g({q}) = {g}");
    }
    for (file, damping) in [("sea_damped.toml", 100.0), ("sea_standard.toml", 0.0)] {
        let sea = SeaSpec::from_file(&rig_dir().join(file))
            .unwrap()
            .resolve(&names)
            .unwrap();
        assert_eq!(sea.stiffness()[(0, 0)], 500.0, "{file}: K_j");
        assert_eq!(sea.damping()[(0, 0)], damping, "{file}: D_j");
        assert_eq!(sea.motor_inertia()[(0, 0)], 1.62, "{file}: B");
        assert_eq!(sea.motor_torque_limit()[0], TAU_MAX, "{file}: τ_max");
        assert_eq!(sea.link_damping()[0], 0.01, "{file}: D_l");
        let stop = sea.end_stops()[0].expect("end stop");
        assert_eq!((stop.stiffness, stop.damping), (10000.0, 10.0), "{file}");
    }
}

// ---------------------------------------------------------------------------------------
// 1. Step responses (9) and (18)
// ---------------------------------------------------------------------------------------

/// Standard SEA, PD law (5)+(7): the step response is (9),
/// τ_j/τ_d = (L_v s + L_p)/(s² + L_v s + L_p), within 1 % of the step.
///
/// `SeaPdDob` with L_dob = 0 is exactly (5)+(7): its observer term L_dob (ŝ − τ̇_j)
/// vanishes and τ_m = B K⁻¹ (τ̈_d − L_v ė − L_p e) + τ_j + B q̈; with τ̈_d = 0 (the law (7)
/// has no τ̈_d feed-forward) this is u = −K⁻¹ B (L_v ė + L_p e) of (7).
///
/// Why τ̇_d is not 0 here: (9) is (8) with ė = τ̇_j − τ̇_d, and for a step τ_d = A·1(t) the
/// τ̇_d in ė is an impulse A δ(t): the zero L_v s of (9) *is* that impulse. Sampled, the
/// exact discrete derivative of the step samples (backward difference, τ_d = 0 before
/// t = 0) is τ̇_d = A/Δt in the first cycle and 0 after. It kicks τ_m by B K⁻¹ L_v A/Δt
/// ≈ 1944·A N·m, so the step is A = 0.04 N·m to stay clear of the ±100 N·m saturation (the
/// loop is linear, so the size is immaterial). Without the impulse the response is a
/// different transfer function, see the next test.
///
/// Gains L_v = 60, L_p = 2500: poles −30 ± 40i (ω_n = 50 rad/s, ζ = 0.6), well resolved
/// at 10 kHz (ω_n Δt = 0.005) and settled within the 0.3 s window. Reference: the closed
/// form of `second_order_step` (complex poles), derived by hand in `common`.
/// Measured: worst deviation 0.30 % of the step.
#[test]
fn standard_sea_pd_step_matches_9() {
    let (l_v, l_p, a) = (60.0, 2500.0, 0.04);
    let sea = rig_sea("sea_standard.toml");
    let mut ctrl = sea_pd("sea_standard.toml", l_v, l_p, 0.0, DT);
    let mut rig = LockedRig::new(&sea);
    let log = run(
        &mut ctrl,
        &mut rig,
        3000,
        DT,
        |k| reference(a, if k == 0 { a / DT } else { 0.0 }, 0.0),
        common::no_friction,
        |_, _| {},
    );
    assert_unsaturated(&log, "(9)");
    let worst = max_abs(&log, 0.0, 0.3, |c| {
        c.state.joint_torque[0] - a * second_order_step(l_v, l_v, l_p, c.time)
    }) / a;
    println!(
        "(9) step: worst deviation {:.3} % of the step",
        100.0 * worst
    );
    assert!(worst < 0.01, "worst deviation {:.3} %", 100.0 * worst);
}

/// Standard SEA, PD law (5)+(7) with the step fed as the paper's simulations feed
/// references, without feed-forward (τ̇_d = τ̈_d = 0): the D action then acts on τ̇_j
/// alone and the closed loop is τ̈_j + L_v τ̇_j + L_p (τ_j − A) = 0, i.e.
/// τ_j/τ_d = L_p/(s² + L_v s + L_p) — the poles of (8)/(9) but *not* the zero of (9).
/// Checked within 1 % of the step against that closed form, and shown to differ from (9)
/// by far more than 1 % (so the two cases are really distinguished).
///
/// Step A = 10 N·m (peak τ_m ≈ 81 N·m, no saturation), same gains as above.
/// Measured: worst deviation 0.13 % from L_p/(s² + L_v s + L_p); (9) is off by 60 %.
#[test]
fn standard_sea_pd_step_without_feed_forward_has_no_zero() {
    let (l_v, l_p, a) = (60.0, 2500.0, 10.0);
    let sea = rig_sea("sea_standard.toml");
    let mut ctrl = sea_pd("sea_standard.toml", l_v, l_p, 0.0, DT);
    let mut rig = LockedRig::new(&sea);
    let log = run(
        &mut ctrl,
        &mut rig,
        3000,
        DT,
        |_| reference(a, 0.0, 0.0),
        common::no_friction,
        |_, _| {},
    );
    assert_unsaturated(&log, "PD step");
    let worst = max_abs(&log, 0.0, 0.3, |c| {
        c.state.joint_torque[0] - a * second_order_step(0.0, l_v, l_p, c.time)
    }) / a;
    let versus_9 = max_abs(&log, 0.0, 0.3, |c| {
        c.state.joint_torque[0] - a * second_order_step(l_v, l_v, l_p, c.time)
    }) / a;
    println!(
        "PD step, τ̇_d = 0: worst deviation {:.3} % from L_p/(s²+L_v s+L_p), {:.1} % from (9)",
        100.0 * worst,
        100.0 * versus_9
    );
    assert!(worst < 0.01, "worst deviation {:.3} %", 100.0 * worst);
    assert!(versus_9 > 0.1, "(9) should not fit without the τ̇_d impulse");
}

/// Damped SEA, P law (16) u = −B L_p e, τ_m = u + τ_j: the step response is (18),
/// τ_j/τ_d = (L_p D_j s + L_p K_j)/(s² + L_p D_j s + L_p K_j), within 1 % of the step.
///
/// The controller is `SeaPdDob` with L_nom,v = 0, L_nom,p = L_p K_j, L_dob = 0 on the
/// damped plant. Algebra (link locked, so B q̈ = 0; τ̈_d = 0 for a step): (29) gives
/// τ_m = B K_j⁻¹ (τ̈_d − L_nom,v ė − L_nom,p e + u_dob) + τ_j
///     = B K_j⁻¹ (0 − 0·ė − L_p K_j e + 0) + τ_j = −B L_p e + τ_j,
/// which is (16) inserted into (5). The test also recomputes −B L_p e + τ_j itself every
/// cycle and requires the controller's τ_m to equal it (to 1e-12 N·m).
///
/// The zero of (18) comes from the plant this time (B τ̈_j = D_j u̇ + K_j u (15)): a step in
/// u makes τ̇_j jump by L_p D_j A, no reference derivative is needed.
///
/// Gains (D_j = 100, K_j = 500, so the zero is at −K_j/D_j = −5 for every L_p):
/// - L_p = 2: s² + 200 s + 1000, real poles −5.13 and −194.9 (the closed form's
///   overdamped branch); the slow pole nearly cancels the zero, leaving a fast rise with a
///   2.7 % overshoot that decays over ~1 s;
/// - L_p = 0.1: s² + 10 s + 50, poles −5 ± 5i (ζ = 0.71; the complex branch), a slow
///   oscillatory transient whose zero is not cancelled.
///
/// Step A = 10 N·m, windows 1 s and 1.5 s (≥ 5 slow time constants).
/// Measured: worst deviation 0.26 % (L_p = 2) and 0.15 % (L_p = 0.1) of the step.
#[test]
fn damped_sea_p_law_step_matches_18() {
    let sea = rig_sea("sea_damped.toml");
    let (k_j, d_j, b) = (500.0, 100.0, 1.62);
    let a = 10.0;
    for (l_p, window) in [(2.0, 1.0), (0.1, 1.5)] {
        let mut ctrl = sea_pd("sea_damped.toml", 0.0, l_p * k_j, 0.0, DT);
        let mut rig = LockedRig::new(&sea);
        let cycles = (window / DT).round() as usize;
        let log = run(
            &mut ctrl,
            &mut rig,
            cycles,
            DT,
            |_| reference(a, 0.0, 0.0),
            common::no_friction,
            |_, c| {
                let direct = -b * l_p * c.error() + c.state.joint_torque[0];
                assert!(
                    (c.motor_torque - direct).abs() < 1e-12,
                    "t = {}: SeaPdDob gives {} but (16) gives {direct}",
                    c.time,
                    c.motor_torque
                );
            },
        );
        assert_unsaturated(&log, "(18)");
        let worst = max_abs(&log, 0.0, window, |c| {
            c.state.joint_torque[0] - a * second_order_step(l_p * d_j, l_p * d_j, l_p * k_j, c.time)
        }) / a;
        println!(
            "(18) step, L_p = {l_p}: poles {:?}, worst deviation {:.3} % of the step",
            poles(l_p * d_j, l_p * k_j),
            100.0 * worst
        );
        assert!(worst < 0.01, "L_p = {l_p}: worst {:.3} %", 100.0 * worst);
    }
}

// ---------------------------------------------------------------------------------------
// 2. P-only control
// ---------------------------------------------------------------------------------------

/// Per-period envelope of |e_τ|: the largest |e| within each period `p` of the run.
fn envelope(log: &[Cycle], p: f64) -> Vec<f64> {
    let mut env = Vec::new();
    for c in log {
        let i = (c.time / p).floor() as usize;
        if env.len() <= i {
            env.resize(i + 1, 0.0);
        }
        env[i] = f64::max(env[i], c.error().abs());
    }
    env
}

/// The exact per-sample growth factor of the sampled P-only standard-SEA loop.
///
/// Link locked, D_j = 0: τ̈_j = a (τ_m − τ_j) with a = K_j/B, and the P law (5)+(7) with
/// L_v = 0 holds τ_m = τ_j,k − r e_k, r = L_p/a, over each period h. In error coordinates
/// (τ_d constant) the plant is an oscillator of frequency √a about the held input
/// c = (1 − r) e_k, so exactly
/// e_k+1 = [cos + (1 − r)(1 − cos)] e_k + (sin/√a) ė_k,  ė_k+1 = −r √a sin · e_k + cos · ė_k
/// (cos, sin of √a h). Its determinant is 1 + (r − 1)(1 − cos √a h) ≈ 1 + (L_p − a) h²/2;
/// for the complex pair this is |λ|², so |λ| = √det.
fn sampled_p_only_growth(l_p: f64, stiffness: f64, motor_inertia: f64, h: f64) -> f64 {
    let a = stiffness / motor_inertia;
    let r = l_p / a;
    (1.0 + (r - 1.0) * (1.0 - (a.sqrt() * h).cos())).sqrt()
}

/// Standard SEA with P only (L_v = 0): (8) becomes τ̈_j + L_p e = 0, an undamped oscillator
/// (e = −A cos √L_p t, envelope constant). Checked: at 10 kHz (continuous-like) the
/// envelope of |e| stays within 3.5 % of its first period's over 10 periods; at 1 kHz the
/// same loop grows. In all cases the measured envelope ratio (last period / first, 9
/// periods apart) matches the
/// exact per-sample factor |λ| of the sampled loop (`sampled_p_only_growth`) to 0.5 %,
/// which shows the growth is the zero-order hold and nothing else.
///
/// L_p = 900 (ω = 30 rad/s, period 0.21 s), step A = 10 N·m.
/// Also documented: the sampled growth is ≈ (L_p − K_j/B) h/4 per second, so it needs
/// L_p > K_j/B ≈ 309 s⁻²: with L_p = 100 the same 1 kHz loop decays slowly (the spring
/// force that changes during the hold, against the sampled τ_j of (5), damps it). The
/// reading of (8) as "unstable once sampled" holds for the gains of interest, not for
/// every L_p.
/// Measured (= predicted to 4 digits): envelope ratio 1.028 at 10 kHz, 1.321 at 1 kHz
/// (L_p = 900); 0.745 at 1 kHz for L_p = 100.
#[test]
fn standard_sea_p_only_is_undamped_and_grows_when_sampled() {
    let sea = rig_sea("sea_standard.toml");
    let a = 10.0;
    for (l_p, dt, expect_growth) in [
        (900.0, DT, None),
        (900.0, 1e-3, Some(true)),
        (100.0, 1e-3, Some(false)),
    ] {
        let period = 2.0 * std::f64::consts::PI / f64::sqrt(l_p);
        let periods = 10;
        let cycles = (periods as f64 * period / dt).ceil() as usize;
        let mut ctrl = sea_pd("sea_standard.toml", 0.0, l_p, 0.0, dt);
        let mut rig = LockedRig::new(&sea);
        let log = run(
            &mut ctrl,
            &mut rig,
            cycles,
            dt,
            |_| reference(a, 0.0, 0.0),
            common::no_friction,
            |_, _| {},
        );
        assert_unsaturated(&log, "P only");
        let env = envelope(&log, period);
        let ratio = env[periods - 1] / env[0];
        let rho = sampled_p_only_growth(l_p, 500.0, 1.62, dt);
        let predicted = rho.powf((periods - 1) as f64 * period / dt);
        println!(
            "standard SEA P only, L_p = {l_p}, {:.0} Hz: envelope ratio over {} periods {ratio:.4} \
             (first {:.4}, predicted {predicted:.4})",
            1.0 / dt,
            periods - 1,
            env[0] / a
        );
        // |e| peaks at the period ends (e ≈ −A cos √L_p t), so the first period's envelope
        // already carries one period of growth.
        let first = rho.powf(period / dt).max(1.0);
        assert!(
            (env[0] / a / first - 1.0).abs() < 0.01,
            "first envelope {}",
            env[0]
        );
        assert!(
            (ratio / predicted - 1.0).abs() < 0.005,
            "ratio {ratio} vs predicted {predicted}"
        );
        match expect_growth {
            None => assert!((ratio - 1.0).abs() < 0.035, "10 kHz ratio {ratio}"),
            Some(true) => assert!(ratio > 1.2, "1 kHz should grow: {ratio}"),
            Some(false) => assert!(ratio < 1.0, "L_p < K_j/B should decay: {ratio}"),
        }
    }
}

/// Damped SEA with the P law (16) converges, at 10 kHz and at 1 kHz, where the standard
/// SEA oscillated or grew. Same P gain as the standard-SEA test: τ_m − τ_j per N·m of error
/// is B K_j⁻¹ · 900 = 2.916 N·m there, and B L_p here, so L_p = 1.8: (17) then has poles
/// −5.15 and −174.9 (zero at −5). Checked: after 3 slow time constants (3/5.15 s ≈ 0.58 s)
/// |e| < 1 % of the step for the rest of the 1 s run, at both rates, and the response
/// follows (18) (within 1 % at 10 kHz; 3 % at 1 kHz, where the hold alone costs about
/// e⁻¹ p_fast Δt/2 ≈ 3 % on the fast pole p_fast = 175 s⁻¹).
/// Measured: |e| after 0.58 s ≤ 0.15 % of the step at both rates; deviation from (18)
/// 0.23 % at 10 kHz, 2.4 % at 1 kHz.
#[test]
fn damped_sea_p_only_converges_at_both_rates() {
    let sea = rig_sea("sea_damped.toml");
    let (k_j, d_j) = (500.0, 100.0);
    let (l_p, a) = (1.8, 10.0);
    let slow = -poles(l_p * d_j, l_p * k_j)[0].0;
    for (dt, tolerance) in [(DT, 0.01), (1e-3, 0.03)] {
        let mut ctrl = sea_pd("sea_damped.toml", 0.0, l_p * k_j, 0.0, dt);
        let mut rig = LockedRig::new(&sea);
        let cycles = (1.0 / dt).round() as usize;
        let log = run(
            &mut ctrl,
            &mut rig,
            cycles,
            dt,
            |_| reference(a, 0.0, 0.0),
            common::no_friction,
            |_, _| {},
        );
        assert_unsaturated(&log, "damped P only");
        let late = max_abs(&log, 3.0 / slow, 1.0, |c| c.error()) / a;
        let versus_18 = max_abs(&log, 0.0, 1.0, |c| {
            c.state.joint_torque[0] - a * second_order_step(l_p * d_j, l_p * d_j, l_p * k_j, c.time)
        }) / a;
        println!(
            "damped SEA P only, {:.0} Hz: slow pole −{slow:.3}, |e| after {:.3} s ≤ {:.4} % \
             of the step, deviation from (18) {:.3} %",
            1.0 / dt,
            3.0 / slow,
            100.0 * late,
            100.0 * versus_18
        );
        assert!(late < 0.01, "late error {:.3} %", 100.0 * late);
        assert!(
            versus_18 < tolerance,
            "deviation {:.3} %",
            100.0 * versus_18
        );
    }
}

// ---------------------------------------------------------------------------------------
// 3. Disturbance rejection (38) and Remark 1
// ---------------------------------------------------------------------------------------

/// The DOB rejects a constant motor-side friction torque with the time constant 1/L_dob of
/// (38): `DampedSeaDob` (Table II: L_nom = 10, L_dob = 1000), constant τ_d = 5 N·m from
/// equilibrium, τ_f = 2 N·m switched on at t0 = 10 ms (at a control instant). This test
/// goes through `StateEstimator` with `VelocitySource::Measured` (θ, θ̇, τ_j of the plant
/// as the sensor values).
///
/// Reference: (32) τ̇_j = v + w with w = D_j B⁻¹ τ_f = 123.5 N·m/s, and (38)
/// u_dob = −L_dob/(s + L_dob) w, so u_dob(t) = −w (1 − e^{−L_dob (t − t0)}). Checked:
/// - at t0 + 1/L_dob the fraction −u_dob/w is 63.2 % within 2.5 points. The sampled
///   observer (34) by forward Euler gives exactly 1 − (1 − L_dob Δt)^n after n samples
///   (d_k = τ̂_k − τ_j,k obeys d_k+1 = (1 − L_dob Δt) d_k − Δt w), 65.1 % at n = 10; that
///   is checked to 0.5 points;
/// - at t0 + 5/L_dob the fraction is ≥ 99 %;
/// - the torque error follows the closed-loop response of (33) with (38),
///   e(t) = w/(L_dob − L_nom) (e^{−L_nom t} − e^{−L_dob t}) (peak within 5 %), returns to 0
///   (|e| < 1e-3 N·m at t0 + 0.6 s), and u_dob settles at −w (to 0.1 %).
///
/// Measured: 65.0 % at 1/L_dob (discrete prediction 65.1 %; time to 63.2 %: 0.953 ms, vs
/// 1 ms continuous and −Δt/ln(1 − L_dob Δt) = 0.949 ms discrete), 99.5 % at 5/L_dob; peak
/// error 0.1181 N·m (analytic 0.1178); e = 3.1e-4 N·m at t0 + 0.6 s.
#[test]
fn dob_rejects_a_friction_step_with_time_constant_one_over_l_dob() {
    let sea = rig_sea("sea_damped.toml");
    let (b, d_j) = (1.62, 100.0);
    let (tau_d, tau_f) = (5.0, 2.0);
    let w = d_j / b * tau_f;
    let mut ctrl = damped_dob(L_NOM, L_DOB);
    let mut estimator = StateEstimator::new(
        vec!["joint".into()],
        EstimatorConfig {
            velocity: VelocitySource::Measured,
            acceleration_cutoff_hz: None,
            jerk_cutoff_hz: None,
            torque_rate_cutoff_hz: None,
        },
    )
    .unwrap();
    let mut rig = LockedRig::new(&sea).at_rest_with_torque(tau_d);
    let mut m = Measurement::zeros(1);
    let r = reference(tau_d, 0.0, 0.0);
    let k0 = 100; // t0 = 10 ms
    let cycles = k0 + 6000;
    let (mut fraction, mut error) = (Vec::new(), Vec::new());
    for k in 0..cycles {
        m.time = k as f64 * DT;
        m.motor_position[0] = rig.theta;
        m.motor_velocity[0] = rig.theta_dot;
        m.joint_torque[0] = rig.joint_torque();
        let state = estimator.update(&m).unwrap();
        let tau_m = ctrl.motor_torque(state, &r).unwrap()[0];
        assert!(!ctrl.saturated()[0]);
        if k >= k0 {
            fraction.push(-ctrl.disturbance_estimate()[0] / w);
            error.push(rig.joint_torque() - tau_d);
        } else {
            assert!(ctrl.disturbance_estimate()[0].abs() < 1e-9);
        }
        let friction = if k >= k0 { tau_f } else { 0.0 };
        rig.advance(tau_m, DT, &|_| friction);
    }
    let n = (1.0 / (L_DOB * DT)).round() as usize; // samples per 1/L_dob
    let discrete = |n: usize| 1.0 - (1.0 - L_DOB * DT).powi(n as i32);
    let at_tau = fraction[n];
    let at_5tau = fraction[5 * n];
    let crossing = fraction
        .windows(2)
        .position(|p| p[1] >= 1.0 - (-1.0f64).exp())
        .map(|i| {
            let target = 1.0 - (-1.0f64).exp();
            (i as f64 + (target - fraction[i]) / (fraction[i + 1] - fraction[i])) * DT
        })
        .unwrap();
    let peak = error.iter().fold(0.0f64, |p, e| p.max(e.abs()));
    let analytic_peak = (0..error.len())
        .map(|i| {
            let t = i as f64 * DT;
            w / (L_DOB - L_NOM) * ((-L_NOM * t).exp() - (-L_DOB * t).exp())
        })
        .fold(0.0f64, f64::max);
    let final_error = *error.last().unwrap();
    let final_fraction = *fraction.last().unwrap();
    println!(
        "DOB friction step: −u_dob/w = {:.2} % at 1/L_dob (discrete {:.2} %), {:.2} % at 5/L_dob; \
         63.2 % reached after {:.4} ms; peak |e| {peak:.4} N·m (analytic {analytic_peak:.4}); \
         e at t0+0.6 s {final_error:.2e} N·m; final −u_dob/w {final_fraction:.6}",
        100.0 * at_tau,
        100.0 * discrete(n),
        100.0 * at_5tau,
        1e3 * crossing
    );
    assert!((at_tau - (1.0 - (-1.0f64).exp())).abs() < 0.025, "{at_tau}");
    assert!((at_tau - discrete(n)).abs() < 0.005, "{at_tau}");
    assert!(at_5tau >= 0.99, "{at_5tau}");
    assert!(
        (crossing * L_DOB - 1.0).abs() < 0.1,
        "time constant {crossing} s"
    );
    assert!(
        (peak / analytic_peak - 1.0).abs() < 0.05,
        "{peak} vs {analytic_peak}"
    );
    assert!(final_error.abs() < 1e-3, "{final_error}");
    assert!((final_fraction - 1.0).abs() < 1e-3, "{final_fraction}");
}

/// Remark 1: as L_dob grows, the error obeys ė + L_nom e = 0. With friction on (smooth
/// Coulomb 1 N·m + viscous 1 N·m·s/rad, ε = 1e-3 rad/s), τ_d = 5 + 3 sin(4π t) with its
/// exact τ̇_d feed-forward and the plant starting at rest (τ_j = 0, e0 = −5 N·m), the
/// deviation max_t |e(t) − e0 e^{−L_nom t}| over 0.5 s (5/L_nom) is asserted to decrease
/// monotonically over L_dob = 0, 100, 1000, 5000 (L_dob Δt ≤ 0.5 at 10 kHz) and to be
/// within 3 % of |e0| at L_dob = 5000.
///
/// Why this reference: from (33), ė + L_nom e = u_dob + w with u_dob = −L_dob/(s+L_dob) w
/// (38), so e − e0 e^{−L_nom t} is w filtered by s/((s + L_dob)(s + L_nom)), whose gain
/// falls as 1/L_dob; without a disturbance u_dob stays 0 (τ̂_j(0) = τ_j(0)) and e is the
/// nominal curve for any L_dob, which the test also checks (no friction, L_dob = 0:
/// deviation < 0.5 %), so the deviation measured is the disturbance's.
/// Measured deviations (% of |e0|): L_dob = 0: 105, 100: 17.4, 1000: 2.2, 5000: 0.47
/// (no friction: 0.17).
#[test]
fn error_follows_nominal_dynamics_as_l_dob_grows() {
    let sea = rig_sea("sea_damped.toml");
    let omega = 4.0 * std::f64::consts::PI;
    let tau_d = move |k: usize| {
        let t = k as f64 * DT;
        reference(
            5.0 + 3.0 * (omega * t).sin(),
            3.0 * omega * (omega * t).cos(),
            0.0,
        )
    };
    let window = 0.5;
    let cycles = (window / DT).round() as usize;
    let deviation = |l_dob: f64, friction: &dyn Fn(f64, f64) -> f64| {
        let mut ctrl = damped_dob(L_NOM, l_dob);
        let mut rig = LockedRig::new(&sea);
        let log = run(&mut ctrl, &mut rig, cycles, DT, tau_d, friction, |_, _| {});
        assert_unsaturated(&log, "Remark 1");
        let e0 = log[0].error();
        max_abs(&log, 0.0, window, |c| {
            c.error() - e0 * (-L_NOM * c.time).exp()
        }) / e0.abs()
    };
    let clean = deviation(0.0, &common::no_friction);
    println!(
        "Remark 1: no friction, L_dob = 0: deviation {:.4} %",
        100.0 * clean
    );
    assert!(clean < 0.005, "{clean}");
    let friction = smooth_friction(1.0, 1.0, 1e-3);
    let mut previous = f64::INFINITY;
    let mut last = 0.0;
    for l_dob in [0.0, 100.0, 1000.0, 5000.0] {
        let dev = deviation(l_dob, &friction);
        println!(
            "Remark 1: L_dob = {l_dob}: deviation from e0 e^(−L_nom t) {:.3} % of |e0|",
            100.0 * dev
        );
        assert!(dev < previous, "L_dob = {l_dob}: {dev} ≥ {previous}");
        previous = dev;
        last = dev;
    }
    assert!(last < 0.03, "L_dob = 5000: {last}");
}

// ---------------------------------------------------------------------------------------
// 4. Observer form = PI form (39); saturation
// ---------------------------------------------------------------------------------------

/// The PI form (39) of the damped-SEA loop, implemented independently of the crate:
/// v = τ̇_d − (L_nom + L_dob) e − L_nom L_dob z, z_k+1 = z_k + Δt e_k (forward Euler, like
/// the observer), τ_m = τ_j + B D_j⁻¹ (v − K_j (θ̇ − q̇)) + B q̈ ((20) corrected), then
/// clamped to ±τ_max *without* anti-windup.
struct PiForm {
    l_nom: f64,
    l_dob: f64,
    stiffness: f64,
    damping: f64,
    motor_inertia: f64,
    dt: f64,
    /// z; `None` until the first sample.
    integral: Option<f64>,
    /// The initial z as a multiple of −e(0)/L_nom (1 is the right one, see the test).
    initial_scale: f64,
}

impl PiForm {
    fn new(l_nom: f64, l_dob: f64, initial_scale: f64) -> Self {
        Self {
            l_nom,
            l_dob,
            stiffness: 500.0,
            damping: 100.0,
            motor_inertia: 1.62,
            dt: DT,
            integral: None,
            initial_scale,
        }
    }

    fn motor_torque(&mut self, s: &JointState, r: &TorqueReference) -> f64 {
        let e = s.joint_torque[0] - r.torque[0];
        let z = *self
            .integral
            .get_or_insert(-self.initial_scale * e / self.l_nom);
        let v = r.torque_rate[0] - (self.l_nom + self.l_dob) * e - self.l_nom * self.l_dob * z;
        self.integral = Some(z + self.dt * e);
        let deflection_rate = s.motor_velocity[0] - s.link_velocity[0];
        let tau = s.joint_torque[0]
            + self.motor_inertia / self.damping * (v - self.stiffness * deflection_rate)
            + self.motor_inertia * s.link_acceleration[0];
        tau.clamp(-TAU_MAX, TAU_MAX)
    }
}

/// The observer form (34)–(35) of `DampedSeaDob` and the PI form (39) are the same
/// controller: fed the same inputs they give the same τ_m every cycle to 1e-9 (relative to
/// max(1, |τ_m|)).
///
/// Setup: `DampedSeaDob` (L_nom = 10, L_dob = 1000) runs the closed loop on a chirp
/// τ_d = 2 + 5 sin(2π (2 t + 3 t²)) (2 → 8 Hz over 1 s, as Fig. 4) with friction on
/// (smooth Coulomb 1 N·m + viscous 0.5 N·m·s/rad) from rest (e(0) = −2 N·m); its inputs
/// are recorded and replayed into [`PiForm`]. No cycle saturates (asserted), since the
/// anti-windup acts only then and makes the forms differ.
///
/// Why the forms agree exactly in discrete time, and how z(0) is chosen: the observer is
/// τ̂_k+1 = τ̂_k + Δt u_k, u_k = τ̇_d,k − L_nom e_k. With τ̇_d,k the exact forward difference
/// (τ_d,k+1 − τ_d,k)/Δt of the samples, this telescopes to
/// τ̂_k = τ_d,k − L_nom z_k + c with z_k = z_0 + Σ_{i<k} Δt e_i and c = τ̂_0 − τ_d,0 + L_nom z_0.
/// Then u_dob,k = L_dob (τ̂_k − τ_j,k) = L_dob (−e_k − L_nom z_k + c) and
/// u + u_dob = τ̇_d − (L_nom + L_dob) e_k − L_nom L_dob z_k + L_dob c: the PI form (39)
/// exactly when c = 0. The observer starts at τ̂_0 = τ_j,0, so c = e_0 + L_nom z_0 = 0,
/// i.e. z(0) = −e(0)/L_nom. (With z(0) = 0 instead the first τ_m differs by
/// B D_j⁻¹ L_dob |e(0)| = 32.4 N·m, which the test checks too.)
/// Measured: largest relative difference 6e-13; peak |τ_m| 8.9 N·m.
#[test]
fn observer_form_equals_pi_form_39() {
    let sea = rig_sea("sea_damped.toml");
    let chirp = |k: usize| {
        let t = k as f64 * DT;
        2.0 + 5.0 * (2.0 * std::f64::consts::PI * (2.0 * t + 3.0 * t * t)).sin()
    };
    let mut ctrl = damped_dob(L_NOM, L_DOB);
    let mut rig = LockedRig::new(&sea);
    let log = run(
        &mut ctrl,
        &mut rig,
        10_000,
        DT,
        |k| reference(chirp(k), (chirp(k + 1) - chirp(k)) / DT, 0.0),
        smooth_friction(1.0, 0.5, 1e-3),
        |_, _| {},
    );
    assert_unsaturated(&log, "PI equivalence");
    let mut pi = PiForm::new(L_NOM, L_DOB, 1.0);
    let mut worst: f64 = 0.0;
    for (k, c) in log.iter().enumerate() {
        let tau = pi.motor_torque(&c.state, &c.reference);
        let rel = (tau - c.motor_torque).abs() / c.motor_torque.abs().max(1.0);
        assert!(
            rel <= 1e-9,
            "cycle {k}: observer {} vs PI {tau}",
            c.motor_torque
        );
        worst = worst.max(rel);
    }
    let mut wrong = PiForm::new(L_NOM, L_DOB, 0.0);
    let first = wrong.motor_torque(&log[0].state, &log[0].reference);
    let offset = 1.62 / 100.0 * L_DOB * log[0].error().abs();
    println!(
        "PI form (39) vs observer form: worst relative difference {worst:.2e}, peak |τ_m| {:.2} \
         N·m; with z(0) = 0 the first τ_m is off by {:.3} N·m",
        max_abs(&log, 0.0, 1.0, |c| c.motor_torque),
        (first - log[0].motor_torque).abs()
    );
    assert!(((first - log[0].motor_torque).abs() - offset).abs() < 1e-9);
}

/// Saturation: a step τ_d = 1000 N·m, far beyond what ±100 N·m can hold (τ_j ≤ 100 − 3),
/// for 1 s, then back to τ_d = 20 N·m; a constant load τ_f = −3 N·m acts throughout.
/// Checked on `DampedSeaDob` (Table II gains):
/// - |τ_m| ≤ 100 N·m every cycle and `saturated()` reports every cycle of the first second;
/// - the observer does not wind up: just before the step back, u_dob equals −w =
///   −D_j B⁻¹ τ_f = +185.2 N·m/s to 1 % (the anti-windup feeds the applied input to (34));
/// - after the step back it leaves saturation at once and recovers along the nominal
///   ė + L_nom e = 0: |e| < 0.1 N·m from 0.8 s after the step back on (nominal: 77 e^{−8}
///   ≈ 0.03 N·m), and the last 0.2 s of the run are not saturated.
///
/// For contrast, the PI form (39) clamped without anti-windup ([`PiForm`]), on its own copy
/// of the plant, is still saturated 0.8 s after the step back, with |e| > 10 N·m: its
/// integrator has wound up to z ≈ −800 N·m·s and unwinds at only |e| ≈ 77 N·m·s per second.
/// Measured: u_dob = 185.19 at the step back (−w = 185.19); unsaturated from the first
/// cycle after it; DOB |e| ≤ 0.026 N·m from 0.8 s on; the windup PI still has |e| = 77 N·m
/// at 0.8 s and stays saturated for the whole 1.5 s after the step back.
#[test]
fn saturation_is_bounded_reported_and_does_not_wind_up() {
    let sea = rig_sea("sea_damped.toml");
    let tau_f = -3.0;
    let w = 100.0 / 1.62 * tau_f;
    let switch = 10_000; // 1 s
    let cycles = switch + 15_000; // 1.5 s after the step back
    let profile = move |k: usize| reference(if k < switch { 1000.0 } else { 20.0 }, 0.0, 0.0);
    let mut ctrl = damped_dob(L_NOM, L_DOB);
    let mut rig = LockedRig::new(&sea);
    let mut u_dob_before_switch = 0.0;
    let log = run(
        &mut ctrl,
        &mut rig,
        cycles,
        DT,
        profile,
        |_, _| tau_f,
        |c: &DampedSeaDob, cycle| {
            if (cycle.time / DT).round() as usize == switch - 1 {
                u_dob_before_switch = c.disturbance_estimate()[0];
            }
        },
    );
    let t1 = switch as f64 * DT;
    let peak = max_abs(&log, 0.0, f64::INFINITY, |c| c.motor_torque);
    assert!(peak <= TAU_MAX, "|τ_m| = {peak}");
    assert!(
        log[..switch].iter().all(|c| c.saturated),
        "not saturated throughout"
    );
    assert!(log[cycles - 2000..].iter().all(|c| !c.saturated));
    let first_unsaturated = log[switch..].iter().position(|c| !c.saturated).unwrap();
    let late = max_abs(&log, t1 + 0.8, f64::INFINITY, |c| c.error());
    println!(
        "saturation: peak |τ_m| {peak} N·m, τ_j at the step back {:.2} N·m, u_dob there {:.2} \
         (−w = {:.2}), unsaturated {} cycles after it, |e| from +0.8 s ≤ {late:.4} N·m",
        log[switch].state.joint_torque[0], u_dob_before_switch, -w, first_unsaturated
    );
    assert!((u_dob_before_switch / -w - 1.0).abs() < 0.01);
    assert!(first_unsaturated <= 10, "{first_unsaturated} cycles");
    assert!(late < 0.1, "{late}");

    // The same profile with the windup-prone PI form.
    let mut windup = PiForm::new(L_NOM, L_DOB, 1.0);
    let mut rig = LockedRig::new(&sea);
    let mut still_saturated_at = None;
    let mut error_at = 0.0;
    for k in 0..cycles {
        let s = joint_state(&rig, k, DT);
        let tau = windup.motor_torque(&s, &profile(k));
        if k == switch + 8000 {
            still_saturated_at = Some(tau.abs() >= TAU_MAX);
            error_at = s.joint_torque[0] - 20.0;
        }
        rig.advance(tau, DT, &|_| tau_f);
    }
    println!(
        "windup PI: saturated 0.8 s after the step back: {:?}, |e| there {error_at:.2} N·m, z = {:.1}",
        still_saturated_at,
        windup.integral.unwrap()
    );
    assert_eq!(still_saturated_at, Some(true));
    assert!(error_at.abs() > 10.0);
}

// ---------------------------------------------------------------------------------------
// 5. (20) corrected vs as printed
// ---------------------------------------------------------------------------------------

/// The corrected (20), τ_m = τ_j + B D_j⁻¹ (v − K_j (θ̇ − q̇)) + B q̈, makes the plant's
/// torque rate equal the command: substituted into (13), τ̇_j = K_j δ̇ + D_j B⁻¹ (τ_m − τ_j)
/// − D_j q̈ = v (τ_f = 0). Checked in closed loop (τ_d = 5 + 3 sin(10π t), τ̇_d exact,
/// 0.2 s): at every sample, τ̇_j right after the new τ_m is applied — (13) evaluated by the
/// plant's own dynamics on its state — equals v = u + u_dob, with u = τ̇_d − L_nom e (33)
/// computed here and u_dob = `disturbance_estimate()`, to 1e-9 relative.
///
/// The printed (20), τ_m = K_j D_j⁻¹ v + τ_j − B D_j⁻¹ K_j δ̇ + B q̈, evaluated on the same
/// states, gives τ̇_j = K_j B⁻¹ v instead — a factor K_j/B = 308.6 for Table I — which is
/// checked too; and run in closed loop (observer form with the printed first term, clamped,
/// from equilibrium at τ_j = τ_d(0)) its linear loop is unstable at 10 kHz (loop gain
/// (K_j/B)(L_nom + L_dob) Δt ≈ 31 ≫ 2): it ends up chattering bang-bang between ±100 N·m
/// (asserted: saturated in more than half the cycles, τ_m changing sign in more than a
/// quarter), with an RMS error > 30× that of the corrected law, which never saturates.
/// Measured: largest |τ̇_j − v|/max(1, |v|) = 3e-14; printed τ̇_j/v = K_j/B to 5e-15;
/// RMS error 0.0040 N·m corrected vs 0.35 N·m printed (1904 of 2000 cycles saturated,
/// 1901 sign changes).
#[test]
fn corrected_20_gives_torque_rate_v_and_the_printed_one_does_not() {
    let sea = rig_sea("sea_damped.toml");
    let (k_j, d_j, b) = (500.0, 100.0, 1.62);
    let omega = 10.0 * std::f64::consts::PI;
    let tau_d = move |k: usize| {
        let t = k as f64 * DT;
        reference(
            5.0 + 3.0 * (omega * t).sin(),
            3.0 * omega * (omega * t).cos(),
            0.0,
        )
    };
    let cycles = 2000;
    let template = LockedRig::new(&sea);
    let mut worst: f64 = 0.0;
    let mut ratio_worst: f64 = 0.0;
    let mut ctrl = damped_dob(L_NOM, L_DOB);
    let mut rig = template.clone().at_rest_with_torque(5.0);
    let log = run(
        &mut ctrl,
        &mut rig,
        cycles,
        DT,
        tau_d,
        common::no_friction,
        |c: &DampedSeaDob, cycle| {
            let s = &cycle.state;
            let e = cycle.error();
            let v = cycle.reference.torque_rate[0] - L_NOM * e + c.disturbance_estimate()[0];
            let mut plant = template.clone();
            plant.theta = s.motor_position[0];
            plant.theta_dot = s.motor_velocity[0];
            let rate = plant.torque_rate_with(cycle.motor_torque, 0.0);
            worst = worst.max((rate - v).abs() / v.abs().max(1.0));
            let printed = k_j / d_j * v + s.joint_torque[0] - b / d_j * k_j * s.motor_velocity[0];
            let printed_rate = plant.torque_rate_with(printed, 0.0);
            if v.abs() > 1e-3 {
                ratio_worst = ratio_worst.max((printed_rate / v / (k_j / b) - 1.0).abs());
            }
        },
    );
    assert_unsaturated(&log, "(20) corrected");
    let rms = |log: &[f64]| (log.iter().map(|e| e * e).sum::<f64>() / log.len() as f64).sqrt();
    let corrected_rms = rms(&log.iter().map(Cycle::error).collect::<Vec<_>>());

    // The printed law in closed loop: observer (34)–(35), first term K_j D_j⁻¹ v.
    let mut rig = template.clone().at_rest_with_torque(5.0);
    let mut observer = rig.joint_torque();
    let mut errors = Vec::with_capacity(cycles);
    let (mut saturated, mut flips, mut previous) = (0, 0, 0.0);
    for k in 0..cycles {
        let s = joint_state(&rig, k, DT);
        let r = tau_d(k);
        let e = s.joint_torque[0] - r.torque[0];
        let u = r.torque_rate[0] - L_NOM * e;
        let u_dob = L_DOB * (observer - s.joint_torque[0]);
        observer += DT * u;
        let printed =
            k_j / d_j * (u + u_dob) + s.joint_torque[0] - b / d_j * k_j * s.motor_velocity[0];
        let applied = printed.clamp(-TAU_MAX, TAU_MAX);
        if printed.abs() > TAU_MAX {
            saturated += 1;
        }
        if applied * previous < 0.0 {
            flips += 1;
        }
        previous = applied;
        errors.push(e);
        rig.advance(applied, DT, &|_| 0.0);
    }
    let printed_rms = rms(&errors);
    println!(
        "(20): corrected |τ̇_j − v| ≤ {worst:.2e} (relative); printed τ̇_j/v = K_j/B to {ratio_worst:.1e}; \
         RMS error corrected {corrected_rms:.4} N·m, printed {printed_rms:.2} N·m \
         ({saturated} of {cycles} cycles saturated, τ_m changes sign in {flips})"
    );
    assert!(worst < 1e-9, "{worst}");
    assert!(ratio_worst < 1e-9, "{ratio_worst}");
    assert!(saturated > cycles / 2, "{saturated}");
    assert!(flips > cycles / 4, "{flips}");
    assert!(
        printed_rms > 30.0 * corrected_rms,
        "{printed_rms} vs {corrected_rms}"
    );
}

// ---------------------------------------------------------------------------------------
// 6. Non-finite inputs
// ---------------------------------------------------------------------------------------

fn expect_not_finite(result: Result<f64, ControlError>, signal: &str) {
    match result {
        Err(ControlError::NotFinite {
            signal: s,
            joint,
            value,
        }) => {
            assert_eq!(s, signal);
            assert_eq!(joint, "joint");
            assert!(!value.is_finite());
            let message = ControlError::NotFinite {
                signal: s,
                joint,
                value,
            }
            .to_string();
            assert!(
                message.contains("'joint'") && message.contains(signal),
                "{message}"
            );
        }
        Err(other) => panic!("expected NotFinite({signal}), got {other}"),
        Ok(tau) => panic!("expected NotFinite({signal}), got τ_m = {tau}"),
    }
}

/// A `JointState` with a NaN joint torque (and, for the other inputs, a NaN torque rate or
/// desired torque) is rejected with `ControlError::NotFinite` naming the joint `joint` and
/// the signal, and leaves the controller untouched: its next valid calls give bit-for-bit
/// the results of a twin that never saw the NaN — both after some history and on the very
/// first call (the NaN does not prime the observer). Checked for `DampedSeaDob`,
/// `SeaPdDob` and `StateEstimator` (NaN in a `Measurement`).
#[test]
fn non_finite_input_is_rejected_and_leaves_the_state_untouched() {
    let sea = rig_sea("sea_damped.toml");
    // A short history of states from a closed loop (friction on, sinusoidal reference).
    let omega = 6.0 * std::f64::consts::PI;
    let tau_d = move |k: usize| {
        let t = k as f64 * DT;
        reference(
            3.0 * (omega * t).sin(),
            3.0 * omega * (omega * t).cos(),
            0.0,
        )
    };
    let mut driver = damped_dob(L_NOM, L_DOB);
    let mut rig = LockedRig::new(&sea);
    let log = run(
        &mut driver,
        &mut rig,
        60,
        DT,
        tau_d,
        smooth_friction(1.0, 0.5, 1e-3),
        |_, _| {},
    );
    let poisoned = |c: &Cycle, signal: &str| {
        let mut s = c.state.clone();
        let mut r = c.reference.clone();
        match signal {
            "joint torque" => s.joint_torque[0] = f64::NAN,
            "joint torque rate" => s.joint_torque_rate[0] = f64::INFINITY,
            "desired torque" => r.torque[0] = f64::NAN,
            _ => unreachable!(),
        }
        (s, r)
    };

    fn check<C: TorqueLoop>(
        make: impl Fn() -> C,
        log: &[Cycle],
        bad: &[(JointState, TorqueReference, &str)],
    ) {
        for at in [0, 30] {
            for (s, r, signal) in bad {
                let mut tested = make();
                let mut twin = make();
                for c in &log[..at] {
                    let a = tested.motor_torque(&c.state, &c.reference).unwrap()[0];
                    let b = twin.motor_torque(&c.state, &c.reference).unwrap()[0];
                    assert_eq!(a.to_bits(), b.to_bits());
                }
                expect_not_finite(tested.motor_torque(s, r).map(|t| t[0]), signal);
                for c in &log[at..] {
                    let a = tested.motor_torque(&c.state, &c.reference).unwrap()[0];
                    let b = twin.motor_torque(&c.state, &c.reference).unwrap()[0];
                    assert_eq!(a.to_bits(), b.to_bits(), "after NaN {signal} at cycle {at}");
                    assert_eq!(tested.saturated(), twin.saturated());
                }
            }
        }
    }

    let bad: Vec<_> = ["joint torque", "joint torque rate", "desired torque"]
        .into_iter()
        .map(|signal| {
            let (s, r) = poisoned(&log[30], signal);
            (s, r, signal)
        })
        .collect();
    // The damped loop never reads τ̇_j (no D term), so a glitch there must not stop it: it
    // is checked on the other two signals, and an infinite τ̇_j changes nothing.
    let bad_for_damped: Vec<_> = bad
        .iter()
        .filter(|b| b.2 != "joint torque rate")
        .cloned()
        .collect();
    check(|| damped_dob(L_NOM, L_DOB), &log, &bad_for_damped);
    {
        let (glitch, reference) = poisoned(&log[30], "joint torque rate");
        let mut tested = damped_dob(L_NOM, L_DOB);
        let mut twin = damped_dob(L_NOM, L_DOB);
        for c in &log[..30] {
            tested.motor_torque(&c.state, &c.reference).unwrap();
            twin.motor_torque(&c.state, &c.reference).unwrap();
        }
        let a = tested.motor_torque(&glitch, &reference).unwrap()[0];
        let b = twin
            .motor_torque(&log[30].state, &log[30].reference)
            .unwrap()[0];
        assert_eq!(a.to_bits(), b.to_bits(), "the damped loop ignores τ̇_j");
    }
    check(
        || sea_pd("sea_damped.toml", 10.0, 25.0, 1000.0, DT),
        &log,
        &bad,
    );
    // The damped loop's own signals too: its observer and disturbance estimate.
    let mut tested = damped_dob(L_NOM, L_DOB);
    let mut twin = damped_dob(L_NOM, L_DOB);
    for c in &log[..30] {
        tested.motor_torque(&c.state, &c.reference).unwrap();
        twin.motor_torque(&c.state, &c.reference).unwrap();
    }
    let _ = tested.motor_torque(&bad[0].0, &bad[0].1);
    assert_eq!(tested.observer_state(), twin.observer_state());
    assert_eq!(tested.disturbance_estimate(), twin.disturbance_estimate());

    // The estimator: a NaN joint torque in a Measurement.
    let config = EstimatorConfig::default();
    let mut tested = StateEstimator::new(vec!["joint".into()], config).unwrap();
    let mut twin = StateEstimator::new(vec!["joint".into()], config).unwrap();
    let measurement = |c: &Cycle| {
        let mut m = Measurement::zeros(1);
        m.time = c.time;
        m.motor_position[0] = c.state.motor_position[0];
        m.motor_velocity[0] = c.state.motor_velocity[0];
        m.joint_torque[0] = c.state.joint_torque[0];
        m
    };
    for c in &log[..30] {
        assert_eq!(
            tested.update(&measurement(c)).unwrap(),
            twin.update(&measurement(c)).unwrap()
        );
    }
    let mut m = measurement(&log[30]);
    m.joint_torque[0] = f64::NAN;
    expect_not_finite(tested.update(&m).map(|s| s.joint_torque[0]), "joint torque");
    for c in &log[30..] {
        assert_eq!(
            tested.update(&measurement(c)).unwrap(),
            twin.update(&measurement(c)).unwrap()
        );
    }
}
