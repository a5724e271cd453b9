//! Inputs, coefficients and statistics of the per-option minibatch loss (spec §6): the
//! training table (one row a sample, every per-sample input of the loss side by side, so that a
//! minibatch is a block of rows and the epoch's shuffle one in-place row permutation), and the
//! float64 `Minibatch` of the tests, which is copied into a table.

use std::ops::Range;
use std::sync::Arc;

use nalgebra::DMatrix;

use super::error::NnError;
use super::float::Float;
use super::gemm::MatRef;

/// One minibatch of one option o (the learner trains per option, spec §7).
#[derive(Debug, Clone, PartialEq)]
pub struct Minibatch {
    /// The option o whose samples these are.
    pub option: usize,
    /// Normalised observations s_t (B×obs_dim).
    pub obs: DMatrix<f64>,
    /// Executed actions a_t (B×act_dim).
    pub actions: DMatrix<f64>,
    /// log π_old(a_t|s_t,o) stored at rollout time (B).
    pub old_log_prob: Vec<f64>,
    /// Standardised advantages A_t (B).
    pub advantages: Vec<f64>,
    /// Critic targets ret_t = A + Q (B).
    pub returns: Vec<f64>,
    /// Normalised next observations s_{t+1} (B×obs_dim), read by the termination loss only.
    pub next_obs: DMatrix<f64>,
    /// Constant weight of β(s_{t+1},o): Q(s',o) − V(s') + dc (OC/DEOC) or −D(s') (TDEOC).
    pub termination_weight: Vec<f64>,
}

/// Which loss terms are computed (all by default; single terms for tests and diagnostics).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LossTerms {
    /// Clipped-surrogate intra-option policy term (with its entropy bonus).
    pub policy: bool,
    /// Critic term.
    pub value: bool,
    /// Policy-over-options term (K ≥ 2 only).
    pub omega: bool,
    /// Termination term (K ≥ 2 only).
    pub termination: bool,
}

impl LossTerms {
    /// All four terms.
    pub const ALL: Self = Self { policy: true, value: true, omega: true, termination: true };
    /// No term.
    pub const NONE: Self = Self { policy: false, value: false, omega: false, termination: false };
}

impl Default for LossTerms {
    fn default() -> Self {
        Self::ALL
    }
}

/// Loss coefficients (spec §6, §8).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LossCoefs {
    /// PPO clip ε (0.2; Humanoid 0.1).
    pub clip_eps: f64,
    /// Intra-option entropy coefficient (0 on locomotion).
    pub ent_coef: f64,
    /// Critic weight (1).
    pub vf_coef: f64,
    /// Entropy coefficient c_Ω of π_Ω (0.1).
    pub omega_ent_coef: f64,
    /// Terms to include.
    pub terms: LossTerms,
}

impl Default for LossCoefs {
    fn default() -> Self {
        Self { clip_eps: 0.2, ent_coef: 0.0, vf_coef: 1.0, omega_ent_coef: 0.1, terms: LossTerms::ALL }
    }
}

/// Values of the loss terms and PPO diagnostics for one minibatch (terms not computed are 0).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LossStats {
    /// Sum of the computed terms (the quantity whose gradient is returned).
    pub total: f64,
    /// −mean(min(ρA, clip(ρ)A)) − ent_coef·mean(entropy).
    pub policy_loss: f64,
    /// vf_coef·mean((Q(s,o) − ret)²).
    pub value_loss: f64,
    /// −mean(log π_Ω(o|s)·A) − c_Ω·mean(H(π_Ω(·|s))).
    pub omega_loss: f64,
    /// mean(β(s',o)·termination_weight).
    pub termination_loss: f64,
    /// Mean entropy of π(·|s,o).
    pub entropy: f64,
    /// Mean entropy of π_Ω(·|s).
    pub omega_entropy: f64,
    /// mean(old_logp − new_logp) (baselines/SB3 estimator).
    pub approx_kl: f64,
    /// Share of samples with |ρ − 1| > ε.
    pub clip_fraction: f64,
}

