//! The two encodings of a log, and each message's schema in each.
//!
//! - `protobuf` (the default): messages are protobuf; the `foxglove.*` schemas are the
//!   FileDescriptorSets the `foxglove` crate ships, the `skinbot.*` ones are compiled from
//!   `proto/skinbot.proto` (`proto/skinbot.fds`, checked against the `.proto` by a test).
//! - `json`, for reading a log by eye: messages are JSON; the `foxglove.*` schemas are
//!   Foxglove's published JSON schemas, the `skinbot.*` ones are in `schemas/`.

use std::borrow::Cow;

use foxglove::messages::{
    line_primitive, log, packed_element_field, scene_entity_deletion, Event, FrameTransforms, Grid,
    JointStates, Log, SceneUpdate,
};
use serde_json::Value;

use crate::error::{Io, Result};
use crate::messages::{
    Adhesion, Cartesian, Controller, Gait, JointState, PhaseEnd, Pil, RobotDescription,
    StaticMargin,
};

/// How the messages of a log are encoded.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Encoding {
    /// Protobuf, with the schemas as protobuf FileDescriptorSets (compact; the default).
    #[default]
    Protobuf,
    /// JSON, with JSON schemas (readable by eye; the paper's log is 1.2 times larger and
    /// 3 times slower to write).
    Json,
}

impl Encoding {
    /// The MCAP message encoding.
    pub fn message_encoding(self) -> &'static str {
        match self {
            Encoding::Protobuf => "protobuf",
            Encoding::Json => "json",
        }
    }

    /// The MCAP schema encoding.
    pub fn schema_encoding(self) -> &'static str {
        match self {
            Encoding::Protobuf => "protobuf",
            Encoding::Json => "jsonschema",
        }
    }

    /// The encoding of a channel whose MCAP message encoding is `name`; an error for one
    /// skinbot does not write.
    pub fn of_message(name: &str) -> Result<Encoding> {
        [Encoding::Protobuf, Encoding::Json]
            .into_iter()
            .find(|e| e.message_encoding() == name)
            .ok_or_else(|| {
                crate::Error::Input(format!(
                    "message encoding {name:?}: skinbot writes protobuf or json"
                ))
            })
    }
}

/// The FileDescriptorSet of `proto/skinbot.proto` (with `google/protobuf/timestamp.proto`).
pub const SKINBOT_FDS: &[u8] = include_bytes!("../proto/skinbot.fds");

/// The FileDescriptorSet of `proto/skinbot_walk.proto`: a walk's plan (`skinbot.StaticMargin`).
pub const SKINBOT_WALK_FDS: &[u8] = include_bytes!("../proto/skinbot_walk.fds");

/// A message the log writes: its schema in each encoding, and its encoder.
pub(crate) trait LogMessage {
    /// The schema name (`skinbot.JointState`, `foxglove.SceneUpdate`, ...).
    const NAME: &'static str;
    /// The schema data in `encoding`.
    fn schema(encoding: Encoding) -> Cow<'static, [u8]>;
    /// Appends the message, encoded, to `buf`.
    fn encode_to(&self, encoding: Encoding, buf: &mut Vec<u8>) -> Result<()>;
}

macro_rules! skinbot_message {
    ($t:ty, $name:literal, $json:literal) => {
        skinbot_message!($t, $name, $json, SKINBOT_FDS);
    };
    ($t:ty, $name:literal, $json:literal, $fds:expr) => {
        impl LogMessage for $t {
            const NAME: &'static str = $name;
            fn schema(encoding: Encoding) -> Cow<'static, [u8]> {
                match encoding {
                    Encoding::Protobuf => Cow::Borrowed($fds),
                    Encoding::Json => Cow::Borrowed(include_bytes!(concat!("../schemas/", $json))),
                }
            }
            fn encode_to(&self, encoding: Encoding, buf: &mut Vec<u8>) -> Result<()> {
                match encoding {
                    // the same bytes as prost::Message::encode (tested)
                    Encoding::Protobuf => crate::wire::Wire::wire(self, buf),
                    Encoding::Json => serde_json::to_writer(buf, self).io()?,
                }
                Ok(())
            }
        }
    };
}

