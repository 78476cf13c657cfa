//! FMU states (get/set/free, serialise/deserialise) and several instances per process,
//! through the C ABI of the built shared library.
#![cfg(all(target_os = "linux", target_arch = "x86_64"))]

mod common;

use aerofin::model::variables::vr;
use common::*;

const H: f64 = 1e-3;

/// Inputs that vary with the step index, so that the trajectories are not trivial.
fn drive(inst: &Instance, step: usize) {
    let k = step as f64;
    let alpha = (0.5 + 2.0 * (k * 0.07).sin()).to_radians();
    let q = 50e3 + 20e3 * (k * 0.03).cos();
    assert_eq!(inst.set_real(&[vr::ALPHA, vr::Q], &[alpha, q]), OK);
}

/// Runs steps `from..to`, returning every Real unknown after each step, as bits.
fn run(inst: &Instance, from: usize, to: usize) -> Vec<Vec<u64>> {
    let unknowns = real_unknowns();
    (from..to)
        .map(|i| {
            drive(inst, i);
            assert_eq!(
                inst.do_step(i as f64 * H, H),
                OK,
                "{:?}",
                inst.log.messages()
            );
            let (s, v) = inst.get_real(&unknowns);
            assert_eq!(s, OK);
            bits(&v)
        })
        .collect()
}

fn started(name: &str) -> Instance {
    let inst = Instance::new(name);
    assert_eq!(inst.set_real(&[vr::INITIAL_MODAL_VELOCITY], &[0.3]), OK);
    inst.initialize(None);
    inst
}

#[test]
fn get_set_state_round_trip_is_bitwise_identical() {
    let inst = started("state");
    run(&inst, 0, 30);
    let mut s = std::ptr::null_mut();
    assert_eq!(inst.get_state(&mut s), OK);
    assert!(!s.is_null());
    let a = run(&inst, 30, 80);
    assert_eq!(inst.set_state(s), OK);
    let b = run(&inst, 30, 80);
    assert_eq!(a, b);
    // Overwriting an existing state in place.
    let same = s;
    assert_eq!(inst.get_state(&mut s), OK);
    assert_eq!(s, same);
    let c = run(&inst, 80, 100);
    assert_eq!(inst.set_state(s), OK);
    assert_eq!(run(&inst, 80, 100), c);
    assert_eq!(inst.free_state(&mut s), OK);
    assert!(s.is_null());
    // Freeing null is a no-op; setting null is an error.
    assert_eq!(inst.free_state(&mut s), OK);
    assert_eq!(inst.set_state(std::ptr::null_mut()), ERROR);
    assert!(inst.log.has(&["fmi2SetFMUstate", "null"]));
}

#[test]
fn serialised_state_round_trip_is_bitwise_identical_in_another_instance() {
    let inst = started("ser-a");
    run(&inst, 0, 25);
    let mut s = std::ptr::null_mut();
    assert_eq!(inst.get_state(&mut s), OK);
    let (status, bytes) = inst.serialize(s);
    assert_eq!(status, OK);
    let expected = run(&inst, 25, 75);

    // Deserialised into a fresh instance that never ran.
    let other = Instance::new("ser-b");
    let mut s2 = std::ptr::null_mut();
    assert_eq!(other.deserialize(&bytes, &mut s2), OK);
    assert!(!s2.is_null());
    assert_eq!(other.set_state(s2), OK);
    assert_eq!(run(&other, 25, 75), expected);
    // Serialising the deserialised state gives the same bytes.
    let (status, again) = other.serialize(s2);
    assert_eq!(status, OK);
    assert_eq!(again, bytes);
    // Deserialising into an existing state reuses it.
    let keep = s2;
    assert_eq!(other.deserialize(&bytes, &mut s2), OK);
    assert_eq!(s2, keep);
    assert_eq!(other.free_state(&mut s2), OK);
    assert_eq!(inst.free_state(&mut s), OK);
}

#[test]
fn corrupted_truncated_or_foreign_states_are_refused() {
    let inst = started("corrupt");
    run(&inst, 0, 10);
    let mut s = std::ptr::null_mut();
    assert_eq!(inst.get_state(&mut s), OK);
    let (_, good) = inst.serialize(s);
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        ("empty", Vec::new(), "fewer than"),
        ("truncated header", good[..20].to_vec(), "fewer than"),
        (
            "truncated payload",
            good[..good.len() - 3].to_vec(),
            "payload",
        ),
        ("extra byte", [good.clone(), vec![0]].concat(), "payload"),
        (
            "bad magic",
            {
                let mut b = good.clone();
                b[0] ^= 0xff;
                b
            },
            "magic",
        ),
        (
            "wrong version",
            {
                let mut b = good.clone();
                b[8..12].copy_from_slice(&99u32.to_le_bytes());
                b
            },
            "version 99",
        ),
        (
            "other model",
            {
                let mut b = good.clone();
                b[12] ^= 1;
                b
            },
            "different model description",
        ),
        (
            "flipped payload bit",
            {
                let mut b = good.clone();
                let n = b.len();
                b[n / 2 + 22] ^= 0x04;
                b
            },
            "checksum",
        ),
    ];
    for (what, bytes, needle) in cases {
        let mut target = std::ptr::null_mut();
        assert_eq!(inst.deserialize(&bytes, &mut target), ERROR, "{what}");
        assert!(target.is_null(), "{what}: nothing may be allocated");
        assert!(
            inst.log
                .has(&["fmi2DeSerializeFMUstate", needle, "nothing loaded"]),
            "{what}: {:?}",
            inst.log.messages()
        );
        inst.log.clear();
        // An existing state is not touched by a failed deserialisation.
        let mut existing = s;
        assert_eq!(inst.deserialize(&bytes, &mut existing), ERROR, "{what}");
        assert_eq!(existing, s);
        let (_, still) = inst.serialize(s);
        assert_eq!(still, good, "{what}: existing state changed");
    }
    // Wrong buffer size for fmi2SerializeFMUstate.
    let mut small = vec![0u8; good.len() - 1];
    let status = unsafe {
        (fmu().api.serialize_fmu_state)(inst.c, s, small.as_mut_ptr().cast(), small.len())
    };
    assert_eq!(status, ERROR);
    assert!(inst.log.has(&["fmi2SerializeFMUstate", "size"]));
    // The instance continues normally.
    run(&inst, 10, 12);
    assert_eq!(inst.free_state(&mut s), OK);
}

