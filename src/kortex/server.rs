//! The simulated Gen3 served over the Kortex protocol, so the client is tested end to end and
//! other Kortex programs can practise without hardware (`amps-lab gen3-serve`).
//!
//! One thread accepts connections (at most [`ServerConfig::max_connections`]), one thread per
//! connection reads requests and answers them, and one ticker thread advances the simulated arm
//! in real time and sends action notifications. It follows the wire facts of gen3.md §3: empty
//! payloads, omitted zero fields, the session id in every response, nothing but CreateSession
//! answered without a session, and both inactivity timeouts.

use super::client::Credentials;
use super::frame::{FrameDecoder, FrameError, FrameType, HeaderFields, Packet};
use super::messages::{
    Action, ActionEvent, ActionHandle, ActionList, ActionNotification, ActionParameters,
    ActionType, ActuatorFeedback, ArmState, ArmStateInformation, BaseFeedback,
    ConstrainedJointAngles, CreateSessionInfo, Error as ErrorPayload, ErrorCode, Feedback, Finger,
    Gripper, GripperCommand, GripperMode, JointAngle, JointAngles, NotificationHandle,
    RequestedActionType, ServoingModeInformation, SubErrorCode,
};
use super::uid;
use crate::arm::calibration::Calibration;
use crate::arm::kinematics;
use crate::arm::sim::{self, SimArm, SimConfig};
use crate::arm::{Arm, Progress};
use prost::Message;
use std::collections::BTreeMap;
use std::io::{self, Read, Write};
use std::net::{Shutdown, SocketAddr, TcpListener, TcpStream, ToSocketAddrs};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::thread::{self, JoinHandle};
use std::time::{Duration, Instant};

/// `ActionNotification.abort_details` for a motion stopped by Stop, a newer action or a lost
/// connection.
const ABORT_STOPPED: SubErrorCode = SubErrorCode::ControlManualStop;
/// `ActionNotification.abort_details` for a motion the arm itself gave up on.
const ABORT_FAULT: SubErrorCode = SubErrorCode::RobotInFault;
/// The identifier of the stored `Home` action.
const HOME_ACTION_ID: u32 = 1;
/// How often the ticker advances the simulated arm.
const TICK: Duration = Duration::from_millis(5);
/// How often a connection thread wakes to check its timers and the shutdown flag.
const READ_POLL: Duration = Duration::from_millis(20);

/// `amps-lab gen3-serve`: the simulated Gen3 over Kortex.
#[derive(Debug, clap::Args)]
pub struct ServeArgs {
    /// Address to listen on. Loopback by default; anything else exposes the robot to the network.
    #[arg(long, default_value = "127.0.0.1:10000")]
    pub listen: SocketAddr,
    /// The user name clients must log in with.
    #[arg(long, default_value = "admin")]
    pub user: String,
    /// The password clients must log in with.
    #[arg(
        long,
        env = "KORTEX_SERVE_PASSWORD",
        default_value = "admin",
        hide_env_values = true
    )]
    pub password: String,
    /// Most simultaneous connections.
    #[arg(long, default_value_t = 8)]
    pub max_connections: usize,
    /// Simulated seconds per real second (rehearsals and tests run faster than a real arm).
    #[arg(long, default_value_t = 1.0)]
    pub speed: f64,
    /// The grid the simulated table is laid out for.
    #[arg(long, default_value_t = 7)]
    pub grid: u16,
    /// Cell length on the table, metres.
    #[arg(long, default_value_t = 0.03)]
    pub cell_length: f64,
}

