//! The FMI 2.0 Co-Simulation life cycle and calling-sequence rules, through the C ABI of the
//! built shared library (see `common` for how it is built, loaded and logged).
#![cfg(all(target_os = "linux", target_arch = "x86_64"))]

mod common;

use aerofin::model::variables::{vr, VARIABLES};
use common::*;
use std::ffi::CStr;

const DO_STEP_STATUS: i32 = 0;
const PENDING_STATUS: i32 = 1;
const LAST_SUCCESSFUL_TIME: i32 = 2;
const TERMINATED: i32 = 3;

#[test]
fn platform_and_version() {
    let api = &fmu().api;
    unsafe {
        assert_eq!(
            CStr::from_ptr((api.get_types_platform)()).to_str(),
            Ok("default")
        );
        assert_eq!(CStr::from_ptr((api.get_version)()).to_str(), Ok("2.0"));
    }
}

#[test]
fn full_life_cycle() {
    let inst = Instance::new("fin1");
    assert_eq!(inst.setup(0.0, Some(1.0)), OK);
    assert_eq!(inst.enter_init(), OK);
    // Parameters may be set in initialization mode; outputs can be read there.
    assert_eq!(inst.set_integer(&[vr::MODES], &[4]), OK);
    assert_eq!(inst.set_real(&[vr::Q], &[60e3]), OK);
    let (s, init_values) = inst.get_real(&real_unknowns());
    assert_eq!(s, OK);
    assert!(init_values.iter().all(|x| x.is_finite()));
    assert_eq!(inst.exit_init(), OK);
    let h = 1e-3;
    let mut t = 0.0;
    for i in 0..200 {
        let alpha = (0.5 + 0.5 * (i as f64 * 0.05).sin()).to_radians();
        assert_eq!(
            inst.set_real(&[vr::ALPHA, vr::Q], &[alpha, 60e3 + 10.0 * i as f64]),
            OK
        );
        assert_eq!(inst.do_step(t, h), OK, "{:?}", inst.log.messages());
        t += h;
        let (s, out) = inst.get_real(&real_unknowns());
        assert_eq!(s, OK);
        assert!(
            out.iter().all(|x| x.is_finite()),
            "non-finite output at step {i}"
        );
    }
    // Modes beyond `modes` are zero; the calculated parameters are there.
    assert_eq!(inst.real(vr::X_FIRST + 5), 0.0);
    assert_eq!(inst.real(vr::F_FIRST + 4), 0.0);
    assert!(inst.real(vr::F_FIRST + 3) > 0.0);
    assert!(inst.real(vr::MASS) > 0.0);
    let (s, last) = inst.real_status(LAST_SUCCESSFUL_TIME);
    assert_eq!(s, OK);
    assert!((last - 0.2).abs() < 1e-12);
    let (s, v) = inst.status(DO_STEP_STATUS);
    assert_eq!((s, v), (OK, OK));
    assert_eq!(inst.terminate(), OK);
    // Values can still be read after termination.
    assert!(inst.real(vr::TIP_DEFLECTION).is_finite());
    assert!(inst.log.take().iter().all(|r| r.status == OK));
}

