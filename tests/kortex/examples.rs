//! Kinova's example programs (kortex_api 2.6, `api_python/examples`), replayed in Rust against
//! `gen3-serve`: each test makes the same calls in the same order as its example, with the
//! example's own values (poses, speeds, durations), and checks what a user of the example
//! would see: every move ends with ACTION_END (or SEQUENCE_COMPLETED) within its simulated time.

use amps_lab::arm::calibration::Calibration;
use amps_lab::arm::sim::SimConfig;
use amps_lab::kortex::client::{Credentials, KortexClient, KortexError, Subscription};
use amps_lab::kortex::messages::*;
use amps_lab::kortex::server::{Gen3Server, PlantClock, ServerConfig};
use amps_lab::kortex::uid;
use std::time::{Duration, Instant};

/// Simulated seconds per real second.
const SPEED: f64 = 20.0;
/// The examples' TIMEOUT_DURATION for a move (simulated seconds).
const EXAMPLE_TIMEOUT_S: f64 = 20.0;
/// Real time a move may take beyond its simulated duration (planning, a loaded machine).
const PLANNING_ALLOWANCE: Duration = Duration::from_secs(20);

pub(super) fn serve() -> Gen3Server {
    serve_on(PlantClock::Wall)
}

/// A server whose arm moves only when the test says (`run_for`, `run_until_end`): for the
/// examples whose checks are about how far a velocity command moves the arm in a given time,
/// which on the wall clock would depend on how late a loaded machine runs each call.
pub(super) fn serve_stepped() -> Gen3Server {
    serve_on(PlantClock::Stepped)
}

fn serve_on(clock: PlantClock) -> Gen3Server {
    let mut sim = SimConfig::new(Calibration::centred(7).unwrap());
    sim.speed = SPEED;
    Gen3Server::bind(
        "127.0.0.1:0",
        ServerConfig {
            sim: Some(sim),
            clock,
            ..ServerConfig::default()
        },
    )
    .unwrap()
}

/// A stepped server's arm moves on by `seconds` of simulated time.
pub(super) fn run_for(server: &Gen3Server, seconds: f64) {
    server.advance(simulated(seconds)).unwrap();
}

/// The examples' `check_for_end_or_abort` on a stepped server: the arm runs in steps of
/// 50 simulated ms until its move is over, which must be within `within_s`; then the END
/// (already sent) is awaited as the client receives it.
pub(super) fn run_until_end(
    server: &Gen3Server,
    actions: &Subscription<ActionNotification>,
    within_s: f64,
) -> ActionNotification {
    const STEP_S: f64 = 0.05;
    let mut ran_s = 0.0;
    while server.is_moving() {
        assert!(
            ran_s < within_s,
            "still moving after {within_s} simulated seconds"
        );
        run_for(server, STEP_S);
        ran_s += STEP_S;
    }
    wait_for_end(actions, 0.0)
}

/// `utilities.DeviceConnection.createTcpConnection`: admin/admin, 10000 / 2000 ms.
pub(super) fn connect(server: &Gen3Server) -> KortexClient {
    let client = KortexClient::connect(server.local_addr(), Duration::from_secs(2)).unwrap();
    client
        .create_session(
            &Credentials::new("admin", "admin"),
            Duration::from_millis(10000),
            Duration::from_millis(2000),
        )
        .unwrap();
    client
}

pub(super) fn simulated(seconds: f64) -> Duration {
    Duration::from_secs_f64(seconds / SPEED)
}

/// The examples' `check_for_end_or_abort`: waits for END or ABORT, and insists on END.
pub(super) fn wait_for_end(
    actions: &Subscription<ActionNotification>,
    within_s: f64,
) -> ActionNotification {
    // Planning a long Cartesian trajectory takes real computing time, which a busy machine
    // stretches: allowed on top of the simulated time, so the answer never depends on load.
    let deadline = Instant::now() + simulated(within_s) + PLANNING_ALLOWANCE;
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        let n = actions
            .recv_timeout(left)
            .unwrap()
            .unwrap_or_else(|| panic!("no ACTION_END within {within_s} simulated seconds"));
        match n.action_event() {
            ActionEvent::ActionEnd => return n,
            ActionEvent::ActionAbort => panic!("aborted: {:?}", n.abort_details()),
            _ => {}
        }
    }
}

fn set_single_level_servoing(base: &KortexClient) {
    base.set_servoing_mode(ServoingMode::SingleLevelServoing)
        .unwrap();
}

/// `example_move_to_home_position`: the stored Home action, executed by reference.
pub(super) fn move_to_home(base: &KortexClient) {
    home_then(base, |actions| wait_for_end(actions, EXAMPLE_TIMEOUT_S));
}

