//! The `footstepnet env` JSON Lines protocol: one request per line in, one answer per line
//! out, so that any language can drive an environment.
//!
//! * in: `{"reset": {"start_foot_pose": [x, y, θ], "start_support_foot": "left", ...,
//!   "seed": 3}}` (keys of [`ResetOptions`], all optional, plus `seed`), or
//!   `{"step": [dx, dy, dθ]}` (a raw action, as given to the reference).
//! * out: `{"obs": [8 floats], "reward": r, "terminated": b, "truncated": b, "info":
//!   {"collision": b, "support_foot": "left"|"right", "support_pose": [x, y, θ]}}`; a
//!   reset answers `obs` and `info` only. A bad line answers `{"error": "..."}` and the
//!   server carries on.
//!
//! # Example
//! ```
//! use footstepnet::protocol::EnvServer;
//! use footstepnet::env::EnvConfig;
//! let mut s = EnvServer::new(EnvConfig::preset("any").unwrap(), 0).unwrap();
//! let out = s.handle_line(r#"{"reset": {"start_foot_pose": [1, 0, 0], "seed": 1}}"#);
//! assert!(out.starts_with(r#"{"obs":"#));
//! let out = s.handle_line(r#"{"step": [0.08, 0, 0]}"#);
//! assert!(out.contains(r#""reward":"#));
//! assert!(s.handle_line("{oops").starts_with(r#"{"error":"#));
//! ```

use crate::env::{EnvConfig, FootstepEnv, Obs, ResetOptions, StepInfo, TimeLimit};
use crate::error::Result;
use crate::geom::{Foot, Real};
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};

/// The `reset` request: [`ResetOptions`] plus an optional seed.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ResetRequest {
    #[serde(default)]
    start_foot_pose: Option<[Real; 3]>,
    #[serde(default)]
    start_support_foot: Option<Foot>,
    #[serde(default)]
    target_foot_pose: Option<[Real; 3]>,
    #[serde(default)]
    target_support_foot: Option<Foot>,
    #[serde(default)]
    obstacle_radius: Option<Real>,
    #[serde(default)]
    obstacle_position: Option<[Real; 2]>,
    #[serde(default)]
    seed: Option<u64>,
}

#[derive(Serialize)]
struct InfoOut {
    collision: bool,
    /// Only written when true (never for Sigmaban's default set: output unchanged).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    self_collision: bool,
    support_foot: Foot,
    support_pose: [Real; 3],
}

impl From<StepInfo> for InfoOut {
    fn from(i: StepInfo) -> Self {
        Self {
            collision: i.collision,
            self_collision: i.self_collision,
            support_foot: i.support_foot,
            support_pose: [i.support_pose.x, i.support_pose.y, i.support_pose.theta],
        }
    }
}

#[derive(Serialize)]
struct StepOut {
    obs: Obs,
    reward: Real,
    terminated: bool,
    truncated: bool,
    info: InfoOut,
}

#[derive(Serialize)]
struct ResetOut {
    obs: Obs,
    info: InfoOut,
}

/// One environment behind the line protocol.
#[derive(Debug)]
pub struct EnvServer {
    env: TimeLimit<FootstepEnv>,
    rng: Xoshiro256PlusPlus,
}

impl EnvServer {
    /// A server over a validated scene; `seed` seeds the initial episode and every reset
    /// that gives no seed of its own.
    ///
    /// # Errors
    /// [`crate::Error::InvalidConfig`] for a bad scene.
    pub fn new(config: EnvConfig, seed: u64) -> Result<Self> {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let env = TimeLimit::from_config(FootstepEnv::new(config, &mut rng)?);
        Ok(Self { env, rng })
    }

    /// Answers one request line (without its newline). Never panics.
    pub fn handle_line(&mut self, line: &str) -> String {
        match self.handle(line) {
            Ok(s) => s,
            Err(e) => error_line(&e),
        }
    }