#[test]
fn parameters_enumerations_and_booleans() {
    let inst = Instance::new("params");
    let (s, _) = inst.get_integer(&[vr::MODES]);
    assert_eq!(s, ERROR, "get is not allowed in state instantiated");
    assert_eq!(inst.set_integer(&[vr::PISTON_COEFFICIENTS], &[3]), OK);
    assert_eq!(inst.set_integer(&[vr::FORMULATION], &[4]), ERROR);
    assert!(inst
        .log
        .has(&["solver.formulation", "enumeration", "Formulation"]));
    assert_eq!(inst.set_integer(&[vr::MODES], &[17]), ERROR);
    assert!(inst.log.has(&["modes = 17", "maximum 16"]));
    assert_eq!(inst.set_boolean(&[vr::START_AT_EQUILIBRIUM], &[0]), OK);
    assert_eq!(inst.setup(0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(
        inst.get_integer(&[vr::PISTON_COEFFICIENTS, vr::MODES]),
        (OK, vec![3, 6])
    );
    assert_eq!(inst.get_boolean(&[vr::START_AT_EQUILIBRIUM]), (OK, vec![0]));
    // Type mismatch: Integer API on a Real variable and vice versa.
    let (s, _) = inst.get_integer(&[vr::MACH]);
    assert_eq!(s, ERROR);
    assert!(inst.log.has(&["fmi2GetInteger", "Mach", "Real"]));
    let (s, _) = inst.get_real(&[vr::MODES]);
    assert_eq!(s, ERROR);
    // Starting undeformed: the modal coordinates are zero.
    assert_eq!(inst.exit_init(), OK);
    assert_eq!(inst.real(vr::X_FIRST), 0.0);
}

#[test]
fn illegal_call_sequences_are_errors_naming_function_and_state() {
    let inst = Instance::new("seq");
    // instantiated
    assert_eq!(inst.do_step(0.0, 1e-3), ERROR);
    assert!(inst
        .log
        .has(&["fmi2DoStep", "illegal call sequence", "instantiated"]));
    assert_eq!(inst.exit_init(), ERROR);
    assert!(inst
        .log
        .has(&["fmi2ExitInitializationMode", "instantiated"]));
    assert_eq!(inst.terminate(), ERROR);
    assert_eq!(inst.status(DO_STEP_STATUS).0, ERROR);
    assert_eq!(inst.get_real(&[vr::CN]).0, ERROR);
    assert!(inst.log.has(&["fmi2GetReal", "instantiated"]));
    // Outputs and calculated parameters can never be set.
    assert_eq!(inst.set_real(&[vr::CN], &[1.0]), ERROR);
    assert!(inst.log.has(&["CN", "output"]));
    assert_eq!(inst.set_real(&[vr::MASS], &[1.0]), ERROR);
    assert!(inst.log.has(&["mass", "calculatedParameter"]));

    // initializationMode
    assert_eq!(inst.setup(0.0, Some(0.01)), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.setup(0.0, None), ERROR);
    assert!(inst.log.has(&["fmi2SetupExperiment", "initializationMode"]));
    assert_eq!(inst.enter_init(), ERROR);
    assert_eq!(inst.do_step(0.0, 1e-3), ERROR);
    assert!(inst.log.has(&["fmi2DoStep", "initializationMode"]));
    assert_eq!(inst.exit_init(), OK);

    // stepComplete: fixed parameters can no longer be set, inputs can.
    assert_eq!(inst.set_real(&[vr::SPAN], &[0.3]), ERROR);
    assert!(inst.log.has(&["planform.span", "stepComplete", "fixed"]));
    assert_eq!(inst.real(vr::SPAN), 0.22);
    assert_eq!(inst.set_integer(&[vr::MODES], &[3]), ERROR);
    assert_eq!(inst.set_real(&[vr::Q], &[70e3]), OK);
    assert_eq!(inst.enter_init(), ERROR);

    // doStep arguments.
    assert_eq!(inst.do_step(0.5, 1e-3), ERROR);
    assert!(inst.log.has(&["currentCommunicationPoint = 0.5", "time 0"]));
    for h in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        assert_eq!(inst.do_step(0.0, h), ERROR, "h = {h}");
    }
    assert!(inst
        .log
        .has(&["communicationStepSize = -0.001", "positive"]));
    assert_eq!(inst.do_step(f64::NAN, 1e-3), ERROR);
    // Within the relative tolerance the communication point is accepted.
    assert_eq!(inst.do_step(1e-15, 1e-3), OK);
    let mut t = 1e-3;
    for _ in 0..8 {
        assert_eq!(inst.do_step(t, 1e-3), OK);
        t += 1e-3;
    }
    // stopTime = 0.01: t is now 0.009.
    assert_eq!(inst.do_step(t, 2e-3), ERROR);
    assert!(inst.log.has(&["past stopTime = 0.01"]));
    // Ending on the stop time (up to rounding) is fine.
    assert_eq!(inst.do_step(t, 0.01 - t), OK);

    // Unsupported functions.
    let api = &fmu().api;
    assert_eq!(unsafe { (api.cancel_step)(inst.c) }, ERROR);
    assert!(inst.log.has(&["fmi2CancelStep", "stepComplete"]));
    let vrs = [vr::MACH];
    let order = [1];
    let value = [1.0];
    assert_eq!(
        unsafe {
            (api.set_real_input_derivatives)(
                inst.c,
                vrs.as_ptr(),
                1,
                order.as_ptr(),
                value.as_ptr(),
            )
        },
        ERROR
    );
    let mut out = [0.0];
    assert_eq!(
        unsafe {
            (api.get_real_output_derivatives)(
                inst.c,
                vrs.as_ptr(),
                1,
                order.as_ptr(),
                out.as_mut_ptr(),
            )
        },
        ERROR
    );
    assert_eq!(
        unsafe {
            (api.get_directional_derivative)(
                inst.c,
                vrs.as_ptr(),
                1,
                vrs.as_ptr(),
                1,
                value.as_ptr(),
                out.as_mut_ptr(),
            )
        },
        ERROR
    );
    // Status kinds that do not apply give fmi2Discard.
    assert_eq!(inst.real_status(DO_STEP_STATUS).0, DISCARD);
    let mut i = 0;
    assert_eq!(
        unsafe { (api.get_integer_status)(inst.c, DO_STEP_STATUS, &mut i) },
        DISCARD
    );
    let mut p = std::ptr::null();
    assert_eq!(
        unsafe { (api.get_string_status)(inst.c, PENDING_STATUS, &mut p) },
        DISCARD
    );
    assert_eq!(inst.status(99).0, ERROR);

    // terminated
    assert_eq!(inst.terminate(), OK);
    assert_eq!(inst.terminate(), ERROR);
    assert!(inst.log.has(&["fmi2Terminate", "terminated"]));
    assert_eq!(inst.do_step(0.01, 1e-3), ERROR);
    assert_eq!(inst.set_real(&[vr::Q], &[1.0]), ERROR);
    assert_eq!(inst.boolean_status(TERMINATED), (OK, 0));
    // Every error message came with fmi2Error and the logStatusError category.
    for r in inst.log.take() {
        if r.status == ERROR {
            assert_eq!(r.category, "logStatusError");
            assert_eq!(r.instance, "seq");
        }
    }
}

#[test]
fn unknown_value_references_and_bad_values_change_nothing() {
    let inst = Instance::new("values");
    assert_eq!(inst.set_real(&[9999], &[1.0]), ERROR);
    assert!(inst
        .log
        .has(&["fmi2SetReal", "unknown value reference 9999"]));
    inst.initialize(None);
    let (s, _) = inst.get_real(&[vr::CN, 4242]);
    assert_eq!(s, ERROR);
    assert!(inst
        .log
        .has(&["fmi2GetReal", "unknown value reference 4242"]));
    let mach = inst.real(vr::MACH);
    let q = inst.real(vr::Q);
    for bad in [f64::NAN, 1.0, 0.5, -3.0, f64::INFINITY] {
        assert_eq!(inst.set_real(&[vr::MACH], &[bad]), ERROR, "Mach = {bad}");
    }
    assert!(inst.log.has(&["Mach = NaN", "finite"]));
    assert!(inst.log.has(&["Mach = 1", "> 1"]));
    assert!(inst.log.has(&["Mach = 0.5", "minimum 1.0"]));
    // A multi-value call that fails in its last element leaves the earlier ones untouched.
    assert_eq!(inst.set_real(&[vr::Q, vr::MACH], &[90e3, 1.0]), ERROR);
    assert_eq!(inst.real(vr::Q).to_bits(), q.to_bits());
    assert_eq!(inst.set_real(&[vr::Q], &[-1.0]), ERROR);
    assert!(inst.log.has(&["q = -1", "minimum 0.0"]));
    assert_eq!(inst.real(vr::MACH).to_bits(), mach.to_bits());
    // The instance is still usable.
    assert_eq!(inst.do_step(0.0, 1e-3), OK);
    // Null arrays with nvr > 0.
    let api = &fmu().api;
    assert_eq!(
        unsafe { (api.get_real)(inst.c, std::ptr::null(), 1, std::ptr::null_mut()) },
        ERROR
    );
    assert!(inst.log.has(&["null pointer"]));
    // nvr = 0 with null pointers is a no-op.
    assert_eq!(
        unsafe { (api.set_real)(inst.c, std::ptr::null(), 0, std::ptr::null()) },
        OK
    );
    // No String variables: nvr = 0 is fine, a Real vr is a type error.
    assert_eq!(
        unsafe { (api.get_string)(inst.c, std::ptr::null(), 0, std::ptr::null_mut()) },
        OK
    );
    let vrs = [vr::MACH];
    let mut s = [std::ptr::null(); 1];
    assert_eq!(
        unsafe { (api.get_string)(inst.c, vrs.as_ptr(), 1, s.as_mut_ptr()) },
        ERROR
    );
    // A null component.
    assert_eq!(
        unsafe { (api.do_step)(std::ptr::null_mut(), 0.0, 1.0, 0) },
        ERROR
    );
    unsafe { (api.free_instance)(std::ptr::null_mut()) };
}

#[test]
fn guid_mismatch_and_model_exchange_give_null() {
    let wrong = "{00000000-0000-0000-0000-000000000000}";
    let log = try_instantiate("bad", 1, Some(wrong), None, false)
        .err()
        .expect("non-null");
    assert!(log.has(&["GUID mismatch", wrong, &guid()]));
    let log = try_instantiate("bad", 1, None, None, false)
        .err()
        .expect("non-null");
    assert!(log.has(&["GUID mismatch"]));
    let log = try_instantiate("me", 0, Some(&guid()), None, false)
        .err()
        .expect("non-null");
    assert!(log.has(&["Co-Simulation"]));
    for r in log.take() {
        assert_eq!(r.status, ERROR);
        assert_eq!(r.format, "%s");
    }
}

#[test]
fn resource_locations_are_accepted_in_every_spelling() {
    for uri in [
        Some("file:///tmp/fmu/resources/"),
        Some("file:///tmp/fmu/resources"),
        Some("file:/tmp/fmu/resources"),
        Some("file://localhost/tmp/my%20fmu/resources/"),
        None,
    ] {
        let inst = try_instantiate("res", 1, Some(&guid()), uri, true)
            .unwrap_or_else(|_| panic!("{uri:?} refused"));
        assert!(inst.log.take().iter().all(|r| r.status == OK), "{uri:?}");
    }
    // Not understood: a warning, and the instance is created anyway.
    let inst = try_instantiate("res", 1, Some(&guid()), Some("http://example/x"), false)
        .unwrap_or_else(|_| panic!("refused"));
    assert!(inst.log.has(&["fmuResourceLocation", "ignored"]));
    assert_eq!(inst.log.take()[0].status, WARNING);
}

#[test]
fn reset_returns_to_fresh_instance_values() {
    let fresh = Instance::new("fresh");
    fresh.initialize(None);
    let (_, expected) = fresh.get_real(&real_unknowns());

    let inst = Instance::new("used");
    assert_eq!(inst.set_real(&[vr::THICKNESS], &[0.003]), OK);
    inst.initialize(Some(1.0));
    assert_eq!(inst.set_real(&[vr::MACH, vr::ALPHA], &[3.0, 0.02]), OK);
    for i in 0..20 {
        assert_eq!(inst.do_step(i as f64 * 1e-3, 1e-3), OK);
    }
    assert_eq!(inst.reset(), OK);
    assert_eq!(inst.get_real(&[vr::CN]).0, ERROR, "reset -> instantiated");
    // Time is back to 0 and the start values are back.
    inst.initialize(None);
    assert_eq!(inst.real(vr::THICKNESS), 0.002);
    assert_eq!(inst.real(vr::MACH), 2.51);
    let (_, got) = inst.get_real(&real_unknowns());
    assert_eq!(bits(&got), bits(&expected));
    assert_eq!(inst.do_step(0.0, 1e-3), OK);
    // Reset is allowed after an error, and recovers.
    let failing = Instance::new("failing");
    assert_eq!(failing.set_integer(&[vr::PERTURB_MODE], &[9]), OK);
    assert_eq!(failing.setup(0.0, None), OK);
    assert_eq!(failing.enter_init(), OK);
    assert_eq!(failing.exit_init(), ERROR);
    assert!(failing
        .log
        .has(&["fmi2ExitInitializationMode", "solver.perturb_mode = 9"]));
    assert_eq!(failing.do_step(0.0, 1e-3), ERROR);
    assert!(failing.log.has(&["fmi2DoStep", "state error"]));
    assert_eq!(failing.reset(), OK);
    failing.initialize(None);
}

#[test]
fn detaching_incidence_is_discarded_and_changes_nothing() {
    let inst = Instance::new("discard");
    let reference = Instance::new("reference");
    for i in [&inst, &reference] {
        i.initialize(None);
        for k in 0..5 {
            assert_eq!(i.do_step(k as f64 * 1e-3, 1e-3), OK);
        }
    }
    let (_, before) = inst.get_real(&real_unknowns());
    // 0.5 rad at M = 2.51 detaches the leading-edge shock: the value is refused.
    assert_eq!(inst.set_real(&[vr::ALPHA], &[0.5]), DISCARD);
    assert!(
        inst.log.has(&["alpha = 0.5", "detach"]),
        "{:?}",
        inst.log.messages()
    );
    let (s, t) = inst.real_status(LAST_SUCCESSFUL_TIME);
    assert_eq!(s, OK);
    assert!((t - 5e-3).abs() < 1e-15);
    let (_, after) = inst.get_real(&real_unknowns());
    assert_eq!(bits(&after), bits(&before));
    // Setting the old value again and carrying on: bitwise as if the bad value never came.
    let alpha = reference.real(vr::ALPHA);
    assert_eq!(inst.set_real(&[vr::ALPHA], &[alpha]), OK);
    for k in 5..10 {
        assert_eq!(inst.do_step(k as f64 * 1e-3, 1e-3), OK);
        assert_eq!(reference.do_step(k as f64 * 1e-3, 1e-3), OK);
    }
    assert_eq!(
        bits(&inst.get_real(&real_unknowns()).1),
        bits(&reference.get_real(&real_unknowns()).1)
    );
}

/// Several inputs in one fmi2SetReal are one new flight condition: applied at once, with
/// the answer of setting them one by one (to the coupling tolerance), and refused as a
/// whole (nothing changed) when the method cannot handle them.
#[test]
fn inputs_set_together_are_one_flight_condition() {
    let together = Instance::new("together");
    let apart = Instance::new("apart");
    for i in [&together, &apart] {
        i.initialize(None);
    }
    let inputs = [vr::MACH, vr::Q, vr::ALPHA];
    for k in 0..20 {
        let t = k as f64 * 1e-3;
        let u = [
            2.51 + 0.1 * t,
            50e3 + 1e4 * t,
            0.5f64.to_radians() + 0.02 * t,
        ];
        assert_eq!(together.set_real(&inputs, &u), OK);
        for (r, v) in inputs.iter().zip(u) {
            assert_eq!(apart.set_real(&[*r], &[v]), OK);
        }
        assert_eq!(together.do_step(t, 1e-3), OK);
        assert_eq!(apart.do_step(t, 1e-3), OK);
    }
    let (_, a) = together.get_real(&[vr::TIP_DEFLECTION, vr::CN, vr::HINGE_MOMENT]);
    let (_, b) = apart.get_real(&[vr::TIP_DEFLECTION, vr::CN, vr::HINGE_MOMENT]);
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() <= 1e-8 * y.abs(), "{x} vs {y}");
    }
    let (_, before) = together.get_real(&real_unknowns());
    // a valid Mach with an incidence that detaches the shock: the whole set is refused
    assert_eq!(
        together.set_real(&[vr::MACH, vr::ALPHA], &[2.6, 0.5]),
        DISCARD
    );
    assert!(
        together.log.has(&["alpha = 0.5", "detach"]),
        "{:?}",
        together.log.messages()
    );
    assert_eq!(together.real(vr::MACH), 2.51 + 0.1 * 19e-3);
    let (_, after) = together.get_real(&real_unknowns());
    assert_eq!(bits(&after), bits(&before));
}

