//! What R-SAC's claims rest on: a corrected plan (a non-zero residual on KF-GREEDY) still
//! gives every user it serves Γ_k ≥ Γ_th, and its sensing share meets the radar gate with the
//! residual's margin at the predicted target, as planned.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use uav_isac_sim::baselines::kf_greedy::{KfGreedy, Residual};
use uav_isac_sim::env::{Decision, IsacEnv};
use uav_isac_sim::params::{db_to_lin, SystemParams};
use uav_isac_sim::physics::radar::{received_power_w, snr_p};

#[test]
fn a_corrected_plan_meets_the_sinr_threshold_and_the_radar_gate_as_planned() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (mut served, mut sensed) = (0, 0);
    for (k_users, seed) in [(6, 100), (12, 101), (4, 102)] {
        let params = SystemParams {
            k_users,
            n_slots: 25,
            ..SystemParams::default()
        };
        let mut env = IsacEnv::new(params).unwrap();
        env.reset_episode(seed);
        let mut greedy = KfGreedy::default();
        let mut d = Decision::new(k_users);
        while !env.done() {
            let plan = greedy.plan(&env);
            let residual = Residual {
                move_m: [rng.random_range(-15.0..15.0), rng.random_range(-15.0..15.0)],
                margin_db: rng.random_range(0.5..6.0),
                priority: (0..k_users).map(|_| rng.random_range(-2.0..2.0)).collect(),
            };
            assert!(!residual.is_zero());
            let c = greedy.corrected(&env, &plan, &residual);
            // The gate at the prediction, recomputed here from the radar equation.
            let (p, dv) = (env.params().clone(), env.derived().clone());
            let t = env.next_beam_position();
            let dist =
                ((t[0] - c.uav[0]).powi(2) + (t[1] - c.uav[1]).powi(2) + p.altitude_m.powi(2))
                    .sqrt();
            let full = snr_p(
                received_power_w(
                    dv.p_max_w,
                    dv.g_elem,
                    dv.m_elems as f64,
                    dv.wavelength_m,
                    p.rcs_m2,
                    dist,
                ),
                p.n_pulses,
                dv.radar_noise_w,
            );
            if c.senses {
                sensed += 1;
                assert!(
                    c.rho_target * full
                        >= dv.snr_th * db_to_lin(residual.margin_db) * (1.0 - 1e-12)
                );
            }
            KfGreedy::write_decision(&env, &c, &mut d);
            env.step_decision(&d).unwrap();
            let info = env.info();
            assert!(
                (info.uav_m[0] - c.uav[0]).abs() < 1e-9 && (info.uav_m[1] - c.uav[1]).abs() < 1e-9
            );
            for k in (0..k_users).filter(|&k| c.rho_users[k] > 0.0) {
                served += 1;
                assert!(
                    info.sinr[k] >= dv.gamma_th,
                    "K = {k_users} slot {} user {k}: Γ = {} < Γ_th",
                    info.slot,
                    info.sinr[k]
                );
            }
        }
    }
    assert!(
        served > 100 && sensed > 30,
        "served {served}, sensed {sensed}"
    );
}
