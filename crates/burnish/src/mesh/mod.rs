//! Triangle meshes of parts (issue 11, item 2): loading (STL binary and ASCII through `stl_io`, PLY
//! ASCII and binary through `ply-rs`, OBJ through `tobj`), units and placement in the workpiece frame,
//! angle-weighted vertex normals, a defect report, and spatial queries (closest point, ray cast)
//! through `parry3d-f64`.
//!
//! A [`Mesh`] is immutable once built: vertices in metres in the workpiece frame, triangles as
//! vertex indices, unit face normals (right-hand rule), unit vertex normals. Equal vertex positions
//! are merged at load, so that STL soups get a topology. The bounding-volume hierarchy for the
//! queries and the defect report are built on first use.

pub mod decimate;
mod io;
pub mod slice;
mod topology;

use std::sync::OnceLock;

use nalgebra::Point3;
use parry3d_f64::query::{PointQuery, Ray, RayCast};
use parry3d_f64::shape::{CompositeShapeRef, FeatureId, TriMesh};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::math::{Pose, Real, Vec3};

pub use io::MeshFormat;
pub use topology::Defects;

/// Units of the coordinates in a mesh file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Units {
    /// Millimetres (the CAD default).
    #[default]
    Mm,
    /// Metres.
    M,
}

impl Units {
    /// Metres per file unit [m].
    pub fn scale(self) -> Real {
        match self {
            Units::Mm => 1e-3,
            Units::M => 1.0,
        }
    }

    /// Parses `"mm"` or `"m"`.
    ///
    /// # Errors
    /// [`Error::Config`] naming `units` for anything else.
    pub fn parse(text: &str) -> Result<Units> {
        match text {
            "mm" => Ok(Units::Mm),
            "m" => Ok(Units::M),
            other => Err(Error::config(
                "units",
                format!("must be \"mm\" or \"m\", got \"{other}\""),
            )),
        }
    }
}

/// A part larger than this across its bounding box is taken for a unit mistake [m].
pub const MAX_PART_SIZE_M: Real = 20.0;
/// A part smaller than this across its bounding box is taken for a unit mistake [m].
pub const MIN_PART_SIZE_M: Real = 1e-4;
/// A triangle whose area is below this fraction of the bounding box diagonal squared is degenerate [-].
pub const DEGENERATE_AREA_RATIO: Real = 1e-14;
/// Largest coordinate of a query point [m] (closest point, distance, ray origin). Parts are at most
/// [`MAX_PART_SIZE_M`] across; beyond about 1e154 m the squared distances of the BVH query overflow
/// and parry3d's traversal finds no candidate (it panicked), so far points are refused first.
pub const MAX_QUERY_M: Real = 1e100;

/// Every coordinate of `p` finite and within [`MAX_QUERY_M`] (NaN fails, which `amax` would skip).
fn queryable(p: &Vec3) -> bool {
    p.iter().all(|x| x.abs() < MAX_QUERY_M)
}

/// How a mesh file becomes a mesh in the workpiece frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshOptions {
    /// Units of the file's coordinates (default millimetres).
    pub units: Units,
    /// The part's frame in the workpiece frame: vertices are scaled to metres, then mapped by this
    /// pose (default identity).
    pub workpiece_from_part: Pose,
    /// Turn every triangle over (for files whose faces wind inward; default false). With
    /// `fix_winding`, after it.
    pub flip: bool,
    /// Wind the triangles of each connected piece coherently before anything else (default false):
    /// a closed piece gets outward normals, an open one the side most of its triangles had in the
    /// file. Without it, a mesh wound inconsistently loads, and its defect report counts the edges,
    /// but the tool-path planner refuses it. A one-sided piece (a Moebius strip) is an error.
    pub fix_winding: bool,
}

impl Default for MeshOptions {
    fn default() -> Self {
        MeshOptions {
            units: Units::Mm,
            workpiece_from_part: Pose::identity(),
            flip: false,
            fix_winding: false,
        }
    }
}

