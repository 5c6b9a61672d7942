//! The position-aware degrees-of-freedom certificate (`bound::dof`) against an exact solver:
//! a set that minimum-power beamforming serves within P_max is never ruled out, at a point
//! or anywhere in a cell; and the per-slot geometric capacities are at least what reachable
//! positions attain.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use uav_isac_sim::beamforming::feasibility::{optimal_beams_serve, rzf_serves, Servable};
use uav_isac_sim::bound::dof::{geometric_capacities, DofModel, DofSolver, Search};
use uav_isac_sim::params::SystemParams;
use uav_isac_sim::physics::channel::{channel_vector, friis_gain};
use uav_isac_sim::physics::geometry::{aod_angles, steering_vector};
use uav_isac_sim::physics::{Xy, C64};

/// The users' channels h_k from the simulator's own physics (uncentred steering vectors,
/// the carrier phase): K rows of M entries.
fn channels(p: &SystemParams, q: Xy, users: &[Xy]) -> Vec<C64> {
    let dv = p.derived();
    let m = dv.m_elems;
    let mut h = vec![C64::new(0.0, 0.0); users.len() * m];
    let mut a = vec![C64::new(0.0, 0.0); m];
    for (k, u) in users.iter().enumerate() {
        let (psi, theta, d) = aod_angles(q, p.altitude_m, *u);
        steering_vector(psi, theta, p.mx, p.my, &mut a);
        let beta = friis_gain(dv.g_elem, dv.g_user, dv.wavelength_m, d);
        channel_vector(beta, d, dv.wavelength_m, &a, &mut h[k * m..(k + 1) * m]);
    }
    h
}

/// K users around a random centre (within `spread` per axis), a UAV position anywhere in the
/// area and a random set of them, in that order of draws.
fn random_instance(
    rng: &mut ChaCha8Rng,
    area_m: f64,
    k: usize,
    spread: f64,
) -> (Vec<Xy>, Xy, Vec<usize>) {
    let centre = [rng.random_range(0.0..area_m), rng.random_range(0.0..area_m)];
    let users: Vec<Xy> = (0..k)
        .map(|_| {
            let mut pick =
                |c: f64| (c + rng.random_range(-spread..spread) / 2.0).clamp(0.0, area_m);
            [pick(centre[0]), pick(centre[1])]
        })
        .collect();
    let q = [rng.random_range(0.0..area_m), rng.random_range(0.0..area_m)];
    let size = rng.random_range(1..=k);
    let mut set: Vec<usize> = (0..k).collect();
    for j in 0..k {
        set.swap(j, rng.random_range(j..k));
    }
    set.truncate(size);
    (users, q, set)
}

/// Over 10⁴ random instances (K ≤ 15, 4×4, 3×3 and 2×2 arrays, Γ_th 0–20 dB, users spread or
/// clustered) the certificate never rules out a set the exact solver serves; how often it
/// also rules out what the solver proves unservable is printed (its tightness).
#[test]
fn the_certificate_never_rules_out_a_set_that_minimum_power_beamforming_serves() {
    let mut rng = ChaCha8Rng::seed_from_u64(43);
    let (mut served, mut unservable, mut ruled_out, mut undecided) = (0, 0, 0, 0);
    for i in 0..10_000 {
        let (mx, my) = [(4, 4), (3, 3), (2, 2)][i % 3];
        let k = rng.random_range(2..=15);
        let gamma_db = [0.0, 5.0, 10.0, 15.0, 20.0][rng.random_range(0..5)];
        let mut p = SystemParams::default();
        (p.mx, p.my, p.k_users, p.gamma_th_db) = (mx, my, k, gamma_db);
        let spread = if rng.random_bool(0.5) {
            p.area_m
        } else {
            150.0
        };
        let (users, q, set) = random_instance(&mut rng, p.area_m, k, spread);
        let size = set.len();
        let dv = p.derived();
        let h = channels(&p, q, &users);
        let mut solver = DofSolver::new(DofModel::new(&dv, mx, my, p.altitude_m, &users));
        let cert = solver.point(q, 60).upper;
        let needed = size as f64 * dv.gamma_th / (1.0 + dv.gamma_th);
        match optimal_beams_serve(&h, dv.m_elems, &set, dv.gamma_th, dv.noise_w, dv.p_max_w) {
            Servable::Yes => {
                served += 1;
                assert!(
                    needed <= cert,
                    "instance {i}: a set of {size} is served at {q:?} but the certificate is {cert}"
                );
            }
            Servable::No => {
                unservable += 1;
                ruled_out += (needed > cert) as usize;
            }
            Servable::Undecided => undecided += 1,
        }
    }
    eprintln!(
        "served {served}, unservable {unservable} (the certificate rules out {ruled_out}), undecided {undecided}"
    );
    assert!(
        served >= 1000 && unservable >= 1000,
        "{served} {unservable}"
    );
    assert!(ruled_out > 0, "the certificate never rules anything out");
}

