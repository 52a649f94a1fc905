//! A readable listing of everything the derivation produced, in text or
//! LaTeX, laid out to be read beside paper.md eqs. (1)-(11) and MODEL.md.

use crate::derive::{Derivation, LinearMatrices, ModelEquations};
use crate::symbolic::ExprId;
use std::fmt::Write;

/// Output format of the listing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Text,
    Latex,
}

struct Listing<'a> {
    d: &'a Derivation,
    format: Format,
    out: String,
}

impl Listing<'_> {
    fn expr(&self, e: ExprId) -> String {
        match self.format {
            Format::Text => self.d.vehicle.ctx.display(e),
            Format::Latex => self.d.vehicle.ctx.latex(e),
        }
    }

    fn heading(&mut self, level: usize, text: &str) {
        let _ = writeln!(self.out, "\n{} {text}\n", "#".repeat(level));
    }

    fn line(&mut self, name: &str, e: ExprId) {
        let value = self.expr(e);
        let _ = match self.format {
            Format::Text => writeln!(self.out, "{name} = {value}"),
            Format::Latex => writeln!(self.out, "$$ {} = {value} $$", latex_name(name)),
        };
    }

    fn tyre_lines(
        &mut self,
        title: &str,
        prefix: &str,
        m: &ModelEquations,
        pick: fn(&crate::derive::TyreQuantities) -> ExprId,
    ) {
        self.heading(3, title);
        for (t, q) in self.d.vehicle.tyres.iter().zip(&m.tyres) {
            self.line(&format!("{prefix}_{}", t.name), pick(q));
        }
    }

    fn model(&mut self, m: &ModelEquations) {
        self.heading(
            2,
            &format!("Model {}: {}", m.kind.number, m.kind.describe()),
        );
        self.tyre_lines("Radial compressions", "dS", m, |q| q.compression);
        self.tyre_lines("Compression rates (at constant x_r)", "dSdot", m, |q| {
            q.compression_rate
        });
        self.tyre_lines("Radial forces, eq. (1)", "F_r", m, |q| q.radial_force);
        self.tyre_lines("Slip velocities", "V_s", m, |q| q.slip_velocity);
        self.tyre_lines(
            "Cornering stiffnesses (eq. (10) is written with sin(2 atan u) = 2u/(1 + u^2))",
            "k_s",
            m,
            |q| q.cornering_stiffness_law,
        );
        self.tyre_lines("Slip forces", "F_s", m, |q| q.lateral_force_law);
        self.heading(3, "Generalised forces");
        let coords = self.d.vehicle.coordinates.clone();
        for (i, c) in coords.iter().enumerate() {
            self.line(
                &format!("Q_{}_radial", c.name),
                m.radial_generalised_force[i],
            );
            self.line(&format!("Q_{}_slip", c.name), m.slip_generalised_force[i]);
            self.line(
                &format!("Q_{}_gravity", c.name),
                m.gravity_generalised_force[i],
            );
        }
    }

    fn matrix(&mut self, name: &str, meaning: &str, rows: &[Vec<ExprId>]) {
        let coords: Vec<String> = self
            .d
            .vehicle
            .coordinates
            .iter()
            .map(|c| c.name.clone())
            .collect();
        match self.format {
            Format::Text => {
                let _ = writeln!(
                    self.out,
                    "{name} ({meaning}), rows and columns ({}):",
                    coords.join(", ")
                );
                for (c, row) in coords.iter().zip(rows) {
                    let entries: Vec<String> = row.iter().map(|&e| self.expr(e)).collect();
                    let _ = writeln!(self.out, "  {c:>8}: [ {} ]", entries.join(" ,  "));
                }
                self.out.push('\n');
            }
            Format::Latex => {
                let body: Vec<String> = rows
                    .iter()
                    .map(|row| {
                        row.iter()
                            .map(|&e| self.expr(e))
                            .collect::<Vec<_>>()
                            .join(" & ")
                    })
                    .collect();
                let _ = writeln!(
                    self.out,
                    "% {meaning}\n$$ {} = \\begin{{bmatrix}} {} \\end{{bmatrix}} $$\n",
                    latex_name(name),
                    body.join(" \\\\ ")
                );
            }
        }
    }

    fn matrices(&mut self, l: &LinearMatrices) {
        self.heading(
            3,
            "Model 1 matrices: M xddot + (C - C_nc/|Vx|) xdot + K (x - x_r) = 0",
        );
        self.matrix("M", "mass", &l.mass);
        self.matrix("C", "radial damping, -dQ_radial/dqdot", &l.damping);
        self.matrix("K", "stiffness, -dQ/dq", &l.stiffness);
        self.matrix("C_nc", "slip coupling, |Vx| dQ_slip/dqdot", &l.slip_damping);
        self.matrix("Cbar", "total damping, C - C_nc/|Vx|", &l.total_damping);
        self.matrix("K_input", "input stiffness, dQ/dx_r", &l.input_stiffness);
    }
}

fn latex_name(name: &str) -> String {
    match name.split_once('_') {
        Some((head, tail)) => format!("{head}_{{{}}}", tail.replace('_', ",")),
        None => name.to_string(),
    }
}

/// The listing of the chosen models (all four when `models` is empty).
pub fn listing(d: &Derivation, models: &[u8], format: Format) -> String {
    let v = &d.vehicle;
    let mut l = Listing {
        d,
        format,
        out: String::new(),
    };
    let _ = writeln!(
        l.out,
        "# Equations of the spec `{}` ({})",
        v.name, v.source_name
    );
    if !v.description.is_empty() {
        let _ = writeln!(l.out, "\n{}", v.description);
    }
    let names = |f: &dyn Fn(&crate::vehicle::CoordinateSymbols) -> String| {
        v.coordinates.iter().map(f).collect::<Vec<_>>().join(", ")
    };
    let _ = writeln!(
        l.out,
        "\nCoordinates q = ({}); state X = ({}, {}); forced inputs x_r = ({}).",
        names(&|c| c.name.clone()),
        names(&|c| crate::vehicle::rate_name(&c.name)),
        names(&|c| c.name.clone()),
        names(&|c| c.input_name.clone()),
    );
    l.heading(2, "Definitions (parameter-only, computed once)");
    for def in &d.definitions {
        l.line(&def.name, def.expr);
    }
    for m in &d.models {
        if models.is_empty() || models.contains(&m.kind.number) {
            l.model(m);
            if m.kind.number == 1 {
                l.matrices(&d.linear);
            }
        }
    }
    l.out
}
