//! The batch scripts of a study on Slurm: `array.sbatch` (one array task a slice) and
//! `merge.sbatch` (the unsharded study on the complete folder once the array succeeded),
//! and the validation of the options they carry.

use crate::error::{Error, Result};
use std::path::PathBuf;

/// Largest number of slices: Slurm's default `MaxArraySize` is 1001 (task ids 0 … 1000).
pub const MAX_SLICES: usize = 1000;

/// The Slurm options of the jobs of a study (`sailcycler slurm` flags).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SbatchOptions {
    /// Number of slices N (array tasks 1 … N, task I runs `--shard I/N`).
    pub slices: usize,
    /// `--partition`.
    pub partition: Option<String>,
    /// `--time`, in one of Slurm's formats (see [`parse_time`]).
    pub time: Option<String>,
    /// `--cpus-per-task` (each task runs its cell's trials on that many CPUs).
    pub cpus_per_task: Option<u32>,
    /// `--account`.
    pub account: Option<String>,
    /// Further `#SBATCH` lines for both jobs, each one option (`--mem=4G`, `--qos=long`).
    pub extra: Vec<String>,
}

impl SbatchOptions {
    /// Refuse options that would write a broken script or a job Slurm rejects, naming the flag,
    /// the value and the allowed range; `cells` is the number of cells of the study (a slice
    /// without cells is refused).
    pub fn validate(&self, cells: usize) -> Result<()> {
        let most = cells.min(MAX_SLICES);
        if self.slices < 1 || self.slices > most {
            return Err(Error::invalid(
                "--slices",
                self.slices,
                format!(
                    "1 ≤ N ≤ {most} (the study has {cells} cells; at most {MAX_SLICES} array tasks)"
                ),
            ));
        }
        if let Some(t) = &self.time {
            parse_time(t)?;
        }
        if self.cpus_per_task == Some(0) {
            return Err(Error::invalid("--cpus-per-task", 0, "an integer ≥ 1"));
        }
        for (flag, value) in [
            ("--partition", &self.partition),
            ("--account", &self.account),
        ] {
            if let Some(v) = value {
                check_name(flag, v)?;
            }
        }
        for arg in &self.extra {
            check_extra(arg)?;
        }
        Ok(())
    }
}

/// A partition or account name: non-empty, letters, digits and `_ - . + :` only (nothing the
/// script's `#SBATCH` line or a shell would read differently).
fn check_name(flag: &str, v: &str) -> Result<()> {
    let ok = !v.is_empty()
        && v.chars()
            .all(|c| c.is_ascii_alphanumeric() || "_-.+:".contains(c));
    if ok {
        Ok(())
    } else {
        Err(Error::invalid(
            flag,
            format!("\"{v}\""),
            "a non-empty name of letters, digits and _ - . + :",
        ))
    }
}

/// An `--extra-sbatch` option: one `-x`/`--name[=value]` without line breaks, and none of
/// the options the command sets itself.
fn check_extra(arg: &str) -> Result<()> {
    const OWN: [&str; 6] = [
        "--array",
        "--dependency",
        "--output",
        "--job-name",
        "--chdir",
        "--kill-on-invalid-dep",
    ];
    let name = arg.split(['=', ' ']).next().unwrap_or("");
    if !arg.starts_with('-') || arg.contains(['\n', '\r']) || arg.trim() != arg {
        return Err(Error::invalid(
            "--extra-sbatch",
            format!("\"{}\"", arg.escape_debug()),
            "one sbatch option on one line, e.g. --mem=4G or --qos=long",
        ));
    }
    if OWN.contains(&name) || ["-a", "-d", "-o", "-J", "-D"].contains(&name) {
        return Err(Error::invalid(
            "--extra-sbatch",
            format!("\"{arg}\""),
            format!(
                "an option other than {} (set by sailcycler slurm)",
                OWN.join(", ")
            ),
        ));
    }
    Ok(())
}

