//! Concurrency: a co-simulation master steps many instances of the same FMU on many threads.
//! Instances share nothing mutable (the GUID is a `OnceLock`, the variable table is static,
//! each instance has its own logger environment), so 16 instances stepped on 16 threads at
//! once must give bit-identical results to the same 16 stepped one after another, and an
//! instance may move from thread to thread between calls (FMI 2.0 forbids only concurrent
//! calls on one instance).
//!
//! STEPS (default 100000 per instance) bounds the run; the ThreadSanitizer run is in TESTING.md.
mod common;

use std::sync::{Barrier, Mutex};

use common::*;
use fmi_sys::fmi2::*;

const INSTANCES: usize = 16;

fn steps() -> usize {
    std::env::var("STEPS").ok().and_then(|v| v.parse().ok()).unwrap_or(100_000)
}

/// Instance `i` of the fleet: its own parameters and inputs, so a mix-up between instances
/// would show. The scenario changes speed (through vxLow: the matrix caches are rebuilt),
/// leaves the stroke and the linear range (the logger is called), takes an FMU state, runs
/// ahead, rewinds and serializes it.
struct Member {
    f: Fmu,
    i: usize,
    trace: Vec<u64>,
    warnings: usize,
    state: fmi2FMUstate,
}

// An instance may be used from any thread as long as calls do not overlap (FMI 2.0 2.1.3);
// the handle is only a pointer to it.
unsafe impl Send for Member {}

impl Member {
    fn new(i: usize) -> Member {
        let kb = 40.0 + 100.0 * i as f64;
        let f = Fmu::initialized_with(
            &format!("fleet-{i}"),
            &[("Kb", kb), ("Cb", 20.0 + 5.0 * i as f64), ("e1", 0.01 * i as f64)],
            &[("packLocked", i % 5 == 4)],
        );
        Member { f, i, trace: Vec::new(), warnings: 0, state: null() }
    }

    /// Steps `from..to` of the scenario.
    fn advance(&mut self, from: usize, to: usize, total: usize) {
        let h = 1e-3;
        let outs: Vec<_> = real_outputs().iter().map(|n| vr(n)).collect();
        for k in from..to {
            let t = k as f64 * h;
            let delta = (0.05 + 0.004 * self.i as f64) * (t * (1.0 + 0.3 * self.i as f64)).sin();
            let vx = if (k / 3000) % 4 == 3 { 0.2 + 0.01 * self.i as f64 } else { 15.0 + self.i as f64 };
            assert_eq!(self.f.set_real(&[vr("delta"), vr("vx")], &[delta, vx]), OK);
            assert_eq!(self.f.do_step(t, h), OK, "{:?}", self.f.errors());
            let (s, values) = self.f.get_real(&outs);
            assert_eq!(s, OK);
            self.trace.extend(values.iter().map(|v| v.to_bits()));
            if k == total / 2 {
                assert_eq!(unsafe { fmi2GetFMUstate(self.f.c, &mut self.state) }, OK);
            }
            if k % 1000 == 999 {
                self.warnings += self.f.lines().iter().filter(|l| l.status == WARNING).count();
                assert!(
                    self.f.lines().iter().all(|l| l.instance == format!("fleet-{}", self.i)),
                    "a log line reached the wrong instance"
                );
                self.f.clear_log();
            }
        }
    }

    /// Rewinds to the state taken half-way, serializes it, reads it back and runs the second
    /// half again: the trace gets the second half twice.
    fn rewind_and_replay(&mut self, total: usize) {
        assert_eq!(unsafe { fmi2SetFMUstate(self.f.c, self.state) }, OK);
        let mut size = 0usize;
        assert_eq!(unsafe { fmi2SerializedFMUstateSize(self.f.c, self.state, &mut size) }, OK);
        let mut bytes = vec![0 as fmi2Byte; size];
        assert_eq!(unsafe { fmi2SerializeFMUstate(self.f.c, self.state, bytes.as_mut_ptr(), size) }, OK);
        let mut copy: fmi2FMUstate = null();
        assert_eq!(unsafe { fmi2DeSerializeFMUstate(self.f.c, bytes.as_ptr(), size, &mut copy) }, OK);
        assert_eq!(unsafe { fmi2SetFMUstate(self.f.c, copy) }, OK);
        assert_eq!(unsafe { fmi2FreeFMUstate(self.f.c, &mut copy) }, OK);
        assert_eq!(unsafe { fmi2FreeFMUstate(self.f.c, &mut self.state) }, OK);
        self.advance(total / 2 + 1, total, total);
    }
}

