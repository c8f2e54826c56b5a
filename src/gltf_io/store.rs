//! Where buffer bytes live, so that an asset never has to hold its
//! buffers whole.
//!
//! A buffer is a [`Layout`]: its byte length and a sorted list of
//! [`Piece`]s, each a run of bytes taken from the buffer's original bytes
//! (its [`Base`]: a byte range of the input file read on demand, or bytes
//! in memory for data URIs and [`super::Asset::from_slice`]) or from a
//! chunk of new bytes in the asset's [`Chunks`]. Bytes no piece covers
//! (alignment padding) are zeros. Editing appends pieces; pruning
//! rebuilds the piece list (the compacted layout) without copying a byte;
//! saving streams the pieces to the output.
//!
//! New chunks stay in memory up to [`MEMORY_BUDGET_BYTES`] in total;
//! later ones go to an unnamed scratch file in the system's temporary
//! folder (deleted by the operating system when the asset is dropped), so
//! the memory an edit takes does not grow with the output. When no
//! scratch file can be made, chunks stay in memory.

use std::borrow::Cow;
use std::fs::File;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::SystemTime;

/// New chunk bytes kept in memory before later chunks go to the scratch
/// file (bytes, over all chunks of one asset).
pub const MEMORY_BUDGET_BYTES: u64 = 4 << 20;

/// Bytes moved per read when streaming a file range (bytes).
pub(crate) const COPY_BLOCK_BYTES: usize = 1 << 20;

/// Reads exactly `buf.len()` bytes of `file` at `offset`, without moving
/// a shared cursor (so threads may read one file at once).
pub(crate) fn read_exact_at(file: &File, buf: &mut [u8], offset: u64) -> std::io::Result<()> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileExt as _;
        file.read_exact_at(buf, offset)
    }
    #[cfg(windows)]
    {
        use std::os::windows::fs::FileExt as _;
        let (mut done, mut buf) = (0u64, buf);
        while !buf.is_empty() {
            match file.seek_read(buf, offset + done) {
                Ok(0) => {
                    return Err(std::io::Error::new(
                        std::io::ErrorKind::UnexpectedEof,
                        "file ended early",
                    ))
                }
                Ok(n) => {
                    let rest = buf;
                    buf = &mut rest[n..];
                    done += n as u64;
                }
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(e),
            }
        }
        Ok(())
    }
    #[cfg(not(any(unix, windows)))]
    {
        let _ = (file, buf, offset);
        Err(std::io::Error::new(
            std::io::ErrorKind::Unsupported,
            "positional file reads are not available on this platform",
        ))
    }
}

/// Writes all of `buf` to `file` at `offset` (positional, as
/// [`read_exact_at`]).
fn write_all_at(file: &File, buf: &[u8], offset: u64) -> std::io::Result<()> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileExt as _;
        file.write_all_at(buf, offset)
    }
    #[cfg(windows)]
    {
        use std::os::windows::fs::FileExt as _;
        let (mut done, mut buf) = (0u64, buf);
        while !buf.is_empty() {
            match file.seek_write(buf, offset + done) {
                Ok(0) => {
                    return Err(std::io::Error::new(
                        std::io::ErrorKind::WriteZero,
                        "nothing written",
                    ))
                }
                Ok(n) => {
                    buf = &buf[n..];
                    done += n as u64;
                }
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(e),
            }
        }
        Ok(())
    }
    #[cfg(not(any(unix, windows)))]
    {
        let _ = (file, buf, offset);
        Err(std::io::Error::new(
            std::io::ErrorKind::Unsupported,
            "positional file writes are not available on this platform",
        ))
    }
}

/// An input file kept open so its bytes can be read when needed.
#[derive(Debug)]
pub(crate) struct SourceFile {
    /// Where it was opened (for messages).
    pub path: PathBuf,
    file: File,
    /// Its length when opened (bytes).
    len: u64,
    /// Its modification time when opened, where the system keeps one.
    modified: Option<SystemTime>,
    /// Held while the file's cursor is moved for a [`Sink::copy_from`].
    cursor: Mutex<()>,
}

impl SourceFile {
    /// Opens `path` and notes its length and modification time.
    pub fn open(path: &std::path::Path) -> std::io::Result<SourceFile> {
        let file = File::open(path)?;
        let meta = file.metadata()?;
        Ok(SourceFile {
            path: path.to_path_buf(),
            len: meta.len(),
            modified: meta.modified().ok(),
            file,
            cursor: Mutex::new(()),
        })
    }

