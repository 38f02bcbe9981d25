//! Compact numeric blocks for the share codec.
//!
//! - [`put_qvec`] / [`get_qvec`]: a vector quantised on a uniform grid
//!   `min + q·step`, `q` in `0..2^bits` (hyperparameters, offsets).
//! - [`put_qmat`] / [`get_qmat`]: the columns of a matrix whose rows are
//!   samples along a smooth track (the GP's training poses on a phase grid,
//!   and their deltas), kept as their first `k` orthonormal DCT-II
//!   coefficients, quantised with one power-of-two-ish scale per column.
//!   Values are byte-aligned (i8, or i16 past 8 bits) so the deflate layer
//!   entropy-codes the many small high-order coefficients; coefficients go
//!   out order-major (every column's 0th, then every 1st, ...) so the long
//!   tail of near-zero values forms runs.
//!
//! Decoding is deterministic: the same bytes give the same f64 values on
//! every platform up to the last bit of `cos` (std's).

use super::error::CodecError;
use super::wire::{Reader, Writer};
use crate::motion::math::Libm;
use std::f64::consts::PI;

/// Column scale `2^(code/8 − 24)`: 256 codes from 6e-8 to 2.6e1 in 9 % steps.
fn scale_of(code: u8) -> f64 {
    (f64::from(code) / 8.0 - 24.0).exp2()
}

/// The smallest scale code whose grid reaches `max_abs` with `qmax` steps.
fn scale_code(max_abs: f64, qmax: f64) -> u8 {
    (0..=255u8)
        .find(|&c| scale_of(c) * qmax >= max_abs)
        .unwrap_or(255)
}

/// Bits value meaning "raw f64, no quantisation" (the exact link).
pub const EXACT: u8 = 64;

/// Writes `values` quantised to `bits` (1..=16) on `[min, max]`, or raw
/// when `bits` is [`EXACT`].
pub fn put_qvec(w: &mut Writer, values: &[f64], bits: u8) {
    if bits == EXACT {
        w.usize(values.len());
        w.u8(EXACT);
        values.iter().for_each(|&v| w.f64(v));
        return;
    }
    let bits = bits.clamp(1, 16);
    let levels = ((1u32 << bits) - 1) as f64;
    let min = values.iter().copied().fold(f64::INFINITY, f64::min);
    let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (min, max) = if values.is_empty() {
        (0.0, 0.0)
    } else {
        (min, max)
    };
    // f32 on the wire: quantise against the stored numbers.
    let min = f64::from(min as f32);
    let step = f64::from(((max - min) / levels) as f32);
    w.usize(values.len());
    w.u8(bits);
    w.f32(min);
    w.f32(step);
    let q = |v: f64| -> u16 {
        if step > 0.0 {
            ((v - min) / step).round().clamp(0.0, levels) as u16
        } else {
            0
        }
    };
    for &v in values {
        if bits <= 8 {
            w.u8(q(v) as u8);
        } else {
            w.bytes.extend_from_slice(&q(v).to_le_bytes());
        }
    }
}

pub fn get_qvec(
    r: &mut Reader,
    field: &'static str,
    max_len: usize,
) -> Result<Vec<f64>, CodecError> {
    let n = r.count(field, max_len)?;
    let bits = r.u8(field)?;
    if bits == EXACT {
        return (0..n).map(|_| r.f64(field)).collect();
    }
    if !(1..=16).contains(&bits) {
        return Err(CodecError::Invalid {
            field,
            reason: format!("{bits} bits per value is outside 1..=16"),
        });
    }
    let min = r.f32(field)?;
    let step = r.f32(field)?;
    if step < 0.0 {
        return Err(CodecError::Invalid {
            field,
            reason: "negative quantisation step".into(),
        });
    }
    let levels = (1u32 << bits) - 1;
    let raw: Vec<u32> = if bits <= 8 {
        r.take(n, field)?.iter().map(|&b| u32::from(b)).collect()
    } else {
        r.i16s(n, field)?
            .into_iter()
            .map(|v| u32::from(v as u16))
            .collect()
    };
    raw.into_iter()
        .map(|q| {
            if q > levels {
                return Err(CodecError::Invalid {
                    field,
                    reason: format!("level {q} is above {levels}"),
                });
            }
            let v = min + f64::from(q) * step;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(CodecError::NonFinite { field })
            }
        })
        .collect()
}

