//! Array conversion shared by the bindings, and `burnish.BurnishError`.

use std::borrow::Cow;

use numpy::{
    AllowTypeChange, IxDyn, PyArray1, PyArrayDyn, PyArrayLike, PyArrayMethods,
    PyUntypedArrayMethods,
};
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

create_exception!(
    burnish,
    BurnishError,
    PyValueError,
    "Bad input or an impossible request; the message is the Burnish library's (it names the input \
     and the value)."
);

/// Any array-like of real numbers, as float64 (NumPy converts lists, integers, float32). Complex
/// input is a `TypeError`: NumPy's cast would keep the real part with only a warning, and a spline
/// of complex values, or a joint angle of `1j`, would silently be something else.
pub struct Array<'py>(PyArrayLike<'py, f64, IxDyn, AllowTypeChange>);

impl<'py> std::ops::Deref for Array<'py> {
    type Target = PyArrayLike<'py, f64, IxDyn, AllowTypeChange>;
    fn deref(&self) -> &Self::Target {
        &self.0
    }
}

fn complex_error() -> PyErr {
    pyo3::exceptions::PyTypeError::new_err(
        "complex values are not supported (pass the real part, e.g. np.real(x), if that is meant)",
    )
}

impl<'a, 'py> FromPyObject<'a, 'py> for Array<'py> {
    type Error = PyErr;

    fn extract(ob: pyo3::Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        use numpy::{PyArrayDescrMethods, PyUntypedArray, dtype};
        if ob.is_none() {
            return Err(pyo3::exceptions::PyTypeError::new_err(
                "expected an array of numbers, got None",
            ));
        }
        let py = ob.py();
        // NumPy's conversion errors ("could not convert string to float: 'abc'") are ValueErrors
        // that name no argument; as TypeErrors pyo3 prefixes them with the argument's name.
        let not_numbers = |e: PyErr| {
            if e.is_instance_of::<pyo3::exceptions::PyValueError>(py) {
                pyo3::exceptions::PyTypeError::new_err(format!(
                    "expected an array of numbers: {}",
                    e.value(py)
                ))
            } else {
                e
            }
        };
        // float64 arrays, the common case, go straight through.
        if let Ok(a) = ob.cast::<PyUntypedArray>() {
            if a.dtype().is_equiv_to(&dtype::<f64>(py)) {
                return Ok(Array(ob.extract()?));
            }
            if a.dtype().kind() == b'c' {
                return Err(complex_error());
            }
            return Ok(Array(ob.extract().map_err(not_numbers)?));
        }
        // Lists, tuples and scalars: let NumPy find their type first.
        let a = py
            .import("numpy")?
            .call_method1("asarray", (ob,))
            .map_err(not_numbers)?;
        if a.cast::<PyUntypedArray>()?.dtype().kind() == b'c' {
            return Err(complex_error());
        }
        Ok(Array(a.extract().map_err(not_numbers)?))
    }
}

/// A library error as `BurnishError`.
pub fn err(e: burnish::Error) -> PyErr {
    BurnishError::new_err(e.to_string())
}

/// `BurnishError` with `what: reason`, the library's message format.
pub fn invalid(what: &str, reason: impl std::fmt::Display) -> PyErr {
    BurnishError::new_err(format!("{what}: {reason}"))
}

/// The values of `a` in C (row-major) order: the array's own memory when it is C-contiguous (no
/// copy), a copy otherwise (a transposed or strided view).
pub fn values<'a>(a: &'a Array<'_>) -> Cow<'a, [f64]> {
    if a.is_c_contiguous()
        && let Ok(s) = a.as_slice()
    {
        return Cow::Borrowed(s);
    }
    Cow::Owned(a.as_array().iter().copied().collect())
}