#[test]
fn four_instances_in_one_process_match_one_alone() {
    let reference = {
        let inst = started("alone");
        run(&inst, 0, 60)
    };
    // Interleaved on one thread, each with its own parameters set identically.
    let fins: Vec<Instance> = (0..4).map(|i| started(&format!("fin{i}"))).collect();
    let mut traces = vec![Vec::new(); 4];
    for step in 0..60 {
        for (fin, trace) in fins.iter().zip(traces.iter_mut()) {
            trace.extend(run(fin, step, step + 1));
        }
    }
    for t in &traces {
        assert_eq!(t, &reference);
    }
    // A different parameter in one instance does not leak into the others.
    let odd = Instance::new("odd");
    assert_eq!(odd.set_real(&[vr::THICKNESS], &[0.004]), OK);
    odd.initialize(None);
    assert_eq!(odd.real(vr::THICKNESS), 0.004);
    let again = started("again");
    assert_eq!(run(&again, 0, 60), reference);
}

#[test]
fn four_instances_in_four_threads_match_one_alone() {
    let reference = {
        let inst = started("alone");
        run(&inst, 0, 200)
    };
    let handles: Vec<_> = (0..4)
        .map(|i| {
            std::thread::spawn(move || {
                let inst = started(&format!("thread{i}"));
                run(&inst, 0, 200)
            })
        })
        .collect();
    for h in handles {
        assert_eq!(h.join().unwrap(), reference);
    }
    // Instances created on one thread and stepped on others.
    let fins: Vec<Instance> = (0..4).map(|i| started(&format!("moved{i}"))).collect();
    let handles: Vec<_> = fins
        .into_iter()
        .map(|inst| std::thread::spawn(move || run(&inst, 0, 200)))
        .collect();
    for h in handles {
        assert_eq!(h.join().unwrap(), reference);
    }
}

/// The reduced-order load model (`solver.reduced_loads_tolerance` > 0) is part of what a
/// state restores: a state saved after the model was dropped by a new incidence and fitted
/// again at it continues bitwise in the same instance and, serialised, in a fresh one
/// (which fits the model of the restored condition again, bit for bit).
#[test]
fn reduced_loads_states_continue_bitwise() {
    let inst = Instance::new("reduced-a");
    assert_eq!(
        inst.set_real(
            &[vr::INITIAL_MODAL_VELOCITY, vr::REDUCED_LOADS_TOLERANCE],
            &[0.02, 1e-8]
        ),
        OK
    );
    inst.initialize(None);
    let unknowns = real_unknowns();
    let steps = |inst: &Instance, from: usize, to: usize| -> Vec<Vec<u64>> {
        (from..to)
            .map(|i| {
                assert_eq!(
                    inst.do_step(i as f64 * H, H),
                    OK,
                    "{:?}",
                    inst.log.messages()
                );
                bits(&inst.get_real(&unknowns).1)
            })
            .collect()
    };
    steps(&inst, 0, 10);
    // a new incidence drops the model; it is fitted again after ~1 560 exact evaluations
    // (~195 steps of 1 ms)
    assert_eq!(inst.set_real(&[vr::ALPHA], &[0.7f64.to_radians()]), OK);
    steps(&inst, 10, 260);
    let mut s = std::ptr::null_mut();
    assert_eq!(inst.get_state(&mut s), OK);
    let (status, bytes) = inst.serialize(s);
    assert_eq!(status, OK);
    let expected = steps(&inst, 260, 300);
    assert_eq!(inst.set_state(s), OK);
    assert_eq!(steps(&inst, 260, 300), expected);

    let other = Instance::new("reduced-b");
    let mut s2 = std::ptr::null_mut();
    assert_eq!(other.deserialize(&bytes, &mut s2), OK);
    assert_eq!(other.set_state(s2), OK);
    assert_eq!(steps(&other, 260, 300), expected);
    assert_eq!(other.free_state(&mut s2), OK);
    assert_eq!(inst.free_state(&mut s), OK);
}
