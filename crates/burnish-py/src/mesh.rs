//! `burnish.Mesh` (a triangle mesh of a part: loading, normals, defects, closest points) and
//! `burnish.toolpath(mesh, planner, **params)` (the passes of `burnish toolpath` as arrays).

use std::path::PathBuf;

use burnish::mesh::{MeshOptions, Units};
use burnish::toolpath::{PlannerParams, ToolParams, ToolpathRequest};
use burnish::{Real, math::Vec3};
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use rayon::prelude::*;

use crate::convert::{
    Array, PARALLEL_MIN, batch, err, from_json, invalid, points_array, to_array, to_json, to_py,
};

/// A triangle mesh of a part in the workpiece frame: vertices in metres, triangles as vertex
/// indices (counter-clockwise about the outward normal), unit face and vertex normals. Equal
/// vertices are merged at load, so STL triangle soups get a topology.
///
/// Build one with ``Mesh.load("part.stl", units="mm")`` (STL binary or ASCII, PLY ASCII or
/// binary, OBJ) or ``Mesh.from_arrays(vertices, triangles, units="m")``.
#[pyclass(module = "burnish", frozen)]
pub struct Mesh {
    pub(crate) mesh: burnish::mesh::Mesh,
}

fn options(units: &str, flip: bool, fix_winding: bool) -> PyResult<MeshOptions> {
    Ok(MeshOptions {
        units: Units::parse(units).map_err(err)?,
        flip,
        fix_winding,
        ..MeshOptions::default()
    })
}

fn vectors<'py>(py: Python<'py>, v: &[Vec3]) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    points_array(py, v.iter().map(|p| [p.x, p.y, p.z]))
}

#[pymethods]
impl Mesh {
    /// Loads a mesh file, the format chosen by the extension (``.stl``, ``.ply``, ``.obj``);
    /// ``units`` of the file's coordinates, ``"mm"`` (default) or ``"m"``; ``flip`` turns every
    /// triangle over (for files whose faces wind inward); ``fix_winding`` winds the faces of each
    /// piece coherently first (closed pieces outward, open ones to the side most faces had), as
    /// trimesh's ``repair.fix_winding``; the tool-path planner refuses a mesh wound
    /// inconsistently. Raises ``BurnishError`` naming the file
    /// and the place for unreadable, empty or truncated files, non-finite coordinates, indices out
    /// of range, no triangles, or a size that betrays the wrong units.
    #[staticmethod]
    #[pyo3(signature = (path, units="mm", flip=false, fix_winding=false))]
    fn load(
        py: Python<'_>,
        path: PathBuf,
        units: &str,
        flip: bool,
        fix_winding: bool,
    ) -> PyResult<Mesh> {
        let options = options(units, flip, fix_winding)?;
        let mesh = py
            .detach(|| burnish::mesh::Mesh::load(&path, &options))
            .map_err(err)?;
        Ok(Mesh { mesh })
    }

    /// A mesh from ``vertices`` (V, 3) in ``units`` (``"m"``, the default, or ``"mm"``) and
    /// ``triangles`` (T, 3) of vertex indices; ``name`` is used in errors; ``flip`` and
    /// ``fix_winding`` as in :meth:`load`.
    #[staticmethod]
    #[pyo3(signature = (vertices, triangles, units="m", flip=false, name="mesh", fix_winding=false))]
    fn from_arrays(
        py: Python<'_>,
        vertices: Array<'_>,
        triangles: &Bound<'_, PyAny>,
        units: &str,
        flip: bool,
        name: &str,
        fix_winding: bool,
    ) -> PyResult<Mesh> {
        let options = options(units, flip, fix_winding)?;
        let (v, _) = crate::convert::exact(&vertices, "vertices", &[3])?;
        let v: Vec<[Real; 3]> = v.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect();
        let t = indices(triangles)?;
        let mesh = py
            .detach(|| burnish::mesh::Mesh::from_triangles(name, &v, &t, &options))
            .map_err(err)?;
        Ok(Mesh { mesh })
    }

