"""Meshes and tool paths from Python (issue 11): the tessellated analytic surfaces of
tools/refgen/meshes_trimesh.py against trimesh (meshes_trimesh.json: counts, area, vertex normals,
closest points) and against their analytic forms (contact points, normals, spacing, lead and tilt),
the CLI's toolpath.csv, and bad input."""
import csv
import os
import subprocess

import numpy as np
import pytest

import burnish
from conftest import DATA, load

TRIMESH = load("meshes_trimesh.json")
CASES = {c["analytic"]["kind"]: c for c in TRIMESH["cases"]}
COLUMNS = ["pass", "s_m", "x_m", "y_m", "z_m", "nx", "ny", "nz", "qw", "qx", "qy", "qz"]


@pytest.fixture(scope="module")
def meshes():
    return {k: burnish.Mesh.load(DATA / c["file"], units=c["units"]) for k, c in CASES.items()}


def analytic(kind, p):
    """Distance of points p (N, 3) [m] from the analytic surface and its unit normal there."""
    a = CASES[kind]["analytic"]
    if kind == "plane":
        n = np.broadcast_to(np.array(a["normal"], float), p.shape)
        return np.abs(p @ np.array(a["normal"], float) - a["offset_mm"] * 1e-3), n
    if kind == "cylinder":
        axis = np.array(a["axis"], float)
        rel = p - np.array(a["axis_point_mm"]) * 1e-3
        radial = rel - np.outer(rel @ axis, axis)
        r = np.linalg.norm(radial, axis=1)
        return np.abs(r - a["radius_mm"] * 1e-3), radial / r[:, None]
    if kind == "sphere":
        rel = p - np.array(a["centre_mm"]) * 1e-3
        r = np.linalg.norm(rel, axis=1)
        return np.abs(r - a["radius_mm"] * 1e-3), rel / r[:, None]
    c = a["c_mm"] * 1e-3  # z = (x^2 - y^2) / c
    x, y, z = p.T
    n = np.stack([-2 * x / c, 2 * y / c, np.ones_like(x)], axis=1)
    n /= np.linalg.norm(n, axis=1)[:, None]
    # The vertical distance times the normal's z bounds the distance.
    return np.abs((z - (x * x - y * y) / c) * n[:, 2]), n


def rotate(q, v):
    """Rotates v (3,) by unit quaternions q (N, 4) in (w, x, y, z) order."""
    w, u = q[:, :1], q[:, 1:]
    t = 2 * np.cross(u, np.broadcast_to(v, u.shape))
    return v + w * t + np.cross(u, t)


@pytest.mark.parametrize("kind", sorted(CASES))
def test_meshes_load_as_trimesh_reads_them(kind, meshes):
    c, m = CASES[kind], meshes[kind]
    assert m.vertices.shape == (c["vertices"], 3) and m.vertices.dtype == np.float64
    assert m.triangles.shape == (c["triangles"], 3) and m.triangles.dtype == np.int64
    assert m.vertex_normals.shape == m.vertices.shape
    assert m.face_normals.shape == (c["triangles"], 3)
    assert np.allclose(np.linalg.norm(m.vertex_normals, axis=1), 1, rtol=0, atol=1e-12)
    s = m.stats
    assert s["triangles"] == c["triangles"] and s["vertices"] == c["vertices"]
    assert abs(s["area_m2"] - c["area_mm2"] * 1e-6) < 1e-9 * c["area_mm2"] * 1e-6
    assert np.allclose(m.bounds, [s["bbox_min_m"], s["bbox_max_m"]], rtol=0, atol=0)
    d = m.defects
    assert d == s["defects"]
    assert d["degenerate_triangles"] + d["non_manifold_edges"] + d["inconsistent_edges"] == 0
    assert d["closed"] == c["watertight"] and d["outward_consistent"]
    assert d["boundary_loops"] == len(m.boundary_loops) == 1
    assert d["boundary_edges"] == len(m.boundary_loops[0])
    # The area from the arrays.
    v, t = m.vertices, m.triangles
    area = 0.5 * np.linalg.norm(np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]]), axis=1).sum()
    assert abs(area - s["area_m2"]) < 1e-12


@pytest.mark.parametrize("kind", sorted(CASES))
def test_vertex_normals_are_trimeshs(kind, meshes):
    c, m = CASES[kind], meshes[kind]
    pts = np.array(c["normal_vertices_mm"]) * 1e-3
    want = np.array(c["vertex_normals"])
    # Each reference point is a vertex.
    idx = np.array([np.argmin(np.linalg.norm(m.vertices - p, axis=1)) for p in pts])
    assert np.abs(m.vertices[idx] - pts).max() < 1e-12
    assert np.abs(m.vertex_normals[idx] - want).max() < 1e-9


