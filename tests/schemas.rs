//! JSON Schemas of the command documents (`docs/schema/<name>.json`, generated from the
//! typed outputs with schemars), and every snapshot case's real `--json` output validated
//! against its command's schema.
//!
//! Refreshing the schema files after a change of an output type:
//!
//! ```text
//! UPDATE_SCHEMAS=1 cargo test --test schemas
//! git diff docs/schema/
//! ```
//!
//! The cases are those of `tests/snapshots.rs` (read from its source, so there is one list);
//! a case is validated when its command has a schema here.

mod common;

use serde_json::Value;
use std::path::PathBuf;

/// (schema file name, the command words its documents have, the schema).
fn schemas() -> Vec<(&'static str, &'static str, Value)> {
    use modalkit::commands::{
        alias, autocorr, campaign, check, damping, frf, info, model, modes, oma, psd, report,
        spectrogram, synth,
    };
    let v = |s: schemars::Schema| serde_json::to_value(s).expect("a schema is JSON");
    vec![
        ("synth", "synth", v(synth::SynthOutput::json_schema())),
        (
            "model-sdof",
            "model sdof",
            v(model::SdofOutput::json_schema()),
        ),
        (
            "model-mdof",
            "model mdof",
            v(model::MdofOutput::json_schema()),
        ),
        ("alias", "alias", v(alias::AliasOutput::json_schema())),
        ("frf", "frf", v(frf::FrfOutput::json_schema())),
        ("modes", "modes", v(modes::ModesOutput::json_schema())),
        (
            "damping",
            "damping",
            v(damping::DampingOutput::json_schema()),
        ),
        ("oma", "oma", v(oma::OmaOutput::json_schema())),
        ("info", "info", v(info::InfoOutput::json_schema())),
        ("psd", "psd", v(psd::PsdOutput::json_schema())),
        (
            "autocorr",
            "autocorr",
            v(autocorr::AutocorrOutput::json_schema()),
        ),
        (
            "spectrogram",
            "spectrogram",
            v(spectrogram::SpectrogramOutput::json_schema()),
        ),
        ("check", "check", v(check::CheckOutput::json_schema())),
        (
            "campaign",
            "campaign",
            v(campaign::CampaignOutput::json_schema()),
        ),
        ("report", "report", v(report::ReportOutput::json_schema())),
    ]
}

/// Command lines on the example data in `data/` that the snapshot cases do not cover, with
/// the schema each document must satisfy (`report TEST.toml` writes the campaign document;
/// `oma` has its snapshot cases on the real operational record only).
const EXAMPLE_LINES: &[(&str, &str)] = &[
    (
        "campaign",
        "campaign data/campaign/test.toml -o {tmp}/campaign --json",
    ),
    (
        "campaign",
        "report data/campaign/test.toml -o {tmp}/campaign --json",
    ),
    ("oma", "oma data/hammer_3dof.csv --channels acc1,acc2,acc3"),
    (
        "oma",
        "oma data/hammer_3dof.csv --channels acc1,acc2,acc3 --method fdd",
    ),
    (
        "oma",
        "oma data/hammer_3dof.csv --channels acc1,acc2,acc3 --method ssi",
    ),
];

