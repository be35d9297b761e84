//! Parameters: every shipped params file is valid; bad input is refused
//! with an error naming the key, the value and what is allowed; nothing runs
//! on invalid input; docs/parameters.md is the schema's own table.

use drillstring_sim::params::{spec, ParamError, ParamSet, Params};
use std::process::Command;

fn load_text(yaml: &str) -> Result<Params, ParamError> {
    let mut set = ParamSet::new();
    set.merge_yaml(yaml, "test.yaml", &["drillstring_sim".to_string()])?;
    Params::from_set(&set)
}

fn with(key_yaml: &str) -> Result<Params, ParamError> {
    load_text(&format!("drillstring_sim:\n  ros__parameters:\n{key_yaml}"))
}

fn message(r: Result<Params, ParamError>) -> (ParamError, String) {
    let e = r.expect_err("must be refused");
    let m = e.to_string();
    (e, m)
}

#[test]
fn every_shipped_params_file_is_valid_and_builds_a_simulator() {
    let mut count = 0;
    for entry in std::fs::read_dir("params").unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("yaml") {
            continue;
        }
        let p = path.to_str().unwrap();
        let (params, _) = Params::load(p, &[]).unwrap_or_else(|e| panic!("{p}: {e}"));
        drillstring_sim::Simulator::new(&params).unwrap_or_else(|e| panic!("{p}: {e}"));
        count += 1;
    }
    assert!(count >= 9, "the default and the eight thesis scenarios");
}

#[test]
fn schema_defaults_are_valid() {
    Params::from_set(&ParamSet::new()).unwrap();
}

#[test]
fn unknown_key_is_named_with_a_suggestion() {
    let (e, m) = message(with("    string:\n      lenght: 60.0\n"));
    assert_eq!(e.key(), Some("string.lenght"));
    assert!(
        m.contains("string.lenght") && m.contains("string.length"),
        "{m}"
    );
}

#[test]
fn wrong_type_names_key_value_and_expected_type() {
    let (e, m) = message(with("    string:\n      segments: thirty\n"));
    assert_eq!(e.key(), Some("string.segments"));
    assert!(m.contains("\"thirty\"") && m.contains("integer"), "{m}");
    let (_, m) = message(with("    gravity:\n      enabled: 1.5\n"));
    assert!(
        m.contains("gravity.enabled") && m.contains("true or false"),
        "{m}"
    );
}

#[test]
fn out_of_range_values_name_the_allowed_range() {
    for (yaml, key, value) in [
        ("    string:\n      segments: 0\n", "string.segments", "0"),
        (
            "    string:\n      density: -7860.0\n",
            "string.density",
            "-7860.0",
        ),
        (
            "    simulation:\n      time_step: 0.5\n",
            "simulation.time_step",
            "0.5",
        ),
        (
            "    top:\n      axial: floating\n",
            "top.axial",
            "\"floating\"",
        ),
        (
            "    string:\n      poisson_ratio: .nan\n",
            "string.poisson_ratio",
            "NaN",
        ),
    ] {
        let (e, m) = message(with(yaml));
        assert_eq!(e.key(), Some(key), "{m}");
        assert!(m.contains(value) && m.contains("allowed"), "{m}");
    }
}

#[test]
fn cross_field_errors_name_the_conflict() {
    let (e, m) = message(with(
        "    string:\n      inner_diameter: 0.2\n      outer_diameter: 0.2\n",
    ));
    assert_eq!(e.key(), Some("string.inner_diameter"));
    assert!(m.contains("0.2") && m.contains("outer_diameter"), "{m}");
    let (e, m) = message(with("    stabilizers:\n      depths: [20.0, 75.0]\n"));
    assert_eq!(e.key(), Some("stabilizers.depths"));
    assert!(m.contains("75.0") && m.contains("below the bit"), "{m}");
    let (_, m) = message(with("    stabilizers:\n      depths: [30.0, 20.0]\n"));
    assert!(m.contains("increasing"), "{m}");
    let (e, m) = message(with("    top:\n      surface_torque: 70000.0\n"));
    assert_eq!(e.key(), Some("top.surface_torque"));
    assert!(
        m.contains("70000.0") && m.contains("max_surface_torque"),
        "{m}"
    );
    let (e, _) = message(with(
        "    loads:\n      names: [kick]\n      kik:\n        magnitude: 1.0\n",
    ));
    assert_eq!(e.key(), Some("loads.kik.magnitude"));
}

/// The VARD tool's command range keeps 5 steps per period. Not given, it
/// follows the step (a longer step runs as asked, the tool's defaults
/// lowered to the bound, and `ros2 param get` reports what is used);
/// given beyond the bound it is refused by name.
#[test]
fn the_vard_tools_defaults_follow_the_step() {
    let at = |h: f64| with(&format!("    simulation:\n      time_step: {h}\n"));
    let p = at(0.001).expect("1 ms");
    assert_eq!((p.vard.max_frequency, p.vard.frequency), (200.0, 100.0));
    // 0.2 / 0.005 s: 40 Hz, the range and the frequency both.
    let p = at(0.005).expect("5 ms");
    assert!((p.vard.max_frequency - 40.0).abs() < 1e-9, "{:?}", p.vard);
    assert_eq!(p.vard.frequency, p.vard.max_frequency);
    // 2.5 ms: the range is 80 Hz, the frequency keeps its 100 Hz default
    // only where the range allows it: 80 Hz.
    let p = at(0.0025).expect("2.5 ms");
    assert!((p.vard.frequency - 80.0).abs() < 1e-9, "{:?}", p.vard);
    // A frequency given under the lowered range is kept.
    let p = with("    simulation:\n      time_step: 0.005\n    vard:\n      frequency: 25.0\n")
        .expect("25 Hz at 5 ms");
    assert_eq!(p.vard.frequency, 25.0);
    let mut set = ParamSet::new();
    set.apply_override("simulation.time_step=0.005").unwrap();
    let listed = set.effective();
    let get = |k: &str| {
        listed
            .iter()
            .find(|(key, _)| key == k)
            .map(|(_, v)| v.to_string())
    };
    let listed = get("vard.max_frequency").and_then(|v| v.parse::<f64>().ok());
    assert_eq!(listed, Some(p.vard.max_frequency));
    // Given beyond the bound: refused, naming the key, the value and the bound.
    let (e, m) = message(with(
        "    simulation:\n      time_step: 0.005\n    vard:\n      max_frequency: 100.0\n",
    ));
    assert_eq!(e.key(), Some("vard.max_frequency"));
    assert!(
        m.contains("100.0") && m.contains("0.2 / simulation.time_step"),
        "{m}"
    );
}

