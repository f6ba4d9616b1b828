//! Meshes (issue 11, item 2): the four tessellated analytic surfaces of tools/refgen/meshes_trimesh.py
//! against trimesh (counts, area, angle-weighted vertex normals, closest points, sections by parallel
//! planes against `mesh_multiplane`), the defect report, placement and units, and bad input.

use std::path::PathBuf;

use burnish::Error;
use burnish::math::{Vec3, pose_from_xyz_rpy};
use burnish::mesh::slice::{SliceWorkspace, slice};
use burnish::mesh::{Mesh, MeshFormat, MeshOptions, Units};
use serde_json::Value;

fn data() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

fn cases() -> Vec<Value> {
    let text = std::fs::read_to_string(data().join("meshes_trimesh.json")).unwrap();
    let doc: Value = serde_json::from_str(&text).unwrap();
    doc["cases"].as_array().unwrap().clone()
}

fn v3(v: &Value) -> Vec3 {
    let a = v.as_array().unwrap();
    Vec3::new(
        a[0].as_f64().unwrap(),
        a[1].as_f64().unwrap(),
        a[2].as_f64().unwrap(),
    )
}

fn load(case: &Value) -> Mesh {
    let path = data().join(case["file"].as_str().unwrap());
    Mesh::load(&path, &MeshOptions::default()).unwrap()
}

#[test]
fn the_analytic_meshes_load_as_trimesh_reads_them() {
    for case in cases() {
        let mesh = load(&case);
        let name = case["file"].as_str().unwrap();
        let stats = mesh.stats();
        assert_eq!(
            stats.triangles,
            case["triangles"].as_u64().unwrap() as usize,
            "{name}"
        );
        assert_eq!(
            stats.vertices,
            case["vertices"].as_u64().unwrap() as usize,
            "{name}"
        );
        let area = case["area_mm2"].as_f64().unwrap() * 1e-6;
        assert!((stats.area_m2 - area).abs() < 1e-9 * area, "{name}: area");
        let d = &stats.defects;
        assert_eq!(
            d.degenerate_triangles + d.non_manifold_edges + d.inconsistent_edges,
            0,
            "{name}"
        );
        assert_eq!(d.boundary_loops, 1, "{name}: one rim");
        assert!(d.outward_consistent && !d.closed);
        assert_eq!(d.boundary_edges, mesh.boundary_loops()[0].len(), "{name}");
    }
}

#[test]
fn vertex_normals_are_trimeshs_angle_weighted_normals() {
    for case in cases() {
        let mesh = load(&case);
        let name = case["file"].as_str().unwrap();
        let points = case["normal_vertices_mm"].as_array().unwrap();
        let normals = case["vertex_normals"].as_array().unwrap();
        for (p, n) in points.iter().zip(normals) {
            let p = v3(p) * 1e-3;
            let i = mesh
                .vertices()
                .iter()
                .position(|v| (v - p).norm() < 1e-12)
                .unwrap_or_else(|| panic!("{name}: vertex {p} not found"));
            let got = mesh.vertex_normals()[i];
            assert!(
                (got - v3(n)).norm() < 1e-9,
                "{name}: normal at {p}: {got} vs {}",
                v3(n)
            );
        }
    }
}

#[test]
fn closest_points_and_distances_agree_with_trimesh_proximity() {
    for case in cases() {
        let mesh = load(&case);
        let name = case["file"].as_str().unwrap();
        let q = case["query_mm"].as_array().unwrap();
        let c = case["closest_mm"].as_array().unwrap();
        let d = case["distance_mm"].as_array().unwrap();
        for ((q, c), d) in q.iter().zip(c).zip(d) {
            let got = mesh.closest_point(&(v3(q) * 1e-3)).unwrap();
            let want = d.as_f64().unwrap() * 1e-3;
            assert!(
                (got.distance - want).abs() < 1e-10,
                "{name}: distance {} vs {want}",
                got.distance
            );
            // The closest point is unique except on flat stretches at equal distance.
            assert!(
                (got.point - v3(c) * 1e-3).norm() < 1e-6,
                "{name}: closest point"
            );
            assert!((mesh.distance(&(v3(q) * 1e-3)) - want).abs() < 1e-10);
            // The point lies on its triangle (barycentric weights in [0, 1]).
            let w = mesh.barycentric(got.triangle, &got.point);
            assert!(
                w.iter().all(|&x| (-1e-9..=1.0 + 1e-9).contains(&x)),
                "{name}: {w:?}"
            );
        }
    }
}