/// A Slurm time limit in seconds: `M`, `M:S`, `H:M:S`, `D-H`, `D-H:M` or `D-H:M:S` (minutes
/// and seconds after the first field below 60, hours after a day count below 24), greater
/// than zero.
pub fn parse_time(s: &str) -> Result<u64> {
    let bad = || {
        Error::invalid(
            "--time",
            format!("\"{s}\""),
            "a positive time limit as M, M:S, H:M:S, D-H, D-H:M or D-H:M:S (e.g. 90, 1:30:00, 2-00:00:00)",
        )
    };
    let num = |t: &str| -> Result<u64> {
        if t.is_empty() || t.len() > 9 || !t.bytes().all(|b| b.is_ascii_digit()) {
            return Err(bad());
        }
        t.parse().map_err(|_| bad())
    };
    let below = |v: u64, limit: u64| if v < limit { Ok(v) } else { Err(bad()) };
    let secs = match s.split_once('-') {
        Some((d, rest)) => {
            let days = num(d)?;
            let f: Vec<&str> = rest.split(':').collect();
            let (h, m, sec) = match f.as_slice() {
                [h] => (num(h)?, 0, 0),
                [h, m] => (num(h)?, below(num(m)?, 60)?, 0),
                [h, m, x] => (num(h)?, below(num(m)?, 60)?, below(num(x)?, 60)?),
                _ => return Err(bad()),
            };
            days * 86_400 + below(h, 24)? * 3600 + m * 60 + sec
        }
        None => {
            let f: Vec<&str> = s.split(':').collect();
            match f.as_slice() {
                [m] => num(m)? * 60,
                [m, x] => num(m)? * 60 + below(num(x)?, 60)?,
                [h, m, x] => num(h)? * 3600 + below(num(m)?, 60)? * 60 + below(num(x)?, 60)?,
                _ => return Err(bad()),
            }
        }
    };
    if secs == 0 {
        return Err(bad());
    }
    Ok(secs)
}

/// The absolute paths a job needs: the executable, the study file, the results folder and the
/// working directory (where relative paths inside the study file, `initial_solution` and
/// `previous_run`, are resolved, as in the submitting shell).
#[derive(Debug, Clone, PartialEq)]
pub struct JobPaths {
    /// The `sailcycler` binary (the running executable).
    pub exe: PathBuf,
    /// The study file.
    pub config: PathBuf,
    /// The results folder shared by every slice.
    pub out: PathBuf,
    /// The working directory of the jobs.
    pub workdir: PathBuf,
}

/// `s` quoted for a POSIX shell (single quotes; a `'` inside becomes `'\''`).
pub fn shell_quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

/// The Slurm job name of a study: `sailcycler-` and its name, characters other than letters,
/// digits, `-` and `_` replaced by `-`, at most 64 characters.
pub fn job_name(study: &str) -> String {
    let clean: String = study
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '-'
            }
        })
        .take(53)
        .collect();
    format!("sailcycler-{clean}")
}

/// Slice numbers as a Slurm `--array` list, consecutive runs as ranges: `[1, 2, 3, 5]` →
/// `1-3,5`.
pub fn array_spec(slices: &[usize]) -> String {
    let mut sorted = slices.to_vec();
    sorted.sort_unstable();
    sorted.dedup();
    let mut parts = Vec::new();
    let mut i = 0;
    while i < sorted.len() {
        let start = sorted[i];
        let mut end = start;
        while i + 1 < sorted.len() && sorted[i + 1] == end + 1 {
            i += 1;
            end = sorted[i];
        }
        parts.push(if end == start {
            start.to_string()
        } else {
            format!("{start}-{end}")
        });
        i += 1;
    }
    parts.join(",")
}

/// The `#SBATCH` lines both jobs share: partition, time, CPUs, account, extra options.
fn common_lines(opts: &SbatchOptions, paths: &JobPaths) -> String {
    let mut s = format!("#SBATCH --chdir={}\n", paths.workdir.display());
    let mut line = |flag: &str, v: &Option<String>| {
        if let Some(v) = v {
            s.push_str(&format!("#SBATCH --{flag}={v}\n"));
        }
    };
    line("partition", &opts.partition);
    line("time", &opts.time);
    line("cpus-per-task", &opts.cpus_per_task.map(|c| c.to_string()));
    line("account", &opts.account);
    for e in &opts.extra {
        s.push_str(&format!("#SBATCH {e}\n"));
    }
    s
}

/// The shell prologue of both jobs: strict mode, and the trials of a cell on the task's CPUs
/// (rayon, which launches them, would otherwise use every CPU of the node).
const PROLOGUE: &str = "set -euo pipefail\n\
# the trials of a cell run on the CPUs of the task\n\
export RAYON_NUM_THREADS=\"${SLURM_CPUS_PER_TASK:-1}\"\n";

