#!/usr/bin/env python3
"""Meshes with faces turned over at random, and trimesh's repair of them, as reference data for
Burnish's `fix_winding` (MeshOptions::fix_winding).

Cases (metres):
- icosphere: trimesh.creation.icosphere(subdivisions=2, radius=0.1), closed, 320 faces;
- torus: trimesh.creation.torus(0.1, 0.03), closed, genus 1;
- two boxes: two disjoint closed boxes in one mesh (each piece is oriented on its own);
- plate: an open 12 x 9 grid of quads, z = 0.
For each, a share of the faces (0.1, 0.3 and 0.6, numpy's default_rng(20261217)) is turned over,
and trimesh repairs the result: trimesh.repair.fix_winding (coherent winding by a walk over the face
adjacency), then, for closed meshes, trimesh.repair.fix_inversion on each connected piece (outward
normals: positive volume; on the whole mesh it would look at the total volume only). The JSON holds each mesh's vertices, and per case the broken faces and trimesh's repaired faces. trimesh keeps
the side of the face its walk starts from on open meshes, so there the test compares up to one turn
of the whole piece; on closed ones, face by face.

Writes crates/burnish/tests/data/fix_winding_trimesh.json.
Run: /work/venv/bin/python tools/refgen/fix_winding_trimesh.py   (needs numpy, trimesh, networkx)
"""
import numpy as np
import trimesh

from common import header, tolist, write

RNG = np.random.default_rng(20261217)


def plate():
    nu, nv = 13, 10
    u, v = np.meshgrid(np.linspace(0, 0.12, nu), np.linspace(0, 0.09, nv), indexing="ij")
    verts = np.stack([u.ravel(), v.ravel(), np.zeros(nu * nv)], -1)
    idx = np.arange(nu * nv).reshape(nu, nv)
    a, b, c, d = idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]
    faces = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    return trimesh.Trimesh(verts, faces, process=False)


def two_boxes():
    a = trimesh.creation.box((0.05, 0.04, 0.03))
    b = trimesh.creation.box((0.02, 0.02, 0.02))
    b.apply_translation((0.2, 0.0, 0.0))
    return trimesh.util.concatenate([a, b])


def fix_inversion_per_piece(mesh):
    """trimesh.repair.fix_inversion on each connected piece: fix_inversion itself looks at the volume
    of the whole mesh, which leaves one of two boxes inside out when the other outweighs it."""
    faces = np.asarray(mesh.faces).copy()
    for piece in trimesh.graph.connected_components(mesh.face_adjacency, nodes=np.arange(len(faces))):
        part = trimesh.Trimesh(mesh.vertices, faces[piece], process=False)
        trimesh.repair.fix_inversion(part)
        faces[piece] = part.faces
    mesh.faces = faces


def main():
    meshes = {
        "icosphere": trimesh.creation.icosphere(subdivisions=2, radius=0.1),
        "torus": trimesh.creation.torus(0.1, 0.03),
        "two boxes": two_boxes(),
        "plate": plate(),
    }
    cases = []
    for name, mesh in meshes.items():
        assert mesh.is_winding_consistent
        closed = bool(mesh.is_watertight)
        for share in (0.1, 0.3, 0.6):
            faces = mesh.faces.copy()
            turn = RNG.random(len(faces)) < share
            faces[turn] = faces[turn][:, [0, 2, 1]]
            broken = trimesh.Trimesh(mesh.vertices.copy(), faces.copy(), process=False)
            repaired = broken.copy()
            trimesh.repair.fix_winding(repaired)
            if closed:
                fix_inversion_per_piece(repaired)
            assert repaired.is_winding_consistent
            cases.append({
                "name": name,
                "share": share,
                "closed": closed,
                "turned": int(turn.sum()),
                "faces": faces.tolist(),
                "trimesh_faces": np.asarray(repaired.faces).tolist(),
            })
    vertices = {name: tolist(mesh.vertices) for name, mesh in meshes.items()}
    write("fix_winding_trimesh.json",
          {**header("fix_winding_trimesh.py", ["trimesh", "numpy", "networkx"]), "vertices": vertices, "cases": cases})


if __name__ == "__main__":
    main()
