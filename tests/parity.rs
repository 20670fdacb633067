//! Parity with the authors' Python environment: the episodes recorded in
//! `tests/data/reference-transitions.jsonl` (copied from shared/parity; format in
//! `tests/data/parity-README.md`) replayed through our environment with the reference's
//! corner collision model reproduce every observation and reward within 1e-4 and every
//! `terminated` flag.

use footstepnet::env::{EnvConfig, FootstepEnv, ResetOptions};
use footstepnet::geom::CollisionModel;
use rand::SeedableRng;
use serde::Deserialize;

#[derive(Deserialize)]
struct Episode {
    preset: String,
    reset: ResetOptions,
    obs0: Vec<f64>,
    steps: Vec<RecordedStep>,
}

#[derive(Deserialize)]
struct RecordedStep {
    action: [f64; 3],
    obs: Vec<f64>,
    reward: f64,
    terminated: bool,
    collision_models_agree: bool,
}

fn episodes() -> Vec<Episode> {
    let text = include_str!("data/reference-transitions.jsonl");
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| serde_json::from_str(l).expect("parity file is well-formed"))
        .collect()
}

fn assert_obs(ours: &[f32; 8], theirs: &[f64], what: &str) {
    assert_eq!(theirs.len(), 8, "{what}");
    for i in 0..8 {
        let d = (f64::from(ours[i]) - theirs[i]).abs();
        assert!(
            d <= 1e-4,
            "{what}: obs[{i}] ours {} reference {} (diff {d})",
            ours[i],
            theirs[i]
        );
    }
}

/// Replays every recorded episode. Where a reset option is missing, the reference drew it
/// at random (e.g. the target foot of `any`); the recording then fixes it only through the
/// observation, so the missing target foot is recovered from obs0[4].
#[test]
fn replays_reference_transitions() {
    let eps = episodes();
    assert_eq!(eps.len(), 80);
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(0);
    let mut steps = 0;
    let mut disagreements = 0;
    for (k, ep) in eps.iter().enumerate() {
        let mut cfg = EnvConfig::preset(&ep.preset).unwrap();
        cfg.collision = CollisionModel::Corners;
        let mut env = FootstepEnv::new(cfg, &mut rng).unwrap();
        let mut opts = ep.reset.clone();
        if opts.target_support_foot.is_none() {
            let start = opts.start_support_foot.expect("recorded");
            opts.target_support_foot = Some(if ep.obs0[4] == 1.0 {
                start
            } else {
                start.other()
            });
        }
        let o = env.reset_with(&mut rng, &opts).unwrap();
        assert_obs(&o, &ep.obs0, &format!("episode {k} ({}) obs0", ep.preset));
        for (t, s) in ep.steps.iter().enumerate() {
            let out = env.step(s.action);
            let what = format!("episode {k} ({}) step {t}", ep.preset);
            assert_obs(&out.obs, &s.obs, &what);
            assert!(
                (out.reward - s.reward).abs() <= 1e-4,
                "{what}: reward ours {} reference {}",
                out.reward,
                s.reward
            );
            assert_eq!(out.terminated, s.terminated, "{what}: terminated");
            steps += 1;
            disagreements += usize::from(!s.collision_models_agree);
        }
    }
    assert_eq!(steps, 2285);
    assert!(
        disagreements > 0,
        "the file exercises an edge-cut collision"
    );
}

/// Where the recording says the exact test and the corner test disagree, our exact model
/// indeed disagrees with our corner model (and only there).
#[test]
fn exact_and_corner_models_disagree_exactly_where_recorded() {
    use footstepnet::geom::{rect_circle_intersect, rect_corners_in_circle};
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(0);
    for ep in episodes() {
        let mut cfg = EnvConfig::preset(&ep.preset).unwrap();
        cfg.collision = CollisionModel::Corners;
        let robot = cfg.robot.clone();
        let mut env = FootstepEnv::new(cfg, &mut rng).unwrap();
        let mut opts = ep.reset.clone();
        if opts.target_support_foot.is_none() {
            let start = opts.start_support_foot.unwrap();
            opts.target_support_foot = Some(if ep.obs0[4] == 1.0 {
                start
            } else {
                start.other()
            });
        }
        env.reset_with(&mut rng, &opts).unwrap();
        for s in &ep.steps {
            let out = env.step(s.action);
            if let Some(c) = env.obstacle() {
                let p = out.info.support_pose;
                let exact = rect_circle_intersect(p, robot.foot_length, robot.foot_width, &c);
                let corners = rect_corners_in_circle(p, robot.foot_length, robot.foot_width, &c);
                assert_eq!(exact == corners, s.collision_models_agree);
            } else {
                assert!(s.collision_models_agree);
            }
        }
    }
}
