//! The `uav-isac` command line: a thin layer over the library. Errors are printed with their
//! full cause chain and exit non-zero: 1 for an error, 75 ([`EXIT_INTERRUPTED`]) when a
//! signal stopped training after a checkpoint — run the same command again to resume.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand};

use uav_isac::agents::a2c::A2cConfig;
use uav_isac::agents::policy::LearnedPolicy;
use uav_isac::agents::run::{checkpoint_path, run_config, train_to_dir, CheckpointOptions};
use uav_isac::agents::sac::SacConfig;
use uav_isac::agents::train::{evaluate_returns, train_a2c, train_sac, EpisodeRecord};
use uav_isac::agents::{hyper, Algo};
use uav_isac::baselines::Policy;
use uav_isac::env::pendulum::Pendulum;
use uav_isac::eval::{episodes_frame, eval_seeds, evaluate, summarize};
use uav_isac::schemes::Scheme;
use uav_isac::sweep::collect::collect;
use uav_isac::sweep::exec::{
    describe, parse_shard, run_sweep, shard_jobs, ExecOptions, ProgressMode,
};
use uav_isac::sweep::job::Layout;
use uav_isac::sweep::SweepFile;
use uav_isac::{bench, io, trace, yaml, SystemParams};

/// Exit code of a run stopped by SIGTERM/SIGUSR1/SIGINT after saving its checkpoint
/// (EX_TEMPFAIL: "try again"); the Slurm scripts requeue a task that exits with it.
use uav_isac::sweep::slurm::EXIT_INTERRUPTED;

/// The stop flag, set by SIGTERM, SIGUSR1 and SIGINT; a second SIGINT exits at once.
fn stop_flag() -> Result<Arc<AtomicBool>> {
    use signal_hook::consts::{SIGINT, SIGTERM, SIGUSR1};
    let flag = Arc::new(AtomicBool::new(false));
    signal_hook::flag::register_conditional_shutdown(SIGINT, 130, flag.clone())?;
    for sig in [SIGINT, SIGTERM, SIGUSR1] {
        signal_hook::flag::register(sig, flag.clone())?;
    }
    Ok(flag)
}

/// `--checkpoint-every SECONDS`, checked.
fn checkpoint_interval(every_s: f64) -> Result<std::time::Duration> {
    anyhow::ensure!(
        every_s.is_finite() && (0.0..=1e7).contains(&every_s),
        "invalid --checkpoint-every {every_s}: valid range 0..=10000000 seconds (0: every episode)"
    );
    Ok(std::time::Duration::from_secs_f64(every_s))
}

/// `--checkpoint-every SECONDS` as options with the process's stop flag (installs the signal
/// handlers).
fn checkpoint_options(every_s: f64) -> Result<CheckpointOptions> {
    Ok(CheckpointOptions {
        every: checkpoint_interval(every_s)?,
        stop: stop_flag()?,
    })
}

/// A sweep that stopped on a signal with jobs left (exit code [`EXIT_INTERRUPTED`]).
#[derive(Debug)]
struct SweepInterrupted(String);

impl std::fmt::Display for SweepInterrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for SweepInterrupted {}

/// `sweep --slurm`: writes the scripts and submits them or prints the commands; with
/// `--dry-run` only prints the scripts.
fn submit_slurm(
    exp: &uav_isac::sweep::spec::Expanded,
    file: &std::path::Path,
    profile: &str,
    layout: &Layout,
    a: &SlurmArgs,
    checkpoint_every: f64,
    dry_run: bool,
) -> Result<()> {
    use uav_isac::sweep::slurm;
    checkpoint_interval(checkpoint_every)?;
    let opts = slurm::SlurmOptions {
        partition: a.partition.clone(),
        account: a.account.clone(),
        extra: a.sbatch_arg.clone(),
        time: a.time.clone(),
        cpus_per_task: a.cpus_per_task,
        max_parallel: a.max_parallel,
        shards: a.shards,
        checkpoint_every_s: checkpoint_every,
        signal_lead_s: a.signal_lead,
        binary: std::env::current_exe().context("locating the uav-isac binary")?,
        workdir: std::env::current_dir().context("reading the working directory")?,
    };
    let plan = slurm::plan(exp, file, profile, layout, &opts)?;
    let summary = format!(
        "sweep={} profile={profile} shards={} array_tasks={} pending_jobs={}",
        exp.name,
        plan.n_shards,
        plan.tasks.len(),
        plan.pending_jobs
    );
    if dry_run {
        println!(
            "# {}
{}",
            plan.array_path().display(),
            plan.array_script
        );
        println!(
            "# {}
{}",
            plan.collect_path().display(),
            plan.collect_script
        );
        println!("{summary}");
        return Ok(());
    }
    slurm::write(&plan)?;
    println!("wrote {}", plan.array_path().display());
    println!("wrote {}", plan.collect_path().display());
    println!("{summary}");
    if a.submit {
        let (array, collect) = slurm::submit(&plan)?;
        if let Some(id) = array {
            println!("array_job={id}");
        }
        println!("collect_job={collect}");
        println!("logs: {}", plan.logs().display());
    } else {
        for c in slurm::commands(&plan) {
            println!("{c}");
        }
    }
    Ok(())
}