/// `move_to_home` on a stepped server.
pub(super) fn move_to_home_stepped(server: &Gen3Server, base: &KortexClient) {
    home_then(base, |actions| {
        run_until_end(server, actions, EXAMPLE_TIMEOUT_S)
    });
}

fn home_then(
    base: &KortexClient,
    wait: impl FnOnce(&Subscription<ActionNotification>) -> ActionNotification,
) {
    set_single_level_servoing(base);
    let list = base.read_all_actions(ActionType::ReachJointAngles).unwrap();
    let home = list
        .action_list
        .iter()
        .find(|a| a.name == "Home")
        .and_then(|a| a.handle)
        .expect("a stored Home action");
    let actions = base.subscribe_actions().unwrap();
    base.execute_action_from_reference(&home).unwrap();
    let end = wait(&actions);
    assert_eq!(end.handle.unwrap().identifier, home.identifier);
    base.unsubscribe(actions).unwrap();
}

fn actuator_count(base: &KortexClient) -> u32 {
    base.call::<_, ActuatorInformation>(uid::GET_ACTUATOR_COUNT, &Empty {})
        .unwrap()
        .count
}

fn joints(base: &KortexClient) -> Vec<f32> {
    base.get_measured_joint_angles()
        .unwrap()
        .joint_angles
        .iter()
        .map(|j| j.value)
        .collect()
}

/// The angular distance between two Kortex angles, in degrees.
fn angle_gap(a: f32, b: f32) -> f32 {
    let d = (a - b).rem_euclid(360.0);
    d.min(360.0 - d)
}

pub(super) fn error_of(e: KortexError) -> (u8, u32) {
    match e {
        KortexError::Robot { code, sub_code, .. } => (code, sub_code),
        other => panic!("expected an error answer, got {other}"),
    }
}

#[test]
fn getting_started_01_api_creation() {
    let server = serve();
    let base = connect(&server);
    let device: DeviceTypeInfo = base.call(uid::GET_DEVICE_TYPE, &Empty {}).unwrap();
    assert_eq!(device.device_type(), DeviceType::Base);
    let state = base.get_arm_state().unwrap();
    assert_eq!(state.active_state(), ArmState::ServoingReady);
    base.close_session().unwrap();
}

#[test]
fn getting_started_03_api_mechanism_lists_the_stored_actions() {
    let server = serve();
    let base = connect(&server);
    let all = base.read_all_actions(ActionType::ReachJointAngles).unwrap();
    let names: Vec<&str> = all.action_list.iter().map(|a| a.name.as_str()).collect();
    assert!(names.contains(&"Home"), "{names:?}");
    assert!(
        all.action_list
            .iter()
            .all(|a| { a.handle.unwrap().action_type() == ActionType::ReachJointAngles })
    );
    // No stored pose moves: asking for them lists none.
    assert!(
        base.read_all_actions(ActionType::ReachPose)
            .unwrap()
            .action_list
            .is_empty()
    );
}

#[test]
fn getting_started_04_error_management_reports_kinovas_codes() {
    let server = serve();
    let base = connect(&server);
    let err = base
        .call::<_, UserProfileHandle>(uid::CREATE_USER_PROFILE, &FullUserProfile::default())
        .unwrap_err();
    assert_eq!(
        error_of(err),
        (
            ErrorCode::ErrorDevice as u8,
            SubErrorCode::UsernameEmpty as u32
        )
    );
}

fn jcash() -> FullUserProfile {
    FullUserProfile {
        user_profile: Some(UserProfile {
            username: "jcash".into(),
            firstname: "Johnny".into(),
            lastname: "Cash".into(),
            application_data: "Custom Application Stuff".into(),
            handle: None,
        }),
        password: "pwd".into(),
    }
}

