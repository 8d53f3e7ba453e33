//! Acceptance tests of the Gen3 kinematics and the grid calibration.

use amps_lab::arm::ArmError;
use amps_lab::arm::calibration::{Calibration, CalibrationError};
use amps_lab::arm::kinematics::{
    self, HOME, KinematicsError, TABLE_SEED, VERTICAL, angle_from_down, check_limits, forward,
    inverse_down, pose_from_isometry,
};
use amps_lab::task::{Cell, Grid};
use nalgebra::Vector3;
use proptest::prelude::*;

#[test]
fn home_puts_the_flange_where_kinova_says() {
    let f = forward(&HOME).flange.translation.vector;
    for (got, want) in [(f.x, 0.453), (f.y, 0.001), (f.z, 0.424)] {
        assert!((got - want).abs() < 1e-3, "flange {f:?}");
    }
}

#[test]
fn vertical_stands_the_arm_straight_up() {
    let f = forward(&VERTICAL).flange.translation.vector;
    assert!((f.z - 1.1766).abs() < 1e-4, "flange {f:?}");
    assert!(f.x.abs() < 1e-3 && f.y.abs() < 2e-3, "flange {f:?}");
    let tool = forward(&VERTICAL).tool.translation.vector;
    assert!(
        (tool.z - f.z - 0.120).abs() < 1e-9,
        "the tool point is 12 cm beyond the flange"
    );
}

#[test]
fn the_tool_down_over_the_table_reads_as_kortex_reports_it() {
    let q = inverse_down(Vector3::new(0.45, 0.0, 0.1), &TABLE_SEED).unwrap();
    let p = pose_from_isometry(&forward(&q).tool);
    assert!((p.theta_x.abs() - 180.0).abs() < 1e-6, "{p:?}");
    assert!(
        p.theta_y.abs() < 1e-6 && (p.theta_z - 90.0).abs() < 1e-6,
        "{p:?}"
    );
}

/// Every cell of `cal`: FK(IK) lands on the cell within 0.5 mm with the tool down, the
/// solution respects the limits, and no joint moves more than 30° to a neighbouring cell.
fn check_grid(cal: &Calibration) {
    let solved = cal.solve_grid().unwrap_or_else(|e| panic!("{cal:?}: {e}"));
    assert_eq!(solved.len(), cal.grid.cells());
    for (cell, q) in &solved {
        let want = cal.tool_position(*cell, 0.0).unwrap();
        let tool = forward(q).tool;
        let err = (tool.translation.vector - want).norm();
        assert!(err < 5e-4, "cell {cell}: {:.3} mm off", err * 1000.0);
        assert!(
            angle_from_down(&tool) < 1e-3,
            "cell {cell}: the tool is not pointing down"
        );
        check_limits(q).unwrap_or_else(|e| panic!("cell {cell}: {e}"));
    }
    let n = cal.grid.size;
    let at = |r: u16, c: u16| solved[cal.grid.index(Cell::new(r, c))].1;
    for r in 0..n {
        for c in 0..n {
            let neighbours = [
                (r + 1 < n).then(|| at(r + 1, c)),
                (c + 1 < n).then(|| at(r, c + 1)),
            ];
            for q2 in neighbours.into_iter().flatten() {
                let q1 = at(r, c);
                for j in 0..6 {
                    let d = (q1[j] - q2[j]).abs().to_degrees();
                    assert!(
                        d <= 30.0,
                        "joint {} jumps {d:.1}° next to cell ({r},{c})",
                        j + 1
                    );
                }
            }
        }
    }
}

#[test]
fn every_cell_of_the_default_calibration_is_reached_exactly() {
    check_grid(&Calibration::centred(7).unwrap());
}

#[test]
fn every_cell_is_reached_for_3_and_5_cm_cells_and_several_heights() {
    for len in [0.03, 0.05] {
        for h in [0.02, 0.05, 0.10] {
            check_grid(&Calibration::centred_with(7, len, h).unwrap());
        }
    }
}

#[test]
fn ten_cm_cells_fit_a_4x4_grid_but_a_7x7_grid_is_out_of_reach() {
    check_grid(&Calibration::centred_with(4, 0.10, 0.05).unwrap());
    // A 60 cm square centred 45 cm out puts its far corners ~81 cm away: beyond the Gen3's reach.
    let err = Calibration::centred_with(7, 0.10, 0.05)
        .unwrap()
        .solve_grid()
        .unwrap_err();
    assert!(
        matches!(err, ArmError::Unreachable(ref m) if m.contains("cell")),
        "{err}"
    );
}

#[test]
fn other_grid_sizes_are_centred_too() {
    for size in [2, 4, 9] {
        let cal = Calibration::centred(size).unwrap();
        let last = f64::from(size - 1);
        let a = cal.table_xy(0.0, 0.0);
        let b = cal.table_xy(last, last);
        assert!(((a[0] + b[0]) / 2.0 - 0.45).abs() < 1e-12 && ((a[1] + b[1]) / 2.0).abs() < 1e-12);
        check_grid(&cal);
    }
}

