//! Bad specs: each gives an error that names file, line and column and says
//! what is wrong, rendered like a compiler diagnostic, never a panic. Each
//! case edits the shipped paper spec in one place; the expected position is
//! found independently, by locating the edited text in the file.

// Test helpers outside #[test] functions may unwrap: a failure is a test failure.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use model_spec::{embedded_spec, load_str, SpecError, EMBEDDED_SPECS};

fn paper_text() -> String {
    EMBEDDED_SPECS
        .iter()
        .find(|(n, _)| *n == "paper")
        .map(|(_, t)| t.to_string())
        .expect("paper spec")
}

/// Replaces the first occurrence of `from` (which must exist) by `to`.
fn edit(from: &str, to: &str) -> String {
    let text = paper_text();
    assert!(text.contains(from), "the paper spec has no `{from}`");
    text.replacen(from, to, 1)
}

fn error_of(text: &str) -> SpecError {
    match load_str("bad.toml", text) {
        Err(e) => e,
        Ok(spec) => match generator::derive(&spec) {
            Err(e) => e,
            Ok(_) => panic!("the spec was accepted"),
        },
    }
}

/// 1-based line and column (in characters) of the `nth` occurrence of `needle`.
fn position_of(text: &str, needle: &str, nth: usize) -> (usize, usize) {
    let offset = text
        .match_indices(needle)
        .nth(nth)
        .map(|(i, _)| i)
        .expect("needle present");
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

fn assert_at(err: &SpecError, line: usize, column: usize, message: &str) {
    let location = err
        .location()
        .unwrap_or_else(|| panic!("no location in `{err}`"));
    assert_eq!(location.file, "bad.toml", "{err}");
    assert_eq!((location.line, location.column), (line, column), "{err}");
    assert!(
        err.message().contains(message),
        "`{}` does not say `{message}`",
        err.message()
    );
    let rendered = err.render(false);
    assert!(!rendered.contains('\u{1b}'), "colour codes in {rendered}");
    assert!(
        rendered.contains(&format!("bad.toml:{line}:{column}")),
        "{rendered}"
    );
}

#[test]
fn toml_syntax_error() {
    let text = edit("name = \"p1\"", "name = \"p1");
    let err = error_of(&text);
    let (line, _) = position_of(&text, "name = \"p1", 0);
    assert_eq!(err.location().map(|l| l.line), Some(line), "{err}");
    insta::assert_snapshot!(err.render(false));
}

#[test]
fn unknown_symbol_suggests_the_nearest_name() {
    let text = edit("stiffness = \"kq\"", "stiffness = \"kqq\"");
    let err = error_of(&text);
    let (line, column) = position_of(&text, "kqq", 0);
    assert_at(&err, line, column, "unknown symbol `kqq`");
    assert!(
        err.help().unwrap_or_default().contains("`kq`"),
        "{:?}",
        err.help()
    );
    insta::assert_snapshot!(err.render(false));
}

#[test]
fn symbol_used_out_of_scope() {
    // A rate cannot appear in a contact point.
    let text = edit("contact = { y = \"-b\"", "contact = { y = \"-b*ydot\"");
    let err = error_of(&text);
    let (line, column) = position_of(&text, "ydot\"", 0);
    assert_at(&err, line, column, "`ydot` is a coordinate rate");
}

#[test]
fn expression_syntax_error() {
    let text = edit("value = \"M*g/2\"", "value = \"M*g/*2\"");
    let err = error_of(&text);
    let (line, column) = position_of(&text, "*2\"", 0);
    assert_at(&err, line, column, "");
    insta::assert_snapshot!(err.render(false));
}

#[test]
fn duplicate_tyre_name() {
    let text = edit("name = \"p2\"", "name = \"p1\"");
    let err = error_of(&text);
    let (line, column) = position_of(&text, "\"p1\"", 1);
    assert_at(&err, line, column, "p1");
    insta::assert_snapshot!(err.render(false));
}

#[test]
fn duplicate_parameter_name() {
    let text = edit("name = \"cr\"", "name = \"cq\"");
    let err = error_of(&text);
    let (line, column) = position_of(&text, "\"cq\"", 1);
    assert_at(&err, line, column, "cq");
}

#[test]
fn missing_parameter_value() {
    let text = edit("name = \"kp\"\nvalue = 1.2e6\n", "name = \"kp\"\n");
    let err = error_of(&text);
    let (line, column) = position_of(&text, "\"kp\"", 0);
    assert_at(&err, line, column, "no value");
    insta::assert_snapshot!(err.render(false));
}

#[test]
fn non_positive_mass() {
    let text = edit("mass = \"M\"", "mass = \"M - 2*M\"");
    let err = error_of(&text);
    let (line, column) = position_of(&text, "\"M - 2*M\"", 0);
    assert_at(&err, line, column, "must be positive");
    insta::assert_snapshot!(err.render(false));
}

#[test]
fn non_positive_inertia() {
    let text = edit("inertia = { x = \"Ix\" }", "inertia = { x = \"0*Ix\" }");
    let err = error_of(&text);
    let (line, column) = position_of(&text, "\"0*Ix\"", 0);
    assert_at(&err, line, column, "must be positive");
}

#[test]
fn preload_whose_asin_argument_exceeds_one() {
    let text = edit("value = 0.75", "value = 1.25");
    let err = error_of(&text);
    let (line, column) = position_of(&text, "\"c2q*tan(asin(kappa)/2)\"", 0);
    assert_at(&err, line, column, "asin");
    insta::assert_snapshot!(err.render(false));
}

#[test]
fn linearised_term_dividing_by_zero_at_equilibrium() {
    // A guide tyre whose slip velocity divides by y: fine away from y = 0,
    // but its linearisation about q = 0 is not finite.
    let from = "velocity = \"zdot - thetadot*((B + y) + Hq^2/(B + y))\"";
    let text = edit(from, "velocity = \"zdot - thetadot*((B + y) + Hq^2/y)\"");
    let err = error_of(&text);
    let (line, column) = position_of(&text, "\"zdot - thetadot*((B + y) + Hq^2/y)\"", 0);
    assert_at(&err, line, column, "not finite at equilibrium");
    insta::assert_snapshot!(err.render(false));
}

#[test]
fn unknown_cornering_law_kind() {
    let text = edit("kind = \"load-dependent\"", "kind = \"magic\"");
    let err = error_of(&text);
    let (line, _) = position_of(&text, "\"magic\"", 0);
    assert_eq!(err.location().map(|l| l.line), Some(line), "{err}");
    assert!(
        err.render(false).contains("load-dependent"),
        "{}",
        err.render(false)
    );
    insta::assert_snapshot!(err.render(false));
}

#[test]
fn zero_direction_vector() {
    let text = edit(
        "radial_direction = { z = 1 }",
        "radial_direction = { z = 0 }",
    );
    let err = error_of(&text);
    let (line, column) = position_of(&text, "{ z = 0 }", 0);
    assert_at(&err, line, column, "zero");
    insta::assert_snapshot!(err.render(false));
}

#[test]
fn non_unit_direction_vector() {
    let text = edit(
        "slip_direction = { y = 1 }",
        "slip_direction = { y = 1, z = 1 }",
    );
    let err = error_of(&text);
    let (line, column) = position_of(&text, "{ y = 1, z = 1 }", 0);
    assert_at(&err, line, column, "unit");
}

#[test]
fn non_unit_direction_given_by_expressions() {
    let text = edit(
        "slip_direction = { y = 1 }",
        "slip_direction = { y = \"2*b\" }",
    );
    let err = error_of(&text);
    let (line, column) = position_of(&text, "{ y = \"2*b\" }", 0);
    assert_at(&err, line, column, "not a unit vector");
}

#[test]
fn non_finite_number() {
    let text = edit("value = 9.81", "value = inf");
    let err = error_of(&text);
    let (line, column) = position_of(&text, "inf", 0);
    assert_at(&err, line, column, "non-finite");
    insta::assert_snapshot!(err.render(false));
}

#[test]
fn unbalanced_preload_is_not_an_equilibrium() {
    let text = edit("value = \"M*g/2\"", "value = \"M*g/3\"");
    let err = error_of(&text);
    assert!(err.message().contains("not an equilibrium"), "{err}");
}

#[test]
fn set_of_an_unknown_parameter() {
    let mut spec = embedded_spec("paper").expect("embedded").expect("loads");
    let err = spec.set_parameter("kqq", 1.0).expect_err("unknown");
    assert!(err.message().contains("kqq"), "{err}");
    assert!(err.help().unwrap_or_default().contains("kq"), "{err}");
}

#[test]
fn coordinate_named_like_a_function_is_refused_where_declared() {
    // Accepted here before, it failed at every use of `sin`.
    let text = edit("name = \"y\"", "name = \"sin\"");
    let err = error_of(&text);
    let (line, column) = position_of(&text, "\"sin\"", 0);
    assert_at(
        &err,
        line,
        column,
        "`sin` (a coordinate) is named like a function",
    );
    assert!(err.help().unwrap_or_default().contains("rename"), "{err}");
    insta::assert_snapshot!(err.render(false));
}

#[test]
fn parameter_named_like_a_function_is_refused_where_declared() {
    let text = edit("name = \"kappa\"", "name = \"ramp\"");
    let err = error_of(&text);
    let (line, column) = position_of(&text, "\"ramp\"", 0);
    assert_at(
        &err,
        line,
        column,
        "`ramp` (a parameter) is named like a function",
    );
}

#[test]
fn parameter_named_like_a_tyre_quantity_is_refused_where_declared() {
    // `V_s_p1` is the slip velocity the derivation introduces for tyre p1;
    // the clash used to be reported without a location.
    let text = edit("name = \"Hr\"", "name = \"V_s_p1\"");
    let err = error_of(&text);
    let (line, column) = position_of(&text, "\"V_s_p1\"", 0);
    assert_at(&err, line, column, "slip velocity of tyre `p1`");
}

#[test]
fn nul_byte_in_a_string_is_named_as_a_control_character() {
    let text = edit("name = \"p1\"", "name = \"p\u{0}1\"");
    let err = error_of(&text);
    let (line, column) = position_of(&text, "\u{0}", 0);
    assert_at(&err, line, column, "control character U+0000 (NUL)");
    let help = err.help().unwrap_or_default();
    assert!(!help.contains("closed"), "{help}");
    insta::assert_snapshot!(err.render(false));
}

#[test]
fn set_of_a_coordinate_says_it_is_a_coordinate() {
    // `--set y=1` used to answer "did you mean `M`?".
    let mut spec = embedded_spec("paper").expect("embedded").expect("loads");
    let err = spec.set_parameter("y", 1.0).expect_err("a coordinate");
    assert_eq!(err.message(), "`y` is a coordinate, not a parameter");
    let help = err.help().unwrap_or_default();
    assert!(!help.contains("did you mean"), "{help}");
    assert!(
        help.starts_with("the parameters that can be set are `Vx`, `M`"),
        "{help}"
    );
    let err = spec.set_parameter("thetadot", 1.0).expect_err("a rate");
    assert_eq!(
        err.message(),
        "`thetadot` is the rate of coordinate `theta`, not a parameter"
    );
    let err = spec.set_parameter("z_r", 1.0).expect_err("an input");
    assert_eq!(
        err.message(),
        "`z_r` is the forced input of coordinate `z`, not a parameter"
    );
}

#[test]
fn set_of_a_derived_parameter_names_what_to_set() {
    let mut spec = embedded_spec("paper").expect("embedded").expect("loads");
    let err = spec.set_parameter("F0_p", 1.0).expect_err("derived");
    assert!(
        err.message()
            .starts_with("`F0_p` is a derived parameter (`F0_p = "),
        "{err}"
    );
    assert_eq!(
        err.help(),
        Some("set the parameters it is computed from instead: `M`, `g`")
    );
}

#[test]
fn a_given_compression_may_not_use_a_guideway_input() {
    // The guideway enters every compression by itself, as `w_<tyre>`: a
    // compression written with the cross-section deviation, or with the
    // tyre's own input, is refused where it uses it.
    for input in ["y_r", "w_q1"] {
        let text = edit(
            "stiffness = \"kq\"",
            &format!("compression = \"y + Hq*theta - {input}\"\nstiffness = \"kq\""),
        );
        let err = error_of(&text);
        let (line, column) = position_of(&text, &format!("- {input}\""), 0);
        assert_at(
            &err,
            line,
            column + 2,
            &format!("`{input}` is a guideway input"),
        );
        let help = err.help().unwrap_or_default();
        assert!(help.contains("by itself"), "{help}");
        assert!(help.contains("w_<tyre>"), "{help}");
    }
}

#[test]
fn a_given_compression_gets_the_guideway_input_added() {
    // The same compression the geometry gives, written by hand: the
    // derivation adds `w_q1` to it and its rate to the compression rate.
    let text = edit(
        "stiffness = \"kq\"",
        "compression = \"y + Hq*theta\"\nstiffness = \"kq\"",
    );
    let spec = load_str("given.toml", &text).expect("loads");
    let mut d = generator::derive(&spec).expect("derives");
    let q1 = d.vehicle.tyres.iter().position(|t| t.name == "q1").unwrap();
    let m = d.model(1).unwrap().tyres[q1].clone();
    let ctx = &mut d.vehicle.ctx;
    for (got, want) in [
        (m.compression, "y + Hq*theta + w_q1"),
        (m.compression_rate, "ydot + Hq*thetadot + wdot_q1"),
    ] {
        let want = generator::symbolic::parse(ctx, want).unwrap().expr;
        let diff = ctx.sub(got, want);
        let diff = ctx.expand(diff);
        assert_eq!(ctx.as_const(diff), Some(0.0), "{}", ctx.display(got));
    }
}

#[test]
fn the_input_of_a_coordinate_is_optional() {
    // Without `input`, the cross-section deviation is named `<name>_r`.
    let text = edit("input = \"y_r\"\n", "");
    let spec = load_str("no_input.toml", &text).expect("loads");
    let d = generator::derive(&spec).expect("derives");
    assert_eq!(d.vehicle.coordinates[0].input_name, "y_r");
    let text = edit("input = \"y_r\"\n", "input = \"lateral\"\n");
    let spec = load_str("named.toml", &text).expect("loads");
    let d = generator::derive(&spec).expect("derives");
    assert_eq!(d.vehicle.coordinates[0].input_name, "lateral");
}

#[test]
fn a_parameter_named_like_a_tyre_input_is_refused() {
    let text = edit("name = \"kappa\"", "name = \"w_q1\"");
    let err = error_of(&text);
    let (line, column) = position_of(&text, "\"w_q1\"", 0);
    assert_at(&err, line, column, "guideway input");
}
