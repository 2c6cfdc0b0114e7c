//! `sea check URDF [--floating] [--sea SPEC] [--q CSV] [--mesh-path DIR]...`: validates a robot and its
//! SEA spec and prints a summary as one JSON object, with the robot's collision geometry:
//! one entry per URDF `<collision>` (link, geometry, mesh file) and the meshes that are not
//! found (searched in the `--mesh-path` directories, then the URDF's own directory, as
//! `sea simulate` searches them); a mesh that is found but unreadable is an error.
//!
//! **Natural frequency and damping ratio of an SEA joint.** Each joint's spring-damper
//! (K_j, D_j of (12)/(27)) sits between the reflected motor inertia B and the link. Two
//! modes are reported per joint, from the diagonal entries K = K_jj, D = D_jj, B = B_jj:
//!
//! - `two_mass` (the one an SEA designer quotes): the motor and the link swinging against
//!   each other with everything else still, B θ̈ = −τ_j, M_jj q̈ = τ_j, whose relative
//!   coordinate θ − q has the reduced inertia μ = (1/B + 1/M_jj)⁻¹:
//!   ω = √(K (1/B + 1/M_jj)), ζ = D / (2 √(K μ)), with M_jj = M(q₀)_jj the joint's diagonal
//!   entry of the link mass matrix (CRBA) at `--q` (default zeros). M_jj depends on the
//!   pose; it is the inertia the joint sees with the other joints held;
//! - `link_locked`: the link held (the paper's analysis of the torque loops, Sec. II):
//!   ω = √(K / B), ζ = D / (2 √(K B)).
//!
//! Frequencies are printed in Hz (ω / 2π). A standard SEA (D = 0) has ζ = 0.
//!
//! **Floating base** (`--floating`: the robot with a free-flyer root, as `sea dynamics` and
//! `sea bench` load it): the joints and the SEA spec are the actuated joints' as before,
//! `coordinates` counts the base's six, `total_mass` includes the trunk (the root link's
//! body, listed under `base`), `--q` takes the whole configuration (base x, y, z,
//! quaternion x, y, z, w, then the joints) and M_jj is the joint's diagonal entry of the
//! (6 + n) mass matrix: the inertia the joint sees with the other joints and the base held
//! (it does not depend on the base's pose).

use crate::dynamics::{finite, parse_configuration, parse_vector};
use crate::UrdfArgs;
use sea::dynamics::{mass_matrix, Geometry, Model, SeaSpec, Workspace};
use serde_json::{json, Value};
use std::error::Error;
use std::f64::consts::PI;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    urdf: UrdfArgs,
    /// The SEA spec (TOML, docs/sea-spec.md) to validate against the URDF's joints.
    #[arg(long)]
    sea: Option<PathBuf>,
    /// A free-flyer root joint (a legged robot's trunk): see the module doc.
    #[arg(long)]
    floating: bool,
    /// Joint positions for M(q₀) in the two-mass frequencies, comma-separated in the
    /// model's joint order (default zeros); with `--floating` the base's seven numbers
    /// first (default: at the origin, level).
    #[arg(long, allow_hyphen_values = true)]
    q: Option<String>,
    /// A directory to resolve `package://` and relative collision-mesh names against
    /// (repeatable; the URDF's own directory is searched last).
    #[arg(long = "mesh-path", value_name = "DIR")]
    mesh_path: Vec<PathBuf>,
}

/// The URDF geometry's kind and, for a mesh, its file name.
fn geometry(g: &Geometry) -> Value {
    match g {
        Geometry::Box { size } => json!({"kind": "box", "size": size.as_slice()}),
        Geometry::Cylinder { radius, length } => {
            json!({"kind": "cylinder", "radius": radius, "length": length})
        }
        Geometry::Capsule { radius, length } => {
            json!({"kind": "capsule", "radius": radius, "length": length})
        }
        Geometry::Sphere { radius } => json!({"kind": "sphere", "radius": radius}),
        Geometry::Mesh { filename, scale } => {
            json!({"kind": "mesh", "filename": filename, "scale": scale.as_slice()})
        }
    }
}

