//! The loop's running state (`closed_loop::time_domain::LoopState`) in the compact little-endian FMU-state
//! payload, read back with every length bounded and every number checked before anything is applied.

use crate::closed_loop::time_domain::LoopState;
use crate::fmi::model::{fmi_error, FmiError};
use crate::fmi::state_bytes::{StateReader, StateWriter};

pub(super) fn write_loop_state(w: &mut StateWriter, s: &LoopState) {
    w.u64(s.sample);
    for v in [&s.plant, &s.controller, &s.lags, &s.ring, &s.u_prev, &s.latched] {
        w.u32(v.len() as u32);
        w.f64s(v);
    }
    w.u32(s.band.len() as u32);
    for b in &s.band {
        w.u32(b.len() as u32);
        w.f64s(b);
    }
    w.u64(s.head as u64);
    for chunk in s.rng_seed.chunks(8) {
        w.u64(u64::from_le_bytes(chunk.try_into().expect("8 bytes")));
    }
    w.u64(s.rng_word_pos as u64);
    w.u64((s.rng_word_pos >> 64) as u64);
    match &s.pending_noise {
        None => w.u32(0),
        Some(n) => {
            w.u32(n.len() as u32);
            w.f64s(n);
        }
    }
}

/// Vectors in a loop state are at most this long (a corrupt length is refused before allocating).
const MAX_STATE_LEN: usize = 1 << 20;

fn read_vec(r: &mut StateReader, what: &str) -> Result<Vec<f64>, FmiError> {
    let n = r.u32(what)? as usize;
    if n > MAX_STATE_LEN {
        return Err(fmi_error(format!("FMU state: {what} claims {n} values")));
    }
    r.f64s(n, what)
}

pub(super) fn read_loop_state(r: &mut StateReader) -> Result<LoopState, FmiError> {
    let sample = r.u64("sample")?;
    let plant = read_vec(r, "plant states")?;
    let controller = read_vec(r, "controller states")?;
    let lags = read_vec(r, "lag states")?;
    let ring = read_vec(r, "delay line")?;
    let u_prev = read_vec(r, "held input")?;
    let latched = read_vec(r, "latched outputs")?;
    let nb = r.u32("band filters")? as usize;
    if nb > 1024 {
        return Err(fmi_error(format!("FMU state: {nb} band filters")));
    }
    let band = (0..nb)
        .map(|_| read_vec(r, "band filter"))
        .collect::<Result<Vec<_>, _>>()?;
    let head = r.u64("delay head")? as usize;
    let mut rng_seed = [0u8; 32];
    for k in 0..4 {
        rng_seed[8 * k..8 * k + 8].copy_from_slice(&r.u64("noise seed")?.to_le_bytes());
    }
    let lo = r.u64("noise position")? as u128;
    let hi = r.u64("noise position")? as u128;
    let np = r.u32("pending noise")? as usize;
    let pending_noise = if np == 0 {
        None
    } else {
        if np > MAX_STATE_LEN {
            return Err(fmi_error("FMU state: pending noise too long"));
        }
        Some(r.f64s(np, "pending noise")?)
    };
    let all = plant
        .iter()
        .chain(&controller)
        .chain(&lags)
        .chain(&ring)
        .chain(&u_prev)
        .chain(&latched);
    if all.chain(band.iter().flatten()).any(|v| !v.is_finite()) {
        return Err(fmi_error("FMU state holds non-finite loop states"));
    }
    Ok(LoopState {
        sample,
        plant,
        controller,
        band,
        lags,
        ring,
        head,
        u_prev,
        latched,
        rng_seed,
        rng_word_pos: lo | (hi << 64),
        pending_noise,
    })
}
