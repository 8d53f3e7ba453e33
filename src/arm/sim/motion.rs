//! How the simulated Gen3 moves: a move is planned as segments (free joint moves, straight
//! tool lines sampled through the IK, gripper strokes), each timed by a quintic law so no
//! speed limit is exceeded, and then played back against the virtual clock.

use super::{AT_ANGLE, AT_POSITION, CartesianSpeed, SimConfig};
use crate::arm::ArmError;
use crate::arm::kinematics::{
    self, Joints, MAX_VELOCITIES, TABLE_SEED, angle_from_down, forward, tool_down, unwrap_near,
};
use crate::task::Cell;
use nalgebra::{Isometry3, Translation3, Vector3};

/// Peak of the quintic time law's velocity, relative to the average: ds/dτ at τ = ½.
pub(super) const QUINTIC_PEAK: f64 = 1.875;
/// Straight lines are sampled at least this finely.
pub(super) const LINE_STEP_M: f64 = 0.002;
pub(super) const LINE_STEP_RAD: f64 = 0.0175;
/// A joint jumping this far between two close samples means the line crosses a singularity.
pub(super) const LINE_MAX_JOINT_JUMP: f64 = 0.15;
/// What a gripper segment does to the cup.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum GripEffect {
    None,
    /// Let go as the fingers start to open.
    Release,
    /// Hold the cup once closed (if it is under the tool; otherwise the grip misses).
    Grab,
    /// The injected fault: the fingers close on nothing.
    Miss,
}

#[derive(Debug, Clone)]
pub(super) enum Segment {
    Joint {
        from: Joints,
        to: Joints,
        duration: f64,
    },
    /// Joint samples evenly spaced along a straight tool line.
    Line { samples: Vec<Joints>, duration: f64 },
    Gripper {
        from: f64,
        to: f64,
        duration: f64,
        effect: GripEffect,
    },
}

/// Quintic time law: position and velocity (per unit τ) of s(τ) = 10τ³ − 15τ⁴ + 6τ⁵.
pub(super) fn quintic(tau: f64) -> (f64, f64) {
    let t = tau.clamp(0.0, 1.0);
    let t2 = t * t;
    (
        t2 * t * (10.0 - 15.0 * t + 6.0 * t2),
        30.0 * t2 * (1.0 - 2.0 * t + t2),
    )
}

impl Segment {
    pub(super) fn duration(&self) -> f64 {
        match self {
            Segment::Joint { duration, .. }
            | Segment::Line { duration, .. }
            | Segment::Gripper { duration, .. } => *duration,
        }
    }

    /// Joints, joint velocities (rad/s) and gripper at `t` seconds into the segment.
    pub(super) fn sample(&self, t: f64, gripper: f64) -> (Option<(Joints, Joints)>, f64) {
        let d = self.duration();
        let (s, ds) = quintic(t / d);
        let rate = ds / d;
        match self {
            Segment::Joint { from, to, .. } => {
                let mut q = *from;
                let mut v = [0.0; 6];
                for i in 0..6 {
                    q[i] = from[i] + (to[i] - from[i]) * s;
                    v[i] = (to[i] - from[i]) * rate;
                }
                (Some((q, v)), gripper)
            }
            Segment::Line { samples, .. } => {
                let n = samples.len() - 1;
                let x = s * n as f64;
                let k = (x.floor() as usize).min(n - 1);
                let f = x - k as f64;
                let (a, b) = (&samples[k], &samples[k + 1]);
                let mut q = *a;
                let mut v = [0.0; 6];
                for i in 0..6 {
                    q[i] = a[i] + (b[i] - a[i]) * f;
                    v[i] = (b[i] - a[i]) * n as f64 * rate;
                }
                (Some((q, v)), gripper)
            }
            Segment::Gripper { from, to, .. } => (None, from + (to - from) * s),
        }
    }
}

/// Builds the segments of one move, tracking where the arm will be after each.
#[derive(Debug)]
pub(super) struct Planner<'a> {
    pub(super) cfg: &'a SimConfig,
    pub(super) q: Joints,
    pub(super) gripper: f64,
    pub(super) segments: Vec<Segment>,
}