    /// Its length when opened (bytes).
    pub fn len(&self) -> u64 {
        self.len
    }

    /// Fails when the file was changed in place since it was opened (its
    /// length or modification time differ): its bytes would no longer be
    /// the ones the document describes. (A file replaced by a rename is
    /// not changed: the open handle still reads the old contents.)
    fn check_unchanged(&self) -> std::io::Result<()> {
        let meta = self.file.metadata()?;
        if meta.len() != self.len || meta.modified().ok() != self.modified {
            return Err(std::io::Error::other(
                "the file was changed since it was loaded",
            ));
        }
        Ok(())
    }

    /// Reads `buf.len()` bytes at `offset`.
    pub fn read_at(&self, buf: &mut [u8], offset: u64) -> std::io::Result<()> {
        self.check_unchanged()?;
        read_exact_at(&self.file, buf, offset)
    }

    /// Streams `len` bytes from `offset` into `w`.
    fn copy_to(&self, offset: u64, len: u64, w: &mut dyn Sink) -> std::io::Result<()> {
        self.check_unchanged()?;
        let _cursor = self.cursor.lock().unwrap_or_else(|e| e.into_inner());
        w.copy_from(&self.file, offset, len)
    }
}

/// Where buffers are streamed to: a writer that may also copy a range of
/// a file in by the fastest means it has.
pub(crate) trait Sink: std::io::Write {
    /// Appends `len` bytes of `file` from `offset`. The caller holds the
    /// file's cursor (it may be moved). By default a block at a time
    /// through memory.
    fn copy_from(&mut self, file: &File, offset: u64, len: u64) -> std::io::Result<()> {
        let mut block = vec![0u8; COPY_BLOCK_BYTES.min(len as usize)];
        let mut done = 0u64;
        while done < len {
            let n = (len - done).min(block.len() as u64) as usize;
            read_exact_at(file, &mut block[..n], offset + done)?;
            self.write_all(&block[..n])?;
            done += n as u64;
        }
        Ok(())
    }
}

impl Sink for Vec<u8> {}

/// A buffered output file. File ranges are copied file to file
/// (`std::io::copy`, which the standard library hands to the kernel,
/// e.g. `copy_file_range` on Linux, so the bytes need not pass through
/// this process), after the buffer is flushed.
pub(crate) struct FileSink<'a>(pub std::io::BufWriter<&'a File>);

impl std::io::Write for FileSink<'_> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0.write(buf)
    }

    fn write_all(&mut self, buf: &[u8]) -> std::io::Result<()> {
        self.0.write_all(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.0.flush()
    }
}

impl Sink for FileSink<'_> {
    fn copy_from(&mut self, file: &File, offset: u64, len: u64) -> std::io::Result<()> {
        use std::io::{Read as _, Seek as _, Write as _};
        self.0.flush()?;
        let mut src = file;
        src.seek(std::io::SeekFrom::Start(offset))?;
        let mut dst: &File = self.0.get_ref();
        let copied = std::io::copy(&mut src.take(len), &mut dst)?;
        if copied != len {
            return Err(std::io::Error::new(
                std::io::ErrorKind::UnexpectedEof,
                format!("{copied} of {len} bytes copied: the file ended early"),
            ));
        }
        Ok(())
    }
}

/// The original bytes of a buffer.
#[derive(Debug, Clone)]
pub(crate) enum Base {
    /// None (a buffer made by an edit).
    Empty,
    /// In memory: a data URI's payload, or a GLB BIN chunk parsed from memory.
    Memory(Arc<Vec<u8>>),
    /// `len` bytes of an open file from `offset` (a GLB BIN chunk, an
    /// external `.bin`), read when needed.
    File {
        /// The file.
        file: Arc<SourceFile>,
        /// Where the bytes start in it.
        offset: u64,
        /// How many there are.
        len: u64,
    },
}

/// Where the bytes of a [`Piece`] come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Src {
    /// The buffer's [`Base`], from this offset.
    Base(u64),
    /// Chunk `id` of the asset's [`Chunks`], from `offset`.
    Chunk {
        /// The chunk.
        id: usize,
        /// Where in it.
        offset: u64,
    },
}

/// `len` bytes at buffer offset `at`, taken from `src`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Piece {
    /// Offset in the buffer.
    pub at: u64,
    /// Length in bytes.
    pub len: u64,
    /// Where the bytes come from.
    pub src: Src,
}

