#![allow(missing_docs)] // criterion_group! generates undocumented functions.

//! Issue 11 kernels on a 1e6-triangle mesh: loading a binary STL, slicing it by parallel planes
//! (bench/toolpath_trimesh.py times `trimesh.intersections.mesh_multiplane` on the same file and
//! planes), the whole raster at 1 mm, and the free-spin DP over 1e4 waypoints x 72 spins x up to 8
//! IK solutions on one core.
//!
//! The mesh: z = 10 sin(x / 20) cos(y / 25) mm on a 300 x 300 mm grid of 709 x 709 vertices
//! (1 002 528 triangles), written once to target/bench-data/wave-1e6.stl.
//!
//! Group `mesh_winding`: `MeshOptions::fix_winding` on the same surface at 224 x 224 vertices
//! (99 458 triangles) with 30 % of them turned over (bench/fix_winding_trimesh.py builds the same
//! mesh and times `trimesh.repair.fix_winding` on it): the load from arrays without and with the fix.

use std::hint::black_box;
use std::path::PathBuf;

use burnish::Robot;
use burnish::math::{Pose, Vec3};
use burnish::mesh::slice::{SliceWorkspace, slice};
use burnish::mesh::{Mesh, MeshOptions};
use burnish::toolpath::spin::{SpinOptions, SpinWorkspace, Waypoint, plan_spin};
use burnish::toolpath::{PlannerParams, plan_passes};
use criterion::{Criterion, criterion_group, criterion_main};

/// Grid vertices per side.
const GRID: usize = 709;
/// Half the side [mm].
const HALF: f64 = 150.0;

fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target"))
}

/// The benchmark mesh as a binary STL, written once.
pub fn mesh_file() -> PathBuf {
    let path = target_dir().join("bench-data/wave-1e6.stl");
    if path.exists() {
        return path;
    }
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    let at = |i: usize, j: usize| {
        let x = -HALF + 2.0 * HALF * i as f64 / (GRID - 1) as f64;
        let y = -HALF + 2.0 * HALF * j as f64 / (GRID - 1) as f64;
        [
            x as f32,
            y as f32,
            (10.0 * (x / 20.0).sin() * (y / 25.0).cos()) as f32,
        ]
    };
    let tris = 2 * (GRID - 1) * (GRID - 1);
    let mut bytes = vec![0u8; 80];
    bytes.extend((tris as u32).to_le_bytes());
    for i in 0..GRID - 1 {
        for j in 0..GRID - 1 {
            for t in [
                [at(i, j), at(i + 1, j), at(i + 1, j + 1)],
                [at(i, j), at(i + 1, j + 1), at(i, j + 1)],
            ] {
                bytes.extend([0f32; 3].iter().flat_map(|v| v.to_le_bytes()));
                for v in t {
                    bytes.extend(v.iter().flat_map(|c| c.to_le_bytes()));
                }
                bytes.extend([0u8; 2]);
            }
        }
    }
    std::fs::write(&path, bytes).unwrap();
    path
}

/// Slicing planes: x = -149.5, -148.5, ..., 149.5 mm (normal +x, 1 mm apart), as in the Python side.
pub fn planes() -> Vec<f64> {
    (0..300).map(|k| (-149.5 + k as f64) * 1e-3).collect()
}

