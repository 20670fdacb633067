//! Table I: FootstepNet against the ARA* footstep planner with sets A′ and B′ on the
//! situations NO, AO (r = 0.15 m) and FO (r = 0.25 m).
//!
//! For each episode FootstepNet rolls out its actor (up to 200 steps) and ARA* plans with
//! each set under the time limit, keeping the best plan found. Steps are counted until the
//! target foot is placed. Means and "fewer steps" are over episodes where both planners
//! succeeded; "equal or better" counts every episode, a failure of ARA* alone counting for
//! FootstepNet and a failure of FootstepNet alone against it.
//!
//! Issue 9 adds the generated situations WALL, CLUTTER, POLY and BORDER
//! ([`super::scenes`], [`run_situation`]): there the FootstepNet column is our planner
//! ([`super::compare::ours`]) and ARA* plans on the whole scene (circles and polygons,
//! [`crate::search::lattice::plan_ara_scene`]). The paper's NO, AO and FO columns are
//! computed as before (single roll-out; 16 roll-outs + guard beside it).

use super::scenes::{generate_spread, SceneKind, Spread};
use super::{mean_sd, ProgressFn};
use crate::geom::{Circle, Pose2, Real};
use crate::planner::{PlanRequest, Planner};
use crate::robot::RobotConfig;
use crate::scene::Scene;
use crate::search::ara::Clock;
use crate::search::lattice::{plan_ara_scene, AraPlannerConfig, FootstepSet};
use crate::{Error, Result};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Duration;

/// One ARA* attempt.
#[derive(Debug, Clone, PartialEq)]
pub struct AraOutcome {
    /// Steps of the best plan (None: no plan in time).
    pub steps: Option<usize>,
    /// Wall time of the call, s.
    pub time_s: Real,
    /// The call's CPU time (what a `--ara-clock cpu` limit counts), s; `None` with the wall
    /// clock, and in cache lines written before this field existed.
    pub cpu_s: Option<Real>,
    /// ε bound of the returned plan.
    pub eps_bound: Option<Real>,
    /// The plan's footsteps.
    pub footsteps: Vec<(crate::geom::Foot, crate::geom::Pose2)>,
}

/// One episode of Table I.
#[derive(Debug, Clone, PartialEq)]
pub struct Table1Episode {
    /// The situation.
    pub situation: SceneKind,
    /// The problem.
    pub episode: Scene,
    /// FootstepNet's steps (None: not reached or invalid): the paper's single roll-out in
    /// NO, AO, FO; our planner ([`super::compare::ours`]) in the generated situations.
    pub footstepnet: Option<usize>,
    /// FootstepNet's wall time, s.
    pub footstepnet_time_s: Real,
    /// FootstepNet's footsteps.
    pub footstepnet_plan: Vec<(crate::geom::Foot, crate::geom::Pose2)>,
    /// Our planner: 16 roll-outs (the shortest valid kept) and the collision guard.
    pub footstepnet16: Option<usize>,
    /// ARA* with set A′.
    pub ara_a: AraOutcome,
    /// ARA* with set B′.
    pub ara_b: AraOutcome,
}

/// One column of Table I.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table1Column {
    /// NO, AO, FO (the paper's), WALL, CLUTTER, POLY or BORDER.
    pub situation: SceneKind,
    /// Obstacle radius, m.
    pub obstacle_radius: Real,
    /// "A" or "B".
    pub set: String,
    /// Episodes run.
    pub episodes: usize,
    /// ARA* mean steps (episodes where both succeeded).
    pub ara_mean_steps: Real,
    /// Its SD.
    pub ara_sd_steps: Real,
    /// FootstepNet mean steps (same episodes).
    pub footstepnet_mean_steps: Real,
    /// Its SD.
    pub footstepnet_sd_steps: Real,
    /// Episodes where FootstepNet takes at most as many steps, %.
    pub equal_or_better_pct: Real,
    /// (ARA* mean − FootstepNet mean) / ARA* mean, %.
    pub fewer_steps_pct: Real,
    /// Episodes ARA* found no plan in time.
    pub ara_failures: usize,
    /// Episodes FootstepNet did not reach validly.
    pub footstepnet_failures: usize,
    /// Mean ARA* wall time per episode, s.
    pub ara_mean_time_s: Real,
    /// Mean ARA* CPU time per episode, s, over the episodes whose CPU time is known
    /// ([`AraOutcome::cpu_s`]); `None` if none is.
    pub ara_mean_cpu_s: Option<Real>,
    /// Episodes in `ara_mean_cpu_s`.
    pub ara_cpu_episodes: usize,
    /// Mean FootstepNet wall time per episode, ms.
    pub footstepnet_mean_time_ms: Real,
    /// FootstepNet with 16 roll-outs: mean steps over the episodes where it and ARA*
    /// succeeded.
    pub best_of_16_mean_steps: Real,
    /// ... equal or better than ARA*, %.
    pub best_of_16_equal_or_better_pct: Real,
    /// ... fewer steps than ARA*, %.
    pub best_of_16_fewer_steps_pct: Real,
    /// FootstepNet against the better ARA* of each episode (the shorter plan of sets A
    /// and B, or the one that planned), over the episodes where FootstepNet and at least
    /// one set planned: (its mean − FootstepNet's) / its mean, %. The same in both of a
    /// situation's columns (issue 9's target compares with it).
    pub better_ara_fewer_steps_pct: Real,
    /// That better ARA*'s mean steps over those episodes.
    pub better_ara_mean_steps: Real,
}

