//! Bounded line reading. A session line is at most [`MAX_LINE`] bytes, so a file without
//! newlines costs one buffer of that size, never the whole file, and the reader's own buffer is
//! the only copy (lines are handed out as slices of it).

use std::io::{self, Read};

/// The longest line a session file may hold, newline excluded. amps-lab's longest line, a
/// header with every profile field, is a few kilobytes.
pub const MAX_LINE: usize = 1 << 20;

/// How much is read at a time.
const CHUNK: usize = 64 * 1024;

/// The most the buffer ever holds: one longest line, its newline, and a read's worth.
const CAPACITY: usize = MAX_LINE + 1 + CHUNK;

/// One line as read.
#[derive(Debug, Clone, Copy)]
pub struct Line<'a> {
    /// Byte offset of the line's start in the file.
    pub offset: u64,
    /// The line without its newline.
    pub bytes: &'a [u8],
    /// Whether a newline ended it (only a file's last line can lack one).
    pub newline: bool,
}

/// Why no line could be read.
#[derive(Debug, thiserror::Error)]
pub enum LineError {
    #[error(transparent)]
    Io(#[from] io::Error),
    /// More than [`MAX_LINE`] bytes without a newline; nothing after it is read.
    #[error("longer than {MAX_LINE} bytes")]
    TooLong,
}

/// Splits a byte stream into lines of at most [`MAX_LINE`] bytes.
#[derive(Debug)]
pub struct Lines<R> {
    inner: R,
    buf: Vec<u8>,
    /// The first byte of `buf` not yet handed out.
    start: usize,
    /// The end of the bytes read into `buf`.
    end: usize,
    /// The file offset of `buf[start]`.
    offset: u64,
    eof: bool,
}

impl<R: Read> Lines<R> {
    /// Read lines from `inner`, whose next byte is at `offset` in its file.
    pub fn new(inner: R, offset: u64) -> Lines<R> {
        Lines {
            inner,
            buf: vec![0; 2 * CHUNK],
            start: 0,
            end: 0,
            offset,
            eof: false,
        }
    }

    /// The next line, or `None` at the end of the stream.
    pub fn next_line(&mut self) -> Result<Option<Line<'_>>, LineError> {
        let mut scanned = self.start;
        loop {
            if let Some(i) = memchr::memchr(b'\n', &self.buf[scanned..self.end]) {
                let newline_at = scanned + i;
                if newline_at - self.start > MAX_LINE {
                    return Err(LineError::TooLong);
                }
                return Ok(Some(self.take(newline_at, true)));
            }
            if self.end - self.start > MAX_LINE {
                return Err(LineError::TooLong);
            }
            if self.eof {
                if self.start == self.end {
                    return Ok(None);
                }
                return Ok(Some(self.take(self.end, false)));
            }
            scanned = self.end - self.start;
            self.make_room();
            scanned += self.start;
            match self.inner.read(&mut self.buf[self.end..]) {
                Ok(0) => self.eof = true,
                Ok(n) => self.end += n,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
                Err(e) => return Err(e.into()),
            }
        }
    }

    /// Hand out `buf[start..line_end]`, skipping the newline if there is one.
    fn take(&mut self, line_end: usize, newline: bool) -> Line<'_> {
        let start = self.start;
        let next = line_end + usize::from(newline);
        let offset = self.offset;
        self.offset += (next - start) as u64;
        self.start = next;
        Line {
            offset,
            bytes: &self.buf[start..line_end],
            newline,
        }
    }

    /// At least a chunk free after `end`: move the unread bytes to the front, and grow the
    /// buffer (up to [`CAPACITY`]) only when a line is longer than what it holds.
    fn make_room(&mut self) {
        if self.buf.len() - self.end >= CHUNK {
            return;
        }
        self.buf.copy_within(self.start..self.end, 0);
        self.end -= self.start;
        self.start = 0;
        if self.buf.len() - self.end < CHUNK {
            let len = (self.buf.len() * 2).min(CAPACITY);
            self.buf.resize(len, 0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all(input: &[u8]) -> Vec<(u64, Vec<u8>, bool)> {
        let mut lines = Lines::new(input, 0);
        let mut out = Vec::new();
        while let Some(l) = lines.next_line().unwrap() {
            out.push((l.offset, l.bytes.to_vec(), l.newline));
        }
        out
    }

    #[test]
    fn lines_carry_their_offsets_and_whether_a_newline_ended_them() {
        assert_eq!(
            all(b"ab\n\ncd"),
            vec![
                (0, b"ab".to_vec(), true),
                (3, vec![], true),
                (4, b"cd".to_vec(), false)
            ]
        );
        assert!(all(b"").is_empty());
    }

    #[test]
    fn lines_across_many_reads_come_out_whole() {
        // Lines of growing length so that boundaries fall everywhere in the chunks.
        let mut input = Vec::new();
        let mut expected = Vec::new();
        for n in 0..600 {
            let line = vec![b'a' + (n % 26) as u8; n * 7];
            expected.push((input.len() as u64, line.clone(), true));
            input.extend_from_slice(&line);
            input.push(b'\n');
        }
        assert_eq!(all(&input), expected);
    }

    #[test]
    fn a_line_of_exactly_the_limit_is_read_and_one_byte_more_is_refused() {
        let mut ok = vec![b'x'; MAX_LINE];
        ok.push(b'\n');
        ok.extend_from_slice(b"next\n");
        let lines = all(&ok);
        assert_eq!(lines.len(), 2);
        assert_eq!(lines[0].1.len(), MAX_LINE);
        assert_eq!(lines[1], ((MAX_LINE + 1) as u64, b"next".to_vec(), true));

        let mut long = vec![b'x'; MAX_LINE + 1];
        long.push(b'\n');
        let mut lines = Lines::new(&long[..], 0);
        assert!(matches!(lines.next_line(), Err(LineError::TooLong)));
    }

    /// An endless stream without newlines, like `/dev/zero`.
    struct Zeros {
        served: usize,
    }

    impl Read for Zeros {
        fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
            buf.fill(0);
            self.served += buf.len();
            Ok(buf.len())
        }
    }

    #[test]
    fn an_endless_line_stops_after_the_limit_without_reading_on() {
        let mut lines = Lines::new(Zeros { served: 0 }, 0);
        assert!(matches!(lines.next_line(), Err(LineError::TooLong)));
        assert!(lines.inner.served <= CAPACITY, "{}", lines.inner.served);
        assert!(lines.buf.len() <= CAPACITY);
    }
}
