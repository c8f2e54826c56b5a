//! `gltf_pace._native`: the compiled half of the `gltf_pace` Python
//! package. Each function runs the command line's own code path
//! (`gltf_pace::cli::bindings`) with the GIL released, and turns its
//! failures into the package's exceptions (`gltf_pace._errors`); a panic
//! is caught and raised as `GltfPaceError`, never crossing into Python.
//! The Python half (`gltf_pace/__init__.py`) turns keyword options into
//! flag pairs and numpy arrays into bytes.

use gltf_pace::cli::bindings::{self, Config, Failure, Names};
use gltf_pace::gltf_io::{Asset, Buffers, SaveOptions};
use gltf_pace::{Interpolation, TargetPath, Track};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use std::panic::AssertUnwindSafe;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

/// Option flags as `(name, value)` pairs, `None` for a switch.
type Pairs = Vec<(String, Option<String>)>;

/// What a call into the library can end in besides its value.
enum Fault {
    /// A usage error or an input's error, in the command line's words.
    Failed(Failure),
    /// An internal error (a panic: a bug), with its message.
    Internal(String),
}

impl From<Failure> for Fault {
    fn from(f: Failure) -> Self {
        Fault::Failed(f)
    }
}

/// A usage error with this message.
fn usage(message: impl Into<String>) -> Fault {
    Fault::Failed(Failure {
        usage: true,
        message: message.into(),
        file: None,
        place: None,
    })
}

/// Runs `work` with the GIL released, a panic caught as [`Fault::Internal`].
fn detached<T: Send>(
    py: Python<'_>,
    work: impl FnOnce() -> Result<T, Fault> + Send,
) -> Result<T, Fault> {
    py.detach(|| {
        std::panic::catch_unwind(AssertUnwindSafe(work)).unwrap_or_else(|p| {
            let text = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic without a message".into());
            Err(Fault::Internal(text))
        })
    })
}

/// The name of the package's `_errors` module, beside this one wherever
/// the package was imported from (`gltf_pace`, or bundled inside another
/// package, as the Blender add-on bundles it); set when the module loads.
static ERRORS: OnceLock<String> = OnceLock::new();

/// The package's exception for `fault`.
fn raise(py: Python<'_>, fault: Fault) -> PyErr {
    let made = (|| -> PyResult<PyErr> {
        let name = ERRORS.get().map_or("gltf_pace._errors", String::as_str);
        let errors = py.import(name)?;
        let value = match fault {
            Fault::Failed(f) if f.usage => errors.getattr("UsageError")?.call1((f.message,))?,
            Fault::Failed(f) => errors
                .getattr("InputError")?
                .call1((f.message, f.file, f.place))?,
            Fault::Internal(text) => errors.getattr("GltfPaceError")?.call1((format!(
                "internal error (a bug in gltf-pace; please report it): {text}"
            ),))?,
        };
        Ok(PyErr::from_value(value))
    })();
    made.unwrap_or_else(|e| e)
}

/// [`raise`] over a whole result.
fn py_result<T>(py: Python<'_>, r: Result<T, Fault>) -> PyResult<T> {
    r.map_err(|f| raise(py, f))
}

/// `json.loads(text)`.
fn loads<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// A source given as a path or as the bytes of a file.
enum Source {
    Path(PathBuf),
    Bytes(Vec<u8>),
}

impl Source {
    fn extract(src: &Bound<'_, PyAny>) -> PyResult<Source> {
        if let Ok(b) = src.cast::<PyBytes>() {
            return Ok(Source::Bytes(b.as_bytes().to_vec()));
        }
        Ok(Source::Path(src.extract()?))
    }

    /// The name the command line would give it, and its bytes if in memory.
    fn parts(&self) -> (PathBuf, bindings::Memory<'_>) {
        match self {
            Source::Path(p) => (p.clone(), None),
            Source::Bytes(b) => (PathBuf::from("<bytes>"), Some((b.as_slice(), None))),
        }
    }
}

/// `reparam`'s option flags: `(name, long, value name or None for a
/// switch, repeatable, help)`.
#[pyfunction]
fn option_flags() -> Vec<(String, String, Option<String>, bool, String)> {
    bindings::option_flags()
        .into_iter()
        .map(|f| (f.name, f.long, f.value, f.repeated, f.help))
        .collect()
}

/// Checks option pairs as the command line does (raises `UsageError`).
#[pyfunction]
fn check_options(py: Python<'_>, pairs: Pairs) -> PyResult<()> {
    py_result(py, Config::from_pairs(&pairs).map(drop).map_err(usage))
}

