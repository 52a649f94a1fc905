//! The speed sweep of the linear model (paper Figs. 6 and 7): modes at each
//! speed, followed across speeds by continuity of mode shape and eigenvalue
//! rather than by sorting, and the `Vx -> inf` limit of eq. (13).

use crate::modal::{mac, modes, ModalError, Mode};
use crate::model::CoordinateInfo;
use nalgebra::DMatrix;
use serde::Serialize;

/// Beyond this many modes the assignment is greedy instead of exhaustive.
const MAX_EXHAUSTIVE: usize = 8;

/// The modes of a sweep, organised in tracks.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Locus {
    /// The speeds of the sweep, in the order given (m/s).
    pub speeds: Vec<f64>,
    /// One track per mode followed across the speeds.
    pub tracks: Vec<Track>,
}

/// One mode followed across speeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Track {
    /// Physical name of the mode (unique within the locus): the name most of
    /// its points carry, without the real-pole suffix; see [`sweep`].
    pub name: String,
    /// The speeds at which the track has a point: every speed of the sweep
    /// unless the number of modes changes (a mode turning overdamped splits
    /// into two real poles, and one of them starts a new track).
    pub speeds: Vec<f64>,
    /// The mode at each of `speeds`; each point keeps its own per-speed name.
    pub points: Vec<Mode>,
}

impl Locus {
    /// The track of that name.
    pub fn track(&self, name: &str) -> Option<&Track> {
        self.tracks.iter().find(|t| t.name == name)
    }
}

/// Similarity of two modes: MAC of their shapes minus the distance of their
/// eigenvalues relative to the larger magnitude. At most 1.
fn score(old: &Mode, new: &Mode) -> f64 {
    let scale = old
        .eigenvalue
        .norm()
        .max(new.eigenvalue.norm())
        .max(f64::MIN_POSITIVE);
    mac(&old.shape, &new.shape) - (new.eigenvalue - old.eigenvalue).norm() / scale
}

/// Best injective assignment of rows to columns of `scores` (rows <= cols):
/// `result[row] = column`, maximising the summed score.
fn assign_rows(scores: &[Vec<f64>], cols: usize) -> Vec<usize> {
    let rows = scores.len();
    if cols <= MAX_EXHAUSTIVE {
        let mut best: (f64, Vec<usize>) = (f64::NEG_INFINITY, Vec::new());
        let mut current = Vec::with_capacity(rows);
        let mut used = vec![false; cols];
        search(scores, cols, 0.0, &mut current, &mut used, &mut best);
        if best.1.len() == rows {
            return best.1;
        }
    }
    // Greedy: repeatedly take the best remaining pair.
    let mut result = vec![usize::MAX; rows];
    let mut row_done = vec![false; rows];
    let mut col_done = vec![false; cols];
    for _ in 0..rows {
        let mut best: Option<(usize, usize, f64)> = None;
        for (r, row) in scores.iter().enumerate() {
            if row_done[r] {
                continue;
            }
            for (c, &s) in row.iter().enumerate().take(cols) {
                if col_done[c] {
                    continue;
                }
                let better = match best {
                    Some((_, _, bs)) => s > bs,
                    None => true,
                };
                if better {
                    best = Some((r, c, s));
                }
            }
        }
        if let Some((r, c, _)) = best {
            result[r] = c;
            row_done[r] = true;
            col_done[c] = true;
        }
    }
    result
}

fn search(
    scores: &[Vec<f64>],
    cols: usize,
    total: f64,
    current: &mut Vec<usize>,
    used: &mut [bool],
    best: &mut (f64, Vec<usize>),
) {
    let row = current.len();
    let Some(row_scores) = scores.get(row) else {
        if total > best.0 {
            *best = (total, current.clone());
        }
        return;
    };
    for c in 0..cols {
        if used[c] {
            continue;
        }
        let s = row_scores.get(c).copied().unwrap_or(f64::NEG_INFINITY);
        used[c] = true;
        current.push(c);
        search(scores, cols, total + s, current, used, best);
        current.pop();
        used[c] = false;
    }
}

