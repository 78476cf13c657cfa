//! Mesh + assembly + normal modes of the ATM wing, clamped and on a spindle
//! (`cargo bench --bench structure`).

use aerofin::geometry::fin::{FinDefinition, MountKind};
use aerofin::geometry::Fin;
use aerofin::structure::assembly::StructuralModel;
use aerofin::structure::modes::NormalModes;
use criterion::{criterion_group, criterion_main, Criterion};

fn fin(chordwise: usize, spanwise: usize, modes: usize) -> Fin {
    let mut d = FinDefinition::default();
    d.mesh.chordwise = chordwise;
    d.mesh.spanwise = spanwise;
    d.modes = modes;
    Fin::new(d).expect("valid fin")
}

fn modes_pipeline(c: &mut Criterion) {
    let atm = fin(20, 44, 6);
    c.bench_function("modes ATM 20x44, 6 modes (mesh+assembly+modes)", |b| {
        b.iter(|| {
            let model = StructuralModel::new(&atm);
            NormalModes::new(&model, 6).expect("modes")
        })
    });
    for (name, freeplay) in [
        ("modes ATM 20x44 on a spindle, 6 modes (linear spring)", 0.0),
        (
            "modes ATM 20x44 on a spindle, 6 modes (free-play: 5 contact modes + rigid pitch)",
            0.002,
        ),
    ] {
        let mut d = *atm.definition();
        d.hinge.x_root = 0.04;
        d.mount.kind = MountKind::Spindle;
        d.mount.hinge_stiffness = Some(800.0);
        d.mount.freeplay = Some(freeplay);
        let spindle = Fin::new(d).expect("valid fin");
        c.bench_function(name, |b| {
            b.iter(|| {
                let model = StructuralModel::new(&spindle);
                NormalModes::new(&model, 6).expect("modes")
            })
        });
    }
    let fine = fin(80, 176, 10);
    let mut group = c.benchmark_group("large");
    group.sample_size(10);
    group.bench_function("modes 80x176 (42k DOF), 10 modes", |b| {
        b.iter(|| {
            let model = StructuralModel::new(&fine);
            NormalModes::new(&model, 10).expect("modes")
        })
    });
    group.finish();
}

criterion_group!(benches, modes_pipeline);
criterion_main!(benches);
