//! Writes specs whose names collide with the generated code's own names
//! (coordinates `p`, `k`, `x_r`, inputs `d`, `x`, `t`; parameters `type` and
//! `type_`, `_` and `__`, `self`, `Ok`; derived parameters `finite`, `v`,
//! `description`; a description and a file name with newlines in them; two
//! bogies whose rotations are `loop`, `match`, `fn` and `impl`) into
//! `OUT_DIR`, and generates their Rust with the builder. `src/lib.rs`
//! includes the modules, so this crate compiling is the test that every one
//! of them is valid Rust; its unit tests run each model once.

use generator::builder::Builder;
use std::path::{Path, PathBuf};

/// Three coordinates and three tyres, like `generator/tests/fixtures/mini.toml`,
/// every name chosen to collide with a name of the generated code.
const SHADOWING: &str = r#"
name = "shadowing"
description = "coordinates, inputs, parameters and derived parameters named like the generated code's locals and helpers"
speed = "Vx"

[[coordinates]]
name = "p"
motion = "translation"
axis = "y"
input = "d"

[[coordinates]]
name = "k"
motion = "translation"
axis = "z"
input = "x"

[[coordinates]]
name = "x_r"
motion = "rotation"
axis = "x"
input = "t"

[[parameters]]
name = "Vx"
value = 20.0

[[parameters]]
name = "M"
value = 14000.0

[[parameters]]
name = "self"
value = 25000.0

[[parameters]]
name = "g"
value = 9.81

[[parameters]]
name = "__"
value = 0.425

[[parameters]]
name = "type"
value = 1.0e6

[[parameters]]
name = "type_"
value = 3.0e3

[[parameters]]
name = "_"
value = 0.75

[[parameters]]
name = "Ok"
value = 1.2e5

[[derived]]
name = "finite"
value = "3.0e4*tan(asin(_)/2)"

[[derived]]
name = "v"
value = "M*g"

[[derived]]
name = "description"
value = "type + type_"

[body]
mass = "M"
inertia = { x = "self" }
gravity = { z = "-M*g" }

[[tyres]]
name = "p"
pair = "p"
contact = { z = "-(1.2 + k)" }
radial_direction = { z = 1 }
slip_direction = { y = 1 }
stiffness = "description - type_"
damping = "type_"
preload = "v"
cornering = { kind = "constant", value = "3.0e5" }

[[tyres]]
name = "q1"
pair = "q"
contact = { y = "-(__ + p)", z = "-1.5" }
radial_direction = { y = -1 }
slip_direction = { z = 1 }
stiffness = "type"
damping = "type_"
preload = "finite"
cornering = { kind = "load-dependent", c1 = "Ok", c2 = "3.0e4" }
slip = { kinematics = "given", velocity = "kdot - x_rdot*(__ + p)" }

[[tyres]]
name = "q2"
pair = "q"
contact = { y = "__ - p", z = "-1.5" }
radial_direction = { y = 1 }
slip_direction = { z = 1 }
stiffness = "type"
damping = "type_"
preload = "finite"
cornering = { kind = "load-dependent", c1 = "Ok", c2 = "3.0e4" }
contact_model = "unilateral"
"#;

/// `examples/lanes-identity`'s two-bogie layout.
const TWIN: &str = include_str!("../lanes-identity/twin.toml");

/// Writes `text` to `path` unless it is already there, so that the file's
/// modification time (which cargo compares for `rerun-if-changed`) stays.
fn write_if_changed(path: &Path, text: &str) -> std::io::Result<()> {
    if std::fs::read_to_string(path).ok().as_deref() != Some(text) {
        std::fs::write(path, text)?;
    }
    Ok(())
}

fn main() {
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rerun-if-changed=../lanes-identity/twin.toml");
    let Some(out) = std::env::var_os("OUT_DIR").map(PathBuf::from) else {
        eprintln!("OUT_DIR is not set: run through cargo");
        std::process::exit(1);
    };
    // The same vehicle again, named `lib`, with a description that would
    // close the header comment and open code if pasted raw, read from a file
    // whose name holds a newline.
    let headers = SHADOWING
        .replacen("name = \"shadowing\"", "name = \"lib\"", 1)
        .replacen(
            "description = \"coordinates, inputs, parameters and derived parameters named like the generated code's locals and helpers\"",
            "description = \"first line\\n}\\nfn injected() {}\\r\\n*/ // \\\\ \\\"quoted\\\"\"",
            1,
        );
    // Two bogies of one make whose rotations (roll and, added here, yaw) are
    // named after keywords (raw identifiers in the code): the lane pass pairs
    // them and the trigonometry pass batches their angles.
    let yaws = "[[coordinates]]\nname = \"fn\"\nbody = \"front\"\nmotion = \"rotation\"\naxis = \"z\"\ninput = \"psi_f_r\"\n\n\
                [[coordinates]]\nname = \"impl\"\nbody = \"rear\"\nmotion = \"rotation\"\naxis = \"z\"\ninput = \"psi_r_r\"\n\n\
                [[parameters]]";
    let keywords = TWIN
        .replacen("name = \"twin\"", "name = \"keyword_twin\"", 1)
        .replacen("name = \"theta_f\"", "name = \"loop\"", 1)
        .replacen("name = \"theta_r\"", "name = \"match\"", 1)
        .replacen("[[parameters]]", yaws, 1)
        .replace(
            "inertia = { x = \"Ibx\" }",
            // All three moments: a body with two rotations has every one in
            // its kinetic energy (docs/spec.md section 9).
            "inertia = { x = \"Ibx\", y = \"Ibx\", z = \"Ibx\" }",
        );
    let specs = [
        (out.join("shadowing.toml"), SHADOWING.to_string()),
        (out.join("header\nwith newline.toml"), headers),
        (out.join("keyword_twin.toml"), keywords),
    ];
    for (path, text) in &specs {
        if let Err(e) = write_if_changed(path, text) {
            eprintln!("cannot write {}: {e}", path.display());
            std::process::exit(1);
        }
    }
    let result = Builder::new()
        .specs(specs.iter().map(|(path, _)| path.clone()))
        .compile();
    if let Err(e) = result {
        eprintln!("{e}");
        std::process::exit(1);
    }
}
