//! Table II: FootstepNet forecast against roll-out. For each random start, a set of
//! near-equivalent candidate targets is forecast by the critic and rolled out by the actor.
//!
//! Candidate sets (our choice; the paper shows them only in a figure):
//! * **NO** — the right foot at the origin facing +x, +y, −x, −y (4 candidates);
//! * **AO** — the goal zone's corners `(1.0, ±0.25)` with headings ±30° (4 candidates,
//!   one target foot drawn per episode);
//! * **FO** — four kick positions around the ball at `(0.3, 0)`: the right foot 0.3 m from
//!   its centre, facing it, from the −x, −y, +x and +y sides (the first is FO's target).
//!
//! Metrics, over episodes whose four roll-outs all reach their target validly:
//! mean estimation relative error `|forecast − steps| / steps` (all candidates), best and
//! worst candidate's steps, the share of episodes where the critic's choice takes more
//! steps than the best candidate, the extra steps this costs (relative to the best), and
//! the improvement of the best over the worst candidate.

use super::{episode_rng, mean_sd, sample_episode, Episode, ProgressFn, Situation};
use crate::geom::{Foot, Pose2, Real};
use crate::planner::{PlanRequest, Planner};
use crate::robot::RobotConfig;
use rayon::prelude::*;
use serde::Serialize;
use std::f64::consts::PI;

/// One column of Table II.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table2Column {
    /// NO, AO or FO.
    pub situation: Situation,
    /// Obstacle radius, m (0 for NO).
    pub obstacle_radius: Real,
    /// Episodes counted.
    pub episodes: usize,
    /// Episodes left out because a roll-out failed.
    pub excluded_episodes: usize,
    /// Mean |forecast − roll-out| / roll-out, %.
    pub mean_relative_error_pct: Real,
    /// Mean steps of the best candidate.
    pub best_mean_steps: Real,
    /// Its SD.
    pub best_sd_steps: Real,
    /// Mean steps of the worst candidate.
    pub worst_mean_steps: Real,
    /// Its SD.
    pub worst_sd_steps: Real,
    /// Episodes where the critic chose a candidate with more steps than the best, %.
    pub erroneous_choice_pct: Real,
    /// Extra steps of the critic's choices relative to the best choices, %.
    pub extra_steps_pct: Real,
    /// (worst − best) / worst, %.
    pub improvement_pct: Real,
}

/// The candidate targets of an episode.
#[must_use]
pub fn candidates(situation: Situation, episode: &Episode) -> Vec<(Foot, Pose2)> {
    match situation {
        Situation::No => (0..4)
            .map(|k| {
                (
                    Foot::Right,
                    Pose2::new(0.0, 0.0, crate::geom::wrap_angle(f64::from(k) * PI / 2.0)),
                )
            })
            .collect(),
        Situation::Ao => {
            let f = episode.target.0;
            let mut v = Vec::with_capacity(4);
            for y in [-0.25, 0.25] {
                for h in [-PI / 6.0, PI / 6.0] {
                    v.push((f, Pose2::new(1.0, y, h)));
                }
            }
            v
        }
        Situation::Fo => {
            let ball = crate::geom::Vec2::new(0.3, 0.0);
            (0..4)
                .map(|k| {
                    let phi = f64::from(k) * PI / 2.0;
                    let (s, c) = phi.sin_cos();
                    (
                        Foot::Right,
                        Pose2::new(
                            ball.x - 0.3 * c,
                            ball.y - 0.3 * s,
                            crate::geom::wrap_angle(phi),
                        ),
                    )
                })
                .collect()
        }
    }
}

/// The outcome of one episode: per candidate, roll-out steps (None: failed) and forecast.
#[derive(Debug, Clone, PartialEq)]
pub struct Table2Episode {
    /// The episode.
    pub episode: Episode,
    /// Candidates.
    pub candidates: Vec<(Foot, Pose2)>,
    /// Roll-out steps per candidate (None: not reached or invalid).
    pub steps: Vec<Option<usize>>,
    /// Forecast steps per candidate.
    pub forecast: Vec<Real>,
}