/// For each new mode, the index of the reference mode it continues (`None`
/// when there are more new modes than references), by the best total score.
fn assign(references: &[&Mode], new: &[Mode]) -> Vec<Option<usize>> {
    let mut result = vec![None; new.len()];
    if references.len() <= new.len() {
        let scores: Vec<Vec<f64>> = references
            .iter()
            .map(|r| new.iter().map(|m| score(r, m)).collect())
            .collect();
        for (r, c) in assign_rows(&scores, new.len()).into_iter().enumerate() {
            if let Some(slot) = result.get_mut(c) {
                *slot = Some(r);
            }
        }
    } else {
        let scores: Vec<Vec<f64>> = new
            .iter()
            .map(|m| references.iter().map(|r| score(r, m)).collect())
            .collect();
        for (n, r) in assign_rows(&scores, references.len())
            .into_iter()
            .enumerate()
        {
            if r < references.len() {
                if let Some(slot) = result.get_mut(n) {
                    *slot = Some(r);
                }
            }
        }
    }
    result
}

/// The physical part of a per-speed name: without the real-pole suffix and
/// the " 2", " 3" that [`modes`] appends to repeated names.
fn base_name(name: &str) -> &str {
    let mut base = name;
    if let Some((head, tail)) = base.rsplit_once(' ') {
        if !tail.is_empty() && tail.chars().all(|c| c.is_ascii_digit()) {
            base = head;
        }
    }
    for suffix in [" (overdamped)", " (divergent)", " (neutral)"] {
        if let Some(head) = base.strip_suffix(suffix) {
            return head;
        }
    }
    base
}

/// Names the tracks: each by the physical name most of its points carry
/// (the first such point breaking ties). Longer tracks take a contested name
/// first; a later track of the same name is called "`<name> (real pole)`" when
/// all its points are real poles (the partner of an overdamped pair that ends
/// where the pair turns oscillatory), else "`<name> 2`", "`<name> 3`", ...
fn name_tracks(tracks: &mut [Track]) {
    let bases: Vec<String> = tracks
        .iter()
        .map(|t| {
            let mut counts: Vec<(&str, usize)> = Vec::new();
            for p in &t.points {
                let b = base_name(&p.name);
                match counts.iter_mut().find(|(n, _)| *n == b) {
                    Some(entry) => entry.1 += 1,
                    None => counts.push((b, 1)),
                }
            }
            counts
                .iter()
                .fold(None, |best: Option<(&str, usize)>, &(n, c)| match best {
                    Some((_, bc)) if bc >= c => best,
                    _ => Some((n, c)),
                })
                .map_or_else(|| t.name.clone(), |(n, _)| n.to_string())
        })
        .collect();
    let mut order: Vec<usize> = (0..tracks.len()).collect();
    order.sort_by_key(|&i| std::cmp::Reverse(tracks.get(i).map_or(0, |t| t.points.len())));
    let mut taken: Vec<String> = Vec::new();
    let mut names = vec![String::new(); tracks.len()];
    for i in order {
        let (Some(base), Some(track)) = (bases.get(i), tracks.get(i)) else {
            continue;
        };
        let mut name = base.clone();
        if taken.contains(&name) && track.points.iter().all(|p| p.overdamped) {
            name = format!("{base} (real pole)");
        }
        let stem = name.clone();
        let mut k = 1;
        while taken.contains(&name) {
            k += 1;
            name = format!("{stem} {k}");
        }
        taken.push(name.clone());
        if let Some(slot) = names.get_mut(i) {
            *slot = name;
        }
    }
    for (track, name) in tracks.iter_mut().zip(names) {
        track.name = name;
    }
}

