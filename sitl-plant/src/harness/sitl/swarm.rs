//! A whole `x4 sitl` swarm assembled in one place: the SITL world paced on a physics thread
//! of its own, every vehicle's MAVLink endpoints on a two-thread tokio runtime, and the
//! formation leader on the simulation's clock beside them. The `x4 sitl` binary and the
//! tests that need real sockets start the same [`Swarm`].

use super::paced_loop::{SitlReport, run_paced};
use super::{SitlOptions, SitlWorld};
use autopilot::link::component_metadata::{self, default_log_dir, default_sandbox};
use autopilot::link::endpoint::VehicleFiles;
use autopilot::link::host::bus;
use autopilot::link::ports::PortPlan;
use autopilot::link::serve::{bind, serve_signed};
use autopilot::link::signing::Signing;
use nalgebra::Vector3;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::Duration;
use x4_leader::{LeaderClock, LeaderConfig, bind_leader, fly};

/// What a swarm is made of.
#[derive(Debug, Clone)]
pub struct SwarmConfig {
    /// Every vehicle's ports.
    pub plan: PortPlan,
    /// The world: vehicles, seed, tangent plane.
    pub world: SitlOptions,
    /// Where each vehicle stands at start (world NED); `None`: the default ground starts.
    pub starts: Option<Vec<Vector3<f64>>>,
    /// Simulated seconds per real second (infinite: unpaced).
    pub speed: f64,
    /// How often the physics thread reports its pace, wall time.
    pub report_every: Duration,
    /// A folder for one .tlog per vehicle.
    pub tlog: Option<PathBuf>,
    /// The swarm's MAVLink 2 signing, shared by every link and the leader.
    pub signing: Arc<Signing>,
    /// The formation leader and its socket's address; `None`: no leader.
    pub leader: Option<(LeaderConfig, SocketAddr)>,
    /// The folder holding each vehicle's FTP sandbox (`vehicle-<sysid>`); `None`: one of
    /// this process in the temporary directory.
    pub ftp_root: Option<PathBuf>,
    /// The folder holding each vehicle's flight logs (`vehicle-<sysid>/<date>/<time>.ulg`);
    /// `None`: one of this process in the temporary directory.
    pub log_dir: Option<PathBuf>,
}

/// Why a swarm did not start.
#[derive(Debug, thiserror::Error)]
pub enum SwarmError {
    /// A socket could not be bound (a port in use, an address not on this machine).
    #[error("{0}")]
    Bind(String),
    /// A thread or the runtime could not be started.
    #[error("starting the swarm: {0}")]
    Start(std::io::Error),
}

/// What each vehicle serves over MAVLink FTP: its sandbox, and the metadata of its
/// parameter table as it starts.
fn vehicle_files(world: &mut SitlWorld, cfg: &SwarmConfig) -> Vec<Arc<VehicleFiles>> {
    cfg.plan
        .vehicles
        .iter()
        .filter_map(|v| {
            let sandbox = match &cfg.ftp_root {
                Some(root) => root.join(format!("vehicle-{}", v.system_id)),
                None => default_sandbox(v.system_id),
            };
            let logs = match &cfg.log_dir {
                Some(root) => root.join(format!("vehicle-{}", v.system_id)),
                None => default_log_dir(v.system_id),
            };
            let (vehicle, _) = world.vehicle_mut(v.index)?;
            Some(Arc::new(component_metadata::vehicle_files(
                vehicle.params(),
                sandbox,
                logs,
            )))
        })
        .collect()
}

/// A running swarm; [`Swarm::stop`] ends it.
pub struct Swarm {
    runtime: tokio::runtime::Runtime,
    stop_physics: Arc<AtomicBool>,
    shutdown: tokio::sync::watch::Sender<bool>,
    physics: Option<JoinHandle<()>>,
    server: Option<tokio::task::JoinHandle<std::io::Result<()>>>,
}

