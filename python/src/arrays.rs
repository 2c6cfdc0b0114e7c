//! numpy ⇄ nalgebra, in one place: float64 arrays in (any strides), new float64 arrays out,
//! every result checked finite.

use crate::errors::raise;
use nalgebra::{DMatrix, DVector};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

/// Copies the 1-D float64 array `x` into `into` (which has the length the model needs),
/// or a `ModelError` naming `argument` and both lengths. A contiguous array is copied
/// straight (`to_vec`: no entry in numpy's borrow registry, whose bookkeeping cost more
/// than the RNEA of a 7-DOF arm); any other through a read-only view.
pub fn read_vector(
    argument: &str,
    x: &Bound<'_, PyArray1<f64>>,
    into: &mut DVector<f64>,
    counted: &str,
) -> PyResult<()> {
    if x.len() != into.len() {
        return Err(raise(
            "ModelError",
            format!(
                "argument '{argument}' has length {}, expected {} (the model's number of {counted})",
                x.len(),
                into.len()
            ),
        ));
    }
    match x.to_vec() {
        Ok(values) => into.as_mut_slice().copy_from_slice(&values),
        Err(_) => {
            let view = x.try_readonly()?;
            into.iter_mut()
                .zip(view.as_array().iter())
                .for_each(|(a, b)| *a = *b);
        }
    }
    Ok(())
}

/// A `ModelError` if an entry of `values` is not finite, naming `quantity` and the entry.
pub fn check_finite(quantity: &str, values: &[f64], columns: usize) -> PyResult<()> {
    match values.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(k) => Err(raise(
            "ModelError",
            format!(
                "{quantity} is not finite at entry {} ({}): check the inputs (NaN or ∞) and the model",
                if columns > 1 {
                    format!("[{}, {}]", k % (values.len() / columns), k / (values.len() / columns))
                } else {
                    format!("[{k}]")
                },
                values[k]
            ),
        )),
    }
}

/// A new 1-D array of `v`, checked finite.
pub fn vector<'py>(
    py: Python<'py>,
    quantity: &str,
    v: &DVector<f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    check_finite(quantity, v.as_slice(), 1)?;
    Ok(PyArray1::from_slice(py, v.as_slice()))
}

/// A new 2-D (row-major) array of `m`, checked finite.
pub fn matrix<'py>(
    py: Python<'py>,
    quantity: &str,
    m: &DMatrix<f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    check_finite(quantity, m.as_slice(), m.ncols())?;
    Ok(Array2::from_shape_fn(m.shape(), |(i, j)| m[(i, j)]).into_pyarray(py))
}

/// A column of a recording as a 1-D array, without a copy.
pub fn column(py: Python<'_>, values: Vec<f64>) -> Bound<'_, PyArray1<f64>> {
    values.into_pyarray(py)
}