#[test]
fn far_query_points_are_refused_not_a_panic() {
    // parry3d's traversal panicked once the squared distances overflowed (about 1.3e154 m).
    let mesh = load(&cases()[0]);
    for x in [1e150, 1e155, 1e300, f64::INFINITY, f64::NAN] {
        let p = Vec3::new(x, 0.0, 0.0);
        assert!(mesh.closest_point(&p).is_none(), "{x}");
        assert_eq!(mesh.distance(&p), f64::INFINITY, "{x}");
        assert!(mesh.cast_ray(&p, &Vec3::new(-1.0, 0.0, 0.0), 1.0).is_none());
    }
    // Far but within the bound: an answer, about as far as the point.
    let c = mesh.closest_point(&Vec3::new(1e90, 0.0, 0.0)).unwrap();
    assert!((c.distance / 1e90 - 1.0).abs() < 1e-9);
}

#[test]
fn sections_match_trimesh_mesh_multiplane() {
    for case in cases() {
        let mesh = load(&case);
        let name = case["file"].as_str().unwrap();
        let m = v3(&case["section_axis"]);
        let heights: Vec<f64> = case["section_heights_mm"]
            .as_array()
            .unwrap()
            .iter()
            .map(|h| h.as_f64().unwrap() * 1e-3)
            .collect();
        let sections = slice(&mesh, &m, &heights, &mut SliceWorkspace::default());
        for (k, lines) in sections.iter().enumerate() {
            let segments: usize = lines.iter().map(|l| l.triangles.len()).sum();
            let length: f64 = lines.iter().map(|l| l.length()).sum();
            let want = case["section_length_mm"][k].as_f64().unwrap() * 1e-3;
            assert_eq!(
                segments as u64,
                case["section_segments"][k].as_u64().unwrap(),
                "{name} plane {k}"
            );
            assert!(
                (length - want).abs() < 1e-9 * want.max(1e-3),
                "{name} plane {k}: {length} vs {want}"
            );
            // An open surface cut across: one chain, every point on its plane and on the mesh.
            assert_eq!(lines.len(), 1, "{name} plane {k}");
            for p in &lines[0].points {
                assert!((p.p.dot(&m) - heights[k]).abs() < 1e-12);
                assert!(mesh.distance(&p.p) < 1e-12);
            }
            // Chained head to tail along m x n (here +-y, up on every surface).
            for (w, t) in lines[0].points.windows(2).zip(&lines[0].triangles) {
                let dir = (w[1].p - w[0].p).normalize();
                let n = mesh.face_normals()[*t as usize];
                assert!(
                    dir.dot(&m.cross(&n).normalize()) > 0.999,
                    "{name}: segment against the travel"
                );
            }
        }
    }
}

#[test]
fn normals_face_outward_on_each_analytic_surface() {
    for case in cases() {
        let mesh = load(&case);
        let a = &case["analytic"];
        let mut rim = vec![false; mesh.vertices().len()];
        for &k in mesh.boundary_loops().iter().flatten() {
            rim[k as usize] = true;
        }
        for (i, (v, n)) in mesh
            .vertices()
            .iter()
            .zip(mesh.vertex_normals())
            .enumerate()
        {
            let p = v * 1e3;
            let exact = match a["kind"].as_str().unwrap() {
                "plane" => Vec3::z(),
                "cylinder" => Vec3::new(p.x, 0.0, p.z).normalize(),
                "sphere" => p.normalize(),
                _ => {
                    let c = a["c_mm"].as_f64().unwrap();
                    Vec3::new(-2.0 * p.x / c, 2.0 * p.y / c, 1.0).normalize()
                }
            };
            // Rim vertices have one-sided fans, tilted by about half a facet's turn.
            let tol: f64 = if rim[i] { 1.0 } else { 0.5 };
            assert!(
                n.dot(&exact) > tol.to_radians().cos(),
                "{}: {n} vs {exact} at {p}",
                mesh.name()
            );
        }
    }
}

