//! The flight pack as PX4 watches it: the state of charge estimated from the power module's
//! voltage and current (PX4's battery estimator), the warning levels BAT_LOW_THR,
//! BAT_CRIT_THR and BAT_EMERGEN_THR, and the low-battery failsafe COM_LOW_BAT_ACT.
//!
//! The estimate, as PX4's: the cell voltage corrected for the load through BAT1_R_INTERNAL,
//! mapped linearly between BAT1_V_EMPTY and BAT1_V_CHARGED, gives a voltage-based charge;
//! with BAT1_CAPACITY known, the charge counted from the current drives the estimate and the
//! voltage-based one pulls it down more the emptier the pack reads (never above the counted
//! charge). The warning only rises while armed, and each new level acts once:
//! COM_LOW_BAT_ACT 0 warns, 1 returns, 2 lands at the critical level, 3 returns at the
//! critical level and lands at the emergency one.

use super::command::Severity;
use super::mode::FlightMode;
use super::state::Vehicle;
use crate::hal::{PowerReading, TimeUs};

/// The period of the estimator, s (PX4 updates its battery at 100 Hz).
const PERIOD: f64 = 0.01;
/// The time constant of the voltage and current filters, s.
const FILTER_TAU: f64 = 1.0;

/// How full the pack is, as PX4's battery warning levels name it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Default)]
pub enum BatteryWarning {
    /// Above BAT_LOW_THR.
    #[default]
    None,
    /// Below BAT_LOW_THR: return advised.
    Low,
    /// Below BAT_CRIT_THR.
    Critical,
    /// Below BAT_EMERGEN_THR.
    Emergency,
}

impl BatteryWarning {
    /// MAV_BATTERY_CHARGE_STATE: 1 OK, 2 low, 3 critical, 4 emergency.
    pub fn charge_state(self) -> u8 {
        match self {
            BatteryWarning::None => 1,
            BatteryWarning::Low => 2,
            BatteryWarning::Critical => 3,
            BatteryWarning::Emergency => 4,
        }
    }
}

/// What the vehicle knows of its pack, for BATTERY_STATUS and SYS_STATUS.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BatteryStatus {
    /// Filtered terminal voltage, V.
    pub voltage: f64,
    /// Filtered current, A.
    pub current: f64,
    /// Charge drawn since power-on, mA·h.
    pub consumed_mah: f64,
    /// Estimated state of charge, 0..1.
    pub remaining: f64,
    /// The warning level.
    pub warning: BatteryWarning,
    /// How long the charge left lasts at the present current, s (PX4's estimate; None
    /// with the capacity unknown or next to no current).
    pub time_remaining_s: Option<f64>,
}

/// COM_LOW_BAT_ACT (PX4's numbers).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LowBatteryAction {
    /// 0: warnings only (PX4's default).
    Warning,
    /// 1: return to launch at the critical level.
    Return,
    /// 2: land at the critical level.
    Land,
    /// 3: return at the critical level, land at the emergency one.
    ReturnOrLand,
}

impl LowBatteryAction {
    /// The action COM_LOW_BAT_ACT = `v` selects.
    pub fn from_param(v: f64) -> Self {
        match v as i64 {
            1 => LowBatteryAction::Return,
            2 => LowBatteryAction::Land,
            3 => LowBatteryAction::ReturnOrLand,
            _ => LowBatteryAction::Warning,
        }
    }

    /// What the failsafe does on reaching `level` (PX4's failsafe table).
    fn mode_at(self, level: BatteryWarning) -> Option<FlightMode> {
        use BatteryWarning as W;
        use LowBatteryAction as A;
        match (level, self) {
            (W::Critical, A::Return | A::ReturnOrLand) | (W::Emergency, A::Return) => {
                Some(FlightMode::Rtl)
            }
            (W::Critical, A::Land) | (W::Emergency, A::Land | A::ReturnOrLand) => {
                Some(FlightMode::Land)
            }
            _ => None,
        }
    }
}

/// The BAT_* and COM_LOW_BAT_ACT parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BatterySettings {
    /// BAT1_N_CELLS.
    pub cells: u32,
    /// BAT1_V_CHARGED: a full cell's voltage, V.
    pub v_charged: f64,
    /// BAT1_V_EMPTY: an empty cell's voltage, V.
    pub v_empty: f64,
    /// BAT1_CAPACITY, mA·h (negative: unknown, voltage alone).
    pub capacity_mah: f64,
    /// BAT1_R_INTERNAL: a cell's internal resistance, Ω.
    pub cell_resistance: f64,
    /// BAT_LOW_THR, BAT_CRIT_THR, BAT_EMERGEN_THR: the warning levels, 0..1.
    pub low: f64,
    /// See `low`.
    pub critical: f64,
    /// See `low`.
    pub emergency: f64,
    /// COM_LOW_BAT_ACT.
    pub action: LowBatteryAction,
}

