//! The protocol against `docs/servo-protocol.md`, case by case: the flag and
//! fault bit numbers, the mode bytes, the COBS examples worked by hand from
//! the framing rule, every refusal of `parse_raw` (with the error it names),
//! and the streaming decoder's edges (the longest run it buffers, overflow,
//! empty frames, reset). Written to pin what the unit tests in `lib.rs` left
//! open (see the mutation section of `docs/testing.md`).

use xmotion_protocol::{
    cobs_decode, cobs_encode, faults, flags, parse_raw, CommandFrame, ControllerMode, DecodeError,
    Decoder, Frame, StatusFrame, COMMAND_LEN, CRC, CRC_LEN, MAX_RAW, MAX_WIRE, STATUS_LEN,
};

/// A raw frame (payload ‖ CRC) with a correct CRC over `payload`.
fn with_crc(payload: &[u8]) -> Vec<u8> {
    let mut raw = payload.to_vec();
    raw.extend_from_slice(&CRC.checksum(payload).to_le_bytes());
    raw
}

/// COBS-encodes `data` (delimiter included) into a fresh vector.
fn encode(data: &[u8]) -> Vec<u8> {
    let mut out = vec![0xAA; data.len() + data.len() / 254 + 2];
    let n = cobs_encode(data, &mut out);
    out.truncate(n);
    out
}

/// Everything the decoder reports for `bytes`.
fn decode_all(d: &mut Decoder, bytes: &[u8]) -> Vec<Result<Frame, DecodeError>> {
    let mut got = Vec::new();
    d.feed(bytes, |r| got.push(r));
    got
}

fn command() -> CommandFrame {
    CommandFrame {
        seq: 0x1234,
        flags: flags::ENABLE | flags::CLEAR_FAULT,
        targets: [123_456, -7, 0x0102_0304],
    }
}

fn wire(c: &CommandFrame) -> Vec<u8> {
    let mut w = [0u8; MAX_WIRE];
    let n = c.encode(&mut w);
    w[..n].to_vec()
}

#[test]
fn flag_and_fault_bits_are_the_documented_ones() {
    // docs/servo-protocol.md, "Flags" and "Fault bits": bit numbers.
    assert_eq!(flags::ENABLE, 1 << 0);
    assert_eq!(flags::PARK, 1 << 1);
    assert_eq!(flags::CLEAR_FAULT, 1 << 2);
    assert_eq!(flags::KNOWN, 0b111);
    assert_eq!(faults::WATCHDOG, 1 << 0);
    assert_eq!(faults::DRIVE_1, 1 << 1);
    assert_eq!(faults::DRIVE_2, 1 << 2);
    assert_eq!(faults::DRIVE_3, 1 << 3);
    assert_eq!(faults::TARGET_RANGE, 1 << 4);
    assert_eq!(faults::ESTOP, 1 << 5);
    assert_eq!(
        [0, 1, 2].map(faults::drive),
        [faults::DRIVE_1, faults::DRIVE_2, faults::DRIVE_3]
    );
}

#[test]
fn frame_sizes_are_the_documented_ones() {
    // 18 + 4 and 22 + 4 bytes; "the longest frame (28 bytes)" on the wire.
    assert_eq!((COMMAND_LEN, STATUS_LEN, CRC_LEN), (18, 22, 4));
    assert_eq!(MAX_RAW, 26);
    assert_eq!(MAX_WIRE, 28);
    // A status frame without a zero byte needs all of it: code + 26 + delimiter.
    let s = StatusFrame {
        seq: 0x0101,
        ack_seq: 0x0101,
        mode: ControllerMode::Following,
        rx_errors: 1,
        faults: 0x0101,
        positions: [0x0101_0101; 3],
    };
    let raw = s.to_raw();
    assert!(!raw.contains(&0), "pick a CRC without a zero: {raw:02x?}");
    let mut w = [0u8; MAX_WIRE];
    assert_eq!(s.encode(&mut w), 28);
    assert_eq!(w[0], 27);
    assert_eq!(w[27], 0);
}

#[test]
fn mode_bytes_are_the_documented_ones() {
    let modes = [
        ControllerMode::Idle,
        ControllerMode::Following,
        ControllerMode::Parking,
        ControllerMode::Parked,
        ControllerMode::Faulted,
    ];
    for (b, m) in modes.into_iter().enumerate() {
        assert_eq!(ControllerMode::from_u8(b as u8), Some(m), "mode byte {b}");
        assert_eq!(m as u8, b as u8);
    }
    for b in 5..=255u8 {
        assert_eq!(ControllerMode::from_u8(b), None, "mode byte {b}");
    }
}

