//! `footstepnet generate`: scene files of the generated kinds (`experiments::scenes`), the
//! ones the experiments run on, for `plan --scene`, `ara --scene`, `forecast --scene` or
//! your own tools.

use anyhow::{Context, Result};
use footstepnet::experiments::scenes::{generate_spread, SceneKind};
use footstepnet::RobotConfig;
use std::path::PathBuf;
use std::process::ExitCode;

/// Most scenes one call writes (a larger count is a typo).
const MAX_COUNT: u64 = 100_000;

/// The options of `footstepnet generate`.
#[derive(clap::Args)]
pub struct GenerateArgs {
    /// Kind: NO, AO, FO (the paper's situations), WALL, CLUTTER, POLY or BORDER.
    #[arg(long)]
    pub kind: String,
    /// Seed of the run: scene `i` of a seed is always the same scene (the one
    /// `experiment table1|compare --seed` draws as its episode `i`).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// First scene index.
    #[arg(long, default_value_t = 0)]
    pub index: u64,
    /// Scenes `index..index + count` (more than one needs --out).
    #[arg(long, default_value_t = 1)]
    pub count: u64,
    /// Start-to-target distance range `MIN,MAX` in metres, 1–10 (default: the kind's
    /// own; WALL, CLUTTER, POLY and BORDER only).
    #[arg(long, value_name = "MIN,MAX")]
    pub distance: Option<String>,
    /// Robot TOML file: the scenes are drawn for its feet (clear start and target, a first
    /// step and a last stance that fit). Default: Sigmaban, the embedded model's robot.
    #[arg(long)]
    pub robot: Option<PathBuf>,
    /// Folder for the files `KIND_sSEED_INDEX.json` (`KIND_sSEED_dMIN-MAX_INDEX.json`
    /// with --distance; written atomically). A file already there with other content
    /// (another robot's scene of the same name) is an error, before anything is
    /// written, unless --overwrite. Without --out, the one scene is printed.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replace files in --out that hold other scenes.
    #[arg(long)]
    pub overwrite: bool,
}

/// Runs `footstepnet generate`.
pub fn run(args: GenerateArgs) -> Result<ExitCode> {
    let GenerateArgs {
        kind,
        seed,
        index,
        count,
        distance,
        robot,
        out,
        overwrite,
    } = args;
    let kind = SceneKind::parse(&kind).map_err(|e| anyhow::anyhow!("--kind: {}", e.detail()))?;
    let spread = super::parse_spread(distance.as_deref())?;
    spread
        .check_for(&[kind])
        .map_err(|e| anyhow::anyhow!("--distance: {}", e.detail()))?;
    if !(1..=MAX_COUNT).contains(&count) {
        anyhow::bail!("--count must be in 1..={MAX_COUNT}, got {count}");
    }
    if index.checked_add(count).is_none() {
        anyhow::bail!("--index {index} + --count {count} is past the last index");
    }
    let robot = match &robot {
        Some(r) => RobotConfig::from_toml_file(r).context("reading the robot file")?,
        None => RobotConfig::default(),
    };
    let Some(dir) = out else {
        if count > 1 {
            anyhow::bail!("--count {count}: more than one scene needs --out DIR");
        }
        println!(
            "{}",
            generate_spread(kind, &robot, seed, index, &spread)?.to_json()
        );
        return Ok(ExitCode::SUCCESS);
    };
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let d = spread.file_tag();
    let path_of = |i: u64| dir.join(format!("{}_s{seed}{d}_{i}.json", kind.name()));
    // Scenes are cheap to draw (µs): a first pass finds the files that would be replaced
    // by other content, so that a refusal writes nothing.
    if let Some(p) = (index..index + count).map(path_of).find(|p| p.is_dir()) {
        anyhow::bail!("{} is a folder: nothing written", p.display());
    }
    if !overwrite {
        let mut clash: Vec<PathBuf> = Vec::new();
        for i in index..index + count {
            let path = path_of(i);
            match std::fs::read_to_string(&path) {
                Ok(old) if old == generate_spread(kind, &robot, seed, i, &spread)?.to_json() => {}
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                // Other content, or a file that cannot be read as a scene's text.
                _ => clash.push(path),
            }
        }
        if let Some(first) = clash.first() {
            anyhow::bail!(
                "{} (and {} more of the {count} files) already holds another scene (another robot's, \
                 or edited): nothing written; choose another --out, or --overwrite",
                first.display(),
                clash.len() - 1
            );
        }
    }
    for i in index..index + count {
        generate_spread(kind, &robot, seed, i, &spread)?.save(&path_of(i))?;
    }
    eprintln!(
        "wrote {count} {} scene(s) to {} ({}_s{seed}{d}_{index}.json …)",
        kind.name(),
        dir.display(),
        kind.name()
    );
    Ok(ExitCode::SUCCESS)
}
