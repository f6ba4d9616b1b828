//! profiling scratch
use burnish::*;
use std::hint::black_box;
const ITERS: usize = 200;
fn main() {
    let r = Robot::irb120();
    let mut qs = vec![];
    let mut s = 88172645463325252u64;
    for _ in 0..1000 {
        let mut q = Joints::zeros();
        for i in 0..6 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            q[i] = (s as f64 / u64::MAX as f64) * 2.0 - 1.0;
        }
        qs.push(q);
    }
    let which = std::env::args().nth(1).unwrap();
    let poses: Vec<Pose> = qs.iter().map(|q| r.forward(q)).collect();
    let t0 = std::time::Instant::now();
    for _ in 0..ITERS {
        if which == "fk" {
            for q in &qs {
                black_box(r.forward(black_box(q)));
            }
        } else if which == "ik" {
            for p in &poses {
                black_box(r.inverse(black_box(p)));
            }
        } else if which == "sc" {
            for q in &qs {
                let q = black_box(q);
                let mut acc = 0.0;
                for i in 0..6 {
                    let (a, b) = burnish::math::sin_cos(q[i]);
                    acc += a * b;
                }
                black_box(acc);
            }
        } else if which == "flange" {
            for q in &qs {
                black_box(r.forward_flange(black_box(q)));
            }
        } else if which == "quat" {
            for p in &poses {
                let m = p.rotation.to_rotation_matrix();
                black_box(nalgebra::UnitQuaternion::from_rotation_matrix(black_box(
                    &m,
                )));
            }
        } else {
            for q in &qs {
                black_box(r.jacobian(black_box(q)));
            }
        }
    }
    println!(
        "{:.1} ns",
        t0.elapsed().as_nanos() as f64 / (ITERS as f64 * 1000.0)
    );
}
#[allow(dead_code)]
fn pieces() {}
