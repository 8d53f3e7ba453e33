//! `gen3-serve`'s behaviour at the edges: no silence where a real robot answers (a full server
//! resets new connections, unsupported calls answer UNSUPPORTED_METHOD at once), no slot held
//! by a connection that never logs in, failed logins slowed down, the emergency stop held
//! until ClearFaults, and aborts reported with Kinova's abort details.

use amps_lab::kortex::client::{Credentials, KortexClient, KortexError};
use amps_lab::kortex::frame::{FrameType, HeaderFields, Packet};
use amps_lab::kortex::messages::*;
use amps_lab::kortex::server::{Gen3Server, PlantClock, ServerConfig};
use amps_lab::kortex::uid;
use prost::Message;
use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

fn serve(config: ServerConfig) -> Gen3Server {
    Gen3Server::bind("127.0.0.1:0", config).unwrap()
}

fn client(server: &Gen3Server) -> KortexClient {
    KortexClient::connect(server.local_addr(), Duration::from_secs(2)).unwrap()
}

fn logged_in(server: &Gen3Server) -> KortexClient {
    let c = client(server);
    c.create_session(
        &Credentials::new("admin", "admin"),
        Duration::from_secs(10),
        Duration::from_secs(2),
    )
    .unwrap();
    c
}

fn error_of(e: KortexError) -> (u8, u32) {
    match e {
        KortexError::Robot { code, sub_code, .. } => (code, sub_code),
        other => panic!("expected an error answer, got {other}"),
    }
}

