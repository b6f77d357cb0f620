//! Helpers the integration tests share: for tests that drive the FMI ABI in-process, a resources
//! directory for a case and a logger that records messages; the seed-grouped standard error and a
//! command's JSON warnings.
#![allow(dead_code)]

use dwt::fmi::types::*;
use std::ffi::{CStr, CString};
use std::path::PathBuf;
use std::sync::Mutex;

pub struct FmuDir {
    pub dir: tempfile::TempDir,
    pub guid: String,
    pub interface: dwt::fmi::FmuInterface,
}

impl FmuDir {
    pub fn resources(&self) -> PathBuf {
        self.dir.path().join("resources")
    }

    pub fn resource_uri(&self) -> CString {
        CString::new(format!("file://{}", self.resources().display())).unwrap()
    }

    pub fn vr(&self, name: &str) -> u32 {
        self.interface
            .variables
            .by_name(name)
            .unwrap_or_else(|| panic!("no variable {name}"))
            .value_reference
    }
}

/// Write resources/ for a built-in case (with overrides) into a temporary directory.
pub fn fmu_dir(case: &str, sets: &[&str]) -> FmuDir {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let lc = dwt::case::load(case, &sets).unwrap();
    let design = dwt::pipeline::rig_design(&lc).unwrap();
    let res = dwt::fmi::FmuResources::rig(design);
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("resources")).unwrap();
    std::fs::write(
        dir.path().join("resources").join(dwt::fmi::resources::RESOURCE_FILE),
        res.to_json(),
    )
    .unwrap();
    let interface = res.interface().unwrap();
    FmuDir {
        guid: interface.guid.clone(),
        dir,
        interface,
    }
}

/// Messages the FMU sent to the logger, collected through componentEnvironment.
#[derive(Default)]
pub struct LogSink {
    pub messages: Mutex<Vec<(i32, String)>>,
}

impl LogSink {
    pub fn contains(&self, needle: &str) -> bool {
        self.messages.lock().unwrap().iter().any(|(_, m)| m.contains(needle))
    }

    pub fn dump(&self) -> String {
        self.messages
            .lock()
            .unwrap()
            .iter()
            .map(|(s, m)| format!("[{s}] {m}"))
            .collect::<Vec<_>>()
            .join("\n")
    }
}

/// The logger. Rust cannot define a C-variadic function on stable, so this takes the one
/// argument the FMU passes after "%s"; on x86-64 System V a variadic call with pointer
/// arguments passes them exactly like this non-variadic signature (test code, linux64 only).
unsafe extern "C" fn record(
    env: fmi2ComponentEnvironment,
    _name: fmi2String,
    status: fmi2Status,
    _cat: fmi2String,
    fmt: fmi2String,
    msg: fmi2String,
) {
    let sink = &*(env as *const LogSink);
    let fmt = CStr::from_ptr(fmt).to_string_lossy().into_owned();
    let text = if fmt == "%s" {
        CStr::from_ptr(msg).to_string_lossy().into_owned()
    } else {
        format!("unexpected format {fmt}")
    };
    sink.messages.lock().unwrap().push((status, text));
}

/// fmi2Instantiate for co-simulation with the sink as logger; NULL when refused.
pub fn instantiate_raw(fd: &FmuDir, sink: &LogSink, name: &str, guid: &str) -> fmi2Component {
    let cb = callbacks(sink);
    let name = CString::new(name).unwrap();
    let guid = CString::new(guid).unwrap();
    let uri = fd.resource_uri();
    // SAFETY: all strings and the callbacks outlive the call; the FMU copies what it keeps.
    unsafe {
        dwt::fmi::ffi::fmi2Instantiate(
            name.as_ptr(),
            FMI2_CO_SIMULATION,
            guid.as_ptr(),
            uri.as_ptr(),
            &cb,
            0,
            0,
        )
    }
}

pub fn callbacks(sink: &LogSink) -> fmi2CallbackFunctions {
    callbacks_with(record, sink as *const LogSink as *mut libc::c_void)
}

/// A logger that reads the one argument the FMU passes after its "%s" format, as a fixed-arity function.
pub type FixedLogger =
    unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, fmi2String);

/// Callbacks with `logger` (called with `env`) and no memory functions.
pub fn callbacks_with(logger: FixedLogger, env: *mut libc::c_void) -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        // SAFETY: see `record`: the FMU always logs with format "%s" and one string argument.
        logger: Some(unsafe {
            std::mem::transmute::<
                FixedLogger,
                unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...),
            >(logger)
        }),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: env,
    }
}

