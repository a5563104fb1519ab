//! A pseudo-terminal for tests that drive a program's terminal (the
//! keyboard controls): open one, read and write its master side, compare
//! terminal settings.

use std::os::fd::{AsRawFd, FromRawFd, OwnedFd};

/// A pseudo-terminal: (master, slave).
pub fn openpty() -> (OwnedFd, OwnedFd) {
    let (mut m, mut s) = (0, 0);
    // SAFETY: openpty writes two descriptors; null name, termios and size.
    let r = unsafe {
        libc::openpty(
            &mut m,
            &mut s,
            std::ptr::null_mut(),
            std::ptr::null(),
            std::ptr::null(),
        )
    };
    assert_eq!(r, 0, "openpty: {}", std::io::Error::last_os_error());
    // SAFETY: fresh descriptors owned from here on.
    unsafe { (OwnedFd::from_raw_fd(m), OwnedFd::from_raw_fd(s)) }
}

pub fn termios(fd: &OwnedFd) -> libc::termios {
    // SAFETY: zeroed termios filled by tcgetattr on a valid descriptor.
    let mut t: libc::termios = unsafe { std::mem::zeroed() };
    assert_eq!(unsafe { libc::tcgetattr(fd.as_raw_fd(), &mut t) }, 0);
    t
}

pub fn same_settings(a: &libc::termios, b: &libc::termios) -> bool {
    a.c_iflag == b.c_iflag
        && a.c_oflag == b.c_oflag
        && a.c_cflag == b.c_cflag
        && a.c_lflag == b.c_lflag
        && a.c_cc == b.c_cc
}

/// Reads what the master side has (non-blocking) into `buf`.
pub fn drain(master: &OwnedFd, buf: &mut String) {
    let mut b = [0u8; 4096];
    loop {
        // SAFETY: reading into a stack buffer from a non-blocking descriptor.
        let n = unsafe { libc::read(master.as_raw_fd(), b.as_mut_ptr().cast(), b.len()) };
        if n <= 0 {
            return;
        }
        buf.push_str(&String::from_utf8_lossy(&b[..n as usize]));
    }
}

pub fn write_keys(master: &OwnedFd, keys: &[u8]) {
    // SAFETY: writing a byte slice to a valid descriptor.
    let n = unsafe { libc::write(master.as_raw_fd(), keys.as_ptr().cast(), keys.len()) };
    assert_eq!(n as usize, keys.len());
}

pub fn nonblocking(fd: &OwnedFd) {
    // SAFETY: fcntl on a valid descriptor.
    unsafe {
        let fl = libc::fcntl(fd.as_raw_fd(), libc::F_GETFL);
        libc::fcntl(fd.as_raw_fd(), libc::F_SETFL, fl | libc::O_NONBLOCK);
    }
}