/// `array.sbatch`: an array over `run` (slice numbers in 1 … N), task I running slice I/N of
/// the study into the shared folder (N baked in: a re-submission of some slices keeps N).
pub fn array_script(opts: &SbatchOptions, paths: &JobPaths, study: &str, run: &[usize]) -> String {
    let n = opts.slices;
    let logs = paths.out.join("slurm").join("logs");
    format!(
        "#!/bin/bash\n\
         # Study \"{study}\", slices {spec} of {n}: array task I runs --shard I/{n} into one shared\n\
         # results folder (written by `sailcycler slurm`; re-run that command to re-submit)\n\
         #SBATCH --job-name={name}\n\
         #SBATCH --array={spec}\n\
         #SBATCH --output={logs}/slice-%a-%A.out\n\
         {common}\
         {PROLOGUE}\
         exec {exe} study {config} --out {out} --shard \"$SLURM_ARRAY_TASK_ID/{n}\" --quiet --no-figures\n",
        spec = array_spec(run),
        name = job_name(study),
        logs = logs.display(),
        common = common_lines(opts, paths),
        exe = shell_quote(&paths.exe.to_string_lossy()),
        config = shell_quote(&paths.config.to_string_lossy()),
        out = shell_quote(&paths.out.to_string_lossy()),
    )
}

