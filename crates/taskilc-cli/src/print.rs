//! Printing to the terminal.

/// `println!` that ends quietly when stdout is closed (`taskilc run | head -1`): the files are
/// written before anything is printed, so a reader that stops early loses nothing.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout().lock(), $($arg)*);
    }};
}
pub(crate) use say;
