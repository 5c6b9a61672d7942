//! A policy's decisions as the agents would have to take them: each decision projected onto the
//! action box [−1, 1]^(K+4) (`IsacEnv::decision_to_action`) and read back through the agents'
//! parametrisation (`IsacEnv::action_to_decision`). Evaluating a planner through it measures
//! what the paper's action can express of the planner's decisions.

use super::Policy;
use crate::env::{Decision, IsacEnv};

/// `inner`, acting through the agents' action box.
pub struct ThroughActionBox<P> {
    /// The policy whose decisions go through the action box.
    pub inner: P,
    action: Vec<f32>,
    planned: Decision,
}

impl<P: Policy> ThroughActionBox<P> {
    /// `inner` acting through the action box.
    pub fn new(inner: P) -> Self {
        ThroughActionBox {
            inner,
            action: Vec::new(),
            planned: Decision::new(0),
        }
    }
}

impl<P: Policy> Policy for ThroughActionBox<P> {
    fn reset(&mut self, seed: u64) {
        self.inner.reset(seed);
    }

    fn decide(&mut self, env: &IsacEnv, out: &mut Decision) {
        let k = env.params().k_users;
        if self.planned.logits.len() != k {
            self.planned = Decision::new(k);
        }
        self.action.resize(k + 4, 0.0);
        self.inner.decide(env, &mut self.planned);
        // Both lengths are K + 4 / K by construction.
        env.decision_to_action(&self.planned, &mut self.action)
            .and_then(|()| env.action_to_decision(&self.action, out))
            .expect("decision and action of the environment's own size");
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::SystemParams;

    #[test]
    fn an_action_survives_the_round_trip_through_a_decision() {
        let env = IsacEnv::new(SystemParams::default()).unwrap();
        let k = env.params().k_users;
        let action: Vec<f32> = (0..k + 4)
            .map(|i| ((i as f32 * 0.37).sin() * 0.9).clamp(-1.0, 1.0))
            .collect();
        let mut d = Decision::new(k);
        env.action_to_decision(&action, &mut d).unwrap();
        let mut back = vec![0f32; k + 4];
        env.decision_to_action(&d, &mut back).unwrap();
        // The logits come back shifted so the largest is +1; moves and differences survive.
        assert_eq!(&back[..2], &action[..2]);
        let shift = back[2] - action[2];
        for (b, a) in back[2..].iter().zip(&action[2..]) {
            assert!((b - a - shift).abs() < 1e-5, "{b} vs {a} + {shift}");
        }
        assert!(back[2..].contains(&1.0));
    }

    #[test]
    fn a_planner_through_the_box_schedules_who_it_serves_when_the_box_holds_its_shares() {
        let mut env = IsacEnv::new(SystemParams::default()).unwrap();
        env.reset_episode(1 << 32);
        let mut planner = super::super::kf_greedy::KfGreedy::default();
        let (mut direct, mut boxed) = (Decision::new(6), Decision::new(6));
        planner.decide(&env, &mut direct);
        let mut through = ThroughActionBox::new(super::super::kf_greedy::KfGreedy::default());
        through.decide(&env, &mut boxed);
        let serves = |d: &Decision| d.logits.iter().map(|&l| l >= d.tau).collect::<Vec<_>>();
        assert_eq!(serves(&direct), serves(&boxed));
    }
}
