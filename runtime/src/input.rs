//! Guideway inputs: the forced inputs `x_r(t)` (one component per generalised
//! coordinate, e.g. `(y_r, z_r, theta_r)`) that drive a simulation.
//!
//! Every input reports the instants where its value jumps, so that the
//! integrator can stop exactly there and restart with the post-jump value
//! instead of smearing the jump over a step. Inputs are chosen by the
//! coordinates' axes and motions, never by their position.

use crate::model::{CoordinateInfo, CoordinateMotion};
use thiserror::Error;

/// Time of the paper's steps (s), MODEL.md section 7.
pub const PAPER_STEP_TIME: f64 = 0.1;
/// Height of the paper's steps (m): 10 mm.
pub const PAPER_STEP_AMPLITUDE: f64 = 0.01;

/// A forced guideway input `x_r(t)`.
pub trait GuidewayInput {
    /// Writes `x_r(t)` into `out` (one value per input component; components
    /// the input does not define are zero). At a jump instant this is the
    /// post-jump (right-hand) value.
    fn value(&self, t: f64, out: &mut [f64]);
    /// Times where the input's value jumps, sorted and without repeats (the
    /// integrator restarts there; a mere change of slope is not listed).
    fn discontinuities(&self) -> Vec<f64>;
    /// One-line human description, for logs and output metadata.
    fn describe(&self) -> String;
}

impl<T: GuidewayInput + ?Sized> GuidewayInput for Box<T> {
    fn value(&self, t: f64, out: &mut [f64]) {
        (**self).value(t, out);
    }
    fn discontinuities(&self) -> Vec<f64> {
        (**self).discontinuities()
    }
    fn describe(&self) -> String {
        (**self).describe()
    }
}

impl<T: GuidewayInput + ?Sized> GuidewayInput for &T {
    fn value(&self, t: f64, out: &mut [f64]) {
        (**self).value(t, out);
    }
    fn discontinuities(&self) -> Vec<f64> {
        (**self).discontinuities()
    }
    fn describe(&self) -> String {
        (**self).describe()
    }
}

/// Sorts times and removes repeats and non-finite values.
fn sorted_times(mut times: Vec<f64>) -> Vec<f64> {
    times.retain(|t| t.is_finite());
    times.sort_by(f64::total_cmp);
    times.dedup();
    times
}

/// Formats a vector of amplitudes compactly, e.g. `[0.01, 0, 0]`.
fn format_vector(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| format!("{x}")).collect();
    format!("[{}]", parts.join(", "))
}

/// A step: `x_r = amplitude` for `t >= time`, zero before. At exactly
/// `t = time` the value is the post-step one.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// Instant of the step (s).
    pub time: f64,
    /// Height of the step, one value per input component (m or rad).
    pub amplitude: Vec<f64>,
    /// The coordinates whose inputs these are, in the order of `amplitude`
    /// (only for `describe`: names and units); empty when unknown, then the
    /// amplitudes are printed as a vector.
    pub coordinates: Vec<CoordinateInfo>,
}

impl Step {
    /// The moved components with names and units, e.g. `y_r = 0.01 m`, or
    /// the amplitude vector when the coordinates are not known.
    fn describe_components(&self) -> String {
        if self.coordinates.len() != self.amplitude.len() {
            return format_vector(&self.amplitude);
        }
        let moved: Vec<String> = self
            .coordinates
            .iter()
            .zip(&self.amplitude)
            .filter(|(_, &a)| a != 0.0)
            .map(|(c, a)| {
                let unit = match c.motion {
                    CoordinateMotion::Translation(_) => "m",
                    CoordinateMotion::Rotation(_) => "rad",
                };
                format!("{} = {a} {unit}", c.input)
            })
            .collect();
        if moved.is_empty() {
            "no input (zero amplitude)".to_string()
        } else {
            moved.join(", ")
        }
    }
}

impl GuidewayInput for Step {
    fn value(&self, t: f64, out: &mut [f64]) {
        out.fill(0.0);
        if t >= self.time {
            for (o, &a) in out.iter_mut().zip(&self.amplitude) {
                *o = a;
            }
        }
    }
    fn discontinuities(&self) -> Vec<f64> {
        sorted_times(vec![self.time])
    }
    fn describe(&self) -> String {
        format!(
            "step of {} at t = {} s",
            self.describe_components(),
            self.time
        )
    }
}

