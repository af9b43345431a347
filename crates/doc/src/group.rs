//! Rows of a table that differ only by one number — a seed, an index — shown as one row: the
//! first place of the number lists the numbers as ranges ("PPO seeds 0–15"), and its later
//! places show `<k>` ("`seed<k>.safetensors`"); numbers that are the same in every row stay.
//! Rows are grouped only when they are neighbours, every cell is the same once its numbers are
//! set aside, and the numbers that differ are one and the same number, in the same places, in
//! each row.

use crate::{Cell, Table};

/// A cell's text split into its text between numbers and its numbers (maximal digit runs).
fn pieces(text: &str) -> (Vec<&str>, Vec<&str>) {
    let (mut words, mut numbers) = (Vec::new(), Vec::new());
    let mut rest = text;
    while let Some(start) = rest.find(|c: char| c.is_ascii_digit()) {
        let len = rest[start..].find(|c: char| !c.is_ascii_digit()).unwrap_or(rest.len() - start);
        words.push(&rest[..start]);
        numbers.push(&rest[start..start + len]);
        rest = &rest[start + len..];
    }
    words.push(rest);
    (words, numbers)
}

/// Where the number that tells two rows apart sits: `(cell, number within the cell)`.
type Places = Vec<(usize, usize)>;

/// How row `b` differs from row `a` if only by one number: `Some((a's, b's, places))` when the
/// rows are equal but for numbers and every number that differs is `a's` in `a` and `b's` in `b`.
fn one_number_apart(a: &[Cell], b: &[Cell]) -> Option<(u64, u64, Places)> {
    if a.len() != b.len() {
        return None;
    }
    let (mut apart, mut places) = (None, Vec::new());
    for (ci, (x, y)) in a.iter().zip(b).enumerate() {
        if x.tone != y.tone || x.title != y.title {
            return None;
        }
        let ((xw, xn), (yw, yn)) = (pieces(&x.text), pieces(&y.text));
        if xw != yw {
            return None;
        }
        for (ni, (p, q)) in xn.iter().zip(&yn).enumerate().filter(|(_, (p, q))| p != q) {
            let pair = (p.parse().ok()?, q.parse().ok()?);
            if *apart.get_or_insert(pair) != pair {
                return None;
            }
            places.push((ci, ni));
        }
    }
    apart.map(|(p, q)| (p, q, places))
}

/// `numbers` (ascending) as ranges: "0–15", "0–3, 5, 7–9".
pub fn ranges(numbers: &[u64]) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    while i < numbers.len() {
        let mut j = i;
        while j + 1 < numbers.len() && numbers[j + 1] == numbers[j] + 1 {
            j += 1;
        }
        out.push(match j - i {
            0 => numbers[i].to_string(),
            1 => format!("{}, {}", numbers[i], numbers[j]),
            _ => format!("{}–{}", numbers[i], numbers[j]),
        });
        i = j + 1;
    }
    out.join(", ")
}

/// The group's row: `first`'s cells with the number at `places` listed as `numbers` in the first
/// place ("seed" before it becomes "seeds") and shown as `<k>` in the others.
fn merged(first: &[Cell], places: &[(usize, usize)], numbers: &[u64]) -> Vec<Cell> {
    first
        .iter()
        .enumerate()
        .map(|(ci, c)| {
            let (words, nums) = pieces(&c.text);
            let mut text = String::from(words[0]);
            for (ni, (n, w)) in nums.iter().zip(&words[1..]).enumerate() {
                match places.iter().position(|&p| p == (ci, ni)) {
                    Some(0) => {
                        if text.ends_with("seed ") {
                            text.insert(text.len() - 1, 's');
                        }
                        text.push_str(&ranges(numbers));
                    }
                    Some(_) => text.push_str("<k>"),
                    None => text.push_str(n),
                }
                text.push_str(w);
            }
            Cell { text, ..c.clone() }
        })
        .collect()
}

/// `t` with each run of neighbouring rows that differ only by one number, always in the same
/// places, shown as one row.
pub fn group_rows(t: &Table) -> Table {
    let mut rows = Vec::new();
    let mut i = 0;
    while i < t.rows.len() {
        let (mut numbers, mut places): (Vec<u64>, Places) = (Vec::new(), Vec::new());
        let mut j = i;
        while let Some((a, b, at)) = t.rows.get(j + 1).and_then(|next| one_number_apart(&t.rows[i], next)) {
            if numbers.is_empty() {
                (numbers, places) = (vec![a], at.clone());
            }
            if numbers[0] != a || places != at || numbers.contains(&b) {
                break;
            }
            numbers.push(b);
            j += 1;
        }
        if numbers.len() > 1 {
            numbers.sort_unstable();
            rows.push(merged(&t.rows[i], &places, &numbers));
        } else {
            rows.push(t.rows[i].clone());
        }
        i = j + 1;
    }
    Table { head: t.head.clone(), rows }
}