#[test]
fn units_and_placement_map_the_file_into_the_workpiece_frame() {
    let tri = [[0.0, 0.0, 0.0], [100.0, 0.0, 0.0], [0.0, 50.0, 0.0]];
    let pose = pose_from_xyz_rpy([0.1, 0.2, 0.3], [0.0, 0.0, std::f64::consts::FRAC_PI_2]);
    let options = MeshOptions {
        units: Units::Mm,
        workpiece_from_part: pose,
        flip: false,
        fix_winding: false,
    };
    let mesh = Mesh::from_triangles("tri", &tri, &[[0, 1, 2]], &options).unwrap();
    let v = mesh.vertices();
    assert!((v[1] - Vec3::new(0.1, 0.3, 0.3)).norm() < 1e-15);
    assert!((v[2] - Vec3::new(0.05, 0.2, 0.3)).norm() < 1e-15);
    assert!((mesh.face_normals()[0] - Vec3::z()).norm() < 1e-15);
    let flipped = Mesh::from_triangles(
        "tri",
        &tri,
        &[[0, 1, 2]],
        &MeshOptions {
            flip: true,
            ..options
        },
    )
    .unwrap();
    assert!((flipped.face_normals()[0] + Vec3::z()).norm() < 1e-15);
    // The same triangle in metres is 1000 times larger: 100 m across is refused.
    let e = Mesh::from_triangles(
        "tri",
        &tri,
        &[[0, 1, 2]],
        &MeshOptions {
            units: Units::M,
            ..options
        },
    )
    .unwrap_err();
    assert!(
        e.to_string()
            .starts_with("tri: units: the part is 111.803 m across"),
        "{e}"
    );
    assert_eq!(Units::parse("m").unwrap(), Units::M);
    assert!(
        Units::parse("inch")
            .unwrap_err()
            .to_string()
            .starts_with("units:")
    );
}

#[test]
fn ascii_and_binary_stl_of_the_same_triangles_agree() {
    let ascii = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 10 0 0\nvertex 0 10 0\nendloop\nendfacet\nfacet normal 0 0 1\nouter loop\nvertex 10 0 0\nvertex 10 10 0\nvertex 0 10 0\nendloop\nendfacet\nendsolid t\n";
    let a = Mesh::from_bytes(
        "a.stl",
        MeshFormat::Stl,
        ascii.as_bytes(),
        &MeshOptions::default(),
    )
    .unwrap();
    let mut bin = vec![0u8; 80];
    bin.extend_from_slice(&2u32.to_le_bytes());
    for t in [
        [[0.0f32, 0.0, 0.0], [10.0, 0.0, 0.0], [0.0, 10.0, 0.0]],
        [[10.0, 0.0, 0.0], [10.0, 10.0, 0.0], [0.0, 10.0, 0.0]],
    ] {
        bin.extend([0.0f32, 0.0, 1.0].iter().flat_map(|x| x.to_le_bytes()));
        for v in t {
            bin.extend(v.iter().flat_map(|x| x.to_le_bytes()));
        }
        bin.extend([0u8, 0]);
    }
    let b = Mesh::from_bytes("b.stl", MeshFormat::Stl, &bin, &MeshOptions::default()).unwrap();
    assert_eq!(a.vertices(), b.vertices());
    assert_eq!(a.triangles(), b.triangles());
    assert_eq!(a.vertices().len(), 4, "shared corners merged");
    assert_eq!(a.defects().boundary_loops, 1);
    // A truncated copy names the triangle where the data stop.
    let e = Mesh::from_bytes(
        "b.stl",
        MeshFormat::Stl,
        &bin[..bin.len() - 7],
        &MeshOptions::default(),
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "b.stl: triangle 1: truncated binary STL: the header announces 2 triangles, the file holds 1"
    );
    // A header announcing fewer triangles than the file holds: the reader stopped at the count and
    // the part lost a triangle without a word. Padding shorter than a record is still accepted.
    let mut under = bin.clone();
    under[80..84].copy_from_slice(&1u32.to_le_bytes());
    let e =
        Mesh::from_bytes("b.stl", MeshFormat::Stl, &under, &MeshOptions::default()).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("b.stl: header: the header announces 1 triangles, the file holds 2"),
        "{e}"
    );
    let mut padded = bin.clone();
    padded.extend([0u8; 49]);
    let c = Mesh::from_bytes("b.stl", MeshFormat::Stl, &padded, &MeshOptions::default()).unwrap();
    assert_eq!(c.triangles(), b.triangles());
}

