//! The "How to add…" lists of docs/EXTENDING.md, checked: a forgotten file in any of them fails a test here
//! that names what is missing, and a learner of a third kind plugs into the one training driver
//! (validation, keep-best, checkpoints) without a loop of its own.

use std::path::Path;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use uav_isac::agents::checkpoint::{Checkpoint, Persist};
use uav_isac::agents::driver::{drive, Checkpointing, Feed, Hooks, Learner};
use uav_isac::agents::policy::LearnedPolicy;
use uav_isac::agents::validation::Validation;
use uav_isac::agents::{Algo, AlgoConfig};
use uav_isac::env::pendulum::Pendulum;
use uav_isac::env::Env;
use uav_isac::figures::FIGURES;
use uav_isac::nn::Mlp;
use uav_isac::params::{SystemParams, PARAM_DOCS};
use uav_isac::schemes::Scheme;

/// A scheme: its registry entry, a figure style, and — learned or baseline — something that acts.
#[test]
fn every_scheme_is_complete() {
    for s in Scheme::all() {
        let _style = uav_isac::figures::style::scheme_style(s);
        assert_eq!(s.name().parse::<Scheme>().unwrap().name(), s.name());
        match s.algo() {
            Some(algo) => assert_eq!(
                algo.name(),
                s.name(),
                "a learned scheme is named after its algorithm"
            ),
            None if s.is_bound() => {
                assert!(s.baseline().is_err(), "{s}: the bound has no policy")
            }
            None => assert!(s.baseline().is_ok(), "{s}: a baseline must make its policy"),
        }
    }
    // Every scheme a shipped sweep file names is registered.
    for f in std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps")).unwrap() {
        let path = f.unwrap().path();
        let file = uav_isac::sweep::SweepFile::load(&path).unwrap();
        for s in &file.schemes {
            assert!(
                s.parse::<Scheme>().is_ok(),
                "{}: unknown scheme {s}",
                path.display()
            );
        }
    }
}

