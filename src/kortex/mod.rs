//! A bridge to a real Kinova Gen3 over the Kortex protocol (gen3.md §3), with no ROS and no
//! vendor binary: the wire format ([`frame`], [`messages`]), a blocking client ([`client`]),
//! the [`crate::arm::Arm`] driver on top of it ([`arm`]), and the simulated Gen3 served over
//! the same protocol ([`server`]) so the client is tested end to end.

pub mod arm;
pub mod client;
pub mod enums;
pub mod frame;
pub mod messages;
pub mod server;

/// Function UIDs: `(service id << 16) | rpc id`.
pub mod uid {
    pub const CREATE_SESSION: u32 = 0x1_0001;
    pub const CLOSE_SESSION: u32 = 0x1_0002;
    pub const KEEP_ALIVE: u32 = 0x1_0003;

    pub const READ_ALL_ACTIONS: u32 = 0x2_002c;
    pub const EXECUTE_ACTION_FROM_REFERENCE: u32 = 0x2_002f;
    pub const EXECUTE_ACTION: u32 = 0x2_0030;
    pub const UNSUBSCRIBE: u32 = 0x2_0061;
    pub const ON_NOTIFICATION_ACTION_TOPIC: u32 = 0x2_006a;
    pub const STOP: u32 = 0x2_0070;
    pub const GET_MEASURED_CARTESIAN_POSE: u32 = 0x2_0073;
    pub const GET_MEASURED_JOINT_ANGLES: u32 = 0x2_007e;
    pub const SEND_GRIPPER_COMMAND: u32 = 0x2_0088;
    pub const GET_MEASURED_GRIPPER_MOVEMENT: u32 = 0x2_0089;
    pub const CLEAR_FAULTS: u32 = 0x2_0092;
    pub const SET_SERVOING_MODE: u32 = 0x2_0098;
    pub const GET_ARM_STATE: u32 = 0x2_00af;

    pub const REFRESH_FEEDBACK: u32 = 0x3_0003;

    /// The service that sends action notifications.
    pub const BASE_SERVICE: u32 = 2;
}

/// The TCP port of the Kortex API.
pub const DEFAULT_PORT: u16 = 10000;
