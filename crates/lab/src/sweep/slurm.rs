//! Running a sweep on a Slurm cluster: an sbatch job array whose tasks each run one shard of
//! the sweep (`uav-isac sweep FILE --shard $SLURM_ARRAY_TASK_ID/N`), and a collect job that
//! depends on the whole array (`afterany`) and merges the tables.
//!
//! Shards are those of [`shard_jobs`], so a learned scheme's evaluations run in the task that
//! trains it; shards whose jobs are all done are left out of the array. Each task forwards
//! Slurm's early-warning signal (`--signal=B:USR1@lead`) and SIGTERM to the sweep, which
//! checkpoints its trainings and exits with code 75; the task then requeues itself and the
//! next run resumes from the checkpoints. The results directory must be on a filesystem every
//! node sees.

use std::path::{Path, PathBuf};

use super::exec::{group_keys, shard_jobs};
use super::expand::Expanded;
use super::job::Layout;
use crate::error::{Error, Result};

/// Exit code of a sweep stopped after checkpointing (the task requeues itself on it).
pub const EXIT_INTERRUPTED: i32 = 75;

/// The sbatch settings of a submission.
#[derive(Debug, Clone)]
pub struct SlurmOptions {
    /// Partition to submit to (`--partition`).
    pub partition: Option<String>,
    /// Account to charge (`--account`), when the cluster asks for one.
    pub account: Option<String>,
    /// Further sbatch options, one `#SBATCH` line each in both scripts (e.g. `--qos=long`).
    pub extra: Vec<String>,
    /// Time limit of each array task, `[D-]HH:MM:SS`.
    pub time: String,
    /// CPUs of each task; the task runs that many jobs at once (`--jobs`).
    pub cpus_per_task: usize,
    /// Most array tasks running at once (`%N`).
    pub max_parallel: Option<usize>,
    /// Number of shards N (default: one per training or baseline job group, at most 1000).
    pub shards: Option<usize>,
    /// Seconds between checkpoints of a training job.
    pub checkpoint_every_s: f64,
    /// Seconds before the time limit at which Slurm warns the task (USR1).
    pub signal_lead_s: u64,
    /// The `uav-isac` binary the tasks run (must be visible on the compute nodes).
    pub binary: PathBuf,
    /// Working directory of the tasks (the collected tables record its git commit).
    pub workdir: PathBuf,
}

/// Checks a `[D-]HH:MM:SS` (or `MM:SS`, `HH:MM:SS`) time limit.
pub fn parse_time(s: &str) -> Result<String> {
    let err = || {
        Error::param(
            "time",
            s,
            "expected a Slurm time limit HH:MM:SS or D-HH:MM:SS, e.g. --time 04:00:00",
        )
    };
    let (days, hms) = match s.split_once('-') {
        Some((d, rest)) => (Some(d), rest),
        None => (None, s),
    };
    if let Some(d) = days {
        d.parse::<u32>().map_err(|_| err())?;
    }
    let parts: Vec<&str> = hms.split(':').collect();
    if parts.len() != 3
        || parts
            .iter()
            .any(|p| p.len() != 2 || p.parse::<u32>().is_err())
    {
        return Err(err());
    }
    let (m, sec): (u32, u32) = (parts[1].parse().unwrap(), parts[2].parse().unwrap());
    if m >= 60 || sec >= 60 {
        return Err(err());
    }
    Ok(s.to_string())
}

impl SlurmOptions {
    /// Checks each value; errors name the option.
    pub fn validate(&self) -> Result<()> {
        parse_time(&self.time)?;
        for (key, v) in [("partition", &self.partition), ("account", &self.account)] {
            if let Some(p) = v {
                if p.is_empty()
                    || !p
                        .chars()
                        .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
                {
                    return Err(Error::param(
                        key,
                        p,
                        "letters, digits, '-', '_' and '.' only",
                    ));
                }
            }
        }
        for x in &self.extra {
            if !x.starts_with("--") || x.contains(['\n', '\r']) {
                return Err(Error::param(
                    "sbatch-arg",
                    x,
                    "one sbatch long option on one line, e.g. --sbatch-arg=--qos=long",
                ));
            }
        }
        if !(1..=1024).contains(&self.cpus_per_task) {
            return Err(Error::param(
                "cpus-per-task",
                self.cpus_per_task,
                "valid range 1..=1024",
            ));
        }
        if self.max_parallel == Some(0) {
            return Err(Error::param("max-parallel", 0, "must be >= 1"));
        }
        if matches!(self.shards, Some(n) if !(1..=100_000).contains(&n)) {
            return Err(Error::param(
                "shards",
                self.shards.unwrap(),
                "valid range 1..=100000",
            ));
        }
        Ok(())
    }
}

/// What a submission consists of.
#[derive(Debug, Clone)]
pub struct SlurmPlan {
    /// `RESULTS/slurm/<sweep>/`.
    pub dir: PathBuf,
    /// The job array's sbatch script.
    pub array_script: String,
    /// The merge step's sbatch script (after the array).
    pub collect_script: String,
    /// Shard indices with jobs left (the array's task ids).
    pub tasks: Vec<usize>,
    /// Shards the sweep is split into.
    pub n_shards: usize,
    /// Jobs not done, over all shards.
    pub pending_jobs: usize,
}