#[test]
fn ros_layout_sections_apply_in_rcl_order() {
    // `/**` first, then the node's own section overrides it.
    let p = load_text(
        "/**:\n  ros__parameters:\n    string:\n      segments: 12\n    gravity:\n      acceleration: 9.7\n\
         drillstring_sim:\n  ros__parameters:\n    string:\n      segments: 20\n",
    )
    .unwrap();
    assert_eq!(p.string.segments, 20);
    assert_eq!(p.gravity, 9.7);
    let (_, m) = message(load_text("other_node:\n  ros__parameters:\n    a: 1\n"));
    assert!(
        m.contains("drillstring_sim") && m.contains("other_node"),
        "{m}"
    );
    let (_, m) = message(load_text("drillstring_sim:\n  string:\n    segments: 3\n"));
    assert!(m.contains("ros__parameters"), "{m}");
}

#[test]
fn overrides_use_yaml_values_and_are_checked() {
    let mut set = ParamSet::new();
    set.apply_override("stabilizers.depths=[10, 20.5]").unwrap();
    set.apply_override("top.axial:=hook_load").unwrap();
    let p = Params::from_set(&set).unwrap();
    assert_eq!(p.stabilizers.depths, vec![10.0, 20.5]);
    assert!(set.apply_override("string.segments=-3").is_err());
    assert!(set.apply_override("no_equals_sign").is_err());
}

#[test]
fn cli_refuses_bad_params_with_the_key_and_runs_nothing() {
    let dir = std::env::temp_dir().join(format!("ds_params_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("never.csv");
    let res = Command::new(env!("CARGO_BIN_EXE_drillstring_sim"))
        .args([
            "simulate",
            "--params",
            "params/default.yaml",
            "--set",
            "string.inner_diameter=0.3",
        ])
        .args(["--duration", "1", "--output", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!res.status.success());
    let err = String::from_utf8_lossy(&res.stderr);
    assert!(
        err.contains("string.inner_diameter") && err.contains("0.3"),
        "{err}"
    );
    assert!(!out.exists(), "nothing may run on invalid input");
}

#[test]
fn docs_parameter_table_is_the_schema() {
    let doc = std::fs::read_to_string("docs/parameters.md").unwrap();
    let begin = "<!-- BEGIN GENERATED TABLE -->\n";
    let end = "<!-- END GENERATED TABLE -->";
    let a = doc.find(begin).expect("begin marker") + begin.len();
    let b = doc.find(end).expect("end marker");
    assert_eq!(
        &doc[a..b],
        spec::markdown_table(),
        "docs/parameters.md is stale: run `drillstring_sim params-table` and paste it between the markers"
    );
}

/// Every choice the schema allows for every choice key (the fixed ones and
/// a scripted load's) is mapped by the code: building parameters with it
/// gives parameters or a cross-field error, never the panic of an unmapped
/// choice (there are no catch-all arms that would turn a new choice into
/// some other one silently).
#[test]
fn every_schema_choice_is_mapped_by_the_code() {
    use drillstring_sim::params::spec::{Kind, LOAD_FIELDS, SPECS};
    let mut tried = 0;
    for s in SPECS {
        if let Kind::Choice(choices) = s.kind {
            for c in choices {
                let r = std::panic::catch_unwind(|| {
                    with(
                        &format!("    {}: {c}\n", s.key)
                            .replace(&format!("    {}:", s.key), &nested_yaml(s.key)),
                    )
                });
                assert!(r.is_ok(), "{} = {c} is not mapped", s.key);
                tried += 1;
            }
        }
    }
    for s in LOAD_FIELDS {
        if let Kind::Choice(choices) = s.kind {
            for c in choices {
                let yaml = format!(
                    "    loads:\n      names: [probe]\n      probe:\n        depth: 30.0\n        {}: {c}\n",
                    s.key
                );
                let r = std::panic::catch_unwind(|| with(&yaml));
                assert!(r.is_ok(), "loads.<name>.{} = {c} is not mapped", s.key);
                tried += 1;
            }
        }
    }
    assert!(tried >= 20, "only {tried} choices tried");
}

/// `a.b.c` as nested YAML keys under `ros__parameters:` (to be followed by
/// the value), indented as `with` expects.
fn nested_yaml(key: &str) -> String {
    let parts: Vec<&str> = key.split('.').collect();
    let mut out = String::new();
    for (i, p) in parts.iter().enumerate() {
        let indent = "  ".repeat(i + 2);
        if i + 1 < parts.len() {
            out.push_str(&format!("{indent}{p}:\n"));
        } else {
            out.push_str(&format!("{indent}{p}:"));
        }
    }
    out
}
