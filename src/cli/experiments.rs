//! `footstepnet experiment table1|table2`: runs, progress bars, files.

use super::{load_model, parse_spread};
use anyhow::{Context, Result};
use footstepnet::experiments::compare;
use footstepnet::experiments::scenes::{SceneKind, Spread};
use footstepnet::experiments::{table1, table2, Situation};
use footstepnet::planner::Planner;
use footstepnet::render::svg::{PlanLayer, RenderOptions, Scene};
use std::fmt::Write as _;
use std::path::Path;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

/// The options of `footstepnet experiment`.
#[derive(clap::Args)]
pub struct ExperimentArgs {
    #[command(subcommand)]
    pub which: ExperimentCmd,
}

#[derive(clap::Subcommand)]
pub enum ExperimentCmd {
    /// Table I: FootstepNet against ARA* (sets A and B) on NO, AO, FO, and our planner
    /// against ARA* on the generated WALL, CLUTTER, POLY and BORDER scenes.
    Table1 {
        /// Episodes per situation.
        #[arg(long, default_value_t = 1000)]
        episodes: usize,
        /// Situations, comma-separated: NO, AO, FO (the paper's), WALL, CLUTTER, POLY, BORDER.
        #[arg(long, default_value = "NO,AO,FO,WALL,CLUTTER,POLY,BORDER")]
        situations: String,
        /// Seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// ARA* time limit per plan, s.
        #[arg(long, default_value_t = 10.0)]
        ara_time_limit: f64,
        /// What the ARA* time limit counts: `wall` (the paper's protocol) or `cpu` (the
        /// search thread's CPU time: the same ARA* whatever else the machine runs, for a
        /// fair comparison on a shared or loaded machine).
        #[arg(long, default_value = "wall")]
        ara_clock: String,
        /// Start-to-target distance range of the generated situations, `MIN,MAX` in
        /// metres, 1–10 (default: each kind's own, 1–2 m); NO, AO and FO follow the paper
        /// and refuse it, so --situations must then name only WALL, CLUTTER, POLY, BORDER.
        #[arg(long, value_name = "MIN,MAX")]
        distance: Option<String>,
        /// Output folder (per-episode CSV, tables, figures) and its ARA* cache
        /// (`ara_cache.jsonl`): ARA*'s result for each episode is appended there as it
        /// arrives, and a later run with the same seed, time limit, clock and robot
        /// reuses it, so a long run that is stopped goes on where it was (FootstepNet
        /// itself is rerun each time: it takes milliseconds).
        #[arg(long, default_value = "results/table1")]
        out: PathBuf,
        /// Model folder (default: the embedded model).
        #[arg(long)]
        model: Option<PathBuf>,
        /// Robot TOML file: the model must have been trained for it (checked). The
        /// scenes, FootstepNet and ARA* (its sets A′/B′ scaled to the robot's step set)
        /// all use the model's robot; without --robot, whatever robot the model is for.
        #[arg(long)]
        robot: Option<PathBuf>,
        /// Print one JSON object {"columns": [...]}.
        #[arg(long)]
        json: bool,
    },
    /// Our planner against the long-search reference on generated scenes: reached %,
    /// valid %, mean steps, + % over the best known plans, latency p50 / p95.
    Compare {
        /// Situations, comma-separated: NO, AO, FO, WALL, CLUTTER, POLY, BORDER.
        #[arg(long, default_value = "WALL,CLUTTER,POLY,BORDER,NO,FO")]
        situations: String,
        /// Scenes per situation.
        #[arg(long, default_value_t = 50)]
        scenes: usize,
        /// Seed of the scenes.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Start-to-target distance range of the generated situations, `MIN,MAX` in
        /// metres, 1–10 (default: each kind's own, 1–2 m); NO, AO and FO follow the paper
        /// and refuse it, so --situations must then name only WALL, CLUTTER, POLY, BORDER.
        #[arg(long, value_name = "MIN,MAX")]
        distance: Option<String>,
        /// Beam width of the reference search.
        #[arg(long, default_value_t = 2000)]
        beam: usize,
        /// The planner compared: `anytime` (Planner::plan_anytime) or `rollouts16`
        /// (plan with 16 roll-outs + guard).
        #[arg(long, default_value = "anytime")]
        planner: String,
        /// Time budget of the anytime planner, ms (default: its default).
        #[arg(long)]
        budget_ms: Option<f64>,
        /// Folder of the reference cache (one JSON file per situation, seed and beam;
        /// reused while the scenes are the same) and of the outputs.
        #[arg(long, default_value = "results/compare")]
        out: PathBuf,
        /// Model folder (default: the embedded model).
        #[arg(long)]
        model: Option<PathBuf>,
        /// Print one JSON object {"planner": ..., "situations": [...]}.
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

fn bar(total: u64, what: &str) -> indicatif::ProgressBar {
    let b = indicatif::ProgressBar::new(total);
    b.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{what} {{bar:30}} {{pos}}/{{len}} [{{elapsed_precise}} < {{eta_precise}}]"
        ))
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    b
}

