//! `footstepnet plan`: plan footsteps with the actor (no arguments: a demo scene).

use super::{parse_scene, print_footsteps, SceneArgs};
use anyhow::Result;
use footstepnet::render::PlanSvg;
use std::path::PathBuf;
use std::process::ExitCode;

/// The options of `footstepnet plan`.
#[derive(clap::Args)]
pub struct PlanArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Plan only H footsteps (the on-line horizon); default: until the target.
    #[arg(long)]
    pub horizon: Option<usize>,
    /// Step cap of a plan: of a full roll-out, and no longer plan from the anytime planner.
    #[arg(long, default_value_t = 200)]
    pub max_steps: usize,
    /// Use the roll-out planner instead of the anytime planner: 1 is the paper's
    /// deterministic roll-out; K > 1 adds K−1 perturbed ones and keeps the shortest
    /// valid plan. Without it, `plan` runs the anytime planner (valid plan whenever its
    /// search space holds one, then shorter ones until --budget-ms).
    #[arg(long, conflicts_with_all = ["budget_ms", "budget_rounds"])]
    pub rollouts: Option<usize>,
    /// Time budget of the anytime planner, ms (it stops earlier when rounds stop
    /// improving the plan).
    #[arg(long, default_value_t = footstepnet::planner::DEFAULT_BUDGET_MS as f64)]
    pub budget_ms: f64,
    /// Budget the anytime planner in improvement rounds instead of time: the same plan
    /// on every machine and load. No clock bounds it: where no roll-out gives a valid
    /// plan, the last-resort lattice search runs to its 400 000 expansions (seconds).
    #[arg(long, conflicts_with = "budget_ms")]
    pub budget_rounds: Option<u32>,
    /// Turn the collision guard off (the paper's plain roll-out): by default a step of
    /// the actor that would hit an obstacle is replaced by the clear candidate step the
    /// critic values most.
    #[arg(long)]
    pub no_guard: bool,
    /// The plan the robot is walking: a `plan --json` output (or any JSON object with
    /// its `footsteps`) to start from. Its rest from the footstep nearest the start
    /// (within 0.1 m and 20°, the start's side) is kept when shorter than the first roll-outs' plans,
    /// re-optimized when the target or the obstacles moved (anytime planner only).
    #[arg(long, conflicts_with = "rollouts")]
    pub previous: Option<PathBuf>,
    /// Write an SVG picture of the plan.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Print step numbers in the SVG.
    #[arg(long)]
    pub numbers: bool,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Runs `footstepnet plan`.
