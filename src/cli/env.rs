//! `footstepnet env`: drive one environment over JSON Lines on stdin/stdout.

use super::scene;
use anyhow::{Context, Result};
use std::io::{BufRead, Write};
use std::path::PathBuf;
use std::process::ExitCode;

/// The options of `footstepnet env`.
#[derive(clap::Args)]
pub struct EnvArgs {
    /// Scene preset (e.g. any, right-withball, any-obstacle-multigoal, general).
    #[arg(long, default_value = "any")]
    pub preset: String,
    /// Foot-obstacle test: exact (default) or corners (the reference's).
    #[arg(long, default_value = "exact")]
    pub collision: String,
    /// Robot TOML file (default: Sigmaban).
    #[arg(long)]
    pub robot: Option<PathBuf>,
    /// Seed of the first episode and of resets without a seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

/// Runs `footstepnet env`.
pub fn run(args: EnvArgs) -> Result<ExitCode> {
    let EnvArgs {
        preset,
        collision,
        robot,
        seed,
    } = args;
    let cfg = scene(&preset, &collision, robot.as_ref())?;
    let mut server = footstepnet::protocol::EnvServer::new(cfg, seed)?;
    let stdin = std::io::stdin();
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let mut line = Vec::new();
    let mut input = stdin.lock();
    loop {
        line.clear();
        let n = input
            .read_until(b'\n', &mut line)
            .context("reading stdin")?;
        if n == 0 {
            break;
        }
        let text = String::from_utf8_lossy(&line);
        let text = text.trim_end_matches(['\n', '\r']);
        if text.trim().is_empty() {
            continue;
        }
        let answer = server.handle_line(text);
        writeln!(out, "{answer}").context("writing stdout")?;
        out.flush().context("writing stdout")?;
    }
    Ok(ExitCode::SUCCESS)
}
