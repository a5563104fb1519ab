//! `--controls keyboard`: the terminal in raw mode, for demos without
//! hardware (docs/design.md §13.4).
//!
//! | key | does |
//! |---|---|
//! | ↑ / `w`, ↓ / `s` | elevator forward (nose down) / back, by [`STEP`] |
//! | ← / `a`, → / `d` | aileron left / right |
//! | `z`, `x` | rudder left / right |
//! | PgUp / `+` / `=`, PgDn / `-` | throttle up / down |
//! | `b` | wheel brakes on / off |
//! | `]`, `[` | flaps down / up by a quarter |
//! | space | elevator, aileron and rudder to the centre |
//! | `e`, `p`, `h`, `r`, `q` | engage, park, pause (hold), reset, stop |
//!
//! Raw mode here means: no line buffering and no echo, reads that return at
//! once; Ctrl-C still raises SIGINT (the run's stop), and output processing
//! stays on so the status line prints as before. The terminal's settings
//! are restored on every exit path: when the source is dropped (the end of
//! the run, an error, a signal's orderly stop), and by a panic hook if a
//! thread panics. Only a `SIGKILL` leaves it raw (`stty sane` mends it).

use super::{Action, Channel, ControlSource, ControlsError, InputEvent};
use std::os::fd::RawFd;
use std::sync::Mutex;

/// How far one key press moves a stick or throttle channel, normalised.
pub const STEP: f64 = 0.05;
/// How far one key press moves the flaps, normalised.
pub const FLAP_STEP: f64 = 0.25;

/// The terminal settings to put back: the descriptor and its termios before
/// raw mode. The panic hook reads it too.
static SAVED: Mutex<Option<(RawFd, libc::termios)>> = Mutex::new(None);

/// Puts the saved settings back, if any (idempotent).
fn restore_saved() {
    let saved = match SAVED.lock() {
        Ok(mut g) => g.take(),
        Err(p) => p.into_inner().take(),
    };
    if let Some((fd, t)) = saved {
        // SAFETY: `t` is a termios read from this descriptor by tcgetattr.
        unsafe { libc::tcsetattr(fd, libc::TCSANOW, &t) };
    }
}

/// A terminal in raw mode; dropping it restores the settings it found.
#[derive(Debug)]
pub struct RawTerminal {
    fd: RawFd,
}

impl RawTerminal {
    /// Puts the terminal on `fd` in raw mode (see the module docs).
    ///
    /// # Errors
    /// `fd` is not a terminal, or its settings cannot be changed.
    pub fn enter(fd: RawFd) -> Result<Self, ControlsError> {
        // SAFETY: isatty only inspects the descriptor.
        if unsafe { libc::isatty(fd) } != 1 {
            return Err(ControlsError::Terminal(format!(
                "descriptor {fd} (standard input) is not a terminal; use joystick or replay:FILE"
            )));
        }
        // SAFETY: an all-zero termios is a valid value for tcgetattr to fill.
        let mut t: libc::termios = unsafe { std::mem::zeroed() };
        // SAFETY: valid descriptor and termios pointer.
        if unsafe { libc::tcgetattr(fd, &mut t) } != 0 {
            return Err(ControlsError::Terminal(format!(
                "reading the terminal settings: {}",
                std::io::Error::last_os_error()
            )));
        }
        install_panic_hook();
        {
            let mut g = SAVED.lock().unwrap_or_else(|p| p.into_inner());
            if g.is_some() {
                return Err(ControlsError::Terminal(
                    "the terminal is already in raw mode".into(),
                ));
            }
            *g = Some((fd, t));
        }
        let mut raw = t;
        raw.c_lflag &= !(libc::ICANON | libc::ECHO | libc::IEXTEN);
        raw.c_iflag &= !(libc::IXON | libc::ICRNL);
        raw.c_cc[libc::VMIN] = 0;
        raw.c_cc[libc::VTIME] = 0;
        // SAFETY: valid descriptor and termios.
        if unsafe { libc::tcsetattr(fd, libc::TCSANOW, &raw) } != 0 {
            let e = std::io::Error::last_os_error();
            restore_saved();
            return Err(ControlsError::Terminal(format!("setting raw mode: {e}")));
        }
        Ok(Self { fd })
    }

    /// The descriptor.
    pub fn fd(&self) -> RawFd {
        self.fd
    }
}

impl Drop for RawTerminal {
    fn drop(&mut self) {
        restore_saved();
    }
}

fn install_panic_hook() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            restore_saved();
            previous(info);
        }));
    });
}

/// What a key means.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Key {
    /// Move a channel by this much.
    Nudge(Channel, f64),
    /// Toggle the brakes.
    Brakes,
    /// Centre the stick and pedals.
    Centre,
    /// Ask for an action.
    Action(Action),
}