/// The paper's situations and radii for Table I.
pub const COLUMNS: [(SceneKind, Real); 3] = [
    (SceneKind::No, 0.0),
    (SceneKind::Ao, 0.15),
    (SceneKind::Fo, 0.25),
];

/// The generated situations of issue 9 (their obstacles are their own: radius column 0).
pub const GENERATED: [SceneKind; 4] = [
    SceneKind::Wall,
    SceneKind::Clutter,
    SceneKind::Poly,
    SceneKind::Border,
];

/// The paper's Table I: per (situation, set): ARA* mean, SD, FootstepNet mean, SD,
/// equal-or-better %, fewer-steps %.
pub const PAPER: [[Real; 6]; 6] = [
    [28.1, 7.7, 23.7, 6.8, 100.0, 15.91],
    [27.9, 8.1, 23.7, 6.8, 99.6, 14.93],
    [33.8, 4.6, 29.8, 4.1, 97.6, 12.30],
    [33.4, 5.1, 29.8, 4.1, 97.2, 11.0],
    [27.8, 8.2, 24.1, 7.8, 99.0, 14.97],
    [27.9, 8.5, 24.1, 7.8, 99.0, 14.79],
];

/// ARA* lands exactly on its goal; where the target foot cuts the obstacle (FO with a
/// 0.25 m ball), its goal is the target moved straight back in 1 mm steps until clear,
/// staying within the distance tolerance (as FootstepNet must stop short too).
#[must_use]
pub fn ara_goal(target: Pose2, obstacles: &[Circle], robot: &RobotConfig) -> Option<Pose2> {
    crate::search::lattice::ara_goal(robot, target, obstacles, &[]).map(|(p, _)| p)
}

/// ARA*'s time limit per plan and the clock it counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AraBudget {
    /// The limit (the paper: 10 s).
    pub time: Duration,
    /// Wall clock (the paper's protocol), or the thread's CPU time: the same search
    /// whatever else the machine runs, for a fair comparison on a shared machine.
    pub clock: Clock,
}

fn ara(ep: &Scene, robot: &RobotConfig, set: FootstepSet, limit: AraBudget) -> AraOutcome {
    let mut cfg = AraPlannerConfig {
        set,
        ..AraPlannerConfig::default()
    };
    cfg.ara.time_limit = Some(limit.time);
    cfg.ara.clock = limit.clock;
    let cpu = limit.clock == Clock::ThreadCpu;
    let failed = AraOutcome {
        steps: None,
        time_s: limit.time.as_secs_f64(),
        cpu_s: cpu.then_some(limit.time.as_secs_f64()),
        eps_bound: None,
        footsteps: Vec::new(),
    };
    let Some(goal) = super::reference::goal_pose(robot, ep) else {
        return failed;
    };
    let mut scene = ep.clone();
    scene.target.1 = goal;
    match plan_ara_scene(&scene, robot, &cfg) {
        Ok(Some(p)) => AraOutcome {
            steps: Some(p.steps()),
            time_s: p.elapsed.as_secs_f64(),
            cpu_s: cpu.then_some(p.clock_elapsed.as_secs_f64()),
            eps_bound: p.eps_bound,
            footsteps: p.footsteps,
        },
        _ => failed,
    }
}

/// The scene of episode `i` of a situation: one of the paper's (NO, AO, FO with obstacle
/// radius `radius`, [`super::sample_episode`]) or a generated kind drawn with `spread`
/// ([`generate_spread`]; `radius` unused).
///
/// # Errors
/// [`Error::InvalidInput`] for a spread the kind does not take ([`generate_spread`]).
pub fn episode_scene(
    situation: SceneKind,
    radius: Real,
    robot: &RobotConfig,
    seed: u64,
    i: u64,
    spread: &Spread,
) -> Result<Scene> {
    match situation.paper() {
        Some((paper, _)) if spread.distance.is_none() => {
            let e = super::sample_episode(paper, radius, robot, &mut super::episode_rng(seed, i));
            let mut s = Scene::new(e.start, e.target);
            s.circles = e.obstacles;
            Ok(s)
        }
        _ => generate_spread(situation, robot, seed, i, spread),
    }
}

