//! Real-time scheduling for the cabinet runtime's threads (Linux).
//!
//! On a loaded 2-core cabinet PC a normal-priority control thread waits for
//! the CPU behind every other runnable task when its deadline comes; a
//! `SCHED_FIFO` thread preempts them at once. [`make_current_thread_realtime`]
//! asks for that, [`lock_memory`] keeps the process's pages resident (no page
//! fault in the loop), and [`tighten_timer_slack`] makes sleeps end on time.
//! Each needs privileges (`CAP_SYS_NICE`, `CAP_IPC_LOCK` or a matching
//! `RLIMIT_RTPRIO` / `RLIMIT_MEMLOCK`, e.g. from systemd's
//! `LimitRTPRIO=`/`LimitMEMLOCK=`); without them the call fails with an
//! [`RtError`] that the runtime reports, and the run goes on at normal
//! priority.

use thiserror::Error;

/// Why a real-time setting was not applied.
#[derive(Debug, Clone, Error, PartialEq, Eq)]
pub enum RtError {
    /// The priority is outside `SCHED_FIFO`'s range.
    #[error("real-time priority {priority} is outside 1..={max}")]
    BadPriority {
        /// The priority asked for.
        priority: i32,
        /// The largest allowed.
        max: i32,
    },
    /// The kernel refused (usually: no privilege).
    #[error("{what} refused: {message} (needs root, CAP_SYS_NICE/CAP_IPC_LOCK or raised rlimits)")]
    Refused {
        /// What was asked.
        what: &'static str,
        /// The OS error.
        message: String,
    },
    /// Not available on this platform.
    #[error("{0} is not supported on this platform")]
    Unsupported(&'static str),
}

/// Puts the calling thread under `SCHED_FIFO` at `priority` (1–99).
#[cfg(target_os = "linux")]
pub fn make_current_thread_realtime(priority: i32) -> Result<(), RtError> {
    // SAFETY: plain libc calls on the calling thread with a valid param.
    let max = unsafe { libc::sched_get_priority_max(libc::SCHED_FIFO) };
    if !(1..=max).contains(&priority) {
        return Err(RtError::BadPriority { priority, max });
    }
    let param = libc::sched_param {
        sched_priority: priority,
    };
    // SAFETY: pthread_self() is the calling thread; param outlives the call.
    let rc = unsafe { libc::pthread_setschedparam(libc::pthread_self(), libc::SCHED_FIFO, &param) };
    if rc == 0 {
        Ok(())
    } else {
        Err(RtError::Refused {
            what: "SCHED_FIFO",
            message: std::io::Error::from_raw_os_error(rc).to_string(),
        })
    }
}

/// Puts the calling thread under `SCHED_FIFO` at `priority` (1–99).
#[cfg(not(target_os = "linux"))]
pub fn make_current_thread_realtime(_priority: i32) -> Result<(), RtError> {
    Err(RtError::Unsupported("SCHED_FIFO"))
}

/// Locks the process's current and future pages in memory.
#[cfg(target_os = "linux")]
pub fn lock_memory() -> Result<(), RtError> {
    // SAFETY: mlockall has no memory-safety preconditions.
    let rc = unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) };
    if rc == 0 {
        Ok(())
    } else {
        Err(RtError::Refused {
            what: "mlockall",
            message: std::io::Error::last_os_error().to_string(),
        })
    }
}

/// Locks the process's current and future pages in memory.
#[cfg(not(target_os = "linux"))]
pub fn lock_memory() -> Result<(), RtError> {
    Err(RtError::Unsupported("mlockall"))
}

/// Sets the calling thread's timer slack to 1 ns (the default 50 µs lets
/// the kernel end a normal thread's sleep up to 50 µs late).
#[cfg(target_os = "linux")]
pub fn tighten_timer_slack() -> Result<(), RtError> {
    // SAFETY: PR_SET_TIMERSLACK takes an integer argument.
    let rc = unsafe { libc::prctl(libc::PR_SET_TIMERSLACK, 1 as libc::c_ulong, 0, 0, 0) };
    if rc == 0 {
        Ok(())
    } else {
        Err(RtError::Refused {
            what: "PR_SET_TIMERSLACK",
            message: std::io::Error::last_os_error().to_string(),
        })
    }
}

/// Sets the calling thread's timer slack to 1 ns.
#[cfg(not(target_os = "linux"))]
pub fn tighten_timer_slack() -> Result<(), RtError> {
    Err(RtError::Unsupported("PR_SET_TIMERSLACK"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn out_of_range_priority_is_refused_before_the_kernel() {
        let e = std::thread::spawn(|| make_current_thread_realtime(0))
            .join()
            .unwrap();
        if cfg!(target_os = "linux") {
            assert!(matches!(e, Err(RtError::BadPriority { priority: 0, .. })));
        }
        let e = std::thread::spawn(|| make_current_thread_realtime(1000))
            .join()
            .unwrap();
        assert!(e.is_err());
    }

    /// The calling thread's timer slack, ns (PR_GET_TIMERSLACK).
    #[cfg(target_os = "linux")]
    fn timer_slack_ns() -> i64 {
        // SAFETY: PR_GET_TIMERSLACK takes no argument and returns the slack.
        let rc = unsafe { libc::prctl(libc::PR_GET_TIMERSLACK, 0, 0, 0, 0) };
        assert!(
            rc >= 0,
            "PR_GET_TIMERSLACK: {}",
            std::io::Error::last_os_error()
        );
        i64::from(rc)
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn timer_slack_applies_to_this_thread() {
        // Start from a known 50 µs, tighten, read back 1 ns; a thread that
        // did not ask keeps what it inherited.
        let inherited = timer_slack_ns();
        let (before, after) = std::thread::spawn(|| {
            // SAFETY: PR_SET_TIMERSLACK takes an integer argument.
            let rc =
                unsafe { libc::prctl(libc::PR_SET_TIMERSLACK, 50_000 as libc::c_ulong, 0, 0, 0) };
            assert_eq!(rc, 0);
            let before = timer_slack_ns();
            tighten_timer_slack().unwrap();
            (before, timer_slack_ns())
        })
        .join()
        .unwrap();
        assert_eq!(before, 50_000);
        assert_eq!(after, 1, "slack read back after tightening");
        assert_eq!(
            timer_slack_ns(),
            inherited,
            "only the calling thread changes"
        );
    }

    #[cfg(not(target_os = "linux"))]
    #[test]
    fn timer_slack_is_unsupported_here() {
        assert!(matches!(
            tighten_timer_slack(),
            Err(RtError::Unsupported(_))
        ));
    }
}