@pytest.mark.parametrize("kind", sorted(CASES))
def test_closest_points_agree_with_trimesh_proximity(kind, meshes):
    c, m = CASES[kind], meshes[kind]
    q = np.array(c["query_mm"]) * 1e-3
    p, tri, dist = m.closest_point(q)
    assert p.shape == (len(q), 3) and tri.shape == (len(q),) and tri.dtype == np.int64
    assert np.abs(dist - np.array(c["distance_mm"]) * 1e-3).max() < 1e-10
    assert np.abs(p - np.array(c["closest_mm"]) * 1e-3).max() < 1e-6
    assert np.allclose(np.linalg.norm(p - q, axis=1), dist, rtol=0, atol=1e-15)
    # The point is on its triangle's plane.
    v, t, n = m.vertices, m.triangles, m.face_normals
    assert np.abs(np.einsum("ij,ij->i", p - v[t[tri, 0]], n[tri])).max() < 1e-12
    # One point at a time gives the same; a big batch runs in parallel and agrees.
    p0, t0, d0 = m.closest_point(q[0])
    assert p0.shape == (3,) and isinstance(t0, int) and isinstance(d0, float)
    assert np.array_equal(p0, p[0]) and t0 == tri[0] and d0 == dist[0]
    big = np.repeat(q, 200, axis=0)
    pb, tb, db = m.closest_point(big)
    assert np.array_equal(db, np.repeat(dist, 200)) and np.array_equal(tb, np.repeat(tri, 200))


