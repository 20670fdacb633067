//! The `footstepnet` command line: the clap definitions, one module per command, and the
//! helpers they share (parsing of `--start`/`--target X,Y,DEG[,foot]` and `--obstacle X,Y,R`,
//! model and robot loading, the exit codes).
//!
//! Each command module exposes its clap `…Args` struct and `run(args) -> Result<ExitCode>`;
//! `main` parses and dispatches. Exit codes: 0 success, 1 a plan that is not valid, 2 an
//! error (bad input, unreadable file), with its message on stderr ([`exit_code`]).

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use footstepnet::env::EnvConfig;
use footstepnet::geom::CollisionModel;
use footstepnet::RobotConfig;
use std::path::PathBuf;
use std::process::ExitCode;

pub mod ara;
pub mod bench;
pub mod calibrate;
pub mod env;
pub mod eval;
pub mod experiments;
pub mod export;
pub mod forecast;
pub mod generate;
pub mod plan;
pub mod train;

#[derive(Parser)]
#[command(
    name = "footstepnet",
    version,
    about = "Fast bipedal footstep planning and forecasting (FootstepNet)"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand)]
pub enum Command {
    /// Drive one environment over JSON Lines on stdin/stdout.
    Env(env::EnvArgs),
    /// Train a TD3 model (checkpoints and resumes).
    Train(train::TrainArgs),
    /// Evaluate a model: success, collision and truncation rates, steps.
    Eval(eval::EvalArgs),
    /// Plan footsteps: the anytime planner, or the actor's roll-outs (no arguments: a demo scene).
    Plan(plan::PlanArgs),
    /// Forecast the steps to one or several candidate targets (the critic, or a plan where it cannot see).
    Forecast(forecast::ForecastArgs),
    /// Plan with the ARA* footstep planner baseline (sets A' or B').
    Ara(ara::AraArgs),
    /// Write scene files of the generated kinds (WALL, CLUTTER, POLY, BORDER; NO, AO, FO).
    Generate(generate::GenerateArgs),
    /// Reproduce the paper's experiments (Table I, Table II).
    Experiment(experiments::ExperimentArgs),
    /// Fit the forecast calibration of a model on roll-outs and store it in its model.json.
    Calibrate(calibrate::CalibrateArgs),
    /// Export a model's actor and critic as ONNX files (ONNX Runtime, OpenVINO).
    Export(export::ExportArgs),
    /// Measure the hot paths on this machine.
    Bench(bench::BenchArgs),
}

/// What a forecast without finite steps says, by its method (`plan` and `forecast`).
fn no_steps_words(method: &str) -> &'static str {
    match method {
        "proof" => "no plan exists (the start is trapped)",
        "bound" => "out of reach: no plan within the step cap can reach it",
        _ => "no plan found within the budget",
    }
}

#[derive(clap::Args)]
pub struct SceneArgs {
    /// Start support foot: X,Y,DEG[,left|right] (m, m, degrees; default foot left).
    #[arg(long, allow_hyphen_values = true)]
    pub start: Option<String>,
    /// Target foot: X,Y,DEG[,left|right] (default foot right). `forecast` takes several (candidates).
    #[arg(long, allow_hyphen_values = true)]
    pub target: Vec<String>,
    /// Obstacle circle X,Y,R (m). Repeatable.
    #[arg(long, allow_hyphen_values = true)]
    pub obstacle: Vec<String>,
    /// Convex polygon obstacle X1,Y1,X2,Y2,X3,Y3[,...] (m, either orientation). Repeatable.
    #[arg(long, allow_hyphen_values = true)]
    pub polygon: Vec<String>,
    /// Scene file (JSON: start, target, circles, polygons; see README). --start and
    /// --target override its feet; --obstacle and --polygon add to its obstacles.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Model folder (default: the embedded model).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Robot TOML file: the model must have been trained for it (`ara`, which uses no
    /// model, plans for any robot unless --model is given too).
    #[arg(long)]
    pub robot: Option<PathBuf>,
    /// Keep every footstep at least M metres from every obstacle: the obstacles are
    /// grown by M (circles' radii; polygons' edges, their corners to points) before
    /// planning, and the SVG draws them grown. 0 to 1 m.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub clearance: f64,
}

pub fn parse_numbers(what: &str, s: &str, n: usize) -> Result<(Vec<f64>, Option<String>)> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != n && parts.len() != n + 1 {
        anyhow::bail!(
            "{what} {s:?}: expected {n} comma-separated numbers{}, got {} fields",
            if n == 3 && what != "--obstacle" {
                " and an optional foot (X,Y,DEG[,left|right])"
            } else if what == "--obstacle" {
                " (X,Y,R)"
            } else {
                ""
            },
            parts.len()
        );
    }
    let mut v = Vec::with_capacity(n);
    for p in &parts[..n] {
        let x: f64 = p
            .parse()
            .with_context(|| format!("{what} {s:?}: {p:?} is not a number"))?;
        if !x.is_finite() {
            anyhow::bail!("{what} {s:?}: {p:?} is not finite");
        }
        v.push(x);
    }
    Ok((v, parts.get(n).map(|x| (*x).to_string())))
}

