//! A symmetric positive definite band matrix and its Cholesky factor (the Vold–Kalman solve
//! and the live tracker's small normal equations): memory and work grow with size × band and
//! size × band², never with size².

use super::AnalysisError;

/// A symmetric matrix with `A[i][j] = 0` for `|i − j| > band`, its lower band stored by rows:
/// row i holds `A[i][i − band ..= i]`, the columns before 0 as zero padding, so that every
/// row is one contiguous slice of the same length.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SymmetricBand {
    size: usize,
    band: usize,
    rows: Vec<f64>,
}

impl SymmetricBand {
    pub fn zeros(size: usize, band: usize) -> SymmetricBand {
        SymmetricBand { size, band, rows: vec![0.0; size * (band + 1)] }
    }

    /// Adds `value` to `A[i][j]` (and so to `A[j][i]`).
    pub fn add(&mut self, i: usize, j: usize, value: f64) {
        let (row, column) = if i >= j { (i, j) } else { (j, i) };
        debug_assert!(row - column <= self.band && row < self.size);
        self.rows[row * (self.band + 1) + self.band - (row - column)] += value;
    }

    /// Factors A = L·Lᵀ in place; fails at the first pivot that is not positive.
    pub fn cholesky(mut self) -> Result<BandCholesky, AnalysisError> {
        let width = self.band + 1;
        for i in 0..self.size {
            let (before, rest) = self.rows.split_at_mut(i * width);
            let row_i = &mut rest[..width];
            // Columns j < i: L[i][j] = (A[i][j] − Σ_k L[i][k]·L[j][k]) / L[j][j], k < j.
            for j in i.saturating_sub(self.band)..i {
                let row_j = &before[j * width..(j + 1) * width];
                let offset = self.band - (i - j);
                let dot = dot(&row_i[..offset], &row_j[i - j..self.band]);
                row_i[offset] = (row_i[offset] - dot) / row_j[self.band];
            }
            let pivot = row_i[self.band] - dot(&row_i[..self.band], &row_i[..self.band]);
            if !(pivot.is_finite() && pivot > 0.0) {
                return Err(AnalysisError::BadConfig(format!(
                    "the band matrix is not positive definite at row {i} (pivot {pivot:e})"
                )));
            }
            row_i[self.band] = pivot.sqrt();
        }
        Ok(BandCholesky { factor: self })
    }
}

/// The factor L of [`SymmetricBand::cholesky`].
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct BandCholesky {
    factor: SymmetricBand,
}

impl BandCholesky {
    /// Solves A·x = b in place (b becomes x).
    pub fn solve(&self, b: &mut [f64]) {
        let SymmetricBand { size, band, rows } = &self.factor;
        let (size, band, width) = (*size, *band, *band + 1);
        assert_eq!(b.len(), size, "right-hand side of the wrong length");
        // L·y = b, row by row.
        for i in 0..size {
            let row = &rows[i * width..(i + 1) * width];
            let first = i.saturating_sub(band);
            let dot = dot(&row[band - (i - first)..band], &b[first..i]);
            b[i] = (b[i] - dot) / row[band];
        }
        // Lᵀ·x = y, from the last row up: row i of L is column i of Lᵀ.
        for i in (0..size).rev() {
            let row = &rows[i * width..(i + 1) * width];
            b[i] /= row[band];
            let first = i.saturating_sub(band);
            let x = b[i];
            for (target, l) in b[first..i].iter_mut().zip(&row[band - (i - first)..band]) {
                *target -= l * x;
            }
        }
    }
}

/// Σ a·b in four interleaved partial sums (one running sum is a chain of dependent adds).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    debug_assert_eq!(a.len(), b.len());
    let mut lanes = [0.0; 4];
    let (a4, b4) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = a4.remainder().iter().zip(b4.remainder()).map(|(x, y)| x * y).sum();
    for (x, y) in a4.zip(b4) {
        for lane in 0..4 {
            lanes[lane] += x[lane] * y[lane];
        }
    }
    lanes.iter().sum::<f64>() + tail
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// A random-looking SPD band matrix and the same matrix dense.
    fn example(size: usize, band: usize) -> (SymmetricBand, DMatrix<f64>) {
        let mut sparse = SymmetricBand::zeros(size, band);
        let mut dense = DMatrix::zeros(size, size);
        let mut seed = 12345u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for i in 0..size {
            for j in i.saturating_sub(band)..=i {
                let v = if i == j { 2.0 * band as f64 + 1.0 } else { next() };
                sparse.add(i, j, v);
                dense[(i, j)] = v;
                dense[(j, i)] = v;
            }
        }
        (sparse, dense)
    }

    #[test]
    fn solves_like_a_dense_solver() {
        for (size, band) in [(1usize, 0usize), (7, 3), (40, 5), (30, 29), (25, 40)] {
            let band = band.min(size.saturating_sub(1));
            let (sparse, dense) = example(size, band);
            let rhs: Vec<f64> = (0..size).map(|i| (i as f64 * 0.7).sin()).collect();
            let expected = dense.clone().cholesky().unwrap().solve(&DVector::from_vec(rhs.clone()));
            let mut x = rhs;
            sparse.cholesky().unwrap().solve(&mut x);
            for (a, b) in x.iter().zip(expected.iter()) {
                assert!((a - b).abs() < 1e-12, "{size}×{size}, band {band}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn an_indefinite_matrix_is_an_error() {
        let mut a = SymmetricBand::zeros(2, 1);
        a.add(0, 0, 1.0);
        a.add(1, 0, 2.0);
        a.add(1, 1, 1.0);
        assert!(a.cholesky().is_err());
    }
}