fn fmt(v: f64, d: usize) -> String {
    if v.is_finite() {
        format!("{v:.d$}")
    } else {
        "–".into()
    }
}

/// Runs `footstepnet experiment`.
pub fn run(args: ExperimentArgs) -> Result<ExitCode> {
    match args.which {
        ExperimentCmd::Table1 {
            episodes,
            situations,
            seed,
            ara_time_limit,
            ara_clock,
            distance,
            out,
            model,
            robot,
            json,
        } => {
            let spread = parse_spread(distance.as_deref())?;
            footstepnet::eval::check_episodes("--episodes", episodes)?;
            let clock = match ara_clock.as_str() {
                "wall" => footstepnet::search::ara::Clock::Wall,
                "cpu" => footstepnet::search::ara::Clock::ThreadCpu,
                other => anyhow::bail!("--ara-clock must be wall or cpu, got {other:?}"),
            };
            if !(ara_time_limit.is_finite() && ara_time_limit > 0.0 && ara_time_limit <= 3600.0) {
                anyhow::bail!("--ara-time-limit must be in (0, 3600] s");
            }
            let kinds = parse_situations(&situations)?;
            check_spread(&spread, &kinds)?;
            let m = load_model(model.as_ref())?;
            if let Some(r) = &robot {
                let robot = footstepnet::RobotConfig::from_toml_file(r)
                    .context("reading the robot file")?;
                m.check_robot(&robot)?;
            }
            let planner = super::planner_for(model.as_ref(), &m)?;
            std::fs::create_dir_all(out.join("figures"))
                .with_context(|| format!("creating {}", out.display()))?;
            let started = Instant::now();
            let settings = table1::Table1Settings {
                episodes,
                seed,
                ara_limit: table1::AraBudget {
                    time: Duration::from_secs_f64(ara_time_limit),
                    clock,
                },
                spread,
            };
            // ARA* first, for every situation, from where an earlier run stopped.
            let cache_path = out.join(table1::ARA_CACHE_FILE);
            let (cache, skipped) = table1::AraCache::open(&cache_path)?;
            if skipped > 0 {
                eprintln!(
                    "{}: skipped {skipped} unreadable line(s) (a run killed mid-write); their episodes are recomputed",
                    cache_path.display()
                );
            }
            let jobs: Vec<(SceneKind, f64)> = kinds
                .iter()
                .map(|&k| (k, k.paper().map_or(0.0, |p| p.1)))
                .collect();
            let missing = table1::missing_ara(planner.robot(), &jobs, &settings, &cache)?;
            if !missing.is_empty() {
                eprintln!(
                    "ARA*: {} of {} episodes cached in {}; running the other {} (2 plans of up to {ara_time_limit} s each)",
                    jobs.len() * episodes - missing.len(),
                    jobs.len() * episodes,
                    cache_path.display(),
                    missing.len()
                );
                let b = bar(missing.len() as u64, "Table I: ARA* A and B");
                let inc = || b.inc(1);
                table1::fill_ara_cache(planner.robot(), &missing, &settings, &cache, &inc)?;
                b.finish_and_clear();
            }
            let mut columns = Vec::new();
            let mut rows = Vec::new();
            for &(sit, r) in &jobs {
                if let Some((paper, _)) = sit.paper() {
                    let fig = footstepnet::experiments::situation_svg(
                        paper,
                        r,
                        planner.robot(),
                        40,
                        seed,
                    );
                    footstepnet::error::write_atomic(
                        &out.join(format!("figures/situation_{}.svg", sit.name())),
                        fig.as_bytes(),
                    )?;
                }
                let b = bar(episodes as u64, &format!("Table I {} r={r}", sit.name()));
                let inc = || b.inc(1);
                let eps = table1::run_situation(&planner, sit, r, &settings, &cache, &inc)?;
                b.finish_and_clear();
                for (i, e) in eps.iter().enumerate() {
                    rows.push(table1::csv_row(i, r, e));
                }
                for (i, e) in eps.iter().take(3).enumerate() {
                    let scene = Scene {
                        robot: planner.robot().clone(),
                        obstacles: e.episode.circles.clone(),
                        polygons: e.episode.polygons.clone(),
                        target: Some(e.episode.target),
                        start: Some(e.episode.start),
                        plans: vec![
                            PlanLayer::new(
                                format!(
                                    "FootstepNet ({} steps)",
                                    e.footstepnet.map_or("failed".into(), |s| s.to_string())
                                ),
                                e.footstepnet_plan.clone(),
                            ),
                            PlanLayer::new(
                                format!(
                                    "ARA* A ({} steps)",
                                    e.ara_a.steps.map_or("failed".into(), |s| s.to_string())
                                ),
                                e.ara_a.footsteps.clone(),
                            )
                            .with_colors("#17becf", "#ff7f0e"),
                        ],
                        extra_targets: vec![],
                    };
                    let opts = RenderOptions {
                        title: Some(format!("Situation {} (r = {r} m), episode {i}", sit.name())),
                        ..RenderOptions::default()
                    };
                    let svg = footstepnet::render::svg::render_svg(&scene, &opts);
                    footstepnet::error::write_atomic(
                        &out.join(format!("figures/table1_{}_{i}.svg", sit.name())),
                        svg.as_bytes(),
                    )?;
                }
                columns.extend(table1::summarize(sit, r, &eps));
            }
            footstepnet::error::write_atomic(
                &out.join("episodes.csv"),
                {
                    let mut s = String::from(table1::CSV_HEADER);
                    s.push('\n');
                    for r in &rows {
                        s.push_str(r);
                        s.push('\n');
                    }
                    s
                }
                .as_bytes(),
            )?;
            let wall = started.elapsed().as_secs_f64();
            let md = table1_markdown(
                &columns,
                episodes,
                &seed_label(seed, &spread),
                &format!("{ara_time_limit} s ({ara_clock} clock)"),
                wall,
            );
            write_outputs(
                &out,
                "table1",
                &md,
                &serde_json::json!({
                    "seed": seed,
                    "distance": spread.distance,
                    "columns": columns,
                }),
                json,
            )
        }
        ExperimentCmd::Compare {
            situations,
            scenes,
            seed,
            beam,
            planner,
            budget_ms,
            distance,
            out,
            model,
            json,
        } => {
            let spread = parse_spread(distance.as_deref())?;
            let who = match (planner.as_str(), budget_ms) {
                (_, Some(b)) if !(b.is_finite() && b > 0.0 && b <= 60_000.0) => {
                    anyhow::bail!("--budget-ms must be in (0, 60000], got {b}")
                }
                ("anytime", b) => compare::Contender::Anytime(b),
                ("rollouts16", None) => compare::Contender::Rollouts16,
                ("rollouts16", Some(_)) => {
                    anyhow::bail!("--budget-ms applies to --planner anytime only")
                }
                (other, _) => {
                    anyhow::bail!("--planner {other:?}: expected anytime or rollouts16")
                }
            };
            run_compare(
                &situations,
                scenes,
                seed,
                &spread,
                beam,
                who,
                &out,
                model.as_ref(),
                json,
            )
        }
        ExperimentCmd::Table2 {
            episodes,
            seed,
            out,
            model,
            json,
        } => {
            footstepnet::eval::check_episodes("--episodes", episodes)?;
            let m = load_model(model.as_ref())?;
            let planner = Planner::new(&m);
            std::fs::create_dir_all(out.join("figures"))
                .with_context(|| format!("creating {}", out.display()))?;
            let started = Instant::now();
            let mut columns = Vec::new();
            for (sit, r) in table2::paper_columns() {
                let b = bar(episodes as u64, &format!("Table II {} r={r}", sit.name()));
                let inc = || b.inc(1);
                let (col, eps) = table2::run_column(&planner, sit, r, episodes, seed, &inc);
                b.finish_and_clear();
                if let Some(e) = eps.first() {
                    figure2(
                        &out.join(format!("figures/table2_{}_{r}.svg", sit.name())),
                        &planner,
                        sit,
                        r,
                        e,
                    )?;
                }
                columns.push(col);
            }
            let wall = started.elapsed().as_secs_f64();
            let md = table2_markdown(&columns, episodes, seed, wall);
            write_outputs(
                &out,
                "table2",
                &md,
                &serde_json::json!({ "columns": columns }),
                json,
            )
        }
    }
}