/// Column positions of a [`SampleTable`]: s_t, s_{t+1}, a_t, then one column each for
/// log π_old, A, ret, the termination weight and the terminal flag (1 = s_{t+1} terminal).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TableLayout {
    /// Observation width.
    pub obs_dim: usize,
    /// Action width.
    pub act_dim: usize,
}

impl TableLayout {
    /// First column of s_t.
    pub const OBS: usize = 0;
    /// First column of s_{t+1}.
    pub fn next_obs(&self) -> usize {
        self.obs_dim
    }
    /// First column of a_t.
    pub fn action(&self) -> usize {
        2 * self.obs_dim
    }
    /// Column of log π_old(a_t|s_t,o).
    pub fn old_log_prob(&self) -> usize {
        2 * self.obs_dim + self.act_dim
    }
    /// Column of the standardised advantage A_t.
    pub fn advantage(&self) -> usize {
        self.old_log_prob() + 1
    }
    /// Column of the critic target ret_t.
    pub fn ret(&self) -> usize {
        self.old_log_prob() + 2
    }
    /// Column of the constant termination weight (used when the weights are not computed from
    /// the current values).
    pub fn termination_weight(&self) -> usize {
        self.old_log_prob() + 3
    }
    /// Column of the terminal flag of s_{t+1} (1 or 0).
    pub fn terminal(&self) -> usize {
        self.old_log_prob() + 4
    }
    /// Values per row.
    pub fn width(&self) -> usize {
        self.old_log_prob() + 5
    }
}

/// The u8 frames s_t and s_{t+1} of one row of a pixel table (shared with the rollout).
pub type FramePair = (Arc<[u8]>, Arc<[u8]>);

/// One option's training samples as a row-major table of `T` (see [`TableLayout`]); a pixel
/// table ([`SampleTable::new_pixels`]) has no observation columns and keeps each row's frames
/// beside it instead, stored as u8 and permuted with the rows.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleTable<T> {
    layout: TableLayout,
    rows: usize,
    data: Vec<T>,
    pixels: bool,
    frames: Vec<FramePair>,
    spare_frames: Vec<FramePair>,
}

impl<T: Float> SampleTable<T> {
    /// An empty table.
    pub fn new(layout: TableLayout) -> Self {
        Self { layout, rows: 0, data: Vec::new(), pixels: false, frames: Vec::new(), spare_frames: Vec::new() }
    }

    /// An empty pixel table: `layout.obs_dim` must be 0; frames are set per row.
    pub fn new_pixels(layout: TableLayout) -> Self {
        Self { pixels: true, ..Self::new(layout) }
    }

    /// True for a pixel table.
    pub fn is_pixels(&self) -> bool {
        self.pixels
    }

    /// Sets row i's frames s_t and s_{t+1} (pixel tables).
    pub fn set_frames(&mut self, i: usize, obs: Arc<[u8]>, next_obs: Arc<[u8]>) {
        self.frames[i] = (obs, next_obs);
    }

    /// The frames of rows `rows` (pixel tables; empty otherwise).
    pub fn frames(&self, rows: Range<usize>) -> &[FramePair] {
        self.frames.get(rows).unwrap_or(&[])
    }

    /// Its columns.
    pub fn layout(&self) -> TableLayout {
        self.layout
    }

    /// Number of samples.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Sets the number of rows (new rows are zero; the allocation is kept when shrinking).
    pub fn resize(&mut self, rows: usize) {
        self.rows = rows;
        self.data.resize(rows * self.layout.width(), T::ZERO);
        if self.pixels {
            let empty: Arc<[u8]> = Arc::from(Vec::new());
            self.frames.resize(rows, (empty.clone(), empty));
        }
    }

    /// Row i, mutable.
    pub fn row_mut(&mut self, i: usize) -> &mut [T] {
        let w = self.layout.width();
        &mut self.data[i * w..(i + 1) * w]
    }

    /// Value at row i, column c.
    pub fn get(&self, i: usize, c: usize) -> T {
        self.data[i * self.layout.width() + c]
    }

    /// Sets the value at row i, column c.
    pub fn set(&mut self, i: usize, c: usize, v: T) {
        let w = self.layout.width();
        self.data[i * w + c] = v;
    }