/// Serves until SIGINT or SIGTERM.
pub fn run(args: ServeArgs) -> anyhow::Result<()> {
    let calibration =
        crate::arm::calibration::Calibration::centred_with(args.grid, args.cell_length, 0.05)
            .map_err(|e| crate::cmd::UsageError::new(format!("--grid/--cell-length: {e}")))?;
    let mut sim = SimConfig::new(calibration);
    if !(args.speed.is_finite() && args.speed > 0.0) {
        return Err(crate::cmd::UsageError::new(format!(
            "--speed {} must be a positive number",
            args.speed
        ))
        .into());
    }
    sim.speed = args.speed;
    let config = ServerConfig {
        credentials: Credentials::new(args.user, args.password),
        max_connections: args.max_connections,
        sim: Some(sim),
        ..ServerConfig::default()
    };
    let server = Gen3Server::bind(args.listen, config)?;
    let stop = Arc::new(AtomicBool::new(false));
    signal_hook::flag::register(signal_hook::consts::SIGINT, Arc::clone(&stop))?;
    signal_hook::flag::register(signal_hook::consts::SIGTERM, Arc::clone(&stop))?;
    eprintln!("simulated Gen3 serving Kortex on {}", server.local_addr());
    while !stop.load(Ordering::Relaxed) {
        thread::sleep(Duration::from_millis(50));
    }
    server.shutdown();
    Ok(())
}

/// How the simulated robot behaves.
#[derive(Debug, Clone)]
pub struct ServerConfig {
    pub credentials: Credentials,
    pub max_connections: usize,
    /// Never send action notifications (a robot whose completion reports get lost), for
    /// testing the client's timeouts.
    pub swallow_notifications: bool,
    /// The simulated arm; `None` is the default 7×7 placement.
    pub sim: Option<SimConfig>,
}

impl Default for ServerConfig {
    fn default() -> Self {
        ServerConfig {
            credentials: Credentials::new("admin", "admin"),
            max_connections: 8,
            swallow_notifications: false,
            sim: None,
        }
    }
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// A connection's write half, shared with the ticker for notifications.
#[derive(Debug)]
struct Conn {
    stream: Mutex<TcpStream>,
}

impl Conn {
    fn send(&self, packet: &Packet) -> io::Result<()> {
        lock(&self.stream).write_all(&packet.encode())
    }
}

/// The motion the robot is executing, and who asked for it.
#[derive(Debug, Clone, Copy)]
struct Running {
    handle: ActionHandle,
    session: u16,
}

#[derive(Debug)]
struct Subscription {
    conn: Arc<Conn>,
    session: u16,
}

/// Everything behind the robot lock.
#[derive(Debug)]
struct Robot {
    plant: Plant,
    running: Option<Running>,
    next_action_id: u32,
    next_session: u16,
    next_subscription: u32,
    subscriptions: BTreeMap<u32, Subscription>,
    executed: Vec<Action>,
}

impl Robot {
    /// Aborts the running motion (if `session` is given, only that session's).
    fn abort(&mut self, session: Option<u16>) -> Vec<(Arc<Conn>, Packet)> {
        match self.running {
            Some(r) if session.is_none_or(|s| s == r.session) => {
                self.running = None;
                self.plant.stop();
                self.notify(ActionEvent::ActionAbort, r.handle, ABORT_STOPPED)
            }
            _ => Vec::new(),
        }
    }