#[test]
fn the_example_data_validates_against_its_schemas() {
    // EXAMPLE_LINES, and every record in data/ through info, psd, autocorr, spectrogram and
    // check, and two UFF files through info (one with time data, one with none: its sample
    // rate is null).
    let mut records: Vec<String> = std::fs::read_dir(common::root().join("data"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "csv" || x == "wav"))
        .map(|p| format!("data/{}", p.file_name().unwrap().to_str().unwrap()))
        .collect();
    records.sort();
    assert!(records.len() >= 4, "{records:?}");
    let mut lines: Vec<(&str, String)> = EXAMPLE_LINES
        .iter()
        .map(|(name, line)| (*name, line.to_string()))
        .collect();
    for r in &records {
        for (name, cmd) in [
            ("info", "info"),
            ("psd", "psd"),
            ("psd", "psd --cross"),
            ("autocorr", "autocorr"),
            ("check", "check"),
        ] {
            lines.push((name, format!("{cmd} {r}")));
        }
        lines.push(("spectrogram", format!("spectrogram {r} --channel 1")));
    }
    for uff in [
        "tests/data/uff/written_by_modalkit/time_ascii_double.uff",
        "tests/data/uff/pyuff_samples/testlab_151_164_18_15_82.uff",
    ] {
        lines.push(("info", format!("info {uff}")));
    }
    let schemas = schemas();
    let mut failures = Vec::new();
    for (name, line) in &lines {
        let (_, _, schema) = schemas
            .iter()
            .find(|(n, _, _)| n == name)
            .expect("a schema of that name");
        note_violations(schema, line, line, &mut failures);
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Runs `line` and validates its document against `schema`; a failure (the first 10
/// violations) is added to `failures` under `label`.
fn note_violations(schema: &Value, line: &str, label: &str, failures: &mut Vec<String>) {
    let mut errors = Vec::new();
    validate(schema, schema, &run_case(line), "$", &mut errors);
    if !errors.is_empty() {
        errors.truncate(10);
        failures.push(format!("{label}:\n    {}", errors.join("\n    ")));
    }
}

fn schema_dir() -> PathBuf {
    common::root().join("docs/schema")
}

#[test]
fn schema_files_are_generated_from_the_types() {
    let update = std::env::var("UPDATE_SCHEMAS").is_ok_and(|v| v == "1");
    let mut stale = Vec::new();
    for (name, _, schema) in schemas() {
        let path = schema_dir().join(format!("{name}.json"));
        let text = serde_json::to_string_pretty(&schema).unwrap() + "\n";
        if update {
            std::fs::create_dir_all(schema_dir()).unwrap();
            std::fs::write(&path, text).unwrap();
        } else if std::fs::read_to_string(&path).ok().as_deref() != Some(text.as_str()) {
            stale.push(path.display().to_string());
        }
    }
    assert!(
        stale.is_empty(),
        "schema files differ from the types (UPDATE_SCHEMAS=1 cargo test --test schemas): {stale:?}"
    );
}

#[test]
fn every_case_validates_against_its_schema() {
    let schemas = schemas();
    let mut checked = 0;
    let mut failures = Vec::new();
    for (case, line) in snapshot_cases() {
        let Some((_, _, schema)) = schemas
            .iter()
            .find(|(_, words, _)| line == *words || line.starts_with(&format!("{words} ")))
        else {
            continue;
        };
        note_violations(schema, &line, &format!("{case} ({line})"), &mut failures);
        checked += 1;
    }
    // Every schema is exercised by at least one case (here or on the example data).
    for (name, words, _) in &schemas {
        assert!(
            snapshot_cases().iter().any(|(_, l)| l.starts_with(words))
                || EXAMPLE_LINES.iter().any(|(n, _)| n == name),
            "no snapshot case runs `{words}` for docs/schema/{name}.json"
        );
    }
    assert!(checked > 0);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_validator_refuses_what_the_schema_does_not_allow() {
    // A check of the checker: one document that passes, and each kind of violation found.
    let (_, _, schema) = &schemas()[1];
    let good = run_case("model sdof --mass 1 --stiffness 1000 --damping 3");
    let mut errors = Vec::new();
    validate(schema, schema, &good, "$", &mut errors);
    assert!(errors.is_empty(), "{errors:?}");
    let mut bad = good.clone();
    bad["zeta"] = Value::String("0.05".into());
    bad.as_object_mut().unwrap().remove("poles");
    bad["settings"]["mass_kg"] = Value::Null;
    bad["warnings"] = serde_json::json!([{"code": 1}]);
    let mut errors = Vec::new();
    validate(schema, schema, &bad, "$", &mut errors);
    let all = errors.join("\n");
    for want in [
        "$.zeta: \"0.05\" is not of type",
        "the required field 'poles' is missing",
        "$.settings.mass_kg: null is not of type",
        "$.warnings[0].code: 1 is not of type",
        "$.warnings[0]: the required field 'message' is missing",
    ] {
        assert!(all.contains(want), "'{want}' not in:\n{all}");
    }
}

#[test]
fn the_frf_modes_damping_and_oma_schemas_refuse_what_they_do_not_allow() {
    // The hand-written schemas (complex arrays, output selection) and the two layouts of
    // `modes` are checked: a good document passes, a damaged one fails where it is damaged.
    let schema_of = |name: &str| {
        schemas()
            .into_iter()
            .find(|(n, _, _)| *n == name)
            .map(|(_, _, s)| s)
            .unwrap()
    };
    let check = |schema: &Value, doc: &Value| {
        let mut errors = Vec::new();
        validate(schema, schema, doc, "$", &mut errors);
        errors.join("\n")
    };
    let frf = schema_of("frf");
    let good = run_case("frf data/hammer_3dof.csv --input force --output acc1");
    assert_eq!(check(&frf, &good), "");
    let mut bad = good.clone();
    bad["frf"][0]["h1"]["re"][3] = Value::String("0.1".into());
    bad["frf"][0]["h2"].as_object_mut().unwrap().remove("im");
    bad["frf"][0]["h2"]["extra"] = Value::Bool(true);
    bad["settings"]["output"] = serde_json::json!(["acc1"]);
    bad["hits"][0]["bandwidth_hz"] = Value::String("wide".into());
    let all = check(&frf, &bad);
    for want in [
        "$.frf[0].h1.re[3]: \"0.1\" is not of type [\"number\",\"null\"]",
        "$.frf[0].h2: the required field 'im' is missing",
        "$.frf[0].h2.extra: a field the schema does not have",
        "$.settings.output: [\"acc1\"] is not of type \"string\"",
        "$.hits[0].bandwidth_hz:",
    ] {
        assert!(all.contains(want), "'{want}' not in:\n{all}");
    }
    // NaN is written as null, which the number-or-null arrays take.
    let mut nan = good.clone();
    nan["frf"][0]["h1"]["re"][0] = Value::Null;
    nan["frf"][0]["coherence"][0] = Value::Null;
    assert_eq!(check(&frf, &nan), "");

    let modes = schema_of("modes");
    for line in [
        "modes data/hammer_3dof.csv --input force --output all",
        "modes data/hammer_3dof.csv --input force --output all --method lscf",
    ] {
        let good = run_case(line);
        assert_eq!(check(&modes, &good), "", "{line}");
        let mut bad = good.clone();
        bad["modes"][0]["frequency_hz"] = Value::String("19".into());
        assert!(
            check(&modes, &bad).contains("matches 0 of the 2 anyOf schemas"),
            "{line}"
        );
    }

    let damping = schema_of("damping");
    let good = run_case("damping data/decay_sdof.csv");
    assert_eq!(check(&damping, &good), "");
    let mut bad = good.clone();
    bad["zeta_ci95"] = serde_json::json!([0.01]);
    bad.as_object_mut().unwrap().remove("fit");
    let all = check(&damping, &bad);
    for want in [
        "$.zeta_ci95: 1 items, fewer than 2",
        "$: the required field 'fit' is missing",
    ] {
        assert!(all.contains(want), "'{want}' not in:\n{all}");
    }

    let oma = schema_of("oma");
    let good = run_case("oma data/hammer_3dof.csv --channels acc1,acc2,acc3");
    assert_eq!(check(&oma, &good), "");
    let mut bad = good.clone();
    bad["method"] = Value::String("pp".into());
    bad["settings"]["spectral"]["nperseg"] = serde_json::json!(-1);
    let all = check(&oma, &bad);
    for want in [
        "$.method: \"pp\" matches 0 of the 3 oneOf schemas",
        "$.settings.spectral.nperseg: -1 is below the minimum 0",
    ] {
        assert!(all.contains(want), "'{want}' not in:\n{all}");
    }
}

#[test]
fn a_number_array_takes_numbers_or_null_and_nothing_else() {
    // A non-finite value is written as null; the psd schema must allow that, and still refuse
    // a string or a missing field.
    let schemas = schemas();
    let (_, _, schema) = schemas.iter().find(|(n, _, _)| *n == "psd").unwrap();
    let good = run_case("psd data/decay_sdof.csv");
    let mut with_null = good.clone();
    with_null["frequency_hz"][1] = Value::Null;
    with_null["channels"][0]["peak_value"] = Value::Null;
    let mut errors = Vec::new();
    validate(schema, schema, &with_null, "$", &mut errors);
    assert!(errors.is_empty(), "{errors:?}");
    let mut bad = good.clone();
    bad["frequency_hz"][1] = Value::String("1.0".into());
    bad["channels"][0]
        .as_object_mut()
        .unwrap()
        .remove("channel_unit");
    let mut errors = Vec::new();
    validate(schema, schema, &bad, "$", &mut errors);
    let all = errors.join("\n");
    for want in [
        "$.frequency_hz[1]: \"1.0\" is not of type",
        "$.channels[0]: the required field 'channel_unit' is missing",
    ] {
        assert!(all.contains(want), "'{want}' not in:\n{all}");
    }
}

/// The (case, command line) pairs of `tests/snapshots.rs`'s `CASES`, in order.
fn snapshot_cases() -> Vec<(String, String)> {
    let src = std::fs::read_to_string(common::root().join("tests/snapshots.rs")).unwrap();
    let start = src
        .find("const CASES")
        .expect("tests/snapshots.rs has CASES");
    let body = &src[start..];
    let body = &body[..body.find("\n];").expect("CASES ends with ];")];
    let mut strings = Vec::new();
    let mut rest = body;
    while let Some(open) = rest.find('"') {
        let close = rest[open + 1..].find('"').expect("a closed string") + open + 1;
        strings.push(rest[open + 1..close].to_string());
        rest = &rest[close + 1..];
    }
    assert!(strings.len().is_multiple_of(2) && !strings.is_empty());
    strings
        .chunks(2)
        .map(|p| (p[0].clone(), p[1].clone()))
        .collect()
}

/// Runs one case's command line with `--json` and returns the document.
fn run_case(line: &str) -> Value {
    let tmp = tempfile::tempdir().unwrap();
    let tmp_str = tmp.path().to_str().unwrap().to_owned();
    let args: Vec<String> = line
        .split_whitespace()
        .map(|a| {
            a.replace("{VTB}", "tests/data/real/vtb_analyzer_impact")
                .replace(
                    "{OP}",
                    "tests/data/real/pyuff_operational_4ch/operational_4ch.wav",
                )
                .replace("{tmp}", &tmp_str)
        })
        .collect();
    let mut argv: Vec<&str> = args.iter().map(String::as_str).collect();
    if !argv.contains(&"--json") {
        argv.push("--json");
    }
    argv.push("--quiet");
    let out = common::modalkit_in(&argv, &common::root());
    assert_eq!(
        out.status.code(),
        Some(0),
        "{line}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON document")
}

/// Validates `value` against `schema` for the subset of JSON Schema that schemars emits:
/// `type` (one name or a list), `properties`, `required`, `additionalProperties`, `items`
/// (one schema) and `prefixItems`, `enum`, `const`, `$ref` into `$defs`, `anyOf`, `oneOf`,
/// `allOf`, `minimum`/`maximum`, `minItems`/`maxItems`, and `nullable`. Anything else is
/// refused, so a schema this checker cannot read fails the test instead of passing it.
/// Returns every violation, each with its JSON path.
fn validate(root: &Value, schema: &Value, value: &Value, at: &str, errors: &mut Vec<String>) {
    let schema = match schema {
        Value::Bool(true) => return,
        Value::Bool(false) => {
            errors.push(format!("{at}: no value is allowed here"));
            return;
        }
        Value::Object(m) => m,
        other => {
            errors.push(format!("{at}: the schema is not an object: {other}"));
            return;
        }
    };
    const KNOWN: &[&str] = &[
        "$schema",
        "title",
        "description",
        "$defs",
        "definitions",
        "format",
        "default",
        "examples",
        "type",
        "properties",
        "required",
        "additionalProperties",
        "items",
        "prefixItems",
        "enum",
        "const",
        "$ref",
        "anyOf",
        "oneOf",
        "allOf",
        "minimum",
        "maximum",
        "minItems",
        "maxItems",
        "nullable",
        "readOnly",
        "writeOnly",
        "deprecated",
    ];
    for key in schema.keys() {
        if !KNOWN.contains(&key.as_str()) {
            errors.push(format!(
                "{at}: the checker does not know the keyword '{key}'"
            ));
        }
    }
    if schema.get("nullable") == Some(&Value::Bool(true)) && value.is_null() {
        return;
    }
    if let Some(Value::String(r)) = schema.get("$ref") {
        match r
            .strip_prefix("#/$defs/")
            .or_else(|| r.strip_prefix("#/definitions/"))
            .and_then(|name| {
                root.get("$defs")
                    .or_else(|| root.get("definitions"))
                    .and_then(|d| d.get(name))
            }) {
            Some(target) => validate(root, target, value, at, errors),
            None => errors.push(format!("{at}: unresolved $ref {r}")),
        }
    }
    if let Some(t) = schema.get("type") {
        let names: Vec<&str> = match t {
            Value::String(s) => vec![s.as_str()],
            Value::Array(a) => a.iter().filter_map(Value::as_str).collect(),
            _ => vec![],
        };
        if !names.iter().any(|n| type_matches(n, value)) {
            errors.push(format!("{at}: {} is not of type {t}", short(value)));
            return;
        }
    }
    if let Some(Value::Array(options)) = schema.get("enum")
        && !options.contains(value)
    {
        errors.push(format!("{at}: {} is not one of {options:?}", short(value)));
    }
    if let Some(c) = schema.get("const")
        && c != value
    {
        errors.push(format!("{at}: {} is not {c}", short(value)));
    }
    if let Some(n) = value.as_f64() {
        if let Some(min) = schema.get("minimum").and_then(Value::as_f64)
            && n < min
        {
            errors.push(format!("{at}: {n} is below the minimum {min}"));
        }
        if let Some(max) = schema.get("maximum").and_then(Value::as_f64)
            && n > max
        {
            errors.push(format!("{at}: {n} is above the maximum {max}"));
        }
    }
    for (key, exactly_one) in [("anyOf", false), ("oneOf", true)] {
        if let Some(Value::Array(options)) = schema.get(key) {
            let passing = options
                .iter()
                .filter(|s| {
                    let mut e = Vec::new();
                    validate(root, s, value, at, &mut e);
                    e.is_empty()
                })
                .count();
            if passing == 0 || (exactly_one && passing > 1) {
                errors.push(format!(
                    "{at}: {} matches {passing} of the {} {key} schemas",
                    short(value),
                    options.len()
                ));
            }
        }
    }
    if let Some(Value::Array(all)) = schema.get("allOf") {
        for s in all {
            validate(root, s, value, at, errors);
        }
    }
    if let Value::Object(fields) = value {
        let props = schema.get("properties").and_then(Value::as_object);
        if let Some(Value::Array(required)) = schema.get("required") {
            for r in required.iter().filter_map(Value::as_str) {
                if !fields.contains_key(r) {
                    errors.push(format!("{at}: the required field '{r}' is missing"));
                }
            }
        }
        for (k, v) in fields {
            let path = format!("{at}.{k}");
            match props.and_then(|p| p.get(k)) {
                Some(s) => validate(root, s, v, &path, errors),
                None => match schema.get("additionalProperties") {
                    Some(Value::Bool(false)) => {
                        errors.push(format!("{path}: a field the schema does not have"))
                    }
                    Some(s @ Value::Object(_)) => validate(root, s, v, &path, errors),
                    _ => {}
                },
            }
        }
    }
    if let Value::Array(items) = value {
        let prefix = schema
            .get("prefixItems")
            .and_then(Value::as_array)
            .map_or(&[][..], Vec::as_slice);
        for (i, v) in items.iter().enumerate() {
            let path = format!("{at}[{i}]");
            if let Some(s) = prefix.get(i).or_else(|| schema.get("items")) {
                validate(root, s, v, &path, errors);
            }
        }
        if let Some(min) = schema.get("minItems").and_then(Value::as_u64)
            && (items.len() as u64) < min
        {
            errors.push(format!("{at}: {} items, fewer than {min}", items.len()));
        }
        if let Some(max) = schema.get("maxItems").and_then(Value::as_u64)
            && (items.len() as u64) > max
        {
            errors.push(format!("{at}: {} items, more than {max}", items.len()));
        }
    }
}

fn type_matches(name: &str, value: &Value) -> bool {
    match name {
        "null" => value.is_null(),
        "boolean" => value.is_boolean(),
        "object" => value.is_object(),
        "array" => value.is_array(),
        "string" => value.is_string(),
        "number" => value.is_number(),
        "integer" => value.is_i64() || value.is_u64(),
        _ => false,
    }
}

fn short(value: &Value) -> String {
    let text = value.to_string();
    if text.chars().count() > 60 {
        format!("{}...", text.chars().take(57).collect::<String>())
    } else {
        text
    }
}