#[test]
fn getting_started_05_notification_of_a_created_user_and_none_after_unsubscribing() {
    let server = serve();
    let base = connect(&server);
    let changes: Subscription<ConfigurationChangeNotification> = base
        .subscribe(uid::ON_NOTIFICATION_CONFIGURATION_CHANGE_TOPIC)
        .unwrap();
    let handle: UserProfileHandle = base.call(uid::CREATE_USER_PROFILE, &jcash()).unwrap();
    let n = changes
        .recv_timeout(Duration::from_secs(3))
        .unwrap()
        .unwrap();
    assert_eq!(n.event(), ConfigurationEvent::ConfigurationCreated);
    assert_eq!(
        n.configuration_change,
        Some(ConfigurationChange::UserProfileHandle(handle))
    );
    // The same name twice is refused.
    let again = base
        .call::<_, UserProfileHandle>(uid::CREATE_USER_PROFILE, &jcash())
        .unwrap_err();
    assert_eq!(
        error_of(again).1,
        SubErrorCode::UsernameAlreadyExists as u32
    );
    let second: Subscription<ConfigurationChangeNotification> = base
        .subscribe(uid::ON_NOTIFICATION_CONFIGURATION_CHANGE_TOPIC)
        .unwrap();
    base.unsubscribe(changes).unwrap();
    base.call::<_, Empty>(uid::DELETE_USER_PROFILE, &handle)
        .unwrap();
    // The remaining subscriber hears of the deletion; a second deletion finds nothing.
    let n = second
        .recv_timeout(Duration::from_secs(3))
        .unwrap()
        .unwrap();
    assert_eq!(n.event(), ConfigurationEvent::ConfigurationDeleted);
    let gone = base
        .call::<_, Empty>(uid::DELETE_USER_PROFILE, &handle)
        .unwrap_err();
    assert_eq!(error_of(gone).1, SubErrorCode::EntityNotFound as u32);
}

#[test]
fn overview_01_devices_routing_answers_per_device() {
    let server = serve();
    let base = connect(&server);
    let devices: DeviceHandles = base.call(uid::READ_ALL_DEVICES, &Empty {}).unwrap();
    let kinds: Vec<DeviceType> = devices
        .device_handle
        .iter()
        .map(|d| d.device_type())
        .collect();
    // A 6-DoF Gen3: the base, three large and three small actuators, the interconnect.
    assert_eq!(kinds.iter().filter(|k| **k == DeviceType::Base).count(), 1);
    assert_eq!(
        kinds
            .iter()
            .filter(|k| **k == DeviceType::BigActuator)
            .count(),
        3
    );
    assert_eq!(
        kinds
            .iter()
            .filter(|k| **k == DeviceType::SmallActuator)
            .count(),
        3
    );
    assert_eq!(
        kinds
            .iter()
            .filter(|k| **k == DeviceType::Interconnect)
            .count(),
        1
    );
    let mut serials = Vec::new();
    for d in &devices.device_handle {
        let id = u8::try_from(d.device_identifier).unwrap();
        let t: DeviceTypeInfo = base.call_on(id, uid::GET_DEVICE_TYPE, &Empty {}).unwrap();
        assert_eq!(t.device_type, d.device_type, "device {id}");
        for f in [uid::GET_FIRMWARE_VERSION, uid::GET_BOOTLOADER_VERSION] {
            base.call_on::<_, Version>(id, f, &Empty {}).unwrap();
        }
        for f in [
            uid::GET_MODEL_NUMBER,
            uid::GET_PART_NUMBER,
            uid::GET_PART_NUMBER_REVISION,
        ] {
            assert!(
                !base
                    .call_on::<_, Text>(id, f, &Empty {})
                    .unwrap()
                    .value
                    .is_empty()
            );
        }
        serials.push(
            base.call_on::<_, Text>(id, uid::GET_SERIAL_NUMBER, &Empty {})
                .unwrap()
                .value,
        );
        let mac: MacAddress = base.call_on(id, uid::GET_MAC_ADDRESS, &Empty {}).unwrap();
        assert_eq!(mac.mac_address.len(), 6);
    }
    serials.sort();
    serials.dedup();
    assert_eq!(
        serials.len(),
        devices.device_handle.len(),
        "one serial number per device"
    );
    let missing = base
        .call_on::<_, DeviceTypeInfo>(200, uid::GET_DEVICE_TYPE, &Empty {})
        .unwrap_err();
    assert_eq!(error_of(missing).1, SubErrorCode::InvalidDevice as u32);
}

/// The examples' Cartesian target: 10 cm to the right and 20 cm down from the feedback pose.
fn right_and_down_of_feedback(base: &KortexClient) -> Pose {
    let fb = base.refresh_feedback().unwrap().base.unwrap();
    Pose {
        x: fb.tool_pose_x,
        y: fb.tool_pose_y - 0.1,
        z: fb.tool_pose_z - 0.2,
        theta_x: fb.tool_pose_theta_x,
        theta_y: fb.tool_pose_theta_y,
        theta_z: fb.tool_pose_theta_z,
    }
}

