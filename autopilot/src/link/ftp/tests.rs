//! The FTP core against a real temporary sandbox: every opcode, bad sessions, huge
//! offsets, and escapes (`..`, absolute paths, a link pointing outside) that must leave a
//! file outside untouched.

use super::*;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A fresh folder holding `sandbox/` and, beside it, `outside/secret.txt`.
struct Fixture {
    base: PathBuf,
    server: FtpServer,
    seq: u16,
}

impl Drop for Fixture {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.base);
    }
}

const SECRET: &[u8] = b"outside the sandbox";

/// A request in FTP session id 0, at offset 0.
fn request(seq: u16, opcode: u8, data: &[u8]) -> Payload {
    Payload {
        seq,
        session: 0,
        opcode,
        req_opcode: 0,
        burst_complete: false,
        offset: 0,
        data: data.to_vec(),
    }
}

fn fixture(name: &str) -> Fixture {
    let base = std::env::temp_dir().join(format!("x4-ftp-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    std::fs::create_dir_all(base.join("outside")).unwrap();
    std::fs::write(base.join("outside/secret.txt"), SECRET).unwrap();
    let mut files = MemFiles::new();
    files.insert(
        "/etc/extras/component_general.json",
        b"{\"version\":1}".to_vec(),
    );
    let server = FtpServer::new(Sandbox::new(base.join("sandbox")), Arc::new(files));
    Fixture {
        base,
        server,
        seq: 0,
    }
}

impl Fixture {
    fn sandbox(&self) -> PathBuf {
        self.base.join("sandbox")
    }

    fn secret_intact(&self) {
        assert_eq!(
            std::fs::read(self.base.join("outside/secret.txt")).unwrap(),
            SECRET
        );
        let outside: Vec<_> = std::fs::read_dir(self.base.join("outside"))
            .unwrap()
            .collect();
        assert_eq!(outside.len(), 1, "nothing new outside the sandbox");
    }

    fn raw(&mut self, opcode: u8, session: u8, offset: u32, data: &[u8]) -> Vec<Payload> {
        self.seq = self.seq.wrapping_add(2);
        let req = Payload {
            session,
            offset,
            ..request(self.seq, opcode, data)
        };
        let replies = self.server.handle(&req.encode());
        replies
            .iter()
            .map(|r| Payload::decode(r).expect("replies are well formed"))
            .collect()
    }

    fn one(&mut self, opcode: u8, offset: u32, data: &[u8]) -> Payload {
        let mut r = self.raw(opcode, 0, offset, data);
        assert_eq!(r.len(), 1);
        let r = r.remove(0);
        assert_eq!(r.req_opcode, opcode);
        assert_eq!(r.seq, self.seq.wrapping_add(1), "a reply carries seq + 1");
        r
    }

    fn ack(&mut self, opcode: u8, offset: u32, data: &[u8]) -> Payload {
        let r = self.one(opcode, offset, data);
        assert_eq!(r.opcode, op::ACK, "{opcode} refused: {:?}", r.data);
        r
    }

    fn nak(&mut self, opcode: u8, offset: u32, data: &[u8]) -> Vec<u8> {
        let r = self.one(opcode, offset, data);
        assert_eq!(r.opcode, op::NAK, "{opcode} accepted");
        r.data
    }

    /// Each (opcode, offset, path, NAK data) refused as listed.
    fn refused(&mut self, cases: &[(u8, u32, &[u8], &[u8])]) {
        for &(opcode, offset, path, want) in cases {
            let got = self.nak(opcode, offset, path);
            assert_eq!(got, want, "{opcode} {}", String::from_utf8_lossy(path));
        }
    }

    fn u32_of(p: &Payload) -> u32 {
        u32::from_le_bytes(p.data[..4].try_into().unwrap())
    }

    fn upload(&mut self, path: &str, bytes: &[u8]) {
        self.ack(op::CREATE_FILE, 0, path.as_bytes());
        for (i, c) in bytes.chunks(MAX_DATA).enumerate() {
            let w = self.ack(op::WRITE_FILE, (i * MAX_DATA) as u32, c);
            assert_eq!(Self::u32_of(&w), c.len() as u32);
        }
        self.ack(op::TERMINATE_SESSION, 0, b"");
    }

    fn list(&mut self, path: &str) -> Vec<String> {
        let mut out = Vec::new();
        loop {
            let r = self.one(op::LIST_DIRECTORY, out.len() as u32, path.as_bytes());
            if r.opcode == op::NAK {
                assert_eq!(r.data, vec![6], "a listing ends with EOF");
                return out;
            }
            if r.data.is_empty() {
                return out;
            }
            for e in r.data.split(|&b| b == 0).filter(|e| !e.is_empty()) {
                out.push(String::from_utf8(e.to_vec()).unwrap());
            }
        }
    }
}

fn pattern(n: usize) -> Vec<u8> {
    (0..n).map(|i| (i * 7 + i / 251) as u8).collect()
}

#[test]
fn upload_list_read_burst_crc_and_remove_round_trip() {
    let mut f = fixture("round-trip");
    let data = pattern(1000);
    f.ack(op::CREATE_DIRECTORY, 0, b"/logs");
    f.upload("/logs/flight.bin", &data);
    assert_eq!(
        std::fs::read(f.sandbox().join("logs/flight.bin")).unwrap(),
        data
    );
    assert_eq!(f.list("/logs"), vec!["Fflight.bin\t1000"]);
    assert_eq!(
        f.list("/"),
        vec!["Detc", "Dlogs"],
        "the memory files' folder is listed beside the sandbox's own"
    );
    // read, packet by packet
    let open = f.ack(op::OPEN_FILE_RO, 0, b"/logs/flight.bin");
    assert_eq!(Fixture::u32_of(&open), 1000);
    let mut got = Vec::new();
    while got.len() < data.len() {
        let r = f.ack(op::READ_FILE, got.len() as u32, b"");
        assert_eq!(r.offset as usize, got.len());
        got.extend_from_slice(&r.data);
    }
    assert_eq!(got, data);
    assert_eq!(f.nak(op::READ_FILE, 1000, b""), vec![6], "EOF at the end");
    // burst: consecutive sequence numbers, offsets, the last one complete
    let burst = f.raw(op::BURST_READ_FILE, 0, 0, b"");
    assert_eq!(burst.len(), 1000_usize.div_ceil(MAX_DATA));
    let mut got = Vec::new();
    for (i, p) in burst.iter().enumerate() {
        assert_eq!(p.opcode, op::ACK);
        assert_eq!(p.req_opcode, op::BURST_READ_FILE);
        assert_eq!(p.seq, f.seq.wrapping_add(1 + i as u16));
        assert_eq!(p.offset as usize, got.len());
        assert_eq!(p.burst_complete, i + 1 == burst.len());
        got.extend_from_slice(&p.data);
    }
    assert_eq!(got, data);
    f.ack(op::TERMINATE_SESSION, 0, b"");
    let crc = f.ack(op::CALC_FILE_CRC32, 0, b"/logs/flight.bin");
    assert_eq!(Fixture::u32_of(&crc), crc32::crc32(&data));
    f.ack(op::RENAME, 0, b"/logs/flight.bin\0/logs/old.bin\0");
    f.ack(op::TRUNCATE_FILE, 10, b"/logs/old.bin");
    assert_eq!(
        std::fs::read(f.sandbox().join("logs/old.bin")).unwrap(),
        &data[..10]
    );
    f.ack(op::REMOVE_FILE, 0, b"/logs/old.bin");
    f.ack(op::REMOVE_DIRECTORY, 0, b"/logs");
    assert_eq!(f.list("/"), vec!["Detc"]);
    f.ack(op::NONE, 0, b"");
    f.ack(op::RESET_SESSIONS, 0, b"");
    f.secret_intact();
}

#[test]
fn memory_files_are_served_and_read_only() {
    let mut f = fixture("memory");
    assert_eq!(f.list("/etc/extras"), vec!["Fcomponent_general.json\t13"]);
    // QGroundControl names them without the leading slash
    let open = f.ack(op::OPEN_FILE_RO, 0, b"etc/extras/component_general.json");
    assert_eq!(Fixture::u32_of(&open), 13);
    let burst = f.raw(op::BURST_READ_FILE, 0, 0, b"");
    assert_eq!(burst.len(), 1);
    assert_eq!(burst[0].data, b"{\"version\":1}");
    f.ack(op::TERMINATE_SESSION, 0, b"");
    let path = b"/etc/extras/component_general.json";
    assert_eq!(f.nak(op::REMOVE_FILE, 0, path), vec![9]);
    assert_eq!(f.nak(op::OPEN_FILE_WO, 0, path), vec![9]);
    assert_eq!(f.nak(op::TRUNCATE_FILE, 0, path), vec![9]);
    let crc = f.ack(op::CALC_FILE_CRC32, 0, path);
    assert_eq!(Fixture::u32_of(&crc), crc32::crc32(b"{\"version\":1}"));
}

#[test]
fn escapes_are_refused_and_nothing_outside_is_touched() {
    let mut f = fixture("escapes");
    f.ack(op::LIST_DIRECTORY, 0, b"/");
    // a link inside the sandbox pointing outside: to the secret, and to its folder
    std::os::unix::fs::symlink(f.base.join("outside/secret.txt"), f.sandbox().join("s")).unwrap();
    std::os::unix::fs::symlink(f.base.join("outside"), f.sandbox().join("out")).unwrap();
    for path in [
        &b"../outside/secret.txt"[..],
        b"/../outside/secret.txt",
        b"a/../../outside/secret.txt",
        b"/s",
        b"/out/secret.txt",
    ] {
        for opcode in [op::OPEN_FILE_RO, op::CALC_FILE_CRC32, op::TRUNCATE_FILE] {
            let e = f.nak(opcode, 0, path);
            assert_eq!(e, vec![9], "{opcode} {}", String::from_utf8_lossy(path));
        }
    }
    const PROTECTED: &[u8] = &[9];
    f.refused(&[
        (op::LIST_DIRECTORY, 0, b"/out", PROTECTED),
        (op::LIST_DIRECTORY, 0, b"..", PROTECTED),
        (op::CREATE_FILE, 0, b"/out/new.txt", PROTECTED),
        // no write through a link
        (op::OPEN_FILE_WO, 0, b"/s", PROTECTED),
        (op::CREATE_FILE, 0, b"/s", PROTECTED),
        (op::CREATE_DIRECTORY, 0, b"/out/d", PROTECTED),
        (op::REMOVE_FILE, 0, b"/out/secret.txt", PROTECTED),
        (op::REMOVE_DIRECTORY, 0, b"/out/..", PROTECTED),
        (op::RENAME, 0, b"/out/secret.txt\0/mine.txt\0", PROTECTED),
        (op::RENAME, 0, b"/x\0../stolen\0", PROTECTED),
        // an absolute path names the sandbox's own root, never the host's
        (op::OPEN_FILE_RO, 0, b"/etc/passwd", &[10]),
    ]);
    let abs = f.base.join("outside/secret.txt");
    let abs = abs.to_str().unwrap().as_bytes().to_vec();
    assert_eq!(f.nak(op::OPEN_FILE_RO, 0, &abs), vec![10]);
    // links are not listed (their targets' sizes would leak)
    assert_eq!(f.list("/"), vec!["Detc"]);
    // removing the link removes the link, not the secret
    f.ack(op::REMOVE_FILE, 0, b"/s");
    assert!(!f.sandbox().join("s").exists());
    f.secret_intact();
}

#[test]
fn bad_sessions_sizes_offsets_and_opcodes_are_refused() {
    let mut f = fixture("hostile");
    const INVALID_SESSION: &[u8] = &[4];
    f.refused(&[
        (op::READ_FILE, 0, b"", INVALID_SESSION),
        (op::BURST_READ_FILE, 0, b"", INVALID_SESSION),
        (op::WRITE_FILE, 0, b"x", INVALID_SESSION),
        (op::TERMINATE_SESSION, 0, b"", INVALID_SESSION),
    ]);
    f.upload("/a.bin", &pattern(300));
    f.ack(op::OPEN_FILE_RO, 0, b"/a.bin");
    let r = f.raw(op::READ_FILE, 7, 0, b"");
    assert_eq!(r[0].data, vec![4], "a session never opened");
    let ebadf: &[u8] = &[2, libc::EBADF as u8];
    let efbig: &[u8] = &[2, libc::EFBIG as u8];
    f.refused(&[
        // one session at a time
        (op::OPEN_FILE_RO, 0, b"/a.bin", &[5]),
        // huge offsets: EOF
        (op::READ_FILE, u32::MAX, b"", &[6]),
        (op::BURST_READ_FILE, 300, b"", &[6]),
        (op::WRITE_FILE, 0, b"x", ebadf),
    ]);
    f.ack(op::TERMINATE_SESSION, 0, b"");
    f.ack(op::OPEN_FILE_WO, 0, b"/a.bin");
    f.refused(&[
        (op::WRITE_FILE, u32::MAX - 2, b"xyz", efbig),
        (op::READ_FILE, 0, b"", ebadf),
    ]);
    f.ack(op::TERMINATE_SESSION, 0, b"");
    f.refused(&[
        (op::TRUNCATE_FILE, u32::MAX, b"/a.bin", efbig),
        (op::CREATE_FILE, 0, b"/a.bin", &[8]),
        (op::CREATE_DIRECTORY, 0, b"/a.bin", &[8]),
        (op::OPEN_FILE_RO, 0, b"/missing", &[10]),
        (op::REMOVE_FILE, 0, b"/missing", &[10]),
        (op::LIST_DIRECTORY, 0, b"/missing", &[10]),
        // the root stays
        (op::REMOVE_DIRECTORY, 0, b"/", &[9]),
        (op::REMOVE_FILE, 0, b"", &[9]),
        (op::RENAME, 0, b"/a.bin", &[2, libc::EINVAL as u8]),
        // past the listing
        (op::LIST_DIRECTORY, 1000, b"/", &[6]),
        (77, 0, b"", &[7]),
        (op::ACK, 0, b"", &[7]),
    ]);
    let size = std::fs::metadata(f.sandbox().join("a.bin")).unwrap().len();
    assert_eq!(
        size, 300,
        "the refused write and truncate left the file alone"
    );
    // a size past the payload's data area
    let mut raw = request(40, op::OPEN_FILE_RO, b"/a.bin").encode();
    raw[4] = 240;
    let r = f.server.handle(&raw);
    let r = Payload::decode(&r[0]).unwrap();
    assert_eq!(
        (r.opcode, r.seq, r.data.as_slice()),
        (op::NAK, 41, &[3][..])
    );
    f.secret_intact();
}

#[test]
fn a_repeated_request_gets_the_same_answer_without_acting_twice() {
    let mut f = fixture("repeat");
    let create = request(10, op::CREATE_FILE, b"/once.txt").encode();
    let first = f.server.handle(&create);
    let again = f.server.handle(&create);
    assert_eq!(first, again, "the lost ACK is sent again, not FILE_EXISTS");
    assert_eq!(Payload::decode(&again[0]).unwrap().opcode, op::ACK);
}

#[test]
fn long_listings_page_by_entry_offset() {
    let mut f = fixture("paging");
    let names: Vec<String> = (0..60).map(|i| format!("file-number-{i:03}.txt")).collect();
    for n in &names {
        std::fs::create_dir_all(f.sandbox()).unwrap();
        std::fs::write(f.sandbox().join(n), b"ab").unwrap();
    }
    let listed = f.list("/");
    assert_eq!(listed.len(), 61);
    for n in &names {
        assert!(listed.contains(&format!("F{n}\t2")), "{n}");
    }
}

#[test]
fn paths_resolve_inside_the_root() {
    let comps = sandbox::components(b"//a/./b/").unwrap();
    assert_eq!(
        comps,
        vec![std::ffi::OsStr::new("a"), std::ffi::OsStr::new("b")]
    );
    assert!(sandbox::components(b"a/..").is_err());
    let s = Sandbox::new(Path::new("/nonexistent-x4-root/never").to_path_buf());
    assert!(s.entry(&[]).is_err());
}

#[test]
fn the_sandbox_has_a_budget() {
    let mut f = fixture("budget");
    let enospc: &[u8] = &[2, libc::ENOSPC as u8];
    f.ack(op::CREATE_FILE, 0, b"/a");
    // a write past the budget of the whole sandbox, in files each within their own limit
    let near = (server::MAX_FILE_BYTES - 1) as u32;
    f.ack(op::WRITE_FILE, near, b"x");
    f.ack(op::TERMINATE_SESSION, 0, b"");
    for name in ["/b", "/c", "/d"] {
        f.ack(op::CREATE_FILE, 0, name.as_bytes());
        f.ack(op::TERMINATE_SESSION, 0, b"");
        f.ack(
            op::TRUNCATE_FILE,
            server::MAX_FILE_BYTES as u32,
            name.as_bytes(),
        );
    }
    f.ack(op::CREATE_FILE, 0, b"/e");
    f.refused(&[(op::WRITE_FILE, 0, b"y", enospc)]);
    f.ack(op::TERMINATE_SESSION, 0, b"");
    f.refused(&[(op::TRUNCATE_FILE, 10, b"/e", enospc)]);
    // shrinking is always allowed, and makes room again
    f.ack(op::TRUNCATE_FILE, 0, b"/d");
    f.ack(op::TRUNCATE_FILE, 10, b"/e");
}
