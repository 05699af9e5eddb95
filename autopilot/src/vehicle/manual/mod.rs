//! Manual flight from MANUAL_CONTROL, as QGroundControl's virtual joystick or a gamepad sends
//! it: the sticks as PX4 reads them, their shaping by PX4's parameters, the stream's
//! freshness (its loss is a failsafe), the setpoints PX4's Position and Altitude modes
//! make of them, and the attitudes, rates and thrusts of its Stabilized, Manual and Acro.

mod acro;
mod attitude;
mod flight;
mod input;
mod shaping;
mod sticks;
mod throttle;

pub(super) use acro::AcroRates;
pub use acro::superexpo;
pub(super) use attitude::{AttitudeFlight, AttitudeLimits, AttitudeMode};
pub(super) use flight::{ManualFlight, ManualLimits, StickMode};
pub(super) use input::ManualInput;
pub use shaping::{deadzone, expo, expo_deadzone};
pub use sticks::Sticks;
pub(super) use throttle::ThrottleCurve;
