//! The record scan under [`super::read_run_part`]: MCAP's linear reader with a bound on every
//! length a file claims. `mcap::read::ChunkFlattener` sets no bound, so a record inside a
//! compressed chunk claiming 2^60 bytes made it reserve that much (the process aborted); and the
//! record parser reserves a string's claimed u32 length (up to 4 GiB) before reading it. Here a
//! record or chunk above [`MAX_RECORD_BYTES`], or a string or map claiming more bytes than its
//! record holds, is a [`ScanError`]; only the records the run reader uses are parsed.
use mcap::records::{op, Record};
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};

/// Largest record, chunk header or decompressed record buffer a run file may claim (bytes). A
/// run log's messages are small JSON texts (the largest, an episode path, is a few hundred KB)
/// and its chunks hold at most `compact::CHUNK_BYTES` (8 MiB) uncompressed, so 64 MiB is far
/// above any file this harness writes.
pub const MAX_RECORD_BYTES: usize = 64 << 20;

/// Why a record does not scan.
#[derive(Debug)]
pub enum ScanError {
    /// A length above [`MAX_RECORD_BYTES`] (the MCAP library's `RecordTooLarge` / `ChunkTooLarge`).
    TooLarge(mcap::McapError),
    /// A string or map of a record claims more bytes than the record holds.
    FieldTooLong {
        /// The record's opcode.
        opcode: u8,
        /// The claimed length.
        claimed: u64,
        /// Bytes left in the record.
        available: usize,
    },
    /// Any other MCAP error (a cut-off file gives these): the readable prefix ends here.
    Mcap(mcap::McapError),
}

impl std::fmt::Display for ScanError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ScanError::TooLarge(e) | ScanError::Mcap(e) => write!(f, "{e}"),
            ScanError::FieldTooLong { opcode, claimed, available } => {
                write!(f, "a field of record opcode 0x{opcode:02x} claims {claimed} bytes, the record has {available} left")
            }
        }
    }
}

/// Checks that every u32-prefixed string and map of a Channel or Metadata record fits in it.
fn fields_fit(opcode: u8, d: &[u8]) -> Result<(), ScanError> {
    let mut at = match opcode {
        op::CHANNEL => 4,
        op::METADATA => 0,
        _ => return Ok(()),
    };
    let strings = if opcode == op::CHANNEL { 2 } else { 1 };
    let claim = |at: usize, end: usize| -> Result<usize, ScanError> {
        let b = d.get(at..at + 4).ok_or(ScanError::FieldTooLong { opcode, claimed: 4, available: end.saturating_sub(at) })?;
        let n = u32::from_le_bytes(b.try_into().expect("4 bytes")) as usize;
        if at + 4 + n > end {
            return Err(ScanError::FieldTooLong { opcode, claimed: n as u64, available: end - at - 4 });
        }
        Ok(at + 4 + n)
    };
    for _ in 0..strings {
        at = claim(at, d.len())?;
    }
    let end = claim(at, d.len())?;
    at += 4;
    while at < end {
        at = claim(at, end)?;
        at = claim(at, end)?;
    }
    Ok(())
}

/// The Channel, Metadata, Message and Footer records of an MCAP file's bytes, chunks unpacked,
/// every claimed length checked; the end magic is not required (a killed run has none).
pub struct Records<'a> {
    buf: &'a [u8],
    reader: LinearReader,
}

impl<'a> Records<'a> {
    /// A scan of `buf` (the whole file, starting with the magic).
    pub fn new(buf: &'a [u8]) -> Records<'a> {
        let options = LinearReaderOptions::default().with_skip_end_magic(true).with_record_length_limit(MAX_RECORD_BYTES);
        Records { buf, reader: LinearReader::new_with_options(options) }
    }
}

impl Iterator for Records<'_> {
    type Item = Result<Record<'static>, ScanError>;

    fn next(&mut self) -> Option<Self::Item> {
        while let Some(event) = self.reader.next_event() {
            match event {
                Ok(LinearReadEvent::ReadRequest(need)) => {
                    let n = need.min(self.buf.len());
                    self.reader.insert(n).copy_from_slice(&self.buf[..n]);
                    self.reader.notify_read(n);
                    self.buf = &self.buf[n..];
                }
                Ok(LinearReadEvent::Record { data, opcode }) => {
                    if ![op::CHANNEL, op::METADATA, op::MESSAGE, op::FOOTER].contains(&opcode) {
                        continue;
                    }
                    if let Err(e) = fields_fit(opcode, data) {
                        return Some(Err(e));
                    }
                    return Some(mcap::parse_record(opcode, data).map(Record::into_owned).map_err(ScanError::Mcap));
                }
                Err(e @ (mcap::McapError::RecordTooLarge { .. } | mcap::McapError::ChunkTooLarge(_))) => {
                    return Some(Err(ScanError::TooLarge(e)))
                }
                Err(e) => return Some(Err(ScanError::Mcap(e))),
            }
        }
        None
    }
}