skinbot_message!(Gait, "skinbot.Gait", "skinbot.Gait.json");
skinbot_message!(PhaseEnd, "skinbot.PhaseEnd", "skinbot.PhaseEnd.json");
skinbot_message!(JointState, "skinbot.JointState", "skinbot.JointState.json");
skinbot_message!(Cartesian, "skinbot.Cartesian", "skinbot.Cartesian.json");
skinbot_message!(Controller, "skinbot.Controller", "skinbot.Controller.json");
skinbot_message!(Adhesion, "skinbot.Adhesion", "skinbot.Adhesion.json");
skinbot_message!(Pil, "skinbot.Pil", "skinbot.Pil.json");
skinbot_message!(
    StaticMargin,
    "skinbot.StaticMargin",
    "skinbot.StaticMargin.json",
    SKINBOT_WALK_FDS
);
skinbot_message!(
    RobotDescription,
    "skinbot.RobotDescription",
    "skinbot.RobotDescription.json"
);

macro_rules! foxglove_message {
    ($t:ty, $name:literal, $json:literal) => {
        impl LogMessage for $t {
            const NAME: &'static str = $name;
            fn schema(encoding: Encoding) -> Cow<'static, [u8]> {
                match encoding {
                    Encoding::Protobuf => <$t as foxglove::Encode>::get_schema()
                        .map(|s| s.data)
                        .unwrap_or_default(),
                    Encoding::Json => {
                        Cow::Borrowed(include_bytes!(concat!("../schemas/foxglove/", $json)))
                    }
                }
            }
            fn encode_to(&self, encoding: Encoding, buf: &mut Vec<u8>) -> Result<()> {
                match encoding {
                    Encoding::Protobuf => prost::Message::encode(self, buf).io()?,
                    Encoding::Json => {
                        let mut v = serde_json::to_value(self).io()?;
                        foxglove_json(&mut v);
                        serde_json::to_writer(buf, &v).io()?;
                    }
                }
                Ok(())
            }
        }
    };
}

foxglove_message!(
    FrameTransforms,
    "foxglove.FrameTransforms",
    "FrameTransforms.json"
);
foxglove_message!(SceneUpdate, "foxglove.SceneUpdate", "SceneUpdate.json");
foxglove_message!(Grid, "foxglove.Grid", "Grid.json");
foxglove_message!(Log, "foxglove.Log", "Log.json");
foxglove_message!(JointStates, "foxglove.JointStates", "JointStates.json");
foxglove_message!(Event, "foxglove.Event", "Event.json");

