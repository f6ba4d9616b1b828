//! Mesh files: STL (binary and ASCII, `stl_io`), PLY (ASCII and binary, `ply-rs`), OBJ (`tobj`).
//! Each parser's errors become [`Error::Mesh`] naming the file and the place.

use std::io::Cursor;

use crate::error::{Error, Result};
use crate::math::Real;
use crate::mesh::topology::VertexMerger;

/// The file formats Burnish reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshFormat {
    /// STL, binary or ASCII (told apart by content).
    Stl,
    /// PLY, ASCII or binary (as its header says).
    Ply,
    /// Wavefront OBJ (polygons fan-triangulated).
    Obj,
}

impl MeshFormat {
    /// The format from a file name's extension (case-insensitive).
    pub fn from_path(path: &std::path::Path) -> Option<MeshFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "stl" => Some(MeshFormat::Stl),
            "ply" => Some(MeshFormat::Ply),
            "obj" => Some(MeshFormat::Obj),
            _ => None,
        }
    }
}

/// Vertices in file units and triangles, as parsed.
#[derive(Debug, Default)]
pub(crate) struct RawMesh {
    pub vertices: Vec<[Real; 3]>,
    pub triangles: Vec<[u32; 3]>,
    /// The reader has already merged bitwise-equal vertices (STL, whose triangles carry their
    /// corners), so they need not be merged again.
    pub merged: bool,
}

/// Binary STL: 80-byte header, u32 count, 50 bytes per triangle.
const STL_HEADER: usize = 84;
const STL_RECORD: usize = 50;

pub(crate) fn parse(name: &str, format: MeshFormat, bytes: &[u8]) -> Result<RawMesh> {
    if bytes.is_empty() {
        return Err(Error::mesh(name, "file", "the file is empty"));
    }
    match format {
        MeshFormat::Stl => stl(name, bytes),
        MeshFormat::Ply => ply(name, bytes),
        MeshFormat::Obj => obj(name, bytes),
    }
}

fn stl(name: &str, bytes: &[u8]) -> Result<RawMesh> {
    let binary = !bytes.starts_with(b"solid") || !is_ascii_stl(bytes);
    let mut expected = None;
    if binary {
        if bytes.len() < STL_HEADER {
            return Err(Error::mesh(
                name,
                "header",
                format!(
                    "truncated binary STL: {} bytes, the header alone has {STL_HEADER}",
                    bytes.len()
                ),
            ));
        }
        let count = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        let have = (bytes.len() - STL_HEADER) / STL_RECORD;
        if have < count {
            return Err(Error::mesh(
                name,
                format!("triangle {have}"),
                format!(
                    "truncated binary STL: the header announces {count} triangles, the file holds {have}"
                ),
            ));
        }
        // Whole records beyond the announced count are triangles the reader would drop: a part
        // with a piece missing. (Fewer than a record of trailing bytes is padding some writers add.)
        if have > count {
            return Err(Error::mesh(
                name,
                "header",
                format!(
                    "the header announces {count} triangles, the file holds {have} ({} bytes after \
                     the announced ones); the file is damaged or its writer miscounted",
                    bytes.len() - STL_HEADER - count * STL_RECORD
                ),
            ));
        }
        expected = Some(count);
    }
    let mut cursor = Cursor::new(bytes);
    let reader = stl_io::create_stl_reader(&mut cursor)
        .map_err(|e| Error::mesh(name, "header", e.to_string()))?;
    // The count is checked against the file size above, so the reservation is bounded by the input.
    let n = expected.unwrap_or(0);
    // STL repeats every shared corner (about six times on a closed mesh): index the corners as they
    // are read, instead of storing all of them and merging afterwards.
    let mut merger = VertexMerger::with_capacity(3 * n);
    let mut triangles = Vec::with_capacity(n);
    for (i, t) in reader.enumerate() {
        let t =
            t.map_err(|e| Error::mesh(name, format!("triangle {i}"), one_line(&e.to_string())))?;
        let mut tri = [0u32; 3];
        for (k, v) in t.vertices.iter().enumerate() {
            let v = [v[0] as Real, v[1] as Real, v[2] as Real];
            if !v.iter().all(|x| x.is_finite()) {
                return Err(Error::mesh(
                    name,
                    format!("triangle {i}, corner {}", k + 1),
                    format!("coordinates are not finite: {v:?}"),
                ));
            }
            tri[k] = merger.insert(&v);
        }
        triangles.push(tri);
    }
    Ok(RawMesh {
        vertices: merger.finish(),
        triangles,
        merged: true,
    })
}

/// A file starting with `solid` is ASCII unless it is a binary STL whose header happens to start so:
/// then its size matches the binary layout exactly.
fn is_ascii_stl(bytes: &[u8]) -> bool {
    if bytes.len() >= STL_HEADER {
        let count = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        if count > 0
            && STL_HEADER.checked_add(count.saturating_mul(STL_RECORD)) == Some(bytes.len())
        {
            return false;
        }
    }
    true
}