#[test]
fn movement_01_home_then_cartesian_then_angular() {
    let server = serve();
    let base = connect(&server);
    move_to_home(&base);
    let target = right_and_down_of_feedback(&base);
    let actions = base.subscribe_actions().unwrap();
    base.execute_action(&crate::reach_pose(
        "Example Cartesian action movement",
        target,
    ))
    .unwrap();
    wait_for_end(&actions, EXAMPLE_TIMEOUT_S);
    base.unsubscribe(actions).unwrap();
    let now = base.get_measured_cartesian_pose().unwrap();
    assert!(
        (now.y - target.y).abs() < 1e-3 && (now.z - target.z).abs() < 1e-3,
        "{now:?}"
    );
    // Angular: every joint to 0 (the arm straight up).
    let count = actuator_count(&base);
    assert_eq!(count, 6);
    let actions = base.subscribe_actions().unwrap();
    base.execute_action(&Action {
        name: "Example angular action movement".into(),
        action_parameters: Some(ActionParameters::ReachJointAngles(ConstrainedJointAngles {
            joint_angles: Some(JointAngles {
                joint_angles: (0..count)
                    .map(|joint_identifier| JointAngle {
                        joint_identifier,
                        value: 0.0,
                    })
                    .collect(),
            }),
            constraint: None,
        })),
        ..Action::default()
    })
    .unwrap();
    wait_for_end(&actions, EXAMPLE_TIMEOUT_S);
    assert!(joints(&base).iter().all(|v| angle_gap(*v, 0.0) < 0.1));
}

#[test]
fn movement_02_sequence_reports_each_task_and_completes() {
    let server = serve();
    let base = connect(&server);
    move_to_home(&base);
    let count = actuator_count(&base);
    let cartesian = crate::reach_pose(
        "Example Cartesian action",
        right_and_down_of_feedback(&base),
    );
    // The example leaves every joint identifier at 0: the angles count in list order.
    let angular = Action {
        name: "Example angular action".into(),
        action_parameters: Some(ActionParameters::ReachJointAngles(ConstrainedJointAngles {
            joint_angles: Some(JointAngles {
                joint_angles: (0..count).map(|_| JointAngle::default()).collect(),
            }),
            constraint: None,
        })),
        ..Action::default()
    };
    let sequence = Sequence {
        name: "Example sequence".into(),
        tasks: vec![
            SequenceTask {
                group_identifier: 0,
                action: Some(cartesian),
                application_data: String::new(),
            },
            SequenceTask {
                group_identifier: 1,
                action: Some(angular),
                application_data: String::new(),
            },
        ],
        ..Sequence::default()
    };
    let info: Subscription<SequenceInfoNotification> = base
        .subscribe(uid::ON_NOTIFICATION_SEQUENCE_INFO_TOPIC)
        .unwrap();
    let handle: SequenceHandle = base.call(uid::CREATE_SEQUENCE, &sequence).unwrap();
    base.call::<_, Empty>(uid::PLAY_SEQUENCE, &handle).unwrap();
    let deadline = Instant::now() + simulated(EXAMPLE_TIMEOUT_S);
    let mut seen = Vec::new();
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        let n = info
            .recv_timeout(left)
            .unwrap()
            .expect("SEQUENCE_COMPLETED in time");
        assert_eq!(n.sequence_handle, Some(handle));
        seen.push((n.event_identifier(), n.task_index));
        if matches!(
            n.event_identifier(),
            SequenceEvent::SequenceCompleted | SequenceEvent::SequenceAborted
        ) {
            break;
        }
    }
    use SequenceEvent::*;
    assert_eq!(
        seen,
        vec![
            (SequenceStarted, 0),
            (SequenceTaskStarted, 0),
            (SequenceTaskCompleted, 0),
            (SequenceTaskStarted, 1),
            (SequenceTaskCompleted, 1),
            (SequenceCompleted, 0),
        ]
    );
    assert!(joints(&base).iter().all(|v| angle_gap(*v, 0.0) < 0.1));
    let unknown = base
        .call::<_, Empty>(
            uid::PLAY_SEQUENCE,
            &SequenceHandle {
                identifier: 999,
                permission: 0,
            },
        )
        .unwrap_err();
    assert_eq!(error_of(unknown).1, SubErrorCode::EntityNotFound as u32);
}

/// The tool's translation and rotation.
fn tool(base: &KortexClient) -> nalgebra::Isometry3<f64> {
    let p = base.get_measured_cartesian_pose().unwrap();
    nalgebra::Isometry3::from_parts(
        nalgebra::Translation3::new(f64::from(p.x), f64::from(p.y), f64::from(p.z)),
        nalgebra::UnitQuaternion::from_euler_angles(
            f64::from(p.theta_x).to_radians(),
            f64::from(p.theta_y).to_radians(),
            f64::from(p.theta_z).to_radians(),
        ),
    )
}

