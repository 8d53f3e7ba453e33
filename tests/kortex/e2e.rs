//! The Kortex client and `KortexArm` against the simulated Gen3 served over loopback.

use amps_lab::arm::calibration::Calibration;
use amps_lab::arm::sim::SimConfig;
use amps_lab::arm::{Arm, ArmFault, ArmStatus, Progress, RoutineStep};
use amps_lab::kortex::address::KortexAddress;
use amps_lab::kortex::arm::{KortexArm, KortexOptions};
use amps_lab::kortex::client::{Credentials, KortexClient, KortexError};
use amps_lab::kortex::enums::JointTrajectoryConstraintType;
use amps_lab::kortex::frame::{FrameDecoder, FrameType, HeaderFields, Packet};
use amps_lab::kortex::messages::{
    Action, ActionParameters, ConstrainedJointAngles, CreateSessionInfo, JointAngle, JointAngles,
    JointTrajectoryConstraint,
};
use amps_lab::kortex::server::{Gen3Server, ServerConfig};
use amps_lab::kortex::uid;
use amps_lab::task::{Action as Push, Cell, Grid};
use proptest::prelude::*;
use prost::Message;
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::thread;
use std::time::{Duration, Instant};

/// A simulator running 4× real time, so routine steps take about a second.
fn fast_config() -> ServerConfig {
    let mut sim = SimConfig::new(Calibration::centred(7).unwrap());
    sim.speed = 4.0;
    ServerConfig {
        sim: Some(sim),
        ..ServerConfig::default()
    }
}

fn serve(config: ServerConfig) -> Gen3Server {
    Gen3Server::bind("127.0.0.1:0", config).unwrap()
}

fn address(addr: SocketAddr) -> KortexAddress {
    format!("kortex://admin@{addr}").parse().unwrap()
}

fn options() -> KortexOptions {
    let mut o = KortexOptions::new(Grid::new(7).unwrap()).unwrap();
    o.reconnect_min = Duration::from_millis(50);
    o.reconnect_max = Duration::from_millis(200);
    o.move_timeout = Duration::from_secs(20);
    o
}

/// Polls until the step finishes (or 30 s pass).
fn run(arm: &mut KortexArm, step: RoutineStep) -> Progress {
    arm.begin(step).unwrap();
    let deadline = Instant::now() + Duration::from_secs(30);
    loop {
        let p = arm.poll(Duration::from_millis(10));
        if matches!(p, Progress::Done | Progress::Failed(_)) || Instant::now() > deadline {
            return p;
        }
        thread::sleep(Duration::from_millis(10));
    }
}

#[test]
fn session_home_grip_and_push_end_to_end() {
    let server = serve(fast_config());
    let opts = options();
    let target = opts
        .calibration
        .tool_position(Cell::new(1, 0), 0.0)
        .unwrap();
    let mut arm = KortexArm::connect(address(server.local_addr()), "admin", opts).unwrap();
    assert_eq!(run(&mut arm, RoutineStep::Home), Progress::Done);
    assert_eq!(
        run(
            &mut arm,
            RoutineStep::Grip {
                cell: Cell::new(0, 0)
            }
        ),
        Progress::Done
    );
    let pushes_before = server.executed_actions().len();
    assert_eq!(
        run(
            &mut arm,
            RoutineStep::Push {
                from: Cell::new(0, 0),
                action: Push::Down
            }
        ),
        Progress::Done
    );
    // Exactly one reach_pose for the push.
    let executed = server.executed_actions();
    assert_eq!(executed.len(), pushes_before + 1);
    assert!(matches!(
        executed.last().unwrap().action_parameters,
        Some(ActionParameters::ReachPose(_))
    ));
    let state = arm.state();
    assert_eq!(state.status, ArmStatus::Idle);
    assert!((state.tool.x - target.x).abs() < 2e-3, "{:?}", state.tool);
    assert!((state.tool.y - target.y).abs() < 2e-3, "{:?}", state.tool);
    assert!(state.gripper > 0.5, "gripped: {}", state.gripper);

    // The joint angles read back over a second connection agree with the arm's snapshot.
    let client = KortexClient::connect(server.local_addr(), Duration::from_secs(2)).unwrap();
    client
        .create_session(
            &Credentials::new("admin", "admin"),
            Duration::from_secs(60),
            Duration::from_secs(2),
        )
        .unwrap();
    let read = client.get_measured_joint_angles().unwrap();
    assert_eq!(read.joint_angles.len(), 6);
    for (ja, snap) in read.joint_angles.iter().zip(state.joints_deg) {
        let d = (f64::from(ja.value) - snap).rem_euclid(360.0);
        assert!(d.min(360.0 - d) < 0.01, "{} vs {snap}", ja.value);
    }
    server.shutdown();
}

#[test]
fn a_wrong_password_is_refused_clearly() {
    let server = serve(ServerConfig::default());
    let err = KortexArm::connect(address(server.local_addr()), "not-the-password", options())
        .unwrap_err();
    assert!(matches!(err, KortexError::SessionRefused { ref user, .. } if user == "admin"));
    let msg = err.to_string();
    assert!(msg.contains("admin") && msg.contains("password"), "{msg}");
    assert!(!msg.contains("not-the-password"), "{msg}");
    server.shutdown();
}

