//! The SITL world: N vehicles, each an autopilot ([`Vehicle`]) on its simulated airframe
//! ([`SimAgent`]), stepped in lockstep. Commands from the network are applied only at step
//! boundaries and telemetry is published after every step, through the link's [`HostBus`];
//! nothing here waits on the network, so the network never stalls the physics.
//!
//! Around the world: [`swarm::Swarm`] assembles a whole `x4 sitl` (the world paced on its
//! own thread by [`paced_loop::run_paced`] and [`pacer::Pacer`], the vehicles' endpoints,
//! the formation leader flying a [`leader_flight`]); [`host`] applies the vehicles' opaque
//! simulation requests, [`contact`] sees crashes, [`cpu`] measures the physics thread.

pub mod contact;
pub mod cpu;
pub mod flight_logs;
pub mod host;
pub mod leader_flight;
pub mod paced_loop;
pub mod pacer;
pub mod swarm;

use super::builtin;
use super::world::SimAgent;
use crate::console::{self, Watch};
use crate::physics::{FaultSchedule, SimVehicle, WindField};
use autopilot::control::{AirframeModel, ControllerKind, Tuning};
use autopilot::formation::{FormationGeometry, FormationPlan};
use autopilot::hal::{MotorCommand, TimeUs};
use autopilot::link::host::{HostBus, Outgoing, ReplyTo};
use autopilot::link::rates::LinkKind;
use autopilot::vehicle::{Impact, TangentPlane, Telemetry, Vehicle, VehicleConfig, VehicleEvent};
use contact::ContactWatch;
use flight_logs::FlightLogs;
use host::{HostState, host_params};
use nalgebra::Vector3;
use std::path::PathBuf;

/// How the swarm is built.
#[derive(Debug, Clone, Copy)]
pub struct SitlOptions {
    /// Number of vehicles.
    pub vehicles: usize,
    /// System id of the first vehicle (`--first-sysid`): vehicle j is system `first_sysid + j`
    /// and is built, placed and seeded as vehicle `first_sysid - 1 + j` of one whole swarm,
    /// so a swarm split across processes flies as the same swarm in one.
    pub first_sysid: u8,
    /// Seed of sensor noise and turbulence.
    pub seed: u64,
    /// Controller of every vehicle.
    pub controller: ControllerKind,
    /// Physics and control step, s.
    pub dt: f64,
    /// Geodetic origin of the world frame.
    pub plane: TangentPlane,
}

impl Default for SitlOptions {
    fn default() -> Self {
        SitlOptions {
            vehicles: 3,
            first_sysid: 1,
            seed: 0,
            controller: ControllerKind::Smdo,
            dt: 0.001,
            plane: TangentPlane::default(),
        }
    }
}

/// The whole simulated swarm.
pub struct SitlWorld {
    agents: Vec<SimAgent>,
    vehicles: Vec<Vehicle>,
    hosts: Vec<HostState>,
    time: TimeUs,
    dt: f64,
    dt_us: TimeUs,
    notes: Vec<String>,
    contacts: ContactWatch,
    /// What the console last saw of each vehicle.
    watches: Vec<Watch>,
    /// Each vehicle's events raised by this step's commands, already on the console
    /// (with their sender) and handed to its links with the tick's, in the order raised.
    pending: Vec<Vec<VehicleEvent>>,
    /// Each vehicle's flight logs (none until [`SitlWorld::log_flights`]).
    logs: Option<FlightLogs>,
}

impl SitlWorld {
    /// Every vehicle on the ground in its formation slot (default geometry), disarmed, rotors
    /// stopped, no wind and no fault. The slot is its system id's: a process numbered from
    /// `first_sysid` K stands its vehicles where vehicles K, K+1, ... of one swarm stand, which
    /// is where the built-in formation scenarios start them.
    pub fn new(opts: &SitlOptions) -> Self {
        let before = usize::from(opts.first_sysid.max(1)) - 1;
        let starts = FormationPlan::ground_starts(
            &FormationGeometry::default(),
            Vector3::zeros(),
            before + opts.vehicles,
        );
        Self::new_at(opts, &starts[before..])
    }

