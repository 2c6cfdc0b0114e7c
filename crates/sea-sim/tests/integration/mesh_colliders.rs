//! URDF collision meshes as colliders: a box written as a mesh file (binary STL, OBJ) with a
//! non-unit URDF `scale` and a rotated, offset `<origin>` must collide exactly like the
//! equivalent `<box>` primitive; a mesh file that is missing is listed as skipped, one that
//! cannot be parsed or spans no volume is an error naming the link and the file; in a
//! scenario a relative mesh name resolves against the URDF's directory.
//!
//! The mesh files are written by the tests into a temporary directory.

use nalgebra::{DVector, Rotation3, Vector3};
use sea_dynamics::{Model, SeaSpec};
use sea_runs::Scenario;
use sea_sim::{ContactLaw, ReducedLinks};
use sea_sim::{JointDrive, LinkBackend, Obstacle, SimError};
use sea_sim::{RapierLinks, RapierOptions};
use sea_test_support::allocations_in;
use std::f64::consts::FRAC_PI_2;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::common::{slider_urdf, ONE_JOINT};

// Counts the heap allocations of the steps in `mesh_box_collides_as_its_box_primitive` (the
// only test here that measures); it does not change what memory is handed out.

// ---------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------

/// A fresh directory for one test.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sea-mesh-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The mesh box: [0, 0.1] × [0, 0.2] × [0, 0.3] m (not centred on the mesh origin, so the
/// scale also moves it), its 8 corners.
const MESH_BOX: [f64; 3] = [0.1, 0.2, 0.3];
/// The URDF scale of the mesh: the scaled box is 0.2 × 0.3 × 0.15 m.
const SCALE: [f64; 3] = [2.0, 1.5, 0.5];
/// The collision `<origin>` of the mesh (and of the equivalent box): rotated 90° about y, so
/// the mesh x axis (scaled by 2) is the body's vertical.
const ORIGIN_XYZ: [f64; 3] = [0.01, -0.02, 0.03];
const ORIGIN_RPY: [f64; 3] = [0.0, FRAC_PI_2, 0.0];

fn corner(i: usize) -> [f64; 3] {
    [0, 1, 2].map(|k| if i >> k & 1 == 1 { MESH_BOX[k] } else { 0.0 })
}

/// The 12 outward-wound triangles of the mesh box, as corner indices.
fn box_triangles() -> Vec<[usize; 3]> {
    let mut triangles = Vec::new();
    for axis in 0..3 {
        let (u, v) = (1 << ((axis + 1) % 3), 1 << ((axis + 2) % 3));
        for side in [0, 1 << axis] {
            let quad = [side, side + u, side + u + v, side + v];
            let t = [[quad[0], quad[1], quad[2]], [quad[0], quad[2], quad[3]]];
            // counter-clockwise seen from outside: flip the low side
            triangles.extend(t.map(|[a, b, c]| if side == 0 { [a, c, b] } else { [a, b, c] }));
        }
    }
    triangles
}

/// The mesh box as a binary STL.
fn write_binary_stl(path: &Path, triangles: &[[[f64; 3]; 3]]) {
    let mut bytes = vec![0u8; 80];
    bytes.extend((triangles.len() as u32).to_le_bytes());
    for t in triangles {
        bytes.extend([0.0f32; 3].iter().flat_map(|x| x.to_le_bytes())); // normal: unused
        for p in t {
            bytes.extend(p.iter().flat_map(|&x| (x as f32).to_le_bytes()));
        }
        bytes.extend([0u8; 2]);
    }
    std::fs::write(path, bytes).unwrap();
}

fn box_stl(path: &Path) {
    let triangles: Vec<_> = box_triangles().iter().map(|t| t.map(corner)).collect();
    write_binary_stl(path, &triangles);
}

/// The mesh box as a Wavefront OBJ (8 vertices, 12 faces).
fn box_obj(path: &Path) {
    let mut text = String::from("# box\no box\n");
    for i in 0..8 {
        let [x, y, z] = corner(i);
        text += &format!("v {x} {y} {z}\n");
    }
    for [a, b, c] in box_triangles() {
        text += &format!("f {} {} {}\n", a + 1, b + 1, c + 1);
    }
    std::fs::write(path, text).unwrap();
}

/// The slider of [`slider_urdf`] colliding through `geometry` at `origin_xyz` with
/// [`ORIGIN_RPY`].
fn slider_with(geometry: &str, origin_xyz: [f64; 3]) -> String {
    let [x, y, z] = origin_xyz;
    let [r, p, w] = ORIGIN_RPY;
    slider_urdf(&format!(
        r#"<origin xyz="{x} {y} {z}" rpy="{r} {p} {w}"/>
      <geometry>{geometry}</geometry>"#
    ))
}

