//! The protocol and the fault contract, against skinbot-core's controllers stepped directly.

extern crate std;
use std::vec::Vec;

use nalgebra::Vector3;
use skinbot_core::{BlfConfig, ControlInput, Model, RefSample, SmcConfig};

use crate::*;

fn paper(kind: ControllerCode) -> Config {
    let m = Model::<f64>::paper();
    Config::of(
        kind,
        &BlfConfig::paper(m).unwrap(),
        &SmcConfig::paper(m).unwrap(),
    )
    .unwrap()
}

/// A sample near the paper's start (x_d(0) = [0.75, 0.75, 0.75]: q from the model).
fn sample(seq: u32) -> Sample {
    let m = Model::<f64>::paper();
    let q = m.inverse(&Vector3::new(0.751, 0.749, 0.751)).unwrap();
    let f = |v: [f64; 3]| v.map(|x| x as f32);
    Sample {
        seq,
        tick: seq - 1,
        q: f([q.x, q.y, q.z]),
        qd: [0.01, -0.02, 0.005],
        x_d: [0.75, 0.75, 0.75],
        xdot_d: [0.05 * seq as f32 * 1e-3, 0.0, -0.01],
        xddot_d: [0.0, 0.1, 0.0],
    }
}

fn wire(f: &Frame) -> Vec<u8> {
    let mut out = [0u8; MAX_WIRE];
    let n = encode(f, &mut out);
    out[..n].to_vec()
}

/// The segment of a framed frame: what lies between its two zeros.
fn seg(w: &[u8]) -> &[u8] {
    &w[1..w.len() - 1]
}

fn reply(st: &mut Station, segment: &[u8]) -> Frame {
    let mut out = [0u8; MAX_WIRE];
    let n = st.handle(segment, &mut NoMeter, &mut out);
    assert!(n > 0);
    decode(seg(&out[..n])).expect("the station's reply decodes")
}

fn command(st: &mut Station, segment: &[u8]) -> Command {
    match reply(st, segment) {
        Frame::Command(c) => c,
        other => panic!("not a command: {other:?}"),
    }
}

fn configured(kind: ControllerCode) -> Station {
    let mut st = Station::new();
    match reply(&mut st, seg(&wire(&Frame::Config(paper(kind))))) {
        Frame::ConfigReply(r) => assert!(r.ok && r.seq == 0),
        other => panic!("{other:?}"),
    }
    st
}

#[test]
fn every_frame_round_trips_at_its_documented_length() {
    let frames = [
        (Frame::Config(paper(ControllerCode::Smc)), CONFIG_LEN),
        (Frame::Sample(sample(7)), SAMPLE_LEN),
        (
            Frame::Command(Command {
                seq: 9,
                status: Status::Holding,
                code: Refusal::Crc as u8,
                tau: [1.5, -2.25, 0.0],
                cost: 2094,
                refused: 3,
            }),
            COMMAND_LEN,
        ),
        (
            Frame::ConfigReply(ConfigReply {
                seq: 4,
                ok: false,
                param: *b"k2\0\0\0\0\0\0\0\0\0\0\0\0\0\0",
                index: 1,
                value: 0.25,
            }),
            CONFIG_REPLY_LEN,
        ),
    ];
    for (f, len) in frames {
        let w = wire(&f);
        // framed by zeros, and no zero inside (COBS); one code byte more than the frame
        assert_eq!((w[0], w[w.len() - 1]), (0, 0));
        assert!(!seg(&w).contains(&0));
        assert_eq!(seg(&w).len(), len + 1);
        assert_eq!(decode(seg(&w)), Ok(f));
    }
    assert_eq!((SAMPLE_LEN, COMMAND_LEN, CONFIG_LEN), (74, 34, 198));
}

#[test]
fn every_single_bit_error_in_a_sample_is_refused() {
    let w = wire(&Frame::Sample(sample(3)));
    let body = seg(&w);
    for i in 0..body.len() {
        for bit in 0..8 {
            let mut bad = body.to_vec();
            bad[i] ^= 1 << bit;
            // a flip that makes a zero splits the frame in two: both halves are refused
            for part in bad.split(|b| *b == 0).filter(|p| !p.is_empty()) {
                assert!(decode(part).is_err(), "byte {i} bit {bit} accepted");
            }
        }
    }
}

#[test]
fn truncated_wrong_version_and_garbage_are_refused_by_name() {
    let w = wire(&Frame::Sample(sample(3)));
    let body = seg(&w);
    assert!(matches!(
        decode(&body[..body.len() - 3]),
        Err(Refusal::Crc | Refusal::Framing)
    ));
    // a frame of version 2 with a valid CRC: refused for its version
    let mut raw = std::vec![2u8, 0x02];
    raw.extend_from_slice(&[0u8; 68]);
    let crc = crc32fast::hash(&raw);
    raw.extend_from_slice(&crc.to_le_bytes());
    let mut enc = [0u8; 100];
    let n = cobs::try_encode(&raw, &mut enc).unwrap();
    assert_eq!(decode(&enc[..n]), Err(Refusal::Version));
    assert!(decode(b"hello, world").is_err());
    assert_eq!(decode(&[1u8; MAX_WIRE + 1]), Err(Refusal::TooLong));
}

