//! Section III-C: scheduling, power shares and RZF.

use nalgebra::DMatrix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use uav_isac_sim::beamforming::power::{power_shares, schedule};
use uav_isac_sim::beamforming::rzf::{rzf_alpha, RzfWorkspace};
use uav_isac_sim::physics::geometry::{inner, steering_from_direction_cosines};
use uav_isac_sim::physics::C64;

#[test]
fn scheduling_threshold_and_argmax_fallback() {
    let mut s = [false; 4];
    assert_eq!(schedule(&[0.5, -1.0, 2.0, 0.0], 0.0, &mut s), 3);
    assert_eq!(s, [true, false, true, true]);
    // Nobody above τ: the largest logit (index 2) is scheduled alone.
    assert_eq!(schedule(&[0.5, -1.0, 2.0, 0.0], 5.0, &mut s), 1);
    assert_eq!(s, [false, false, true, false]);
}

#[test]
fn power_shares_sum_to_one_and_follow_softmax() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..1000 {
        let k = rng.random_range(1..16);
        let logits: Vec<f64> = (0..k).map(|_| rng.random_range(-400.0..400.0)).collect();
        let tau = rng.random_range(-400.0..400.0);
        let lt = rng.random_range(-400.0..400.0);
        let mut s = vec![false; k];
        let mut rho = vec![0.0; k];
        schedule(&logits, tau, &mut s);
        let rt = power_shares(lt, &logits, &s, &mut rho);
        let total = rt + rho.iter().sum::<f64>();
        assert!((total - 1.0).abs() < 1e-12, "Σρ = {total}");
        assert!(rho.iter().zip(&s).all(|(r, &on)| on || *r == 0.0));
        assert!(rho.iter().all(|r| r.is_finite() && *r >= 0.0) && rt.is_finite());
    }
    // Two beams with logits 0 and ln 3: shares 1/4 and 3/4.
    let mut rho = [0.0];
    let rt = power_shares(0.0, &[3f64.ln()], &[true], &mut rho);
    assert!((rt - 0.25).abs() < 1e-12 && (rho[0] - 0.75).abs() < 1e-12);
}

#[test]
fn rzf_alpha_uses_floor_and_ratio() {
    assert_eq!(rzf_alpha(2, 1e-12, 0.1, 1e-9), 1e-9);
    assert!((rzf_alpha(4, 1e-3, 0.1, 1e-9) - 0.04).abs() < 1e-15);
}

/// Orthogonal channels: a 4-element ULA's steering vectors at direction cosines 0, ±0.5, 1
/// (spacing 2/M_x) are mutually orthogonal.
fn orthogonal_channels() -> Vec<C64> {
    let m = 4;
    let gains = [1e-8, 3e-9, 5e-9, 2e-8];
    let mut h = vec![C64::new(0.0, 0.0); 4 * m];
    for (k, ux) in [0.0, 0.5, -0.5, 1.0].into_iter().enumerate() {
        steering_from_direction_cosines(ux, 0.0, m, 1, &mut h[k * m..(k + 1) * m]);
        let phase = C64::from_polar(gains[k], 0.3 * k as f64);
        h[k * m..(k + 1) * m].iter_mut().for_each(|x| *x *= phase);
    }
    h
}

#[test]
fn rzf_on_orthogonal_channels_is_matched_filtering() {
    let m = 4;
    let h = orthogonal_channels();
    for k in 0..4 {
        for j in 0..k {
            assert!(inner(&h[k * m..(k + 1) * m], &h[j * m..(j + 1) * m]).norm() < 1e-20);
        }
    }
    let mut ws = RzfWorkspace::new(4, m);
    let mut v = vec![C64::new(0.0, 0.0); 4 * m];
    ws.directions(&h, &[true, true, false, true], 1e-9, &mut v);
    for k in [0, 1, 3] {
        let hk = &h[k * m..(k + 1) * m];
        let hn = hk.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
        for (vi, hi) in v[k * m..(k + 1) * m].iter().zip(hk) {
            assert!((vi - hi / hn).norm() < 1e-9, "user {k}: v ≠ h/‖h‖");
        }
    }
    assert!(
        v[2 * m..3 * m].iter().all(|c| c.norm() == 0.0),
        "unscheduled beam must be zero"
    );
}

#[test]
fn rzf_matches_direct_formula_on_random_channels() {
    // Reference: Ṽ = H_Sᴴ (H_S H_Sᴴ + αI)⁻¹ with nalgebra's general inverse.
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for trial in 0..50 {
        let k = rng.random_range(1..8);
        let m = rng.random_range(k..20);
        let scale = 10f64.powf(rng.random_range(-5.0..-3.0));
        let h: Vec<C64> = (0..k * m)
            .map(|_| C64::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)) * scale)
            .collect();
        let alpha = scale * scale * rng.random_range(0.01..2.0);
        let sched: Vec<bool> = (0..k).map(|i| i == 0 || rng.random_bool(0.7)).collect();
        let idx: Vec<usize> = (0..k).filter(|&i| sched[i]).collect();
        let hs = DMatrix::from_fn(idx.len(), m, |r, c| h[idx[r] * m + c].conj());
        let g = &hs * hs.adjoint() + DMatrix::identity(idx.len(), idx.len()) * C64::new(alpha, 0.0);
        let vt = hs.adjoint() * g.try_inverse().unwrap();
        let mut ws = RzfWorkspace::new(k, m);
        let mut v = vec![C64::new(0.0, 0.0); k * m];
        ws.directions(&h, &sched, alpha, &mut v);
        for (col, &user) in idx.iter().enumerate() {
            let c = vt.column(col);
            let n = c.norm();
            for r in 0..m {
                let want = c[r] / n;
                assert!(
                    (v[user * m + r] - want).norm() < 1e-8,
                    "trial {trial} user {user} row {r}"
                );
            }
        }
    }
}
