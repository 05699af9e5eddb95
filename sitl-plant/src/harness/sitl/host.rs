//! The simulation host's side of the vehicles' opaque requests: the SIM_* wind and battery
//! parameters and MAV_CMD_INJECT_FAILURE, applied to the physics (wind field, battery, fault
//! schedule) at a step boundary, and SDLOG_MODE, kept for the host's flight logs. The flight controller never sees these: it meets the wind,
//! the drained pack and the fault.

use crate::harness::world::SimAgent;
use crate::physics::{
    DrainSpeedUp, Fault, FaultKind, FaultSchedule, GustPulse, SensorUnit, Turbulence,
    TurbulenceIntensity, TurbulenceModel,
};
use autopilot::hal::{ROTOR_COUNT, TimeUs};
use autopilot::link::ulog::LogMode;
use autopilot::vehicle::{HostRequest, ParamDef};
use nalgebra::Vector3;

/// The host parameters every vehicle lists (stored by the vehicle, acted on here).
pub fn host_params() -> Vec<ParamDef> {
    vec![
        ParamDef::real("SIM_WIND_N", 0.0, -20.0, 20.0).for_host(),
        ParamDef::real("SIM_WIND_E", 0.0, -20.0, 20.0).for_host(),
        ParamDef::real("SIM_WIND_D", 0.0, -10.0, 10.0).for_host(),
        ParamDef::real("SIM_GUST_N", 0.0, -20.0, 20.0).for_host(),
        ParamDef::real("SIM_GUST_E", 0.0, -20.0, 20.0).for_host(),
        ParamDef::real("SIM_GUST_D", 0.0, -10.0, 10.0).for_host(),
        ParamDef::real("SIM_GUST_DUR", 1.5, 0.1, 60.0).for_host(),
        // a counter: every new value fires one 1 − cos gust of SIM_GUST_* now
        ParamDef::int("SIM_GUST_FIRE", 0, 0, 1_000_000).for_host(),
        // Dryden turbulence: 0 off, 1 light, 2 moderate, 3 severe
        ParamDef::int("SIM_DRYDEN", 0, 0, 3).for_host(),
        // how it is shared: 0 a stream of its own per vehicle, 1 one frozen field for the swarm
        ParamDef::int("SIM_TURB_FIELD", 0, 0, 1).for_host(),
        // the flight pack: 0 drains it by the motors' power; T > 0 empties it in T seconds
        // at hover, stopping at SIM_BAT_MIN_PCT % (PX4 SITL's battery speed-up)
        ParamDef::real("SIM_BAT_DRAIN", 0.0, 0.0, 86_400.0).for_host(),
        ParamDef::real("SIM_BAT_MIN_PCT", 50.0, 0.0, 100.0).for_host(),
        // the host keeps the flight logs: -1 none, 0 arm to disarm, 1 boot to disarm,
        // 2 boot until the simulation stops
        ParamDef::int("SDLOG_MODE", 0, -1, 2).for_host(),
    ]
}

/// What the host remembers between requests of one vehicle (the gust being set up).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HostState {
    gust: Vector3<f64>,
    gust_duration: f64,
    turbulence: Option<TurbulenceIntensity>,
    model: TurbulenceModel,
    battery_drain: f64,
    battery_floor_pct: f64,
    log_mode: LogMode,
    seed: u64,
    index: usize,
}

impl HostState {
    /// The defaults of [`host_params`] for vehicle `index` of a run seeded `seed`.
    pub fn new(seed: u64, index: usize) -> Self {
        HostState {
            gust: Vector3::zeros(),
            gust_duration: 1.5,
            turbulence: None,
            model: TurbulenceModel::Independent,
            battery_drain: 0.0,
            battery_floor_pct: 50.0,
            log_mode: LogMode::ArmToDisarm,
            seed,
            index,
        }
    }

    /// The turbulence of the current SIM_DRYDEN and SIM_TURB_FIELD, drawn anew: a field is
    /// the same for every vehicle of the run's seed wherever it joins, a stream starts afresh.
    fn turbulence(&self, agent: &SimAgent) -> Option<Turbulence> {
        let alt = agent.body.state().altitude();
        self.turbulence
            .map(|l| Turbulence::of_model(self.model, l, self.seed, self.index, alt))
    }

