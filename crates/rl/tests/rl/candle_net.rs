//! The network written with candle-nn (`nn::candle_net`) against the fast path: the same
//! outputs and gradients as `Mlp` on the same weights, and SAC through it learns Pendulum into
//! the band the fast path reaches.

use crate::rel_err;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use uav_isac_rl::agents::sac::{SacConfig, SacNetwork};
use uav_isac_rl::agents::train::{evaluate_returns, train_sac};
use uav_isac_rl::nn::{CandleNet, Mlp, MlpCache, Net, NetCache};
use uav_isac_sim::env::pendulum::Pendulum;
use uav_isac_sim::stats::mean;

#[test]
fn candle_mlp_agrees_with_the_fast_path_forward_and_backward() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for (sizes, batch) in [
        (vec![44, 128, 128, 20], 32),
        (vec![54, 64, 64, 1], 17),
        (vec![3, 8, 1], 1),
    ] {
        let mlp = Mlp::new(&sizes, &mut rng);
        let candle = CandleNet::from_mlp(&mlp);
        let x: Vec<f32> = (0..batch * sizes[0])
            .map(|_| rng.random_range(-1.0..1.0))
            .collect();
        let g_out: Vec<f32> = (0..batch * sizes[sizes.len() - 1])
            .map(|_| rng.random_range(-1.0..1.0))
            .collect();
        let (mut c1, mut c2) = (MlpCache::default(), Default::default());
        Net::forward(&mlp, &x, batch, &mut c1);
        Net::forward(&candle, &x, batch, &mut c2);
        let e = rel_err(NetCache::output(&c2), c1.output());
        assert!(e < 1e-5, "{sizes:?}: forward differs by {e}");
        // Gradients accumulate: start both from the same non-zero buffer.
        let start = vec![0.25f32; mlp.n_params()];
        let (mut gp1, mut gp2) = (start.clone(), start.clone());
        let (mut gi1, mut gi2) = (vec![0.0; x.len()], vec![7.0; x.len()]);
        Net::backward(&mlp, &mut c1, &g_out, Some(&mut gp1), Some(&mut gi1));
        Net::backward(&candle, &mut c2, &g_out, Some(&mut gp2), Some(&mut gi2));
        let e = rel_err(&gp2, &gp1);
        assert!(e < 1e-5, "{sizes:?}: parameter gradients differ by {e}");
        let e = rel_err(&gi2, &gi1);
        assert!(e < 1e-5, "{sizes:?}: input gradients differ by {e}");
        assert_eq!(candle.to_mlp(), mlp, "the buffers convert both ways");
    }
}

#[test]
fn sac_through_candle_learns_pendulum_into_the_fast_paths_band() {
    // The fast path's Pendulum check (tests/integration/agents.rs): [64, 64], lr 1e-3, 8000 steps.
    let cfg = SacConfig {
        hidden: vec![64, 64],
        lr_actor: 1e-3,
        lr_critic: 1e-3,
        lr_temperature: 1e-3,
        network: SacNetwork::CandleMlp,
        ..SacConfig::default()
    };
    let mut env = Pendulum::default();
    let t = train_sac(&mut env, cfg, 8000, 0, &mut |_| {}, None, None).unwrap();
    let mut agent = t.agent;
    let trained =
        mean(&evaluate_returns(&mut env, 10, 1_000_000_000, |o, a| agent.act(o, true, a)).unwrap());
    eprintln!("SAC [64,64] candle-mlp 8k steps: {trained:.1}");
    assert!(
        trained > -400.0,
        "SAC through candle did not learn: mean return {trained}"
    );
}

#[test]
fn candle_mlp_is_refused_in_bf16_naming_the_key() {
    let cfg = SacConfig {
        network: SacNetwork::CandleMlp,
        precision: uav_isac_rl::nn::Precision::Bf16,
        ..SacConfig::default()
    };
    let e = cfg.validate_values().unwrap_err().to_string();
    assert!(e.contains("sac.network") && e.contains("f32"), "{e}");
}
