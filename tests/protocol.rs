//! The JSON Lines protocol never panics and always answers one JSON object per line.

use footstepnet::env::EnvConfig;
use footstepnet::protocol::EnvServer;
use proptest::prelude::*;

fn answer_is_json_object(out: &str) -> bool {
    !out.contains('\n')
        && serde_json::from_str::<serde_json::Value>(out).is_ok_and(|v| v.is_object())
}

fn json_value() -> impl Strategy<Value = serde_json::Value> {
    let leaf = prop_oneof![
        Just(serde_json::Value::Null),
        any::<bool>().prop_map(serde_json::Value::Bool),
        any::<f64>().prop_map(|f| serde_json::json!(f)),
        (-1e6..1e6f64).prop_map(|f| serde_json::json!(f)),
        "[a-z_]{0,20}".prop_map(serde_json::Value::String),
    ];
    leaf.prop_recursive(3, 24, 6, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..6).prop_map(serde_json::Value::Array),
            prop::collection::btree_map(
                prop_oneof![
                    Just("reset".to_string()),
                    Just("step".to_string()),
                    Just("seed".to_string()),
                    Just("start_foot_pose".to_string()),
                    Just("target_support_foot".to_string()),
                    Just("obstacle_radius".to_string()),
                    "[a-z]{1,8}"
                ],
                inner,
                0..4
            )
            .prop_map(|m| serde_json::Value::Object(m.into_iter().collect())),
        ]
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    #[test]
    fn arbitrary_text_gets_a_json_answer(line in ".{0,200}") {
        let mut s = EnvServer::new(EnvConfig::preset("any-obstacle-multigoal").unwrap(), 0).unwrap();
        let out = s.handle_line(&line);
        prop_assert!(answer_is_json_object(&out), "{out}");
    }

    #[test]
    fn arbitrary_json_gets_a_json_answer(v in json_value()) {
        let mut s = EnvServer::new(EnvConfig::preset("any-withball").unwrap(), 0).unwrap();
        let line = v.to_string();
        let out = s.handle_line(&line);
        prop_assert!(answer_is_json_object(&out), "{line} -> {out}");
        // The server still works afterwards.
        let after = s.handle_line(r#"{"step": [0.01, 0.0, 0.0]}"#);
        prop_assert!(after.contains("\"reward\""), "{after}");
    }

    #[test]
    fn random_valid_sessions_never_error(actions in prop::collection::vec((-0.2..0.2f64, -0.1..0.1f64, -1.0..1.0f64), 1..120)) {
        let mut s = EnvServer::new(EnvConfig::preset("any-obstacle-multigoal").unwrap(), 3).unwrap();
        for (dx, dy, dt) in actions {
            let out = s.handle_line(&format!("{{\"step\": [{dx}, {dy}, {dt}]}}"));
            let v: serde_json::Value = serde_json::from_str(&out).unwrap();
            prop_assert!(v.get("error").is_none(), "{out}");
            let obs = v["obs"].as_array().unwrap();
            prop_assert_eq!(obs.len(), 8);
            if v["terminated"].as_bool().unwrap() || v["truncated"].as_bool().unwrap() {
                s.handle_line(r#"{"reset": {}}"#);
            }
        }
    }
}