impl Planner<'_> {
    pub(super) fn tool(&self) -> Isometry3<f64> {
        forward(&self.q).tool
    }

    pub(super) fn joint_caps(&self, cap_deg_s: f64) -> Joints {
        MAX_VELOCITIES.map(|m| m.min(cap_deg_s.to_radians()))
    }

    /// A free move in joint space, the continuous joints taking the short way round.
    pub(super) fn joints(&mut self, to: &Joints, cap_deg_s: f64) {
        let to = unwrap_near(to, &self.q);
        let caps = self.joint_caps(cap_deg_s);
        let duration = (0..6)
            .map(|i| QUINTIC_PEAK * (to[i] - self.q[i]).abs() / caps[i])
            .fold(0.0, f64::max);
        if duration > 0.0 {
            self.segments.push(Segment::Joint {
                from: self.q,
                to,
                duration,
            });
        }
        self.q = to;
    }

    /// A straight tool line (position lerp, orientation slerp) to `target`.
    pub(super) fn line(
        &mut self,
        target: &Isometry3<f64>,
        speed: CartesianSpeed,
    ) -> Result<(), ArmError> {
        kinematics::within_reach(&target.translation.vector)?;
        let start = self.tool();
        let length = (target.translation.vector - start.translation.vector).norm();
        let angle = start.rotation.angle_to(&target.rotation);
        let n = ((length / LINE_STEP_M).max(angle / LINE_STEP_RAD).ceil() as usize).max(1);
        if length < 1e-9 && angle < 1e-9 {
            return Ok(());
        }
        let caps = self.joint_caps(self.cfg.joint_speed_cap_deg_s);
        let mut samples = Vec::with_capacity(n + 1);
        samples.push(self.q);
        let mut joint_time: f64 = 0.0;
        for k in 1..=n {
            let s = k as f64 / n as f64;
            let pose = Isometry3::from_parts(
                Translation3::from(start.translation.vector.lerp(&target.translation.vector, s)),
                start.rotation.slerp(&target.rotation, s),
            );
            let prev = samples[k - 1];
            let q = unwrap_near(&kinematics::inverse(&pose, &prev)?, &prev);
            for i in 0..6 {
                let jump = (q[i] - prev[i]).abs();
                if jump > LINE_MAX_JOINT_JUMP {
                    let p = target.translation.vector;
                    return Err(kinematics::KinematicsError::Singular {
                        x: p.x,
                        y: p.y,
                        z: p.z,
                    }
                    .into());
                }
                // Peak joint speed on this piece: Δq · n · QUINTIC_PEAK / T ≤ cap.
                joint_time = joint_time.max(jump * n as f64 / caps[i]);
            }
            samples.push(q);
        }
        let duration = QUINTIC_PEAK
            * (length / speed.translation)
                .max(angle / speed.orientation.to_radians())
                .max(joint_time);
        self.q = samples[n];
        self.segments.push(Segment::Line { samples, duration });
        Ok(())
    }

    pub(super) fn gripper(&mut self, to: f64, effect: GripEffect) {
        let duration = (to - self.gripper).abs() * self.cfg.gripper_stroke_s;
        if duration > 0.0 || effect != GripEffect::None {
            self.segments.push(Segment::Gripper {
                from: self.gripper,
                to,
                duration,
                effect,
            });
        }
        self.gripper = to;
    }

    pub(super) fn push_speed(&self) -> CartesianSpeed {
        CartesianSpeed {
            translation: self.cfg.push_speed,
            orientation: 30.0,
        }
    }

    /// Tool down and low over the table: lift straight up before a free move, so the
    /// gripper (and a cup in it) does not sweep across the table.
    pub(super) fn lift_if_low(&mut self) -> Result<(), ArmError> {
        let tool = self.tool();
        let p = tool.translation.vector;
        let travel = self.cfg.calibration.tool_height + self.cfg.lift;
        if angle_from_down(&tool) < 0.05 && p.z < travel - AT_POSITION {
            self.line(
                &tool_down(Vector3::new(p.x, p.y, travel)),
                self.push_speed(),
            )?;
        }
        Ok(())
    }

    pub(super) fn at(&self, target: &Isometry3<f64>) -> bool {
        let tool = self.tool();
        (tool.translation.vector - target.translation.vector).norm() < AT_POSITION
            && tool.rotation.angle_to(&target.rotation) < AT_ANGLE
    }

    /// Tool down at the gripping height over `cell`: lift, travel above it, descend.
    pub(super) fn go_to_cell(&mut self, cell: Cell) -> Result<(), ArmError> {
        let cal = &self.cfg.calibration;
        let grip = tool_down(cal.tool_position(cell, 0.0)?);
        if self.at(&grip) {
            return Ok(());
        }
        let above = cal.tool_position(cell, self.cfg.lift)?;
        self.lift_if_low()?;
        let q_above = kinematics::inverse_down(above, &TABLE_SEED)
            .map_err(|e| ArmError::Unreachable(format!("above cell {cell}: {e}")))?;
        self.joints(&q_above, self.cfg.joint_speed_cap_deg_s);
        self.line(&grip, self.push_speed())
    }
}

/// A move in progress.
#[derive(Debug, Clone)]
pub(super) struct Motion {
    pub(super) segments: Vec<Segment>,
    pub(super) index: usize,
    /// Seconds into `segments[index]`.
    pub(super) local: f64,
    /// Whether `segments[index]`'s start effect has been applied.
    pub(super) started: bool,
    pub(super) elapsed: f64,
    pub(super) total: f64,
    /// The injected abort: virtual seconds into the move.
    pub(super) abort_at: Option<f64>,
}
