//! The `--orient`, `--forward`, `--up`, `--bank` and `--space` flags,
//! checked and turned into the library's [`Options`] fields they set.

use super::args::ReparamArgs;
use crate::cli::usage;
use crate::reparam::Options;

/// `--space local|world`.
#[derive(Clone, Copy, PartialEq)]
enum SpaceMode {
    Local,
    World,
}
crate::names::named!(SpaceMode, "space", { Local => "local", World => "world" });

/// The motion flags checked, as the options they set (the rest default),
/// or the usage error that names the first bad one.
pub(super) fn motion(args: &ReparamArgs) -> Result<Options, String> {
    let world_space =
        usage::pick::<SpaceMode>("--space", &args.space, SpaceMode::NAMES)? == SpaceMode::World;
    Ok(Options {
        world_space,
        ..orientation(args)?
    })
}

/// The `--orient` flags checked.
fn orientation(args: &ReparamArgs) -> Result<Options, String> {
    let defaults = Options::default();
    if !args.orient {
        return Ok(defaults);
    }
    if args.siblings == "keep" {
        return Err("--orient writes the node's rotation channel, which --siblings keep would leave: give one or the other".into());
    }
    let forward = match &args.forward {
        Some(a) => axis("--forward", a)?,
        None => defaults.forward,
    };
    let up = match &args.up {
        Some(a) => axis("--up", a)?,
        None => defaults.up,
    };
    if forward.iter().zip(&up).any(|(f, u)| f * u != 0.0) {
        return Err(format!(
            "--forward {} and --up {}: the axes must differ (not one axis either way)",
            args.forward.as_deref().unwrap_or("-Z"),
            args.up.as_deref().unwrap_or("+Y")
        ));
    }
    let bank = args.bank.unwrap_or(0.0);
    if !bank.is_finite() {
        return Err(format!("--bank {bank}: must be a finite number"));
    }
    Ok(Options {
        orient: true,
        forward,
        up,
        bank,
        ..defaults
    })
}

/// `--forward` / `--up`: ±X, ±Y or ±Z (a bare letter is +).
fn axis(flag: &str, text: &str) -> Result<[f64; 3], String> {
    let t = text.trim().to_ascii_lowercase();
    let (sign, letter) = match t.strip_prefix('-') {
        Some(l) => (-1.0, l),
        None => (1.0, t.strip_prefix('+').unwrap_or(&t)),
    };
    let unit = match letter {
        "x" => [1.0, 0.0, 0.0],
        "y" => [0.0, 1.0, 0.0],
        "z" => [0.0, 0.0, 1.0],
        _ => return Err(format!("{flag} {text}: expected one of +X -X +Y -Y +Z -Z")),
    };
    Ok(unit.map(|c| sign * c))
}