/// A sum of steps (the paper's combined step is one step in two components;
/// steps at different times are written as a sum).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Steps(pub Vec<Step>);

impl GuidewayInput for Steps {
    fn value(&self, t: f64, out: &mut [f64]) {
        out.fill(0.0);
        for step in &self.0 {
            if t >= step.time {
                for (o, &a) in out.iter_mut().zip(&step.amplitude) {
                    *o += a;
                }
            }
        }
    }
    fn discontinuities(&self) -> Vec<f64> {
        sorted_times(self.0.iter().map(|s| s.time).collect())
    }
    fn describe(&self) -> String {
        if self.0.is_empty() {
            return "no guideway input".to_string();
        }
        let parts: Vec<String> = self.0.iter().map(Step::describe).collect();
        parts.join(" + ")
    }
}

/// Why a named input cannot be built for a spec.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum InputError {
    /// The spec has no coordinate with the motion the input moves.
    #[error(
        "the {input} moves the input of every coordinate that translates along {axes}, \
         but the spec has no coordinate translating along {missing} (its coordinates: {coordinates})"
    )]
    NoCoordinate {
        /// The input asked for, e.g. `lateral step`.
        input: String,
        /// The axes the input needs, e.g. `y and z`.
        axes: String,
        /// The axes with no coordinate, e.g. `z`.
        missing: String,
        /// The spec's coordinates and their motions, e.g. `y (translation along y)`.
        coordinates: String,
    },
}

/// Describes a motion for messages, e.g. `translation along y`.
fn motion_text(motion: CoordinateMotion) -> String {
    match motion {
        CoordinateMotion::Translation(a) => format!("translation along {a}"),
        CoordinateMotion::Rotation(a) => format!("rotation about {a}"),
    }
}

/// A step of [`PAPER_STEP_AMPLITUDE`] at [`PAPER_STEP_TIME`] on the input of
/// every coordinate that translates along one of `axes`, chosen by motion,
/// never by position; an error naming the missing axis if one has none.
fn translation_step(
    name: &str,
    coordinates: &[CoordinateInfo],
    axes: &[char],
) -> Result<Step, InputError> {
    let moves = |c: &CoordinateInfo| matches!(c.motion, CoordinateMotion::Translation(a) if axes.contains(&a));
    let missing: Vec<String> = axes
        .iter()
        .filter(|&&axis| {
            !coordinates
                .iter()
                .any(|c| c.motion == CoordinateMotion::Translation(axis))
        })
        .map(char::to_string)
        .collect();
    if !missing.is_empty() {
        let list: Vec<String> = coordinates
            .iter()
            .map(|c| format!("{} ({})", c.name, motion_text(c.motion)))
            .collect();
        return Err(InputError::NoCoordinate {
            input: name.to_string(),
            axes: axes
                .iter()
                .map(char::to_string)
                .collect::<Vec<_>>()
                .join(" and "),
            missing: missing.join(" and "),
            coordinates: if list.is_empty() {
                "none".to_string()
            } else {
                list.join(", ")
            },
        });
    }
    Ok(Step {
        time: PAPER_STEP_TIME,
        amplitude: coordinates
            .iter()
            .map(|c| if moves(c) { PAPER_STEP_AMPLITUDE } else { 0.0 })
            .collect(),
        coordinates: coordinates.to_vec(),
    })
}

/// The paper's lateral step (MODEL.md section 7): 10 mm at 0.1 s on the
/// input of every coordinate that translates along `y`, the others zero.
pub fn lateral_step(coordinates: &[CoordinateInfo]) -> Result<Step, InputError> {
    translation_step("lateral step", coordinates, &['y'])
}

/// The paper's combined step: 10 mm at 0.1 s on the inputs of the
/// coordinates that translate along `y` and along `z`, the others zero.
pub fn combined_step(coordinates: &[CoordinateInfo]) -> Result<Step, InputError> {
    translation_step("combined step", coordinates, &['y', 'z'])
}

