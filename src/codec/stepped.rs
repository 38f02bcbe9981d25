//! Share format 2's training-table block: every orthonormal DCT-II
//! coefficient of every column on ONE absolute grid (`step` radians),
//! written as zigzag varints, order-major (every column's 0th coefficient,
//! then every 1st, ...).
//!
//! Why not format 1's truncated series: measured on the dataset walks
//! (`share table`), cutting a walk cycle's pose and delta columns to 6-16
//! coefficients costs 1-9° RMS on the test contents even with the noise
//! floor, while keeping every coefficient on a 2e-3 rad grid costs a few
//! hundredths of a degree. A smooth track's high-order coefficients fall
//! under half a step and round to 0: the zero runs at the tail of the
//! order-major stream are what deflate removes, so the grid (not a
//! coefficient count) sets both the error (at most `step/2` per
//! coefficient, `step/√12` RMS per value) and the size.

use super::compact::basis;
use super::error::CodecError;
use super::wire::{Reader, Writer};

/// Bound on |quantised coefficient| in grid steps: the writer clamps to
/// `MAX_LEVEL - 1` and a reader refuses zigzag codes from `2 MAX_LEVEL` (2^31).
const MAX_LEVEL: u64 = 1 << 31;

fn basis_table(rows: usize) -> Vec<f64> {
    (0..rows)
        .flat_map(|k| (0..rows).map(move |n| basis(n, k, rows)))
        .collect()
}

fn zigzag(v: i64) -> u64 {
    ((v << 1) ^ (v >> 63)) as u64
}

fn unzigzag(u: u64) -> i64 {
    ((u >> 1) as i64) ^ -((u & 1) as i64)
}

/// The columns as the reader will see them: quantised and transformed back
/// (the encoder uses it to know the decoded table).
pub fn round_trip(columns: &[Vec<f64>], rows: usize, step: f64) -> Vec<Vec<f64>> {
    // The grid as written (f32), as in `put_stepped`.
    let step = f64::from(step as f32);
    let table = basis_table(rows);
    let levels = quantise(columns, rows, step, &table);
    synthesise(&levels, columns.len(), rows, step, &table)
}

fn quantise(columns: &[Vec<f64>], rows: usize, step: f64, table: &[f64]) -> Vec<i64> {
    let max = (MAX_LEVEL - 1) as f64;
    let mut levels = vec![0i64; rows * columns.len()];
    for (c, col) in columns.iter().enumerate() {
        for k in 0..rows {
            let b = &table[k * rows..(k + 1) * rows];
            let coefficient: f64 = col.iter().zip(b).map(|(v, b)| v * b).sum();
            levels[k * columns.len() + c] = (coefficient / step).round().clamp(-max, max) as i64;
        }
    }
    levels
}

fn synthesise(levels: &[i64], cols: usize, rows: usize, step: f64, table: &[f64]) -> Vec<Vec<f64>> {
    (0..cols)
        .map(|c| {
            let mut col = vec![0.0; rows];
            for k in 0..rows {
                let q = levels[k * cols + c];
                if q != 0 {
                    let coefficient = q as f64 * step;
                    for (v, b) in col.iter_mut().zip(&table[k * rows..(k + 1) * rows]) {
                        *v += coefficient * b;
                    }
                }
            }
            col
        })
        .collect()
}

/// Writes `columns` (each `rows` long, `rows` ≥ 1) on the grid `step` > 0.
pub fn put_stepped(w: &mut Writer, columns: &[Vec<f64>], rows: usize, step: f64) {
    let step = f64::from(step as f32);
    w.usize(rows);
    w.usize(columns.len());
    w.f32(step);
    let table = basis_table(rows);
    for q in quantise(columns, rows, step, &table) {
        w.varint(zigzag(q));
    }
}

