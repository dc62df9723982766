//! Saved states as portable bytes: plain little-endian numbers, never a memory image (a struct
//! with pointers would crash when restored in another process), and the FNV-1a checksum that
//! closes them. Every state of the project is written and read with these.

/// FNV-1a, 64 bit: enough to catch truncation and corruption (not an adversary).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3))
}

/// Bytes written in order, every number little-endian.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Writer(Vec<u8>);

impl Writer {
    /// A writer whose bytes start with `prefix` (a magic word).
    pub fn starting_with(prefix: &[u8]) -> Writer {
        Writer(prefix.to_vec())
    }

    pub fn bytes(&mut self, bytes: &[u8]) {
        self.0.extend_from_slice(bytes);
    }
    pub fn f64(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    pub fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    pub fn i64(&mut self, v: i64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    pub fn u32(&mut self, v: u32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }

    /// The bytes so far.
    pub fn written(&self) -> &[u8] {
        &self.0
    }

    pub fn into_bytes(self) -> Vec<u8> {
        self.0
    }

    /// The bytes closed by the FNV-1a checksum of all before it.
    pub fn finish_with_fnv1a(mut self) -> Vec<u8> {
        let sum = fnv1a(&self.0);
        self.u64(sum);
        self.0
    }
}

/// The bytes ended before a number did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Truncated;

/// Bytes read in order, every number little-endian.
#[derive(Clone, Debug)]
pub struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    pub fn new(bytes: &'a [u8]) -> Reader<'a> {
        Reader { bytes, at: 0 }
    }

    /// The next `N` bytes.
    pub fn take<const N: usize>(&mut self) -> Result<[u8; N], Truncated> {
        let slice = self.bytes.get(self.at..self.at + N).ok_or(Truncated)?;
        self.at += N;
        Ok(slice.try_into().expect("N bytes"))
    }
    pub fn f64(&mut self) -> Result<f64, Truncated> {
        self.take().map(f64::from_le_bytes)
    }
    pub fn u64(&mut self) -> Result<u64, Truncated> {
        self.take().map(u64::from_le_bytes)
    }
    pub fn i64(&mut self) -> Result<i64, Truncated> {
        self.take().map(i64::from_le_bytes)
    }
    pub fn u32(&mut self) -> Result<u32, Truncated> {
        self.take().map(u32::from_le_bytes)
    }

    /// How many bytes were read.
    pub fn position(&self) -> usize {
        self.at
    }

    /// The bytes not read yet.
    pub fn rest(&self) -> &'a [u8] {
        &self.bytes[self.at.min(self.bytes.len())..]
    }
}

/// `bytes` split into the body and its FNV-1a checksum, if the last 8 bytes are the checksum
/// of all before them.
pub fn checked_fnv1a(bytes: &[u8]) -> Option<&[u8]> {
    let split = bytes.len().checked_sub(8)?;
    let (body, tail) = bytes.split_at(split);
    (fnv1a(body) == u64::from_le_bytes(tail.try_into().expect("8 bytes"))).then_some(body)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_has_its_published_values() {
        assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
    }

    #[test]
    fn numbers_round_trip_little_endian() {
        let mut w = Writer::starting_with(b"MAGIC");
        w.f64(-1.5);
        w.u64(7);
        w.i64(-3);
        w.u32(9);
        let bytes = w.finish_with_fnv1a();
        assert_eq!(&bytes[5..13], &(-1.5f64).to_le_bytes());
        let body = checked_fnv1a(&bytes).expect("checksum");
        let mut r = Reader::new(&body[5..]);
        assert_eq!((r.f64(), r.u64(), r.i64(), r.u32()), (Ok(-1.5), Ok(7), Ok(-3), Ok(9)));
        assert_eq!(r.u64(), Err(Truncated));
        assert!(r.rest().is_empty());
        let mut damaged = bytes.clone();
        damaged[6] ^= 1;
        assert_eq!(checked_fnv1a(&damaged), None);
        assert_eq!(checked_fnv1a(&bytes[..4]), None);
    }
}
