//! Every URDF of the PyPI package example-robot-data (6.0.0) against Pinocchio: each model
//! Pinocchio loads must load here (default, lenient options) and match Pinocchio to 1e-9
//! relative to the largest entry of each quantity — RNEA with and without external
//! wrenches, gravity, nonlinear effects, the mass matrix, the Coriolis matrix, forward
//! dynamics, the joint placements and the world joint Jacobians — with a fixed base, and for the legged robots and
//! humanoids also with a free-flyer root (Pinocchio's `JointModelFreeFlyer`, same q/v
//! layout). Pinocchio is an independent implementation of the same algorithms; the URDFs
//! are the published models users load.
//!
//! Forward dynamics is compared with Pinocchio's v̇ to 1e-9 where Pinocchio's M has a
//! condition number below 1e6. Some robots' M is worse (iCub with its point-mass links:
//! up to 1e7 at random states, 1e17 — singular — at the neutral one), where two correct
//! solvers legitimately differ in v̇ by far more than 1e-9; there our v̇ must solve
//! Pinocchio's M v̇ = τ − C v − g with a normwise backward error
//! ‖M v̇ − b‖ / (‖M‖ ‖v̇‖ + ‖b‖) below 1e-9, or be refused as singular where M's smallest
//! eigenvalue is below 1e-12 of its largest.
//!
//! One model is exempt, by the loading rules of issue #11: `romeo_laas_small.urdf` has
//! links whose principal moments are clearly negative (−0.0027 against 0.054 kg·m²,
//! LHipPitch_link; −0.021 against 0.099, body), which no body has and which sea-dynamics
//! refuses while Pinocchio loads it; the test requires that refusal, naming the link.
//!
//! `committed_free_flyer_fixtures_match_pinocchio` runs the same comparison, without a
//! venv, on the committed free-flyer fixtures `tests/fixtures/pinocchio/floating/` of three
//! legged robots and a humanoid in `robots/published/` (solo12, ANYmal C, Unitree G1).
//!
//! The references are made by `tools/pinocchio_corpus.py OUT_DIR` (see its doc) in a venv
//! with `tools/requirements-reference.txt`, which `.ci/run` prepares; the corpus test reads
//! `$SEA_CORPUS_REFERENCE/index.json`. Without the references it has nothing to compare, so
//! it is `#[ignore]`d with that reason (a plain `cargo test` reports it as ignored, never as
//! passed); run it with `--include-ignored` (or `--ignored corpus::`) and
//! `SEA_CORPUS_REFERENCE` set, as `.ci/run` does. Asked to run without the variable, it
//! fails and says how to make the references.

use crate::support::repo_root;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use sea_dynamics::*;
use serde_json::Value;
use std::path::PathBuf;

const TOLERANCE: f64 = 1e-9;

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn matrix(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = v.as_array().unwrap().iter().map(numbers).collect();
    DMatrix::from_fn(rows.len(), rows.first().map_or(0, Vec::len), |r, c| {
        rows[r][c]
    })
}

/// True if `e` is above `bound` or NaN (a NaN must fail, not pass).
fn exceeds(e: f64, bound: f64) -> bool {
    e.is_nan() || e > bound
}

/// Largest |ours − theirs| relative to the largest |theirs| (at least 1).
fn relative_error(ours: &[f64], theirs: &[f64]) -> f64 {
    let scale = theirs.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    ours.iter()
        .zip(theirs)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
        / scale
}

/// One fixture: our model, and the map from the fixture's layout to ours.
struct Case {
    model: Model,
    /// For each fixture velocity index, ours.
    v_map: Vec<usize>,
    /// For each fixture configuration index, ours.
    q_map: Vec<usize>,
    /// For each fixture joint (Pinocchio's joint order), our body.
    body_map: Vec<usize>,
}

