//! Trains written out body by body, for measuring how generation and the
//! analyses grow with the size of the vehicle (issue 21).
//!
//! Car `k` (from 1) is the car of the shipped `full_vehicle.toml` (a car body
//! on two bogies, 5 DOF each, 20 tyres, 4 air springs, 2 lateral dampers)
//! with every body, coordinate, input, tyre and element name prefixed by
//! `c<k>_` and every x position moved back by `(k - 1) Lcar`. The parameters
//! are shared. Neighbouring car bodies are joined at their midpoint, at the
//! car bodies' CoM height, by a coupler bushing stiff laterally and
//! vertically (the bushing's table is by translation axis; the rotations of
//! the car bodies reach it through the coupler point's displacement).

use toml::{Table, Value};

/// Length of a car, the spacing of the cars' origins along x (m).
pub const CAR_LENGTH: f64 = 15.0;

/// The car counts of the train scaling benchmark.
pub const CAR_COUNTS: [usize; 5] = [1, 2, 4, 6, 12];

/// The coupler parameters: `(name, value, unit, meaning)`.
const COUPLER: &[(&str, f64, &str, &str)] = &[
    (
        "Lcar",
        CAR_LENGTH,
        "m",
        "spacing of the cars' origins along the guideway",
    ),
    (
        "kcy",
        2.0e6,
        "N/m",
        "coupler lateral stiffness (a semi-permanent bar coupler's rubber draft gear)",
    ),
    ("kcz", 2.0e6, "N/m", "coupler vertical stiffness"),
    ("ccy", 2.0e4, "N s/m", "coupler lateral damping"),
    ("ccz", 2.0e4, "N s/m", "coupler vertical damping"),
];

/// The TOML text of the full vehicle (embedded in `model-spec`).
fn car_text() -> Result<&'static str, String> {
    model_spec::EMBEDDED_SPECS
        .iter()
        .find(|(n, _)| *n == "full_vehicle")
        .map(|(_, t)| *t)
        .ok_or_else(|| "the full_vehicle spec is not embedded".to_string())
}

/// `value` with the car prefix, for a string field.
fn prefix(table: &mut Table, key: &str, car: usize) {
    if let Some(Value::String(s)) = table.get_mut(key) {
        if s != "guideway" {
            *s = format!("c{car}_{s}");
        }
    }
}

/// Moves the `x` of the point `key` (a table by axis) back by `(car - 1)
/// Lcar`; car 1 is left as written.
fn offset(table: &mut Table, key: &str, car: usize) {
    if car == 1 {
        return;
    }
    let shift = format!("{}*Lcar", car - 1);
    let Some(Value::Table(point)) = table.get_mut(key) else {
        return;
    };
    let x = match point.get("x") {
        Some(Value::String(e)) => format!("({e}) - {shift}"),
        Some(Value::Integer(0)) | None => format!("-{shift}"),
        Some(v) => format!("({v}) - {shift}"),
    };
    point.insert("x".into(), Value::String(x));
}

/// The entries of the array `key` of `car`, one copy per car, transformed by
/// `f(entry, car)`.
fn per_car(
    car: &Table,
    key: &str,
    cars: usize,
    f: impl Fn(&mut Table, usize),
) -> Result<Vec<Value>, String> {
    let entries = car
        .get(key)
        .and_then(Value::as_array)
        .ok_or_else(|| format!("the full vehicle has no `{key}`"))?;
    let mut out = Vec::with_capacity(entries.len() * cars);
    for k in 1..=cars {
        for e in entries {
            let mut t = e
                .as_table()
                .cloned()
                .ok_or_else(|| format!("an entry of `{key}` is not a table"))?;
            f(&mut t, k);
            out.push(Value::Table(t));
        }
    }
    Ok(out)
}

