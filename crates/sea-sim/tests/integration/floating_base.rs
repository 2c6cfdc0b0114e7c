//! A free-flying base (a model loaded with a free-flyer root) on the reduced backend
//! ([`ReducedLinks`]) and on the rapier backend ([`RapierLinks`], a multibody with a free
//! root), on ANYmal C (robots/published/anymal_c, 52.13 kg, 12 SEA joints): momentum and
//! energy of a robot in free space (both backends), the free-fall parabola, the weight
//! carried by the feet of a standing robot, a unit quaternion, no allocation per step, the
//! two backends on the same drop, the scenario key `[robot] base = "floating"` and its
//! errors.

use nalgebra::{DVector, UnitQuaternion, Vector3};
use sea_control::{ControlError, Measurement};
use sea_dynamics::{mass_matrix, LoadOptions, Model, SeaJoints, SeaSpec, Workspace};
use sea_runs::Scenario;
use sea_sim::{
    Actuation, Backend, BaseState, ContactLaw, Controller, InitialJointTorque, LinkBackend,
    Obstacle, RapierLinks, RapierOptions, ReducedLinks, SeaPlant, SimError, Simulation,
};
use sea_test_support::allocations_in;
use std::path::PathBuf;
use std::sync::Arc;

const G: f64 = 9.81;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn urdf() -> PathBuf {
    repo().join("robots/published/anymal_c/anymal_c.urdf")
}

/// ANYmal C with a free-flyer root and gravity `gravity`.
fn anymal(gravity: Vector3<f64>) -> Arc<Model> {
    let model = Model::from_urdf_file_with(urdf(), LoadOptions::floating()).unwrap();
    Arc::new(model.with_gravity(gravity))
}

/// A conservative SEA in every joint: spring, motor inertia, nothing that dissipates (no
/// damper, friction, link damping or end stops).
fn lossless_sea(model: &Model) -> SeaJoints {
    let spec = SeaSpec::from_toml_str(
        "[defaults]\nstiffness = 200.0\ndamping = 0.0\nmotor_inertia = 0.25\n\
         motor_torque_limit = 80.0\n",
    )
    .unwrap();
    let names: Vec<&str> = model.joint_names().collect();
    spec.resolve(&names).unwrap()
}

/// The robot's SEA spec of the example (robots/anymal_c/sea_damped.toml).
fn damped_sea(model: &Model) -> SeaJoints {
    let spec = SeaSpec::from_file(&repo().join("robots/anymal_c/sea_damped.toml")).unwrap();
    let names: Vec<&str> = model.joint_names().collect();
    spec.resolve(&names).unwrap()
}

/// The standing posture, by joint name: hips 0, front thighs +0.4 and hind thighs −0.4 rad,
/// front knees −0.8 and hind knees +0.8 rad (knees towards the body's centre). Feet at
/// z = −0.5395 m in the base frame (Pinocchio), the foot spheres' lowest points at
/// −0.547 m.
fn standing_pose(model: &Model) -> DVector<f64> {
    DVector::from_iterator(
        model.joints().len(),
        model.joint_names().map(|name| {
            let front = name.starts_with("LF") || name.starts_with("RF");
            let sign = if front { 1.0 } else { -1.0 };
            match &name[3..] {
                "HFE" => 0.4 * sign,
                "KFE" => -0.8 * sign,
                _ => 0.0,
            }
        }),
    )
}

/// The world-frame spatial momentum of the whole robot (linear, angular about the world
/// origin): the base rows of M(q) v are its linear and angular momentum about the base
/// origin in base coordinates (the free-flyer's motion axes are the base frame's).
fn momentum(
    model: &Model,
    ws: &mut Workspace,
    q: &DVector<f64>,
    v: &DVector<f64>,
) -> [Vector3<f64>; 2] {
    let m = mass_matrix(model, ws, q).unwrap().clone();
    let h = m.rows(0, 6) * v;
    let rotation =
        UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[6], q[3], q[4], q[5]));
    let linear = rotation * Vector3::new(h[0], h[1], h[2]);
    let angular = rotation * Vector3::new(h[3], h[4], h[5]);
    let p = Vector3::new(q[0], q[1], q[2]);
    [linear, angular + p.cross(&linear)]
}

