//! What a Foxglove user sees, checked on real logs: after a seek (the latest message of each
//! topic), the static scene and the whole travelled path are still there; the URDF parses
//! (urdf-rs), its joints are those of `/joint_states`, and its kinematics are the model's;
//! faults and the run are time-ranged events. Messages are decoded by prost-reflect from the
//! descriptors stored in the log.

use std::collections::BTreeMap;
use std::path::Path;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use prost_reflect::{DescriptorPool, DynamicMessage, ReflectMessage, Value};
use skinbot_workspace::{paper_scenario, scratch, skinbot_with, workspace_root};

/// Every message of a log, decoded: (topic, log time, message), in file order.
fn messages(path: &Path) -> Vec<(String, u64, DynamicMessage)> {
    let bytes = std::fs::read(path).unwrap();
    let mut pools: BTreeMap<u16, DescriptorPool> = BTreeMap::new();
    let mut out = Vec::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let schema = m.channel.schema.as_ref().unwrap();
        assert_eq!(schema.encoding, "protobuf");
        let pool = pools
            .entry(schema.id)
            .or_insert_with(|| DescriptorPool::decode(&*schema.data).unwrap());
        let d = pool.get_message_by_name(&schema.name).unwrap();
        out.push((
            m.channel.topic.clone(),
            m.log_time,
            DynamicMessage::decode(d, &*m.data).unwrap(),
        ));
    }
    out
}

fn field<'a>(m: &'a DynamicMessage, name: &str) -> std::borrow::Cow<'a, Value> {
    m.get_field_by_name(name)
        .unwrap_or_else(|| panic!("no field {name} in {}", m.descriptor().full_name()))
}

fn list(m: &DynamicMessage, name: &str) -> Vec<Value> {
    field(m, name).as_list().unwrap().to_vec()
}

fn num(m: &DynamicMessage, name: &str) -> f64 {
    match &*field(m, name) {
        Value::F64(v) => *v,
        Value::F32(v) => f64::from(*v),
        v => panic!("{name}: {v:?}"),
    }
}

fn text(m: &DynamicMessage, name: &str) -> String {
    field(m, name).as_str().unwrap().to_string()
}

fn xyz(m: &DynamicMessage) -> Vector3<f64> {
    Vector3::new(num(m, "x"), num(m, "y"), num(m, "z"))
}

/// The entities of a SceneUpdate, by id.
fn entities(m: &DynamicMessage) -> BTreeMap<String, DynamicMessage> {
    list(m, "entities")
        .into_iter()
        .map(|e| {
            let e = e.as_message().unwrap().clone();
            (text(&e, "id"), e)
        })
        .collect()
}

/// The points of an entity's first line.
fn line_points(e: &DynamicMessage) -> Vec<Vector3<f64>> {
    let lines = list(e, "lines");
    let l = lines[0].as_message().unwrap();
    list(l, "points")
        .iter()
        .map(|p| xyz(p.as_message().unwrap()))
        .collect()
}

/// The latest message on `topic` at or before `t` (what Foxglove shows after a seek to t),
/// with its log time.
fn latest<'a>(
    all: &'a [(String, u64, DynamicMessage)],
    topic: &str,
    t: u64,
) -> Option<(u64, &'a DynamicMessage)> {
    all.iter()
        .filter(|(tp, lt, _)| tp == topic && *lt <= t)
        .max_by_key(|(_, lt, _)| *lt)
        .map(|(_, lt, m)| (*lt, m))
}

#[test]
fn a_seek_anywhere_finds_the_static_scene_and_the_whole_path() {
    let dir = scratch("fox_seek");
    let o = skinbot_with(
        &dir,
        "run",
        &paper_scenario(),
        &["-o", "p.mcap", "--log-rate", "100"],
    );
    assert_eq!(o.code, 0, "{}", o.stderr);
    let all = messages(&dir.join("p.mcap"));
    // the travelled path as the plot channel has it (x of point A at every sample)
    let x: Vec<(u64, Vector3<f64>)> = all
        .iter()
        .filter(|(tp, _, _)| tp == "/robot/cartesian")
        .map(|(_, t, m)| (*t, xyz(field(m, "x").as_message().unwrap())))
        .collect();
    let mut seed = 0x5EED_u64;
    for _ in 0..40 {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let t = (seed >> 11) % 20_000_000_001;
        let (_, st) = latest(&all, "/scene/static", t).expect("the static scene at any t ≥ 0");
        let e = entities(st);
        for id in ["surface", "desired_path", "barrier"] {
            assert!(e.contains_key(id), "t = {t}: no {id} after a seek");
        }
        let barrier = &e["barrier"];
        assert_eq!(text(barrier, "frame_id"), "reference");
        let cubes = list(barrier, "cubes");
        let size = xyz(field(cubes[0].as_message().unwrap(), "size")
            .as_message()
            .unwrap());
        assert!((size - Vector3::repeat(0.01)).norm() < 1e-12, "2b: {size}");
        // the whole path, from the start, at most 1 s old
        let (path_time, path) = latest(&all, "/scene/path", t).expect("a /scene/path at any t ≥ 0");
        let pts = line_points(&entities(path)["travelled_path"]);
        assert!(
            (pts[0] - x[0].1).norm() < 1e-6,
            "the path starts where the run does"
        );
        let (t_last, _) = x.iter().rfind(|(ts, _)| *ts <= t).unwrap();
        assert!(t_last - path_time <= 1_000_000_000);
        // ... and /scene's recent part joins it and reaches the latest 0.1 s
        if let Some((scene_time, sc)) = latest(&all, "/scene", t) {
            let recent = line_points(&entities(sc)["travelled_path_recent"]);
            if scene_time >= path_time {
                assert_eq!(recent[0], *pts.last().unwrap(), "recent joins the path");
            }
            assert!(t_last - scene_time <= 100_000_000);
        }
    }
}