    /// Notification frames for every subscriber (sent after the lock is released).
    fn notify(
        &self,
        event: ActionEvent,
        handle: ActionHandle,
        abort_details: SubErrorCode,
    ) -> Vec<(Arc<Conn>, Packet)> {
        let payload = ActionNotification {
            action_event: event as i32,
            handle: Some(handle),
            abort_details: abort_details as i32,
        }
        .encode_to_vec();
        self.subscriptions
            .iter()
            .map(|(id, sub)| {
                let mut h =
                    HeaderFields::new(FrameType::Notification, uid::ON_NOTIFICATION_ACTION_TOPIC);
                h.session_id = sub.session;
                #[allow(clippy::cast_possible_truncation)] // the wire carries the low 16 bits
                {
                    h.message_id = *id as u16;
                }
                (Arc::clone(&sub.conn), Packet::new(h, payload.clone()))
            })
            .collect()
    }
}

#[derive(Debug)]
struct Shared {
    config: ServerConfig,
    robot: Mutex<Robot>,
    shutdown: AtomicBool,
    connections: AtomicUsize,
}

impl Shared {
    fn deliver(&self, notes: Vec<(Arc<Conn>, Packet)>) {
        if self.config.swallow_notifications {
            return;
        }
        for (conn, packet) in notes {
            // A subscriber that cannot take it has a dead connection; its reader cleans up.
            let _ = conn.send(&packet);
        }
    }
}

/// A running simulated Gen3. Dropping it without [`Gen3Server::shutdown`] leaves it serving
/// until the process ends.
#[derive(Debug)]
pub struct Gen3Server {
    shared: Arc<Shared>,
    local_addr: SocketAddr,
    threads: Vec<JoinHandle<()>>,
}

impl Gen3Server {
    /// Starts serving on `addr` (port 0 picks a free port; see [`Gen3Server::local_addr`]).
    pub fn bind(addr: impl ToSocketAddrs, config: ServerConfig) -> io::Result<Gen3Server> {
        let sim_config = match &config.sim {
            Some(c) => c.clone(),
            None => SimConfig::new(Calibration::centred(7).map_err(io::Error::other)?),
        };
        let plant = Plant {
            sim: SimArm::new(sim_config).map_err(io::Error::other)?,
        };
        let listener = TcpListener::bind(addr)?;
        listener.set_nonblocking(true)?;
        let local_addr = listener.local_addr()?;
        let shared = Arc::new(Shared {
            config,
            robot: Mutex::new(Robot {
                plant,
                running: None,
                next_action_id: 1000,
                next_session: 1,
                next_subscription: 1,
                subscriptions: BTreeMap::new(),
                executed: Vec::new(),
            }),
            shutdown: AtomicBool::new(false),
            connections: AtomicUsize::new(0),
        });
        let accept = {
            let shared = Arc::clone(&shared);
            thread::Builder::new()
                .name("gen3-accept".into())
                .spawn(move || accept_loop(&shared, &listener))?
        };
        let ticker = {
            let shared = Arc::clone(&shared);
            thread::Builder::new()
                .name("gen3-ticker".into())
                .spawn(move || tick_loop(&shared))?
        };
        Ok(Gen3Server {
            shared,
            local_addr,
            threads: vec![accept, ticker],
        })
    }

    pub fn local_addr(&self) -> SocketAddr {
        self.local_addr
    }

    /// Every action the robot started, in order (for checking that nothing was sent twice).
    pub fn executed_actions(&self) -> Vec<Action> {
        lock(&self.shared.robot).executed.clone()
    }

    /// Open connections (each has a thread; a thread that died without cleaning up would leak
    /// one here).
    pub fn connections(&self) -> usize {
        self.shared.connections.load(Ordering::Relaxed)
    }

    /// Whether the simulated arm is executing a motion.
    pub fn is_moving(&self) -> bool {
        lock(&self.shared.robot).running.is_some()
    }

