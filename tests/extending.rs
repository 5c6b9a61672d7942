//! The "How to add…" lists of docs/EXTENDING.md, checked: a forgotten file in any of them fails a test here
//! that names what is missing, and a learner of a third kind plugs into the one training driver
//! (validation, keep-best, checkpoints) without a loop of its own.

use std::path::Path;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use uav_isac::agents::algo::TensorSpec;
use uav_isac::agents::checkpoint::{Checkpoint, Persist};
use uav_isac::agents::driver::{drive, Checkpointing, Feed, Hooks, Learner, Trained};
use uav_isac::agents::policy::{LearnedPolicy, PolicyShape};
use uav_isac::agents::validation::Validation;
use uav_isac::agents::{Algo, AlgoConfig, Algorithm, Hyperparams};
use uav_isac::env::pendulum::Pendulum;
use uav_isac::env::Env;
use uav_isac::error::{RlError, RlResult};
use uav_isac::figures::FIGURES;
use uav_isac::nn::Mlp;
use uav_isac::nn::Precision;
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

/// A scheme's name is written in its own files only: its descriptor
/// (`crates/lab/src/schemes/<name>.rs`), its policy or learner (`crates/sim/src/baselines/`,
/// `crates/rl/src/agents/`, `crates/sim/src/bound`), never elsewhere in non-test code; everything
/// else reaches it through the registry. So adding a scheme touches its own files and one
/// registry line.
#[test]
fn a_scheme_is_named_only_in_its_own_files() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    // Occurrences that are not the scheme: R-SAC's configuration has a field `sac` (its inner
    // SAC), which its checks name.
    let not_the_scheme = [("crates/rl/src/agents/rsac.rs", "sac")];
    let mut files = Vec::new();
    for dir in [
        "src",
        "crates/sim/src",
        "crates/rl/src",
        "crates/lab/src",
        "python/src",
    ] {
        rust_files(&root.join(dir), &mut files);
    }
    assert!(files.len() > 50, "found only {} source files", files.len());
    let mut stray = Vec::new();
    for path in &files {
        let rel = path
            .strip_prefix(root)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        let text = std::fs::read_to_string(path).unwrap();
        // Unit tests are fixtures, not the code that reaches a scheme.
        let code = text.split("#[cfg(test)]").next().unwrap_or("");
        for s in Scheme::all() {
            let own = s.name().replace('-', "_");
            let own_file = [
                format!("crates/lab/src/schemes/{own}.rs"),
                format!("crates/sim/src/baselines/{own}.rs"),
                format!("crates/sim/src/baselines/{own}/"),
                format!("crates/rl/src/agents/{own}.rs"),
                format!("crates/rl/src/agents/{own}/"),
                format!("crates/sim/src/{own}.rs"),
                format!("crates/sim/src/{own}/"),
            ]
            .iter()
            .any(|f| rel == *f || (f.ends_with('/') && rel.starts_with(f.as_str())));
            let quoted = format!("\"{}\"", s.name());
            if !own_file && !not_the_scheme.contains(&(rel.as_str(), s.name())) {
                for (n, line) in code.lines().enumerate() {
                    if line.contains(&quoted) && !line.trim_start().starts_with("//") {
                        stray.push(format!("{rel}:{}: {}", n + 1, line.trim()));
                    }
                }
            }
        }
    }
    assert!(
        stray.is_empty(),
        "scheme names outside their own files (use the descriptor, e.g. \
         `schemes::sac::SCHEME.name`):\n{}",
        stray.join("\n")
    );
}

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let path = e.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|x| x == "rs") {
            out.push(path);
        }
    }
}

