//! The process-wide limit of live instances (src/fmi/registry.rs, MAX_LIVE = 4096): one more
//! fmi2Instantiate returns NULL with an error naming the limit, and freeing one makes room again.
//! Its own test binary: it fills the process's registry, which would starve tests running beside it.

#[path = "it/common/mod.rs"]
mod common;

use common::{fmu_dir, LogSink};
use dwt::fmi::registry::{self, MAX_LIVE};

#[test]
fn one_instance_past_the_limit_is_refused_with_a_message() {
    assert_eq!(MAX_LIVE, 4096, "docs/fmu.md states 4096");
    let fd = fmu_dir("paper-plate", &[]);
    let sink = LogSink::default();
    let real = common::instantiate_raw(&fd, &sink, "first", &fd.guid);
    assert!(!real.is_null());
    // the other slots taken by placeholders (never looked up): the registry is full
    let mut held = Vec::new();
    while let Some(h) = registry::register(0x1000) {
        held.push(h);
    }
    assert_eq!(held.len() + 1, MAX_LIVE);
    let refused = common::instantiate_raw(&fd, &sink, "one too many", &fd.guid);
    assert!(refused.is_null());
    assert!(
        sink.contains("fmi2Instantiate: 4096 instances are live in this process, the most it serves; free one first"),
        "{}",
        sink.dump()
    );
    unsafe { dwt::fmi::ffi::fmi2FreeInstance(real) };
    let again = common::instantiate_raw(&fd, &sink, "after a free", &fd.guid);
    assert!(!again.is_null(), "{}", sink.dump());
    unsafe { dwt::fmi::ffi::fmi2FreeInstance(again) };
    for h in held {
        assert_eq!(registry::unregister(h), Some(0x1000));
    }
}