#[test]
fn bad_files_give_one_line_errors_naming_the_file_and_the_place() {
    let o = MeshOptions::default();
    let check = |e: Error, start: &str| {
        let text = e.to_string();
        assert!(text.starts_with(start), "{text}");
        assert!(!text.contains('\n'), "{text}");
    };
    check(
        Mesh::from_bytes("e.stl", MeshFormat::Stl, b"", &o).unwrap_err(),
        "e.stl: file: the file is empty",
    );
    check(
        Mesh::from_bytes("h.stl", MeshFormat::Stl, &[1u8; 40], &o).unwrap_err(),
        "h.stl: header: truncated",
    );
    let mut zero = vec![0u8; 80];
    zero.extend(0u32.to_le_bytes());
    check(
        Mesh::from_bytes("z.stl", MeshFormat::Stl, &zero, &o).unwrap_err(),
        "z.stl: faces: the mesh has no triangles",
    );
    let nan = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex nan 0 0\nvertex 0 10 0\nendloop\nendfacet\nendsolid t\n";
    check(
        Mesh::from_bytes("n.stl", MeshFormat::Stl, nan.as_bytes(), &o).unwrap_err(),
        "n.stl: line 5: vertex: \"nan\" is not a finite number",
    );
    // Binary STL: the reader indexes corners as it reads them, and names the triangle and corner.
    let mut bin = vec![0u8; 80];
    bin.extend(2u32.to_le_bytes());
    for corners in [
        [[0.0f32, 0.0, 0.0], [10.0, 0.0, 0.0], [0.0, 10.0, 0.0]],
        [
            [10.0, 0.0, 0.0],
            [10.0, 10.0, f32::INFINITY],
            [0.0, 10.0, 0.0],
        ],
    ] {
        bin.extend([0u8; 12]);
        for c in corners {
            for x in c {
                bin.extend(x.to_le_bytes());
            }
        }
        bin.extend([0u8; 2]);
    }
    check(
        Mesh::from_bytes("b.stl", MeshFormat::Stl, &bin, &o).unwrap_err(),
        "b.stl: triangle 1, corner 2: coordinates are not finite: [10.0, 10.0, inf]",
    );
    let nan = "v 0 0 0\nv 10 0 0\nv 0 nan 0\nf 1 2 3\n";
    check(
        Mesh::from_bytes("n.obj", MeshFormat::Obj, nan.as_bytes(), &o).unwrap_err(),
        "n.obj: line 3: v: \"nan\" is not a finite number",
    );
    // A face of two vertices was triangulated into a degenerate triangle and reported "closed".
    let two = "v 0 0 0\nv 10 0 0\nv 0 10 0\nf 1 2 3\nf 1 2 # a comment\n";
    check(
        Mesh::from_bytes("f.obj", MeshFormat::Obj, two.as_bytes(), &o).unwrap_err(),
        "f.obj: line 5: a face needs at least 3 vertices, got 2",
    );
    let e = Mesh::from_triangles(
        "n",
        &[[0.0; 3], [f64::NAN, 0.0, 0.0], [0.0, 1.0, 0.0]],
        &[[0, 1, 2]],
        &o,
    )
    .unwrap_err();
    check(e, "n: vertex 1: coordinates are not finite");
    let ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n10 0 0\n0 10 0\n3 0 1 7\n";
    check(
        Mesh::from_bytes("i.ply", MeshFormat::Ply, ply.as_bytes(), &o).unwrap_err(),
        "i.ply: triangle 0: vertex index 7 out of range",
    );
    check(
        Mesh::from_bytes("g.ply", MeshFormat::Ply, b"ply\nformat nonsense\n", &o).unwrap_err(),
        "g.ply: data:",
    );
    let obj = "v 0 0 0\nv 10 0 0\nv 0 10 0\n";
    check(
        Mesh::from_bytes("o.obj", MeshFormat::Obj, obj.as_bytes(), &o).unwrap_err(),
        "o.obj: faces: the mesh has no triangles",
    );
    check(
        Mesh::load(std::path::Path::new("/nonexistent/part.stl"), &o).unwrap_err(),
        "/nonexistent/part.stl: file:",
    );
    let tmp = std::env::temp_dir().join("burnish-mesh-test.step");
    std::fs::write(&tmp, b"ISO-10303-21;").unwrap();
    check(
        Mesh::load(&tmp, &o).unwrap_err(),
        &format!("{}: file name: unknown mesh format", tmp.display()),
    );
    // Truncated files of every format fail cleanly (no panic) wherever they are cut.
    for case in cases() {
        let path = data().join(case["file"].as_str().unwrap());
        let bytes = std::fs::read(&path).unwrap();
        let format = MeshFormat::from_path(&path).unwrap();
        for cut in [1, 7, 80, 83, 100, 1000, bytes.len() / 2, bytes.len() - 3] {
            if let Err(e) = Mesh::from_bytes("cut", format, &bytes[..cut], &o) {
                assert!(e.to_string().starts_with("cut: "), "{e}");
            }
        }
    }
}

