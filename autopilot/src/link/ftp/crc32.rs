//! The CRC32 PX4 answers CALC_FILE_CRC32 with and puts in COMPONENT_METADATA's `file_crc`:
//! NuttX's `crc32part` (reflected polynomial 0xEDB88320) started from 0 and not inverted at
//! the end, which is what MAVSDK's `are_files_identical` and QGroundControl compute too.

/// The CRC of `data` continuing from `crc` (0 to start).
pub fn crc32_part(data: &[u8], mut crc: u32) -> u32 {
    for &b in data {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    crc
}

/// The CRC of all of `data`.
pub fn crc32(data: &[u8]) -> u32 {
    crc32_part(data, 0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_crc32part_and_continues_across_chunks() {
        // the standard CRC-32 of "123456789" is 0xCBF43926: with inversion at both ends;
        // PX4's variant skips both, so it is the standard CRC of the inverted start
        assert_eq!(!crc32_part(b"123456789", 0xFFFF_FFFF), 0xCBF4_3926);
        assert_eq!(crc32(b""), 0);
        let whole = crc32(b"hello world");
        assert_eq!(crc32_part(b" world", crc32(b"hello")), whole);
    }
}