/// Evaluation episodes of the Pendulum validation use seeds 1e9, 1e9 + 1, … (never trained on).
const PENDULUM_EVAL_SEED: u64 = 1_000_000_000;

#[derive(Parser)]
#[command(
    name = "uav-isac",
    version,
    about = "AoI minimisation in UAV-enabled ISAC systems: simulator, baselines, evaluation"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// System parameters: defaults of Table I, then a YAML file, then `--set` overrides.
#[derive(Args, Clone)]
struct ParamArgs {
    /// YAML file of parameter values (any subset; see `uav-isac params`).
    #[arg(long, value_name = "FILE")]
    params: Option<PathBuf>,
    /// Override one parameter, e.g. `--set k_users=9` (repeatable; YAML values).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    sets: Vec<String>,
}

impl ParamArgs {
    fn resolve(&self) -> Result<SystemParams> {
        self.resolve_over(SystemParams::default())
    }

    /// `default`, then the YAML file, then the overrides.
    fn resolve_over(&self, default: SystemParams) -> Result<SystemParams> {
        let base = match &self.params {
            Some(path) => SystemParams::from_yaml_file(path)?,
            None => default,
        };
        Ok(base.with_overrides(&self.sets)?)
    }
}

#[derive(Subcommand)]
enum Command {
    /// Print the resolved parameters as YAML, with units.
    Params {
        #[command(flatten)]
        p: ParamArgs,
    },
    /// Evaluate a scheme on the standard episodes (layout seeds 100, 101, ...).
    Evaluate {
        /// Scheme: sags, kf-rand, kf-follow, or sac / a2c with --policy.
        #[arg(long)]
        scheme: String,
        /// Run directory of a trained policy (for --scheme sac|a2c). Its training parameters
        /// are the base; --params/--set apply on top.
        #[arg(long, value_name = "DIR")]
        policy: Option<PathBuf>,
        /// Number of episodes (seeds 100 .. 100 + episodes - 1), 1..=100000.
        #[arg(long, default_value_t = 100)]
        episodes: usize,
        /// Write one row per episode to this Parquet file.
        #[arg(long, value_name = "FILE.parquet")]
        out: Option<PathBuf>,
        /// Worker threads (default: all cores). Results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        #[command(flatten)]
        p: ParamArgs,
    },
    /// Train SAC or A2C on the ISAC environment; writes DIR/policy.safetensors, DIR/config.yaml
    /// and DIR/curve.parquet.
    Train {
        /// Algorithm: sac or a2c.
        #[arg(long)]
        algo: String,
        /// Training episodes (each N slots; a fresh random layout per episode).
        #[arg(long)]
        episodes: usize,
        /// Run seed (initialisation, exploration, training layouts).
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Output run directory.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Hyperparameter overrides, e.g. `--hp batch_size=128` (repeatable; YAML values).
        #[arg(long = "hp", value_name = "NAME=VALUE")]
        hp: Vec<String>,
        /// YAML file of hyperparameters (any subset of the algorithm's fields).
        #[arg(long, value_name = "FILE")]
        hp_file: Option<PathBuf>,
        /// Progress display: auto (a bar when stderr is a terminal), always, never.
        #[arg(long, default_value = "auto")]
        progress: String,
        /// Seconds between checkpoints (DIR/checkpoint.safetensors; 0: every episode). A run
        /// stopped by SIGTERM/SIGUSR1/SIGINT checkpoints, exits with code 75, and the same
        /// command resumes it.
        #[arg(long, default_value_t = 300.0, value_name = "SECONDS")]
        checkpoint_every: f64,
        #[command(flatten)]
        p: ParamArgs,
    },
    /// Write the per-slot, per-user trace of one episode to Parquet.
    Trace {
        /// Scheme: sags, kf-rand or kf-follow.
        #[arg(long)]
        scheme: String,
        /// Episode seed (layout, target path, noise).
        #[arg(long)]
        seed: u64,
        /// Output Parquet file.
        #[arg(long, value_name = "FILE.parquet")]
        out: PathBuf,
        #[command(flatten)]
        p: ParamArgs,
    },
    /// Validate an agent on Gymnasium's Pendulum-v1: train, then 10 deterministic episodes.
    Pendulum {
        /// Algorithm: sac or a2c.
        #[arg(long)]
        algo: String,
        /// Training environment steps.
        #[arg(long, default_value_t = 20_000)]
        steps: usize,
        /// Run seed (network initialisation, exploration, episode seeds).
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Hyperparameter overrides, e.g. `--hp hidden=[64,64]` (repeatable; see docs).
        #[arg(long = "hp", value_name = "NAME=VALUE")]
        hp: Vec<String>,
    },
    /// Run a sweep file: expand it into jobs, run those not done, merge the tables.
    Sweep {
        /// Sweep file (YAML; see README "Sweep files").
        file: PathBuf,
        /// Budget profile: smoke, quick, paper, or one the file defines.
        #[arg(long, default_value = "quick")]
        profile: String,
        /// Parallel jobs (default: the number of cores); each job is single-threaded.
        #[arg(long)]
        jobs: Option<usize>,
        /// Results directory.
        #[arg(long, default_value = "results")]
        results: PathBuf,
        /// Rerun jobs that are already done.
        #[arg(long)]
        force: bool,
        /// List the jobs, their ids and status; run nothing.
        #[arg(long)]
        dry_run: bool,
        /// Run only slice I of N (0-based), e.g. `--shard 3/8`, for job arrays.
        #[arg(long, value_name = "I/N")]
        shard: Option<String>,
        /// Progress display: auto (bars on a terminal, log lines otherwise), always, never.
        #[arg(long, default_value = "auto")]
        progress: String,
        /// Seconds between checkpoints of a training job (RESULTS/runs/<id>/; 0: every
        /// episode). SIGTERM/SIGUSR1/SIGINT checkpoint and exit with code 75; rerun to resume.
        #[arg(long, default_value_t = 300.0, value_name = "SECONDS")]
        checkpoint_every: f64,
        #[command(flatten)]
        slurm: SlurmArgs,
    },
    /// Merge a sweep's finished job results into results/<name>.parquet (and _curves, _traces).
    Collect {
        /// Sweep file.
        file: PathBuf,
        /// Budget profile the jobs were run at.
        #[arg(long, default_value = "quick")]
        profile: String,
        /// Results directory.
        #[arg(long, default_value = "results")]
        results: PathBuf,
        /// Exit non-zero when some jobs are not done (after writing what there is).
        #[arg(long)]
        require_complete: bool,
    },
    /// Render the paper's figures (PNG and SVG) from the sweep tables.
    Figures {
        /// Results directory holding the merged sweep tables.
        #[arg(long, default_value = "results")]
        results: PathBuf,
        /// Output directory.
        #[arg(long, default_value = "figures")]
        out: PathBuf,
        /// Render only this figure (see README "Figures").
        #[arg(long)]
        only: Option<String>,
    },
    /// Print a sweep's mean AoI ± 95 % CI per scheme and value of a swept parameter (Markdown).
    Summary {
        /// Sweep name (reads RESULTS/<name>.parquet).
        sweep: String,
        /// The swept parameter to tabulate.
        #[arg(long)]
        param: String,
        /// Results directory.
        #[arg(long, default_value = "results")]
        results: PathBuf,
    },
    /// Rewrite the generated tables of Markdown files (between `<!-- table: ... -->` and
    /// `<!-- /table -->` markers) from the results; with --check, fail if any is out of date.
    Docs {
        /// Markdown files.
        #[arg(default_values = ["README.md", "docs/REPRODUCTION.md"])]
        files: Vec<PathBuf>,
        /// Results directory.
        #[arg(long, default_value = "results")]
        results: PathBuf,
        /// Change nothing; exit non-zero when a table differs from what the results give.
        #[arg(long)]
        check: bool,
    },
    /// Benchmarks that print `<name> <value>` lines.
    Bench {
        #[command(subcommand)]
        what: BenchWhat,
    },
}