/// A learner: its algorithm's name, default configuration, scheme and the manifest of what its
/// run directory holds, which must match what training writes.
#[test]
fn every_learner_is_registered_everywhere() {
    for algo in uav_isac::agents::BUILTIN {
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
        // Small networks and batches, set by name as a sweep file or `--hp` would.
        let mut small = cfg.with_profile(Some(&[8]), None);
        for (name, v) in [
            ("batch_size", "8"),
            ("learning_starts", "5"),
            ("embed", "4"),
        ] {
            if let Ok(c) = small.with_field(name, uav_isac::yaml::parse_value(v).unwrap()) {
                small = c;
            }
        }
        let params = SystemParams {
            n_slots: 10,
            ..SystemParams::default()
        };
        let run = uav_isac::agents::run::run_config(small, params, 2, 0).unwrap();
        uav_isac::runs::train_to_dir(&run, &dir, &mut |_| {}, &Default::default()).unwrap();
        // Loading checks every tensor against the registry's manifest.
        let (policy, _) = LearnedPolicy::load(&dir).unwrap();
        assert_eq!(policy.learner, algo.learner());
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
    step_size: f32,
}

impl<E: Env> RandomSearch<E> {
    fn new(env: E, seed: u64, step_size: f64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let policy = Mlp::new(&[env.obs_dim(), env.act_dim()], &mut rng);
        RandomSearch {
            env,
            policy,
            best_return: f64::NEG_INFINITY,
            rng,
            steps: 0,
            seed_base: 7_000,
            step_size: step_size as f32,
        }
    }
}

/// The toy learner's hyperparameters.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
struct RandomSearchConfig {
    /// Half-width of the uniform perturbation of every parameter.
    step_size: f64,
    /// Periodic validation and keep-best.
    validation: Validation,
}

impl Default for RandomSearchConfig {
    fn default() -> Self {
        RandomSearchConfig {
            step_size: 0.1,
            validation: Validation {
                every_episodes: 2,
                episodes: 2,
                keep_best: true,
            },
        }
    }
}

/// The toy learner in the registry: its own file (here) and one `register` call.
struct RandomSearchAlgorithm;

const RANDOM_SEARCH: Algo = Algo::of(&RandomSearchAlgorithm);

impl Hyperparams for RandomSearchConfig {
    const ALGO: Algo = RANDOM_SEARCH;
    fn hidden(&self) -> &[usize] {
        &[]
    }
    fn validation(&self) -> &Validation {
        &self.validation
    }
    fn validation_mut(&mut self) -> &mut Validation {
        &mut self.validation
    }
    fn set_profile(&mut self, _hidden: Option<&[usize]>, _precision: Option<Precision>) {}
    fn validate_values(&self) -> RlResult<()> {
        if !(self.step_size > 0.0 && self.step_size.is_finite()) {
            return Err(RlError::param(
                "randsearch.step_size",
                self.step_size,
                "must be finite and > 0",
            ));
        }
        self.validation.validate("randsearch")
    }
    fn validate(&self) -> RlResult<()> {
        self.validate_values()
    }
}

impl Algorithm for RandomSearchAlgorithm {
    type Config = RandomSearchConfig;
    type Agent = (Mlp, usize);
    const NAME: &'static str = "randsearch";

    fn deterministic(mu: f32) -> f32 {
        mu.clamp(-1.0, 1.0)
    }
    fn actor_outputs(act_dim: usize) -> usize {
        act_dim
    }
    fn train<E: Env + Clone + 'static>(
        cfg: &RandomSearchConfig,
        env: &E,
        max_steps: usize,
        seed: u64,
        hooks: Hooks,
    ) -> RlResult<Trained<(Mlp, usize)>> {
        let learner = RandomSearch::new(env.clone(), seed, cfg.step_size);
        let t = drive(learner, env.clone(), &cfg.validation, max_steps, hooks)?;
        Ok(Trained {
            agent: (t.agent, env.act_dim()),
            final_policy: t.final_policy,
            records: t.records,
            resumed_at: t.resumed_at,
        })
    }
    fn policy((actor, act_dim): &(Mlp, usize)) -> LearnedPolicy {
        LearnedPolicy::new(RANDOM_SEARCH, actor.clone(), *act_dim)
    }
    fn save((actor, _): &(Mlp, usize), path: &Path) -> RlResult<()> {
        let mut t = uav_isac::nn::store::Tensors::new();
        uav_isac::nn::store::mlp_tensors("actor", actor, &mut t);
        uav_isac::nn::store::save(path, &t)
    }
    fn policy_tensors(_: &RandomSearchConfig, obs_dim: usize, act_dim: usize) -> Vec<TensorSpec> {
        uav_isac::agents::algo::mlp_tensors("actor", &[obs_dim, act_dim])
    }
    fn load_policy(
        _: &RandomSearchConfig,
        shape: &PolicyShape,
        tensors: &uav_isac::nn::store::Tensors,
        path: &Path,
    ) -> RlResult<LearnedPolicy> {
        LearnedPolicy::load_mlp(shape, tensors, path)
    }
}

