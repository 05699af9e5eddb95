//! `x4 sitl`: every vehicle behind its own PX4-compatible MAVLink endpoint, paced at K × real
//! time, until Ctrl-C (SIGINT) or SIGTERM.

use crate::connect::{VehicleUrl, parse_all};
use crate::{CliError, flush_stdout};
use anyhow::Context;
use autopilot::formation::FormationGeometry;
use autopilot::link::ports::{DEFAULT_LEADER_ID, PortPlan, SystemIds, VehiclePorts};
use autopilot::link::signing::{Signing, clock_now, load_key};
use autopilot::vehicle::TangentPlane;
use sitl_plant::harness::Scenario;
use sitl_plant::harness::builtin;
use sitl_plant::harness::sitl::SitlOptions;
use sitl_plant::harness::sitl::cpu::CpuUse;
use sitl_plant::harness::sitl::leader_flight::leader_flight;
use sitl_plant::harness::sitl::paced_loop::SitlReport;
use sitl_plant::harness::sitl::swarm::{Swarm, SwarmConfig, SwarmError};
use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;
use x4_leader::{LEADER_PORT, LeaderConfig, ScenarioFlight};

/// Arguments of `x4 sitl`.
#[derive(clap::Args, Debug)]
pub struct SitlArgs {
    /// Number of vehicles (system ids K..K+N−1, K the --first-sysid).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..=249))]
    vehicles: u64,
    /// System id of this process's first vehicle: vehicle j is system K+j, on the ports PX4
    /// gives that system id (GCS 18570+K+j−1, API 14580+K+j−1, ...) and in its formation
    /// slot, so `--vehicles 3` here and `--vehicles 3 --first-sysid 4` in another process
    /// (or on another machine) are one swarm of six to every client. Ids end at 249.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u8).range(1..=249))]
    first_sysid: u8,
    /// The formation leader's MAVLink system id: the hosted leader's own, and the id whose
    /// heartbeats the vehicles' leader-loss failsafe (FMN_LDR_LOSS_T) listens for. Every
    /// process of a swarm split across processes must say the same.
    #[arg(long, default_value_t = DEFAULT_LEADER_ID, value_parser = clap::value_parser!(u8).range(1..=254))]
    leader_sysid: u8,
    /// Host no formation leader: this process only adds vehicles to a swarm whose leader
    /// runs in another process (`x4 sitl --connect`, `x4 formation`). One leader per swarm.
    #[arg(long, conflicts_with_all = ["scenario", "connect"])]
    no_leader: bool,
    /// Vehicles of other processes or machines that join this leader's formation after the
    /// ones hosted here, in this order: each one's GCS port (`HOST:PORT`, `udpout:HOST:PORT`;
    /// PX4's 18570+s−1 for system id s), or `SYSID@HOST:PORT` for vehicles behind one
    /// MAVLink router's port. With --scenario the formation is then this many vehicles more.
    #[arg(long, num_args = 1.., value_name = "URL")]
    connect: Vec<String>,
    /// Simulated seconds per real second, or `max` for as fast as the CPU allows.
    #[arg(long, default_value = "1", value_parser = parse_speed)]
    speed: f64,
    /// Added to every port, so several swarms (or test runs) never collide.
    #[arg(long, default_value_t = 0)]
    port_offset: u16,
    /// Address the vehicles' sockets bind to.
    #[arg(long, default_value = "127.0.0.1")]
    bind: IpAddr,
    /// Write a telemetry log (.tlog, readable by mavlogdump.py) per vehicle into this folder.
    #[arg(long)]
    tlog: Option<PathBuf>,
    /// The folder of the vehicles' MAVLink FTP sandboxes: vehicle s reads and writes only
    /// in FOLDER/vehicle-s (created at its first FTP request). Default: a folder of this
    /// process in the temporary directory.
    #[arg(long, value_name = "FOLDER")]
    ftp_root: Option<PathBuf>,
    /// The folder of the vehicles' flight logs (ULog, as PX4 SITL writes them): vehicle s
    /// logs each flight, arming to disarming (SDLOG_MODE), into
    /// FOLDER/vehicle-s/YYYY-MM-DD/HH_MM_SS.ulg and serves them over MAVLink's log protocol.
    /// Default: a folder of this process in the temporary directory.
    #[arg(long, value_name = "FOLDER")]
    log_dir: Option<PathBuf>,
    /// MAVLink 2 signing: the swarm's 32-byte secret key as 64 hex digits (e.g. `openssl rand
    /// -hex 32 > swarm.key`). Unsigned or wrongly signed messages are then dropped, every
    /// message sent is signed, and the timestamp is kept in FILE.timestamp across restarts.
    #[arg(long, value_name = "FILE")]
    signing_key: Option<PathBuf>,
    /// Seed of sensor noise and turbulence.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Fly a scenario through MAVLink: the formation leader (system 250, or --leader-sysid)
    /// arms, takes off, streams OFFBOARD setpoints, sets the wind and injects faults, to the
    /// vehicles hosted here and those of --connect. A built-in name (`paper`, `formation`,
    /// ...) or a TOML file.
    #[arg(long)]
    scenario: Option<String>,
    /// How the console on stderr writes the vehicles' and the leader's events (armed, mode
    /// changes, take-off and landing, refusals, failsafes, crashes): PX4-like lines, or one
    /// JSON object per line. Every INFO up to 10 vehicles, warnings and errors beyond;
    /// RUST_LOG overrides (e.g. RUST_LOG=debug, RUST_LOG=x4::vehicle=warn).
    #[arg(long, value_enum, default_value_t = crate::console::ConsoleFormat::Text)]
    pub console: crate::console::ConsoleFormat,
}

