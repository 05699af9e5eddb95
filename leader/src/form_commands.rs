//! The formation leader's COMMAND_LONG commands (docs/formation-leader.md), in MAVLink's
//! user range MAV_CMD_USER_1..5 (31010-31014), read without sockets: a ground station
//! engages and disengages the formation, reassigns its leader, adds and removes vehicles.

use crate::params::list;
use mavlink::dialects::common::{self as mav, MavCmd};

/// What a ground station asks of the formation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FormCommand {
    /// MAV_CMD_USER_1 (31010): engage; vehicles on the ground are armed and take off.
    Engage,
    /// MAV_CMD_USER_2 (31011): disengage; every streamed vehicle is put in Hold.
    Disengage,
    /// MAV_CMD_USER_3 (31012), param1 = system id: that vehicle becomes the leader.
    Leader(u8),
    /// MAV_CMD_USER_4 (31013), param1 = system id: that vehicle joins.
    Add(u8),
    /// MAV_CMD_USER_5 (31014), param1 = system id: that vehicle leaves and holds.
    Remove(u8),
}

/// The command ids, in the order of [`FormCommand`].
pub const FORM_COMMANDS: [MavCmd; 5] = [
    MavCmd::MAV_CMD_USER_1,
    MavCmd::MAV_CMD_USER_2,
    MavCmd::MAV_CMD_USER_3,
    MavCmd::MAV_CMD_USER_4,
    MavCmd::MAV_CMD_USER_5,
];

/// `Ok(None)` if `c` is none of the formation's commands; an error naming the parameter if
/// it is one with a system id that is not a vehicle of `vehicles`.
pub fn parse(c: &mav::COMMAND_LONG_DATA, vehicles: &[u8]) -> Result<Option<FormCommand>, String> {
    let sysid = |what: &str| -> Result<u8, String> {
        let v = c.param1;
        if v.is_finite() && v.fract() == 0.0 && (1.0..=255.0).contains(&v) {
            let id = v as u8;
            if vehicles.contains(&id) {
                return Ok(id);
            }
        }
        Err(format!(
            "{what}: param1 (system id) {} is not a vehicle of the formation ({})",
            c.param1,
            list(vehicles)
        ))
    };
    Ok(Some(match c.command {
        MavCmd::MAV_CMD_USER_1 => FormCommand::Engage,
        MavCmd::MAV_CMD_USER_2 => FormCommand::Disengage,
        MavCmd::MAV_CMD_USER_3 => FormCommand::Leader(sysid("reassign leader")?),
        MavCmd::MAV_CMD_USER_4 => FormCommand::Add(sysid("add vehicle")?),
        MavCmd::MAV_CMD_USER_5 => FormCommand::Remove(sysid("remove vehicle")?),
        _ => return Ok(None),
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cmd(command: MavCmd, param1: f32) -> mav::COMMAND_LONG_DATA {
        mav::COMMAND_LONG_DATA {
            command,
            param1,
            target_system: 250,
            target_component: 191,
            ..Default::default()
        }
    }

    #[test]
    fn the_user_commands_are_the_formations_and_name_a_bad_system_id() {
        let v = [1, 2, 3];
        assert_eq!(
            parse(&cmd(MavCmd::MAV_CMD_USER_1, f32::NAN), &v),
            Ok(Some(FormCommand::Engage))
        );
        assert_eq!(
            parse(&cmd(MavCmd::MAV_CMD_USER_3, 2.0), &v),
            Ok(Some(FormCommand::Leader(2)))
        );
        assert_eq!(
            parse(&cmd(MavCmd::MAV_CMD_USER_5, 3.0), &v),
            Ok(Some(FormCommand::Remove(3)))
        );
        for bad in [0.0, 4.0, 2.5, f32::NAN, 1e9] {
            let e = parse(&cmd(MavCmd::MAV_CMD_USER_4, bad), &v).unwrap_err();
            assert!(e.contains("add vehicle: param1"), "{e}");
        }
        assert_eq!(parse(&cmd(MavCmd::MAV_CMD_NAV_TAKEOFF, 0.0), &v), Ok(None));
        assert_eq!(FORM_COMMANDS[0] as u32, 31010);
        assert_eq!(FORM_COMMANDS[4] as u32, 31014);
    }
}