/// The whole configuration and velocity (sea-dynamics' free-flyer layout, the joints
/// after the base) of a floating-base backend, from its trait accessors.
fn coordinates(links: &dyn LinkBackend) -> (DVector<f64>, DVector<f64>) {
    let base = links.base().expect("a floating base");
    let n = links.dof();
    let (mut q, mut v) = (DVector::zeros(7 + n), DVector::zeros(6 + n));
    let r = base.orientation;
    q.rows_mut(0, 3).copy_from(&base.position);
    q.rows_mut(3, 4).copy_from(&r.as_ref().coords);
    q.rows_mut(7, n).copy_from(links.position());
    v.rows_mut(0, 3)
        .copy_from(&(r.inverse() * base.linear_velocity));
    v.rows_mut(3, 3)
        .copy_from(&(r.inverse() * base.angular_velocity));
    v.rows_mut(6, n).copy_from(links.velocity());
    (q, v)
}

/// Kinetic energy of links and motors plus the springs' energy.
fn energy<L: LinkBackend>(plant: &SeaPlant<L>, model: &Model, ws: &mut Workspace) -> f64 {
    let (q, v) = coordinates(plant.links());
    let m = mass_matrix(model, ws, &q).unwrap().clone();
    let sea = plant.sea();
    let e = plant.motor_position() - plant.links().position();
    let w = plant.motor_velocity();
    0.5 * (v.dot(&(&m * &v)) + e.dot(&(sea.stiffness() * &e)) + w.dot(&(sea.motor_inertia() * w)))
}

/// ANYmal C without gravity, with the lossless SEAs, on `backend`.
fn weightless(backend: Backend) -> (Arc<Model>, SeaJoints, Box<dyn LinkBackend + Send>) {
    let model = anymal(Vector3::zeros());
    let sea = lossless_sea(&model);
    let links: Box<dyn LinkBackend + Send> = match backend {
        Backend::Reduced(_) => Box::new(ReducedLinks::new(model.clone(), &sea).unwrap()),
        Backend::Rapier(options) => {
            Box::new(RapierLinks::with_obstacles(model.clone(), &sea, &[], options, &[]).unwrap())
        }
        other => panic!("a backend this test does not know: {other:?}"),
    };
    (model, sea, links)
}

/// The largest relative drifts over 0.3 s of free space at step `h` on `backend`: linear
/// momentum, angular momentum, energy; the largest |quaternion| − 1; how far the joints
/// moved.
fn free_space_drifts(backend: Backend, h: f64) -> [f64; 5] {
    let (model, sea, mut links) = weightless(backend);
    links
        .set_base(&BaseState {
            position: Vector3::new(0.1, -0.2, 1.0),
            orientation: UnitQuaternion::from_euler_angles(0.2, -0.1, 0.5),
            linear_velocity: Vector3::new(0.3, -0.1, 0.5),
            angular_velocity: Vector3::new(1.0, -2.0, 3.0),
        })
        .unwrap();
    let mut plant = SeaPlant::new(sea, links, Actuation::Sea).unwrap();
    let n = 12;
    let q0 = standing_pose(&model);
    let qd0 = DVector::from_fn(n, |i, _| 0.5 * (i as f64 - 5.5) / 6.0);
    let preload = DVector::from_fn(n, |i, _| if i % 2 == 0 { 8.0 } else { -5.0 });
    plant.set_state(&q0, &qd0, &preload).unwrap();
    let mut ws = Workspace::new(&model);
    let at = |plant: &SeaPlant<_>, ws: &mut Workspace| {
        let (q, v) = coordinates(plant.links());
        momentum(&model, ws, &q, &v)
    };
    let [l0, a0] = at(&plant, &mut ws);
    assert!(l0.norm() > 10.0 && a0.norm() > 1.0, "{l0} {a0}");
    let e0 = energy(&plant, &model, &mut ws);
    let zero = DVector::zeros(n);
    let steps = (0.3 / h).round() as usize;
    let mut worst = [0.0f64; 5];
    for step in 0..steps {
        plant.step(&zero, None, h).unwrap();
        if (step + 1) % (steps / 30) == 0 {
            let [l, a] = at(&plant, &mut ws);
            worst[0] = worst[0].max((l - l0).norm() / l0.norm());
            worst[1] = worst[1].max((a - a0).norm() / a0.norm());
            worst[2] = worst[2].max((energy(&plant, &model, &mut ws) - e0).abs() / e0);
        }
        let quaternion = plant.links().base().unwrap().orientation.as_ref().norm();
        worst[3] = worst[3].max((quaternion - 1.0).abs());
    }
    worst[4] = (plant.links().position() - &q0).amax();
    worst
}

