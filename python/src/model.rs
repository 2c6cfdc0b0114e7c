//! `sea.Model`: a URDF's rigid-body dynamics on float64 numpy arrays (sea-dynamics; the
//! conventions are Pinocchio's: q of nq entries, v and a of nv, a free-flyer's q = [x, y, z,
//! qx, qy, qz, qw, joints]).

use crate::arrays::{matrix, read_vector, vector};
use crate::errors::{raise, IntoPy, Kind};
use nalgebra::{DMatrix, DVector, Matrix4};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use sea_dynamics::{
    coriolis_matrix, forward_dynamics, frame_jacobian, frame_placements, gravity, mass_matrix,
    nonlinear_effects, rnea, JacobianFrame, LoadOptions, Model as RustModel, RootJoint, Workspace,
};
use std::sync::Mutex;

/// The buffers of the calls: the algorithms' workspace and the inputs copied from numpy.
struct State {
    ws: Workspace,
    q: DVector<f64>,
    v: DVector<f64>,
    a: DVector<f64>,
}

/// A robot's rigid-body model, loaded from a URDF.
///
/// Every method takes float64 numpy arrays (q of length ``nq``; v, a, tau of length ``nv``)
/// and returns new arrays; a wrong length raises ``sea.ModelError`` naming the argument,
/// and a result that is not finite raises it naming the quantity and the entry.
#[pyclass(module = "sea", frozen)]
pub struct Model {
    pub(crate) model: RustModel,
    state: Mutex<State>,
    urdf: String,
    source: String,
    floating: bool,
}

fn options(floating: bool) -> LoadOptions {
    let root = if floating {
        RootJoint::FreeFlyer
    } else {
        RootJoint::Fixed
    };
    LoadOptions::default().with_root(root)
}

impl Model {
    fn new(model: RustModel, urdf: String, source: String, floating: bool) -> Self {
        let state = State {
            ws: Workspace::new(&model),
            q: DVector::zeros(model.nq()),
            v: DVector::zeros(model.nv()),
            a: DVector::zeros(model.nv()),
        };
        Self {
            model,
            state: Mutex::new(state),
            urdf,
            source,
            floating,
        }
    }

    fn state(&self) -> std::sync::MutexGuard<'_, State> {
        // A panic while the lock was held leaves nothing half-written that a later call
        // reads before overwriting: every call fills the buffers it uses first.
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    fn frame(&self, frame: &str) -> PyResult<usize> {
        self.model.frame_index(frame).ok_or_else(|| {
            raise(
                "ModelError",
                format!("the robot has no frame '{frame}' (frames are its links and joints)"),
            )
        })
    }
}

fn q_v<'a>(
    s: &'a mut State,
    q: &Bound<'_, PyArray1<f64>>,
    v: Option<&Bound<'_, PyArray1<f64>>>,
) -> PyResult<&'a mut State> {
    read_vector("q", q, &mut s.q, "configuration coordinates (nq)")?;
    if let Some(v) = v {
        read_vector("v", v, &mut s.v, "velocity coordinates (nv)")?;
    }
    Ok(s)
}

#[pymethods]
impl Model {
    /// Loads a URDF file; ``floating=True`` puts a free-flyer between the world and the
    /// root link (nq = nv + 1). Raises ``sea.FileError`` (an ``OSError``) if the file
    /// cannot be read, ``sea.ModelError`` if it is no valid robot.
    #[staticmethod]
    #[pyo3(signature = (path, floating = false))]
    fn from_urdf(path: std::path::PathBuf, floating: bool) -> PyResult<Self> {
        let model = RustModel::from_urdf_file_with(&path, options(floating)).py(Kind::Model)?;
        // Kept for pickling; the file was just read whole.
        let urdf = std::fs::read_to_string(&path).map_err(|e| {
            raise(
                "FileError",
                format!("cannot read URDF file '{}': {e}", path.display()),
            )
        })?;
        Ok(Self::new(model, urdf, path.display().to_string(), floating))
    }