/// `items` joined by commas, neighbours that differ only by one number as one ("PPO seeds 0–15").
pub fn list(items: &[&str]) -> String {
    let mut t = Table::new(["item"]);
    for i in items {
        t.row([i.to_string()]);
    }
    group_rows(&t).rows.into_iter().map(|r| r[0].text.clone()).collect::<Vec<_>>().join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(rows: &[[&str; 3]]) -> Table {
        let mut t = Table::new(["policy", "file", "format"]);
        for r in rows {
            t.row(r.iter().map(|s| s.to_string()));
        }
        t
    }

    #[test]
    fn rows_apart_only_by_a_seed_become_one_row_with_the_seeds_as_ranges() {
        let mut rows: Vec<[String; 3]> = (0..16)
            .map(|k| {
                [format!("PPO seed {k}"), format!("`runs/seed{k}.safetensors`"), "safetensors v2".into()]
            })
            .collect();
        rows.push(["LQR".into(), "—".into(), "built in".into()]);
        let rows: Vec<[&str; 3]> =
            rows.iter().map(|r| [r[0].as_str(), r[1].as_str(), r[2].as_str()]).collect();
        let g = group_rows(&table(&rows));
        assert_eq!(g.rows.len(), 2);
        let texts: Vec<&str> = g.rows[0].iter().map(|c| c.text.as_str()).collect();
        // The format's own number (v2) is the same in every row, so it stays.
        assert_eq!(texts, ["PPO seeds 0–15", "`runs/seed<k>.safetensors`", "safetensors v2"]);
        assert_eq!(g.rows[1][0].text, "LQR");
    }

    #[test]
    fn rows_apart_by_two_numbers_or_by_words_stay_apart() {
        let g = group_rows(&table(&[
            ["seed 1", "60000", "x"],
            ["seed 2", "61000", "x"],
            ["seed 3", "61000", "y"],
        ]));
        assert_eq!(g.rows.len(), 3);
        let g = group_rows(&table(&[
            ["seed 1", "a", "x"],
            ["seed 3", "a", "x"],
            ["seed 4", "a", "x"],
            ["seed 9", "b", "x"],
        ]));
        assert_eq!(g.rows.len(), 2);
        assert_eq!(g.rows[0][0].text, "seeds 1, 3, 4");
    }

    #[test]
    fn a_number_equal_to_the_seed_elsewhere_in_the_row_stays() {
        // Seeds in the order a file listing gives them (0, 1, 10, 2), each row holding a fixed 2
        // and a fixed 0: only the seed's own places change.
        let rows: Vec<[String; 3]> = [0, 1, 10, 2]
            .iter()
            .map(|k| [format!("PPO seed {k}"), format!("seed{k}.safetensors"), "[batch, 2], tie to 0".into()])
            .collect();
        let rows: Vec<[&str; 3]> =
            rows.iter().map(|r| [r[0].as_str(), r[1].as_str(), r[2].as_str()]).collect();
        let g = group_rows(&table(&rows));
        let texts: Vec<&str> = g.rows[0].iter().map(|c| c.text.as_str()).collect();
        assert_eq!(texts, ["PPO seeds 0–2, 10", "seed<k>.safetensors", "[batch, 2], tie to 0"]);
    }

    #[test]
    fn a_list_of_members_names_its_seeds_once() {
        let names: Vec<String> = (0..16).map(|k| format!("push_a1 seed {k}")).collect();
        let names: Vec<&str> = names.iter().map(String::as_str).chain(["LQR"]).collect();
        assert_eq!(list(&names), "push_a1 seeds 0–15, LQR");
        assert_eq!(list(&["sb3_ppo_seed0", "sb3_ppo_seed1", "sb3_ppo_seed2"]), "sb3_ppo_seed0–2");
    }

    #[test]
    fn ranges_join_runs_and_list_the_rest() {
        assert_eq!(ranges(&[0, 1, 2, 3, 5, 7, 8, 9]), "0–3, 5, 7–9");
        assert_eq!(ranges(&[4]), "4");
        assert_eq!(ranges(&[1, 2]), "1, 2");
    }
}