/// Orthonormal DCT-II basis value `s_k cos(π (n + ½) k / N)` (format 2's
/// tables, `stepped`, use the same basis).
pub(super) fn basis(n: usize, k: usize, rows: usize) -> f64 {
    let s = if k == 0 {
        (1.0 / rows as f64).sqrt()
    } else {
        (2.0 / rows as f64).sqrt()
    };
    s * (PI * (n as f64 + 0.5) * k as f64 / rows as f64).cos_libm()
}

/// Writes `columns` (each `rows` long) as `k` DCT coefficients each,
/// quantised to `bits` (2..=16); with `bits` [`EXACT`], the raw values.
pub fn put_qmat(w: &mut Writer, columns: &[Vec<f64>], rows: usize, k: usize, bits: u8) {
    if bits == EXACT {
        w.usize(rows);
        w.usize(columns.len());
        w.usize(rows);
        w.u8(EXACT);
        columns.iter().flatten().for_each(|&v| w.f64(v));
        return;
    }
    let k = k.clamp(1, rows.max(1));
    let bits = bits.clamp(2, 16);
    let qmax = f64::from((1u32 << (bits - 1)) - 1);
    w.usize(rows);
    w.usize(columns.len());
    w.usize(k);
    w.u8(bits);
    let coefficients: Vec<Vec<f64>> = columns
        .iter()
        .map(|col| {
            (0..k)
                .map(|j| (0..rows).map(|n| col[n] * basis(n, j, rows)).sum())
                .collect()
        })
        .collect();
    let codes: Vec<u8> = coefficients
        .iter()
        .map(|c: &Vec<f64>| scale_code(c.iter().fold(0.0f64, |a, v| a.max(v.abs())), qmax))
        .collect();
    w.bytes.extend_from_slice(&codes);
    let quantised = (0..k).flat_map(|j| {
        coefficients
            .iter()
            .zip(&codes)
            .map(move |(c, &code)| (c[j] / scale_of(code)).round().clamp(-qmax, qmax) as i16)
    });
    if bits <= 8 {
        w.i8s(quantised.map(|v| v as i8));
    } else {
        w.i16s(quantised);
    }
}