impl Swarm {
    /// Binds every socket (so a taken port is an error now, not later), then starts the
    /// physics, the endpoints and the leader. `physics` gets the physics thread's reports,
    /// `leader` the leader's lines.
    pub fn start(
        cfg: SwarmConfig,
        physics: impl FnMut(SitlReport) + Send + 'static,
        leader: impl FnMut(String) + Send + 'static,
    ) -> Result<Swarm, SwarmError> {
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .enable_all()
            .build()
            .map_err(SwarmError::Start)?;
        let sockets = runtime
            .block_on(bind(&cfg.plan))
            .map_err(|e| SwarmError::Bind(e.to_string()))?;
        let leader_socket = match &cfg.leader {
            Some((_, at)) => Some(
                runtime
                    .block_on(bind_leader(*at))
                    .map_err(|e| SwarmError::Bind(e.to_string()))?,
            ),
            None => None,
        };
        let mut world = match &cfg.starts {
            Some(starts) => SitlWorld::new_at(&cfg.world, starts),
            None => SitlWorld::new(&cfg.world),
        };
        let (links, host) = bus(&world.initial_telemetry());
        let files = vehicle_files(&mut world, &cfg);
        world.log_flights(
            files.iter().map(|f| f.logs.clone()).collect(),
            cfg.world.plane,
        );
        // the leader runs on the simulation's own clock, published by the physics thread
        let clock = LeaderClock::Simulation {
            clock: host.clock(),
            speed: cfg.speed,
        };
        let stop_physics = Arc::new(AtomicBool::new(false));
        let (speed, every, stop) = (cfg.speed, cfg.report_every, stop_physics.clone());
        let physics = std::thread::Builder::new()
            .name("sitl-physics".into())
            .spawn(move || {
                run_paced(world, host, speed, stop, every, physics);
            })
            .map_err(SwarmError::Start)?;
        let (shutdown, rx) = tokio::sync::watch::channel(false);
        let (plan, plane, tlog, signing) = (
            cfg.plan.clone(),
            cfg.world.plane,
            cfg.tlog.clone(),
            cfg.signing.clone(),
        );
        let server =
            runtime.spawn({
                let rx = rx.clone();
                async move {
                    serve_signed(&plan, sockets, links, plane, tlog, signing, &files, rx).await
                }
            });
        if let (Some((leader_cfg, _)), Some(socket)) = (cfg.leader, leader_socket) {
            let signing = cfg.signing.clone();
            let mut say = leader;
            runtime.spawn(async move {
                let flown = fly(leader_cfg, socket, clock, signing, rx, &mut say).await;
                if let Err(e) = flown {
                    say(e.to_string());
                }
            });
        }
        Ok(Swarm {
            runtime,
            stop_physics,
            shutdown,
            physics: Some(physics),
            server: Some(server),
        })
    }

    /// Runs `f` on the swarm's runtime (to wait for a signal, say).
    pub fn block_on<F: std::future::Future>(&self, f: F) -> F::Output {
        self.runtime.block_on(f)
    }

    /// Stops the leader, the endpoints and the physics, in that order, and waits for them;
    /// the endpoints' outcome.
    pub fn stop(mut self) -> std::io::Result<()> {
        self.shutdown.send_replace(true);
        let served = match self.server.take() {
            Some(s) => self
                .runtime
                .block_on(s)
                .unwrap_or_else(|e| Err(std::io::Error::other(e))),
            None => Ok(()),
        };
        self.stop_physics.store(true, Ordering::Relaxed);
        if let Some(p) = self.physics.take()
            && p.join().is_err()
        {
            return Err(std::io::Error::other("the physics thread panicked"));
        }
        served
    }
}

impl Drop for Swarm {
    fn drop(&mut self) {
        self.shutdown.send_replace(true);
        self.stop_physics.store(true, Ordering::Relaxed);
        if let Some(p) = self.physics.take()
            && p.join().is_err()
        {
            tracing::warn!("the physics thread panicked");
        }
    }
}
