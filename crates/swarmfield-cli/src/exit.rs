//! Exit codes, documented in the README.

use std::process::ExitCode;

/// The plan ran and succeeded (or the command did its job).
pub const SUCCESS: u8 = 0;
/// The plan ran but not every drone reached its goal without collision.
pub const PLAN_FAILED: u8 = 1;
/// Bad input: a scenario that does not parse or validate, a bad flag, a missing file.
pub const BAD_INPUT: u8 = 2;
/// An output could not be written (or already exists without `--force`).
pub const OUTPUT_ERROR: u8 = 3;
/// Stopped by Ctrl-C (SIGINT) or SIGTERM: 128 + 2, the shell convention.
pub const INTERRUPTED: u8 = 130;

/// An error that knows its exit code.
#[derive(Debug)]
pub struct Failure {
    /// Exit code.
    pub code: u8,
    /// The error.
    pub error: anyhow::Error,
}

impl Failure {
    /// Bad input.
    pub fn input(error: impl Into<anyhow::Error>) -> Self {
        Self { code: BAD_INPUT, error: error.into() }
    }

    /// Output could not be written.
    pub fn output(error: impl Into<anyhow::Error>) -> Self {
        Self { code: OUTPUT_ERROR, error: error.into() }
    }
}

/// Converts a command's result into the process exit code, printing the error chain.
pub fn finish(result: Result<u8, Failure>) -> ExitCode {
    match result {
        Ok(code) => ExitCode::from(code),
        Err(failure) => {
            eprintln!("error: {}", message(&failure.error));
            ExitCode::from(failure.code)
        }
    }
}

/// The error and its causes joined by `: `, as anyhow's `{:#}` writes them, except that a cause
/// the message already ends with is not repeated: errors that show their source in their own
/// message (`file.toml: No such file or directory (os error 2)`) and also return it as
/// `source()` would otherwise print the OS error twice.
fn message(error: &anyhow::Error) -> String {
    let mut text = error.to_string();
    for cause in error.chain().skip(1) {
        let cause = cause.to_string();
        if !text.ends_with(&cause) {
            text.push_str(": ");
            text.push_str(&cause);
        }
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug)]
    struct Shows(std::io::Error);

    impl std::fmt::Display for Shows {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            write!(f, "a.toml: {}", self.0)
        }
    }

    impl std::error::Error for Shows {
        fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
            Some(&self.0)
        }
    }

    #[test]
    fn a_cause_already_in_the_message_is_not_repeated() {
        let io = || std::io::Error::new(std::io::ErrorKind::NotFound, "gone");
        assert_eq!(message(&anyhow::Error::new(Shows(io()))), "a.toml: gone");
        // A cause the message does not show is still printed, after its context.
        let wrapped = anyhow::Error::new(io()).context("b.csv: cannot read");
        assert_eq!(message(&wrapped), "b.csv: cannot read: gone");
    }
}
