//! What the served robot makes of motion requests: actions, waypoint lists, the deprecated
//! joint trajectory and sequences become planned [`Step`]s; velocity commands become a
//! [`Velocity`]; the stored actions; waypoint validation; forward and inverse kinematics
//! (the project's own, with Kinova's orientation convention: θ extrinsic x-y-z in degrees).

use super::plant::{Refusal, Step, Velocity};
use crate::arm::kinematics::{self, Joints, NamedPose};
use crate::arm::{Pose, sim};
use crate::kortex::messages::{
    self, Action, ActionHandle, ActionParameters, ActionType, CartesianConstraintType,
    CartesianReferenceFrame, ConstrainedJointAngles, GripperCommand, GripperMode, IkData,
    JointAngle, JointAngles, JointSpeeds, JointTrajectoryConstraintType, SubErrorCode,
    TrajectoryErrorElement, TrajectoryErrorIdentifier, TrajectoryErrorType, TwistCommand,
    WaypointKind, WaypointList,
};
use nalgebra::Vector3;

/// The Gen3 6-DoF has six actuators.
pub(super) const ACTUATOR_COUNT: usize = 6;
/// Kinova's read/update/delete permission bits on a stored entry.
pub(super) const FULL_PERMISSION: u32 = 7;

fn invalid(why: impl Into<String>) -> Refusal {
    (SubErrorCode::InvalidParam, why.into())
}

/// The actions stored on the robot, as a real Gen3 ships them (joint-angle actions).
pub(super) fn stored_actions() -> Vec<Action> {
    [NamedPose::Home, NamedPose::Retract, NamedPose::Vertical]
        .iter()
        .zip(1u32..)
        .map(|(pose, identifier)| Action {
            handle: Some(ActionHandle {
                identifier,
                action_type: ActionType::ReachJointAngles as i32,
                permission: FULL_PERMISSION,
            }),
            name: pose.name().to_owned(),
            application_data: String::new(),
            action_parameters: Some(ActionParameters::ReachJointAngles(ConstrainedJointAngles {
                joint_angles: Some(to_joint_angles(
                    &pose.joints().map(kinematics::to_kortex_deg),
                )),
                constraint: None,
            })),
        })
        .collect()
}

/// Kortex joint angles: degrees in [0, 360) as f32 (an angle just below 360 rounds to 360
/// in f32, and is sent as 0).
#[allow(clippy::cast_possible_truncation)] // the wire carries f32 degrees
pub(super) fn to_joint_angles(deg: &[f64; 6]) -> JointAngles {
    JointAngles {
        joint_angles: (0u32..)
            .zip(deg)
            .map(|(i, v)| JointAngle {
                joint_identifier: i,
                value: match *v as f32 {
                    full if full >= 360.0 => 0.0,
                    value => value,
                },
            })
            .collect(),
    }
}

/// Six values by joint identifier, or in list order when the identifiers do not name each
/// joint once (Kinova's own examples sometimes leave every identifier 0).
fn six<T: Copy>(entries: &[(u32, T)]) -> Result<[T; 6], Refusal> {
    if entries.len() != ACTUATOR_COUNT {
        return Err((
            SubErrorCode::ControlActuatorCountMismatch,
            format!(
                "{} joints given, the arm has {ACTUATOR_COUNT}",
                entries.len()
            ),
        ));
    }
    let mut by_id: [Option<T>; 6] = [None; 6];
    for (id, v) in entries {
        if let Some(slot) = usize::try_from(*id).ok().and_then(|i| by_id.get_mut(i)) {
            *slot = Some(*v);
        }
    }
    Ok(match by_id {
        [Some(a), Some(b), Some(c), Some(d), Some(e), Some(f)] => [a, b, c, d, e, f],
        _ => std::array::from_fn(|i| entries[i].1),
    })
}

pub(super) fn joint_degrees(angles: &JointAngles) -> Result<[f64; 6], Refusal> {
    let entries: Vec<(u32, f64)> = angles
        .joint_angles
        .iter()
        .map(|a| (a.joint_identifier, f64::from(a.value)))
        .collect();
    let deg = six(&entries)?;
    if deg.iter().any(|v| !v.is_finite()) {
        return Err(invalid("a joint angle is not a number"));
    }
    Ok(deg)
}

pub(super) fn arm_pose(p: &messages::Pose) -> Pose {
    Pose {
        x: f64::from(p.x),
        y: f64::from(p.y),
        z: f64::from(p.z),
        theta_x: f64::from(p.theta_x),
        theta_y: f64::from(p.theta_y),
        theta_z: f64::from(p.theta_z),
    }
}

