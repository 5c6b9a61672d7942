//! The command line's types (clap): subcommands with their typed arguments, the parameter
//! and Slurm option groups, and the progress and checkpoint options they share.

use std::path::PathBuf;

use anyhow::Result;
use clap::{Args, Parser, Subcommand};

use uav_isac::agents::Algo;
use uav_isac::schemes::Scheme;
use uav_isac::sweep::exec::ProgressMode;
use uav_isac::sweep::JobKind;
use uav_isac::SystemParams;

#[derive(Parser)]
#[command(
    name = "uav-isac",
    version,
    about = "AoI minimisation in UAV-enabled ISAC systems: simulator, baselines, evaluation"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// System parameters: defaults of Table I, then a YAML file, then `--set` overrides.
#[derive(Args, Clone)]
pub struct ParamArgs {
    /// YAML file of parameter values (any subset; see `uav-isac params`).
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Override one parameter, e.g. `--set k_users=9` (repeatable; YAML values).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub sets: Vec<String>,
}

impl ParamArgs {
    pub fn resolve(&self) -> Result<SystemParams> {
        self.resolve_over(SystemParams::default())
    }

    /// `default`, then the YAML file, then the overrides.
    pub fn resolve_over(&self, default: SystemParams) -> Result<SystemParams> {
        let base = match &self.params {
            Some(path) => SystemParams::from_yaml_file(path)?,
            None => default,
        };
        Ok(base.with_overrides(&self.sets)?)
    }
}

#[derive(Subcommand)]
pub enum Command {
    /// Print the resolved parameters as YAML, with units.
    Params(ParamsArgs),
    /// Evaluate a scheme on the standard episodes (layout seeds 100, 101, ...).
    Evaluate(EvaluateArgs),
    /// Train SAC or A2C on the ISAC environment; writes DIR/policy.safetensors, DIR/config.yaml
    /// and DIR/curve.parquet.
    Train(TrainArgs),
    /// Write the per-slot, per-user trace of one episode to Parquet.
    Trace(TraceArgs),
    /// Watch an episode: an animated GIF, one frame per slot, several schemes side by side on
    /// the same episode.
    Animate(AnimateArgs),
    /// Validate an agent on Gymnasium's Pendulum-v1: train, then 10 deterministic episodes.
    Pendulum(PendulumArgs),
    /// Run a sweep file: expand it into jobs, run those not done, merge the tables.
    Sweep(SweepArgs),
    /// Merge a sweep's finished job results into results/<name>.parquet (and _curves, _traces).
    Collect(CollectArgs),
    /// Render the paper's figures (PNG and SVG) from the sweep tables.
    Figures(FiguresArgs),
    /// Print a sweep's mean AoI ± 95 % CI per scheme and value of a swept parameter (Markdown).
    Summary(SummaryArgs),
    /// Rewrite the generated tables of Markdown files (between `<!-- table: ... -->` and
    /// `<!-- /table -->` markers) from the results; with --check, fail if any is out of date.
    Docs(DocsArgs),
    /// Rerun committed jobs from their specifications in a scratch directory and compare them
    /// with the record; or compare two results directories' tables (--against).
    Verify(VerifyArgs),
    /// Benchmarks that print `<name> <value>` lines.
    Bench {
        #[command(subcommand)]
        what: BenchWhat,
    },
}

/// Print the resolved parameters as YAML, with units.
#[derive(Args)]
pub struct ParamsArgs {
    #[command(flatten)]
    pub p: ParamArgs,
}