fn sequential(n: usize) -> Vec<(Vec<u64>, usize)> {
    (0..INSTANCES)
        .map(|i| {
            let mut m = Member::new(i);
            m.advance(0, n, n);
            m.rewind_and_replay(n);
            (m.trace, m.warnings)
        })
        .collect()
}

#[test]
fn sixteen_instances_on_sixteen_threads_match_the_same_instances_in_sequence() {
    let n = steps();
    let reference = sequential(n);
    assert!(reference.iter().any(|r| r.1 > 0), "the scenario must call the logger");
    assert!(reference.windows(2).all(|w| w[0].0 != w[1].0), "the instances differ");
    // All instantiated, initialized and stepped at the same time: a barrier before each phase.
    let barrier = Barrier::new(INSTANCES);
    let threaded: Vec<(Vec<u64>, usize)> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..INSTANCES)
            .map(|i| {
                let barrier = &barrier;
                s.spawn(move || {
                    barrier.wait();
                    let mut m = Member::new(i);
                    barrier.wait();
                    m.advance(0, n, n);
                    m.rewind_and_replay(n);
                    (m.trace, m.warnings)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (i, (r, t)) in reference.iter().zip(&threaded).enumerate() {
        assert!(r.0 == t.0, "instance {i}: the threaded run differs from the sequential one");
        assert_eq!(r.1, t.1, "instance {i}: the warnings differ");
    }
    println!(
        "{INSTANCES} instances x {} steps (plus {} replayed) on {INSTANCES} threads: bit-identical",
        n,
        n - n / 2 - 1
    );
}

#[test]
fn instances_that_move_between_threads_give_the_same_results() {
    // 16 instances, 4 threads; in each round every thread takes the next instance from a
    // shared pool, so each instance is stepped by a different thread from round to round.
    let n = steps() / 2;
    let rounds = 8;
    let reference: Vec<Vec<u64>> = (0..INSTANCES)
        .map(|i| {
            let mut m = Member::new(i);
            m.advance(0, n, n);
            m.trace
        })
        .collect();
    let pool: Mutex<Vec<Member>> = Mutex::new((0..INSTANCES).map(Member::new).collect());
    let progress = Mutex::new(vec![0usize; INSTANCES]);
    let threads = 4;
    for round in 0..rounds {
        let done: Mutex<Vec<Member>> = Mutex::new(Vec::new());
        std::thread::scope(|s| {
            for _ in 0..threads {
                s.spawn(|| loop {
                    let Some(mut m) = pool.lock().unwrap().pop() else { break };
                    let from = progress.lock().unwrap()[m.i];
                    let to = if round == rounds - 1 { n } else { (n / rounds) * (round + 1) };
                    m.advance(from, to, usize::MAX);
                    progress.lock().unwrap()[m.i] = to;
                    done.lock().unwrap().push(m);
                });
            }
        });
        let mut next = done.into_inner().unwrap();
        // A different order each round, so instances change threads.
        next.rotate_left(round % INSTANCES + 1);
        *pool.lock().unwrap() = next;
    }
    let mut members = pool.into_inner().unwrap();
    members.sort_by_key(|m| m.i);
    for (m, r) in members.iter().zip(&reference) {
        assert!(&m.trace == r, "instance {} differs after moving between threads", m.i);
    }
}

#[test]
fn instantiating_and_freeing_on_many_threads_at_once_is_safe() {
    // The GUID's OnceLock and the allocator under contention: 16 threads, 2000 instances each.
    std::thread::scope(|s| {
        for t in 0..INSTANCES {
            s.spawn(move || {
                for k in 0..2000 {
                    let f = Fmu::try_new(&format!("churn-{t}-{k}"), k % 2 == 0).unwrap();
                    assert_eq!(f.setup(0.0, None), OK);
                    assert_eq!(f.enter_init(), OK);
                    assert_eq!(f.exit_init(), OK);
                    assert_eq!(f.do_step(0.0, 0.01), OK);
                }
            });
        }
    });
}

#[test]
fn instances_made_on_some_threads_run_and_freed_on_others_share_one_logger() {
    // A master with one logger for all its instances, as many have: the FMU calls it from
    // every thread at once. Eight threads instantiate and initialize, eight others step past
    // the stroke (warnings) and free, each instance crossing from one to the other.
    let per_thread = 50;
    let log: Box<Mutex<Vec<LogLine>>> = Box::new(Mutex::new(Vec::new()));
    // The logger's environment, as an address: the callbacks hold raw pointers, not Send.
    let env = &*log as *const Mutex<Vec<LogLine>> as usize;
    let steps_each = 400;
    // Handles cross threads as integers: only one thread uses an instance at a time.
    let (send, receive) = std::sync::mpsc::channel::<(usize, String)>();
    let receive = Mutex::new(receive);
    std::thread::scope(|s| {
        for t in 0..INSTANCES / 2 {
            let send = send.clone();
            s.spawn(move || {
                let cb = callbacks(env as *const Mutex<Vec<LogLine>>);
                for k in 0..per_thread {
                    let name = format!("shared-{t}-{k}");
                    let c_name = std::ffi::CString::new(name.clone()).unwrap();
                    // The shared log outlives the scope, and so every instance freed in it.
                    let c = unsafe { instantiate(&c_name, fmi2Type_fmi2CoSimulation, &cb, true) };
                    assert!(!c.is_null());
                    unsafe {
                        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
                        assert_eq!(fmi2EnterInitializationMode(c), OK);
                        assert_eq!(fmi2ExitInitializationMode(c), OK);
                    }
                    send.send((c as usize, name)).unwrap();
                }
            });
        }
        drop(send);
        for _ in 0..INSTANCES / 2 {
            let receive = &receive;
            s.spawn(move || loop {
                let Ok((c, _)) = receive.lock().unwrap().recv() else { break };
                let c = c as fmi2Component;
                // A steer that takes the pack beyond its stroke: one warning per instance.
                let delta = 0.2;
                unsafe {
                    assert_eq!(fmi2SetReal(c, &vr("delta"), 1, &delta), OK);
                    for k in 0..steps_each {
                        assert!(fmi2DoStep(c, k as f64 * 1e-3, 1e-3, 1) <= WARNING);
                    }
                    fmi2FreeInstance(c);
                }
            });
        }
    });
    let lines = log.into_inner().unwrap();
    let mut per_instance = std::collections::BTreeMap::<&str, usize>::new();
    for l in lines.iter().filter(|l| l.status == WARNING) {
        *per_instance.entry(l.instance.as_str()).or_default() += 1;
    }
    // The same scenario on one instance, alone: how many warnings each must have logged.
    let alone = Fmu::initialized("alone");
    assert_eq!(alone.set_real(&[vr("delta")], &[0.2]), OK);
    (0..steps_each).for_each(|k| assert!(alone.do_step(k as f64 * 1e-3, 1e-3) <= WARNING));
    let expected = alone.lines().iter().filter(|l| l.status == WARNING).count();
    assert!(expected > 0, "the scenario must warn");
    assert_eq!(per_instance.len(), INSTANCES / 2 * per_thread, "every instance logged through the shared logger");
    assert!(per_instance.values().all(|&n| n == expected), "{expected} warnings each: {per_instance:?}");
    assert!(lines.iter().all(|l| l.instance.starts_with("shared-") && !l.message.is_empty()));
}