/// Version of the ARA* results an [`AraCache`] holds; lines written by another version are
/// not used. Bump it when the ARA* search, its footstep sets or [`ara_goal`] change.
pub const ARA_CACHE_VERSION: u32 = 1;

/// The ARA* cache's file name in a Table I output folder (`experiment table1 --out`).
pub const ARA_CACHE_FILE: &str = "ara_cache.jsonl";

/// Episodes whose ARA* footsteps the cache keeps (the figures draw episodes `0..3`); the
/// others keep steps, time and ε only, so that a 7 000-episode run stays a few MB.
const CACHED_FOOTSTEPS: u64 = 3;

/// One ARA* attempt as cached.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct CachedAra {
    steps: Option<usize>,
    time_s: Real,
    /// Added after the paper-protocol run had begun: absent (read as `None`) in its first
    /// lines, so the cache version did not change.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    cpu_s: Option<Real>,
    eps_bound: Option<Real>,
    footsteps: Vec<(crate::geom::Foot, Pose2)>,
}

impl CachedAra {
    fn new(o: &AraOutcome, keep_footsteps: bool) -> Self {
        Self {
            steps: o.steps,
            time_s: o.time_s,
            cpu_s: o.cpu_s,
            eps_bound: o.eps_bound,
            footsteps: if keep_footsteps {
                o.footsteps.clone()
            } else {
                Vec::new()
            },
        }
    }

    fn outcome(self) -> AraOutcome {
        AraOutcome {
            steps: self.steps,
            time_s: self.time_s,
            cpu_s: self.cpu_s,
            eps_bound: self.eps_bound,
            footsteps: self.footsteps,
        }
    }
}

/// One line of an ARA* cache file: everything ARA*'s result depends on, and the result.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct CacheLine {
    version: u32,
    situation: SceneKind,
    radius: Real,
    seed: u64,
    episode: u64,
    time_limit_s: Real,
    clock: String,
    /// The robot's JSON.
    robot: String,
    /// The scene's JSON ([`Scene::to_json`]): a changed generator is not read.
    scene: String,
    a: CachedAra,
    b: CachedAra,
}

impl CacheLine {
    fn key(&self) -> String {
        format!(
            "{}|{}|{:?}|{}|{}|{:?}|{}|{}|{}",
            self.version,
            self.situation.name(),
            self.radius,
            self.seed,
            self.episode,
            self.time_limit_s,
            self.clock,
            self.robot,
            self.scene
        )
    }
}

/// What a Table I run does in each situation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Table1Settings {
    /// Episodes `0..episodes` per situation.
    pub episodes: usize,
    /// Seed of the episodes.
    pub seed: u64,
    /// ARA*'s time limit per plan.
    pub ara_limit: AraBudget,
    /// How far apart the generated situations draw start and target
    /// ([`Spread::DEFAULT`]: each kind's own).
    pub spread: Spread,
}

/// One ARA* job: an episode of a situation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AraJob {
    /// The situation.
    pub situation: SceneKind,
    /// Its obstacle radius (the paper's situations; 0 for generated ones).
    pub radius: Real,
    /// The episode index.
    pub episode: u64,
}

/// ARA*'s results (sets A′ and B′) per episode, kept across runs: Table I at the paper's
/// protocol spends 2 × 10 s of ARA* per episode (about 39 h of one core for 1 000 episodes
/// of seven situations), so a run that is stopped keeps what it computed and the next run
/// with the same settings goes on from there. The file (JSON lines, one per episode) is
/// appended to as each result arrives; a line cut short by a kill is skipped (and its
/// episode recomputed) when the file is next opened. The file is locked while a run uses
/// it. FootstepNet is not cached: it takes
/// milliseconds, and each run measures the current planner.
#[derive(Debug, Default)]
pub struct AraCache {
    entries: Mutex<HashMap<String, (AraOutcome, AraOutcome)>>,
    file: Option<(PathBuf, Mutex<std::fs::File>)>,
}

impl AraCache {
    /// A cache kept in memory only.
    #[must_use]
    pub fn in_memory() -> Self {
        Self::default()
    }

