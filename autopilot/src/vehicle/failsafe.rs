//! Link-loss failsafes, PX4's way: the link tells the vehicle whose HEARTBEATs it hears
//! ([`VehicleCommand::Heartbeat`](super::VehicleCommand::Heartbeat)), and the vehicle times
//! their silence on its own step clock (never a wall clock, so a run is reproducible and
//! `--speed K` scales the timeouts with the simulation).
//!
//! - Ground station (a MAV_TYPE_GCS heartbeat) silent for COM_DL_LOSS_T: the NAV_DLL_ACT
//!   action, armed in the air only, and only once a ground station has been heard at all
//!   (a vehicle nobody ever connected to does not fail safe, as in PX4).
//! - Sticks (MANUAL_CONTROL) silent for COM_RC_LOSS_T: the NAV_RCL_ACT action (Return by
//!   default, as PX4), in the air only, unless COM_RCL_EXCEPT excepts the mode, and only if
//!   sticks were there when the vehicle armed or came since (PX4's rule: a vehicle flown
//!   without a joystick never loses one).
//! - Onboard controller (MAV_TYPE_ONBOARD_CONTROLLER) silent for COM_OBC_LOSS_T: reported.
//!   Its setpoints are what matters, and their loss (COM_OF_LOSS_T) already ends Offboard.
//! - Formation leader (system 250) silent for FMN_LDR_LOSS_T while the vehicle followed it
//!   in Offboard: Hold, then Land after FMN_LDR_LAND_T more seconds unless the leader is
//!   back or the operator has taken over (any mode change clears the failsafe).

use super::command::Severity;
use super::mode::FlightMode;
use super::state::Vehicle;
use crate::hal::TimeUs;

/// Who a HEARTBEAT came from, as the link classifies it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PeerKind {
    /// MAV_TYPE_GCS: QGroundControl, MAVProxy, MAVSDK, a pymavlink script.
    GroundStation,
    /// MAV_TYPE_ONBOARD_CONTROLLER other than the formation leader: a companion computer.
    OnboardController,
    /// The formation leader (system 250).
    FormationLeader,
}

/// NAV_DLL_ACT, the data-link loss action (PX4's numbers; 0 is PX4's default).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinkLossAction {
    /// 0: report only.
    Disabled,
    /// 1: Hold where the vehicle is.
    Hold,
    /// 2: Return to launch.
    Return,
    /// 3: Land where the vehicle is.
    Land,
}

impl LinkLossAction {
    /// The action NAV_DLL_ACT = `v` selects (unknown values act as disabled; the parameter's
    /// range keeps them out).
    pub fn from_param(v: f64) -> Self {
        match v as i64 {
            1 => LinkLossAction::Hold,
            2 => LinkLossAction::Return,
            3 => LinkLossAction::Land,
            _ => LinkLossAction::Disabled,
        }
    }
}

/// When each kind of peer was last heard, and what its silence has done.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct LinkWatch {
    gcs: Option<TimeUs>,
    gcs_lost: bool,
    companion: Option<TimeUs>,
    companion_lost: bool,
    leader: Option<TimeUs>,
    leader_lost: bool,
    /// Last tick flown in Offboard.
    last_offboard: Option<TimeUs>,
    /// When the leader-loss Hold turns into Land.
    land_at: Option<TimeUs>,
}

/// How far a mode already is along Hold → Return → Land, so a failsafe never backs off a
/// more drastic one in progress.
fn drastic(mode: FlightMode) -> u8 {
    match mode {
        FlightMode::Land => 3,
        FlightMode::Rtl => 2,
        _ => 0,
    }
}

fn age(now: TimeUs, then: TimeUs) -> f64 {
    (now - then).as_secs_f64()
}

impl Vehicle {
    /// A HEARTBEAT of `kind` arrived at `now`.
    pub(super) fn heard(&mut self, kind: PeerKind, now: TimeUs) {
        let w = &mut self.links;
        let (last, lost, name) = match kind {
            PeerKind::GroundStation => (&mut w.gcs, &mut w.gcs_lost, "Ground station link"),
            PeerKind::OnboardController => (
                &mut w.companion,
                &mut w.companion_lost,
                "Onboard controller",
            ),
            PeerKind::FormationLeader => {
                w.land_at = None;
                (&mut w.leader, &mut w.leader_lost, "Formation leader")
            }
        };
        *last = Some(now);
        if std::mem::take(lost) {
            self.say(Severity::Info, format!("{name} regained"));
        }
    }

