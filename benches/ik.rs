//! Kinematics and simulator speed: IK for one cell (target < 50 µs), FK, and a whole simulated
//! episode in instant mode (planning dominates: every line is sampled through the IK).

use amps_lab::arm::calibration::Calibration;
use amps_lab::arm::kinematics::{TABLE_SEED, forward};
use amps_lab::arm::sim::{SimArm, SimConfig};
use amps_lab::arm::{Arm, Progress, RoutineStep};
use amps_lab::task::{Action, Cell, Grid};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let cal = Calibration::centred(7).unwrap();
    let corner = Cell::new(6, 6);
    let neighbour = cal.solve_cell(Cell::new(6, 5), &TABLE_SEED).unwrap();
    c.bench_function("ik_cell_from_table_seed", |b| {
        b.iter(|| {
            cal.solve_cell(black_box(corner), black_box(&TABLE_SEED))
                .unwrap()
        })
    });
    c.bench_function("ik_cell_from_neighbour", |b| {
        b.iter(|| {
            cal.solve_cell(black_box(corner), black_box(&neighbour))
                .unwrap()
        })
    });
    c.bench_function("fk", |b| b.iter(|| forward(black_box(&TABLE_SEED))));

    // Grip at the start, the 12 pushes of a shortest path, release at the goal.
    let grid = Grid::new(7).unwrap();
    let mut steps = vec![RoutineStep::Home, RoutineStep::Grip { cell: grid.start() }];
    let mut cell = grid.start();
    for i in 0..12 {
        let action = if i % 2 == 0 {
            Action::Right
        } else {
            Action::Down
        };
        steps.push(RoutineStep::Push { from: cell, action });
        cell = grid.next(cell, action).unwrap();
    }
    steps.push(RoutineStep::Release { cell });
    let mut cfg = SimConfig::new(cal.clone());
    cfg.instant = true;
    let fresh = SimArm::new(cfg).unwrap();
    c.bench_function("episode_instant", |b| {
        b.iter(|| {
            let mut arm = fresh.clone();
            for step in &steps {
                arm.begin(*step).unwrap();
                assert_eq!(arm.poll(Duration::ZERO), Progress::Done);
            }
            arm.state()
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