    fn handle(&mut self, line: &str) -> std::result::Result<String, String> {
        let v: serde_json::Value =
            serde_json::from_str(line).map_err(|e| format!("malformed JSON: {e}"))?;
        let obj = v
            .as_object()
            .ok_or("expected a JSON object {\"reset\": {...}} or {\"step\": [dx, dy, dtheta]}")?;
        if obj.len() != 1 {
            return Err(format!(
                "expected exactly one key (\"reset\" or \"step\"), got {}",
                obj.len()
            ));
        }
        let (key, val) = obj.iter().next().ok_or("empty object")?;
        match key.as_str() {
            "reset" => {
                let req: ResetRequest = if val.is_null() {
                    serde_json::from_str("{}").map_err(|e| e.to_string())?
                } else {
                    serde_json::from_value(val.clone()).map_err(|e| format!("reset: {e}"))?
                };
                let opts = ResetOptions {
                    start_foot_pose: req.start_foot_pose,
                    start_support_foot: req.start_support_foot,
                    target_foot_pose: req.target_foot_pose,
                    target_support_foot: req.target_support_foot,
                    obstacle_radius: req.obstacle_radius,
                    obstacle_position: req.obstacle_position,
                };
                if let Some(seed) = req.seed {
                    self.rng = Xoshiro256PlusPlus::seed_from_u64(seed);
                }
                let obs = self
                    .env
                    .reset_with(&mut self.rng, &opts)
                    .map_err(|e| format!("reset: {e}"))?;
                let e = &self.env.env;
                let out = ResetOut {
                    obs,
                    info: InfoOut {
                        collision: false,
                        self_collision: false,
                        support_foot: e.support_foot(),
                        support_pose: {
                            let p = e.support_pose();
                            [p.x, p.y, p.theta]
                        },
                    },
                };
                serde_json::to_string(&out).map_err(|e| e.to_string())
            }
            "step" => {
                let a: Vec<serde_json::Value> = val
                    .as_array()
                    .cloned()
                    .ok_or("step: expected an array [dx, dy, dtheta]")?;
                if a.len() != 3 {
                    return Err(format!(
                        "step: expected 3 numbers [dx, dy, dtheta], got {}",
                        a.len()
                    ));
                }
                let mut action = [0.0; 3];
                for (i, x) in a.iter().enumerate() {
                    action[i] = x
                        .as_f64()
                        .ok_or_else(|| format!("step: element {i} is not a number: {x}"))?;
                }
                let s = self
                    .env
                    .try_step(action)
                    .map_err(|e| format!("step: {e}"))?;
                let out = StepOut {
                    obs: s.obs,
                    reward: s.reward,
                    terminated: s.terminated,
                    truncated: s.truncated,
                    info: s.info.into(),
                };
                serde_json::to_string(&out).map_err(|e| e.to_string())
            }
            other => Err(format!(
                "unknown key {other:?} (expected \"reset\" or \"step\")"
            )),
        }
    }
}

fn error_line(msg: &str) -> String {
    serde_json::json!({ "error": msg }).to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn server() -> EnvServer {
        EnvServer::new(EnvConfig::preset("any-withball").unwrap(), 0).unwrap()
    }

    #[test]
    fn errors_name_the_problem_and_server_carries_on() {
        let mut s = server();
        for (line, want) in [
            ("", "malformed JSON"),
            ("[1,2]", "expected a JSON object"),
            (r#"{"jump": 1}"#, "unknown key"),
            (r#"{"step": [1, 2]}"#, "expected 3 numbers"),
            (r#"{"step": [1, "a", 2]}"#, "element 1"),
            (r#"{"step": [1e999, 0, 0]}"#, "malformed JSON"),
            (r#"{"reset": {"start_foot_pose": [0, 0]}}"#, "reset"),
            (r#"{"reset": {"colour": 1}}"#, "unknown field"),
            (
                r#"{"reset": {"start_support_foot": "middle"}}"#,
                "unknown variant",
            ),
            (r#"{"reset": {}, "step": [0,0,0]}"#, "exactly one key"),
            (r#"{"reset": {"obstacle_radius": -1}}"#, "obstacle_radius"),
        ] {
            let out = s.handle_line(line);
            let v: serde_json::Value = serde_json::from_str(&out).unwrap();
            let msg = v["error"]
                .as_str()
                .unwrap_or_else(|| panic!("{line} -> {out}"));
            assert!(msg.contains(want), "{line} -> {msg}");
        }
        let out = s.handle_line(r#"{"step": [0.01, 0, 0]}"#);
        assert!(out.contains("\"reward\""), "{out}");
    }

    #[test]
    fn seeded_resets_repeat() {
        let mut s = server();
        let a = s.handle_line(r#"{"reset": {"seed": 5}}"#);
        s.handle_line(r#"{"step": [0.05, 0.01, 0.1]}"#);
        let b = s.handle_line(r#"{"reset": {"seed": 5}}"#);
        assert_eq!(a, b);
        let c = s.handle_line(r#"{"reset": {"seed": 6}}"#);
        assert_ne!(a, c);
    }
}
