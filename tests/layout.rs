//! The shipped Foxglove layout refers only to topics and fields the log really has: every
//! Plot path resolves through the JSON schema of its channel, every panel in the mosaic tree
//! has a config, and the 3D and Log panels point at logged topics and frames. Every config key
//! is one of Foxglove's layout format (the keys of its Python SDK's `foxglove.layouts`
//! classes, camelCase): a key Foxglove ignores (`axisScale`, `Plot.title`) is refused.

use serde_json::Value;
use skinbot_workspace::workspace_root;

fn schema_for(topic: &str) -> Value {
    let file = match topic {
        "/robot/joint_state" => "skinbot.JointState.json",
        "/robot/cartesian" => "skinbot.Cartesian.json",
        "/controller" => "skinbot.Controller.json",
        "/adhesion" => "skinbot.Adhesion.json",
        "/log" => "foxglove/Log.json",
        "/scene" | "/scene/static" | "/scene/path" | "/scene/coverage" => {
            "foxglove/SceneUpdate.json"
        }
        "/inspection/coverage" => "foxglove/Grid.json",
        "/tf" => "foxglove/FrameTransforms.json",
        "/joint_states" => "foxglove/JointStates.json",
        "/robot_description" => "skinbot.RobotDescription.json",
        "/gait" => "skinbot.Gait.json",
        "/gait/phase" => "skinbot.PhaseEnd.json",
        other => panic!("layout uses a topic the log does not have: {other}"),
    };
    let p = workspace_root()
        .join("crates/skinbot-log/schemas")
        .join(file);
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// The keys Foxglove's layout format has for each config object skinbot's layout uses.
const PLOT_KEYS: &[&str] = &[
    "axisScalesMode",
    "followingViewWidth",
    "isSynced",
    "legendDisplay",
    "maxXValue",
    "maxYValue",
    "minXValue",
    "minYValue",
    "paths",
    "playbackBarPosition",
    "showLegend",
    "showPlotValuesInLegend",
    "showXAxisLabels",
    "showYAxisLabels",
    "sidebarDimension",
    "timeWindowMode",
    "xAxisVal",
    "xAxisPath",
    "xAxisLabel",
    "yAxisLabel",
    "foxglovePanelTitle",
];
const PLOT_SERIES_KEYS: &[&str] = &[
    "value",
    "enabled",
    "timestampMethod",
    "label",
    "color",
    "lineSize",
    "showLine",
    "id",
];
const THREE_D_KEYS: &[&str] = &[
    "cameraState",
    "enuFrameId",
    "fixedFrame",
    "followMode",
    "followTf",
    "layers",
    "locationFixTopic",
    "panelOverlays",
    "publish",
    "scene",
    "topics",
    "transforms",
    "foxglovePanelTitle",
];
const SCENE_TRANSFORMS_KEYS: &[&str] = &[
    "visible",
    "showLabel",
    "axisSize",
    "editable",
    "labelSize",
    "lineWidth",
    "lineColor",
];
const GRID_KEYS: &[&str] = &[
    "instanceId",
    "layerId",
    "label",
    "visible",
    "frameId",
    "size",
    "divisions",
    "color",
    "lineWidth",
    "position",
    "rotation",
    "order",
];
const URDF_KEYS: &[&str] = &[
    "instanceId",
    "layerId",
    "label",
    "visible",
    "sourceType",
    "url",
    "filePath",
    "parameter",
    "topic",
    "framePrefix",
    "displayMode",
    "fallbackColor",
    "opacity",
    "showAxis",
    "showOutlines",
    "controlMode",
    "jointStatesTopic",
    "order",
];
const LOG_KEYS: &[&str] = &[
    "searchTerms",
    "minLogLevel",
    "topicToRender",
    "nameFilter",
    "foxglovePanelTitle",
];

fn only_keys(what: &str, v: &Value, allowed: &[&str]) {
    for k in v.as_object().unwrap().keys() {
        assert!(
            allowed.contains(&k.as_str()),
            "{what}: {k:?} is not a key of Foxglove's layout format"
        );
    }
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

/// Checks the layout `file` (following `follow` in 3D) and returns its panel ids and the
/// number of plotted paths.
fn check_layout(file: &str, follow: &str) -> (Vec<String>, usize) {
    let text = std::fs::read_to_string(workspace_root().join(file)).unwrap();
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
            only_keys(id, c, PLOT_KEYS);
            for p in c["paths"].as_array().unwrap() {
                only_keys(id, p, PLOT_SERIES_KEYS);
                let path = p["value"].as_str().unwrap();
                let (topic, fields) = path.split_once('.').unwrap();
                let mut node = schema_for(topic);
                for f in fields.split('.') {
                    node = node["properties"][f].clone();
                    assert!(!node.is_null(), "{path}: no field {f}");
                }
                assert!(
                    node["type"] == "number" || node["type"] == "integer",
                    "{path} is not a number"
                );
                plotted += 1;
            }
        } else if id.starts_with("RosOut!") {
            only_keys(id, c, LOG_KEYS);
            assert_eq!(
                schema_for(c["topicToRender"].as_str().unwrap())["title"],
                "foxglove.Log"
            );
        } else if id.starts_with("3D!") {
            only_keys(id, c, THREE_D_KEYS);
            only_keys(
                "3D scene.transforms",
                &c["scene"]["transforms"],
                SCENE_TRANSFORMS_KEYS,
            );
            assert_eq!(c["followTf"], follow);
            let shown: Vec<&String> = c["topics"].as_object().unwrap().keys().collect();
            let mut scenes = 0;
            for t in &shown {
                let settings = &c["topics"][t.as_str()];
                match schema_for(t)["title"].as_str().unwrap() {
                    "foxglove.SceneUpdate" => {
                        only_keys(t, settings, &["visible"]);
                        scenes += 1;
                    }
                    // the 3D panel colours a grid by its red, green, blue and alpha fields
                    "foxglove.Grid" => {
                        only_keys(t, settings, &["visible", "colorMode"]);
                        // (the Python reader checks that the log's grid has them)
                        assert_eq!(settings["colorMode"], "rgba-fields");
                    }
                    other => panic!("{t}: the 3D panel shows no {other}"),
                }
            }
            assert!(
                scenes >= 3,
                "the static, path and moving scenes at least: {shown:?}"
            );
            for (name, layer) in c["layers"].as_object().unwrap() {
                assert_eq!(
                    layer["instanceId"],
                    name.as_str(),
                    "a layer's instanceId is its key"
                );
                assert!(layer["label"].is_string(), "layer {name} has a label");
                match layer["layerId"].as_str().unwrap() {
                    "foxglove.Grid" => only_keys(name, layer, GRID_KEYS),
                    "foxglove.Urdf" => {
                        only_keys(name, layer, URDF_KEYS);
                        let topic = layer["topic"].as_str().unwrap();
                        assert_eq!(schema_for(topic)["title"], "skinbot.RobotDescription");
                        let js = layer["jointStatesTopic"].as_str().unwrap();
                        assert_eq!(schema_for(js)["title"], "foxglove.JointStates");
                    }
                    other => panic!("unexpected layer {other}"),
                }
            }
        } else {
            panic!("unexpected panel {id}");
        }
    }
    (ids, plotted)
}

#[test]
fn layout_paths_resolve_against_the_log_schemas() {
    let (ids, plotted) = check_layout("foxglove/skinbot-layout.json", "surface");
    assert!(plotted >= 20);
    for fig in ["Plot!fig4", "Plot!fig5", "Plot!fig6", "Plot!fig7"] {
        assert!(ids.iter().any(|i| i == fig), "{fig} missing");
    }
}

/// The mission layout follows the inner frame and plots the walk's own channels (its frames
/// are checked against a mission log's /tf in tests/mission.rs).
#[test]
fn mission_layout_paths_resolve_against_the_log_schemas() {
    let (ids, plotted) = check_layout("foxglove/skinbot-mission-layout.json", "inner");
    assert!(plotted >= 10, "{plotted}");
    for p in ["Plot!clearance", "Plot!adhesion", "Plot!phase"] {
        assert!(ids.iter().any(|i| i == p), "{p} missing");
    }
}
