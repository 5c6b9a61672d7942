//! The hand-written backward passes against candle's autograd on random inputs and weights
//! (relative error ≤ 1e-4 on every gradient; bf16 products within bf16's rounding). The
//! reference network is built from `candle_nn::Linear` in PyTorch's weight layout (out × in, as
//! our safetensors files store it), so our layers are checked against the library's, not
//! against a second hand-built copy.

use crate::rel_err;
use candle_core::{Device, Tensor, Var};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use uav_isac_rl::agents::squashed_gaussian;
use uav_isac_rl::nn::{Mlp, MlpCache, Precision};

/// The gradient of `v` in `grads`, flattened.
fn grad_of(grads: &candle_core::backprop::GradStore, v: &Var) -> Vec<f32> {
    let g = grads
        .get(v.as_tensor())
        .expect("a gradient for every variable");
    g.flatten_all().unwrap().to_vec1().unwrap()
}

fn random(rng: &mut ChaCha8Rng, n: usize, scale: f32) -> Vec<f32> {
    (0..n).map(|_| rng.random_range(-scale..scale)).collect()
}

/// candle_nn reference of Mlp::forward: Linear layers (y = x Wᵀ + b with W out × in), ReLU
/// between them.
fn candle_mlp(mlp: &Mlp, x: &Tensor, vars: &[(Var, Var)]) -> Tensor {
    use candle_nn::Module;
    let mut h = x.clone();
    for (l, (w, b)) in vars.iter().enumerate() {
        let layer = candle_nn::Linear::new(w.as_tensor().clone(), Some(b.as_tensor().clone()));
        h = layer.forward(&h).unwrap();
        if l + 1 < mlp.n_layers() {
            h = candle_nn::Activation::Relu.forward(&h).unwrap();
        }
    }
    h
}

#[test]
fn mlp_backward_matches_candle_autograd() {
    check_against_candle(Precision::F32, 17, 1e-5, 1e-4);
}

/// bf16 operands (8 significant bits) with f32 sums: each product's relative error is of the
/// order of 2⁻⁹ (the products themselves are checked to f32 accuracy on rounded operands in
/// `nn::amx`'s tests). Below the top layer the gradient error is dominated by ReLU units whose
/// pre-activation lies within bf16 rounding of 0 and so switch on or off: measured 4–6 % at
/// [256, 256] with a batch of 256 (0.3 % for the outputs and the top layer's gradients).
#[test]
fn bf16_backward_matches_candle_autograd_within_bf16_rounding() {
    if let Err(why) = Precision::Bf16.check() {
        eprintln!("skipped: {why}");
        return;
    }
    check_against_candle(Precision::Bf16, 256, 1e-2, 1e-1);
}

/// Our forward and backward at `precision` against candle's f32 autograd on the same weights;
/// relative errors at most `tol_forward` (outputs) and `tol_grad` (every gradient).
fn check_against_candle(precision: Precision, batch: usize, tol_forward: f32, tol_grad: f32) {
    let dev = Device::Cpu;
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    // Shapes of every network in both agents at the ISAC dimensions (K = 6: obs 44, act 10).
    for sizes in [
        vec![44, 256, 256, 20],
        vec![54, 256, 256, 1],
        vec![44, 64, 64, 10],
        vec![44, 64, 64, 1],
        vec![3, 32, 1],
    ] {
        let mlp = Mlp::new(&sizes, &mut rng).with_precision(precision);
        let x = random(&mut rng, batch * sizes[0], 1.0);
        let g_out = random(&mut rng, batch * sizes[sizes.len() - 1], 1.0);
        let mut cache = MlpCache::default();
        mlp.forward(&x, batch, &mut cache);
        let mut g_params = vec![0.0; mlp.n_params()];
        let mut g_in = vec![0.0; x.len()];
        mlp.backward(&mut cache, &g_out, Some(&mut g_params), Some(&mut g_in));

        let xv = Var::from_slice(&x, (batch, sizes[0]), &dev).unwrap();
        let vars: Vec<(Var, Var)> = (0..mlp.n_layers())
            .map(|l| {
                let (w, b) = mlp.layer_ranges(l);
                // Our weight is in × out row-major; candle_nn's Linear takes out × in.
                let w_in_out =
                    Tensor::from_slice(&mlp.params[w], (sizes[l], sizes[l + 1]), &dev).unwrap();
                (
                    Var::from_tensor(&w_in_out.t().unwrap().contiguous().unwrap()).unwrap(),
                    Var::from_slice(&mlp.params[b], sizes[l + 1], &dev).unwrap(),
                )
            })
            .collect();
        let out = candle_mlp(&mlp, xv.as_tensor(), &vars);
        let ours: Vec<f32> = cache.output().to_vec();
        let theirs: Vec<f32> = out.flatten_all().unwrap().to_vec1().unwrap();
        assert!(
            rel_err(&ours, &theirs) < tol_forward,
            "{precision}: forward differs for {sizes:?}: {}",
            rel_err(&ours, &theirs)
        );
        let g = Tensor::from_slice(&g_out, out.dims(), &dev).unwrap();
        let loss = (out * g).unwrap().sum_all().unwrap();
        let grads = loss.backward().unwrap();
        for (l, (w, b)) in vars.iter().enumerate() {
            let (wr, br) = mlp.layer_ranges(l);
            let gw: Vec<f32> = grads
                .get(w.as_tensor())
                .unwrap()
                .t()
                .unwrap()
                .contiguous()
                .unwrap()
                .flatten_all()
                .unwrap()
                .to_vec1()
                .unwrap();
            let gb: Vec<f32> = grads.get(b.as_tensor()).unwrap().to_vec1().unwrap();
            let (ew, eb) = (rel_err(&g_params[wr], &gw), rel_err(&g_params[br], &gb));
            assert!(
                ew < tol_grad,
                "{precision}: {sizes:?} layer {l} weight gradient: {ew}"
            );
            assert!(
                eb < tol_grad,
                "{precision}: {sizes:?} layer {l} bias gradient: {eb}"
            );
        }
        let gx: Vec<f32> = grad_of(&grads, &xv);
        assert!(
            rel_err(&g_in, &gx) < tol_grad,
            "{precision}: {sizes:?} input gradient: {}",
            rel_err(&g_in, &gx)
        );
    }
}