/// The result of `gltf_pace.reparam`: the re-timed asset in memory, its
/// report and summary; nothing is written until `save`.
#[pyclass(name = "Result", module = "gltf_pace", frozen)]
struct Outcome {
    asset: Asset,
    report: String,
    summary: String,
}

#[pymethods]
impl Outcome {
    /// The file's entry in `gltf-pace reparam SRC --report R` (a fresh dict
    /// each time; `output` is None): `status`, `warnings`, `faults`, and per
    /// channel its `status` and `reason`, `keys_in`/`keys_out`,
    /// `moving_speed_dev_before`/`_after` (dimensionless), `ease_err`
    /// (a fraction of the length), `length` (scene units), `notes`.
    #[getter]
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        loads(py, &self.report)
    }

    /// The line `gltf-pace reparam` prints for this file (with its
    /// warnings, one a line).
    #[getter]
    fn summary(&self) -> &str {
        &self.summary
    }

    /// The asset as the bytes of a GLB: the file `gltf-pace reparam SRC -o
    /// out.glb` writes where nothing goes beside it, else the
    /// self-contained GLB of `-o -` (images and further buffers embedded).
    fn to_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let asset = &self.asset;
        let bytes = py_result(
            py,
            detached(py, || {
                asset
                    .to_bytes(true)
                    .map_err(|e| Fault::Failed(io_failure(e)))
            }),
        )?;
        Ok(PyBytes::new(py, &bytes))
    }

    /// Writes the asset to `path` as `gltf-pace reparam SRC -o PATH` does:
    /// `.glb` a GLB, `.gltf` JSON keeping the input's buffers (data URIs or
    /// a `.bin` named after it) unless `embed=True` (data URIs) or
    /// `external=True` (`.bin` files); each file to a temporary name, then
    /// renamed; never over the input unless `in_place=True` (all default
    /// False). Returns the files written, the main one last.
    #[pyo3(signature = (path, *, embed = false, external = false, in_place = false))]
    fn save(
        &self,
        py: Python<'_>,
        path: PathBuf,
        embed: bool,
        external: bool,
        in_place: bool,
    ) -> PyResult<Vec<String>> {
        if embed && external {
            return Err(PyValueError::new_err(
                "embed and external exclude each other",
            ));
        }
        let opts = SaveOptions::default()
            .with_buffers(buffers(embed, external))
            .with_in_place(in_place);
        let asset = &self.asset;
        let saved = py_result(
            py,
            detached(py, || {
                asset
                    .save(&path, &opts)
                    .map_err(|e| Fault::Failed(io_failure(e)))
            }),
        )?;
        if !saved.warnings.is_empty() {
            let warnings = py.import("warnings")?;
            for w in &saved.warnings {
                warnings.call_method1("warn", (w.as_str(),))?;
            }
        }
        Ok(saved
            .files
            .iter()
            .map(|f| f.display().to_string())
            .collect())
    }

    fn __repr__(&self) -> String {
        let first = self.summary.lines().next().unwrap_or_default();
        format!("<gltf_pace.Result {first}>")
    }
}

/// A save error as the command line words it.
fn io_failure(e: gltf_pace::IoError) -> Failure {
    let message = e.to_string();
    let file = match &e {
        gltf_pace::IoError::Write { path, .. } | gltf_pace::IoError::UnknownContainer { path } => {
            Some(path.display().to_string())
        }
        gltf_pace::IoError::WouldOverwrite { path, .. } => Some(path.display().to_string()),
        _ => None,
    };
    Failure {
        usage: false,
        message,
        file,
        place: None,
    }
}

/// Where a `.gltf` output keeps its buffers.
fn buffers(embed: bool, external: bool) -> Buffers {
    match (embed, external) {
        (true, _) => Buffers::Embed,
        (_, true) => Buffers::External,
        _ => Buffers::Keep,
    }
}

/// Re-times one file as `gltf-pace reparam SRC` does, without saving.
#[pyfunction]
fn reparam(py: Python<'_>, src: &Bound<'_, PyAny>, pairs: Pairs) -> PyResult<Outcome> {
    let source = Source::extract(src)?;
    let done = detached(py, || {
        let config = Config::from_pairs(&pairs).map_err(usage)?;
        let (name, memory) = source.parts();
        let (entry, asset) = config.reparam(&name, memory);
        if let Some(f) = entry.failure() {
            return Err(Fault::Failed(f.clone()));
        }
        let asset = asset.ok_or_else(|| Fault::Internal("a file done without its asset".into()))?;
        Ok(Outcome {
            asset,
            report: entry.json().to_string(),
            summary: entry.summary(false),
        })
    });
    py_result(py, done)
}

