//! Optimisers over flat parameter buffers, updated in place, and global gradient-norm clipping.
//! Adam follows PyTorch's `torch.optim.Adam` (bias-corrected, no weight decay); RMSprop follows
//! `torch.optim.RMSprop` with ε added outside the square root, as Stable-Baselines3's A2C uses.

/// Adam (Kingma & Ba) with PyTorch's defaults β = (0.9, 0.999), ε = 1e-8, no weight decay.
#[derive(Debug, Clone, PartialEq)]
pub struct Adam {
    /// Learning rate.
    pub lr: f32,
    /// β₁, decay of the first moment.
    pub beta1: f32,
    /// β₂, decay of the second moment.
    pub beta2: f32,
    /// ε of the denominator.
    pub eps: f32,
    /// First-moment estimate per parameter.
    pub m: Vec<f32>,
    /// Second-moment estimate per parameter.
    pub v: Vec<f32>,
    /// Steps taken.
    pub t: u64,
}

impl Adam {
    /// Adam for `n_params` parameters at learning rate `lr`.
    pub fn new(n_params: usize, lr: f32) -> Self {
        Adam {
            lr,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
            m: vec![0.0; n_params],
            v: vec![0.0; n_params],
            t: 0,
        }
    }

    /// One step θ ← θ − lr · m̂ / (√v̂ + ε).
    pub fn step(&mut self, params: &mut [f32], grads: &[f32]) {
        assert_eq!(params.len(), self.m.len());
        self.t += 1;
        let bc1 = 1.0 - (self.beta1 as f64).powi(self.t as i32);
        let bc2 = 1.0 - (self.beta2 as f64).powi(self.t as i32);
        let step = (self.lr as f64 / bc1) as f32;
        let bc2_sqrt = bc2.sqrt() as f32;
        super::kernels::adam_update(
            params,
            grads,
            &mut self.m,
            &mut self.v,
            [self.beta1, self.beta2, self.eps, step, bc2_sqrt],
        );
    }
}

/// RMSprop: v ← α v + (1 − α) g², θ ← θ − lr g / (√v + ε).
#[derive(Debug, Clone, PartialEq)]
pub struct RmsProp {
    /// Learning rate.
    pub lr: f32,
    /// α, decay of the squared-gradient average.
    pub alpha: f32,
    /// ε of the denominator.
    pub eps: f32,
    /// Squared-gradient average per parameter.
    pub v: Vec<f32>,
}

impl RmsProp {
    /// RMSprop for `n_params` parameters.
    pub fn new(n_params: usize, lr: f32, alpha: f32, eps: f32) -> Self {
        RmsProp {
            lr,
            alpha,
            eps,
            v: vec![0.0; n_params],
        }
    }

    /// One step of `params` along `grads`.
    pub fn step(&mut self, params: &mut [f32], grads: &[f32]) {
        assert_eq!(params.len(), self.v.len());
        super::kernels::rmsprop_update(params, grads, &mut self.v, [self.alpha, self.lr, self.eps]);
    }
}

/// Global gradient-norm clipping over several buffers (PyTorch's `clip_grad_norm_`).
pub struct GradClip;

impl GradClip {
    /// Scales every gradient so the global L2 norm is at most `max_norm`; returns the norm
    /// before clipping.
    pub fn clip(grads: &mut [&mut [f32]], max_norm: f32) -> f32 {
        let norm = grads
            .iter()
            .map(|g| g.iter().map(|x| (*x as f64) * (*x as f64)).sum::<f64>())
            .sum::<f64>()
            .sqrt() as f32;
        let scale = max_norm / (norm + 1e-6);
        if scale < 1.0 {
            for g in grads.iter_mut() {
                g.iter_mut().for_each(|x| *x *= scale);
            }
        }
        norm
    }
}