#[test]
fn rays_hit_the_cylinder_where_the_analytic_surface_is() {
    let case = cases()
        .into_iter()
        .find(|c| c["analytic"]["kind"] == "cylinder")
        .unwrap();
    let mesh = load(&case);
    for k in 0..20 {
        let phi = 0.1 + 0.15 * k as f64;
        let dir = -Vec3::new(phi.cos(), 0.0, phi.sin());
        let origin = -dir * 0.2 + Vec3::new(0.0, 0.01 * (k as f64 - 10.0) / 3.0, 0.0);
        let hit = mesh.cast_ray(&origin, &dir, 1.0).unwrap();
        let r = (hit.point.x.powi(2) + hit.point.z.powi(2)).sqrt();
        assert!((r - 0.05).abs() < 0.005e-3, "r = {r}");
        assert!((hit.distance - 0.15).abs() < 0.005e-3);
        assert!(hit.normal.dot(&-dir) > 0.9999);
    }
    assert!(
        mesh.cast_ray(&Vec3::new(0.0, 0.2, 0.0), &Vec3::y(), 1.0)
            .is_none()
    );
}

#[test]
fn decimation_keeps_the_shape_within_the_budget() {
    let case = cases()
        .into_iter()
        .find(|c| c["analytic"]["kind"] == "sphere")
        .unwrap();
    let mesh = load(&case);
    let (v, t) = mesh.decimated(2000);
    assert!(t.len() <= 2000 && t.len() > 500, "{}", t.len());
    for p in &v {
        let r = (p[0] as f64).hypot(p[1] as f64).hypot(p[2] as f64);
        assert!((r - 0.1).abs() < 3e-3, "{r}");
    }
    let (_, all) = mesh.decimated(1_000_000);
    assert_eq!(all.len(), mesh.triangles().len());
}