/// The same free space on the rapier backend, a multibody with a free root. Its step is
/// first order (implicit Euler in the velocities, the SEA springs implicit too), so the
/// drifts are the step's first-order error, which dissipates energy: measured over 0.3 s at
/// h = 1e-4 s, 6.1e-5 relative in linear and 1.1e-4 in angular momentum, 4.6e-3 in energy,
/// each falling by 1.8–2.0 when h is halved (required: by more than 1.7, bounds 3e-4, 3e-4
/// and 1e-2). This checks the free root's centre-of-mass frame ([`RapierLinks`] moves the
/// root's rigid-body frame to the base's centre of mass): with the base frame itself as the
/// root's frame, rapier turns the base about the wrong point and the momenta are off by
/// 11 % and 17 %, whatever the step.
#[test]
fn rapier_free_space_keeps_momentum_and_energy() {
    check_free_space(
        Backend::Rapier(RapierOptions::default()),
        [3e-4, 3e-4, 1e-2],
        1.7,
    );
}

/// Without gravity or contacts, with preloaded springs, moving joints and a tumbling base,
/// the only forces are the joint torques, which act between the bodies: the robot's
/// spatial momentum (world frame) must stay what it was, and the energy of links, motors
/// and springs, which nothing dissipates. The midpoint step takes M at a predicted
/// midpoint, so both hold to the step's accuracy, not to round-off: measured over 0.3 s at
/// h = 1e-4 s, 1.2e-6 relative in linear and 6.4e-7 in angular momentum and 2.6e-7 in
/// energy (bounds 1e-5), each falling by 4.0 when h is halved: the integrator's second-order
/// error, not a leak (required: by more than 3). The quaternion stays unit to 1e-12,
/// and the joints do move (by more than 0.05 rad): this is not a rigid body.
#[test]
fn free_space_keeps_momentum_and_energy() {
    check_free_space(Backend::Reduced(ContactLaw::default()), [1e-5; 3], 3.0);
}

/// The free-space drifts on `backend` at h = 1e-4 s below `bounds` (linear momentum,
/// angular momentum, energy), each falling by more than `fall` when h is halved; the
/// quaternion unit to 1e-12 and the joints moved by more than 0.05 rad.
fn check_free_space(backend: Backend, bounds: [f64; 3], fall: f64) {
    let coarse = free_space_drifts(backend.clone(), 1e-4);
    let fine = free_space_drifts(backend, 5e-5);
    println!("h = 1e-4: {coarse:?}; h = 5e-5: {fine:?} (linear, angular, energy, |quaternion| − 1, joints moved)");
    for (k, what) in ["linear momentum", "angular momentum", "energy"]
        .iter()
        .enumerate()
    {
        assert!(coarse[k] < bounds[k], "{what} drift {:e}", coarse[k]);
        assert!(
            coarse[k] > fall * fine[k],
            "{what} drift falls by less than {fall} when h halves: {coarse:?} {fine:?}"
        );
    }
    assert!(coarse[3] < 1e-12 && fine[3] < 1e-12, "quaternion norm off");
    assert!(coarse[4] > 0.05, "joints moved by {}", coarse[4]);
}

/// Dropped in gravity with undeflected springs and every joint at rest, the robot falls
/// as one body: in uniform gravity nothing deforms it, so the joints stay put and the base
/// follows p(t) = p₀ + v₀ t + ½ g t² with its orientation unchanged. The midpoint rule
/// integrates a constant acceleration exactly, so the bound is round-off: 1e-9 m over
/// 0.5 s (measured below 1e-12 m), on a base turned by 30° about a tilted axis.
#[test]
fn free_fall_follows_the_parabola() {
    let model = anymal(Vector3::new(0.0, 0.0, -G));
    let sea = damped_sea(&model);
    let orientation = UnitQuaternion::from_euler_angles(0.3, 0.2, -0.4);
    let start = BaseState {
        position: Vector3::new(0.0, 0.0, 2.0),
        orientation,
        linear_velocity: Vector3::new(0.5, -0.2, 1.5),
        angular_velocity: Vector3::zeros(),
    };
    let mut simulation = Simulation::builder(model.clone(), sea)
        .initial_state(standing_pose(&model), DVector::zeros(12))
        .initial_base(start)
        .initial_joint_torque(InitialJointTorque::Zero)
        .duration(0.5)
        .controller(
            sea_sim::OpenLoop::new(vec![sea_sim::Signal::Constant { value: 0.0 }; 12]).unwrap(),
        )
        .build()
        .unwrap();
    let outcome = simulation.run(|_| {});
    assert!(outcome.error.is_none(), "{:?}", outcome.error);
    let r = &outcome.recording;
    let t = r.time();
    let (x, y, z) = (
        r.column("base_position[x]").unwrap(),
        r.column("base_position[y]").unwrap(),
        r.column("base_position[z]").unwrap(),
    );
    let mut worst: f64 = 0.0;
    for k in 0..t.len() {
        let expected = start.position
            + start.linear_velocity * t[k]
            + Vector3::new(0.0, 0.0, -0.5 * G * t[k] * t[k]);
        worst = worst.max((Vector3::new(x[k], y[k], z[k]) - expected).norm());
    }
    let base = simulation.plant().links().base().unwrap();
    let joints = (simulation.plant().links().position() - standing_pose(&model)).amax();
    println!("parabola error {worst:.2e} m, joints moved {joints:.2e} rad");
    assert!(worst < 1e-9, "base off the parabola by {worst} m");
    assert!(base.orientation.angle_to(&orientation) < 1e-9);
    assert!(joints < 1e-9, "joints moved by {joints} rad");
    let vz = r.column("base_velocity[z]").unwrap();
    assert!((vz[t.len() - 1] - (1.5 - G * 0.5)).abs() < 1e-9);
}