/// Reads a [`put_stepped`] block of at most `max_rows` × `max_cols`.
pub fn get_stepped(
    r: &mut Reader,
    field: &'static str,
    max_rows: usize,
    max_cols: usize,
) -> Result<(usize, Vec<Vec<f64>>), CodecError> {
    let rows = r.count(field, max_rows)?;
    let cols = r.count(field, max_cols)?;
    let step = r.f32(field)?;
    if rows == 0 || !(step > 0.0 && step <= 1.0) {
        return Err(CodecError::Invalid {
            field,
            reason: format!("{rows} rows on a grid of {step} (needs rows and a step in (0, 1])"),
        });
    }
    // Every value takes at least one byte: a short body fails here, before
    // the table is allocated.
    let count = rows * cols;
    if count > r.remaining() {
        return Err(CodecError::Truncated {
            field,
            offset: r.remaining(),
        });
    }
    let mut levels = Vec::with_capacity(count);
    for _ in 0..count {
        let u = r.varint(field)?;
        if u >= 2 * MAX_LEVEL {
            return Err(CodecError::Invalid {
                field,
                reason: format!("coefficient level {u} is beyond the grid"),
            });
        }
        levels.push(unzigzag(u));
    }
    let table = basis_table(rows);
    Ok((rows, synthesise(&levels, cols, rows, step, &table)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cycle(rows: usize, phase: f64) -> Vec<f64> {
        (0..rows)
            .map(|n| {
                let p = std::f64::consts::TAU * n as f64 / rows as f64 + phase;
                0.4 * p.sin() + 0.1 * (3.0 * p).cos() + 0.2
            })
            .collect()
    }

    #[test]
    fn every_value_comes_back_within_half_a_step_per_coefficient() {
        let rows = 33;
        let cols: Vec<Vec<f64>> = (0..5).map(|c| cycle(rows, c as f64)).collect();
        let step = 2e-3;
        let mut w = Writer::default();
        put_stepped(&mut w, &cols, rows, step);
        let mut r = Reader::new(&w.bytes);
        let (n, back) = get_stepped(&mut r, "t", 400, 100).unwrap();
        r.finish().unwrap();
        assert_eq!(n, rows);
        assert_eq!(
            back,
            round_trip(&cols, rows, step),
            "encoder's view = reader's"
        );
        // Orthonormal transform: the per-value error's RMS equals the
        // coefficients' (each at most step/2).
        for (a, b) in cols.iter().zip(&back) {
            let rms =
                (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / rows as f64).sqrt();
            assert!(rms <= 0.5 * step, "rms {rms}");
        }
    }

    #[test]
    fn a_smooth_cycle_is_mostly_zero_levels() {
        let rows = 40;
        let mut w = Writer::default();
        put_stepped(&mut w, &[cycle(rows, 0.3)], rows, 1e-2);
        // Header (rows, cols, f32) then 40 varints. A cycle's even
        // extension kinks at the ends, so its odd coefficients decay only
        // as 1/k² (computed: 27 zero levels, the rest but 7 within ±1).
        let mut r = Reader::new(&w.bytes[6..]);
        let levels: Vec<i64> = (0..rows)
            .map(|_| unzigzag(r.varint("t").unwrap()))
            .collect();
        r.finish().unwrap();
        let zeros = levels.iter().filter(|&&q| q == 0).count();
        assert!(zeros >= 25, "{zeros} zero levels of 40: {levels:?}");
        let small = levels.iter().filter(|&&q| q.abs() <= 1).count();
        assert!(small >= 32, "{small} levels within ±1: {levels:?}");
    }

    #[test]
    fn hostile_blocks_fail_with_a_code() {
        let mut w = Writer::default();
        w.usize(10);
        w.usize(10);
        w.f32(f64::NAN);
        let err = get_stepped(&mut Reader::new(&w.bytes), "t", 400, 100).unwrap_err();
        assert_eq!(err.code(), "codec.non_finite");
        let mut w = Writer::default();
        w.usize(300);
        w.usize(300);
        w.f32(1e-3);
        let err = get_stepped(&mut Reader::new(&w.bytes), "t", 400, 400).unwrap_err();
        assert_eq!(err.code(), "codec.truncated");
        let mut w = Writer::default();
        w.usize(1);
        w.usize(1);
        w.f32(1e-3);
        w.varint(u64::MAX);
        let err = get_stepped(&mut Reader::new(&w.bytes), "t", 400, 400).unwrap_err();
        assert_eq!(err.code(), "codec.invalid");
        let mut w = Writer::default();
        w.usize(1);
        w.usize(1);
        w.f32(0.0);
        let err = get_stepped(&mut Reader::new(&w.bytes), "t", 400, 400).unwrap_err();
        assert_eq!(err.code(), "codec.invalid");
    }
}
