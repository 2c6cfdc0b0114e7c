//! A user-written controller in the simulator, built in code without a scenario file:
//! `cargo run --release --example custom_controller -- --out DIR`.
//!
//! The law is a motor-side PD position controller with gravity feed-forward, the textbook
//! alternative to the paper's torque loops: τ_m = g(q_d) + K_p (θ_d − θ) − K_d θ̇ with
//! θ_d = q_d + K_j⁻¹ g(q_d) (the motor position that holds the link at q_d against
//! gravity through the spring). It implements [`Controller`], records its own channel
//! (`motor_position_error[joint]`, rad), and runs on the iiwa14 with the damped SEAs of
//! `robots/iiwa14/sea_damped.toml`:
//!
//! 1. [`Simulation::builder`] with the reduced backend, the default sensors and rates, the
//!    arm started at rest 0.2 rad away from the target;
//! 2. step-wise: [`Simulation::run_until`] to 0.5 s into a [`Recording`] in memory, to print
//!    how far the links are after half a second;
//! 3. then the rest of the run streamed to `DIR/run.csv` ([`CsvFile`]) and the metrics
//!    ([`MetricsSink`]), written through [`OutputDir`].

use clap::Parser;
use nalgebra::DVector;
use sea::control::{ControlError, Measurement};
use sea::dynamics::{gravity, Model, SeaSpec, Workspace};
use sea::runs::{CsvFile, MetricsSink, OutputDir};
use sea::sim::{
    Backend, Channel, Controller, CustomChannel, InitialJointTorque, JointSignal, Recording,
    RowSink, Simulation,
};
use std::error::Error;
use std::ops::ControlFlow;
use std::path::PathBuf;
use std::sync::Arc;

/// Motor-side PD with gravity feed-forward, holding the links at `target`.
struct MotorPd {
    /// θ_d = q_d + K_j⁻¹ g(q_d).
    motor_target: DVector<f64>,
    /// g(q_d).
    feed_forward: DVector<f64>,
    stiffness: f64,
    damping: f64,
    joints: Vec<String>,
    torque: DVector<f64>,
    error: DVector<f64>,
}

impl Controller for MotorPd {
    fn motor_torque(&mut self, m: &Measurement) -> Result<&DVector<f64>, ControlError> {
        for i in 0..self.torque.len() {
            self.error[i] = self.motor_target[i] - m.motor_position[i];
            self.torque[i] = self.feed_forward[i] + self.stiffness * self.error[i]
                - self.damping * m.motor_velocity[i];
        }
        Ok(&self.torque)
    }

    /// τ_d: the spring torque that holds the target, g(q_d).
    fn desired_torque(&self) -> Option<&DVector<f64>> {
        Some(&self.feed_forward)
    }

    fn custom_channels(&self) -> Vec<CustomChannel> {
        self.joints
            .iter()
            .map(|j| CustomChannel::new(format!("motor_position_error[{j}]"), "rad"))
            .collect()
    }

    fn record(&self, values: &mut [f64]) {
        values.copy_from_slice(self.error.as_slice());
    }
}

#[derive(Parser)]
#[command(about = "A user-written controller on the iiwa14, built with Simulation::builder")]
struct Args {
    /// Output directory (created if missing).
    #[arg(long)]
    out: PathBuf,
}

fn main() -> Result<(), Box<dyn Error>> {
    let args = Args::parse();
    let out = OutputDir::open(&args.out)?;
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/iiwa14");
    let model = Arc::new(Model::from_urdf_file(format!("{root}/iiwa14.urdf"))?);
    let names: Vec<&str> = model.joint_names().collect();
    let n = names.len();
    let sea = SeaSpec::from_file(format!("{root}/sea_damped.toml").as_ref())?.resolve(&names)?;
    let target = DVector::from_vec(vec![0.0, 0.4, 0.0, -1.6, 0.0, 1.15, 0.0]);
    let g = gravity(&model, &mut Workspace::new(&model), &target)?.clone();
    let stiffness_inverse = sea.stiffness_inverse()?;
    let controller = MotorPd {
        motor_target: &target + &stiffness_inverse * &g,
        feed_forward: g,
        stiffness: 2000.0,
        damping: 40.0,
        joints: names.iter().map(|s| s.to_string()).collect(),
        torque: DVector::zeros(n),
        error: DVector::zeros(n),
    };
    let start = target.add_scalar(0.2);
    let mut simulation = Simulation::builder(model, sea)
        .backend(Backend::default())
        .initial_state(start, DVector::zeros(n))
        .initial_joint_torque(InitialJointTorque::Gravity)
        .duration(2.0)
        .controller(controller)
        .build()?;

    // Step-wise: the first half second in memory.
    let mut first = Recording::new(simulation.channels().clone(), 501);
    simulation.run_until(0.5, &mut first)?;
    let q_error = |r: &Recording| -> Result<f64, Box<dyn Error>> {
        let mut worst = 0.0f64;
        for (j, q_d) in target.iter().enumerate() {
            let q = r.get(Channel::Joint(JointSignal::LinkPosition, j))?;
            worst = worst.max((q[q.len() - 1] - q_d).abs());
        }
        Ok(worst)
    };
    println!(
        "after {} s the largest link error is {:.4} rad",
        first.time()[first.len() - 1],
        q_error(&first)?
    );

    // The rest streamed to disk with its metrics.
    let mut csv = CsvFile::create(out.file("run.csv")?)?;
    let mut metrics = MetricsSink::new(simulation.rates().control_hz)?;
    let result = {
        let mut sinks: [&mut dyn RowSink; 2] = [&mut csv, &mut metrics];
        simulation.run_into(&mut sinks, |_| ControlFlow::Continue(()))
    };
    csv.finish()?;
    let metrics = metrics.finish(result.is_ok());
    out.write_json("metrics.json", &metrics)?;
    for path in out.commit()? {
        println!("wrote {}", path.display());
    }
    result?;
    println!(
        "τ_j − g(q_d) from t = 0.5 s to {} s: RMS {:.3} N·m",
        metrics.duration, metrics.torque_rms_error
    );
    Ok(())
}