/// `sweep --slurm`: write (and with --submit, submit) an sbatch job array of shards.
#[derive(Args)]
struct SlurmArgs {
    /// Write an sbatch job array under RESULTS/slurm/<sweep>/ instead of running here.
    #[arg(long)]
    slurm: bool,
    /// Slurm partition.
    #[arg(long, requires = "slurm")]
    partition: Option<String>,
    /// Slurm account to charge.
    #[arg(long, requires = "slurm")]
    account: Option<String>,
    /// Any further sbatch option, written as an #SBATCH line in both scripts (repeatable),
    /// e.g. `--sbatch-arg=--qos=long --sbatch-arg=--mem-per-cpu=2G`.
    #[arg(
        long = "sbatch-arg",
        value_name = "--OPTION[=VALUE]",
        requires = "slurm",
        allow_hyphen_values = true
    )]
    sbatch_arg: Vec<String>,
    /// Time limit of each array task, HH:MM:SS or D-HH:MM:SS.
    #[arg(long, default_value = "04:00:00", requires = "slurm")]
    time: String,
    /// CPUs per array task (the task runs that many jobs at once).
    #[arg(long, default_value_t = 1, requires = "slurm")]
    cpus_per_task: usize,
    /// Most array tasks running at once.
    #[arg(long, requires = "slurm")]
    max_parallel: Option<usize>,
    /// Number of shards (default: one per training or baseline job group, at most 1000).
    #[arg(long, requires = "slurm")]
    shards: Option<usize>,
    /// Seconds before the time limit at which a task checkpoints and requeues itself.
    #[arg(long, default_value_t = 300, requires = "slurm")]
    signal_lead: u64,
    /// Call sbatch and print the job ids (default: print the commands).
    #[arg(long, requires = "slurm")]
    submit: bool,
}