/// A learner: its algorithm's name, default configuration, scheme and the manifest of what its
/// run directory holds, which must match what training writes.
#[test]
fn every_learner_is_registered_everywhere() {
    for algo in Algo::ALL {
        let cfg = algo.default_config();
        assert_eq!(cfg.algo(), algo);
        assert_eq!(algo.name().parse::<Algo>().unwrap(), algo);
        assert!(
            Scheme::all().any(|s| s.algo() == Some(algo)),
            "{} has no scheme",
            algo.name()
        );
        let dir = std::env::temp_dir().join(format!(
            "uav-isac-ext-{}-{}",
            algo.name(),
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        let small = match cfg {
            AlgoConfig::Sac(c) => AlgoConfig::Sac(uav_isac::agents::sac::SacConfig {
                hidden: vec![8, 8],
                batch_size: 8,
                learning_starts: 5,
                ..c
            }),
            AlgoConfig::A2c(c) => AlgoConfig::A2c(uav_isac::agents::a2c::A2cConfig {
                hidden: vec![8, 8],
                ..c
            }),
            AlgoConfig::Rsac(c) => AlgoConfig::Rsac(uav_isac::agents::rsac::RsacConfig {
                hidden: vec![8],
                embed: 4,
                batch_size: 8,
                ..c
            }),
        };
        let params = SystemParams {
            n_slots: 10,
            ..SystemParams::default()
        };
        let run = uav_isac::agents::run::run_config(small, params, 2, 0).unwrap();
        uav_isac::runs::train_to_dir(&run, &dir, &mut |_| {}, &Default::default()).unwrap();
        // Loading checks every tensor against the registry's manifest.
        let (policy, _) = LearnedPolicy::load(&dir).unwrap();
        assert_eq!(policy.algo, algo);
    }
}

/// A figure: its registry entry names a sweep that is shipped.
#[test]
fn every_figure_has_its_sweep() {
    for f in FIGURES {
        let sweep = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("sweeps/{}.yaml", f.sweep));
        assert!(
            sweep.is_file(),
            "figure {} needs {}",
            f.name,
            sweep.display()
        );
    }
}

/// A parameter: a field of SystemParams, a row of PARAM_DOCS (units, meaning), and settable by
/// name as `--set` and sweep files do.
#[test]
fn every_parameter_is_documented_and_settable() {
    let p = SystemParams::default();
    let mut fields = uav_isac::yaml::field_names(&p);
    for (name, _) in SystemParams::left_out_at_default() {
        assert!(!fields.iter().any(|f| f == name), "{name} is serialised");
        fields.push(name.to_string());
    }
    for name in &fields {
        assert!(
            PARAM_DOCS.iter().any(|d| d.0 == name),
            "{name} has no PARAM_DOCS row"
        );
        let value = p.value(name).unwrap();
        let mut q = p.clone();
        q.set_value(name, value)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(q, p, "{name} does not round-trip");
    }
    for d in PARAM_DOCS {
        assert!(
            fields.iter().any(|f| f == d.0),
            "PARAM_DOCS row {} names no field",
            d.0
        );
    }
}

/// A learner of a third kind: random search on a linear policy, one perturbation per episode,
/// kept when its return is higher. Everything around it — budget, curve, validation, keep-best,
/// checkpoints and resume — is the driver's.
struct RandomSearch<E> {
    env: E,
    policy: Mlp,
    best_return: f64,
    rng: ChaCha8Rng,
    steps: usize,
    seed_base: u64,
}

impl<E: Env> RandomSearch<E> {
    fn new(env: E, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let policy = Mlp::new(&[env.obs_dim(), env.act_dim()], &mut rng);
        RandomSearch {
            env,
            policy,
            best_return: f64::NEG_INFINITY,
            rng,
            steps: 0,
            seed_base: 7_000,
        }
    }
}

impl<E: Env> Learner for RandomSearch<E> {
    type Snapshot = Mlp;
    type Agent = Mlp;

    fn advance(&mut self, max_steps: usize, feed: &mut Feed) -> uav_isac::Result<()> {
        let mut trial = self.policy.clone();
        for p in trial.params.iter_mut() {
            *p += 0.1 * self.rng.random_range(-1.0f32..1.0);
        }
        let mut actor = LearnedPolicy::new(Algo::A2c, trial.clone(), self.env.act_dim());
        let (mut obs, mut next, mut action) = (
            vec![0f32; self.env.obs_dim()],
            vec![0f32; self.env.obs_dim()],
            vec![0f32; self.env.act_dim()],
        );
        self.env
            .reset(self.seed_base + feed.episodes() as u64, &mut obs);
        let (mut ret, mut len) = (0.0, 0);
        while self.steps < max_steps {
            actor.act(&obs, &mut action);
            let out = self.env.step(&action, &mut next)?;
            (ret, len, self.steps) = (ret + out.reward, len + 1, self.steps + 1);
            std::mem::swap(&mut obs, &mut next);
            if out.terminated || out.truncated {
                break;
            }
        }
        if ret > self.best_return {
            (self.best_return, self.policy) = (ret, trial);
        }
        feed.episode_done(self.steps, ret, len);
        Ok(())
    }
    fn steps(&self) -> usize {
        self.steps
    }
    fn at_rest(&self) -> bool {
        true
    }
    fn save_to(&self, ck: &mut Checkpoint) {
        self.policy.save_to(ck, "policy");
        self.rng.save_to(ck, "rng");
        ck.put_f64("best_return", &[self.best_return]);
    }
    fn load_from(&mut self, ck: &Checkpoint, _episodes: usize) -> uav_isac::Result<()> {
        self.policy.load_from(ck, "policy")?;
        self.rng.load_from(ck, "rng")?;
        self.best_return = ck.f64("best_return", Some(1))?[0];
        self.steps = ck.usize("step")?;
        Ok(())
    }
    fn snapshot(&self) -> Mlp {
        self.policy.clone()
    }
    fn policy(&self) -> LearnedPolicy {
        self.policy_of(&self.policy)
    }
    fn policy_of(&self, p: &Mlp) -> LearnedPolicy {
        LearnedPolicy::new(Algo::A2c, p.clone(), self.env.act_dim())
    }
    fn finish(self, best: Option<Mlp>) -> Mlp {
        best.unwrap_or(self.policy)
    }
}

#[test]
fn a_third_learner_runs_under_the_one_driver() {
    let validation = Validation {
        every_episodes: 2,
        episodes: 2,
        keep_best: true,
    };
    let steps = 6 * 200;
    let run = |checkpointing: Option<&Checkpointing>| {
        let hooks = Hooks {
            on_episode: &mut |_| {},
            checkpointing,
            probe: None,
        };
        drive(
            RandomSearch::new(Pendulum::default(), 3),
            Pendulum::default(),
            &validation,
            steps,
            hooks,
        )
    };
    let plain = run(None).unwrap();
    assert_eq!(plain.records.len(), 6);
    assert!(
        plain
            .records
            .iter()
            .filter(|r| r.eval_return.is_finite())
            .count()
            >= 3
    );
    // Interrupted after its first checkpoint, then resumed: the same curve and policy.
    let dir = std::env::temp_dir().join(format!("uav-isac-ext-rs-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(true));
    let ck = Checkpointing {
        path: dir.join("checkpoint.safetensors"),
        every: std::time::Duration::ZERO,
        stop: stop.clone(),
        fingerprint: "random search".into(),
    };
    let err = run(Some(&ck)).expect_err("the stop flag interrupts the run");
    assert!(matches!(err, uav_isac::Error::Interrupted { .. }), "{err}");
    stop.store(false, std::sync::atomic::Ordering::Relaxed);
    let resumed = run(Some(&ck)).unwrap();
    assert_eq!(resumed.resumed_at, Some(1));
    let strip = |r: &[uav_isac::agents::train::EpisodeRecord]| -> Vec<(usize, u64, u64)> {
        let bits = |x: &uav_isac::agents::train::EpisodeRecord| {
            (
                x.env_steps,
                x.episode_return.to_bits(),
                x.eval_return.to_bits(),
            )
        };
        r.iter().map(bits).collect()
    };
    assert_eq!(strip(&resumed.records), strip(&plain.records));
    assert_eq!(resumed.agent.params, plain.agent.params);
}