fn wait_until(what: &str, mut done: impl FnMut() -> bool) {
    let deadline = Instant::now() + Duration::from_secs(5);
    while !done() {
        assert!(Instant::now() < deadline, "{what}");
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[test]
fn a_full_server_resets_a_new_connection_at_once_and_frees_slots() {
    let server = serve(ServerConfig {
        max_connections: 2,
        ..ServerConfig::default()
    });
    let first = logged_in(&server);
    let _second = logged_in(&server);
    // The reset reaches the client while it connects or at its first call: either way an
    // error at once, not a 10 s wait for an answer.
    let third = KortexClient::connect(server.local_addr(), Duration::from_secs(2));
    let failed = match &third {
        Err(e) => matches!(e, KortexError::Connect { .. }),
        Ok(c) => matches!(
            c.create_session(
                &Credentials::new("admin", "admin"),
                Duration::from_secs(10),
                Duration::from_secs(2),
            ),
            Err(KortexError::Disconnected(_))
        ),
    };
    // Refused, not left waiting: a held connection would end in the client's timeout.
    assert!(failed, "the third connection is refused");
    drop(third);
    drop(first);
    wait_until("a closed connection frees its slot", || {
        server.connections() == 1
    });
    logged_in(&server).get_arm_state().unwrap();
}

#[test]
fn a_connection_without_a_session_is_closed_after_ten_seconds() {
    let server = serve(ServerConfig::default());
    let mut idle = TcpStream::connect(server.local_addr()).unwrap();
    // A request before CreateSession gets no answer, as on the real robot.
    let mut h = HeaderFields::new(FrameType::Request, uid::GET_ARM_STATE);
    h.message_id = 1;
    idle.write_all(&Packet::new(h, Vec::new()).encode())
        .unwrap();
    idle.set_read_timeout(Some(Duration::from_secs(15)))
        .unwrap();
    let opened = Instant::now();
    let mut buf = [0u8; 64];
    let read = idle.read(&mut buf);
    let waited = opened.elapsed();
    // Closed by the server (end of stream or a reset), not the read's own 15 s timeout.
    assert!(
        match &read {
            Ok(n) => *n == 0,
            Err(e) => !matches!(
                e.kind(),
                std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
            ),
        },
        "nothing but the close: {read:?}"
    );
    assert!(waited >= Duration::from_millis(9900), "{waited:?}");
    wait_until("the slot is free", || server.connections() == 0);
}

fn login_attempt(c: &KortexClient, password: &str) -> Result<(), KortexError> {
    let info = CreateSessionInfo {
        username: "admin".into(),
        session_inactivity_timeout: 10000,
        password: password.into(),
        connection_inactivity_timeout: 2000,
    };
    c.call::<_, Empty>(uid::CREATE_SESSION, &info).map(drop)
}

#[test]
fn failed_logins_wait_twice_as_long_each_time() {
    let server = serve(ServerConfig::default());
    let c = client(&server);
    for expected_ms in [100, 200, 400] {
        let expected = Duration::from_millis(expected_ms);
        let t = Instant::now();
        let err = login_attempt(&c, "wrong").unwrap_err();
        let took = t.elapsed();
        assert_eq!(
            error_of(err),
            (
                ErrorCode::ErrorDevice as u8,
                SubErrorCode::InvalidPassword as u32
            )
        );
        // The server held the answer this long (its own record; a clock on a loaded machine
        // can only bound the wait from below).
        assert_eq!(server.login_delays().last(), Some(&expected));
        assert!(took >= expected, "{took:?} for {expected:?}");
    }
    // Another connection starts afresh, and the right password is let in without a wait.
    let other = client(&server);
    login_attempt(&other, "wrong").unwrap_err();
    login_attempt(&c, "admin").unwrap();
    let ms: Vec<u128> = server
        .login_delays()
        .iter()
        .map(Duration::as_millis)
        .collect();
    assert_eq!(ms, [100, 200, 400, 100]);
}

#[test]
fn the_login_delay_stops_growing_at_its_cap() {
    let server = serve(ServerConfig {
        login_delay: Duration::from_millis(20),
        login_delay_max: Duration::from_millis(60),
        ..ServerConfig::default()
    });
    let c = client(&server);
    let took: Vec<Duration> = (0..5)
        .map(|_| {
            let t = Instant::now();
            login_attempt(&c, "wrong").unwrap_err();
            t.elapsed()
        })
        .collect();
    let held = server.login_delays();
    let ms: Vec<u128> = held.iter().map(Duration::as_millis).collect();
    assert_eq!(ms, [20, 40, 60, 60, 60]);
    for (t, floor) in took.iter().zip(&held) {
        assert!(t >= floor, "{took:?}");
    }
}

#[test]
fn an_unsupported_call_answers_unsupported_method_at_once() {
    let server = serve(ServerConfig::default());
    let c = logged_in(&server);
    // Base.GetAllJointsTorqueHardLimitation (deprecated), and a service this robot lacks.
    // An answer (not the client's 2 s timeout) with Kinova's error for it.
    for function in [0x2_00b8, 0x50_0001] {
        let err = c.call::<_, Empty>(function, &Empty {}).unwrap_err();
        assert_eq!(
            error_of(err),
            (
                ErrorCode::ErrorProtocolClient as u8,
                SubErrorCode::UnsupportedMethod as u32
            )
        );
    }
}

fn reach_vertical() -> Action {
    Action {
        name: "vertical".into(),
        action_parameters: Some(ActionParameters::ReachJointAngles(ConstrainedJointAngles {
            joint_angles: Some(JointAngles {
                joint_angles: (0..6)
                    .map(|joint_identifier| JointAngle {
                        joint_identifier,
                        value: 0.0,
                    })
                    .collect(),
            }),
            constraint: None,
        })),
        ..Action::default()
    }
}

fn next_event(
    actions: &amps_lab::kortex::client::ActionSubscription,
    wanted: ActionEvent,
) -> ActionNotification {
    loop {
        let n = actions
            .recv_timeout(Duration::from_secs(5))
            .unwrap()
            .unwrap_or_else(|| panic!("no {wanted:?}"));
        if n.action_event() == wanted {
            return n;
        }
    }
}

#[test]
fn emergency_stop_aborts_and_holds_the_arm_in_fault_until_clear_faults() {
    let server = serve(ServerConfig::default());
    let c = logged_in(&server);
    let actions = c.subscribe_actions().unwrap();
    c.execute_action(&reach_vertical()).unwrap();
    next_event(&actions, ActionEvent::ActionStart);
    std::thread::sleep(Duration::from_millis(200));
    c.call::<_, Empty>(uid::APPLY_EMERGENCY_STOP, &Empty {})
        .unwrap();
    let abort = next_event(&actions, ActionEvent::ActionAbort);
    assert_eq!(abort.abort_details(), SubErrorCode::RobotInEmergencyStop);
    assert_eq!(c.get_arm_state().unwrap().active_state(), ArmState::InFault);
    let held = c.get_measured_joint_angles().unwrap();
    std::thread::sleep(Duration::from_millis(100));
    assert_eq!(
        c.get_measured_joint_angles().unwrap(),
        held,
        "the arm stays put"
    );
    let refused = c.execute_action(&reach_vertical()).unwrap_err();
    assert_eq!(
        error_of(refused).1,
        SubErrorCode::RobotInEmergencyStop as u32
    );
    let twist = TwistCommand {
        reference_frame: CartesianReferenceFrame::Base as i32,
        twist: Some(Twist {
            linear_x: 0.01,
            ..Twist::default()
        }),
        duration: 0,
    };
    let refused = c
        .call::<_, Empty>(uid::SEND_TWIST_COMMAND, &twist)
        .unwrap_err();
    assert_eq!(
        error_of(refused).1,
        SubErrorCode::RobotInEmergencyStop as u32
    );
    c.clear_faults().unwrap();
    assert_eq!(
        c.get_arm_state().unwrap().active_state(),
        ArmState::ServoingReady
    );
    c.execute_action(&reach_vertical()).unwrap();
    next_event(&actions, ActionEvent::ActionEnd);
}

#[test]
fn a_newer_action_or_stop_aborts_the_running_one_as_a_manual_stop() {
    let server = serve(ServerConfig::default());
    let c = logged_in(&server);
    let actions = c.subscribe_actions().unwrap();
    c.execute_action(&reach_vertical()).unwrap();
    let first = next_event(&actions, ActionEvent::ActionStart)
        .handle
        .unwrap();
    c.execute_action_from_reference(&ActionHandle {
        identifier: c
            .read_all_actions(ActionType::ReachJointAngles)
            .unwrap()
            .action_list
            .iter()
            .find(|a| a.name == "Home")
            .unwrap()
            .handle
            .unwrap()
            .identifier,
        ..ActionHandle::default()
    })
    .unwrap();
    let abort = next_event(&actions, ActionEvent::ActionAbort);
    assert_eq!(abort.handle.unwrap().identifier, first.identifier);
    assert_eq!(abort.abort_details(), SubErrorCode::ControlManualStop);
    // Home is near (the first move had barely begun) and may end before a stop reaches it:
    // stop a long move instead, started once Home's own start has been seen.
    next_event(&actions, ActionEvent::ActionStart);
    c.execute_action(&reach_vertical()).unwrap();
    let long = next_event(&actions, ActionEvent::ActionStart)
        .handle
        .unwrap();
    c.stop().unwrap();
    let abort = next_event(&actions, ActionEvent::ActionAbort);
    assert_eq!(abort.handle.unwrap().identifier, long.identifier);
    assert_eq!(abort.abort_details(), SubErrorCode::ControlManualStop);
    let unknown = c
        .execute_action_from_reference(&ActionHandle {
            identifier: 4242,
            ..ActionHandle::default()
        })
        .unwrap_err();
    assert_eq!(error_of(unknown).1, SubErrorCode::EntityNotFound as u32);
}

#[test]
fn the_servoing_mode_reads_back_as_set() {
    let server = serve(ServerConfig::default());
    let c = logged_in(&server);
    let mode = |c: &KortexClient| {
        c.call::<_, ServoingModeInformation>(uid::GET_SERVOING_MODE, &Empty {})
            .unwrap()
            .servoing_mode()
    };
    assert_eq!(mode(&c), ServoingMode::SingleLevelServoing);
    c.set_servoing_mode(ServoingMode::LowLevelServoing).unwrap();
    assert_eq!(mode(&c), ServoingMode::LowLevelServoing);
}

/// One request datagram, and the answer if one comes within `wait`.
fn udp_call(
    socket: &std::net::UdpSocket,
    function: u32,
    session: u16,
    message: u16,
    payload: Vec<u8>,
    wait: Duration,
) -> Option<Packet> {
    let mut h = HeaderFields::new(FrameType::Request, function);
    h.session_id = session;
    h.message_id = message;
    socket
        .send(&Packet::new(h, payload).encode_frame())
        .unwrap();
    socket.set_read_timeout(Some(wait)).unwrap();
    let mut buf = vec![0u8; 65507];
    let n = socket.recv(&mut buf).ok()?;
    Some(Packet::decode_frame(&buf[..n]).unwrap())
}

#[test]
fn the_real_time_port_serves_base_cyclic_over_udp_after_a_session() {
    let server = serve(ServerConfig {
        udp: Some("127.0.0.1:0".parse().unwrap()),
        ..ServerConfig::default()
    });
    let socket = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    socket.connect(server.udp_addr().unwrap()).unwrap();
    let short = Duration::from_millis(300);
    assert!(
        udp_call(&socket, uid::REFRESH_FEEDBACK, 0, 1, Vec::new(), short).is_none(),
        "nothing is answered before CreateSession"
    );
    let created = udp_login(&socket, 2, short).expect("CreateSession is answered");
    assert_eq!(created.header.error_code, 0);
    assert_eq!(created.header.message_id, 2);
    let session = created.header.session_id;
    assert_ne!(session, 0);
    let reply = udp_call(
        &socket,
        uid::REFRESH_FEEDBACK,
        session,
        3,
        Vec::new(),
        short,
    )
    .expect("RefreshFeedback is answered");
    let feedback = Feedback::decode(&reply.payload[..]).unwrap();
    assert_eq!(feedback.actuators.len(), 6);
    assert_eq!(
        feedback.base.unwrap().active_state(),
        ArmState::ServoingReady
    );
    let refresh = udp_call(&socket, uid::REFRESH, session, 4, Vec::new(), short)
        .expect("Refresh is answered");
    assert_eq!(refresh.header.message_id, 4);
}

/// CreateSession as admin over UDP, and its answer if one comes within `wait`.
fn udp_login(socket: &std::net::UdpSocket, message: u16, wait: Duration) -> Option<Packet> {
    let info = CreateSessionInfo {
        username: "admin".into(),
        session_inactivity_timeout: 10000,
        password: "admin".into(),
        connection_inactivity_timeout: 2000,
    };
    udp_call(
        socket,
        uid::CREATE_SESSION,
        0,
        message,
        info.encode_to_vec(),
        wait,
    )
}

/// A UDP peer logged in on the real-time port: its socket and session id.
fn udp_peer(server: &Gen3Server) -> (std::net::UdpSocket, u16) {
    let socket = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    socket.connect(server.udp_addr().unwrap()).unwrap();
    let created = udp_login(&socket, 1, Duration::from_secs(2)).expect("CreateSession is answered");
    assert_eq!(created.header.error_code, 0);
    (socket, created.header.session_id)
}

/// Each peer of the real-time port keeps its own session, whichever of the port's sockets its
/// datagrams come in on, and a peer's answers come from the port it called.
#[test]
fn peers_of_the_real_time_port_each_keep_their_own_session() {
    let server = serve(ServerConfig {
        udp: Some("127.0.0.1:0".parse().unwrap()),
        ..ServerConfig::default()
    });
    let (a, session_a) = udp_peer(&server);
    let (b, session_b) = udp_peer(&server);
    assert_ne!(session_a, session_b);
    let wait = Duration::from_secs(2);
    for message in 2..40u16 {
        for (socket, session) in [(&a, session_a), (&b, session_b)] {
            let reply = udp_call(
                socket,
                uid::REFRESH_FEEDBACK,
                session,
                message,
                Vec::new(),
                wait,
            )
            .expect("each call is answered");
            assert_eq!(reply.header.session_id, session);
            assert_eq!(reply.header.message_id, message);
            assert_eq!(reply.header.error_code, 0);
        }
    }
}

/// A second simulated robot on a real-time port the first holds is refused, as a plain bind is.
#[test]
fn a_real_time_port_in_use_by_another_server_is_refused() {
    let first = serve(ServerConfig {
        udp: Some("127.0.0.1:0".parse().unwrap()),
        ..ServerConfig::default()
    });
    let taken = first.udp_addr().unwrap();
    let second = Gen3Server::bind(
        "127.0.0.1:0",
        ServerConfig {
            udp: Some(taken),
            ..ServerConfig::default()
        },
    );
    let err = second.expect_err("the port is taken");
    assert_eq!(err.kind(), std::io::ErrorKind::AddrInUse, "{err}");
    assert!(std::net::UdpSocket::bind(taken).is_err());
}

/// On Linux the thread answering the real-time port moves to the CPU the caller's datagrams
/// come in on (where the caller waits for the answer), so an answer needs no other CPU woken.
#[cfg(target_os = "linux")]
#[test]
fn the_real_time_port_answers_on_the_callers_cpu() {
    use rustix::thread::{CpuSet, sched_getaffinity, sched_setaffinity};
    let allowed = |tid: &str| -> String {
        let status = std::fs::read_to_string(format!("/proc/self/task/{tid}/status")).unwrap();
        status
            .lines()
            .find_map(|l| l.strip_prefix("Cpus_allowed_list:"))
            .unwrap()
            .trim()
            .to_owned()
    };
    let answering = || -> Vec<String> {
        let mut tids: Vec<String> = std::fs::read_dir("/proc/self/task")
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .filter(|tid| {
                std::fs::read_to_string(format!("/proc/self/task/{tid}/comm"))
                    .is_ok_and(|c| c.trim() == "gen3-udp")
            })
            .collect();
        tids.sort();
        tids
    };
    let before = answering();
    let mine = sched_getaffinity(None).unwrap();
    let cpus: Vec<usize> = (0..CpuSet::MAX_CPU).filter(|&c| mine.is_set(c)).collect();
    let server = serve(ServerConfig {
        udp: Some("127.0.0.1:0".parse().unwrap()),
        ..ServerConfig::default()
    });
    // Named by the thread itself once it runs: looked for after it has answered.
    let (socket, session) = udp_peer(&server);
    let ours: Vec<String> = answering()
        .into_iter()
        .filter(|t| !before.contains(t))
        .collect();
    for (message, &cpu) in (2u16..).zip(cpus.iter().take(2)) {
        let mut only = CpuSet::new();
        only.set(cpu);
        sched_setaffinity(None, &only).unwrap();
        for m in 0..3 {
            udp_call(
                &socket,
                uid::REFRESH_FEEDBACK,
                session,
                message * 10 + m,
                Vec::new(),
                Duration::from_secs(2),
            )
            .expect("answered");
        }
        assert!(
            ours.iter().any(|tid| allowed(tid) == cpu.to_string()),
            "the answering thread follows the caller to CPU {cpu}: {:?}",
            ours.iter().map(|t| allowed(t)).collect::<Vec<_>>()
        );
    }
    sched_setaffinity(None, &mine).unwrap();
}

#[test]
fn a_stepped_server_moves_its_arm_only_by_the_time_it_is_given() {
    let server = serve(ServerConfig {
        clock: PlantClock::Stepped,
        ..ServerConfig::default()
    });
    let base = logged_in(&server);
    base.set_servoing_mode(ServoingMode::SingleLevelServoing)
        .unwrap();
    let start = base.get_measured_joint_angles().unwrap().joint_angles[0].value;
    // Joint 1 at `value` °/s, the other five held.
    let speeds = |value: f32| JointSpeeds {
        joint_speeds: (0..6u32)
            .map(|joint_identifier| JointSpeed {
                joint_identifier,
                value: if joint_identifier == 0 { value } else { 0.0 },
                duration: 0,
            })
            .collect(),
        duration: 0,
    };
    base.call::<_, Empty>(uid::SEND_JOINT_SPEEDS_COMMAND, &speeds(10.0))
        .unwrap();
    // However long the client takes, nothing moves until the owner advances the clock.
    let still = base.get_measured_joint_angles().unwrap().joint_angles[0].value;
    assert_eq!(still, start);
    server.advance(Duration::from_millis(1500)).unwrap();
    let moved = base.get_measured_joint_angles().unwrap().joint_angles[0].value;
    let turned = (moved - start).rem_euclid(360.0);
    assert!(
        (turned - 15.0).abs() < 1e-3,
        "10°/s for 1.5 s turned {turned}°"
    );
    base.call::<_, Empty>(uid::SEND_JOINT_SPEEDS_COMMAND, &speeds(0.0))
        .unwrap();
}

#[test]
fn a_wall_clock_server_refuses_to_be_stepped() {
    let server = serve(ServerConfig::default());
    let e = server.advance(Duration::from_millis(10)).unwrap_err();
    assert!(e.to_string().contains("wall clock"), "{e}");
}