#[test]
fn the_station_steps_the_controller_skinbot_core_steps() {
    for kind in [ControllerCode::BlfFuzzy, ControllerCode::Smc] {
        let mut st = configured(kind);
        let m = Model::<f32>::paper();
        let (mut blf, mut smc) = (BlfConfig::paper(m).unwrap(), SmcConfig::paper(m).unwrap());
        let (mut bs, mut ss) = (blf.init_state(), smc.init_state());
        let _ = (&mut blf, &mut smc);
        for seq in 1..=50 {
            let s = sample(seq);
            let v = |a: [f32; 3]| Vector3::new(a[0], a[1], a[2]);
            let input = ControlInput {
                q: v(s.q),
                qd: v(s.qd),
                reference: RefSample {
                    pos: v(s.x_d),
                    vel: v(s.xdot_d),
                    acc: v(s.xddot_d),
                },
            };
            let want = match kind {
                ControllerCode::BlfFuzzy => blf.step(&mut bs, &input).unwrap().tau,
                ControllerCode::Smc => smc.step(&mut ss, &input).unwrap().tau,
            };
            let c = command(&mut st, seg(&wire(&Frame::Sample(s))));
            assert_eq!((c.seq, c.status, c.code), (seq, Status::Ok, 0));
            assert_eq!(
                c.tau.map(f32::to_bits),
                [want.x, want.y, want.z].map(f32::to_bits)
            );
        }
    }
}

#[test]
fn the_fault_contract_holds_three_periods_then_stops() {
    let mut st = configured(ControllerCode::BlfFuzzy);
    let ok = command(&mut st, seg(&wire(&Frame::Sample(sample(1)))));
    assert_eq!(ok.status, Status::Ok);
    // three corrupt frames: each held with the last good torque
    let good = seg(&wire(&Frame::Sample(sample(2)))).to_vec();
    // a flipped bit in a data byte (COBS still valid): the CRC refuses it
    let bad = (0..good.len())
        .map(|i| {
            let mut b = good.clone();
            b[i] ^= 0x10;
            b
        })
        .find(|b| decode(b) == Err(Refusal::Crc))
        .unwrap();
    for n in 1..=MAX_HOLD {
        let c = command(&mut st, &bad);
        assert_eq!(
            (c.status, c.code, c.tau, c.seq, c.refused),
            (Status::Holding, Refusal::Crc as u8, ok.tau, 1, n)
        );
    }
    // a gap of three (seq 2, 3, 4 lost): the controller runs again
    let c = command(&mut st, seg(&wire(&Frame::Sample(sample(5)))));
    assert_eq!((c.status, c.seq), (Status::Ok, 5));
    // a late one: refused, held
    let c = command(&mut st, seg(&wire(&Frame::Sample(sample(4)))));
    assert_eq!(
        (c.status, c.code, c.seq),
        (Status::Holding, Refusal::Late as u8, 5)
    );
    // a burst of four lost frames (6..=9): stopped, zero torque, until the next configuration
    let c = command(&mut st, seg(&wire(&Frame::Sample(sample(10)))));
    assert_eq!(
        (c.status, c.code, c.tau),
        (Status::Stopped, Refusal::LinkLost as u8, [0.0; 3])
    );
    let c = command(&mut st, seg(&wire(&Frame::Sample(sample(11)))));
    assert_eq!((c.status, c.tau), (Status::Stopped, [0.0; 3]));
    let _ = reply(
        &mut st,
        seg(&wire(&Frame::Config(paper(ControllerCode::BlfFuzzy)))),
    );
    assert_eq!(
        command(&mut st, seg(&wire(&Frame::Sample(sample(1))))).status,
        Status::Ok
    );
    // four refused segments in a row stop it too
    for n in 1..=MAX_HOLD + 1 {
        let c = command(&mut st, b"\x05garbage");
        let want = if n > MAX_HOLD {
            Status::Stopped
        } else {
            Status::Holding
        };
        assert_eq!(c.status, want, "refusal {n}");
    }
}

#[test]
fn a_station_not_configured_or_badly_configured_stops() {
    let mut st = Station::new();
    let c = command(&mut st, seg(&wire(&Frame::Sample(sample(1)))));
    assert_eq!(
        (c.status, c.code),
        (Status::Stopped, Refusal::NotConfigured as u8)
    );
    let mut cfg = paper(ControllerCode::BlfFuzzy);
    cfg.model[0] = -1.0; // m1
    match reply(&mut st, seg(&wire(&Frame::Config(cfg)))) {
        Frame::ConfigReply(r) => assert!(!r.ok && r.param_name() == "m1" && r.value == -1.0),
        other => panic!("{other:?}"),
    }
    let mut cfg = paper(ControllerCode::BlfFuzzy);
    cfg.blf[4] = 0.25; // K2[1] <= 0.5
    match reply(&mut st, seg(&wire(&Frame::Config(cfg)))) {
        Frame::ConfigReply(r) => assert!(!r.ok && r.param_name() == "k2" && r.index == 1),
        other => panic!("{other:?}"),
    }
    assert_eq!(
        command(&mut st, seg(&wire(&Frame::Sample(sample(1))))).status,
        Status::Stopped
    );
}

#[test]
fn a_controller_fault_is_answered_with_its_last_good_torque() {
    let mut st = configured(ControllerCode::BlfFuzzy);
    let ok = command(&mut st, seg(&wire(&Frame::Sample(sample(1)))));
    assert_eq!(ok.status, Status::Ok);
    // 2 cm off the reference: the barrier (b = 5 mm) is reached, the controller faults
    let mut far = sample(2);
    far.x_d[0] += 0.02;
    let c = command(&mut st, seg(&wire(&Frame::Sample(far))));
    assert_eq!((c.status, c.code, c.seq), (Status::Fault, 5, 2));
    assert_eq!(fault_guard(c.code), "barrier");
    assert_eq!(c.tau, ok.tau);
    // a fault is not a refusal: the next sample runs
    let c = command(&mut st, seg(&wire(&Frame::Sample(sample(3)))));
    assert_eq!((c.status, c.refused), (Status::Ok, 0));
}
