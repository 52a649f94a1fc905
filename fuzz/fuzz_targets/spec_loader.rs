//! Arbitrary bytes as a spec: load, `--set` each of its symbols, derive,
//! emit Rust, build the model-4 tape and evaluate its right-hand side at the
//! zero state. Errors are fine; nothing may panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use runtime::Model;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(spec) = model_spec::load_str("fuzz.toml", text) else {
        return;
    };
    // `--set` of every kind of name: parameters, derived parameters,
    // coordinates, rates and inputs (the last four are refused).
    let mut names: Vec<String> = Vec::new();
    for c in &spec.spec.coordinates {
        names.push(c.name.get_ref().clone());
        names.push(format!("{}dot", c.name.get_ref()));
        names.push(c.input.get_ref().clone());
    }
    names.extend(spec.spec.parameters.iter().map(|p| p.name.get_ref().clone()));
    names.extend(spec.spec.derived.iter().map(|d| d.name.get_ref().clone()));
    for name in names.iter().take(16) {
        let _ = spec.clone().set_parameter(name, 1.0);
    }
    let Ok(derivation) = generator::derive(&spec) else {
        return;
    };
    let _ = generator::emit_spec(&derivation, &generator::EmitOptions::default());
    let Ok(model) = generator::tape::tape_model(&derivation, 4) else {
        return;
    };
    let description = model.description();
    let state = vec![0.0; description.state_len()];
    let input = vec![0.0; description.input_len()];
    let mut dstate = vec![0.0; description.state_len()];
    model.rhs(0.0, &state, &input, &mut dstate);
    let mut tyres = vec![runtime::TyreOutput::default(); description.tyres.len()];
    model.tyre_outputs(0.0, &state, &input, &mut tyres);
});