    /// Stops serving: closes every connection (motions stop) and joins the threads.
    pub fn shutdown(mut self) {
        self.shared.shutdown.store(true, Ordering::Relaxed);
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
        while self.shared.connections.load(Ordering::Relaxed) > 0 {
            thread::sleep(Duration::from_millis(2));
        }
    }
}

fn accept_loop(shared: &Arc<Shared>, listener: &TcpListener) {
    while !shared.shutdown.load(Ordering::Relaxed) {
        match listener.accept() {
            Ok((stream, peer)) => {
                if shared.connections.load(Ordering::Relaxed) >= shared.config.max_connections {
                    tracing::warn!(%peer, "connection refused: too many connections");
                    let _ = stream.shutdown(Shutdown::Both);
                    continue;
                }
                shared.connections.fetch_add(1, Ordering::Relaxed);
                let shared2 = Arc::clone(shared);
                let spawned = thread::Builder::new()
                    .name("gen3-conn".into())
                    .spawn(move || {
                        if let Err(e) = serve_connection(&shared2, stream) {
                            tracing::debug!(%peer, "connection ended: {e}");
                        }
                        shared2.connections.fetch_sub(1, Ordering::Relaxed);
                    });
                if spawned.is_err() {
                    shared.connections.fetch_sub(1, Ordering::Relaxed);
                }
            }
            Err(e) if e.kind() == io::ErrorKind::WouldBlock => {
                thread::sleep(Duration::from_millis(5))
            }
            Err(e) => {
                tracing::warn!("accept failed: {e}");
                thread::sleep(Duration::from_millis(50));
            }
        }
    }
}

fn tick_loop(shared: &Shared) {
    let mut last = Instant::now();
    while !shared.shutdown.load(Ordering::Relaxed) {
        thread::sleep(TICK);
        let now = Instant::now();
        let dt = now - last;
        last = now;
        let notes = {
            let mut robot = lock(&shared.robot);
            let ended = robot.plant.advance(dt);
            match (robot.running, ended) {
                (Some(r), Some(Ok(()))) => {
                    robot.running = None;
                    robot.notify(ActionEvent::ActionEnd, r.handle, SubErrorCode::SubErrorNone)
                }
                (Some(r), Some(Err(reason))) => {
                    tracing::info!("action {} aborted: {reason}", r.handle.identifier);
                    robot.running = None;
                    robot.notify(ActionEvent::ActionAbort, r.handle, ABORT_FAULT)
                }
                _ => Vec::new(),
            }
        };
        shared.deliver(notes);
    }
}

/// One connection's session, if it has one.
#[derive(Debug)]
struct Session {
    id: u16,
    session_timeout: Duration,
    connection_timeout: Duration,
    /// The connection timer expired and the session's motions were stopped.
    connection_expired: bool,
}

fn serve_connection(shared: &Shared, stream: TcpStream) -> io::Result<()> {
    stream.set_nodelay(true)?;
    stream.set_read_timeout(Some(READ_POLL))?;
    stream.set_write_timeout(Some(Duration::from_secs(2)))?;
    let conn = Arc::new(Conn {
        stream: Mutex::new(stream.try_clone()?),
    });
    let mut reader = stream;
    let mut session: Option<Session> = None;
    let mut decoder = FrameDecoder::new();
    let mut buf = vec![0u8; 16 * 1024];
    let mut last_heard = Instant::now();
    let result = loop {
        if shared.shutdown.load(Ordering::Relaxed) {
            break Ok(());
        }
        match reader.read(&mut buf) {
            Ok(0) => break Ok(()),
            Ok(n) => {
                last_heard = Instant::now();
                if let Some(s) = &mut session {
                    s.connection_expired = false;
                }
                let mut replies = Vec::new();
                let fed = decoder.feed(&buf[..n], |frame| match frame {
                    Ok(p) => replies.push(p),
                    Err(e) => tracing::debug!("undecodable frame dropped: {e}"),
                });
                for request in replies {
                    // Notifications a request causes go out after its response, as the robot does.
                    let mut later = Vec::new();
                    if let Some(reply) = handle(shared, &conn, &mut session, &request, &mut later) {
                        conn.send(&reply)?;
                    }
                    shared.deliver(later);
                }
                match fed {
                    Ok(()) => {}
                    Err(e @ FrameError::BadMagic(_)) => tracing::debug!("{e}; buffer dropped"),
                    Err(e @ FrameError::TooLong(_)) => {
                        break Err(io::Error::new(io::ErrorKind::InvalidData, e));
                    }
                }
            }
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut
                ) => {}
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => break Err(e),
        }
        if let Some(s) = &mut session {
            let quiet = last_heard.elapsed();
            if quiet > s.session_timeout {
                tracing::info!(session = s.id, "session closed after {quiet:?} of silence");
                break Ok(());
            }
            if quiet > s.connection_timeout && !s.connection_expired {
                tracing::info!(
                    session = s.id,
                    "connection silent for {quiet:?}: motions stopped"
                );
                s.connection_expired = true;
                let notes = lock(&shared.robot).abort(Some(s.id));
                shared.deliver(notes);
            }
        }
    };
    if let Some(s) = session {
        let notes = end_session(shared, &s);
        shared.deliver(notes);
    }
    let _ = reader.shutdown(Shutdown::Both);
    result
}

/// A closed or dropped session's motions stop and its subscriptions go; returns the
/// notifications to deliver.
fn end_session(shared: &Shared, s: &Session) -> Vec<(Arc<Conn>, Packet)> {
    let mut robot = lock(&shared.robot);
    let notes = robot.abort(Some(s.id));
    robot.subscriptions.retain(|_, sub| sub.session != s.id);
    notes
}

fn response(request: &HeaderFields, session: u16, payload: Vec<u8>) -> Packet {
    let mut h = HeaderFields::new(FrameType::Response, request.function_uid);
    h.message_id = request.message_id;
    h.session_id = session;
    Packet::new(h, payload)
}