fn case(fx: &Value) -> Result<Case, String> {
    // Committed fixtures name their URDF relative to the repository root.
    let urdf = repo_root().join(fx["urdf"].as_str().unwrap());
    let floating = fx["floating"].as_bool().unwrap();
    let options = if floating {
        LoadOptions::floating()
    } else {
        LoadOptions::default()
    };
    let g = numbers(&fx["gravity"]);
    let model = Model::from_urdf_file_with(urdf, options)
        .map_err(|e| format!("does not load: {e}"))?
        .with_gravity(Vector3::new(g[0], g[1], g[2]));
    let names: Vec<&str> = fx["joint_names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    let (idx_q, idx_v) = (numbers(&fx["idx_q"]), numbers(&fx["idx_v"]));
    let nv = fx["nv"].as_u64().unwrap() as usize;
    let nq = fx["nq"].as_u64().unwrap() as usize;
    if (model.nq(), model.nv()) != (nq, nv) {
        return Err(format!(
            "nq, nv = {}, {} but Pinocchio's are {nq}, {nv}",
            model.nq(),
            model.nv()
        ));
    }
    let (mut v_map, mut q_map, mut body_map) = (vec![0; nv], vec![0; nq], Vec::new());
    let offset = model.nbodies() - model.joints().len();
    for (k, name) in names.iter().enumerate() {
        let (fq, fv) = (idx_q[k] as usize, idx_v[k] as usize);
        if *name == "root_joint" || model.joint_index(name).is_none() {
            if !model.is_floating() {
                return Err(format!("Pinocchio's joint '{name}' is not ours"));
            }
            // The free-flyer: the first seven q, six v, body 0, in the same layout.
            (0..7).for_each(|i| q_map[fq + i] = i);
            (0..6).for_each(|i| v_map[fv + i] = i);
            body_map.push(0);
            continue;
        }
        q_map[fq] = model.configuration_index(name).unwrap();
        v_map[fv] = model.velocity_index(name).unwrap();
        body_map.push(model.joint_index(name).unwrap() + offset);
    }
    Ok(Case {
        model,
        v_map,
        q_map,
        body_map,
    })
}

/// A fixture vector in our order: entry k goes to `map[k]`.
fn remapped(map: &[usize], v: &Value) -> DVector<f64> {
    let f = numbers(v);
    let mut out = DVector::zeros(f.len());
    for (k, x) in f.iter().enumerate() {
        out[map[k]] = *x;
    }
    out
}

impl Case {
    fn q(&self, v: &Value) -> DVector<f64> {
        remapped(&self.q_map, v)
    }

    fn v(&self, v: &Value) -> DVector<f64> {
        remapped(&self.v_map, v)
    }

    fn m(&self, v: &Value) -> DMatrix<f64> {
        let f = matrix(v);
        let n = f.nrows();
        let mut out = DMatrix::zeros(n, n);
        for r in 0..n {
            for c in 0..n {
                out[(self.v_map[r], self.v_map[c])] = f[(r, c)];
            }
        }
        out
    }

    /// Every quantity of one state; the names of those off by more than the tolerance.
    fn compare(&self, st: &Value) -> Vec<String> {
        let model = &self.model;
        let mut ws = Workspace::new(model);
        let (q, v, a) = (self.q(&st["q"]), self.v(&st["v"]), self.v(&st["a"]));
        let mut off = Vec::new();
        let mut check = |what: &str, ours: &[f64], theirs: &[f64]| {
            let e = relative_error(ours, theirs);
            if exceeds(e, TOLERANCE) {
                off.push(format!("{what} off by {e:.1e}"));
            }
        };
        let tau = rnea(model, &mut ws, &q, &v, &a).unwrap().clone();
        check("rnea", tau.as_slice(), self.v(&st["tau"]).as_slice());
        let mut external = vec![Force::zero(); model.nbodies()];
        for (k, w) in st["fext"].as_array().unwrap().iter().enumerate() {
            let w = numbers(w);
            external[self.body_map[k]] = Force::new(
                Vector3::new(w[3], w[4], w[5]),
                Vector3::new(w[0], w[1], w[2]),
            );
        }
        let tau = rnea_with_external_forces(model, &mut ws, &q, &v, &a, &external)
            .unwrap()
            .clone();
        check(
            "rnea with external forces",
            tau.as_slice(),
            self.v(&st["tau_fext"]).as_slice(),
        );
        let g = gravity(model, &mut ws, &q).unwrap().clone();
        check("gravity", g.as_slice(), self.v(&st["gravity"]).as_slice());
        let nle = nonlinear_effects(model, &mut ws, &q, &v).unwrap().clone();
        check("nle", nle.as_slice(), self.v(&st["nle"]).as_slice());
        let m = mass_matrix(model, &mut ws, &q).unwrap().clone();
        check("crba", m.as_slice(), self.m(&st["mass_matrix"]).as_slice());
        let c = coriolis_matrix(model, &mut ws, &q, &v).unwrap().clone();
        check(
            "coriolis",
            c.as_slice(),
            self.m(&st["coriolis_matrix"]).as_slice(),
        );
        let jacobian = joint_jacobians(model, &mut ws, &q).unwrap();
        let theirs = matrix(&st["joint_jacobians"]);
        let mut reordered = DMatrix::zeros(6, model.nv());
        for c in 0..model.nv() {
            reordered.set_column(self.v_map[c], &theirs.column(c));
        }
        check("joint jacobians", jacobian.as_slice(), reordered.as_slice());
        if !st["ddq"].is_null() && model.nv() > 0 {
            let tau_in = self.v(&st["tau_in"]);
            let m_ref = self.m(&st["mass_matrix"]);
            let rhs = &tau_in - self.v(&st["nle"]);
            let eigen = m_ref.symmetric_eigenvalues();
            let condition = eigen.amax() / eigen.amin();
            match forward_dynamics(model, &mut ws, &q, &v, &tau_in) {
                Ok(ddq) if condition < 1e6 => {
                    let theirs = self.v(&st["ddq"]);
                    check("forward dynamics", ddq.as_slice(), theirs.as_slice());
                }
                Ok(ddq) => {
                    let residual = (&m_ref * ddq - &rhs).amax();
                    let e = residual / (m_ref.amax() * ddq.amax() + rhs.amax());
                    if exceeds(e, TOLERANCE) {
                        off.push(format!("forward dynamics: backward error {e:.1e}"));
                    }
                }
                Err(e) => {
                    if exceeds(eigen.min(), 1e-12 * eigen.max()) {
                        off.push(format!("forward dynamics: {e}"));
                    }
                }
            }
        }
        forward_kinematics(model, &mut ws, &q).unwrap();
        for (k, p) in st["joint_placements"]
            .as_array()
            .unwrap()
            .iter()
            .enumerate()
        {
            let body = ws.body_placement(self.body_map[k]);
            let t = numbers(&p["translation"]);
            let r = matrix(&p["rotation"]);
            let r = Matrix3::from_fn(|i, j| r[(i, j)]);
            let e = (body.translation - Vector3::new(t[0], t[1], t[2])).amax()
                + (body.rotation - r).amax();
            if exceeds(
                e,
                TOLERANCE * (1.0 + t.iter().fold(0.0f64, |m, x| m.max(x.abs()))),
            ) {
                off.push(format!("placement of joint {k} off by {e:.1e}"));
            }
        }
        off
    }
}

/// The fixture's states compared; the failures, each prefixed with `label`.
fn compare_fixture(fx: &Value, label: &str) -> Result<Model, Vec<String>> {
    let c = case(fx).map_err(|e| vec![format!("{label}: {e}")])?;
    let failures: Vec<String> = fx["states"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
        .flat_map(|(s, st)| {
            c.compare(st)
                .into_iter()
                .map(move |off| format!("{label}, state {s}: {off}"))
        })
        .collect();
    if failures.is_empty() {
        Ok(c.model)
    } else {
        Err(failures)
    }
}

#[test]
fn committed_free_flyer_fixtures_match_pinocchio() {
    let mut failures = Vec::new();
    for robot in ["solo12", "anymal_c", "g1"] {
        let path = repo_root().join(format!("tests/fixtures/pinocchio/floating/{robot}.json"));
        let fx: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        match compare_fixture(&fx, robot) {
            Ok(model) => assert!(model.is_floating() && model.nq() == model.nv() + 1),
            Err(f) => failures.extend(f),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
#[ignore = "needs SEA_CORPUS_REFERENCE (tools/pinocchio_corpus.py); run with --include-ignored"]
fn every_urdf_pinocchio_loads_matches_it() {
    let Some(dir) = std::env::var_os("SEA_CORPUS_REFERENCE").map(PathBuf::from) else {
        panic!(
            "the corpus test has nothing to compare: set SEA_CORPUS_REFERENCE to the output \
             directory of tools/pinocchio_corpus.py (made in a venv with \
             tools/requirements-reference.txt)"
        );
    };
    let index: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("index.json")).unwrap()).unwrap();
    let entries = index["entries"].as_array().unwrap();
    let mut failures = Vec::new();
    let (mut compared, mut floating) = (0, 0);
    for entry in entries {
        let rel = entry["relative"].as_str().unwrap();
        let base = if entry["floating"].as_bool().unwrap() {
            "free-flyer"
        } else {
            "fixed base"
        };
        let Some(file) = entry["fixture"].as_str() else {
            continue; // Pinocchio refuses it: nothing is required of us.
        };
        if rel.ends_with("romeo_laas_small.urdf") {
            let options = if entry["floating"].as_bool().unwrap() {
                LoadOptions::floating()
            } else {
                LoadOptions::default()
            };
            match Model::from_urdf_file_with(entry["urdf"].as_str().unwrap(), options) {
                Err(e @ UrdfError::InertiaNotPositiveDefinite { .. })
                    if e.to_string().contains("_link") || e.to_string().contains("'body'") => {}
                other => failures.push(format!(
                    "{rel} ({base}): expected the refusal of a negative inertia, got {other:?}"
                )),
            }
            continue;
        }
        let fx: Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join(file)).unwrap()).unwrap();
        compared += 1;
        floating += usize::from(entry["floating"].as_bool().unwrap());
        if let Err(f) = compare_fixture(&fx, &format!("{rel} ({base})")) {
            failures.extend(f);
        }
    }
    eprintln!(
        "corpus: {compared} models compared ({floating} with a free-flyer) of {} entries",
        entries.len()
    );
    assert!(
        compared >= 60 && floating >= 3,
        "too few models compared: {compared}"
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
