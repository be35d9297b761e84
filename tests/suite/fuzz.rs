//! Fuzzing, bounded for CI: the params loader (arbitrary text, params files
//! with random keys and values, arbitrary overrides) and the input decoders
//! (arbitrary DDS payloads for each input type) never panic; every refusal
//! names what it refused; what is accepted is finite and within its limits,
//! and a simulator built from accepted parameters steps without panicking
//! and with a finite state or a step error.
//!
//! `DRILLSTRING_FUZZ_CASES` sets the cases per property (CI: the defaults
//! below, about ten seconds in all); a long local run: `DRILLSTRING_FUZZ_CASES=100000
//! cargo test --release --test suite fuzz`.

use drillstring_sim::inputs::{InputLimits, VardCommand};
use drillstring_sim::msgs;
use drillstring_sim::params::spec::{Kind, SPECS};
use drillstring_sim::params::ParamSet;
use drillstring_sim::{Params, Simulator};
use proptest::prelude::*;
use rustdds::no_key::DeserializerAdapter;
use rustdds::{CDRDeserializerAdapter, RepresentationIdentifier};

fn config(default_cases: u32) -> ProptestConfig {
    let cases = std::env::var("DRILLSTRING_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default_cases);
    ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

const NODE_NAMES: [&str; 2] = ["drillstring_sim", "/drillstring/drillstring_sim"];

fn names() -> Vec<String> {
    NODE_NAMES.iter().map(|s| s.to_string()).collect()
}

/// A YAML scalar or small collection as a user (or a broken tool) writes it.
fn yaml_value() -> impl Strategy<Value = String> {
    let scalar = prop_oneof![
        any::<f64>().prop_map(|x| format!("{x:?}")),
        any::<i64>().prop_map(|x| x.to_string()),
        Just(".nan".to_string()),
        Just("-.inf".to_string()),
        Just("1e400".to_string()),
        Just("~".to_string()),
        Just("''".to_string()),
        any::<bool>().prop_map(|b| b.to_string()),
        "[a-z_]{0,12}",
        "\"[ -~]{0,16}\"".prop_map(|s| s.replace('\\', "")),
        (0.0f64..1e3).prop_map(|x| format!("{x}")),
        (1usize..400).prop_map(|n| n.to_string()),
    ];
    scalar.prop_recursive(2, 8, 4, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..4).prop_map(|v| format!("[{}]", v.join(", "))),
            prop::collection::vec(("[a-z]{1,6}", inner), 0..3).prop_map(|v| {
                let items: Vec<String> = v.iter().map(|(k, x)| format!("{k}: {x}")).collect();
                format!("{{{}}}", items.join(", "))
            }),
        ]
    })
}

/// A schema key, a near miss, or a scripted-load key.
fn key() -> impl Strategy<Value = String> {
    let known: Vec<&'static str> = SPECS.iter().map(|s| s.key).collect();
    prop_oneof![
        4 => prop::sample::select(known.clone()).prop_map(str::to_string),
        1 => prop::sample::select(known).prop_map(|k| format!("{k}x")),
        1 => "loads\\.[a-z]{1,4}\\.(depth|magnitude|direction|start|kind)",
        1 => "[a-z_.]{1,20}",
    ]
}

/// A schema key with a value of its own kind, mostly in range (finite
/// bounds clipped to +-1e6, so that the edges are reached too).
fn typed_entry() -> impl Strategy<Value = (String, String)> {
    prop::sample::select(SPECS.to_vec()).prop_flat_map(|spec| {
        let key = spec.key.to_string();
        let value: BoxedStrategy<String> = match spec.kind {
            Kind::Float { min, max, .. } => {
                let (lo, hi) = (min.max(-1e6), max.min(1e6));
                prop_oneof![
                    4 => (lo..=hi).prop_map(|x| format!("{x:?}")),
                    1 => prop::sample::select(vec![lo, hi]).prop_map(|x| format!("{x:?}")),
                ]
                .boxed()
            }
            Kind::Int { min, max } => (min.max(-1_000)..=max.min(400))
                .prop_map(|x| x.to_string())
                .boxed(),
            Kind::Bool => any::<bool>().prop_map(|b| b.to_string()).boxed(),
            Kind::Choice(options) => prop::sample::select(options.to_vec())
                .prop_map(str::to_string)
                .boxed(),
            _ => yaml_value().boxed(),
        };
        value.prop_map(move |v| (key.clone(), v))
    })
}

/// A params file of the rcl layout with random keys and values, under one
/// of the section names rcl accepts (or one that does not apply).
fn params_file() -> impl Strategy<Value = String> {
    let section = prop::sample::select(vec![
        "/**",
        "drillstring_sim",
        "/**/drillstring_sim",
        "other",
        "/drillstring/*",
    ]);
    let entry = prop_oneof![4 => typed_entry(), 1 => (key(), yaml_value())];
    (section, prop::collection::vec(entry, 0..8)).prop_map(|(section, kv)| {
        let mut text = format!("{section}:\n  ros__parameters:\n");
        for (k, v) in kv {
            text.push_str(&format!("    {k}: {v}\n"));
        }
        text
    })
}

