//! Bad input for MAVLink FTP: a fuzz harness over the FTP decoders and server, socket-free.
//! Hostile FILE_TRANSFER_PROTOCOL frames go through the link's own datagram decoder
//! ([`decode_datagram`]), and their payloads, with raw random payloads beside them, through
//! one link's [`FtpServer`] on a real temporary sandbox: random bytes, sizes past the data
//! area, sessions never opened, every opcode (and unknown ones) with huge offsets, and paths
//! built to leave the sandbox (`..`, absolute host paths, a symbolic link pointing outside,
//! NUL bytes, overlong and non-UTF-8 names).
//!
//! Nothing may panic; every request gets a well-formed reply (an ACK or a NAK with a
//! known error code, the sequence number one past the request's) or, for a burst, its
//! packets; the file beside the sandbox stays byte for byte as it was and nothing appears
//! beside it; the sandbox stays within its size budget (`MAX_SANDBOX_BYTES`). Afterwards an ordinary upload and
//! download still work.
//!
//! The default budget (20,000 requests) runs inside `cargo test`; run it long with
//! `X4_FUZZ_CASES=1000000 X4_FUZZ_SEED=7 cargo test -p x4-tests --test fuzz_ftp -- --nocapture`.

use autopilot::link::frames::raw_v2;
use autopilot::link::ftp::server::MAX_SANDBOX_BYTES;
use autopilot::link::ftp::{FtpServer, MAX_DATA, MemFiles, PAYLOAD_LEN, Payload, Sandbox, op};
use autopilot::link::inbound::{Decoded, decode_datagram};
use mavlink::dialects::common::MavMessage;
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

use x4_tests::{Rng, ScratchDir, fuzz_cases, fuzz_seed};

const SECRET: &[u8] = b"the file beside the sandbox";

/// Path pieces a hostile client strings together.
const PIECES: [&[u8]; 16] = [
    b"..",
    b".",
    b"",
    b"/",
    b"out",
    b"link",
    b"secret.txt",
    b"etc",
    b"extras",
    b"component_general.json",
    b"a",
    b"dir",
    b"f.bin",
    b"\0",
    b"\xff\xfe",
    b"//",
];

fn hostile_path(rng: &mut Rng, base: &Path) -> Vec<u8> {
    match rng.below(10) {
        0 => base
            .join("outside/secret.txt")
            .to_string_lossy()
            .as_bytes()
            .to_vec(),
        1 => vec![b'a'; 1 + rng.below(MAX_DATA + 20)],
        2 => {
            let n = rng.below(MAX_DATA);
            rng.bytes(n)
        }
        _ => {
            let mut p = Vec::new();
            for _ in 0..1 + rng.below(6) {
                if rng.below(2) == 0 {
                    p.push(b'/');
                }
                p.extend_from_slice(PIECES[rng.below(PIECES.len())]);
            }
            p
        }
    }
}

const OFFSETS: [u32; 8] = [0, 1, 238, 239, 35_000, 1 << 24, u32::MAX - 1, u32::MAX];

fn hostile_request(rng: &mut Rng, base: &Path) -> [u8; PAYLOAD_LEN] {
    if rng.below(8) == 0 {
        let mut raw = [0u8; PAYLOAD_LEN];
        raw.copy_from_slice(&rng.bytes(PAYLOAD_LEN));
        return raw;
    }
    let opcode = match rng.below(10) {
        0 => rng.next() as u8,
        1 => op::ACK,
        _ => rng.below(16) as u8,
    };
    let mut data = hostile_path(rng, base);
    if opcode == op::RENAME && rng.below(2) == 0 {
        data.push(0);
        data.extend(hostile_path(rng, base));
    }
    data.truncate(MAX_DATA);
    let offset = if rng.below(2) == 0 {
        OFFSETS[rng.below(OFFSETS.len())]
    } else {
        rng.next() as u32 % 4096
    };
    let mut raw = Payload {
        seq: rng.next() as u16,
        session: if rng.below(4) == 0 {
            rng.next() as u8
        } else {
            0
        },
        opcode,
        req_opcode: rng.next() as u8,
        burst_complete: rng.below(2) == 0,
        offset,
        data,
    }
    .encode();
    if rng.below(10) == 0 {
        raw[4] = rng.next() as u8; // a size that lies
    }
    raw
}

/// The hostile payload as the wire carries it: one FILE_TRANSFER_PROTOCOL frame, at times
/// truncated, bit-flipped or with a bad CRC; what the link's decoder makes of it.
fn through_the_decoder(rng: &mut Rng, raw: &[u8; PAYLOAD_LEN]) -> Option<[u8; PAYLOAD_LEN]> {
    let mut payload = vec![0u8, 1, 1];
    payload.extend_from_slice(raw);
    let mut frame = raw_v2(255, 190, rng.next() as u8, 110, 84, &payload);
    match rng.below(6) {
        0 => frame.truncate(rng.below(frame.len())),
        1 => {
            let i = rng.below(frame.len());
            frame[i] ^= 1 << rng.below(8);
        }
        2 => {
            let n = frame.len();
            frame[n - 1] ^= 0x5A; // the CRC
        }
        _ => {}
    }
    decode_datagram(&frame, 1)
        .into_iter()
        .find_map(|f| match f.decoded {
            Decoded::Message(m) => match *m {
                MavMessage::FILE_TRANSFER_PROTOCOL(d) => Some(d.payload),
                _ => None,
            },
            _ => None,
        })
}