    /// The name given at load (the file path).
    #[getter]
    fn name(&self) -> &str {
        self.mesh.name()
    }

    /// Vertex positions in the workpiece frame, shape (V, 3) [m].
    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        vectors(py, self.mesh.vertices())
    }

    /// Triangles as vertex indices, shape (T, 3), int64.
    #[getter]
    fn triangles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let t = self.mesh.triangles();
        let flat: Vec<i64> = t.iter().flat_map(|t| t.map(i64::from)).collect();
        Ok(PyArray1::from_vec(py, flat)
            .reshape([t.len(), 3])?
            .into_any())
    }

    /// Unit face normals (right-hand rule; zero for degenerate triangles), shape (T, 3).
    #[getter]
    fn face_normals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        vectors(py, self.mesh.face_normals())
    }

    /// Unit angle-weighted vertex normals, shape (V, 3).
    #[getter]
    fn vertex_normals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        vectors(py, self.mesh.vertex_normals())
    }

    /// The bounding box, shape (2, 3): the lower and the upper corner [m].
    #[getter]
    fn bounds<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (lo, hi) = self.mesh.bounds();
        vectors(py, &[lo, hi])
    }

    /// The defect report as a dict: ``degenerate_triangles``, ``boundary_edges``,
    /// ``non_manifold_edges``, ``inconsistent_edges``, ``boundary_loops`` (counts), ``closed``,
    /// ``signed_volume_m3`` (closed meshes, else None), ``outward_consistent``.
    #[getter]
    fn defects<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let d = py.detach(|| self.mesh.defects().clone());
        to_py(py, &d)
    }

    /// Summary numbers as a dict (the ``mesh`` entry of ``toolpath.json``): ``triangles``,
    /// ``vertices``, ``bbox_min_m``, ``bbox_max_m``, ``area_m2`` and ``defects``.
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let s = py.detach(|| self.mesh.stats());
        to_py(py, &s)
    }

    /// The boundary loops, a list of int64 vertex-index arrays, each running with the surface on
    /// its left seen from the outward normal.
    #[getter]
    fn boundary_loops<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyArray1<i64>>>> {
        let loops = py.detach(|| self.mesh.boundary_loops());
        Ok(loops
            .iter()
            .map(|l| PyArray1::from_iter(py, l.iter().map(|&k| i64::from(k))))
            .collect())
    }

    /// The closest points of the mesh to ``points`` [m] (parry3d's bounding-volume hierarchy):
    /// ``points`` (N, 3) gives ``(closest (N, 3) [m], triangle (N,) int64, distance (N,) [m])``; one
    /// point (3,) gives ``(closest (3,), triangle, distance)``.
    fn closest_point<'py>(
        &self,
        py: Python<'py>,
        points: Array<'py>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let b = batch(&points, "points", &[3])?;
        let n = b.count;
        let data: &[f64] = &b.data;
        if let Some(k) = data
            .iter()
            .position(|x| !(x.abs() < burnish::mesh::MAX_QUERY_M))
        {
            return Err(invalid(
                &format!("points[{}]", k / 3),
                format!(
                    "coordinate {} is {:e} m, beyond the {:e} m a query accepts",
                    k % 3,
                    data[k],
                    burnish::mesh::MAX_QUERY_M
                ),
            ));
        }
        let mesh = &self.mesh;
        let found = py.detach(|| {
            let mut p = vec![0.0; 3 * n];
            let mut tri = vec![0i64; n];
            let mut dist = vec![0.0; n];
            let query = |k: usize, p: &mut [f64], tri: &mut i64, dist: &mut f64| -> bool {
                let q = Vec3::new(data[3 * k], data[3 * k + 1], data[3 * k + 2]);
                match mesh.closest_point(&q) {
                    Some(c) => {
                        p.copy_from_slice(c.point.as_slice());
                        *tri = i64::from(c.triangle);
                        *dist = c.distance;
                        true
                    }
                    None => false,
                }
            };
            let ok = if n >= PARALLEL_MIN {
                p.par_chunks_mut(3)
                    .zip(tri.par_iter_mut())
                    .zip(dist.par_iter_mut())
                    .enumerate()
                    .all(|(k, ((p, t), d))| query(k, p, t, d))
            } else {
                p.chunks_mut(3)
                    .zip(tri.iter_mut())
                    .zip(dist.iter_mut())
                    .enumerate()
                    .all(|(k, ((p, t), d))| query(k, p, t, d))
            };
            ok.then_some((p, tri, dist))
        });
        let Some((p, tri, dist)) = found else {
            return Err(invalid(
                self.mesh.name(),
                "has no triangle that a closest-point query can use",
            ));
        };
        if b.single {
            let items: [Bound<'py, PyAny>; 3] = [
                to_array(py, p, &[3])?.into_any(),
                tri[0].into_pyobject(py)?.into_any(),
                dist[0].into_pyobject(py)?.into_any(),
            ];
            return PyTuple::new(py, items);
        }
        let items: [Bound<'py, PyAny>; 3] = [
            to_array(py, p, &[n, 3])?.into_any(),
            PyArray1::from_vec(py, tri).into_any(),
            to_array(py, dist, &[n])?.into_any(),
        ];
        PyTuple::new(py, items)
    }

    fn __repr__(&self) -> String {
        format!(
            "Mesh({:?}, {} vertices, {} triangles)",
            self.mesh.name(),
            self.mesh.vertices().len(),
            self.mesh.triangles().len()
        )
    }
}

