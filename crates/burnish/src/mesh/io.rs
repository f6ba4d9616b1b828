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
    // stl_io's ASCII faults name no line or word ("invalid float literal"): on a fault, the text is
    // scanned for the first line that breaks the grammar, and that line is the place.
    let ascii_fault =
        |place: String, reason: String| match (!binary).then(|| ascii_stl_fault(bytes)).flatten() {
            Some((line, why)) => Error::mesh(name, format!("line {line}"), why),
            None => Error::mesh(name, place, reason),
        };
    for (i, t) in reader.enumerate() {
        let t = t.map_err(|e| {
            let text = e.to_string();
            let reason = if text.contains("failed to fill whole buffer") {
                "the file ends inside this triangle (truncated, or the header's count is wrong)"
                    .to_string()
            } else {
                one_line(&text)
            };
            ascii_fault(format!("triangle {i}"), reason)
        })?;
        let mut tri = [0u32; 3];
        for (k, v) in t.vertices.iter().enumerate() {
            let v = [v[0] as Real, v[1] as Real, v[2] as Real];
            if !v.iter().all(|x| x.is_finite()) {
                let place = format!("triangle {i}, corner {}", k + 1);
                let reason = format!("coordinates are not finite: {v:?}");
                return Err(ascii_fault(place, reason));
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

/// STL and OBJ store coordinates as f32: a number that parses but overflows it (`1e39`) is an error,
/// not an infinite coordinate.
fn f32_word(word: &str) -> std::result::Result<f32, String> {
    match word.parse::<f32>() {
        Ok(x) if x.is_finite() => Ok(x),
        Ok(_) if word.parse::<f64>().is_ok_and(|x| x.is_finite()) => Err(format!(
            "{} is beyond the single-precision range of the format (about 3.4e38)",
            crate::error::quote(word)
        )),
        Ok(_) => Err(format!(
            "{} is not a finite number",
            crate::error::quote(word)
        )),
        Err(_) => Err(format!("{} is not a number", crate::error::quote(word))),
    }
}

/// The first line (1-based) of an ASCII STL that breaks the grammar stl_io reads, and why: a
/// `vertex` or `facet normal` without three finite numbers, or a facet without three vertices.
fn ascii_stl_fault(bytes: &[u8]) -> Option<(usize, String)> {
    let mut corners: Option<(usize, usize)> = None;
    for (n, line) in bytes.split(|&b| b == b'\n').enumerate() {
        let line = String::from_utf8_lossy(line);
        let words: Vec<&str> = line.split_whitespace().collect();
        let numbers = |w: &[&str], what: &str| -> Option<(usize, String)> {
            if w.len() != 3 {
                return Some((n + 1, format!("{what} needs 3 numbers, got {}", w.len())));
            }
            w.iter()
                .find_map(|x| f32_word(x).err())
                .map(|why| (n + 1, format!("{what}: {why}")))
        };
        match words.first().copied() {
            Some("facet") => {
                if let Some((at, k)) = corners
                    && k != 3
                {
                    return Some((at, format!("the facet has {k} vertices, not 3")));
                }
                corners = Some((n + 1, 0));
                if words.get(1) == Some(&"normal")
                    && let Some(fault) = numbers(&words[2..], "facet normal")
                {
                    return Some(fault);
                }
            }
            Some("vertex") => {
                if let Some(fault) = numbers(&words[1..], "vertex") {
                    return Some(fault);
                }
                if let Some((_, k)) = corners.as_mut() {
                    *k += 1;
                }
            }
            Some("endfacet") => {
                if let Some((at, k)) = corners.take()
                    && k != 3
                {
                    return Some((at, format!("the facet has {k} vertices, not 3")));
                }
            }
            _ => {}
        }
    }
    None
}

/// The first line (1-based) of an OBJ that tobj would misread, and why: a `v` without three finite
/// numbers, or an `f` whose vertex index is not an integer, is 0, or points past the vertices
/// defined so far (negative indices count back from the last one).
fn obj_fault(bytes: &[u8]) -> Option<(usize, String)> {
    let mut vertices = 0i64;
    obj_lines(bytes, |line| {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                let w: Vec<&str> = words.collect();
                if w.len() < 3 {
                    return Some(format!("v needs 3 numbers, got {}", w.len()));
                }
                if let Some(why) = w[..3].iter().find_map(|x| f32_word(x).err()) {
                    return Some(format!("v: {why}"));
                }
                vertices += 1;
            }
            Some("f") => {
                for w in words {
                    let first = w.split('/').next().unwrap_or("");
                    let Ok(k) = first.parse::<i64>() else {
                        return Some(format!(
                            "f: vertex index {} is not an integer",
                            crate::error::quote(first)
                        ));
                    };
                    if k == 0 || k > vertices || k < -vertices {
                        return Some(format!(
                            "f: vertex index {k} is out of range ({vertices} vertices so far; \
                             indices count from 1, negative ones back from the last)"
                        ));
                    }
                }
            }
            _ => {}
        }
        None
    })
}

/// Calls `check` on each line of an OBJ (without its `#` comment) until it finds a fault; the first
/// fault with its 1-based line number.
fn obj_lines(
    bytes: &[u8],
    mut check: impl FnMut(&str) -> Option<String>,
) -> Option<(usize, String)> {
    bytes
        .split(|&b| b == b'\n')
        .enumerate()
        .find_map(|(n, line)| {
            let line = String::from_utf8_lossy(line);
            check(line.split('#').next().unwrap_or("")).map(|why| (n + 1, why))
        })
}

/// ply-rs's messages, made readable: its `Debug` dump of an I/O error and its typo ("Couln't read
/// element line.; String: ''; Error: Custom { kind: InvalidInput, error: \"Expected ...\" }").
fn ply_message(text: &str) -> String {
    if text.contains("failed to fill whole buffer") {
        return "the binary data ends before the elements the header announces (the file is \
                truncated or its counts are wrong)"
            .into();
    }
    let text = one_line(text);
    let line = text
        .strip_prefix("Line ")
        .and_then(|r| r.split(':').next())
        .and_then(|n| n.trim().parse::<usize>().ok());
    let detail = text
        .split("error: \"")
        .nth(1)
        .and_then(|r| r.split('"').next())
        .map(str::to_string);
    match (line, detail) {
        (Some(l), Some(d)) => format!("line {l}: could not read an element: {d}"),
        (Some(l), None) if text.contains("Couln't read element line") => {
            format!("line {l}: could not read an element (the file ends early, or a row is short)")
        }
        _ => text.replace("Couln't", "Couldn't"),
    }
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
        .map_err(|e| Error::mesh(name, "data", ply_message(&e.to_string())))?;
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
    if let Some((line, why)) = obj_lines(bytes, |line| {
        let mut words = line.split_whitespace();
        let k = words.next().filter(|&w| w == "f").map(|_| words.count())?;
        (k < 3).then(|| format!("a face needs at least 3 vertices, got {k}"))
    }) {
        return Err(Error::mesh(name, format!("line {line}"), why));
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
    .map_err(|e| match obj_fault(bytes) {
        Some((line, why)) => Error::mesh(name, format!("line {line}"), why),
        None => Error::mesh(name, "data", one_line(&e.to_string())),
    })?;
    if models
        .iter()
        .any(|m| m.mesh.positions.iter().any(|x| !x.is_finite()))
        && let Some((line, why)) = obj_fault(bytes)
    {
        return Err(Error::mesh(name, format!("line {line}"), why));
    }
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