/// The estimator's state.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BatteryMonitor {
    last: Option<TimeUs>,
    voltage: f64,
    current: f64,
    consumed_mah: f64,
    soc: f64,
    warning: BatteryWarning,
    /// The warning level already acted on (and announced).
    handled: BatteryWarning,
}

impl BatteryMonitor {
    /// What it knows, once a reading has come.
    pub fn status(&self, s: &BatterySettings) -> Option<BatteryStatus> {
        self.last.map(|_| BatteryStatus {
            voltage: self.voltage,
            current: self.current,
            consumed_mah: self.consumed_mah,
            remaining: self.soc,
            warning: self.warning,
            time_remaining_s: (s.capacity_mah > 0.0 && self.current > 0.1)
                .then(|| s.capacity_mah * self.soc / self.current * 3.6),
        })
    }

    /// The voltage-based charge of PX4's estimator.
    fn voltage_based(&self, s: &BatterySettings) -> f64 {
        let cells = f64::from(s.cells.max(1));
        let cell = self.voltage / cells + s.cell_resistance.max(0.0) * self.current.max(0.0);
        ((cell - s.v_empty) / (s.v_charged - s.v_empty).max(1e-3)).clamp(0.0, 1.0)
    }

    /// Takes `reading` at `now`; `armed` lets the warning only rise.
    pub fn update(&mut self, reading: PowerReading, now: TimeUs, s: &BatterySettings, armed: bool) {
        if !(reading.voltage.is_finite() && reading.current.is_finite()) {
            return;
        }
        let Some(last) = self.last else {
            self.last = Some(now);
            self.voltage = reading.voltage;
            self.current = reading.current;
            self.soc = self.voltage_based(s);
            self.warning = self.level(s);
            return;
        };
        let dt = (now - last).as_secs_f64();
        if dt < PERIOD {
            return;
        }
        self.last = Some(now);
        let k = dt / (FILTER_TAU + dt);
        self.voltage += k * (reading.voltage - self.voltage);
        self.current += k * (reading.current - self.current);
        let discharged = reading.current.max(0.0) * dt / 3.6;
        self.consumed_mah += discharged;
        let by_voltage = self.voltage_based(s);
        self.soc = if s.capacity_mah > 0.0 {
            let weight = 3e-2 * (1.0 - by_voltage);
            let fused = (1.0 - weight) * self.soc + weight * by_voltage;
            let counted = (1.0 - self.consumed_mah / s.capacity_mah).max(0.0);
            (fused - discharged / s.capacity_mah).max(0.0).min(counted)
        } else {
            by_voltage
        };
        let level = self.level(s);
        if !armed || level > self.warning {
            self.warning = level;
        }
    }

    fn level(&self, s: &BatterySettings) -> BatteryWarning {
        if self.soc < s.emergency {
            BatteryWarning::Emergency
        } else if self.soc < s.critical {
            BatteryWarning::Critical
        } else if self.soc < s.low {
            BatteryWarning::Low
        } else {
            BatteryWarning::None
        }
    }
}