/// A cell's bound is at least what the relaxation attains at positions sampled in the cell
/// (its corners among them), for cells of 5 cm to 10 m at K = 6 … 15, and at size 0 it is
/// the centre's own certificate.
#[test]
fn a_cells_bound_holds_at_every_sampled_position_of_the_cell() {
    let mut rng = ChaCha8Rng::seed_from_u64(44);
    let p = SystemParams::default();
    let dv = p.derived();
    for case in 0..150 {
        let k = rng.random_range(6..=15);
        let users: Vec<Xy> = (0..k)
            .map(|_| {
                [
                    rng.random_range(0.0..p.area_m),
                    rng.random_range(0.0..p.area_m),
                ]
            })
            .collect();
        let model = DofModel::new(&dv, p.mx, p.my, p.altitude_m, &users);
        let mut solver = DofSolver::new(model.clone());
        // Some cells next to a user, where directions turn fastest.
        let centre = if case % 3 == 0 {
            [
                users[0][0] + rng.random_range(-5.0..5.0),
                users[0][1] + rng.random_range(-5.0..5.0),
            ]
        } else {
            [
                rng.random_range(10.0..p.area_m - 10.0),
                rng.random_range(10.0..p.area_m - 10.0),
            ]
        };
        let half = [0.05, 0.5, 2.0, 10.0][case % 4];
        let at_centre = solver.point(centre, 100);
        let lam = solver.lambda().to_vec();
        let point_cert = solver.cell_upper(centre, 0.0);
        assert!(
            (point_cert - at_centre.upper).abs() < 1e-9 * at_centre.upper.max(1.0),
            "{point_cert} vs {at_centre:?}"
        );
        solver.set_lambda(&lam);
        let bound = solver.cell_upper(centre, half);
        let mut probe = DofSolver::new(model);
        for s in 0..12 {
            let (dx, dy) = if s < 4 {
                ([-1.0, 1.0][s % 2] * half, [-1.0, 1.0][s / 2] * half)
            } else {
                (rng.random_range(-half..half), rng.random_range(-half..half))
            };
            let q = [centre[0] + dx, centre[1] + dy];
            let attained = probe.point(q, 200).lower;
            assert!(
                attained <= bound,
                "case {case}: K = {k}, half {half} m at {centre:?}: {attained} at {q:?} > the cell's {bound}"
            );
        }
    }
}

/// The geometric capacities never fall in time, stay ≤ K, and are at least what the
/// relaxation attains at positions the UAV can reach by each slot.
#[test]
fn geometric_capacities_are_at_least_what_reachable_positions_attain() {
    let mut rng = ChaCha8Rng::seed_from_u64(45);
    let mut p = SystemParams::default();
    (p.k_users, p.n_slots) = (12, 20);
    let dv = p.derived();
    let users: Vec<Xy> = (0..12)
        .map(|_| {
            [
                rng.random_range(0.0..p.area_m),
                rng.random_range(0.0..p.area_m),
            ]
        })
        .collect();
    let start = [350.0, 350.0];
    let model = DofModel::new(&dv, p.mx, p.my, p.altitude_m, &users);
    let c = geometric_capacities(
        model.clone(),
        p.area_m,
        start,
        dv.uav_step_max_m,
        p.n_slots,
        Search {
            base_cells: 32,
            min_half_m: 0.05,
            budget: 5000,
        },
    );
    assert_eq!(c.len(), p.n_slots);
    assert!(
        c.windows(2).all(|w| w[0] <= w[1]) && c.iter().all(|&x| x <= 12),
        "{c:?}"
    );
    let mut probe = DofSolver::new(model.clone());
    for _ in 0..300 {
        let n = rng.random_range(1..=p.n_slots);
        let (r, a) = (
            rng.random_range(0.0..1.0f64).sqrt() * n as f64 * dv.uav_step_max_m,
            rng.random_range(0.0..std::f64::consts::TAU),
        );
        let q = [start[0] + r * a.cos(), start[1] + r * a.sin()];
        if !(0.0..=p.area_m).contains(&q[0]) || !(0.0..=p.area_m).contains(&q[1]) {
            continue;
        }
        let attained = model.capacity(probe.point(q, 200).lower);
        assert!(
            attained <= c[n - 1],
            "slot {n}: {attained} attained at {q:?} > c = {}",
            c[n - 1]
        );
    }
}

/// How much of what optimal linear beams can serve the paper's action space can (RZF
/// directions, any power split): over random (position, set) instances at the paper's 4 × 4
/// array and Γ_th = 10 dB, RZF never serves a set that optimal beams cannot (it is one of
/// them), and the share it does serve is printed per set size.
#[test]
fn rzf_serves_only_what_optimal_beams_serve_and_the_share_is_measured() {
    let mut rng = ChaCha8Rng::seed_from_u64(46);
    let p = SystemParams::default();
    let dv = p.derived();
    // (optimal serves, RZF serves too) by set size.
    let mut by_size = [(0usize, 0usize); 16];
    for i in 0..10_000 {
        let k = rng.random_range(2..=15);
        let spread = if i % 2 == 0 { p.area_m } else { 300.0 };
        let (users, q, set) = random_instance(&mut rng, p.area_m, k, spread);
        let size = set.len();
        let h = channels(&p, q, &users);
        let m = dv.m_elems;
        let optimal = optimal_beams_serve(&h, m, &set, dv.gamma_th, dv.noise_w, dv.p_max_w);
        let rzf = rzf_serves(
            &h,
            m,
            &set,
            dv.gamma_th,
            dv.noise_w,
            dv.p_max_w,
            p.rzf_alpha_floor,
        );
        assert!(
            !(rzf == Servable::Yes && optimal == Servable::No),
            "instance {i}: RZF serves a set of {size} that optimal beams cannot"
        );
        if optimal == Servable::Yes {
            by_size[size].0 += 1;
            by_size[size].1 += (rzf == Servable::Yes) as usize;
        }
    }
    let (all, rzf): (usize, usize) = by_size.iter().fold((0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
    assert!(all >= 1000, "only {all} servable sets");
    let shares: Vec<String> = by_size
        .iter()
        .enumerate()
        .filter(|(_, c)| c.0 > 0)
        .map(|(n, c)| format!("{n}: {}/{}", c.1, c.0))
        .collect();
    eprintln!(
        "RZF serves {rzf} of the {all} sets optimal beams serve; by set size {}",
        shares.join(", ")
    );
}
