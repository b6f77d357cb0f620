//! The byte form of an FMU state: what fmi2GetFMUstate stores and fmi2SerializeFMUstate hands
//! out. Little-endian, floats as their bits (a round trip is bit-exact), a header naming the format
//! and the GUID, and a checksum at the end, so a foreign or corrupt byte string is refused before
//! any of it is used.
//!
//! Layout: "DWTS" | version u16 | GUID (u16 length + UTF-8) | time f64 | FMI state u16 |
//! model payload (u32 length + bytes, written by the model) | FNV-1a 64 of all before, u64.

use super::model::{fmi_error, FmiError};

const MAGIC: &[u8; 4] = b"DWTS";
const VERSION: u16 = 1;

/// FNV-1a, 64 bit: cheap, and any changed byte changes it.
fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Appends values; the model writes its payload through it.
#[derive(Debug, Default)]
pub struct StateWriter {
    buf: Vec<u8>,
}

impl StateWriter {
    pub fn f64(&mut self, v: f64) {
        self.buf.extend_from_slice(&v.to_bits().to_le_bytes());
    }

    pub fn f64s(&mut self, vs: &[f64]) {
        self.u32(vs.len() as u32);
        for v in vs {
            self.f64(*v);
        }
    }

    pub fn u64(&mut self, v: u64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    pub fn u32(&mut self, v: u32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    pub fn u16(&mut self, v: u16) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
}

/// Reads values back; every read that runs past the end is an error naming what was read.
#[derive(Debug)]
pub struct StateReader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> StateReader<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], FmiError> {
        let end = self.pos.checked_add(n).filter(|e| *e <= self.bytes.len());
        let Some(end) = end else {
            return Err(fmi_error(format!(
                "FMU state is truncated: {what} needs {n} bytes at offset {}, {} are left",
                self.pos,
                self.bytes.len() - self.pos
            )));
        };
        let s = &self.bytes[self.pos..end];
        self.pos = end;
        Ok(s)
    }

    pub fn f64(&mut self, what: &str) -> Result<f64, FmiError> {
        Ok(f64::from_bits(self.u64(what)?))
    }

    /// A length-prefixed list that must have `n` entries.
    pub fn f64s(&mut self, n: usize, what: &str) -> Result<Vec<f64>, FmiError> {
        let len = self.u32(what)? as usize;
        if len != n {
            return Err(fmi_error(format!(
                "FMU state holds {len} values of {what}, this instance has {n}"
            )));
        }
        (0..n).map(|_| self.f64(what)).collect()
    }

    pub fn u64(&mut self, what: &str) -> Result<u64, FmiError> {
        let b = self.take(8, what)?;
        Ok(u64::from_le_bytes(b.try_into().expect("8 bytes")))
    }

    pub fn u32(&mut self, what: &str) -> Result<u32, FmiError> {
        let b = self.take(4, what)?;
        Ok(u32::from_le_bytes(b.try_into().expect("4 bytes")))
    }

    pub fn u16(&mut self, what: &str) -> Result<u16, FmiError> {
        let b = self.take(2, what)?;
        Ok(u16::from_le_bytes(b.try_into().expect("2 bytes")))
    }

    /// The whole payload was read: trailing bytes mean a different layout.
    pub fn finish(&self) -> Result<(), FmiError> {
        if self.pos == self.bytes.len() {
            Ok(())
        } else {
            Err(fmi_error(format!(
                "FMU state has {} bytes after its end",
                self.bytes.len() - self.pos
            )))
        }
    }
}

/// What the instance itself keeps in a state, around the model's payload.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Header {
    pub time: f64,
    pub fmi_state: u16,
}

/// Encode into `out` (cleared first, so a stored buffer is reused without allocating).
pub fn encode(out: &mut Vec<u8>, guid: &str, header: Header, payload: impl FnOnce(&mut StateWriter)) {
    let mut w = StateWriter {
        buf: std::mem::take(out),
    };
    w.buf.clear();
    w.buf.extend_from_slice(MAGIC);
    w.u16(VERSION);
    w.u16(guid.len() as u16);
    w.buf.extend_from_slice(guid.as_bytes());
    w.f64(header.time);
    w.u16(header.fmi_state);
    let len_at = w.buf.len();
    w.u32(0);
    payload(&mut w);
    let payload_len = (w.buf.len() - len_at - 4) as u32;
    w.buf[len_at..len_at + 4].copy_from_slice(&payload_len.to_le_bytes());
    let sum = fnv1a(&w.buf);
    w.u64(sum);
    *out = w.buf;
}

