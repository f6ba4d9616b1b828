#![allow(missing_docs)] // criterion_group! generates undocumented functions.

//! The whole default experiment of `burnish plan`, compute only (no files): node states, every method
//! (interpolation, 4 ms sampling, metrics, dense limit check, energy), and the energy evaluation and
//! sensitivity study on their own.

use std::hint::black_box;

use burnish::Robot;
use burnish::dynamics::{EnergyTrace, SensitivityOptions, evaluate, sensitivity};
use burnish::experiment::{MethodKind, MethodOptions, Setting, compare};
use burnish::nodes::{NodeOptions, plan_nodes};
use criterion::{Criterion, criterion_group, criterion_main};

fn bench(c: &mut Criterion) {
    let robot = Robot::irb120();
    let (helix, timing) = burnish::paper::default_helix(&robot).unwrap();
    let node_options = NodeOptions::default();
    let setting = Setting {
        robot: &robot,
        path: &helix,
        timing: &timing,
        node_options: &node_options,
    };
    let options = MethodOptions::default();
    let mut g = c.benchmark_group("plan");
    g.sample_size(20);
    g.bench_function("default-experiment-all-methods", |b| {
        b.iter(|| {
            let nodes = plan_nodes(&robot, &helix, &timing, &node_options).unwrap();
            black_box(compare(&MethodKind::ALL, &setting, &nodes, &options).unwrap());
        })
    });
    let nodes = plan_nodes(&robot, &helix, &timing, &node_options).unwrap();
    let results = compare(&MethodKind::ALL, &setting, &nodes, &options).unwrap();
    g.bench_function("energy-all-methods", |b| {
        let mut trace = EnergyTrace::new();
        b.iter(|| {
            for m in &results {
                black_box(evaluate(&robot, &m.samples, &mut trace).unwrap());
            }
        })
    });
    g.bench_function("energy-all-methods-2-threads", |b| {
        b.iter(|| {
            std::thread::scope(|scope| {
                let (first, second) = results.split_at(results.len() / 2);
                let robot = &robot;
                let h = scope.spawn(move || {
                    let mut trace = EnergyTrace::new();
                    for m in first {
                        black_box(evaluate(robot, &m.samples, &mut trace).unwrap());
                    }
                });
                let mut trace = EnergyTrace::new();
                for m in second {
                    black_box(evaluate(robot, &m.samples, &mut trace).unwrap());
                }
                h.join().unwrap();
            })
        })
    });
    let paper: Vec<(&str, &burnish::Samples)> = results
        .iter()
        .filter(|m| m.kind().in_paper_energy_comparison())
        .map(|m| (m.kind().name(), &m.samples))
        .collect();
    let rosi = Robot::irb120_rosi_inertia();
    g.bench_function("energy-sensitivity", |b| {
        b.iter(|| {
            black_box(
                sensitivity(
                    &robot,
                    &paper,
                    &[("rosi", &rosi)],
                    &SensitivityOptions::default(),
                )
                .unwrap(),
            );
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
