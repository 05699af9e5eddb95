//! Bad input for MAVLink's log protocol: a fuzz harness over the log request decoder and
//! one link's log server, socket-free. Hostile LOG_REQUEST_LIST / LOG_REQUEST_DATA /
//! LOG_REQUEST_END / LOG_ERASE frames (random ids, offsets and counts up to `u32::MAX`,
//! ranges backwards, frames cut short, bits flipped) go through the link's own datagram
//! decoder ([`decode_datagram`]) and [`request_of`] into a [`LogServer`] over a real log
//! folder ([`DirStore`]) holding three logs, erased now and then and filled again.
//!
//! Nothing may panic; no poll sends more than its budget; every reply is well-formed: a
//! LOG_ENTRY's id within the list (or the one entry saying there are none), a LOG_DATA's
//! count at most 90 with its bytes those of the file at that offset; and a request's
//! replies end (never more than one past the bytes it may send). Afterwards an ordinary
//! listing and download give back the logs byte for byte.
//!
//! The default budget (20,000 requests) runs inside `cargo test`; run it long with
//! `X4_FUZZ_CASES=1000000 X4_FUZZ_SEED=7 cargo test -p x4-tests --test fuzz_log_request -- --nocapture`.

use autopilot::link::frames::encode;
use autopilot::link::inbound::{Decoded, decode_datagram};
use autopilot::link::log_transfer::{
    CHUNK, DirStore, LogReply, LogRequest, LogServer, log_path, request_of,
};
use mavlink::dialects::common::{self as mav, MavMessage};
use std::path::Path;
use std::time::Instant;

use x4_tests::{Rng, ScratchDir, fuzz_cases, fuzz_seed};

/// Polls per tick in the link.
const BUDGET: usize = 8;

/// Three logs of 0, 1000 and 9000 bytes, in two date folders.
fn fill(root: &Path) -> Vec<Vec<u8>> {
    let sizes = [0usize, 1000, 9000];
    let mut all = Vec::new();
    for (k, n) in sizes.iter().enumerate() {
        let bytes: Vec<u8> = (0..*n).map(|i| ((i * 13 + k) % 256) as u8).collect();
        let path = log_path(root, 1_800_000_000 + k as u64 * 50_000);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, &bytes).unwrap();
        all.push(bytes);
    }
    all
}

fn hostile_number(rng: &mut Rng) -> u32 {
    match rng.below(6) {
        0 => 0,
        1 => u32::MAX - rng.below(3) as u32,
        2 => rng.below(10_000) as u32,
        3 => 90 * rng.below(120) as u32,
        _ => rng.next() as u32,
    }
}

fn hostile_request(rng: &mut Rng) -> MavMessage {
    let system = if rng.chance(90) { 1 } else { rng.next() as u8 };
    let component = if rng.chance(90) { 1 } else { rng.next() as u8 };
    match rng.below(10) {
        0..=2 => MavMessage::LOG_REQUEST_LIST(mav::LOG_REQUEST_LIST_DATA {
            start: hostile_number(rng) as u16,
            end: if rng.chance(50) {
                0xFFFF
            } else {
                hostile_number(rng) as u16
            },
            target_system: system,
            target_component: component,
        }),
        3..=7 => MavMessage::LOG_REQUEST_DATA(mav::LOG_REQUEST_DATA_DATA {
            ofs: hostile_number(rng),
            count: hostile_number(rng),
            id: if rng.chance(80) {
                rng.below(4) as u16
            } else {
                rng.next() as u16
            },
            target_system: system,
            target_component: component,
        }),
        8 => MavMessage::LOG_REQUEST_END(mav::LOG_REQUEST_END_DATA {
            target_system: system,
            target_component: component,
        }),
        _ => MavMessage::LOG_ERASE(mav::LOG_ERASE_DATA {
            target_system: system,
            target_component: component,
        }),
    }
}

/// The request as the wire carries it, at times cut short or bit-flipped; what the link's
/// decoder and [`request_of`] make of it.
fn through_the_decoder(rng: &mut Rng, msg: &MavMessage) -> Option<LogRequest> {
    let mut frame = encode(255, 190, rng.next() as u8, msg);
    match rng.below(8) {
        0 => frame.truncate(rng.below(frame.len())),
        1 => {
            let i = rng.below(frame.len());
            frame[i] ^= 1 << rng.below(8);
        }
        _ => {}
    }
    decode_datagram(&frame, 1)
        .into_iter()
        .find_map(|f| match f.decoded {
            Decoded::Message(m) => request_of(&m),
            _ => None,
        })
}