/// What is wrong in a profile file.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ProfileErrorKind {
    /// No header and no data.
    #[error("the file has no header (it is empty or holds only blank and comment lines)")]
    Empty,
    /// A header but no data row.
    #[error("the file has a header but no data rows")]
    NoData,
    /// The first header field is not `t` or `s`.
    #[error("the first column is `{found}`, expected `t` (time, s) or `s` (distance, m)")]
    FirstColumn {
        /// The header field found.
        found: String,
    },
    /// A header field that is not one of the model's inputs.
    #[error("unknown column `{name}`; the model's inputs are {expected}")]
    UnknownColumn {
        /// The header field found.
        name: String,
        /// The model's input names, comma separated.
        expected: String,
    },
    /// A header field given twice.
    #[error("column `{name}` appears twice")]
    DuplicateColumn {
        /// The repeated header field.
        name: String,
    },
    /// A model input with no column.
    #[error("no column for the input `{name}`; the header must name every input: {expected}")]
    MissingColumn {
        /// The missing input name.
        name: String,
        /// The model's input names, comma separated.
        expected: String,
    },
    /// A row with the wrong number of fields.
    #[error("the row has {found} fields, the header has {expected}")]
    FieldCount {
        /// Fields in the row.
        found: usize,
        /// Fields in the header.
        expected: usize,
    },
    /// A field that does not parse as a number.
    #[error("`{field}` is not a number")]
    NonNumeric {
        /// The offending text.
        field: String,
    },
    /// A field that parses but is NaN or infinite.
    #[error("`{field}` is not a finite number")]
    NonFinite {
        /// The offending text.
        field: String,
    },
    /// A time (or distance) not greater than the previous row's.
    #[error("{column} = {value} does not increase (previous row: {previous})")]
    NonIncreasing {
        /// `t` or `s`.
        column: String,
        /// This row's value.
        value: f64,
        /// The previous row's value.
        previous: f64,
    },
    /// The CSV reader failed (e.g. a line too long to read).
    #[error("the file cannot be read as CSV: {message}")]
    Malformed {
        /// The reader's message.
        message: String,
    },
    /// A distance profile with a zero or non-finite forward speed.
    #[error("the profile is given over distance `s` but the forward speed is {speed} m/s")]
    ZeroSpeed {
        /// The speed given.
        speed: f64,
    },
}

impl ProfileErrorKind {
    /// A suggestion how to fix the file.
    pub fn hint(&self) -> &'static str {
        match self {
            ProfileErrorKind::Empty | ProfileErrorKind::NoData => {
                "write a header such as `t,y_r,z_r,theta_r` followed by one row per instant"
            }
            ProfileErrorKind::FirstColumn { .. } => {
                "start the header with `t` for a time profile or `s` for a distance profile"
            }
            ProfileErrorKind::UnknownColumn { .. } | ProfileErrorKind::MissingColumn { .. } => {
                "name exactly the model's inputs after the first column, in any order"
            }
            ProfileErrorKind::DuplicateColumn { .. } => "remove the repeated column",
            ProfileErrorKind::FieldCount { .. } => {
                "every row needs one value per header column, separated by commas"
            }
            ProfileErrorKind::NonNumeric { .. } => {
                "use plain decimal numbers in SI units (m, rad, s), e.g. `0.01` or `1e-3`"
            }
            ProfileErrorKind::NonFinite { .. } => "replace NaN or infinite values by numbers",
            ProfileErrorKind::NonIncreasing { .. } => {
                "sort the rows by the first column and remove repeated instants"
            }
            ProfileErrorKind::Malformed { .. } => {
                "write plain comma-separated numbers, one row per line, without quotes"
            }
            ProfileErrorKind::ZeroSpeed { .. } => {
                "give a non-zero forward speed, or convert the profile to time `t`"
            }
        }
    }
}

/// An error in a guideway profile file: where it is (file, 1-based line,
/// 1-based field and character column; 0 when not about one field) and what
/// is wrong.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{file}:{line}:{column}: {kind} (field {field}); hint: {}", .kind.hint())]
pub struct ProfileError {
    /// File name as given by the caller.
    pub file: String,
    /// 1-based line number.
    pub line: usize,
    /// 1-based index of the comma-separated field (0: the whole line/file).
    pub field: usize,
    /// 1-based character column where the field starts (0: the whole line).
    pub column: usize,
    /// What is wrong.
    pub kind: ProfileErrorKind,
}

