//! `burnish.make_interp_spline` and `burnish.BSpline`: SciPy's interpolating B-splines for odd
//! degrees 3, 5 and 7, computed by `burnish::interp::BSpline::make_interp`.

use burnish::interp::{BSplineView, EndConditions, EndDerivative, OutOfRange};
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PySequence, PyString};
use rayon::prelude::*;

use crate::convert::{
    Array, BurnishError, PARALLEL_MIN, err, invalid, shape_text, to_array, values,
};

/// An interpolating B-spline of degree ``k`` (3, 5 or 7), as SciPy's ``BSpline``: knots ``t``
/// (shape (nt + k + 1,)), coefficients ``c`` (shape (nt,) + the trailing shape of ``y``).
///
/// Calling it, ``spl(x, nu=0)``, evaluates the ``nu``-th derivative at ``x`` (any shape): the
/// result has shape ``x.shape + c.shape[1:]``. Outside the base interval ``[t[k], t[nt]]`` the end
/// polynomial pieces continue (``extrapolate=True``, SciPy's default) or the result is NaN
/// (``extrapolate=False``). ``t`` and ``c`` are read-only arrays that own the spline's storage.
#[pyclass(module = "burnish", name = "BSpline")]
pub struct BSpline {
    t: Py<PyArray1<f64>>,
    c: Py<PyArrayDyn<f64>>,
    k: usize,
    /// Channels: the product of the trailing shape.
    dim: usize,
    extrapolate: bool,
}

#[pymethods]
impl BSpline {
    /// The knot vector, shape (nt + k + 1,) [s or the unit of x].
    #[getter]
    fn t(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.t.clone_ref(py)
    }

    /// The coefficients, shape (nt,) + the trailing shape of y.
    #[getter]
    fn c(&self, py: Python<'_>) -> Py<PyArrayDyn<f64>> {
        self.c.clone_ref(py)
    }

    /// The degree.
    #[getter]
    fn k(&self) -> usize {
        self.k
    }

    /// The interpolation axis of the coefficients (always 0, as make_interp_spline leaves it).
    #[getter]
    fn axis(&self) -> usize {
        0
    }

    /// Whether evaluation outside the base interval extrapolates (True) or gives NaN (False).
    #[getter]
    fn get_extrapolate(&self) -> bool {
        self.extrapolate
    }

    #[setter]
    fn set_extrapolate(&mut self, value: bool) {
        self.extrapolate = value;
    }

    /// The ``nu``-th derivative at ``x`` (shape ``x.shape + c.shape[1:]``); ``extrapolate``
    /// overrides the attribute of the same name for this call.
    #[pyo3(signature = (x, nu=0, extrapolate=None))]
    fn __call__<'py>(
        &self,
        py: Python<'py>,
        x: Array<'py>,
        nu: i64,
        extrapolate: Option<bool>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        if nu < 0 {
            return Err(invalid(
                "nu",
                format!("the derivative order must be 0 or more, got {nu}"),
            ));
        }
        let mode = if extrapolate.unwrap_or(self.extrapolate) {
            OutOfRange::Extrapolate
        } else {
            OutOfRange::Nan
        };
        let times = values(&x);
        let mut shape = x.shape().to_vec();
        let c = self.c.bind(py);
        shape.extend_from_slice(&c.shape()[1..]);
        let t = self.t.bind(py).readonly();
        let c = c.readonly();
        let (knots, coefs) = (
            t.as_slice().map_err(|e| invalid("t", e))?,
            c.as_slice().map_err(|e| invalid("c", e))?,
        );
        let view = BSplineView::new(knots, coefs, self.k, self.dim).map_err(err)?;
        let dim = self.dim;
        let nu = nu as usize;
        let out = py.detach(|| {
            let mut out = vec![0.0; times.len() * dim];
            if times.len() >= PARALLEL_MIN {
                // Each chunk walks its own times forward: correct for any order, fast for sorted.
                const CHUNK: usize = 1 << 14;
                out.par_chunks_mut(CHUNK * dim)
                    .zip(times.par_chunks(CHUNK))
                    .for_each(|(o, x)| view.eval_sorted_with(x, nu, mode, o));
            } else {
                view.eval_sorted_with(&times, nu, mode, &mut out);
            }
            out
        });
        to_array(py, out, &shape)
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "BSpline(k={}, knots={}, c.shape={})",
            self.k,
            self.t.bind(py).len(),
            shape_text(self.c.bind(py).shape())
        )
    }
}

