//! The real-time port (Kinova's 10001): each datagram one frame, each peer address a
//! connection with its own session and timers (a peer that stays silent is forgotten as a TCP
//! connection would be closed).
//!
//! A 1 kHz low-level loop shares the machine with this server, and on a small virtual machine
//! most of a late reply is the server's thread being woken on the other, idle CPU: a virtual
//! CPU that has halted can take milliseconds to run again. So on Linux each peer gets a socket
//! of its own, bound to the port and connected to the peer (the kernel then hands it that
//! peer's datagrams), which makes the kernel name the CPU its datagrams arrive on
//! (`SO_INCOMING_CPU`); the answering thread moves to that CPU, where the caller has just gone
//! to sleep waiting for the answer. Elsewhere every peer shares the port's socket and the
//! thread stays where the scheduler puts it. docs/performance.md has the figures.

use super::super::frame::Packet;
use super::login::Connection;
use super::{Conn, READ_POLL, Shared, is_poll_timeout, protocol};
use std::collections::BTreeMap;
use std::io;
use std::net::{SocketAddr, UdpSocket};
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::thread;

/// `BaseCyclic`'s service id, the high half of its functions' ids: the 1 kHz loop's calls.
const BASE_CYCLIC: u32 = 3;

/// The largest datagram Kinova's client sends (65535 − 20 IP − 8 UDP).
const MAX_DATAGRAM: usize = 65507;

/// Binds the real-time port. A port another program (or another `gen3-serve`) holds is
/// refused as a plain bind would refuse it, although peers' own sockets later share it.
pub(super) fn listen(at: SocketAddr) -> io::Result<UdpSocket> {
    #[cfg(target_os = "linux")]
    {
        // Taken plainly first: a port held by anyone, even a socket that would share it, is
        // busy. Then, at the very port that gave, the socket peers' own sockets may share.
        let at = UdpSocket::bind(at)?.local_addr()?;
        let socket = shared_port_socket(at)?;
        socket.bind(&at.into())?;
        Ok(socket.into())
    }
    #[cfg(not(target_os = "linux"))]
    UdpSocket::bind(at)
}

#[cfg(target_os = "linux")]
fn shared_port_socket(at: SocketAddr) -> io::Result<socket2::Socket> {
    let socket = socket2::Socket::new(
        socket2::Domain::for_address(at),
        socket2::Type::DGRAM,
        Some(socket2::Protocol::UDP),
    )?;
    socket.set_reuse_port(true)?;
    Ok(socket)
}

/// A socket of the peer's own on the port, connected to it; `None` where that is not done
/// (or fails: the peer is then answered on the port's socket, as everywhere else).
fn own_socket(port: &UdpSocket, peer: SocketAddr) -> Option<UdpSocket> {
    #[cfg(target_os = "linux")]
    {
        let made = port.local_addr().and_then(|at| {
            let socket = shared_port_socket(at)?;
            socket.bind(&at.into())?;
            socket.connect(&peer.into())?;
            socket.set_read_timeout(Some(READ_POLL))?;
            Ok(UdpSocket::from(socket))
        });
        made.map_err(|e| tracing::debug!(%peer, "peer answered on the port's socket: {e}"))
            .ok()
    }
    #[cfg(not(target_os = "linux"))]
    {
        let _ = (port, peer);
        None
    }
}

struct Peer {
    conn: Arc<Conn>,
    state: Connection,
    /// Its own socket, also in `conn`; `None` when it shares the port's.
    own: Option<Arc<UdpSocket>>,
}