#[test]
fn unconverged_coupling_step_is_discarded_and_not_committed() {
    let inst = Instance::new("unconverged");
    // One sub-iteration cannot meet the 1e-10 coupling tolerance.
    assert_eq!(inst.set_integer(&[vr::MAX_COUPLING_ITERATIONS], &[1]), OK);
    assert_eq!(inst.set_real(&[vr::INITIAL_MODAL_VELOCITY], &[0.5]), OK);
    inst.initialize(None);
    let mut saved = std::ptr::null_mut();
    assert_eq!(inst.get_state(&mut saved), OK);
    let (_, before) = inst.get_real(&real_unknowns());
    assert_eq!(inst.do_step(0.0, 1e-3), DISCARD);
    assert!(
        inst.log
            .has(&["fmi2DoStep", "did not converge", "relative update"]),
        "{:?}",
        inst.log.messages()
    );
    let rec = inst.log.take();
    let last = rec.last().unwrap();
    assert_eq!(
        (last.status, last.category.as_str()),
        (DISCARD, "logStatusDiscard")
    );
    assert_eq!(inst.status(DO_STEP_STATUS), (OK, DISCARD));
    let (s, t) = inst.real_status(LAST_SUCCESSFUL_TIME);
    assert_eq!(s, OK);
    assert_eq!(t, 0.0);
    assert_eq!(inst.boolean_status(TERMINATED), (OK, 0));
    let (_, after) = inst.get_real(&real_unknowns());
    assert_eq!(bits(&after), bits(&before));
    // stepFailed: doStep is illegal until a saved state is restored.
    assert_eq!(inst.do_step(0.0, 1e-3), ERROR);
    assert!(inst.log.has(&["fmi2DoStep", "stepFailed"]));
    assert_eq!(inst.set_state(saved), OK);
    assert_eq!(inst.free_state(&mut saved), OK);
    assert!(saved.is_null());
}

