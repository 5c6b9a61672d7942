//! KF-LOOKAHEAD (ours, not in the paper): KF-GREEDY planned H slots ahead (docs/MODEL.md,
//! "KF-LOOKAHEAD"). Same observation as KF-GREEDY (what the agent sees plus g), deterministic.
//!
//! A beam search over KF-GREEDY's candidate moves: a node is the UAV position, every user's
//! AoI and g after a predicted slot. Each slot's plan is KF-GREEDY's (`KfGreedy::plan_from`)
//! with the sensing beam at the Kalman prediction for that slot (constant velocity, the
//! filter's own model) and users tried oldest first; its outcome is predicted with the AoI
//! recursion (a served user decodes, the radar senses when its share fits). A path costs the
//! sum of every user's AoI over its slots plus `terminal_weight` × Σ_k Δ_k(Δ_k + 2) at its
//! end — the Max-Weight weights, which value a stale user more than linearly (Kadota et al.,
//! 2018) — and a slot that does not sense costs as if every user aged `sensing_penalty`
//! slots more. The B cheapest nodes of each depth are expanded; the first move of the
//! cheapest leaf is taken, and the plan is made again next slot (receding horizon).

use super::kf_greedy::{KfGreedy, Plan, PlanInputs, PlannerMargins};
use super::{Policy, STREAM_PLANNER};
use crate::env::{Decision, IsacEnv};
use crate::physics::Xy;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The look-ahead's settings (chosen on validation episodes, docs/MODEL.md).
#[derive(Debug, Clone, PartialEq)]
pub struct LookaheadConfig {
    /// H, slots planned ahead (1 is KF-GREEDY's horizon with this objective).
    pub horizon: usize,
    /// B, nodes kept per depth.
    pub beam_width: usize,
    /// Weight of the Max-Weight terminal cost Σ_k Δ_k(Δ_k + 2) at a path's end.
    pub terminal_weight: f64,
    /// A predicted slot without sensing costs this many extra slots of age per user.
    pub sensing_penalty: f64,
    /// Each candidate move is also tried with this many other orders of offering users a
    /// place: users of equal AoI reduction in a random order instead of nearest first, so
    /// that the set served can differ from KF-GREEDY's (KF-SEARCH's wider candidate set).
    pub tie_orders: usize,
    /// Each predicted slot also costs this many slots of age per unit of the power share it
    /// uses (radar and users): KF-GREEDY's last criterion, least power, inside the path cost.
    pub power_weight: f64,
    /// The margins of KF-GREEDY's plans it searches over.
    pub margins: PlannerMargins,
}

impl Default for LookaheadConfig {
    fn default() -> Self {
        LookaheadConfig {
            horizon: 2,
            beam_width: 3,
            terminal_weight: 0.0,
            sensing_penalty: 2.0,
            tie_orders: 0,
            power_weight: 0.0,
            margins: PlannerMargins::default(),
        }
    }
}

/// A predicted state after some slots of a path.
#[derive(Debug, Clone)]
struct Node {
    uav: Xy,
    aoi: Vec<u32>,
    generation: usize,
    /// Slots completed (the next slot is `slot + 1`, 1-based).
    slot: usize,
    /// Cost so far.
    cost: f64,
    /// The cost a path ending here is ranked by (cost plus the terminal term), computed once.
    rank: f64,
    /// The first slot's plan of the path.
    first: usize,
}

/// KF-LOOKAHEAD: its configuration and the KF-GREEDY planner each slot's plan comes from.
#[derive(Debug, Clone)]
pub struct KfLookahead {
    /// Horizon, beam width and the weights of the path cost.
    pub config: LookaheadConfig,
    greedy: KfGreedy,
    /// Plans of the first slot's candidates, by index.
    roots: Vec<Plan>,
    /// The tie-breaking orders' generator at word 0 (stream `STREAM_PLANNER` of the episode
    /// seed); every slot's orders are read at their own position.
    rng: ChaCha8Rng,
}

impl Default for KfLookahead {
    fn default() -> Self {
        KfLookahead::new(LookaheadConfig::default())
    }
}