#[test]
fn squashed_gaussian_backward_matches_candle_autograd() {
    // L = Σ a ⊙ G_a + Σ log π ⊙ G_lp as a function of the head [μ, log σ].
    let dev = Device::Cpu;
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let (batch, a) = (9, 5);
    let mut head = random(&mut rng, batch * 2 * a, 1.0);
    for b in 0..batch {
        for j in 0..a {
            head[b * 2 * a + a + j] = rng.random_range(-1.5..0.5); // inside the clamp; |u| ≲ 3.5 keeps f32 tanh away from saturation
        }
    }
    let noise = random(&mut rng, batch * a, 1.5);
    let g_a = random(&mut rng, batch * a, 1.0);
    let g_lp = random(&mut rng, batch, 1.0);
    let bounds = (-20.0, 2.0);
    let mut action = vec![0.0; batch * a];
    let mut log_pi = vec![0.0; batch];
    squashed_gaussian::sample(&head, a, bounds, &noise, &mut action, &mut log_pi);
    let mut d_head = vec![0.0; head.len()];
    squashed_gaussian::backward(&head, a, bounds, &noise, &action, &g_a, &g_lp, &mut d_head);

    let hv = Var::from_slice(&head, (batch, 2 * a), &dev).unwrap();
    let mu = hv.as_tensor().narrow(1, 0, a).unwrap();
    let ls = hv.as_tensor().narrow(1, a, a).unwrap();
    let eps = Tensor::from_slice(&noise, (batch, a), &dev).unwrap();
    let u = (mu + (ls.exp().unwrap() * &eps).unwrap()).unwrap();
    let act = u.tanh().unwrap();
    let corr = ((act.sqr().unwrap().affine(-1.0, 1.0 + 1e-6)).unwrap().log()).unwrap();
    let lp_terms =
        ((eps.sqr().unwrap().affine(-0.5, -0.918_938_5).unwrap() - ls).unwrap() - corr).unwrap();
    let lp = lp_terms.sum(1).unwrap();
    let ours_lp: Vec<f32> = lp.to_vec1().unwrap();
    assert!(
        rel_err(&log_pi, &ours_lp) < 1e-5,
        "log π differs: {}",
        rel_err(&log_pi, &ours_lp)
    );
    let loss = ((act * Tensor::from_slice(&g_a, (batch, a), &dev).unwrap())
        .unwrap()
        .sum_all()
        .unwrap()
        + (lp * Tensor::from_slice(&g_lp, batch, &dev).unwrap())
            .unwrap()
            .sum_all()
            .unwrap())
    .unwrap();
    let grads = loss.backward().unwrap();
    let gh: Vec<f32> = grad_of(&grads, &hv);
    assert!(
        rel_err(&d_head, &gh) < 1e-4,
        "head gradient: {}",
        rel_err(&d_head, &gh)
    );
}