    /// Opens (or creates) the cache file at `path` and locks it: a second run on the same
    /// folder is an error until the first one ends. Lines that cannot be read (a line cut
    /// short when a run was killed) are skipped, and their episodes recomputed; a cut
    /// last line is ended with a newline first, so what is appended next starts a line of
    /// its own. Nothing is rewritten: what a killed run saved stays. Returns the cache and
    /// the number of lines skipped.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] when another run holds the file; [`Error::Io`] opening,
    /// reading or appending to it.
    pub fn open(path: &Path) -> Result<(Self, usize)> {
        use std::io::Read;
        let mut file = std::fs::OpenOptions::new()
            .create(true)
            .read(true)
            .append(true)
            .open(path)
            .map_err(|e| Error::io(path, e))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                return Err(Error::InvalidInput(format!(
                    "{}: another `experiment table1` run is using this ARA* cache; wait for it to end or use another --out",
                    path.display()
                )))
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(Error::io(path, e)),
        }
        let mut text = String::new();
        file.read_to_string(&mut text)
            .map_err(|e| Error::io(path, e))?;
        let mut entries = HashMap::new();
        let mut skipped = 0usize;
        for line in text.lines().filter(|l| !l.trim().is_empty()) {
            match serde_json::from_str::<CacheLine>(line) {
                Ok(l) => {
                    let key = l.key();
                    entries.insert(key, (l.a.outcome(), l.b.outcome()));
                }
                Err(_) => skipped += 1,
            }
        }
        if !text.is_empty() && !text.ends_with('\n') {
            file.write_all(b"\n")
                .and_then(|()| file.flush())
                .map_err(|e| Error::io(path, e))?;
        }
        Ok((
            Self {
                entries: Mutex::new(entries),
                file: Some((path.to_path_buf(), Mutex::new(file))),
            },
            skipped,
        ))
    }

    /// Episodes held.
    #[must_use]
    pub fn len(&self) -> usize {
        self.entries.lock().map_or(0, |e| e.len())
    }

    /// Whether it holds none.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn get(&self, key: &str) -> Option<(AraOutcome, AraOutcome)> {
        self.entries.lock().ok()?.get(key).cloned()
    }

    fn put(&self, line: &CacheLine) -> Result<()> {
        if let Some((path, file)) = &self.file {
            let mut text = serde_json::to_string(line)
                .map_err(|e| Error::InvalidInput(format!("ARA* cache line: {e}")))?;
            text.push('\n');
            let mut f = file
                .lock()
                .map_err(|_| Error::InvalidInput("ARA* cache: a writer panicked".into()))?;
            f.write_all(text.as_bytes())
                .and_then(|()| f.flush())
                .map_err(|e| Error::io(path, e))?;
        }
        let outcomes = (line.a.clone().outcome(), line.b.clone().outcome());
        if let Ok(mut e) = self.entries.lock() {
            e.insert(line.key(), outcomes);
        }
        Ok(())
    }
}

fn clock_name(c: Clock) -> &'static str {
    match c {
        Clock::Wall => "wall",
        Clock::ThreadCpu => "cpu",
    }
}

/// What ARA*'s result for one episode depends on.
struct AraQuery {
    line: CacheLine,
    scene: Scene,
}

impl AraQuery {
    fn new(
        robot: &RobotConfig,
        robot_json: &str,
        job: AraJob,
        run: &Table1Settings,
    ) -> Result<Self> {
        let (seed, limit) = (run.seed, run.ara_limit);
        let scene = episode_scene(
            job.situation,
            job.radius,
            robot,
            seed,
            job.episode,
            &run.spread,
        )?;
        let empty = CachedAra {
            steps: None,
            time_s: 0.0,
            cpu_s: None,
            eps_bound: None,
            footsteps: Vec::new(),
        };
        let line = CacheLine {
            version: ARA_CACHE_VERSION,
            situation: job.situation,
            radius: job.radius,
            seed,
            episode: job.episode,
            time_limit_s: limit.time.as_secs_f64(),
            clock: clock_name(limit.clock).into(),
            robot: robot_json.into(),
            scene: scene.to_json(),
            a: empty.clone(),
            b: empty,
        };
        Ok(Self { line, scene })
    }

    /// The cached outcomes, or ARA* run now (and cached).
    fn outcomes(
        mut self,
        robot: &RobotConfig,
        limit: AraBudget,
        cache: &AraCache,
    ) -> Result<(AraOutcome, AraOutcome)> {
        if let Some(o) = cache.get(&self.line.key()) {
            return Ok(o);
        }
        let a = ara(&self.scene, robot, FootstepSet::A, limit);
        let b = ara(&self.scene, robot, FootstepSet::B, limit);
        let keep = self.line.episode < CACHED_FOOTSTEPS;
        self.line.a = CachedAra::new(&a, keep);
        self.line.b = CachedAra::new(&b, keep);
        cache.put(&self.line)?;
        Ok((a, b))
    }
}

fn robot_json(robot: &RobotConfig) -> Result<String> {
    serde_json::to_string(robot).map_err(|e| Error::InvalidInput(format!("robot: {e}")))
}

/// The jobs `cache` does not hold among episodes `0..episodes` of each `(situation,
/// radius)`, episode-major (episode 0 of every situation, then episode 1, ...): a run
/// stopped part-way leaves the same number of episodes done in every situation.
///
/// # Errors
/// The robot cannot be written as JSON (not for a validated robot).
pub fn missing_ara(
    robot: &RobotConfig,
    situations: &[(SceneKind, Real)],
    run: &Table1Settings,
    cache: &AraCache,
) -> Result<Vec<AraJob>> {
    let rj = robot_json(robot)?;
    let mut jobs = Vec::new();
    for episode in 0..run.episodes as u64 {
        for &(situation, radius) in situations {
            let job = AraJob {
                situation,
                radius,
                episode,
            };
            let q = AraQuery::new(robot, &rj, job, run)?;
            if cache.get(&q.line.key()).is_none() {
                jobs.push(job);
            }
        }
    }
    Ok(jobs)
}