    /// Like [`SitlWorld::new`] with one vehicle at each of `starts` (world NED, on the
    /// ground): a scenario's start positions, so the formation leader finds every vehicle
    /// where the scenario's formation expects it.
    pub fn new_at(opts: &SitlOptions, starts: &[Vector3<f64>]) -> Self {
        let n = starts.len();
        let mut base = builtin("hover", None).expect("the hover scenario is built in");
        base.vehicles = n.max(1);
        base.faults.clear();
        let mut agents = Vec::with_capacity(n);
        let mut vehicles = Vec::with_capacity(n);
        let first = opts.first_sysid.max(1);
        for (i, &p) in starts.iter().enumerate() {
            // the vehicle's place in the whole swarm: its seed streams and its system id
            let whole = usize::from(first) - 1 + i;
            let mut a = SimAgent::new(&base, whole, p, opts.seed);
            a.body = SimVehicle::new(base.vehicle, p, 0.0);
            a.body.set_faults(FaultSchedule::none());
            a.wind = WindField::calm();
            agents.push(a);
            vehicles.push(Vehicle::new(VehicleConfig {
                system_id: (whole + 1).min(254) as u8,
                controller: opts.controller,
                model: AirframeModel::x4(),
                tuning: Tuning::default(),
                dt: opts.dt,
                plane: opts.plane,
                host_params: host_params(),
            }));
        }
        SitlWorld {
            agents,
            vehicles,
            hosts: (0..n)
                .map(|i| HostState::new(opts.seed, usize::from(first) - 1 + i))
                .collect(),
            time: TimeUs::ZERO,
            dt: opts.dt,
            dt_us: TimeUs::from_secs_f64(opts.dt),
            notes: Vec::new(),
            contacts: ContactWatch::default(),
            watches: vec![Watch::default(); n],
            pending: vec![Vec::new(); n],
            logs: None,
        }
    }

    /// Simulated time.
    pub fn time(&self) -> TimeUs {
        self.time
    }

    /// Number of vehicles.
    pub fn len(&self) -> usize {
        self.vehicles.len()
    }

    /// Whether there are no vehicles.
    pub fn is_empty(&self) -> bool {
        self.vehicles.is_empty()
    }

    /// The telemetry every vehicle shows before the first step.
    pub fn initial_telemetry(&mut self) -> Vec<Telemetry> {
        let t = self.time;
        self.vehicles
            .iter_mut()
            .zip(self.agents.iter_mut())
            .map(|(v, a)| {
                let mut probe = v.clone();
                probe.tick(&a.sense(t), t).1
            })
            .collect()
    }

    /// What the host did with simulation requests since the last call (for the console).
    pub fn drain_notes(&mut self) -> Vec<String> {
        std::mem::take(&mut self.notes)
    }

    /// Logs each vehicle's flights as PX4 does (SDLOG_MODE): vehicle `i` into `folders[i]`.
    pub fn log_flights(&mut self, folders: Vec<PathBuf>, plane: TangentPlane) {
        self.logs = Some(FlightLogs::new(folders, plane));
    }

    /// Direct access to vehicle `i` and its airframe (tests, the scenario hook).
    pub fn vehicle_mut(&mut self, i: usize) -> Option<(&mut Vehicle, &mut SimAgent)> {
        Some((self.vehicles.get_mut(i)?, self.agents.get_mut(i)?))
    }