/// The shape as `(2, 3)` for messages.
pub fn shape_text(shape: &[usize]) -> String {
    match shape {
        [one] => format!("({one},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// A batch of fixed-size items: shape `item` (one) or `(N,) + item` (a batch of N).
pub struct Batch<'a> {
    /// The values, `count * item_len`, row-major.
    pub data: Cow<'a, [f64]>,
    /// Number of items.
    pub count: usize,
    /// True for a single item (no batch axis).
    pub single: bool,
}

/// Reads `a` as one item of shape `item` or a batch `(N,) + item`, finite; errors name `name`.
pub fn batch<'a>(a: &'a Array<'_>, name: &str, item: &[usize]) -> PyResult<Batch<'a>> {
    let shape = a.shape();
    let single = shape == item;
    let batched = shape.len() == item.len() + 1 && &shape[1..] == item;
    if !(single || batched) {
        let mut with_n = vec!["N".to_string()];
        with_n.extend(item.iter().map(|d| d.to_string()));
        return Err(invalid(
            name,
            format!(
                "expected shape {} or ({}), got {}",
                shape_text(item),
                with_n.join(", "),
                shape_text(shape)
            ),
        ));
    }
    let data = values(a);
    let per: usize = item.iter().product();
    check_finite(name, &data, per)?;
    Ok(Batch {
        count: if single { 1 } else { shape[0] },
        data,
        single,
    })
}

/// Every value finite, else an error naming the item and the entry.
pub fn check_finite(name: &str, data: &[f64], per: usize) -> PyResult<()> {
    // A branch-free scan first (it vectorises); the position only on failure.
    if data.iter().fold(true, |ok, v| ok & v.is_finite()) {
        return Ok(());
    }
    let k = data.iter().position(|v| !v.is_finite()).unwrap_or(0);
    if data.len() <= per {
        // One item: its entry is the index (`q[2]`), not item 0's entry 2.
        return Err(invalid(
            &format!("{name}[{k}]"),
            format!("is not finite ({})", data[k]),
        ));
    }
    Err(invalid(
        &format!("{name}[{}]", k / per.max(1)),
        format!("entry {} is not finite ({})", k % per.max(1), data[k]),
    ))
}

/// `data` as a NumPy array of shape `shape` (moved, not copied).
pub fn to_array<'py>(
    py: Python<'py>,
    data: Vec<f64>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    PyArray1::from_vec(py, data).reshape(shape)
}

/// At least this many items make a batch worth splitting over the cores.
pub const PARALLEL_MIN: usize = 4096;

/// A Python value as JSON, for the library's serde-typed requests: `None`, `bool`, `int`, `float`,
/// `str`, `os.PathLike` (as its path), dicts with string keys, lists, tuples, NumPy arrays and NumPy
/// scalars. `path` names the value in errors (`tool.sigma_mm`). Non-finite floats are refused here:
/// JSON cannot hold them; so are values nested deeper than [`MAX_JSON_DEPTH`].
pub fn to_json(obj: &Bound<'_, PyAny>, path: &str) -> PyResult<serde_json::Value> {
    to_json_at(obj, path, 0)
}

/// Deepest nesting of lists and dicts [`to_json`] converts. The requests nest a few levels; the
/// conversion recurses once per level, and a list nested 20 000 deep (or one that contains itself)
/// overflowed the stack and killed the interpreter. serde_json's own parser stops at 128.
pub const MAX_JSON_DEPTH: usize = 64;

fn to_json_at(obj: &Bound<'_, PyAny>, path: &str, depth: usize) -> PyResult<serde_json::Value> {
    use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
    use serde_json::Value;
    if depth > MAX_JSON_DEPTH {
        // The path itself has a level per `[i]`: shown to its first 80 characters.
        let shown = match path.char_indices().nth(80) {
            Some((i, _)) => format!("{}...", &path[..i]),
            None => path.to_string(),
        };
        return Err(invalid(
            &shown,
            format!("nests lists or dicts more than {MAX_JSON_DEPTH} levels deep"),
        ));
    }
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if obj.is_instance_of::<PyBool>() {
        return Ok(Value::Bool(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() {
        if let Ok(i) = obj.extract::<i64>() {
            return Ok(Value::from(i));
        }
        if let Ok(u) = obj.extract::<u64>() {
            return Ok(Value::from(u));
        }
        return Err(invalid(path, format!("integer {obj} is out of range")));
    }
    if obj.is_instance_of::<PyFloat>() {
        let x: f64 = obj.extract()?;
        return serde_json::Number::from_f64(x)
            .map(Value::Number)
            .ok_or_else(|| invalid(path, format!("must be finite, got {x}")));
    }
    if obj.is_instance_of::<PyString>() {
        return Ok(Value::String(obj.extract()?));
    }
    if obj.is_instance_of::<PyDict>() {
        let mut map = serde_json::Map::new();
        for (k, v) in obj.cast::<PyDict>()?.iter() {
            let key: String = k
                .extract()
                .map_err(|_| invalid(path, format!("keys must be strings, got {k}")))?;
            let sub = join(path, &key);
            map.insert(key, to_json_at(&v, &sub, depth + 1)?);
        }
        return Ok(Value::Object(map));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut out = Vec::new();
        for (i, v) in obj.try_iter()?.enumerate() {
            out.push(to_json_at(&v?, &format!("{path}[{i}]"), depth + 1)?);
        }
        return Ok(Value::Array(out));
    }
    let py = obj.py();
    let numpy = py.import("numpy")?;
    if obj.is_instance(&numpy.getattr("ndarray")?)? {
        return to_json_at(&obj.call_method0("tolist")?, path, depth);
    }
    if obj.is_instance(&numpy.getattr("generic")?)? {
        return to_json_at(&obj.call_method0("item")?, path, depth);
    }
    if let Ok(p) = py.import("os")?.call_method1("fspath", (obj,)) {
        return to_json_at(&p, path, depth);
    }
    Err(invalid(
        path,
        format!(
            "must be a number, string, list or dict, got {}",
            obj.get_type().name()?
        ),
    ))
}

/// The key path `path.key`; a `path` that is empty or ends in a space (`"config dict: "`) is a
/// prefix of the message, not a key.
fn join(path: &str, key: &str) -> String {
    if path.is_empty() || path.ends_with(' ') {
        format!("{path}{key}")
    } else {
        format!("{path}.{key}")
    }
}

/// A serde-typed request from JSON made by [`to_json`]; an error names the key path under
/// `path` as [`to_json`] does (`"tool.sigma_mm: invalid type ..."`).
pub fn from_json<T: serde::de::DeserializeOwned>(
    value: serde_json::Value,
    path: &str,
) -> PyResult<T> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let at = e.path().to_string();
        let inner = burnish::error::plain_serde_message(&e.into_inner().to_string(), "a dict");
        let place = if at == "." {
            path.trim_end_matches([' ', ':']).to_string()
        } else {
            join(path, &at)
        };
        invalid(&place, burnish::error::shorten(&inner))
    })
}

/// A library result as Python objects through its `Serialize`, exactly as `json.loads` would read
/// the CLI's JSON of it: dicts, lists (also for fixed-size arrays, which pythonize would make
/// tuples), numbers, and None where a number is not finite.
pub fn to_py<'py, T: serde::Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    let json = serde_json::to_value(value).map_err(|e| invalid("result", e))?;
    pythonize::pythonize(py, &json).map_err(|e| invalid("result", e))
}