pub(super) fn joints_step(cj: &ConstrainedJointAngles) -> Result<Step, Refusal> {
    let target_deg = joint_degrees(cj.joint_angles.as_ref().unwrap_or(&JointAngles::default()))?;
    let (mut duration, mut speed) = (None, None);
    if let Some(c) = cj.constraint {
        let value = f64::from(c.value);
        match c.r#type() {
            JointTrajectoryConstraintType::JointConstraintDuration => duration = Some(value),
            JointTrajectoryConstraintType::JointConstraintSpeed => speed = Some(value),
            JointTrajectoryConstraintType::UnspecifiedJointConstraint => {}
        }
    }
    Ok(Step::Joints {
        target_deg,
        duration,
        speed,
    })
}

fn pose_step(cp: &messages::ConstrainedPose) -> Result<Step, Refusal> {
    let p = cp
        .target_pose
        .ok_or_else(|| invalid("the reach_pose has no target pose"))?;
    let speed = match cp.constraint.and_then(|c| c.constraint_type) {
        Some(CartesianConstraintType::Speed(s)) => Some(sim::CartesianSpeed {
            translation: f64::from(s.translation),
            orientation: if s.orientation > 0.0 {
                f64::from(s.orientation)
            } else {
                30.0
            },
        }),
        Some(CartesianConstraintType::Duration(_)) | None => None,
    };
    Ok(Step::Pose {
        pose: arm_pose(&p),
        speed,
    })
}

/// The closure a position-mode command asks for (finger 1, or the first finger).
pub(super) fn gripper_position(cmd: &GripperCommand) -> Result<f64, Refusal> {
    let finger = cmd
        .gripper
        .as_ref()
        .and_then(|g| g.finger.first())
        .ok_or_else(|| invalid("the gripper command names no finger"))?;
    let v = f64::from(finger.value);
    if !(0.0..=1.0).contains(&v) {
        return Err(invalid(format!("gripper value {v} is outside 0…1")));
    }
    Ok(v)
}

/// What an action asks the arm to do.
pub(super) enum Plan {
    Steps(ActionType, Vec<Step>),
    Velocity(Velocity, Option<f64>),
    Gripper(GripperMode, f64),
    Stop,
    EmergencyStop,
}

pub(super) fn plan(action: &Action) -> Result<Plan, Refusal> {
    Ok(match &action.action_parameters {
        Some(ActionParameters::ReachPose(cp)) => {
            Plan::Steps(ActionType::ReachPose, vec![pose_step(cp)?])
        }
        Some(ActionParameters::ReachJointAngles(cj)) => {
            Plan::Steps(ActionType::ReachJointAngles, vec![joints_step(cj)?])
        }
        Some(ActionParameters::SendGripperCommand(cmd)) => match cmd.mode() {
            GripperMode::GripperPosition => Plan::Steps(
                ActionType::SendGripperCommand,
                vec![Step::Gripper(gripper_position(cmd)?)],
            ),
            mode => Plan::Gripper(mode, gripper_value(cmd)?),
        },
        Some(ActionParameters::SendTwistCommand(t)) => {
            let (v, s) = twist(t)?;
            Plan::Velocity(v, s)
        }
        Some(ActionParameters::SendJointSpeeds(j)) => {
            let (v, s) = joint_speeds(j)?;
            Plan::Velocity(v, s)
        }
        Some(ActionParameters::ExecuteWaypointList(w)) => {
            Plan::Steps(ActionType::ExecuteWaypointList, waypoint_steps(w)?)
        }
        Some(ActionParameters::StopAction(_)) => Plan::Stop,
        Some(ActionParameters::ApplyEmergencyStop(_)) => Plan::EmergencyStop,
        None => return Err(invalid("the action has no parameters")),
    })
}

fn gripper_value(cmd: &GripperCommand) -> Result<f64, Refusal> {
    cmd.gripper
        .as_ref()
        .and_then(|g| g.finger.first())
        .map(|f| f64::from(f.value))
        .filter(|v| v.is_finite())
        .ok_or_else(|| invalid("the gripper command names no finger"))
}

fn seconds(duration_ms: u32) -> Option<f64> {
    (duration_ms > 0).then(|| f64::from(duration_ms) / 1000.0)
}

