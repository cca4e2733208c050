//! A structural and checksum check of MCAP bytes before the `mcap` crate parses them.
//!
//! The `mcap` crate trusts length fields: a corrupted record length makes it allocate that
//! length, which aborts the process for a few flipped bits. And it verifies no CRC unless
//! asked. [`scan`] walks the top-level records; decompresses each chunk, compares the result
//! with the chunk's `uncompressed_crc` and walks the records inside it; compares the data
//! section with the CRC in `DataEnd`, and the summary section with the CRC in the footer
//! (each when non-zero, as the MCAP specification says: zero means "not computed"). It
//! returns how many leading bytes are safe to hand to the decoder and, when it stopped early,
//! why: a file cut off in a record (a killed run, [`StopKind::CutOff`]) or damage
//! ([`StopKind::Damaged`]: a checksum that does not match, a length that does not fit, in a
//! file that claims to be finished). Everything from the first damaged chunk on is refused,
//! so a damaged file is still read up to its damage. What the CRCs cover: every byte of a
//! finished file except the fields of `DataEnd` itself and the footer's CRC; damage there
//! fails the structure checks below instead (a missing `DataEnd`, a footer not followed by
//! the end magic).

/// Largest uncompressed chunk accepted \[bytes\] (our writer uses 256 KiB chunks).
pub const MAX_CHUNK: u64 = 256 * 1024 * 1024;

/// Opcode of a chunk record.
const CHUNK: u8 = 0x06;
/// Opcode of the footer record.
const FOOTER: u8 = 0x02;
/// Opcode of the data-end record.
const DATA_END: u8 = 0x0F;

/// Why a scan stopped before the end of the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopKind {
    /// The file ends inside a record and does not claim to be finished: what a killed run
    /// leaves. Everything before is intact as far as the chunk CRCs tell.
    CutOff,
    /// A checksum or a length does not match: the bytes were damaged after being written.
    Damaged,
}

/// Where and why a scan stopped.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Stop {
    /// Cut off or damaged.
    pub kind: StopKind,
    /// Byte offset of the record where the problem is.
    pub offset: usize,
    /// Index of the damaged chunk (0 = the first chunk of the file), if it is a chunk.
    pub chunk: Option<usize>,
    /// What is wrong, in words (offset and chunk included).
    pub detail: String,
}

/// The result of [`scan`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Scan {
    /// Leading bytes that are safe to hand to the decoder.
    pub usable: usize,
    /// Why the scan stopped early, if it did.
    pub stop: Option<Stop>,
    /// True when the file is finished and every checksum in it matched: a data end and a
    /// footer were found, their CRCs matched, and the file ends with the MCAP magic after the
    /// footer.
    pub complete: bool,
    /// Chunks whose CRC was checked and matched.
    pub chunks_verified: usize,
}

/// Returns (usable prefix length, why the rest was refused): [`scan`] in short.
pub fn sane_prefix(bytes: &[u8]) -> (usize, Option<String>) {
    let s = scan(bytes);
    (s.usable, s.stop.map(|s| s.detail))
}

/// Walks the file and checks every length and checksum in it (see the module doc).
pub fn scan(bytes: &[u8]) -> Scan {
    // A finished file ends with the magic; a file cut off by a kill almost never does, so a
    // record running past the end of a file that ends with the magic is damage.
    let claims_finished = bytes.len() >= 2 * mcap::MAGIC.len() && bytes.ends_with(mcap::MAGIC);
    let mut out = Scan {
        usable: bytes.len(),
        stop: None,
        complete: false,
        chunks_verified: 0,
    };
    let damaged = |out: &mut Scan, at: usize, chunk: Option<usize>, detail: String| {
        out.usable = at;
        out.stop = Some(Stop {
            kind: StopKind::Damaged,
            offset: at,
            chunk,
            detail,
        });
    };
    let mut at = mcap::MAGIC.len();
    let mut data_end = false;
    while at + 9 <= bytes.len() {
        let op = bytes[at];
        let Some(len) = u64_at(bytes, at + 1) else {
            break;
        };
        let body = at + 9;
        let Some(next) = usize::try_from(len)
            .ok()
            .and_then(|l| body.checked_add(l))
            .filter(|&next| next <= bytes.len())
        else {
            let left = bytes.len() - body;
            if claims_finished {
                damaged(
                    &mut out,
                    at,
                    None,
                    format!(
                        "the record at byte {at} declares {len} bytes but only {left} remain, in a file that ends like a finished one: the file is damaged there"
                    ),
                );
            } else {
                out.usable = at;
                out.stop = Some(Stop {
                    kind: StopKind::CutOff,
                    offset: at,
                    chunk: None,
                    detail: format!(
                        "the record at byte {at} declares {len} bytes but only {left} remain: the file was cut off there (or is corrupted there)"
                    ),
                });
            }
            return out;
        };
        let record = &bytes[body..next];
        match op {
            CHUNK => {
                let index = out.chunks_verified;
                if let Err(why) = check_chunk(record) {
                    damaged(
                        &mut out,
                        at,
                        Some(index),
                        format!(
                            "chunk {index} at byte {at} is damaged ({why}); the rest is not read"
                        ),
                    );
                    return out;
                }
                out.chunks_verified += 1;
            }
            DATA_END => {
                let Some(stored) = u32_at(record, 0) else {
                    damaged(
                        &mut out,
                        at,
                        None,
                        format!("the data end record at byte {at} is too short"),
                    );
                    return out;
                };
                let computed = crc32fast::hash(&bytes[..at]);
                if stored != 0 && stored != computed {
                    damaged(
                        &mut out,
                        at,
                        None,
                        format!(
                            "data section CRC mismatch (stored {stored:08x}, computed {computed:08x}) although every chunk's CRC matches: a record outside the chunks before byte {at} (header, metadata, attachment, schema, channel or message index) is damaged"
                        ),
                    );
                    return out;
                }
                data_end = true;
            }
            FOOTER => {
                if let Err(why) = check_footer(bytes, at, record, next) {
                    damaged(
                        &mut out,
                        at,
                        None,
                        format!("the footer at byte {at}: {why}"),
                    );
                    return out;
                }
                if !data_end {
                    damaged(
                        &mut out,
                        at,
                        None,
                        "the file has a footer but no data end record before it".into(),
                    );
                    return out;
                }
                out.complete = true;
                return out;
            }
            _ => {}
        }
        at = next;
    }
    if claims_finished {
        damaged(
            &mut out,
            at.min(bytes.len()),
            None,
            "the file ends with the MCAP magic but no footer record was found before it".into(),
        );
    } else if at < bytes.len() {
        out.usable = at;
        out.stop = Some(Stop {
            kind: StopKind::CutOff,
            offset: at,
            chunk: None,
            detail: format!(
                "the file ends {} bytes into a record header at byte {at}: it was cut off there",
                bytes.len() - at
            ),
        });
    }
    out
}