/// A triangle mesh in the workpiece frame [m].
#[derive(Debug)]
pub struct Mesh {
    name: String,
    vertices: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    face_normals: Vec<Vec3>,
    vertex_normals: Vec<Vec3>,
    degenerate: usize,
    /// Triangles turned over by [`MeshOptions::fix_winding`].
    rewound: usize,
    /// Built on first use: parry's mesh with its BVH.
    shape: OnceLock<Option<TriMesh>>,
    defects: OnceLock<Defects>,
}

/// The closest point of a mesh to a query point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Closest {
    /// The point on the mesh [m].
    pub point: Vec3,
    /// The triangle it lies on.
    pub triangle: u32,
    /// Distance from the query point [m].
    pub distance: Real,
    /// Unit normal there, interpolated from the vertex normals.
    pub normal: Vec3,
}

/// Where a ray meets a mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayHit {
    /// The point on the mesh [m].
    pub point: Vec3,
    /// The triangle hit.
    pub triangle: u32,
    /// Ray parameter: distance along the unit direction [m].
    pub distance: Real,
    /// Unit normal there, interpolated from the vertex normals.
    pub normal: Vec3,
}

/// Summary numbers of a mesh, for reports and `toolpath.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeshStats {
    /// Number of triangles.
    pub triangles: usize,
    /// Number of distinct vertices.
    pub vertices: usize,
    /// Bounding box corners in the workpiece frame [m].
    pub bbox_min_m: [Real; 3],
    /// Upper corner [m].
    pub bbox_max_m: [Real; 3],
    /// Total area [m²].
    pub area_m2: Real,
    /// The defect report.
    pub defects: Defects,
    /// Triangles turned over on loading by [`MeshOptions::fix_winding`] (0 without it).
    pub rewound_triangles: usize,
}

