//! `sea dynamics URDF [--floating] [--q CSV] [--v CSV] [--a CSV]`
//!
//! With `--floating` the robot gets a free-flyer root (Pinocchio's layout): `--q` takes nq
//! numbers, the base position x, y, z and its orientation quaternion x, y, z, w first (a
//! quaternion that is not unit is normalised; a zero one is an error), `--v`/`--a` nv
//! numbers, the base's linear and angular velocity in its own frame first. The default q
//! is the neutral configuration. A result that is not finite (e.g. from a joint origin of
//! 1e308) is an error naming the quantity and entry, never a JSON `null`.

use crate::UrdfArgs;
use nalgebra::{DMatrix, DVector};
use sea::dynamics::{self as dyn_, Model, Workspace};
use serde_json::{json, Value};
use std::error::Error;

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    urdf: UrdfArgs,
    /// A free-flyer root joint under the URDF's root link (nq = nv + 1).
    #[arg(long)]
    floating: bool,
    /// Configuration, comma-separated: the joint positions in the model's joint order,
    /// after the 7 base numbers with --floating (default: neutral).
    #[arg(long, allow_hyphen_values = true)]
    q: Option<String>,
    /// Joint velocities (default zeros).
    #[arg(long, allow_hyphen_values = true)]
    v: Option<String>,
    /// Joint accelerations (default zeros).
    #[arg(long, allow_hyphen_values = true)]
    a: Option<String>,
}

/// A comma-separated vector of `model.nv()` finite numbers (zeros when absent).
pub fn parse_vector(name: &str, text: Option<&str>, model: &Model) -> Result<DVector<f64>, String> {
    parse_numbers(name, text, model, model.nv())
        .map(|v| v.unwrap_or_else(|| DVector::zeros(model.nv())))
}

/// A configuration: `model.nq()` finite numbers, a free-flyer's quaternion normalised
/// (the neutral configuration when absent).
pub fn parse_configuration(text: Option<&str>, model: &Model) -> Result<DVector<f64>, String> {
    let Some(mut q) = parse_numbers("q", text, model, model.nq())? else {
        return Ok(model.neutral_configuration());
    };
    if !model.normalize_configuration(&mut q) {
        return Err("--q: the base quaternion (entries 4 to 7) is zero".into());
    }
    Ok(q)
}

fn parse_numbers(
    name: &str,
    text: Option<&str>,
    model: &Model,
    n: usize,
) -> Result<Option<DVector<f64>>, String> {
    let Some(text) = text else {
        return Ok(None);
    };
    let values = text
        .split(',')
        .map(str::trim)
        .filter(|t| !(n == 0 && t.is_empty()))
        .enumerate()
        .map(|(k, t)| match t.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => Err(format!(
                "--{name}: entry {} ('{t}') is not a finite number",
                k + 1
            )),
        })
        .collect::<Result<Vec<f64>, String>>()?;
    if values.len() != n {
        let names: Vec<&str> = model.joint_names().collect();
        let base = if model.is_floating() {
            if name == "q" {
                "base x, y, z, qx, qy, qz, qw, "
            } else {
                "base vx, vy, vz, wx, wy, wz, "
            }
        } else {
            ""
        };
        return Err(format!(
            "--{name} has {} values, but the model has {n} coordinates ({base}{})",
            values.len(),
            names.join(", ")
        ));
    }
    Ok(Some(DVector::from_vec(values)))
}

/// Ok if every entry of `m` is finite, else an error naming the quantity and entry.
pub fn finite(name: &str, m: &DMatrix<f64>) -> Result<(), String> {
    match m.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(k) if m.ncols() == 1 => Err(format!(
            "{name}[{k}] is {} (the model's numbers overflow)",
            m[k]
        )),
        Some(k) => Err(format!(
            "{name}[{}][{}] is {} (the model's numbers overflow)",
            k % m.nrows(),
            k / m.nrows(),
            m[k]
        )),
    }
}

fn rows(m: &DMatrix<f64>) -> Value {
    Value::from(
        (0..m.nrows())
            .map(|r| m.row(r).iter().copied().collect::<Vec<f64>>())
            .collect::<Vec<_>>(),
    )
}

fn vector(v: &DVector<f64>) -> Value {
    Value::from(v.as_slice().to_vec())
}

pub fn run(args: &Args) -> Result<Value, Box<dyn Error>> {
    let model = args.urdf.load_with(args.floating, false)?;
    let q = parse_configuration(args.q.as_deref(), &model)?;
    let v = parse_vector("v", args.v.as_deref(), &model)?;
    let a = parse_vector("a", args.a.as_deref(), &model)?;
    let mut ws = Workspace::new(&model);
    let tau = dyn_::rnea(&model, &mut ws, &q, &v, &a)?.clone();
    let gravity = dyn_::gravity(&model, &mut ws, &q)?.clone();
    let nle = dyn_::nonlinear_effects(&model, &mut ws, &q, &v)?.clone();
    let mass = dyn_::mass_matrix(&model, &mut ws, &q)?.clone();
    let coriolis = dyn_::coriolis_matrix(&model, &mut ws, &q, &v)?.clone();
    for (name, value) in [
        ("tau", &tau),
        ("gravity", &gravity),
        ("nonlinear_effects", &nle),
    ] {
        finite(
            name,
            &DMatrix::from_column_slice(value.len(), 1, value.as_slice()),
        )?;
    }
    finite("mass_matrix", &mass)?;
    finite("coriolis_matrix", &coriolis)?;
    Ok(json!({
        "robot": model.name(),
        "root_joint": if model.is_floating() { "free_flyer" } else { "fixed" },
        "joint_names": model.joint_names().collect::<Vec<_>>(),
        "q": vector(&q),
        "v": vector(&v),
        "a": vector(&a),
        "tau": vector(&tau),
        "gravity": vector(&gravity),
        "nonlinear_effects": vector(&nle),
        "mass_matrix": rows(&mass),
        "coriolis_matrix": rows(&coriolis),
    }))
}