    /// Checks every link's silence against its timeout and acts on new losses.
    pub(super) fn check_links(&mut self, now: TimeUs) {
        if self.mode == FlightMode::Offboard {
            self.links.last_offboard = Some(now);
        }
        let s = self.settings;
        if let Some(t) = self.links.gcs
            && !self.links.gcs_lost
            && age(now, t) > s.dl_loss
        {
            self.links.gcs_lost = true;
            self.data_link_lost(now);
        }
        if self.manual.newly_lost(now, s.rc_loss) {
            self.manual_control_lost(now);
        }
        if let Some(t) = self.links.companion
            && !self.links.companion_lost
            && age(now, t) > s.companion_loss
        {
            self.links.companion_lost = true;
            self.say(
                Severity::Warning,
                format!("Onboard controller lost for {:.1} s", s.companion_loss),
            );
        }
        if let Some(t) = self.links.leader
            && !self.links.leader_lost
            && age(now, t) > s.leader_loss
        {
            self.links.leader_lost = true;
            self.leader_lost(now, t);
        }
        if let Some(at) = self.links.land_at
            && now >= at
        {
            self.links.land_at = None;
            if self.flying() && self.mode == FlightMode::Hold && self.alarms.failsafe() {
                self.say(
                    Severity::Warning,
                    format!(
                        "Formation leader lost: landing after {:.1} s in Hold (FMN_LDR_LAND_T)",
                        s.leader_land
                    ),
                );
                // Land is never refused: the answer is Accepted
                self.set_mode(FlightMode::Land, now);
                self.alarms.raise_failsafe();
            }
        }
    }

    fn data_link_lost(&mut self, now: TimeUs) {
        let s = self.settings;
        let lost = format!(
            "Ground station link lost for {:.1} s (COM_DL_LOSS_T)",
            s.dl_loss
        );
        let action = LinkLossAction::from_param(s.dll_action);
        self.link_loss_action(&lost, action, "NAV_DLL_ACT", false, now);
    }

    /// MANUAL_CONTROL silent for COM_RC_LOSS_T: NAV_RCL_ACT's action, unless COM_RCL_EXCEPT
    /// excepts the mode (bit 0 Mission, bit 1 Hold, bit 2 Offboard).
    fn manual_control_lost(&mut self, now: TimeUs) {
        let s = self.settings;
        let bit = match self.mode {
            FlightMode::Mission => Some(0),
            FlightMode::Hold => Some(1),
            FlightMode::Offboard => Some(2),
            _ => None,
        };
        let excepted = bit.is_some_and(|b| s.rcl_except & (1 << b) != 0);
        let lost = format!("Manual control lost for {:.1} s (COM_RC_LOSS_T)", s.rc_loss);
        let action = LinkLossAction::from_param(s.rcl_action);
        self.link_loss_action(&lost, action, "NAV_RCL_ACT", excepted, now);
    }

    /// Says `lost` with what is done about it, and does `action` (set by parameter `param`)
    /// if the vehicle flies, the mode is not `excepted` and no stronger mode is on.
    fn link_loss_action(
        &mut self,
        lost: &str,
        action: LinkLossAction,
        param: &str,
        excepted: bool,
        now: TimeUs,
    ) {
        let (what, mode, level) = match action {
            LinkLossAction::Disabled => (format!("{param} 0: no action"), None, 0),
            LinkLossAction::Hold => ("holding position".into(), Some(FlightMode::Hold), 1),
            LinkLossAction::Return => ("returning to launch".into(), Some(FlightMode::Rtl), 2),
            LinkLossAction::Land => ("landing".into(), Some(FlightMode::Land), 3),
        };
        let acts = self.flying() && !excepted && mode.is_some() && level > drastic(self.mode);
        let what = if excepted {
            "no action in this mode (COM_RCL_EXCEPT)".into()
        } else if mode.is_some() && !acts {
            "no action (not flying, or a stronger mode is on)".into()
        } else {
            what
        };
        self.say(Severity::Warning, format!("{lost}: {what}"));
        if !acts {
            return;
        }
        match mode {
            Some(FlightMode::Hold) => self.enter_hold(now, None),
            Some(m) => {
                // RTL and Land are never refused in flight (`acts`): the answer is Accepted
                self.set_mode(m, now);
            }
            None => {}
        }
        self.alarms.raise_failsafe();
    }

    /// The leader, last heard at `last`, has been silent too long.
    fn leader_lost(&mut self, now: TimeUs, last: TimeUs) {
        let s = self.settings;
        let followed = self.links.last_offboard.is_some_and(|t| t >= last);
        let following = self.mode == FlightMode::Offboard
            || (self.mode == FlightMode::Hold && self.alarms.failsafe());
        if !(followed && following && self.flying()) {
            self.say(
                Severity::Info,
                format!("Formation leader lost for {:.1} s", s.leader_loss),
            );
            return;
        }
        if self.mode == FlightMode::Offboard {
            self.enter_hold(now, None);
        }
        self.alarms.raise_failsafe();
        self.links.land_at = Some(now + TimeUs::from_secs_f64(s.leader_land));
        self.say(
            Severity::Warning,
            format!(
                "Formation leader lost for {:.1} s (FMN_LDR_LOSS_T): holding, landing in {:.1} s",
                s.leader_loss, s.leader_land
            ),
        );
    }
}

#[cfg(test)]
#[path = "failsafe_tests.rs"]
pub(super) mod tests;