/// `gltf-pace inspect SRC --json`, as JSON text.
#[pyfunction]
fn inspect(py: Python<'_>, src: &Bound<'_, PyAny>) -> PyResult<String> {
    let source = Source::extract(src)?;
    let done = detached(py, || {
        let (name, memory) = source.parts();
        Ok(bindings::inspect(&name, memory)?.to_string())
    });
    py_result(py, done)
}

/// `gltf-pace eases`: (name, description) pairs.
#[pyfunction]
fn eases() -> Vec<(String, String)> {
    bindings::eases()
}

/// The version of the `--report` JSON's shape.
#[pyfunction]
fn report_schema() -> u32 {
    bindings::report_schema()
}

/// f64 values from native-endian bytes.
fn floats(bytes: &[u8], what: &str) -> Result<Vec<f64>, Fault> {
    if bytes.len() % 8 != 0 {
        return Err(usage(format!(
            "{what}: not a whole number of float64 values"
        )));
    }
    Ok(bytes
        .chunks_exact(8)
        .map(|c| f64::from_ne_bytes(c.try_into().unwrap_or([0; 8])))
        .collect())
}

/// Native-endian bytes of f64 values.
fn to_bytes(values: &[f64]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_ne_bytes()).collect()
}

/// A track from arrays given as bytes, its shape checked.
fn track(
    what: &str,
    (times, values, width, interpolation): (&[u8], &[u8], usize, &str),
) -> Result<Track, Fault> {
    let Some(interpolation) = Interpolation::from_gltf(interpolation) else {
        return Err(usage(format!(
            "{what}: interpolation {interpolation:?}: expected \"LINEAR\", \"STEP\" or \"CUBICSPLINE\""
        )));
    };
    let times = floats(times, what)?;
    let values = floats(values, what)?;
    let per_key = width
        * if interpolation == Interpolation::CubicSpline {
            3
        } else {
            1
        };
    if width == 0 || times.is_empty() || values.len() != times.len() * per_key {
        return Err(usage(format!(
            "{what}: {} key times need {} values ({per_key} a key), got {}",
            times.len(),
            times.len() * per_key,
            values.len()
        )));
    }
    if let Some(i) = times.iter().position(|t| !t.is_finite()) {
        return Err(usage(format!("{what}: time {i} is not finite")));
    }
    if let Some(i) = (1..times.len()).find(|&i| times[i] < times[i - 1]) {
        return Err(usage(format!(
            "{what}: time {i} ({} s) is before the one before it",
            times[i]
        )));
    }
    Ok(Track {
        times,
        width,
        interpolation,
        values,
    })
}

/// Arrays of one track as bytes: times, values, width, interpolation.
type TrackBytes = (Vec<u8>, Vec<u8>, usize, String);

/// A [`TrackBytes`] borrowed, for [`track`].
fn view(t: &TrackBytes) -> (&[u8], &[u8], usize, &str) {
    (t.0.as_slice(), t.1.as_slice(), t.2, t.3.as_str())
}

/// A re-timed track as bytes: times, values, interpolation.
type TrackOut = (Vec<u8>, Vec<u8>, String);

/// `retime_track` on arrays (as bytes): the new track (`None` when it was
/// left) and the re-timed siblings, and the report as JSON text.
#[pyfunction]
fn retime_track(
    py: Python<'_>,
    main: TrackBytes,
    siblings: Vec<(TrackBytes, bool)>,
    pairs: Pairs,
) -> PyResult<(Option<TrackOut>, Vec<TrackOut>, String)> {
    let done = detached(py, || {
        let config = Config::from_pairs(&pairs).map_err(usage)?;
        let main = track("track", view(&main))?;
        if main.width != 3 {
            return Err(usage(format!(
                "track: a translation has 3 values a key, got {}",
                main.width
            )));
        }
        let others = siblings
            .iter()
            .enumerate()
            .map(|(i, (t, rotation))| Ok((track(&format!("move_with[{i}]"), view(t))?, *rotation)))
            .collect::<Result<Vec<_>, Fault>>()?;
        // only a rotation is played differently (slerp); any other
        // sibling is interpolated per component
        let path = |rotation: bool| match rotation {
            true => TargetPath::Rotation,
            false => TargetPath::Scale,
        };
        let refs: Vec<(&Track, TargetPath)> = others.iter().map(|(t, r)| (t, path(*r))).collect();
        let (done, report) = config.retime_track(&main, &refs)?;
        let out = |t: &Track| {
            (
                to_bytes(&t.times),
                to_bytes(&t.values),
                t.interpolation.as_gltf().to_string(),
            )
        };
        Ok((
            done.track.as_ref().map(out),
            done.siblings.iter().map(out).collect(),
            report.to_string(),
        ))
    });
    py_result(py, done)
}

/// A batch's (input, output) pairs and notes.
type Jobs = (Vec<(String, String)>, Vec<String>);