pub fn run(args: PlanArgs) -> Result<ExitCode> {
    let PlanArgs {
        scene,
        horizon,
        max_steps,
        rollouts,
        budget_ms,
        budget_rounds,
        no_guard,
        previous,
        svg,
        numbers,
        json,
    } = args;
    let sc = parse_scene(&scene, true, false)?;
    if sc.targets.len() != 1 {
        anyhow::bail!("plan takes one --target (use `forecast` to choose among candidates)");
    }
    let target = sc.targets[0];
    let mut planner = super::planner_for(sc.model_path.as_ref(), &sc.model)?;
    let scene_def = sc.scene(0);
    let mut info = serde_json::Map::new();
    let plan = if let Some(k) = rollouts {
        let mut req = footstepnet::planner::PlanRequest::from_scene(&scene_def);
        req.horizon = horizon;
        req.max_steps = max_steps;
        req.rollouts = k;
        req.guard = !no_guard;
        info.insert("planner".into(), "rollout".into());
        planner.plan(&req)?
    } else {
        if no_guard {
            anyhow::bail!("--no-guard applies to the roll-out planner: add --rollouts K");
        }
        if !(budget_ms.is_finite() && budget_ms > 0.0 && budget_ms <= 600_000.0) {
            anyhow::bail!(
                "--budget-ms must be in (0, 600000], got {}",
                footstepnet::error::short_number(budget_ms)
            );
        }
        if budget_rounds == Some(0) {
            anyhow::bail!("--budget-rounds must be >= 1");
        }
        let opts = footstepnet::planner::AnytimeOptions {
            budget: match budget_rounds {
                Some(n) => footstepnet::planner::Budget::Rounds(n),
                None => footstepnet::planner::Budget::Time(std::time::Duration::from_secs_f64(
                    budget_ms / 1e3,
                )),
            },
            max_steps,
            horizon,
            previous: previous.as_deref().map(read_previous).transpose()?,
            ..footstepnet::planner::AnytimeOptions::default()
        };
        let a = planner.plan_anytime(&scene_def, &opts)?;
        info.insert("planner".into(), "anytime".into());
        info.insert("source".into(), a.source.clone().into());
        info.insert("elapsed_ms".into(), (a.elapsed.as_secs_f64() * 1e3).into());
        info.insert(
            "first_valid_ms".into(),
            a.first_valid
                .map_or(serde_json::Value::Null, |d| (d.as_secs_f64() * 1e3).into()),
        );
        a.plan
    };
    // Where the forecast would be a plan, the full plan just made is the better one:
    // no second, shorter-budget plan is made for it.
    // (Otherwise a "planner" forecast comes only beside a plan that is not valid or is
    // cut at --horizon, and then it is the forecast's own.)
    let fc = if !planner.critic_sees(&scene_def) && plan.valid && plan.reached && horizon.is_none()
    {
        footstepnet::forecast::SceneForecast {
            steps: plan.steps as f64,
            method: "planner",
            in_training_range: planner.in_training_range(&scene_def),
            q: f64::NAN,
        }
    } else {
        planner.forecast_scene_within(&scene_def, max_steps)?
    };
    if let Some(path) = &svg {
        let text = footstepnet::render::plan_svg(
            planner.robot(),
            &PlanSvg {
                footsteps: &plan.footsteps,
                target: Some(target),
                obstacles: &sc.obstacles,
                polygons: &sc.polygons,
                numbers,
                label: &format!("FootstepNet ({} steps)", plan.steps),
                title: Some("FootstepNet plan"),
                ..PlanSvg::default()
            },
        );
        footstepnet::error::write_atomic(path, text.as_bytes())?;
    }
    if json {
        let mut v = serde_json::json!({
            "reached": plan.reached,
            "steps": plan.steps,
            "forecast_steps": if fc.steps.is_finite() { serde_json::json!(fc.steps) } else { serde_json::Value::Null },
            "forecast_method": fc.method,
            "footsteps": serde_json::to_value(&plan.footsteps)?,
            "valid": plan.valid,
            "problems": plan.problems,
        });
        if let Some(o) = v.as_object_mut() {
            o.extend(info);
        }
        println!("{v}");
    } else {
        print_footsteps(&plan.footsteps);
        println!(
            "{} steps, target {}, plan {}; forecast {} ({})",
            plan.steps,
            if plan.reached {
                "reached"
            } else {
                "not reached"
            },
            if plan.valid { "valid" } else { "INVALID" },
            if fc.steps.is_finite() {
                format!("{:.1} steps", fc.steps)
            } else {
                format!("none: {}", super::no_steps_words(fc.method))
            },
            fc.method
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

/// The footsteps of a `plan --json` output (`--previous FILE`).
fn read_previous(path: &std::path::Path) -> Result<Vec<footstepnet::planner::Footstep>> {
    #[derive(serde::Deserialize)]
    struct Footsteps {
        footsteps: Vec<footstepnet::planner::Footstep>,
    }
    let text = std::fs::read_to_string(path).map_err(|e| footstepnet::Error::io(path, e))?;
    let f: Footsteps = serde_json::from_str(&text).map_err(|e| footstepnet::Error::Format {
        path: path.to_owned(),
        reason: format!("--previous: expected a `plan --json` output: {e}"),
    })?;
    if f.footsteps.is_empty() {
        return Err(footstepnet::Error::Format {
            path: path.to_owned(),
            reason: "--previous: the plan has no footsteps".into(),
        }
        .into());
    }
    Ok(f.footsteps)
}