pub fn parse_foot_pose(
    what: &str,
    s: &str,
    default: footstepnet::Foot,
) -> Result<(footstepnet::Foot, footstepnet::Pose2)> {
    let (v, foot) = parse_numbers(what, s, 3)?;
    let foot = match foot {
        Some(f) => f
            .parse::<footstepnet::Foot>()
            .with_context(|| format!("{what} {s:?}"))?,
        None => default,
    };
    Ok((foot, footstepnet::Pose2::new(v[0], v[1], v[2].to_radians())))
}

pub struct ParsedScene {
    pub start: (footstepnet::Foot, footstepnet::Pose2),
    pub targets: Vec<(footstepnet::Foot, footstepnet::Pose2)>,
    pub obstacles: Vec<footstepnet::Circle>,
    pub polygons: Vec<footstepnet::ConvexPolygon>,
    /// The `--robot` file's robot, else the model's.
    pub robot: RobotConfig,
    pub model: footstepnet::model::Model,
    /// `--model`, if given.
    pub model_path: Option<PathBuf>,
}

impl ParsedScene {
    /// The scene for target `k`.
    pub fn scene(&self, k: usize) -> footstepnet::scene::Scene {
        footstepnet::scene::Scene {
            start: self.start,
            target: self.targets[k],
            circles: self.obstacles.clone(),
            polygons: self.polygons.clone(),
        }
    }
}

/// The demo scene: start 1.2 m behind and left of the target, a ball on the way.
pub const DEMO_START: &str = "-1.2,0.6,-30,left";
pub const DEMO_TARGET: &str = "0,0,0,right";
pub const DEMO_OBSTACLE: &str = "-0.55,0.25,0.15";

/// The scene of a command's options; `any_robot`: `--robot` without `--model` need not
/// match the embedded model (ARA*, which uses no model).
pub fn parse_scene(a: &SceneArgs, demo: bool, any_robot: bool) -> Result<ParsedScene> {
    use footstepnet::Foot;
    // The flags' start and target replace the file's, which may then leave them out.
    let flag_start = match &a.start {
        Some(s) => Some(parse_foot_pose("--start", s, Foot::Left)?),
        None => None,
    };
    let mut targets = Vec::new();
    for t in &a.target {
        targets.push(parse_foot_pose("--target", t, Foot::Right)?);
    }
    let file = match &a.scene {
        Some(p) => Some(footstepnet::scene::Scene::load_with(
            p,
            flag_start,
            targets.first().copied(),
        )?),
        None => None,
    };
    let demo = demo
        && file.is_none()
        && a.start.is_none()
        && a.target.is_empty()
        && a.obstacle.is_empty()
        && a.polygon.is_empty();
    let start = match (flag_start, &file, demo) {
        (Some(s), _, _) => s,
        (None, Some(f), _) => f.start,
        (None, None, true) => parse_foot_pose("--start", DEMO_START, Foot::Left)?,
        (None, None, false) => {
            anyhow::bail!("--start X,Y,DEG[,left|right] (or --scene FILE) is required")
        }
    };
    if targets.is_empty() {
        if let Some(f) = &file {
            targets.push(f.target);
        } else if demo {
            targets.push(parse_foot_pose("--target", DEMO_TARGET, Foot::Right)?);
        } else {
            anyhow::bail!("--target X,Y,DEG[,left|right] (or --scene FILE) is required");
        }
    }
    let mut obstacles = Vec::new();
    let obs_args: Vec<String> = if demo {
        vec![DEMO_OBSTACLE.to_string()]
    } else {
        a.obstacle.clone()
    };
    for o in &obs_args {
        let (v, extra) = parse_numbers("--obstacle", o, 3)?;
        if extra.is_some() {
            anyhow::bail!("--obstacle {o:?}: expected X,Y,R");
        }
        if v[2] < 0.0 {
            anyhow::bail!("--obstacle {o:?}: the radius must be >= 0");
        }
        obstacles.push(footstepnet::Circle::new(v[0], v[1], v[2]));
    }
    let mut polygons = Vec::new();
    if let Some(f) = &file {
        obstacles.splice(0..0, f.circles.iter().copied());
        polygons.extend(f.polygons.iter().cloned());
    }
    for p in &a.polygon {
        let parts: Vec<&str> = p.split(',').map(str::trim).collect();
        if parts.len() < 6 || !parts.len().is_multiple_of(2) {
            anyhow::bail!(
                "--polygon {p:?}: expected X1,Y1,X2,Y2,X3,Y3[,...] (an even count of at least 6 numbers), got {}",
                parts.len()
            );
        }
        let (v, _) = parse_numbers("--polygon", p, parts.len())?;
        let pts = v
            .chunks(2)
            .map(|c| footstepnet::Vec2::new(c[0], c[1]))
            .collect();
        polygons.push(
            footstepnet::ConvexPolygon::new(pts).with_context(|| format!("--polygon {p:?}"))?,
        );
    }
    let model = load_model(a.model.as_ref())?;
    let mut robot = model.meta.robot.clone();
    if let Some(r) = &a.robot {
        robot = RobotConfig::from_toml_file(r).context("reading the robot file")?;
        // ARA* needs no model: `ara --robot FILE` plans for any robot, trained or not
        // (with --model too, the model must fit it, as everywhere).
        if !(any_robot && a.model.is_none()) {
            model.check_robot(&robot)?;
        }
    }
    if a.clearance != 0.0 {
        let grown = footstepnet::scene::Scene {
            start,
            target: targets[0],
            circles: obstacles,
            polygons,
        }
        .inflated(a.clearance)
        .context("--clearance")?;
        obstacles = grown.circles;
        polygons = grown.polygons;
        // A start or target within the clearance of an obstacle: say so, not only that it
        // overlaps an obstacle of a radius the user never gave.
        for (i, t) in targets.iter().enumerate() {
            footstepnet::scene::validate_parts(&robot, (start, *t), &obstacles, &polygons, false)
                .with_context(|| {
                let which = if targets.len() > 1 {
                    format!(" (candidate {i}, --target number {})", i + 1)
                } else {
                    String::new()
                };
                format!(
                    "with --clearance {} every obstacle is grown by {} m{which}",
                    a.clearance, a.clearance
                )
            })?;
        }
    }
    Ok(ParsedScene {
        robot,
        start,
        targets,
        obstacles,
        polygons,
        model,
        model_path: a.model.clone(),
    })
}