pub(super) fn twist(cmd: &TwistCommand) -> Result<(Velocity, Option<f64>), Refusal> {
    let t = cmd.twist.unwrap_or_default();
    let linear = Vector3::new(t.linear_x, t.linear_y, t.linear_z).map(f64::from);
    let angular =
        Vector3::new(t.angular_x, t.angular_y, t.angular_z).map(|d| f64::from(d).to_radians());
    if !(linear.iter().chain(angular.iter()).all(|v| v.is_finite())) {
        return Err(invalid("a twist component is not a number"));
    }
    if linear.norm() > sim::MAX_LINEAR_SPEED
        || angular.norm().to_degrees() > sim::MAX_ANGULAR_SPEED_DEG
    {
        return Err((
            SubErrorCode::ControlInvalidSpeed,
            "the twist exceeds the arm's limits".into(),
        ));
    }
    // Kinova: MIXED is translation in the base frame and rotation in the tool frame.
    let (tool_linear, tool_angular) = match cmd.reference_frame() {
        CartesianReferenceFrame::Tool => (true, true),
        CartesianReferenceFrame::Mixed => (false, true),
        CartesianReferenceFrame::Base | CartesianReferenceFrame::Unspecified => (false, false),
    };
    Ok((
        Velocity::Twist {
            linear,
            angular,
            tool_linear,
            tool_angular,
        },
        seconds(cmd.duration),
    ))
}

pub(super) fn joint_speeds(cmd: &JointSpeeds) -> Result<(Velocity, Option<f64>), Refusal> {
    let entries: Vec<(u32, f64)> = cmd
        .joint_speeds
        .iter()
        .map(|s| (s.joint_identifier, f64::from(s.value)))
        .collect();
    let deg = six(&entries)?;
    for (i, (v, cap)) in deg.iter().zip(kinematics::MAX_VELOCITIES).enumerate() {
        if !v.is_finite() || v.abs().to_radians() > cap + 1e-9 {
            return Err((
                SubErrorCode::ControlInvalidSpeed,
                format!("joint {i} speed {v} deg/s is beyond its limit"),
            ));
        }
    }
    Ok((
        Velocity::Joints(deg.map(f64::to_radians)),
        seconds(cmd.duration),
    ))
}

/// The steps of a valid waypoint list.
pub(super) fn waypoint_steps(list: &WaypointList) -> Result<Vec<Step>, Refusal> {
    let errors = validate_waypoints(list, &kinematics::HOME);
    if let Some(first) = errors.first() {
        return Err(invalid(format!(
            "waypoint {}: {}",
            first.waypoint_index, first.message
        )));
    }
    Ok(list
        .waypoints
        .iter()
        .filter_map(|w| w.type_of_waypoint.as_ref())
        .map(|kind| match kind {
            WaypointKind::Angular(a) => Step::Joints {
                target_deg: std::array::from_fn(|i| f64::from(a.angles[i])),
                duration: (a.duration > 0.0).then(|| f64::from(a.duration)),
                speed: None,
            },
            // A maximum of 0 sets no limit of the user's: the arm's own limits apply.
            WaypointKind::Cartesian(c) => Step::Pose {
                pose: arm_pose(&c.pose.unwrap_or_default()),
                speed: Some(sim::CartesianSpeed {
                    translation: positive_or(c.maximum_linear_velocity, sim::MAX_LINEAR_SPEED),
                    orientation: positive_or(
                        c.maximum_angular_velocity,
                        sim::MAX_ANGULAR_SPEED_DEG,
                    ),
                }),
            },
        })
        .collect())
}

fn positive_or(value: f32, otherwise: f64) -> f64 {
    if value > 0.0 {
        f64::from(value)
    } else {
        otherwise
    }
}

#[allow(clippy::cast_possible_truncation)] // reported values are f32 on the wire
fn trajectory_error(
    waypoint: usize,
    error_type: TrajectoryErrorType,
    identifier: TrajectoryErrorIdentifier,
    value: f64,
    message: String,
) -> TrajectoryErrorElement {
    TrajectoryErrorElement {
        error_type: error_type as i32,
        error_identifier: identifier as i32,
        error_value: value as f32,
        waypoint_index: u32::try_from(waypoint).unwrap_or(u32::MAX),
        message,
        ..TrajectoryErrorElement::default()
    }
}

