//! From the inputs and output flags to a checked list of jobs, before
//! any work: folders walked, outputs mapped, collisions and unwritable
//! places refused (the same checks in dry and real runs).

use std::collections::HashSet;
use std::path::{Path, PathBuf};

/// `-` as an input or output: standard input or output.
pub const STDIO: &str = "-";

/// Where one input goes.
#[derive(Debug, Clone)]
pub struct Job {
    /// The input file (`-`: standard input).
    pub input: PathBuf,
    /// The output file (`-`: standard output); `None` for a dry run
    /// without an output.
    pub output: Option<PathBuf>,
}

/// The output flags, as given.
pub struct Outputs<'a> {
    /// `-o FILE`.
    pub output: Option<&'a Path>,
    /// `--out-dir DIR`.
    pub out_dir: Option<&'a Path>,
    /// `--in-place`.
    pub in_place: bool,
    /// `--dry-run`.
    pub dry_run: bool,
    /// `.bin` side files are written beside `.gltf` outputs.
    pub external: bool,
}

/// The jobs and what was passed over while walking folders.
pub struct Plan {
    /// One per input file.
    pub jobs: Vec<Job>,
    /// Notes on links passed over.
    pub notes: Vec<String>,
    /// Per folder given, the files in it that are not `.gltf` or `.glb`:
    /// (the folder, each file as (its path, its canonical path)). Those
    /// the assets use are not worth a note ([`passed_over`]).
    pub others: Vec<(PathBuf, Vec<Other>)>,
}

/// A file of a folder walked that is not `.gltf` or `.glb`: its path
/// relative to the folder, and its canonical path.
pub type Other = (PathBuf, PathBuf);

/// True for a name ending in `.gltf` or `.glb` (any case).
pub fn is_gltf(p: &Path) -> bool {
    matches!(
        p.extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref(),
        Some("gltf" | "glb")
    )
}

/// Every `.gltf`/`.glb` under `dir`, recursively, in order, as paths
/// relative to `dir`, and the other files (relative, canonical);
/// symbolic links to folders are followed once (a loop is passed over,
/// with a note).
fn walk(dir: &Path, notes: &mut Vec<String>) -> Result<(Vec<PathBuf>, Vec<Other>), String> {
    let mut out = Vec::new();
    let mut seen: HashSet<PathBuf> = HashSet::new();
    let mut others = Vec::new();
    let mut stack = vec![PathBuf::new()];
    if let Ok(c) = std::fs::canonicalize(dir) {
        seen.insert(c);
    }
    while let Some(rel) = stack.pop() {
        let here = dir.join(&rel);
        let mut entries: Vec<PathBuf> = std::fs::read_dir(&here)
            .map_err(|e| format!("{}: {e}", here.display()))?
            .filter_map(|e| e.ok().map(|e| e.file_name().into()))
            .collect::<Vec<PathBuf>>();
        entries.sort();
        let mut subdirs = Vec::new();
        for name in entries {
            let path = here.join(&name);
            let rel_path = rel.join(&name);
            if path.is_dir() {
                match std::fs::canonicalize(&path) {
                    Ok(c) if seen.insert(c.clone()) => subdirs.push(rel_path),
                    _ => notes.push(format!(
                        "{}: a link back to a folder already walked; passed over",
                        path.display()
                    )),
                }
            } else if path.is_file() && is_gltf(&path) {
                out.push(rel_path);
            } else {
                let canonical = std::fs::canonicalize(&path).unwrap_or_else(|_| path.clone());
                others.push((rel_path, canonical));
            }
        }
        // depth first, in name order
        stack.extend(subdirs.into_iter().rev());
    }
    out.sort();
    others.sort();
    Ok((out, others))
}