impl SlurmPlan {
    /// Where the array's script is written.
    pub fn array_path(&self) -> PathBuf {
        self.dir.join("array.sbatch")
    }
    /// Where the merge step's script is written.
    pub fn collect_path(&self) -> PathBuf {
        self.dir.join("collect.sbatch")
    }
    /// The tasks' log directory.
    pub fn logs(&self) -> PathBuf {
        self.dir.join("logs")
    }
}

fn absolute(p: &Path) -> Result<PathBuf> {
    std::path::absolute(p).map_err(|e| Error::io(p, e))
}

/// Single-quotes `s` for bash.
fn sh_quote(s: &Path) -> String {
    format!("'{}'", s.display().to_string().replace('\'', r"'\''"))
}

/// `0-3,7,9-10` from sorted task ids.
fn array_ranges(tasks: &[usize]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    while i < tasks.len() {
        let mut j = i;
        while j + 1 < tasks.len() && tasks[j + 1] == tasks[j] + 1 {
            j += 1;
        }
        parts.push(if j > i {
            format!("{}-{}", tasks[i], tasks[j])
        } else {
            tasks[i].to_string()
        });
        i = j + 1;
    }
    parts.join(",")
}

/// The shards of `n` that still have jobs to do, and how many jobs they hold.
fn pending_shards(exp: &Expanded, layout: &Layout, n: usize) -> (Vec<usize>, usize) {
    let mut tasks = Vec::new();
    let mut pending_jobs = 0;
    for i in 0..n {
        let left = shard_jobs(&exp.jobs, Some((i, n)))
            .iter()
            .filter(|j| !layout.is_done(&j.id))
            .count();
        if left > 0 {
            tasks.push(i);
            pending_jobs += left;
        }
    }
    (tasks, pending_jobs)
}

/// The site's `#SBATCH` lines: partition, account and the extra ones, one per line.
fn site_lines(opts: &SlurmOptions) -> String {
    let mut lines = String::new();
    for line in opts
        .partition
        .iter()
        .map(|p| format!("--partition={p}"))
        .chain(opts.account.iter().map(|a| format!("--account={a}")))
        .chain(opts.extra.iter().cloned())
    {
        lines.push_str(&format!("#SBATCH {line}\n"));
    }
    lines
}

/// The scripts and task list for `exp` at `profile` (nothing is written).
pub fn plan(
    exp: &Expanded,
    sweep_file: &Path,
    profile: &str,
    layout: &Layout,
    opts: &SlurmOptions,
) -> Result<SlurmPlan> {
    opts.validate()?;
    let results = absolute(&layout.root)?;
    let sweep_file = absolute(sweep_file)?;
    let dir = results.join("slurm").join(&exp.name);
    let n = opts
        .shards
        .unwrap_or_else(|| group_keys(&exp.jobs).len().clamp(1, 1000));
    let (tasks, pending_jobs) = pending_shards(exp, layout, n);
    let array = array_ranges(&tasks);
    for (what, p) in [("results", &results), ("workdir", &opts.workdir)] {
        if p.display().to_string().chars().any(char::is_whitespace) {
            return Err(Error::param(
                what,
                p.display(),
                "#SBATCH lines cannot hold a path with whitespace; use one without",
            ));
        }
    }
    let throttle = opts
        .max_parallel
        .map(|p| format!("%{p}"))
        .unwrap_or_default();
    let site_lines = site_lines(opts);
    let logs = dir.join("logs");
    let bin = sh_quote(&opts.binary);
    let (file_q, results_q) = (sh_quote(&sweep_file), sh_quote(&results));
    let header = |name: &str, log: &str| {
        format!(
            "#!/bin/bash\n\
             # Written by `uav-isac sweep --slurm` for sweep {sweep} (profile {profile}).\n\
             #SBATCH --job-name={name}\n\
             {site_lines}\
             #SBATCH --chdir={workdir}\n\
             #SBATCH --output={log}\n\
             #SBATCH --open-mode=append\n",
            sweep = exp.name,
            workdir = opts.workdir.display(),
            log = logs.join(log).display(),
        )
    };
    let array_script = format!(
        "{header}\
         #SBATCH --array={array}{throttle}\n\
         #SBATCH --cpus-per-task={cpus}\n\
         #SBATCH --time={time}\n\
         #SBATCH --signal=B:USR1@{lead}\n\
         #SBATCH --requeue\n\
         set -u\n\
         BIN=${{UAV_ISAC_BIN:-{bin}}}\n\
         echo \"task ${{SLURM_ARRAY_TASK_ID}}/{n} job ${{SLURM_JOB_ID}} on $(hostname) restart ${{SLURM_RESTART_COUNT:-0}}\"\n\
         # The sweep runs as a job step (so `scancel --signal` reaches it) in the background (so\n\
         # this shell can forward the time-limit warning): it checkpoints its trainings and\n\
         # exits with {code}, and the task requeues itself.\n\
         srun --ntasks=1 --cpus-per-task={cpus} \"$BIN\" sweep {file_q} --profile {profile} --shard \"${{SLURM_ARRAY_TASK_ID}}/{n}\" \\\n\
         \x20 --results {results_q} --progress never --jobs {cpus} --checkpoint-every {every} &\n\
         child=$!\n\
         trap 'kill -USR1 \"$child\" 2>/dev/null' USR1\n\
         trap 'kill -TERM \"$child\" 2>/dev/null' TERM\n\
         wait \"$child\"; rc=$?\n\
         while kill -0 \"$child\" 2>/dev/null; do wait \"$child\"; rc=$?; done\n\
         echo \"sweep exited with $rc\"\n\
         if [ \"$rc\" -eq {code} ]; then\n\
         \x20 scontrol requeue \"${{SLURM_JOB_ID}}\"\n\
         \x20 exit 0\n\
         fi\n\
         exit \"$rc\"\n",
        header = header(&format!("uav-isac-{}", exp.name), "task_%A_%a.out"),
        cpus = opts.cpus_per_task,
        time = opts.time,
        lead = opts.signal_lead_s,
        every = opts.checkpoint_every_s,
        code = EXIT_INTERRUPTED,
    );
    let collect_script = format!(
        "{header}\
         #SBATCH --cpus-per-task=1\n\
         #SBATCH --time=01:00:00\n\
         set -u\n\
         BIN=${{UAV_ISAC_BIN:-{bin}}}\n\
         # Exits non-zero when jobs are missing: see {results}/failed/ and the task logs.\n\
         \"$BIN\" collect {file_q} --profile {profile} --results {results_q} --require-complete\n",
        header = header(&format!("uav-isac-{}-collect", exp.name), "collect_%j.out"),
        results = results.display(),
    );
    Ok(SlurmPlan {
        dir,
        array_script,
        collect_script,
        tasks,
        n_shards: n,
        pending_jobs,
    })
}