    /// One lockstep step: apply pending requests, tick every autopilot, publish telemetry and
    /// events, integrate the plant. The console gets every vehicle event as a `tracing`
    /// event ([`console`]) stamped with this step's time: those a command raised carry its
    /// sender, and mode changes, take-offs and the failsafe flag come from comparing each
    /// vehicle's state with what was seen before.
    pub fn step(&mut self, bus: &mut HostBus) {
        let now = self.time;
        while let Some(req) = bus.try_next() {
            let i = req.vehicle;
            if let Some(v) = self.vehicles.get_mut(i) {
                let resp = v.command(req.command, now);
                let by = sender(&req.reply);
                let sysid = v.system_id();
                for e in v.drain_events() {
                    console_event(&mut self.watches[i], sysid, now, &e, Some(&by));
                    self.pending[i].push(e);
                }
                self.watches[i].mode(sysid, now, v.mode(), &by);
                bus.send(i, Outgoing::Reply(req.reply, resp));
            }
        }
        for (i, (v, a)) in self
            .vehicles
            .iter_mut()
            .zip(self.agents.iter_mut())
            .enumerate()
        {
            let frame = a.sense(now);
            let sysid = v.system_id();
            let (motor, tel) = v.tick(&frame, now);
            // the telemetry first: a link answering an event (the heartbeat sent at once on a
            // mode change) reads the state that raised it, not the step's before
            bus.publish(i, &tel);
            let ticked = v
                .drain_events()
                .inspect(|e| console_event(&mut self.watches[i], sysid, now, e, None));
            for e in self.pending[i].drain(..).chain(ticked) {
                match e {
                    VehicleEvent::Host(r) => {
                        let note = self.hosts[i].apply(&r, a, now);
                        console::vehicle(tracing::Level::INFO, sysid, now, &note, None);
                        self.notes.push(format!("vehicle {sysid}: {note}"));
                    }
                    other => {
                        if let (VehicleEvent::StatusText(sev, text), Some(logs)) =
                            (&other, self.logs.as_mut())
                        {
                            logs.text(i, now.0, sev.mav(), text);
                        }
                        bus.send(i, Outgoing::Event(other))
                    }
                }
            }
            self.watches[i].telemetry(&tel, !a.body.on_ground());
            if let Some(logs) = self.logs.as_mut()
                && let Some(note) = logs.record(i, &tel, self.hosts[i].log_mode())
            {
                console::vehicle(tracing::Level::INFO, sysid, now, &note, None);
            }
            step_plant(a, &motor, now, self.dt);
        }
        bus.publish_time(now);
        self.time = now + self.dt_us;
        self.report_impacts();
    }

    /// Tells each vehicle of a crash it has just had (reported with the next step's events).
    fn report_impacts(&mut self) {
        for (i, hit, other) in self.contacts.check(&self.agents) {
            let hit = match (hit, other.and_then(|j| self.vehicles.get(j))) {
                (
                    Impact::Vehicle {
                        distance, closing, ..
                    },
                    Some(o),
                ) => Impact::Vehicle {
                    other: o.system_id(),
                    distance,
                    closing,
                },
                (h, _) => h,
            };
            let t = self.time;
            if let Some(v) = self.vehicles.get_mut(i) {
                v.impact(hit, t);
                self.notes
                    .push(format!("vehicle {}: {hit:?}", v.system_id()));
            }
        }
    }
}

/// Who sent a command, as the console names it: the link it came in on and the sender's
/// system and component ids (`gcs 255/190`).
fn sender(r: &ReplyTo) -> String {
    let link = match r.link {
        LinkKind::Api => "api",
        LinkKind::Gcs => "gcs",
    };
    format!("{link} {}/{}", r.system, r.component)
}

/// One vehicle event on the console, if it is one a PX4 console shows (heartbeat triggers
/// and host requests are not; parameter changes only at DEBUG); status texts through
/// `watch`, which holds back quick repeats.
fn console_event(watch: &mut Watch, sysid: u8, now: TimeUs, e: &VehicleEvent, by: Option<&str>) {
    use tracing::Level;
    match e {
        VehicleEvent::StatusText(sev, text) => {
            watch.status(console::level_of(*sev), sysid, now, text, by);
        }
        VehicleEvent::MissionItemReached(seq) => {
            console::vehicle(
                Level::INFO,
                sysid,
                now,
                &format!("Mission item {seq} reached"),
                by,
            );
        }
        VehicleEvent::ParamChanged(p, _) => {
            let text = format!("Parameter {} set to {}", p.name, p.value);
            console::vehicle(Level::DEBUG, sysid, now, &text, by);
        }
        VehicleEvent::HomeChanged => console::vehicle(Level::DEBUG, sysid, now, "Home set", by),
        VehicleEvent::StateChanged | VehicleEvent::Host(_) => {}
    }
}

fn step_plant(a: &mut SimAgent, motor: &MotorCommand, now: TimeUs, dt: f64) {
    a.step(motor, now, dt);
}