impl Piece {
    fn end(&self) -> u64 {
        self.at + self.len
    }

    /// The part of this piece inside `[from, to)`, if any.
    fn clip(&self, from: u64, to: u64) -> Option<Piece> {
        let (a, b) = (self.at.max(from), self.end().min(to));
        (a < b).then(|| {
            let skip = a - self.at;
            Piece {
                at: a,
                len: b - a,
                src: match self.src {
                    Src::Base(o) => Src::Base(o + skip),
                    Src::Chunk { id, offset } => Src::Chunk {
                        id,
                        offset: offset + skip,
                    },
                },
            }
        })
    }
}

/// The bytes of one buffer that holds data.
#[derive(Debug, Clone)]
pub(crate) struct Layout {
    /// The original bytes pieces may refer to.
    pub base: Base,
    /// Sorted by `at`, not overlapping.
    pub pieces: Vec<Piece>,
    /// The buffer's length in bytes (≥ the end of the last piece).
    pub len: u64,
}

impl Layout {
    /// A buffer that is exactly `base`.
    pub fn whole(base: Base) -> Layout {
        let len = match &base {
            Base::Empty => 0,
            Base::Memory(b) => b.len() as u64,
            Base::File { len, .. } => *len,
        };
        let pieces = if len > 0 {
            vec![Piece {
                at: 0,
                len,
                src: Src::Base(0),
            }]
        } else {
            Vec::new()
        };
        Layout { base, pieces, len }
    }

    /// The pieces covering `[from, from + len)`, clipped to it and moved
    /// to start at `to_at` (gaps between them are zeros).
    pub fn slice(&self, from: u64, len: u64, to_at: u64) -> Vec<Piece> {
        let to = from + len;
        let first = self.pieces.partition_point(|p| p.end() <= from);
        self.pieces[first..]
            .iter()
            .take_while(|p| p.at < to)
            .filter_map(|p| p.clip(from, to))
            .map(|mut p| {
                p.at = p.at - from + to_at;
                p
            })
            .collect()
    }

    /// Appends `len` bytes of chunk `id` at the next 4-byte boundary;
    /// returns their offset.
    pub fn append_chunk(&mut self, id: usize, len: u64) -> u64 {
        let at = self.len.div_ceil(4) * 4;
        if len > 0 {
            self.pieces.push(Piece {
                at,
                len,
                src: Src::Chunk { id, offset: 0 },
            });
        }
        self.len = at + len;
        at
    }

    /// Forgets the base when no piece refers to it any more (frees its
    /// memory or closes its file).
    pub fn drop_unused_base(&mut self) {
        if !self.pieces.iter().any(|p| matches!(p.src, Src::Base(_))) {
            self.base = Base::Empty;
        }
    }
}

#[derive(Debug)]
enum ChunkLoc {
    Memory(Vec<u8>),
    Scratch { offset: u64, len: u64 },
}

#[derive(Debug, Default)]
struct ChunkTable {
    chunks: Vec<ChunkLoc>,
    in_memory: u64,
    scratch: Option<File>,
    scratch_len: u64,
    /// Set once making the scratch file failed: keep to memory.
    no_scratch: bool,
}

/// New bytes written by edits, each chunk immutable once pushed. Shared
/// (behind an `Arc`) by clones of an asset: a clone's pieces refer to
/// chunks that never change.
#[derive(Debug)]
pub(crate) struct Chunks {
    table: Mutex<ChunkTable>,
    budget: u64,
}

impl Default for Chunks {
    fn default() -> Self {
        Chunks::with_budget(MEMORY_BUDGET_BYTES)
    }
}

/// Where scratch files go, for messages.
pub(crate) fn scratch_dir() -> PathBuf {
    std::env::temp_dir()
}

impl Chunks {
    /// A store keeping at most `budget` bytes of chunks in memory.
    pub fn with_budget(budget: u64) -> Chunks {
        Chunks {
            table: Mutex::new(ChunkTable::default()),
            budget,
        }
    }

