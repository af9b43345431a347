//! A policy graph maps each state to its own outputs: the row of one state may depend on that
//! state alone, never on the other states of its batch or on how many there are. The basin, the
//! profile and the leaderboard step many episodes in one call whose batch changes every step,
//! so a graph that mixes rows (a `ReduceMean` or a `Softmax` over the batch axis, a product
//! with its own transpose, rows reordered) would make every figure depend on the schedule.
//!
//! Checked at load by running the graph, which finds the class whatever operators cause it:
//! - **other rows' values**: [`ROWS`] observations in one call, then the same call with one row
//!   replaced, for each row in turn: every other row must keep its bits. The same plan on the
//!   same batch size computes a row by the same operations whatever the other rows hold, so
//!   any changed bit is a dependence on another row;
//! - **the batch's size**: each row of that call again alone and in a call of [`FEWER`]: within
//!   [`SIZE_TOLERANCE`] (other sizes may sum in another order; the zoo's graphs give the same
//!   bits, see `tests/zoo.rs`).

/// States in the calls the check makes.
pub const ROWS: usize = 8;
/// The smaller call that checks the batch size.
pub const FEWER: usize = 5;
/// Largest |a − b| / (1 + |b|) accepted between a row computed in calls of different sizes:
/// far above reordered float32 sums (about 1e-7 relative), far below any use of the batch size.
pub const SIZE_TOLERANCE: f32 = 1e-4;

/// One runtime call: the outputs for `n` observations `[n, 4]` (row-major).
pub type Run<'a> = dyn Fn(&[f32], usize) -> Result<Vec<f32>, String> + 'a;

/// `Err` saying what was seen when the outputs of `run` (observations `[n, 4]` row-major, `n`;
/// `width` outputs per row) for one state depend on the others.
pub fn check(run: &Run, width: usize) -> Result<(), String> {
    let obs = observations(0.0);
    let base = run(&obs, ROWS)?;
    let far = observations(1.0);
    for k in 0..ROWS {
        let mut changed = obs.clone();
        changed[4 * k..4 * k + 4].copy_from_slice(&far[4 * k..4 * k + 4]);
        let out = run(&changed, ROWS)?;
        let moved =
            (0..ROWS).filter(|&j| j != k).find(|&j| !same_bits(row(&base, j, width), row(&out, j, width)));
        if let Some(j) = moved {
            return Err(format!(
                "the graph mixes the states of a batch: state {j}'s output changed from {:?} to {:?} when only state {k} of a batch of {ROWS} changed; polebench needs each state's output to depend on that state alone",
                row(&base, j, width),
                row(&out, j, width)
            ));
        }
    }
    let fewer = run(&obs[..4 * FEWER], FEWER)?;
    for j in 0..ROWS {
        let alone = run(&obs[4 * j..4 * j + 4], 1)?;
        let calls = [
            (1, alone.as_slice()),
            (FEWER, if j < FEWER { &fewer[j * width..(j + 1) * width] } else { &[] }),
        ];
        for (n, got) in calls.into_iter().filter(|(_, got)| !got.is_empty()) {
            let want = row(&base, j, width);
            if !close(got, want) {
                return Err(format!(
                    "the graph mixes the states of a batch: state {j}'s output is {want:?} in a batch of {ROWS} and {got:?} in a batch of {n}; polebench needs each state's output to depend on that state alone"
                ));
            }
        }
    }
    Ok(())
}

/// [`ROWS`] ordinary observations, or (`shift` 1) other ones far from them.
fn observations(shift: f32) -> Vec<f32> {
    (0..4 * ROWS)
        .map(|i| {
            let t = i as f32;
            0.3 * (t * 0.77).sin() + shift * (2.0 + (t * 1.3).cos())
        })
        .collect()
}

fn row(values: &[f32], i: usize, width: usize) -> &[f32] {
    &values[i * width..(i + 1) * width]
}

fn same_bits(a: &[f32], b: &[f32]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// Within [`SIZE_TOLERANCE`], or the same bits (a NaN or an infinity equals itself here: a
/// non-finite output is reported elsewhere, with its state).
fn close(a: &[f32], b: &[f32]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| x.to_bits() == y.to_bits() || (x - y).abs() <= SIZE_TOLERANCE * (1.0 + y.abs()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A row-wise map passes; a batch mean, a reversal and a use of the batch size fail.
    #[test]
    fn row_wise_passes_and_every_kind_of_mixing_fails() {
        let rowwise = |obs: &[f32], n: usize| {
            Ok((0..n).flat_map(|i| [obs[4 * i] + obs[4 * i + 2], obs[4 * i + 3].tanh()]).collect())
        };
        assert_eq!(check(&rowwise, 2), Ok(()));
        let mean = |obs: &[f32], n: usize| {
            let m = (0..n).map(|i| obs[4 * i]).sum::<f32>() / n as f32;
            Ok((0..n).map(|i| obs[4 * i] - m).collect())
        };
        assert!(check(&mean, 1).unwrap_err().contains("when only state 0 of a batch of 8 changed"));
        let reversed = |obs: &[f32], n: usize| Ok((0..n).rev().map(|i| obs[4 * i]).collect());
        assert!(check(&reversed, 1).unwrap_err().contains("mixes the states"));
        let sized = |obs: &[f32], n: usize| Ok((0..n).map(|i| obs[4 * i] * n as f32).collect());
        assert!(check(&sized, 1).unwrap_err().contains("in a batch of 1"));
        let failing = |_: &[f32], _: usize| Err("no".to_string());
        assert_eq!(check(&failing, 1), Err("no".into()));
    }
}