/// Sweeps the speeds: builds `A(Vx)` with `state_matrix_at`, computes its
/// [`modes`], and follows each mode from speed to speed by the assignment
/// that maximises the summed similarity (MAC of the normalised shapes minus
/// the relative eigenvalue distance) to each track's latest point; the
/// assignment is exhaustive over permutations for up to 8 modes, greedy
/// beyond. A mode left without a track starts a new one (when a mode turns
/// overdamped its two real poles need two tracks). Each point keeps its
/// per-speed name; tracks are named by physics (see below), not by the raw
/// name at the first speed, which for an overdamped start would be
/// "lower sway (overdamped)" for two tracks at once: a track takes the
/// physical name (without the real-pole suffix) that most of its points
/// carry; longer tracks take a contested name first, and a shorter track of
/// real poles only becomes "`<name> (real pole)`".
pub fn sweep<F>(
    speeds: &[f64],
    coordinates: &[CoordinateInfo],
    masses: &[f64],
    mut state_matrix_at: F,
) -> Result<Locus, ModalError>
where
    F: FnMut(f64) -> Result<DMatrix<f64>, ModalError>,
{
    if speeds.is_empty() {
        return Err(ModalError::Empty { what: "speed list" });
    }
    if speeds.iter().any(|v| !v.is_finite()) {
        return Err(ModalError::NonFinite { what: "speed list" });
    }
    let mut tracks: Vec<Track> = Vec::new();
    for &speed in speeds {
        let a = state_matrix_at(speed)?;
        let current = modes(&a, coordinates, masses)?;
        let latest: Vec<&Mode> = tracks.iter().filter_map(|t| t.points.last()).collect();
        let assignment = assign(&latest, &current);
        for (mode, slot) in current.into_iter().zip(assignment) {
            match slot.and_then(|i| tracks.get_mut(i)) {
                Some(track) => {
                    track.speeds.push(speed);
                    track.points.push(mode);
                }
                None => {
                    tracks.push(Track {
                        name: mode.name.clone(),
                        speeds: vec![speed],
                        points: vec![mode],
                    });
                }
            }
        }
    }
    name_tracks(&mut tracks);
    Ok(Locus {
        speeds: speeds.to_vec(),
        tracks,
    })
}

/// The modes of the `Vx -> inf` limit (paper eq. 13: the state matrix with
/// `C` in place of `Cbar`); match them to a sweep with [`match_to_tracks`].
pub fn limit(
    a_limit: &DMatrix<f64>,
    coordinates: &[CoordinateInfo],
    masses: &[f64],
) -> Result<Vec<Mode>, ModalError> {
    modes(a_limit, coordinates, masses)
}

