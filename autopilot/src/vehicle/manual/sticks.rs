//! One MANUAL_CONTROL sample in PX4's units.

/// Largest magnitude of a MANUAL_CONTROL axis (MAVLink's -1000..1000).
pub const AXIS_MAX: i16 = 1000;

/// The sticks as PX4's `manual_control_setpoint` holds them, each in -1..1: pitch forward
/// and roll right positive, yaw clockwise positive, throttle -1 at the bottom and +1 at the
/// top (PX4 maps MANUAL_CONTROL's z 0..1000 onto -1..1, so 500 is the centre).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sticks {
    /// Pitch stick, forward positive.
    pub pitch: f64,
    /// Roll stick, right positive.
    pub roll: f64,
    /// Throttle stick, -1 (bottom) .. 1 (top), 0 the centre.
    pub throttle: f64,
    /// Yaw stick, clockwise positive.
    pub yaw: f64,
}

impl Sticks {
    /// Centred sticks (throttle at mid-stick): what PX4 flies when the stream has timed out.
    pub const CENTRED: Sticks = Sticks {
        pitch: 0.0,
        roll: 0.0,
        throttle: 0.0,
        yaw: 0.0,
    };

    /// MANUAL_CONTROL's x (pitch), y (roll), z (throttle 0..1000) and r (yaw) as PX4's
    /// mavlink receiver reads them; a field outside -1000..1000 (INT16_MAX marks an axis the
    /// sender does not have) is refused, naming it. A negative throttle is the bottom, as
    /// PX4 constrains it.
    pub fn from_mavlink(x: i16, y: i16, z: i16, r: i16) -> Result<Sticks, String> {
        for (name, v) in [("x", x), ("y", y), ("z", z), ("r", r)] {
            if !(-AXIS_MAX..=AXIS_MAX).contains(&v) {
                return Err(format!(
                    "MANUAL_CONTROL rejected: {name} {v} outside -1000..1000"
                ));
            }
        }
        let unit = |v: i16| f64::from(v) / f64::from(AXIS_MAX);
        Ok(Sticks {
            pitch: unit(x),
            roll: unit(y),
            throttle: unit(z.max(0)) * 2.0 - 1.0,
            yaw: unit(r),
        })
    }

    /// Whether every axis is a number within -1..1 (what the vehicle accepts from anyone
    /// but the link, too).
    pub fn valid(&self) -> bool {
        [self.pitch, self.roll, self.throttle, self.yaw]
            .iter()
            .all(|v| v.is_finite() && v.abs() <= 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mavlink_axes_map_as_px4_reads_them() {
        let s = Sticks::from_mavlink(500, -250, 500, 1000).unwrap();
        assert_eq!((s.pitch, s.roll, s.throttle, s.yaw), (0.5, -0.25, 0.0, 1.0));
        assert_eq!(Sticks::from_mavlink(0, 0, 0, 0).unwrap().throttle, -1.0);
        assert_eq!(Sticks::from_mavlink(0, 0, 1000, 0).unwrap().throttle, 1.0);
        assert_eq!(Sticks::from_mavlink(0, 0, -300, 0).unwrap().throttle, -1.0);
        let e = Sticks::from_mavlink(i16::MAX, 0, 500, 0).unwrap_err();
        assert!(e.contains("x 32767"), "{e}");
        assert!(Sticks::from_mavlink(0, 0, 500, -1001).is_err());
        assert!(Sticks::CENTRED.valid());
        assert!(
            !Sticks {
                pitch: f64::NAN,
                ..Sticks::CENTRED
            }
            .valid()
        );
    }
}