#[test]
fn cobs_encodes_the_worked_examples() {
    // Each piece is (its length + 1) then its bytes; 0x00 only as the delimiter.
    let cases: [(&[u8], &[u8]); 7] = [
        (&[], &[0x01, 0x00]),
        (&[0x00], &[0x01, 0x01, 0x00]),
        (&[0x00, 0x00], &[0x01, 0x01, 0x01, 0x00]),
        (
            &[0x11, 0x22, 0x00, 0x33],
            &[0x03, 0x11, 0x22, 0x02, 0x33, 0x00],
        ),
        (
            &[0x11, 0x22, 0x33, 0x44],
            &[0x05, 0x11, 0x22, 0x33, 0x44, 0x00],
        ),
        (
            &[0x11, 0x00, 0x00, 0x00],
            &[0x02, 0x11, 0x01, 0x01, 0x01, 0x00],
        ),
        (&[0x00, 0x11, 0x00], &[0x01, 0x02, 0x11, 0x01, 0x00]),
    ];
    for (data, expect) in cases {
        assert_eq!(encode(data), expect, "{data:02x?}");
        let mut out = [0u8; 8];
        let n = cobs_decode(&expect[..expect.len() - 1], &mut out).unwrap();
        assert_eq!(&out[..n], data, "decoding {expect:02x?}");
    }
}

#[test]
fn cobs_splits_runs_of_254_non_zero_bytes() {
    // A piece of 254 non-zero bytes gets code 0xFF and no implied zero.
    for len in [253usize, 254, 255, 508, 509] {
        let data: Vec<u8> = (0..len).map(|i| (i % 255 + 1) as u8).collect();
        let enc = encode(&data);
        if len >= 254 {
            assert_eq!(enc[0], 0xFF, "{len}");
            assert_eq!(&enc[1..255], &data[..254], "{len}");
        } else {
            assert_eq!(enc[0] as usize, len + 1);
        }
        assert!(!enc[..enc.len() - 1].contains(&0), "{len}");
        assert_eq!(*enc.last().unwrap(), 0);
        let mut out = vec![0u8; len + 4];
        let n = cobs_decode(&enc[..enc.len() - 1], &mut out).unwrap();
        assert_eq!(&out[..n], &data[..], "{len}");
    }
    // 254 bytes then a zero then one byte: the 0xFF piece implies no zero,
    // the next piece (empty, code 1) does.
    let mut data = vec![0x5A; 254];
    data.extend_from_slice(&[0x00, 0x33]);
    let enc = encode(&data);
    assert_eq!(enc[0], 0xFF);
    assert_eq!(&enc[255..], &[0x01, 0x02, 0x33, 0x00]);
    let mut out = [0u8; 300];
    let n = cobs_decode(&enc[..enc.len() - 1], &mut out).unwrap();
    assert_eq!(&out[..n], &data[..]);
}

#[test]
fn malformed_cobs_and_small_buffers_are_refused() {
    let mut out = [0u8; 16];
    // A zero inside a block is not COBS.
    assert_eq!(cobs_decode(&[0x02, 0x11, 0x00, 0x01], &mut out), None);
    assert_eq!(cobs_decode(&[0x00], &mut out), None);
    // A code that runs past the end of the block.
    assert_eq!(cobs_decode(&[0x05, 0x11, 0x22, 0x33], &mut out), None);
    assert_eq!(cobs_decode(&[0x03, 0x11, 0x02, 0x22], &mut out), None);
    // A code that ends exactly at the end is fine.
    assert_eq!(cobs_decode(&[0x04, 0x11, 0x22, 0x33], &mut out), Some(3));
    assert_eq!(&out[..3], &[0x11, 0x22, 0x33]);
    // An output too small for the block.
    let mut small = [0u8; 2];
    assert_eq!(cobs_decode(&[0x04, 0x11, 0x22, 0x33], &mut small), None);
    assert_eq!(cobs_decode(&[0x03, 0x11, 0x22, 0x01], &mut small), None);
    assert_eq!(cobs_decode(&[0x03, 0x11, 0x22], &mut small), Some(2));
    // The empty block is the empty frame.
    assert_eq!(cobs_decode(&[], &mut small), Some(0));
}