/// `bench learn`'s options.
#[derive(Args)]
struct LearnArgs {
    /// Algorithm: sac or a2c.
    #[arg(long, default_value = "sac")]
    algo: String,
    /// Training seeds 0..N per point.
    #[arg(long, default_value_t = 3)]
    seeds: usize,
    /// Budgets in core-seconds (comma-separated); runs stop after the largest.
    #[arg(long, value_delimiter = ',', default_value = "60,180,300,480")]
    budgets: Vec<f64>,
    /// A grid point: `default` or comma-separated `name=value` parameter overrides
    /// (repeatable; default: default, sigma_req_m=0.1, k_users=15).
    #[arg(long = "point", value_name = "default|NAME=VALUE,...")]
    points: Vec<String>,
    /// Hyperparameter overrides as in `train` (repeatable).
    #[arg(long = "hp", value_name = "NAME=VALUE")]
    hp: Vec<String>,
    /// YAML file of hyperparameters (applied before --hp).
    #[arg(long, value_name = "FILE")]
    hp_file: Option<PathBuf>,
    /// Most training episodes of a run (a run also stops at the largest budget).
    #[arg(long, default_value_t = 100_000)]
    max_episodes: usize,
    /// Evaluation episodes per scored point (seeds 100, 101, ...); 0 records validation
    /// scores only (for tuning, which must not look at the evaluation seeds).
    #[arg(long, default_value_t = 100)]
    test_episodes: usize,
    /// Runs at once, one thread each (default: all cores; budgets are per-thread CPU time).
    #[arg(long)]
    jobs: Option<usize>,
    /// Also write every scored point (point, train_seed, episode, cpu_s, val_aoi, test_aoi).
    #[arg(long, value_name = "FILE.parquet")]
    out: Option<PathBuf>,
}

#[derive(Subcommand)]
enum BenchWhat {
    /// Time to quality: evaluation AoI (seeds 100..199) of the policy a training run returns
    /// after budgets of one core, over training seeds, at the default point, sigma_req = 0.1 m
    /// and K = 15, beside KF-RAND. Runs validate periodically (on validation episodes, never
    /// the evaluation seeds); each validation point's policy is scored on the evaluation seeds.
    Learn(LearnArgs),
    /// Size and write/read time of a SAC training checkpoint (networks, Adam state, replay
    /// buffer) at the ISAC dimensions.
    Checkpoint {
        /// Transitions in the replay buffer (the paper's budget: 600000).
        #[arg(long, default_value_t = 600_000)]
        transitions: usize,
        /// Timed runs (the median is printed).
        #[arg(long, default_value_t = 3)]
        runs: usize,
        /// Directory for the temporary checkpoint.
        #[arg(long, default_value = ".")]
        dir: PathBuf,
    },
    /// Environment steps per second with random actions, one thread, at K=6/M=16 and K=15/M=36.
    Env {
        /// Steps per timed run.
        #[arg(long, default_value_t = 200_000)]
        steps: usize,
        /// Timed runs (the median is printed).
        #[arg(long, default_value_t = 5)]
        runs: usize,
    },
    /// Training throughput at the ISAC dimensions (K=6, M=16), one thread: SAC updates/s and
    /// env-steps/s at [64,64] and [256,256], A2C samples/s, policy inference latency.
    Train {
        /// Timed runs per figure (the median is printed).
        #[arg(long, default_value_t = 3)]
        runs: usize,
        /// Scale of every workload (1 = about a minute in all).
        #[arg(long, default_value_t = 1.0)]
        scale: f64,
    },
}

/// An indicatif bar per `--progress auto|always|never` (auto: only when stderr is a terminal).
fn progress_bar(mode: &str, len: u64) -> Result<indicatif::ProgressBar> {
    use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
    let target = match mode {
        "auto" => ProgressDrawTarget::stderr(),
        "always" => ProgressDrawTarget::term_like_with_hz(Box::new(console::Term::stderr()), 10),
        "never" => ProgressDrawTarget::hidden(),
        other => anyhow::bail!("invalid --progress {other}: valid values auto, always, never"),
    };
    let bar = ProgressBar::with_draw_target(Some(len), target);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} episodes  {per_sec}  ETA {eta}  {msg}")
            .expect("valid template"),
    );
    Ok(bar)
}