pub(super) fn udp_loop(shared: &Shared, socket: UdpSocket) {
    let port = Arc::new(socket);
    let mut peers: BTreeMap<SocketAddr, Peer> = BTreeMap::new();
    let mut buf = vec![0u8; MAX_DATAGRAM];
    let mut cpu = CallerCpu::default();
    while !shared.shutdown.load(Ordering::Relaxed) {
        for socket in readable(&port, &peers) {
            match socket.recv_from(&mut buf) {
                Ok((n, from)) => {
                    if !Arc::ptr_eq(&socket, &port) {
                        cpu.follow(&socket);
                    }
                    let request = match Packet::decode_frame(&buf[..n]) {
                        Ok(request) => request,
                        Err(e) => {
                            tracing::debug!(peer = %from, "undecodable datagram dropped: {e}");
                            continue;
                        }
                    };
                    let peer = peers.entry(from).or_insert_with(|| {
                        let own = own_socket(&port, from).map(Arc::new);
                        let conn = Conn::Udp {
                            socket: Arc::clone(own.as_ref().unwrap_or(&port)),
                            peer: from,
                        };
                        Peer {
                            conn: Arc::new(conn),
                            state: Connection::new(&from.to_string()),
                            own,
                        }
                    });
                    answer(shared, peer, &request);
                }
                Err(e) if is_poll_timeout(&e) => {}
                // A peer's own socket reports that an answer found the peer's port closed
                // (ICMP): the peer is forgotten on its timers, like one that stays silent.
                Err(e) if e.kind() == io::ErrorKind::ConnectionRefused => {}
                Err(e) => {
                    tracing::warn!("UDP receive failed: {e}");
                    thread::sleep(READ_POLL);
                }
            }
        }
        let expired: Vec<SocketAddr> = peers
            .iter_mut()
            .filter_map(|(addr, peer)| {
                let reason = peer.state.expired(shared)?;
                tracing::info!(peer = %addr, "{reason}");
                Some(*addr)
            })
            .collect();
        for addr in expired {
            if let Some(mut peer) = peers.remove(&addr) {
                let notes = peer.state.close(shared);
                shared.deliver(notes);
            }
        }
    }
    for (_, mut peer) in peers {
        let notes = peer.state.close(shared);
        shared.deliver(notes);
    }
}

/// One request of a peer's. A cyclic call's answer that nothing follows is sent after the
/// robot is released, so the ticker is not kept waiting on the reply's send (on loopback, the
/// caller's wake-up); any other keeps the robot until its answer and notifications are out, as
/// over TCP, so no notification of the ticker's (an action's start, say) overtakes them.
fn answer(shared: &Shared, peer: &mut Peer, request: &Packet) {
    peer.state.heard();
    let mut later = Vec::new();
    let Some((reply, robot)) =
        protocol::handle(shared, &peer.conn, &mut peer.state, request, &mut later)
    else {
        shared.deliver(later);
        return;
    };
    if later.is_empty() && request.header.function_uid >> 16 == BASE_CYCLIC {
        drop(robot);
        let _ = peer.conn.send(&reply);
    } else {
        let _ = peer.conn.send(&reply);
        shared.deliver(later);
        drop(robot);
    }
}

/// The sockets with a datagram waiting, after waiting at most [`READ_POLL`] for one: the
/// port's and the peers' own. Where peers have no sockets of their own (or the wait fails),
/// the port's socket, whose receive waits by itself.
fn readable(port: &Arc<UdpSocket>, peers: &BTreeMap<SocketAddr, Peer>) -> Vec<Arc<UdpSocket>> {
    let sockets: Vec<&Arc<UdpSocket>> = std::iter::once(port)
        .chain(peers.values().filter_map(|p| p.own.as_ref()))
        .collect();
    #[cfg(target_os = "linux")]
    if sockets.len() > 1 {
        use rustix::event::{PollFd, PollFlags, Timespec, poll};
        let mut fds: Vec<PollFd<'_>> = sockets
            .iter()
            .map(|s| PollFd::new(s.as_ref(), PollFlags::IN))
            .collect();
        let wait = Timespec::try_from(READ_POLL).ok();
        // Should the wait itself fail, the port's receive below waits instead of the loop
        // spinning.
        if poll(&mut fds, wait.as_ref()).is_ok() {
            return sockets
                .iter()
                .zip(&fds)
                .filter(|(_, fd)| !fd.revents().is_empty())
                .map(|(s, _)| Arc::clone(s))
                .collect();
        }
    }
    vec![Arc::clone(port)]
}

/// The CPU this thread is kept on: the one the latest peer datagram arrived on.
#[derive(Default)]
struct CallerCpu {
    #[cfg_attr(not(target_os = "linux"), allow(dead_code))]
    on: Option<u32>,
}

impl CallerCpu {
    #[cfg(target_os = "linux")]
    fn follow(&mut self, socket: &UdpSocket) {
        use rustix::thread::{CpuSet, sched_setaffinity};
        let Ok(cpu) = rustix::net::sockopt::socket_incoming_cpu(socket) else {
            return;
        };
        // The kernel says -1 before a datagram has come in.
        let index = usize::try_from(cpu).unwrap_or(usize::MAX);
        if self.on == Some(cpu) || index >= CpuSet::MAX_CPU {
            return;
        }
        let mut set = CpuSet::new();
        set.set(index);
        match sched_setaffinity(None, &set) {
            Ok(()) => self.on = Some(cpu),
            Err(e) => tracing::debug!("the UDP thread stays where it is: {e}"),
        }
    }

    #[cfg(not(target_os = "linux"))]
    fn follow(&mut self, _socket: &UdpSocket) {}
}