/// Lines of stderr other than progress (the "dwt: <stage>" line each stage prints when stderr is not
/// a terminal): errors and warnings.
pub fn message_lines(err: &str) -> usize {
    let progress =
        |l: &&str| l.starts_with("dwt: ") && !l.starts_with("dwt: error:") && !l.starts_with("dwt: warning:");
    err.trim_end().lines().filter(|l| !progress(l)).count()
}

/// A failed command printed exactly one line on stderr (besides progress), containing every needle, and
/// nothing on stdout.
pub fn assert_one_line_error(out: &std::process::Output, needles: &[&str]) {
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(message_lines(&err), 1, "one line: {err}");
    for n in needles {
        assert!(err.contains(n), "expected '{n}' in: {err}");
    }
    assert!(out.stdout.is_empty());
}

/// Run the `dwt` binary with `args` and extra environment, killing it once it runs past
/// `limit`: a hang or a runaway allocation fails the test with the command line instead of
/// stalling the suite (a guard, not a timing assertion).
pub fn dwt_within(args: &[&str], env: &[(&str, &str)], limit: std::time::Duration) -> std::process::Output {
    use std::io::Read;
    use std::process::{Command, Stdio};
    let mut child = Command::new(env!("CARGO_BIN_EXE_dwt"))
        .args(args)
        .envs(env.iter().copied())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Drain both pipes while waiting, so a chatty child cannot block on a full pipe.
    let drain = |mut r: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut v = Vec::new();
            let _ = r.read_to_end(&mut v);
            v
        })
    };
    let out = drain(Box::new(child.stdout.take().unwrap()));
    let err = drain(Box::new(child.stderr.take().unwrap()));
    let start = std::time::Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("dwt {} still running after {limit:?}: killed", args.join(" "));
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    std::process::Output {
        status,
        stdout: out.join().unwrap(),
        stderr: err.join().unwrap(),
    }
}

/// A built-in case with one top-level section (and its sub-tables) cut out, written to a temp file.
pub fn case_without(builtin: &str, section: &str) -> tempfile::NamedTempFile {
    use std::io::Write;
    let text = dwt::case::builtin::case(builtin).unwrap().text;
    let mut out = String::new();
    let mut skip = false;
    for line in text.lines() {
        let t = line.trim_start();
        if t.starts_with('[') {
            let name = t.trim_start_matches('[').trim_end_matches(']');
            skip = name == section || name.starts_with(&format!("{section}."));
        }
        if !skip {
            out.push_str(line);
            out.push('\n');
        }
    }
    let mut f = tempfile::Builder::new().suffix(".toml").tempfile().unwrap();
    f.write_all(out.as_bytes()).unwrap();
    f
}

/// Mean and the standard error of the mean with draws grouped by seed (an antithetic pair is one unit),
/// from per-seed sums: Var = G/(G−1) Σ_g (S_g − n_g ȳ)² / N². Fewer than two seeds: an infinite SE.
pub fn mean_se(d: &[(u64, f64)]) -> (f64, f64) {
    let n = d.len() as f64;
    let mean = d.iter().map(|x| x.1).sum::<f64>() / n;
    let mut groups: std::collections::BTreeMap<u64, (f64, f64)> = std::collections::BTreeMap::new();
    for (s, v) in d {
        let e = groups.entry(*s).or_default();
        e.0 += v;
        e.1 += 1.0;
    }
    let g = groups.len() as f64;
    if g < 2.0 {
        return (mean, f64::INFINITY);
    }
    let ss: f64 = groups.values().map(|(sum, k)| (sum - k * mean).powi(2)).sum();
    (mean, (g / (g - 1.0) * ss).sqrt() / n)
}

/// The `warnings` array of a command's JSON, as strings.
pub fn warnings(v: &serde_json::Value) -> Vec<String> {
    v["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_str().unwrap().to_string())
        .collect()
}

/// A CSV the commands write (plain fields, no quoting): its header and its rows as text.
pub struct Csv {
    pub head: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl Csv {
    pub fn read(path: &std::path::Path) -> Csv {
        let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut lines = text.lines();
        let split = |l: &str| l.split(',').map(String::from).collect::<Vec<_>>();
        let head = split(lines.next().unwrap_or_else(|| panic!("{}: empty", path.display())));
        Csv {
            head,
            rows: lines.map(split).collect(),
        }
    }

    /// The index of column `name`; panics naming it when there is none.
    pub fn col(&self, name: &str) -> usize {
        self.head
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", self.head))
    }
}