#[allow(clippy::too_many_arguments)] // one command's options
fn run_compare(
    situations: &str,
    n: usize,
    seed: u64,
    spread: &Spread,
    beam: usize,
    who: compare::Contender,
    out: &Path,
    model: Option<&PathBuf>,
    json: bool,
) -> Result<ExitCode> {
    use footstepnet::experiments::reference::{BestKnownConfig, ReferenceConfig};
    if n == 0 || n > 100_000 {
        anyhow::bail!("--scenes must be in 1..=100000");
    }
    if beam == 0 || beam > 1_000_000 {
        anyhow::bail!("--beam must be in 1..=1000000");
    }
    let kinds = parse_situations(situations)?;
    check_spread(spread, &kinds)?;
    let m = load_model(model)?;
    let mut planner = super::planner_for(model, &m)?;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let cfg = BestKnownConfig {
        beam: ReferenceConfig {
            beam_width: beam,
            ..ReferenceConfig::default()
        },
        ..BestKnownConfig::default()
    };
    let started = Instant::now();
    let mut rows = Vec::new();
    for kind in kinds {
        let robot = planner.robot().clone();
        let sc = compare::scenes(kind, &robot, seed, n, spread)?;
        // A spread draws other scenes: its references are kept apart.
        let cache = out.join(format!(
            "reference_{}_s{seed}{}_b{beam}.json",
            kind.name(),
            spread.file_tag()
        ));
        let b = bar(n as u64, &format!("reference {}", kind.name()));
        let inc = || b.inc(1);
        let refs = compare::references(kind, &planner, seed, &sc, &cfg, Some(&cache), &inc)?;
        b.finish_and_clear();
        let b = bar(n as u64, &format!("ours {}", kind.name()));
        let inc = || b.inc(1);
        let ours = compare::run_ours(&mut planner, &sc, who, &inc);
        b.finish_and_clear();
        rows.push(compare::summarize(kind, &ours, &refs));
    }
    let wall = started.elapsed().as_secs_f64();
    let mut md = String::new();
    let _ = writeln!(
        md,
        "Ours ({}) against the best known plans (reference: beam {beam}, {} anytime runs of {} rounds, tails re-planned) — {n} scenes per situation, seed {}, wall time {wall:.0} s\n",
        who.describe(),
        cfg.anytime_seeds,
        cfg.anytime_rounds,
        seed_label(seed, spread),
    );
    let _ = writeln!(md, "| situation | reached % | valid % | reached but invalid | no plan (trapped start or flanked target, sampled) | mean steps | reference | best known | + % over best known (ratio of means) | + % over best known (mean per scene) | ours < reference | lower bound | p50 ms | p95 ms | max ms | reference s/scene |");
    let _ = writeln!(
        md,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for r in &rows {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.situation.name(),
            fmt(r.reached_pct, 1),
            fmt(r.valid_pct, 1),
            r.reached_invalid,
            r.no_plan,
            fmt(r.mean_steps, 2),
            fmt(r.best_mean_steps, 2),
            fmt(r.best_known_mean_steps, 2),
            fmt(r.over_best_known_pct, 2),
            fmt(r.over_best_known_scene_pct, 2),
            r.better_than_reference,
            fmt(r.lower_bound_mean, 1),
            fmt(r.p50_ms, 2),
            fmt(r.p95_ms, 2),
            fmt(r.max_ms, 2),
            fmt(r.reference_mean_s, 2),
        );
    }
    write_outputs(
        out,
        "compare",
        &md,
        &serde_json::json!({
            "planner": who.describe(),
            "seed": seed,
            "distance": spread.distance,
            "situations": rows,
        }),
        json,
    )
}