def test_mesh_from_arrays_and_bad_meshes(tmp_path):
    v = [[0, 0, 0], [0.1, 0, 0], [0.1, 0.06, 0], [0, 0.06, 0]]
    plate = burnish.Mesh.from_arrays(v, [[0, 1, 2], [0, 2, 3]])
    assert np.allclose(plate.face_normals, [[0, 0, 1]] * 2)
    assert plate.stats["area_m2"] == pytest.approx(0.006, rel=1e-12)
    mm = burnish.Mesh.from_arrays(np.array(v) * 1e3, np.array([[0, 1, 2], [0, 2, 3]], np.uint32), units="mm")
    assert np.allclose(mm.vertices, plate.vertices, rtol=0, atol=1e-15)
    assert np.allclose(burnish.Mesh.from_arrays(v, [[0, 1, 2]], flip=True).face_normals, [[0, 0, -1]])
    with pytest.raises(burnish.BurnishError, match=r"vertices\[1\]: entry 0 is not finite"):
        burnish.Mesh.from_arrays([[0, 0, 0], [np.nan, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    with pytest.raises(burnish.BurnishError, match=r"triangles\[0\]: index -1"):
        burnish.Mesh.from_arrays(v, [[0, 1, -1]])
    with pytest.raises(burnish.BurnishError, match=r"triangles: expected shape \(T, 3\)"):
        burnish.Mesh.from_arrays(v, [0, 1, 2])
    with pytest.raises(burnish.BurnishError, match="integer vertex indices"):
        burnish.Mesh.from_arrays(v, [[0.0, 1.0, 2.0]])
    with pytest.raises(burnish.BurnishError, match=r"vertices: expected shape \(N, 3\)"):
        burnish.Mesh.from_arrays([0, 1, 2], [[0, 1, 2]])
    with pytest.raises(burnish.BurnishError, match="out of range"):
        burnish.Mesh.from_arrays(v, [[0, 1, 9]])
    with pytest.raises(burnish.BurnishError, match=r"units: must be \"mm\" or \"m\""):
        burnish.Mesh.from_arrays(v, [[0, 1, 2]], units="inch")
    # Files: empty, truncated, unknown format, missing, and a size that betrays the units.
    empty = tmp_path / "e.stl"
    empty.write_bytes(b"")
    with pytest.raises(burnish.BurnishError, match="e.stl: file: the file is empty"):
        burnish.Mesh.load(empty)
    trunc = tmp_path / "h.stl"
    trunc.write_bytes(b"\x01" * 40)
    with pytest.raises(burnish.BurnishError, match="h.stl: header: truncated"):
        burnish.Mesh.load(trunc)
    step = tmp_path / "part.step"
    step.write_text("ISO-10303-21;")
    with pytest.raises(burnish.BurnishError, match="unknown mesh format"):
        burnish.Mesh.load(step)
    with pytest.raises(burnish.BurnishError, match="nope.stl"):
        burnish.Mesh.load(tmp_path / "nope.stl")
    with pytest.raises(burnish.BurnishError, match="units"):
        burnish.Mesh.load(DATA / CASES["plane"]["file"], units="m")
    with pytest.raises(burnish.BurnishError, match=r"points\[1\]: entry 2 is not finite"):
        plate.closest_point([[0, 0, 0], [0, 0, np.inf]])


def test_raster_on_the_plane(meshes):
    m = meshes["plane"]
    job = burnish.toolpath(m, "raster", line_spacing_mm=5.0, point_spacing_mm=1.0)
    assert list(job) == COLUMNS + ["summary"]
    n = len(job["s_m"])
    assert n > 100 and all(job[k].shape == (n,) for k in COLUMNS)
    assert job["pass"].dtype == np.int64 and np.all(np.diff(job["pass"]) >= 0)
    s = job["summary"]
    assert s["passes"] == job["pass"].max() + 1 and s["points"] == n
    assert s["planner"]["line_spacing_mm"] == 5.0 and s["mesh"] == m.stats
    p = np.stack([job["x_m"], job["y_m"], job["z_m"]], axis=1)
    normal = np.stack([job["nx"], job["ny"], job["nz"]], axis=1)
    # On the mesh and on the analytic plane, normals on its normal.
    assert m.closest_point(p)[2].max() < 0.01e-3
    d, n_exact = analytic("plane", p)
    assert d.max() < 0.02e-3
    assert np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", normal, n_exact), -1, 1))).max() < 0.5
    # Passes parallel to x (direction 0), 5 mm apart in y; points 1 mm apart along each pass.
    ys = np.array([job["y_m"][job["pass"] == k].mean() for k in range(s["passes"])])
    assert np.abs(np.abs(np.diff(np.sort(ys))) / 5e-3 - 1).max() < 0.01
    for k in range(s["passes"]):
        on = job["pass"] == k
        step = np.linalg.norm(np.diff(p[on], axis=0), axis=1)
        assert np.abs(step[:-1] / 1e-3 - 1).max() < 0.02 and 0 < step[-1] <= 1.02e-3
        assert np.abs(np.diff(job["s_m"][on]) - step).max() < 1e-9
    # Tool z against the surface, x along the travel.
    q = np.stack([job["qw"], job["qx"], job["qy"], job["qz"]], axis=1)
    assert np.allclose(np.linalg.norm(q, axis=1), 1, rtol=0, atol=1e-12)
    assert np.abs(rotate(q, np.array([0.0, 0.0, 1.0])) + normal).max() < 1e-9


def test_surface_spacing_on_the_cylinder_and_lead_and_tilt_on_the_sphere(meshes):
    cyl = burnish.toolpath(meshes["cylinder"], spacing="surface", line_spacing_mm=5.0, direction_deg=90.0)
    p = np.stack([cyl["x_m"], cyl["y_m"], cyl["z_m"]], axis=1)
    d, _ = analytic("cylinder", p)
    assert d.max() < 0.02e-3
    assert cyl["summary"]["planner"]["spacing"] == "surface"

    sphere = meshes["sphere"]
    plain = burnish.toolpath(sphere, line_spacing_mm=10.0)
    turned = burnish.toolpath(sphere, line_spacing_mm=10.0, lead_deg=8.0, tilt_deg=-3.0)
    assert turned["summary"]["tool"]["lead_deg"] == 8.0
    qa = np.stack([plain[k] for k in ("qw", "qx", "qy", "qz")], axis=1)
    qb = np.stack([turned[k] for k in ("qw", "qx", "qy", "qz")], axis=1)
    p = np.stack([plain["x_m"], plain["y_m"], plain["z_m"]], axis=1)
    _, n = analytic("sphere", p)
    za, zb = rotate(qa, np.array([0.0, 0.0, 1.0])), rotate(qb, np.array([0.0, 0.0, 1.0]))
    # Before lead and tilt the tool axis is the inward analytic normal within 0.5 deg; lead 8 and
    # tilt -3 turn it by acos(cos 8 cos 3) from there.
    assert np.degrees(np.arccos(np.clip(-np.einsum("ij,ij->i", za, n), -1, 1))).max() < 0.5
    want = np.degrees(np.arccos(np.cos(np.radians(8.0)) * np.cos(np.radians(3.0))))
    got = np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", za, zb), -1, 1)))
    assert np.abs(got - want).max() < 0.05


@pytest.mark.parametrize("planner,params", [
    ("cross-hatch", {"line_spacing_mm": 10.0, "cross_angle_deg": 90.0}),
    ("boundary", {"offset_mm": 5.0, "count": 2}),
])
def test_other_planners_stay_on_the_saddle(planner, params, meshes):
    job = burnish.toolpath(meshes["saddle"], planner, **params)
    p = np.stack([job["x_m"], job["y_m"], job["z_m"]], axis=1)
    assert analytic("saddle", p)[0].max() < 0.02e-3
    assert job["summary"]["planner"]["planner"] == planner


def test_toolpath_parameters_are_checked(meshes):
    m = meshes["plane"]
    with pytest.raises(burnish.BurnishError, match=r"^line_spacing: unknown tool path parameter"):
        burnish.toolpath(m, line_spacing=5.0)
    with pytest.raises(burnish.BurnishError, match=r"line_spacing_mm: must be finite and positive, got -1"):
        burnish.toolpath(m, line_spacing_mm=-1.0)
    with pytest.raises(burnish.BurnishError, match="line_spacing_mm: must be finite"):
        burnish.toolpath(m, line_spacing_mm=np.nan)
    with pytest.raises(burnish.BurnishError, match=r"^line_spacing_mm: invalid type: string"):
        burnish.toolpath(m, line_spacing_mm="5")
    with pytest.raises(burnish.BurnishError, match=r"^spacing: unknown variant `curved`"):
        burnish.toolpath(m, spacing="curved")
    with pytest.raises(burnish.BurnishError, match=r"^planner: unknown variant `zigzag`"):
        burnish.toolpath(m, "zigzag")
    # Finite but absurd: it surfaced as "t: node 1 is not finite" of an internal spline.
    with pytest.raises(burnish.BurnishError, match=r"^standoff_mm: 1e300 mm is beyond 20000 mm, the largest part$"):
        burnish.toolpath(m, standoff_mm=1e300)
    with pytest.raises(burnish.BurnishError, match="lead_deg"):
        burnish.toolpath(m, lead_deg=95.0)
    # NumPy scalars and arrays are numbers and lists.
    a = burnish.toolpath(m, line_spacing_mm=np.float32(10.0), count=np.int64(1))
    b = burnish.toolpath(m, line_spacing_mm=10.0)
    assert np.array_equal(a["x_m"], b["x_m"])
    burnish.toolpath(meshes["cylinder"], "spiral", axis=np.array([0, 1, 0]), pitch_mm=6.0)


@pytest.mark.skipif(not os.environ.get("BURNISH_EXE"), reason="set BURNISH_EXE to compare with the CLI")
def test_columns_equal_the_clis_toolpath_csv(tmp_path, meshes):
    path = DATA / CASES["saddle"]["file"]
    out = tmp_path / "out"
    subprocess.run(
        [os.environ["BURNISH_EXE"], "toolpath", str(path), "--line-spacing-mm", "8",
         "--lead-deg", "5", "--out", str(out)],
        check=True, capture_output=True,
    )
    with open(out / "toolpath.csv") as f:
        rows = list(csv.reader(f))
    assert rows[0] == COLUMNS
    cli = np.array(rows[1:], float)
    job = burnish.toolpath(meshes["saddle"], line_spacing_mm=8.0, lead_deg=5.0)
    ours = np.stack([job[k] for k in COLUMNS], axis=1)
    assert ours.shape == cli.shape
    assert np.abs(ours - cli).max() < 1e-12


def test_far_query_points_are_errors_naming_the_point(meshes):
    # parry3d panicked (PanicException) beyond about 1.3e154 m.
    m = next(iter(meshes.values()))
    q = np.zeros((3, 3))
    q[1, 2] = 1e155
    with pytest.raises(burnish.BurnishError, match=r"^points\[1\]: coordinate 2 is 1e155 m, beyond the 1e100 m"):
        m.closest_point(q)
    p, tri, dist = m.closest_point(np.array([1e90, 0.0, 0.0]))
    assert abs(dist / 1e90 - 1.0) < 1e-9


def test_fix_winding_turns_flipped_faces_back():
    # A 2 x 2 plate of quads, one triangle turned over: refused by the planner, whole with fix_winding.
    v = [[0.01 * i, 0.01 * j, 0.0] for i in range(3) for j in range(3)]
    t = []
    for i in range(2):
        for j in range(2):
            k = 3 * i + j
            t.append([k, k + 3, k + 4])
            t.append([k, k + 1, k + 4] if (i, j) == (1, 1) else [k, k + 4, k + 1])
    broken = burnish.Mesh.from_arrays(v, t)
    assert broken.defects["inconsistent_edges"] > 0
    fixed = burnish.Mesh.from_arrays(v, t, fix_winding=True)
    assert fixed.defects["inconsistent_edges"] == 0
    assert np.allclose(fixed.face_normals, [[0, 0, 1]] * len(t))