fn error_response(
    request: &HeaderFields,
    session: u16,
    code: ErrorCode,
    sub_code: SubErrorCode,
    text: &str,
) -> Packet {
    let mut p = response(
        request,
        session,
        ErrorPayload {
            error_code: code as i32,
            error_sub_code: u32::from(sub_code.header_bits()),
            error_sub_string: text.to_owned(),
        }
        .encode_to_vec(),
    );
    p.header.error_code = code.header_bits();
    p.header.error_sub_code = sub_code.header_bits();
    p
}

/// The answer to one frame, if it gets one.
fn handle(
    shared: &Shared,
    conn: &Arc<Conn>,
    session: &mut Option<Session>,
    request: &Packet,
    later: &mut Vec<(Arc<Conn>, Packet)>,
) -> Option<Packet> {
    let h = &request.header;
    if h.frame_type != FrameType::Request {
        return None;
    }
    if h.function_uid == uid::CREATE_SESSION {
        return Some(create_session(shared, session, request, later));
    }
    // Without a session the robot answers nothing else.
    let sid = session.as_ref()?.id;
    let decode_error = |e: prost::DecodeError| {
        error_response(
            h,
            sid,
            ErrorCode::ErrorProtocolClient,
            SubErrorCode::PayloadDecodingErr,
            &e.to_string(),
        )
    };
    let ok = |payload: Vec<u8>| Some(response(h, sid, payload));
    let payload = &request.payload[..];
    match h.function_uid {
        uid::KEEP_ALIVE => ok(Vec::new()),
        uid::CLOSE_SESSION => {
            if let Some(s) = session.take() {
                later.extend(end_session(shared, &s));
            }
            ok(Vec::new())
        }
        uid::SET_SERVOING_MODE => match ServoingModeInformation::decode(payload) {
            Ok(_) => ok(Vec::new()),
            Err(e) => Some(decode_error(e)),
        },
        uid::READ_ALL_ACTIONS => match RequestedActionType::decode(payload) {
            Ok(req) => {
                let wanted = req.action_type == ActionType::ReachJointAngles as i32
                    || req.action_type == ActionType::UnspecifiedAction as i32;
                let list = ActionList {
                    action_list: if wanted {
                        vec![home_action()]
                    } else {
                        Vec::new()
                    },
                };
                ok(list.encode_to_vec())
            }
            Err(e) => Some(decode_error(e)),
        },
        uid::EXECUTE_ACTION_FROM_REFERENCE => match ActionHandle::decode(payload) {
            Ok(handle) if handle.identifier == HOME_ACTION_ID => {
                start(shared, h, sid, home_action(), later)
            }
            Ok(handle) => Some(error_response(
                h,
                sid,
                ErrorCode::ErrorDevice,
                SubErrorCode::InvalidParam,
                &format!("no stored action {}", handle.identifier),
            )),
            Err(e) => Some(decode_error(e)),
        },
        uid::EXECUTE_ACTION => match Action::decode(payload) {
            Ok(action) => start(shared, h, sid, action, later),
            Err(e) => Some(decode_error(e)),
        },
        uid::STOP => {
            later.extend(lock(&shared.robot).abort(None));
            ok(Vec::new())
        }
        uid::SEND_GRIPPER_COMMAND => match GripperCommand::decode(payload) {
            Ok(cmd) => {
                let mut robot = lock(&shared.robot);
                let result = match gripper_target(&cmd) {
                    // The simulated arm does one thing at a time: no gripper during an action.
                    Some(_) if robot.running.is_some() => Err("an action is running".to_owned()),
                    Some(target) => robot.plant.reach_gripper(target),
                    None => Err("need one finger in position mode".to_owned()),
                };
                match result {
                    Ok(()) => ok(Vec::new()),
                    Err(why) => Some(error_response(
                        h,
                        sid,
                        ErrorCode::ErrorDevice,
                        SubErrorCode::InvalidParam,
                        &why,
                    )),
                }
            }
            Err(e) => Some(decode_error(e)),
        },
        uid::GET_MEASURED_GRIPPER_MOVEMENT => {
            #[allow(clippy::cast_possible_truncation)] // a 0…1 fraction
            let value = lock(&shared.robot).plant.gripper() as f32;
            let g = Gripper {
                finger: vec![Finger {
                    finger_identifier: 1,
                    value,
                }],
            };
            ok(g.encode_to_vec())
        }
        uid::GET_MEASURED_JOINT_ANGLES => {
            ok(joint_angles(&lock(&shared.robot).plant).encode_to_vec())
        }
        uid::GET_MEASURED_CARTESIAN_POSE => {
            ok(super::messages::Pose::from(&lock(&shared.robot).plant.tool_pose()).encode_to_vec())
        }
        uid::ON_NOTIFICATION_ACTION_TOPIC => {
            let mut robot = lock(&shared.robot);
            let id = robot.next_subscription;
            // Handles travel in 16 bits; skip 0 so that no handle looks unset.
            robot.next_subscription = (id % 0xFFFF) + 1;
            robot.subscriptions.insert(
                id,
                Subscription {
                    conn: Arc::clone(conn),
                    session: sid,
                },
            );
            ok(NotificationHandle { identifier: id }.encode_to_vec())
        }
        uid::UNSUBSCRIBE => match NotificationHandle::decode(payload) {
            Ok(handle) => {
                let mut robot = lock(&shared.robot);
                if robot
                    .subscriptions
                    .get(&handle.identifier)
                    .is_some_and(|s| s.session == sid)
                {
                    robot.subscriptions.remove(&handle.identifier);
                }
                ok(Vec::new())
            }
            Err(e) => Some(decode_error(e)),
        },
        uid::REFRESH_FEEDBACK => ok(feedback(&lock(&shared.robot)).encode_to_vec()),
        uid::GET_ARM_STATE => {
            let robot = lock(&shared.robot);
            ok(ArmStateInformation {
                active_state: arm_state(&robot) as i32,
            }
            .encode_to_vec())
        }
        uid::CLEAR_FAULTS => match lock(&shared.robot).plant.sim.clear_faults() {
            Ok(()) => ok(Vec::new()),
            Err(e) => Some(error_response(
                h,
                sid,
                ErrorCode::ErrorDevice,
                SubErrorCode::InvalidParam,
                &e.to_string(),
            )),
        },
        other => Some(error_response(
            h,
            sid,
            ErrorCode::ErrorProtocolClient,
            SubErrorCode::UnsupportedMethod,
            &format!("function {other:#x} is not simulated"),
        )),
    }
}