fn dir_bytes(p: &Path) -> u64 {
    let Ok(rd) = std::fs::read_dir(p) else {
        return 0;
    };
    rd.flatten()
        .map(|e| match e.file_type() {
            Ok(t) if t.is_dir() => dir_bytes(&e.path()),
            Ok(t) if t.is_file() => e.metadata().map_or(0, |m| m.len()),
            _ => 0,
        })
        .sum()
}

#[test]
fn hostile_ftp_requests_are_refused_and_nothing_outside_the_sandbox_changes() {
    let seed = fuzz_seed(0x5EED_F7B0_u64);
    let base = ScratchDir::new("fuzz-ftp");
    let b = base.0.clone();
    std::fs::create_dir_all(b.join("outside")).unwrap();
    std::fs::create_dir_all(b.join("sandbox/dir")).unwrap();
    std::fs::write(b.join("outside/secret.txt"), SECRET).unwrap();
    std::fs::write(b.join("sandbox/f.bin"), vec![7u8; 5000]).unwrap();
    std::os::unix::fs::symlink(b.join("outside/secret.txt"), b.join("sandbox/link")).unwrap();
    std::os::unix::fs::symlink(b.join("outside"), b.join("sandbox/out")).unwrap();
    let mut files = MemFiles::new();
    files.insert("/etc/extras/component_general.json", vec![b'{'; 3000]);
    let mut server = FtpServer::new(Sandbox::new(b.join("sandbox")), Arc::new(files));
    let mut rng = Rng(seed | 1);
    let n = fuzz_cases();
    let t0 = Instant::now();
    let (mut acks, mut naks, mut decoded) = (0usize, 0usize, 0usize);
    for i in 0..n {
        let raw = hostile_request(&mut rng, &b);
        let raw = if i % 2 == 0 {
            match through_the_decoder(&mut rng, &raw) {
                Some(p) => {
                    decoded += 1;
                    p
                }
                None => continue,
            }
        } else {
            raw
        };
        let req = Payload::header(&raw);
        let replies = server.handle(&raw);
        assert!(!replies.is_empty(), "case {i}: every request is answered");
        for (k, r) in replies.iter().enumerate() {
            let p = Payload::decode(r).expect("a reply's size fits its data");
            assert_eq!(p.seq, req.seq.wrapping_add(1 + k as u16), "case {i}");
            match p.opcode {
                op::ACK => acks += 1,
                op::NAK => {
                    naks += 1;
                    assert!(
                        (1..=10).contains(&p.data[0]),
                        "case {i}: code {}",
                        p.data[0]
                    );
                }
                o => panic!("case {i}: reply opcode {o}"),
            }
        }
        if i % 500 == 0 {
            assert_eq!(std::fs::read(b.join("outside/secret.txt")).unwrap(), SECRET);
            assert_eq!(std::fs::read_dir(b.join("outside")).unwrap().count(), 1);
            let top: Vec<_> = std::fs::read_dir(&b).unwrap().flatten().collect();
            assert_eq!(top.len(), 2, "case {i}: nothing appears beside the sandbox");
            assert!(
                dir_bytes(&b.join("sandbox")) <= MAX_SANDBOX_BYTES,
                "case {i}: sandbox budget"
            );
        }
    }
    assert_eq!(std::fs::read(b.join("outside/secret.txt")).unwrap(), SECRET);
    // an ordinary session still works afterwards
    let mut seq = 1000u16;
    let mut ask = |opcode: u8, offset: u32, data: &[u8]| {
        seq = seq.wrapping_add(2);
        let p = Payload {
            seq,
            session: 0,
            opcode,
            req_opcode: 0,
            burst_complete: false,
            offset,
            data: data.to_vec(),
        };
        server
            .handle(&p.encode())
            .iter()
            .map(|r| Payload::decode(r).unwrap())
            .collect::<Vec<_>>()
    };
    ask(op::RESET_SESSIONS, 0, b"");
    // what the fuzzing left may fill the sandbox's budget: empty it from the host's side
    std::fs::remove_dir_all(b.join("sandbox")).unwrap();
    assert_eq!(ask(op::CREATE_FILE, 0, b"/after.txt")[0].opcode, op::ACK);
    assert_eq!(ask(op::WRITE_FILE, 0, b"still fine")[0].opcode, op::ACK);
    assert_eq!(ask(op::TERMINATE_SESSION, 0, b"")[0].opcode, op::ACK);
    assert_eq!(ask(op::OPEN_FILE_RO, 0, b"/after.txt")[0].opcode, op::ACK);
    assert_eq!(ask(op::READ_FILE, 0, b"")[0].data, b"still fine");
    println!(
        "fuzz ftp: {n} requests ({decoded} through the datagram decoder, seed {seed:#x}) in {:.2} s: {acks} ACK packets, {naks} NAKs",
        t0.elapsed().as_secs_f64()
    );
}
