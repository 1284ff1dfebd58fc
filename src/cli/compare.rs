//! `sailcycler compare A B`: two studies' results folders cell by cell.

use sailcycler::report::output;
use sailcycler::study::compare::compare;
use sailcycler::{Error, Result};
use std::path::{Path, PathBuf};

/// Compare the results folders `a` (reference) and `b`: print a Markdown table and, with
/// `out`, write `compare.csv`, `compare.md` and (unless `no_figures`) `compare.{png,svg}`.
/// `labels` is `"A,B"`; by default the folders' names.
pub fn run(
    a: PathBuf,
    b: PathBuf,
    labels: Option<String>,
    out: Option<PathBuf>,
    no_figures: bool,
) -> Result<()> {
    let name = |p: &Path| {
        p.file_name()
            .map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into())
    };
    let labels: [String; 2] = match labels {
        None => [name(&a), name(&b)],
        Some(l) => match l.split(',').map(str::trim).collect::<Vec<_>>()[..] {
            [x, y] if !x.is_empty() && !y.is_empty() => [x.to_string(), y.to_string()],
            _ => {
                return Err(Error::invalid(
                    "--labels",
                    l,
                    "two non-empty labels separated by a comma, e.g. open,closed",
                ))
            }
        },
    };
    if let Some(dir) = &out {
        output::ensure_writable_dir(dir)?;
    }
    let cmp = compare(&a, &b, [&labels[0], &labels[1]])?;
    let table = cmp.markdown();
    out!("{table}");
    if let Some(dir) = out {
        output::write_atomic(&dir.join("compare.csv"), cmp.csv().as_bytes())?;
        output::write_atomic(&dir.join("compare.md"), table.as_bytes())?;
        if !no_figures {
            cmp.write_figure(&dir.join("compare"))?;
        }
        eprintln!("wrote {}", dir.display());
    }
    Ok(())
}