fn main() {
    if let Err(e) = run(Cli::parse()) {
        let interrupted = e.downcast_ref::<SweepInterrupted>().is_some()
            || matches!(
                e.downcast_ref::<uav_isac::Error>(),
                Some(uav_isac::Error::Interrupted { .. })
            );
        if interrupted {
            eprintln!("stopped: {e:#}");
            std::process::exit(EXIT_INTERRUPTED);
        }
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Params { p } => {
            print!("{}", p.resolve()?.to_annotated_yaml());
        }
        Command::Evaluate {
            scheme,
            policy,
            episodes,
            out,
            threads,
            p,
        } => {
            anyhow::ensure!(
                (1..=100_000).contains(&episodes),
                "invalid --episodes {episodes}: valid range 1..=100000"
            );
            if let Some(path) = &out {
                anyhow::ensure!(
                    path.extension().is_some_and(|e| e == "parquet"),
                    "--out {}: expected a .parquet file name",
                    path.display()
                );
            }
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads.unwrap_or(0))
                .build()
                .context("building the thread pool")?;
            let scheme: Scheme = scheme.parse()?;
            let (name, params, stats) = if scheme.is_learned() {
                let dir = policy
                    .as_ref()
                    .with_context(|| format!("--scheme {scheme} needs --policy DIR"))?;
                let (learned, cfg) = LearnedPolicy::load(dir)?;
                anyhow::ensure!(
                    scheme.algo() == Some(learned.algo),
                    "{}: a {} policy, not {scheme}",
                    dir.display(),
                    learned.algo.name()
                );
                let params = p.resolve_over(cfg.params.clone())?;
                anyhow::ensure!(
                    params.k_users == cfg.params.k_users,
                    "k_users = {} but the policy in {} was trained for k_users = {}",
                    params.k_users,
                    dir.display(),
                    cfg.params.k_users
                );
                let stats = pool.install(|| {
                    evaluate(&params, &eval_seeds(episodes), || {
                        Box::new(learned.clone()) as Box<dyn Policy>
                    })
                })?;
                (scheme.name().to_string(), params, stats)
            } else {
                anyhow::ensure!(policy.is_none(), "--policy is only for --scheme sac|a2c");
                let params = p.resolve()?;
                scheme.baseline()?;
                let stats = pool.install(|| {
                    evaluate(&params, &eval_seeds(episodes), || {
                        scheme.baseline().expect("checked above")
                    })
                })?;
                (scheme.name().to_string(), params, stats)
            };
            let (mean, ci) = summarize(&stats);
            if let Some(path) = out {
                let mut df = episodes_frame(&name, &stats)?;
                io::write_parquet(&path, &mut df, &[("params", params.to_yaml())])?;
                println!("wrote {} episodes to {}", stats.len(), path.display());
            }
            println!("scheme={name} episodes={}", stats.len());
            println!("mean_aoi={mean:.6} ci95={ci:.6}");
        }
        Command::Train {
            algo,
            episodes,
            seed,
            out,
            hp,
            hp_file,
            progress,
            checkpoint_every,
            p,
        } => {
            let ckpt = checkpoint_options(checkpoint_every)?;
            let params = p.resolve()?;
            let algo: Algo = algo.parse()?;
            let (sac, a2c) = match algo {
                Algo::Sac => (Some(hyper_config(hp_file.as_deref(), &hp, algo)?), None),
                Algo::A2c => (None, Some(hyper_config(hp_file.as_deref(), &hp, algo)?)),
            };
            let cfg = run_config(algo, params, episodes, seed, sac, a2c)?;
            let bar = progress_bar(&progress, episodes as u64)?;
            if checkpoint_path(&out).exists() {
                eprintln!("resuming from {}", checkpoint_path(&out).display());
            }
            let mut recent = std::collections::VecDeque::new();
            let mut on_episode = |r: &EpisodeRecord| {
                recent.push_back(r.episode_return);
                if recent.len() > 20 {
                    recent.pop_front();
                }
                let m = recent.iter().sum::<f64>() / recent.len() as f64;
                bar.set_message(format!(
                    "return(20) {m:.1}  AoI {:.2}",
                    -m / cfg.params.n_slots as f64
                ));
                bar.inc(1);
                if bar.is_hidden() && (r.episode + 1) % 50 == 0 {
                    eprintln!(
                        "episode {} steps {} mean return(20) {m:.2} ({:.0} s)",
                        r.episode + 1,
                        r.env_steps,
                        r.wall_s
                    );
                }
            };
            let outcome = train_to_dir(&cfg, &out, &mut on_episode, &ckpt)?;
            bar.finish_and_clear();
            if let Some(e) = outcome.resumed_at {
                println!("resumed_at_episode={e}");
            }
            let last: Vec<f64> = outcome
                .records
                .iter()
                .rev()
                .take(50)
                .map(|r| -r.episode_return / cfg.params.n_slots as f64)
                .collect();
            println!(
                "wrote {}/policy.safetensors, config.yaml, curve.parquet",
                out.display()
            );
            println!("train_mean_aoi_last50={:.4}", uav_isac::stats::mean(&last));
        }
        Command::Trace {
            scheme,
            seed,
            out,
            p,
        } => {
            let params = p.resolve()?;
            let scheme: Scheme = scheme.parse()?;
            let mut policy = scheme.baseline()?;
            let mut df = trace::trace_episode(&params, policy.as_mut(), seed)?;
            io::write_parquet(&out, &mut df, &[("params", params.to_yaml())])?;
            println!("wrote {} rows to {}", df.height(), out.display());
        }
        Command::Pendulum {
            algo,
            steps,
            seed,
            hp,
        } => {
            anyhow::ensure!(
                (1..=100_000_000).contains(&steps),
                "invalid --steps {steps}: valid range 1..=100000000"
            );
            let algo: Algo = algo.parse()?;
            let mut env = Pendulum::default();
            let mut last = std::time::Instant::now();
            let mut log = |r: &EpisodeRecord| {
                if last.elapsed().as_secs_f64() > 5.0 {
                    last = std::time::Instant::now();
                    eprintln!(
                        "episode {} steps {} return {:.1} ({:.0} s)",
                        r.episode, r.env_steps, r.episode_return, r.wall_s
                    );
                }
            };
            let returns = match algo {
                Algo::Sac => {
                    let cfg: SacConfig = hyper::apply(SacConfig::default(), &hp, "sac")?;
                    let mut agent =
                        train_sac(&mut env, cfg, steps, seed, &mut log, None, None)?.agent;
                    evaluate_returns(&mut env, 10, PENDULUM_EVAL_SEED, |o, a| {
                        agent.act(o, true, a)
                    })?
                }
                Algo::A2c => {
                    let cfg: A2cConfig = hyper::apply(A2cConfig::default(), &hp, "a2c")?;
                    let mut agent = train_a2c(&env, cfg, steps, seed, &mut log, None, None)?.agent;
                    let mut net = vec![0f32; 3];
                    evaluate_returns(&mut env, 10, PENDULUM_EVAL_SEED, |o, a| {
                        agent.prepare(o, &mut net);
                        agent.act(&net, 1, true, a)
                    })?
                }
            };
            let (m, ci) = (
                uav_isac::stats::mean(&returns),
                uav_isac::stats::ci95_half_width(&returns),
            );
            println!(
                "algo={} steps={steps} seed={seed} eval_episodes=10 ci95={ci:.3}",
                algo.name()
            );
            println!("mean_return={m:.3}");
        }
        Command::Sweep {
            file,
            profile,
            jobs,
            results,
            force,
            dry_run,
            shard,
            progress,
            checkpoint_every,
            slurm,
        } => {
            let sweep = SweepFile::load(&file)?;
            let exp = sweep.expand(&profile, &file.display().to_string())?;
            if slurm.slurm {
                anyhow::ensure!(
                    shard.is_none(),
                    "--slurm and --shard are exclusive: the array's tasks pick their shards"
                );
                return submit_slurm(
                    &exp,
                    &file,
                    &profile,
                    &Layout::new(&results),
                    &slurm,
                    checkpoint_every,
                    dry_run,
                );
            }
            let shard = shard.as_deref().map(parse_shard).transpose()?;
            let progress: ProgressMode = progress.parse()?;
            let jobs = match jobs {
                Some(0) => anyhow::bail!("invalid --jobs 0: must be >= 1"),
                Some(n) => n,
                None => std::thread::available_parallelism()
                    .map(|n| n.get())
                    .unwrap_or(1),
            };
            let layout = Layout::new(&results);
            if dry_run {
                for line in describe(&exp, &layout, shard) {
                    println!("{line}");
                }
                println!(
                    "jobs={} profile={profile}",
                    shard_jobs(&exp.jobs, shard).len()
                );
                return Ok(());
            }
            let checkpoint = checkpoint_options(checkpoint_every)?;
            let summary = run_sweep(
                &exp,
                &layout,
                &ExecOptions {
                    jobs,
                    force,
                    shard,
                    progress,
                    checkpoint,
                },
            )?;
            // A shard's tables would be partial: `collect` merges once every shard is done.
            let not_done = if shard.is_none() {
                let collected = collect(&exp, &layout)?;
                for p in &collected.written {
                    println!("wrote {}", p.display());
                }
                collected.missing.to_string()
            } else {
                "n/a".to_string()
            };
            println!(
                "sweep={} profile={profile} ran={} already_done={} failed={} claimed_elsewhere={} interrupted={} not_done={not_done}",
                exp.name,
                summary.ran.len(),
                summary.already_done,
                summary.failed.len(),
                summary.claimed_elsewhere.len(),
                summary.interrupted.len(),
            );
            if !summary.interrupted.is_empty() {
                return Err(SweepInterrupted(format!(
                    "{} job(s) left by a stop request (trainings checkpointed); run the same command again to resume",
                    summary.interrupted.len()
                ))
                .into());
            }
            if !summary.ok() {
                for (id, label, msg) in &summary.failed {
                    eprintln!("failed: {label} {id}: {msg}");
                }
                anyhow::bail!(
                    "{} job(s) failed and {} were running elsewhere; see {}/failed/",
                    summary.failed.len(),
                    summary.claimed_elsewhere.len(),
                    results.display()
                );
            }
        }
        Command::Collect {
            file,
            profile,
            results,
            require_complete,
        } => {
            let sweep = SweepFile::load(&file)?;
            let exp = sweep.expand(&profile, &file.display().to_string())?;
            let collected = collect(&exp, &Layout::new(&results))?;
            for p in &collected.written {
                println!("wrote {}", p.display());
            }
            println!("missing_jobs={}", collected.missing);
            anyhow::ensure!(
                !require_complete || collected.missing == 0,
                "{} job(s) of sweep {} are not done; failures are in {}/failed/",
                collected.missing,
                exp.name,
                results.display()
            );
        }
        Command::Summary {
            sweep,
            param,
            results,
        } => {
            let t = uav_isac::figures::data::Table::load(
                &results,
                &format!("{sweep}.parquet"),
                &sweep,
            )?;
            print!("{}", uav_isac::figures::data::aoi_markdown(&t, &param)?);
        }
        Command::Docs {
            files,
            results,
            check,
        } => {
            let mut stale = Vec::new();
            for f in &files {
                for line in uav_isac::docs::refresh_file(f, &results, check)? {
                    stale.push(format!("{}:{line}", f.display()));
                }
            }
            match (check, stale.is_empty()) {
                (_, true) => println!("generated tables up to date"),
                (false, false) => println!("rewrote tables at {}", stale.join(", ")),
                (true, false) => anyhow::bail!(
                    "generated tables out of date at {} (run `uav-isac docs`)",
                    stale.join(", ")
                ),
            }
        }
        Command::Figures { results, out, only } => {
            for f in uav_isac::figures::render(&results, &out, only.as_deref())? {
                println!("wrote {}", f.display());
            }
        }
        Command::Bench {
            what: BenchWhat::Learn(args),
        } => bench_learn(args)?,
        Command::Bench {
            what: BenchWhat::Train { runs, scale },
        } => {
            anyhow::ensure!(
                runs >= 1 && scale > 0.0 && scale <= 1000.0,
                "--runs must be >= 1 and --scale in (0, 1000]"
            );
            let n = |x: f64| ((x * scale) as usize).max(1);
            let p = SystemParams::default();
            let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
            pool.install(|| -> Result<()> {
                println!(
                    "env_steps_per_s {:.0}",
                    bench::env_steps_per_s(&p, n(200_000.0), runs)?
                );
                for h in [64, 256] {
                    let u = bench::sac_updates_per_s(
                        &p,
                        h,
                        n(if h == 64 { 2000.0 } else { 500.0 }),
                        runs,
                    )?;
                    println!("sac_updates_per_s_h{h} {u:.1}");
                    let s = bench::sac_env_steps_per_s(
                        &p,
                        h,
                        n(if h == 64 { 3000.0 } else { 1000.0 }),
                        runs,
                    )?;
                    println!("sac_env_steps_per_s_h{h} {s:.1}");
                }
                println!(
                    "a2c_samples_per_s_h64 {:.0}",
                    bench::a2c_samples_per_s(&p, 64, n(40_000.0), runs)?
                );
                println!(
                    "policy_inference_us {:.2}",
                    bench::policy_inference_us(&p, 256, n(20_000.0), runs)?
                );
                Ok(())
            })?;
        }
        Command::Bench {
            what:
                BenchWhat::Checkpoint {
                    transitions,
                    runs,
                    dir,
                },
        } => {
            anyhow::ensure!(
                (1..=100_000_000).contains(&transitions) && runs >= 1,
                "--transitions must be in 1..=100000000 and --runs >= 1"
            );
            let (bytes, write_s, read_s) =
                bench::checkpoint_io(&SystemParams::default(), transitions, runs, &dir)?;
            println!("checkpoint_bytes {bytes}");
            println!("checkpoint_write_s {write_s:.3}");
            println!("checkpoint_read_s {read_s:.3}");
        }
        Command::Bench {
            what: BenchWhat::Env { steps, runs },
        } => {
            anyhow::ensure!(steps >= 1 && runs >= 1, "--steps and --runs must be >= 1");
            for (name, k, m) in [
                ("env_steps_per_s", 6, 4),
                ("env_steps_per_s_k15_m36", 15, 6),
            ] {
                let params = SystemParams {
                    k_users: k,
                    mx: m,
                    my: m,
                    ..SystemParams::default()
                };
                let rate = bench::env_steps_per_s(&params, steps, runs)?;
                println!("{name} {rate:.0}");
            }
        }
    }
    Ok(())
}

