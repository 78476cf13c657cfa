//! The serialised FMU-state format (`fmi2SerializeFMUstate`/`fmi2DeSerializeFMUstate`, FMI 2.0
//! section 2.1.8 "Getting and Setting the Complete FMU State").
//!
//! A serialised state is a header followed by a payload (all integers little-endian):
//!
//! | offset | size | field |
//! |-------:|-----:|-------|
//! | 0  | 8  | magic `b"AEROFIN\x01"` |
//! | 8  | 4  | format version ([`FORMAT_VERSION`]) |
//! | 12 | 16 | the 128-bit model-description hash (the GUID's digits) |
//! | 28 | 8  | payload length in bytes |
//! | 36 | 8  | checksum: 64-bit FNV-1a of bytes `0..36` followed by the payload |
//! | 44 | …  | payload |
//!
//! Decoding checks, in this order: the size covers the header, the magic, the version, the
//! model hash (a state of another model description is refused), the payload length
//! against the size given, and the checksum. Anything wrong is a [`StateFormatError`]; a state
//! that fails any check is never loaded.
//!
//! The payload is written with [`Writer`] and read with [`Reader`], which the model may use
//! for its own part as well.

use std::fmt;

/// The magic number at the start of every serialised state.
pub const MAGIC: [u8; 8] = *b"AEROFIN\x01";
/// The current format version. Bump it on any change of the payload layout.
pub const FORMAT_VERSION: u32 = 2;
/// The header length in bytes.
pub const HEADER_LEN: usize = 44;

/// Why a serialised state was refused.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum StateFormatError {
    /// Fewer bytes than the header.
    TooShort {
        /// Bytes given.
        size: usize,
    },
    /// The magic number does not match.
    BadMagic,
    /// A format version this library cannot read.
    UnsupportedVersion {
        /// Version found.
        found: u32,
    },
    /// The state belongs to a different model description (another GUID).
    WrongModel,
    /// The payload length in the header disagrees with the size given.
    LengthMismatch {
        /// Payload length in the header.
        declared: u64,
        /// Payload bytes present.
        actual: usize,
    },
    /// The checksum does not match: the bytes were corrupted.
    ChecksumMismatch,
    /// The payload ended before a field.
    Truncated {
        /// What was being read.
        field: &'static str,
    },
    /// The payload has bytes after its last field.
    TrailingBytes {
        /// How many.
        count: usize,
    },
    /// A field has a value out of range.
    InvalidValue {
        /// The field.
        field: &'static str,
    },
}

impl fmt::Display for StateFormatError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::TooShort { size } => write!(
                f,
                "serialized FMU state has {size} bytes, fewer than the {HEADER_LEN}-byte header"
            ),
            Self::BadMagic => f.write_str("serialized FMU state has a wrong magic number (not an AeroelasticFin state)"),
            Self::UnsupportedVersion { found } => write!(
                f,
                "serialized FMU state has format version {found}; this FMU reads version {FORMAT_VERSION}"
            ),
            Self::WrongModel => f.write_str(
                "serialized FMU state belongs to a different model description (GUID mismatch)",
            ),
            Self::LengthMismatch { declared, actual } => write!(
                f,
                "serialized FMU state declares a {declared}-byte payload but {actual} bytes follow the header"
            ),
            Self::ChecksumMismatch => {
                f.write_str("serialized FMU state fails its checksum (corrupted bytes)")
            }
            Self::Truncated { field } => {
                write!(f, "serialized FMU state ends before field '{field}'")
            }
            Self::TrailingBytes { count } => {
                write!(f, "serialized FMU state has {count} unexpected trailing bytes")
            }
            Self::InvalidValue { field } => {
                write!(f, "serialized FMU state has an invalid value in field '{field}'")
            }
        }
    }
}

impl std::error::Error for StateFormatError {}

/// 64-bit FNV-1a, continued from `hash`.
fn fnv1a_64(mut hash: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        hash ^= u64::from(b);
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    hash
}

const FNV64_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

fn checksum(header_without_checksum: &[u8], payload: &[u8]) -> u64 {
    fnv1a_64(fnv1a_64(FNV64_OFFSET, header_without_checksum), payload)
}

/// Wraps a payload in the header.
pub fn encode(model_hash: u128, payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(HEADER_LEN + payload.len());
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&model_hash.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    let sum = checksum(&out, payload);
    out.extend_from_slice(&sum.to_le_bytes());
    out.extend_from_slice(payload);
    out
}