    /// Rows `rows`, columns `first..first + cols` as a view (row stride = table width).
    pub fn block(&self, rows: Range<usize>, first: usize, cols: usize) -> MatRef<'_, T> {
        let w = self.layout.width();
        let n = rows.len();
        let start = rows.start * w + first;
        let end = if n == 0 { start } else { start + (n - 1) * w + cols };
        MatRef::row_major(&self.data[start..end], n, cols, w)
    }

    /// Reorders the rows in place: new row i = old row `perm[i]` (a permutation of 0..rows),
    /// following its cycles with one spare row (`spare` and `seen` are reused buffers).
    pub fn permute_rows(&mut self, perm: &[usize], spare: &mut Vec<T>, seen: &mut Vec<bool>) -> Result<(), NnError> {
        if perm.len() != self.rows {
            return Err(NnError::ShapeMismatch { what: "permutation length", expected: self.rows, got: perm.len() });
        }
        let w = self.layout.width();
        seen.clear();
        seen.resize(self.rows, false);
        spare.resize(w, T::ZERO);
        for start in 0..self.rows {
            if seen[start] {
                continue;
            }
            spare.copy_from_slice(&self.data[start * w..(start + 1) * w]);
            let mut j = start;
            loop {
                seen[j] = true;
                let k = perm[j];
                if k >= self.rows || (seen[k] && k != start) {
                    return Err(NnError::ShapeMismatch { what: "permutation entry (not a permutation)", expected: self.rows, got: k });
                }
                if k == start {
                    self.data[j * w..(j + 1) * w].copy_from_slice(spare);
                    break;
                }
                self.data.copy_within(k * w..(k + 1) * w, j * w);
                j = k;
            }
        }
        if self.pixels {
            self.spare_frames.clear();
            self.spare_frames.extend(perm.iter().map(|&k| self.frames[k].clone()));
            std::mem::swap(&mut self.frames, &mut self.spare_frames);
        }
        Ok(())
    }
}

impl Minibatch {
    /// The minibatch as a training table of `T` (rows in order, termination weights in their
    /// column); shapes are checked by the loss.
    pub fn to_table<T: Float>(&self, obs_dim: usize, act_dim: usize) -> SampleTable<T> {
        let layout = TableLayout { obs_dim, act_dim };
        let mut t = SampleTable::new(layout);
        let b = self.obs.nrows();
        t.resize(b);
        let get = |m: &DMatrix<f64>, i: usize, j: usize| if i < m.nrows() && j < m.ncols() { m[(i, j)] } else { 0.0 };
        let at = |v: &[f64], i: usize| v.get(i).copied().unwrap_or(0.0);
        for i in 0..b {
            let row = t.row_mut(i);
            for j in 0..obs_dim {
                row[j] = T::of_f64(get(&self.obs, i, j));
                row[obs_dim + j] = T::of_f64(get(&self.next_obs, i, j));
            }
            for j in 0..act_dim {
                row[2 * obs_dim + j] = T::of_f64(get(&self.actions, i, j));
            }
            let c = layout.old_log_prob();
            row[c] = T::of_f64(at(&self.old_log_prob, i));
            row[c + 1] = T::of_f64(at(&self.advantages, i));
            row[c + 2] = T::of_f64(at(&self.returns, i));
            row[c + 3] = T::of_f64(at(&self.termination_weight, i));
        }
        t
    }
}

/// Where the termination weights of a minibatch come from.
pub enum TerminationWeights<'a> {
    /// The table's termination-weight column (TDEOC's −D(s'), tests).
    Column,
    /// From the current weights (OC, DEOC): `f(table row, Q(s',o), V(s'))`, a constant for the
    /// gradient (spec §6).
    FromValues(&'a dyn Fn(usize, f64, f64) -> f64),
}

/// A minibatch of one option o: a block of rows of a training table.
pub struct MinibatchRows<'a, T> {
    /// The option o whose samples these are.
    pub option: usize,
    /// The table.
    pub table: &'a SampleTable<T>,
    /// Its rows in the minibatch.
    pub rows: Range<usize>,
    /// Where the termination weights come from.
    pub termination: TerminationWeights<'a>,
}
