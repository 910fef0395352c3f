//! The property every controller step must have, written once and used by the crate's
//! property tests and by the `cargo fuzz` target (feature `fuzzing`): whatever the input,
//! a step returns a fault or finite numbers, never panics, and a faulted step leaves the
//! state as it was; the guarded model functions likewise.
//!
//! Inputs are 16 `f64` values (any bit pattern): q, q̇, x_d, ẋ_d, ẍ_d, and a sample period
//! in seconds for the BLF configuration (a period the configuration refuses is replaced by
//! 1 ms), plus a step count.

use core::fmt;

use nalgebra::Vector3;

use crate::reference::RefSample;
use crate::time::Period;
use crate::{BlfConfig, BlfGains, ControlInput, ControlOutput, Controller, ControllerState};
use crate::{FuzzyBasis, Model, Real, SmcConfig};

/// A broken promise: which one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Violation(pub &'static str);

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.0)
    }
}

/// Bytes to inputs: 16 little-endian `f64` (missing bytes are 0) and, from byte 128, a
/// step count in 1..=8 (1 when missing). The fuzz target's and the replay test's layout.
pub fn decode(data: &[u8]) -> ([f64; 16], usize) {
    let mut v = [0.0; 16];
    for (i, slot) in v.iter_mut().enumerate() {
        let mut b = [0u8; 8];
        for (j, x) in b.iter_mut().enumerate() {
            *x = data.get(i * 8 + j).copied().unwrap_or(0);
        }
        *slot = f64::from_le_bytes(b);
    }
    let steps = usize::from(data.get(128).copied().unwrap_or(0) % 8) + 1;
    (v, steps)
}

fn finite<T: Real>(v: &Vector3<T>) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn output_finite<T: Real>(o: &ControlOutput<T>) -> bool {
    finite(&o.tau) && finite(&o.fx) && finite(&o.estimate) && finite(&o.barrier)
}

/// Steps `ctl` `steps` times on `input`, checking the step contract each time.
fn steps_keep_contract<T: Real, C: Controller<T>>(
    ctl: &C,
    input: &ControlInput<T>,
    steps: usize,
) -> Result<(), Violation>
where
    C::State: PartialEq,
{
    let mut st = ctl.init_state();
    for _ in 0..steps {
        let before = st;
        match ctl.step(&mut st, input) {
            Ok(o) => {
                if !output_finite(&o) {
                    return Err(Violation("a step returned a non-finite output"));
                }
                if st.last_tau() != o.tau {
                    return Err(Violation("last_tau is not the torque just returned"));
                }
            }
            Err(_) => {
                if st != before {
                    return Err(Violation("a faulted step changed the state"));
                }
            }
        }
    }
    Ok(())
}

/// The property at one input, for one scalar type.
pub fn check_step<T: Real>(v: &[f64; 16], steps: usize) -> Result<(), Violation> {
    let x = |i: usize| -> T { crate::c(v.get(i).copied().unwrap_or(0.0)) };
    let v3 = |i: usize| Vector3::new(x(i), x(i + 1), x(i + 2));
    let input = ControlInput {
        q: v3(0),
        qd: v3(3),
        reference: RefSample {
            pos: v3(6),
            vel: v3(9),
            acc: v3(12),
        },
    };
    let m = Model::<T>::paper();
    let period = Period::from_secs_f64(v.get(15).copied().unwrap_or(0.0)).unwrap_or(Period::PAPER);
    let blf = BlfConfig::try_new(m, BlfGains::paper(), FuzzyBasis::paper(), period)
        .map_err(|_| Violation("the paper's gains were refused"))?;
    steps_keep_contract(&blf, &input, steps)?;
    let mut st = blf.init_state();
    if blf.step(&mut st, &input).is_ok() && !st.theta().iter().all(|w| w.is_finite()) {
        return Err(Violation("θ became non-finite"));
    }
    let smc = SmcConfig::paper(m).map_err(|_| Violation("the paper's SMC gains were refused"))?;
    steps_keep_contract(&smc, &input, steps)?;
    if let Ok(cd) = m.cartesian(&input.q, &input.qd) {
        let all = cd
            .mass
            .iter()
            .chain(cd.coriolis.iter())
            .chain(cd.gravity.iter())
            .chain(cd.jacobian_inv.iter())
            .all(|w| w.is_finite());
        if !all {
            return Err(Violation(
                "cartesian dynamics granted with a non-finite entry",
            ));
        }
    }
    if let Ok(ji) = m.jacobian_inv(&input.q) {
        if !ji.iter().all(|w| w.is_finite()) {
            return Err(Violation("J⁻¹ granted with a non-finite entry"));
        }
    }
    if let Ok(q) = m.inverse(&input.reference.pos) {
        if !finite(&q) || m.check_q(&q).is_err() {
            return Err(Violation(
                "inverse kinematics granted a q outside the guards",
            ));
        }
    }
    Ok(())
}

/// The property in `f64` and `f32`.
pub fn check_both(v: &[f64; 16], steps: usize) -> Result<(), Violation> {
    check_step::<f64>(v, steps)?;
    check_step::<f32>(v, steps)
}