/// The TOML text of a train of `cars` cars (at least 1), named `train_<cars>`.
pub fn train_text(cars: usize) -> Result<String, String> {
    let cars = cars.max(1);
    let car: Table = toml::from_str(car_text()?).map_err(|e| e.to_string())?;
    let mut out = Table::new();
    out.insert("name".into(), Value::String(format!("train_{cars}")));
    out.insert(
        "description".into(),
        Value::String(format!(
            "{cars} full-vehicle cars in a row, neighbouring car bodies coupled"
        )),
    );
    if let Some(speed) = car.get("speed") {
        out.insert("speed".into(), speed.clone());
    }
    let mut parameters = car
        .get("parameters")
        .and_then(Value::as_array)
        .cloned()
        .ok_or("the full vehicle has no parameters")?;
    if cars > 1 {
        for &(name, value, unit, meaning) in COUPLER {
            let mut p = Table::new();
            p.insert("name".into(), Value::String(name.into()));
            p.insert("value".into(), Value::Float(value));
            p.insert("unit".into(), Value::String(unit.into()));
            p.insert("meaning".into(), Value::String(meaning.into()));
            parameters.push(Value::Table(p));
        }
    }
    out.insert("parameters".into(), Value::Array(parameters));
    if let Some(derived) = car.get("derived") {
        out.insert("derived".into(), derived.clone());
    }
    let coordinates = per_car(&car, "coordinates", cars, |t, k| {
        prefix(t, "name", k);
        prefix(t, "body", k);
        prefix(t, "input", k);
    })?;
    out.insert("coordinates".into(), Value::Array(coordinates));
    let bodies = per_car(&car, "bodies", cars, |t, k| {
        prefix(t, "name", k);
        if k > 1 && !t.contains_key("position") {
            t.insert("position".into(), Value::Table(Table::new()));
        }
        offset(t, "position", k);
    })?;
    out.insert("bodies".into(), Value::Array(bodies));
    let tyres = per_car(&car, "tyres", cars, |t, k| {
        prefix(t, "name", k);
        prefix(t, "body", k);
        offset(t, "contact", k);
    })?;
    out.insert("tyres".into(), Value::Array(tyres));
    let mut elements = per_car(&car, "elements", cars, |t, k| {
        prefix(t, "name", k);
        prefix(t, "body1", k);
        prefix(t, "body2", k);
        for key in ["at", "at1", "at2"] {
            offset(t, key, k);
        }
    })?;
    for k in 1..cars {
        let coupler: Table = toml::from_str(&format!(
            r#"name = "coupler_{k}"
kind = "bushing"
body1 = "c{k}_car_body"
body2 = "c{next}_car_body"
at = {{ x = "-{half}*Lcar/2", z = "hc" }}
stiffness = {{ y = "kcy", z = "kcz" }}
damping = {{ y = "ccy", z = "ccz" }}
meaning = "coupler between the car bodies of cars {k} and {next}"
"#,
            next = k + 1,
            half = 2 * k - 1,
        ))
        .map_err(|e| e.to_string())?;
        elements.push(Value::Table(coupler));
    }
    out.insert("elements".into(), Value::Array(elements));
    toml::to_string(&out).map_err(|e| e.to_string())
}

/// The train of `cars` cars, loaded.
pub fn load(cars: usize) -> Result<model_spec::LoadedSpec, String> {
    model_spec::load_str(&format!("train_{cars}.toml"), &train_text(cars)?)
        .map_err(|e| e.render(false))
}

/// One timed generation of a train: its size and the time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GenerationTime {
    /// Cars in the train.
    pub cars: usize,
    /// Lines of the generated source.
    pub lines: usize,
    /// Seconds for parse, derive, emit and format of all four models (the
    /// best of the repetitions): processor time where the system gives it
    /// ([`cpu_seconds`]), else wall time.
    pub seconds: f64,
    /// Wall seconds of the same repetition.
    pub wall: f64,
}

/// This process's user and system processor time in seconds, from
/// `/proc/self/stat` (Linux, 100 ticks a second), or `None` elsewhere. On a
/// machine shared with other work the wall time counts the waits for a
/// core; the processor time does not.
pub fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the command name (which may hold spaces) in parentheses.
    let rest = stat.rsplit_once(')')?.1;
    let fields: Vec<&str> = rest.split_whitespace().collect();
    // utime and stime are fields 14 and 15 of the line, 12 and 13 here.
    let utime: f64 = fields.get(11)?.parse().ok()?;
    let stime: f64 = fields.get(12)?.parse().ok()?;
    Some((utime + stime) / 100.0)
}

/// Times the generation of each train of `cars`, the best of `repeat` runs.
pub fn time_generation(cars: &[usize], repeat: usize) -> Result<Vec<GenerationTime>, String> {
    cars.iter()
        .map(|&n| {
            let text = train_text(n)?;
            let (mut best, mut wall) = (f64::INFINITY, f64::INFINITY);
            let mut lines = 0;
            for _ in 0..repeat.max(1) {
                let (start, cpu) = (std::time::Instant::now(), cpu_seconds());
                let source = crate::generate(&format!("train_{n}.toml"), &text)?;
                let elapsed = start.elapsed().as_secs_f64();
                let seconds = match (cpu, cpu_seconds()) {
                    (Some(a), Some(b)) => b - a,
                    _ => elapsed,
                };
                if seconds < best {
                    (best, wall) = (seconds, elapsed);
                }
                lines = crate::code_size(&source).lines;
            }
            Ok(GenerationTime {
                cars: n,
                lines,
                seconds: best,
                wall,
            })
        })
        .collect()
}

