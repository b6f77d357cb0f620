//! One FMU of a loop's family (DwtLoop, DwtAero, DwtController, DwtRig) driven through the C ABI as an
//! importer drives it: resources written to a temporary directory, fmi2Instantiate without a logger, then
//! set/doStep/get on value references. Shared by tests and benches (`#[path]`), so it uses nothing else of
//! tests/common.
#![allow(dead_code)]

use dwt::fmi::ffi::*;
use dwt::fmi::types::*;
use dwt::fmi::variables::Causality;
use dwt::fmi::{FmuInterface, FmuResources};
use std::ffi::CString;

pub struct AbiFmu {
    pub c: fmi2Component,
    pub interface: FmuInterface,
    _dir: tempfile::TempDir,
}

impl AbiFmu {
    /// Instantiated and initialized (setup at t = 0, enter and exit initialization).
    pub fn new(res: &FmuResources, name: &str) -> AbiFmu {
        Self::with_start(res, name, &[])
    }

    /// As `new`, with Real start values set in initialization mode.
    pub fn with_start(res: &FmuResources, name: &str, start: &[(&str, f64)]) -> AbiFmu {
        let dir = tempfile::tempdir().unwrap();
        let resources = dir.path().join("resources");
        std::fs::create_dir_all(&resources).unwrap();
        std::fs::write(resources.join(dwt::fmi::resources::RESOURCE_FILE), res.to_json()).unwrap();
        let interface = res.interface().unwrap();
        let cb = fmi2CallbackFunctions {
            logger: None,
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: std::ptr::null_mut(),
        };
        let (n, g) = (
            CString::new(name).unwrap(),
            CString::new(interface.guid.clone()).unwrap(),
        );
        let uri = CString::new(format!("file://{}", resources.display())).unwrap();
        // SAFETY: every string outlives the call; the FMU copies what it keeps.
        let c = unsafe { fmi2Instantiate(n.as_ptr(), FMI2_CO_SIMULATION, g.as_ptr(), uri.as_ptr(), &cb, 0, 0) };
        assert!(!c.is_null(), "{name} refused");
        unsafe {
            assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), 0);
            assert_eq!(fmi2EnterInitializationMode(c), 0);
            for (var, value) in start {
                let vr = interface.variables.by_name(var).unwrap().value_reference;
                assert_eq!(fmi2SetReal(c, &vr, 1, value), 0, "{var} = {value}");
            }
            assert_eq!(fmi2ExitInitializationMode(c), 0);
        }
        AbiFmu {
            c,
            interface,
            _dir: dir,
        }
    }

    /// Value references of the Real variables of `causality` (flow_velocity left out of the inputs).
    pub fn refs(&self, causality: Causality) -> Vec<u32> {
        self.interface
            .variables
            .variables
            .iter()
            .filter(|v| v.causality == causality && v.name != "flow_velocity")
            .map(|v| v.value_reference)
            .collect()
    }

    pub fn vr(&self, name: &str) -> u32 {
        self.interface.variables.by_name(name).unwrap().value_reference
    }

    pub fn set(&self, vrs: &[u32], values: &[f64]) -> fmi2Status {
        unsafe { fmi2SetReal(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    pub fn get(&self, vrs: &[u32], out: &mut [f64]) -> fmi2Status {
        unsafe { fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }
    }

    pub fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { fmi2DoStep(self.c, t, h, 1) }
    }
}

impl Drop for AbiFmu {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

/// The three FMUs a real-time target runs, of the paper plate's family: (name, resources).
pub fn realtime_three() -> (Vec<(&'static str, FmuResources)>, f64) {
    let lc = dwt::case::load("paper-plate", &[]).unwrap();
    let f = dwt::pipeline::fmu_family::fmu_family(&lc).unwrap();
    let step = f.info.step_s;
    (
        vec![
            ("DwtAero", f.aero),
            ("DwtController", f.controller),
            ("DwtLoop", f.looped),
        ],
        step,
    )
}

/// Inputs that change every step and stay small (a master's drive): input i at step k.
pub fn drive(k: u64, i: usize) -> f64 {
    1e-4 * (((k + i as u64) % 7) as f64 - 3.0)
}
