//! The log server against PX4's answers: list, data, end, erase, bad ids and offsets.

use super::*;

fn store(sizes: &[usize]) -> MemStore {
    MemStore {
        logs: sizes
            .iter()
            .enumerate()
            .map(|(i, n)| {
                let bytes = (0..*n).map(|k| (k % 251) as u8).collect();
                (format!("log{i}"), bytes, 1_700_000_000 + i as u32)
            })
            .collect(),
    }
}

fn all(server: &mut LogServer<MemStore>) -> Vec<LogReply> {
    let mut out = Vec::new();
    while server.busy() {
        out.extend(server.poll(7));
    }
    out
}

#[test]
fn the_list_has_one_entry_per_log_with_its_size_and_time() {
    let mut s = LogServer::new(store(&[100, 2000]));
    s.handle(LogRequest::List {
        start: 0,
        end: 0xFFFF,
    })
    .unwrap();
    let r = all(&mut s);
    assert_eq!(
        r,
        [
            LogReply::Entry {
                id: 0,
                num_logs: 2,
                last_log_num: 1,
                time_utc: 1_700_000_000,
                size: 100
            },
            LogReply::Entry {
                id: 1,
                num_logs: 2,
                last_log_num: 1,
                time_utc: 1_700_000_001,
                size: 2000
            },
        ]
    );
}

/// With no logs PX4 answers one entry saying there are none (MAVSDK's "no log files").
#[test]
fn no_logs_is_one_entry_counting_none() {
    let mut s = LogServer::new(store(&[]));
    s.handle(LogRequest::List { start: 0, end: 10 }).unwrap();
    let r = all(&mut s);
    assert_eq!(r.len(), 1);
    assert!(matches!(r[0], LogReply::Entry { num_logs: 0, .. }));
}

/// A download in 90-byte chunks gives back the log byte for byte, the last chunk short.
#[test]
fn data_comes_in_90_byte_chunks_and_reassembles() {
    let mut s = LogServer::new(store(&[1000]));
    s.handle(LogRequest::List { start: 0, end: 0 }).unwrap();
    all(&mut s);
    s.handle(LogRequest::Data {
        id: 0,
        ofs: 0,
        count: u32::MAX,
    })
    .unwrap();
    let r = all(&mut s);
    assert_eq!(r.len(), 12);
    let mut got = Vec::new();
    for (k, m) in r.iter().enumerate() {
        let LogReply::Data {
            id,
            ofs,
            count,
            data,
        } = m
        else {
            panic!("{m:?}")
        };
        assert_eq!((*id, *ofs), (0, 90 * k as u32));
        got.extend_from_slice(&data[..usize::from(*count)]);
    }
    assert_eq!(got, store(&[1000]).logs[0].1);
}

/// PX4: an offset at or past the end is one empty LOG_DATA; a count is cut at the end.
#[test]
fn offsets_past_the_end_get_one_empty_chunk() {
    let mut s = LogServer::new(store(&[100]));
    s.handle(LogRequest::List { start: 0, end: 0 }).unwrap();
    all(&mut s);
    for ofs in [100, 101, u32::MAX] {
        s.handle(LogRequest::Data {
            id: 0,
            ofs,
            count: 90,
        })
        .unwrap();
        let r = all(&mut s);
        assert!(matches!(r[..], [LogReply::Data { count: 0, .. }]), "{ofs}");
    }
    s.handle(LogRequest::Data {
        id: 0,
        ofs: 50,
        count: 1_000_000,
    })
    .unwrap();
    let r = all(&mut s);
    assert!(matches!(
        r[..],
        [LogReply::Data {
            ofs: 50,
            count: 50,
            ..
        }]
    ));
}

/// Data before a list, or for an id not listed, is dropped with a reason and sends nothing.
#[test]
fn unknown_ids_and_unlisted_data_are_refused() {
    let mut s = LogServer::new(store(&[100]));
    let data = |id| LogRequest::Data {
        id,
        ofs: 0,
        count: 90,
    };
    assert!(
        s.handle(data(0))
            .unwrap_err()
            .contains("before the log list")
    );
    assert!(!s.busy());
    s.handle(LogRequest::List { start: 0, end: 9 }).unwrap();
    all(&mut s);
    assert_eq!(
        s.handle(data(1)).unwrap_err(),
        "Log 1 does not exist (1 logs)"
    );
    assert!(s.handle(data(u16::MAX)).is_err());
    assert!(!s.busy());
}

/// A start past the end is clamped to the last log; end stops a download midway.
#[test]
fn ranges_are_clamped_and_end_stops_sending() {
    let mut s = LogServer::new(store(&[10, 20, 30]));
    s.handle(LogRequest::List { start: 9, end: 3 }).unwrap();
    let r = all(&mut s);
    assert!(matches!(
        r[..],
        [LogReply::Entry {
            id: 2,
            size: 30,
            ..
        }]
    ));
    s.handle(LogRequest::List { start: 2, end: 1 }).unwrap();
    assert_eq!(all(&mut s).len(), 1);
    s.handle(LogRequest::Data {
        id: 2,
        ofs: 0,
        count: 30,
    })
    .unwrap();
    s.handle(LogRequest::End).unwrap();
    assert!(s.poll(10).is_empty());
    assert!(
        s.handle(LogRequest::Data {
            id: 0,
            ofs: 0,
            count: 1
        })
        .is_err()
    );
}

/// A poll sends at most its budget: a download is paced by the link's polling.
#[test]
fn a_poll_sends_at_most_its_budget() {
    let mut s = LogServer::new(store(&[90 * 50]));
    s.handle(LogRequest::List { start: 0, end: 0 }).unwrap();
    all(&mut s);
    s.handle(LogRequest::Data {
        id: 0,
        ofs: 0,
        count: 90 * 50,
    })
    .unwrap();
    assert_eq!(s.poll(8).len(), 8);
    assert!(s.busy());
}

#[test]
fn erase_deletes_every_log() {
    let mut s = LogServer::new(store(&[10, 20]));
    s.handle(LogRequest::Erase).unwrap();
    assert!(s.store().logs.is_empty());
    s.handle(LogRequest::List {
        start: 0,
        end: 0xFFFF,
    })
    .unwrap();
    assert!(matches!(
        all(&mut s)[..],
        [LogReply::Entry { num_logs: 0, .. }]
    ));
}
