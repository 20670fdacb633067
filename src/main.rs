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

#[path = "cli/experiments.rs"]
mod cli_experiments;

#[derive(Parser)]
#[command(
    name = "footstepnet",
    version,
    about = "Fast bipedal footstep planning and forecasting (FootstepNet)"
)]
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
    /// Train a TD3 model (checkpoints and resumes).
    Train {
        /// Training config TOML (see configs/).
        #[arg(long)]
        config: PathBuf,
        /// Run folder (checkpoint, CSV log, curves, models).
        #[arg(long)]
        out: PathBuf,
        /// Continue the run in --out from its last checkpoint.
        #[arg(long)]
        resume: bool,
        /// Override the config's seed.
        #[arg(long)]
        seed: Option<u64>,
        /// Override the config's total steps.
        #[arg(long)]
        steps: Option<u64>,
    },
    /// Evaluate a model: success, collision and truncation rates, steps.
    Eval {
        /// Model folder (default: the embedded model).
        #[arg(long)]
        model: Option<PathBuf>,
        /// Scene preset.
        #[arg(long, default_value = "any")]
        preset: String,
        /// Fix the obstacle radius, m (scenes with an obstacle).
        #[arg(long)]
        obstacle_radius: Option<f64>,
        /// Foot-obstacle test: exact (default) or corners.
        #[arg(long, default_value = "exact")]
        collision: String,
        /// Episodes.
        #[arg(long, default_value_t = 1000)]
        episodes: usize,
        /// First episode seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Evaluate the planner with K roll-outs per episode (shortest valid kept) and its
        /// collision guard instead of the actor alone (exact collision test).
        #[arg(long)]
        rollouts: Option<usize>,
        /// With --rollouts: turn the planner's collision guard off.
        #[arg(long, requires = "rollouts")]
        no_guard: bool,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Plan footsteps with the actor (no arguments: a demo scene).
    Plan {
        #[command(flatten)]
        scene: SceneArgs,
        /// Plan only H footsteps (the on-line horizon); default: until the target.
        #[arg(long)]
        horizon: Option<usize>,
        /// Step cap of a full roll-out.
        #[arg(long, default_value_t = 200)]
        max_steps: usize,
        /// Roll-outs to try: 1 is the paper's deterministic roll-out; K > 1 adds K−1
        /// perturbed ones and keeps the shortest valid plan (never longer than the
        /// deterministic one; 16 cost about 16× its microseconds).
        #[arg(long, default_value_t = 16)]
        rollouts: usize,
        /// Turn the collision guard off (the paper's plain roll-out): by default a step of
        /// the actor that would hit an obstacle is replaced by the clear candidate step the
        /// critic values most.
        #[arg(long)]
        no_guard: bool,
        /// Write an SVG picture of the plan.
        #[arg(long)]
        svg: Option<PathBuf>,
        /// Print step numbers in the SVG.
        #[arg(long)]
        numbers: bool,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Forecast the steps to one or several candidate targets with the critic.
    Forecast {
        #[command(flatten)]
        scene: SceneArgs,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Plan with the ARA* footstep planner baseline (sets A' or B').
    Ara {
        #[command(flatten)]
        scene: SceneArgs,
        /// Footstep set: A (ASIMO-based) or B (NAO-based), adapted to the robot.
        #[arg(long, default_value = "A")]
        set: String,
        /// Time limit, s (the paper: 10).
        #[arg(long, default_value_t = 10.0)]
        time_limit: f64,
        /// Write an SVG picture of the plan.
        #[arg(long)]
        svg: Option<PathBuf>,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Reproduce the paper's experiments (Table I, Table II).
    Experiment {
        #[command(subcommand)]
        which: ExperimentCmd,
    },
    /// Fit the forecast calibration of a model on roll-outs and store it in its model.json.
    Calibrate {
        /// Model folder (rewritten in place, atomically).
        #[arg(long)]
        model: PathBuf,
        /// Roll-outs to fit on.
        #[arg(long, default_value_t = 2000)]
        episodes: usize,
        /// Seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
    },
    /// Export a model's actor and critic as ONNX files (ONNX Runtime, OpenVINO).
    Export {
        /// Output folder: actor.onnx, critic.onnx, reference.json.
        #[arg(long)]
        onnx: PathBuf,
        /// Model folder (default: the embedded model).
        #[arg(long)]
        model: Option<PathBuf>,
    },
    /// Measure the hot paths on this machine.
    Bench {
        /// Model folder whose inference and TD3 step to time (default: the embedded model)
        #[arg(long)]
        model: Option<PathBuf>,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
        /// Seconds per measurement.
        #[arg(long, default_value_t = 1.0)]
        seconds: f64,
    },
}

#[derive(Subcommand)]
enum ExperimentCmd {
    /// Table I: FootstepNet against ARA* (sets A and B) on NO, AO, FO.
    Table1 {
        /// Episodes per situation.
        #[arg(long, default_value_t = 1000)]
        episodes: usize,
        /// Seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// ARA* time limit per plan, s.
        #[arg(long, default_value_t = 10.0)]
        ara_time_limit: f64,
        /// Output folder (per-episode CSV, tables, figures).
        #[arg(long, default_value = "results/table1")]
        out: PathBuf,
        /// Model folder (default: the embedded model).
        #[arg(long)]
        model: Option<PathBuf>,
        /// Print one JSON object {"columns": [...]}.
        #[arg(long)]
        json: bool,
    },
    /// Table II: forecast against roll-out on NO, AO and FO with four obstacle sizes.
    Table2 {
        /// Episodes per column.
        #[arg(long, default_value_t = 100_000)]
        episodes: usize,
        /// Seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Output folder (tables, figures).
        #[arg(long, default_value = "results/table2")]
        out: PathBuf,
        /// Model folder (default: the embedded model).
        #[arg(long)]
        model: Option<PathBuf>,
        /// Print one JSON object {"columns": [...]}.
        #[arg(long)]
        json: bool,
    },
}

#[derive(clap::Args)]
struct SceneArgs {
    /// Start support foot: X,Y,DEG[,left|right] (m, m, degrees; default foot left).
    #[arg(long, allow_hyphen_values = true)]
    start: Option<String>,
    /// Target foot: X,Y,DEG[,left|right] (default foot right). Repeat for candidates.
    #[arg(long, allow_hyphen_values = true)]
    target: Vec<String>,
    /// Obstacle circle X,Y,R (m). Repeatable.
    #[arg(long, allow_hyphen_values = true)]
    obstacle: Vec<String>,
    /// Model folder (default: the embedded model).
    #[arg(long)]
    model: Option<PathBuf>,
    /// Robot TOML file: the model must have been trained for it.
    #[arg(long)]
    robot: Option<PathBuf>,
}

fn parse_numbers(what: &str, s: &str, n: usize) -> Result<(Vec<f64>, Option<String>)> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != n && parts.len() != n + 1 {
        anyhow::bail!(
            "{what} {s:?}: expected {n} comma-separated numbers{}",
            if n == 3 { " and an optional foot" } else { "" }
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

fn parse_foot_pose(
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

struct ParsedScene {
    start: (footstepnet::Foot, footstepnet::Pose2),
    targets: Vec<(footstepnet::Foot, footstepnet::Pose2)>,
    obstacles: Vec<footstepnet::Circle>,
    model: footstepnet::model::Model,
}

/// The demo scene: start 1.2 m behind and left of the target, a ball on the way.
const DEMO_START: &str = "-1.2,0.6,-30,left";
const DEMO_TARGET: &str = "0,0,0,right";
const DEMO_OBSTACLE: &str = "-0.55,0.25,0.15";

fn parse_scene(a: &SceneArgs, demo: bool) -> Result<ParsedScene> {
    use footstepnet::Foot;
    let demo = demo && a.start.is_none() && a.target.is_empty() && a.obstacle.is_empty();
    let start = match (&a.start, demo) {
        (Some(s), _) => parse_foot_pose("--start", s, Foot::Left)?,
        (None, true) => parse_foot_pose("--start", DEMO_START, Foot::Left)?,
        (None, false) => anyhow::bail!("--start X,Y,DEG[,left|right] is required"),
    };
    let mut targets = Vec::new();
    for t in &a.target {
        targets.push(parse_foot_pose("--target", t, Foot::Right)?);
    }
    if targets.is_empty() {
        if demo {
            targets.push(parse_foot_pose("--target", DEMO_TARGET, Foot::Right)?);
        } else {
            anyhow::bail!("--target X,Y,DEG[,left|right] is required");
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
    let model = load_model(a.model.as_ref())?;
    if let Some(r) = &a.robot {
        let robot = RobotConfig::from_toml_file(r).context("reading the robot file")?;
        model.check_robot(&robot)?;
    }
    Ok(ParsedScene {
        start,
        targets,
        obstacles,
        model,
    })
}

/// The human-readable footstep table of `plan` and `ara`.
fn print_footsteps(footsteps: &[footstepnet::planner::Footstep]) {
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

fn pose_json(p: footstepnet::Pose2) -> serde_json::Value {
    serde_json::json!([p.x, p.y, p.theta])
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
        Command::Train {
            config,
            out,
            resume,
            seed,
            steps,
        } => {
            let mut cfg = footstepnet::rl::train::TrainConfig::from_toml_file(&config)?;
            if let Some(s) = seed {
                cfg.seed = s;
            }
            if let Some(s) = steps {
                cfg.n_timesteps = s;
            }
            cfg.validate()?;
            let mut obs = BarObserver::new(cfg.n_timesteps);
            let model = footstepnet::rl::train::train(&cfg, &out, resume, &mut obs)?;
            obs.bar.finish();
            if let Some(e) = &model.meta.last_evaluation {
                println!(
                    "done: {} steps; last evaluation: success {:.1}%, mean steps {:.2}; models in {}",
                    model.meta.training_steps,
                    e.success_rate * 100.0,
                    e.mean_steps,
                    out.display()
                );
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Eval {
            model,
            preset,
            obstacle_radius,
            collision,
            episodes,
            seed,
            rollouts,
            no_guard,
            json,
        } => {
            let m = load_model(model.as_ref())?;
            let mut cfg = scene(&preset, &collision, None)?;
            cfg.robot = m.meta.robot.clone();
            if episodes == 0 {
                anyhow::bail!("--episodes must be >= 1");
            }
            let opts = footstepnet::env::ResetOptions {
                obstacle_radius,
                ..Default::default()
            };
            let (r, _) = if let Some(k) = rollouts {
                let mut planner = footstepnet::planner::Planner::new(&m);
                footstepnet::eval::evaluate_planner(
                    &cfg,
                    &opts,
                    episodes,
                    seed,
                    &mut planner,
                    k,
                    !no_guard,
                )?
            } else {
                let mut scratch = Vec::new();
                footstepnet::eval::evaluate(&cfg, &opts, episodes, seed, |o| {
                    m.policy_action(o, &mut scratch)
                })?
            };
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                println!("episodes         {}", r.episodes);
                println!("success rate     {:.2} %", r.success_rate * 100.0);
                println!("collision rate   {:.2} %", r.collision_rate * 100.0);
                println!("truncation rate  {:.2} %", r.truncation_rate * 100.0);
                println!(
                    "steps (success)  {:.2} mean, {:.2} SD",
                    r.mean_steps, r.sd_steps
                );
                if r.start_overlap_rate > 0.0 {
                    println!(
                        "start in obstacle {:.2} % of episodes; success over the others {:.2} %",
                        r.start_overlap_rate * 100.0,
                        r.clear_start_success_rate * 100.0
                    );
                    println!(
                        "trapped starts   {:.2} % (every first step collides: success ≤ {:.2} % for any policy)",
                        r.trapped_start_rate * 100.0,
                        (1.0 - r.trapped_start_rate) * 100.0
                    );
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Plan {
            scene,
            horizon,
            max_steps,
            rollouts,
            no_guard,
            svg,
            numbers,
            json,
        } => {
            let sc = parse_scene(&scene, true)?;
            if sc.targets.len() != 1 {
                anyhow::bail!(
                    "plan takes one --target (use `forecast` to choose among candidates)"
                );
            }
            let target = sc.targets[0];
            let mut planner = footstepnet::planner::Planner::new(&sc.model);
            let req = footstepnet::planner::PlanRequest {
                start: sc.start,
                target,
                obstacles: sc.obstacles.clone(),
                horizon,
                max_steps,
                rollouts,
                seed: 0,
                guard: !no_guard,
                allow_start_in_obstacle: false,
            };
            let plan = planner.plan(&req)?;
            let fc = planner.forecast(sc.start, target, &sc.obstacles);
            if let Some(path) = &svg {
                let text = footstepnet::render::plan_svg(
                    planner.robot(),
                    &plan.footsteps,
                    Some(target),
                    &sc.obstacles,
                    &[],
                    numbers,
                    &format!("FootstepNet ({} steps)", plan.steps),
                    Some("FootstepNet plan".into()),
                );
                footstepnet::error::write_atomic(path, text.as_bytes())?;
            }
            if json {
                let v = serde_json::json!({
                    "reached": plan.reached,
                    "steps": plan.steps,
                    "forecast_steps": fc.steps,
                    "footsteps": plan.footsteps.iter().map(|f| serde_json::json!({"foot": f.foot, "pose": pose_json(f.pose)})).collect::<Vec<_>>(),
                    "valid": plan.valid,
                    "problems": plan.problems,
                });
                println!("{v}");
            } else {
                print_footsteps(&plan.footsteps);
                println!(
                    "{} steps, target {}, plan {}; the critic forecast {:.1} steps",
                    plan.steps,
                    if plan.reached {
                        "reached"
                    } else {
                        "not reached"
                    },
                    if plan.valid { "valid" } else { "INVALID" },
                    fc.steps
                );
                for p in &plan.problems {
                    println!("problem: {p}");
                }
                if let Some(p) = &svg {
                    println!("wrote {}", p.display());
                }
            }
            Ok(if plan.valid {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(1)
            })
        }
        Command::Forecast { scene, json } => {
            let sc = parse_scene(&scene, false)?;
            let mut planner = footstepnet::planner::Planner::new(&sc.model);
            let robot = planner.robot().clone();
            for (i, t) in sc.targets.iter().enumerate() {
                for o in &sc.obstacles {
                    if footstepnet::env::target_blocked(t.1, &robot, o) {
                        anyhow::bail!("--target {i} overlaps an obstacle");
                    }
                }
            }
            for o in &sc.obstacles {
                if footstepnet::geom::foot_collides(
                    sc.start.1,
                    robot.foot_length,
                    robot.foot_width,
                    o,
                    footstepnet::CollisionModel::Exact,
                ) {
                    anyhow::bail!("the start foot overlaps an obstacle");
                }
            }
            let (fcs, best) = planner.forecast_candidates(sc.start, &sc.targets, &sc.obstacles);
            if json {
                let v = serde_json::json!({
                    "candidates": sc.targets.iter().zip(&fcs).map(|(t, f)| serde_json::json!({"foot": t.0, "pose": pose_json(t.1), "forecast_steps": f.steps, "q": f.q})).collect::<Vec<_>>(),
                    "best": best,
                });
                println!("{v}");
            } else {
                for (i, (t, f)) in sc.targets.iter().zip(&fcs).enumerate() {
                    println!(
                        "{}{i}: {} foot at ({:.3}, {:.3}, {:.1}°): {:.1} steps",
                        if Some(i) == best { "*" } else { " " },
                        t.0,
                        t.1.x,
                        t.1.y,
                        t.1.theta.to_degrees(),
                        f.steps
                    );
                }
                if let Some(b) = best {
                    println!("best: candidate {b}");
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Ara {
            scene,
            set,
            time_limit,
            svg,
            json,
        } => {
            use footstepnet::search::lattice::{plan_ara, AraPlannerConfig, FootstepSet};
            let set = match set.trim().to_ascii_uppercase().as_str() {
                "A" => FootstepSet::A,
                "B" => FootstepSet::B,
                other => anyhow::bail!("--set {other:?}: expected A or B"),
            };
            if !(time_limit.is_finite() && time_limit > 0.0 && time_limit <= 3600.0) {
                anyhow::bail!("--time-limit must be in (0, 3600] s, got {time_limit}");
            }
            let sc = parse_scene(&scene, false)?;
            if sc.targets.len() != 1 {
                anyhow::bail!("ara takes one --target");
            }
            let target = sc.targets[0];
            let robot = sc.model.meta.robot.clone();
            let mut cfg = AraPlannerConfig {
                set,
                ..AraPlannerConfig::default()
            };
            cfg.ara.time_limit = Some(Duration::from_secs_f64(time_limit));
            let plan = plan_ara(sc.start, target, &sc.obstacles, &robot, &cfg)?;
            let footsteps: Vec<footstepnet::planner::Footstep> = plan.as_ref().map_or_else(
                || {
                    vec![footstepnet::planner::Footstep {
                        foot: sc.start.0,
                        pose: sc.start.1,
                    }]
                },
                |p| {
                    p.footsteps
                        .iter()
                        .map(|&(foot, pose)| footstepnet::planner::Footstep { foot, pose })
                        .collect()
                },
            );
            let mut problems = footstepnet::planner::check_plan(&robot, &footsteps, &sc.obstacles);
            if plan.is_none() {
                problems.push(format!("no plan found within {time_limit} s"));
            }
            let reached = plan.is_some();
            let valid = problems.is_empty();
            if let Some(path) = &svg {
                let text = footstepnet::render::plan_svg(
                    &robot,
                    &footsteps,
                    Some(target),
                    &sc.obstacles,
                    &[],
                    false,
                    &format!(
                        "ARA* set {} ({} steps)",
                        if matches!(set, FootstepSet::A) {
                            "A"
                        } else {
                            "B"
                        },
                        footsteps.len() - 1
                    ),
                    Some("ARA* plan".into()),
                );
                footstepnet::error::write_atomic(path, text.as_bytes())?;
            }
            if json {
                let v = serde_json::json!({
                    "reached": reached,
                    "steps": footsteps.len() - 1,
                    "forecast_steps": serde_json::Value::Null,
                    "footsteps": footsteps.iter().map(|f| serde_json::json!({"foot": f.foot, "pose": pose_json(f.pose)})).collect::<Vec<_>>(),
                    "valid": valid,
                    "problems": problems,
                    "eps_bound": plan.as_ref().and_then(|p| p.eps_bound),
                    "time_s": plan.as_ref().map(|p| p.elapsed.as_secs_f64()),
                });
                println!("{v}");
            } else {
                print_footsteps(&footsteps);
                match &plan {
                    Some(p) => println!(
                        "{} steps in {:.3} s (ε bound {}), plan {}",
                        p.steps(),
                        p.elapsed.as_secs_f64(),
                        p.eps_bound.map_or("none".into(), |e| format!("{e:.1}")),
                        if valid { "valid" } else { "INVALID" }
                    ),
                    None => println!("no plan found within {time_limit} s"),
                }
                for p in &problems {
                    println!("problem: {p}");
                }
            }
            Ok(if valid {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(1)
            })
        }
        Command::Experiment { which } => cli_experiments::run(which),
        Command::Calibrate {
            model,
            episodes,
            seed,
        } => {
            let mut m = footstepnet::model::Model::load(&model)
                .with_context(|| format!("loading the model {}", model.display()))?;
            let r = footstepnet::forecast::calibrate(&m, episodes, seed)?;
            m.meta.forecast_calibration = Some(r.calibration);
            m.save(&model)?;
            println!(
                "calibration k = {:.4}, c = {:.3} on {} roll-outs: mean relative error {:.2} % -> {:.2} %; saved in {}",
                r.calibration[0],
                r.calibration[1],
                r.episodes,
                r.relative_error_before * 100.0,
                r.relative_error_after * 100.0,
                model.display()
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Export { onnx, model } => {
            let m = load_model(model.as_ref())?;
            footstepnet::export::onnx::write_onnx_dir(
                &onnx,
                &m.actor,
                &m.critic1,
                m.meta.action_scale,
            )
            .with_context(|| format!("writing {}", onnx.display()))?;
            println!(
                "wrote {0}/actor.onnx (obs[batch,8] -> action, action_physical), {0}/critic.onnx (obs, action -> q) and {0}/reference.json; check with: python3 scripts/onnx_check.py {0}",
                onnx.display()
            );
            if m.meta.feasible_actions {
                println!(
                    "note: this model's critic was trained on actions projected onto the feasible ellipsoid: before feeding actor.onnx's `action` to critic.onnx, divide it by its ellipsoid norm sqrt((x/a)^2 + y^2 + theta^2), a = {:.4} for x >= 0 and {:.4} for x < 0 (scaled units), when that exceeds 1",
                    m.meta.robot.max_forward / m.meta.action_scale[0],
                    m.meta.robot.max_backward / m.meta.action_scale[0],
                );
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Bench {
            model,
            json,
            seconds,
        } => {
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
            let model = load_model(model.as_ref())?;
            let [actor, fc, plan, batch] = footstepnet::bench::inference_us(&model, d);
            results.push(("actor_us", actor, "µs"));
            results.push(("forecast_us", fc, "µs"));
            results.push(("plan_h5_us", plan, "µs"));
            results.push(("forecast_batch64_us_per_target", batch, "µs"));
            results.push((
                "td3_step_ms",
                footstepnet::bench::td3_step_ms(&[400, 300], &[400, 300], d),
                "ms (batch 256, 400-300)",
            ));
            results.push((
                "td3_step_ms_default_model_size",
                footstepnet::bench::td3_step_ms(
                    &model.meta.actor.hidden,
                    &model.meta.critic.hidden,
                    d,
                ),
                "ms (batch 256, the model's sizes)",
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

fn load_model(path: Option<&PathBuf>) -> Result<footstepnet::model::Model> {
    match path {
        Some(p) => footstepnet::model::Model::load(p)
            .with_context(|| format!("loading the model {}", p.display())),
        None => footstepnet::model::Model::embedded().context("loading the embedded model"),
    }
}

struct BarObserver {
    bar: indicatif::ProgressBar,
}

impl BarObserver {
    fn new(total: u64) -> Self {
        let bar = indicatif::ProgressBar::new(total);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:30} {pos}/{len} steps [{elapsed_precise} < {eta_precise}] {msg}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Self { bar }
    }
}

impl footstepnet::rl::train::TrainObserver for BarObserver {
    fn on_progress(&mut self, p: &footstepnet::rl::train::Progress) {
        self.bar.set_position(p.steps);
        self.bar.set_message(format!(
            "{:.0} steps/s, {} episodes, success {:.0}%, mean length {:.1}",
            p.steps_per_s,
            p.episodes,
            p.recent_success * 100.0,
            p.recent_length
        ));
    }
    fn on_eval(&mut self, r: &footstepnet::rl::train::EvalRecord) {
        self.bar.println(format!(
            "eval @ {} steps: success {:.1}%, collisions {:.1}%, mean steps {:.2} (SD {:.2}), critic loss {:.4}",
            r.steps,
            r.report.success_rate * 100.0,
            r.report.collision_rate * 100.0,
            r.report.mean_steps,
            r.report.sd_steps,
            r.critic_loss
        ));
    }
    fn on_resume(&mut self, steps: u64) {
        self.bar
            .println(format!("resuming from the checkpoint at {steps} steps"));
        self.bar.set_position(steps);
    }
}

/// Writing to a closed pipe (`footstepnet plan | head`) ends the process quietly, as for
/// any Unix filter, instead of `println!` panicking on the `EPIPE` error: Rust ignores
/// `SIGPIPE` by default, so it is set back to its default action.
fn restore_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called first thing in `main`, before any thread exists; `signal` with
    // `SIG_DFL` has no other precondition.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() -> ExitCode {
    restore_sigpipe();
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