/// Runs ARA* (sets A′ and B′) for `jobs` in parallel, in their order, adding each result
/// to `cache` as it completes; `progress` is called once per job.
///
/// # Errors
/// [`Error::Io`] appending to the cache file.
pub fn fill_ara_cache(
    robot: &RobotConfig,
    jobs: &[AraJob],
    run: &Table1Settings,
    cache: &AraCache,
    progress: ProgressFn<'_>,
) -> Result<()> {
    let rj = robot_json(robot)?;
    for_each_in_order(jobs, |&job| {
        AraQuery::new(robot, &rj, job, run)?.outcomes(robot, run.ara_limit, cache)?;
        progress();
        Ok(())
    })
}

/// Runs `f` on every item on rayon's threads, each thread taking the next item not yet
/// started, so items start in their order (a `par_iter` splits the range in halves: a run
/// stopped part-way would leave episodes `0..k` and `n/2..n/2 + k` done, not `0..2k`).
/// Stops taking items after the first error, which it returns.
fn for_each_in_order<T: Sync>(items: &[T], f: impl Fn(&T) -> Result<()> + Sync) -> Result<()> {
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering::Relaxed};
    let next = AtomicUsize::new(0);
    let failed = AtomicBool::new(false);
    let workers = rayon::current_num_threads().clamp(1, items.len().max(1));
    (0..workers).into_par_iter().try_for_each(|_| loop {
        if failed.load(Relaxed) {
            return Ok(());
        }
        let Some(item) = items.get(next.fetch_add(1, Relaxed)) else {
            return Ok(());
        };
        if let Err(e) = f(item) {
            failed.store(true, Relaxed);
            return Err(e);
        }
    })
}

/// Runs episodes `0..run.episodes` of a situation: FootstepNet now, ARA* from `cache` where it
/// holds the episode (else run now, and cached).
///
/// In the paper's situations (NO, AO, FO with obstacle radius `radius`) FootstepNet is the
/// paper's single roll-out, with our planner's 16 roll-outs and guard beside it. In a
/// generated situation ([`generate_spread`] with `seed`, scene `i`) it is our planner
/// ([`super::compare::ours`], every plan checked against every circle and polygon), and
/// ARA* plans on the whole scene; `footstepnet16` repeats our planner's result.
///
/// # Errors
/// [`Error::Io`] appending to the cache file.
pub fn run_situation(
    planner: &Planner,
    situation: SceneKind,
    radius: Real,
    run: &Table1Settings,
    cache: &AraCache,
    progress: ProgressFn<'_>,
) -> Result<Vec<Table1Episode>> {
    let robot = planner.robot().clone();
    let rj = robot_json(&robot)?;
    let ara_limit = run.ara_limit;
    (0..run.episodes as u64)
        .into_par_iter()
        .map_init(
            || planner.clone(),
            |pl, i| {
                let job = AraJob {
                    situation,
                    radius,
                    episode: i,
                };
                let q = AraQuery::new(&robot, &rj, job, run)?;
                let ep = q.scene.clone();
                let (footstepnet, footstepnet_time_s, footstepnet_plan, footstepnet16) =
                    if situation.paper().is_some() {
                        let mut req = PlanRequest::new(ep.start, ep.target);
                        req.obstacles.clone_from(&ep.circles);
                        req.guard = false; // the paper's plain roll-out
                        let t = std::time::Instant::now();
                        let plan = pl.plan(&req).ok();
                        let time_s = t.elapsed().as_secs_f64();
                        let steps = plan.as_ref().filter(|p| p.valid).map(|p| p.steps);
                        let footsteps = plan
                            .map(|p| p.footsteps.iter().map(|f| (f.foot, f.pose)).collect())
                            .unwrap_or_default();
                        req.rollouts = 16;
                        req.seed = i;
                        req.guard = true; // our planner: 16 roll-outs and the collision guard
                        let s16 = pl.plan(&req).ok().filter(|p| p.valid).map(|p| p.steps);
                        (steps, time_s, footsteps, s16)
                    } else {
                        let o = super::compare::ours(pl, &ep, i);
                        let s = o.steps();
                        (s, o.time_s, o.footsteps, s)
                    };
                let (ara_a, ara_b) = q.outcomes(&robot, ara_limit, cache)?;
                progress();
                Ok(Table1Episode {
                    situation,
                    episode: ep,
                    footstepnet,
                    footstepnet_time_s,
                    footstepnet_plan,
                    footstepnet16,
                    ara_a,
                    ara_b,
                })
            },
        )
        .collect()
}

