//! The simulated Gen3 served over the Kortex protocol (`amps-lab gen3-serve`), so the client
//! is tested end to end and Kinova's own programs can practise without hardware. It follows
//! Kinova's kortex_api 2.6 (TCP port 10000): see docs/kortex.md for what it serves.
//!
//! One thread accepts connections, one thread per connection reads requests and answers them
//! (`protocol`), one thread answers UDP peers (when [`ServerConfig::udp`] is set, as Kinova's
//! real-time port 10001 is), and one ticker thread advances the simulated arm (`plant`) and the job
//! it executes (`robot`) in real time, sending the notifications. With
//! [`PlantClock::Stepped`] there is no ticker: the arm moves only when its owner calls
//! [`Gen3Server::advance`], so a test (or another simulator's clock) decides how much time
//! passes, exactly, whatever the machine's load.
//!
//! No silence where a real robot answers, and no slot held for nothing: a connection beyond
//! [`ServerConfig::max_connections`] is reset at once (the client's first call fails instead
//! of timing out), a connection that has not logged in within
//! [`ServerConfig::login_window`] is closed, and each failed login on a connection waits
//! twice as long as the one before. Without a session nothing but CreateSession is answered,
//! as on the real robot.

mod actions;
mod bridge;
mod catalog;
mod config;
mod cyclic;
mod interconnect;
mod login;
mod plant;
mod protocol;
mod reply;
mod robot;
mod stored;
mod udp;
mod zone;
mod zones;

use super::client::Credentials;
use super::frame::{FrameDecoder, FrameError, Packet};
use super::messages::Action;
use crate::arm::calibration::Calibration;
use crate::arm::sim::{SimArm, SimConfig};
use login::Connection;
use plant::Plant;
use robot::{Outbox, Robot};
use std::io::{self, Read, Write};
use std::net::{Shutdown, SocketAddr, TcpListener, TcpStream, ToSocketAddrs, UdpSocket};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::thread::{self, JoinHandle};
use std::time::{Duration, Instant};

/// How often the ticker advances the simulated arm: a move's end is reported at most this
/// late.
const TICK: Duration = Duration::from_micros(500);
/// How often a connection thread wakes to check its timers and the shutdown flag.
const READ_POLL: Duration = Duration::from_millis(20);

/// How the simulated robot behaves.
#[derive(Debug, Clone)]
pub struct ServerConfig {
    pub credentials: Credentials,
    /// Connections beyond this are reset as they arrive.
    pub max_connections: usize,
    /// A connection without a session after this long is closed.
    pub login_window: Duration,
    /// The wait before answering the first failed login on a connection; each further
    /// failure doubles it, up to `login_delay_max`.
    pub login_delay: Duration,
    pub login_delay_max: Duration,
    /// Never send action notifications (a robot whose completion reports get lost), for
    /// testing the client's timeouts.
    pub swallow_notifications: bool,
    /// The simulated arm; `None` is the default 7×7 placement.
    pub sim: Option<SimConfig>,
    /// Also serve over UDP here (Kinova's real-time port is 10001); `None`: TCP only.
    pub udp: Option<SocketAddr>,
    /// What moves the simulated arm on: the wall clock, or the owner's calls.
    pub clock: PlantClock,
}

/// The time the simulated arm moves in. Logins, keep-alives and timeouts always run on the
/// wall clock: only the arm's motion (and the notifications it causes) follows this.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum PlantClock {
    /// A ticker thread advances the arm by the real time elapsed (a real robot's behaviour).
    #[default]
    Wall,
    /// The arm stands still between calls of [`Gen3Server::advance`], which move it by exactly
    /// the time given: lockstep simulation, for tests whose answer must not depend on how
    /// promptly a busy machine schedules the ticker.
    Stepped,
}

impl Default for ServerConfig {
    fn default() -> Self {
        ServerConfig {
            credentials: Credentials::new("admin", "admin"),
            max_connections: 8,
            login_window: Duration::from_secs(10),
            login_delay: Duration::from_millis(100),
            login_delay_max: Duration::from_secs(5),
            swallow_notifications: false,
            sim: None,
            udp: None,
            clock: PlantClock::Wall,
        }
    }
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Where a connection's answers and notifications go (shared with the ticker): a TCP
/// stream's write half, or a UDP peer (one frame per datagram, no prefix).
#[derive(Debug)]
enum Conn {
    Tcp(Mutex<TcpStream>),
    Udp {
        socket: Arc<UdpSocket>,
        peer: SocketAddr,
    },
}

impl Conn {
    /// The robot's address as this connection's peer reached it.
    fn local_ip(&self) -> std::net::IpAddr {
        let local = match self {
            Conn::Tcp(stream) => lock(stream).local_addr(),
            Conn::Udp { socket, .. } => socket.local_addr(),
        };
        local.map_or(std::net::Ipv4Addr::LOCALHOST.into(), |a| a.ip())
    }