/// Reads a [`put_qmat`] block: `rows × cols` (at most `max_rows`,
/// `max_cols`), returned as columns.
pub fn get_qmat(
    r: &mut Reader,
    field: &'static str,
    max_rows: usize,
    max_cols: usize,
) -> Result<(usize, Vec<Vec<f64>>), CodecError> {
    let rows = r.count(field, max_rows)?;
    let cols = r.count(field, max_cols)?;
    let k = r.count(field, rows)?;
    if rows == 0 || k == 0 {
        return Err(CodecError::Invalid {
            field,
            reason: "a matrix needs rows and coefficients".into(),
        });
    }
    let bits = r.u8(field)?;
    if bits == EXACT {
        if k != rows {
            return Err(CodecError::Invalid {
                field,
                reason: "an exact matrix keeps every row".into(),
            });
        }
        let columns = (0..cols)
            .map(|_| (0..rows).map(|_| r.f64(field)).collect())
            .collect::<Result<Vec<Vec<f64>>, _>>()?;
        return Ok((rows, columns));
    }
    if !(2..=16).contains(&bits) {
        return Err(CodecError::Invalid {
            field,
            reason: format!("{bits} bits per coefficient is outside 2..=16"),
        });
    }
    let qmax = i32::from(u16::MAX >> (17 - bits));
    let codes = r.take(cols, field)?.to_vec();
    let count = k * cols;
    let values: Vec<i32> = if bits <= 8 {
        r.i8s(count, field)?.into_iter().map(i32::from).collect()
    } else {
        r.i16s(count, field)?.into_iter().map(i32::from).collect()
    };
    if let Some(v) = values.iter().find(|v| v.abs() > qmax) {
        return Err(CodecError::Invalid {
            field,
            reason: format!("coefficient {v} is outside ±{qmax}"),
        });
    }
    let basis_table: Vec<f64> = (0..k)
        .flat_map(|j| (0..rows).map(move |n| basis(n, j, rows)))
        .collect();
    let columns = (0..cols)
        .map(|c| {
            let scale = scale_of(codes[c]);
            let mut col = vec![0.0; rows];
            for j in 0..k {
                let coefficient = f64::from(values[j * cols + c]) * scale;
                if coefficient != 0.0 {
                    for (n, v) in col.iter_mut().enumerate() {
                        *v += coefficient * basis_table[j * rows + n];
                    }
                }
            }
            col
        })
        .collect();
    Ok((rows, columns))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn qvec_error_is_at_most_half_a_step() {
        let values: Vec<f64> = (0..50).map(|i| -3.0 + 0.173 * i as f64).collect();
        for bits in [4u8, 8, 12, 16] {
            let mut w = Writer::default();
            put_qvec(&mut w, &values, bits);
            let mut r = Reader::new(&w.bytes);
            let back = get_qvec(&mut r, "v", 100).unwrap();
            r.finish().unwrap();
            let step = (values[49] - values[0]) / ((1u32 << bits) - 1) as f64;
            for (a, b) in values.iter().zip(&back) {
                assert!(
                    (a - b).abs() <= 0.5 * step * 1.001 + 1e-6,
                    "{bits}: {a} {b}"
                );
            }
        }
    }

    #[test]
    fn a_smooth_cycle_survives_eight_coefficients_at_8_bits() {
        let rows = 40;
        let col: Vec<f64> = (0..rows)
            .map(|n| {
                let p = std::f64::consts::TAU * n as f64 / rows as f64;
                0.4 * p.sin_libm() + 0.1 * (2.0 * p).cos_libm() + 0.7
            })
            .collect();
        let mut w = Writer::default();
        put_qmat(&mut w, std::slice::from_ref(&col), rows, 12, 8);
        let mut r = Reader::new(&w.bytes);
        let (n, back) = get_qmat(&mut r, "m", 100, 10).unwrap();
        r.finish().unwrap();
        assert_eq!(n, rows);
        let worst = col
            .iter()
            .zip(&back[0])
            .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
        // DCT of a periodic track: truncation error plus ≤ 12 half-steps.
        assert!(worst < 0.02, "worst error {worst}");
    }

    #[test]
    fn exact_blocks_are_bit_identical() {
        let col: Vec<f64> = (0..9)
            .map(|i| (i as f64 * 0.37).sin_libm() * 1e-7 + 1.0 / 3.0)
            .collect();
        let mut w = Writer::default();
        put_qmat(&mut w, std::slice::from_ref(&col), 9, 1, EXACT);
        put_qvec(&mut w, &col, EXACT);
        let mut r = Reader::new(&w.bytes);
        assert_eq!(get_qmat(&mut r, "m", 9, 1).unwrap().1[0], col);
        assert_eq!(get_qvec(&mut r, "v", 9).unwrap(), col);
        r.finish().unwrap();
    }

    #[test]
    fn full_coefficients_at_16_bits_reproduce_any_column() {
        let col: Vec<f64> = (0..17).map(|i| ((i * 7919) % 13) as f64 - 6.0).collect();
        let mut w = Writer::default();
        put_qmat(&mut w, std::slice::from_ref(&col), 17, 17, 16);
        let (_, back) = get_qmat(&mut Reader::new(&w.bytes), "m", 100, 10).unwrap();
        for (a, b) in col.iter().zip(&back[0]) {
            assert!((a - b).abs() < 2e-3, "{a} vs {b}");
        }
    }
}