/// Triangles (T, 3) of non-negative integer indices.
fn indices(obj: &Bound<'_, PyAny>) -> PyResult<Vec<[u32; 3]>> {
    let np = obj.py().import("numpy")?;
    let a = np.call_method1("asarray", (obj,))?;
    let kind: String = a.getattr("dtype")?.getattr("kind")?.extract()?;
    let shape: Vec<usize> = a.getattr("shape")?.extract()?;
    if shape.len() != 2 || shape[1] != 3 {
        return Err(invalid(
            "triangles",
            format!(
                "expected shape (T, 3), got {}",
                crate::convert::shape_text(&shape)
            ),
        ));
    }
    if !(kind == "i" || kind == "u") {
        return Err(invalid(
            "triangles",
            format!("must be integer vertex indices, got dtype kind {kind:?}"),
        ));
    }
    let flat: Vec<i64> = np
        .call_method1("ascontiguousarray", (a, "int64"))?
        .call_method0("ravel")?
        .extract::<numpy::PyReadonlyArray1<i64>>()?
        .as_slice()?
        .to_vec();
    let mut out = Vec::with_capacity(shape[0]);
    for (k, t) in flat.chunks_exact(3).enumerate() {
        let mut tri = [0u32; 3];
        for (c, &i) in t.iter().enumerate() {
            tri[c] = u32::try_from(i).map_err(|_| {
                invalid(
                    &format!("triangles[{k}]"),
                    format!("index {i} is not a vertex index"),
                )
            })?;
        }
        out.push(tri);
    }
    Ok(out)
}

/// One float column of `toolpath.csv` from its row.
type Column = fn(&burnish::toolpath::Row) -> Real;

/// The keys of a serialisable struct's default value.
fn keys_of<T: serde::Serialize>(value: &T) -> Vec<String> {
    match serde_json::to_value(value) {
        Ok(serde_json::Value::Object(m)) => m.keys().cloned().collect(),
        _ => Vec::new(),
    }
}