#[test]
fn a_server_lost_mid_move_fails_the_step_then_reconnects_without_resending() {
    let server = serve(fast_config());
    let addr = server.local_addr();
    let mut arm = KortexArm::connect(address(addr), "admin", options()).unwrap();
    arm.begin(RoutineStep::Grip {
        cell: Cell::new(0, 0),
    })
    .unwrap();
    // Let the first moves go out.
    for _ in 0..5 {
        let p = arm.poll(Duration::from_millis(10));
        assert!(matches!(p, Progress::Moving { .. }), "{p:?}");
        thread::sleep(Duration::from_millis(10));
    }
    let sent_before = server.executed_actions().len();
    assert!(sent_before >= 1 && server.is_moving());
    server.shutdown();

    let deadline = Instant::now() + Duration::from_secs(10);
    let failed = loop {
        let p = arm.poll(Duration::from_millis(10));
        if !matches!(p, Progress::Moving { .. }) || Instant::now() > deadline {
            break p;
        }
        thread::sleep(Duration::from_millis(10));
    };
    assert!(
        matches!(failed, Progress::Failed(ArmFault::Disconnected { .. })),
        "{failed:?}"
    );
    assert!(matches!(arm.state().status, ArmStatus::Disconnected { .. }));
    assert!(arm.begin(RoutineStep::Home).is_err());

    let server2 = Gen3Server::bind(addr, fast_config()).unwrap();
    let deadline = Instant::now() + Duration::from_secs(10);
    while matches!(arm.state().status, ArmStatus::Disconnected { .. }) && Instant::now() < deadline
    {
        assert_eq!(arm.poll(Duration::from_millis(10)), Progress::Idle);
        thread::sleep(Duration::from_millis(20));
    }
    assert_eq!(arm.state().status, ArmStatus::Idle);
    for _ in 0..20 {
        arm.poll(Duration::from_millis(10));
        thread::sleep(Duration::from_millis(10));
    }
    assert!(
        server2.executed_actions().is_empty(),
        "the interrupted move was resent"
    );
    assert_eq!(run(&mut arm, RoutineStep::Home), Progress::Done);
    assert_eq!(server2.executed_actions().len(), 1);
    server2.shutdown();
}

#[test]
fn a_completion_that_never_comes_times_out() {
    let server = serve(ServerConfig {
        swallow_notifications: true,
        ..fast_config()
    });
    let mut opts = options();
    opts.move_timeout = Duration::from_millis(800);
    let mut arm = KortexArm::connect(address(server.local_addr()), "admin", opts).unwrap();
    assert_eq!(
        run(&mut arm, RoutineStep::Home),
        Progress::Failed(ArmFault::Timeout)
    );
    server.shutdown();
}

fn retract_action() -> Action {
    let deg = amps_lab::arm::kinematics::RETRACT.map(f64::to_degrees);
    Action {
        name: "retract".into(),
        action_parameters: Some(ActionParameters::ReachJointAngles(ConstrainedJointAngles {
            joint_angles: Some(JointAngles {
                joint_angles: (0u32..)
                    .zip(deg)
                    .map(|(i, v)| JointAngle {
                        joint_identifier: i,
                        value: v as f32,
                    })
                    .collect(),
            }),
            constraint: None,
        })),
        ..Action::default()
    }
}

/// The same move, constrained to last 60 s: what stops it sooner is not its end.
fn minute_long(mut action: Action) -> Action {
    if let Some(ActionParameters::ReachJointAngles(angles)) = &mut action.action_parameters {
        angles.constraint = Some(JointTrajectoryConstraint {
            r#type: JointTrajectoryConstraintType::JointConstraintDuration as i32,
            value: 60.0,
        });
    }
    action
}

#[test]
fn keep_alive_holds_an_idle_session_past_the_connection_timeout() {
    let server = serve(ServerConfig::default());
    let client = KortexClient::connect(server.local_addr(), Duration::from_secs(2)).unwrap();
    client
        .create_session(
            &Credentials::new("admin", "admin"),
            Duration::from_secs(60),
            Duration::from_millis(300),
        )
        .unwrap();
    let session = client.session_id();
    client
        .execute_action(&minute_long(retract_action()))
        .unwrap();
    // Four connection timeouts of silence from the client's side but for its keep-alives.
    thread::sleep(Duration::from_millis(1200));
    assert!(server.is_moving(), "the motion was stopped while idle");
    assert_eq!(client.session_id(), session);
    assert!(client.get_measured_joint_angles().is_ok());
    server.shutdown();
}

fn raw_request(stream: &mut TcpStream, session: u16, id: u16, function: u32, payload: Vec<u8>) {
    let mut h = HeaderFields::new(FrameType::Request, function);
    h.session_id = session;
    h.message_id = id;
    stream.write_all(&Packet::new(h, payload).encode()).unwrap();
}