#[test]
fn movement_03_twist_moves_along_the_tool_frame_until_stop() {
    let server = serve_stepped();
    let base = connect(&server);
    move_to_home_stepped(&server, &base);
    let before = tool(&base);
    base.call::<_, Empty>(
        uid::SEND_TWIST_COMMAND,
        &TwistCommand {
            reference_frame: CartesianReferenceFrame::Tool as i32,
            twist: Some(Twist {
                linear_y: 0.03,
                angular_z: 5.0,
                ..Twist::default()
            }),
            duration: 0,
        },
    )
    .unwrap();
    // The example lets it run 2 s, then stops.
    run_for(&server, 2.0);
    base.stop().unwrap();
    let after = tool(&base);
    let moved = after.translation.vector - before.translation.vector;
    // 5°/s about the tool's z axis: 10° in the 2 s.
    let turn = before.rotation.rotation_to(&after.rotation);
    let turned = turn.angle().to_degrees();
    assert!((turned - 10.0).abs() < 0.01, "{turned}° in 2 s");
    let axis = turn.axis().unwrap().into_inner();
    assert!(
        (axis - before.rotation * nalgebra::Vector3::z()).norm() < 1e-3,
        "about the tool's z"
    );
    // 3 cm/s along the tool's y axis, which turns with the tool: an arc of radius v/ω, whose
    // chord runs along the y axis turned half way.
    let omega = 5.0_f64.to_radians();
    let chord = 2.0 * (0.03 / omega) * (turned.to_radians() / 2.0).sin();
    let half = nalgebra::UnitQuaternion::from_axis_angle(&turn.axis().unwrap(), turn.angle() / 2.0);
    let chord_dir = half * (before.rotation * nalgebra::Vector3::y());
    assert!(
        moved.angle(&chord_dir).to_degrees() < 0.5,
        "{moved:?} vs {chord_dir:?}"
    );
    assert!(
        (moved.norm() - chord).abs() < 0.005 * chord,
        "{} m vs {chord} m",
        moved.norm()
    );
    // Stopped: it stays.
    run_for(&server, 1.0);
    assert!((tool(&base).translation.vector - after.translation.vector).norm() < 1e-5);
}

#[test]
fn movement_04_joint_trajectory_then_joint_speeds() {
    let server = serve_stepped();
    let base = connect(&server);
    set_single_level_servoing(&base);
    let count = actuator_count(&base);
    let actions = base.subscribe_actions().unwrap();
    base.call::<_, Empty>(
        uid::PLAY_JOINT_TRAJECTORY,
        &ConstrainedJointAngles {
            joint_angles: Some(JointAngles {
                joint_angles: (0..count)
                    .map(|joint_identifier| JointAngle {
                        joint_identifier,
                        value: 0.0,
                    })
                    .collect(),
            }),
            constraint: None,
        },
    )
    .unwrap();
    run_until_end(&server, &actions, EXAMPLE_TIMEOUT_S);
    base.unsubscribe(actions).unwrap();
    // The 6-DoF branch: joint 1 at +20°/s and joint 4 at −20°/s, then reversed.
    let speeds = |sign: f32| JointSpeeds {
        joint_speeds: [sign * 20.0, 0.0, 0.0, -sign * 20.0, 0.0, 0.0]
            .iter()
            .zip(0u32..)
            .map(|(value, joint_identifier)| JointSpeed {
                joint_identifier,
                value: *value,
                duration: 0,
            })
            .collect(),
        duration: 0,
    };
    let start = joints(&base);
    base.call::<_, Empty>(uid::SEND_JOINT_SPEEDS_COMMAND, &speeds(1.0))
        .unwrap();
    run_for(&server, 2.5);
    base.call::<_, Empty>(uid::SEND_JOINT_SPEEDS_COMMAND, &speeds(0.0))
        .unwrap();
    let mid = joints(&base);
    // 20°/s for 2.5 s.
    let turned = (mid[0] - start[0]).rem_euclid(360.0);
    assert!((turned - 50.0).abs() < 0.01, "{turned}° in 2.5 s");
    let back = (start[3] - mid[3]).rem_euclid(360.0);
    assert!(
        (back - turned).abs() < 0.01,
        "joint 4 turned the other way as much: {back}"
    );
    assert!(
        mid[1..3]
            .iter()
            .chain(&mid[4..])
            .all(|v| angle_gap(*v, 0.0) < 0.01)
    );
    // The zero command stopped it.
    run_for(&server, 1.0);
    assert!(
        joints(&base)
            .iter()
            .zip(&mid)
            .all(|(a, b)| angle_gap(*a, *b) < 1e-3)
    );
    // Reversed for 1 s, then Stop: 20° back, and it stays.
    base.call::<_, Empty>(uid::SEND_JOINT_SPEEDS_COMMAND, &speeds(-1.0))
        .unwrap();
    run_for(&server, 1.0);
    base.stop().unwrap();
    let stopped = joints(&base);
    run_for(&server, 1.0);
    assert!(
        joints(&base)
            .iter()
            .zip(&stopped)
            .all(|(a, b)| angle_gap(*a, *b) < 1e-3)
    );
    let reversed = angle_gap(stopped[0], mid[0]);
    assert!(
        (reversed - 20.0).abs() < 0.01,
        "the reversed command moved joint 1 back {reversed}°"
    );
}