/// `merge.sbatch`: after the array job `after` succeeded (`--dependency=afterok`, and
/// cancelled when it cannot: `--kill-on-invalid-dep=yes`), checks that every cell is done
/// (`sailcycler status`, exit 3 otherwise, so it never computes missing cells itself) and
/// runs the unsharded study on the complete folder: its sweeps, `grid.csv`, `summary.json`
/// and figures. `after` is `None` when no slice is submitted with it; in a dry run, where
/// the array has no id yet, the caller passes a placeholder.
pub fn merge_script(
    opts: &SbatchOptions,
    paths: &JobPaths,
    study: &str,
    after: Option<&str>,
) -> String {
    let logs = paths.out.join("slurm").join("logs");
    let dependency = after.map_or(String::new(), |id| {
        format!("#SBATCH --dependency=afterok:{id}\n#SBATCH --kill-on-invalid-dep=yes\n")
    });
    format!(
        "#!/bin/bash\n\
         # Study \"{study}\": the outputs of the complete results folder once every slice is done\n\
         # (written by `sailcycler slurm`)\n\
         #SBATCH --job-name={name}-merge\n\
         #SBATCH --output={logs}/merge-%j.out\n\
         {dependency}\
         {common}\
         {PROLOGUE}\
         {exe} status {out} --slices {n} --no-jobs\n\
         exec {exe} study {config} --out {out} --quiet\n",
        name = job_name(study),
        logs = logs.display(),
        common = common_lines(opts, paths),
        n = opts.slices,
        exe = shell_quote(&paths.exe.to_string_lossy()),
        config = shell_quote(&paths.config.to_string_lossy()),
        out = shell_quote(&paths.out.to_string_lossy()),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paths() -> JobPaths {
        JobPaths {
            exe: "/opt/bin/sailcycler".into(),
            config: "/home/u/s3 it's.toml".into(),
            out: "/scratch/s3".into(),
            workdir: "/home/u".into(),
        }
    }

    fn opts(slices: usize) -> SbatchOptions {
        SbatchOptions {
            slices,
            partition: Some("long".into()),
            time: Some("2-00:00:00".into()),
            cpus_per_task: Some(8),
            account: Some("proj42".into()),
            extra: vec!["--mem=4G".into()],
        }
    }

    #[test]
    fn the_array_script_runs_each_slice_of_n_into_the_shared_folder() {
        let s = array_script(&opts(4), &paths(), "S3 simple", &[1, 2, 3, 4]);
        let lines: Vec<&str> = s.lines().collect();
        assert_eq!(lines[0], "#!/bin/bash");
        for want in [
            "#SBATCH --array=1-4",
            "#SBATCH --job-name=sailcycler-S3-simple",
            "#SBATCH --output=/scratch/s3/slurm/logs/slice-%a-%A.out",
            "#SBATCH --chdir=/home/u",
            "#SBATCH --partition=long",
            "#SBATCH --time=2-00:00:00",
            "#SBATCH --cpus-per-task=8",
            "#SBATCH --account=proj42",
            "#SBATCH --mem=4G",
            "exec '/opt/bin/sailcycler' study '/home/u/s3 it'\\''s.toml' --out '/scratch/s3' \
             --shard \"$SLURM_ARRAY_TASK_ID/4\" --quiet --no-figures",
        ] {
            assert!(lines.contains(&want), "missing {want:?} in\n{s}");
        }
        // every #SBATCH line before the first command (sbatch stops reading at it)
        let first_cmd = lines
            .iter()
            .position(|l| !l.starts_with('#') && !l.is_empty())
            .unwrap();
        assert!(lines[first_cmd..].iter().all(|l| !l.starts_with("#SBATCH")));
        // a re-submission of some slices keeps N in --shard
        let again = array_script(&opts(4), &paths(), "S3 simple", &[2, 4]);
        assert!(again.contains("#SBATCH --array=2,4\n"), "{again}");
        assert!(again.contains("--shard \"$SLURM_ARRAY_TASK_ID/4\""));
        assert!(!again.contains("--dependency"));
    }

    #[test]
    fn the_merge_script_waits_for_the_array_and_refuses_missing_cells() {
        let s = merge_script(&opts(4), &paths(), "S3", Some("1234"));
        for want in [
            "#SBATCH --dependency=afterok:1234\n",
            "#SBATCH --kill-on-invalid-dep=yes\n",
            "#SBATCH --job-name=sailcycler-S3-merge\n",
            "#SBATCH --output=/scratch/s3/slurm/logs/merge-%j.out\n",
            "'/opt/bin/sailcycler' status '/scratch/s3' --slices 4 --no-jobs\n",
            "exec '/opt/bin/sailcycler' study '/home/u/s3 it'\\''s.toml' --out '/scratch/s3' --quiet\n",
        ] {
            assert!(s.contains(want), "missing {want:?} in\n{s}");
        }
        assert!(!s.contains("--shard") && !s.contains("--array"));
        let alone = merge_script(&opts(4), &paths(), "S3", None);
        assert!(!alone.contains("--dependency") && !alone.contains("kill-on-invalid-dep"));
        let bare = merge_script(
            &SbatchOptions {
                slices: 2,
                ..Default::default()
            },
            &paths(),
            "S3",
            None,
        );
        assert!(
            !bare.contains("--partition") && !bare.contains("--time"),
            "{bare}"
        );
    }

    #[test]
    fn array_lists_compress_runs() {
        assert_eq!(array_spec(&[1, 2, 3]), "1-3");
        assert_eq!(array_spec(&[5, 1, 2, 3, 7, 8]), "1-3,5,7-8");
        assert_eq!(array_spec(&[2]), "2");
    }

    #[test]
    fn time_limits_in_slurm_formats() {
        assert_eq!(parse_time("90").unwrap(), 5400);
        assert_eq!(parse_time("10:30").unwrap(), 630);
        assert_eq!(parse_time("1:30:00").unwrap(), 5400);
        assert_eq!(parse_time("2-12").unwrap(), 2 * 86400 + 12 * 3600);
        assert_eq!(parse_time("1-0:30").unwrap(), 86400 + 1800);
        assert_eq!(parse_time("1-00:00:01").unwrap(), 86401);
        for bad in [
            "", "0", "0:00:00", "1:60:00", "1:00:60", "1-24", "x", "1:2:3:4", "-1", "1h", " 5",
        ] {
            let e = parse_time(bad).unwrap_err().to_string();
            assert!(e.contains("--time") && e.contains("H:M:S"), "{bad}: {e}");
        }
    }

    #[test]
    fn invalid_options_are_refused_naming_the_flag_and_range() {
        let err = |o: SbatchOptions| o.validate(6).unwrap_err().to_string();
        let e = err(SbatchOptions {
            slices: 0,
            ..opts(1)
        });
        assert!(e.contains("--slices") && e.contains("1 ≤ N ≤ 6"), "{e}");
        assert!(err(SbatchOptions {
            slices: 7,
            ..opts(1)
        })
        .contains("--slices"));
        assert!(err(SbatchOptions {
            cpus_per_task: Some(0),
            ..opts(2)
        })
        .contains("--cpus-per-task"));
        assert!(err(SbatchOptions {
            partition: Some("a b".into()),
            ..opts(2)
        })
        .contains("--partition"));
        assert!(err(SbatchOptions {
            account: Some(String::new()),
            ..opts(2)
        })
        .contains("--account"));
        assert!(err(SbatchOptions {
            time: Some("soon".into()),
            ..opts(2)
        })
        .contains("--time"));
        for extra in [
            "mem=4G",
            "--mem=4G\n#SBATCH --x",
            "--array=1-9",
            "--dependency=after:1",
            "-o x",
        ] {
            let e = err(SbatchOptions {
                extra: vec![extra.into()],
                ..opts(2)
            });
            assert!(e.contains("--extra-sbatch"), "{extra}: {e}");
        }
        assert!(opts(6).validate(6).is_ok());
    }
}