#[test]
fn reader_faults_name_the_line_and_the_word() {
    // stl_io, tobj and ply-rs said "triangle 0: invalid float literal", "data: position parse
    // error", "data: face vertex index out of bounds" or dumped a Debug value with a typo.
    let o = MeshOptions::default();
    let err = |name: &str, format: MeshFormat, text: &str| {
        Mesh::from_bytes(name, format, text.as_bytes(), &o)
            .unwrap_err()
            .to_string()
    };
    let facet = |v: &str| {
        format!(
            "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex {v}\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n"
        )
    };
    // (file, format, text, the line and the words the message must name)
    let cases: [(&str, MeshFormat, String, &str, &str); 6] = [
        ("a.stl", MeshFormat::Stl, facet("1 banana 0"), "line 5", "\"banana\" is not a number"),
        ("a.stl", MeshFormat::Stl, facet("1 1e300 0"), "line 5", "single-precision"),
        (
            "a.stl",
            MeshFormat::Stl,
            "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\nendsolid t\n".into(),
            "line 2",
            "2 vertices, not 3",
        ),
        ("a.obj", MeshFormat::Obj, "v 0 0 0\nv zero 0 0\nv 0 1 0\nf 1 2 3\n".into(), "line 2", "\"zero\" is not a number"),
        ("a.obj", MeshFormat::Obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n".into(), "line 4", "vertex index 9"),
        ("a.obj", MeshFormat::Obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n".into(), "line 4", "vertex index 0"),
    ];
    for (name, format, text, line, words) in &cases {
        let e = err(name, *format, text);
        assert!(e.contains(line) && e.contains(words), "{text:?}: {e}");
    }
    let e = err(
        "a.ply",
        MeshFormat::Ply,
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1\n3 0 1 2\n",
    );
    assert!(
        !e.contains("Couln't") && !e.contains("Custom {") && e.contains("line"),
        "{e}"
    );
    // The same files without the fault load.
    Mesh::from_bytes("a.stl", MeshFormat::Stl, facet("1 0 0").as_bytes(), &o).unwrap();
    Mesh::from_bytes(
        "a.obj",
        MeshFormat::Obj,
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
        &o,
    )
    .unwrap();
}

/// `mesh` with the triangles whose bit in the xorshift stream is set (each with probability
/// `share`) turned over, as a fresh mesh in metres: the input of the winding fix.
fn with_flips(mesh: &Mesh, seed: u64, share: f64, fix_winding: bool) -> (Mesh, usize) {
    let mut s = seed | 1;
    let mut flipped = 0;
    let triangles: Vec<[u32; 3]> = mesh
        .triangles()
        .iter()
        .map(|&[a, b, c]| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            if ((s >> 11) as f64 / (1u64 << 53) as f64) < share {
                flipped += 1;
                [a, c, b]
            } else {
                [a, b, c]
            }
        })
        .collect();
    let vertices: Vec<[f64; 3]> = mesh.vertices().iter().map(|v| [v.x, v.y, v.z]).collect();
    let options = MeshOptions {
        units: Units::M,
        fix_winding,
        ..MeshOptions::default()
    };
    let out = Mesh::from_triangles("flipped", &vertices, &triangles, &options).unwrap();
    (out, flipped)
}

/// How many face normals of `a` point against `b`'s (same triangles, possibly turned over).
fn opposed(a: &Mesh, b: &Mesh) -> usize {
    a.face_normals()
        .iter()
        .zip(b.face_normals())
        .filter(|(x, y)| x.dot(y) < 0.0)
        .count()
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(12))]

    /// Triangles turned over at random come back: on the closed sphere all outward whatever the
    /// share, on the open saddle and plane to the side most triangles had in the input.
    #[test]
    fn fix_winding_undoes_random_flips(seed in proptest::prelude::any::<u64>(), share in 0.0f64..1.0) {
        for file in ["meshes/sphere.ply", "meshes/saddle.ply", "meshes/plane.obj"] {
            let original = Mesh::load(&data().join(file), &MeshOptions::default()).unwrap();
            proptest::prop_assert!(original.defects().outward_consistent, "{}", file);
            let closed = original.defects().closed;
            let (broken, flipped) = with_flips(&original, seed, share, false);
            let (fixed, _) = with_flips(&original, seed, share, true);
            proptest::prop_assert_eq!(opposed(&broken, &original), flipped);
            proptest::prop_assert_eq!(fixed.defects().inconsistent_edges, 0, "{}", file);
            let n = original.triangles().len();
            let want = if closed || 2 * flipped < n { 0 } else if 2 * flipped > n { n } else { usize::MAX };
            if want != usize::MAX {
                proptest::prop_assert_eq!(opposed(&fixed, &original), want, "{} ({} of {} flipped)", file, flipped, n);
            }
        }
    }
}