/// One side of ``bc_type``: None, ``"clamped"``, ``"natural"``, or an iterable of
/// ``(order, value)`` pairs, each value of ``dim`` numbers.
fn side(obj: &Bound<'_, PyAny>, which: &str, dim: usize) -> PyResult<Vec<EndDerivative>> {
    if obj.is_none() {
        return Ok(vec![]);
    }
    if let Ok(s) = obj.cast::<PyString>() {
        let s = s.to_cow()?;
        return match &*s {
            "clamped" => Ok(vec![EndDerivative::zero(1, dim)]),
            "natural" => Ok(vec![EndDerivative::zero(2, dim)]),
            other => Err(invalid(
                &format!("bc_type[{which}]"),
                format!("unknown boundary condition {other:?} (\"clamped\", \"natural\" or pairs)"),
            )),
        };
    }
    let bad = || {
        invalid(
            &format!("bc_type[{which}]"),
            "must be None, \"clamped\", \"natural\" or an iterable of (order, value) pairs",
        )
    };
    let mut out = Vec::new();
    for (i, pair) in obj.try_iter().map_err(|_| bad())?.enumerate() {
        let pair = pair?;
        let seq = pair.cast::<PySequence>().map_err(|_| bad())?;
        if seq.len()? != 2 {
            return Err(bad());
        }
        let order: i64 = seq.get_item(0)?.extract().map_err(|_| {
            invalid(
                &format!("bc_type[{which}][{i}]"),
                "the order must be an integer",
            )
        })?;
        let value: Array<'_> = seq.get_item(1)?.extract()?;
        let v = values(&value).into_owned();
        if v.len() != dim {
            return Err(invalid(
                &format!("bc_type[{which}][{i}]"),
                format!(
                    "the value must have the trailing shape of y ({dim} numbers), got shape {}",
                    shape_text(value.shape())
                ),
            ));
        }
        // Orders outside 1..=k are the library's errors; a negative one cannot be a usize.
        let order = usize::try_from(order).map_err(|_| {
            invalid(
                &format!("bc_type[{which}][{i}]"),
                format!("the order must be 1 or more, got {order}"),
            )
        })?;
        out.push(EndDerivative { order, values: v });
    }
    Ok(out)
}

/// SciPy's ``bc_type`` as end conditions.
fn conditions(bc: &Bound<'_, PyAny>, dim: usize) -> PyResult<EndConditions> {
    if bc.is_none() {
        return Ok(EndConditions::NotAKnot);
    }
    if let Ok(s) = bc.cast::<PyString>() {
        return match &*s.to_cow()? {
            "not-a-knot" => Ok(EndConditions::NotAKnot),
            "clamped" => Ok(EndConditions::clamped(dim)),
            "natural" => Ok(EndConditions::natural(dim)),
            "periodic" => Err(invalid(
                "bc_type",
                "\"periodic\" is not supported (None/\"not-a-knot\", \"clamped\", \"natural\" or \
                 pairs of (order, value) lists are)",
            )),
            other => Err(invalid(
                "bc_type",
                format!("unknown boundary condition {other:?}"),
            )),
        };
    }
    let two = bc
        .cast::<PySequence>()
        .ok()
        .filter(|s| s.len().ok() == Some(2))
        .ok_or_else(|| {
            invalid(
                "bc_type",
                "must be None, a string or a pair (left, right) of end conditions",
            )
        })?;
    let (left, right) = (two.get_item(0)?, two.get_item(1)?);
    if left.is_none() && right.is_none() {
        return Ok(EndConditions::NotAKnot);
    }
    Ok(EndConditions::Derivatives {
        start: side(&left, "0", dim)?,
        end: side(&right, "1", dim)?,
    })
}

