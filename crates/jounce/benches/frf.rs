//! Criterion benchmarks of the model engine and the frequency response (workload W1 of
//! BENCHMARKS.md). The peer comparison (numpy, python-control) is bench/peers/w1_frf.py.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use jounce::frequency::{
    Excitation, FrequencyGrid, FrequencyResponse, Method, RoadSpeed, TrackCoupling,
};
use jounce::model::presets;
use std::hint::black_box;

fn w1(c: &mut Criterion) {
    let model = presets::load("full-car-10dof").unwrap().unwrap();
    let chans: Vec<_> = model
        .dof_names()
        .iter()
        .map(|d| model.channel(d).unwrap())
        .collect();
    let exc = Excitation::Road {
        speed: RoadSpeed::Wavelength(4.5),
        tracks: TrackCoupling::InPhase,
    };
    let mut g = c.benchmark_group("w1_frf_10dof_all_dofs");
    g.sample_size(20);
    for points in [10_000usize, 100_000] {
        let f = FrequencyGrid::Log {
            from: 0.1,
            to: 30.0,
            points,
        }
        .frequencies()
        .unwrap();
        g.bench_with_input(BenchmarkId::new("modal", points), &f, |b, f| {
            b.iter(|| {
                let frf = FrequencyResponse::new(&model).unwrap();
                black_box(frf.response(&exc, &chans, f, Method::Modal).unwrap())
            })
        });
        // The design-study path: one result reused across calls. (The fresh-result variant
        // above also measures the allocator: glibc hands a 16 MB result back to the kernel on
        // free and page-faults it in again; the CLI tunes that away, this process does not.)
        g.bench_with_input(BenchmarkId::new("modal_reused", points), &f, |b, f| {
            let frf = FrequencyResponse::new(&model).unwrap();
            let mut r = frf.response(&exc, &chans, f, Method::Modal).unwrap();
            b.iter(|| {
                let frf = FrequencyResponse::new(&model).unwrap();
                frf.response_into(&exc, &chans, f, Method::Modal, &mut r)
                    .unwrap();
                black_box(&r);
            })
        });
        if points == 10_000 {
            g.bench_with_input(BenchmarkId::new("direct", points), &f, |b, f| {
                let frf = FrequencyResponse::new(&model).unwrap();
                b.iter(|| black_box(frf.response(&exc, &chans, f, Method::Direct).unwrap()))
            });
        }
    }
    g.finish();
}

fn engine(c: &mut Criterion) {
    let src = presets::source("full-car-10dof").unwrap();
    c.bench_function("parse_and_assemble_10dof", |b| {
        b.iter(|| black_box(jounce::Model::from_toml(src).unwrap()))
    });
    let model = presets::load("full-car-10dof").unwrap().unwrap();
    c.bench_function("modal_analysis_10dof", |b| {
        b.iter(|| black_box(jounce::modal::modes(&model).unwrap()))
    });
}

criterion_group!(benches, w1, engine);
criterion_main!(benches);
