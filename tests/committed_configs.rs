//! Every committed input still loads: the paper's study and problem files (with the ballistic
//! searches' problems), the examples, and the `study.toml` recorded in every committed
//! results folder and input folder (the TOML format is frozen).

#[path = "common/backend.rs"]
mod backend;

use sailcycler::config::ProblemConfig;
use sailcycler::study::StudyConfig;
use std::path::{Path, PathBuf};

fn tomls(dir: &Path, name: Option<&str>, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()) {
        if e.is_dir() {
            tomls(&e, name, out);
        } else if e.extension().is_some_and(|x| x == "toml")
            && name.is_none_or(|n| e.file_name().is_some_and(|f| f == n))
        {
            out.push(e);
        }
    }
}

#[test]
fn committed_inputs_load() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    tomls(&root.join("papers/sail-cyclers/configs"), None, &mut files);
    for inputs in ["papers/sail-cyclers/inputs", "papers/real-dates/inputs"] {
        tomls(&root.join(inputs), Some("study.toml"), &mut files);
    }
    tomls(&root.join("papers/real-dates/configs"), None, &mut files);
    tomls(
        &root.join("papers/real-dates/results"),
        Some("study.toml"),
        &mut files,
    );
    tomls(&root.join("examples"), None, &mut files);
    tomls(
        &root.join("papers/sail-cyclers/results"),
        Some("study.toml"),
        &mut files,
    );
    assert!(files.len() > 40, "{} files", files.len());
    let mut failed = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        if !backend::loads_in_this_build(&text) {
            continue;
        }
        let loaded = if text.lines().any(|l| l.trim() == "kind = \"transfer\"") {
            // a sail transfer (docs/transfer.md)
            sailcycler::transfer::TransferConfig::from_toml(&text)
                .and_then(|c| c.to_problem().map(|_| ()))
        } else if text.contains("[study]") {
            // and the study.toml a run writes back reads as the same study
            StudyConfig::from_toml(&text).and_then(|cfg| {
                let again = StudyConfig::from_toml(&toml::to_string(&cfg)?)?;
                assert_eq!(again, cfg, "{}", f.display());
                Ok(())
            })
        } else {
            ProblemConfig::from_toml(&text).and_then(|c| c.to_chain().map(|_| ()))
        };
        if let Err(e) = loaded {
            failed.push(format!("{}: {e}", f.display()));
        }
    }
    assert!(failed.is_empty(), "{}", failed.join("\n"));
}
