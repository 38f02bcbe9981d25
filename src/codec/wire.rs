//! Byte-level reading and writing for the share codec: LEB128 varints,
//! length-prefixed UTF-8 strings, f32 scalars and quantised blocks.
//!
//! The reader treats its input as hostile: every read is bounds-checked,
//! every count is checked against a caller-given ceiling *before* anything
//! is allocated for it, and errors say which field was being read.

use super::error::CodecError;

/// Appends to a byte buffer.
#[derive(Default)]
pub struct Writer {
    pub bytes: Vec<u8>,
}

impl Writer {
    pub fn u8(&mut self, v: u8) {
        self.bytes.push(v);
    }

    pub fn varint(&mut self, mut v: u64) {
        loop {
            let low = (v & 0x7f) as u8;
            v >>= 7;
            if v == 0 {
                self.bytes.push(low);
                return;
            }
            self.bytes.push(low | 0x80);
        }
    }

    pub fn usize(&mut self, v: usize) {
        self.varint(v as u64);
    }

    pub fn f32(&mut self, v: f64) {
        self.bytes.extend_from_slice(&(v as f32).to_le_bytes());
    }

    pub fn f64(&mut self, v: f64) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }

    pub fn str(&mut self, s: &str) {
        self.usize(s.len());
        self.bytes.extend_from_slice(s.as_bytes());
    }

    pub fn i8s(&mut self, values: impl IntoIterator<Item = i8>) {
        self.bytes.extend(values.into_iter().map(|v| v as u8));
    }

    pub fn i16s(&mut self, values: impl IntoIterator<Item = i16>) {
        for v in values {
            self.bytes.extend_from_slice(&v.to_le_bytes());
        }
    }
}

/// Reads from a byte slice, never past its end.
pub struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    pub fn new(bytes: &'a [u8]) -> Reader<'a> {
        Reader { bytes, at: 0 }
    }

    pub fn remaining(&self) -> usize {
        self.bytes.len() - self.at
    }

    pub fn take(&mut self, n: usize, field: &'static str) -> Result<&'a [u8], CodecError> {
        if n > self.remaining() {
            return Err(CodecError::Truncated {
                field,
                offset: self.at,
            });
        }
        let out = &self.bytes[self.at..self.at + n];
        self.at += n;
        Ok(out)
    }

    pub fn u8(&mut self, field: &'static str) -> Result<u8, CodecError> {
        Ok(self.take(1, field)?[0])
    }

    pub fn varint(&mut self, field: &'static str) -> Result<u64, CodecError> {
        let mut v: u64 = 0;
        for shift in (0..64).step_by(7) {
            let b = self.u8(field)?;
            let part = u64::from(b & 0x7f);
            if shift == 63 && part > 1 {
                break;
            }
            v |= part << shift;
            if b & 0x80 == 0 {
                return Ok(v);
            }
        }
        Err(CodecError::Invalid {
            field,
            reason: "varint longer than 64 bits".into(),
        })
    }

    /// A count, rejected when above `max` (checked before any allocation).
    pub fn count(&mut self, field: &'static str, max: usize) -> Result<usize, CodecError> {
        let v = self.varint(field)?;
        if v > max as u64 {
            return Err(CodecError::TooLarge {
                field,
                found: v,
                max: max as u64,
            });
        }
        Ok(v as usize)
    }

    /// A finite f32, widened.
    pub fn f32(&mut self, field: &'static str) -> Result<f64, CodecError> {
        let b = self.take(4, field)?;
        let v = f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
        if !v.is_finite() {
            return Err(CodecError::NonFinite { field });
        }
        Ok(f64::from(v))
    }

    /// A finite f64.
    pub fn f64(&mut self, field: &'static str) -> Result<f64, CodecError> {
        let b = self.take(8, field)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        let v = f64::from_le_bytes(a);
        if !v.is_finite() {
            return Err(CodecError::NonFinite { field });
        }
        Ok(v)
    }

    /// A UTF-8 string of at most `max_bytes`.
    pub fn str(&mut self, field: &'static str, max_bytes: usize) -> Result<String, CodecError> {
        let n = self.count(field, max_bytes)?;
        let b = self.take(n, field)?;
        String::from_utf8(b.to_vec()).map_err(|_| CodecError::Invalid {
            field,
            reason: "not UTF-8".into(),
        })
    }

    pub fn i8s(&mut self, n: usize, field: &'static str) -> Result<Vec<i8>, CodecError> {
        Ok(self.take(n, field)?.iter().map(|&b| b as i8).collect())
    }

    pub fn i16s(&mut self, n: usize, field: &'static str) -> Result<Vec<i16>, CodecError> {
        let bytes = self.take(n.saturating_mul(2), field)?;
        Ok(bytes
            .chunks_exact(2)
            .map(|c| i16::from_le_bytes([c[0], c[1]]))
            .collect())
    }

    /// Fails unless every byte was read: trailing bytes mean a damaged or
    /// forged payload.
    pub fn finish(self) -> Result<(), CodecError> {
        if self.remaining() != 0 {
            return Err(CodecError::Trailing {
                bytes: self.remaining(),
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn varints_round_trip_and_overlong_ones_fail() {
        let mut w = Writer::default();
        for v in [0u64, 1, 127, 128, 300, u32::MAX as u64, u64::MAX] {
            w.varint(v);
        }
        let mut r = Reader::new(&w.bytes);
        for v in [0u64, 1, 127, 128, 300, u32::MAX as u64, u64::MAX] {
            assert_eq!(r.varint("v").unwrap(), v);
        }
        r.finish().unwrap();
        let overlong = [0xffu8; 11];
        let err = Reader::new(&overlong).varint("v").unwrap_err();
        assert_eq!(err.code(), "codec.invalid");
    }

    #[test]
    fn counts_above_the_ceiling_fail_before_reading_on() {
        let mut w = Writer::default();
        w.varint(1 << 40);
        let err = Reader::new(&w.bytes).count("rows", 1000).unwrap_err();
        assert_eq!(err.code(), "codec.too_large");
    }

    #[test]
    fn truncated_strings_and_non_finite_floats_fail() {
        let mut w = Writer::default();
        w.usize(10);
        w.bytes.extend_from_slice(b"abc");
        let err = Reader::new(&w.bytes).str("label", 64).unwrap_err();
        assert_eq!(err.code(), "codec.truncated");
        let nan = f32::NAN.to_le_bytes();
        let err = Reader::new(&nan).f32("x").unwrap_err();
        assert_eq!(err.code(), "codec.non_finite");
    }
}
