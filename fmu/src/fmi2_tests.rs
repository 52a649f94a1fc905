//! The C ABI of `template/fmi2.rs` called as an importer calls it, on the
//! checked-in paper model (FMPy drives the exported FMUs in fmu/tests).

use crate::fmi2::*;
use crate::layout;
use generated::paper::{Model4, Params};
use std::ffi::{c_void, CString};

const ME: i32 = 0;
const CS: i32 = 1;

fn instantiate(kind: i32, guid: &str) -> *mut c_void {
    let name = CString::new("test").unwrap();
    let guid = CString::new(guid).unwrap();
    // SAFETY: valid strings; no callbacks (a null structure is accepted).
    unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            kind,
            guid.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0,
        )
    }
}

#[test]
fn the_platform_and_version_strings() {
    let s = |p| {
        unsafe { std::ffi::CStr::from_ptr(p) }
            .to_str()
            .unwrap()
            .to_string()
    };
    assert_eq!(s(fmi2GetTypesPlatform()), "default");
    assert_eq!(s(fmi2GetVersion()), "2.0");
}

#[test]
fn a_wrong_guid_or_type_gives_no_instance() {
    assert!(instantiate(ME, "{another}").is_null());
    assert!(instantiate(7, layout::GUID).is_null());
}

#[test]
fn model_exchange_derivatives_are_the_generated_models() {
    let c = instantiate(ME, layout::GUID);
    assert!(!c.is_null());
    let counts = layout::COUNTS;
    let input_vr = [counts.reference(crate::instance::Variable::Input(0)) as u32];
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), 0);
        assert_eq!(fmi2EnterInitializationMode(c), 0);
        assert_eq!(fmi2ExitInitializationMode(c), 0);
        assert_eq!(fmi2EnterContinuousTimeMode(c), 0);
        let x = [0.01, -0.002, 0.003, 0.004, 0.001, -0.002];
        assert_eq!(fmi2SetContinuousStates(c, x.as_ptr(), 6), 0);
        assert_eq!(fmi2SetReal(c, input_vr.as_ptr(), 1, [0.01].as_ptr()), 0);
        assert_eq!(fmi2SetTime(c, 0.5), 0);
        let mut dx = [0.0; 6];
        assert_eq!(fmi2GetDerivatives(c, dx.as_mut_ptr(), 6), 0);
        // The same numbers as the generated model called directly.
        let m = Model4::new(Params::default()).unwrap();
        // Input 0 is the first tyre's guideway input `w`.
        let mut u = [0.0; 12];
        u[0] = 0.01;
        let want = m.rhs(0.5, &x, &u);
        assert_eq!(dx, want);
        // A wrong length, a null pointer and an unknown reference are errors.
        assert_eq!(fmi2GetDerivatives(c, dx.as_mut_ptr(), 5), 3);
        assert_eq!(fmi2SetContinuousStates(c, std::ptr::null(), 6), 3);
        let bad = [9999u32];
        let mut v = [0.0];
        assert_eq!(fmi2GetReal(c, bad.as_ptr(), 1, v.as_mut_ptr()), 3);
        let mut none = 0;
        let mut terminate = 1;
        assert_eq!(
            fmi2CompletedIntegratorStep(c, 1, &mut none, &mut terminate),
            0
        );
        assert_eq!((none, terminate), (0, 0));
        assert_eq!(fmi2GetEventIndicators(c, std::ptr::null_mut(), 0), 0);
        assert_eq!(
            fmi2DoStep(c, 0.0, 1e-3, 1),
            3,
            "ME has no doStep in this mode"
        );
        assert_eq!(fmi2Terminate(c), 0);
        fmi2FreeInstance(c);
    }
}

#[test]
fn co_simulation_steps_and_reports_its_time() {
    let c = instantiate(CS, layout::GUID);
    assert!(!c.is_null());
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 1, 1e-9, 0.0, 0, 0.0), 0);
        assert_eq!(fmi2EnterInitializationMode(c), 0);
        assert_eq!(fmi2ExitInitializationMode(c), 0);
        for k in 0..10 {
            assert_eq!(fmi2DoStep(c, k as f64 * 1e-3, 1e-3, 1), 0);
        }
        let mut t = 0.0;
        assert_eq!(fmi2GetRealStatus(c, 2, &mut t), 0);
        assert!((t - 1e-2).abs() < 1e-15, "{t}");
        // At rest with no input the state stays at the equilibrium.
        let vrs: Vec<u32> = (0..6)
            .map(|k| layout::COUNTS.reference(crate::instance::Variable::State(k)) as u32)
            .collect();
        let mut x = [1.0; 6];
        assert_eq!(fmi2GetReal(c, vrs.as_ptr(), 6, x.as_mut_ptr()), 0);
        assert!(x.iter().all(|v| v.abs() < 1e-12), "{x:?}");
        assert_eq!(fmi2Reset(c), 0);
        fmi2FreeInstance(c);
    }
}
