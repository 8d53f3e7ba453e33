//! `amps-lab gen3-serve`: the simulated Gen3 served over Kortex until SIGINT or SIGTERM.

use crate::arm::sim::{SimArm, SimConfig};
use crate::kortex::client::Credentials;
use crate::kortex::server::{Gen3Server, ServerConfig};
use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread;
use std::time::Duration;

/// `amps-lab gen3-serve`: the simulated Gen3 over Kortex.
#[derive(Debug, clap::Args)]
pub struct Gen3ServeArgs {
    /// TCP address to listen on. Loopback by default; anything else exposes the robot to the
    /// network.
    #[arg(long, default_value = "127.0.0.1:10000")]
    pub listen: SocketAddr,
    /// UDP address to listen on (Kinova's real-time port). Default: the TCP address with the
    /// next port (10001 beside 10000; a free port when --listen asks for port 0).
    #[arg(long)]
    pub udp_listen: Option<SocketAddr>,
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
    /// Most simultaneous connections (at least 1); more are reset as they arrive.
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(1..), allow_negative_numbers = true)]
    pub max_connections: u32,
    /// Simulated seconds per real second (rehearsals and tests run faster than a real arm).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub speed: f64,
    /// The grid the simulated table is laid out for.
    #[arg(long, default_value_t = 7)]
    pub grid: u16,
    /// Cell length on the table, metres.
    #[arg(long, default_value_t = 0.03, allow_negative_numbers = true)]
    pub cell_length: f64,
}

/// Serves until SIGINT or SIGTERM.
pub fn run(args: Gen3ServeArgs) -> anyhow::Result<()> {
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
    // The table must be within the arm's reach before anyone connects.
    if let Err(e) = SimArm::new(sim.clone()) {
        return Err(crate::cmd::UsageError::new(format!(
            "--grid {} with {} m cells: {e}; the simulated Gen3 reaches grids up to {} with \
             the default cells: choose a smaller --grid or --cell-length",
            args.grid,
            args.cell_length,
            crate::live::largest_sim_grid()
        ))
        .into());
    }
    let config = ServerConfig {
        credentials: Credentials::new(args.user, args.password),
        max_connections: args.max_connections as usize,
        sim: Some(sim),
        udp: Some(args.udp_listen.unwrap_or_else(|| {
            let mut udp = args.listen;
            udp.set_port(match udp.port() {
                0 => 0,
                p => p.wrapping_add(1),
            });
            udp
        })),
        ..ServerConfig::default()
    };
    let server = Gen3Server::bind(args.listen, config)?;
    // Refused connections, failed logins, emergency stops and aborts are logged to stderr.
    let _ = tracing_subscriber::fmt()
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .with_max_level(tracing::Level::INFO)
        .try_init();
    let stop = Arc::new(AtomicBool::new(false));
    signal_hook::flag::register(signal_hook::consts::SIGINT, Arc::clone(&stop))?;
    signal_hook::flag::register(signal_hook::consts::SIGTERM, Arc::clone(&stop))?;
    let udp = server
        .udp_addr()
        .map_or_else(String::new, |a| format!("UDP {a}, "));
    eprintln!(
        "simulated Gen3 (Kortex API 2.6) serving on {udp}TCP {}",
        server.local_addr()
    );
    while !stop.load(Ordering::Relaxed) {
        thread::sleep(Duration::from_millis(50));
    }
    server.shutdown();
    Ok(())
}