/// Holds the joints at a posture with a PD law, τ_m = K (q_d − q) − D q̇.
struct Hold {
    target: DVector<f64>,
    stiffness: f64,
    damping: f64,
    torque: DVector<f64>,
}

impl Controller for Hold {
    fn motor_torque(&mut self, m: &Measurement) -> Result<&DVector<f64>, ControlError> {
        for i in 0..self.torque.len() {
            self.torque[i] = self.stiffness * (self.target[i] - m.link_position[i])
                - self.damping * m.link_velocity[i];
        }
        Ok(&self.torque)
    }
}

/// ANYmal C on `backend` above the ground, level and at rest with its base at `height`
/// [m] (0.547 m puts the lowest foot point on the ground), its joints held at the
/// standing posture by a link PD at the control rate (ideal torque source).
fn held_above_ground(backend: Backend, height: f64) -> Simulation {
    let model = anymal(Vector3::new(0.0, 0.0, -G));
    let sea = damped_sea(&model);
    Simulation::builder(model.clone(), sea)
        .backend(backend)
        .obstacles(vec![ground()])
        .actuation(Actuation::IdealTorque)
        .initial_state(standing_pose(&model), DVector::zeros(12))
        .initial_base(BaseState::at_rest(
            Vector3::new(0.0, 0.0, height),
            UnitQuaternion::identity(),
        ))
        .controller(Hold {
            target: standing_pose(&model),
            stiffness: 400.0,
            damping: 10.0,
            torque: DVector::zeros(12),
        })
        .build()
        .unwrap()
}

fn ground() -> Obstacle {
    Obstacle::Plane {
        name: "ground".into(),
        normal: Vector3::z(),
        offset: 0.0,
    }
}

/// ANYmal C set down 5 mm above the ground, its joints held (ideal torque source) at the
/// standing posture: once it has settled (1 s), the robot is at rest, so the ground carries
/// exactly its weight. The contact forces summed over the feet, taken each cycle over the
/// last 0.1 s, must carry m g = 511.443 N vertically to 1e-4 relative (measured 511.439 N,
/// 1e-5), and only the four feet touch. The horizontal sum is the trunk's m ẍ while the
/// splayed feet still creep in the stiction band of the friction law (measured 0.1 N);
/// bound 1e-3 m g. Then the same standing step, with four contact points, must not
/// allocate.
#[test]
fn standing_robot_carries_its_weight_on_its_feet() {
    let weight = anymal(Vector3::new(0.0, 0.0, -G)).total_mass() * G;
    let mut simulation = held_above_ground(Backend::Reduced(ContactLaw::default()), 0.552);
    simulation.run_until(1.0, &mut ()).unwrap();
    let mut sum = Vector3::zeros();
    let cycles = 100;
    for _ in 0..cycles {
        simulation.step().unwrap();
        let contacts = simulation.contacts();
        let mut feet: Vec<&str> = contacts.iter().map(|c| c.link.as_str()).collect();
        feet.sort();
        assert_eq!(feet, ["LF_SHANK", "LH_SHANK", "RF_SHANK", "RH_SHANK"]);
        sum += contacts.iter().map(|c| c.force).sum::<Vector3<f64>>();
    }
    sum /= cycles as f64;
    let base = simulation.plant().links().base().unwrap();
    println!(
        "mean contact force {sum:?} N for m g = {weight:.3} N; base at {:?}",
        base.position
    );
    assert!((sum.z - weight).abs() < 1e-4 * weight, "{sum} vs {weight}");
    assert!(sum.xy().norm() < 1e-3 * weight, "{sum}");
    assert!(base.linear_velocity.norm() < 1e-3);
    let allocations = allocations_in(|| {
        for _ in 0..10 {
            simulation.step().unwrap();
        }
    });
    assert_eq!(
        allocations, 0,
        "standing cycles allocated {allocations} times"
    );
}