/// `reparam INPUTS --out-dir DIR`'s jobs: (input, output) pairs and notes.
#[pyfunction]
fn plan(py: Python<'_>, inputs: Vec<PathBuf>, out_dir: PathBuf, external: bool) -> PyResult<Jobs> {
    let done = detached(py, || {
        let (jobs, notes) = bindings::plan(&inputs, &out_dir, external).map_err(usage)?;
        let show = |p: &Path| p.display().to_string();
        Ok((
            jobs.iter().map(|(i, o)| (show(i), show(o))).collect(),
            notes,
        ))
    });
    py_result(py, done)
}

/// Thread pools by size, made once per process.
static POOLS: Mutex<Vec<(usize, Arc<rayon::ThreadPool>)>> = Mutex::new(Vec::new());

/// A pool of `threads` threads (0: rayon's global pool).
fn pool(threads: usize) -> Result<Option<Arc<rayon::ThreadPool>>, Fault> {
    if threads == 0 {
        return Ok(None);
    }
    let mut pools = POOLS.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, p)) = pools.iter().find(|(n, _)| *n == threads) {
        return Ok(Some(p.clone()));
    }
    let p = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map(Arc::new)
        .map_err(|e| Fault::Internal(format!("cannot start {threads} threads: {e}")))?;
    pools.push((threads, p.clone()));
    Ok(Some(p))
}

/// One job of a batch, as `reparam INPUTS --out-dir DIR` runs it: `input`
/// is read (from `data`, its relative URIs resolving in `base`, when
/// given), re-timed and saved to `output`; the entry names `named` as the
/// output when given. Returns the `--report` entry as JSON text, the
/// summary lines, whether it is a usage error, and the names of the file's
/// nodes and animations (for [`matched_nowhere`]). `threads`: the size of
/// the pool it computes on (0: all cores).
#[pyfunction]
#[pyo3(signature = (input, output, pairs, *, data = None, base = None, named = None, embed = false, external = false, single = false, threads = 0))]
#[allow(clippy::too_many_arguments)]
fn run_job(
    py: Python<'_>,
    input: PathBuf,
    output: PathBuf,
    pairs: Pairs,
    data: Option<Vec<u8>>,
    base: Option<PathBuf>,
    named: Option<PathBuf>,
    embed: bool,
    external: bool,
    single: bool,
    threads: usize,
) -> PyResult<(String, String, bool, Names)> {
    let done = detached(py, || {
        let config = Config::from_pairs(&pairs).map_err(usage)?;
        let memory = data.as_deref().map(|d| (d, base.as_deref()));
        let work = || config.run_job(&input, memory, &output, buffers(embed, external), single);
        let mut entry = match pool(threads)? {
            Some(p) => p.install(work),
            None => work(),
        };
        if let Some(n) = &named {
            entry.set_output(n);
        }
        let usage = entry.failure().is_some_and(|f| f.usage);
        let names = entry.names().clone();
        Ok((entry.json().to_string(), entry.summary(false), usage, names))
    });
    py_result(py, done)
}

/// A done file of a batch: its unmatched selectors, node names, animation
/// names.
type SeenIn = (Vec<String>, Vec<Option<String>>, Vec<Option<String>>);

/// The usage errors of a batch run with `pairs` whose `--node` or
/// `--animation` selectors match in none of its done `files` (each: its
/// unmatched selectors, node names, animation names), as the command line
/// prints them after `error: `.
#[pyfunction]
fn matched_nowhere(py: Python<'_>, pairs: Pairs, files: Vec<SeenIn>) -> PyResult<Vec<String>> {
    let config = py_result(py, Config::from_pairs(&pairs).map_err(usage))?;
    let files: Vec<_> = files.into_iter().map(|(u, n, a)| (u, [n, a])).collect();
    Ok(config.matched_nowhere(&files))
}

/// The compiled module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let name = m.name()?.to_string();
    let package = name.rsplit_once('.').map_or("gltf_pace", |(p, _)| p);
    let _ = ERRORS.set(format!("{package}._errors"));
    m.add_class::<Outcome>()?;
    m.add_function(wrap_pyfunction!(option_flags, m)?)?;
    m.add_function(wrap_pyfunction!(check_options, m)?)?;
    m.add_function(wrap_pyfunction!(reparam, m)?)?;
    m.add_function(wrap_pyfunction!(inspect, m)?)?;
    m.add_function(wrap_pyfunction!(eases, m)?)?;
    m.add_function(wrap_pyfunction!(report_schema, m)?)?;
    m.add_function(wrap_pyfunction!(retime_track, m)?)?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(run_job, m)?)?;
    m.add_function(wrap_pyfunction!(matched_nowhere, m)?)?;
    Ok(())
}
