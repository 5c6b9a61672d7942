//! Each equation of Section II against values worked by hand (the arithmetic is in the
//! comments, in dB where that is how one would check it on paper).

use uav_isac_sim::params::{db_to_lin, lin_to_db, SystemParams};
use uav_isac_sim::physics::aoi::{aoi_next, generation_time, AoiTracker};
use uav_isac_sim::physics::channel::friis_gain;
use uav_isac_sim::physics::geometry::{aod_angles, norm_sqr, steering_vector};
use uav_isac_sim::physics::kalman::KalmanFilter;
use uav_isac_sim::physics::radar::{
    array_factor_gain, received_power_w, sigma0_m, snr_p, snr_threshold, thermal_noise_w,
};
use uav_isac_sim::physics::C64;

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-300)
}

#[test]
fn sigma0_is_0338_m_at_100_mhz() {
    // c / (√8 π B) = 299792458 / (2.828427 · 3.141593 · 1e8) = 0.33739 m (Table I: 0.338 m).
    let s = sigma0_m(100e6);
    assert!((s - 0.33739).abs() < 1e-5, "σ0 = {s}");
}

#[test]
fn snr_threshold_for_each_sigma_req() {
    // (0.33739 / σ_req)²: 11.383, 0.45531, 0.11383, 0.028457, 0.0071143; in dB
    // 10.56, −3.42, −9.44, −15.46, −21.48.
    let s0 = sigma0_m(100e6);
    let expected_db = [10.5625, -3.4169, -9.4375, -15.4581, -21.4787];
    for (sigma, want) in [0.1, 0.5, 1.0, 2.0, 4.0].into_iter().zip(expected_db) {
        let got = lin_to_db(snr_threshold(s0, sigma));
        assert!(
            (got - want).abs() < 1e-3,
            "σ_req {sigma}: {got} dB, want {want}"
        );
    }
}

#[test]
fn steering_vector_has_norm_sqrt_m() {
    for (mx, my) in [(1, 1), (2, 3), (4, 4), (6, 6), (5, 2)] {
        let mut a = vec![C64::new(0.0, 0.0); mx * my];
        for i in 0..20 {
            let psi = -3.1 + 0.31 * i as f64;
            let theta = 0.07 * i as f64;
            steering_vector(psi, theta, mx, my, &mut a);
            let n = norm_sqr(&a);
            assert!(
                (n - (mx * my) as f64).abs() < 1e-9,
                "‖a‖² = {n} for {mx}×{my}"
            );
        }
    }
}

#[test]
fn steering_vector_is_kronecker_of_axes() {
    // a = a_y ⊗ a_x: element (iy, ix) = exp(−jπ(ix sinϑ cosψ + iy sinϑ sinψ)).
    let (mx, my, psi, theta) = (3, 2, 0.7, 0.9);
    let mut a = vec![C64::new(0.0, 0.0); mx * my];
    steering_vector(psi, theta, mx, my, &mut a);
    let (ux, uy) = (theta.sin() * psi.cos(), theta.sin() * psi.sin());
    for iy in 0..my {
        for ix in 0..mx {
            let want = C64::from_polar(
                1.0,
                -std::f64::consts::PI * (ix as f64 * ux + iy as f64 * uy),
            );
            assert!((a[iy * mx + ix] - want).norm() < 1e-12);
        }
    }
}

#[test]
fn array_gain_is_m_on_boresight_and_less_off_it() {
    let (mx, my) = (4, 4);
    let mut a = vec![C64::new(0.0, 0.0); 16];
    let mut v = vec![C64::new(0.0, 0.0); 16];
    steering_vector(0.4, 0.6, mx, my, &mut a);
    for (vi, ai) in v.iter_mut().zip(&a) {
        *vi = ai / 4.0;
    }
    assert!((array_factor_gain(&a, &v) - 16.0).abs() < 1e-9);
    let mut off = vec![C64::new(0.0, 0.0); 16];
    steering_vector(0.4, 1.2, mx, my, &mut off);
    assert!(array_factor_gain(&off, &v) < 16.0 * 0.9);
}

#[test]
fn aod_angles_by_hand() {
    // User 100 m east, UAV at 50 m: ψ = 0, ϑ = arccos(50/√(100²+50²)) = arccos(0.44721) = 63.435°.
    let (psi, theta, d) = aod_angles([0.0, 0.0], 50.0, [100.0, 0.0]);
    assert!(psi.abs() < 1e-12);
    assert!((theta.to_degrees() - 63.4349).abs() < 1e-3);
    assert!((d - 111.8034).abs() < 1e-3);
    // Straight north: ψ = 90°; directly below: ϑ = 0.
    assert!((aod_angles([0.0, 0.0], 50.0, [0.0, 10.0]).0.to_degrees() - 90.0).abs() < 1e-9);
    assert!(aod_angles([5.0, 5.0], 50.0, [5.0, 5.0]).1.abs() < 1e-9);
}

#[test]
fn friis_at_1_km() {
    // FSPL = 20 log10(1000) + 20 log10(2e9) − 147.55 = 98.47 dB; with G_elem = 3 dBi and
    // G_user = 0 dBi, β = 3 − 98.47 = −95.47 dB.
    let p = SystemParams::default().derived();
    let beta = friis_gain(p.g_elem, p.g_user, p.wavelength_m, 1000.0);
    assert!(
        (lin_to_db(beta) - (-95.47)).abs() < 0.01,
        "β = {} dB",
        lin_to_db(beta)
    );
}

