//! A fuzz harness for the scenario and grid parsers and the simulation behind them: random
//! scenario texts (valid ones with random values, hostile ones with random types, sizes and
//! bytes), run with small limits. The only property asserted is a clean outcome: `Ok`, or a
//! typed error, with no panic and no run beyond the limits (a hang would time the test out).

use proptest::prelude::*;
use sailform_core::formation::simulate_runs;
use sailform_core::scenario::{Scenario, ScenarioError};
use sailform_core::sweep::{Axis, Grid};
use serde_json::{Value, json};

/// Small limits: a run may ask for at most a few revolutions and thousands of steps.
fn small_limits() -> Value {
    json!({
        "max_revolutions": 3.0,
        "max_samples": 2000,
        "max_steps": 200000,
        "max_grid_points": 50,
        "max_planner_columns": 400,
        "max_memory_mb": 16.0
    })
}

fn paper_value() -> Value {
    serde_json::to_value(Scenario::paper()).expect("the paper scenario serialises")
}

/// The fields a mutation may hit (dotted paths of the scenario file).
const FIELDS: [&str; 22] = [
    "chief.p_m",
    "chief.inc_deg",
    "chief.raan_deg",
    "chief.q",
    "chief.k",
    "chief.u_deg",
    "deputy.p_m",
    "deputy.inc_deg",
    "deputy.q",
    "sail.area_to_mass",
    "sail.reflectivity",
    "sail.solar_pressure",
    "simulation.duration_periods",
    "simulation.samples_per_rev",
    "simulation.strategies",
    "integrator.rtol",
    "integrator.atol",
    "integrator.h_max",
    "integrator.max_steps",
    "integrator.method",
    "body.radius",
    "sun.longitude_deg",
];

fn any_number() -> impl Strategy<Value = f64> {
    prop_oneof![
        -1e3..1e3f64,
        6.5e6..8.5e6f64,
        Just(0.0),
        Just(-0.0),
        Just(1e308),
        Just(-1e308),
        Just(1e-300),
        Just(f64::MAX),
        Just(f64::MIN_POSITIVE),
        any::<f64>(),
    ]
}

fn any_json() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        any_number()
            .prop_map(|x| serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)),
        any::<i64>().prop_map(|x| json!(x)),
        any::<u64>().prop_map(|x| json!(x)),
        any::<bool>().prop_map(Value::Bool),
        ".{0,12}".prop_map(Value::String),
        Just(Value::Null),
        Just(json!(["no_sail", "kept", "retargeted", "maintain"])),
    ];
    leaf.prop_recursive(3, 16, 4, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..4).prop_map(Value::Array),
            prop::collection::btree_map("[a-z_]{1,8}", inner, 0..3)
                .prop_map(|m| Value::Object(m.into_iter().collect())),
        ]
    })
}

fn set(v: &mut Value, path: &str, x: Value) {
    let mut cur = v;
    let parts: Vec<&str> = path.split('.').collect();
    for p in &parts[..parts.len() - 1] {
        if !cur.is_object() {
            return;
        }
        cur = cur
            .as_object_mut()
            .expect("checked")
            .entry((*p).to_string())
            .or_insert_with(|| json!({}));
    }
    if let Some(obj) = cur.as_object_mut() {
        obj.insert(parts[parts.len() - 1].to_string(), x);
    }
}

/// Parses, resolves and (when valid) simulates; any error is fine, a panic fails the test.
fn run_clean(text: &str) {
    let Ok(scenario) = Scenario::from_json_str(text) else {
        return;
    };
    let Ok(resolved) = scenario.resolve() else {
        return;
    };
    let mut progress = |_: f64| true;
    let _ = simulate_runs(&resolved.formation, &resolved.runs, false, &mut progress);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Valid layouts with random values at random fields, with small limits.
    #[test]
    fn random_values_end_cleanly(
        edits in prop::collection::vec((0..FIELDS.len(), any_json()), 1..4),
        strategies in prop::sample::subsequence(vec!["no_sail", "kept", "retargeted"], 1..=2),
    ) {
        let mut v = paper_value();
        set(&mut v, "limits", small_limits());
        set(&mut v, "simulation.duration_periods", json!(1.0));
        set(&mut v, "simulation.strategies", json!(strategies));
        for (k, x) in edits {
            set(&mut v, FIELDS[k], x);
        }
        run_clean(&v.to_string());
    }

    /// Random numbers only, where they are numbers: deeper into resolve and the simulation.
    #[test]
    fn random_numbers_end_cleanly(
        edits in prop::collection::vec((0..13usize, any_number()), 1..4),
    ) {
        let mut v = paper_value();
        set(&mut v, "limits", small_limits());
        set(&mut v, "simulation.duration_periods", json!(1.0));
        set(&mut v, "simulation.strategies", json!(["no_sail", "kept"]));
        for (k, x) in edits {
            if let Some(n) = serde_json::Number::from_f64(x) {
                set(&mut v, FIELDS[k], Value::Number(n));
            }
        }
        run_clean(&v.to_string());
    }

    /// Random text and bytes as TOML and JSON: a parse error or a scenario, never a panic.
    #[test]
    fn random_text_parses_cleanly(bytes in prop::collection::vec(any::<u8>(), 0..512)) {
        let text = String::from_utf8_lossy(&bytes);
        let _ = Scenario::from_toml_str(&text);
        let _ = Scenario::from_json_str(&text);
    }

    /// Random grids over random fields, with a small grid-point limit.
    #[test]
    fn random_grids_expand_cleanly(
        axes in prop::collection::vec(
            (prop::sample::select(FIELDS.to_vec()), prop::collection::vec(any_number(), 0..12)),
            0..4,
        ),
    ) {
        let mut base = paper_value();
        set(&mut base, "limits", small_limits());
        let Ok(base) = serde_json::from_value::<Scenario>(base) else {
            return Ok(());
        };
        let grid = Grid {
            base,
            axes: axes
                .into_iter()
                .map(|(field, values)| Axis { field: field.to_string(), values })
                .collect(),
        };
        match grid.scenarios() {
            Ok(s) => prop_assert!(s.len() <= 50),
            Err(
                ScenarioError::Parse { .. }
                | ScenarioError::TooLarge { .. }
                | ScenarioError::Invalid { .. },
            ) => {}
            Err(e) => prop_assert!(false, "a grid's expansion resolves nothing: {e}"),
        }
    }
}

/// Hostile sizes: a deep nesting, a long array and an over-long text are refused, not parsed
/// into gigabytes.
#[test]
fn hostile_sizes_are_refused() {
    let deep = "[".repeat(100_000) + &"]".repeat(100_000);
    assert!(Scenario::from_json_str(&deep).is_err());
    assert!(Scenario::from_toml_str(&format!("x = {deep}")).is_err());
    let long = format!("x = [{}]", "1,".repeat(1 << 20));
    let err = Scenario::from_toml_str(&long).unwrap_err().to_string();
    assert!(err.contains("bytes"), "{err}");
}