impl Vehicle {
    /// Reads the power module of this step's frame and acts on a new warning level.
    pub(super) fn check_battery(&mut self, now: TimeUs) {
        let Some(reading) = self.frame.power else {
            return;
        };
        let s = self.settings.battery;
        self.battery.update(reading, now, &s, self.power.armed());
        let level = self.battery.warning;
        if level <= self.battery.handled {
            if !self.power.armed() {
                // a new pack, or a charge read again on the ground: warn afresh
                self.battery.handled = level;
            }
            return;
        }
        self.battery.handled = level;
        let pct = self.battery.soc * 100.0;
        let (name, threshold) = match level {
            BatteryWarning::None => return,
            BatteryWarning::Low => ("Low", "BAT_LOW_THR"),
            BatteryWarning::Critical => ("Critical", "BAT_CRIT_THR"),
            BatteryWarning::Emergency => ("Emergency", "BAT_EMERGEN_THR"),
        };
        let mode = s.action.mode_at(level);
        let acts = self.flying()
            && mode.is_some_and(|m| {
                m != self.mode && !(m == FlightMode::Rtl && self.mode == FlightMode::Land)
            });
        let what = match (mode, acts) {
            (Some(FlightMode::Rtl), true) => "returning to launch",
            (Some(_), true) => "landing",
            (Some(_), false) => "no action (not flying, or already on its way down)",
            (None, _) if level == BatteryWarning::Low => "return advised",
            (None, _) => "COM_LOW_BAT_ACT 0: land now",
        };
        let severity = if level == BatteryWarning::Low {
            Severity::Warning
        } else {
            Severity::Critical
        };
        self.say(
            severity,
            format!("{name} battery level: {pct:.0} % ({threshold}), {what}"),
        );
        if let (Some(m), true) = (mode, acts) {
            // RTL and Land are never refused in flight: the answer is Accepted
            self.set_mode(m, now);
            self.alarms.raise_failsafe();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings() -> BatterySettings {
        BatterySettings {
            cells: 6,
            v_charged: 4.05,
            v_empty: 3.5,
            capacity_mah: 10_000.0,
            cell_resistance: 0.005,
            low: 0.15,
            critical: 0.07,
            emergency: 0.05,
            action: LowBatteryAction::ReturnOrLand,
        }
    }

    #[test]
    fn a_full_pack_reads_full_and_the_count_follows_the_current() {
        let s = settings();
        let mut m = BatteryMonitor::default();
        // 6 × 4.2 V open circuit, 16.5 A through 30 mΩ
        let r = PowerReading {
            voltage: 25.2 - 16.5 * 0.03,
            current: 16.5,
        };
        m.update(r, TimeUs::ZERO, &s, true);
        assert_eq!(m.status(&s).unwrap().remaining, 1.0);
        // ten minutes at 16.5 A: 2750 mA·h of 10,000 counted
        for k in 1..=60_000u64 {
            m.update(r, TimeUs::from_millis(k * 10), &s, true);
        }
        let st = m.status(&s).unwrap();
        assert!((st.consumed_mah - 2750.0).abs() < 1.0, "{st:?}");
        assert!((st.remaining - 0.725).abs() < 1e-3, "{st:?}");
        assert_eq!(st.warning, BatteryWarning::None);
    }

    #[test]
    fn the_warning_rises_through_the_levels_and_only_rises_while_armed() {
        let s = settings();
        let mut m = BatteryMonitor::default();
        let mut t = 0;
        let mut at = |m: &mut BatteryMonitor, soc: f64, armed| {
            // a resting pack whose voltage says `soc`
            let volt = 6.0 * (3.5 + 0.55 * soc);
            for _ in 0..2_000 {
                t += 10;
                m.update(
                    PowerReading {
                        voltage: volt,
                        current: 0.0,
                    },
                    TimeUs::from_millis(t),
                    &BatterySettings {
                        capacity_mah: -1.0,
                        ..s
                    },
                    armed,
                );
            }
            m.warning
        };
        assert_eq!(at(&mut m, 0.5, true), BatteryWarning::None);
        assert_eq!(at(&mut m, 0.12, true), BatteryWarning::Low);
        assert_eq!(at(&mut m, 0.06, true), BatteryWarning::Critical);
        assert_eq!(at(&mut m, 0.02, true), BatteryWarning::Emergency);
        // a voltage that recovers in the air does not lower it; on the ground it does
        assert_eq!(at(&mut m, 0.5, true), BatteryWarning::Emergency);
        assert_eq!(at(&mut m, 0.5, false), BatteryWarning::None);
    }

    #[test]
    fn com_low_bat_act_picks_px4s_action_at_each_level() {
        use BatteryWarning as W;
        use FlightMode::{Land, Rtl};
        use LowBatteryAction as A;
        let table = [
            (A::Warning, [None, None, None]),
            (A::Return, [None, Some(Rtl), Some(Rtl)]),
            (A::Land, [None, Some(Land), Some(Land)]),
            (A::ReturnOrLand, [None, Some(Rtl), Some(Land)]),
        ];
        for (action, modes) in table {
            for (level, mode) in [W::Low, W::Critical, W::Emergency].into_iter().zip(modes) {
                assert_eq!(action.mode_at(level), mode, "{action:?} at {level:?}");
            }
        }
        assert_eq!(LowBatteryAction::from_param(3.0), A::ReturnOrLand);
        assert_eq!(LowBatteryAction::from_param(7.0), A::Warning);
    }

    #[test]
    fn a_reading_that_is_not_a_number_is_ignored() {
        let s = settings();
        let mut m = BatteryMonitor::default();
        m.update(
            PowerReading {
                voltage: f64::NAN,
                current: 1.0,
            },
            TimeUs::ZERO,
            &s,
            true,
        );
        assert_eq!(m.status(&s), None);
    }
}