/// The least-squares slope of log time on log bodies (three per car): the
/// exponent `p` of `time ~ bodies^p`.
pub fn growth_exponent(rows: &[GenerationTime]) -> f64 {
    let points: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| ((3.0 * r.cars as f64).ln(), r.seconds.ln()))
        .collect();
    let n = points.len() as f64;
    let (sx, sy) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), &(x, y)| (a + x, b + y));
    let (mx, my) = (sx / n, sy / n);
    let (sxy, sxx) = points.iter().fold((0.0, 0.0), |(a, b), &(x, y)| {
        (a + (x - mx) * (y - my), b + (x - mx) * (x - mx))
    });
    if sxx > 0.0 {
        sxy / sxx
    } else {
        f64::NAN
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn compiled(spec: &model_spec::LoadedSpec) -> generator::compiled::CompiledSpec {
        let d = generator::derive(spec).unwrap();
        generator::compiled::CompiledSpec::new(&d).unwrap()
    }

    #[test]
    fn one_car_derives_the_full_vehicle() {
        // The same parameters and model-1 matrices bit for bit, the same
        // right-hand sides of all four models at a random state.
        let car = compiled(&model_spec::embedded_spec("full_vehicle").unwrap().unwrap());
        let train = compiled(&load(1).unwrap());
        assert_eq!(car.parameter_names(), train.parameter_names());
        let (a, b) = (
            car.linear_matrices(car.parameters()).unwrap(),
            train.linear_matrices(train.parameters()).unwrap(),
        );
        assert_eq!(format!("{a:?}"), format!("{b:?}"));
        let mut uniform = crate::uniform_stream(21);
        let x: Vec<f64> = (0..30).map(|_| 1e-2 * uniform()).collect();
        let u: Vec<f64> = (0..40).map(|_| 1e-3 * uniform()).collect();
        for model in 1..=4 {
            let (m, n) = (
                car.tape_model(model, car.parameters()).unwrap(),
                train.tape_model(model, train.parameters()).unwrap(),
            );
            let (mut r, mut s) = (vec![0.0; 30], vec![0.0; 30]);
            runtime::Model::rhs(&m, 0.0, &x, &u, &mut r);
            runtime::Model::rhs(&n, 0.0, &x, &u, &mut s);
            // Sums are ordered by symbol name, so the prefixed names add the
            // same terms in another order: equal to rounding, not bit for bit.
            let d = crate::normwise_difference(&r, &s);
            assert!(d <= 1e-14, "model {model}: {d:e}");
            assert!(r.iter().any(|v| v.abs() > 1e-6));
        }
    }

    #[test]
    fn the_growth_exponent_of_a_power_law_is_its_power() {
        let rows: Vec<GenerationTime> = [1usize, 2, 4, 8]
            .iter()
            .map(|&cars| GenerationTime {
                cars,
                lines: 0,
                seconds: 0.1 * (cars as f64).powf(1.3),
                wall: 0.0,
            })
            .collect();
        assert!((growth_exponent(&rows) - 1.3).abs() < 1e-12);
    }

    #[test]
    fn a_large_sparse_matrix_is_written_by_its_non_zero_entries() {
        // The full vehicle: 15 x 15 entries, a literal table (the checked-in
        // file); three cars: 45 x 45, zeros and the non-zero entries, one
        // assignment each.
        let car = include_str!("../../generated/src/full_vehicle.rs");
        assert!(car.contains("pub mass: [[f64; 15]; 15]") && !car.contains("let mut mass"));
        let spec = load(3).unwrap();
        let d = generator::derive(&spec).unwrap();
        let source = generator::emit_spec(&d, &generator::EmitOptions::default()).unwrap();
        assert!(
            source.contains("let mut mass = [[0.0_f64; 45]; 45];"),
            "no sparse mass"
        );
        let zero = |e: &generator::symbolic::ExprId| d.vehicle.ctx.as_const(*e) == Some(0.0);
        let non_zero = d.linear.mass.iter().flatten().filter(|e| !zero(e)).count();
        let assigned = source
            .lines()
            .filter(|l| l.trim_start().starts_with("mass["))
            .count();
        assert_eq!(assigned, non_zero);
        assert!(non_zero >= 45 && 4 * non_zero < 45 * 45);
    }

    #[test]
    fn processor_time_grows_with_work() {
        if let Some(a) = cpu_seconds() {
            let mut x = 0u64;
            let start = std::time::Instant::now();
            while start.elapsed().as_secs_f64() < 0.05 {
                x = x.wrapping_add(std::hint::black_box(1));
            }
            let b = cpu_seconds().unwrap();
            assert!(b >= a && x > 0);
        }
    }

    #[test]
    fn two_cars_are_coupled() {
        let text = train_text(2).unwrap();
        assert!(text.contains("c2_front_bogie") && text.contains("coupler_1"));
        let spec = model_spec::load_str("train_2.toml", &text).unwrap();
        let d = generator::derive(&spec).unwrap();
        let c = generator::compiled::CompiledSpec::new(&d).unwrap();
        c.check(c.parameters()).unwrap();
        let m = c.linear_matrices(c.parameters()).unwrap();
        // The coupler's lateral stiffness joins y of car 1's body (index 0)
        // to y of car 2's (index 15), and nothing else joins the two cars.
        assert_eq!(m.stiffness[0][15], -2.0e6);
        assert_eq!(m.stiffness[15][0], -2.0e6);
        assert_eq!(m.stiffness[5][20], 0.0);
    }
}