/// The scenario key: `[robot] base = "floating"` with the base's initial pose and twist
/// builds a floating-base simulation that records the base (a short free fall: the base
/// height after 0.1 s is z₀ + v₀ t − ½ g t² on the reduced backend, ½ g h t lower on
/// rapier's); base keys with a fixed base are errors naming the key.
#[test]
fn scenario_key_base_floating() {
    let text = |base: &str, backend: &str, extra: &str| {
        format!(
            "name = \"drop\"\nduration = 0.1\nbackend = \"{backend}\"\n\
             [robot]\nurdf = \"robots/published/anymal_c/anymal_c.urdf\"\n\
             sea = \"robots/anymal_c/sea_damped.toml\"\nbase = \"{base}\"\n\
             [initial]\nq = [0.0, 0.4, -0.8, 0.0, -0.4, 0.8, 0.0, 0.4, -0.8, 0.0, -0.4, 0.8]\n\
             joint_torque = \"zero\"\n{extra}\
             [control]\nmode = \"open_loop\"\n\
             motor_torque = {{ kind = \"constant\", value = 0.0 }}\n"
        )
    };
    let root = repo();
    // the reduced backend's midpoint rule is exact in free fall; rapier's semi-implicit
    // Euler step (h = 1e-4 s) lands ½ g h t lower
    for (backend, lag) in [("reduced", 0.0), ("rapier", 0.5 * G * 1e-4 * 0.1)] {
        let floating = Scenario::from_toml_str(&text(
            "floating",
            backend,
            "base_position = [0.0, 0.0, 1.0]\nbase_velocity = [0.0, 0.0, 0.5]\n",
        ))
        .unwrap();
        let outcome = floating.with_directory(&root).build().unwrap().run(|_| {});
        assert!(outcome.error.is_none(), "{backend}: {:?}", outcome.error);
        let z = outcome.recording.column("base_position[z]").unwrap();
        let expected = 1.0 + 0.5 * 0.1 - 0.5 * G * 0.01 - lag;
        assert!(
            (z[z.len() - 1] - expected).abs() < 1e-9,
            "{backend}: {} vs {expected}",
            z[z.len() - 1]
        );
        assert!(outcome.recording.column("base_orientation[qw]").unwrap()[0] == 1.0);
    }

    let fixed =
        Scenario::from_toml_str(&text("fixed", "reduced", "base_rpy = [0.0, 0.0, 1.0]\n")).unwrap();
    match fixed.with_directory(&root).build() {
        Err(SimError::InvalidConfig { field, .. }) => assert_eq!(field, "initial.base_rpy"),
        other => panic!(
            "expected an error naming initial.base_rpy, got {:?}",
            other.err()
        ),
    }
    let bad = Scenario::from_toml_str(&text(
        "floating",
        "reduced",
        "base_velocity = [0.0, nan, 0.0]\n",
    ))
    .unwrap();
    match bad.with_directory(&root).build() {
        Err(SimError::InvalidConfig { field, .. }) => assert_eq!(field, "initial.base_velocity"),
        other => panic!(
            "expected an error naming initial.base_velocity, got {:?}",
            other.err()
        ),
    }
}

/// A base state given to a fixed-base robot is refused by name, not ignored.
#[test]
fn a_fixed_base_refuses_a_base_state() {
    let model = Arc::new(
        Model::from_urdf_file(repo().join("robots/published/anymal_c/anymal_c.urdf")).unwrap(),
    );
    let sea = damped_sea(&model);
    let mut links =
        ReducedLinks::with_obstacles(model, &sea, &[], ContactLaw::default(), &[]).unwrap();
    assert!(links.base().is_none());
    match links.set_base(&BaseState::default()) {
        Err(SimError::InvalidConfig { field, .. }) => assert_eq!(field, "robot.base"),
        other => panic!("{other:?}"),
    }
}