    fn table(&self) -> std::sync::MutexGuard<'_, ChunkTable> {
        // a panic elsewhere while holding the lock leaves the table
        // consistent (every change is one push), so carry on
        self.table.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Stores `bytes` as a new chunk; returns its id.
    pub fn push(&self, bytes: Vec<u8>) -> std::io::Result<usize> {
        let mut t = self.table();
        let len = bytes.len() as u64;
        if t.in_memory + len > self.budget && !t.no_scratch {
            if t.scratch.is_none() {
                match tempfile::tempfile() {
                    Ok(f) => t.scratch = Some(f),
                    Err(_) => t.no_scratch = true,
                }
            }
            if let Some(f) = &t.scratch {
                let offset = t.scratch_len;
                write_all_at(f, &bytes, offset)?;
                t.scratch_len += len;
                t.chunks.push(ChunkLoc::Scratch { offset, len });
                return Ok(t.chunks.len() - 1);
            }
        }
        t.in_memory += len;
        t.chunks.push(ChunkLoc::Memory(bytes));
        Ok(t.chunks.len() - 1)
    }

    /// Length of chunk `id` in bytes (0 for an unknown id).
    pub fn len(&self, id: usize) -> u64 {
        match self.table().chunks.get(id) {
            Some(ChunkLoc::Memory(b)) => b.len() as u64,
            Some(ChunkLoc::Scratch { len, .. }) => *len,
            None => 0,
        }
    }

    /// Reads `buf.len()` bytes of chunk `id` from `offset`.
    pub fn read(&self, id: usize, offset: u64, buf: &mut [u8]) -> std::io::Result<()> {
        let t = self.table();
        let end = offset + buf.len() as u64;
        match t.chunks.get(id) {
            Some(ChunkLoc::Memory(b)) if end <= b.len() as u64 => {
                buf.copy_from_slice(&b[offset as usize..end as usize]);
                Ok(())
            }
            Some(&ChunkLoc::Scratch { offset: at, len }) if end <= len => {
                let f = t.scratch.as_ref().ok_or_else(missing)?;
                read_exact_at(f, buf, at + offset)
            }
            _ => Err(missing()),
        }
    }

    /// Streams `len` bytes of chunk `id` from `offset` into `w`.
    fn copy_to(&self, id: usize, offset: u64, len: u64, w: &mut dyn Sink) -> std::io::Result<()> {
        let t = self.table();
        let end = offset + len;
        match t.chunks.get(id) {
            Some(ChunkLoc::Memory(b)) if end <= b.len() as u64 => {
                w.write_all(&b[offset as usize..end as usize])
            }
            Some(&ChunkLoc::Scratch { offset: at, len: n }) if end <= n => {
                // the table's lock holds the scratch file's cursor
                let f = t.scratch.as_ref().ok_or_else(missing)?;
                w.copy_from(f, at + offset, len)
            }
            _ => Err(missing()),
        }
    }

    /// True when chunks `a` and `b` hold the same bytes.
    pub fn same(&self, a: usize, b: usize) -> std::io::Result<bool> {
        let n = self.len(a);
        if n != self.len(b) {
            return Ok(false);
        }
        let mut x = vec![0u8; n as usize];
        let mut y = vec![0u8; n as usize];
        self.read(a, 0, &mut x)?;
        self.read(b, 0, &mut y)?;
        Ok(x == y)
    }
}

fn missing() -> std::io::Error {
    std::io::Error::other("a chunk of new bytes is missing")
}

/// Reads `[from, from + len)` of a buffer's bytes: borrowed when one
/// in-memory base piece covers it, else assembled (zeros in gaps).
/// `from + len` must not pass `layout.len`.
pub(crate) fn read_range<'a>(
    layout: &'a Layout,
    chunks: &Chunks,
    from: u64,
    len: u64,
) -> std::io::Result<Cow<'a, [u8]>> {
    let pieces = layout.slice(from, len, 0);
    if let ([p], Base::Memory(m)) = (pieces.as_slice(), &layout.base) {
        if let (0, true, Src::Base(o)) = (p.at, p.len == len, p.src) {
            return Ok(Cow::Borrowed(&m[o as usize..(o + len) as usize]));
        }
    }
    let mut out = vec![0u8; len as usize];
    for p in pieces {
        let dst = &mut out[p.at as usize..p.end() as usize];
        match p.src {
            Src::Chunk { id, offset } => chunks.read(id, offset, dst)?,
            Src::Base(o) => match &layout.base {
                Base::Memory(m) => dst.copy_from_slice(
                    m.get(o as usize..(o + p.len) as usize)
                        .ok_or_else(missing)?,
                ),
                Base::File {
                    file, offset, len, ..
                } if o + p.len <= *len => file.read_at(dst, offset + o)?,
                _ => return Err(missing()),
            },
        }
    }
    Ok(Cow::Owned(out))
}