/// Runs one Table II column.
pub fn run_column(
    planner: &Planner,
    situation: Situation,
    radius: Real,
    episodes: usize,
    seed: u64,
    progress: ProgressFn<'_>,
) -> (Table2Column, Vec<Table2Episode>) {
    let robot: RobotConfig = planner.robot().clone();
    let outcomes: Vec<Table2Episode> = (0..episodes as u64)
        .into_par_iter()
        .map_init(
            || planner.clone(),
            |pl, i| {
                let ep = sample_episode(situation, radius, &robot, &mut episode_rng(seed, i));
                let cands = candidates(situation, &ep);
                let mut steps = Vec::with_capacity(cands.len());
                let mut forecast = Vec::with_capacity(cands.len());
                for &c in &cands {
                    let mut req = PlanRequest::new(ep.start, c);
                    req.obstacles.clone_from(&ep.obstacles);
                    req.guard = false; // the forecast estimates the plain roll-out
                    let ok = pl.plan(&req).ok().filter(|p| p.valid).map(|p| p.steps);
                    steps.push(ok);
                    forecast.push(pl.forecast(ep.start, c, &ep.obstacles).steps);
                }
                progress();
                Table2Episode {
                    episode: ep,
                    candidates: cands,
                    steps,
                    forecast,
                }
            },
        )
        .collect();
    (summarize(situation, radius, &outcomes), outcomes)
}

/// Aggregates episodes into a column.
#[must_use]
pub fn summarize(situation: Situation, radius: Real, outcomes: &[Table2Episode]) -> Table2Column {
    let mut rel = Vec::new();
    let mut best = Vec::new();
    let mut worst = Vec::new();
    let mut chosen_total = 0usize;
    let mut best_total = 0usize;
    let mut wrong = 0usize;
    let mut excluded = 0usize;
    for o in outcomes {
        let Some(steps): Option<Vec<usize>> = o.steps.iter().copied().collect() else {
            excluded += 1;
            continue;
        };
        for (s, f) in steps.iter().zip(&o.forecast) {
            let s = (*s).max(1) as Real;
            rel.push((f - s).abs() / s);
        }
        let b = *steps.iter().min().unwrap_or(&0);
        let w = *steps.iter().max().unwrap_or(&0);
        let choice = o
            .forecast
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .map_or(0, |(i, _)| i);
        if steps[choice] > b {
            wrong += 1;
        }
        chosen_total += steps[choice];
        best_total += b;
        best.push(b);
        worst.push(w);
    }
    let n = best.len();
    let (bm, bs) = mean_sd(&best);
    let (wm, ws) = mean_sd(&worst);
    let pct = |x: Real| 100.0 * x;
    Table2Column {
        situation,
        obstacle_radius: radius,
        episodes: n,
        excluded_episodes: excluded,
        mean_relative_error_pct: pct(rel.iter().sum::<Real>() / rel.len().max(1) as Real),
        best_mean_steps: bm,
        best_sd_steps: bs,
        worst_mean_steps: wm,
        worst_sd_steps: ws,
        erroneous_choice_pct: pct(wrong as Real / n.max(1) as Real),
        extra_steps_pct: pct(
            (chosen_total as Real - best_total as Real) / (best_total.max(1)) as Real
        ),
        improvement_pct: pct((wm - bm) / wm),
    }
}

/// The paper's Table II columns: NO, then AO and FO with 0.10, 0.15, 0.20, 0.25 m.
#[must_use]
pub fn paper_columns() -> Vec<(Situation, Real)> {
    let mut v = vec![(Situation::No, 0.0)];
    for s in [Situation::Ao, Situation::Fo] {
        for r in [0.10, 0.15, 0.20, 0.25] {
            v.push((s, r));
        }
    }
    v
}

/// The paper's numbers, column by column (Table II).
pub const PAPER: [[Real; 8]; 9] = [
    // rel. error, best mean, best SD, worst mean, worst SD, erroneous %, extra %, improvement %
    [6.02, 20.7, 7.4, 30.4, 7.7, 4.64, 0.58, 46.36],
    [4.13, 26.4, 4.2, 29.6, 4.4, 5.24, 0.46, 12.00],
    [4.55, 26.8, 4.1, 30.0, 4.2, 6.68, 0.64, 12.20],
    [5.10, 27.3, 4.1, 30.7, 4.2, 9.65, 0.88, 12.48],
    [5.95, 27.9, 4.2, 31.6, 4.5, 13.26, 1.31, 13.13],
    [4.97, 21.4, 7.4, 30.3, 7.6, 0.37, 0.05, 41.67],
    [5.11, 21.5, 7.3, 30.5, 7.5, 0.59, 0.07, 42.29],
    [5.67, 21.4, 7.4, 30.9, 7.8, 0.74, 0.10, 43.90],
    [5.93, 21.6, 7.4, 31.3, 7.9, 0.76, 0.11, 44.87],
];