/// A guideway profile read from CSV: `x_r` sampled at increasing times,
/// linearly interpolated, held constant outside the sampled range.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// Sample times (s), strictly increasing.
    times: Vec<f64>,
    /// Row-major values: row `i` holds `n_components` values in the model's
    /// input order.
    values: Vec<f64>,
    /// Number of input components per row.
    n_components: usize,
    /// File the profile came from (for `describe`).
    file: String,
}

/// One comma-separated field of a record: trimmed text, 1-based char column.
struct Field<'a> {
    text: &'a str,
    column: usize,
}

/// The fields of an untrimmed CSV record, trimmed, with the character column
/// where each starts (quoting is off, so fields follow each other with one
/// comma between them).
fn fields(record: &csv::StringRecord) -> Vec<Field<'_>> {
    let mut start_char = 0usize;
    record
        .iter()
        .map(|raw| {
            let leading = raw.chars().take_while(|c| c.is_whitespace()).count();
            let field = Field {
                text: raw.trim(),
                column: start_char + leading + 1,
            };
            start_char += raw.chars().count() + 1;
            field
        })
        .collect()
}

/// 1-based line numbers of byte offsets visited in increasing order.
struct LineCounter<'a> {
    text: &'a [u8],
    byte: usize,
    line: usize,
}

impl<'a> LineCounter<'a> {
    fn new(text: &'a str) -> Self {
        LineCounter {
            text: text.as_bytes(),
            byte: 0,
            line: 1,
        }
    }

    /// The line of the record the reader says starts at byte `offset` (not
    /// before the previous one). The reader's offset is where it began
    /// looking, before the blank lines it skipped: the record itself starts
    /// after them.
    fn line_at(&mut self, offset: usize) -> usize {
        let mut offset = offset.min(self.text.len());
        while matches!(self.text.get(offset), Some(b'\n' | b'\r')) {
            offset += 1;
        }
        let end = offset.max(self.byte);
        let skipped = self.text.get(self.byte..end).unwrap_or_default();
        self.line += skipped.iter().filter(|&&b| b == b'\n').count();
        self.byte = end;
        self.line
    }
}