/// Steps a simulator built from accepted parameters: no panic, and each
/// step either errs or leaves a finite state.
fn steps_cleanly(p: &Params) {
    if p.string.segments > 400 {
        return; // valid, but statics on thousands of bodies per case is too slow for CI
    }
    let Ok(mut sim) = Simulator::new(p) else {
        return;
    };
    for _ in 0..3 {
        if sim.step().is_err() {
            return;
        }
        let s = sim.state();
        assert!(
            s.bodies.iter().all(|b| {
                b.position
                    .iter()
                    .chain(b.velocity.iter())
                    .chain(b.omega.iter())
                    .all(|x| x.is_finite())
                    && b.orientation.coords.iter().all(|x| x.is_finite())
            }),
            "a step succeeded with a non-finite state"
        );
    }
}

/// Every error of the loader says what it refused: a key, a file, or the
/// override's text.
fn names_what_it_refused(e: &str, keys: &[String]) {
    let named = keys.iter().any(|k| e.contains(k.as_str()))
        || e.contains("params file")
        || e.contains("parameter `")
        || e.contains("override");
    assert!(named, "error names nothing it refused: {e}");
}

proptest! {
    #![proptest_config(config(20000))]

    #[test]
    fn arbitrary_text_never_panics_the_loader(text in "\\PC{0,300}") {
        let mut set = ParamSet::new();
        if let Err(e) = set.merge_yaml(&text, "fuzz.yaml", &names()) {
            names_what_it_refused(&e.to_string(), &[]);
        }
    }

    #[test]
    fn arbitrary_overrides_never_panic(o in "[ -~]{0,60}") {
        let mut set = ParamSet::new();
        match set.apply_override(&o) {
            Err(e) => names_what_it_refused(&e.to_string(), std::slice::from_ref(&o)),
            Ok(()) => {
                if let Err(e) = Params::from_set(&set) {
                    names_what_it_refused(&e.to_string(), &[]);
                }
            }
        }
    }
}

proptest! {
    #![proptest_config(config(5000))]

    #[test]
    fn random_params_files_are_refused_clearly_or_run(text in params_file()) {
        let mut set = ParamSet::new();
        match set.merge_yaml(&text, "fuzz.yaml", &names()) {
            Err(e) => names_what_it_refused(&e.to_string(), &[]),
            Ok(()) => match Params::from_set(&set) {
                Err(e) => names_what_it_refused(&e.to_string(), &[]),
                Ok(p) => steps_cleanly(&p),
            },
        }
    }
}

/// Decodes a DDS payload (4-byte encapsulation header, then CDR) as the
/// node's subscriptions do.
fn decode<T: serde::de::DeserializeOwned>(payload: &[u8]) -> Option<T> {
    if payload.len() < 4 {
        return None;
    }
    let rep = RepresentationIdentifier::from_bytes(&payload[..2]).ok()?;
    CDRDeserializerAdapter::<T>::from_bytes(&payload[4..], rep).ok()
}

/// A payload: random bytes, or a valid CDR header and random body, or a
/// valid message cut or extended.
fn payload() -> impl Strategy<Value = Vec<u8>> {
    prop_oneof![
        prop::collection::vec(any::<u8>(), 0..64),
        prop::collection::vec(any::<u8>(), 0..64).prop_map(|b| [vec![0, 1, 0, 0], b].concat()),
        prop::collection::vec(any::<u8>(), 0..64).prop_map(|b| [vec![0, 0, 0, 0], b].concat()),
    ]
}

proptest! {
    #![proptest_config(config(50000))]

    #[test]
    fn arbitrary_payloads_never_panic_the_decoders_and_only_limits_pass(bytes in payload()) {
        let p = Params::default();
        let limits = InputLimits::new(&p);
        if let Some(m) = decode::<msgs::SurfaceTorque>(&bytes) {
            if let Ok(t) = limits.surface_torque("surface_torque.torque", m.torque) {
                prop_assert!(t.is_finite() && t.abs() <= p.top.max_surface_torque);
            }
        }
        if let Some(m) = decode::<msgs::HookLoad>(&bytes) {
            if let Ok(l) = limits.hook_load("hook_load.load", m.load) {
                prop_assert!(l.is_finite() && (0.0..=p.top.max_hook_load).contains(&l));
            }
        }
        if let Some(m) = decode::<msgs::VardCommand>(&bytes) {
            let cmd = VardCommand { enabled: m.enabled, amplitude: m.amplitude, frequency: m.frequency };
            if let Ok(c) = limits.vard("vard_command", cmd) {
                prop_assert!(c.amplitude.is_finite() && c.frequency.is_finite());
                prop_assert!(c.amplitude >= 0.0 && c.amplitude <= p.vard.max_amplitude);
            }
        }
    }
}

#[test]
fn the_random_files_reach_the_simulator() {
    // The structured strategy only tests the simulator if some of its files
    // are accepted: at least one in twenty of them must be.
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let mut runner = TestRunner::deterministic();
    let strategy = params_file();
    let n = 400;
    let accepted = (0..n)
        .filter(|_| {
            let text = strategy.new_tree(&mut runner).unwrap().current();
            let mut set = ParamSet::new();
            set.merge_yaml(&text, "fuzz.yaml", &names()).is_ok() && Params::from_set(&set).is_ok()
        })
        .count();
    eprintln!("{accepted} of {n} random files accepted");
    assert!(
        accepted * 20 >= n,
        "only {accepted} of {n} random files accepted"
    );
}