    fn send(&self, packet: &Packet) -> io::Result<()> {
        match self {
            Conn::Tcp(stream) => lock(stream).write_all(&packet.encode()),
            Conn::Udp { socket, peer } => socket.send_to(&packet.encode_frame(), peer).map(drop),
        }
    }
}

#[derive(Debug)]
struct Shared {
    config: ServerConfig,
    robot: Mutex<Robot>,
    shutdown: AtomicBool,
    connections: AtomicUsize,
    /// Every failed login's wait before its answer, in the order they were answered.
    login_delays: Mutex<Vec<Duration>>,
}

impl Shared {
    fn deliver(&self, notes: Outbox) {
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
    udp_addr: Option<SocketAddr>,
    threads: Vec<JoinHandle<()>>,
}

impl Gen3Server {
    /// Starts serving on `addr` (port 0 picks a free port; see [`Gen3Server::local_addr`]).
    pub fn bind(addr: impl ToSocketAddrs, config: ServerConfig) -> io::Result<Gen3Server> {
        let sim_config = match &config.sim {
            Some(c) => c.clone(),
            None => SimConfig::new(Calibration::centred(7).map_err(io::Error::other)?),
        };
        let plant = Plant::new(SimArm::new(sim_config).map_err(io::Error::other)?);
        let addrs: Vec<SocketAddr> = addr.to_socket_addrs()?.collect();
        let shown: Vec<String> = addrs.iter().map(ToString::to_string).collect();
        // The OS says "Address already in use"; the message says which.
        let naming = |what: &str, at: &str| {
            let what = what.to_owned();
            let at = at.to_owned();
            move |e: io::Error| {
                io::Error::new(e.kind(), format!("cannot listen on {at} ({what}): {e}"))
            }
        };
        let listener = TcpListener::bind(&addrs[..]).map_err(naming("TCP", &shown.join(", ")))?;
        let local_addr = listener.local_addr()?;
        let udp = config
            .udp
            .map(|at| udp::listen(at).map_err(naming("UDP, the real-time port", &at.to_string())))
            .transpose()?;
        let udp_addr = udp.as_ref().map(UdpSocket::local_addr).transpose()?;
        let shared = Arc::new(Shared {
            config,
            robot: Mutex::new(Robot::new(plant)),
            shutdown: AtomicBool::new(false),
            connections: AtomicUsize::new(0),
            login_delays: Mutex::new(Vec::new()),
        });
        let accept = {
            let shared = Arc::clone(&shared);
            thread::Builder::new()
                .name("gen3-accept".into())
                .spawn(move || accept_loop(&shared, &listener))?
        };
        let mut threads = vec![accept];
        if shared.config.clock == PlantClock::Wall {
            let shared = Arc::clone(&shared);
            threads.push(
                thread::Builder::new()
                    .name("gen3-ticker".into())
                    .spawn(move || tick_loop(&shared))?,
            );
        }
        if let Some(socket) = udp {
            socket.set_read_timeout(Some(READ_POLL))?;
            let shared = Arc::clone(&shared);
            threads.push(
                thread::Builder::new()
                    .name("gen3-udp".into())
                    .spawn(move || udp::udp_loop(&shared, socket))?,
            );
        }
        Ok(Gen3Server {
            shared,
            local_addr,
            udp_addr,
            threads,
        })
    }

    pub fn local_addr(&self) -> SocketAddr {
        self.local_addr
    }

    /// The UDP address, when UDP is served.
    pub fn udp_addr(&self) -> Option<SocketAddr> {
        self.udp_addr
    }

    /// Every action the robot started, in order (for checking that nothing was sent twice).
    pub fn executed_actions(&self) -> Vec<Action> {
        lock(&self.shared.robot).executed.clone()
    }

    /// How long each failed login so far was held before its answer (what a client's clock
    /// can only bound from below).
    pub fn login_delays(&self) -> Vec<Duration> {
        lock(&self.shared.login_delays).clone()
    }

    /// Open connections (each has a thread; a thread that died without cleaning up would leak
    /// one here).
    pub fn connections(&self) -> usize {
        self.shared.connections.load(Ordering::Relaxed)
    }

    /// Moves the simulated arm on by `dt` of the server's time (as if that much wall time had
    /// passed: the arm's `speed` still scales it), in the ticker's steps, sending the
    /// notifications each step causes before returning. Only with [`PlantClock::Stepped`]:
    /// on the wall clock the ticker owns time, and this is an error.
    pub fn advance(&self, dt: Duration) -> io::Result<()> {
        if self.shared.config.clock != PlantClock::Stepped {
            return Err(io::Error::other(
                "the server's arm runs on the wall clock (ServerConfig::clock is Wall)",
            ));
        }
        let mut left = dt;
        while !left.is_zero() {
            let step = left.min(TICK);
            tick(&self.shared, step);
            left -= step;
        }
        Ok(())
    }

    /// Whether the simulated arm is executing a motion.
    pub fn is_moving(&self) -> bool {
        let robot = lock(&self.shared.robot);
        robot.is_busy() || robot.plant.is_moving()
    }