/// Check magic, version, checksum and GUID; the header and a reader over the model's payload.
pub fn decode<'a>(bytes: &'a [u8], guid: &str) -> Result<(Header, StateReader<'a>), FmiError> {
    if bytes.len() < MAGIC.len() + 2 + 8 || &bytes[..4] != MAGIC {
        return Err(fmi_error(format!(
            "not a serialized FMU state of this FMU ({} bytes, no \"DWTS\" header)",
            bytes.len()
        )));
    }
    let (body, sum) = bytes.split_at(bytes.len() - 8);
    if fnv1a(body) != u64::from_le_bytes(sum.try_into().expect("8 bytes")) {
        return Err(fmi_error(format!(
            "serialized FMU state is corrupt: its checksum does not match its {} bytes",
            bytes.len()
        )));
    }
    let mut r = StateReader { bytes: body, pos: 4 };
    let version = r.u16("version")?;
    if version != VERSION {
        return Err(fmi_error(format!(
            "serialized FMU state has format version {version}, this FMU reads version {VERSION}"
        )));
    }
    let n = r.u16("GUID length")? as usize;
    let g = r.take(n, "GUID")?;
    if g != guid.as_bytes() {
        return Err(fmi_error(format!(
            "FMU state was taken from another FMU (GUID {}, this one is {guid})",
            String::from_utf8_lossy(g)
        )));
    }
    let time = r.f64("time")?;
    let fmi_state = r.u16("FMI state")?;
    let len = r.u32("payload length")? as usize;
    let payload = r.take(len, "model payload")?;
    r.finish()?;
    Ok((Header { time, fmi_state }, StateReader { bytes: payload, pos: 0 }))
}

#[cfg(test)]
mod tests {
    use super::*;

    const GUID: &str = "{0123}";

    fn sample() -> Vec<u8> {
        let mut out = Vec::new();
        encode(
            &mut out,
            GUID,
            Header {
                time: 0.1 + 0.2,
                fmi_state: 8,
            },
            |w| {
                w.f64s(&[1.0 / 3.0, -0.0, f64::MIN_POSITIVE / 4.0]);
                w.u64(u64::MAX - 1);
            },
        );
        out
    }

    #[test]
    fn round_trip_is_bit_exact() {
        let bytes = sample();
        let (h, mut r) = decode(&bytes, GUID).unwrap();
        assert_eq!(h.time.to_bits(), (0.1f64 + 0.2).to_bits());
        assert_eq!(h.fmi_state, 8);
        let v = r.f64s(3, "x").unwrap();
        assert_eq!(v[0].to_bits(), (1.0f64 / 3.0).to_bits());
        assert_eq!(v[1].to_bits(), (-0.0f64).to_bits());
        assert_eq!(v[2].to_bits(), (f64::MIN_POSITIVE / 4.0).to_bits());
        assert_eq!(r.u64("n").unwrap(), u64::MAX - 1);
        r.finish().unwrap();
    }

    #[test]
    fn every_flipped_byte_is_refused() {
        let bytes = sample();
        for i in 0..bytes.len() {
            let mut b = bytes.clone();
            b[i] ^= 0x10;
            assert!(decode(&b, GUID).is_err(), "byte {i} flipped was accepted");
        }
    }

    #[test]
    fn foreign_truncated_and_wrong_length_states_are_refused() {
        let bytes = sample();
        assert!(decode(&bytes, "{other}").unwrap_err().0.contains("another FMU"));
        assert!(decode(&bytes[..bytes.len() - 1], GUID).is_err());
        assert!(decode(b"not a state at all", GUID)
            .unwrap_err()
            .0
            .contains("not a serialized"));
        let (_, mut r) = decode(&bytes, GUID).unwrap();
        assert!(r.f64s(4, "x").unwrap_err().0.contains("holds 3 values of x"));
    }
}
