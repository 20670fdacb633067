//! The `footstepnet` command-line tool.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use footstepnet::env::EnvConfig;
use footstepnet::geom::CollisionModel;
use footstepnet::RobotConfig;
use std::io::{BufRead, Write};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

#[derive(Parser)]
#[command(name = "footstepnet", version, about = "Fast bipedal footstep planning and forecasting (FootstepNet)")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Drive one environment over JSON Lines on stdin/stdout.
    Env {
        /// Scene preset (e.g. any, right-withball, any-obstacle-multigoal, general).
        #[arg(long, default_value = "any")]
        preset: String,
        /// Foot-obstacle test: exact (default) or corners (the reference's).
        #[arg(long, default_value = "exact")]
        collision: String,
        /// Robot TOML file (default: Sigmaban).
        #[arg(long)]
        robot: Option<PathBuf>,
        /// Seed of the first episode and of resets without a seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
    },
    /// Measure the hot paths on this machine.
    Bench {
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
        /// Seconds per measurement.
        #[arg(long, default_value_t = 1.0)]
        seconds: f64,
    },
}

fn scene(preset: &str, collision: &str, robot: Option<&PathBuf>) -> Result<EnvConfig> {
    let mut cfg = EnvConfig::preset(preset)?;
    cfg.collision = collision.parse::<CollisionModel>()?;
    if let Some(path) = robot {
        cfg.robot = RobotConfig::from_toml_file(path).context("reading the robot file")?;
    }
    cfg.validate()?;
    Ok(cfg)
}

fn run(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::Env {
            preset,
            collision,
            robot,
            seed,
        } => {
            let cfg = scene(&preset, &collision, robot.as_ref())?;
            let mut server = footstepnet::protocol::EnvServer::new(cfg, seed)?;
            let stdin = std::io::stdin();
            let stdout = std::io::stdout();
            let mut out = std::io::BufWriter::new(stdout.lock());
            let mut line = Vec::new();
            let mut input = stdin.lock();
            loop {
                line.clear();
                let n = input.read_until(b'\n', &mut line).context("reading stdin")?;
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
        Command::Bench { json, seconds } => {
            if !(seconds.is_finite() && seconds > 0.0 && seconds <= 600.0) {
                anyhow::bail!("--seconds must be in (0, 600], got {seconds}");
            }
            let d = Duration::from_secs_f64(seconds);
            let mut results: Vec<(&str, f64, &str)> = Vec::new();
            results.push((
                "env_steps_per_s",
                footstepnet::bench::env_steps_per_s(d),
                "steps/s",
            ));
            if json {
                let map: serde_json::Map<String, serde_json::Value> = results
                    .iter()
                    .map(|(k, v, _)| ((*k).to_string(), serde_json::json!(v)))
                    .collect();
                println!("{}", serde_json::Value::Object(map));
            } else {
                println!("{:<40} {:>16}  unit", "measurement", "value");
                for (k, v, unit) in results {
                    println!("{k:<40} {v:>16.3}  {unit}");
                }
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