fn create_session(
    shared: &Shared,
    session: &mut Option<Session>,
    request: &Packet,
    later: &mut Vec<(Arc<Conn>, Packet)>,
) -> Packet {
    let h = &request.header;
    let current = session.as_ref().map_or(0, |s| s.id);
    let info = match CreateSessionInfo::decode(&request.payload[..]) {
        Ok(info) => info,
        Err(e) => {
            return error_response(
                h,
                current,
                ErrorCode::ErrorProtocolClient,
                SubErrorCode::PayloadDecodingErr,
                &e.to_string(),
            );
        }
    };
    let expected = &shared.config.credentials;
    if info.username != expected.username || info.password != expected.password() {
        return error_response(
            h,
            current,
            ErrorCode::ErrorDevice,
            SubErrorCode::InvalidPassword,
            "wrong user name or password",
        );
    }
    if let Some(old) = session.take() {
        later.extend(end_session(shared, &old));
    }
    let id = {
        let mut robot = lock(&shared.robot);
        let id = robot.next_session;
        robot.next_session = robot.next_session.checked_add(1).unwrap_or(1);
        id
    };
    // A zero timeout means "never" for the session and Kinova's default for the connection.
    let ms =
        |v: u32, default: u64| Duration::from_millis(if v == 0 { default } else { u64::from(v) });
    *session = Some(Session {
        id,
        session_timeout: ms(info.session_inactivity_timeout, u64::MAX / 4),
        connection_timeout: ms(info.connection_inactivity_timeout, 2000),
        connection_expired: false,
    });
    response(h, id, Vec::new())
}