/// Streams a whole buffer into `w`: each piece in order, zeros in gaps
/// and up to `layout.len`.
pub(crate) fn write_buffer(
    layout: &Layout,
    chunks: &Chunks,
    w: &mut dyn Sink,
) -> std::io::Result<()> {
    let mut at = 0u64;
    for p in &layout.pieces {
        write_zeros(w, p.at - at)?;
        match p.src {
            Src::Chunk { id, offset } => chunks.copy_to(id, offset, p.len, w)?,
            Src::Base(o) => match &layout.base {
                Base::Memory(m) => w.write_all(
                    m.get(o as usize..(o + p.len) as usize)
                        .ok_or_else(missing)?,
                )?,
                Base::File { file, offset, len } if o + p.len <= *len => {
                    file.copy_to(offset + o, p.len, w)?
                }
                _ => return Err(missing()),
            },
        }
        at = p.end();
    }
    write_zeros(w, layout.len - at)
}

/// Writes `n` zero bytes.
pub(crate) fn write_zeros(w: &mut dyn std::io::Write, n: u64) -> std::io::Result<()> {
    const ZEROS: [u8; 4096] = [0; 4096];
    let mut left = n;
    while left > 0 {
        let k = left.min(ZEROS.len() as u64) as usize;
        w.write_all(&ZEROS[..k])?;
        left -= k as u64;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bytes(layout: &Layout, chunks: &Chunks) -> Vec<u8> {
        let mut out = Vec::new();
        write_buffer(layout, chunks, &mut out).unwrap();
        assert_eq!(
            read_range(layout, chunks, 0, layout.len).unwrap().as_ref(),
            out.as_slice(),
            "reading and streaming agree"
        );
        out
    }

    #[test]
    fn chunks_beyond_the_budget_go_to_the_scratch_file_and_read_back() {
        let chunks = Chunks::with_budget(5);
        let a = chunks.push(vec![1, 2, 3]).unwrap();
        let b = chunks.push(vec![4, 5, 6, 7]).unwrap(); // 3 + 4 > 5: scratch
        let c = chunks.push(vec![4, 5, 6, 7]).unwrap();
        {
            let t = chunks.table();
            assert!(matches!(t.chunks[a], ChunkLoc::Memory(_)));
            assert!(matches!(t.chunks[b], ChunkLoc::Scratch { offset: 0, .. }));
            assert!(matches!(t.chunks[c], ChunkLoc::Scratch { offset: 4, .. }));
        }
        assert!(chunks.same(b, c).unwrap());
        assert!(!chunks.same(a, b).unwrap());
        let mut layout = Layout::whole(Base::Memory(Arc::new(vec![9; 6])));
        assert_eq!(layout.append_chunk(a, 3), 8);
        assert_eq!(layout.append_chunk(c, 4), 12);
        assert_eq!(
            bytes(&layout, &chunks),
            [9, 9, 9, 9, 9, 9, 0, 0, 1, 2, 3, 0, 4, 5, 6, 7]
        );
        // a slice across base, padding and two chunks
        let s = Layout {
            base: layout.base.clone(),
            pieces: layout.slice(4, 10, 0),
            len: 10,
        };
        assert_eq!(bytes(&s, &chunks), [9, 9, 0, 0, 1, 2, 3, 0, 4, 5]);
        let mut buf = [0u8; 2];
        assert!(chunks.read(c, 3, &mut buf).is_err(), "past the chunk's end");
    }

    #[test]
    fn file_bases_read_on_demand_and_refuse_a_changed_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("b.bin");
        std::fs::write(&path, [0u8, 1, 2, 3, 4, 5, 6, 7]).unwrap();
        let file = Arc::new(SourceFile::open(&path).unwrap());
        let layout = Layout::whole(Base::File {
            file,
            offset: 2,
            len: 5,
        });
        let chunks = Chunks::default();
        assert_eq!(bytes(&layout, &chunks), [2, 3, 4, 5, 6]);
        assert_eq!(
            read_range(&layout, &chunks, 1, 3).unwrap().as_ref(),
            [3, 4, 5]
        );
        std::fs::write(&path, [0u8; 3]).unwrap();
        assert!(read_range(&layout, &chunks, 1, 3).is_err());
    }
}
