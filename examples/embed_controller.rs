//! Embedding the controller in a robot stack, without the simulator:
//! `cargo run --release --example embed_controller`.
//!
//! Set-up (allocates, once): the model from the URDF, the SEA spec, the state estimator,
//! the outer loop (Cartesian compliance of the probe) and the damped-SEA torque loop (20)
//! corrected, (21), put together as a [`ControlCycle`]. Then, once per 1 kHz cycle: read the
//! driver's measurement into a preallocated [`Measurement`], call
//! [`ControlCycle::step`], send the motor torques. The loop allocates nothing, which this
//! example checks with the workspace's counting allocator.
//!
//! The driver here is a mock: the arm stands still at q₀ with the springs preloaded by
//! gravity, so the commands must settle at g(q₀) on the link side.

use nalgebra::{DVector, Vector6};
use sea::control::{
    CartesianCompliance, CartesianComplianceConfig, ControlCycle, DampedSeaDob, DampedSeaDobGains,
    EstimatorConfig, LinkMotionCompensation, Measurement, StateEstimator,
};
use sea::dynamics::{frame_placements, gravity, Model, SeaSpec, Workspace};
use std::error::Error;
use std::sync::Arc;

#[global_allocator]
static GLOBAL: sea_test_support::CountingAllocator = sea_test_support::CountingAllocator;

/// What a real driver would be: encoders, torque sensors and motor amplifiers.
struct MockDriver {
    q: DVector<f64>,
    theta: DVector<f64>,
    torque: DVector<f64>,
    cycle: u64,
    sent: DVector<f64>,
}

impl MockDriver {
    /// Fills `m` in place (no allocation): time, encoders, velocities, torque sensors.
    fn read(&mut self, m: &mut Measurement, period: f64) {
        m.time = self.cycle as f64 * period;
        m.link_position.copy_from(&self.q);
        m.motor_position.copy_from(&self.theta);
        m.link_velocity.fill(0.0);
        m.motor_velocity.fill(0.0);
        m.joint_torque.copy_from(&self.torque);
    }

    /// Sends τ_m to the amplifiers (here: keeps it).
    fn write(&mut self, motor_torque: &DVector<f64>) {
        self.sent.copy_from(motor_torque);
        self.cycle += 1;
    }
}

fn main() -> Result<(), Box<dyn Error>> {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/iiwa14");
    let period = 1e-3;
    // --- set-up: everything that allocates ---
    let model = Arc::new(Model::from_urdf_file(format!("{root}/iiwa14.urdf"))?);
    let names: Vec<&str> = model.joint_names().collect();
    let n = names.len();
    let sea = SeaSpec::from_file(format!("{root}/sea_damped.toml").as_ref())?.resolve(&names)?;
    let estimator = StateEstimator::with_model(model.clone(), EstimatorConfig::default())?;
    let q0 = DVector::from_column_slice(&[0.0, 0.4, 0.0, -1.6, 0.0, 1.15, 0.0]);
    let frame = "tool";
    let mut ws = Workspace::new(&model);
    frame_placements(&model, &mut ws, &q0)?;
    let hold = *ws.frame_placement(model.frame_index(frame).ok_or("no tool frame")?);
    let compliance = CartesianCompliance::new(
        model.clone(),
        frame,
        CartesianComplianceConfig::diagonal(
            n,
            Vector6::new(800.0, 800.0, 800.0, 20.0, 20.0, 20.0),
            Vector6::new(60.0, 60.0, 60.0, 0.5, 0.5, 0.5),
        ),
        hold,
    )?;
    let dob = DampedSeaDob::new(
        &sea,
        DampedSeaDobGains::uniform(n, 10.0, 1000.0), // L_nom, L_dob: Table II
        LinkMotionCompensation::Numeric,
        period,
    )?;
    let mut controller = ControlCycle::new(estimator, compliance, dob);
    let g = gravity(&model, &mut ws, &q0)?.clone();
    let k = sea.stiffness();
    let mut driver = MockDriver {
        theta: &q0 + k.clone().lu().solve(&g).ok_or("K_j singular")?, // springs hold g(q₀)
        q: q0,
        torque: g.clone(),
        cycle: 0,
        sent: DVector::zeros(n),
    };
    let mut measurement = Measurement::zeros(n);

    // --- the real-time loop: no allocation from here on ---
    let mut result = Ok(());
    let allocations = sea_test_support::allocations_in(|| {
        for _ in 0..1000 {
            driver.read(&mut measurement, period);
            match controller.step(&measurement) {
                Ok(tau_m) => driver.write(tau_m),
                Err(e) => {
                    result = Err(e); // a real stack would switch to a safe stop here
                    return;
                }
            }
        }
    });
    result?;
    println!("1000 cycles, {allocations} heap allocations in the loop");
    println!("τ_m after 1 s = {:.3?}", driver.sent.as_slice());
    println!("g(q₀)         = {:.3?}", g.as_slice());
    assert_eq!(allocations, 0, "the control loop allocated");
    Ok(())
}