/// The slider colliding through `mesh` (URDF file name) with [`SCALE`].
fn mesh_urdf(mesh: &str) -> String {
    let [sx, sy, sz] = SCALE;
    slider_with(
        &format!(r#"<mesh filename="{mesh}" scale="{sx} {sy} {sz}"/>"#),
        ORIGIN_XYZ,
    )
}

/// The same link with the equivalent `<box>`: the scaled mesh box, centred at the image of
/// the scaled mesh centre under the collision origin.
fn box_urdf() -> String {
    let scaled = Vector3::from(MESH_BOX).component_mul(&Vector3::from(SCALE));
    let [r, p, y] = ORIGIN_RPY;
    let centre = Vector3::from(ORIGIN_XYZ) + Rotation3::from_euler_angles(r, p, y) * (scaled / 2.0);
    let geometry = format!(r#"<box size="{} {} {}"/>"#, scaled.x, scaled.y, scaled.z);
    slider_with(&geometry, centre.into())
}

/// The floor: the half-space z ≤ 0.3.
fn floor() -> Obstacle {
    Obstacle::Plane {
        name: "floor".into(),
        normal: Vector3::z(),
        offset: 0.3,
    }
}

fn one_joint_sea(urdf: &str) -> (Arc<Model>, sea_dynamics::SeaJoints) {
    let model = Arc::new(Model::from_urdf_str(urdf).unwrap());
    let names: Vec<&str> = model.joint_names().collect();
    let sea = SeaSpec::from_toml_str(ONE_JOINT)
        .unwrap()
        .resolve(&names)
        .unwrap();
    (model, sea)
}

/// The rapier backend for `urdf` above the floor, meshes searched in `search`.
fn links_for(urdf: &str, search: &Path) -> Result<RapierLinks, SimError> {
    let (model, sea) = one_joint_sea(urdf);
    let search = [search.to_path_buf()];
    RapierLinks::with_obstacles(model, &sea, &[floor()], RapierOptions::default(), &search)
}

/// The reduced backend (compliant contacts) for `urdf` above the floor.
fn reduced_for(urdf: &str, search: &Path) -> Result<ReducedLinks, SimError> {
    let (model, sea) = one_joint_sea(urdf);
    let search = [search.to_path_buf()];
    ReducedLinks::with_obstacles(model, &sea, &[floor()], ContactLaw::default(), &search)
}

const DT: f64 = 1e-4;
/// The step from which on the dropped block has settled on the floor (t = 0.2 s; it hits
/// the floor at t = √(2 · 0.03 / g) = 0.078 s).
const SETTLED: usize = 2000;

/// The position, contact force and depth of every step of the block dropped from q = 0
/// onto the floor and pushed down by 20 N, 0.6 s at dt = 1e-4.
fn drop_and_push(links: &mut impl LinkBackend) -> Vec<(f64, Vector3<f64>, f64)> {
    let push = DVector::from_element(1, -20.0);
    let zero = DVector::zeros(1);
    (0..6000)
        .map(|_| {
            links.step(JointDrive::Torque(&push), &zero, DT).unwrap();
            let (force, depth) = links
                .contacts()
                .first()
                .map_or((Vector3::zeros(), 0.0), |c| (c.force, c.depth));
            (links.position()[0], force, depth)
        })
        .collect()
}

/// Heap allocations of 1000 more steps of the pushed block at rest.
fn allocations_at_rest(links: &mut impl LinkBackend) -> usize {
    let push = DVector::from_element(1, -20.0);
    let zero = DVector::zeros(1);
    allocations_in(|| {
        for _ in 0..1000 {
            links.step(JointDrive::Torque(&push), &zero, DT).unwrap();
        }
    })
}

// ---------------------------------------------------------------------------------------
// Meshes collide as their primitive twins
// ---------------------------------------------------------------------------------------

/// The block falls 3 cm onto the floor and is pressed into it by 20 N, once colliding
/// through a box mesh (binary STL and OBJ, mesh box 0.1 × 0.2 × 0.3 m, scale (2, 1.5, 0.5),
/// rotated 90° about y) and once through the equivalent `<box>` (0.2 × 0.3 × 0.15 m): the
/// hull of the mesh is that box, so the two must move alike up to the single precision of
/// the mesh vertices. Measured: max |Δq| 3.0e-9 m and |Δdepth| 7.4e-10 m over the run
/// (asserted below 1e-7 m); at the impact the rounding moves 0.6 N of the 3.4 kN / 18 kN
/// of its two steps from one step to the other, so the contact impulse ∫f dt is compared
/// (|Δ| 6.0e-5 N·s of 2.2 N·s, asserted 1e-3), and once settled the force (|Δf| 2e-14 N,
/// asserted 1e-9). Independently of the reference, the block must rest with the hull's
/// lowest face (0.17 m below the joint: mesh x · 2 after the rotation, less the 3 cm
/// offset) on the floor, q = −0.03 m less the depth, and the contact must carry weight +
/// push (39.62 N, to 1 %). Without its URDF scale the hull would be 10 cm shorter and rest
/// at q = −0.13 m (measured with the scale dropped: |Δq| 0.100 m, the test fails). The mesh
/// collider must not make a step allocate more than the box (both: rapier's own 9 per
/// step).
#[test]
fn mesh_box_collides_as_its_box_primitive() {
    twins("rapier", links_for);
    twins("reduced", reduced_for);
}

/// [`mesh_box_collides_as_its_box_primitive`] on the backend `make` builds.
fn twins<L: LinkBackend>(backend: &str, make: impl Fn(&str, &Path) -> Result<L, SimError>) {
    let dir = temp_dir(&format!("twins-{backend}"));
    box_stl(&dir.join("block.stl"));
    box_obj(&dir.join("block.obj"));
    let load = 2.0 * 9.81 + 20.0;
    let mut box_links = make(&box_urdf(), &dir).unwrap();
    let reference = drop_and_push(&mut box_links);
    let box_allocations = allocations_at_rest(&mut box_links);
    let settled = reference[SETTLED].1.z;
    assert!(
        (settled - load).abs() < 0.01 * load,
        "settled by then: {settled} N"
    );
    let (q_rest, f_rest, depth_rest) = *reference.last().unwrap();
    println!(
        "{backend}: box at rest: q = {q_rest:.6} m, force {f_rest:?} N, depth {depth_rest:.3e} m"
    );
    assert!(depth_rest > 0.0, "resting on the floor");
    assert!((q_rest - (-0.03 - depth_rest)).abs() < 1e-4, "q = {q_rest}");
    assert!((f_rest.z - load).abs() < 0.01 * load, "force {f_rest:?}");
    for mesh in ["block.stl", "block.obj"] {
        let mut links = make(&mesh_urdf(mesh), &dir).unwrap();
        assert!(links.skipped_meshes().is_empty(), "{mesh} was found");
        let run = drop_and_push(&mut links);
        // worst |Δq|, |Δdepth|, |Δ∫f dt| over the run, |Δf| once settled
        let (mut dq, mut dd, mut di, mut df): (f64, f64, f64, f64) = (0.0, 0.0, 0.0, 0.0);
        let mut impulse = Vector3::zeros();
        for (k, ((q, f, d), (q_ref, f_ref, d_ref))) in run.iter().zip(&reference).enumerate() {
            dq = dq.max((q - q_ref).abs());
            dd = dd.max((d - d_ref).abs());
            impulse += (f - f_ref) * DT;
            di = di.max(impulse.norm());
            if k >= SETTLED {
                df = df.max((f - f_ref).norm());
            }
        }
        println!(
            "{backend}, {mesh} against the box: max |Δq| {dq:.1e} m, |Δdepth| {dd:.1e} m, \
             |Δ∫f dt| {di:.1e} N·s, settled |Δf| {df:.1e} N"
        );
        assert!(dq < 1e-7, "{mesh}: |Δq| = {dq:e}");
        assert!(dd < 1e-7, "{mesh}: |Δdepth| = {dd:e}");
        assert!(di < 1e-3, "{mesh}: |Δ∫f dt| = {di:e}");
        assert!(df < 1e-9, "{mesh}: |Δf| = {df:e}");
        let allocations = allocations_at_rest(&mut links);
        println!(
            "{mesh}: {allocations} allocations in 1000 steps at rest, the box {box_allocations}"
        );
        assert!(
            allocations <= box_allocations,
            "{mesh}: {allocations} allocations"
        );
    }
}

// ---------------------------------------------------------------------------------------
// Missing and bad files
// ---------------------------------------------------------------------------------------

/// A mesh whose file is on no search path (as the published robots ship) is no collider:
/// it is listed as skipped with its link, its file name and why (the directories
/// searched), and the body has no collider.
#[test]
fn missing_mesh_file_is_skipped() {
    let dir = temp_dir("missing");
    let links = links_for(&mesh_urdf("package://nowhere/meshes/block.stl"), &dir).unwrap();
    let skipped = links.skipped_meshes();
    assert_eq!(skipped.len(), 1, "{skipped:?}");
    assert_eq!(skipped[0].link, "slider");
    assert_eq!(skipped[0].filename, "package://nowhere/meshes/block.stl");
    assert!(
        skipped[0].reason.contains("not found")
            && skipped[0].reason.contains(&*dir.to_string_lossy()),
        "{}",
        skipped[0].reason
    );
    assert!(links.contact_links().is_empty(), "no collider, no contacts");
}

/// A mesh file that exists but is not a mesh (19 bytes of text as `.stl`: neither ASCII
/// STL nor a binary one) is an error naming the link and the resolved file.
#[test]
fn unparsable_mesh_file_is_an_error_naming_link_and_file() {
    let dir = temp_dir("unparsable");
    std::fs::write(dir.join("broken.stl"), "this is not a mesh\n").unwrap();
    match links_for(&mesh_urdf("broken.stl"), &dir) {
        Err(e @ SimError::Mesh { .. }) => {
            let SimError::Mesh { link, file, reason } = &e else {
                unreachable!()
            };
            println!("{e}");
            assert_eq!(link, "slider");
            assert_eq!(file, &dir.join("broken.stl"));
            assert!(!reason.is_empty());
            let message = e.to_string();
            assert!(
                message.contains("'slider'") && message.contains("broken.stl"),
                "{message}"
            );
        }
        other => panic!("expected SimError::Mesh, got {:?}", other.map(|_| ())),
    }
}

/// A mesh whose vertices all lie in one plane (a square of two triangles) has no convex
/// hull with a volume: an error naming the link and the file, saying why.
#[test]
fn flat_mesh_is_an_error_naming_link_and_file() {
    let dir = temp_dir("flat");
    let square = [
        [0.0, 0.0, 0.0],
        [0.1, 0.0, 0.0],
        [0.1, 0.1, 0.0],
        [0.0, 0.1, 0.0],
    ];
    write_binary_stl(
        &dir.join("square.stl"),
        &[
            [square[0], square[1], square[2]],
            [square[0], square[2], square[3]],
        ],
    );
    match links_for(&mesh_urdf("square.stl"), &dir) {
        Err(SimError::Mesh { link, file, reason }) => {
            println!("{reason}");
            assert_eq!(link, "slider");
            assert_eq!(file, dir.join("square.stl"));
            assert!(reason.contains("span no volume"), "{reason}");
        }
        other => panic!("expected SimError::Mesh, got {:?}", other.map(|_| ())),
    }
}

// ---------------------------------------------------------------------------------------
// Scenarios
// ---------------------------------------------------------------------------------------

/// In a scenario without a `[rapier] mesh_search_path`, a relative mesh name in the URDF
/// resolves against the URDF's own directory (here `robot/`, the mesh in `robot/meshes/`,
/// the scenario one level up): the block collides and its contact force is recorded.
/// Started 1 mm in the floor with a slack spring (the motor at zero torque), after 10 ms
/// the floor carries its weight (19.62 N, to 5 %: the spring, stretched by the little the
/// block has moved, adds a fraction of a newton; measured 19.632 N).
#[test]
fn scenario_resolves_relative_mesh_against_the_urdf_directory() {
    let dir = temp_dir("scenario");
    std::fs::create_dir_all(dir.join("robot/meshes")).unwrap();
    box_stl(&dir.join("robot/meshes/block.stl"));
    std::fs::write(dir.join("robot/slider.urdf"), mesh_urdf("meshes/block.stl")).unwrap();
    std::fs::write(dir.join("robot/sea.toml"), ONE_JOINT).unwrap();
    let scenario = Scenario::from_toml_str(
        r#"
name = "mesh block on the floor"
duration = 0.01
backend = "rapier"

[robot]
urdf = "robot/slider.urdf"
sea = "robot/sea.toml"

[initial]
q = [-0.031]
joint_torque = "zero"

[sensors]
motor_encoder_counts = 262144.0
link_encoder_counts = 65536.0
torque_noise_std = 0.0

[control]
mode = "open_loop"
motor_torque = { kind = "constant", value = 0.0 }

[[obstacles]]
kind = "plane"
name = "floor"
normal = [0.0, 0.0, 1.0]
offset = 0.3
"#,
    )
    .unwrap();
    let outcome = scenario.with_directory(&dir).build().unwrap().run(|_| {});
    assert!(outcome.error.is_none(), "{:?}", outcome.error);
    assert_eq!(outcome.recording.channels().contact_links(), ["slider"]);
    let force = outcome
        .recording
        .column("contact_force[slider]")
        .expect("recorded");
    // the first row is the initial state, before any step
    let last = force[force.len() - 1];
    println!("contact force at the end: {last} N");
    assert!((last - 2.0 * 9.81).abs() < 0.05 * 2.0 * 9.81, "{force:?}");
}
