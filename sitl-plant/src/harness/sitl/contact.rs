//! Crashes the SITL world sees and the flight code cannot: a hard ground impact (the plant's
//! crash record) and two vehicles whose rotor discs touch. Each is reported once to the
//! vehicle that suffered it ([`Impact`]), which says so and goes into emergency.
//!
//! Contact distance: two X-4s touch when their centres are closer than the sum of their
//! rotor-tip radii (arm length + rotor radius: 0.315 + 0.165 = 0.48 m each, so 0.96 m for a
//! pair), measured in 3-D, a sphere around each airframe rather than its flat disc so
//! that a vehicle passing right over another counts too. A pair is reported again only
//! after it has separated.

use crate::harness::world::SimAgent;
use autopilot::vehicle::Impact;
use std::collections::HashSet;

/// What has been reported already.
#[derive(Debug, Clone, Default)]
pub struct ContactWatch {
    grounded: Vec<bool>,
    touching: HashSet<(usize, usize)>,
}

/// Rotor-tip radius of `a`'s airframe, m: the reach of its rotors from its centre.
pub fn tip_radius(a: &SimAgent) -> f64 {
    let p = a.body.params();
    p.arm_length + p.rotor_radius
}

impl ContactWatch {
    /// The new crashes among `agents` since the last call, as (vehicle index, impact) with
    /// the other vehicle given by index (the caller knows the system ids).
    pub fn check(&mut self, agents: &[SimAgent]) -> Vec<(usize, Impact, Option<usize>)> {
        let mut out = Vec::new();
        self.grounded.resize(agents.len(), false);
        for (i, (a, seen)) in agents.iter().zip(self.grounded.iter_mut()).enumerate() {
            if let Some(c) = a.body.crash()
                && !*seen
            {
                *seen = true;
                let hit = Impact::Ground {
                    speed: c.speed,
                    tilt: c.tilt,
                };
                out.push((i, hit, None));
            }
        }
        // sweep along north: only pairs closer than the widest contact distance in x are
        // measured, O(N log N) for a spread-out swarm
        let reach = 2.0 * agents.iter().map(tip_radius).fold(0.0, f64::max);
        let mut order: Vec<usize> = (0..agents.len()).collect();
        let x = |i: usize| agents.get(i).map_or(0.0, |a| a.body.state().position.x);
        order.sort_by(|&a, &b| x(a).total_cmp(&x(b)));
        let mut now = HashSet::new();
        for (k, &i) in order.iter().enumerate() {
            for &j in order.iter().skip(k + 1) {
                if x(j) - x(i) > reach {
                    break;
                }
                let (Some(a), Some(b)) = (agents.get(i), agents.get(j)) else {
                    continue;
                };
                let (sa, sb) = (a.body.state(), b.body.state());
                let d = sb.position - sa.position;
                let distance = d.norm();
                if distance >= tip_radius(a) + tip_radius(b) {
                    continue;
                }
                let pair = (i.min(j), i.max(j));
                now.insert(pair);
                if self.touching.contains(&pair) {
                    continue;
                }
                let closing = if distance > 0.0 {
                    -(sb.velocity - sa.velocity).dot(&d) / distance
                } else {
                    (sb.velocity - sa.velocity).norm()
                };
                let hit = |other| Impact::Vehicle {
                    other,
                    distance,
                    closing,
                };
                // the system id is filled in by the caller; 0 here
                out.push((i, hit(0), Some(j)));
                out.push((j, hit(0), Some(i)));
            }
        }
        self.touching = now;
        out
    }
}