/// The tool path of ``burnish toolpath`` on a mesh, as arrays.
///
/// ``planner``: ``"raster"`` (default), ``"cross-hatch"``, ``"boundary"`` or ``"spiral"``.
/// ``params``: the planner's and the tool's keys, with the units in their names as in the CLI's
/// flags: ``direction_deg``, ``line_spacing_mm``, ``point_spacing_mm``, ``min_segment_mm``,
/// ``min_hole_mm``, ``spacing`` (``"planar"`` or ``"surface"``), ``snake``, ``cross_angle_deg``,
/// ``offset_mm``, ``count``, ``axis_point_mm``, ``axis``, ``pitch_mm``; ``lead_deg``,
/// ``tilt_deg``, ``standoff_mm``, ``approach_mm``, ``clearance_mm``, ``spin``,
/// ``spin_step_deg``, ``speed_mm_s``, ``link_speed_mm_s``, ``blend_time_s``. An unknown key
/// raises ``BurnishError`` naming it.
///
/// Returns a dict with the columns of ``toolpath.csv``, one entry per node of every pass:
/// ``pass`` (int64, in the order of travel), ``s_m`` (arc length along the pass [m]), ``x_m``,
/// ``y_m``, ``z_m`` (contact point [m]), ``nx``, ``ny``, ``nz`` (outward unit normal), ``qw``,
/// ``qx``, ``qy``, ``qz`` (tool orientation, unit quaternion: x along the travel, then lead and
/// tilt), and ``summary`` (the dict ``burnish toolpath --json`` prints: parameters, mesh
/// statistics, counts, travel and the smooth passes' fidelity).
#[pyfunction]
#[pyo3(signature = (mesh, planner="raster", **params))]
pub fn toolpath<'py>(
    py: Python<'py>,
    mesh: PyRef<'py, Mesh>,
    planner: &str,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let planner_keys = keys_of(&PlannerParams::default());
    let tool_keys = keys_of(&ToolParams::default());
    let mut p = serde_json::Map::new();
    let mut t = serde_json::Map::new();
    p.insert("planner".into(), planner.into());
    if let Some(params) = params {
        for (k, v) in params.iter() {
            let key: String = k.extract()?;
            let value = to_json(&v, &key)?;
            if key == "planner" {
                return Err(invalid("planner", "is the second argument; give it once"));
            } else if planner_keys.contains(&key) {
                p.insert(key, value);
            } else if tool_keys.contains(&key) {
                t.insert(key, value);
            } else {
                return Err(invalid(
                    &key,
                    format!(
                        "unknown tool path parameter; the planner's keys are {}, the tool's {}",
                        planner_keys.join(", "),
                        tool_keys.join(", ")
                    ),
                ));
            }
        }
    }
    let request = ToolpathRequest {
        planner: from_json(serde_json::Value::Object(p), "")?,
        tool: from_json(serde_json::Value::Object(t), "")?,
    };
    let m = &mesh.mesh;
    let (rows, summary) = py
        .detach(|| {
            let job = burnish::toolpath::plan(m, &request)?;
            Ok::<_, burnish::Error>((job.rows()?, job.summary(m)))
        })
        .map_err(err)?;
    let n = rows.len();
    let out = PyDict::new(py);
    out.set_item(
        "pass",
        PyArray1::from_iter(py, rows.iter().map(|r| r.pass as i64)),
    )?;
    let columns: [(&str, Column); 11] = [
        ("s_m", |r| r.s_m),
        ("x_m", |r| r.x_m),
        ("y_m", |r| r.y_m),
        ("z_m", |r| r.z_m),
        ("nx", |r| r.nx),
        ("ny", |r| r.ny),
        ("nz", |r| r.nz),
        ("qw", |r| r.qw),
        ("qx", |r| r.qx),
        ("qy", |r| r.qy),
        ("qz", |r| r.qz),
    ];
    for (name, get) in columns {
        out.set_item(name, to_array(py, rows.iter().map(get).collect(), &[n])?)?;
    }
    out.set_item("summary", to_py(py, &summary)?)?;
    Ok(out)
}
