//! The critic's forecast against roll-outs of the actor, with the embedded model.

use footstepnet::experiments::{episode_rng, sample_episode, Situation};
use footstepnet::model::Model;
use footstepnet::planner::{PlanRequest, Planner};

/// On situation NO, the forecast is within 15 % of the roll-out's steps on average, and
/// forecasts rank targets like the roll-outs do far more often than chance.
#[test]
fn forecast_tracks_rollouts() {
    let model = Model::embedded().unwrap();
    let mut p = Planner::new(&model);
    let robot = p.robot().clone();
    let mut rel = Vec::new();
    let mut pairs = Vec::new();
    for i in 0..300 {
        let e = sample_episode(Situation::No, 0.0, &robot, &mut episode_rng(77, i));
        let plan = p.plan(&PlanRequest::new(e.start, e.target)).unwrap();
        if !plan.valid {
            continue;
        }
        let f = p.forecast(e.start, e.target, &[]).steps;
        rel.push((f - plan.steps as f64).abs() / plan.steps as f64);
        pairs.push((f, plan.steps));
    }
    assert!(rel.len() >= 200, "only {} valid roll-outs", rel.len());
    let mean = rel.iter().sum::<f64>() / rel.len() as f64;
    assert!(mean < 0.15, "mean relative error {mean:.3}");
    // Concordant pairs: a larger forecast goes with a longer roll-out.
    let (mut agree, mut total) = (0usize, 0usize);
    for (i, a) in pairs.iter().enumerate() {
        for b in &pairs[i + 1..] {
            if a.1 != b.1 {
                total += 1;
                agree += usize::from((a.0 < b.0) == (a.1 < b.1));
            }
        }
    }
    let ratio = agree as f64 / total as f64;
    assert!(ratio > 0.8, "concordance {ratio:.3}");
}

/// Reaching the target takes zero steps, and the forecast says so.
#[test]
fn forecast_of_a_reached_target_is_zero() {
    let mut p = Planner::new(&Model::embedded().unwrap());
    let t = (
        footstepnet::Foot::Right,
        footstepnet::Pose2::new(0.5, 0.5, 1.0),
    );
    assert_eq!(p.forecast(t, t, &[]).steps, 0.0);
    let plan = p.plan(&PlanRequest::new(t, t)).unwrap();
    assert_eq!(plan.steps, 0);
    assert!(plan.reached && plan.valid);
}