/// Writes the two scripts (atomically) and the log directory.
pub fn write(plan: &SlurmPlan) -> Result<()> {
    std::fs::create_dir_all(plan.logs()).map_err(|e| Error::io(plan.logs(), e))?;
    for (path, text) in [
        (plan.array_path(), &plan.array_script),
        (plan.collect_path(), &plan.collect_script),
    ] {
        uav_isac_sim::io::write_atomic(&path, |f| {
            use std::io::Write;
            f.write_all(text.as_bytes())
                .map_err(|e| Error::io(&path, e))
        })?;
    }
    Ok(())
}

/// The sbatch commands that submit `plan`; `ARRAY_JOB_ID` stands for the first one's id.
pub fn commands(plan: &SlurmPlan) -> Vec<String> {
    let mut out = Vec::new();
    let dep = if plan.tasks.is_empty() {
        String::new()
    } else {
        out.push(format!("sbatch --parsable {}", plan.array_path().display()));
        "--dependency=afterany:ARRAY_JOB_ID ".to_string()
    };
    out.push(format!(
        "sbatch --parsable {dep}{}",
        plan.collect_path().display()
    ));
    out
}

fn sbatch(args: &[String]) -> Result<String> {
    let out = std::process::Command::new("sbatch")
        .args(args)
        .output()
        .map_err(|e| Error::io("sbatch", e))?;
    if !out.status.success() {
        return Err(Error::param(
            "submit",
            format!("sbatch {}", args.join(" ")),
            format!(
                "sbatch failed ({}): {}",
                out.status,
                String::from_utf8_lossy(&out.stderr).trim()
            ),
        ));
    }
    // --parsable prints "id" or "id;cluster".
    let text = String::from_utf8_lossy(&out.stdout);
    Ok(text.trim().split(';').next().unwrap_or("").to_string())
}

/// Submits the array (when it has tasks) and the collect job; returns their job ids.
pub fn submit(plan: &SlurmPlan) -> Result<(Option<String>, String)> {
    let array = if plan.tasks.is_empty() {
        None
    } else {
        Some(sbatch(&[
            "--parsable".into(),
            plan.array_path().display().to_string(),
        ])?)
    };
    let mut args = vec!["--parsable".to_string()];
    if let Some(id) = &array {
        args.push(format!("--dependency=afterany:{id}"));
    }
    args.push(plan.collect_path().display().to_string());
    let collect = sbatch(&args)?;
    Ok((array, collect))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn array_ranges_compress_runs() {
        assert_eq!(array_ranges(&[0, 1, 2, 3, 7, 9, 10]), "0-3,7,9-10");
        assert_eq!(array_ranges(&[5]), "5");
        assert_eq!(array_ranges(&[]), "");
    }

    #[test]
    fn time_limits_are_checked() {
        for ok in ["04:00:00", "1-12:30:00", "00:00:59"] {
            assert!(parse_time(ok).is_ok(), "{ok}");
        }
        for bad in ["4h", "04:00", "04:60:00", "x-01:00:00", "1:00:00"] {
            let e = parse_time(bad).unwrap_err().to_string();
            assert!(e.contains("time") && e.contains("HH:MM:SS"), "{e}");
        }
    }
}
