//! Issue 13: a long passive run of every published robot (`robots/published/`) with the SEA
//! spec `sea bench` uses by default ([`sea::dynamics::scaled_sea_spec`]) stays bounded,
//! under both integrators of the reduced backend.
//!
//! Before the scaled spec had end stops at the URDF's position limits, `sea bench` on the
//! Panda diverged at t = 46.87 s (39.4 s with the split step): the joints ran through their
//! limits and the prismatic fingers, free on the swinging hand, were flung out (finger 1 at
//! 3.4·10⁵ m and 1.2·10⁵ m/s at 39.35 s, M(q) up to 5·10⁹ against its smallest eigenvalue
//! 1.5·10⁻², until the link-side matrix could no longer be factored). Passive, the fingers
//! were at 180 m after 10 s and 2.3·10⁴ m after 59 s: the run is unbounded without stops
//! whatever the integrator, so the fix is in the spec, and this test is what checks it.

use nalgebra::DVector;
use sea::dynamics::{gravity, scaled_sea_spec, Model, Workspace, SCALED_END_STOP_HZ};
use sea::sim::{Actuation, Integrator, LinkBackend, ReducedLinks, SeaPlant};
use std::f64::consts::TAU;
use std::sync::Arc;

/// Simulated time of each run [s] and the physics step (the default 10 kHz).
const DURATION: f64 = 20.0;
const H: f64 = 1e-4;

/// The start pose: each joint with finite limits at 30 % of its range from the lower limit
/// (away from equilibrium: the robot falls and swings), any other at 0.5 rad.
fn start_pose(model: &Model) -> DVector<f64> {
    DVector::from_iterator(
        model.nv(),
        model.joints().iter().map(|j| {
            let (lower, upper) = (j.limits.lower, j.limits.upper);
            if lower.is_finite() && upper.is_finite() && lower < upper {
                lower + 0.3 * (upper - lower)
            } else {
                0.5
            }
        }),
    )
}

/// The largest distance beyond a position limit and the largest link speed over the first
/// and over the second half of a passive run of `urdf` (zero motor torque, springs
/// preloaded to g(q₀), from rest).
fn passive_run(urdf: &str, integrator: Integrator) -> (f64, [f64; 2]) {
    let model = Arc::new(Model::from_urdf_file(urdf).unwrap());
    let n = model.nv();
    let q0 = start_pose(&model);
    let names: Vec<&str> = model.joint_names().collect();
    let sea = scaled_sea_spec(&model, std::slice::from_ref(&q0))
        .unwrap()
        .resolve(&names)
        .unwrap();
    let links = ReducedLinks::new(model.clone(), &sea).unwrap();
    let mut plant = SeaPlant::new(sea, links, Actuation::Sea).unwrap();
    plant.set_integrator(integrator).unwrap();
    let preload = gravity(&model, &mut Workspace::new(&model), &q0)
        .unwrap()
        .clone();
    plant.set_state(&q0, &DVector::zeros(n), &preload).unwrap();
    let zero = DVector::zeros(n);
    let (mut beyond, mut speed) = (0.0f64, [0.0f64; 2]);
    let steps = (DURATION / H).round() as usize;
    for k in 0..steps {
        if let Err(e) = plant.step(&zero, None, H) {
            panic!("{urdf}, {integrator:?}: step {k}: {e}");
        }
        let (q, v) = (plant.links().position(), plant.links().velocity());
        let half = usize::from(2 * k >= steps);
        speed[half] = speed[half].max(v.amax());
        for (x, j) in q.iter().zip(model.joints()) {
            beyond = beyond.max(j.limits.lower - x).max(x - j.limits.upper);
        }
    }
    (beyond, speed)
}

/// Every published robot, both integrators, 20 s passive at the default step: no step
/// fails; the largest link speed over the second 10 s is at most that over the first
/// (1 % slack; a passive robot whose only dissipation is its SEA dampers cannot gain
/// energy, and a continuous joint that keeps spinning keeps its speed); and no joint gets
/// further beyond a position limit than twice the distance in which the stop stops the
/// fastest link of the run, 2 v_max/ω_s (ω_s = 2π · 100 Hz: the stop is critically damped
/// on the link inertia, so it stops a link at v within about v/ω_s). Without the stops the
/// Panda fails both at once: its finger's speed grew from 41 to 835 m/s between 10 and 59 s
/// while it left its 0.04 m range by kilometres. Measured: printed per robot (the fastest
/// links, 50–66 rad/s, are the Kinova's continuous joints; the deepest excursion, 0.036,
/// is the G1's).
#[test]
fn every_published_robot_stays_bounded_in_a_long_passive_run() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/published");
    let mut urdfs: Vec<String> = std::fs::read_dir(root)
        .unwrap()
        .map(|entry| entry.unwrap().path())
        .filter(|path| path.is_dir())
        .flat_map(|dir| std::fs::read_dir(dir).unwrap())
        .map(|f| f.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "urdf"))
        .map(|p| p.display().to_string())
        .collect();
    urdfs.sort();
    assert_eq!(urdfs.len(), 8, "{urdfs:?}");
    let results: Vec<_> = std::thread::scope(|s| {
        let handles: Vec<_> = urdfs
            .iter()
            .flat_map(|urdf| {
                [Integrator::ImplicitMidpoint, Integrator::SplitEuler]
                    .map(|integrator| (urdf, integrator))
            })
            .map(|(urdf, integrator)| {
                s.spawn(move || (urdf, integrator, passive_run(urdf, integrator)))
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (urdf, integrator, (beyond, speed)) in results {
        eprintln!(
            "{urdf}, {integrator:?}: {DURATION} s passive: largest excursion beyond a limit \
             {beyond:.2e}, largest link speed {:.2} (first half), {:.2} (second half)",
            speed[0], speed[1]
        );
        assert!(
            speed[1] <= 1.01 * speed[0],
            "{urdf}, {integrator:?}: link speed grew from {} to {}",
            speed[0],
            speed[1]
        );
        let stopping = speed[0].max(speed[1]) / (TAU * SCALED_END_STOP_HZ);
        assert!(
            beyond <= 2.0 * stopping,
            "{urdf}, {integrator:?}: {beyond} beyond a limit (stopping distance {stopping})"
        );
    }
}