/// Starts `action`, aborting whatever ran before; answers the request.
fn start(
    shared: &Shared,
    h: &HeaderFields,
    sid: u16,
    action: Action,
    later: &mut Vec<(Arc<Conn>, Packet)>,
) -> Option<Packet> {
    let mut robot = lock(&shared.robot);
    let (action_type, started) = match &action.action_parameters {
        Some(ActionParameters::ReachPose(cp)) => {
            (ActionType::ReachPose, robot.plant.reach_pose(cp))
        }
        Some(ActionParameters::ReachJointAngles(cj)) => (
            ActionType::ReachJointAngles,
            robot.plant.reach_joints(&joint_targets(cj)),
        ),
        Some(ActionParameters::SendGripperCommand(cmd)) => match gripper_target(cmd) {
            Some(t) => (ActionType::SendGripperCommand, robot.plant.reach_gripper(t)),
            None => (
                ActionType::SendGripperCommand,
                Err("need one finger in position mode".into()),
            ),
        },
        Some(ActionParameters::StopAction(_)) => {
            later.extend(robot.abort(None));
            return Some(response(h, sid, Vec::new()));
        }
        None => (
            ActionType::UnspecifiedAction,
            Err("the action has no parameters".into()),
        ),
    };
    if let Err(why) = started {
        return Some(error_response(
            h,
            sid,
            ErrorCode::ErrorDevice,
            SubErrorCode::InvalidParam,
            &why,
        ));
    }
    // The new target is set; what ran before is reported aborted (the plant keeps the new one).
    if let Some(previous) = robot.running.take() {
        later.extend(robot.notify(ActionEvent::ActionAbort, previous.handle, ABORT_STOPPED));
    }
    let identifier = match action.handle {
        Some(handle) if handle.identifier != 0 => handle.identifier,
        _ => {
            robot.next_action_id = robot.next_action_id.wrapping_add(1);
            robot.next_action_id
        }
    };
    let handle = ActionHandle {
        identifier,
        action_type: action_type as i32,
        permission: 0,
    };
    robot.running = Some(Running {
        handle,
        session: sid,
    });
    robot.executed.push(action);
    later.extend(robot.notify(ActionEvent::ActionStart, handle, SubErrorCode::SubErrorNone));
    Some(response(h, sid, Vec::new()))
}

/// The stored `Home` action (gen3.md §1: Home joint angles, in Kortex degrees).
fn home_action() -> Action {
    let joints = crate::arm::kinematics::HOME.map(crate::arm::kinematics::to_kortex_deg);
    Action {
        handle: Some(ActionHandle {
            identifier: HOME_ACTION_ID,
            action_type: ActionType::ReachJointAngles as i32,
            permission: 7,
        }),
        name: "Home".into(),
        application_data: String::new(),
        action_parameters: Some(ActionParameters::ReachJointAngles(ConstrainedJointAngles {
            joint_angles: Some(to_joint_angles(&joints)),
            constraint: None,
        })),
    }
}

#[allow(clippy::cast_possible_truncation)] // the wire carries f32 degrees
fn to_joint_angles(deg: &[f64; 6]) -> JointAngles {
    JointAngles {
        joint_angles: (0u32..)
            .zip(deg)
            .map(|(i, v)| JointAngle {
                joint_identifier: i,
                value: *v as f32,
            })
            .collect(),
    }
}

/// Target angles in degrees by joint identifier (0…5); joints not named keep NaN, which the
/// plant rejects.
fn joint_targets(cj: &ConstrainedJointAngles) -> [f64; 6] {
    let mut out = [f64::NAN; 6];
    for ja in cj.joint_angles.iter().flat_map(|j| &j.joint_angles) {
        if let Some(slot) = usize::try_from(ja.joint_identifier)
            .ok()
            .and_then(|i| out.get_mut(i))
        {
            *slot = f64::from(ja.value);
        }
    }
    out
}

/// The closure a position-mode command with one finger asks for, clamped to 0…1.
fn gripper_target(cmd: &GripperCommand) -> Option<f64> {
    if cmd.mode != GripperMode::GripperPosition as i32 {
        return None;
    }
    let finger = cmd.gripper.as_ref()?.finger.first()?;
    let v = f64::from(finger.value);
    v.is_finite().then(|| v.clamp(0.0, 1.0))
}

