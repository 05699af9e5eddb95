//! The flight pack: a LiPo battery drained by the rotors' electrical power.
//!
//! The motors' shaft power (each rotor's applied torque times its speed) over the motors'
//! and speed controllers' efficiency, plus the avionics, is drawn from a pack whose open-
//! circuit voltage follows a LiPo discharge curve of its state of charge and sags under load
//! through its internal resistance. The power module reads the terminal voltage and the
//! current; how much charge is left the autopilot must estimate, as on a real vehicle.
//!
//! The voltage does not limit the motors: the chapter's rotor model takes torque commands,
//! so a flight is the same whatever the charge (the headless figures do not depend on it).

use autopilot::hal::PowerReading;

/// Open-circuit voltage of one LiPo cell against its state of charge, V: a typical
/// discharge curve at low rate (flat between 20 and 80 %, steep below 10 %).
const CELL_CURVE: [(f64, f64); 13] = [
    (0.00, 3.27),
    (0.05, 3.61),
    (0.10, 3.69),
    (0.15, 3.71),
    (0.20, 3.73),
    (0.30, 3.77),
    (0.40, 3.79),
    (0.50, 3.82),
    (0.60, 3.87),
    (0.70, 3.92),
    (0.80, 3.98),
    (0.90, 4.06),
    (1.00, 4.20),
];

/// The open-circuit voltage of one cell at state of charge `soc` (0..1), V.
pub fn cell_open_circuit_voltage(soc: f64) -> f64 {
    let soc = soc.clamp(0.0, 1.0);
    let k = CELL_CURVE
        .windows(2)
        .position(|w| soc <= w[1].0)
        .unwrap_or(CELL_CURVE.len() - 2);
    let ((s0, v0), (s1, v1)) = (CELL_CURVE[k], CELL_CURVE[k + 1]);
    v0 + (v1 - v0) * (soc - s0) / (s1 - s0)
}

/// A flight pack and what draws from it besides the motors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BatteryParams {
    /// Cells in series.
    pub cells: u32,
    /// Capacity, A·h.
    pub capacity_ah: f64,
    /// Internal resistance of one cell, Ω.
    pub cell_resistance: f64,
    /// Shaft power over electrical power of the motors and their speed controllers.
    pub drive_efficiency: f64,
    /// The avionics' constant draw (autopilot, receivers, sensors), W.
    pub avionics_power: f64,
}

impl Default for BatteryParams {
    /// A 6S 10 A·h LiPo (about 1.3 kg of the X-4's 4.34 kg): 5 mΩ a cell, motors and speed
    /// controllers 80 % efficient, 10 W of avionics.
    fn default() -> Self {
        BatteryParams {
            cells: 6,
            capacity_ah: 10.0,
            cell_resistance: 0.005,
            drive_efficiency: 0.8,
            avionics_power: 10.0,
        }
    }
}

/// PX4 SITL's battery speed-up (SIM_BAT_DRAIN, SIM_BAT_MIN_PCT): the pack drains as if its
/// whole charge lasted `drain_s` seconds at hover, and stops at `min_fraction` of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrainSpeedUp {
    /// How long the full pack lasts at hover, s.
    pub drain_s: f64,
    /// The charge it never falls below, 0..1.
    pub min_fraction: f64,
}

/// The pack's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Battery {
    params: BatteryParams,
    /// Charge drawn since it was full, A·h.
    used_ah: f64,
    /// The current drawn in the last step, A.
    current: f64,
    /// The hover current, A, which the speed-up scales against.
    hover_current: f64,
    speed_up: Option<DrainSpeedUp>,
}

impl Battery {
    /// A full pack on a vehicle whose motors draw `hover_shaft_power` W at hover.
    pub fn full(params: BatteryParams, hover_shaft_power: f64) -> Self {
        let mut b = Battery {
            params,
            used_ah: 0.0,
            current: 0.0,
            hover_current: 0.0,
            speed_up: None,
        };
        b.hover_current = b.current_for(b.electrical_power(hover_shaft_power));
        b
    }

    /// The pack's parameters.
    pub fn params(&self) -> &BatteryParams {
        &self.params
    }

    /// Sets or clears the speed-up.
    pub fn set_speed_up(&mut self, speed_up: Option<DrainSpeedUp>) {
        self.speed_up = speed_up;
    }

    /// The speed-up in force.
    pub fn speed_up(&self) -> Option<DrainSpeedUp> {
        self.speed_up
    }

    /// State of charge, 0..1 (the truth, which no sensor reads).
    pub fn state_of_charge(&self) -> f64 {
        (1.0 - self.used_ah / self.params.capacity_ah).clamp(0.0, 1.0)
    }

    /// The hover current, A.
    pub fn hover_current(&self) -> f64 {
        self.hover_current
    }

    fn electrical_power(&self, shaft_power: f64) -> f64 {
        shaft_power.max(0.0) / self.params.drive_efficiency + self.params.avionics_power
    }

    fn open_circuit_voltage(&self) -> f64 {
        f64::from(self.params.cells) * cell_open_circuit_voltage(self.state_of_charge())
    }

    fn resistance(&self) -> f64 {
        f64::from(self.params.cells) * self.params.cell_resistance
    }