/// The interpolating B-spline of degree ``k`` through ``(x[i], y[i])``, as
/// ``scipy.interpolate.make_interp_spline`` builds it (same knots, coefficients and end
/// conditions) for odd ``k`` = 3, 5 or 7.
///
/// - ``x``: shape (n,), strictly increasing.
/// - ``y``: shape (n, ...) (along ``axis``); the spline has the trailing shape.
/// - ``k``: 3 (default), 5 or 7.
/// - ``t``: only None (SciPy's default knots).
/// - ``bc_type``: None or ``"not-a-knot"`` (default), ``"clamped"`` / ``"natural"`` (first /
///   second derivative zero at both ends; k = 3 only, as in SciPy), or ``(left, right)``, each None,
///   an alias or a list of ``(order, value)`` pairs, ``k - 1`` pairs in all.
/// - ``check_finite``: accepted for compatibility; the input is always checked.
///
/// Raises ``BurnishError`` (a ``ValueError``) with the reason, naming the input.
/// A library message about `make_interp` in the names of this function's arguments: the library's
/// times `t` are `x` here (`t` is SciPy's knot vector), its `degree` is `k`, its `start` and `end`
/// conditions are the two sides of `bc_type`, and its channel count comes from `y`.
fn scipy_names(m: &str) -> String {
    for (lib, ours) in [
        ("t: ", "x: "),
        ("degree: ", "k: "),
        ("start[", "bc_type[0]["),
        ("end[", "bc_type[1]["),
        ("start: ", "bc_type[0]: "),
        ("end: ", "bc_type[1]: "),
        ("dim: ", "y: "),
    ] {
        if let Some(rest) = m.strip_prefix(lib) {
            let rest = if lib == "t: " {
                rest.replace("t[", "x[")
            } else {
                rest.to_string()
            };
            return format!("{ours}{rest}");
        }
    }
    m.to_string()
}

#[pyfunction]
#[pyo3(signature = (x, y, k=3, t=None, bc_type=None, axis=0, check_finite=true))]
pub fn make_interp_spline<'py>(
    py: Python<'py>,
    x: Array<'py>,
    y: Bound<'py, PyAny>,
    k: i64,
    t: Option<Bound<'py, PyAny>>,
    bc_type: Option<Bound<'py, PyAny>>,
    axis: i64,
    check_finite: bool,
) -> PyResult<BSpline> {
    let _ = check_finite;
    if t.is_some_and(|t| !t.is_none()) {
        return Err(invalid(
            "t",
            "custom knot vectors are not supported: pass t=None for SciPy's default knots",
        ));
    }
    let k = usize::try_from(k).map_err(|_| invalid("k", format!("must be 3, 5 or 7, got {k}")))?;
    if x.ndim() != 1 {
        return Err(invalid(
            "x",
            format!("expected a 1-D array, got shape {}", shape_text(x.shape())),
        ));
    }
    // y with the interpolation axis first (numpy.moveaxis: a view).
    let y = if axis == 0 {
        y
    } else {
        let ndim: usize = y.getattr("ndim").and_then(|n| n.extract()).unwrap_or(1);
        let a = if axis < 0 { axis + ndim as i64 } else { axis };
        if a < 0 || a >= ndim as i64 {
            return Err(invalid(
                "axis",
                format!("{axis} is out of range for y with {ndim} dimensions"),
            ));
        }
        py.import("numpy")?.call_method1("moveaxis", (y, a, 0))?
    };
    let y: Array<'py> = y.extract()?;
    let ys = y.shape().to_vec();
    if ys.is_empty() || ys[0] != x.len() {
        return Err(invalid(
            "y",
            format!(
                "shape {} is incompatible with x of shape {} (y needs one row per node along axis {axis})",
                shape_text(&ys),
                shape_text(x.shape())
            ),
        ));
    }
    let trailing = ys[1..].to_vec();
    let dim: usize = trailing.iter().product();
    let bc = match &bc_type {
        Some(b) => conditions(b, dim)?,
        None => EndConditions::NotAKnot,
    };
    let (xs, yv) = (values(&x), values(&y));
    let (xs, yv): (&[f64], &[f64]) = (&xs, &yv);
    let spline = py
        .detach(|| burnish::interp::BSpline::make_interp(xs, yv, dim, k, &bc))
        .map_err(|e| BurnishError::new_err(scipy_names(&e.to_string())))?;
    let (knots, coefs) = spline.into_parts();
    let nt = coefs.len() / dim.max(1);
    let mut cshape = vec![nt];
    cshape.extend_from_slice(&trailing);
    let t = PyArray1::from_vec(py, knots);
    let c = to_array(py, coefs, &cshape)?;
    // SciPy's arrays are writeable; these are the evaluation's storage, so writes are refused
    // (a copy, np.array(spl.c), can be changed freely).
    t.readwrite().make_nonwriteable();
    c.readwrite().make_nonwriteable();
    Ok(BSpline {
        t: t.unbind(),
        c: c.unbind(),
        k,
        dim,
        extrapolate: true,
    })
}