/// One joint of a URDF, as the URDF specification defines it: its parent and child links,
/// its origin (xyz, then roll-pitch-yaw about fixed x, y, z) and its axis in the joint frame.
struct UrdfJoint {
    name: String,
    kind: String,
    parent: String,
    child: String,
    origin: Isometry3<f64>,
    axis: Vector3<f64>,
}

/// Three numbers of a URDF attribute (`xyz="0 0 0.1"`), or `default` when it is absent.
fn triple(node: Option<roxmltree::Node<'_, '_>>, attr: &str, default: [f64; 3]) -> [f64; 3] {
    let Some(v) = node.and_then(|n| n.attribute(attr)) else {
        return default;
    };
    let n: Vec<f64> = v.split_whitespace().map(|x| x.parse().unwrap()).collect();
    n.try_into()
        .unwrap_or_else(|n| panic!("{attr}={v:?}: {n:?} is not three numbers"))
}

/// The links and joints of the URDF text `xml`.
fn read_urdf(xml: &str) -> (Vec<String>, Vec<UrdfJoint>) {
    let doc = roxmltree::Document::parse(xml).expect("the URDF is XML");
    let robot = doc.root_element();
    assert_eq!(robot.tag_name().name(), "robot");
    fn child<'a, 'i>(n: roxmltree::Node<'a, 'i>, tag: &str) -> Option<roxmltree::Node<'a, 'i>> {
        n.children().find(|c| c.has_tag_name(tag))
    }
    let link_of = |n: roxmltree::Node<'_, '_>, tag: &str| {
        child(n, tag)
            .and_then(|c| c.attribute("link"))
            .unwrap_or_else(|| panic!("no {tag}"))
            .to_string()
    };
    let links = robot
        .children()
        .filter(|n| n.has_tag_name("link"))
        .map(|n| n.attribute("name").expect("a named link").to_string())
        .collect();
    let joints = robot
        .children()
        .filter(|n| n.has_tag_name("joint"))
        .map(|j| {
            let o = child(j, "origin");
            let (xyz, rpy) = (triple(o, "xyz", [0.0; 3]), triple(o, "rpy", [0.0; 3]));
            let axis = triple(child(j, "axis"), "xyz", [1.0, 0.0, 0.0]);
            UrdfJoint {
                name: j.attribute("name").expect("a named joint").to_string(),
                kind: j.attribute("type").expect("a joint type").to_string(),
                parent: link_of(j, "parent"),
                child: link_of(j, "child"),
                origin: Isometry3::from_parts(
                    Translation3::new(xyz[0], xyz[1], xyz[2]),
                    UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
                ),
                axis: Vector3::from(axis),
            }
        })
        .collect();
    (links, joints)
}

/// Forward kinematics through the URDF: each joint's origin, then its motion.
fn urdf_point_a(
    (links, joints): &(Vec<String>, Vec<UrdfJoint>),
    positions: &BTreeMap<String, f64>,
) -> Vector3<f64> {
    let mut link = links
        .iter()
        .find(|l| joints.iter().all(|j| j.child != **l))
        .expect("a root link")
        .clone();
    let mut pose = Isometry3::identity();
    while let Some(j) = joints.iter().find(|j| j.parent == link) {
        let q = positions[&j.name];
        let motion = match j.kind.as_str() {
            "revolute" | "continuous" => Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_scaled_axis(j.axis * q),
            ),
            "prismatic" => {
                Isometry3::from_parts(Translation3::from(j.axis * q), UnitQuaternion::identity())
            }
            other => panic!("joint {}: {other}", j.name),
        };
        pose = pose * j.origin * motion;
        link = j.child.clone();
    }
    assert_eq!(link, "inner_frame", "the chain ends at the moving frame");
    pose.translation.vector
}