    /// The current that delivers `power` W at the terminals: P = (E − I·R)·I, the smaller
    /// root; a demand beyond the pack's maximum power (E²/4R) draws that maximum.
    fn current_for(&self, power: f64) -> f64 {
        let (e, r) = (self.open_circuit_voltage(), self.resistance());
        let disc = (e * e - 4.0 * r * power).max(0.0);
        (e - disc.sqrt()) / (2.0 * r)
    }

    /// How many times faster than its current the pack drains now: 1 without the speed-up
    /// or at its floor.
    fn drain_scale(&self) -> f64 {
        match self.speed_up {
            Some(s) if self.state_of_charge() > s.min_fraction => {
                self.params.capacity_ah / self.hover_current * 3600.0 / s.drain_s.max(1e-3)
            }
            _ => 1.0,
        }
    }

    /// Draws the motors' `shaft_power` W and the avionics' for `dt` s.
    pub fn step(&mut self, shaft_power: f64, dt: f64) {
        self.current = self.current_for(self.electrical_power(shaft_power));
        let used = self.used_ah + self.current * self.drain_scale() * dt / 3600.0;
        self.used_ah = match self.speed_up {
            None => used,
            Some(s) => {
                // the floor stops the drain, it never refills a pack already below it
                let floor = (1.0 - s.min_fraction.clamp(0.0, 1.0)) * self.params.capacity_ah;
                used.min(floor.max(self.used_ah))
            }
        }
        .min(self.params.capacity_ah);
    }

    /// What the power module reads now. Sped up, it reads the current that drains the pack
    /// that fast (as if the pack were that much smaller), so a charge counted from the
    /// current agrees with the voltage; the sag stays the true current's.
    pub fn reading(&self) -> PowerReading {
        PowerReading {
            voltage: self.open_circuit_voltage() - self.current * self.resistance(),
            current: self.current * self.drain_scale(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::VehicleParams;

    fn hover_shaft_power() -> f64 {
        VehicleParams::default().hover_shaft_power()
    }

    #[test]
    fn the_cell_curve_runs_from_empty_to_full() {
        assert!((cell_open_circuit_voltage(1.0) - 4.2).abs() < 1e-12);
        assert!((cell_open_circuit_voltage(0.0) - 3.27).abs() < 1e-12);
        assert!((cell_open_circuit_voltage(0.55) - 3.845).abs() < 1e-12);
        // monotonic
        let v: Vec<f64> = (0..=100)
            .map(|k| cell_open_circuit_voltage(k as f64 / 100.0))
            .collect();
        assert!(v.windows(2).all(|w| w[1] > w[0]));
    }

    #[test]
    fn the_x4_hovers_33_minutes_on_a_full_pack() {
        // 4 rotors × 0.0887 N·m × 897 rad/s = 318 W of shaft power
        let shaft = hover_shaft_power();
        assert!((shaft - 318.2).abs() < 0.5, "{shaft}");
        let mut b = Battery::full(BatteryParams::default(), shaft);
        b.step(shaft, 0.0);
        let r = b.reading();
        // 408 W from a full 25.2 V pack: 16.3 A, 0.49 V of sag
        assert!((r.current - 16.5).abs() < 0.5, "{r:?}");
        assert!(
            (r.voltage - (25.2 - r.current * 0.03)).abs() < 1e-9,
            "{r:?}"
        );
        let dt = 0.1;
        let (mut t, mut t_low) = (0.0, None);
        while b.state_of_charge() > 0.0 {
            b.step(shaft, dt);
            t += dt;
            if t_low.is_none() && b.state_of_charge() < 0.15 {
                t_low = Some(t);
            }
        }
        let (minutes, low) = (t / 60.0, t_low.unwrap() / 60.0);
        println!("hover: empty after {minutes:.1} min, 15 % left after {low:.1} min");
        assert!((32.5..33.5).contains(&minutes), "{minutes}");
        assert!((28.0..29.0).contains(&low), "{low}");
    }

    #[test]
    fn the_speed_up_drains_the_pack_in_its_time_and_stops_at_its_floor() {
        let shaft = hover_shaft_power();
        let mut b = Battery::full(BatteryParams::default(), shaft);
        b.set_speed_up(Some(DrainSpeedUp {
            drain_s: 60.0,
            min_fraction: 0.5,
        }));
        for _ in 0..15_000 {
            b.step(shaft, 1e-3);
        }
        // 15 s of the 60 s: a quarter gone (within the curve's effect on the current)
        assert!(
            (b.state_of_charge() - 0.75).abs() < 0.01,
            "{}",
            b.state_of_charge()
        );
        for _ in 0..60_000 {
            b.step(shaft, 1e-3);
        }
        assert!((b.state_of_charge() - 0.5).abs() < 1e-9);
        // a floor raised above the charge left does not refill the pack
        b.set_speed_up(Some(DrainSpeedUp {
            drain_s: 60.0,
            min_fraction: 0.8,
        }));
        b.step(shaft, 1e-3);
        assert!((b.state_of_charge() - 0.5).abs() < 1e-9);
    }

    #[test]
    fn a_demand_beyond_the_packs_power_draws_its_maximum() {
        let mut b = Battery::full(BatteryParams::default(), hover_shaft_power());
        b.step(1e9, 1e-3);
        let r = b.reading();
        assert!(r.current.is_finite() && r.voltage.is_finite());
        // half the open-circuit voltage: the most power a pack delivers
        assert!((r.voltage - 25.2 / 2.0).abs() < 1e-3, "{r:?}");
    }
}