#[test]
fn hostile_log_requests_get_well_formed_bounded_replies() {
    let seed = fuzz_seed(0x106_F022_u64);
    let base = ScratchDir::new("fuzz-log");
    let root = base.0.clone();
    let mut logs = fill(&root);
    let mut server = LogServer::new(DirStore::new(root.clone()));
    let mut rng = Rng(seed | 1);
    let n = fuzz_cases();
    let t0 = Instant::now();
    let (mut decoded, mut entries, mut chunks) = (0usize, 0usize, 0usize);
    // the logs as the last list showed them (a list is a snapshot)
    let mut listed: Option<Vec<Vec<u8>>> = None;
    for i in 0..n {
        let msg = hostile_request(&mut rng);
        let Some(req) = through_the_decoder(&mut rng, &msg) else {
            continue;
        };
        decoded += 1;
        let limit = match req {
            LogRequest::Data { count, .. } => (count as usize).min(10_000) / CHUNK + 2,
            _ => 0xFFFF + 2,
        };
        let _refused = server.handle(req);
        match req {
            // PX4 keeps its snapshot for a re-request of no more entries than it holds
            LogRequest::List { start, end } => {
                let held = listed.as_ref().map(Vec::len);
                if held.is_none_or(|h| usize::from(end.saturating_sub(start)) > h) {
                    listed = Some(logs.clone());
                }
            }
            LogRequest::End => listed = None,
            LogRequest::Erase => {
                listed = None;
                logs.clear();
            }
            _ => {}
        }
        let mut sent = 0;
        while server.busy() {
            let replies = server.poll(BUDGET);
            assert!(replies.len() <= BUDGET, "case {i}");
            for r in replies {
                sent += 1;
                match r {
                    LogReply::Entry {
                        id,
                        num_logs,
                        last_log_num,
                        size,
                        ..
                    } => {
                        entries += 1;
                        let l = listed.as_ref().expect("entries only after a list");
                        assert_eq!(usize::from(num_logs), l.len(), "case {i}");
                        if num_logs > 0 {
                            assert!(id < num_logs && last_log_num < num_logs, "case {i}");
                            assert_eq!(size as usize, l[usize::from(id)].len(), "case {i}");
                        }
                    }
                    LogReply::Data {
                        id,
                        ofs,
                        count,
                        data,
                    } => {
                        chunks += 1;
                        let l = listed.as_ref().expect("data only after a list");
                        let bytes = &l[usize::from(id)];
                        let (ofs, count) = (ofs as usize, usize::from(count));
                        assert!(count <= CHUNK, "case {i}");
                        assert!(ofs + count <= bytes.len() || count == 0, "case {i}");
                        if count > 0 {
                            assert_eq!(&data[..count], &bytes[ofs..ofs + count], "case {i}");
                        }
                        assert!(data[count..].iter().all(|b| *b == 0), "case {i}");
                    }
                }
            }
            assert!(sent <= limit, "case {i}: {sent} replies to {req:?}");
        }
        if logs.is_empty() && rng.chance(20) {
            logs = fill(&root);
        }
    }
    eprintln!(
        "{n} hostile log requests ({decoded} decoded, {entries} entries, {chunks} chunks) in {:.2} s",
        t0.elapsed().as_secs_f64()
    );
    // an ordinary listing and download still work
    let _ = std::fs::remove_dir_all(&root);
    let logs = fill(&root);
    server
        .handle(LogRequest::List {
            start: 0,
            end: 0xFFFF,
        })
        .unwrap();
    let mut replies = Vec::new();
    while server.busy() {
        replies.extend(server.poll(BUDGET));
    }
    assert_eq!(replies.len(), 3);
    server
        .handle(LogRequest::Data {
            id: 2,
            ofs: 0,
            count: u32::MAX,
        })
        .unwrap();
    let mut got = Vec::new();
    while server.busy() {
        for r in server.poll(BUDGET) {
            if let LogReply::Data { count, data, .. } = r {
                got.extend_from_slice(&data[..usize::from(count)]);
            }
        }
    }
    assert_eq!(got, logs[2]);
}
