//! FMU state snapshots and their serialised form.
//!
//! Serialised layout (little endian):
//! `b"FMUS"` | format version (u32) | model token hash (u64) | payload length (u64) |
//! payload | CRC-32 of everything before it (u32).
//! The payload is written by the export layer (time, machine state) and then by the
//! model through [`StateWriter`]. A buffer whose magic, version, token, length or CRC
//! does not match is refused before anything is restored.

use std::fmt;

const MAGIC: &[u8; 4] = b"FMUS";
/// Version of the envelope written by the export layer; the model adds its own.
pub const ENVELOPE_VERSION: u32 = 1;
const HEADER_LEN: usize = 4 + 4 + 8 + 8;
const TRAILER_LEN: usize = 4;

/// Why a serialised state was refused.
#[derive(Debug, Clone, PartialEq)]
pub enum StateError {
    TooShort { len: usize },
    BadMagic,
    Version { found: u32, expected: u32 },
    WrongModel,
    Length { declared: u64, actual: usize },
    Checksum { stored: u32, computed: u32 },
    Truncated { field: &'static str },
    Invalid { field: &'static str, reason: String },
    TrailingBytes { count: usize },
}

impl fmt::Display for StateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StateError::TooShort { len } => write!(f, "serialized state too short ({len} bytes)"),
            StateError::BadMagic => write!(f, "serialized state has no FMUS magic (not a state of this FMU)"),
            StateError::Version { found, expected } => {
                write!(f, "serialized state format version {found}, expected {expected}")
            }
            StateError::WrongModel => write!(f, "serialized state belongs to another model or build"),
            StateError::Length { declared, actual } => write!(
                f,
                "serialized state declares a payload of {declared} bytes but {actual} are present (truncated or padded)"
            ),
            StateError::Checksum { stored, computed } => write!(
                f,
                "serialized state is corrupted: CRC-32 {stored:#010x} stored, {computed:#010x} computed"
            ),
            StateError::Truncated { field } => write!(f, "serialized state truncated while reading '{field}'"),
            StateError::Invalid { field, reason } => write!(f, "serialized state field '{field}' invalid: {reason}"),
            StateError::TrailingBytes { count } => write!(f, "serialized state has {count} unread trailing bytes"),
        }
    }
}

/// The CRC-32 of every byte value, built at compile time: a set's state is large (tens
/// of bytes per muscle) and the fuzzer seals one per call, so the bitwise loop (8 steps a
/// byte) was most of a serialisation.
const CRC_TABLE: [u32; 256] = {
    let mut table = [0u32; 256];
    let mut i = 0;
    while i < 256 {
        let mut crc = i as u32;
        let mut k = 0;
        while k < 8 {
            let mask = (crc & 1).wrapping_neg();
            crc = (crc >> 1) ^ (0xEDB8_8320 & mask);
            k += 1;
        }
        table[i] = crc;
        i += 1;
    }
    table
};

/// CRC-32 (IEEE 802.3, reflected, poly 0xEDB88320), a table lookup per byte.
pub fn crc32(data: &[u8]) -> u32 {
    let mut crc = 0xFFFF_FFFFu32;
    for &b in data {
        crc = (crc >> 8) ^ CRC_TABLE[((crc ^ u32::from(b)) & 0xFF) as usize];
    }
    !crc
}

/// FNV-1a of the instantiation token: ties a serialised state to the model build.
pub fn token_hash(token: &str) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for b in token.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Appends plain values to a payload.
#[derive(Default)]
pub struct StateWriter {
    buf: Vec<u8>,
}

