//! The exit codes of `drillsim`, by class: the one place that defines them
//! (`--help` prints [`HELP`], docs/safety.md has the same table, checked by
//! `tests/it/docs.rs`).
//!
//! | code | class |
//! |---|---|
//! | 0 | ok |
//! | 1 | a run diverged, or a check (`validate`, `merge` with missing points) failed |
//! | 2 | bad input: a scenario, an option or a destination refused before any work |
//! | 3 | an I/O failure on the way (cannot create, write or rename; disk full; read-only; name too long) |
//! | 4 | the output folder is locked by another process |
//! | 130 | interrupted (SIGINT, SIGTERM) |

use std::path::Path;

/// How a command ended, as its exit code.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Exit {
    /// Everything done.
    Ok = 0,
    /// A run diverged or a check failed.
    Failed = 1,
    /// Bad input (scenario, option, destination) refused before any work.
    BadInput = 2,
    /// An I/O failure on the way.
    Io = 3,
    /// The output folder is locked by another process.
    Locked = 4,
    /// Interrupted by SIGINT or SIGTERM.
    Interrupted = 130,
}

impl Exit {
    /// Every class, in code order.
    pub const ALL: [Exit; 6] = [
        Exit::Ok,
        Exit::Failed,
        Exit::BadInput,
        Exit::Io,
        Exit::Locked,
        Exit::Interrupted,
    ];

    /// The exit code.
    pub fn code(self) -> u8 {
        self as u8
    }

    /// What the class means, in words (the table of [`HELP`]).
    pub fn meaning(self) -> &'static str {
        match self {
            Exit::Ok => "ok",
            Exit::Failed => "a run diverged, or a check failed (validate; merge with points missing)",
            Exit::BadInput => {
                "bad input: a scenario, an option or a destination refused before any work"
            }
            Exit::Io => {
                "I/O failure on the way: cannot create, write or rename (disk full, read-only, name too long, --out onto a file)"
            }
            Exit::Locked => "the output folder is locked by another drillsim",
            Exit::Interrupted => "interrupted (SIGINT, SIGTERM); the outputs so far are kept",
        }
    }
}

/// The after-text of `drillsim --help`: the table of exit codes.
pub const HELP: &str = "Exit codes:
    0    ok
    1    a run diverged, or a check failed (validate; merge with points missing)
    2    bad input: a scenario, an option or a destination refused before any work
    3    I/O failure on the way: cannot create, write or rename (disk full, read-only, name too long, --out onto a file)
    4    the output folder is locked by another drillsim
    130  interrupted (SIGINT, SIGTERM); the outputs so far are kept";

/// An I/O error with the operation and the path said: "cannot create
/// folder /x/y: Not a directory (os error 20)". The kind is kept.
pub fn io_at(op: &str, path: &Path, e: std::io::Error) -> std::io::Error {
    std::io::Error::new(e.kind(), format!("cannot {op} {}: {e}", path.display()))
}

/// [`io_at`] as a closure for `map_err`.
pub fn at<'a>(op: &'a str, path: &'a Path) -> impl FnOnce(std::io::Error) -> std::io::Error + 'a {
    move |e| io_at(op, path, e)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_help_table_lists_every_class_with_its_code_and_meaning() {
        let lines: Vec<&str> = HELP.lines().skip(1).collect();
        assert_eq!(lines.len(), Exit::ALL.len());
        for (l, e) in lines.iter().zip(Exit::ALL) {
            let mut parts = l.split_whitespace();
            assert_eq!(parts.next(), Some(e.code().to_string().as_str()), "{l}");
            assert!(l.ends_with(e.meaning()), "{l} vs {}", e.meaning());
        }
    }

    #[test]
    fn an_io_error_names_the_operation_and_the_path_and_keeps_its_kind() {
        let e = std::io::Error::from(std::io::ErrorKind::NotFound);
        let w = io_at("create folder", Path::new("/x/y"), e);
        assert_eq!(w.kind(), std::io::ErrorKind::NotFound);
        assert!(
            w.to_string().starts_with("cannot create folder /x/y: "),
            "{w}"
        );
    }
}
