//! Base messages of motion beyond single actions: velocity commands, sequences, waypoint
//! lists and their validation, and the kinematics requests (field numbers of `Base.proto`).

use super::{Action, JointAngles, Pose, SubErrorCode};

/// `Base.Twist`: m/s and deg/s.
#[derive(Clone, Copy, PartialEq, prost::Message)]
pub struct Twist {
    #[prost(float, tag = "1")]
    pub linear_x: f32,
    #[prost(float, tag = "2")]
    pub linear_y: f32,
    #[prost(float, tag = "3")]
    pub linear_z: f32,
    #[prost(float, tag = "4")]
    pub angular_x: f32,
    #[prost(float, tag = "5")]
    pub angular_y: f32,
    #[prost(float, tag = "6")]
    pub angular_z: f32,
}

#[derive(Clone, Copy, PartialEq, prost::Message)]
pub struct TwistCommand {
    #[prost(enumeration = "super::CartesianReferenceFrame", tag = "1")]
    pub reference_frame: i32,
    #[prost(message, optional, tag = "2")]
    pub twist: Option<Twist>,
    /// Milliseconds; 0 runs until Stop or another command.
    #[prost(uint32, tag = "3")]
    pub duration: u32,
}

#[derive(Clone, Copy, PartialEq, prost::Message)]
pub struct JointSpeed {
    #[prost(uint32, tag = "1")]
    pub joint_identifier: u32,
    /// deg/s.
    #[prost(float, tag = "2")]
    pub value: f32,
    #[prost(uint32, tag = "3")]
    pub duration: u32,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct JointSpeeds {
    #[prost(message, repeated, tag = "1")]
    pub joint_speeds: Vec<JointSpeed>,
    /// Milliseconds; 0 runs until Stop or another command.
    #[prost(uint32, tag = "2")]
    pub duration: u32,
}

#[derive(Clone, Copy, PartialEq, Eq, prost::Message)]
pub struct SequenceHandle {
    #[prost(uint32, tag = "1")]
    pub identifier: u32,
    #[prost(fixed32, tag = "2")]
    pub permission: u32,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct SequenceTask {
    /// Tasks of one group play together; groups play in order.
    #[prost(uint32, tag = "1")]
    pub group_identifier: u32,
    #[prost(message, optional, tag = "2")]
    pub action: Option<Action>,
    #[prost(string, tag = "3")]
    pub application_data: String,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct Sequence {
    #[prost(message, optional, tag = "1")]
    pub handle: Option<SequenceHandle>,
    #[prost(string, tag = "2")]
    pub name: String,
    #[prost(string, tag = "3")]
    pub application_data: String,
    #[prost(message, repeated, tag = "4")]
    pub tasks: Vec<SequenceTask>,
}

#[derive(Clone, Copy, PartialEq, Eq, prost::Message)]
pub struct SequenceInfoNotification {
    #[prost(enumeration = "super::SequenceEvent", tag = "1")]
    pub event_identifier: i32,
    #[prost(message, optional, tag = "2")]
    pub sequence_handle: Option<SequenceHandle>,
    #[prost(uint32, tag = "3")]
    pub task_index: u32,
    #[prost(uint32, tag = "4")]
    pub group_identifier: u32,
    #[prost(enumeration = "SubErrorCode", tag = "7")]
    pub abort_details: i32,
}

/// `Base.AngularWaypoint`: degrees, deg/s, seconds.
#[derive(Clone, PartialEq, prost::Message)]
pub struct AngularWaypoint {
    #[prost(float, repeated, tag = "1")]
    pub angles: Vec<f32>,
    #[prost(float, repeated, tag = "2")]
    pub maximum_velocities: Vec<f32>,
    #[prost(float, tag = "3")]
    pub duration: f32,
}

#[derive(Clone, Copy, PartialEq, prost::Message)]
pub struct CartesianWaypoint {
    #[prost(message, optional, tag = "1")]
    pub pose: Option<Pose>,
    #[prost(enumeration = "super::CartesianReferenceFrame", tag = "2")]
    pub reference_frame: i32,
    /// m/s; 0 is the robot's default.
    #[prost(float, tag = "3")]
    pub maximum_linear_velocity: f32,
    /// deg/s; 0 is the robot's default.
    #[prost(float, tag = "4")]
    pub maximum_angular_velocity: f32,
    #[prost(float, tag = "5")]
    pub blending_radius: f32,
}

#[derive(Clone, PartialEq, prost::Oneof)]
pub enum WaypointKind {
    #[prost(message, tag = "2")]
    Angular(AngularWaypoint),
    #[prost(message, tag = "3")]
    Cartesian(CartesianWaypoint),
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct Waypoint {
    #[prost(string, tag = "1")]
    pub name: String,
    #[prost(oneof = "WaypointKind", tags = "2, 3")]
    pub type_of_waypoint: Option<WaypointKind>,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct WaypointList {
    #[prost(message, repeated, tag = "1")]
    pub waypoints: Vec<Waypoint>,
    #[prost(float, tag = "2")]
    pub duration: f32,
    #[prost(bool, tag = "3")]
    pub use_optimal_blending: bool,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct TrajectoryErrorElement {
    #[prost(enumeration = "super::TrajectoryErrorType", tag = "1")]
    pub error_type: i32,
    #[prost(enumeration = "super::TrajectoryErrorIdentifier", tag = "2")]
    pub error_identifier: i32,
    #[prost(float, tag = "3")]
    pub error_value: f32,
    #[prost(float, tag = "4")]
    pub min_value: f32,
    #[prost(float, tag = "5")]
    pub max_value: f32,
    /// The joint (or coordinate) concerned.
    #[prost(uint32, tag = "6")]
    pub index: u32,
    #[prost(string, tag = "7")]
    pub message: String,
    #[prost(uint32, tag = "8")]
    pub waypoint_index: u32,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct TrajectoryErrorReport {
    #[prost(message, repeated, tag = "1")]
    pub trajectory_error_elements: Vec<TrajectoryErrorElement>,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct WaypointValidationReport {
    #[prost(message, optional, tag = "1")]
    pub trajectory_error_report: Option<TrajectoryErrorReport>,
    #[prost(message, optional, tag = "2")]
    pub optimal_waypoint_list: Option<WaypointList>,
}

/// `Base.IKData`: the pose to reach and a guess to start from.
#[derive(Clone, PartialEq, prost::Message)]
pub struct IkData {
    #[prost(message, optional, tag = "1")]
    pub cartesian_pose: Option<Pose>,
    #[prost(message, optional, tag = "2")]
    pub guess: Option<JointAngles>,
}

#[derive(Clone, Copy, PartialEq, Eq, prost::Message)]
pub struct ActuatorInformation {
    #[prost(uint32, tag = "1")]
    pub count: u32,
}