    /// Loads a URDF from its text (``source`` names it in errors).
    #[staticmethod]
    #[pyo3(signature = (urdf, floating = false, source = "<string>".to_string()))]
    fn from_urdf_str(urdf: String, floating: bool, source: String) -> PyResult<Self> {
        let model = RustModel::from_urdf_str_with(&urdf, options(floating))
            .map_err(|e| raise("ModelError", format!("{source}: {e}")))?;
        Ok(Self::new(model, urdf, source, floating))
    }

    /// Number of configuration coordinates.
    #[getter]
    fn nq(&self) -> usize {
        self.model.nq()
    }

    /// Number of velocity coordinates.
    #[getter]
    fn nv(&self) -> usize {
        self.model.nv()
    }

    /// The movable joints, in coordinate order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joint_names().map(String::from).collect()
    }

    /// The frames (links and joints) ``frame_placement`` and ``frame_jacobian`` accept.
    #[getter]
    fn frame_names(&self) -> Vec<String> {
        self.model.frames().iter().map(|f| f.name.clone()).collect()
    }

    /// True with a free-flyer root.
    #[getter]
    fn floating(&self) -> bool {
        self.floating
    }

    /// The load warnings (doubtful but accepted inertias, limits, mimics), as text.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.model
            .warnings()
            .iter()
            .map(|w| w.to_string())
            .collect()
    }

    /// The neutral configuration (zeros; the identity quaternion of a free-flyer).
    fn neutral_configuration<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        vector(
            py,
            "the neutral configuration",
            &self.model.neutral_configuration(),
        )
    }

    /// τ = M(q) a + C(q, v) v + g(q): inverse dynamics by the recursive Newton–Euler
    /// algorithm.
    fn rnea<'py>(
        &self,
        py: Python<'py>,
        q: Bound<'_, PyArray1<f64>>,
        v: Bound<'_, PyArray1<f64>>,
        a: Bound<'_, PyArray1<f64>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut guard = self.state();
        let s = q_v(&mut guard, &q, Some(&v))?;
        read_vector("a", &a, &mut s.a, "velocity coordinates (nv)")?;
        let tau = rnea(&self.model, &mut s.ws, &s.q, &s.v, &s.a).py(Kind::Model)?;
        vector(py, "rnea", tau)
    }

    /// g(q): the joint torques that hold the robot still against gravity.
    fn gravity<'py>(
        &self,
        py: Python<'py>,
        q: Bound<'_, PyArray1<f64>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut guard = self.state();
        let s = q_v(&mut guard, &q, None)?;
        let g = gravity(&self.model, &mut s.ws, &s.q).py(Kind::Model)?;
        vector(py, "gravity", g)
    }

    /// C(q, v) v + g(q).
    fn nonlinear_effects<'py>(
        &self,
        py: Python<'py>,
        q: Bound<'_, PyArray1<f64>>,
        v: Bound<'_, PyArray1<f64>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut guard = self.state();
        let s = q_v(&mut guard, &q, Some(&v))?;
        let h = nonlinear_effects(&self.model, &mut s.ws, &s.q, &s.v).py(Kind::Model)?;
        vector(py, "nonlinear_effects", h)
    }

    /// The Coriolis matrix C(q, v) (nv × nv), with Ṁ − 2C skew-symmetric.
    fn coriolis_matrix<'py>(
        &self,
        py: Python<'py>,
        q: Bound<'_, PyArray1<f64>>,
        v: Bound<'_, PyArray1<f64>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let mut guard = self.state();
        let s = q_v(&mut guard, &q, Some(&v))?;
        let c = coriolis_matrix(&self.model, &mut s.ws, &s.q, &s.v).py(Kind::Model)?;
        matrix(py, "coriolis_matrix", c)
    }

    /// The joint-space mass matrix M(q) (nv × nv) by the composite rigid-body algorithm.
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: Bound<'_, PyArray1<f64>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let mut guard = self.state();
        let s = q_v(&mut guard, &q, None)?;
        let m = mass_matrix(&self.model, &mut s.ws, &s.q).py(Kind::Model)?;
        matrix(py, "mass_matrix", m)
    }

    /// The accelerations M(q)⁻¹ (tau − C(q, v) v − g(q)).
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: Bound<'_, PyArray1<f64>>,
        v: Bound<'_, PyArray1<f64>>,
        tau: Bound<'_, PyArray1<f64>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut guard = self.state();
        let s = q_v(&mut guard, &q, Some(&v))?;
        read_vector("tau", &tau, &mut s.a, "velocity coordinates (nv)")?;
        let ddq = forward_dynamics(&self.model, &mut s.ws, &s.q, &s.v, &s.a).py(Kind::Model)?;
        vector(py, "forward_dynamics", ddq)
    }

    /// The world placement of ``frame`` (a link or joint name) at q, as a 4 × 4 homogeneous
    /// matrix.
    fn frame_placement<'py>(
        &self,
        py: Python<'py>,
        q: Bound<'_, PyArray1<f64>>,
        frame: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let f = self.frame(frame)?;
        let mut guard = self.state();
        let s = q_v(&mut guard, &q, None)?;
        frame_placements(&self.model, &mut s.ws, &s.q).py(Kind::Model)?;
        let p = s.ws.frame_placement(f);
        let mut h = Matrix4::identity();
        h.fixed_view_mut::<3, 3>(0, 0).copy_from(&p.rotation);
        h.fixed_view_mut::<3, 1>(0, 3).copy_from(&p.translation);
        matrix(
            py,
            "frame_placement",
            &DMatrix::from_column_slice(4, 4, h.as_slice()),
        )
    }

    /// The 6 × nv Jacobian of ``frame`` at q, rows linear then angular, in ``reference``:
    /// ``"local_world_aligned"`` (the frame origin's velocity and the angular velocity in
    /// world axes, the default), ``"local"`` (in the frame's axes) or ``"world"`` (spatial
    /// velocity in world coordinates) — Pinocchio's ``ReferenceFrame``.
    #[pyo3(signature = (q, frame, reference = "local_world_aligned"))]
    fn frame_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: Bound<'_, PyArray1<f64>>,
        frame: &str,
        reference: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let convention = match reference {
            "local_world_aligned" => JacobianFrame::LocalWorldAligned,
            "local" => JacobianFrame::Local,
            "world" => JacobianFrame::World,
            other => {
                return Err(raise(
                    "ModelError",
                    format!(
                        "argument 'reference' is '{other}'; it must be \"local_world_aligned\", \"local\" or \"world\""
                    ),
                ))
            }
        };
        let f = self.frame(frame)?;
        let mut guard = self.state();
        let s = q_v(&mut guard, &q, None)?;
        let j = frame_jacobian(&self.model, &mut s.ws, &s.q, f, convention).py(Kind::Model)?;
        matrix(py, "frame_jacobian", j)
    }

    fn __repr__(&self) -> String {
        format!(
            "sea.Model('{}', nq={}, nv={}, floating={})",
            self.source,
            self.model.nq(),
            self.model.nv(),
            if self.floating { "True" } else { "False" }
        )
    }

    /// Pickles as its URDF text (plain data): unpickled, it is the same model.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let this = slf.get();
        let ctor = py.get_type::<Model>().getattr("from_urdf_str")?;
        let args = PyTuple::new(
            py,
            [
                this.urdf.clone().into_pyobject(py)?.into_any(),
                this.floating.into_pyobject(py)?.to_owned().into_any(),
                this.source.clone().into_pyobject(py)?.into_any(),
            ],
        )?;
        Ok((ctor, args))
    }
}
