//! Helpers shared by the integration tests that interrupt the real binary.

use std::ffi::OsStr;
use std::io::{BufRead, BufReader};
use std::process::{Command, ExitStatus, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// How long a step of the exchange may take before the test gives up (a hang, not a timing).
const PATIENCE: Duration = Duration::from_secs(120);

/// Runs `swarmfield ARGS` with the test hook `SWARMFIELD_TEST_PAUSE_AFTER=after` (see
/// `src/test_hook.rs`), waits for its `test hook: paused after AFTER UNIT` line on stderr,
/// sends SIGINT while it is paused there, and returns the exit status and the whole stderr.
/// Nothing here depends on timing: the command cannot go on past the pause before the signal.
pub fn interrupt_when_paused<S: AsRef<OsStr>>(args: &[S], after: usize, unit: &str) -> (ExitStatus, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_swarmfield"))
        .args(args)
        .env("SWARMFIELD_TEST_PAUSE_AFTER", after.to_string())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (tx, rx) = mpsc::channel();
    let stderr = child.stderr.take().unwrap();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    let ready = format!("test hook: paused after {after} {unit}");
    let mut seen = Vec::new();
    loop {
        match rx.recv_timeout(PATIENCE) {
            Ok(line) => {
                let paused = line == ready;
                seen.push(line);
                if paused {
                    break;
                }
            }
            Err(e) => {
                let _ = child.kill();
                panic!("no {ready:?} on stderr ({e}); the command ended or hung:\n{}", seen.join("\n"));
            }
        }
    }
    let kill = Command::new("kill").arg("-INT").arg(child.id().to_string()).status().unwrap();
    assert!(kill.success());
    let deadline = Instant::now() + PATIENCE;
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("no exit after SIGINT:\n{}", seen.join("\n"));
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    // The reader ends at the end of stderr, which the exit closes.
    seen.extend(rx.iter());
    (status, seen.join("\n"))
}