fn ply(name: &str, bytes: &[u8]) -> Result<RawMesh> {
    use ply_rs::parser::Parser;
    use ply_rs::ply::{DefaultElement, Property};
    let mut cursor = Cursor::new(bytes);
    let parsed = Parser::<DefaultElement>::new()
        .read_ply(&mut cursor)
        .map_err(|e| Error::mesh(name, "data", one_line(&e.to_string())))?;
    let scalar = |p: &Property| -> Option<Real> {
        Some(match p {
            Property::Float(x) => *x as Real,
            Property::Double(x) => *x,
            Property::Char(x) => *x as Real,
            Property::UChar(x) => *x as Real,
            Property::Short(x) => *x as Real,
            Property::UShort(x) => *x as Real,
            Property::Int(x) => *x as Real,
            Property::UInt(x) => *x as Real,
            _ => return None,
        })
    };
    let list = |p: &Property| -> Option<Vec<i64>> {
        Some(match p {
            Property::ListChar(v) => v.iter().map(|&x| x as i64).collect(),
            Property::ListUChar(v) => v.iter().map(|&x| x as i64).collect(),
            Property::ListShort(v) => v.iter().map(|&x| x as i64).collect(),
            Property::ListUShort(v) => v.iter().map(|&x| x as i64).collect(),
            Property::ListInt(v) => v.iter().map(|&x| x as i64).collect(),
            Property::ListUInt(v) => v.iter().map(|&x| x as i64).collect(),
            _ => return None,
        })
    };
    let mut raw = RawMesh::default();
    let vertices = parsed
        .payload
        .get("vertex")
        .ok_or_else(|| Error::mesh(name, "header", "no \"vertex\" element"))?;
    for (i, v) in vertices.iter().enumerate() {
        let mut xyz = [0.0; 3];
        for (k, key) in ["x", "y", "z"].into_iter().enumerate() {
            xyz[k] = v.get(key).and_then(scalar).ok_or_else(|| {
                Error::mesh(
                    name,
                    format!("vertex {i}"),
                    format!("no numeric \"{key}\" property"),
                )
            })?;
        }
        raw.vertices.push(xyz);
    }
    let faces = parsed
        .payload
        .get("face")
        .ok_or_else(|| Error::mesh(name, "header", "no \"face\" element"))?;
    for (i, f) in faces.iter().enumerate() {
        let idx = f
            .get("vertex_indices")
            .or_else(|| f.get("vertex_index"))
            .and_then(list)
            .ok_or_else(|| Error::mesh(name, format!("face {i}"), "no \"vertex_indices\" list"))?;
        fan(name, i, &idx, &mut raw.triangles)?;
    }
    Ok(raw)
}

/// Fan-triangulates a polygon of vertex indices, checking them non-negative and within u32.
fn fan(name: &str, face: usize, idx: &[i64], out: &mut Vec<[u32; 3]>) -> Result<()> {
    if idx.len() < 3 {
        return Err(Error::mesh(
            name,
            format!("face {face}"),
            format!("a face needs at least 3 vertices, got {}", idx.len()),
        ));
    }
    let conv = |k: i64| {
        u32::try_from(k).map_err(|_| {
            Error::mesh(
                name,
                format!("face {face}"),
                format!("vertex index {k} out of range"),
            )
        })
    };
    let first = conv(idx[0])?;
    for w in idx[1..].windows(2) {
        out.push([first, conv(w[0])?, conv(w[1])?]);
    }
    Ok(())
}

fn obj(name: &str, bytes: &[u8]) -> Result<RawMesh> {
    // tobj's triangulation turns a face of one or two vertices into a degenerate triangle that then
    // passes for a (closed!) mesh; such a face is a broken file, said with its line.
    for (n, line) in bytes.split(|&b| b == b'\n').enumerate() {
        let line = String::from_utf8_lossy(line);
        let mut words = line.split_whitespace();
        if words.next() == Some("f") {
            let k = words.take_while(|w| !w.starts_with('#')).count();
            if k < 3 {
                return Err(Error::mesh(
                    name,
                    format!("line {}", n + 1),
                    format!("a face needs at least 3 vertices, got {k}"),
                ));
            }
        }
    }
    let mut cursor = Cursor::new(bytes);
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ..Default::default()
    };
    // Materials are not needed: a missing .mtl is not an error.
    let (models, _) = tobj::load_obj_buf(&mut cursor, &options, |_| {
        Err(tobj::LoadError::OpenFileFailed)
    })
    .map_err(|e| Error::mesh(name, "data", one_line(&e.to_string())))?;
    let mut raw = RawMesh::default();
    for m in &models {
        let base = raw.vertices.len();
        let p = &m.mesh.positions;
        if p.len() % 3 != 0 {
            return Err(Error::mesh(
                name,
                format!("object \"{}\"", m.name),
                "positions not in threes",
            ));
        }
        for c in p.chunks_exact(3) {
            raw.vertices
                .push([c[0] as Real, c[1] as Real, c[2] as Real]);
        }
        let nv = p.len() / 3;
        for (i, t) in m.mesh.indices.chunks_exact(3).enumerate() {
            if let Some(&bad) = t.iter().find(|&&k| k as usize >= nv) {
                return Err(Error::mesh(
                    name,
                    format!("object \"{}\" face {i}", m.name),
                    format!("vertex index {bad} out of range ({nv} vertices)"),
                ));
            }
            let b = base as u32;
            raw.triangles.push([t[0] + b, t[1] + b, t[2] + b]);
        }
    }
    Ok(raw)
}

/// A parser's message on one line: errors are printed as one line naming the file and the place.
fn one_line(text: &str) -> String {
    text.split(['\n', '\t'])
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join("; ")
}