fn raw_response(stream: &mut TcpStream, decoder: &mut FrameDecoder) -> Packet {
    let mut buf = [0u8; 4096];
    loop {
        let n = stream.read(&mut buf).unwrap();
        assert!(n > 0, "closed");
        let mut got = None;
        decoder
            .feed(&buf[..n], |f| {
                if let Ok(p) = f
                    && p.header.frame_type == FrameType::Response
                {
                    got = Some(p);
                }
            })
            .unwrap();
        if let Some(p) = got {
            return p;
        }
    }
}

#[test]
fn a_silent_client_has_its_motion_stopped() {
    let server = serve(ServerConfig::default());
    let mut s = TcpStream::connect(server.local_addr()).unwrap();
    let mut d = FrameDecoder::new();
    // Without a session, nothing but CreateSession is answered.
    raw_request(&mut s, 0, 1, uid::GET_MEASURED_JOINT_ANGLES, Vec::new());
    let info = CreateSessionInfo {
        username: "admin".into(),
        session_inactivity_timeout: 60_000,
        password: "admin".into(),
        connection_inactivity_timeout: 300,
    };
    raw_request(&mut s, 0, 2, uid::CREATE_SESSION, info.encode_to_vec());
    let r = raw_response(&mut s, &mut d);
    assert_eq!(
        r.header.message_id, 2,
        "the session-less request got an answer"
    );
    let session = r.header.session_id;
    assert_ne!(session, 0);
    raw_request(
        &mut s,
        session,
        3,
        uid::EXECUTE_ACTION,
        minute_long(retract_action()).encode_to_vec(),
    );
    let r = raw_response(&mut s, &mut d);
    assert_eq!(
        (
            r.header.message_id,
            r.header.session_id,
            r.header.error_code
        ),
        (3, session, 0)
    );
    assert!(r.payload.is_empty());
    assert!(server.is_moving());
    // The move lasts a minute; the silence ends it after the 300 ms connection timeout.
    let deadline = Instant::now() + Duration::from_secs(20);
    while server.is_moving() {
        assert!(
            Instant::now() < deadline,
            "the motion outlived the connection timeout"
        );
        thread::sleep(Duration::from_millis(10));
    }
    server.shutdown();
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn the_server_survives_arbitrary_bytes(
        garbage in prop::collection::vec(any::<u8>(), 0..2000),
        with_session in any::<bool>(),
    ) {
        let server = serve(ServerConfig::default());
        {
            let mut s = TcpStream::connect(server.local_addr()).unwrap();
            if with_session {
                let info = CreateSessionInfo {
                    username: "admin".into(),
                    password: "admin".into(),
                    ..CreateSessionInfo::default()
                };
                raw_request(&mut s, 0, 1, uid::CREATE_SESSION, info.encode_to_vec());
            }
            let _ = s.write_all(&garbage);
            // Valid-looking frames with arbitrary payloads for every simulated function.
            for (i, f) in [0x2002c, 0x2002f, 0x20030, 0x20061, 0x20088, 0x20098, 0x30003].into_iter().enumerate() {
                raw_request(&mut s, 1, i as u16 + 2, f, garbage.clone());
            }
        }
        // The server still serves, and every connection thread ended cleanly.
        let client = KortexClient::connect(server.local_addr(), Duration::from_secs(2)).unwrap();
        client.create_session(&Credentials::new("admin", "admin"), Duration::from_secs(60), Duration::from_secs(2)).unwrap();
        prop_assert!(client.get_measured_joint_angles().is_ok());
        drop(client);
        let deadline = Instant::now() + Duration::from_secs(5);
        while server.connections() > 0 && Instant::now() < deadline {
            thread::sleep(Duration::from_millis(5));
        }
        prop_assert_eq!(server.connections(), 0);
        server.shutdown();
    }
}

#[test]
fn calibrating_from_the_current_pose_makes_it_cell_0_0() {
    let server = serve(fast_config());
    let mut arm = KortexArm::connect(address(server.local_addr()), "admin", options()).unwrap();
    // Put the tool over cell (2,3) of the default placement, then call that spot (0,0).
    assert_eq!(run(&mut arm, RoutineStep::Home), Progress::Done);
    assert_eq!(
        run(
            &mut arm,
            RoutineStep::Grip {
                cell: Cell::new(2, 3)
            }
        ),
        Progress::Done
    );
    let tool = arm.state().tool;
    let cal = arm.calibrate_here().unwrap().clone();
    let [x, y] = cal.table_xy(0.0, 0.0);
    assert!(
        (x - tool.x).abs() < 1e-3 && (y - tool.y).abs() < 1e-3,
        "({x}, {y}) vs ({}, {})",
        tool.x,
        tool.y
    );
    // A push now moves one cell from the new origin.
    assert_eq!(
        run(
            &mut arm,
            RoutineStep::Push {
                from: Cell::new(0, 0),
                action: Push::Down
            }
        ),
        Progress::Done
    );
    let [x1, y1] = cal.table_xy(1.0, 0.0);
    let after = arm.state().tool;
    assert!(
        (after.x - x1).abs() < 2e-3 && (after.y - y1).abs() < 2e-3,
        "{after:?} vs ({x1}, {y1})"
    );
    server.shutdown();
}
