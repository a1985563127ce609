//! The one size-limited text reader: every input file of the workspace (URDFs, scenarios,
//! `solve` problems, and later meshes) is read through [`read_limited`], which never reads more
//! than one byte past the limit, so a huge or endless input (`/dev/zero`, a pipe) costs at most
//! `max_bytes + 1` bytes of memory.

use std::io::Read;
use std::path::Path;

use thiserror::Error;

/// Why a size-limited read failed. The caller names the file (this error does not).
#[derive(Debug, Error)]
pub enum ReadLimitedError {
    /// The file could not be opened or read.
    #[error("cannot read: {0}")]
    Io(#[from] std::io::Error),
    /// The input is larger than `limit` bytes. `found` is its size when the file system
    /// reports one; for a stream (or a file that grew while read), only "more than the limit"
    /// is known and `found` is `None`.
    #[error("{} is larger than the limit of {limit} bytes", match found {
        Some(n) => format!("{n} bytes"),
        None => "the input".to_string(),
    })]
    TooLarge {
        /// The limit (bytes).
        limit: u64,
        /// The size (bytes) when known.
        found: Option<u64>,
    },
    /// The path names something that is not a regular file (a directory, a FIFO, a device):
    /// a FIFO would block the reader forever and a device can be endless.
    #[error("not a regular file ({kind})")]
    NotAFile {
        /// What it is instead.
        kind: &'static str,
    },
    /// The input is not UTF-8.
    #[error("not UTF-8 (invalid byte at offset {offset})")]
    NotUtf8 {
        /// Byte offset of the first invalid byte.
        offset: usize,
    },
}

/// Reads the UTF-8 file `path` of at most `max_bytes` bytes. Anything but a regular file (after
/// symbolic links) is refused before it is opened, and a file whose size exceeds the limit
/// before any byte is read. (Standard input goes through [`read_stream_limited`].)
pub fn read_limited(path: &Path, max_bytes: u64) -> Result<String, ReadLimitedError> {
    String::from_utf8(read_limited_bytes(path, max_bytes)?).map_err(|e| ReadLimitedError::NotUtf8 {
        offset: e.utf8_error().valid_up_to(),
    })
}

/// The same for a binary file (a mesh): its bytes, under the same rules.
pub fn read_limited_bytes(path: &Path, max_bytes: u64) -> Result<Vec<u8>, ReadLimitedError> {
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(ReadLimitedError::NotAFile {
            kind: file_kind(&meta.file_type()),
        });
    }
    let file = std::fs::File::open(path)?;
    if let Ok(meta) = file.metadata()
        && meta.is_file()
        && meta.len() > max_bytes
    {
        return Err(ReadLimitedError::TooLarge {
            limit: max_bytes,
            found: Some(meta.len()),
        });
    }
    let mut bytes = Vec::new();
    file.take(max_bytes.saturating_add(1))
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > max_bytes {
        return Err(ReadLimitedError::TooLarge {
            limit: max_bytes,
            found: None,
        });
    }
    Ok(bytes)
}

/// What a non-regular file is, for the message.
fn file_kind(t: &std::fs::FileType) -> &'static str {
    if t.is_dir() {
        return "a directory";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO";
        } else if t.is_char_device() {
            return "a character device";
        } else if t.is_block_device() {
            return "a block device";
        } else if t.is_socket() {
            return "a socket";
        }
    }
    "a special file"
}

/// Reads a UTF-8 stream (standard input, a pipe) of at most `max_bytes` bytes, reading at most
/// `max_bytes + 1`.
pub fn read_stream_limited(reader: impl Read, max_bytes: u64) -> Result<String, ReadLimitedError> {
    let mut bytes = Vec::new();
    reader
        .take(max_bytes.saturating_add(1))
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > max_bytes {
        return Err(ReadLimitedError::TooLarge {
            limit: max_bytes,
            found: None,
        });
    }
    String::from_utf8(bytes).map_err(|e| ReadLimitedError::NotUtf8 {
        offset: e.utf8_error().valid_up_to(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str, bytes: &[u8]) -> std::path::PathBuf {
        let p = std::env::temp_dir().join(format!("loadshare-read-{}-{name}", std::process::id()));
        std::fs::write(&p, bytes).unwrap();
        p
    }

    #[test]
    fn reads_up_to_the_limit_and_refuses_one_byte_more() {
        let p = temp("limit", b"12345");
        assert_eq!(read_limited(&p, 5).unwrap(), "12345");
        match read_limited(&p, 4) {
            Err(ReadLimitedError::TooLarge {
                limit: 4,
                found: Some(5),
            }) => {}
            other => panic!("{other:?}"),
        }
        std::fs::remove_file(p).unwrap();
    }

    #[test]
    fn special_files_are_refused_before_they_are_opened() {
        for (path, kind) in [("/dev/zero", "a character device"), ("/tmp", "a directory")] {
            match read_limited(Path::new(path), 100) {
                Err(ReadLimitedError::NotAFile { kind: k }) => assert_eq!(k, kind),
                other => panic!("{path}: {other:?}"),
            }
        }
    }

    #[test]
    fn an_endless_stream_is_cut_one_byte_past_the_limit() {
        let endless = std::io::repeat(b'a');
        match read_stream_limited(endless, 1000) {
            Err(ReadLimitedError::TooLarge {
                limit: 1000,
                found: None,
            }) => {}
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn invalid_utf8_names_the_offset_and_a_missing_file_is_io() {
        let p = temp("utf8", b"ab\xffcd");
        match read_limited(&p, 100) {
            Err(ReadLimitedError::NotUtf8 { offset: 2 }) => {}
            other => panic!("{other:?}"),
        }
        std::fs::remove_file(&p).unwrap();
        assert!(matches!(
            read_limited(&p, 100),
            Err(ReadLimitedError::Io(_))
        ));
    }
}