/// bf16 against our own f32 path on the same weights and inputs, at the agents' [256, 256]
/// shapes and a batch of 256 (tolerances as against candle).
#[test]
fn bf16_backward_matches_the_f32_path() {
    if let Err(why) = Precision::Bf16.check() {
        eprintln!("skipped: {why}");
        return;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for sizes in [vec![44, 256, 256, 20], vec![54, 256, 256, 1]] {
        let f32_net = Mlp::new(&sizes, &mut rng);
        let bf16_net = f32_net.clone().with_precision(Precision::Bf16);
        let batch = 256;
        let x = random(&mut rng, batch * sizes[0], 1.0);
        let g_out = random(&mut rng, batch * sizes[sizes.len() - 1], 1.0);
        let run = |net: &Mlp| {
            let mut cache = MlpCache::default();
            net.forward(&x, batch, &mut cache);
            let out = cache.output().to_vec();
            let (mut g_params, mut g_in) = (vec![0.0; net.n_params()], vec![0.0; x.len()]);
            net.backward(&mut cache, &g_out, Some(&mut g_params), Some(&mut g_in));
            (out, g_params, g_in)
        };
        let ((o32, p32, i32), (o16, p16, i16)) = (run(&f32_net), run(&bf16_net));
        assert!(rel_err(&o16, &o32) < 1e-2, "{sizes:?} outputs");
        assert!(rel_err(&p16, &p32) < 1e-1, "{sizes:?} parameter gradients");
        assert!(rel_err(&i16, &i32) < 1e-1, "{sizes:?} input gradients");
        assert_ne!(p16, p32, "{sizes:?}: the bf16 path was not taken");
    }
}

/// Our weights of `mlp` as candle variables in candle_nn's layout (out × in).
fn mlp_vars(mlp: &Mlp, dev: &Device) -> Vec<(Var, Var)> {
    (0..mlp.n_layers())
        .map(|l| {
            let (w, b) = mlp.layer_ranges(l);
            let (i, o) = (mlp.sizes[l], mlp.sizes[l + 1]);
            let w_in_out = Tensor::from_slice(&mlp.params[w], (i, o), dev).unwrap();
            (
                Var::from_tensor(&w_in_out.t().unwrap().contiguous().unwrap()).unwrap(),
                Var::from_slice(&mlp.params[b], o, dev).unwrap(),
            )
        })
        .collect()
}

/// The gradient of an MLP's variables in our flat layout (weights in × out, then biases).
fn mlp_grads(grads: &candle_core::backprop::GradStore, vars: &[(Var, Var)]) -> Vec<f32> {
    let mut out = Vec::new();
    for (w, b) in vars {
        let gw = grads
            .get(w.as_tensor())
            .unwrap()
            .t()
            .unwrap()
            .contiguous()
            .unwrap();
        out.extend(gw.flatten_all().unwrap().to_vec1::<f32>().unwrap());
        out.extend(grads.get(b.as_tensor()).unwrap().to_vec1::<f32>().unwrap());
    }
    out
}

/// R-SAC's set network (encoder per row, mean and max pools, head, row head) against candle's
/// autograd: outputs, every parameter gradient and the input gradient, at the critic's shape
/// (extra inputs and per-row extras) and the actor's (two groups of global and per-row
/// outputs). Every row present, so candle's plain mean and max are the reference.
#[test]
fn set_net_backward_matches_candle_autograd() {
    check_set_net(Precision::F32, 1e-5, 1e-4);
}

/// The set network with bf16 products on AMX, within bf16's rounding (as the MLP's).
#[test]
fn bf16_set_net_backward_matches_candle_autograd_within_bf16_rounding() {
    if let Err(why) = Precision::Bf16.check() {
        eprintln!("skipped: {why}");
        return;
    }
    check_set_net(Precision::Bf16, 1e-2, 1e-1);
}

fn check_set_net(precision: Precision, tol_forward: f32, tol_grad: f32) {
    use uav_isac_rl::nn::{Net, NetCache, SetNet, SetNetCache, SetShape};
    let dev = Device::Cpu;
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let (batch, k) = (13, 7);
    let base = SetShape {
        global_dim: 19,
        row_dim: 10,
        extra_dim: 3,
        row_extra_dim: 1,
        groups: 1,
        global_out: 1,
        row_out: 0,
    };
    let actor = SetShape {
        extra_dim: 0,
        row_extra_dim: 0,
        groups: 2,
        global_out: 3,
        row_out: 1,
        ..base
    };
    for (shape, hidden, embed) in [(base, vec![64], 32), (actor, vec![24, 16], 8)] {
        let net = SetNet::new(shape, &hidden, embed, &mut rng).with_precision(precision);
        let (g, f, x, xr) = (
            shape.global_dim,
            shape.row_dim,
            shape.extra_dim,
            shape.row_extra_dim,
        );
        let width = g + k * (f + xr) + x;
        let mut xs = random(&mut rng, batch * width, 1.0);
        for b in 0..batch {
            for r in 0..k {
                xs[b * width + g + r * f] = 1.0;
            }
        }
        let out_dim = net.output_dim(k);
        let g_out = random(&mut rng, batch * out_dim, 1.0);
        let mut cache = SetNetCache::default();
        Net::forward(&net, &xs, batch, &mut cache);
        let mut g_params = vec![0.0; net.n_params()];
        let mut g_in = vec![0.0; xs.len()];
        Net::backward(
            &net,
            &mut cache,
            &g_out,
            Some(&mut g_params),
            Some(&mut g_in),
        );

        let parts = net.parts();
        let vars: Vec<Vec<(Var, Var)>> = parts.iter().map(|(_, m)| mlp_vars(m, &dev)).collect();
        let xv = Var::from_slice(&xs, (batch, width), &dev).unwrap();
        let xt = xv.as_tensor();
        let rows = xt
            .narrow(1, g, k * f)
            .unwrap()
            .reshape((batch, k, f))
            .unwrap();
        let rows = if xr > 0 {
            let re = xt
                .narrow(1, g + k * f + x, k * xr)
                .unwrap()
                .reshape((batch, k, xr))
                .unwrap();
            Tensor::cat(&[rows, re], 2).unwrap()
        } else {
            rows
        };
        let rows = rows.reshape((batch * k, f + xr)).unwrap();
        let emb = candle_mlp(&parts[0].1, &rows, &vars[0]);
        let emb3 = emb.reshape((batch, k, embed)).unwrap();
        let mut inputs = vec![xt.narrow(1, 0, g).unwrap()];
        if x > 0 {
            inputs.push(xt.narrow(1, g + k * f, x).unwrap());
        }
        inputs.push(emb3.mean(1).unwrap());
        inputs.push(emb3.max(1).unwrap());
        let head_out = candle_mlp(&parts[1].1, &Tensor::cat(&inputs, 1).unwrap(), &vars[1]);
        let (groups, og, or) = (shape.groups, shape.global_out, shape.row_out);
        let out = if or == 0 {
            head_out
        } else {
            let ctx = head_out.narrow(1, groups * og, embed).unwrap();
            let ctx_rows = ctx
                .unsqueeze(1)
                .unwrap()
                .broadcast_as((batch, k, embed))
                .unwrap()
                .reshape((batch * k, embed))
                .unwrap();
            let row_in = Tensor::cat(&[emb, ctx_rows], 1).unwrap();
            let row_out = candle_mlp(&parts[2].1, &row_in, &vars[2])
                .reshape((batch, k, groups * or))
                .unwrap();
            let mut cols = Vec::new();
            for q in 0..groups {
                cols.push(head_out.narrow(1, q * og, og).unwrap());
                let r = row_out
                    .narrow(2, q * or, or)
                    .unwrap()
                    .reshape((batch, k * or))
                    .unwrap();
                cols.push(r);
            }
            Tensor::cat(&cols, 1).unwrap()
        };
        let theirs: Vec<f32> = out.flatten_all().unwrap().to_vec1().unwrap();
        let e = rel_err(cache.output(), &theirs);
        assert!(e < tol_forward, "{precision}: set net forward: {e}");
        let gt = Tensor::from_slice(&g_out, out.dims(), &dev).unwrap();
        let grads = (out * gt).unwrap().sum_all().unwrap().backward().unwrap();
        let theirs: Vec<f32> = vars.iter().flat_map(|v| mlp_grads(&grads, v)).collect();
        let e_params = rel_err(&g_params, &theirs);
        let e_in = rel_err(&g_in, &grad_of(&grads, &xv));
        assert!(
            e_params < tol_grad,
            "{precision}: parameter gradient: {e_params}"
        );
        assert!(e_in < tol_grad, "{precision}: input gradient: {e_in}");
        for (i, (name, m)) in parts.iter().enumerate() {
            let start: usize = parts[..i].iter().map(|(_, p)| p.n_params()).sum();
            let e = rel_err(
                &g_params[start..start + m.n_params()],
                &mlp_grads(&grads, &vars[i]),
            );
            assert!(e < tol_grad, "{precision}: {name} gradient: {e}");
        }
    }
}