impl SitlArgs {
    /// Number of vehicles asked for.
    pub fn vehicles(&self) -> usize {
        self.vehicles as usize
    }
}

/// `--speed`: a positive factor, or `max` (no pacing at all).
fn parse_speed(s: &str) -> Result<f64, String> {
    if s.eq_ignore_ascii_case("max") {
        return Ok(f64::INFINITY);
    }
    match s.parse::<f64>() {
        Ok(k) if k.is_finite() && k > 0.0 => Ok(k),
        _ => Err(format!("expected a positive number or `max`, got `{s}`")),
    }
}

/// The start-up table's warning when the sockets are reachable from beyond this machine.
fn bind_warning(bind: IpAddr) -> Option<String> {
    (!bind.is_loopback()).then(|| {
        format!(
            "warning: --bind {bind} is not loopback: anyone who can reach this address can command the vehicles\n"
        )
    })
}

/// Prints the start-up table: ports and connection strings of every vehicle.
fn table(plan: &PortPlan, args: &SitlArgs, remote: &[VehicleUrl]) -> String {
    let mut s = String::new();
    let n = plan.vehicles.len();
    s += &format!(
        "x4 sitl: {n} vehicles, {}, PX4 personality (autopilot 12, quadrotor)\n",
        if args.speed.is_finite() {
            format!("{}x real time", args.speed)
        } else {
            "as fast as possible".to_string()
        }
    );
    if let Some(w) = bind_warning(args.bind) {
        s += &w;
    }
    if let Some(k) = &args.signing_key {
        s += &format!(
            "signing: MAVLink 2, key {} (unsigned messages dropped; the formation leader signs too)\n",
            k.display()
        );
    }
    s += "vehicle sysid api_bind              api_push              gcs_bind              gcs_push\n";
    for v in &plan.vehicles {
        s += &format!(
            "{:>7} {:>5} {:<21} {:<21} {:<21} {:<21}\n",
            v.index, v.system_id, v.api_bind, v.api_push, v.gcs_bind, v.gcs_push
        );
    }
    let gcs = plan.vehicles[0].gcs_push.port();
    let leader = leader_bind(plan, args);
    if args.no_leader {
        s += &format!(
            "formation leader: none in this process (--no-leader); the vehicles follow system {} (leader-loss failsafe)\n",
            args.leader_sysid
        );
    } else {
        s += &format!(
            "formation leader: sysid {} compid 191, bound {leader}, heartbeats to {gcs} (FORM_* parameters, commands 31010-31014: docs/formation-leader.md)\n",
            args.leader_sysid
        );
    }
    if !remote.is_empty() {
        let named: Vec<String> = remote
            .iter()
            .map(|v| match v.sysid {
                Some(id) => format!("{id}@{}", v.addr),
                None => v.addr.to_string(),
            })
            .collect();
        s += &format!(
            "formation: {} vehicles here, {} of other processes: {}\n",
            plan.vehicles.len(),
            remote.len(),
            named.join(" ")
        );
        if let Some(w) = layout_warning(plan, remote, args.scenario.is_some()) {
            s += &w;
        }
    }
    s += "connect:\n";
    s += &format!(
        "  pymavlink, every vehicle (GCS):  mavutil.mavlink_connection('udpin:0.0.0.0:{gcs}')\n"
    );
    if !args.no_leader {
        s += &format!(
            "  formation leader: pymavlink mavutil.mavlink_connection('udpout:{leader}', source_system=255)\n"
        );
    }
    for v in &plan.vehicles {
        s += &format!(
            "  vehicle {}: MAVSDK Mavsdk.add_any_connection('udpin://0.0.0.0:{}')  pymavlink mavutil.mavlink_connection('udpout:{}')",
            v.system_id,
            v.api_push.port(),
            v.gcs_bind
        );
        if let Some((first, last)) = sharing_api_push(plan, v) {
            s += &format!(
                "  ({} is shared by systems {first}-{last}, as in PX4: MAVSDK there sees them as several systems on one connection; pick one by get_system_id())",
                v.api_push.port()
            );
        }
        s += "\n";
    }
    s
}