/// Pairs each of `modes` with the name of the track it continues (against each
/// track's latest point, by the assignment of [`sweep`]); a mode that no track
/// takes keeps its own name. In the order of `modes`.
pub fn match_to_tracks(locus: &Locus, modes: Vec<Mode>) -> Vec<(String, Mode)> {
    let latest: Vec<&Mode> = locus
        .tracks
        .iter()
        .filter_map(|t| t.points.last())
        .collect();
    let names: Vec<&str> = locus
        .tracks
        .iter()
        .filter(|t| !t.points.is_empty())
        .map(|t| t.name.as_str())
        .collect();
    let assignment = assign(&latest, &modes);
    modes
        .into_iter()
        .zip(assignment)
        .map(|(mode, slot)| {
            let name = slot
                .and_then(|i| names.get(i))
                .map(|n| n.to_string())
                .unwrap_or_else(|| mode.name.clone());
            (name, mode)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::modal::state_matrix;
    use crate::modal::tests::{coords_yzt, paper_a, paper_a_limit, IX, MASS};
    use crate::model::CoordinateMotion;
    use nalgebra::{Complex, DVector};

    fn diag(v: &[f64]) -> DMatrix<f64> {
        DMatrix::from_diagonal(&DVector::from_vec(v.to_vec()))
    }

    fn two_coords() -> Vec<CoordinateInfo> {
        vec![
            CoordinateInfo {
                name: "a".into(),
                motion: CoordinateMotion::Translation('x'),
                input: "a_r".into(),
            },
            CoordinateInfo {
                name: "b".into(),
                motion: CoordinateMotion::Rotation('z'),
                input: "b_r".into(),
            },
        ]
    }

    /// Two weakly coupled oscillators with unit masses: stiffness of the first
    /// grows with the parameter `p` from 1 to 9, the second stays at 4, so the
    /// frequencies cross near p = 4; their shapes stay near (1, 0) and (0, 1).
    /// Different damping keeps the eigenvalues apart at the crossing.
    fn crossing(p: f64) -> Result<DMatrix<f64>, ModalError> {
        let k = DMatrix::from_row_slice(2, 2, &[p, 0.01, 0.01, 4.0]);
        state_matrix(&diag(&[1.0, 1.0]), &diag(&[0.05, 0.4]), &k)
    }

    #[test]
    fn tracking_follows_shapes_through_a_frequency_crossing() {
        let params: Vec<f64> = (0..=16).map(|i| 1.0 + 0.5 * i as f64).collect();
        let locus = sweep(&params, &two_coords(), &[1.0, 1.0], crossing).unwrap();
        assert_eq!(locus.tracks.len(), 2);
        // Sorting by frequency would swap the shapes after the crossing.
        let first_sorted = modes(&crossing(1.0).unwrap(), &two_coords(), &[1.0, 1.0]).unwrap();
        let last_sorted = modes(&crossing(9.0).unwrap(), &two_coords(), &[1.0, 1.0]).unwrap();
        assert_eq!(first_sorted[0].name, "a mode");
        assert_eq!(last_sorted[0].name, "b mode");
        for track in &locus.tracks {
            assert_eq!(track.points.len(), params.len());
            assert_eq!(track.speeds, params);
            let dominant = if track.name == "a mode" { 0 } else { 1 };
            for point in &track.points {
                assert_eq!(point.name, track.name, "at {}", point.frequency_hz);
                assert!(point.kinetic_energy_fractions[dominant] > 0.99);
            }
        }
        let a = locus.track("a mode").unwrap();
        // Its frequency rises through the other's: sqrt(p) / 2 pi.
        assert!(a.points[0].frequency_hz < a.points[16].frequency_hz);
        let b = locus.track("b mode").unwrap();
        assert!(a.points[0].frequency_hz < b.points[0].frequency_hz);
        assert!(a.points[16].frequency_hz > b.points[16].frequency_hz);
    }

    #[test]
    fn assignment_is_exhaustive_and_greedy_beyond_eight() {
        // Greedy would take (0, 0) = 0.9 and then (1, 1) = 0.0: total 0.9;
        // the best total is (0, 1) + (1, 0) = 1.6.
        let scores = vec![vec![0.9, 0.8], vec![0.8, 0.0]];
        assert_eq!(assign_rows(&scores, 2), vec![1, 0]);
        let big: Vec<Vec<f64>> = (0..9)
            .map(|r| (0..9).map(|c| if r == c { 1.0 } else { 0.0 }).collect())
            .collect();
        assert_eq!(assign_rows(&big, 9), (0..9).collect::<Vec<_>>());
        // Fewer rows than columns.
        assert_eq!(assign_rows(&[vec![0.0, 0.2, 0.9]], 3), vec![2]);
    }

    #[test]
    fn sweep_rejects_bad_speeds_and_passes_errors_through() {
        let coords = two_coords();
        assert!(matches!(
            sweep(&[], &coords, &[1.0, 1.0], crossing),
            Err(ModalError::Empty { .. })
        ));
        assert!(matches!(
            sweep(&[f64::NAN], &coords, &[1.0, 1.0], crossing),
            Err(ModalError::NonFinite { .. })
        ));
        let failing = |v: f64| -> Result<DMatrix<f64>, ModalError> {
            Err(ModalError::StateMatrix {
                speed: v,
                message: "no".into(),
            })
        };
        assert!(matches!(
            sweep(&[1.0], &coords, &[1.0, 1.0], failing),
            Err(ModalError::StateMatrix { .. })
        ));
    }

    fn paper_locus() -> Locus {
        let speeds: Vec<f64> = (4..=30).map(f64::from).collect();
        sweep(&speeds, &coords_yzt(), &[MASS, MASS, IX], |v| {
            Ok(paper_a(v))
        })
        .unwrap()
    }

    fn print(mode: &Mode) -> String {
        format!(
            "{:>24}: lambda = {:9.4} {:+9.4}i  f = {:.4} Hz  zeta = {:.4}  h = {}",
            mode.name,
            mode.eigenvalue.re,
            mode.eigenvalue.im,
            mode.frequency_hz,
            mode.damping_ratio,
            mode.roll_centre_height
                .map_or("-".to_string(), |h| format!("{h:.3} m"))
        )
    }

    #[test]
    fn paper_sweep_is_continuous_and_sway_damping_decreases() {
        let locus = paper_locus();
        for track in &locus.tracks {
            eprintln!("track {} ({} points)", track.name, track.points.len());
            for (v, p) in track.speeds.iter().zip(&track.points) {
                if [4.0, 5.0, 6.0, 10.0, 20.0, 30.0].contains(v) {
                    eprintln!("  Vx = {v:>4}: {}", print(p));
                }
            }
        }
        let limit_modes = limit(&paper_a_limit(), &coords_yzt(), &[MASS, MASS, IX]).unwrap();
        let matched = match_to_tracks(&locus, limit_modes);
        for (name, m) in &matched {
            eprintln!("  limit, track {name}: {}", print(m));
        }
        // With the reference set, lower sway is overdamped at 4 and 5 m/s: its
        // second real pole gets a short track of its own.
        let names: Vec<&str> = locus.tracks.iter().map(|t| t.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "lower sway (real pole)",
                "lower sway",
                "bounce",
                "upper sway"
            ]
        );
        for track in &locus.tracks {
            for pair in track.points.windows(2) {
                let m = mac(&pair[0].shape, &pair[1].shape);
                assert!(m > 0.9, "{}: MAC {m} between neighbours", track.name);
            }
            for point in &track.points {
                assert!(point.eigenvalue.re < 0.0, "unstable: {}", print(point));
            }
        }
        for name in ["lower sway", "upper sway", "bounce"] {
            assert_eq!(locus.track(name).unwrap().speeds, locus.speeds);
        }
        for name in ["lower sway", "upper sway"] {
            let track = locus.track(name).unwrap();
            for (v, pair) in track.speeds.windows(2).zip(track.points.windows(2)) {
                // Real poles all have damping ratio 1: non-increasing there,
                // strictly decreasing once the mode oscillates.
                let decreasing = if pair[0].overdamped && pair[1].overdamped {
                    pair[1].damping_ratio <= pair[0].damping_ratio
                } else {
                    pair[1].damping_ratio < pair[0].damping_ratio
                };
                assert!(
                    decreasing,
                    "{name}: damping ratio rises from {} at {} m/s to {} at {} m/s",
                    pair[0].damping_ratio, v[0], pair[1].damping_ratio, v[1]
                );
            }
            // Approaches the eq. (13) limit from above.
            let (_, lim) = matched.iter().find(|(n, _)| n == name).unwrap();
            let last = track.points.last().unwrap();
            assert!(lim.damping_ratio < last.damping_ratio);
        }
        let lower = locus.track("lower sway").unwrap();
        assert!(lower.points[0].overdamped && !lower.points[26].overdamped);
    }

    #[test]
    fn base_names_strip_real_pole_suffixes() {
        assert_eq!(base_name("lower sway (overdamped) 2"), "lower sway");
        assert_eq!(base_name("lower sway (overdamped)"), "lower sway");
        assert_eq!(base_name("bounce"), "bounce");
        assert_eq!(base_name("x mode (divergent)"), "x mode");
    }

    #[test]
    fn limit_matches_the_tracks() {
        let locus = paper_locus();
        let limit_modes = limit(&paper_a_limit(), &coords_yzt(), &[MASS, MASS, IX]).unwrap();
        let matched = match_to_tracks(&locus, limit_modes);
        let mut names: Vec<String> = matched.iter().map(|(n, _)| n.clone()).collect();
        names.sort();
        assert_eq!(names, ["bounce", "lower sway", "upper sway"]);
        for (name, mode) in &matched {
            let last = locus.track(name).unwrap().points.last().unwrap();
            assert!(mac(&last.shape, &mode.shape) > 0.9);
        }
    }

    #[test]
    fn unmatched_modes_keep_their_names() {
        let locus = Locus {
            speeds: vec![],
            tracks: vec![],
        };
        let m = Mode {
            name: "x mode".into(),
            eigenvalue: Complex::new(-1.0, 1.0),
            frequency_hz: 0.2,
            damping_ratio: 0.7,
            overdamped: false,
            shape: vec![Complex::new(1.0, 0.0)],
            roll_centre_height: None,
            kinetic_energy_fractions: vec![1.0],
        };
        let matched = match_to_tracks(&locus, vec![m]);
        assert_eq!(matched[0].0, "x mode");
    }
}