/// The `foxglove` crate's JSON in Foxglove's JSON conventions. It writes an enum by its name
/// (`"LINE_STRIP"`) and an unset optional field as `null`; Foxglove's JSON schemas, and the
/// app, take an enum's number and leave an unset field out. The enums of the messages skinbot
/// writes are `type` (a line primitive's, a deletion's, a grid field's) and `level` (a
/// log's); their names are distinct.
pub(crate) fn foxglove_json(v: &mut Value) {
    match v {
        Value::Object(map) => {
            map.retain(|_, value| !value.is_null());
            for (key, value) in map.iter_mut() {
                if let (true, Value::String(name)) = (key == "type" || key == "level", &*value) {
                    let number = line_primitive::Type::from_str_name(name)
                        .map(|t| t as i32)
                        .or_else(|| {
                            scene_entity_deletion::Type::from_str_name(name).map(|t| t as i32)
                        })
                        .or_else(|| log::Level::from_str_name(name).map(|t| t as i32))
                        .or_else(|| {
                            packed_element_field::NumericType::from_str_name(name).map(|t| t as i32)
                        });
                    if let Some(n) = number {
                        *value = Value::from(n);
                    }
                } else {
                    foxglove_json(value);
                }
            }
        }
        Value::Array(items) => items.iter_mut().for_each(foxglove_json),
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use foxglove::messages::{Color, LinePrimitive, SceneEntity};

    /// `proto/skinbot.fds` and `proto/skinbot_walk.fds` are what protox compiles from their
    /// `.proto` today (`SKINBOT_BLESS=1 cargo test -p skinbot-log fds` rewrites them after an
    /// edit).
    #[test]
    fn fds_is_compiled_from_the_proto() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/proto");
        for (name, have) in [("skinbot", SKINBOT_FDS), ("skinbot_walk", SKINBOT_WALK_FDS)] {
            let fds = protox::Compiler::new([dir])
                .unwrap()
                .include_imports(true)
                .open_file(format!("{name}.proto"))
                .unwrap()
                .encode_file_descriptor_set();
            if std::env::var_os("SKINBOT_BLESS").is_some() {
                std::fs::write(format!("{dir}/{name}.fds"), &fds).unwrap();
                continue;
            }
            assert!(
                fds == have,
                "proto/{name}.fds is stale: run SKINBOT_BLESS=1 cargo test -p skinbot-log fds"
            );
        }
    }

    /// Every field of every Rust message is in the descriptor with the same tag and kind, and
    /// the other way round: prost-reflect decodes what prost wrote, with every field set,
    /// and finds each descriptor field present and no unknown field, at every depth.
    #[test]
    fn rust_types_match_the_descriptor() {
        use crate::messages::{time, Joint, Xyz};
        use prost::Message as _;
        use prost_reflect::{DescriptorPool, DynamicMessage, ReflectMessage, Value as V};
        fn complete(m: &DynamicMessage, path: &str) {
            assert_eq!(
                m.unknown_fields().count(),
                0,
                "{path}: a field not in the .proto"
            );
            for f in m.descriptor().fields() {
                let at = format!("{path}.{}", f.name());
                assert!(m.has_field(&f), "{at}: in the .proto, not written");
                if let V::Message(inner) = &*m.get_field(&f) {
                    complete(inner, &at);
                }
            }
        }
        let pool = DescriptorPool::decode(SKINBOT_FDS).unwrap();
        let decode = |name: &str, bytes: Vec<u8>| {
            let d = pool.get_message_by_name(name).unwrap();
            DynamicMessage::decode(d, bytes.as_slice()).unwrap()
        };
        let (v, j) = (
            Xyz {
                x: 1.5,
                y: -2.0,
                z: 3.25,
            },
            Joint {
                r: 0.5,
                s: 7.0,
                p: -1.0,
            },
        );
        let ts = time(3_000_000_007);
        let c = Controller {
            timestamp: ts,
            controller: "smc".into(),
            fx: v,
            barrier: v,
            estimate: v,
            damping: v,
            switching: v,
            f_true: v,
            v1: 0.5,
            barrier_usage: v,
            b: v,
            minus_b: v,
            theta_norm: 7.0,
            alpha_virtual: v,
            slope_deg: 30.0,
        };
        let m = decode("skinbot.Controller", c.encode_to_vec());
        complete(&m, "Controller");
        assert_eq!(
            m.get_field_by_name("controller").unwrap().as_str(),
            Some("smc")
        );
        assert_eq!(*m.get_field_by_name("slope_deg").unwrap(), V::F32(30.0));
        let fx = m.get_field_by_name("fx").unwrap();
        assert_eq!(
            *fx.as_message().unwrap().get_field_by_name("z").unwrap(),
            V::F32(3.25)
        );
        let t = m.get_field_by_name("timestamp").unwrap();
        let t = t.as_message().unwrap();
        assert_eq!(*t.get_field_by_name("seconds").unwrap(), V::I64(3));
        assert_eq!(*t.get_field_by_name("nanos").unwrap(), V::I32(7));
        let js = JointState {
            timestamp: ts,
            q: j,
            qd: j,
            tau: j,
        };
        let m = decode("skinbot.JointState", js.encode_to_vec());
        complete(&m, "JointState");
        let q = m.get_field_by_name("q").unwrap();
        assert_eq!(
            *q.as_message().unwrap().get_field_by_name("s").unwrap(),
            V::F32(7.0)
        );
        let ca = Cartesian {
            timestamp: ts,
            x: v,
            xdot: v,
            x_d: v,
            xdot_d: v,
            e1: v,
            e2: v,
        };
        complete(
            &decode("skinbot.Cartesian", ca.encode_to_vec()),
            "Cartesian",
        );
        let ad = crate::messages::Adhesion {
            timestamp: ts,
            normal_force: 1.0,
            margin: 0.5,
            limit: "tip".into(),
            detach: 0.1,
            slip: 0.2,
            tip: 0.3,
            twist: 0.4,
            shear: 0.6,
            force: v,
            moment: v,
        };
        complete(&decode("skinbot.Adhesion", ad.encode_to_vec()), "Adhesion");
        let g = Gait {
            timestamp: ts,
            phase: 3,
            mover: "outer".into(),
            segment: "travel".into(),
            inner_attached: true,
            outer_attached: true,
            clearance: 0.01,
            foot: v,
            holder_s: 0.5,
            holder_phi_deg: 45.0,
            alpha_deg: 45.0,
            target_s: 0.7,
            target_phi_deg: 46.0,
        };
        let m = decode("skinbot.Gait", g.encode_to_vec());
        complete(&m, "Gait");
        assert_eq!(*m.get_field_by_name("phase").unwrap(), V::U32(3));
        assert_eq!(
            *m.get_field_by_name("outer_attached").unwrap(),
            V::Bool(true)
        );
        let p = PhaseEnd {
            timestamp: ts,
            phase: 1,
            mover: "inner".into(),
            completed: true,
            fault: "none".into(),
            holder_s: 1.0,
            holder_phi_deg: 2.0,
            alpha_deg: 3.0,
            target_s: 4.0,
            target_phi_deg: 5.0,
            end_s: 6.0,
            end_phi_deg: 7.0,
            step_length: 8.0,
            duration_s: 9.0,
            e1_min: v,
            e1_max: v,
            clearance_min: 10.0,
            skin_contact_s: 11.0,
            adhesion_margin_min: 12.0,
            adhesion_limit: "tip".into(),
            landing_tilt_deg: 13.0,
            end_error: 14.0,
            fuselage_radius: 15.0,
            scenario: "walk".into(),
        };
        let m = decode("skinbot.PhaseEnd", p.encode_to_vec());
        complete(&m, "PhaseEnd");
        assert_eq!(
            *m.get_field_by_name("fuselage_radius").unwrap(),
            V::F64(15.0)
        );
        assert_eq!(*m.get_field_by_name("end_error").unwrap(), V::F64(14.0));
    }

    /// The walk's margin map: every field in the descriptor, its arrays in f64.
    #[test]
    fn the_static_margin_matches_its_descriptor() {
        use prost::Message as _;
        use prost_reflect::{DescriptorPool, DynamicMessage, ReflectMessage, Value as V};
        let m = crate::messages::StaticMargin {
            timestamp: crate::messages::time(0),
            phi_deg: vec![0.0, 1.0],
            margin: vec![0.75, 0.1 + 0.2],
            limit: vec!["tip".into(), "slip".into()],
            inspection: true,
            margin_min: 0.2,
        };
        let pool = DescriptorPool::decode(SKINBOT_WALK_FDS).unwrap();
        let d = pool.get_message_by_name("skinbot.StaticMargin").unwrap();
        let back = DynamicMessage::decode(d, m.encode_to_vec().as_slice()).unwrap();
        assert_eq!(back.unknown_fields().count(), 0);
        for f in back.descriptor().fields() {
            assert!(
                back.has_field(&f),
                "{}: in the .proto, not written",
                f.name()
            );
        }
        let margins = back.get_field_by_name("margin").unwrap();
        let V::List(margins) = &*margins else {
            panic!("{margins:?}")
        };
        // the f64 itself, not its f32 rounding
        assert_eq!(margins[1], V::F64(0.1 + 0.2));
        let mut buf = Vec::new();
        crate::wire::Wire::wire(&m, &mut buf);
        assert_eq!(buf, m.encode_to_vec());
    }

    /// JSON carries enum numbers, as Foxglove's JSON schemas say, not the crate's names, and
    /// leaves an unset optional field out rather than writing null.
    #[test]
    fn json_enums_are_numbers() {
        let upd = SceneUpdate {
            entities: vec![SceneEntity {
                lines: vec![LinePrimitive {
                    r#type: line_primitive::Type::LineList as i32,
                    color: Some(Color::default()),
                    ..Default::default()
                }],
                ..Default::default()
            }],
            ..Default::default()
        };
        let mut buf = Vec::new();
        upd.encode_to(Encoding::Json, &mut buf).unwrap();
        let v: Value = serde_json::from_slice(&buf).unwrap();
        assert_eq!(v["entities"][0]["lines"][0]["type"], 2);
        let l = Log {
            level: log::Level::Warning as i32,
            ..Default::default()
        };
        let mut buf = Vec::new();
        l.encode_to(Encoding::Json, &mut buf).unwrap();
        let v: Value = serde_json::from_slice(&buf).unwrap();
        assert_eq!(v["level"], 3);
        assert!(v.get("timestamp").is_none(), "{v}");
        let js = JointStates {
            joints: vec![foxglove::messages::JointState {
                name: "slide".into(),
                position: Some(0.5),
                ..Default::default()
            }],
            ..Default::default()
        };
        let mut buf = Vec::new();
        js.encode_to(Encoding::Json, &mut buf).unwrap();
        let v: Value = serde_json::from_slice(&buf).unwrap();
        assert_eq!(
            v["joints"][0],
            serde_json::json!({"name": "slide", "position": 0.5})
        );
    }
}