#[test]
fn a_calibration_off_the_table_is_a_clear_error() {
    let far = Calibration::new(
        Grid::new(7).unwrap(),
        [1.5, 0.0],
        0.03,
        [-1.0, 0.0],
        [0.0, -1.0],
        0.05,
    )
    .unwrap();
    let err = far.solve_cell(Cell::new(0, 0), &TABLE_SEED).unwrap_err();
    assert!(
        matches!(err, ArmError::Unreachable(ref m) if m.contains("(0,0)")),
        "{err}"
    );
    assert!(far.solve_grid().is_err());
}

#[test]
fn bad_calibration_values_are_rejected_with_the_value() {
    let g = Grid::new(7).unwrap();
    let mk =
        |o: [f64; 2], l: f64, r: [f64; 2], c: [f64; 2], h: f64| Calibration::new(g, o, l, r, c, h);
    assert!(matches!(
        mk([f64::NAN, 0.0], 0.03, [1.0, 0.0], [0.0, 1.0], 0.05),
        Err(CalibrationError::NonFinite { .. })
    ));
    // A cell holds the cup: lengths outside 1 mm – 1 m are refused, with the value in metres.
    for length in [0.0, 1e-10, 2.0] {
        let err = mk([0.4, 0.0], length, [1.0, 0.0], [0.0, 1.0], 0.05).unwrap_err();
        assert!(
            matches!(err, CalibrationError::CellLength { value } if value == length),
            "{err}"
        );
        assert!(
            err.to_string().contains(&format!("got {length:?} m")),
            "{err}"
        );
    }
    assert!(matches!(
        mk([0.4, 0.0], 0.03, [1.0, 0.0], [0.0, 1.0], -0.01),
        Err(CalibrationError::NotPositive { .. })
    ));
    assert!(matches!(
        mk([0.4, 0.0], 0.03, [0.0, 0.0], [0.0, 1.0], 0.05),
        Err(CalibrationError::NotPositive { .. })
    ));
    assert!(matches!(
        mk([0.4, 0.0], 0.03, [1.0, 0.0], [2.0, 0.01], 0.05),
        Err(CalibrationError::Parallel { .. })
    ));
    let cal = Calibration::centred(7).unwrap();
    assert!(matches!(
        cal.tool_position(Cell::new(7, 0), 0.0),
        Err(CalibrationError::OffGrid { .. })
    ));
    assert!(Calibration::centred(1).is_err());
}

#[test]
fn the_tool_pose_of_a_real_arm_becomes_cell_zero() {
    let cal =
        Calibration::from_tool_position(Grid::new(7).unwrap(), [0.5, 0.1, 0.04], 0.03).unwrap();
    assert_eq!(
        cal.tool_position(Cell::new(0, 0), 0.0).unwrap(),
        Vector3::new(0.5, 0.1, 0.04)
    );
    let (r, c) = cal.grid_position(cal.table_xy(2.5, 1.25));
    assert!((r - 2.5).abs() < 1e-12 && (c - 1.25).abs() < 1e-12);
}

#[test]
fn unreachable_and_non_finite_ik_targets_are_errors_not_nan() {
    let err = inverse_down(Vector3::new(2.0, 0.0, 0.05), &TABLE_SEED).unwrap_err();
    assert!(matches!(err, KinematicsError::OutOfReach { distance_mm, .. } if distance_mm > 1800.0));
    // Within reach of the first joint, but the tool cannot point down there: searched, and
    // the best configuration found is far from it.
    let err = inverse_down(Vector3::new(0.0, 0.0, 1.0), &TABLE_SEED).unwrap_err();
    assert!(matches!(err, KinematicsError::Unreachable { residual_mm, .. } if residual_mm > 100.0));
    let err = inverse_down(Vector3::new(f64::NAN, 0.0, 0.05), &TABLE_SEED).unwrap_err();
    assert!(matches!(err, KinematicsError::NonFinite { .. }));
    let err = inverse_down(Vector3::new(0.4, 0.0, 0.05), &[f64::INFINITY; 6]).unwrap_err();
    assert!(matches!(err, KinematicsError::NonFinite { .. }));
}

#[test]
fn joint_readings_wrap_to_plus_minus_180() {
    let q = kinematics::joints_from_kortex_deg(&[350.0, 10.0, 250.0, 180.0, 0.0, 90.0]);
    let d = kinematics::joints_to_deg(&q);
    let want = [-10.0, 10.0, -110.0, 180.0, 0.0, 90.0];
    for (a, b) in d.iter().zip(want) {
        assert!((a - b).abs() < 1e-9, "{d:?}");
    }
    assert!((kinematics::to_kortex_deg(-10f64.to_radians()) - 350.0).abs() < 1e-9);
    assert!(
        check_limits(&[0.0, 2.3, 0.0, 0.0, 0.0, 0.0]).is_err(),
        "joint 2 is limited to ±2.24 rad"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn ik_round_trips_over_the_table(x in 0.3f64..0.6, y in -0.15f64..0.15, z in 0.02f64..0.15) {
        let q = inverse_down(Vector3::new(x, y, z), &TABLE_SEED).unwrap();
        let p = forward(&q).tool.translation.vector;
        prop_assert!((p - Vector3::new(x, y, z)).norm() < 5e-4);
        prop_assert!(check_limits(&q).is_ok());
    }
}
