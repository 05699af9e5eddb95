//! MAV_CMD_DO_ORBIT, as PX4 takes it: a mode switch to Orbit (accepted in any state a mode
//! change is, as PX4's commander does; on the ground the mode is set and arming in it is
//! refused), then the orbit's parameters for the flight task.

use super::MAX_REACH;
use crate::hal::TimeUs;
use crate::vehicle::Geodetic;
use crate::vehicle::command::{Altitude, Response};
use crate::vehicle::guidance::Guide;
use crate::vehicle::mode::FlightMode;
use crate::vehicle::orbit::{Orbit, OrbitRequest, OrbitYaw};
use crate::vehicle::state::Vehicle;
use nalgebra::Vector2;

impl Vehicle {
    /// Orbit with what the command sets; the rest as the orbit in progress, or PX4's
    /// defaults.
    pub(super) fn orbit(
        &mut self,
        radius: Option<f64>,
        speed: Option<f64>,
        yaw_behaviour: Option<f64>,
        center: Option<(f64, f64)>,
        altitude: Option<Altitude>,
        now: TimeUs,
    ) -> Response {
        let here = self.here();
        let center = match center {
            None => None,
            Some((lat, lon)) if lat.abs() > 90.0 || lon.abs() > 180.0 => {
                return Response::Denied(
                    "Orbit denied: centre latitude or longitude out of range".into(),
                );
            }
            Some((lat_deg, lon_deg)) => {
                let p = self.cfg.plane.to_ned(&Geodetic {
                    lat_deg,
                    lon_deg,
                    alt_m: self.cfg.plane.origin().alt_m,
                });
                if (p.xy() - here.xy()).norm() > MAX_REACH {
                    return Response::Denied(format!(
                        "Orbit denied: centre more than {MAX_REACH} m away"
                    ));
                }
                Some(Vector2::new(p.x, p.y))
            }
        };
        let z = match altitude {
            None => None,
            Some(Altitude::Amsl(a)) => Some(self.cfg.plane.origin().alt_m - a),
            Some(Altitude::AboveHome(h)) => Some(self.origins.home().z - h),
        };
        // PX4 reads an unknown behaviour as its default case, front to centre
        let yaw = yaw_behaviour.map(|v| OrbitYaw::from_mav(v).unwrap_or(OrbitYaw::FrontToCenter));
        let req = OrbitRequest {
            radius,
            speed,
            yaw,
            center,
            z,
        };
        let current = match (self.mode, self.guide) {
            (FlightMode::Orbit, Guide::Orbit(o)) => Some(o),
            _ => None,
        };
        let limits = self.settings.leg_limits(self.cruise());
        let orbit = Orbit::command(
            current.as_ref(),
            &req,
            here,
            self.yaw(),
            &self.settings.orbit,
            &limits,
            now,
        );
        if let Some(why) = self.orbit_outside_fence(&orbit) {
            return Response::Denied(format!("Orbit denied: circle {why}"));
        }
        self.mode = FlightMode::Orbit;
        self.offboard.reset();
        self.alarms.clear_failsafe();
        if self.flying() {
            self.guide = Guide::Orbit(orbit);
        }
        Response::Accepted
    }

    /// Whether any point of the orbit's circle lies beyond the geofence, named.
    fn orbit_outside_fence(&self, orbit: &Orbit) -> Option<String> {
        let s = orbit.status();
        let home = self.origins.home();
        let away = s.center.xy() - home.xy();
        let dir = if away.norm() > 1e-6 {
            away / away.norm()
        } else {
            Vector2::new(1.0, 0.0)
        };
        let far = s.center.xy() + dir * s.radius.abs();
        self.outside_fence(&nalgebra::Vector3::new(far.x, far.y, s.center.z))
    }
}
