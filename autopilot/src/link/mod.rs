//! The MAVLink link (DESIGN.md layer 5): per vehicle two UDP endpoints speaking PX4's dialect,
//! translating messages to and from the plain commands and telemetry of [`crate::vehicle`].
//! The only async code of the crate, behind the default-on `link` feature.