#[test]
fn fix_winding_refuses_a_moebius_strip_and_leaves_a_coherent_mesh_as_it_is() {
    // A band of 24 quads about the z axis with half a twist: one-sided.
    let n = 24;
    let mut vertices = Vec::new();
    for i in 0..n {
        let u = i as f64 / n as f64 * std::f64::consts::TAU;
        for w in [-1.0, 1.0] {
            let (r, z) = (1.0 + 0.3 * w * (u / 2.0).cos(), 0.3 * w * (u / 2.0).sin());
            vertices.push([r * u.cos(), r * u.sin(), z]);
        }
    }
    let mut triangles = Vec::new();
    for i in 0..n as u32 {
        let (a, b) = (2 * i, 2 * i + 1);
        // The last quad joins the first with its sides swapped: the half twist.
        let (c, d) = if i + 1 == n as u32 {
            (1, 0)
        } else {
            (2 * i + 2, 2 * i + 3)
        };
        triangles.push([a, c, b]);
        triangles.push([b, c, d]);
    }
    let options = |fix_winding| MeshOptions {
        units: Units::M,
        fix_winding,
        ..MeshOptions::default()
    };
    let strip = Mesh::from_triangles("strip", &vertices, &triangles, &options(false)).unwrap();
    assert!(strip.defects().inconsistent_edges > 0);
    let e = Mesh::from_triangles("strip", &vertices, &triangles, &options(true)).unwrap_err();
    assert!(e.to_string().contains("one-sided"), "{e}");
    // A coherent open mesh keeps every triangle as it was.
    let saddle = Mesh::load(&data().join("meshes/saddle.ply"), &MeshOptions::default()).unwrap();
    let (same, flipped) = with_flips(&saddle, 7, 0.0, true);
    assert_eq!(flipped, 0);
    assert_eq!(same.triangles(), saddle.triangles());
}

/// Against trimesh (tools/refgen/fix_winding_trimesh.py): closed meshes (an icosphere, a torus, two
/// disjoint boxes) and an open plate with 10, 30 and 60 % of their faces turned over, repaired by
/// trimesh.repair.fix_winding (and fix_inversion where closed). Closed: the same winding face by face.
/// Open: trimesh keeps the side of the face its walk starts from, Burnish the side most faces had, so
/// the two agree up to one turn of the whole plate, and Burnish's side is the majority's.
#[test]
fn fix_winding_agrees_with_trimesh_repair() {
    let text = std::fs::read_to_string(data().join("fix_winding_trimesh.json")).unwrap();
    let doc: Value = serde_json::from_str(&text).unwrap();
    let faces = |v: &Value| -> Vec<[u32; 3]> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|f| std::array::from_fn(|k| f[k].as_u64().unwrap() as u32))
            .collect()
    };
    // Whether two windings of the same triangle run the same way round.
    let same_turn =
        |a: [u32; 3], b: [u32; 3]| (0..3).any(|r| [a[r], a[(r + 1) % 3], a[(r + 2) % 3]] == b);
    let options = MeshOptions {
        units: Units::M,
        fix_winding: true,
        ..MeshOptions::default()
    };
    let cases = doc["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 12);
    for case in cases {
        let name = case["name"].as_str().unwrap();
        let vertices: Vec<[f64; 3]> = doc["vertices"][name]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| std::array::from_fn(|k| p[k].as_f64().unwrap()))
            .collect();
        let broken = faces(&case["faces"]);
        let want = faces(&case["trimesh_faces"]);
        let mesh = Mesh::from_triangles(name, &vertices, &broken, &options).unwrap();
        assert_eq!(mesh.defects().inconsistent_edges, 0, "{name}");
        assert_eq!(mesh.defects().closed, case["closed"].as_bool().unwrap());
        let agree = mesh
            .triangles()
            .iter()
            .zip(&want)
            .filter(|&(&a, &b)| same_turn(a, b))
            .count();
        let n = want.len();
        let share = case["share"].as_f64().unwrap();
        if mesh.defects().closed {
            assert_eq!(
                agree, n,
                "{name} {share}: {agree} of {n} faces as trimesh's"
            );
            assert!(mesh.defects().outward_consistent, "{name}");
        } else {
            assert!(agree == n || agree == 0, "{name} {share}: {agree} of {n}");
            // The side most of the broken faces had.
            let kept = mesh
                .triangles()
                .iter()
                .zip(&broken)
                .filter(|&(&a, &b)| a == b)
                .count();
            assert!(2 * kept >= n, "{name} {share}: kept {kept} of {n}");
        }
    }
}