fn bench(c: &mut Criterion) {
    let file = mesh_file();
    let options = MeshOptions::default();
    let mut g = c.benchmark_group("toolpath");
    g.sample_size(10);
    g.bench_function("load-stl-1e6", |b| {
        b.iter(|| black_box(Mesh::load(&file, &options).unwrap()))
    });
    let mesh = Mesh::load(&file, &options).unwrap();
    assert_eq!(mesh.triangles().len(), 2 * (GRID - 1) * (GRID - 1));
    g.bench_function("defects-1e6", |b| {
        b.iter(|| {
            let m = Mesh::load(&file, &options).unwrap();
            black_box(m.defects().boundary_loops)
        })
    });
    let heights = planes();
    let mut ws = SliceWorkspace::default();
    g.bench_function("slice-1e6-300-planes", |b| {
        b.iter(|| black_box(slice(&mesh, &Vec3::x(), &heights, &mut ws)))
    });
    let params = PlannerParams {
        line_spacing_mm: 1.0,
        point_spacing_mm: 1.0,
        ..PlannerParams::default()
    };
    g.bench_function("raster-1mm-1e6", |b| {
        b.iter(|| black_box(plan_passes(&mesh, &params).unwrap()))
    });

    // Free spin: 1e4 waypoints 1 mm apart on a line 400 mm in front of the robot, tool down. The
    // IRB120's ranges leave one solution per spin there; with every range opened to +-180 deg the
    // same arm has all eight, the case the issue sizes the DP for.
    let irb120 = Robot::irb120();
    let wide = irb120
        .with_limits(irb120.limits().map(|l| burnish::robot::JointLimit {
            min: -std::f64::consts::PI,
            max: std::f64::consts::PI,
            ..l
        }))
        .unwrap();
    let down = nalgebra::UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0);
    let waypoints: Vec<Waypoint> = (0..10_000)
        .map(|k| {
            let y = -0.2 + 0.4 * k as f64 / 9_999.0;
            Waypoint {
                pass: 0,
                s: 0.4 * k as f64 / 9_999.0,
                pose: Pose::from_parts(nalgebra::Translation3::new(0.4, y, 0.2), down),
                dt: 0.4 / 9_999.0 / 0.02,
                after_link: false,
                offset: 0.0,
            }
        })
        .collect();
    let spin = SpinOptions::default();
    let mut sws = SpinWorkspace::default();
    for (name, robot) in [
        ("spin-dp-1e4x72-irb120", Robot::irb120()),
        ("spin-dp-1e4x72x8-wide-ranges", wide),
    ] {
        let plan = plan_spin(&robot, &waypoints, &spin, &mut sws).unwrap();
        eprintln!(
            "{name}: {} feasible states over {} waypoints ({:.1} per waypoint of 72 x 8), {} infeasible",
            plan.states,
            waypoints.len(),
            plan.states as f64 / waypoints.len() as f64,
            plan.infeasible.len()
        );
        g.bench_function(name, |b| {
            b.iter(|| black_box(plan_spin(&robot, &waypoints, &spin, &mut sws).unwrap()))
        });
    }
    g.finish();
}

/// Vertices per side of the winding benchmark's grid.
const WINDING_GRID: usize = 224;

/// The winding benchmark's mesh [m]: the wave on a 224 x 224 grid, each triangle turned over when
/// the xorshift64 (13, 7, 17) stream from 0x9E3779B97F4A7C15 gives a number below 0.3 (53-bit
/// uniform), one number per triangle in order.
pub fn winding_mesh() -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let n = WINDING_GRID;
    let mut vertices = Vec::with_capacity(n * n);
    for i in 0..n {
        for j in 0..n {
            let x = -HALF + 2.0 * HALF * i as f64 / (n - 1) as f64;
            let y = -HALF + 2.0 * HALF * j as f64 / (n - 1) as f64;
            let z = 10.0 * (x / 20.0).sin() * (y / 25.0).cos();
            vertices.push([x * 1e-3, y * 1e-3, z * 1e-3]);
        }
    }
    let id = |i: usize, j: usize| (i * n + j) as u32;
    let mut triangles = Vec::with_capacity(2 * (n - 1) * (n - 1));
    // All first triangles of the quads, then all second ones (numpy's concatenate in the script).
    for second in [false, true] {
        for i in 0..n - 1 {
            for j in 0..n - 1 {
                triangles.push(if second {
                    [id(i, j), id(i + 1, j + 1), id(i, j + 1)]
                } else {
                    [id(i, j), id(i + 1, j), id(i + 1, j + 1)]
                });
            }
        }
    }
    let mut s = 0x9E37_79B9_7F4A_7C15u64;
    for t in &mut triangles {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        if ((s >> 11) as f64 / (1u64 << 53) as f64) < 0.3 {
            t.swap(1, 2);
        }
    }
    (vertices, triangles)
}

fn bench_winding(c: &mut Criterion) {
    let (vertices, triangles) = winding_mesh();
    let plain = MeshOptions {
        units: burnish::mesh::Units::M,
        ..MeshOptions::default()
    };
    let fixing = MeshOptions {
        fix_winding: true,
        ..plain
    };
    let fixed = Mesh::from_triangles("wave", &vertices, &triangles, &fixing).unwrap();
    assert_eq!(fixed.defects().inconsistent_edges, 0);
    let mut g = c.benchmark_group("mesh_winding");
    g.sample_size(20);
    g.bench_function("from-triangles-1e5", |b| {
        b.iter(|| black_box(Mesh::from_triangles("wave", &vertices, &triangles, &plain).unwrap()))
    });
    g.bench_function("fix-winding-1e5", |b| {
        b.iter(|| black_box(Mesh::from_triangles("wave", &vertices, &triangles, &fixing).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, bench, bench_winding);
criterion_main!(benches);
