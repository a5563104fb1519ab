//! Child processes of the process tests: waiting for one to end within a
//! bound that only a hung test reaches, and one whose stderr a thread
//! collects while the test waits for a line.

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Waits for `child` to end, polling, and returns its exit code (-1 when
/// killed by a signal), stdout and stderr; kills it and panics after
/// `patience`.
pub fn wait(mut child: Child, patience: Duration) -> (i32, String, String) {
    let t = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let out = child.wait_with_output().unwrap();
            return (
                status.code().unwrap_or(-1),
                String::from_utf8_lossy(&out.stdout).into_owned(),
                String::from_utf8_lossy(&out.stderr).into_owned(),
            );
        }
        if t.elapsed() > patience {
            let _ = child.kill();
            panic!("bridge did not end");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Waits for `child` to end, polling, and returns its exit status; kills
/// it and panics after `patience`.
pub fn wait_status(child: &mut Child, patience: Duration) -> std::process::ExitStatus {
    let t = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status;
        }
        if t.elapsed() > patience {
            let _ = child.kill();
            panic!("the child did not end");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// A child with its stderr collected by a thread; every wait is bounded by
/// `patience`.
pub struct Proc {
    /// The process.
    pub child: Child,
    err: Arc<Mutex<String>>,
    reader: Option<JoinHandle<()>>,
    patience: Duration,
}

impl Proc {
    /// Spawns `cmd` with stdout and stderr piped.
    pub fn spawn(mut cmd: Command, patience: Duration) -> Self {
        let mut child = cmd
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let stderr = child.stderr.take().unwrap();
        let err = Arc::new(Mutex::new(String::new()));
        let e = err.clone();
        let reader = std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                let mut s = e.lock().unwrap();
                s.push_str(&line);
                s.push('\n');
            }
        });
        Self {
            child,
            err,
            reader: Some(reader),
            patience,
        }
    }

    /// Its stderr so far.
    pub fn stderr(&self) -> String {
        self.err.lock().unwrap().clone()
    }

    /// Waits until its stderr contains `text`; panics if it exits first.
    pub fn wait_stderr(&mut self, text: &str) {
        let t = Instant::now();
        while !self.err.lock().unwrap().contains(text) {
            if let Some(s) = self.child.try_wait().unwrap() {
                panic!("exited {s} before {text:?}: {}", self.err.lock().unwrap());
            }
            assert!(
                t.elapsed() < self.patience,
                "no {text:?}: {}",
                self.err.lock().unwrap()
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// Sends it SIGINT.
    pub fn interrupt(&self) {
        // SAFETY: signalling our own child by its pid.
        unsafe {
            libc::kill(self.child.id() as i32, libc::SIGINT);
        }
    }

    /// Waits for it to end: exit code, stdout, stderr.
    pub fn finish(mut self) -> (i32, String, String) {
        let t = Instant::now();
        let status = loop {
            if let Some(s) = self.child.try_wait().unwrap() {
                break s;
            }
            if t.elapsed() > self.patience {
                let _ = self.child.kill();
                panic!("hung: {}", self.err.lock().unwrap());
            }
            std::thread::sleep(Duration::from_millis(20));
        };
        let mut out = String::new();
        std::io::Read::read_to_string(self.child.stdout.as_mut().unwrap(), &mut out).unwrap();
        self.reader.take().unwrap().join().unwrap();
        let err = self.err.lock().unwrap().clone();
        (status.code().unwrap_or(-1), out, err)
    }
}