/// The note on the files of the folders walked that are not `.gltf` or
/// `.glb` and that no asset uses (`used`: canonical paths of every file
/// the assets read), one per folder, naming the first few.
pub fn passed_over(
    others: &[(PathBuf, Vec<(PathBuf, PathBuf)>)],
    used: &HashSet<PathBuf>,
) -> Vec<String> {
    const NAMED: usize = 5;
    let mut out = Vec::new();
    for (dir, files) in others {
        let unused: Vec<String> = files
            .iter()
            .filter(|(_, c)| !used.contains(c))
            .map(|(rel, _)| rel.display().to_string())
            .collect();
        if unused.is_empty() {
            continue;
        }
        let mut names = unused
            .iter()
            .take(NAMED)
            .cloned()
            .collect::<Vec<_>>()
            .join(", ");
        if unused.len() > NAMED {
            names.push_str(&format!(" and {} more", unused.len() - NAMED));
        }
        let n = match unused.len() {
            1 => "1 file that is".to_string(),
            n => format!("{n} files that are"),
        };
        out.push(format!(
            "{}: passed over {n} not .gltf or .glb and that no asset there uses: {names}",
            dir.display()
        ));
    }
    out
}

/// Errors unless a file can be created in `dir` (or, when it does not
/// exist yet, in its nearest existing ancestor, where it will be made).
fn check_writable(dir: &Path, what: &str) -> Result<(), String> {
    let mut at = if dir.as_os_str().is_empty() {
        PathBuf::from(".")
    } else {
        dir.to_path_buf()
    };
    while !at.exists() {
        match at.parent() {
            Some(p) if !p.as_os_str().is_empty() => at = p.to_path_buf(),
            _ => {
                at = PathBuf::from(".");
                break;
            }
        }
    }
    if !at.is_dir() {
        return Err(format!("{what}: {} is not a folder", at.display()));
    }
    tempfile::tempfile_in(&at)
        .map(drop)
        .map_err(|e| format!("{what}: cannot write in {}: {}", at.display(), e.kind()))
}