#[test]
fn parse_raw_refuses_each_bad_frame_with_its_reason() {
    // Too short to hold a version, a type and a CRC.
    for len in 0..6 {
        let raw = vec![0x01; len];
        assert_eq!(parse_raw(&raw), Err(DecodeError::Length { len }), "{len}");
    }
    // Six bytes with a wrong CRC: the CRC is checked first.
    let mut six = with_crc(&[0x01, 0x01]);
    six[5] ^= 0x80;
    assert!(matches!(parse_raw(&six), Err(DecodeError::Crc { .. })));
    // Six bytes with a right CRC: a command of the wrong length.
    assert_eq!(
        parse_raw(&with_crc(&[0x01, 0x01])),
        Err(DecodeError::Length { len: 6 })
    );
    // The CRC error carries both values, as read little-endian.
    let good = with_crc(&command().to_raw()[..COMMAND_LEN]);
    let mut bad = good.clone();
    bad[COMMAND_LEN] ^= 0x01;
    let computed = CRC.checksum(&good[..COMMAND_LEN]);
    assert_eq!(
        parse_raw(&bad),
        Err(DecodeError::Crc {
            got: computed ^ 0x01,
            computed
        })
    );
    for k in 1..CRC_LEN {
        let mut bad = good.clone();
        bad[COMMAND_LEN + k] ^= 0x10;
        assert_eq!(
            parse_raw(&bad),
            Err(DecodeError::Crc {
                got: computed ^ (0x10 << (8 * k)),
                computed
            }),
            "CRC byte {k}"
        );
    }
    // Version, type, length per type, mode.
    let mut p = command().to_raw()[..COMMAND_LEN].to_vec();
    p[0] = 2;
    assert_eq!(parse_raw(&with_crc(&p)), Err(DecodeError::Version(2)));
    p[0] = 1;
    p[1] = 0x02;
    assert_eq!(
        parse_raw(&with_crc(&p)),
        Err(DecodeError::UnknownType(0x02))
    );
    p[1] = 0x81;
    assert_eq!(
        parse_raw(&with_crc(&p)),
        Err(DecodeError::Length { len: 22 })
    );
    let mut q = vec![0x01, 0x01];
    q.resize(STATUS_LEN, 0x07);
    assert_eq!(
        parse_raw(&with_crc(&q)),
        Err(DecodeError::Length { len: 26 })
    );
    q[1] = 0x81;
    q[6] = 5;
    assert_eq!(parse_raw(&with_crc(&q)), Err(DecodeError::Mode(5)));
    q[6] = 4;
    match parse_raw(&with_crc(&q)) {
        Ok(Frame::Status(s)) => {
            assert_eq!(s.mode, ControllerMode::Faulted);
            assert_eq!(
                (s.seq, s.ack_seq, s.rx_errors, s.faults),
                (0x0707, 0x0707, 7, 0x0707)
            );
            assert_eq!(s.positions, [0x0707_0707; 3]);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn every_field_lands_at_its_documented_offset() {
    // docs/servo-protocol.md's byte tables, little-endian.
    let raw = command().to_raw();
    assert_eq!(raw.len(), COMMAND_LEN + CRC_LEN);
    assert_eq!(&raw[..6], &[0x01, 0x01, 0x34, 0x12, 0x05, 0x00]);
    assert_eq!(&raw[6..10], &123_456i32.to_le_bytes());
    assert_eq!(&raw[10..14], &(-7i32).to_le_bytes());
    assert_eq!(&raw[14..18], &[0x04, 0x03, 0x02, 0x01]);
    assert_eq!(&raw[18..], &CRC.checksum(&raw[..COMMAND_LEN]).to_le_bytes());
    let s = StatusFrame {
        seq: 0xA1B2,
        ack_seq: 0xC3D4,
        mode: ControllerMode::Parking,
        rx_errors: 0xE5,
        faults: 0x0F06,
        positions: [-2, 0x1122_3344, i32::MIN],
    };
    let raw = s.to_raw();
    assert_eq!(raw.len(), STATUS_LEN + CRC_LEN);
    assert_eq!(
        &raw[..10],
        &[0x01, 0x81, 0xB2, 0xA1, 0xD4, 0xC3, 0x02, 0xE5, 0x06, 0x0F]
    );
    assert_eq!(&raw[10..14], &[0xFE, 0xFF, 0xFF, 0xFF]);
    assert_eq!(&raw[14..18], &[0x44, 0x33, 0x22, 0x11]);
    assert_eq!(&raw[18..22], &[0x00, 0x00, 0x00, 0x80]);
    assert_eq!(&raw[22..], &CRC.checksum(&raw[..STATUS_LEN]).to_le_bytes());
    assert_eq!(parse_raw(&raw), Ok(Frame::Status(s)));
    assert_eq!(
        parse_raw(&command().to_raw()),
        Ok(Frame::Command(command()))
    );
}

#[test]
fn the_decoder_buffers_the_longest_frame_and_no_more() {
    let mut d = Decoder::default();
    // MAX_WIRE non-zero bytes are buffered and decoded at the delimiter (a
    // CRC error here: 27 zeros), not an overflow.
    let got = decode_all(&mut d, &[0x01; MAX_WIRE]);
    assert!(got.is_empty(), "{got:?}");
    let got = decode_all(&mut d, &[0x00]);
    assert_eq!(got.len(), 1);
    assert!(matches!(got[0], Err(DecodeError::Crc { .. })), "{got:?}");
    // One byte more is an overflow, reported once; the rest of the run and
    // its delimiter are dropped; the next frame decodes.
    let got = decode_all(&mut d, &[0x01; MAX_WIRE + 1]);
    assert_eq!(got, vec![Err(DecodeError::Overflow)]);
    let got = decode_all(&mut d, &[0x02; 100]);
    assert!(got.is_empty(), "{got:?}");
    let got = decode_all(&mut d, &[0x00]);
    assert!(got.is_empty(), "the overflowed run is dropped: {got:?}");
    let got = decode_all(&mut d, &wire(&command()));
    assert_eq!(got, vec![Ok(Frame::Command(command()))]);
    // An overflow can come again after that.
    let got = decode_all(&mut d, &[0x03; 2 * MAX_WIRE]);
    assert_eq!(got, vec![Err(DecodeError::Overflow)]);
}

#[test]
fn empty_frames_are_ignored_and_bad_cobs_is_reported() {
    let mut d = Decoder::new();
    let mut bytes = vec![0x00, 0x00, 0x00];
    bytes.extend(wire(&command()));
    bytes.extend([0x00, 0x00]);
    assert_eq!(
        decode_all(&mut d, &bytes),
        vec![Ok(Frame::Command(command()))]
    );
    // A code running past the delimiter.
    assert_eq!(
        decode_all(&mut d, &[0x05, 0x11, 0x00]),
        vec![Err(DecodeError::Cobs)]
    );
    // Valid COBS of a frame too short to parse.
    assert_eq!(
        decode_all(&mut d, &[0x02, 0x11, 0x00]),
        vec![Err(DecodeError::Length { len: 1 })]
    );
    // push() says nothing until the delimiter.
    let w = wire(&command());
    for &b in &w[..w.len() - 1] {
        assert_eq!(d.push(b), None);
    }
    assert_eq!(d.push(0x00), Some(Ok(Frame::Command(command()))));
}

#[test]
fn reset_forgets_a_partial_frame_and_an_overflow() {
    let w = wire(&command());
    let mut d = Decoder::new();
    decode_all(&mut d, &w[..7]);
    d.reset();
    assert_eq!(decode_all(&mut d, &w), vec![Ok(Frame::Command(command()))]);
    assert_eq!(
        decode_all(&mut d, &[0x09; MAX_WIRE + 3]),
        vec![Err(DecodeError::Overflow)]
    );
    d.reset();
    assert_eq!(decode_all(&mut d, &w), vec![Ok(Frame::Command(command()))]);
}

#[test]
fn errors_say_what_was_wrong() {
    let cases = [
        (DecodeError::Cobs, "invalid COBS framing".to_string()),
        (
            DecodeError::Overflow,
            format!("frame longer than {MAX_WIRE} bytes"),
        ),
        (
            DecodeError::Crc {
                got: 0x1234,
                computed: 0xDEAD_BEEF,
            },
            "CRC mismatch (got 0x00001234, computed 0xdeadbeef)".to_string(),
        ),
        (
            DecodeError::Version(9),
            "unsupported protocol version 9".to_string(),
        ),
        (
            DecodeError::UnknownType(0x42),
            "unknown frame type 0x42".to_string(),
        ),
        (
            DecodeError::Length { len: 17 },
            "frame of 17 bytes has the wrong length for its type".to_string(),
        ),
        (
            DecodeError::Mode(6),
            "unknown controller mode 6".to_string(),
        ),
    ];
    for (e, text) in cases {
        assert_eq!(e.to_string(), text);
    }
}