/// Writes `NAME.md` and `NAME.json` into `out` and prints one of them.
fn write_outputs(
    out: &Path,
    name: &str,
    md: &str,
    v: &serde_json::Value,
    json: bool,
) -> Result<ExitCode> {
    footstepnet::error::write_atomic(&out.join(format!("{name}.md")), md.as_bytes())?;
    footstepnet::error::write_atomic(
        &out.join(format!("{name}.json")),
        serde_json::to_string_pretty(v)?.as_bytes(),
    )?;
    if json {
        println!("{v}");
    } else {
        print!("{md}");
        println!("files in {}", out.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn figure2(
    path: &Path,
    planner: &Planner,
    sit: Situation,
    r: f64,
    e: &table2::Table2Episode,
) -> Result<()> {
    let mut pl = planner.clone();
    let best = e
        .forecast
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .map_or(0, |x| x.0);
    let mut req = footstepnet::planner::PlanRequest::new(e.episode.start, e.candidates[best]);
    req.obstacles.clone_from(&e.episode.obstacles);
    req.guard = false; // as the table
    let plan = pl.plan(&req)?;
    let scene = Scene {
        robot: planner.robot().clone(),
        obstacles: e.episode.obstacles.clone(),
        polygons: Vec::new(),
        target: Some(e.candidates[best]),
        start: Some(e.episode.start),
        plans: vec![PlanLayer::new(
            format!("roll-out to the critic's choice ({} steps)", plan.steps),
            plan.footsteps.iter().map(|f| (f.foot, f.pose)).collect(),
        )],
        extra_targets: e
            .candidates
            .iter()
            .zip(&e.forecast)
            .zip(&e.steps)
            .map(|((c, f), s)| {
                (
                    c.0,
                    c.1,
                    format!(
                        "forecast {f:.1}, roll-out {}",
                        s.map_or("failed".into(), |x| x.to_string())
                    ),
                )
            })
            .collect(),
    };
    let opts = RenderOptions {
        title: Some(format!(
            "Table II, situation {} (r = {r} m): candidates",
            sit.name()
        )),
        ..RenderOptions::default()
    };
    footstepnet::error::write_atomic(
        path,
        footstepnet::render::svg::render_svg(&scene, &opts).as_bytes(),
    )?;
    Ok(())
}

fn table1_markdown(
    cols: &[table1::Table1Column],
    episodes: usize,
    seed: &str,
    limit: &str,
    wall: f64,
) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "Table I — {episodes} episodes per situation, seed {seed}, ARA* time limit {limit}, wall time {wall:.0} s\n");
    let heads: Vec<String> = cols
        .iter()
        .map(|c| format!("{} {}", c.situation.name(), c.set))
        .collect();
    let _ = writeln!(s, "| | {} |", heads.join(" | "));
    let _ = writeln!(s, "|---|{}", "---|".repeat(cols.len()));
    let row = |name: &str, f: &dyn Fn(&table1::Table1Column) -> String| {
        let cells: Vec<String> = cols.iter().map(f).collect();
        format!("| {name} | {} |\n", cells.join(" | "))
    };
    s.push_str(&row("Obstacle size [m]", &|c| fmt(c.obstacle_radius, 2)));
    s.push_str(&row("ARA* mean (SD) steps", &|c| {
        format!("{} ({})", fmt(c.ara_mean_steps, 1), fmt(c.ara_sd_steps, 1))
    }));
    s.push_str(&row("FootstepNet mean (SD) steps", &|c| {
        format!(
            "{} ({})",
            fmt(c.footstepnet_mean_steps, 1),
            fmt(c.footstepnet_sd_steps, 1)
        )
    }));
    s.push_str(&row("FootstepNet equal or better [%]", &|c| {
        fmt(c.equal_or_better_pct, 1)
    }));
    s.push_str(&row("FootstepNet fewer steps [%]", &|c| {
        fmt(c.fewer_steps_pct, 2)
    }));
    s.push_str(&row(
        "FootstepNet, 16 roll-outs + guard: mean steps / equal or better [%] / fewer steps [%]",
        &|c| {
            format!(
                "{} / {} / {}",
                fmt(c.best_of_16_mean_steps, 1),
                fmt(c.best_of_16_equal_or_better_pct, 1),
                fmt(c.best_of_16_fewer_steps_pct, 2)
            )
        },
    ));
    s.push_str(&row(
        "Better ARA* of each episode (A or B): mean steps / FootstepNet fewer steps [%]",
        &|c| {
            format!(
                "{} / {}",
                fmt(c.better_ara_mean_steps, 1),
                fmt(c.better_ara_fewer_steps_pct, 2)
            )
        },
    ));
    s.push_str(&row("ARA* failures / FootstepNet failures", &|c| {
        format!("{} / {}", c.ara_failures, c.footstepnet_failures)
    }));
    s.push_str(&row("ARA* mean wall time [s]", &|c| {
        fmt(c.ara_mean_time_s, 2)
    }));
    s.push_str(&row("ARA* mean CPU time [s] (episodes)", &|c| {
        c.ara_mean_cpu_s.map_or_else(
            || "—".to_string(),
            |t| format!("{} ({})", fmt(t, 2), c.ara_cpu_episodes),
        )
    }));
    s.push_str(&row("FootstepNet mean time [ms]", &|c| {
        fmt(c.footstepnet_mean_time_ms, 2)
    }));
    s.push_str(
        "\nMeans, SDs and \"fewer steps\" are over the episodes both planners solved \
         (\"–\": no such episode); \"equal or better\" counts every episode, a failure of \
         ARA* alone counting for FootstepNet and one of FootstepNet alone against it. \
         \"Better ARA*\" takes, episode by episode, the fewer steps of sets A and B. Times \
         are per plan.\n",
    );
    s
}

fn table2_markdown(cols: &[table2::Table2Column], episodes: usize, seed: u64, wall: f64) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Table II — {episodes} episodes per column, seed {seed}, wall time {wall:.0} s\n"
    );
    let heads: Vec<String> = cols
        .iter()
        .map(|c| format!("{} {:.2}", c.situation.name(), c.obstacle_radius))
        .collect();
    let _ = writeln!(s, "| | {} |", heads.join(" | "));
    let _ = writeln!(s, "|---|{}", "---|".repeat(cols.len()));
    let row = |name: &str, f: &dyn Fn(&table2::Table2Column) -> String| {
        let cells: Vec<String> = cols.iter().map(f).collect();
        format!("| {name} | {} |\n", cells.join(" | "))
    };
    s.push_str(&row("Mean estimation relative error [%]", &|c| {
        fmt(c.mean_relative_error_pct, 2)
    }));
    s.push_str(&row("Best case mean (SD) steps", &|c| {
        format!(
            "{} ({})",
            fmt(c.best_mean_steps, 1),
            fmt(c.best_sd_steps, 1)
        )
    }));
    s.push_str(&row("Worst case mean (SD) steps", &|c| {
        format!(
            "{} ({})",
            fmt(c.worst_mean_steps, 1),
            fmt(c.worst_sd_steps, 1)
        )
    }));
    s.push_str(&row("Critic-based erroneous-choice ratio [%]", &|c| {
        fmt(c.erroneous_choice_pct, 2)
    }));
    s.push_str(&row("Extra steps for erroneous choice [%]", &|c| {
        fmt(c.extra_steps_pct, 2)
    }));
    s.push_str(&row("Improvement best vs worst [%]", &|c| {
        fmt(c.improvement_pct, 2)
    }));
    s.push_str(&row("Episodes counted (excluded)", &|c| {
        format!("{} ({})", c.episodes, c.excluded_episodes)
    }));
    s
}

/// "seed S", and the distance range when one was given.
fn seed_label(seed: u64, spread: &Spread) -> String {
    match spread.label() {
        Some(d) => format!(
            "{seed}, generated situations drawn {} m apart",
            d.replace(',', "–")
        ),
        None => seed.to_string(),
    }
}

/// That `--distance` applies to every situation listed.
fn check_spread(spread: &Spread, kinds: &[SceneKind]) -> Result<()> {
    spread.check_for(kinds).map_err(|e| {
        anyhow::anyhow!(
            "--distance: {}: list only those in --situations",
            e.detail()
        )
    })
}

/// `--situations A,B,...`: each known kind once, in the order given (a repeat is an
/// error, not a second run of the same episodes).
fn parse_situations(list: &str) -> Result<Vec<SceneKind>> {
    let mut kinds: Vec<SceneKind> = Vec::new();
    for name in list.split(',') {
        let k =
            SceneKind::parse(name).map_err(|e| anyhow::anyhow!("--situations: {}", e.detail()))?;
        if kinds.contains(&k) {
            anyhow::bail!("--situations: {} is listed twice", name.trim());
        }
        kinds.push(k);
    }
    Ok(kinds)
}
