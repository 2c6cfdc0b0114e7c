//! Timing of sea's hot paths the way the reference tools time theirs, so that the two can be
//! compared in one run (`sea bench`, `tools/bench-vs-pinocchio.sh`): the rigid-body
//! algorithms ([`time_dynamics`], the protocol of `tools/pinocchio-bench/bench.cpp`), one
//! whole control cycle ([`time_control_cycle`]), one physics step of the SEA plant, free or
//! falling onto a table ([`time_plant_step`], [`ContactCase`]), and the floating-base robot
//! standing on the ground ([`StandingCase`]).
//!
//! The protocol: [`STATES`] pseudo-random states with every entry in [−1, 1], cycled;
//! [`BATCHES`] batches of `iters` calls; the median batch's mean time per call, in
//! nanoseconds ([`median_ns`]). Timings are measurements on a shared machine: compare them
//! only as ratios to a reference measured in the same run.

mod control;
mod dynamics;
mod plant;
mod standing;

pub use control::{
    control_frame, default_sea_spec, time_control_cycle, within_limits, BenchOuterLoop,
    CONTROL_PERIOD,
};
pub use dynamics::{time_dynamics, DynamicsTimings};
pub use plant::{
    time_plant_step, ContactCase, PlantScheme, PlantTiming, PHYSICS_STEP, TABLE_DEPTH,
    TABLE_HALF_WIDTH,
};
pub use standing::{
    Stand, StandingCase, HOLD_STIFFNESS_PER_SPRING, REST_SPEED, SETTLE_ROUND, SETTLE_ROUNDS,
};

use nalgebra::DVector;
use rand::{rngs::SmallRng, Rng, SeedableRng};
use std::time::Instant;

/// Number of distinct states cycled through.
pub const STATES: usize = 64;
/// Number of timed batches; the median is reported.
pub const BATCHES: usize = 25;

/// Median over [`BATCHES`] batches of the mean time per call of `f(i)`, i = 0..iters, in ns.
pub fn median_ns(iters: usize, mut f: impl FnMut(usize)) -> f64 {
    let iters = iters.max(1);
    let mut batches = [0.0; BATCHES];
    for batch in batches.iter_mut() {
        let start = Instant::now();
        for i in 0..iters {
            f(i);
        }
        *batch = start.elapsed().as_secs_f64() * 1e9 / iters as f64;
    }
    batches.sort_by(f64::total_cmp);
    batches[BATCHES / 2]
}

/// [`STATES`] random vectors of length `n`, entries uniform in [−1, 1], from a fixed seed.
pub fn random_states(n: usize, seed: u64) -> Vec<DVector<f64>> {
    let mut rng = SmallRng::seed_from_u64(seed);
    (0..STATES)
        .map(|_| DVector::from_fn(n, |_, _| rng.random_range(-1.0..=1.0)))
        .collect()
}