/// Evaluate a scheme on the standard episodes (layout seeds 100, 101, ...).
#[derive(Args)]
pub struct EvaluateArgs {
    /// Scheme: sags, kf-rand, kf-follow, kf-greedy, kf-lookahead, kf-robust, kf-search, bound
    /// (the lower bound), or sac / a2c / rsac with --policy.
    #[arg(long)]
    pub scheme: Scheme,
    /// Run directory of a trained policy (for --scheme sac|a2c). Its training parameters
    /// are the base; --params/--set apply on top.
    #[arg(long, value_name = "DIR")]
    pub policy: Option<PathBuf>,
    /// Number of episodes (seeds 100 .. 100 + episodes - 1), 1..=100000.
    #[arg(long, default_value_t = 100)]
    pub episodes: usize,
    /// Run on the validation episodes instead (seeds 2^32, 2^32 + 1, …, the ones training
    /// validates on, disjoint from 100–199): for tuning a scheme without the reported episodes.
    #[arg(long, conflicts_with = "holdout")]
    pub validation: bool,
    /// Run on the held-out validation episodes instead (seeds 2^32 + 2^20, …): disjoint from
    /// 100–199 and from the episodes training's keep-best selects on; for judging a run's
    /// final policy against the one it returned.
    #[arg(long)]
    pub holdout: bool,
    /// Evaluate the run directory's final policy (final_policy.safetensors: the actor as
    /// training ended) instead of the one it returned (policy.safetensors).
    #[arg(long = "final", requires = "policy")]
    pub final_policy: bool,
    /// YAML file of the scheme's own settings, for a baseline that has them (kf-robust:
    /// `order`, `samples`, `pointing_margin_db`, `sensing_reliabilities`,
    /// `miss_cost_per_user`; kf-search: `budget`; docs/MODEL.md, "Baselines"; bound:
    /// `geo_cells`, `tether_cells`, `search_nodes`, `min_half_cell_m`, `tether`; docs/USAGE.md).
    /// Any subset; checked before any work.
    #[arg(long, value_name = "FILE", conflicts_with = "policy")]
    pub settings: Option<PathBuf>,
    /// Write one row per episode to this Parquet file.
    #[arg(long, value_name = "FILE.parquet")]
    pub out: Option<PathBuf>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    #[command(flatten)]
    pub p: ParamArgs,
}

/// Train SAC or A2C on the ISAC environment; writes DIR/policy.safetensors, DIR/config.yaml
/// and DIR/curve.parquet.
#[derive(Args)]
pub struct TrainArgs {
    /// Algorithm: sac or a2c.
    #[arg(long)]
    pub algo: Algo,
    /// Training episodes (each N slots; a fresh random layout per episode).
    #[arg(long)]
    pub episodes: usize,
    /// Run seed (initialisation, exploration, training layouts).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Output run directory.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Hyperparameter overrides, e.g. `--hp batch_size=128` (repeatable; YAML values).
    #[arg(long = "hp", value_name = "NAME=VALUE")]
    pub hp: Vec<String>,
    /// YAML file of hyperparameters (any subset of the algorithm's fields).
    #[arg(long, value_name = "FILE")]
    pub hp_file: Option<PathBuf>,
    /// Progress display: auto (a bar when stderr is a terminal), always, never.
    #[arg(long, default_value = "auto")]
    pub progress: ProgressMode,
    /// Seconds between checkpoints (DIR/checkpoint.safetensors; 0: every episode). A run
    /// stopped by SIGTERM/SIGUSR1/SIGINT checkpoints, exits with code 75, and the same
    /// command resumes it.
    #[arg(long, default_value_t = 300.0, value_name = "SECONDS")]
    pub checkpoint_every: f64,
    #[command(flatten)]
    pub p: ParamArgs,
}

/// Write one episode as an animated GIF, one panel per scheme.
#[derive(Args)]
pub struct AnimateArgs {
    /// Scheme of a panel (repeatable, 1 to 4: panels side by side, same episode): a baseline,
    /// or sac / a2c with --policy.
    #[arg(long, required = true)]
    pub scheme: Vec<Scheme>,
    /// Run directory of a trained policy, one per learned --scheme, in their order. The first
    /// one's training parameters are the base; --params/--set apply on top.
    #[arg(long, value_name = "DIR")]
    pub policy: Vec<PathBuf>,
    /// Episode seed (layout, target path, noise).
    #[arg(long)]
    pub seed: u64,
    /// Frames per second of the GIF.
    #[arg(long, default_value_t = 6)]
    pub fps: u32,
    /// Write one PNG of the state after this many slots instead of the GIF.
    #[arg(long, value_name = "SLOT")]
    pub still: Option<usize>,
    /// Output file: a GIF (a PNG with --still).
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    #[command(flatten)]
    pub p: ParamArgs,
}

/// Write the per-slot, per-user trace of one episode to Parquet.
#[derive(Args)]
pub struct TraceArgs {
    /// Scheme: a baseline (sags, kf-rand, kf-follow, kf-greedy), or sac / a2c with --policy.
    #[arg(long)]
    pub scheme: Scheme,
    /// Run directory of a trained policy (for --scheme sac|a2c). Its training parameters
    /// are the base; --params/--set apply on top.
    #[arg(long, value_name = "DIR")]
    pub policy: Option<PathBuf>,
    /// Episode seed (layout, target path, noise).
    #[arg(long)]
    pub seed: u64,
    /// Output Parquet file.
    #[arg(long, value_name = "FILE.parquet")]
    pub out: PathBuf,
    #[command(flatten)]
    pub p: ParamArgs,
}

