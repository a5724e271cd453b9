//! Running observation normaliser (spec §2, §9 item 8), baselines `RunningMeanStd` style:
//! running sum, sum of squares and count (count and sumsq start at 1e-2),
//! mean = sum/count, var = max(sumsq/count − mean², 1e-2), normalised obs clipped to ±5.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use super::error::NnError;

/// Constants of the normaliser (spec §2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ObsNormalizerConfig {
    /// Initial count and initial sum of squares (1e-2).
    pub init_count: f64,
    /// Variance floor (1e-2, i.e. std floored at 0.1).
    pub var_floor: f64,
    /// Normalised observations are clipped to ±clip (5).
    pub clip: f64,
}

impl Default for ObsNormalizerConfig {
    fn default() -> Self {
        Self { init_count: 1e-2, var_floor: 1e-2, clip: 5.0 }
    }
}

/// Running mean / std of observations; saved in checkpoints.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObsNormalizer {
    /// Constants.
    pub config: ObsNormalizerConfig,
    sum: Vec<f64>,
    sumsq: Vec<f64>,
    count: f64,
    mean: Vec<f64>,
    std: Vec<f64>,
}

impl ObsNormalizer {
    /// Normaliser for `obs_dim`-dimensional observations with the given constants.
    pub fn new(obs_dim: usize, config: ObsNormalizerConfig) -> Self {
        let mut n = Self {
            config,
            sum: vec![0.0; obs_dim],
            sumsq: vec![config.init_count; obs_dim],
            count: config.init_count,
            mean: vec![0.0; obs_dim],
            std: vec![1.0; obs_dim],
        };
        n.recompute();
        n
    }

    /// Observation dimension.
    pub fn obs_dim(&self) -> usize {
        self.sum.len()
    }

    /// Current running mean.
    pub fn mean(&self) -> &[f64] {
        &self.mean
    }

    /// Current running std (floored at √var_floor).
    pub fn std(&self) -> &[f64] {
        &self.std
    }

    /// Current count (init_count + samples seen).
    pub fn count(&self) -> f64 {
        self.count
    }

    fn recompute(&mut self) {
        for i in 0..self.sum.len() {
            let m = self.sum[i] / self.count;
            let var = (self.sumsq[i] / self.count - m * m).max(self.config.var_floor);
            self.mean[i] = m;
            self.std[i] = var.sqrt();
        }
    }

    /// obs_dim, if `len` is a whole number of rows of it.
    fn check_batch(&self, len: usize) -> Result<usize, NnError> {
        let d = self.obs_dim();
        if d == 0 || !len.is_multiple_of(d) {
            return Err(NnError::ShapeMismatch { what: "normaliser batch length (multiple of obs_dim)", expected: d, got: len });
        }
        Ok(d)
    }

    /// Updates the statistics once with a whole batch, row-major `batch` of B×obs_dim values.
    pub fn update(&mut self, batch: &[f64]) -> Result<(), NnError> {
        let d = self.check_batch(batch.len())?;
        for row in batch.chunks(d) {
            for (i, x) in row.iter().enumerate() {
                self.sum[i] += x;
                self.sumsq[i] += x * x;
            }
        }
        self.count += (batch.len() / d) as f64;
        self.recompute();
        Ok(())
    }

    /// [`ObsNormalizer::update`] with the batch given as rows (each obs_dim values), in order.
    pub fn update_rows<'a>(&mut self, rows: impl IntoIterator<Item = &'a [f64]>) -> Result<(), NnError> {
        let d = self.obs_dim();
        let mut n = 0usize;
        for row in rows {
            if row.len() != d {
                return Err(NnError::ShapeMismatch { what: "normaliser row length", expected: d, got: row.len() });
            }
            for (i, x) in row.iter().enumerate() {
                self.sum[i] += x;
                self.sumsq[i] += x * x;
            }
            n += 1;
        }
        self.count += n as f64;
        self.recompute();
        Ok(())
    }

    /// Writes clip((x − mean)/std, −clip, clip) of one observation into `out`.
    pub fn normalize_into(&self, obs: &[f64], out: &mut [f64]) -> Result<(), NnError> {
        let d = self.obs_dim();
        if obs.len() != d || out.len() != d {
            return Err(NnError::ShapeMismatch {
                what: "normaliser observation length",
                expected: d,
                got: if obs.len() != d { obs.len() } else { out.len() },
            });
        }
        let c = self.config.clip;
        for i in 0..d {
            out[i] = ((obs[i] - self.mean[i]) / self.std[i]).clamp(-c, c);
        }
        Ok(())
    }

    /// Normalises one observation into a new vector.
    pub fn normalize(&self, obs: &[f64]) -> Result<Vec<f64>, NnError> {
        let mut out = vec![0.0; obs.len()];
        self.normalize_into(obs, &mut out)?;
        Ok(out)
    }

    /// Normalises every row of a row-major B×obs_dim batch in place.
    pub fn normalize_batch_in_place(&self, batch: &mut [f64]) -> Result<(), NnError> {
        let d = self.check_batch(batch.len())?;
        let c = self.config.clip;
        for row in batch.chunks_mut(d) {
            for (i, x) in row.iter_mut().enumerate() {
                *x = ((*x - self.mean[i]) / self.std[i]).clamp(-c, c);
            }
        }
        Ok(())
    }

    /// Updates the statistics once with a whole batch given as a B×obs_dim matrix.
    pub fn update_matrix(&mut self, batch: &DMatrix<f64>) -> Result<(), NnError> {
        let d = self.obs_dim();
        if batch.ncols() != d {
            return Err(NnError::ShapeMismatch { what: "normaliser batch columns", expected: d, got: batch.ncols() });
        }
        for (i, col) in batch.column_iter().enumerate() {
            self.sum[i] += col.sum();
            self.sumsq[i] += col.norm_squared();
        }
        self.count += batch.nrows() as f64;
        self.recompute();
        Ok(())
    }

    /// Normalises every row of a B×obs_dim matrix in place.
    pub fn normalize_matrix_in_place(&self, batch: &mut DMatrix<f64>) -> Result<(), NnError> {
        let d = self.obs_dim();
        if batch.ncols() != d {
            return Err(NnError::ShapeMismatch { what: "normaliser batch columns", expected: d, got: batch.ncols() });
        }
        let c = self.config.clip;
        for (i, mut col) in batch.column_iter_mut().enumerate() {
            let (m, s) = (self.mean[i], self.std[i]);
            col.apply(|x| *x = ((*x - m) / s).clamp(-c, c));
        }
        Ok(())
    }
}