/// The two columns (sets A and B) of one situation.
#[must_use]
pub fn summarize(situation: SceneKind, radius: Real, eps: &[Table1Episode]) -> [Table1Column; 2] {
    // (ARA* steps, FootstepNet steps) where both succeeded, equal-or-better count, and the
    // failure counts, for one FootstepNet variant against one ARA* set.
    let compare = |fsn: &dyn Fn(&Table1Episode) -> Option<usize>,
                   pick: &dyn Fn(&Table1Episode) -> &AraOutcome| {
        let (mut a, mut f, mut better, mut ara_fail, mut fsn_fail) =
            (Vec::new(), Vec::new(), 0usize, 0usize, 0usize);
        for e in eps {
            match (fsn(e), pick(e).steps) {
                (Some(x), Some(y)) => {
                    a.push(y);
                    f.push(x);
                    better += usize::from(x <= y);
                }
                (Some(_), None) => {
                    better += 1;
                    ara_fail += 1;
                }
                (None, Some(_)) => fsn_fail += 1,
                (None, None) => {
                    ara_fail += 1;
                    fsn_fail += 1;
                }
            }
        }
        (a, f, better, ara_fail, fsn_fail)
    };
    let n = eps.len().max(1) as Real;
    let (better_ara, better_fsn): (Vec<usize>, Vec<usize>) = eps
        .iter()
        .filter_map(|e| {
            Some((
                e.ara_a.steps.into_iter().chain(e.ara_b.steps).min()?,
                e.footstepnet?,
            ))
        })
        .unzip();
    let (bam, _) = mean_sd(&better_ara);
    let (bfm, _) = mean_sd(&better_fsn);
    let col = |set: &str, pick: &dyn Fn(&Table1Episode) -> &AraOutcome| {
        let (ara_steps, fsn_steps, better, ara_fail, fsn_fail) = compare(&|e| e.footstepnet, pick);
        let (a16, f16, better16, _, _) = compare(&|e| e.footstepnet16, pick);
        let time: Real = eps.iter().map(|e| pick(e).time_s).sum();
        let cpu: Vec<Real> = eps.iter().filter_map(|e| pick(e).cpu_s).collect();
        let (am, asd) = mean_sd(&ara_steps);
        let (fm, fsd) = mean_sd(&fsn_steps);
        let (am16, _) = mean_sd(&a16);
        let (fm16, _) = mean_sd(&f16);
        Table1Column {
            situation,
            obstacle_radius: radius,
            set: set.into(),
            episodes: eps.len(),
            ara_mean_steps: am,
            ara_sd_steps: asd,
            footstepnet_mean_steps: fm,
            footstepnet_sd_steps: fsd,
            equal_or_better_pct: 100.0 * better as Real / n,
            fewer_steps_pct: 100.0 * (am - fm) / am,
            ara_failures: ara_fail,
            footstepnet_failures: fsn_fail,
            ara_mean_time_s: time / n,
            ara_mean_cpu_s: (!cpu.is_empty()).then(|| cpu.iter().sum::<Real>() / cpu.len() as Real),
            ara_cpu_episodes: cpu.len(),
            footstepnet_mean_time_ms: 1000.0
                * eps.iter().map(|e| e.footstepnet_time_s).sum::<Real>()
                / n,
            best_of_16_mean_steps: fm16,
            best_of_16_equal_or_better_pct: 100.0 * better16 as Real / n,
            best_of_16_fewer_steps_pct: 100.0 * (am16 - fm16) / am16,
            better_ara_fewer_steps_pct: 100.0 * (bam - bfm) / bam,
            better_ara_mean_steps: bam,
        }
    };
    [col("A", &|e| &e.ara_a), col("B", &|e| &e.ara_b)]
}

/// The per-episode CSV header.
pub const CSV_HEADER: &str = "situation,obstacle_radius,episode,start_foot,start_x,start_y,start_theta,target_foot,target_x,target_y,target_theta,footstepnet_steps,footstepnet16_steps,ara_a_steps,ara_a_time_s,ara_a_eps,ara_b_steps,ara_b_time_s,ara_b_eps,ara_a_cpu_s,ara_b_cpu_s";

/// One CSV row of an episode.
#[must_use]
pub fn csv_row(i: usize, radius: Real, e: &Table1Episode) -> String {
    let o = |v: Option<usize>| v.map_or(String::new(), |x| x.to_string());
    let f = |v: Option<Real>| v.map_or(String::new(), |x| format!("{x:.2}"));
    let t3 = |v: Option<Real>| v.map_or(String::new(), |x| format!("{x:.3}"));
    let (s, t) = (e.episode.start, e.episode.target);
    format!(
        "{},{radius},{i},{},{:.4},{:.4},{:.4},{},{:.4},{:.4},{:.4},{},{},{},{:.3},{},{},{:.3},{},{},{}",
        e.situation.name(),
        s.0,
        s.1.x,
        s.1.y,
        s.1.theta,
        t.0,
        t.1.x,
        t.1.y,
        t.1.theta,
        o(e.footstepnet),
        o(e.footstepnet16),
        o(e.ara_a.steps),
        e.ara_a.time_s,
        f(e.ara_a.eps_bound),
        o(e.ara_b.steps),
        e.ara_b.time_s,
        f(e.ara_b.eps_bound),
        t3(e.ara_a.cpu_s),
        t3(e.ara_b.cpu_s),
    )
}