/// Validate an agent on Gymnasium's Pendulum-v1: train, then 10 deterministic episodes.
#[derive(Args)]
pub struct PendulumArgs {
    /// Algorithm: sac or a2c.
    #[arg(long)]
    pub algo: Algo,
    /// Training environment steps.
    #[arg(long, default_value_t = 20_000)]
    pub steps: usize,
    /// Run seed (network initialisation, exploration, episode seeds).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Hyperparameter overrides, e.g. `--hp hidden=[64,64]` (repeatable; see docs).
    #[arg(long = "hp", value_name = "NAME=VALUE")]
    pub hp: Vec<String>,
}

/// Run a sweep file: expand it into jobs, run those not done, merge the tables.
#[derive(Args)]
pub struct SweepArgs {
    /// Sweep files (YAML; see docs/SWEEPS.md), run in order; each is resolved before any runs.
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,
    /// Budget profile: smoke, quick, paper, or one the file defines.
    #[arg(long, default_value = "quick")]
    pub profile: String,
    /// Parallel jobs (default: the number of cores); each job is single-threaded.
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Results directory.
    #[arg(long, default_value = "results")]
    pub results: PathBuf,
    /// Rerun jobs that are already done.
    #[arg(long)]
    pub force: bool,
    /// Rerun the done jobs that ran at another model epoch than this build's (`stale` in
    /// `--dry-run`); without it a sweep with stale jobs is refused before any work.
    #[arg(long)]
    pub rerun_stale: bool,
    /// List the jobs, their ids and status; run nothing.
    #[arg(long)]
    pub dry_run: bool,
    /// Run only slice I of N (0-based), e.g. `--shard 3/8`, for job arrays.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Run only these schemes' jobs (comma separated, e.g. `kf-lookahead,bound` to add a
    /// scheme to a record without training anything); the merged tables still hold every
    /// finished job of the sweep.
    #[arg(long, value_name = "SCHEME,...", value_delimiter = ',')]
    pub only_schemes: Vec<Scheme>,
    /// Run only jobs of these kinds (comma separated: train, eval, trace, snapshot, holdout),
    /// e.g. `holdout` to judge finished trainings while others are still to run; a job whose
    /// training is neither done nor selected is left pending (the command says how many).
    #[arg(long, value_name = "KIND,...", value_delimiter = ',')]
    pub only_kinds: Vec<JobKind>,
    /// Progress display: auto (bars on a terminal, log lines otherwise), always, never.
    #[arg(long, default_value = "auto")]
    pub progress: ProgressMode,
    /// Without bars (output not a terminal, or --progress never), print a plain progress line
    /// every this many seconds (0: none).
    #[arg(long, default_value_t = 60.0, value_name = "SECONDS")]
    pub progress_every: f64,
    /// Seconds between checkpoints of a training job (RESULTS/runs/<id>/; 0: every
    /// episode). SIGTERM/SIGUSR1/SIGINT checkpoint and exit with code 75; rerun to resume.
    #[arg(long, default_value_t = 300.0, value_name = "SECONDS")]
    pub checkpoint_every: f64,
    #[command(flatten)]
    pub slurm: SlurmArgs,
}

/// Rerun committed jobs from their specifications in a scratch directory and compare them with
/// the committed job files (data and metadata bit for bit, the run's recorded cost in seconds
/// and the merged tables' commit excepted); with --against, compare every merged table of two
/// results directories instead.
#[derive(Args)]
pub struct VerifyArgs {
    /// Jobs to rerun, drawn at random among those eligible.
    #[arg(long, default_value_t = 5)]
    pub sample: usize,
    /// Seed of the draw.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Only jobs whose recorded cost is at most this many core-seconds are drawn (jobs written
    /// before costs were recorded are drawn only without a budget).
    #[arg(long, value_name = "SECONDS")]
    pub budget_s: Option<f64>,
    /// Rerun exactly this job (repeatable; replaces the draw).
    #[arg(long = "job", value_name = "ID")]
    pub jobs: Vec<String>,
    /// Results directory of the record.
    #[arg(long, default_value = "results")]
    pub results: PathBuf,
    /// Directory of the sweep files the jobs' specifications come from.
    #[arg(long, default_value = "sweeps")]
    pub sweeps: PathBuf,
    /// Compare the merged tables (`*.parquet` at the top of --results) with those of this
    /// directory, e.g. a record rerun from scratch, instead of rerunning jobs.
    #[arg(long, value_name = "DIR")]
    pub against: Option<PathBuf>,
}

