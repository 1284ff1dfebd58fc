//! `sailcycler slurm` and `sailcycler status` as a user runs them, without a Slurm cluster:
//! `--dry-run` writes the scripts and submits nothing, bad flags are refused naming the flag
//! before anything is written, and `status` on a partial folder names the missing slice and
//! exits non-zero (3). `.ci/slurm/test.sh` runs the same commands on a real one-node cluster.

use std::path::Path;
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_sailcycler");

/// The CI Slurm test's study (.ci/slurm/rows.toml): three rows of two self-cycler cells
/// (Nℓ = 3, 4, 5 × v∞ ≥ 0.5, 1 km/s), one trial each. Cells are ordered column by column, so slice I of 3 is row I: a cell waits only for the
/// cell before it in its own slice, and slices can run alone.
const STUDY: &str = include_str!("../.ci/slurm/rows.toml");

/// Run the binary in `dir` with `PATH` emptied of Slurm (no `sbatch`, `sacct`, `scontrol`).
fn run(dir: &Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(dir)
        .env("PATH", "/nonexistent")
        .output()
        .expect("run sailcycler")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn study_dir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("rows.toml"), STUDY).unwrap();
    dir
}

#[test]
fn dry_run_writes_the_scripts_and_submits_nothing() {
    let dir = study_dir();
    let o = run(
        dir.path(),
        &[
            "slurm",
            "rows.toml",
            "--out",
            "out",
            "--slices",
            "3",
            "--partition",
            "short",
            "--time",
            "0:30:00",
            "--cpus-per-task",
            "2",
            "--extra-sbatch=--mem=2G",
            "--dry-run",
        ],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    let stdout = text(&o.stdout);
    assert!(stdout.contains("dry run: would submit"), "{stdout}");
    let slurm = dir.path().join("out/slurm");
    let array = std::fs::read_to_string(slurm.join("array.sbatch")).unwrap();
    let merge = std::fs::read_to_string(slurm.join("merge.sbatch")).unwrap();
    let out = dir.path().join("out");
    let config = dir.path().join("rows.toml");
    for want in [
        "#SBATCH --array=1-3\n".to_string(),
        "#SBATCH --partition=short\n".into(),
        "#SBATCH --time=0:30:00\n".into(),
        "#SBATCH --cpus-per-task=2\n".into(),
        "#SBATCH --mem=2G\n".into(),
        format!(
            "exec '{BIN}' study '{}' --out '{}' --shard \"$SLURM_ARRAY_TASK_ID/3\" --quiet --no-figures\n",
            config.display(),
            out.display()
        ),
    ] {
        assert!(array.contains(&want), "missing {want:?} in\n{array}");
    }
    for want in [
        "#SBATCH --dependency=afterok:ARRAY_JOB_ID\n".to_string(),
        "#SBATCH --kill-on-invalid-dep=yes\n".into(),
        format!("'{BIN}' status '{}' --slices 3 --no-jobs\n", out.display()),
        format!(
            "exec '{BIN}' study '{}' --out '{}' --quiet\n",
            config.display(),
            out.display()
        ),
    ] {
        assert!(merge.contains(&want), "missing {want:?} in\n{merge}");
    }
    assert!(slurm.join("study.toml").is_file());
    assert!(slurm.join("logs").is_dir(), "sbatch needs the log folder");
    assert!(
        !slurm.join("jobs.json").exists(),
        "a dry run records no jobs"
    );
    assert!(!out.join("cells").exists());
}

#[test]
fn bad_flags_are_refused_naming_the_flag_before_anything_is_written() {
    let dir = study_dir();
    let base = ["slurm", "rows.toml", "--out", "out", "--dry-run"];
    for (extra, flag) in [
        (&["--slices", "0"][..], "--slices"),
        (&["--slices", "7"], "--slices"),
        (&["--slices", "many"], "--slices"),
        (&["--slices", "3", "--time", "1:99:00"], "--time"),
        (&["--slices", "3", "--time", "0"], "--time"),
        (
            &["--slices", "3", "--cpus-per-task", "0"],
            "--cpus-per-task",
        ),
        (&["--slices", "3", "--partition", "a b"], "--partition"),
        (&["--slices", "3", "--account", "x;rm"], "--account"),
        (
            &["--slices", "3", "--extra-sbatch=--array=1-9"],
            "--extra-sbatch",
        ),
        (
            &["--slices", "3", "--extra-sbatch", "mem=4G"],
            "--extra-sbatch",
        ),
    ] {
        let args: Vec<&str> = base.iter().chain(extra).copied().collect();
        let o = run(dir.path(), &args);
        let stderr = text(&o.stderr);
        assert!(!o.status.success(), "{extra:?} accepted");
        assert!(stderr.contains(flag), "{extra:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert!(!dir.path().join("out").exists(), "{extra:?} wrote OUT");
    }
    // the allowed range is named
    let o = run(
        dir.path(),
        &["slurm", "rows.toml", "--out", "out", "--slices", "7"],
    );
    assert!(text(&o.stderr).contains("1 ≤ N ≤ 6"), "{}", text(&o.stderr));
    // a real submission without sbatch fails naming it, and records nothing
    let o = run(
        dir.path(),
        &["slurm", "rows.toml", "--out", "out", "--slices", "3"],
    );
    assert!(!o.status.success());
    assert!(text(&o.stderr).contains("sbatch"), "{}", text(&o.stderr));
    assert!(!dir.path().join("out/slurm/jobs.json").exists());
}

#[test]
fn status_names_the_missing_slice_and_resubmission_runs_only_it() {
    let dir = study_dir();
    // slices 1 and 3 ran, slice 2 did not
    for shard in ["1/3", "3/3"] {
        let o = run(
            dir.path(),
            &[
                "study",
                "rows.toml",
                "--out",
                "out",
                "--shard",
                shard,
                "--quiet",
                "--no-figures",
            ],
        );
        assert!(o.status.success(), "{}", text(&o.stderr));
    }
    let o = run(dir.path(), &["status", "out", "--slices", "3"]);
    assert_eq!(o.status.code(), Some(3), "{}", text(&o.stderr));
    let stdout = text(&o.stdout);
    assert!(stdout.contains("4 of 6 cells done, 2 missing"), "{stdout}");
    assert!(
        stdout.contains("slice 2/3: 0 of 2 done, missing n4_v0.5, n4_v1"),
        "{stdout}"
    );
    assert!(stdout.contains("slice 1/3: 2 of 2 done\n"), "{stdout}");
    assert!(stdout.contains("jobs: none recorded"), "{stdout}");
    let o = run(dir.path(), &["status", "out", "--slices", "3", "--json"]);
    assert_eq!(o.status.code(), Some(3));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["progress"]["done"], 4);
    assert_eq!(v["progress"]["slices"][1]["missing"][0], "n4_v0.5");
    assert_eq!(
        v["progress"]["slices"][2]["missing"]
            .as_array()
            .unwrap()
            .len(),
        0
    );
    // the re-submission's array holds only slice 2, still of 3
    let o = run(
        dir.path(),
        &[
            "slurm",
            "rows.toml",
            "--out",
            "out",
            "--slices",
            "3",
            "--dry-run",
        ],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("slices with missing cells: 2\n"));
    let array = std::fs::read_to_string(dir.path().join("out/slurm/array.sbatch")).unwrap();
    assert!(array.contains("#SBATCH --array=2\n"), "{array}");
    assert!(
        array.contains("--shard \"$SLURM_ARRAY_TASK_ID/3\""),
        "{array}"
    );
    // slice 2 done: complete, and only the merge is left to submit
    let o = run(
        dir.path(),
        &[
            "study",
            "rows.toml",
            "--out",
            "out",
            "--shard",
            "2/3",
            "--quiet",
            "--no-figures",
        ],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    let o = run(dir.path(), &["status", "out", "--slices", "3"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stdout));
    assert!(text(&o.stdout).contains("6 of 6 cells done, 0 missing"));
    let o = run(
        dir.path(),
        &[
            "slurm",
            "rows.toml",
            "--out",
            "out",
            "--slices",
            "3",
            "--dry-run",
        ],
    );
    assert!(
        text(&o.stdout).contains("would submit only the merge job"),
        "{}",
        text(&o.stdout)
    );
    assert!(!dir.path().join("out/slurm/array.sbatch").exists());
    let merge = std::fs::read_to_string(dir.path().join("out/slurm/merge.sbatch")).unwrap();
    assert!(!merge.contains("--dependency"), "{merge}");
    // a folder that is no study's
    let o = run(dir.path(), &["status", "nowhere"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o.stderr).contains("DIR"), "{}", text(&o.stderr));
}