#[test]
fn logger_gets_message_as_argument_of_percent_s() {
    let inst = Instance::with_logging("log", true);
    inst.initialize(None);
    assert_eq!(inst.do_step(0.0, 1e-3), OK);
    // A message with printf conversions in it arrives verbatim.
    assert_eq!(inst.set_debug_logging(true, &["%s%n%x%%"]), ERROR);
    let records = inst.log.take();
    assert!(!records.is_empty());
    for r in &records {
        assert_eq!(r.format, "%s", "{r:?}");
        assert_eq!(r.instance, "log");
    }
    assert!(records.iter().any(|r| r.message.contains("'%s%n%x%%'")));
    assert!(records
        .iter()
        .any(|r| r.category == "logAll" && r.message.contains("fmi2DoStep")));
}

#[test]
fn debug_logging_filters_categories() {
    let inst = Instance::new("filter");
    inst.initialize(None);
    assert_eq!(inst.do_step(0.0, 1e-3), OK);
    assert!(
        inst.log.take().is_empty(),
        "no debug messages with loggingOn = false"
    );
    assert_eq!(inst.do_step(0.0, 1e-3), ERROR);
    assert_eq!(inst.log.take().len(), 1, "errors are logged regardless");
    assert_eq!(inst.set_debug_logging(true, &["logAll"]), OK);
    assert_eq!(inst.do_step(1e-3, 1e-3), OK);
    assert!(inst.log.has(&["fmi2DoStep: t = 0.001"]));
    assert_eq!(inst.set_debug_logging(true, &["logEvents"]), OK);
    inst.log.clear();
    assert_eq!(inst.do_step(2e-3, 1e-3), OK);
    assert_eq!(inst.do_step(0.0, 1e-3), ERROR);
    assert!(inst.log.take().is_empty(), "only logEvents enabled");
    assert_eq!(inst.set_debug_logging(true, &[]), OK);
    assert_eq!(inst.do_step(3e-3, 1e-3), OK);
    assert!(!inst.log.take().is_empty());
    assert_eq!(inst.set_debug_logging(false, &[]), OK);
    assert_eq!(inst.do_step(0.0, 1e-3), ERROR);
    assert!(inst.log.take().is_empty(), "all off");
    assert_eq!(inst.set_debug_logging(true, &["logStatusError"]), OK);
    assert_eq!(inst.set_debug_logging(false, &["logStatusError"]), OK);
    assert_eq!(inst.do_step(0.0, 1e-3), ERROR);
    assert!(inst.log.take().is_empty());
}

#[test]
fn every_variable_of_the_table_is_readable() {
    let inst = Instance::new("all");
    inst.initialize(None);
    use aerofin::fmi::variables::BaseType;
    for v in VARIABLES {
        let ok = match v.kind.base_type() {
            BaseType::Real => inst.get_real(&[v.value_reference]).0,
            BaseType::Integer => inst.get_integer(&[v.value_reference]).0,
            BaseType::Boolean => inst.get_boolean(&[v.value_reference]).0,
            BaseType::String => OK,
        };
        assert_eq!(ok, OK, "{}", v.name);
    }
}