/// Registered once, the toy learner is a learner like the built-in ones: trained on the ISAC
/// environment into a run directory, its `config.yaml` naming it, its policy loaded back and
/// checked against its manifest, and its section and episodes read from a sweep file.
#[test]
fn a_registered_learner_trains_saves_and_loads_like_a_built_in_one() {
    let sweep = |learner: &str| {
        format!(
            "name: toy\nschemes: [kf-rand]\nprofiles:\n  tiny: {{{learner}_episodes: 3, eval_episodes: 2}}\n{learner}: {{step_size: 0.5}}\n"
        )
    };
    let unregistered = uav_isac::sweep::SweepFile::from_str(&sweep("unknownsearch"), "toy.yaml")
        .expect_err("an unregistered learner's keys are refused")
        .to_string();
    assert!(unregistered.contains("unknownsearch"), "{unregistered}");
    uav_isac::agents::register(RANDOM_SEARCH).unwrap();
    uav_isac::agents::register(RANDOM_SEARCH).expect("registering twice is a no-op");
    assert_eq!("randsearch".parse::<Algo>().unwrap(), RANDOM_SEARCH);
    let file = uav_isac::sweep::SweepFile::from_str(&sweep("randsearch"), "toy.yaml").unwrap();
    assert_eq!(
        file.profiles()["tiny"]
            .episodes(RANDOM_SEARCH, "tiny")
            .unwrap(),
        3
    );
    assert_eq!(
        file.overrides(RANDOM_SEARCH)["step_size"].as_f64(),
        Some(0.5)
    );

    let cfg = AlgoConfig::new(RandomSearchConfig::default())
        .with_assignments(&["step_size=0.2".to_string()])
        .unwrap();
    let params = SystemParams {
        n_slots: 8,
        ..SystemParams::default()
    };
    let run = uav_isac::agents::run::run_config(cfg, params, 4, 1).unwrap();
    let dir = std::env::temp_dir().join(format!("uav-isac-ext-toy-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let outcome =
        uav_isac::runs::train_to_dir(&run, &dir, &mut |_| {}, &Default::default()).unwrap();
    assert_eq!(outcome.records.len(), 4);
    let text = std::fs::read_to_string(dir.join("config.yaml")).unwrap();
    assert!(text.starts_with("algo: randsearch\n"), "{text}");
    assert!(text.contains("randsearch:\n  step_size: 0.2"), "{text}");
    let (policy, loaded) = LearnedPolicy::load(&dir).unwrap();
    assert_eq!(policy.learner, RANDOM_SEARCH.learner());
    assert_eq!(loaded, run);
    let _ = std::fs::remove_dir_all(&dir);
}

impl<E: Env> Learner for RandomSearch<E> {
    type Snapshot = Mlp;
    type Agent = Mlp;

    fn advance(&mut self, max_steps: usize, feed: &mut Feed) -> RlResult<()> {
        let mut trial = self.policy.clone();
        for p in trial.params.iter_mut() {
            *p += self.step_size * self.rng.random_range(-1.0f32..1.0);
        }
        let mut actor = LearnedPolicy::new(RANDOM_SEARCH, trial.clone(), self.env.act_dim());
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
    fn load_from(&mut self, ck: &Checkpoint, _episodes: usize) -> RlResult<()> {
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
        LearnedPolicy::new(RANDOM_SEARCH, p.clone(), self.env.act_dim())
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
            RandomSearch::new(Pendulum::default(), 3, 0.1),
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
    assert!(matches!(err, RlError::Interrupted { .. }), "{err}");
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