#[cfg(test)]
mod tests {
    #[test]
    fn items_start_in_their_order_and_an_error_stops_the_rest() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let started = Mutex::new(Vec::new());
        let items: Vec<usize> = (0..64).collect();
        pool.install(|| {
            for_each_in_order(&items, |&i| {
                started.lock().unwrap().push(i);
                std::thread::sleep(Duration::from_micros(200));
                Ok(())
            })
        })
        .unwrap();
        let started = started.into_inner().unwrap();
        let mut sorted = started.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, items, "every item once");
        // Two threads may record the two items in flight in either order; a split range
        // would start item 32 second.
        for (pos, &i) in started.iter().enumerate() {
            assert!(
                pos.abs_diff(i) < 2,
                "item {i} started at position {pos}: {started:?}"
            );
        }
        let done = Mutex::new(0usize);
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let r = one.install(|| {
            for_each_in_order(&items, |&i| {
                if i == 5 {
                    return Err(Error::InvalidInput("five".into()));
                }
                *done.lock().unwrap() += 1;
                Ok(())
            })
        });
        assert!(matches!(r, Err(Error::InvalidInput(m)) if m == "five"));
        assert_eq!(
            *done.lock().unwrap(),
            5,
            "items after the error are not started"
        );
    }

    use super::*;

    fn limit(ms: u64) -> AraBudget {
        AraBudget {
            time: Duration::from_millis(ms),
            clock: Clock::ThreadCpu,
        }
    }

    fn run(seed: u64, ara_limit: AraBudget) -> Table1Settings {
        Table1Settings {
            episodes: 2,
            seed,
            ara_limit,
            spread: Spread::DEFAULT,
        }
    }

    #[test]
    fn the_ara_cache_goes_on_after_a_kill_is_locked_and_keeps_settings_apart() {
        let robot = RobotConfig::default();
        let dir = crate::testutil::temp_dir("table1_cache");
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(ARA_CACHE_FILE);
        let sits = [(SceneKind::No, 0.0), (SceneKind::Wall, 0.0)];
        let (cache, skipped) = AraCache::open(&path).unwrap();
        assert_eq!((skipped, cache.len()), (0, 0));
        let jobs = missing_ara(&robot, &sits, &run(7, limit(40)), &cache).unwrap();
        // Episode-major: episode 0 of both situations first.
        let order: Vec<(SceneKind, u64)> = jobs.iter().map(|j| (j.situation, j.episode)).collect();
        assert_eq!(
            order,
            [
                (SceneKind::No, 0),
                (SceneKind::Wall, 0),
                (SceneKind::No, 1),
                (SceneKind::Wall, 1)
            ]
        );
        fill_ara_cache(&robot, &jobs[..3], &run(7, limit(40)), &cache, &|| {}).unwrap();
        // The cache key of episode 1 of WALL.
        let key = AraQuery::new(
            &robot,
            &robot_json(&robot).unwrap(),
            jobs[1],
            &run(7, limit(40)),
        )
        .unwrap()
        .line
        .key();
        let first = cache.get(&key);
        // The CPU clock's time is kept: what the limit counted, within the limit (plus the
        // last expansion's overshoot).
        let (a, b) = first.clone().unwrap();
        for o in [a, b] {
            let cpu = o.cpu_s.unwrap();
            assert!(cpu > 0.0 && cpu < 0.1, "{cpu}");
        }
        drop(cache);
        // A run killed while writing leaves a line cut short.
        let mut f = std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .unwrap();
        f.write_all(br#"{"version":1,"situation":"WA"#).unwrap();
        drop(f);
        let (cache, skipped) = AraCache::open(&path).unwrap();
        assert_eq!((skipped, cache.len()), (1, 3));
        // A second run on the same file is refused while this one holds it.
        let busy = AraCache::open(&path).unwrap_err().to_string();
        assert!(busy.contains("another `experiment table1` run"), "{busy}");
        let left = missing_ara(&robot, &sits, &run(7, limit(40)), &cache).unwrap();
        assert_eq!(left, [jobs[3]]);
        // What is appended after the cut line is read back (it starts a line of its own).
        fill_ara_cache(&robot, &left, &run(7, limit(40)), &cache, &|| {}).unwrap();
        drop(cache);
        let (cache, skipped) = AraCache::open(&path).unwrap();
        assert_eq!((skipped, cache.len()), (1, 4));
        // Reused outcomes are the ones computed (times included: nothing rerun).
        let again = cache.get(&key);
        assert_eq!(first, again);
        // Another seed, limit, clock or robot is not read from it.
        assert_eq!(
            missing_ara(&robot, &sits, &run(8, limit(40)), &cache)
                .unwrap()
                .len(),
            4
        );
        assert_eq!(
            missing_ara(&robot, &sits, &run(7, limit(41)), &cache)
                .unwrap()
                .len(),
            4
        );
        let wall = AraBudget {
            clock: Clock::Wall,
            ..limit(40)
        };
        assert_eq!(
            missing_ara(&robot, &sits, &run(7, wall), &cache)
                .unwrap()
                .len(),
            4
        );
        let other = RobotConfig {
            max_forward: robot.max_forward * 0.9,
            ..robot.clone()
        };
        assert_eq!(
            missing_ara(&other, &sits, &run(7, limit(40)), &cache)
                .unwrap()
                .len(),
            4
        );
        // Nor another spread of the generated situations (the paper's take none).
        let far = Table1Settings {
            spread: Spread::parse_distance("2,3").unwrap(),
            ..run(7, limit(40))
        };
        let e = missing_ara(&robot, &sits, &far, &cache).unwrap_err();
        assert!(e.to_string().contains("NO is the paper's"), "{e}");
        let wall_only = [(SceneKind::Wall, 0.0)];
        assert_eq!(
            missing_ara(&robot, &wall_only, &far, &cache).unwrap().len(),
            2
        );
        // Footsteps are kept for the figures' episodes only.
        let o = AraOutcome {
            steps: Some(2),
            time_s: 0.5,
            cpu_s: Some(0.25),
            eps_bound: Some(1.0),
            footsteps: vec![(crate::geom::Foot::Left, Pose2::new(0.1, 0.0, 0.0)); 2],
        };
        assert_eq!(CachedAra::new(&o, true).outcome(), o);
        let lean = CachedAra::new(&o, false).outcome();
        assert!(lean.footsteps.is_empty());
        assert_eq!((lean.steps, lean.eps_bound), (o.steps, o.eps_bound));
        // Lines written before `cpu_s` existed read back without it, and a line without a
        // CPU time is written as they were.
        let old: CachedAra =
            serde_json::from_str(r#"{"steps":2,"time_s":0.5,"eps_bound":1.0,"footsteps":[]}"#)
                .unwrap();
        assert_eq!((old.steps, old.cpu_s), (Some(2), None));
        assert!(!serde_json::to_string(&old).unwrap().contains("cpu_s"));
        assert!(serde_json::to_string(&CachedAra::new(&o, false))
            .unwrap()
            .contains(r#""cpu_s":0.25"#));
    }

    /// The better ARA* of each episode: the shorter of A and B, or the set that planned;
    /// an episode neither set (or FootstepNet) planned is left out.
    #[test]
    fn the_better_ara_is_taken_per_episode() {
        let ara = |steps: Option<usize>| AraOutcome {
            steps,
            time_s: 1.0,
            cpu_s: None,
            eps_bound: None,
            footsteps: Vec::new(),
        };
        let ep = |f: Option<usize>, a: Option<usize>, b: Option<usize>| Table1Episode {
            situation: SceneKind::Wall,
            episode: Scene::new(
                (
                    crate::geom::Foot::Left,
                    crate::geom::Pose2::new(0.0, 0.0, 0.0),
                ),
                (
                    crate::geom::Foot::Right,
                    crate::geom::Pose2::new(1.0, 0.0, 0.0),
                ),
            ),
            footstepnet: f,
            footstepnet_time_s: 0.001,
            footstepnet_plan: Vec::new(),
            footstepnet16: f,
            ara_a: ara(a),
            ara_b: ara(b),
        };
        let eps = [
            ep(Some(8), Some(10), Some(12)), // better 10
            ep(Some(8), Some(14), Some(10)), // better 10
            ep(Some(16), None, Some(20)),    // better 20
            ep(Some(8), None, None),         // left out
            ep(None, Some(9), Some(9)),      // left out
        ];
        let [a, b] = summarize(SceneKind::Wall, 0.0, &eps);
        assert!((a.better_ara_mean_steps - 40.0 / 3.0).abs() < 1e-12);
        let want = 100.0 * (40.0 - 32.0) / 40.0;
        assert!(
            (a.better_ara_fewer_steps_pct - want).abs() < 1e-9,
            "{}",
            a.better_ara_fewer_steps_pct
        );
        assert_eq!(a.better_ara_fewer_steps_pct, b.better_ara_fewer_steps_pct);
        // Each set alone: A over episodes 0 and 1 (12 / 16 fewer) differs.
        assert!((a.fewer_steps_pct - 100.0 * (24.0 - 16.0) / 24.0).abs() < 1e-9);
    }
}