fn gripper_reading(base: &KortexClient, mode: GripperMode) -> f32 {
    base.get_measured_gripper_movement(mode).unwrap().finger[0].value
}

fn gripper_command(mode: GripperMode, value: f32) -> GripperCommand {
    GripperCommand {
        mode: mode as i32,
        gripper: Some(Gripper {
            finger: vec![Finger {
                finger_identifier: 1,
                value,
            }],
        }),
        duration: 0,
    }
}

#[test]
fn gripper_01_position_steps_then_speed_open_and_close() {
    let server = serve_stepped();
    let base = connect(&server);
    for step in 0..=10 {
        let position = step as f32 / 10.0;
        base.send_gripper_command(&gripper_command(GripperMode::GripperPosition, position))
            .unwrap();
        run_for(&server, 1.0);
        assert!((gripper_reading(&base, GripperMode::GripperPosition) - position).abs() < 1e-3);
    }
    // Speed 0.1 opens (as the example reads it) until the reported position is below 0.01.
    base.send_gripper_command(&gripper_command(GripperMode::GripperSpeed, 0.1))
        .unwrap();
    run_for(&server, 0.5);
    assert_eq!(gripper_reading(&base, GripperMode::GripperSpeed), 0.1);
    let mut ran_s = 0.0;
    while gripper_reading(&base, GripperMode::GripperPosition) >= 0.01 {
        assert!(ran_s < EXAMPLE_TIMEOUT_S, "the gripper never opened");
        run_for(&server, 0.01);
        ran_s += 0.01;
    }
    // Speed −0.1 closes until the reported speed is 0.
    base.send_gripper_command(&gripper_command(GripperMode::GripperSpeed, -0.1))
        .unwrap();
    let mut ran_s = 0.0;
    while gripper_reading(&base, GripperMode::GripperSpeed) != 0.0 {
        assert!(ran_s < EXAMPLE_TIMEOUT_S, "the gripper never stopped");
        run_for(&server, 0.01);
        ran_s += 0.01;
    }
    assert!((gripper_reading(&base, GripperMode::GripperPosition) - 1.0).abs() < 1e-6);
    let bad = base
        .send_gripper_command(&gripper_command(GripperMode::GripperPosition, 1.5))
        .unwrap_err();
    assert_eq!(error_of(bad).1, SubErrorCode::InvalidParam as u32);
}

/// The 6-DoF joint poses and durations of Kinova's angular waypoint example.
fn angular_waypoints() -> WaypointList {
    let poses: [[f32; 6]; 7] = [
        [360.0, 35.6, 281.8, 0.8, 23.8, 88.9],
        [359.6, 49.1, 272.1, 0.3, 47.0, 89.1],
        [320.5, 76.5, 335.5, 293.4, 46.1, 165.6],
        [335.6, 38.8, 266.1, 323.9, 49.7, 117.3],
        [320.4, 76.5, 335.5, 293.4, 46.1, 165.6],
        [28.8, 36.7, 273.2, 40.8, 39.5, 59.8],
        [360.0, 45.6, 251.9, 352.2, 54.3, 101.0],
    ];
    WaypointList {
        waypoints: poses
            .iter()
            .enumerate()
            .map(|(i, angles)| Waypoint {
                name: format!("waypoint_{i}"),
                type_of_waypoint: Some(WaypointKind::Angular(AngularWaypoint {
                    angles: angles.to_vec(),
                    maximum_velocities: Vec::new(),
                    duration: if i == 4 || i == 6 { 30.0 } else { 5.0 },
                })),
            })
            .collect(),
        duration: 0.0,
        use_optimal_blending: false,
    }
}

fn validation_errors(base: &KortexClient, list: &WaypointList) -> Vec<TrajectoryErrorElement> {
    let report: WaypointValidationReport = base.call(uid::VALIDATE_WAYPOINT_LIST, list).unwrap();
    report
        .trajectory_error_report
        .unwrap_or_default()
        .trajectory_error_elements
}