/// The collision entries and the meshes not found.
fn collision(model: &Model, args: &Args) -> Result<Value, Box<dyn Error>> {
    let shapes: Vec<Value> = model
        .collisions()
        .iter()
        .map(|c| json!({"link": c.link, "geometry": geometry(&c.geometry)}))
        .collect();
    let search: Vec<PathBuf> = args
        .mesh_path
        .iter()
        .cloned()
        .chain(args.urdf.urdf.parent().map(PathBuf::from))
        .collect();
    let skipped: Vec<Value> = sea::sim::skipped_meshes(model, &search)?
        .into_iter()
        .map(|m| json!({"link": m.link, "filename": m.filename, "reason": m.reason}))
        .collect();
    Ok(json!({"shapes": shapes, "skipped_meshes": skipped}))
}

/// ω [Hz] and ζ of a spring K and damper D between inertias whose reduced inertia is μ.
fn mode(k: f64, d: f64, mu: f64) -> Value {
    json!({
        "frequency_hz": (k / mu).sqrt() / (2.0 * PI),
        "damping_ratio": d / (2.0 * (k * mu).sqrt()),
    })
}

pub fn run(args: &Args) -> Result<Value, Box<dyn Error>> {
    // The warnings are listed in the summary, not printed.
    let model = args.urdf.load_with(args.floating, true)?;
    let names: Vec<&str> = model.joint_names().collect();
    // The joints' first body and first velocity coordinate (after a free-flying base's).
    let body_offset = model.nbodies() - names.len();
    let coordinate_offset = model.nv() - names.len();
    let joints: Vec<Value> = model
        .joints()
        .iter()
        .enumerate()
        .map(|(i, j)| {
            json!({
                "name": j.name,
                "kind": j.kind.as_str(),
                "child_link": j.child_link,
                "lower": j.limits.lower,
                "upper": j.limits.upper,
                "effort": j.limits.effort,
                "velocity": j.limits.velocity,
                "body_mass": model.body_inertia(body_offset + i).mass,
                "mimic": j.mimic.as_ref().map(|m| json!({
                    "joint": m.joint, "multiplier": m.multiplier, "offset": m.offset,
                })),
            })
        })
        .collect();
    let mut summary = json!({
        "robot": model.name(),
        "root_link": model.root_link(),
        "coordinates": model.nv(),
        "total_mass": model.total_mass(),
        "joints": joints,
        "mimic_joints": model.joints().iter().filter(|j| j.mimic.is_some()).map(|j| j.name.as_str()).collect::<Vec<_>>(),
        "warnings": model.warnings().iter().map(ToString::to_string).collect::<Vec<_>>(),
        "collision": collision(&model, args)?,
        "floating": model.is_floating(),
    });
    if model.is_floating() {
        summary["base"] = json!({
            "link": model.root_link(),
            "mass": model.body_inertia(0).mass,
        });
    }
    let Some(path) = &args.sea else {
        return Ok(summary);
    };
    let sea = SeaSpec::from_file(path)?.resolve(&names)?;
    let q0 = if model.is_floating() {
        parse_configuration(args.q.as_deref(), &model)?
    } else {
        parse_vector("q", args.q.as_deref(), &model)?
    };
    let mut ws = Workspace::new(&model);
    let m = mass_matrix(&model, &mut ws, &q0)?.clone();
    finite("mass_matrix", &m)?;
    let per_joint: Vec<Value> = names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let (k, d, b) = (
                sea.stiffness()[(i, i)],
                sea.damping()[(i, i)],
                sea.motor_inertia()[(i, i)],
            );
            let link = m[(coordinate_offset + i, coordinate_offset + i)];
            let f = &sea.friction()[i];
            json!({
                "joint": name,
                "stiffness": k,
                "damping": d,
                "motor_inertia": b,
                "link_inertia_at_q0": link,
                "motor_torque_limit": sea.motor_torque_limit()[i],
                "link_damping": sea.link_damping()[i],
                "friction": {
                    "coulomb": f.coulomb,
                    "static": f.static_friction,
                    "stribeck_velocity": f.stribeck_velocity,
                    "viscous": f.viscous,
                },
                "end_stops": sea.end_stops()[i].as_ref().map(|e| json!({
                    "lower": e.lower, "upper": e.upper,
                    "stiffness": e.stiffness, "damping": e.damping,
                })),
                "two_mass": mode(k, d, 1.0 / (1.0 / b + 1.0 / link)),
                "link_locked": mode(k, d, b),
            })
        })
        .collect();
    summary["sea"] = json!({
        "spec": path,
        "damped": sea.is_damped(),
        "q0": q0.as_slice(),
        "joints": per_joint,
    });
    Ok(summary)
}