/// What a drop run gives per control cycle: base height [m], total contact force [N],
/// deepest foot penetration [m].
type DropCycle = (f64, Vector3<f64>, f64);

/// ANYmal C dropped from 10 cm (lowest foot point 10.5 cm above the ground, no twist) by
/// [`held_above_ground`] on `backend`: 600 control cycles (0.6 s).
fn drop(backend: Backend) -> Vec<DropCycle> {
    let mut simulation = held_above_ground(backend, 0.652);
    (0..600)
        .map(|_| {
            simulation.step().unwrap();
            let contacts = simulation.contacts();
            (
                simulation.plant().links().base().unwrap().position.z,
                contacts.iter().map(|c| c.force).sum(),
                contacts.iter().map(|c| c.depth).fold(0.0, f64::max),
            )
        })
        .collect()
}

/// The two backends on the same drop (reduced coordinates with compliant contacts, and
/// the rapier multibody with a free root and rigid contacts), at the default 10 kHz
/// physics rate:
/// - in free fall the reduced backend's midpoint rule is exact, and rapier's
///   semi-implicit Euler step lands at z₀ − ½ g t (t + h): the heights must differ by
///   ½ g h t (7.1e-5 m at touchdown) to 1e-7 m (measured 1.4e-8 m; it goes up and down with
///   the cycles, it does not grow);
/// - the feet touch down in the same control cycle, to one (measured: cycles 145 and 144);
/// - the peak total contact force of the landing agrees to 15 % (measured 6331 N and
///   5835 N, 8 %: the contact laws differ, compliant 10⁶ N/m against rigid);
/// - the base heights stay within 5 mm of each other through landing and rebound
///   (measured 3.1 mm);
/// - at the end both carry m g on the feet (1e-3 relative), and the rest heights agree to
///   1 mm once each backend's own foot penetration is added back (measured: rapier rests
///   2.6 mm deep in the ground, the compliant law 0.13 mm; heights 0.53933 and 0.54142 m,
///   0.4 mm apart with the depths).
#[test]
fn the_backends_agree_on_a_drop() {
    let reduced = drop(Backend::Reduced(ContactLaw::default()));
    let rapier = drop(Backend::Rapier(RapierOptions::default()));
    let touch = |r: &[DropCycle]| r.iter().position(|c| c.1.norm() > 0.0).unwrap();
    let peak = |r: &[DropCycle]| r.iter().map(|c| c.1.norm()).fold(0.0, f64::max);
    let (first, h) = (touch(&reduced).min(touch(&rapier)), 1e-4);
    let mut fall_error: f64 = 0.0;
    let mut apart: f64 = 0.0;
    for (k, (a, b)) in reduced.iter().zip(&rapier).enumerate() {
        let t = (k + 1) as f64 * 1e-3;
        if k < first {
            fall_error = fall_error.max((a.0 - b.0 - 0.5 * G * h * t).abs());
        }
        apart = apart.max((a.0 - b.0).abs());
    }
    let (a, b) = (reduced.last().unwrap(), rapier.last().unwrap());
    let rest = (a.0 + a.2) - (b.0 + b.2);
    let weight = anymal(Vector3::new(0.0, 0.0, -G)).total_mass() * G;
    println!(
        "free fall off ½ g h t by {fall_error:.1e} m; first contact in cycles {} and {}; \
         peak contact force {:.0} and {:.0} N; heights apart by {apart:.2e} m at most; at rest \
         {:.5} and {:.5} m, depths {:.2e} and {:.2e} m, {rest:.1e} m apart with them; \
         contacts carry {:.2} and {:.2} N of m g = {weight:.2} N",
        touch(&reduced),
        touch(&rapier),
        peak(&reduced),
        peak(&rapier),
        a.0,
        b.0,
        a.2,
        b.2,
        a.1.z,
        b.1.z
    );
    assert!(fall_error < 1e-7, "free fall: {fall_error} m");
    assert!(touch(&reduced).abs_diff(touch(&rapier)) <= 1);
    assert!((peak(&reduced) - peak(&rapier)).abs() < 0.15 * peak(&reduced));
    assert!(apart < 5e-3, "base heights {apart} m apart");
    for (what, c) in [("reduced", a), ("rapier", b)] {
        assert!((c.1.z - weight).abs() < 1e-3 * weight, "{what}: {}", c.1);
    }
    assert!(rest.abs() < 1e-3, "rest heights {rest} m apart");
}
