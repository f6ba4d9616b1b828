#!/usr/bin/env python3
"""Coherent re-winding of a mesh: Burnish's MeshOptions::fix_winding (criterion group
`mesh_winding` in crates/burnish/benches/toolpath.rs) against trimesh.repair.fix_winding on the same
mesh, in the same run.

The mesh (built the same way on both sides): z = 10 sin(x / 20) cos(y / 25) mm on a 300 x 300 mm
grid of 224 x 224 vertices, in metres, 99 458 triangles (all first triangles of the quads, then all
second ones); a triangle is turned over when the xorshift64 (13, 7, 17) stream from
0x9E3779B97F4A7C15 gives a 53-bit uniform below 0.3, one number per triangle in order.

Burnish's time of the fix is the criterion median of the load with the fix minus the load without it
(`Mesh::from_triangles`: merging, normals; the fix adds its walk). trimesh's is
`trimesh.repair.fix_winding` alone (its face adjacency is built inside it, networkx walks it) on a
fresh `Trimesh(process=False)` each run.

Run from the repository root:
    /work/venv/bin/python bench/fix_winding_trimesh.py            # runs cargo bench, then trimesh
    /work/venv/bin/python bench/fix_winding_trimesh.py --no-cargo # reuse the last criterion results
Prints a markdown section on stdout. Needs numpy, trimesh and networkx.
"""
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import trimesh

ROOT = Path(__file__).resolve().parents[1]
TARGET = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
N = 224
HALF = 150.0


def mesh():
    x = -HALF + 2.0 * HALF * np.arange(N) / (N - 1)
    xx, yy = np.meshgrid(x, x, indexing="ij")
    zz = 10.0 * np.sin(xx / 20.0) * np.cos(yy / 25.0)
    vertices = np.stack([xx.ravel(), yy.ravel(), zz.ravel()], -1) * 1e-3
    idx = np.arange(N * N).reshape(N, N)
    a, b, c, d = idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]
    faces = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    s, mask = 0x9E3779B97F4A7C15, (1 << 64) - 1
    turn = np.zeros(len(faces), bool)
    for k in range(len(faces)):
        s ^= (s << 13) & mask
        s ^= s >> 7
        s ^= (s << 17) & mask
        turn[k] = (s >> 11) / float(1 << 53) < 0.3
    faces[turn] = faces[turn][:, [0, 2, 1]]
    return vertices, faces, int(turn.sum())


def criterion_median(name):
    path = TARGET / "criterion" / "mesh_winding" / name / "new" / "estimates.json"
    with open(path) as f:
        return json.load(f)["median"]["point_estimate"] * 1e-9


REPEATS = 3


def main():
    if "--no-cargo" not in sys.argv[1:]:
        bench = ["cargo", "bench", "-p", "burnish", "--bench", "toolpath", "--", "^mesh_winding/"]
        subprocess.run(bench, cwd=ROOT, check=True, capture_output=True)
    plain, fixing = criterion_median("from-triangles-1e5"), criterion_median("fix-winding-1e5")
    vertices, faces, turned = mesh()
    samples = []
    for _ in range(REPEATS):
        m = trimesh.Trimesh(vertices, faces.copy(), process=False)
        t0 = time.perf_counter()
        trimesh.repair.fix_winding(m)
        samples.append(time.perf_counter() - t0)
        assert m.is_winding_consistent
    peer = float(np.median(samples))
    ours = fixing - plain
    print(f"{len(faces)} triangles, {turned} turned over; trimesh {trimesh.__version__}, "
          f"median of {REPEATS} runs; 1-minute load at the end {os.getloadavg()[0]:.2f}.")
    print()
    print("| work | Burnish (criterion median) | trimesh | ratio |")
    print("|---|---|---|---|")
    print(f"| load from arrays (merge, normals) | {plain * 1e3:.2f} ms |  |  |")
    print(f"| load with fix_winding | {fixing * 1e3:.2f} ms |  |  |")
    print(f"| the fix alone (difference) | {ours * 1e3:.2f} ms | `repair.fix_winding` {peer * 1e3:.0f} ms | "
          f"{peer / ours:.0f}x |")


if __name__ == "__main__":
    main()
