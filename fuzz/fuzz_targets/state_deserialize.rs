//! The FMU-state deserializer of the shared layer (fmi2DeSerializeFMUstate),
//! on OmibUpfc. Any bytes are refused with an error or restore a state; a
//! restored state serializes back to a fixed point and can be set and used
//! (getters, a step) without a panic.
//!
//! The first byte chooses how the rest is used:
//! * 0: the raw buffer (header, GUID, length and checksum checks);
//! * 1: the payload, framed with a correct header and checksum, so the
//!   payload parser (machine state, environment, variables, model state) is
//!   reached;
//! * 2: byte 1 picks a valid serialized state, the rest are edits
//!   (offset u16, byte) of its payload, re-framed with a correct checksum;
//! * 3: like 2 without fixing the checksum: must be refused unless unchanged.
#![no_main]

#[path = "../src/omib.rs"]
mod omib;

use fmu_export::{state, Instance, MachineState, Status, VarTable};
use libfuzzer_sys::fuzz_target;
use omib_upfc::{OmibUpfc, Vars};
use std::sync::OnceLock;

fn valid() -> &'static [Vec<u8>] {
    static V: OnceLock<Vec<Vec<u8>>> = OnceLock::new();
    V.get_or_init(omib::valid_states)
}

fn edited(data: &[u8], fix_checksum: bool) -> Option<(Vec<u8>, bool)> {
    let (&pick, edits) = data.split_first()?;
    let base = &valid()[pick as usize % valid().len()];
    let payload = state::unframe(Vars::GUID, Vars::LAYOUT_HASH, base).expect("a valid state");
    let offset = base.len() - 8 - payload.len();
    let mut buf = base.clone();
    for e in edits.chunks_exact(3) {
        let at = u16::from_le_bytes([e[0], e[1]]) as usize;
        if fix_checksum {
            let p = offset + at % payload.len();
            buf[p] ^= e[2];
        } else {
            let p = at % buf.len();
            buf[p] ^= e[2];
        }
    }
    let changed = buf != *base;
    if fix_checksum {
        let p = buf[offset..offset + payload.len()].to_vec();
        buf = state::frame(Vars::GUID, Vars::LAYOUT_HASH, &p);
    }
    Some((buf, changed))
}

fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let (bytes, must_refuse) = match mode % 4 {
        0 => (rest.to_vec(), false),
        1 => (state::frame(Vars::GUID, Vars::LAYOUT_HASH, rest), false),
        2 => match edited(rest, true) {
            Some((b, _)) => (b, false),
            None => return,
        },
        _ => match edited(rest, false) {
            Some((b, changed)) => (b, changed),
            None => return,
        },
    };
    let mut inst = omib::instance();
    let snap = match inst.deserialize(&bytes) {
        Ok(s) => s,
        Err(s) => {
            assert_eq!(s, Status::Error);
            return;
        }
    };
    assert!(
        !must_refuse,
        "a corrupted state with a stale checksum was accepted"
    );
    // A second round trip is exact.
    let once = Instance::<OmibUpfc>::serialize(&snap);
    let again = inst
        .deserialize(&once)
        .expect("re-serialized state refused");
    assert_eq!(
        once,
        Instance::<OmibUpfc>::serialize(&again),
        "round trip not a fixed point"
    );

    // Restore it and use it: no call may panic.
    let st = inst.set_fmu_state(&snap);
    assert_eq!(st, Status::Ok);
    // A restored Fatal state (accepted by the deserializer) refuses every call.
    if inst.machine_state() == MachineState::Fatal {
        return;
    }
    assert_eq!(omib::serialize(&inst), once);
    let vrs: Vec<u32> = Vars::variables().iter().map(|v| v.vr).collect();
    let mut reals = vec![0.0; vrs.len()];
    let mut bools = vec![false; vrs.len()];
    for v in &vrs {
        inst.get_real(std::slice::from_ref(v), &mut reals[..1]);
        inst.get_boolean(std::slice::from_ref(v), &mut bools[..1]);
    }
    let t = inst.time();
    inst.do_step(t, 1e-3);
    inst.get_real(&vrs[..1], &mut reals[..1]);
    inst.terminate();
    inst.reset();
});