/// Kinova's validation: one kind of waypoint per list, six angles within the joint limits,
/// durations and speeds that make sense, Cartesian poses the arm can reach (solved in turn,
/// each from the previous solution, starting at `seed`).
pub(super) fn validate_waypoints(
    list: &WaypointList,
    seed: &Joints,
) -> Vec<TrajectoryErrorElement> {
    use TrajectoryErrorIdentifier as Id;
    use TrajectoryErrorType as Ty;
    let mut errors = Vec::new();
    if list.waypoints.is_empty() {
        errors.push(trajectory_error(
            0,
            Ty::InvalidDuration,
            Id::Unapplicable,
            0.0,
            "the list is empty".into(),
        ));
    }
    let angular = list
        .waypoints
        .iter()
        .filter(|w| matches!(w.type_of_waypoint, Some(WaypointKind::Angular(_))))
        .count();
    if angular != 0 && angular != list.waypoints.len() {
        errors.push(trajectory_error(
            0,
            Ty::MultipleWaypointTypeList,
            Id::Unapplicable,
            0.0,
            "angular and Cartesian waypoints are mixed".into(),
        ));
    }
    let mut q = *seed;
    for (i, w) in list.waypoints.iter().enumerate() {
        match &w.type_of_waypoint {
            None => errors.push(trajectory_error(
                i,
                Ty::Unspecified,
                Id::Unapplicable,
                0.0,
                "the waypoint has no type".into(),
            )),
            Some(WaypointKind::Angular(a)) => {
                if a.angles.len() != ACTUATOR_COUNT {
                    errors.push(trajectory_error(
                        i,
                        Ty::ActuatorCountMismatch,
                        Id::Position,
                        a.angles.len() as f64,
                        format!(
                            "{} angles, the arm has {ACTUATOR_COUNT} joints",
                            a.angles.len()
                        ),
                    ));
                    continue;
                }
                if !(a.duration.is_finite() && a.duration >= 0.0) {
                    errors.push(trajectory_error(
                        i,
                        Ty::InvalidDuration,
                        Id::Time,
                        f64::from(a.duration),
                        "the duration is not a positive time".into(),
                    ));
                }
                let deg: [f64; 6] = std::array::from_fn(|j| f64::from(a.angles[j]));
                let target = kinematics::joints_from_kortex_deg(&deg);
                if deg.iter().any(|v| !v.is_finite()) || kinematics::check_limits(&target).is_err()
                {
                    errors.push(trajectory_error(
                        i,
                        Ty::InvalidJointPosition,
                        Id::Position,
                        0.0,
                        "an angle is outside its joint's limits".into(),
                    ));
                } else {
                    q = target;
                }
            }
            Some(WaypointKind::Cartesian(c)) => {
                if !(c.blending_radius.is_finite() && c.blending_radius >= 0.0) {
                    errors.push(trajectory_error(
                        i,
                        Ty::InvalidBlendingRadius,
                        Id::Position,
                        f64::from(c.blending_radius),
                        "the blending radius is negative".into(),
                    ));
                }
                let v = f64::from(c.maximum_linear_velocity);
                if !(v.is_finite() && (0.0..=sim::MAX_LINEAR_SPEED).contains(&v)) {
                    errors.push(trajectory_error(
                        i,
                        Ty::InvalidCartesianLinearVelocity,
                        Id::Velocity,
                        v,
                        "the linear velocity is beyond the arm's limit".into(),
                    ));
                }
                let pose = arm_pose(&c.pose.unwrap_or_default());
                match kinematics::isometry_from_pose(&pose)
                    .and_then(|iso| kinematics::inverse(&iso, &q))
                {
                    Ok(solution) => q = solution,
                    Err(e) => errors.push(trajectory_error(
                        i,
                        Ty::OutsideWorkspace,
                        Id::Position,
                        0.0,
                        e.to_string(),
                    )),
                }
            }
        }
    }
    errors
}

/// Forward kinematics of six Kortex joint angles: the tool pose (m, degrees).
pub(super) fn forward(angles: &JointAngles) -> Result<messages::Pose, Refusal> {
    let deg = joint_degrees(angles)?;
    let tool = kinematics::forward(&kinematics::joints_from_kortex_deg(&deg)).tool;
    Ok(messages::Pose::from(&kinematics::pose_from_isometry(&tool)))
}

/// Inverse kinematics from the guess (or `current` without one): Kortex degrees, 0…360.
pub(super) fn inverse(data: &IkData, current: &Joints) -> Result<JointAngles, Refusal> {
    let pose = data
        .cartesian_pose
        .ok_or_else(|| invalid("the IK request has no pose"))?;
    let seed = match &data.guess {
        Some(g) if !g.joint_angles.is_empty() => {
            kinematics::joints_from_kortex_deg(&joint_degrees(g)?)
        }
        _ => *current,
    };
    kinematics::isometry_from_pose(&arm_pose(&pose))
        .and_then(|iso| kinematics::inverse(&iso, &seed))
        .map(|q| to_joint_angles(&q.map(kinematics::to_kortex_deg)))
        .map_err(|e| (SubErrorCode::MethodFailed, e.to_string()))
}
