//! The live instances of the process: which component handles are valid right now. The ABI
//! looks every handle up here before it touches memory, so a stale, foreign or garbage pointer
//! (a second fmi2FreeInstance, a pointer from another library) is refused without a read.
//!
//! Handles are never reused: each instance gets a fresh number (not its address), so freeing a
//! stale handle can never free a new instance that the allocator placed at the old address.
//! This process-wide table is bookkeeping of the ABI, not model state: instances share nothing.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, MutexGuard};

/// handle → address of the boxed instance.
static LIVE: Mutex<BTreeMap<usize, usize>> = Mutex::new(BTreeMap::new());

/// Handles look like aligned pointers in a range no allocator hands out first, are never 0.
const HANDLE_BASE: usize = 0x4457_0000_0000;
const HANDLE_STRIDE: usize = 16;
static NEXT: AtomicUsize = AtomicUsize::new(0);

fn live() -> MutexGuard<'static, BTreeMap<usize, usize>> {
    // A panic never happens while the lock is held (only map operations), but if one did the
    // map is still consistent: go on with it.
    LIVE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Record a new instance; its handle.
pub fn register(address: usize) -> usize {
    let n = NEXT.fetch_add(1, Ordering::Relaxed);
    let handle = HANDLE_BASE.wrapping_add(n.wrapping_mul(HANDLE_STRIDE));
    live().insert(handle, address);
    handle
}

/// The address behind a live handle.
pub fn lookup(handle: usize) -> Option<usize> {
    live().get(&handle).copied()
}

/// Forget a handle (fmi2FreeInstance); its address if it was live. Of two frees of one handle
/// only the first gets it.
pub fn unregister(handle: usize) -> Option<usize> {
    live().remove(&handle)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn handles_are_unique_and_die_with_their_instance() {
        let a = register(0x1000);
        let b = register(0x1000); // same address again, as after a free and a new allocation
        assert_ne!(a, b);
        assert_eq!(lookup(a), Some(0x1000));
        assert_eq!(unregister(a), Some(0x1000));
        assert_eq!(unregister(a), None, "second free");
        assert_eq!(lookup(a), None);
        assert_eq!(lookup(b), Some(0x1000), "the new instance survives the stale free");
        assert_eq!(lookup(0), None);
        assert_eq!(unregister(b), Some(0x1000));
    }
}
