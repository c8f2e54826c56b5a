//! The flags of `gltf-pace reparam`, as clap parses them (the README's
//! command-line reference).

use std::path::PathBuf;

/// Arguments of `gltf-pace reparam` (the README's command-line reference).
#[derive(Debug, clap::Args)]
pub struct ReparamArgs {
    /// Input .gltf/.glb files, folders (walked into their subfolders), or -
    /// for standard input.
    #[arg(required = true)]
    pub input: Vec<PathBuf>,
    /// Output file (one input only): .glb writes a GLB, .gltf JSON that
    /// keeps the input's buffers (data URIs or .bin); - writes a GLB (with
    /// --embed, .gltf JSON) to standard output.
    #[arg(short = 'o', long = "output", conflicts_with_all = ["out_dir", "in_place"])]
    pub output: Option<PathBuf>,
    /// Output folder: each input is written there under its own file name,
    /// and a folder's files under their paths relative to it.
    #[arg(long = "out-dir", conflicts_with = "in_place")]
    pub out_dir: Option<PathBuf>,
    /// Write each result over its input (crash-safe: the new .bin gets a
    /// new name, the old one is removed once nothing references it).
    #[arg(long = "in-place")]
    pub in_place: bool,
    #[command(flatten)]
    pub buffers: crate::cli::BufferArgs,
    /// Spline family: auto | linear | hermite | catmull-rom | centripetal |
    /// chordal | cardinal | tcb | four-point | blended-parabolas | bezier |
    /// bspline | natural.
    #[arg(long, default_value = "auto")]
    pub spline: String,
    /// Tension for cardinal and tcb.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub tension: f64,
    /// Continuity for tcb.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub continuity: f64,
    /// Bias for tcb.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub bias: f64,
    /// Distance-time function (`gltf-pace eases` lists the names).
    #[arg(long, default_value = "constant")]
    pub ease: String,
    /// Accept eases that back up along the path (back, elastic, bounce).
    #[arg(long = "allow-backtrack")]
    pub allow_backtrack: bool,
    /// Output keys per second [default: 30, raised to 60, 120 or 240 on a
    /// LINEAR channel that misses a target at 30 where more keys can help,
    /// lowered to 20, 15 or 10 where fewer keys lower the f32 floor].
    #[arg(long, conflicts_with = "samples", allow_negative_numbers = true)]
    pub fps: Option<f64>,
    /// Output key count per channel, evenly spaced (instead of --fps).
    #[arg(long)]
    pub samples: Option<usize>,
    /// Fewest keys that keep the played path within D of the fitted
    /// curve: D in the node's own units, or P% of the path's bounding-box
    /// diagonal (instead of --fps).
    #[arg(long, value_name = "D|P%", conflicts_with_all = ["fps", "samples"], allow_negative_numbers = true)]
    pub tolerance: Option<String>,
    /// Scene units per second: the moving part takes length / V, holds
    /// keep their durations, the path keeps its start time (and the clip
    /// its other channels' times).
    #[arg(long, value_name = "V", conflicts_with_all = ["duration", "samples"], allow_negative_numbers = true)]
    pub speed: Option<f64>,
    /// Seconds the path takes, holds included: the moving part takes T
    /// less the holds (instead of --speed).
    #[arg(
        long,
        value_name = "T",
        conflicts_with = "samples",
        allow_negative_numbers = true
    )]
    pub duration: Option<f64>,
    /// Write the node's rotation so that it looks along its direction of
    /// travel: its rotation channel is replaced, or one is made.
    #[arg(long)]
    pub orient: bool,
    /// With --orient, the node's axis that looks along the travel: +X |
    /// -X | +Y | -Y | +Z | -Z [default: -Z, where cameras and lights look].
    #[arg(
        long,
        value_name = "AXIS",
        requires = "orient",
        allow_hyphen_values = true
    )]
    pub forward: Option<String>,
    /// With --orient, the node's axis kept toward the same axis of its
    /// parent's space, so it does not roll [default: +Y].
    #[arg(
        long,
        value_name = "AXIS",
        requires = "orient",
        allow_hyphen_values = true
    )]
    pub up: Option<String>,
    /// With --orient, roll into turns: K degrees per unit of signed
    /// curvature (1 / turn radius in scene units) [default: 0].
    #[arg(
        long,
        value_name = "K",
        requires = "orient",
        allow_negative_numbers = true
    )]
    pub bank: Option<f64>,
    /// Where speed is constant for a node whose ancestors are animated in
    /// the same animation: local (its parent's space) | world (their
    /// played motion composed).
    #[arg(long, default_value = "local")]
    pub space: String,
    /// Output interpolation: linear | cubic.
    #[arg(long, default_value = "linear")]
    pub emit: String,
    /// Arc-length method: gauss | adaptive-gauss | simpson | adaptive-simpson |
    /// trapezoid | table | adaptive-table.
    #[arg(long = "arc-length", default_value = "adaptive-gauss")]
    pub arc_length: String,
    /// Inverse arc-length method: newton | table.
    #[arg(long, default_value = "newton")]
    pub inverse: String,
    /// The node's other channels: warp | keep.
    #[arg(long, default_value = "warp")]
    pub siblings: String,
    /// Zero-length stretches: keep | drop.
    #[arg(long, default_value = "keep")]
    pub holds: String,
    /// A path whose last key is its first: auto (fitted as a closed loop,
    /// seamless when looped) | no (fitted open).
    #[arg(long = "loop", default_value = "auto")]
    pub loops: String,
    /// Only this node (name or index); repeatable.
    #[arg(long)]
    pub node: Vec<String>,
    /// Only this animation (name or index); repeatable.
    #[arg(long)]
    pub animation: Vec<String>,
    /// Re-time skin joints and nodes inside a joint hierarchy too (left by
    /// default, so skeletons stay in step).
    #[arg(long)]
    pub joints: bool,
    /// A fault confined to one channel fails the file (exit 1, nothing
    /// written) instead of leaving that channel with a warning.
    #[arg(long)]
    pub strict: bool,
    /// Most keys one channel may be given; a channel that would take more
    /// (a clip spanning years at --fps) is left, as a fault.
    #[arg(long = "max-keys", default_value_t = crate::reparam::DEFAULT_MAX_KEYS)]
    pub max_keys: usize,
    /// A quality target, NAME=VALUE (repeatable): linear-speed (1e-4),
    /// cubic-speed (3e-4), keys-off (1e-4), ease-err (1e-3), accept-within
    /// (1e-3), accept-gain (100), jitter-steps (1024), path-dev-warn (2e-2).
    #[arg(long = "target", value_name = "NAME=VALUE")]
    pub target: Vec<String>,
    /// Write a JSON report here.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Write the plots page of the run here: speed before and after,
    /// distance against the ease, the path with its keys (one
    /// self-contained .html file).
    #[arg(long)]
    pub html: Option<PathBuf>,
    /// Compute and report, write no asset.
    #[arg(long = "dry-run")]
    pub dry_run: bool,
    /// Files processed at once (capped at the number of inputs and at four
    /// per core; 0 or absent: two per core, so that reading and writing
    /// overlap the computing). The computing, the channels inside a file
    /// included, runs on one worker per core either way.
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Print only errors.
    #[arg(short, long)]
    pub quiet: bool,
    /// Print every channel.
    #[arg(short, long)]
    pub verbose: bool,
    /// Exit 1 when a re-timed channel misses a target (speed, keys_off,
    /// ease_err): a gate for continuous integration on an asset repository.
    #[arg(long = "fail-on-miss")]
    pub fail_on_miss: bool,
}