/// `bench learn`: every (point, seed) run on its own thread, then the Markdown table.
fn bench_learn(a: LearnArgs) -> Result<()> {
    use uav_isac::learn_bench::{frame, kf_rand_level, run_all, table, BenchPoint};
    let algo: Algo = a.algo.parse()?;
    anyhow::ensure!(
        (1..=1000).contains(&a.seeds),
        "invalid --seeds {}: valid range 1..=1000",
        a.seeds
    );
    anyhow::ensure!(
        !a.budgets.is_empty() && a.budgets.iter().all(|b| *b > 0.0 && b.is_finite()),
        "invalid --budgets: one or more finite core-second values > 0"
    );
    anyhow::ensure!(
        a.test_episodes <= 100_000,
        "invalid --test-episodes {}: valid range 0..=100000",
        a.test_episodes
    );
    let labels = if a.points.is_empty() {
        vec![
            "default".into(),
            "sigma_req_m=0.1".into(),
            "k_users=15".into(),
        ]
    } else {
        a.points.clone()
    };
    let mut points = Vec::new();
    for label in &labels {
        points.push(BenchPoint::parse(label).with_context(|| format!("--point {label}"))?);
    }
    let mut runs = Vec::new();
    for bp in &points {
        for seed in 0..a.seeds as u64 {
            // A configuration without validation (Algorithm 1) is scored at the defaults'
            // validation points, which do not change its training.
            let (mut sac, mut a2c) = (None, None);
            match algo {
                Algo::Sac => {
                    let mut c: SacConfig = hyper_config(a.hp_file.as_deref(), &a.hp, algo)?;
                    if !c.validation.enabled() {
                        c.validation.every_episodes =
                            SacConfig::default().validation.every_episodes;
                    }
                    sac = Some(c);
                }
                Algo::A2c => {
                    let mut c: A2cConfig = hyper_config(a.hp_file.as_deref(), &a.hp, algo)?;
                    if !c.validation.enabled() {
                        c.validation.every_episodes =
                            A2cConfig::default().validation.every_episodes;
                    }
                    a2c = Some(c);
                }
            }
            let cfg = run_config(algo, bp.params.clone(), a.max_episodes, seed, sac, a2c)?;
            runs.push((bp.label.clone(), cfg));
        }
    }
    let jobs = a
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    anyhow::ensure!(jobs >= 1, "invalid --jobs 0: must be >= 1");
    let budget = a.budgets.iter().cloned().fold(0.0, f64::max);
    eprintln!(
        "bench learn: {} runs of {} on {jobs} threads, up to {budget:.0} core-s each",
        runs.len(),
        algo.name()
    );
    let results = run_all(&runs, budget, a.test_episodes, jobs)?;
    if let Some(path) = &a.out {
        io::write_parquet(path, &mut frame(&results)?, &[])?;
    }
    if a.test_episodes == 0 {
        println!("validation scores only: see --out");
        return Ok(());
    }
    let kf: Vec<(f64, f64)> = points
        .iter()
        .map(|bp| kf_rand_level(&bp.params, a.test_episodes))
        .collect::<uav_isac::Result<_>>()?;
    let seeds: Vec<u64> = (0..a.seeds as u64).collect();
    print!(
        "{}",
        table(algo.name(), &points, &seeds, &a.budgets, &results, &kf)
    );
    Ok(())
}

/// A hyperparameter struct: its defaults, then `--hp-file`, then the `--hp` assignments.
fn hyper_config<T: serde::Serialize + serde::de::DeserializeOwned + Default>(
    hp_file: Option<&std::path::Path>,
    hp: &[String],
    algo: Algo,
) -> Result<T> {
    let base: T = hp_file
        .map(yaml::parse_file)
        .transpose()?
        .unwrap_or_default();
    Ok(hyper::apply(base, hp, algo.name())?)
}
