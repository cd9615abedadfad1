//! Robot files read from disk within a size: only regular files (a FIFO would hang the reader,
//! a device such as `/dev/zero` would fill memory), and never more than the limit plus one
//! byte, whatever the file's size claims.

use std::io::Read;
use std::path::Path;

/// The largest file, and the largest sum of a file and its includes (bytes): 64 MiB.
pub const MAX_FILE_BYTES: usize = 64 << 20;

/// Why a file was not read.
#[derive(Debug)]
pub(crate) enum Unread {
    /// There is no such file (or a symbolic link to nothing).
    Missing,
    /// It is a folder, a FIFO, a socket or a device (after following symbolic links).
    NotRegular,
    /// It holds more than the limit.
    TooLarge,
    /// Reading it failed.
    Io(std::io::Error),
}

impl Unread {
    /// Why, as a message says it (`limit` the size read at most).
    pub fn why(&self, limit: usize) -> String {
        match self {
            Unread::Missing => "no such file".into(),
            Unread::NotRegular => {
                "is not a regular file (a folder, FIFO, socket or device): not read".into()
            }
            Unread::TooLarge => format!("is larger than {}: not read", bytes(limit)),
            Unread::Io(e) => e.to_string(),
        }
    }
}

/// `n` bytes in MiB when a whole number of them, else in bytes.
pub(crate) fn bytes(n: usize) -> String {
    if n >= 1 << 20 && n.is_multiple_of(1 << 20) {
        format!("{} MiB", n >> 20)
    } else {
        format!("{n} bytes")
    }
}

/// The bytes of the regular file at `path` (symbolic links followed), at most `limit` of them.
pub(crate) fn read_regular(path: &Path, limit: usize) -> Result<Vec<u8>, Unread> {
    let io = |e: std::io::Error| match e.kind() {
        std::io::ErrorKind::NotFound => Unread::Missing,
        _ => Unread::Io(e),
    };
    // checked before opening (opening a FIFO blocks), and again on the file opened
    let meta = std::fs::metadata(path).map_err(io)?;
    if !meta.is_file() {
        return Err(Unread::NotRegular);
    }
    if meta.len() > limit as u64 {
        return Err(Unread::TooLarge);
    }
    let file = std::fs::File::open(path).map_err(io)?;
    if !file.metadata().map_err(io)?.is_file() {
        return Err(Unread::NotRegular);
    }
    let mut out = Vec::new();
    file.take(limit as u64 + 1)
        .read_to_end(&mut out)
        .map_err(io)?;
    if out.len() > limit {
        return Err(Unread::TooLarge);
    }
    Ok(out)
}