fn joint_angles(plant: &Plant) -> JointAngles {
    to_joint_angles(&plant.joints_deg())
}

fn arm_state(robot: &Robot) -> ArmState {
    if robot.plant.sim.fault().is_some() {
        ArmState::InFault
    } else {
        ArmState::ServoingReady
    }
}

#[allow(clippy::cast_possible_truncation)] // the wire carries f32
fn feedback(robot: &Robot) -> Feedback {
    let pose = super::messages::Pose::from(&robot.plant.tool_pose());
    let velocities = robot.plant.joint_velocities_deg();
    Feedback {
        frame_id: 0,
        base: Some(BaseFeedback {
            active_state: arm_state(robot) as i32,
            tool_pose_x: pose.x,
            tool_pose_y: pose.y,
            tool_pose_z: pose.z,
            tool_pose_theta_x: pose.theta_x,
            tool_pose_theta_y: pose.theta_y,
            tool_pose_theta_z: pose.theta_z,
        }),
        actuators: robot
            .plant
            .joints_deg()
            .iter()
            .zip(velocities)
            .map(|(p, v)| ActuatorFeedback {
                position: *p as f32,
                velocity: v as f32,
            })
            .collect(),
    }
}

/// The simulated arm as the robot drives it: a new action replaces the running one, as on
/// the real Gen3.
#[derive(Debug)]
struct Plant {
    sim: SimArm,
}

impl Plant {
    fn preempt(&mut self) {
        if self.sim.is_busy() {
            self.sim.stop();
        }
    }

    fn stop(&mut self) {
        self.preempt();
    }

    /// Advances by `dt`; `Some` when the running motion ended this tick (or why it failed).
    fn advance(&mut self, dt: Duration) -> Option<Result<(), String>> {
        let was_busy = self.sim.is_busy();
        let progress = self.sim.poll(dt);
        if !was_busy || self.sim.is_busy() {
            return None;
        }
        Some(match progress {
            Progress::Failed(f) => Err(f.to_string()),
            _ => Ok(()),
        })
    }

    fn reach_pose(&mut self, cp: &super::messages::ConstrainedPose) -> Result<(), String> {
        let p = cp.target_pose.ok_or("the reach_pose has no target pose")?;
        let target = crate::arm::Pose {
            x: f64::from(p.x),
            y: f64::from(p.y),
            z: f64::from(p.z),
            theta_x: f64::from(p.theta_x),
            theta_y: f64::from(p.theta_y),
            theta_z: f64::from(p.theta_z),
        };
        let speed = match cp.constraint.and_then(|c| c.constraint_type) {
            Some(super::messages::CartesianConstraintType::Speed(s)) => Some(sim::CartesianSpeed {
                translation: f64::from(s.translation),
                orientation: if s.orientation > 0.0 {
                    f64::from(s.orientation)
                } else {
                    30.0
                },
            }),
            Some(super::messages::CartesianConstraintType::Duration(_)) | None => None,
        };
        self.preempt();
        self.sim
            .begin_reach_pose(target, speed)
            .map_err(|e| e.to_string())
    }

    fn reach_joints(&mut self, target_deg: &[f64; 6]) -> Result<(), String> {
        if target_deg.iter().any(|v| !v.is_finite()) {
            return Err("the reach_joint_angles must give all six joints".into());
        }
        self.preempt();
        self.sim
            .begin_reach_joints_deg(*target_deg, None)
            .map_err(|e| e.to_string())
    }

    fn reach_gripper(&mut self, closure: f64) -> Result<(), String> {
        self.preempt();
        self.sim.begin_gripper(closure).map_err(|e| e.to_string())
    }

    fn gripper(&self) -> f64 {
        self.sim.state().gripper
    }

    /// Joint angles as Kortex reports them: degrees, 0…360.
    fn joints_deg(&self) -> [f64; 6] {
        self.sim.joints().map(kinematics::to_kortex_deg)
    }

    fn joint_velocities_deg(&self) -> [f64; 6] {
        self.sim.joint_velocities().map(f64::to_degrees)
    }

    fn tool_pose(&self) -> crate::arm::Pose {
        kinematics::pose_from_isometry(&self.sim.tool())
    }
}