/// A warning when a scenario's formation will not find the vehicles of other processes where
/// it starts them: the hosted vehicles stand at its first starts, every other process stands
/// system id s in the formation slot s−1, so the two agree only when this process hosts
/// 1..=h and --connect names h+1, h+2, ... in order.
fn layout_warning(plan: &PortPlan, remote: &[VehicleUrl], scenario: bool) -> Option<String> {
    let first = plan.vehicles.first()?.system_id;
    let hosted = plan.vehicles.len();
    let in_order = remote
        .iter()
        .enumerate()
        .all(|(j, v)| v.sysid.is_none_or(|s| usize::from(s) == hosted + j + 1));
    (scenario && (first != 1 || !in_order)).then(|| {
        format!(
            "warning: the scenario starts formation vehicle i in slot i, other processes stand system id s in slot s-1: \
             host --first-sysid 1 here and --connect system ids {}.. in order, or the remote vehicles take off away from their slots\n",
            hosted + 1
        )
    })
}

/// The first and last system id pushing their API link where `v` does, if others do too:
/// PX4's cap puts system id 10 and every one above it on 14549, so a MAVSDK listening there
/// must pick its vehicle from several systems rather than take the first autopilot.
fn sharing_api_push(plan: &PortPlan, v: &VehiclePorts) -> Option<(u8, u8)> {
    let mut ids = plan
        .vehicles
        .iter()
        .filter(|w| w.api_push == v.api_push)
        .map(|w| w.system_id);
    let first = ids.next()?;
    let last = ids.next_back()?;
    Some((first, last))
}

