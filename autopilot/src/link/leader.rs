//! The formation leader (DESIGN.md §5, docs/formation-leader.md): a MAVLink component of
//! its own (system 250, component 191) that reaches the vehicles only as a peer over their
//! GCS sockets, like any ground station would. It reads their telemetry, puts every vehicle
//! in the shared world frame, runs the pure [`Formation`] each tick and streams each vehicle
//! its setpoint in its own local frame. Ground stations reach it on its own socket: its
//! FORM_* parameters and its commands engage, disengage and reshape the formation.
//!
//! This file is the public surface and the socket loop; the state machine is
//! `leader_core.rs`, the ground-station side `leader_gcs.rs`, the messages
//! [`super::leader_msgs`], the parameters [`super::leader_params`] and the commands
//! [`super::leader_cmds`].

use super::leader_core::Leader;
use super::leader_msgs::ParamValue;
use super::signing::Signing;
use crate::formation::{Formation, FormationGeometry};
use crate::vehicle::TangentPlane;
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;
use tokio::net::UdpSocket;
use tokio::sync::watch;

/// The dialect's command ids, so callers name [`LeaderAction::Command`]s without depending on
/// the MAVLink crate themselves.
pub use mavlink::dialects::common::MavCmd;

/// PX4-style port of the formation leader's own socket, before `--port-offset`: below the
/// whole PX4 SITL layout (14540+i, 14550, 14580+i, 18570+i), so it never collides with a
/// vehicle however large the swarm.
pub const LEADER_PORT: u16 = 14530;

/// Something the leader tells one vehicle.
#[derive(Debug, Clone, PartialEq)]
pub enum LeaderAction {
    /// PARAM_SET (e.g. the simulation host's SIM_* wind parameters).
    Param {
        /// Vehicle index.
        vehicle: usize,
        /// Parameter name.
        name: String,
        /// Its new value.
        value: ParamValue,
    },
    /// COMMAND_LONG, resent until ACKed (e.g. MAV_CMD_INJECT_FAILURE).
    Command {
        /// Vehicle index.
        vehicle: usize,
        /// The command.
        command: MavCmd,
        /// Its seven parameters.
        params: [f32; 7],
    },
}

/// An action at a scenario time.
#[derive(Debug, Clone, PartialEq)]
pub struct TimedAction {
    /// Scenario time, s (0 = every vehicle armed).
    pub at: f64,
    /// What.
    pub action: LeaderAction,
}

/// A scenario the leader flies at once (`x4 sitl --scenario`): it arms every vehicle, hands
/// it to OFFBOARD on the ground and streams the whole formation, the leader's path included.
#[derive(Debug, Clone)]
pub struct ScenarioFlight {
    /// The formation, as `x4 sim` flies it.
    pub formation: Formation,
    /// Actions before arming (wind, enabling failure injection).
    pub setup: Vec<LeaderAction>,
    /// Actions during the flight, in time order.
    pub timeline: Vec<TimedAction>,
    /// Scenario length, s: afterwards every vehicle holds and the leader is idle again.
    pub duration: f64,
}

/// What the leader flies and where the vehicles are.
#[derive(Debug, Clone)]
pub struct LeaderConfig {
    /// Each vehicle's GCS socket (PX4's 18570+i), index order.
    pub vehicles: Vec<SocketAddr>,
    /// Each vehicle's system id, index order; 0 is learned from the first autopilot
    /// HEARTBEAT that vehicle's socket sends (an external vehicle).
    pub system_ids: Vec<u8>,
    /// Where ground stations listen (14550): the leader's heartbeat, parameter echoes and
    /// status texts go there too, so a ground station sees the component.
    pub gcs: Option<SocketAddr>,
    /// The leader's own socket ([`LEADER_PORT`]; port 0 for an ephemeral one).
    pub bind: SocketAddr,
    /// The shared world frame's geodetic origin.
    pub plane: TangentPlane,
    /// Simulated seconds per real second, to extrapolate vehicle time between telemetry.
    pub speed: f64,
    /// Setpoint rate, Hz of vehicle time (≥ 50).
    pub rate_hz: f64,
    /// The shape FORM_D, FORM_H and FORM_PATTERN start from (a scenario brings its own).
    pub geometry: FormationGeometry,
    /// A flight to start with; `None`: idle until a ground station engages.
    pub scenario: Option<ScenarioFlight>,
    /// Without a scenario: engage at once, as if a ground station had asked.
    pub engage: bool,
    /// The swarm's signing (the vehicles' own, shared): with a key, every frame the leader
    /// sends is signed and only frames signed with it are read; [`Signing::off`] otherwise.
    pub signing: Arc<Signing>,
}

/// Why the leader could not fly.
#[derive(Debug, thiserror::Error)]
pub enum LeaderError {
    /// Its socket could not be bound.
    #[error("formation leader: binding {0}: {1}")]
    Bind(SocketAddr, std::io::Error),
    /// The configuration does not describe a flight.
    #[error("formation leader: {0}")]
    Config(String),
}

/// Binds the leader's socket (so a taken port is reported at start-up, not later).
pub async fn bind_leader(at: SocketAddr) -> Result<UdpSocket, LeaderError> {
    UdpSocket::bind(at)
        .await
        .map_err(|e| LeaderError::Bind(at, e))
}

/// Runs the leader on `socket` until `stop` turns true; `report` gets what happened, for
/// the console.
pub async fn fly(
    cfg: LeaderConfig,
    socket: UdpSocket,
    mut stop: watch::Receiver<bool>,
    report: impl FnMut(String),
) -> Result<(), LeaderError> {
    let n = cfg.vehicles.len();
    if n == 0 || cfg.system_ids.len() != n {
        return Err(LeaderError::Config(format!(
            "{n} vehicle sockets but {} system ids",
            cfg.system_ids.len()
        )));
    }
    if !(cfg.rate_hz.is_finite() && cfg.rate_hz > 0.0 && cfg.speed.is_finite() && cfg.speed > 0.0) {
        return Err(LeaderError::Config(format!(
            "rate {} Hz and speed {} must be positive",
            cfg.rate_hz, cfg.speed
        )));
    }
    let period =
        Duration::from_secs_f64(1.0 / (cfg.rate_hz * cfg.speed)).max(Duration::from_micros(500));
    let mut leader = Leader::new(cfg, socket, report);
    let mut ticks = tokio::time::interval(period);
    ticks.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    let mut house = tokio::time::interval(Duration::from_secs(1));
    let mut buf = vec![0u8; 65_536];
    loop {
        tokio::select! {
            r = leader.socket.recv_from(&mut buf) => match r {
                Ok((len, from)) => {
                    let data = buf.get(..len).unwrap_or_default().to_vec();
                    leader.datagram(&data, from).await;
                }
                Err(e) => tracing::debug!("formation leader: receive: {e}"),
            },
            _ = ticks.tick() => leader.tick().await,
            _ = house.tick() => leader.housekeeping().await,
            r = stop.changed() => {
                if r.is_err() || *stop.borrow() {
                    return Ok(());
                }
            }
        }
    }
}