    /// Stops serving: closes every connection (motions stop) and joins the threads.
    pub fn shutdown(mut self) {
        self.shared.shutdown.store(true, Ordering::Relaxed);
        // Wake the accept loop, which blocks in accept.
        let _ = TcpStream::connect_timeout(&self.local_addr, Duration::from_secs(1));
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
        while self.shared.connections.load(Ordering::Relaxed) > 0 {
            thread::sleep(Duration::from_millis(2));
        }
    }
}

/// Accepts until shutdown (woken by a connection to itself). A connection beyond the cap is
/// reset at once: the client's first send fails instead of waiting for an answer.
fn accept_loop(shared: &Arc<Shared>, listener: &TcpListener) {
    for incoming in listener.incoming() {
        if shared.shutdown.load(Ordering::Relaxed) {
            return;
        }
        let stream = match incoming {
            Ok(s) => s,
            Err(e) => {
                tracing::warn!("accept failed: {e}");
                thread::sleep(Duration::from_millis(50));
                continue;
            }
        };
        let peer = stream
            .peer_addr()
            .map_or_else(|_| "?".to_owned(), |p| p.to_string());
        if shared.connections.load(Ordering::Relaxed) >= shared.config.max_connections {
            tracing::warn!(%peer, "connection refused: all {} slots taken", shared.config.max_connections);
            let _ = socket2::SockRef::from(&stream).set_linger(Some(Duration::ZERO));
            drop(stream);
            continue;
        }
        shared.connections.fetch_add(1, Ordering::Relaxed);
        let shared2 = Arc::clone(shared);
        let spawned = thread::Builder::new()
            .name("gen3-conn".into())
            .spawn(move || {
                if let Err(e) = serve_connection(&shared2, stream, &peer) {
                    tracing::debug!(%peer, "connection ended: {e}");
                }
                shared2.connections.fetch_sub(1, Ordering::Relaxed);
            });
        if spawned.is_err() {
            shared.connections.fetch_sub(1, Ordering::Relaxed);
        }
    }
}

fn tick_loop(shared: &Shared) {
    let mut last = Instant::now();
    while !shared.shutdown.load(Ordering::Relaxed) {
        thread::sleep(TICK);
        let now = Instant::now();
        tick(shared, now - last);
        last = now;
    }
}

/// One step of the arm's time: its motion, the job's progress, and their notifications,
/// delivered under the lock, so that no request's notifications overtake these.
fn tick(shared: &Shared, dt: Duration) {
    let mut robot = lock(&shared.robot);
    let mut notes = match robot.plant.advance(dt) {
        Some(ended) => robot.step_ended(ended),
        None => Vec::new(),
    };
    notes.extend(robot.notify_state());
    shared.deliver(notes);
}

fn serve_connection(shared: &Shared, stream: TcpStream, peer: &str) -> io::Result<()> {
    stream.set_nodelay(true)?;
    stream.set_read_timeout(Some(READ_POLL))?;
    stream.set_write_timeout(Some(Duration::from_secs(2)))?;
    let conn = Arc::new(Conn::Tcp(Mutex::new(stream.try_clone()?)));
    let mut reader = stream;
    let mut state = Connection::new(peer);
    let mut decoder = FrameDecoder::new();
    let mut buf = vec![0u8; 16 * 1024];
    let result = loop {
        if shared.shutdown.load(Ordering::Relaxed) {
            break Ok(());
        }
        match reader.read(&mut buf) {
            Ok(0) => break Ok(()),
            Ok(n) => {
                state.heard();
                let mut requests = Vec::new();
                let fed = decoder.feed(&buf[..n], |frame| match frame {
                    Ok(p) => requests.push(p),
                    Err(e) => tracing::debug!("undecodable frame dropped: {e}"),
                });
                for request in requests {
                    // Notifications a request causes go out after its response, as the robot does.
                    let mut later = Vec::new();
                    let answered =
                        protocol::handle(shared, &conn, &mut state, &request, &mut later);
                    let robot = match answered {
                        Some((reply, robot)) => {
                            conn.send(&reply)?;
                            robot
                        }
                        None => None,
                    };
                    shared.deliver(later);
                    drop(robot);
                }
                match fed {
                    Ok(()) => {}
                    Err(e @ FrameError::BadMagic(_)) => tracing::debug!("{e}; buffer dropped"),
                    Err(e @ FrameError::TooLong(_)) => {
                        break Err(io::Error::new(io::ErrorKind::InvalidData, e));
                    }
                }
            }
            Err(e) if is_poll_timeout(&e) => {}
            Err(e) => break Err(e),
        }
        if let Some(reason) = state.expired(shared) {
            tracing::info!(peer, "{reason}");
            break Ok(());
        }
    };
    let notes = state.close(shared);
    shared.deliver(notes);
    let _ = reader.shutdown(Shutdown::Both);
    result
}

/// A read that found nothing before its poll timeout (or was interrupted): not an error.
fn is_poll_timeout(e: &io::Error) -> bool {
    matches!(
        e.kind(),
        io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut | io::ErrorKind::Interrupted
    )
}