/// Checks the header and returns the payload.
pub fn decode(model_hash: u128, bytes: &[u8]) -> Result<&[u8], StateFormatError> {
    if bytes.len() < HEADER_LEN {
        return Err(StateFormatError::TooShort { size: bytes.len() });
    }
    let (header, payload) = bytes.split_at(HEADER_LEN);
    let mut r = Reader::new(header);
    let magic = r.bytes::<8>("magic")?;
    if magic != MAGIC {
        return Err(StateFormatError::BadMagic);
    }
    let version = r.u32("version")?;
    if version != FORMAT_VERSION {
        return Err(StateFormatError::UnsupportedVersion { found: version });
    }
    if u128::from_le_bytes(r.bytes::<16>("model hash")?) != model_hash {
        return Err(StateFormatError::WrongModel);
    }
    let declared = r.u64("payload length")?;
    if declared != payload.len() as u64 {
        return Err(StateFormatError::LengthMismatch {
            declared,
            actual: payload.len(),
        });
    }
    let stored = r.u64("checksum")?;
    if stored != checksum(&header[..HEADER_LEN - 8], payload) {
        return Err(StateFormatError::ChecksumMismatch);
    }
    Ok(payload)
}

/// Appends little-endian fields to a byte vector.
#[derive(Debug)]
pub struct Writer<'a> {
    out: &'a mut Vec<u8>,
}

impl<'a> Writer<'a> {
    /// Writes to the end of `out`.
    pub fn new(out: &'a mut Vec<u8>) -> Self {
        Self { out }
    }
    /// A `u8`.
    pub fn u8(&mut self, x: u8) {
        self.out.push(x);
    }
    /// A `bool` as one byte 0/1.
    pub fn bool(&mut self, x: bool) {
        self.out.push(u8::from(x));
    }
    /// A `u32`.
    pub fn u32(&mut self, x: u32) {
        self.out.extend_from_slice(&x.to_le_bytes());
    }
    /// An `i32`.
    pub fn i32(&mut self, x: i32) {
        self.out.extend_from_slice(&x.to_le_bytes());
    }
    /// A `u64`.
    pub fn u64(&mut self, x: u64) {
        self.out.extend_from_slice(&x.to_le_bytes());
    }
    /// An `f64`, bit for bit.
    pub fn f64(&mut self, x: f64) {
        self.out.extend_from_slice(&x.to_bits().to_le_bytes());
    }
    /// An `Option<f64>` as a flag byte and the value (0.0 when absent).
    pub fn opt_f64(&mut self, x: Option<f64>) {
        self.bool(x.is_some());
        self.f64(x.unwrap_or(0.0));
    }
    /// A length-prefixed byte string.
    pub fn bytes(&mut self, x: &[u8]) {
        self.u64(x.len() as u64);
        self.out.extend_from_slice(x);
    }
}

