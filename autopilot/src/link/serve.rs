//! Every vehicle's two links, bound and run until shutdown, and the one thread that streams
//! their telemetry.

use super::component_metadata::{default_log_dir, default_sandbox};
use super::endpoint::{EndpointConfig, VehicleFiles, run};
use super::host::VehicleLink;
use super::outlet::Outlet;
use super::ports::PortPlan;
use super::rates::LinkKind;
use super::signing::Signing;
use super::streamer::{self, VehicleOutlets};
use super::tlog::Tlog;
use crate::vehicle::TangentPlane;
use std::path::PathBuf;
use std::sync::Arc;
use tokio::net::UdpSocket;
use tokio::sync::watch;
use tokio::task::JoinSet;

/// The bound sockets of one vehicle: (API, GCS).
pub type VehicleSockets = (UdpSocket, UdpSocket);

/// Binds every port of `plan`, or fails naming the port that is taken.
pub async fn bind(plan: &PortPlan) -> std::io::Result<Vec<VehicleSockets>> {
    let mut out = Vec::with_capacity(plan.vehicles.len());
    for v in &plan.vehicles {
        let open = |a| async move {
            UdpSocket::bind(a)
                .await
                .map_err(|e| std::io::Error::new(e.kind(), format!("cannot bind {a}: {e}")))
        };
        out.push((open(v.api_bind).await?, open(v.gcs_bind).await?));
    }
    Ok(out)
}

/// Runs every link of `plan` on its sockets until `shutdown` turns true. Each vehicle's GCS
/// link writes `vehicle-<sysid>.tlog` into `tlog_dir` when given.
pub async fn serve(
    plan: &PortPlan,
    sockets: Vec<VehicleSockets>,
    links: Vec<VehicleLink>,
    plane: TangentPlane,
    tlog_dir: Option<PathBuf>,
    shutdown: watch::Receiver<bool>,
) -> std::io::Result<()> {
    let off = Arc::new(Signing::off());
    serve_signed(plan, sockets, links, plane, tlog_dir, off, &[], shutdown).await
}

/// [`serve`] with the swarm's MAVLink 2 signing (its timestamp is saved next to the key when
/// every link has stopped) and what each vehicle serves over FTP, in `plan`'s order (a
/// vehicle beyond `files` gets an empty sandbox of its own in the temporary directory).
#[allow(clippy::too_many_arguments)]
pub async fn serve_signed(
    plan: &PortPlan,
    sockets: Vec<VehicleSockets>,
    links: Vec<VehicleLink>,
    plane: TangentPlane,
    tlog_dir: Option<PathBuf>,
    signing: Arc<Signing>,
    files: &[Arc<VehicleFiles>],
    shutdown: watch::Receiver<bool>,
) -> std::io::Result<()> {
    let mut tasks = JoinSet::new();
    let mut outlets: Vec<Option<VehicleOutlets>> = Vec::new();
    let mut due = None;
    for ((v, (api, gcs)), link) in plan.vehicles.iter().zip(sockets).zip(links) {
        let files = files.get(v.index).cloned().unwrap_or_else(|| {
            Arc::new(VehicleFiles {
                sandbox: default_sandbox(v.system_id),
                metadata: Arc::default(),
                general_crc: 0,
                logs: default_log_dir(v.system_id),
            })
        });
        let tlog = match &tlog_dir {
            Some(dir) => Some(Tlog::create(
                &dir.join(format!("vehicle-{}.tlog", v.system_id)),
            )?),
            None => None,
        };
        let api_link = VehicleLink {
            telemetry: link.telemetry.clone(),
            outbox: link.outbox.clone(),
            requests: link.requests.clone(),
            streams: link.streams.clone(),
            due: link.due.clone(),
        };
        due.get_or_insert_with(|| link.due.clone());
        let cfg = |kind, push| EndpointConfig {
            index: v.index,
            kind,
            push,
            plane,
            signing: signing.clone(),
            leader_system: plan.leader_system,
            files: files.clone(),
        };
        // the streamer sends on a second handle of the same socket
        let outlet = |sock: UdpSocket, kind, push, tlog| -> std::io::Result<_> {
            let std = sock.into_std()?;
            let out = Outlet::new(kind, plane, signing.clone(), std.try_clone()?, push, tlog);
            Ok((UdpSocket::from_std(std)?, Arc::new(out)))
        };
        let (api, api_out) = outlet(api, LinkKind::Api, v.api_push, None)?;
        let (gcs, gcs_out) = outlet(gcs, LinkKind::Gcs, v.gcs_push, tlog)?;
        if outlets.len() <= v.index {
            outlets.resize(v.index + 1, None);
        }
        if let Some(slot) = outlets.get_mut(v.index) {
            *slot = Some([api_out.clone(), gcs_out.clone()]);
        }
        tasks.spawn(run(
            cfg(LinkKind::Api, v.api_push),
            api,
            api_link,
            api_out,
            shutdown.clone(),
        ));
        tasks.spawn(run(
            cfg(LinkKind::Gcs, v.gcs_push),
            gcs,
            link,
            gcs_out,
            shutdown.clone(),
        ));
    }
    let sender = match &due {
        Some(q) => Some(streamer::spawn(q.clone(), outlets)?),
        None => None,
    };
    while tasks.join_next().await.is_some() {}
    if let (Some(q), Some(s)) = (due, sender) {
        q.close();
        if s.join().is_err() {
            tracing::warn!("the telemetry sender panicked");
        }
    }
    signing.save()
}
