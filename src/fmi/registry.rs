//! The live instances of the process: which component handles are valid right now. The ABI
//! looks every handle up here before it touches memory, so a stale, foreign or garbage pointer
//! (a second fmi2FreeInstance, a pointer from another library) is refused without a read.
//!
//! Handles are never reused: each instance gets a fresh number (not its address), so freeing a
//! stale handle can never free a new instance that the allocator placed at the old address.
//! This process-wide table is bookkeeping of the ABI, not model state: instances share nothing.
//!
//! Every FMI call looks its handle up, so the lookup is two atomic loads, no lock: a handle
//! names its slot, and the slot holds the handle currently live in it. (A mutex-guarded map
//! measured 28 ns per lookup, a third of a whole master cycle on DwtRig.)

use std::sync::atomic::{AtomicUsize, Ordering};

/// At most this many instances live at once in one process.
pub const MAX_LIVE: usize = 4096;
const SLOT_BITS: u32 = 12; // MAX_LIVE = 2^12
/// Low bits kept zero so a handle looks like an aligned pointer.
const ALIGN_BITS: u32 = 4;
/// A slot being filled: no handle has this value (handles have a nonzero serial above the slot).
const RESERVED: usize = 1;

struct Slot {
    /// The handle live in this slot, 0 if free, RESERVED while being filled.
    handle: AtomicUsize,
    address: AtomicUsize,
}

#[allow(clippy::declare_interior_mutable_const)] // used only to initialise the array below
const EMPTY: Slot = Slot {
    handle: AtomicUsize::new(0),
    address: AtomicUsize::new(0),
};
static SLOTS: [Slot; MAX_LIVE] = [EMPTY; MAX_LIVE];
/// Serial number of the next handle; starts at 1 so no handle is 0 or RESERVED.
static SERIAL: AtomicUsize = AtomicUsize::new(1);

fn slot_of(handle: usize) -> Option<&'static Slot> {
    if handle & ((1 << ALIGN_BITS) - 1) != 0 {
        return None;
    }
    SLOTS.get((handle >> ALIGN_BITS) & (MAX_LIVE - 1))
}

/// Record a new instance; its handle, or None when MAX_LIVE instances are live.
pub fn register(address: usize) -> Option<usize> {
    register_with(|| address)
}

/// As `register`, with the address made only once a slot is free (so nothing is allocated
/// for an instance that cannot be registered).
pub fn register_with(address: impl FnOnce() -> usize) -> Option<usize> {
    for (i, slot) in SLOTS.iter().enumerate() {
        if slot
            .handle
            .compare_exchange(0, RESERVED, Ordering::AcqRel, Ordering::Relaxed)
            .is_ok()
        {
            let serial = SERIAL.fetch_add(1, Ordering::Relaxed);
            let handle = ((serial << SLOT_BITS) | i) << ALIGN_BITS;
            slot.address.store(address(), Ordering::Release);
            slot.handle.store(handle, Ordering::Release);
            return Some(handle);
        }
    }
    None
}

/// The address behind a live handle.
pub fn lookup(handle: usize) -> Option<usize> {
    let slot = slot_of(handle)?;
    if handle == 0 || slot.handle.load(Ordering::Acquire) != handle {
        return None;
    }
    let address = slot.address.load(Ordering::Acquire);
    // Still the same handle after reading the address: the two belong together.
    (slot.handle.load(Ordering::Acquire) == handle).then_some(address)
}

/// Forget a handle (fmi2FreeInstance); its address if it was live. Of two frees of one handle
/// only the first gets it.
pub fn unregister(handle: usize) -> Option<usize> {
    let slot = slot_of(handle)?;
    if handle == 0 {
        return None;
    }
    let address = slot.address.load(Ordering::Acquire);
    slot.handle
        .compare_exchange(handle, 0, Ordering::AcqRel, Ordering::Relaxed)
        .ok()
        .map(|_| address)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn handles_are_unique_and_die_with_their_instance() {
        let a = register(0x1000).unwrap();
        assert_eq!(unregister(a), Some(0x1000));
        let b = register(0x1000).unwrap(); // same address again, likely the same slot too
        assert_ne!(a, b);
        assert_eq!(unregister(a), None, "second free");
        assert_eq!(lookup(a), None);
        assert_eq!(lookup(b), Some(0x1000), "the new instance survives the stale free");
        for junk in [0, RESERVED, b + 1, b ^ (1 << 40), usize::MAX] {
            assert_eq!(lookup(junk), None, "{junk:#x}");
            assert_eq!(unregister(junk), None, "{junk:#x}");
        }
        assert_eq!(unregister(b), Some(0x1000));
    }
}