impl KfLookahead {
    /// The planner with `config`.
    pub fn new(config: LookaheadConfig) -> Self {
        KfLookahead {
            greedy: KfGreedy::new(config.margins),
            config,
            roots: Vec::new(),
            rng: ChaCha8Rng::seed_from_u64(0),
        }
    }

    /// Node after `plan` is carried out from `node` (the AoI recursion, Eq. aoi_update).
    fn advance(&self, node: &Node, plan: &Plan, first: usize) -> Node {
        let n = node.slot + 1;
        let fresh = n.saturating_sub(node.generation) as u32;
        let aoi: Vec<u32> = node
            .aoi
            .iter()
            .zip(&plan.rho_users)
            .map(|(&a, &r)| {
                if n == 1 {
                    1
                } else if r > 0.0 {
                    fresh
                } else {
                    a + 1
                }
            })
            .collect();
        let generation = if n == 1 || plan.senses {
            n
        } else {
            node.generation
        };
        let k = aoi.len() as f64;
        let mut cost = node.cost + aoi.iter().map(|&a| a as f64).sum::<f64>();
        if !plan.senses {
            cost += self.config.sensing_penalty * k;
        }
        if self.config.power_weight > 0.0 {
            let used = plan.rho_target + plan.rho_users.iter().sum::<f64>();
            cost += self.config.power_weight * used;
        }
        let rank = self.terminal(cost, &aoi);
        Node {
            uav: plan.uav,
            aoi,
            generation,
            slot: n,
            cost,
            rank,
            first,
        }
    }

    /// `cost` plus the Max-Weight terminal term of ages `aoi`.
    fn terminal(&self, cost: f64, aoi: &[u32]) -> f64 {
        let w: f64 = aoi.iter().map(|&a| (a as f64) * (a as f64 + 2.0)).sum();
        cost + self.config.terminal_weight * w
    }

    /// The user orders tried in slot `n` (1-based): KF-GREEDY's (None), then `tie_orders`
    /// that break ties of reduction at random (a priority below one slot of reduction never
    /// reorders users of different reductions). They depend on the episode and the slot
    /// alone, so the orders a path assumes for a later slot are the ones the planner will
    /// have there (fresh draws at every replanning measured no different; docs/MODEL.md,
    /// "KF-SEARCH").
    fn orders(&self, n: usize, k: usize) -> Vec<Option<Vec<f64>>> {
        let mut rng = self.rng.clone();
        // Two 32-bit words per draw.
        rng.set_word_pos((2 * k * self.config.tie_orders * n) as u128);
        std::iter::once(None)
            .chain(
                (0..self.config.tie_orders)
                    .map(|_| Some((0..k).map(|_| rng.random_range(0.0..0.5)).collect())),
            )
            .collect()
    }