#[test]
fn waypoints_01_angular_trajectory_takes_its_durations_and_ends() {
    let server = serve();
    let base = connect(&server);
    move_to_home(&base);
    let product: CompleteProductConfiguration = base
        .call(uid::GET_PRODUCT_CONFIGURATION, &Empty {})
        .unwrap();
    assert_eq!(product.model(), ModelId::L53);
    assert_eq!(product.degree_of_freedom, 6);
    assert_eq!(product.end_effector_type(), EndEffectorType::Robotiq2f85);
    assert_eq!(actuator_count(&base), 6);
    let list = angular_waypoints();
    assert_eq!(validation_errors(&base, &list), Vec::new());
    let actions = base.subscribe_actions().unwrap();
    let started = Instant::now();
    base.call::<_, Empty>(uid::EXECUTE_WAYPOINT_TRAJECTORY, &list)
        .unwrap();
    // The example waits 100 s; its durations add up to 5 × 5 s + 2 × 30 s.
    let end = wait_for_end(&actions, 100.0);
    let took_s = started.elapsed().as_secs_f64() * SPEED;
    assert!(
        took_s > 85.0 * 0.95,
        "the waypoints' durations were kept: {took_s} s"
    );
    assert_eq!(
        end.handle.unwrap().action_type(),
        ActionType::ExecuteWaypointList
    );
    let last = [360.0, 45.6, 251.9, 352.2, 54.3, 101.0];
    assert!(
        joints(&base)
            .iter()
            .zip(last)
            .all(|(a, b)| angle_gap(*a, b) < 0.05)
    );
}

#[test]
fn waypoint_validation_names_the_faults() {
    let server = serve();
    let base = connect(&server);
    let mut list = angular_waypoints();
    // Joint 2 of the 6-DoF Gen3 turns at most ±128.3° (2.24 rad).
    if let Some(WaypointKind::Angular(a)) = &mut list.waypoints[2].type_of_waypoint {
        a.angles[1] = 140.0;
    }
    if let Some(WaypointKind::Angular(a)) = &mut list.waypoints[3].type_of_waypoint {
        a.angles.pop();
    }
    let errors = validation_errors(&base, &list);
    let found: Vec<(u32, TrajectoryErrorType)> = errors
        .iter()
        .map(|e| (e.waypoint_index, e.error_type()))
        .collect();
    assert_eq!(
        found,
        vec![
            (2, TrajectoryErrorType::InvalidJointPosition),
            (3, TrajectoryErrorType::ActuatorCountMismatch),
        ]
    );
    let refused = base
        .call::<_, Empty>(uid::EXECUTE_WAYPOINT_TRAJECTORY, &list)
        .unwrap_err();
    assert_eq!(error_of(refused).1, SubErrorCode::InvalidParam as u32);
    let mut mixed = cartesian_waypoints();
    mixed
        .waypoints
        .push(angular_waypoints().waypoints.remove(0));
    let far = Waypoint {
        name: "out of reach".into(),
        type_of_waypoint: Some(WaypointKind::Cartesian(CartesianWaypoint {
            pose: Some(Pose {
                x: 2.0,
                theta_x: 90.0,
                theta_z: 90.0,
                ..Pose::default()
            }),
            ..CartesianWaypoint::default()
        })),
    };
    mixed.waypoints.push(far);
    let types: Vec<TrajectoryErrorType> = validation_errors(&base, &mixed)
        .iter()
        .map(|e| e.error_type())
        .collect();
    assert!(
        types.contains(&TrajectoryErrorType::MultipleWaypointTypeList),
        "{types:?}"
    );
    assert!(
        types.contains(&TrajectoryErrorType::OutsideWorkspace),
        "{types:?}"
    );
}

/// Kinova's Cartesian waypoint example for the Gen3: (x, y, z, blending radius), θ (90, 0, 90).
fn cartesian_waypoints() -> WaypointList {
    let points: [[f32; 4]; 7] = [
        [0.7, 0.0, 0.5, 0.0],
        [0.7, 0.0, 0.33, 0.1],
        [0.7, 0.48, 0.33, 0.1],
        [0.61, 0.22, 0.4, 0.1],
        [0.7, 0.48, 0.33, 0.1],
        [0.63, -0.22, 0.45, 0.1],
        [0.65, 0.05, 0.33, 0.0],
    ];
    WaypointList {
        waypoints: points
            .iter()
            .enumerate()
            .map(|(i, [x, y, z, blending_radius])| Waypoint {
                name: format!("waypoint_{i}"),
                type_of_waypoint: Some(WaypointKind::Cartesian(CartesianWaypoint {
                    pose: Some(Pose {
                        x: *x,
                        y: *y,
                        z: *z,
                        theta_x: 90.0,
                        theta_y: 0.0,
                        theta_z: 90.0,
                    }),
                    reference_frame: CartesianReferenceFrame::Base as i32,
                    blending_radius: *blending_radius,
                    ..CartesianWaypoint::default()
                })),
            })
            .collect(),
        duration: 0.0,
        use_optimal_blending: false,
    }
}

