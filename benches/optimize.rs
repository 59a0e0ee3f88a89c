//! The optimiser: merit evaluations per second and the time to converge,
//! on the double Gauss with every radius free (benches/data/) and on the
//! shared Cooke-triplet problem (tests/data/optimize/). Run on one core as
//! README quotes it: `RAYON_NUM_THREADS=1 cargo bench --bench optimize`.

use std::hint::black_box;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use lensbench::io::load_lens;
use lensbench::io::merit::{load_merit, problem_for};
use lensbench::optics::optimize::{Problem, Settings, run};

fn problem(lens: &str, merit: &str) -> Problem {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let lens = load_lens(&root.join(lens)).expect("lens");
    let path = root.join(merit);
    let (merit, text) = load_merit(&path).expect("merit");
    problem_for(&lens, merit, None, &text, &path).expect("problem")
}

fn bench(c: &mut Criterion, name: &str, p: &Problem) {
    let x = p.start();
    c.bench_function(&format!("optimize_{name}_evaluation"), |b| {
        b.iter(|| black_box(p.evaluate(black_box(&x)).expect("evaluates")))
    });
    let mut group = c.benchmark_group("optimize_converge");
    group.sample_size(10).measurement_time(Duration::from_secs(20));
    group.bench_function(name, |b| {
        b.iter(|| run(p, &Settings::default(), &AtomicBool::new(false), &mut |_| {}).expect("runs"))
    });
    group.finish();
}

fn optimise(c: &mut Criterion) {
    let dgauss = problem(
        "benches/data/dgauss-50mm-problem.zmx",
        "benches/data/dgauss-50mm.merit.ron",
    );
    bench(c, "dgauss", &dgauss);
    let triplet = problem(
        "tests/data/optimize/triplet-start.zmx",
        "tests/data/optimize/triplet.merit.ron",
    );
    bench(c, "triplet", &triplet);
}

criterion_group!(benches, optimise);
criterion_main!(benches);