/// The footer (summary start, summary offset start, summary CRC), the summary section's CRC,
/// and the end magic right after the footer.
fn check_footer(bytes: &[u8], at: usize, record: &[u8], next: usize) -> Result<(), String> {
    let start = u64_at(record, 0).ok_or("too short")?;
    let stored = u32_at(record, 16).ok_or("too short")?;
    if &bytes[next..] != mcap::MAGIC {
        return Err(format!(
            "it is followed by {} bytes that are not the MCAP end magic",
            bytes.len() - next
        ));
    }
    // the CRC covers the summary section and the footer up to the CRC field (the footer alone
    // when there is no summary)
    let from = match usize::try_from(start) {
        Ok(0) => at,
        Ok(s) if s <= at => s,
        _ => {
            return Err(format!(
                "the summary start {start} is not before the footer"
            ));
        }
    };
    let computed = crc32fast::hash(&bytes[from..at + 9 + 16]);
    if stored != 0 && stored != computed {
        return Err(format!(
            "summary section CRC mismatch (stored {stored:08x}, computed {computed:08x}): the summary from byte {from} on is damaged"
        ));
    }
    Ok(())
}

/// Checks one chunk body: declared sizes, decompression, the CRC of the uncompressed records,
/// and the lengths of the records inside.
fn check_chunk(body: &[u8]) -> Result<(), String> {
    // message start, message end, uncompressed size, uncompressed CRC, compression, records
    let size = u64_at(body, 16).ok_or("too short")?;
    if size > MAX_CHUNK {
        return Err(format!(
            "it declares {size} bytes uncompressed, limit {MAX_CHUNK}"
        ));
    }
    let name_len = u32_at(body, 28).ok_or("too short")? as usize;
    let name_end = 32usize
        .checked_add(name_len)
        .ok_or("bad compression name")?;
    let name = body
        .get(32..name_end)
        .ok_or("compression name runs past the chunk")?;
    let records_len = u64_at(body, name_end).ok_or("too short")?;
    let records = usize::try_from(records_len)
        .ok()
        .and_then(|l| body.get(name_end + 8..(name_end + 8).checked_add(l)?))
        .ok_or("its records run past the chunk")?;
    // size ≤ MAX_CHUNK, so the allocation below is bounded
    let size = size as usize;
    let plain: std::borrow::Cow<'_, [u8]> = match name {
        b"" => records.into(),
        b"zstd" => zstd::bulk::decompress(records, size)
            .map_err(|e| format!("zstd: {e}"))?
            .into(),
        b"lz4" => {
            use std::io::Read;
            let mut out = Vec::with_capacity(size);
            lz4::Decoder::new(records)
                .and_then(|d| d.take(size as u64 + 1).read_to_end(&mut out))
                .map_err(|e| format!("lz4: {e}"))?;
            out.into()
        }
        other => {
            return Err(format!(
                "unknown compression {:?}",
                String::from_utf8_lossy(other)
            ));
        }
    };
    if plain.len() != size {
        return Err(format!(
            "it declares {size} bytes uncompressed but holds {}",
            plain.len()
        ));
    }
    let stored = u32_at(body, 24).ok_or("too short")?;
    let computed = crc32fast::hash(&plain);
    if stored != 0 && stored != computed {
        return Err(format!(
            "CRC mismatch: stored {stored:08x}, computed {computed:08x} over its {size} uncompressed bytes"
        ));
    }
    let mut at = 0usize;
    while at < plain.len() {
        let len = u64_at(&plain, at + 1).ok_or("an inner record is cut off")?;
        at = usize::try_from(len)
            .ok()
            .and_then(|l| (at + 9).checked_add(l))
            .filter(|&next| next <= plain.len())
            .ok_or_else(|| format!("an inner record at offset {at} declares {len} bytes"))?;
    }
    Ok(())
}

fn u64_at(bytes: &[u8], at: usize) -> Option<u64> {
    let b = bytes.get(at..at.checked_add(8)?)?;
    Some(u64::from_le_bytes(b.try_into().ok()?))
}

fn u32_at(bytes: &[u8], at: usize) -> Option<u32> {
    let b = bytes.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes(b.try_into().ok()?))
}
