//! A structural check of MCAP bytes before the `mcap` crate parses them.
//!
//! The `mcap` crate trusts length fields: a corrupted record length makes it allocate that
//! length, which aborts the process for a few flipped bits. [`sane_prefix`] walks the
//! top-level records, decompresses each chunk and walks the records inside it, and returns how
//! many leading bytes are safe to hand to the decoder. Everything after the first record that
//! does not fit is refused with a reason, so a damaged file is still read up to its damage.

/// Largest uncompressed chunk accepted \[bytes\] (our writer uses 256 KiB chunks).
pub const MAX_CHUNK: u64 = 256 * 1024 * 1024;

/// Opcode of a chunk record.
const CHUNK: u8 = 0x06;

/// Returns (usable prefix length, why the rest was refused).
pub fn sane_prefix(bytes: &[u8]) -> (usize, Option<String>) {
    let mut at = mcap::MAGIC.len();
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
            // a record longer than what is left: a cut-off file (or a corrupted length)
            return (
                at,
                Some(format!(
                    "the record at byte {at} declares {len} bytes but only {} remain: the file was cut off or is corrupted there",
                    bytes.len() - body
                )),
            );
        };
        if op == CHUNK
            && let Err(why) = check_chunk(&bytes[body..next])
        {
            return (
                at,
                Some(format!(
                    "the chunk at byte {at} is damaged ({why}); the rest is not read"
                )),
            );
        }
        at = next;
    }
    (bytes.len(), None)
}

/// Checks one chunk body: declared sizes, decompression, and the lengths of the records inside.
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
