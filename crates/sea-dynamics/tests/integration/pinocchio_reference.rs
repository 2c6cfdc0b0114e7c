//! Every algorithm against Pinocchio 4.1 on published URDFs.
//!
//! The fixtures in `tests/fixtures/pinocchio/` were computed by `tools/pinocchio_reference.py`
//! with Pinocchio (PyPI `pin`), an independent implementation, on six published robots of
//! different structure (serial arms, a branching hand and a quadruped held at the base,
//! prismatic and continuous joints, fixed joints with rpy offsets, a mimic joint). Joints
//! are matched by name, so the test also checks that our coordinate order is reported
//! correctly. Tolerance: 1e-9 relative to the largest entry of each quantity.

use crate::support::repo_root;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use sea_dynamics::*;
use serde_json::Value;

struct Fixture {
    json: Value,
    model: Model,
    /// perm[k] = our coordinate of fixture joint k.
    perm: Vec<usize>,
}

fn load(robot: &str) -> Fixture {
    let path = repo_root().join(format!("tests/fixtures/pinocchio/{robot}.json"));
    let json: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let urdf = repo_root().join(json["urdf"].as_str().unwrap());
    // The Allegro hand's fingertip inertias break the triangle inequality in the published
    // model (a warning); everything else loads with the strict checks.
    let options = LoadOptions::strict().with_strict(robot != "allegro");
    let g: Vec<f64> = json["gravity"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let model = Model::from_urdf_file_with(&urdf, options)
        .unwrap()
        .with_gravity(Vector3::new(g[0], g[1], g[2]));
    let names: Vec<&str> = json["joint_names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_str().unwrap())
        .collect();
    assert_eq!(names.len(), model.nv(), "{robot}: number of coordinates");
    let perm = names
        .iter()
        .map(|n| {
            model
                .joint_index(n)
                .unwrap_or_else(|| panic!("{robot}: joint {n}"))
        })
        .collect();
    Fixture { json, model, perm }
}

fn vec_of(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn rows_of(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().unwrap().iter().map(vec_of).collect()
}

impl Fixture {
    /// A fixture vector in our coordinate order.
    fn ours(&self, v: &Value) -> DVector<f64> {
        let f = vec_of(v);
        let mut out = DVector::zeros(f.len());
        for (k, x) in f.iter().enumerate() {
            out[self.perm[k]] = *x;
        }
        out
    }
    /// A fixture n×n matrix in our coordinate order.
    fn ours_matrix(&self, v: &Value) -> DMatrix<f64> {
        let rows = rows_of(v);
        let n = rows.len();
        let mut out = DMatrix::zeros(n, n);
        for (r, row) in rows.iter().enumerate() {
            for (c, x) in row.iter().enumerate() {
                out[(self.perm[r], self.perm[c])] = *x;
            }
        }
        out
    }
    /// A fixture 6×n Jacobian in our column order.
    fn ours_jacobian(&self, v: &Value) -> DMatrix<f64> {
        let rows = rows_of(v);
        let n = rows[0].len();
        let mut out = DMatrix::zeros(6, n);
        for (r, row) in rows.iter().enumerate() {
            for (c, x) in row.iter().enumerate() {
                out[(r, self.perm[c])] = *x;
            }
        }
        out
    }
}

fn assert_close(what: &str, got: &DMatrix<f64>, expected: &DMatrix<f64>) {
    assert_eq!(got.shape(), expected.shape(), "{what}: shape");
    let scale = expected.amax().max(1e-300);
    let err = (got - expected).amax();
    assert!(
        err <= 1e-9 * scale + 1e-14,
        "{what}: max error {err:e} vs scale {scale:e}\n got {got}\n expected {expected}"
    );
}

fn assert_close_vec(what: &str, got: &DVector<f64>, expected: &DVector<f64>) {
    let (g, e) = (
        DMatrix::from_column_slice(got.len(), 1, got.as_slice()),
        DMatrix::from_column_slice(expected.len(), 1, expected.as_slice()),
    );
    assert_close(what, &g, &e);
}

const ROBOTS: [&str; 6] = ["xarm7", "panda", "ur5", "solo12", "allegro", "kinova"];

fn for_each_state(mut check: impl FnMut(&str, &Fixture, usize, &Value)) {
    for robot in ROBOTS {
        let fixture = load(robot);
        for (k, state) in fixture.json["states"]
            .as_array()
            .unwrap()
            .iter()
            .enumerate()
        {
            check(robot, &fixture, k, state);
        }
    }
}

#[test]
fn inverse_dynamics_gravity_and_nonlinear_effects() {
    for_each_state(|robot, f, k, s| {
        let mut ws = Workspace::new(&f.model);
        let (q, v, a) = (f.ours(&s["q"]), f.ours(&s["v"]), f.ours(&s["a"]));
        let tau = rnea(&f.model, &mut ws, &q, &v, &a).unwrap().clone();
        assert_close_vec(&format!("{robot}[{k}] rnea"), &tau, &f.ours(&s["tau"]));
        let g = gravity(&f.model, &mut ws, &q).unwrap().clone();
        assert_close_vec(&format!("{robot}[{k}] gravity"), &g, &f.ours(&s["gravity"]));
        let nle = nonlinear_effects(&f.model, &mut ws, &q, &v)
            .unwrap()
            .clone();
        assert_close_vec(&format!("{robot}[{k}] nle"), &nle, &f.ours(&s["nle"]));
    });
}

#[test]
fn inverse_dynamics_with_external_wrenches() {
    for_each_state(|robot, f, k, s| {
        let mut ws = Workspace::new(&f.model);
        let (q, v, a) = (f.ours(&s["q"]), f.ours(&s["v"]), f.ours(&s["a"]));
        // Pinocchio's fext: one wrench per joint in the joint's local frame, linear first.
        let mut external = vec![Force::zero(); f.model.nv()];
        for (j, w) in rows_of(&s["fext"]).iter().enumerate() {
            external[f.perm[j]] = Force::new(
                Vector3::new(w[3], w[4], w[5]),
                Vector3::new(w[0], w[1], w[2]),
            );
        }
        let tau = rnea_with_external_forces(&f.model, &mut ws, &q, &v, &a, &external)
            .unwrap()
            .clone();
        assert_close_vec(
            &format!("{robot}[{k}] rnea fext"),
            &tau,
            &f.ours(&s["tau_fext"]),
        );
    });
}

#[test]
fn mass_matrix_coriolis_and_forward_dynamics() {
    for_each_state(|robot, f, k, s| {
        let mut ws = Workspace::new(&f.model);
        let (q, v) = (f.ours(&s["q"]), f.ours(&s["v"]));
        let m = mass_matrix(&f.model, &mut ws, &q).unwrap().clone();
        assert_close(
            &format!("{robot}[{k}] mass matrix"),
            &m,
            &f.ours_matrix(&s["mass_matrix"]),
        );
        let c = coriolis_matrix(&f.model, &mut ws, &q, &v).unwrap().clone();
        assert_close(
            &format!("{robot}[{k}] coriolis"),
            &c,
            &f.ours_matrix(&s["coriolis_matrix"]),
        );
        let (m2, nle2) = mass_matrix_and_nonlinear_effects(&f.model, &mut ws, &q, &v).unwrap();
        assert_close(
            &format!("{robot}[{k}] fused mass matrix"),
            m2,
            &f.ours_matrix(&s["mass_matrix"]),
        );
        assert_close_vec(&format!("{robot}[{k}] fused nle"), nle2, &f.ours(&s["nle"]));
        let ddq = forward_dynamics(&f.model, &mut ws, &q, &v, &f.ours(&s["tau_in"]))
            .unwrap()
            .clone();
        assert_close_vec(
            &format!("{robot}[{k}] forward dynamics"),
            &ddq,
            &f.ours(&s["ddq"]),
        );
    });
}

#[test]
fn frame_placements_and_jacobians() {
    for_each_state(|robot, f, k, s| {
        let mut ws = Workspace::new(&f.model);
        let q = f.ours(&s["q"]);
        frame_placements(&f.model, &mut ws, &q).unwrap();
        for (name, p) in s["frame_placements"].as_object().unwrap() {
            let id = f
                .model
                .frame_index(name)
                .unwrap_or_else(|| panic!("{robot}: frame {name}"));
            let t = vec_of(&p["translation"]);
            let r = rows_of(&p["rotation"]);
            let placement = ws.frame_placement(id);
            let expected_r = Matrix3::from_fn(|i, j| r[i][j]);
            let expected_t = Vector3::new(t[0], t[1], t[2]);
            assert!(
                (placement.rotation - expected_r).amax() < 1e-9,
                "{robot}[{k}] {name} rotation"
            );
            assert!(
                (placement.translation - expected_t).amax() < 1e-9 * expected_t.amax().max(1.0),
                "{robot}[{k}] {name} translation"
            );
        }
        for (name, jac) in s["frame_jacobians"].as_object().unwrap() {
            let id = f.model.frame_index(name).unwrap();
            for (key, convention) in [
                ("world", JacobianFrame::World),
                ("local", JacobianFrame::Local),
                ("local_world_aligned", JacobianFrame::LocalWorldAligned),
            ] {
                let j = frame_jacobian(&f.model, &mut ws, &q, id, convention)
                    .unwrap()
                    .clone();
                assert_close(
                    &format!("{robot}[{k}] {name} jacobian {key}"),
                    &j,
                    &f.ours_jacobian(&jac[key]),
                );
            }
        }
    });
}

#[test]
fn joint_kinds_and_mimic_are_reported() {
    for robot in ROBOTS {
        let f = load(robot);
        let types: Vec<&str> = f.json["joint_types"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_str().unwrap())
            .collect();
        let mimic: Vec<&str> = f.json["mimic_joints"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_str().unwrap())
            .collect();
        for (k, t) in types.iter().enumerate() {
            let info = &f.model.joints()[f.perm[k]];
            assert_eq!(info.kind.as_str(), *t, "{robot}: {}", info.name);
            assert_eq!(
                info.mimic.is_some(),
                mimic.contains(&info.name.as_str()),
                "{robot}: mimic {}",
                info.name
            );
        }
    }
}
