//! Fuzzes the servo protocol's streaming decoder: any bytes, in any split,
//! must never panic, and a valid frame after them must decode (resync).
#![no_main]

use libfuzzer_sys::fuzz_target;
use xmotion_protocol::{self as protocol, flags, CommandFrame, Decoder, Frame};

fuzz_target!(|data: &[u8]| {
    let mut dec = Decoder::new();
    // Split the input at its first byte's value so chunking is explored too.
    let cut = data.first().map_or(0, |&b| b as usize).min(data.len());
    dec.feed(&data[..cut], |_| {});
    dec.feed(&data[cut..], |_| {});
    // The raw parser on the undecoded input, too.
    let _ = protocol::parse_raw(data);
    let mut out = [0u8; 64];
    let _ = protocol::cobs_decode(data, &mut out);
    let f = CommandFrame {
        seq: 7,
        flags: flags::ENABLE,
        targets: [1, -2, 3],
    };
    let mut wire = [0u8; protocol::MAX_WIRE];
    let n = f.encode(&mut wire);
    let mut last = None;
    dec.feed(&wire[..n], |r| last = Some(r));
    dec.feed(&wire[..n], |r| last = Some(r));
    assert_eq!(last, Some(Ok(Frame::Command(f))));
});
