//! Geodetic positions from the world frame: a local tangent plane at the geodetic origin.
//!
//! The world frame is NED with its origin at a fixed geodetic point (PX4 SITL's default
//! 47.397742 N, 8.545594 E, 488 m AMSL). Positions convert with the WGS-84 radii of curvature
//! at the origin's latitude: exact to millimetres over the few hundred metres a
//! formation flies, and the same formula both ways, so a round trip is lossless to rounding.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// WGS-84 semi-major axis, m.
const WGS84_A: f64 = 6_378_137.0;
/// WGS-84 first eccentricity squared.
const WGS84_E2: f64 = 6.694_379_990_141_316e-3;

/// A geodetic position: latitude and longitude in degrees, altitude above mean sea level in m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Geodetic {
    /// Latitude, degrees north.
    pub lat_deg: f64,
    /// Longitude, degrees east.
    pub lon_deg: f64,
    /// Altitude above mean sea level, m.
    pub alt_m: f64,
}

/// The tangent plane at a geodetic origin, converting world NED to geodetic and back.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TangentPlane {
    origin: Geodetic,
    /// Meridian radius of curvature at the origin, m.
    r_north: f64,
    /// Prime-vertical radius times cos(latitude), m (metres per radian of longitude).
    r_east: f64,
}

impl Default for TangentPlane {
    /// The PX4 SITL default origin.
    fn default() -> Self {
        TangentPlane::new(Geodetic {
            lat_deg: 47.397_742,
            lon_deg: 8.545_594,
            alt_m: 488.0,
        })
    }
}

impl TangentPlane {
    /// The plane tangent at `origin`.
    pub fn new(origin: Geodetic) -> Self {
        let phi = origin.lat_deg.to_radians();
        let s2 = phi.sin().powi(2);
        let w = (1.0 - WGS84_E2 * s2).sqrt();
        TangentPlane {
            origin,
            r_north: WGS84_A * (1.0 - WGS84_E2) / (w * w * w),
            r_east: WGS84_A / w * phi.cos(),
        }
    }

    /// The geodetic origin (world NED zero).
    pub fn origin(&self) -> Geodetic {
        self.origin
    }

    /// The geodetic position of world point `ned` (m).
    pub fn to_geodetic(&self, ned: &Vector3<f64>) -> Geodetic {
        Geodetic {
            lat_deg: self.origin.lat_deg + (ned.x / self.r_north).to_degrees(),
            lon_deg: self.origin.lon_deg + (ned.y / self.r_east).to_degrees(),
            alt_m: self.origin.alt_m - ned.z,
        }
    }

    /// The world point (NED, m) of geodetic position `g`.
    pub fn to_ned(&self, g: &Geodetic) -> Vector3<f64> {
        Vector3::new(
            (g.lat_deg - self.origin.lat_deg).to_radians() * self.r_north,
            (g.lon_deg - self.origin.lon_deg).to_radians() * self.r_east,
            self.origin.alt_m - g.alt_m,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_degree_of_latitude_is_about_111_km_and_round_trips() {
        let tp = TangentPlane::default();
        let g = tp.to_geodetic(&Vector3::new(1000.0, -500.0, -20.0));
        assert!((g.alt_m - 508.0).abs() < 1e-9);
        let back = tp.to_ned(&g);
        assert!((back - Vector3::new(1000.0, -500.0, -20.0)).norm() < 1e-6);
        let north = tp.to_ned(&Geodetic {
            lat_deg: 48.397_742,
            ..tp.origin()
        });
        assert!((north.x - 111_200.0).abs() < 200.0, "{}", north.x);
    }
}