/// Merge a sweep's finished job results into results/<name>.parquet (and _curves, _traces).
#[derive(Args)]
pub struct CollectArgs {
    /// Sweep file.
    pub file: PathBuf,
    /// Budget profile the jobs were run at.
    #[arg(long, default_value = "quick")]
    pub profile: String,
    /// Results directory.
    #[arg(long, default_value = "results")]
    pub results: PathBuf,
    /// Exit non-zero when some jobs are not done (after writing what there is).
    #[arg(long)]
    pub require_complete: bool,
}

/// Render the paper's figures (PNG and SVG) from the sweep tables.
#[derive(Args)]
pub struct FiguresArgs {
    /// Results directory holding the merged sweep tables.
    #[arg(long, default_value = "results")]
    pub results: PathBuf,
    /// Output directory.
    #[arg(long, default_value = "figures")]
    pub out: PathBuf,
    /// Render only this figure (see docs/USAGE.md, "Figures").
    #[arg(long)]
    pub only: Option<String>,
    /// Exit non-zero when any figure cannot be drawn (by default the others are drawn, those
    /// missing their tables are named, and only "nothing drawn" is an error).
    #[arg(long)]
    pub strict: bool,
}

/// Print a sweep's mean AoI ± 95 % CI per scheme and value of a swept parameter (Markdown).
#[derive(Args)]
pub struct SummaryArgs {
    /// Sweep name (reads RESULTS/<name>.parquet).
    pub sweep: String,
    /// The swept parameter to tabulate.
    #[arg(long)]
    pub param: String,
    /// Results directory.
    #[arg(long, default_value = "results")]
    pub results: PathBuf,
}

/// Rewrite the generated tables of Markdown files (between `<!-- table: ... -->` and
/// `<!-- /table -->` markers) from the results; with --check, fail if any is out of date.
#[derive(Args)]
pub struct DocsArgs {
    /// Markdown files.
    #[arg(default_values = ["README.md", "docs/REPRODUCTION.md", "docs/LEARNING.md", "docs/MODEL.md", "docs/USAGE.md"])]
    pub files: Vec<PathBuf>,
    /// Results directory.
    #[arg(long, default_value = "results")]
    pub results: PathBuf,
    /// Change nothing; exit non-zero when a table differs from what the results give.
    #[arg(long)]
    pub check: bool,
}

/// `sweep --slurm`: write (and with --submit, submit) an sbatch job array of shards.
#[derive(Args)]
pub struct SlurmArgs {
    /// Write an sbatch job array under RESULTS/slurm/<sweep>/ instead of running here.
    #[arg(long)]
    pub slurm: bool,
    /// Slurm partition.
    #[arg(long, requires = "slurm")]
    pub partition: Option<String>,
    /// Slurm account to charge.
    #[arg(long, requires = "slurm")]
    pub account: Option<String>,
    /// Any further sbatch option, written as an #SBATCH line in both scripts (repeatable),
    /// e.g. `--sbatch-arg=--qos=long --sbatch-arg=--mem-per-cpu=2G`.
    #[arg(
        long = "sbatch-arg",
        value_name = "--OPTION[=VALUE]",
        requires = "slurm",
        allow_hyphen_values = true
    )]
    pub sbatch_arg: Vec<String>,
    /// Time limit of each array task, HH:MM:SS or D-HH:MM:SS.
    #[arg(long, default_value = "04:00:00", requires = "slurm")]
    pub time: String,
    /// CPUs per array task (the task runs that many jobs at once).
    #[arg(long, default_value_t = 1, requires = "slurm")]
    pub cpus_per_task: usize,
    /// Most array tasks running at once.
    #[arg(long, requires = "slurm")]
    pub max_parallel: Option<usize>,
    /// Number of shards (default: one per training or baseline job group, at most 1000).
    #[arg(long, requires = "slurm")]
    pub shards: Option<usize>,
    /// Seconds before the time limit at which a task checkpoints and requeues itself.
    #[arg(long, default_value_t = 300, requires = "slurm")]
    pub signal_lead: u64,
    /// Call sbatch and print the job ids (default: print the commands).
    #[arg(long, requires = "slurm")]
    pub submit: bool,
}

