//! KF-SEARCH (ours, not in the paper): the deepest causal planner we run, the upper side of
//! the sandwich whose lower side is the bound (docs/MODEL.md, "KF-SEARCH"). It sees exactly
//! what KF-GREEDY sees and is KF-LOOKAHEAD's beam search with one budget knob b: a horizon of
//! b + 1 slots, 3b nodes kept per depth, every candidate move tried with b user orders (
//! KF-GREEDY's and b − 1 that break ties of reduction at random), and least power inside the
//! path cost. The plans per slot grow as b³, so the budget is a cost knob; `uav-isac bench
//! search` measures where more of it stops lowering the AoI.

use super::kf_greedy::PlannerMargins;
use super::kf_lookahead::{KfLookahead, LookaheadConfig};
use super::Policy;
use crate::env::{Decision, IsacEnv};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Slots of age per unit of power share in the path cost: small enough never to outweigh a
/// slot of age of one user (a share is at most 1), so it only breaks ties, as KF-GREEDY's
/// least-power criterion does (without it, wider searches chose among equal predicted costs
/// at random and lost: docs/MODEL.md).
pub const POWER_WEIGHT: f64 = 0.01;

/// The budget levels `budget` may take.
pub const BUDGETS: std::ops::RangeInclusive<u32> = 1..=8;

/// KF-SEARCH's settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SearchConfig {
    /// b: a horizon of b + 1 slots, 3b nodes kept per depth, b user orders (in [`BUDGETS`]).
    pub budget: u32,
}

impl Default for SearchConfig {
    fn default() -> Self {
        SearchConfig { budget: 2 }
    }
}

impl SearchConfig {
    /// Name, unit and meaning of every setting.
    pub const DOCS: &'static [(&'static str, &'static str, &'static str)] = &[(
        "budget",
        "-",
        "KF-SEARCH budget level b (1..=8): a horizon of b + 1 slots, 3b nodes per depth, b user orders",
    )];

    /// Settings from YAML text (any subset of the keys; `origin` names it in errors), checked.
    pub fn from_yaml(text: &str, origin: &str) -> Result<Self> {
        let config: SearchConfig = crate::yaml::parse(text, origin)?;
        config.validate()?;
        Ok(config)
    }

    /// Refuses a budget outside [`BUDGETS`], naming the key and the range.
    pub fn validate(&self) -> Result<()> {
        if !BUDGETS.contains(&self.budget) {
            return Err(Error::param(
                "kf-search.budget",
                self.budget,
                format!(
                    "the budget level must be in {}..={} (a horizon of b + 1 slots, 3b nodes per depth, b user orders)",
                    BUDGETS.start(),
                    BUDGETS.end()
                ),
            ));
        }
        Ok(())
    }

    /// The look-ahead this budget runs with `margins`: KF-LOOKAHEAD's path cost, deeper and
    /// wider.
    pub fn lookahead(&self, margins: PlannerMargins) -> LookaheadConfig {
        let b = self.budget as usize;
        LookaheadConfig {
            horizon: b + 1,
            beam_width: 3 * b,
            tie_orders: b - 1,
            power_weight: POWER_WEIGHT,
            margins,
            ..LookaheadConfig::default()
        }
    }
}

/// KF-SEARCH at a budget.
#[derive(Debug, Clone)]
pub struct KfSearch {
    inner: KfLookahead,
}

impl KfSearch {
    /// The planner with `config` and the planners' `margins` (validate both first).
    pub fn new(config: &SearchConfig, margins: PlannerMargins) -> Self {
        KfSearch {
            inner: KfLookahead::new(config.lookahead(margins)),
        }
    }
}

impl Default for KfSearch {
    fn default() -> Self {
        KfSearch::new(&SearchConfig::default(), PlannerMargins::default())
    }
}

impl Policy for KfSearch {
    fn reset(&mut self, seed: u64) {
        self.inner.reset(seed);
    }
    fn decide(&mut self, env: &IsacEnv, out: &mut Decision) {
        self.inner.decide(env, out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::baselines::test_support::served_users_meet_the_threshold;
    use crate::params::SystemParams;

    #[test]
    fn served_users_meet_the_threshold_and_the_search_is_deterministic() {
        let params = SystemParams {
            k_users: 9,
            n_slots: 12,
            ..SystemParams::default()
        };
        let mut env = IsacEnv::new(params).unwrap();
        // Budget 2 draws tie orders: the same seed gives the same episode.
        let config = SearchConfig { budget: 2 };
        let a = served_users_meet_the_threshold(
            &mut env,
            &mut KfSearch::new(&config, Default::default()),
            100,
        );
        let b = crate::episode::run_episode(
            &mut env,
            &mut KfSearch::new(&config, Default::default()),
            100,
            |_| {},
        )
        .unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn a_budget_outside_its_range_is_refused_by_name() {
        for text in ["budget: 0", "budget: 9"] {
            let err = SearchConfig::from_yaml(text, "s.yaml")
                .unwrap_err()
                .to_string();
            assert!(
                err.contains("kf-search.budget") && err.contains("1..=8"),
                "{err}"
            );
        }
        let err = SearchConfig::from_yaml("horizon: 3", "s.yaml")
            .unwrap_err()
            .to_string();
        assert!(err.contains("horizon"), "{err}");
        assert_eq!(
            SearchConfig::from_yaml("budget: 2", "s.yaml")
                .unwrap()
                .budget,
            2
        );
    }
}