    /// When this vehicle's flight logs begin and end (SDLOG_MODE).
    pub fn log_mode(&self) -> LogMode {
        self.log_mode
    }

    /// Applies `r` to `agent` at `now`; returns what happened, for the console.
    pub fn apply(&mut self, r: &HostRequest, agent: &mut SimAgent, now: TimeUs) -> String {
        match r {
            HostRequest::Param { name, value } => {
                let v = *value;
                match name.as_str() {
                    "SIM_WIND_N" => agent.wind.steady.x = v,
                    "SIM_WIND_E" => agent.wind.steady.y = v,
                    "SIM_WIND_D" => agent.wind.steady.z = v,
                    "SIM_GUST_N" => self.gust.x = v,
                    "SIM_GUST_E" => self.gust.y = v,
                    "SIM_GUST_D" => self.gust.z = v,
                    "SIM_GUST_DUR" => self.gust_duration = v,
                    "SIM_GUST_FIRE" => agent.wind.gusts.push(GustPulse {
                        start: now,
                        duration: self.gust_duration,
                        amplitude: self.gust,
                    }),
                    "SIM_DRYDEN" => {
                        self.turbulence = match v as i64 {
                            1 => Some(TurbulenceIntensity::Light),
                            2 => Some(TurbulenceIntensity::Moderate),
                            3 => Some(TurbulenceIntensity::Severe),
                            _ => None,
                        };
                        agent.wind.turbulence = self.turbulence(agent);
                    }
                    "SIM_TURB_FIELD" => {
                        let model = if v as i64 == 0 {
                            TurbulenceModel::Independent
                        } else {
                            TurbulenceModel::Field
                        };
                        if model != self.model {
                            self.model = model;
                            agent.wind.turbulence = self.turbulence(agent);
                        }
                    }
                    "SIM_BAT_DRAIN" | "SIM_BAT_MIN_PCT" => {
                        if name == "SIM_BAT_DRAIN" {
                            self.battery_drain = v;
                        } else {
                            self.battery_floor_pct = v;
                        }
                        agent
                            .battery
                            .set_speed_up((self.battery_drain > 0.0).then(|| DrainSpeedUp {
                                drain_s: self.battery_drain,
                                min_fraction: self.battery_floor_pct / 100.0,
                            }));
                    }
                    "SDLOG_MODE" => self.log_mode = LogMode::from_param(v),
                    _ => return format!("unknown host parameter {name} ignored"),
                }
                format!("{name} = {v}")
            }
            HostRequest::InjectFailure {
                unit,
                kind,
                instance,
            } => {
                if let Some(sensor) = SensorUnit::from_mavlink(*unit) {
                    // the vehicle passes on only OK (0) and OFF (1)
                    let off = *kind == 1;
                    agent.sensors.failures_mut().set_off(sensor, off);
                    let state = if off { "off" } else { "ok" };
                    return format!("sensor {sensor:?} {state}");
                }
                let rotors: Vec<usize> = if *instance == 0 {
                    (0..ROTOR_COUNT).collect()
                } else {
                    vec![usize::from(*instance) - 1]
                };
                let faults = agent.body.faults_mut();
                if *kind == 0 {
                    // "OK": every motor fault on those rotors ends now
                    let ended: Vec<Fault> = faults
                        .faults()
                        .iter()
                        .map(|f| {
                            let mut f = *f;
                            if rotors.contains(&f.rotor) && f.end.is_none_or(|e| e > now) {
                                f.end = Some(now.max(f.start));
                            }
                            f
                        })
                        .collect();
                    *faults = FaultSchedule::try_new(ended).unwrap_or_default();
                    return format!("motor faults cleared on rotors {rotors:?}");
                }
                let fault_kind = if *kind == 1 {
                    FaultKind::MotorStop
                } else {
                    FaultKind::TorqueEfficiency(0.5)
                };
                for rotor in &rotors {
                    let fault = Fault {
                        start: now,
                        end: None,
                        rotor: *rotor,
                        kind: fault_kind,
                    };
                    if let Err(e) = faults.push(fault) {
                        // the vehicle checked the rotor already; a refusal leaves the schedule
                        tracing::warn!("injected failure not applied: {e}");
                    }
                }
                format!("fault {fault_kind:?} on rotors {rotors:?}")
            }
        }
    }
}
