//! Which UDP ports each vehicle binds and pushes to (DESIGN.md §5), distinct for any swarm.
//!
//! PX4's layout: vehicle i binds its API link on 14580+i and pushes to 14540+i (where MAVSDK
//! listens), and binds its GCS link on 18570+i and pushes to 14550 (QGroundControl). From
//! i = 40 on, 14540+i is another vehicle's API port; so when the swarm is that large the bound
//! blocks move above every push target, and the start-up table shows where.

use std::net::{IpAddr, SocketAddr};

/// PX4's first API bind port.
pub const API_BIND_BASE: u16 = 14580;
/// PX4's first API push port (MAVSDK's default listen port).
pub const API_PUSH_BASE: u16 = 14540;
/// PX4's first GCS bind port.
pub const GCS_BIND_BASE: u16 = 18570;
/// The ground stations' port.
pub const GCS_PUSH: u16 = 14550;

/// The ports of one vehicle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VehiclePorts {
    /// Vehicle index (0-based).
    pub index: usize,
    /// MAVLink system id (index + 1).
    pub system_id: u8,
    /// API link: bound here...
    pub api_bind: SocketAddr,
    /// ... and pushing here.
    pub api_push: SocketAddr,
    /// GCS link: bound here...
    pub gcs_bind: SocketAddr,
    /// ... and pushing here.
    pub gcs_push: SocketAddr,
}

/// Why no port plan fits.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PortError {
    /// Too many vehicles for 8-bit system ids (1..=254; 250 is the formation leader's).
    #[error(
        "{0} vehicles: MAVLink system ids allow at most 249 (ids 1-249; 250 is the formation leader)"
    )]
    TooManyVehicles(usize),
    /// The blocks do not fit below port 65535.
    #[error("ports for {n} vehicles with offset {offset} do not fit below 65535")]
    NoRoom {
        /// Vehicles.
        n: usize,
        /// Port offset.
        offset: u16,
    },
}

/// Every vehicle's ports, and whether the bound blocks had to move.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PortPlan {
    /// One entry per vehicle.
    pub vehicles: Vec<VehiclePorts>,
    /// The bound blocks differ from PX4's layout (large swarm).
    pub moved: bool,
}

fn overlaps(a: (u32, u32), b: (u32, u32)) -> bool {
    a.0 < b.1 && b.0 < a.1
}

impl PortPlan {
    /// The plan for `n` vehicles, every port shifted by `offset`, bound on `bind`; pushes go to
    /// `push_host` (127.0.0.1 normally, or `bind` if it is a specific address).
    pub fn new(n: usize, offset: u16, bind: IpAddr, push_host: IpAddr) -> Result<Self, PortError> {
        if n > 249 {
            return Err(PortError::TooManyVehicles(n));
        }
        let nn = n as u32;
        let o = u32::from(offset);
        let push = (
            u32::from(API_PUSH_BASE) + o,
            u32::from(API_PUSH_BASE) + o + nn,
        );
        let gcs_push = (u32::from(GCS_PUSH) + o, u32::from(GCS_PUSH) + o + 1);
        let mut api = (
            u32::from(API_BIND_BASE) + o,
            u32::from(API_BIND_BASE) + o + nn,
        );
        let mut gcs = (
            u32::from(GCS_BIND_BASE) + o,
            u32::from(GCS_BIND_BASE) + o + nn,
        );
        let clash = |b: (u32, u32), others: &[(u32, u32)]| others.iter().any(|x| overlaps(b, *x));
        let mut moved = false;
        if clash(api, &[push, gcs_push, gcs]) {
            // the first free block above every push target
            api = (push.1.max(gcs_push.1), push.1.max(gcs_push.1) + nn);
            moved = true;
        }
        if clash(gcs, &[push, gcs_push, api]) {
            let start = api.1.max(push.1);
            gcs = (start, start + nn);
            moved = true;
        }
        if gcs.1.max(api.1).max(push.1) > 65_536 {
            return Err(PortError::NoRoom { n, offset });
        }
        let at = |ip: IpAddr, p: u32| SocketAddr::new(ip, p as u16);
        let vehicles = (0..n)
            .map(|i| {
                let k = i as u32;
                VehiclePorts {
                    index: i,
                    system_id: (i + 1) as u8,
                    api_bind: at(bind, api.0 + k),
                    api_push: at(push_host, push.0 + k),
                    gcs_bind: at(bind, gcs.0 + k),
                    gcs_push: at(push_host, gcs_push.0),
                }
            })
            .collect();
        Ok(PortPlan { vehicles, moved })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    fn lo() -> IpAddr {
        IpAddr::from([127, 0, 0, 1])
    }

    #[test]
    fn small_swarms_use_px4_ports_and_large_ones_stay_distinct() {
        let p = PortPlan::new(3, 0, lo(), lo()).unwrap();
        assert!(!p.moved);
        assert_eq!(p.vehicles[2].api_bind.port(), 14582);
        assert_eq!(p.vehicles[2].api_push.port(), 14542);
        assert_eq!(p.vehicles[2].gcs_bind.port(), 18572);
        assert_eq!(p.vehicles[2].gcs_push.port(), 14550);
        assert_eq!(p.vehicles[2].system_id, 3);
        for n in [40, 41, 100, 249] {
            for offset in [0, 1000, 30_000] {
                let p = PortPlan::new(n, offset, lo(), lo()).unwrap();
                assert_eq!(p.moved, n > 40, "n={n}");
                let bound: Vec<u16> = p
                    .vehicles
                    .iter()
                    .flat_map(|v| [v.api_bind.port(), v.gcs_bind.port()])
                    .collect();
                let pushed: HashSet<u16> = p
                    .vehicles
                    .iter()
                    .flat_map(|v| [v.api_push.port(), v.gcs_push.port()])
                    .collect();
                let unique: HashSet<u16> = bound.iter().copied().collect();
                assert_eq!(unique.len(), bound.len(), "n={n}");
                assert!(unique.is_disjoint(&pushed), "n={n}");
            }
        }
        assert!(PortPlan::new(250, 0, lo(), lo()).is_err());
        assert!(PortPlan::new(100, 60_000, lo(), lo()).is_err());
    }
}