/// The keys in `bytes` (complete escape sequences only), and how many bytes
/// were used (an escape sequence cut at the end is left for the next read).
pub fn parse_keys(bytes: &[u8], keys: &mut Vec<Key>) -> usize {
    let mut i = 0;
    while i < bytes.len() {
        let b = bytes[i];
        if b == 0x1b {
            // ESC [ X or ESC O X (arrows), ESC [ 5 ~ / ESC [ 6 ~ (pages).
            if i + 1 >= bytes.len() {
                return i;
            }
            if bytes[i + 1] == b'[' || bytes[i + 1] == b'O' {
                if i + 2 >= bytes.len() {
                    return i;
                }
                let k = bytes[i + 2];
                let key = match k {
                    b'A' => Some(Key::Nudge(Channel::Elevator, STEP)),
                    b'B' => Some(Key::Nudge(Channel::Elevator, -STEP)),
                    b'C' => Some(Key::Nudge(Channel::Aileron, STEP)),
                    b'D' => Some(Key::Nudge(Channel::Aileron, -STEP)),
                    b'5' | b'6' => {
                        if i + 3 >= bytes.len() {
                            return i;
                        }
                        i += 1;
                        Some(Key::Nudge(
                            Channel::Throttle,
                            if k == b'5' { STEP } else { -STEP },
                        ))
                    }
                    _ => None,
                };
                keys.extend(key);
                i += 3;
                continue;
            }
            // A lone ESC: ignored.
            i += 1;
            continue;
        }
        let key = match b {
            b'w' => Some(Key::Nudge(Channel::Elevator, STEP)),
            b's' => Some(Key::Nudge(Channel::Elevator, -STEP)),
            b'a' => Some(Key::Nudge(Channel::Aileron, -STEP)),
            b'd' => Some(Key::Nudge(Channel::Aileron, STEP)),
            b'z' => Some(Key::Nudge(Channel::Rudder, -STEP)),
            b'x' => Some(Key::Nudge(Channel::Rudder, STEP)),
            b'+' | b'=' => Some(Key::Nudge(Channel::Throttle, STEP)),
            b'-' => Some(Key::Nudge(Channel::Throttle, -STEP)),
            b']' => Some(Key::Nudge(Channel::Flaps, FLAP_STEP)),
            b'[' => Some(Key::Nudge(Channel::Flaps, -FLAP_STEP)),
            b'b' => Some(Key::Brakes),
            b' ' => Some(Key::Centre),
            b'e' => Some(Key::Action(Action::Engage)),
            b'p' => Some(Key::Action(Action::Park)),
            b'h' => Some(Key::Action(Action::Pause)),
            b'r' => Some(Key::Action(Action::Reset)),
            b'q' => Some(Key::Action(Action::Stop)),
            _ => None,
        };
        keys.extend(key);
        i += 1;
    }
    i
}

/// `keyboard` as a [`ControlSource`].
#[derive(Debug)]
pub struct KeyboardSource {
    term: RawTerminal,
    pending: [u8; 16],
    pending_len: usize,
    brakes_on: bool,
    keys: Vec<Key>,
    failed: bool,
}

impl KeyboardSource {
    /// The terminal on standard input, in raw mode.
    ///
    /// # Errors
    /// Standard input is not a terminal, or raw mode is refused.
    pub fn open_stdin() -> Result<Self, ControlsError> {
        Self::open(libc::STDIN_FILENO)
    }

    /// The terminal on `fd`, in raw mode.
    ///
    /// # Errors
    /// `fd` is not a terminal, or raw mode is refused.
    pub fn open(fd: RawFd) -> Result<Self, ControlsError> {
        Ok(Self {
            term: RawTerminal::enter(fd)?,
            pending: [0; 16],
            pending_len: 0,
            brakes_on: false,
            keys: Vec::with_capacity(64),
            failed: false,
        })
    }
}

impl ControlSource for KeyboardSource {
    fn describe(&self) -> String {
        "keyboard".into()
    }

    fn channels(&self) -> Vec<(Channel, bool)> {
        Channel::ALL.iter().map(|c| (*c, false)).collect()
    }

    fn poll(&mut self, _t_s: f64, out: &mut Vec<InputEvent>) {
        if self.failed {
            return;
        }
        let mut buf = [0u8; 256];
        let n0 = self.pending_len;
        buf[..n0].copy_from_slice(&self.pending[..n0]);
        // SAFETY: reading into the free part of a stack buffer; VMIN = 0 and
        // VTIME = 0 make the read return at once.
        let n = unsafe {
            libc::read(
                self.term.fd(),
                buf[n0..].as_mut_ptr().cast(),
                buf.len() - n0,
            )
        };
        if n < 0 {
            let e = std::io::Error::last_os_error();
            if e.kind() != std::io::ErrorKind::WouldBlock
                && e.kind() != std::io::ErrorKind::Interrupted
            {
                self.failed = true;
                out.push(InputEvent::Lost {
                    device: usize::MAX,
                    name: "keyboard".into(),
                    why: e.to_string(),
                });
            }
            return;
        }
        let len = n0 + n as usize;
        self.keys.clear();
        let used = parse_keys(&buf[..len], &mut self.keys);
        let rest = (len - used).min(self.pending.len());
        self.pending[..rest].copy_from_slice(&buf[used..used + rest]);
        self.pending_len = rest;
        for k in &self.keys {
            out.push(match *k {
                Key::Nudge(channel, delta) => InputEvent::Nudge { channel, delta },
                Key::Brakes => {
                    self.brakes_on = !self.brakes_on;
                    InputEvent::Set {
                        channel: Channel::Brake,
                        value: if self.brakes_on { 1.0 } else { 0.0 },
                    }
                }
                Key::Centre => InputEvent::Centre,
                Key::Action(a) => InputEvent::Action(a),
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arrows_and_letters_are_keys_and_a_cut_sequence_waits() {
        let mut keys = Vec::new();
        let used = parse_keys(b"\x1b[Aw\x1b[6~q\x1b[", &mut keys);
        assert_eq!(used, 9);
        assert_eq!(
            keys,
            vec![
                Key::Nudge(Channel::Elevator, STEP),
                Key::Nudge(Channel::Elevator, STEP),
                Key::Nudge(Channel::Throttle, -STEP),
                Key::Action(Action::Stop),
            ]
        );
    }
}
