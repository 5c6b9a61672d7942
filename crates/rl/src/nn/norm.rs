//! Running normalisation of observations and rewards (the A2C recipe): per-feature mean and
//! variance by parallel Welford, and the clipped standardisation (x − μ)/√(σ² + ε) that both the
//! training loop and a saved policy apply. One definition, so training and inference agree.

/// ε under the square root: keeps the scale finite for a feature that has not varied yet.
pub const EPS: f64 = 1e-8;
/// Standardised values are clipped to ±CLIP.
pub const CLIP: f64 = 10.0;

/// Running mean and variance (parallel Welford), per feature.
#[derive(Debug, Clone, PartialEq)]
pub struct RunningNorm {
    /// Mean per feature.
    pub mean: Vec<f64>,
    /// Variance per feature.
    pub var: Vec<f64>,
    /// Samples seen (with the initial ε).
    pub count: f64,
}

impl RunningNorm {
    /// Statistics of `dim` features before any sample.
    pub fn new(dim: usize) -> Self {
        RunningNorm {
            mean: vec![0.0; dim],
            var: vec![1.0; dim],
            count: 1e-4,
        }
    }

    /// Folds in `batch` rows of `x` (batch × dim).
    pub fn update(&mut self, x: &[f32], batch: usize) {
        let dim = self.mean.len();
        let n = batch as f64;
        for j in 0..dim {
            let col = (0..batch).map(|b| x[b * dim + j] as f64);
            let m = col.clone().sum::<f64>() / n;
            let v = col.map(|c| (c - m) * (c - m)).sum::<f64>() / n;
            let delta = m - self.mean[j];
            let total = self.count + n;
            self.mean[j] += delta * n / total;
            let m2 = self.var[j] * self.count + v * n + delta * delta * self.count * n / total;
            self.var[j] = m2 / total;
        }
        self.count += n;
    }

    /// √(σ² + ε) per feature.
    pub fn std(&self) -> Vec<f64> {
        self.var.iter().map(|v| (v + EPS).sqrt()).collect()
    }

    /// (x − μ)/√(σ² + ε), clipped to ±CLIP, for rows of x.
    pub fn apply(&self, x: &[f32], out: &mut [f32]) {
        let dim = self.mean.len();
        for (i, (o, v)) in out.iter_mut().zip(x).enumerate() {
            let j = i % dim;
            *o = (((*v as f64) - self.mean[j]) / (self.var[j] + EPS).sqrt()).clamp(-CLIP, CLIP)
                as f32;
        }
    }

    /// x/√(σ² + ε) of feature `j`, clipped to ±CLIP: scaling without centring (rewards).
    pub fn scale(&self, x: f32, j: usize) -> f32 {
        (x as f64 / (self.var[j] + EPS).sqrt()).clamp(-CLIP, CLIP) as f32
    }

    /// The statistics as a saved policy keeps them: mean and √(σ² + ε) in f32.
    pub fn frozen(&self) -> FrozenNorm {
        let f = |v: &[f64]| v.iter().map(|&x| x as f32).collect::<Vec<f32>>();
        FrozenNorm {
            mean: f(&self.mean),
            std: f(&self.std()),
        }
    }
}

/// Fixed standardisation of a trained policy's observations.
#[derive(Debug, Clone, PartialEq)]
pub struct FrozenNorm {
    /// Mean per feature.
    pub mean: Vec<f32>,
    /// Standard deviation per feature.
    pub std: Vec<f32>,
}

impl FrozenNorm {
    /// (x − μ)/s, clipped to ±CLIP.
    pub fn apply(&self, x: &[f32], out: &mut [f32]) {
        let clip = CLIP as f32;
        for (((n, o), m), s) in out.iter_mut().zip(x).zip(&self.mean).zip(&self.std) {
            *n = ((o - m) / s).clamp(-clip, clip);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Two batches folded in must give the pooled moments of all five rows (as numpy's
    // x.mean(0), x.var(0) of np.r_[x1, x2]), up to the 1e-4 prior count:
    //   x1 = [[1, 10], [3, 14]]; x2 = [[5, 6], [7, 2], [9, 8]]
    //   mean = [5, 8]; var = [(16+4+0+4+16)/5, (4+36+4+36+0)/5] = [8, 16].
    #[test]
    fn welford_batches_match_the_pooled_moments() {
        let mut n = RunningNorm::new(2);
        n.update(&[1.0, 10.0, 3.0, 14.0], 2);
        n.update(&[5.0, 6.0, 7.0, 2.0, 9.0, 8.0], 3);
        assert!((n.mean[0] - 5.0).abs() < 1e-3 && (n.mean[1] - 8.0).abs() < 1e-3);
        assert!(
            (n.var[0] - 8.0).abs() < 1e-3 && (n.var[1] - 16.0).abs() < 1e-3,
            "{:?}",
            n.var
        );
        let mut out = [0.0; 2];
        n.apply(&[9.0, 0.0], &mut out);
        assert!((out[0] - 4.0 / 8f32.sqrt()).abs() < 1e-3 && (out[1] + 2.0).abs() < 1e-3);
        let f = n.frozen();
        let mut out2 = [0.0; 2];
        f.apply(&[9.0, 0.0], &mut out2);
        assert!((out[0] - out2[0]).abs() < 1e-5 && (out[1] - out2[1]).abs() < 1e-5);
        n.apply(&[1e6, 0.0], &mut out);
        assert_eq!(out[0], 10.0);
        assert_eq!(n.scale(-1e9, 1), -10.0);
    }
}