    /// The plan for the environment's next slot.
    pub fn plan(&mut self, env: &IsacEnv) -> Plan {
        let (p, dv) = (env.params(), env.derived());
        let beam0 = env.next_beam_position();
        let s = env.kf().state;
        let v = [s[2] * p.slot_s, s[3] * p.slot_s];
        // At least one slot: after the episode's last slot R-SAC's environment still plans
        // once, for the observation a time limit bootstraps from.
        let horizon = self
            .config
            .horizon
            .min(p.n_slots.saturating_sub(env.slots_done()))
            .max(1);
        let root = Node {
            uav: env.uav(),
            aoi: env.aoi().to_vec(),
            generation: env.generation(),
            slot: env.slots_done(),
            cost: 0.0,
            rank: 0.0,
            first: 0,
        };
        let mut frontier = vec![root];
        self.roots.clear();
        for depth in 0..horizon {
            let beam = [
                beam0[0] + depth as f64 * v[0],
                beam0[1] + depth as f64 * v[1],
            ];
            let at = PlanInputs {
                params: p,
                derived: dv,
                users: env.users(),
                beam,
            };
            let sensing_margin_db = self.config.margins.planner_sensing_margin_db;
            let orders = self.orders(env.slots_done() + depth + 1, p.k_users);
            let mut next = Vec::new();
            for node in &frontier {
                let reduction = KfGreedy::reductions_at(node.slot + 1, node.generation, &node.aoi);
                for q in KfGreedy::candidates(node.uav, beam, dv.uav_step_max_m, p.area_m) {
                    for order in &orders {
                        let plan = self.greedy.plan_from(
                            &at,
                            q,
                            &reduction,
                            sensing_margin_db,
                            order.as_deref(),
                        );
                        let first = if depth == 0 {
                            self.roots.push(plan.clone());
                            self.roots.len() - 1
                        } else {
                            node.first
                        };
                        next.push(self.advance(node, &plan, first));
                    }
                }
            }
            // Cheapest first; ties go to the earlier candidate (stable sort), as in KF-GREEDY.
            next.sort_by(|a, b| a.rank.total_cmp(&b.rank));
            if depth + 1 < horizon {
                next.truncate(self.config.beam_width.max(1));
            }
            frontier = next;
        }
        let best = frontier[0].first;
        // Among first moves whose best leaf ties, the one that needs less power (KF-GREEDY's
        // last criterion).
        let best_cost = frontier[0].rank;
        let chosen = frontier
            .iter()
            .filter(|n| n.rank == best_cost)
            .map(|n| n.first)
            .min_by(|&a, &b| {
                self.roots[a]
                    .power_needed
                    .total_cmp(&self.roots[b].power_needed)
            })
            .unwrap_or(best);
        self.roots[chosen].clone()
    }
}

impl Policy for KfLookahead {
    fn reset(&mut self, seed: u64) {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
        self.rng.set_stream(STREAM_PLANNER);
    }
    fn decide(&mut self, env: &IsacEnv, out: &mut Decision) {
        let plan = self.plan(env);
        KfGreedy::write_decision(env, &plan, out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::baselines::test_support::served_users_meet_the_threshold;
    use crate::episode::run_episode;
    use crate::params::SystemParams;

    #[test]
    fn served_users_meet_the_threshold_and_the_planner_is_deterministic() {
        let params = SystemParams {
            k_users: 9,
            n_slots: 20,
            ..SystemParams::default()
        };
        let mut env = IsacEnv::new(params).unwrap();
        let a = served_users_meet_the_threshold(&mut env, &mut KfLookahead::default(), 100);
        let b = run_episode(&mut env, &mut KfLookahead::default(), 100, |_| {}).unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn a_one_slot_horizon_is_kf_greedy() {
        let params = SystemParams {
            k_users: 9,
            n_slots: 30,
            ..SystemParams::default()
        };
        let mut env = IsacEnv::new(params).unwrap();
        let one = LookaheadConfig {
            horizon: 1,
            ..LookaheadConfig::default()
        };
        for seed in [100, 101, 102] {
            let g = run_episode(&mut env, &mut KfGreedy::default(), seed, |_| {}).unwrap();
            let l =
                run_episode(&mut env, &mut KfLookahead::new(one.clone()), seed, |_| {}).unwrap();
            assert_eq!(g.mean_aoi, l.mean_aoi, "seed {seed}");
        }
    }

    #[test]
    fn the_predicted_outcome_follows_the_aoi_recursion() {
        let la = KfLookahead::default();
        let node = Node {
            uav: [0.0, 0.0],
            aoi: vec![3, 1, 5],
            generation: 4,
            slot: 5,
            cost: 0.0,
            rank: 0.0,
            first: 0,
        };
        let plan = Plan {
            uav: [1.0, 0.0],
            senses: false,
            aoi_reduction: 0,
            power_needed: 0.0,
            rho_target: 1e-9,
            rho_users: vec![0.5, 0.0, 0.5],
        };
        // Slot 6 delivers the state of slot 4: age 2 for the served users, +1 for the other.
        let next = la.advance(&node, &plan, 7);
        assert_eq!(next.aoi, vec![2, 2, 2]);
        assert_eq!((next.generation, next.slot, next.first), (4, 6, 7));
        assert_eq!(next.cost, 6.0 + la.config.sensing_penalty * 3.0);
    }
}
