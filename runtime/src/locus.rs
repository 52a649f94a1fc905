//! Modes followed over a parameter (the speed sweep of a root locus): modes at
//! each value, continued from value to value by an optimal assignment on
//! mode-shape similarity (MAC) and eigenvalue distance rather than by sorting.
//! Naming the tracks is the caller's business.

use crate::modal::{mac, modes, ModalError, Mode};
use nalgebra::DMatrix;

/// The modes of a sweep, organised in tracks.
#[derive(Debug, Clone, PartialEq)]
pub struct Locus {
    /// The parameter values of the sweep, in the order given.
    pub speeds: Vec<f64>,
    /// One track per mode followed across the values, in order of
    /// appearance.
    pub tracks: Vec<Track>,
}

/// One mode followed across the values of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// The values at which the track has a point: every value of the sweep
    /// unless the number of modes changes (a mode turning overdamped splits
    /// into two real poles, and one of them starts a new track).
    pub speeds: Vec<f64>,
    /// The mode at each of `speeds`.
    pub points: Vec<Mode>,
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

/// Minimum-cost assignment of rows to distinct columns (`rows <= cols`) by
/// the Hungarian method with potentials (Kuhn-Munkres, O(rows^2 cols)):
/// `result[row] = column`. Non-finite costs count as a very large cost.
pub fn assignment(cost: &[Vec<f64>], cols: usize) -> Vec<usize> {
    let rows = cost.len();
    if rows == 0 || cols < rows {
        return Vec::new();
    }
    let big = cost
        .iter()
        .flatten()
        .filter(|c| c.is_finite())
        .fold(0.0f64, |m, c| m.max(c.abs()))
        * 4.0
        + 1.0;
    let c = |r: usize, k: usize| -> f64 {
        cost.get(r)
            .and_then(|row| row.get(k))
            .copied()
            .filter(|x| x.is_finite())
            .unwrap_or(big)
    };
    // 1-based arrays; column 0 is the virtual start column.
    let mut u = vec![0.0; rows + 1];
    let mut v = vec![0.0; cols + 1];
    let mut owner = vec![0usize; cols + 1]; // row assigned to each column
    let mut way = vec![0usize; cols + 1];
    let mut min_to = vec![f64::INFINITY; cols + 1];
    let mut used = vec![false; cols + 1];
    for row in 1..=rows {
        owner[0] = row;
        let mut j0 = 0;
        min_to.fill(f64::INFINITY);
        used.fill(false);
        loop {
            used[j0] = true;
            let i0 = owner[j0];
            let mut delta = f64::INFINITY;
            let mut j1 = 0;
            for j in 1..=cols {
                if used[j] {
                    continue;
                }
                let reduced = c(i0 - 1, j - 1) - u[i0] - v[j];
                if reduced < min_to[j] {
                    min_to[j] = reduced;
                    way[j] = j0;
                }
                if min_to[j] < delta {
                    delta = min_to[j];
                    j1 = j;
                }
            }
            for j in 0..=cols {
                if used[j] {
                    u[owner[j]] += delta;
                    v[j] -= delta;
                } else {
                    min_to[j] -= delta;
                }
            }
            j0 = j1;
            if owner[j0] == 0 {
                break;
            }
        }
        // Augment along the alternating path back to the start column.
        loop {
            let j1 = way[j0];
            owner[j0] = owner[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut result = vec![0usize; rows];
    for j in 1..=cols {
        if owner[j] > 0 {
            result[owner[j] - 1] = j - 1;
        }
    }
    result
}

/// For each new mode, the index of the reference mode it continues (`None`
/// when there are more new modes than references), by the assignment that
/// maximises the summed [`score`].
fn assign(references: &[&Mode], new: &[Mode]) -> Vec<Option<usize>> {
    let mut result = vec![None; new.len()];
    if references.is_empty() || new.is_empty() {
        return result;
    }
    if references.len() <= new.len() {
        let cost: Vec<Vec<f64>> = references
            .iter()
            .map(|r| new.iter().map(|m| -score(r, m)).collect())
            .collect();
        for (r, c) in assignment(&cost, new.len()).into_iter().enumerate() {
            if let Some(slot) = result.get_mut(c) {
                *slot = Some(r);
            }
        }
    } else {
        let cost: Vec<Vec<f64>> = new
            .iter()
            .map(|m| references.iter().map(|r| -score(r, m)).collect())
            .collect();
        for (n, r) in assignment(&cost, references.len()).into_iter().enumerate() {
            if let Some(slot) = result.get_mut(n) {
                *slot = Some(r);
            }
        }
    }
    result
}

/// Sweeps `speeds`: builds `A(Vx)` with `state_matrix_at`, computes its
/// [`modes`] (with the kinetic-energy weights `masses`), and follows them
/// from value to value with [`track`].
pub fn sweep<F>(speeds: &[f64], masses: &[f64], mut state_matrix_at: F) -> Result<Locus, ModalError>
where
    F: FnMut(f64) -> Result<DMatrix<f64>, ModalError>,
{
    check_speeds(speeds)?;
    let per_speed = speeds
        .iter()
        .map(|&speed| modes(&state_matrix_at(speed)?, masses))
        .collect::<Result<Vec<_>, _>>()?;
    track(speeds, per_speed)
}

/// Refuses an empty speed list or a non-finite speed.
pub fn check_speeds(speeds: &[f64]) -> Result<(), ModalError> {
    if speeds.is_empty() {
        return Err(ModalError::Empty { what: "speed list" });
    }
    if speeds.iter().any(|v| !v.is_finite()) {
        return Err(ModalError::NonFinite { what: "speed list" });
    }
    Ok(())
}

/// Follows the modes `per_speed[k]` of each of `speeds[k]` from value to
/// value by the assignment that maximises the summed similarity (MAC of the
/// normalised shapes minus the relative eigenvalue distance) to each track's
/// latest point. A mode left without a track starts a new one (when a mode
/// turns overdamped its two real poles need two tracks). The modes of the
/// speeds may be computed in any order (in parallel): the tracking depends
/// only on their values, in the order of `speeds`.
pub fn track(speeds: &[f64], per_speed: Vec<Vec<Mode>>) -> Result<Locus, ModalError> {
    check_speeds(speeds)?;
    if per_speed.len() != speeds.len() {
        return Err(ModalError::DimensionMismatch {
            what: "modes per speed",
            expected: speeds.len(),
            got: per_speed.len(),
        });
    }
    let mut tracks: Vec<Track> = Vec::new();
    for (&speed, current) in speeds.iter().zip(per_speed) {
        let latest: Vec<&Mode> = tracks.iter().filter_map(|t| t.points.last()).collect();
        let assignment = assign(&latest, &current);
        for (mode, slot) in current.into_iter().zip(assignment) {
            match slot.and_then(|i| tracks.get_mut(i)) {
                Some(track) => {
                    track.speeds.push(speed);
                    track.points.push(mode);
                }
                None => tracks.push(Track {
                    speeds: vec![speed],
                    points: vec![mode],
                }),
            }
        }
    }
    Ok(Locus {
        speeds: speeds.to_vec(),
        tracks,
    })
}

/// For each of `modes`, the index of the track it continues (against each
/// track's latest point, by the assignment of [`sweep`]), or `None` when no
/// track takes it. In the order of `modes`.
pub fn match_to_tracks(locus: &Locus, modes: &[Mode]) -> Vec<Option<usize>> {
    let (indices, latest): (Vec<usize>, Vec<&Mode>) = locus
        .tracks
        .iter()
        .enumerate()
        .filter_map(|(i, t)| t.points.last().map(|p| (i, p)))
        .unzip();
    assign(&latest, modes)
        .into_iter()
        .map(|slot| slot.and_then(|k| indices.get(k).copied()))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::modal::tests::{paper_a, paper_a_limit, IX, MASS};
    use crate::modal::{state_matrix, Pole, Stability};
    use nalgebra::DVector;

    fn diag(v: &[f64]) -> DMatrix<f64> {
        DMatrix::from_diagonal(&DVector::from_vec(v.to_vec()))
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
        let locus = sweep(&params, &[1.0, 1.0], crossing).unwrap();
        assert_eq!(locus.tracks.len(), 2);
        // Sorting by frequency would swap the shapes after the crossing.
        let first_sorted = modes(&crossing(1.0).unwrap(), &[1.0, 1.0]).unwrap();
        let last_sorted = modes(&crossing(9.0).unwrap(), &[1.0, 1.0]).unwrap();
        assert!(first_sorted[0].kinetic_energy_fractions[0] > 0.99);
        assert!(last_sorted[0].kinetic_energy_fractions[1] > 0.99);
        for track in &locus.tracks {
            assert_eq!(track.points.len(), params.len());
            assert_eq!(track.speeds, params);
            let dominant = usize::from(track.points[0].kinetic_energy_fractions[0] < 0.5);
            for point in &track.points {
                assert!(point.kinetic_energy_fractions[dominant] > 0.99);
            }
        }
        let a = &locus.tracks[0];
        let b = &locus.tracks[1];
        assert!(a.points[0].kinetic_energy_fractions[0] > 0.99);
        // Its frequency rises through the other's: sqrt(p) / 2 pi.
        assert!(a.points[0].frequency_hz < a.points[16].frequency_hz);
        assert!(a.points[0].frequency_hz < b.points[0].frequency_hz);
        assert!(a.points[16].frequency_hz > b.points[16].frequency_hz);
    }

    /// Brute force over every permutation, for checking the assignment.
    fn best_by_brute_force(cost: &[Vec<f64>], cols: usize) -> f64 {
        fn go(cost: &[Vec<f64>], row: usize, used: &mut Vec<bool>, total: f64, best: &mut f64) {
            let Some(r) = cost.get(row) else {
                *best = best.min(total);
                return;
            };
            for c in 0..used.len() {
                if !used[c] {
                    used[c] = true;
                    go(cost, row + 1, used, total + r[c], best);
                    used[c] = false;
                }
            }
        }
        let mut best = f64::INFINITY;
        go(cost, 0, &mut vec![false; cols], 0.0, &mut best);
        best
    }

    #[test]
    fn assignment_is_optimal_not_greedy() {
        // Greedy would take (0, 0) = -0.9 and then (1, 1) = 0: total -0.9;
        // the best total is (0, 1) + (1, 0) = -1.6.
        let cost = vec![vec![-0.9, -0.8], vec![-0.8, 0.0]];
        assert_eq!(assignment(&cost, 2), vec![1, 0]);
        // Fewer rows than columns.
        assert_eq!(assignment(&[vec![0.0, -0.2, -0.9]], 3), vec![2]);
        assert_eq!(assignment(&[], 3), Vec::<usize>::new());
        // Pseudo-random square and rectangular problems against brute force.
        let mut seed = 12345u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for (rows, cols) in [(3, 3), (4, 6), (6, 6), (5, 7)] {
            let cost: Vec<Vec<f64>> = (0..rows)
                .map(|_| (0..cols).map(|_| next() - 0.5).collect())
                .collect();
            let a = assignment(&cost, cols);
            let mut seen = a.clone();
            seen.sort_unstable();
            seen.dedup();
            assert_eq!(seen.len(), rows, "columns used twice: {a:?}");
            let total: f64 = a.iter().enumerate().map(|(r, &c)| cost[r][c]).sum();
            let best = best_by_brute_force(&cost, cols);
            assert!((total - best).abs() < 1e-12, "{total} vs {best}");
        }
        // Non-finite costs are avoided, not propagated.
        let cost = vec![vec![f64::NAN, 1.0], vec![0.0, f64::INFINITY]];
        assert_eq!(assignment(&cost, 2), vec![1, 0]);
    }

    #[test]
    fn sweep_rejects_bad_speeds_and_passes_errors_through() {
        assert!(matches!(
            sweep(&[], &[1.0, 1.0], crossing),
            Err(ModalError::Empty { .. })
        ));
        assert!(matches!(
            sweep(&[f64::NAN], &[1.0, 1.0], crossing),
            Err(ModalError::NonFinite { .. })
        ));
        let failing = |v: f64| -> Result<DMatrix<f64>, ModalError> {
            Err(ModalError::StateMatrix {
                speed: v,
                message: "no".into(),
            })
        };
        assert!(matches!(
            sweep(&[1.0], &[1.0, 1.0], failing),
            Err(ModalError::StateMatrix { .. })
        ));
    }

    fn paper_locus() -> Locus {
        let speeds: Vec<f64> = (4..=30).map(f64::from).collect();
        sweep(&speeds, &[MASS, MASS, IX], |v| Ok(paper_a(v))).unwrap()
    }

    #[test]
    fn paper_sweep_is_continuous_and_sway_damping_decreases() {
        let locus = paper_locus();
        // Lower sway is overdamped at 4 and 5 m/s: its second real pole gets
        // a short track of its own; the others span every speed.
        assert_eq!(locus.tracks.len(), 4);
        let full: Vec<&Track> = locus
            .tracks
            .iter()
            .filter(|t| t.speeds == locus.speeds)
            .collect();
        assert_eq!(full.len(), 3);
        for track in &locus.tracks {
            for pair in track.points.windows(2) {
                let m = mac(&pair[0].shape, &pair[1].shape);
                assert!(m > 0.9, "MAC {m} between neighbours");
            }
            for point in &track.points {
                assert_eq!(point.stability, Stability::Stable);
            }
        }
        // The slow track (lower sway) starts as a real pole and ends
        // oscillatory; its damping ratio never rises.
        let lower = full
            .iter()
            .min_by(|a, b| {
                a.points[26]
                    .frequency_hz
                    .total_cmp(&b.points[26].frequency_hz)
            })
            .unwrap();
        assert_eq!(lower.points[0].pole, Pole::Real);
        assert_eq!(lower.points[26].pole, Pole::Oscillatory);
        for pair in lower.points.windows(2) {
            assert!(pair[1].damping_ratio <= pair[0].damping_ratio);
        }
        let limit = modes(&paper_a_limit(), &[MASS, MASS, IX]).unwrap();
        let matched = match_to_tracks(&locus, &limit);
        let mut taken: Vec<usize> = matched.iter().map(|m| m.unwrap()).collect();
        taken.sort_unstable();
        taken.dedup();
        assert_eq!(taken.len(), 3);
        for (mode, track) in limit.iter().zip(&matched) {
            let last = locus.tracks[track.unwrap()].points.last().unwrap();
            assert!(mac(&last.shape, &mode.shape) > 0.9);
            // The limit lies below the damping at the highest speed.
            assert!(mode.damping_ratio < last.damping_ratio);
        }
    }

    #[test]
    fn modes_no_track_takes_are_unmatched() {
        let empty = Locus {
            speeds: vec![],
            tracks: vec![],
        };
        let limit = modes(&paper_a_limit(), &[MASS, MASS, IX]).unwrap();
        assert_eq!(match_to_tracks(&empty, &limit), vec![None, None, None]);
    }
}