#[test]
fn waypoints_02_cartesian_trajectory_without_and_with_blending() {
    let server = serve();
    let base = connect(&server);
    move_to_home(&base);
    let mut list = cartesian_waypoints();
    assert_eq!(validation_errors(&base, &list), Vec::new());
    for blending in [false, true] {
        list.use_optimal_blending = blending;
        let actions = base.subscribe_actions().unwrap();
        base.call::<_, Empty>(uid::EXECUTE_WAYPOINT_TRAJECTORY, &list)
            .unwrap();
        // The example waits 30 s.
        wait_for_end(&actions, 30.0);
        base.unsubscribe(actions).unwrap();
        let p = base.get_measured_cartesian_pose().unwrap();
        assert!(
            (p.x - 0.65).abs() < 1e-3 && (p.y - 0.05).abs() < 1e-3 && (p.z - 0.33).abs() < 1e-3,
            "{p:?}"
        );
        // Kinova's orientation convention on the way back: θ as sent.
        assert!(
            (p.theta_x - 90.0).abs() < 0.1
                && p.theta_y.abs() < 0.1
                && (p.theta_z - 90.0).abs() < 0.1,
            "{p:?}"
        );
    }
}

#[test]
fn kinematics_01_forward_and_inverse_agree_with_the_measured_pose() {
    let server = serve();
    let base = connect(&server);
    let angles = base.get_measured_joint_angles().unwrap();
    let pose: Pose = base.call(uid::COMPUTE_FORWARD_KINEMATICS, &angles).unwrap();
    let measured = base.get_measured_cartesian_pose().unwrap();
    // The same pose, but for the f32 rounding of the angles it was computed from.
    assert!(
        (pose.x - measured.x).abs() < 1e-5
            && (pose.y - measured.y).abs() < 1e-5
            && (pose.z - measured.z).abs() < 1e-5
    );
    assert!(
        (pose.theta_x - measured.theta_x).abs() < 1e-2
            && (pose.theta_y - measured.theta_y).abs() < 1e-2
            && (pose.theta_z - measured.theta_z).abs() < 1e-2
    );
    // At Home the tool points along the base's x axis, which Kinova's convention writes as
    // θ = (90°, 0°, 90°) (the orientation Kinova's own Gen3 waypoint example uses there).
    assert!(
        (pose.theta_x - 90.0).abs() < 0.1
            && pose.theta_y.abs() < 0.1
            && (pose.theta_z - 90.0).abs() < 0.1,
        "{pose:?}"
    );
    // The example's guess: every measured angle less one degree, identifiers left at 0.
    let guess = JointAngles {
        joint_angles: angles
            .joint_angles
            .iter()
            .map(|a| JointAngle {
                joint_identifier: 0,
                value: a.value - 1.0,
            })
            .collect(),
    };
    let solved: JointAngles = base
        .call(
            uid::COMPUTE_INVERSE_KINEMATICS,
            &IkData {
                cartesian_pose: Some(pose),
                guess: Some(guess),
            },
        )
        .unwrap();
    assert!(
        solved
            .joint_angles
            .iter()
            .all(|a| (0.0..360.0).contains(&a.value))
    );
    let again: Pose = base.call(uid::COMPUTE_FORWARD_KINEMATICS, &solved).unwrap();
    assert!(
        (again.x - pose.x).abs() < 1e-3
            && (again.y - pose.y).abs() < 1e-3
            && (again.z - pose.z).abs() < 1e-3
    );
    let unreachable = base
        .call::<_, JointAngles>(
            uid::COMPUTE_INVERSE_KINEMATICS,
            &IkData {
                cartesian_pose: Some(Pose { x: 3.0, ..pose }),
                guess: None,
            },
        )
        .unwrap_err();
    assert_eq!(error_of(unreachable).1, SubErrorCode::MethodFailed as u32);
    let five = JointAngles {
        joint_angles: angles.joint_angles[..5].to_vec(),
    };
    let short = base
        .call::<_, Pose>(uid::COMPUTE_FORWARD_KINEMATICS, &five)
        .unwrap_err();
    assert_eq!(
        error_of(short).1,
        SubErrorCode::ControlActuatorCountMismatch as u32
    );
}