#[test]
fn the_urdf_parses_and_moves_as_the_model_with_the_logged_joint_states() {
    let path = workspace_root().join("crates/skinbot-log/assets/skinbot.urdf");
    let robot = read_urdf(&std::fs::read_to_string(&path).unwrap());
    let movable: Vec<&str> = robot
        .1
        .iter()
        .filter(|j| j.kind != "fixed")
        .map(|j| j.name.as_str())
        .collect();
    let dir = scratch("fox_urdf");
    let o = skinbot_with(
        &dir,
        "run",
        &paper_scenario(),
        &["-o", "p.mcap", "--log-rate", "100"],
    );
    assert_eq!(o.code, 0, "{}", o.stderr);
    let all = messages(&dir.join("p.mcap"));
    let x_at: BTreeMap<u64, Vector3<f64>> = all
        .iter()
        .filter(|(tp, _, _)| tp == "/robot/cartesian")
        .map(|(_, t, m)| (*t, xyz(field(m, "x").as_message().unwrap())))
        .collect();
    let mut checked = 0;
    for (_, t, js) in all.iter().filter(|(tp, _, _)| tp == "/joint_states") {
        let positions: BTreeMap<String, f64> = list(js, "joints")
            .iter()
            .map(|j| {
                let j = j.as_message().unwrap();
                (text(j, "name"), num(j, "position"))
            })
            .collect();
        let names: Vec<&str> = positions.keys().map(String::as_str).collect();
        let mut want = movable.clone();
        want.sort_unstable();
        assert_eq!(names, want, "the joint states name the URDF's joints");
        // the URDF, driven by the logged joint states, puts its moving frame at point A
        let a = urdf_point_a(&robot, &positions);
        let x = x_at[t];
        assert!(
            (a - x).norm() < 1e-6 * x.norm().max(1.0),
            "t = {t}: URDF {a}, model {x}"
        );
        checked += 1;
    }
    assert_eq!(checked, 1000);
    // the log carries the same URDF, as a message and as an attachment
    let (_, _, d) = all
        .iter()
        .find(|(tp, _, _)| tp == "/robot_description")
        .unwrap();
    assert_eq!(text(d, "data"), std::fs::read_to_string(&path).unwrap());
    // and the layout's URDF layer reads that topic and the joint states
    let layout: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(workspace_root().join("foxglove/skinbot-layout.json")).unwrap(),
    )
    .unwrap();
    let layers = layout["configById"]["3D!skinbot"]["layers"]
        .as_object()
        .unwrap();
    let urdf = layers
        .values()
        .find(|l| l["layerId"] == "foxglove.Urdf")
        .expect("a URDF layer");
    assert_eq!(urdf["sourceType"], "topic");
    assert_eq!(urdf["topic"], "/robot_description");
    assert_eq!(urdf["controlMode"], "jointStates");
    assert_eq!(urdf["jointStatesTopic"], "/joint_states");
}

#[test]
fn faults_and_the_run_are_events_with_their_time_ranges() {
    let dir = scratch("fox_events");
    let f = workspace_root().join("tests/fixtures/faulting.toml");
    let o = skinbot_with(&dir, "run", &f, &["--log-rate", "100"]);
    assert_eq!(o.code, 3, "{}", o.stderr);
    let all = messages(&dir.join("faulting.mcap"));
    let ns = |m: &DynamicMessage, k: &str| {
        let t = field(m, k);
        let t = t.as_message().unwrap();
        field(t, "seconds").as_i64().unwrap() as u64 * 1_000_000_000
            + field(t, "nanos").as_i32().unwrap() as u64
    };
    let events: Vec<(u64, BTreeMap<String, String>, u64, u64)> = all
        .iter()
        .filter(|(tp, _, _)| tp == "/events")
        .map(|(_, t, e)| {
            let meta = list(e, "metadata")
                .iter()
                .map(|kv| {
                    let kv = kv.as_message().unwrap();
                    (text(kv, "key"), text(kv, "value"))
                })
                .collect();
            (*t, meta, ns(e, "start_time"), ns(e, "end_time"))
        })
        .collect();
    let last_sample = all
        .iter()
        .filter(|(tp, _, _)| tp == "/robot/cartesian")
        .map(|(_, t, _)| *t)
        .max()
        .unwrap();
    let fault = events
        .iter()
        .find(|e| e.1["kind"] == "fault")
        .expect("a fault event");
    assert_eq!(fault.1["guard"], "pitch");
    assert!(fault.1["message"].contains("pitch"), "{:?}", fault.1);
    assert_eq!(
        (fault.2, fault.3),
        (fault.0, fault.0),
        "at the fault's time"
    );
    assert!(fault.0 >= last_sample && fault.0 - last_sample <= 10_000_000);
    let run = events
        .iter()
        .find(|e| e.1["kind"] == "run")
        .expect("a run event");
    assert_eq!(run.2, 0);
    assert_eq!(run.3, run.0);
    assert_eq!(run.1["completed"], "false");
    assert!(run.3 >= fault.0);
}
