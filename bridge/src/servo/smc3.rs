//! SMC3-compatible output: the de facto DIY motion controller's command
//! format, so existing boards work.
//!
//! Each axis is sent as five bytes `[`, the axis letter (`A`, `B`, `C`), the
//! 10-bit target's high and low bytes, `]`; a tick sends all three:
//! `[A<hi><lo>][B<hi><lo>][C<hi><lo>]` (15 bytes). Axis A is slider 1, B
//! slider 2, C the turntable. Targets are scaled linearly from the
//! configured range ([`Smc3Scaling`]) to 0…1023 and clamped. SMC3 boards
//! send no acknowledgements, so with this format the supervisor cannot see
//! link, ack or drive faults: it still limits every command and parks.

use super::Smc3Scaling;

/// Largest SMC3 target value (10 bits).
pub const MAX_VALUE: u16 = 1023;
/// Bytes of one tick's output.
pub const FRAME_LEN: usize = 15;

/// The 10-bit value of position `x` on the range `[lo, hi]` (a non-finite
/// position gives the middle of the range).
pub fn scale(x: f64, lo: f64, hi: f64, invert: bool) -> u16 {
    let mut u = if x.is_finite() {
        ((x - lo) / (hi - lo)).clamp(0.0, 1.0)
    } else {
        0.5
    };
    if invert {
        u = 1.0 - u;
    }
    (u * MAX_VALUE as f64).round() as u16
}

/// The three 10-bit values of a position `[slider 1 m, slider 2 m, turntable rad]`.
pub fn values(s: &Smc3Scaling, position: [f64; 3]) -> [u16; 3] {
    let tt = position[2].to_degrees();
    [
        scale(position[0], s.slider_min_m, s.slider_max_m, s.invert[0]),
        scale(position[1], s.slider_min_m, s.slider_max_m, s.invert[1]),
        scale(tt, s.turntable_min_deg, s.turntable_max_deg, s.invert[2]),
    ]
}

/// One tick's bytes for a position `[slider 1 m, slider 2 m, turntable rad]`.
pub fn encode(s: &Smc3Scaling, position: [f64; 3]) -> [u8; FRAME_LEN] {
    let v = values(s, position);
    let mut out = [0u8; FRAME_LEN];
    for (i, (val, letter)) in v.iter().zip([b'A', b'B', b'C']).enumerate() {
        out[5 * i..5 * i + 5].copy_from_slice(&[b'[', letter, (val >> 8) as u8, *val as u8, b']']);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_and_middle_of_the_range() {
        let s = Smc3Scaling::default();
        let out = encode(&s, [0.203, 0.2925, 0.0]);
        assert_eq!(&out[0..5], &[b'[', b'A', 0, 0, b']']);
        assert_eq!(&out[5..10], &[b'[', b'B', 3, 0xFF, b']']);
        // 0 degrees is the middle of −180…180: 511.5 rounds to 512.
        assert_eq!(&out[10..15], &[b'[', b'C', 2, 0, b']']);
    }

    #[test]
    fn clamps_inverts_and_survives_nan() {
        let mut s = Smc3Scaling::default();
        assert_eq!(values(&s, [1.0, -1.0, 10.0]), [1023, 0, 1023]);
        s.invert = [true, false, false];
        assert_eq!(values(&s, [0.203, f64::NAN, 0.0])[0..2], [1023, 512]);
    }
}