/// Whether a record is a blank line or a comment (first non-blank `#`).
fn ignored(fields: &[Field<'_>]) -> bool {
    match fields {
        [] => true,
        [only] if only.text.is_empty() => true,
        [first, ..] => first.text.starts_with('#'),
    }
}

impl Profile {
    /// Parses CSV text. The header's first column is `t` (time, s) or `s`
    /// (distance along the guideway, m, converted with `t = s / |speed|`);
    /// the remaining columns must be exactly `input_names`, in any order.
    /// Blank lines and lines starting with `#` are ignored; fields are not
    /// quoted.
    pub fn parse(
        text: &str,
        file_name: &str,
        input_names: &[String],
        speed: f64,
    ) -> Result<Profile, ProfileError> {
        let err = |line: usize, field: usize, column: usize, kind: ProfileErrorKind| ProfileError {
            file: file_name.to_string(),
            line,
            field,
            column,
            kind,
        };
        let expected = input_names
            .iter()
            .map(|n| format!("`{n}`"))
            .collect::<Vec<_>>()
            .join(", ");
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .quoting(false)
            .trim(csv::Trim::None)
            .from_reader(text.as_bytes());
        // (1-based line, record) of every line that is not blank or a
        // comment. Lines are counted from the byte offsets, incrementally:
        // the reader's own line count skips blank lines.
        let mut lines = LineCounter::new(text);
        let mut records = reader.records().filter_map(move |r| match r {
            Ok(record) => {
                let line = lines.line_at(record.position().map_or(0, |p| p.byte() as usize));
                (!ignored(&fields(&record))).then_some(Ok((line, record)))
            }
            Err(e) => Some(Err(e)),
        });
        let csv_error = |e: csv::Error| {
            let line = e.position().map_or(0, |p| p.line() as usize);
            err(
                line,
                0,
                0,
                ProfileErrorKind::Malformed {
                    message: e.to_string(),
                },
            )
        };

        let (header_line, header) = match records.next() {
            None => return Err(err(1, 0, 0, ProfileErrorKind::Empty)),
            Some(r) => r.map_err(csv_error)?,
        };
        let header_fields = fields(&header);
        let mut header_iter = header_fields.iter();
        let first = header_iter.next();
        let distance = match first.map(|f| f.text) {
            Some("t") => false,
            Some("s") => true,
            other => {
                return Err(err(
                    header_line,
                    1,
                    first.map_or(1, |f| f.column),
                    ProfileErrorKind::FirstColumn {
                        found: other.unwrap_or("").to_string(),
                    },
                ))
            }
        };
        let scale = if distance {
            if speed == 0.0 || !speed.is_finite() {
                return Err(err(
                    header_line,
                    1,
                    first.map_or(1, |f| f.column),
                    ProfileErrorKind::ZeroSpeed { speed },
                ));
            }
            1.0 / speed.abs()
        } else {
            1.0
        };
        // Map each data column to the model's input index.
        let mut column_to_input = Vec::with_capacity(header_fields.len().saturating_sub(1));
        let mut seen = vec![false; input_names.len()];
        for (j, f) in header_iter.enumerate() {
            let field = j + 2;
            let Some(k) = input_names.iter().position(|n| n == f.text) else {
                return Err(err(
                    header_line,
                    field,
                    f.column,
                    ProfileErrorKind::UnknownColumn {
                        name: f.text.to_string(),
                        expected: expected.clone(),
                    },
                ));
            };
            if let Some(s) = seen.get_mut(k) {
                if *s {
                    return Err(err(
                        header_line,
                        field,
                        f.column,
                        ProfileErrorKind::DuplicateColumn {
                            name: f.text.to_string(),
                        },
                    ));
                }
                *s = true;
            }
            column_to_input.push(k);
        }
        if let Some(missing) = seen.iter().position(|s| !s) {
            return Err(err(
                header_line,
                0,
                0,
                ProfileErrorKind::MissingColumn {
                    name: input_names.get(missing).cloned().unwrap_or_default(),
                    expected,
                },
            ));
        }

        let n_fields = header_fields.len();
        let n_components = input_names.len();
        let mut times: Vec<f64> = Vec::new();
        let mut values: Vec<f64> = Vec::new();
        let mut previous: Option<f64> = None;
        let first_name = if distance { "s" } else { "t" };
        let mut row = vec![0.0; n_components];
        for record in records {
            let (line_no, record) = record.map_err(csv_error)?;
            let fields = fields(&record);
            if fields.len() != n_fields {
                return Err(err(
                    line_no,
                    0,
                    0,
                    ProfileErrorKind::FieldCount {
                        found: fields.len(),
                        expected: n_fields,
                    },
                ));
            }
            row.fill(0.0);
            let mut abscissa = 0.0;
            for (j, f) in fields.iter().enumerate() {
                let v: f64 = f.text.parse().map_err(|_| {
                    err(
                        line_no,
                        j + 1,
                        f.column,
                        ProfileErrorKind::NonNumeric {
                            field: f.text.to_string(),
                        },
                    )
                })?;
                if !v.is_finite() {
                    return Err(err(
                        line_no,
                        j + 1,
                        f.column,
                        ProfileErrorKind::NonFinite {
                            field: f.text.to_string(),
                        },
                    ));
                }
                if j == 0 {
                    abscissa = v;
                } else if let Some(slot) = column_to_input.get(j - 1).and_then(|&k| row.get_mut(k))
                {
                    *slot = v;
                }
            }
            if let Some(p) = previous {
                if abscissa <= p {
                    let column = fields.first().map_or(1, |f| f.column);
                    return Err(err(
                        line_no,
                        1,
                        column,
                        ProfileErrorKind::NonIncreasing {
                            column: first_name.to_string(),
                            value: abscissa,
                            previous: p,
                        },
                    ));
                }
            }
            previous = Some(abscissa);
            times.push(abscissa * scale);
            values.extend_from_slice(&row);
        }
        if times.is_empty() {
            return Err(err(header_line, 0, 0, ProfileErrorKind::NoData));
        }
        Ok(Profile {
            times,
            values,
            n_components,
            file: file_name.to_string(),
        })
    }

    /// A profile from sample times and row-major values (for tests).
    #[cfg(test)]
    pub(crate) fn from_samples(times: Vec<f64>, values: Vec<f64>, n_components: usize) -> Self {
        Profile {
            times,
            values,
            n_components,
            file: "test".into(),
        }
    }

    /// Sample times (s) after any distance-to-time conversion.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Values of row `i` in the model's input order, if the row exists.
    pub fn row(&self, i: usize) -> Option<&[f64]> {
        let n = self.n_components;
        self.values.get(i * n..(i + 1) * n)
    }
}

impl GuidewayInput for Profile {
    fn value(&self, t: f64, out: &mut [f64]) {
        out.fill(0.0);
        let n = self.times.len();
        // Index of the first sample strictly after t.
        let upper = self.times.partition_point(|&x| x <= t);
        let (row_a, row_b, w) = if upper == 0 {
            (0, 0, 0.0)
        } else if upper >= n {
            (n - 1, n - 1, 0.0)
        } else {
            let (ta, tb) = match (self.times.get(upper - 1), self.times.get(upper)) {
                (Some(&a), Some(&b)) => (a, b),
                _ => return,
            };
            (upper - 1, upper, (t - ta) / (tb - ta))
        };
        let (Some(a), Some(b)) = (self.row(row_a), self.row(row_b)) else {
            return;
        };
        for ((o, &va), &vb) in out.iter_mut().zip(a).zip(b) {
            *o = va + w * (vb - va);
        }
    }
    fn discontinuities(&self) -> Vec<f64> {
        // Linear interpolation is continuous: the value never jumps. Its
        // slope changes at every row, a kink the integrator's error control
        // handles; restarting there would cost a step per row (a dense
        // profile of 2x10^6 rows exhausted the step budget).
        Vec::new()
    }
    fn describe(&self) -> String {
        let (a, b) = (
            self.times.first().copied().unwrap_or(0.0),
            self.times.last().copied().unwrap_or(0.0),
        );
        format!(
            "profile `{}` ({} rows, t = {} s to {} s)",
            self.file,
            self.times.len(),
            a,
            b
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names() -> Vec<String> {
        ["y_r", "z_r", "theta_r"]
            .iter()
            .map(|s| s.to_string())
            .collect()
    }

    fn eval(input: &dyn GuidewayInput, t: f64) -> Vec<f64> {
        let mut out = vec![f64::NAN; 3];
        input.value(t, &mut out);
        out
    }

    fn coordinate(name: &str, motion: CoordinateMotion, input: &str) -> CoordinateInfo {
        CoordinateInfo {
            name: name.into(),
            motion,
            input: input.into(),
            body: "body".into(),
        }
    }

    /// The paper's coordinates `(y, z, theta)`.
    fn paper() -> Vec<CoordinateInfo> {
        vec![
            coordinate("y", CoordinateMotion::Translation('y'), "y_r"),
            coordinate("z", CoordinateMotion::Translation('z'), "z_r"),
            coordinate("theta", CoordinateMotion::Rotation('x'), "theta_r"),
        ]
    }

    #[test]
    fn step_is_post_step_at_the_instant() {
        let s = lateral_step(&paper()).unwrap();
        assert_eq!(eval(&s, 0.0999999), vec![0.0, 0.0, 0.0]);
        assert_eq!(eval(&s, 0.1), vec![0.01, 0.0, 0.0]);
        assert_eq!(eval(&s, 5.0), vec![0.01, 0.0, 0.0]);
        assert_eq!(s.discontinuities(), vec![0.1]);
        assert_eq!(s.describe(), "step of y_r = 0.01 m at t = 0.1 s");
        let c = combined_step(&paper()).unwrap();
        assert_eq!(eval(&c, 0.1), vec![0.01, 0.01, 0.0]);
        assert_eq!(
            c.describe(),
            "step of y_r = 0.01 m, z_r = 0.01 m at t = 0.1 s"
        );
        // Short amplitude vectors leave the other components zero; without
        // coordinates the description falls back to the vector.
        let short = Step {
            time: 0.0,
            amplitude: vec![1.0],
            coordinates: vec![],
        };
        assert_eq!(eval(&short, 1.0), vec![1.0, 0.0, 0.0]);
        assert_eq!(short.describe(), "step of [1] at t = 0 s");
    }

    #[test]
    fn steps_are_chosen_by_axis_not_by_position() {
        // The paper's coordinates declared as (z, theta, y): the lateral
        // step must move y_r (now component 2), never component 0.
        let reordered = vec![
            coordinate("z", CoordinateMotion::Translation('z'), "z_r"),
            coordinate("theta", CoordinateMotion::Rotation('x'), "theta_r"),
            coordinate("y", CoordinateMotion::Translation('y'), "y_r"),
        ];
        let s = lateral_step(&reordered).unwrap();
        assert_eq!(s.amplitude, vec![0.0, 0.0, 0.01]);
        assert_eq!(s.describe(), "step of y_r = 0.01 m at t = 0.1 s");
        let c = combined_step(&reordered).unwrap();
        assert_eq!(c.amplitude, vec![0.01, 0.0, 0.01]);
        // Two bodies translating along y: both inputs are stepped.
        let two = vec![
            coordinate("y1", CoordinateMotion::Translation('y'), "y1_r"),
            coordinate("phi", CoordinateMotion::Rotation('z'), "phi_r"),
            coordinate("y2", CoordinateMotion::Translation('y'), "y2_r"),
        ];
        assert_eq!(lateral_step(&two).unwrap().amplitude, vec![0.01, 0.0, 0.01]);
    }

    #[test]
    fn steps_name_the_missing_coordinate() {
        // A rotation about y is not a translation along y.
        let planar = vec![
            coordinate("z", CoordinateMotion::Translation('z'), "z_r"),
            coordinate("pitch", CoordinateMotion::Rotation('y'), "pitch_r"),
        ];
        let e = lateral_step(&planar).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("lateral step"), "{msg}");
        assert!(msg.contains("no coordinate translating along y"), "{msg}");
        assert!(msg.contains("pitch (rotation about y)"), "{msg}");
        let lateral_only = vec![coordinate("y", CoordinateMotion::Translation('y'), "y_r")];
        assert!(lateral_step(&lateral_only).is_ok());
        let e = combined_step(&lateral_only).unwrap_err();
        assert!(
            matches!(&e, InputError::NoCoordinate { missing, .. } if missing == "z"),
            "{e}"
        );
        let e = lateral_step(&[]).unwrap_err();
        assert!(e.to_string().contains("(its coordinates: none)"), "{e}");
    }

    #[test]
    fn steps_sum() {
        let s = Steps(vec![
            Step {
                time: 0.2,
                amplitude: vec![0.0, 1.0],
                coordinates: vec![],
            },
            Step {
                time: 0.1,
                amplitude: vec![1.0, 1.0],
                coordinates: vec![],
            },
            Step {
                time: 0.1,
                amplitude: vec![0.5],
                coordinates: vec![],
            },
        ]);
        assert_eq!(eval(&s, 0.15), vec![1.5, 1.0, 0.0]);
        assert_eq!(eval(&s, 0.2), vec![1.5, 2.0, 0.0]);
        assert_eq!(s.discontinuities(), vec![0.1, 0.2]);
        assert!(s.describe().contains(" + "));
    }

    #[test]
    fn profile_parses_any_column_order_and_interpolates() {
        let text = "t, theta_r ,z_r,y_r\n# comment\n0,0,0,0\n\n1.0,0.1,0.2,0.3\r\n3,0.1,0.0,0.3\n";
        let p = Profile::parse(text, "p.csv", &names(), 20.0).unwrap();
        assert_eq!(p.times(), &[0.0, 1.0, 3.0]);
        assert_eq!(p.row(1).unwrap(), &[0.3, 0.2, 0.1]);
        let v = eval(&p, 0.5);
        assert!((v[0] - 0.15).abs() < 1e-15 && (v[1] - 0.1).abs() < 1e-15);
        assert_eq!(eval(&p, 2.0)[1], 0.1);
        // Held constant outside the range.
        assert_eq!(eval(&p, -1.0), vec![0.0, 0.0, 0.0]);
        assert_eq!(eval(&p, 10.0), vec![0.3, 0.0, 0.1]);
        assert_eq!(eval(&p, 3.0), vec![0.3, 0.0, 0.1]);
        assert!(p.discontinuities().is_empty());
        assert!(p.describe().contains("p.csv"));
    }

    #[test]
    fn distance_profile_uses_the_speed() {
        let text = "s,y_r,z_r,theta_r\n0,0,0,0\n10,1,0,0\n";
        let p = Profile::parse(text, "d.csv", &names(), -20.0).unwrap();
        assert_eq!(p.times(), &[0.0, 0.5]);
        let e = Profile::parse(text, "d.csv", &names(), 0.0).unwrap_err();
        assert!(matches!(e.kind, ProfileErrorKind::ZeroSpeed { .. }));
        assert_eq!(e.line, 1);
    }

    fn parse_err(text: &str) -> ProfileError {
        Profile::parse(text, "bad.csv", &names(), 20.0).unwrap_err()
    }

    #[test]
    fn profile_errors_name_line_and_column() {
        let e = parse_err("");
        assert_eq!(e.kind, ProfileErrorKind::Empty);
        let e = parse_err("t,y_r,z_r,theta_r\n\n");
        assert_eq!(e.kind, ProfileErrorKind::NoData);

        let e = parse_err("time,y_r,z_r,theta_r\n0,0,0,0\n");
        assert!(matches!(e.kind, ProfileErrorKind::FirstColumn { .. }));

        let e = parse_err("t,y_r,zr,theta_r\n0,0,0,0\n");
        assert!(matches!(e.kind, ProfileErrorKind::UnknownColumn { ref name, .. } if name == "zr"));
        assert_eq!((e.line, e.field, e.column), (1, 3, 7));

        let e = parse_err("t,y_r,z_r\n0,0,0\n");
        assert!(
            matches!(e.kind, ProfileErrorKind::MissingColumn { ref name, .. } if name == "theta_r")
        );

        let e = parse_err("t,y_r,z_r,y_r,theta_r\n0,0,0,0,0\n");
        assert!(matches!(e.kind, ProfileErrorKind::DuplicateColumn { .. }));
        assert_eq!(e.field, 4);

        let e = parse_err("t,y_r,z_r,theta_r\n0,0,0,0\n1,0,0\n");
        assert_eq!(
            e.kind,
            ProfileErrorKind::FieldCount {
                found: 3,
                expected: 4
            }
        );
        assert_eq!(e.line, 3);

        let e = parse_err("t,y_r,z_r,theta_r\n0,0,0,0\n\n1, 0, abc ,0\n");
        assert!(matches!(e.kind, ProfileErrorKind::NonNumeric { ref field } if field == "abc"));
        assert_eq!((e.line, e.field, e.column), (4, 3, 7));
        let msg = e.to_string();
        assert!(msg.starts_with("bad.csv:4:7:"), "{msg}");
        assert!(msg.contains("hint"), "{msg}");

        // Line numbers count blank CRLF lines and comments with quotes.
        let e = parse_err(
            "t,y_r,z_r,theta_r\r\n\r\n\r\n  # it's \"odd\", really\r\n0,0,0,0\n\n   \n1,0,x,0\n",
        );
        assert!(matches!(e.kind, ProfileErrorKind::NonNumeric { ref field } if field == "x"));
        assert_eq!((e.line, e.field, e.column), (8, 3, 5));

        let e = parse_err("t,y_r,z_r,theta_r\n0,0,NaN,0\n");
        assert!(matches!(e.kind, ProfileErrorKind::NonFinite { .. }));
        assert_eq!((e.line, e.field), (2, 3));

        let e = parse_err("t,y_r,z_r,theta_r\n0,0,0,0\n1,0,0,0\n1,0,0,0\n");
        assert!(matches!(e.kind, ProfileErrorKind::NonIncreasing { .. }));
        assert_eq!((e.line, e.field, e.column), (4, 1, 1));
    }
}
