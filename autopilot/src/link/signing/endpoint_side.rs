//! The endpoint's side of signing ([`super`]): every frame it sends is sealed by its outlet
//! ([`crate::link::outlet::Outlet::seal`]), every
//! frame it reads was verified in [`crate::link::inbound::decode_datagram_with`],
//! and SETUP_SIGNING is honoured only from loopback while the vehicle is disarmed.

use crate::link::endpoint::Endpoint;
use crate::vehicle::Severity;
use mavlink::dialects::common::SETUP_SIGNING_DATA;
use std::net::SocketAddr;

impl Endpoint {
    /// SETUP_SIGNING from `from`: a new key for the swarm, or a refusal saying why.
    pub(in crate::link) async fn setup_signing(
        &mut self,
        s: &SETUP_SIGNING_DATA,
        from: SocketAddr,
    ) {
        let why = if !from.ip().is_loopback() {
            Some("SETUP_SIGNING refused: only accepted from loopback")
        } else if self.tel().armed {
            Some("SETUP_SIGNING refused: disarm first")
        } else {
            None
        };
        if let Some(why) = why {
            self.text_to(Severity::Error, why, from).await;
            return;
        }
        self.cfg.signing.set_key(s.secret_key, s.initial_timestamp);
        let what = if self.cfg.signing.active() {
            "Signing key set by SETUP_SIGNING"
        } else {
            "Signing off (SETUP_SIGNING with an empty key)"
        };
        self.text_to(Severity::Info, what, from).await;
    }
}