#[test]
fn radar_snr_directly_overhead_at_full_power() {
    // P_r[dBm] = P_T 20 + 2·(G_elem 3 + G_AF 10log10 16 = 12.04) + 20 log10 λ (−16.48)
    //          + 10 log10 σ_T (0) − 30 log10 4π (−32.98) − 40 log10 50 (−67.96) = −67.34 dBm.
    // k T0 B F = −174 dBm/Hz + 80 + 20 = −73.98 dBm; N_p = 32 adds 15.05 dB: SNR_p = 21.69 dB.
    let d = SystemParams::default().derived();
    let pr = received_power_w(d.p_max_w, d.g_elem, 16.0, d.wavelength_m, 1.0, 50.0);
    assert!(
        (lin_to_db(pr) + 30.0 - (-67.337)).abs() < 0.01,
        "P_r = {} dBm",
        lin_to_db(pr) + 30.0
    );
    let noise = thermal_noise_w(290.0, 100e6, db_to_lin(20.0));
    assert!((lin_to_db(noise) + 30.0 - (-73.975)).abs() < 0.01);
    let snr = snr_p(pr, 32, noise);
    assert!(
        (lin_to_db(snr) - 21.69).abs() < 0.01,
        "SNR_p = {} dB",
        lin_to_db(snr)
    );
}

#[test]
fn radar_power_falls_with_fourth_power_of_distance() {
    let d = SystemParams::default().derived();
    let near = received_power_w(0.1, d.g_elem, 16.0, d.wavelength_m, 1.0, 100.0);
    let far = received_power_w(0.1, d.g_elem, 16.0, d.wavelength_m, 1.0, 200.0);
    assert!(close(near / far, 16.0, 1e-12));
}

#[test]
fn aoi_recursion_on_hand_made_sequences() {
    // Slot:     1  2  3  4  5  6
    // sensed:   -  y  n  n  y  n        g: 1 2 2 2 5 5
    // decoded:  -  y  n  y  y  y        Δ: 1, 2−1=1, 2, 4−2=2, 5−2=3, 6−5=1
    let sensed = [false, true, false, false, true, false];
    let decoded = [false, true, false, true, true, true];
    let mut tr = AoiTracker::new(1);
    let mut got = vec![];
    let mut gs = vec![];
    for n in 1..=6 {
        tr.step(n, sensed[n - 1], |_| decoded[n - 1]);
        got.push(tr.aoi[0]);
        gs.push(tr.generation);
    }
    assert_eq!(gs, vec![1, 2, 2, 2, 5, 5]);
    assert_eq!(got, vec![1, 1, 2, 2, 3, 1]);
    assert!((tr.time_average() - 10.0 / 6.0).abs() < 1e-12);
    // Never decoded: 1, 2, 3, ...; g[1] = 1 even without sensing.
    assert_eq!(generation_time(1, false, 0), 1);
    assert_eq!(aoi_next(7, false, 3, 6), 7);
    assert_eq!(aoi_next(7, true, 3, 6), 4);
}

#[test]
fn aoi_average_over_users() {
    let mut tr = AoiTracker::new(3);
    tr.step(1, true, |_| true);
    let m = tr.step(2, false, |k| k == 0); // user 0: 2−1 = 1; others 2
    assert!((m - 5.0 / 3.0).abs() < 1e-12);
}

#[test]
fn kalman_converges_on_a_straight_line_at_high_snr() {
    use nalgebra::{Matrix4, Vector4};
    // Target at 12 m/s east, 5 m/s north; filter starts 20 m and 10 m/s off.
    let mut kf = KalmanFilter::new(
        Vector4::new(20.0, -20.0, 0.0, 0.0),
        Matrix4::from_diagonal(&Vector4::new(400.0, 400.0, 225.0, 225.0)),
        1.0,
        0.25,
    );
    let r = 0.01; // SNR_p ≈ 11 → σ ≈ 0.1 m
    let mut rng_state = 1u64;
    let mut noise = || {
        // A fixed pseudo-random sequence in [−0.1, 0.1] (bounded noise, deterministic test).
        rng_state = rng_state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((rng_state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.2
    };
    for n in 1..=40 {
        kf.predict();
        let t = n as f64;
        kf.update([12.0 * t + noise(), 5.0 * t + noise()], r);
    }
    let s = kf.state;
    assert!(
        (s[0] - 480.0).abs() < 0.3 && (s[1] - 200.0).abs() < 0.3,
        "position {s:?}"
    );
    assert!(
        (s[2] - 12.0).abs() < 0.5 && (s[3] - 5.0).abs() < 0.5,
        "velocity {s:?}"
    );
    assert!(
        kf.cov[(0, 0)] < 0.02,
        "posterior variance {}",
        kf.cov[(0, 0)]
    );
}

#[test]
fn kalman_prediction_only_grows_covariance() {
    use nalgebra::{Matrix4, Vector4};
    let mut kf = KalmanFilter::new(
        Vector4::new(1.0, 2.0, 3.0, -1.0),
        Matrix4::identity(),
        1.0,
        0.25,
    );
    kf.predict();
    assert_eq!(kf.position(), [4.0, 1.0]);
    // C⁻ = F I Fᵀ + 0.25 I: position variance 1 + δt² + 0.25 = 2.25, velocity 1.25.
    assert!((kf.cov[(0, 0)] - 2.25).abs() < 1e-12 && (kf.cov[(2, 2)] - 1.25).abs() < 1e-12);
}
