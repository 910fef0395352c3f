//! The shipped Foxglove layout refers only to topics and fields the log really has: every
//! Plot path resolves through the JSON schema of its channel, every panel in the mosaic tree
//! has a config, and the 3D and Log panels point at logged topics and frames.

use serde_json::Value;
use skinbot_workspace::workspace_root;

fn schema_for(topic: &str) -> Value {
    let file = match topic {
        "/robot/joint_state" => "skinbot.JointState.json",
        "/robot/cartesian" => "skinbot.Cartesian.json",
        "/controller" => "skinbot.Controller.json",
        "/log" => "foxglove/Log.json",
        "/scene" => "foxglove/SceneUpdate.json",
        "/tf" => "foxglove/FrameTransforms.json",
        other => panic!("layout uses a topic the log does not have: {other}"),
    };
    let p = workspace_root()
        .join("crates/skinbot-cli/schemas")
        .join(file);
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

fn panels(node: &Value, out: &mut Vec<String>) {
    match node {
        Value::String(id) => out.push(id.clone()),
        Value::Object(o) => {
            panels(&o["first"], out);
            panels(&o["second"], out);
        }
        other => panic!("bad layout node {other}"),
    }
}

#[test]
fn layout_paths_resolve_against_the_log_schemas() {
    let text =
        std::fs::read_to_string(workspace_root().join("foxglove/skinbot-layout.json")).unwrap();
    let l: Value = serde_json::from_str(&text).unwrap();
    let cfg = l["configById"].as_object().unwrap();
    let mut ids = Vec::new();
    panels(&l["layout"], &mut ids);
    assert_eq!(
        ids.len(),
        cfg.len(),
        "every config is placed and every placed panel configured"
    );
    let mut plotted = 0;
    for id in &ids {
        let c = &cfg[id.as_str()];
        if id.starts_with("Plot!") {
            for p in c["paths"].as_array().unwrap() {
                let path = p["value"].as_str().unwrap();
                let (topic, fields) = path.split_once('.').unwrap();
                let mut node = schema_for(topic);
                for f in fields.split('.') {
                    node = node["properties"][f].clone();
                    assert!(!node.is_null(), "{path}: no field {f}");
                }
                assert_eq!(node["type"], "number", "{path} is not a number");
                plotted += 1;
            }
        } else if id.starts_with("RosOut!") {
            assert_eq!(
                schema_for(c["topicToRender"].as_str().unwrap())["title"],
                "foxglove.Log"
            );
        } else if id.starts_with("3D!") {
            assert_eq!(c["followTf"], "surface");
            for t in c["topics"].as_object().unwrap().keys() {
                assert_eq!(schema_for(t)["title"], "foxglove.SceneUpdate");
            }
        } else {
            panic!("unexpected panel {id}");
        }
    }
    assert!(plotted >= 20);
    for fig in ["Plot!fig4", "Plot!fig5", "Plot!fig6", "Plot!fig7"] {
        assert!(ids.iter().any(|i| i == fig), "{fig} missing");
    }
}