/// Runs the swarm until Ctrl-C or SIGTERM.
pub fn main(args: SitlArgs) -> Result<(), CliError> {
    if args.speed.is_infinite() && args.scenario.is_some() {
        return Err(CliError::usage(anyhow::anyhow!(
            "--speed max cannot fly a --scenario: the formation leader streams setpoints in real time"
        )));
    }
    let push_host = if args.bind.is_unspecified() {
        IpAddr::V4(Ipv4Addr::LOCALHOST)
    } else {
        args.bind
    };
    let signing = match &args.signing_key {
        Some(path) => {
            let key = load_key(path).map_err(|e| CliError::usage(anyhow::anyhow!(e)))?;
            Arc::new(Signing::with_key(&key, clock_now()))
        }
        None => Arc::new(Signing::off()),
    };
    let ids = SystemIds {
        first: args.first_sysid,
        leader: args.leader_sysid,
    };
    let plan = PortPlan::numbered(
        ids,
        args.vehicles as usize,
        args.port_offset,
        args.bind,
        push_host,
    )
    .map_err(CliError::usage)?;
    let hosted: Vec<u8> = plan.vehicles.iter().map(|v| v.system_id).collect();
    let remote = parse_all(&args.connect, args.leader_sysid, &hosted)
        .map_err(|e| CliError::usage(anyhow::anyhow!(e)))?;
    if let Some(dir) = &args.tlog {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let flight = match &args.scenario {
        Some(name) => Some(scenario_flight(name, plan.vehicles.len() + remote.len())?),
        None => None,
    };
    let world = SitlOptions {
        vehicles: plan.vehicles.len(),
        first_sysid: args.first_sysid,
        seed: args.seed,
        ..SitlOptions::default()
    };
    let leader_at = leader_bind(&plan, &args);
    // the hosted vehicles stand at the scenario's first starts; the others where their
    // own process stands them
    let starts = flight
        .as_ref()
        .map(|f| f.starts.iter().take(plan.vehicles.len()).copied().collect());
    let leader = (!args.no_leader).then(|| {
        let cfg = leader_config(&plan, &remote, flight, world.plane, leader_at);
        (cfg, leader_at)
    });
    let cfg = SwarmConfig {
        starts,
        leader,
        plan: plan.clone(),
        world,
        speed: args.speed,
        report_every: Duration::from_secs(5),
        tlog: args.tlog.clone(),
        signing,
        ftp_root: args.ftp_root.clone(),
        log_dir: args.log_dir.clone(),
    };
    let swarm = Swarm::start(cfg, print_physics, |line| {
        println!("{line}");
        flush_stdout();
    })
    .map_err(|e| match e {
        SwarmError::Bind(_) => CliError::usage(anyhow::anyhow!(e)),
        SwarmError::Start(_) => CliError::from(anyhow::anyhow!(e)),
    })?;
    print!("{}", table(&plan, &args, &remote));
    println!("ready: Ctrl-C to stop");
    flush_stdout();
    swarm.block_on(wait_for_signal());
    let served = swarm.stop();
    println!("stopped");
    served.context("serving MAVLink")?;
    Ok(())
}

/// One report of the physics thread, on the console.
fn print_physics(r: SitlReport) {
    match r {
        SitlReport::Rate {
            sim,
            rtf,
            target,
            slips,
            late,
            cpu,
            ..
        } => {
            let cpu = CpuUse::describe(cpu);
            println!(
                "sim t = {sim:.1} s, real-time factor {rtf:.2} (target {target}), {slips} slips, {late} late steps, {cpu}"
            );
            flush_stdout();
        }
        SitlReport::Note(n) => println!("{n}"),
        SitlReport::Stopped(s) => println!(
            "physics: {} steps, {} late ({:.3} %), {} slips, {:.1} s simulated in {:.1} s, {}",
            s.steps,
            s.late,
            100.0 * s.late_fraction(),
            s.slips,
            s.sim,
            s.wall,
            CpuUse::describe(s.cpu)
        ),
    }
}

/// The scenario `name` (built-in or a TOML file) as the formation leader flies it.
fn scenario_flight(name: &str, n: usize) -> Result<ScenarioFlight, CliError> {
    let scenario = match builtin(name, Some(n)) {
        Some(s) => s,
        None => {
            let path = std::path::Path::new(name);
            if !path.exists() {
                return Err(CliError::usage(anyhow::anyhow!(
                    "--scenario {name}: neither a built-in scenario (x4 sim --list) nor a file"
                )));
            }
            Scenario::from_toml_file(path).map_err(|e| CliError::usage(anyhow::anyhow!("{e}")))?
        }
    };
    leader_flight(&scenario, n)
        .map_err(|e| CliError::usage(anyhow::anyhow!("--scenario {name}: {e}")))
}

/// The formation leader's own socket: [`LEADER_PORT`] + the port offset, on the vehicles'
/// address (loopback unless --bind says otherwise).
fn leader_bind(plan: &PortPlan, args: &SitlArgs) -> SocketAddr {
    let ip = plan
        .vehicles
        .first()
        .map(|v| v.gcs_bind.ip())
        .unwrap_or(args.bind);
    SocketAddr::new(ip, LEADER_PORT.saturating_add(args.port_offset))
}

/// The formation leader reaches vehicle i on its GCS socket (PX4's 18570+i), as a ground
/// station does; it binds a port of its own ([`leader_bind`]), never 14540-14549 or 14550.
/// The vehicles of other processes (`remote`) follow the hosted ones; their clocks are
/// mapped by TIMESYNC, the hosted ones run on the leader's.
fn leader_config(
    plan: &PortPlan,
    remote: &[VehicleUrl],
    flight: Option<ScenarioFlight>,
    plane: TangentPlane,
    bind: SocketAddr,
) -> LeaderConfig {
    let reach = |a: SocketAddr| {
        if a.ip().is_unspecified() {
            SocketAddr::new(IpAddr::V4(Ipv4Addr::LOCALHOST), a.port())
        } else {
            a
        }
    };
    let hosted = plan
        .vehicles
        .iter()
        .map(|v| (reach(v.gcs_bind), v.system_id));
    let others = remote.iter().map(|v| (v.addr, v.leader_id()));
    let (vehicles, system_ids): (Vec<SocketAddr>, Vec<u8>) = hosted.chain(others).unzip();
    let mut shared_clock = vec![true; plan.vehicles.len()];
    shared_clock.resize(vehicles.len(), false);
    LeaderConfig {
        system_id: plan.leader_system,
        system_ids,
        gcs: plan.vehicles.first().map(|v| v.gcs_push),
        vehicles,
        bind,
        plane,
        rate_hz: 100.0,
        shared_clock,
        geometry: FormationGeometry::default(),
        engage: false,
        scenario: flight,
    }
}

async fn wait_for_signal() {
    #[cfg(unix)]
    {
        use tokio::signal::unix::{SignalKind, signal};
        match signal(SignalKind::terminate()) {
            Ok(mut term) => {
                tokio::select! {
                    _ = tokio::signal::ctrl_c() => {}
                    _ = term.recv() => {}
                }
            }
            Err(_) => wait_for_ctrl_c().await,
        }
    }
    #[cfg(not(unix))]
    wait_for_ctrl_c().await;
}

/// Ctrl-C, or at once if it cannot be caught (the swarm then stops rather than run unstoppable).
async fn wait_for_ctrl_c() {
    if let Err(e) = tokio::signal::ctrl_c().await {
        tracing::warn!("Ctrl-C cannot be caught ({e}): stopping now");
    }
}

#[cfg(test)]
mod speed_tests {
    use super::{bind_warning, parse_speed};

    #[test]
    fn only_a_loopback_bind_starts_without_a_warning() {
        for quiet in ["127.0.0.1", "127.0.0.2", "::1"] {
            assert_eq!(bind_warning(quiet.parse().unwrap()), None, "{quiet}");
        }
        for loud in ["0.0.0.0", "192.168.1.10", "::"] {
            let w = bind_warning(loud.parse().unwrap()).unwrap_or_default();
            assert!(
                w.starts_with("warning: --bind") && w.contains(loud),
                "{loud}: {w}"
            );
        }
    }

    #[test]
    fn speed_is_a_positive_factor_or_max() {
        assert_eq!(parse_speed("2.5"), Ok(2.5));
        assert_eq!(parse_speed("max"), Ok(f64::INFINITY));
        assert_eq!(parse_speed("MAX"), Ok(f64::INFINITY));
        for bad in ["0", "-1", "nan", "inf", "fast"] {
            assert!(parse_speed(bad).is_err(), "{bad} accepted");
        }
    }
}

#[cfg(test)]
mod connect_tests {
    use super::{PortPlan, sharing_api_push};

    #[test]
    fn the_connect_hints_name_the_systems_sharing_14549() {
        let lo = "127.0.0.1".parse().unwrap();
        let shared = |n: usize| -> Vec<Option<(u8, u8)>> {
            let plan = PortPlan::new(n, 1000, lo, lo).unwrap();
            let hint = |v| sharing_api_push(&plan, v);
            plan.vehicles.iter().map(hint).collect()
        };
        // ten vehicles: each its own API push port (14540-14549)
        assert!(shared(10).iter().all(Option::is_none));
        // twelve: 1-9 their own, 10-12 on 14549 (+ the offset)
        let twelve = shared(12);
        assert!(twelve[..9].iter().all(Option::is_none));
        assert_eq!(twelve[9..], [Some((10, 12)); 3]);
        assert_eq!(shared(249)[248], Some((10, 249)));
    }
}
