//! The user side of a slot (Sections II-B and III-C.2): channels from a UAV position to every
//! user, RZF beams at given power shares, and the users' SINR. The environment's step and
//! planners that try candidate decisions (KF-GREEDY) use this one implementation, so a
//! planner's SINR is exactly the one the slot will have: the channels are deterministic
//! line-of-sight functions of positions the agent observes. With Rician channels (model
//! uncertainty) `h` is the channel's mean, what the transmitter knows from positions; the
//! slot's realised SINR comes from [`UserLinks::faded_sinr`].

use rand::Rng;
use rand_distr::StandardNormal;

use crate::beamforming::rzf::{rzf_alpha, RzfWorkspace};
use crate::params::{Derived, SystemParams};
use crate::physics::channel::{channel_vector, friis_gain, sinr};
use crate::physics::geometry::{aod_angles, steering_vector};
use crate::physics::{Xy, C64};

/// Buffers for K users and M antennas, allocated once.
#[derive(Debug, Clone)]
pub struct UserLinks {
    m: usize,
    /// Per user: (distance_m, ψ, ϑ) from the UAV position of the last [`UserLinks::channels`].
    pub geometry: Vec<[f64; 3]>,
    steer: Vec<C64>,
    /// h_k, row k of M entries: the line-of-sight channel of Eq. (channel), or with Rician
    /// channels its mean √(κ/(κ+1)) h_k.
    pub h: Vec<C64>,
    /// The realised Rician channels of the last [`UserLinks::faded_sinr`].
    pub h_faded: Vec<C64>,
    /// Unit-norm RZF directions v_k (zero rows for unscheduled users).
    pub v: Vec<C64>,
    /// Beams w_k = √(ρ_k P_max) v_k.
    pub w: Vec<C64>,
    rzf: RzfWorkspace,
}

impl UserLinks {
    /// Links for `k_users` users and `m` antennas, all zero.
    pub fn new(k_users: usize, m: usize) -> Self {
        let zero = C64::new(0.0, 0.0);
        UserLinks {
            m,
            geometry: vec![[0.0; 3]; k_users],
            steer: vec![zero; m],
            h: vec![zero; k_users * m],
            h_faded: Vec::new(),
            v: vec![zero; k_users * m],
            w: vec![zero; k_users * m],
            rzf: RzfWorkspace::new(k_users, m),
        }
    }

    /// Channels from a UAV at `uav` to each of `users`, Eq. (channel).
    pub fn channels(&mut self, p: &SystemParams, dv: &Derived, users: &[Xy], uav: Xy) {
        let m = self.m;
        for (k, user) in users.iter().enumerate() {
            let (psi, theta, dist) = aod_angles(uav, p.altitude_m, *user);
            self.geometry[k] = [dist, psi, theta];
            steering_vector(psi, theta, p.mx, p.my, &mut self.steer);
            let mut beta = friis_gain(dv.g_elem, dv.g_user, dv.wavelength_m, dist);
            if let Some(kappa) = dv.rician_k {
                beta *= kappa / (kappa + 1.0);
            }
            channel_vector(
                beta,
                dist,
                dv.wavelength_m,
                &self.steer,
                &mut self.h[k * m..(k + 1) * m],
            );
        }
    }

    /// RZF directions for `scheduled` (`n_sched` users) with the regulariser that their total
    /// share Σρ_k gives, Section III-C.2.
    pub fn directions(
        &mut self,
        p: &SystemParams,
        dv: &Derived,
        scheduled: &[bool],
        n_sched: usize,
        rho_users: &[f64],
    ) {
        let p_sched_w: f64 = rho_users.iter().sum::<f64>() * dv.p_max_w;
        let alpha = rzf_alpha(n_sched, dv.noise_w, p_sched_w, p.rzf_alpha_floor);
        self.rzf.directions(&self.h, scheduled, alpha, &mut self.v);
    }

    /// Beams at the shares over the current directions, Eq. (beam_decompose), and Γ_k into
    /// `sinr_out`, Eq. (sinr).
    pub fn beams_and_sinr(&mut self, dv: &Derived, rho_users: &[f64], sinr_out: &mut [f64]) {
        let m = self.m;
        for (k, rho) in rho_users.iter().enumerate() {
            let amp = (rho * dv.p_max_w).sqrt();
            for (w, v) in self.w[k * m..(k + 1) * m]
                .iter_mut()
                .zip(&self.v[k * m..(k + 1) * m])
            {
                *w = v * amp;
            }
        }
        sinr(&self.h, &self.w, m, dv.noise_w, sinr_out);
    }

    /// Rician channels (model uncertainty): each user's realised channel is its mean `h_k`
    /// plus a scattered part √(β_k/(κ+1)) g with g ~ CN(0, I_M) drawn from `rng` for every
    /// user every slot (block fading), so E‖h‖² is the line-of-sight M β_k and the K-factor is
    /// κ. Writes the SINR that the beams of [`UserLinks::beams_and_sinr`] realise.
    pub fn faded_sinr(&mut self, dv: &Derived, rng: &mut impl Rng, sinr_out: &mut [f64]) {
        let Some(kappa) = dv.rician_k else {
            return;
        };
        let m = self.m;
        self.h_faded.clone_from(&self.h);
        for (k, geo) in self.geometry.iter().enumerate() {
            let beta = friis_gain(dv.g_elem, dv.g_user, dv.wavelength_m, geo[0]);
            let s = (beta / (kappa + 1.0) / 2.0).sqrt();
            for h in &mut self.h_faded[k * m..(k + 1) * m] {
                let (re, im): (f64, f64) = (rng.sample(StandardNormal), rng.sample(StandardNormal));
                *h += C64::new(s * re, s * im);
            }
        }
        sinr(&self.h_faded, &self.w, m, dv.noise_w, sinr_out);
    }
}