impl Mesh {
    /// Loads a mesh file, the format chosen by the extension (`.stl`, `.ply`, `.obj`).
    ///
    /// # Errors
    /// [`Error::Mesh`] naming the file and the place: unreadable, empty or truncated files, unknown
    /// extensions, non-finite or out-of-range coordinates and indices, no triangles, and a size that
    /// betrays the wrong `units`.
    pub fn load(path: &std::path::Path, options: &MeshOptions) -> Result<Mesh> {
        let name = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|e| Error::mesh(&name, "file", e.to_string()))?;
        let format = MeshFormat::from_path(path).ok_or_else(|| {
            Error::mesh(
                &name,
                "file name",
                "unknown mesh format: the extension must be .stl, .ply or .obj",
            )
        })?;
        Mesh::from_bytes(&name, format, &bytes, options)
    }

    /// Parses a mesh from the bytes of a file of the given format; `name` is used in errors.
    ///
    /// # Errors
    /// As [`Mesh::load`].
    pub fn from_bytes(
        name: &str,
        format: MeshFormat,
        bytes: &[u8],
        options: &MeshOptions,
    ) -> Result<Mesh> {
        let raw = io::parse(name, format, bytes)?;
        Mesh::from_raw(name, raw, options)
    }

    /// A mesh from vertices (file units) and triangles; `name` is used in errors.
    ///
    /// # Errors
    /// [`Error::Mesh`] for non-finite vertices, indices out of range, no triangles, or a part size that
    /// betrays the wrong units.
    pub fn from_triangles(
        name: &str,
        vertices: &[[Real; 3]],
        triangles: &[[u32; 3]],
        options: &MeshOptions,
    ) -> Result<Mesh> {
        let raw = io::RawMesh {
            vertices: vertices.to_vec(),
            triangles: triangles.to_vec(),
            merged: false,
        };
        Mesh::from_raw(name, raw, options)
    }

    fn from_raw(name: &str, raw: io::RawMesh, options: &MeshOptions) -> Result<Mesh> {
        let io::RawMesh {
            vertices,
            mut triangles,
            merged,
        } = raw;
        if triangles.is_empty() {
            return Err(Error::mesh(name, "faces", "the mesh has no triangles"));
        }
        if let Some(i) = vertices
            .iter()
            .position(|v| !v.iter().all(|x| x.is_finite()))
        {
            return Err(Error::mesh(
                name,
                format!("vertex {i}"),
                format!("coordinates are not finite: {:?}", vertices[i]),
            ));
        }
        let n = vertices.len();
        for (i, t) in triangles.iter().enumerate() {
            if let Some(&bad) = t.iter().find(|&&k| k as usize >= n) {
                return Err(Error::mesh(
                    name,
                    format!("triangle {i}"),
                    format!("vertex index {bad} out of range (the mesh has {n} vertices)"),
                ));
            }
        }
        let vertices = if merged {
            vertices
        } else {
            let (vertices, remap) = topology::merge_vertices(&vertices);
            for t in &mut triangles {
                for k in t.iter_mut() {
                    *k = remap[*k as usize];
                }
            }
            vertices
        };
        let mut rewound = 0;
        if options.fix_winding {
            // Before the flip (which then turns the coherent result over) and before the pose and
            // the scale (which leave the sign of a volume as it is).
            rewound = topology::fix_winding(&vertices, &mut triangles).map_err(|(a, b)| {
                Error::mesh(
                    name,
                    format!("triangles {a} and {b}"),
                    "the surface is one-sided (a Moebius strip): no winding of its faces is \
                     consistent, so it cannot be fixed",
                )
            })?;
        }
        if options.flip {
            for t in &mut triangles {
                t.swap(1, 2);
            }
        }
        let scale = options.units.scale();
        let pose = &options.workpiece_from_part;
        let vertices: Vec<Vec3> = vertices
            .iter()
            .map(|v| (pose * Point3::new(v[0] * scale, v[1] * scale, v[2] * scale)).coords)
            .collect();
        let (lo, hi) = bounds(&vertices);
        // Without overflow: a vertex at 1e300 mm gave "the part is inf m across".
        let size = crate::kinematics::ik_analytic::stable_norm(&(hi - lo));
        let units = match options.units {
            Units::Mm => "mm",
            Units::M => "m",
        };
        if !(size <= MAX_PART_SIZE_M) {
            return Err(Error::mesh(
                name,
                "units",
                format!(
                    "the part is {} m across in \"{units}\"; that is no robot cell's part (are the units \"mm\"?)",
                    crate::error::approx(size)
                ),
            ));
        }
        if !(size >= MIN_PART_SIZE_M) {
            return Err(Error::mesh(
                name,
                "units",
                format!(
                    "the part is {:.3e} m across in \"{units}\"; too small to polish (are the units \"m\"?)",
                    size
                ),
            ));
        }
        let min_area = DEGENERATE_AREA_RATIO * size * size;
        // Angle-weighted vertex normals (Thürmer and Wüthrich 1998): each face counts with its
        // corner angle, so the result does not depend on how a flat region is triangulated. The
        // corner angles are `atan2(|u x v|, u . v)`, and `|u x v|` is twice the triangle's area at
        // every corner. Face normals and corner angles are computed in parallel (a block at a
        // time, so that `atan2_slice` runs vectorised); the sums into the vertices then run in
        // triangle order on one thread, so the normals do not depend on the number of threads.
        use rayon::prelude::*;
        const BLOCK: usize = 256;
        const TASK: usize = 64 * BLOCK;
        let mut face_normals = vec![Vec3::zeros(); triangles.len()];
        let mut corner_angles = vec![[0.0; 3]; triangles.len()];
        let degenerate: usize = triangles
            .par_chunks(TASK)
            .zip(face_normals.par_chunks_mut(TASK))
            .zip(corner_angles.par_chunks_mut(TASK))
            .map(|((tris, normals), angles)| {
                let mut degenerate = 0;
                let mut ys = [0.0; 3 * BLOCK];
                let mut xs = [0.0; 3 * BLOCK];
                let mut out = [0.0; 3 * BLOCK];
                for ((chunk, normals), angles) in tris
                    .chunks(BLOCK)
                    .zip(normals.chunks_mut(BLOCK))
                    .zip(angles.chunks_mut(BLOCK))
                {
                    for (j, (t, nf)) in chunk.iter().zip(normals.iter_mut()).enumerate() {
                        let [a, b, c] = t.map(|k| vertices[k as usize]);
                        let (ab, bc, ca) = (b - a, c - b, a - c);
                        let cross = ab.cross(&(c - a));
                        let twice_area = cross.norm();
                        if !(0.5 * twice_area > min_area) {
                            degenerate += 1;
                        } else {
                            *nf = cross / twice_area;
                        }
                        ys[3 * j..3 * j + 3].fill(twice_area);
                        xs[3 * j] = -ab.dot(&ca);
                        xs[3 * j + 1] = -bc.dot(&ab);
                        xs[3 * j + 2] = -ca.dot(&bc);
                    }
                    let m = 3 * chunk.len();
                    crate::math::atan2_slice(&ys[..m], &xs[..m], &mut out[..m]);
                    for (j, a) in angles.iter_mut().enumerate() {
                        *a = [out[3 * j], out[3 * j + 1], out[3 * j + 2]];
                    }
                }
                degenerate
            })
            .sum();
        let mut vertex_normals = vec![Vec3::zeros(); vertices.len()];
        for ((t, nf), angles) in triangles.iter().zip(&face_normals).zip(&corner_angles) {
            if *nf == Vec3::zeros() {
                continue;
            }
            for (&k, angle) in t.iter().zip(angles) {
                vertex_normals[k as usize] += nf * *angle;
            }
        }
        drop(corner_angles);
        for nv in &mut vertex_normals {
            let len = nv.norm();
            if len > 0.0 {
                *nv /= len;
            }
        }
        Ok(Mesh {
            name: name.to_string(),
            vertices,
            triangles,
            face_normals,
            vertex_normals,
            degenerate,
            rewound,
            shape: OnceLock::new(),
            defects: OnceLock::new(),
        })
    }

    /// The name given at load (the file path).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Vertex positions in the workpiece frame [m].
    pub fn vertices(&self) -> &[Vec3] {
        &self.vertices
    }

    /// Triangles as vertex indices, counter-clockwise about their outward normal.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Unit face normals (zero for degenerate triangles).
    pub fn face_normals(&self) -> &[Vec3] {
        &self.face_normals
    }

    /// Unit angle-weighted vertex normals.
    pub fn vertex_normals(&self) -> &[Vec3] {
        &self.vertex_normals
    }

    /// The bounding box `(min, max)` [m].
    pub fn bounds(&self) -> (Vec3, Vec3) {
        bounds(&self.vertices)
    }

    /// How many triangles [`MeshOptions::fix_winding`] turned over on loading (0 without it).
    pub fn rewound(&self) -> usize {
        self.rewound
    }

    /// The defect report (computed on first call).
    pub fn defects(&self) -> &Defects {
        self.defects.get_or_init(|| {
            topology::defects(
                &self.vertices,
                &self.triangles,
                &self.face_normals,
                self.degenerate,
            )
        })
    }

    /// Summary numbers and the defect report.
    pub fn stats(&self) -> MeshStats {
        let (lo, hi) = self.bounds();
        let area = self
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|k| self.vertices[k as usize]);
                0.5 * (b - a).cross(&(c - a)).norm()
            })
            .sum();
        MeshStats {
            triangles: self.triangles.len(),
            vertices: self.vertices.len(),
            bbox_min_m: lo.into(),
            bbox_max_m: hi.into(),
            area_m2: area,
            rewound_triangles: self.rewound,
            defects: self.defects().clone(),
        }
    }

    /// The boundary loops as vertex index sequences, each running with the surface on its left seen
    /// from the outward normal (computed with the defect report).
    pub fn boundary_loops(&self) -> &[Vec<u32>] {
        &self.defects().loops
    }

    /// The unit normal at a point of triangle `triangle` with barycentric weights `w` (summing to 1),
    /// interpolated from the vertex normals (the face normal where they cancel).
    #[inline]
    pub fn normal_at(&self, triangle: u32, w: [Real; 3]) -> Vec3 {
        let t = self.triangles[triangle as usize];
        let n = self.vertex_normals[t[0] as usize] * w[0]
            + self.vertex_normals[t[1] as usize] * w[1]
            + self.vertex_normals[t[2] as usize] * w[2];
        let len = n.norm();
        if len > 1e-12 {
            n / len
        } else {
            self.face_normals[triangle as usize]
        }
    }

    /// Barycentric weights of `p` projected on the plane of triangle `triangle`.
    pub fn barycentric(&self, triangle: u32, p: &Vec3) -> [Real; 3] {
        let [a, b, c] = self.triangles[triangle as usize].map(|k| self.vertices[k as usize]);
        let (e0, e1, e2) = (b - a, c - a, p - a);
        let (d00, d01, d11) = (e0.dot(&e0), e0.dot(&e1), e1.dot(&e1));
        let (d20, d21) = (e2.dot(&e0), e2.dot(&e1));
        let den = d00 * d11 - d01 * d01;
        if !(den.abs() > 0.0) {
            return [1.0 / 3.0; 3];
        }
        let v = (d11 * d20 - d01 * d21) / den;
        let w = (d00 * d21 - d01 * d20) / den;
        [1.0 - v - w, v, w]
    }

    fn shape(&self) -> Option<&TriMesh> {
        self.shape
            .get_or_init(|| {
                let points = self.vertices.iter().map(|v| Point3::from(*v)).collect();
                TriMesh::new(points, self.triangles.clone()).ok()
            })
            .as_ref()
    }

    /// The closest point of the mesh to `p` [m] (parry3d's BVH query); `None` for a mesh without
    /// usable triangles, or for `p` not finite or beyond [`MAX_QUERY_M`] in a coordinate.
    pub fn closest_point(&self, p: &Vec3) -> Option<Closest> {
        if !queryable(p) {
            return None;
        }
        let shape = self.shape()?;
        let (triangle, proj) =
            CompositeShapeRef(shape).project_local_point(&Point3::from(*p), false);
        let point = proj.point.coords;
        let w = self.barycentric(triangle, &point);
        Some(Closest {
            point,
            triangle,
            distance: (point - p).norm(),
            normal: self.normal_at(triangle, w),
        })
    }

    /// Distance from `p` to the mesh [m]; infinite for a mesh without usable triangles, or for `p`
    /// not finite or beyond [`MAX_QUERY_M`] in a coordinate.
    pub fn distance(&self, p: &Vec3) -> Real {
        if !queryable(p) {
            return Real::INFINITY;
        }
        self.shape().map_or(Real::INFINITY, |s| {
            s.distance_to_local_point(&Point3::from(*p), false)
        })
    }

    /// The first hit of the ray `origin + t dir` (`dir` unit, `0 <= t <= max_distance` [m]).
    pub fn cast_ray(&self, origin: &Vec3, dir: &Vec3, max_distance: Real) -> Option<RayHit> {
        if !(queryable(origin) && queryable(dir)) {
            return None;
        }
        let shape = self.shape()?;
        let ray = Ray::new(Point3::from(*origin), *dir);
        let hit = shape.cast_local_ray_and_get_normal(&ray, max_distance, false)?;
        let n_tri = self.triangles.len() as u32;
        let triangle = match hit.feature {
            // parry numbers back-face hits after the front faces.
            FeatureId::Face(f) => f % n_tri,
            _ => return None,
        };
        let point = origin + dir * hit.time_of_impact;
        let w = self.barycentric(triangle, &point);
        Some(RayHit {
            point,
            triangle,
            distance: hit.time_of_impact,
            normal: self.normal_at(triangle, w),
        })
    }

    /// A coarser copy for display with at most `max_triangles` triangles, positions as `f32` [m]
    /// (a report's 3D view needs the shape, not the facets): vertex clustering on a grid (Rossignac
    /// and Borrel 1993), the grid coarsened until the triangles fit; a mesh already small enough is
    /// returned whole. [`Mesh::clustered`] also says where each vertex went.
    pub fn decimated(&self, max_triangles: usize) -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
        let c = self.clustered(max_triangles);
        (c.vertices, c.triangles)
    }

    /// [`Mesh::decimated`] with the map from this mesh's vertices to the copy's, so that per-vertex
    /// data (a removal depth) follow ([`decimate::Clustered::average`]).
    pub fn clustered(&self, max_triangles: usize) -> decimate::Clustered {
        // A built mesh is finite with every index in range.
        decimate::cluster_checked(&self.vertices, &self.triangles, max_triangles)
    }
}

fn bounds(vertices: &[Vec3]) -> (Vec3, Vec3) {
    let mut lo = Vec3::repeat(Real::INFINITY);
    let mut hi = Vec3::repeat(Real::NEG_INFINITY);
    for v in vertices {
        lo = lo.inf(v);
        hi = hi.sup(v);
    }
    (lo, hi)
}