impl StateWriter {
    pub fn new() -> Self {
        Self::default()
    }
    pub fn f64(&mut self, v: f64) {
        self.buf.extend_from_slice(&v.to_bits().to_le_bytes());
    }
    pub fn u64(&mut self, v: u64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub fn i64(&mut self, v: i64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub fn u32(&mut self, v: u32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub fn u8(&mut self, v: u8) {
        self.buf.push(v);
    }
    pub fn bool(&mut self, v: bool) {
        self.buf.push(u8::from(v));
    }
    pub fn into_payload(self) -> Vec<u8> {
        self.buf
    }
}

/// Reads back what [`StateWriter`] wrote; every read is bounds-checked.
pub struct StateReader<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl<'a> StateReader<'a> {
    pub fn new(buf: &'a [u8]) -> Self {
        Self { buf, pos: 0 }
    }
    fn take<const K: usize>(&mut self, field: &'static str) -> Result<[u8; K], StateError> {
        let end = self
            .pos
            .checked_add(K)
            .ok_or(StateError::Truncated { field })?;
        let bytes = self
            .buf
            .get(self.pos..end)
            .ok_or(StateError::Truncated { field })?;
        self.pos = end;
        let mut out = [0u8; K];
        out.copy_from_slice(bytes);
        Ok(out)
    }
    pub fn f64(&mut self, field: &'static str) -> Result<f64, StateError> {
        Ok(f64::from_bits(u64::from_le_bytes(self.take::<8>(field)?)))
    }
    /// An f64 that must be finite (state variables, parameters).
    pub fn finite_f64(&mut self, field: &'static str) -> Result<f64, StateError> {
        let v = self.f64(field)?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(StateError::Invalid {
                field,
                reason: format!("non-finite value {v}"),
            })
        }
    }
    pub fn u64(&mut self, field: &'static str) -> Result<u64, StateError> {
        Ok(u64::from_le_bytes(self.take::<8>(field)?))
    }
    pub fn i64(&mut self, field: &'static str) -> Result<i64, StateError> {
        Ok(i64::from_le_bytes(self.take::<8>(field)?))
    }
    pub fn u32(&mut self, field: &'static str) -> Result<u32, StateError> {
        Ok(u32::from_le_bytes(self.take::<4>(field)?))
    }
    pub fn u8(&mut self, field: &'static str) -> Result<u8, StateError> {
        Ok(self.take::<1>(field)?[0])
    }
    pub fn bool(&mut self, field: &'static str) -> Result<bool, StateError> {
        match self.u8(field)? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(StateError::Invalid {
                field,
                reason: format!("boolean byte {b}"),
            }),
        }
    }
    pub fn finish(&self) -> Result<(), StateError> {
        match self.buf.len() - self.pos {
            0 => Ok(()),
            count => Err(StateError::TrailingBytes { count }),
        }
    }
}

/// The length of a sealed payload of `payload_len` bytes.
pub fn sealed_len(payload_len: usize) -> usize {
    HEADER_LEN + payload_len + TRAILER_LEN
}

/// Wraps a payload in the envelope.
pub fn seal(token: &str, payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(sealed_len(payload.len()));
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&ENVELOPE_VERSION.to_le_bytes());
    out.extend_from_slice(&token_hash(token).to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(payload);
    let crc = crc32(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    out
}

/// Checks the envelope and returns the payload.
pub fn open<'a>(token: &str, bytes: &'a [u8]) -> Result<&'a [u8], StateError> {
    if bytes.len() < HEADER_LEN + TRAILER_LEN {
        return Err(StateError::TooShort { len: bytes.len() });
    }
    if &bytes[0..4] != MAGIC {
        return Err(StateError::BadMagic);
    }
    let word = |r: std::ops::Range<usize>| {
        let mut b = [0u8; 8];
        b[..r.len()].copy_from_slice(&bytes[r]);
        u64::from_le_bytes(b)
    };
    let version = word(4..8) as u32;
    if version != ENVELOPE_VERSION {
        return Err(StateError::Version {
            found: version,
            expected: ENVELOPE_VERSION,
        });
    }
    let declared = word(16..24);
    let actual = bytes.len() - HEADER_LEN - TRAILER_LEN;
    if declared != actual as u64 {
        return Err(StateError::Length { declared, actual });
    }
    let body_end = bytes.len() - TRAILER_LEN;
    let stored = word(body_end..bytes.len()) as u32;
    let computed = crc32(&bytes[..body_end]);
    if stored != computed {
        return Err(StateError::Checksum { stored, computed });
    }
    if word(8..16) != token_hash(token) {
        return Err(StateError::WrongModel);
    }
    Ok(&bytes[HEADER_LEN..body_end])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc32_matches_the_standard_check_value() {
        // The CRC-32/ISO-HDLC check value of "123456789" is 0xCBF43926.
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
    }

    #[test]
    fn seal_open_round_trip_and_every_corruption_is_refused() {
        let payload: Vec<u8> = (0..40u8).collect();
        let sealed = seal("tok", &payload);
        assert_eq!(open("tok", &sealed).unwrap(), &payload[..]);
        assert_eq!(open("other", &sealed), Err(StateError::WrongModel));
        for i in 0..sealed.len() {
            let mut bad = sealed.clone();
            bad[i] ^= 0x10;
            assert!(open("tok", &bad).is_err(), "flip at byte {i} accepted");
        }
        for len in 0..sealed.len() {
            assert!(
                open("tok", &sealed[..len]).is_err(),
                "truncation to {len} accepted"
            );
        }
    }

    #[test]
    fn reader_refuses_truncation_and_bad_booleans() {
        let mut w = StateWriter::new();
        w.f64(1.5);
        w.u8(7);
        let p = w.into_payload();
        let mut r = StateReader::new(&p);
        assert_eq!(r.f64("x").unwrap(), 1.5);
        assert!(r.bool("flag").is_err());
        let mut r = StateReader::new(&p[..5]);
        assert_eq!(r.f64("x"), Err(StateError::Truncated { field: "x" }));
    }
}
