//! Synthetic houses per second: generated in memory, and generated and written in the
//! Matterport3D layout with the annotations sidecar.
//!
//! Each iteration makes one house (the next index, so that houses of every size are
//! measured); criterion's `elem/s` is houses per second.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use scenes::dataset::write_scan;
use scenes::synth::{SynthConfig, generate_house, generate_scan};

fn bench(c: &mut Criterion) {
    let config = SynthConfig::default();
    let mut group = c.benchmark_group("synth");
    group
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5))
        .throughput(Throughput::Elements(1));

    let mut index = 0usize;
    group.bench_function("generate_house", |b| {
        b.iter(|| {
            index = (index + 1) % 90;
            black_box(generate_house(&config, 0, index).expect("the default configuration plans"))
        })
    });

    let dir = tempfile::tempdir().expect("a temporary folder");
    let mut index = 0usize;
    group.bench_function("generate_and_write_house", |b| {
        b.iter(|| {
            index = (index + 1) % 90;
            let scan = generate_scan(&config, 0, index).expect("the default configuration plans");
            let scan_dir =
                write_scan(dir.path(), &scan.house, &scan.meshes).expect("the scan is written");
            scan.annotations
                .write(&scan_dir)
                .expect("the sidecar is written");
            black_box(scan_dir)
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