/// `bench learn`'s options.
#[derive(Args)]
pub struct LearnArgs {
    /// Algorithm: sac or a2c.
    #[arg(long, default_value_t = Algo::SAC)]
    pub algo: Algo,
    /// Training seeds 0..N per point.
    #[arg(long, default_value_t = 3)]
    pub seeds: usize,
    /// Budgets in core-seconds (comma-separated); runs stop after the largest.
    #[arg(long, value_delimiter = ',', default_value = "60,180,300,480")]
    pub budgets: Vec<f64>,
    /// A grid point: `default` or comma-separated `name=value` parameter overrides
    /// (repeatable; default: default, sigma_req_m=0.1, k_users=15).
    #[arg(long = "point", value_name = "default|NAME=VALUE,...")]
    pub points: Vec<String>,
    /// Hyperparameter overrides as in `train` (repeatable).
    #[arg(long = "hp", value_name = "NAME=VALUE")]
    pub hp: Vec<String>,
    /// YAML file of hyperparameters (applied before --hp).
    #[arg(long, value_name = "FILE")]
    pub hp_file: Option<PathBuf>,
    /// Most training episodes of a run (a run also stops at the largest budget).
    #[arg(long, default_value_t = 100_000)]
    pub max_episodes: usize,
    /// Evaluation episodes per scored point (seeds 100, 101, ...); 0 records validation
    /// scores only (for tuning, which must not look at the evaluation seeds).
    #[arg(long, default_value_t = 100)]
    pub test_episodes: usize,
    /// Runs at once, one thread each (default: all cores; budgets are per-thread CPU time).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Also write every scored point (point, train_seed, episode, cpu_s, val_aoi, test_aoi).
    #[arg(long, value_name = "FILE.parquet")]
    pub out: Option<PathBuf>,
}

#[derive(Subcommand)]
pub enum BenchWhat {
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
    /// What the agents' action box can express of KF-GREEDY's decisions: its mean AoI with
    /// each decision projected onto [−1, 1]^(K+4) and read back, beside the planner itself, on
    /// validation episodes (never the evaluation seeds) at points no sweep file uses.
    Expressible {
        /// Validation episodes per point.
        #[arg(long, default_value_t = 100)]
        episodes: usize,
    },
    /// The planners and the AoI lower bound: seconds of one thread per episode of the bound
    /// at K = 15 (10 evaluation episodes, with and without the radar's tether), for 100
    /// evaluation episodes at K = 15 (KF-GREEDY, KF-LOOKAHEAD, KF-ROBUST) and under Rician fading
    /// at K = 8 (KF-LOOKAHEAD, KF-ROBUST), then on validation episodes
    /// (never the evaluation seeds) at points no sweep file uses, each planner's AoI and
    /// KF-LOOKAHEAD − KF-GREEDY paired per episode, with 95 % intervals, beside the bound.
    Planners {
        /// Validation episodes per point.
        #[arg(long, default_value_t = 100)]
        episodes: usize,
        /// KF-LOOKAHEAD's H, slots planned ahead (default: the scheme's).
        #[arg(long)]
        horizon: Option<usize>,
        /// KF-LOOKAHEAD's B, nodes kept per depth.
        #[arg(long)]
        beam_width: Option<usize>,
        /// KF-LOOKAHEAD's weight of the Max-Weight terminal cost.
        #[arg(long)]
        terminal_weight: Option<f64>,
        /// KF-LOOKAHEAD's cost of a slot without sensing (slots of age per user).
        #[arg(long)]
        sensing_penalty: Option<f64>,
        /// KF-LOOKAHEAD's other user orders tried per move (KF-SEARCH's `tie_orders`).
        #[arg(long, default_value_t = 0)]
        tie_orders: usize,
        /// KF-LOOKAHEAD's cost per unit of power share used in a predicted slot.
        #[arg(long, default_value_t = 0.0)]
        power_weight: f64,
        /// Points as `name:key=value,key=value` (default: the shipped validation points).
        #[arg(long = "point")]
        points: Vec<String>,
        /// Leave out the timings (only the validation points).
        #[arg(long)]
        no_timing: bool,
    },
    /// KF-SEARCH at growing budget levels on validation episodes (never the evaluation seeds)
    /// at points no sweep file uses: per level its mean AoI, the paired difference to the
    /// previous level (to KF-LOOKAHEAD for the first) with 95 % intervals, and seconds of one
    /// thread per episode. Where the difference stops being negative is the plateau.
    Search {
        /// Validation episodes per point.
        #[arg(long, default_value_t = 50)]
        episodes: usize,
        /// Budget levels, in order (each 1..=8).
        #[arg(long, value_delimiter = ',', default_value = "1,2,3,4")]
        budgets: Vec<u32>,
        /// Points as `name:key=value,key=value` (default: the shipped validation points).
        #[arg(long = "point")]
        points: Vec<String>,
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
