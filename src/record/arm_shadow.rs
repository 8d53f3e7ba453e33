//! `--verify` re-simulates a simulated arm: the simulator is deterministic, so the moves the
//! driver made (Home and a grip at the start, a push per step that moves the cup, the cup
//! routine at each episode's end) give again every state the file records, and a recorded
//! state that differs is damage, named by its field.
//!
//! States are compared to [`TOLERANCE`], not bit for bit: a simulated arm's joints depend on
//! the path that led to a pose only through rounding (below 1e-7°), and a resumed session
//! grips the cup afresh where the original run did not. A recorded fault ends the
//! re-simulation (the driver's recovery depends on where the move stopped, which the file
//! does not hold); the states after it are checked for sanity only, as a real arm's are.

use super::ArmRecord;
use crate::arm::calibration::Calibration;
use crate::arm::sim::{SimArm, SimConfig};
use crate::arm::{Arm, ArmState, Progress, RoutineStep};
use crate::session::StepOutcome;
use crate::task::{Cell, Grid};
use std::time::Duration;

/// How far a recorded state may be from the re-simulated one: joints and orientation in
/// degrees, the tool's position in metres, the gripper's closure (0 … 1).
const TOLERANCE: Tolerance = Tolerance {
    degrees: 1e-4,
    metres: 1e-6,
    closure: 1e-6,
};

struct Tolerance {
    degrees: f64,
    metres: f64,
    closure: f64,
}

/// The simulated arm the file's driver moved, moved again.
pub struct ArmShadow {
    arm: SimArm,
}

impl ArmShadow {
    /// The arm as the driver started it: at Home, then gripping the cup at `cell` (the start
    /// cell, or where a resumed episode stood). `None` if the simulator cannot reach the
    /// calibration's grid (the header's check names such a calibration).
    pub fn new(calibration: Calibration, cell: Cell) -> Option<ArmShadow> {
        let mut config = SimConfig::new(calibration);
        config.instant = true;
        config.cup_cell = cell;
        let mut shadow = ArmShadow {
            arm: SimArm::new(config).ok()?,
        };
        shadow.run(&[RoutineStep::Home, RoutineStep::Grip { cell }])?;
        Some(shadow)
    }

    /// Make the moves the driver makes for the committed step `out` up to its arm event: the
    /// push, unless the step bumped into a wall (the cup stays; the arm does not move).
    /// `None` if a move fails, which the driver would have recorded as a fault.
    pub fn step(&mut self, grid: Grid, out: &StepOutcome) -> Option<()> {
        let d = &out.decision;
        if grid.push(d.situation.cell, d.chosen) == d.situation.cell {
            return Some(());
        }
        self.run(&[RoutineStep::Push {
            from: d.situation.cell,
            action: d.chosen,
        }])
    }

    /// The cup routine after the step `out` that ended an episode, as the driver runs it.
    pub fn episode_end(&mut self, out: &StepOutcome, finished: bool, start: Cell) -> Option<()> {
        let Some(end) = out.episode_end else {
            return Some(());
        };
        let routine: &[RoutineStep] = match (finished, end.reached) {
            (true, true) => &[RoutineStep::Release { cell: out.next }, RoutineStep::Home],
            (true, false) => &[RoutineStep::Home],
            (false, true) => &[
                RoutineStep::Release { cell: out.next },
                RoutineStep::Grip { cell: start },
            ],
            (false, false) => &[RoutineStep::CarryBack {
                from: out.next,
                to: start,
            }],
        };
        self.run(routine)
    }

    fn run(&mut self, steps: &[RoutineStep]) -> Option<()> {
        for &step in steps {
            self.arm.begin(step).ok()?;
            match self.arm.poll(Duration::from_secs(3600)) {
                Progress::Done => {}
                _ => return None,
            }
        }
        Some(())
    }

    /// The first field in which `record` differs from the re-simulated state, as
    /// `FIELD: recorded X, re-simulated Y`.
    pub fn compare(&self, record: &ArmRecord) -> Result<(), String> {
        difference(&record.state, &self.arm.state()).map_or(Ok(()), Err)
    }
}

fn difference(recorded: &ArmState, simulated: &ArmState) -> Option<String> {
    let (r, s) = (&recorded.tool, &simulated.tool);
    let t = &TOLERANCE;
    // Angles of −180° and 180° are one angle (the simulator wraps to (−180, 180]).
    let angle: fn(f64) -> f64 = |gap| gap.abs().min((gap.abs() - 360.0).abs());
    let length: fn(f64) -> f64 = f64::abs;
    let joints = (0..6).map(|j| {
        (
            format!("joints_deg[{j}]"),
            recorded.joints_deg[j],
            simulated.joints_deg[j],
            t.degrees,
            angle,
        )
    });
    let fields = [
        ("tool.x", r.x, s.x, t.metres, length),
        ("tool.y", r.y, s.y, t.metres, length),
        ("tool.z", r.z, s.z, t.metres, length),
        ("tool.theta_x", r.theta_x, s.theta_x, t.degrees, angle),
        ("tool.theta_y", r.theta_y, s.theta_y, t.degrees, angle),
        ("tool.theta_z", r.theta_z, s.theta_z, t.degrees, angle),
        (
            "gripper",
            recorded.gripper,
            simulated.gripper,
            t.closure,
            length,
        ),
    ]
    .map(|(f, a, b, tol, gap)| (f.to_string(), a, b, tol, gap));
    let off = joints
        .chain(fields)
        .find(|(_, a, b, tol, gap)| !a.is_finite() || gap(a - b) > *tol);
    if let Some((field, a, b, ..)) = off {
        return Some(format!(
            "the arm state's {field}: recorded {a}, re-simulated {b}"
        ));
    }
    (recorded.status != simulated.status).then(|| {
        format!(
            "the arm state's status: recorded {}, re-simulated {}",
            serde_json::to_string(&recorded.status).unwrap_or_default(),
            serde_json::to_string(&simulated.status).unwrap_or_default()
        )
    })
}