/// A NumPy array of shape `(rows, 3)` from points, copied once.
pub fn points_array<'py>(
    py: Python<'py>,
    points: impl ExactSizeIterator<Item = [f64; 3]>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let n = points.len();
    let mut flat = Vec::with_capacity(3 * n);
    for p in points {
        flat.extend_from_slice(&p);
    }
    to_array(py, flat, &[n, 3])
}

/// Reads `a` as an array of exactly `ndim` axes whose trailing axes are `trailing` (any leading
/// length), finite; returns the values and the leading length. Errors name `name`.
pub fn exact<'a>(
    a: &'a Array<'_>,
    name: &str,
    trailing: &[usize],
) -> PyResult<(Cow<'a, [f64]>, usize)> {
    let shape = a.shape();
    if shape.len() != trailing.len() + 1 || shape[1..] != *trailing {
        let mut want = vec!["N".to_string()];
        want.extend(trailing.iter().map(|d| d.to_string()));
        let want = if want.len() == 1 {
            "(N,)".to_string()
        } else {
            format!("({})", want.join(", "))
        };
        return Err(invalid(
            name,
            format!("expected shape {want}, got {}", shape_text(shape)),
        ));
    }
    let data = values(a);
    check_finite(name, &data, trailing.iter().product())?;
    Ok((data, shape[0]))
}