/// The human-readable footstep table of `plan` and `ara`.
pub fn print_footsteps(footsteps: &[footstepnet::planner::Footstep]) {
    println!(
        "{:>4}  {:<5}  {:>8} {:>8} {:>8}",
        "step", "foot", "x [m]", "y [m]", "θ [deg]"
    );
    for (i, f) in footsteps.iter().enumerate() {
        println!(
            "{i:>4}  {:<5}  {:>8.3} {:>8.3} {:>8.1}",
            f.foot.as_str(),
            f.pose.x,
            f.pose.y,
            f.pose.theta.to_degrees()
        );
    }
}

pub fn pose_json(p: footstepnet::Pose2) -> serde_json::Value {
    serde_json::json!([p.x, p.y, p.theta])
}

pub fn scene(preset: &str, collision: &str, robot: Option<&PathBuf>) -> Result<EnvConfig> {
    let mut cfg = EnvConfig::preset(preset)?;
    cfg.collision = collision.parse::<CollisionModel>()?;
    if let Some(path) = robot {
        cfg.set_robot(RobotConfig::from_toml_file(path).context("reading the robot file")?);
    }
    cfg.validate()?;
    Ok(cfg)
}

/// The planner of a command: the model's, with its folder's `assistant/` model when it
/// has one ([`Planner::with_assistant_of`]), and for the embedded default model (no `--model`) with
/// the embedded three-obstacle assistant ([`Planner::embedded`]).
///
/// [`Planner::embedded`]: footstepnet::planner::Planner::embedded
/// [`Planner::with_assistant_of`]: footstepnet::planner::Planner::with_assistant_of
pub fn planner_for(
    path: Option<&PathBuf>,
    model: &footstepnet::model::Model,
) -> Result<footstepnet::planner::Planner> {
    let p = footstepnet::planner::Planner::new(model);
    match path {
        Some(dir) => p
            .with_assistant_of(dir)
            .context("loading the model's assistant"),
        None => p
            .with_embedded_assistant()
            .context("loading the embedded assistant"),
    }
}

/// `--distance MIN,MAX` (`experiment`, `generate`), or each kind's own.
pub fn parse_spread(distance: Option<&str>) -> Result<footstepnet::experiments::scenes::Spread> {
    use footstepnet::experiments::scenes::Spread;
    distance.map_or(Ok(Spread::DEFAULT), |d| {
        Spread::parse_distance(d).map_err(|e| anyhow::anyhow!("--distance: {}", e.detail()))
    })
}

pub fn load_model(path: Option<&PathBuf>) -> Result<footstepnet::model::Model> {
    match path {
        Some(p) => footstepnet::model::Model::load(p)
            .with_context(|| format!("loading the model {}", p.display())),
        None => footstepnet::model::Model::embedded().context("loading the embedded model"),
    }
}

/// Writing to a closed pipe (`footstepnet plan | head`) ends the process quietly, as for
/// any Unix filter, instead of `println!` panicking on the `EPIPE` error: Rust ignores
/// `SIGPIPE` by default, so it is set back to its default action.
pub fn restore_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called first thing in `main`, before any thread exists; `signal` with
    // `SIG_DFL` has no other precondition.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// The process exit code of a command's result: its own code, or 2 after printing the
/// error (with its causes) on stderr.
pub fn exit_code(result: Result<ExitCode>) -> ExitCode {
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