/// The folder of `path` (`.` for a bare name).
fn folder(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// The `.bin` side file a `.gltf` output writes first (`<stem>.bin`).
fn side_file(output: &Path) -> Option<PathBuf> {
    let gltf = output
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf"));
    let stem = output.file_stem()?;
    gltf.then(|| {
        let mut name = stem.to_os_string();
        name.push(".bin");
        folder(output).join(name)
    })
}

/// A path as it would be written, made comparable (see
/// [`crate::gltf_io::resolved`]).
fn comparable(path: &Path) -> PathBuf {
    crate::gltf_io::resolved(path)
}

/// Builds the jobs for `inputs` under `outs`, with every check that can be
/// made before reading any input: output names and extensions, an output
/// that is its own input, two outputs (or side files) on one path, an
/// output over another job's input, and unwritable folders.
pub fn plan(inputs: &[PathBuf], outs: &Outputs<'_>) -> Result<Plan, String> {
    let mut notes = Vec::new();
    let mut others = Vec::new();
    // (input, its path relative to the folder given, for --out-dir)
    let mut found: Vec<(PathBuf, PathBuf)> = Vec::new();
    for p in inputs {
        if p.as_os_str() == STDIO {
            found.push((p.clone(), PathBuf::from("stdin.glb")));
        } else if p.is_dir() {
            let (files, rest) = walk(p, &mut notes)?;
            others.push((p.clone(), rest));
            if files.is_empty() {
                return Err(format!(
                    "{}: no .gltf or .glb file in it or in its subfolders",
                    p.display()
                ));
            }
            found.extend(files.into_iter().map(|rel| (p.join(&rel), rel)));
        } else {
            let name = p.file_name().map(PathBuf::from).unwrap_or_default();
            found.push((p.clone(), name));
        }
    }
    let folders_given = inputs.iter().any(|p| p.is_dir());
    if outs.output.is_some() && (found.len() > 1 || folders_given) {
        return Err("-o takes one input; use --out-dir DIR for several".into());
    }
    if found.iter().filter(|f| f.0.as_os_str() == STDIO).count() > 1 {
        return Err("standard input (-) can be read once".into());
    }
    let mut jobs = Vec::with_capacity(found.len());
    for (input, rel) in found {
        let output = if outs.in_place {
            if input.as_os_str() == STDIO {
                return Err("--in-place cannot write standard input back; give -o".into());
            }
            Some(input.clone())
        } else if let Some(o) = outs.output {
            Some(o.to_path_buf())
        } else if let Some(d) = outs.out_dir {
            Some(d.join(rel))
        } else if outs.dry_run {
            None
        } else {
            return Err("give -o OUTPUT, --out-dir DIR or --in-place".into());
        };
        jobs.push(Job { input, output });
    }
    check_outputs(&jobs, outs)?;
    Ok(Plan {
        jobs,
        notes,
        others,
    })
}

/// The checks of [`plan`] on the outputs.
fn check_outputs(jobs: &[Job], outs: &Outputs<'_>) -> Result<(), String> {
    let inputs: HashSet<PathBuf> = jobs
        .iter()
        .filter(|j| j.input.as_os_str() != STDIO)
        .map(|j| comparable(&j.input))
        .collect();
    // every path an output writes, with the input it comes from
    let mut written: Vec<(PathBuf, &Path)> = Vec::new();
    let mut folders_checked: HashSet<PathBuf> = HashSet::new();
    for job in jobs {
        let Some(out) = &job.output else { continue };
        if out.as_os_str() == STDIO {
            continue;
        }
        if !is_gltf(out) {
            return Err(not_gltf_name(out, outs));
        }
        let main = comparable(out);
        if !outs.in_place && inputs.contains(&main) {
            return Err(format!(
                "{} is an input; writing over it needs --in-place",
                out.display()
            ));
        }
        written.push((main, &job.input));
        if outs.external && !outs.in_place {
            if let Some(bin) = side_file(out) {
                let bin = comparable(&bin);
                if inputs.contains(&bin) {
                    return Err(format!(
                        "{}: its buffer {} would be written over an input (give another name, or --embed)",
                        out.display(),
                        bin.display()
                    ));
                }
                written.push((bin, &job.input));
            }
        }
        let dir = folder(out).to_path_buf();
        if folders_checked.insert(dir.clone()) {
            check_writable(&dir, &out.display().to_string())?;
        }
    }
    written.sort();
    for w in written.windows(2) {
        if w[0].0 == w[1].0 {
            return Err(format!(
                "{} and {} would both write {}",
                w[0].1.display(),
                w[1].1.display(),
                w[0].0.display()
            ));
        }
    }
    Ok(())
}

/// The usage error of `-o OUT` where `OUT` ends neither in `.gltf` nor
/// in `.glb`, with the `.glb` name nearest it.
pub fn not_gltf_output(out: &Path) -> String {
    format!(
        "-o {}: an output must end in .gltf or .glb; did you mean {}?",
        out.display(),
        out.with_extension("glb").display()
    )
}

/// The usage error of an output not named `.gltf` or `.glb`, naming the
/// flag that made it and, for `-o`, the `.glb` name nearest it.
fn not_gltf_name(out: &Path, outs: &Outputs<'_>) -> String {
    let what = "an output must end in .gltf or .glb";
    if outs.output.is_some() {
        not_gltf_output(out)
    } else if outs.in_place {
        format!(
            "--in-place: {}: {what}, and this input is written over itself",
            out.display()
        )
    } else {
        format!(
            "--out-dir: {}: {what} (it takes its input's name)",
            out.display()
        )
    }
}

/// Creates `path`'s folder if needed and checks a file can be written
/// there (for `--report` and `--html`, named by `flag`), before any work.
pub fn check_report(path: &Path, flag: &str) -> Result<(), String> {
    let dir = folder(path);
    std::fs::create_dir_all(dir)
        .map_err(|e| format!("{flag}: cannot create {}: {e}", dir.display()))?;
    check_writable(dir, flag)
}
