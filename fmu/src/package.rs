//! Writes the .fmu: a zip archive with modelDescription.xml at its root and the shared library
//! at binaries/linux64/BrakeCorner.so. The writer stores (no compression): a few lines with
//! the CRC-32 we already have, instead of a compression dependency for a one-off archive.

use std::io;
use std::path::Path;

use crate::crc32::crc32;
use crate::variables::MODEL_IDENTIFIER;

/// The model description this library was built from (build.rs generated the variable table
/// from the same file), so the archive and the binary cannot disagree.
pub const MODEL_DESCRIPTION_XML: &str = include_str!("../../modelDescription.xml");

/// A file inside the archive.
pub struct Entry<'a> {
    pub name: String,
    pub data: &'a [u8],
    /// Unix permission bits.
    pub mode: u32,
}

// MS-DOS date of 1980-01-01 00:00: a fixed timestamp makes the archive reproducible.
const DOS_DATE: u16 = (1 << 5) | 1;
const DOS_TIME: u16 = 0;
const VERSION_NEEDED: u16 = 20;
// Made by Unix (3), so that the permission bits in the external attributes are read.
const VERSION_MADE_BY: u16 = (3 << 8) | 20;

fn u16le(out: &mut Vec<u8>, v: u16) {
    out.extend_from_slice(&v.to_le_bytes());
}

fn u32le(out: &mut Vec<u8>, v: u32) {
    out.extend_from_slice(&v.to_le_bytes());
}

fn size32(n: usize, what: &str) -> io::Result<u32> {
    u32::try_from(n).map_err(|_| io::Error::other(format!("{what} exceeds 4 GiB (no zip64 here)")))
}

/// The fields that the local header and the central directory share.
fn common_fields(out: &mut Vec<u8>, crc: u32, size: u32, name_len: u16) {
    u16le(out, VERSION_NEEDED);
    u16le(out, 0); // flags
    u16le(out, 0); // method: stored
    u16le(out, DOS_TIME);
    u16le(out, DOS_DATE);
    u32le(out, crc);
    u32le(out, size); // compressed
    u32le(out, size); // uncompressed
    u16le(out, name_len);
    u16le(out, 0); // extra field length
}

/// A stored (uncompressed) zip archive of `entries`.
pub fn zip_stored(entries: &[Entry]) -> io::Result<Vec<u8>> {
    let mut out = Vec::new();
    let mut central = Vec::new();
    for e in entries {
        let offset = size32(out.len(), "archive")?;
        let (crc, size) = (crc32(e.data), size32(e.data.len(), &e.name)?);
        let name_len = u16::try_from(e.name.len()).map_err(|_| io::Error::other("file name too long"))?;
        u32le(&mut out, 0x0403_4b50);
        common_fields(&mut out, crc, size, name_len);
        out.extend_from_slice(e.name.as_bytes());
        out.extend_from_slice(e.data);

        u32le(&mut central, 0x0201_4b50);
        u16le(&mut central, VERSION_MADE_BY);
        common_fields(&mut central, crc, size, name_len);
        u16le(&mut central, 0); // comment length
        u16le(&mut central, 0); // disk number
        u16le(&mut central, 0); // internal attributes
        u32le(&mut central, (0o100000 | e.mode) << 16); // regular file with its mode
        u32le(&mut central, offset);
        central.extend_from_slice(e.name.as_bytes());
    }
    let count = u16::try_from(entries.len()).map_err(|_| io::Error::other("too many files"))?;
    let central_offset = size32(out.len(), "archive")?;
    let central_size = size32(central.len(), "central directory")?;
    out.extend_from_slice(&central);
    u32le(&mut out, 0x0605_4b50);
    u16le(&mut out, 0); // this disk
    u16le(&mut out, 0); // disk with the central directory
    u16le(&mut out, count);
    u16le(&mut out, count);
    u32le(&mut out, central_size);
    u32le(&mut out, central_offset);
    u16le(&mut out, 0); // comment length
    Ok(out)
}

/// Writes `fmu` from the shared library at `library`.
pub fn write_fmu(library: &Path, fmu: &Path) -> io::Result<()> {
    let binary = std::fs::read(library)
        .map_err(|e| io::Error::new(e.kind(), format!("cannot read the FMU library {}: {e}", library.display())))?;
    let entries = [
        Entry { name: "modelDescription.xml".into(), data: MODEL_DESCRIPTION_XML.as_bytes(), mode: 0o644 },
        Entry { name: format!("binaries/linux64/{MODEL_IDENTIFIER}.so"), data: &binary, mode: 0o755 },
    ];
    if let Some(dir) = fmu.parent() {
        std::fs::create_dir_all(dir)?;
    }
    // Written beside and renamed, so that a reader never sees half an archive.
    let partial = fmu.with_extension("fmu.partial");
    std::fs::write(&partial, zip_stored(&entries)?)?;
    std::fs::rename(&partial, fmu)
}