/// Reads little-endian fields, with an error naming the field on truncation.
#[derive(Debug, Clone)]
pub struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    /// Reads from the start of `bytes`.
    pub fn new(bytes: &'a [u8]) -> Self {
        Self { bytes, pos: 0 }
    }
    fn take(&mut self, n: usize, field: &'static str) -> Result<&'a [u8], StateFormatError> {
        let end = self
            .pos
            .checked_add(n)
            .filter(|&e| e <= self.bytes.len())
            .ok_or(StateFormatError::Truncated { field })?;
        let s = &self.bytes[self.pos..end];
        self.pos = end;
        Ok(s)
    }
    /// `N` raw bytes.
    pub fn bytes<const N: usize>(
        &mut self,
        field: &'static str,
    ) -> Result<[u8; N], StateFormatError> {
        let mut a = [0u8; N];
        a.copy_from_slice(self.take(N, field)?);
        Ok(a)
    }
    /// A `u8`.
    pub fn u8(&mut self, field: &'static str) -> Result<u8, StateFormatError> {
        Ok(self.take(1, field)?[0])
    }
    /// A `bool` (0 or 1; anything else is invalid).
    pub fn bool(&mut self, field: &'static str) -> Result<bool, StateFormatError> {
        match self.u8(field)? {
            0 => Ok(false),
            1 => Ok(true),
            _ => Err(StateFormatError::InvalidValue { field }),
        }
    }
    /// A `u32`.
    pub fn u32(&mut self, field: &'static str) -> Result<u32, StateFormatError> {
        Ok(u32::from_le_bytes(self.bytes::<4>(field)?))
    }
    /// An `i32`.
    pub fn i32(&mut self, field: &'static str) -> Result<i32, StateFormatError> {
        Ok(i32::from_le_bytes(self.bytes::<4>(field)?))
    }
    /// A `u64`.
    pub fn u64(&mut self, field: &'static str) -> Result<u64, StateFormatError> {
        Ok(u64::from_le_bytes(self.bytes::<8>(field)?))
    }
    /// An `f64`.
    pub fn f64(&mut self, field: &'static str) -> Result<f64, StateFormatError> {
        Ok(f64::from_bits(self.u64(field)?))
    }
    /// An `Option<f64>` written by [`Writer::opt_f64`].
    pub fn opt_f64(&mut self, field: &'static str) -> Result<Option<f64>, StateFormatError> {
        let present = self.bool(field)?;
        let x = self.f64(field)?;
        Ok(present.then_some(x))
    }
    /// A length-prefixed byte string written by [`Writer::bytes`].
    pub fn byte_string(&mut self, field: &'static str) -> Result<&'a [u8], StateFormatError> {
        let n = usize::try_from(self.u64(field)?)
            .map_err(|_| StateFormatError::InvalidValue { field })?;
        self.take(n, field)
    }
    /// Succeeds only if every byte was read.
    pub fn finish(&self) -> Result<(), StateFormatError> {
        match self.bytes.len() - self.pos {
            0 => Ok(()),
            count => Err(StateFormatError::TrailingBytes { count }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const HASH: u128 = 0x0123_4567_89ab_cdef_0011_2233_4455_6677;

    fn sample() -> Vec<u8> {
        let mut payload = Vec::new();
        let mut w = Writer::new(&mut payload);
        w.u8(7);
        w.f64(-0.0);
        w.opt_f64(Some(1.5));
        w.opt_f64(None);
        w.bytes(b"model");
        w.i32(-3);
        encode(HASH, &payload)
    }

    #[test]
    fn round_trip() {
        let s = sample();
        assert_eq!(s.len(), HEADER_LEN + 1 + 8 + 9 + 9 + 8 + 5 + 4);
        let payload = decode(HASH, &s).unwrap();
        let mut r = Reader::new(payload);
        assert_eq!(r.u8("a").unwrap(), 7);
        assert_eq!(r.f64("b").unwrap().to_bits(), (-0.0f64).to_bits());
        assert_eq!(r.opt_f64("c").unwrap(), Some(1.5));
        assert_eq!(r.opt_f64("d").unwrap(), None);
        assert_eq!(r.byte_string("e").unwrap(), b"model");
        assert_eq!(r.i32("f").unwrap(), -3);
        r.finish().unwrap();
    }

    #[test]
    fn every_single_byte_corruption_is_detected() {
        let s = sample();
        for i in 0..s.len() {
            let mut c = s.clone();
            c[i] ^= 0x10;
            assert!(decode(HASH, &c).is_err(), "flip at byte {i} not detected");
        }
    }

    #[test]
    fn specific_errors() {
        let s = sample();
        assert_eq!(
            decode(HASH, &s[..10]),
            Err(StateFormatError::TooShort { size: 10 })
        );
        let mut c = s.clone();
        c[0] = b'X';
        assert_eq!(decode(HASH, &c), Err(StateFormatError::BadMagic));
        let mut c = s.clone();
        c[8..12].copy_from_slice(&(FORMAT_VERSION + 1).to_le_bytes());
        assert_eq!(
            decode(HASH, &c),
            Err(StateFormatError::UnsupportedVersion {
                found: FORMAT_VERSION + 1
            })
        );
        assert_eq!(decode(HASH + 1, &s), Err(StateFormatError::WrongModel));
        assert!(matches!(
            decode(HASH, &s[..s.len() - 1]),
            Err(StateFormatError::LengthMismatch { .. })
        ));
        let mut c = s.clone();
        c.push(0);
        assert!(matches!(
            decode(HASH, &c),
            Err(StateFormatError::LengthMismatch { .. })
        ));
        let mut c = s.clone();
        let last = c.len() - 1;
        c[last] ^= 1;
        assert_eq!(decode(HASH, &c), Err(StateFormatError::ChecksumMismatch));
        for e in [
            StateFormatError::BadMagic,
            StateFormatError::ChecksumMismatch,
            StateFormatError::UnsupportedVersion { found: 9 },
        ] {
            assert!(!e.to_string().is_empty());
        }
    }

    #[test]
    fn reader_reports_truncation_and_trailing_bytes() {
        let mut r = Reader::new(&[1, 2, 3]);
        assert_eq!(
            r.u32("field x"),
            Err(StateFormatError::Truncated { field: "field x" })
        );
        assert_eq!(r.u8("y"), Ok(1));
        assert_eq!(
            r.finish(),
            Err(StateFormatError::TrailingBytes { count: 2 })
        );
        let mut r = Reader::new(&[2]);
        assert_eq!(
            r.bool("flag"),
            Err(StateFormatError::InvalidValue { field: "flag" })
        );
        let mut huge = Vec::new();
        Writer::new(&mut huge).u64(u64::MAX);
        assert!(Reader::new(&huge).byte_string("s").is_err());
    }
}
