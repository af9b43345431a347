//! HTML building blocks for the report: escaping, the page shell with its inline style, the
//! "no data yet" notice, figure wrappers, and a generic renderer that turns any JSON value into
//! readable tables (an array of objects becomes one table, an object a key/value table with
//! its nested arrays and objects below it). The generic renderer is what lets a section show a
//! result file whose schema it does not know yet.

use serde_json::Value;
use std::fmt::Write;

/// Escape text for HTML content and attribute values.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// The notice a section shows when its file is missing: what to run to produce it.
pub fn no_data(command: &str) -> String {
    format!("<p class=\"nodata\">no data yet: run <code>{}</code></p>", esc(command))
}

/// A file exists but could not be read: say so in place, never fail the report.
pub fn unreadable(detail: &str) -> String {
    format!("<p class=\"figerror\">could not read: {}</p>", esc(detail))
}

/// Wrap a drawn figure (or its error) with a caption. `name` tags it for the browser test.
pub fn figure(name: &str, fig: Result<String, String>, caption: &str) -> String {
    match fig {
        Ok(svg) => format!(
            "<figure class=\"fig\" data-figure=\"{}\">{svg}<figcaption>{}</figcaption></figure>",
            esc(name),
            esc(caption)
        ),
        Err(e) => format!("<p class=\"figerror\" data-figure-error=\"{}\">{}</p>", esc(name), esc(&e)),
    }
}

/// A number as a person reads it: integers whole, others to six decimals (trailing zeros
/// dropped), very small or large ones in scientific notation.
pub fn num(x: f64) -> String {
    if !x.is_finite() {
        return x.to_string();
    }
    if x == x.trunc() && x.abs() < 1e15 {
        return format!("{}", x as i64);
    }
    let a = x.abs();
    if !(1e-3..1e6).contains(&a) {
        format!("{x:.3e}")
    } else {
        // Six decimals, trailing zeros dropped: gains like −30.594563 keep all their digits.
        let s = format!("{x:.6}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    }
}

/// A whole number of steps with thin-space thousands separators (62 064), as people read counts.
pub fn int(x: f64) -> String {
    if !x.is_finite() {
        return x.to_string();
    }
    let digits = format!("{}", x.round().abs() as u64);
    let mut out = String::new();
    for (i, ch) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i) % 3 == 0 {
            out.push('\u{2009}');
        }
        out.push(ch);
    }
    if x.round() < 0.0 {
        format!("−{out}")
    } else {
        out
    }
}

/// `x` to `sig` significant digits, plain notation between 1e-3 and 1e6, scientific outside.
pub fn sig(x: f64, sig: usize) -> String {
    if !x.is_finite() {
        return x.to_string();
    }
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if !(1e-3..1e6).contains(&a) {
        return format!("{x:.*e}", sig.saturating_sub(1));
    }
    let decimals = (sig as i32 - 1 - a.log10().floor() as i32).max(0) as usize;
    format!("{x:.decimals$}")
}

/// A table from column headings and rows of cells that are already HTML.
pub fn table(cols: &[&str], rows: &[Vec<String>]) -> String {
    let mut s = String::from("<table><thead><tr>");
    for c in cols {
        let _ = write!(s, "<th>{}</th>", esc(c));
    }
    s.push_str("</tr></thead><tbody>");
    for r in rows {
        s.push_str("<tr>");
        for c in r {
            let _ = write!(s, "<td>{c}</td>");
        }
        s.push_str("</tr>");
    }
    s.push_str("</tbody></table>");
    s
}

/// A key/value table from `(label, html)` pairs.
pub fn kv(rows: &[(&str, String)]) -> String {
    let mut s = String::from("<table class=\"kv\">");
    for (k, v) in rows {
        let _ = write!(s, "<tr><th>{}</th><td>{v}</td></tr>", esc(k));
    }
    s.push_str("</table>");
    s
}

/// One table cell: scalars printed, short arrays of numbers inline, anything else as compact JSON.
pub fn cell(v: &Value) -> String {
    match v {
        Value::Null => "—".into(),
        Value::Bool(true) => "<span class=\"pass\">yes</span>".into(),
        Value::Bool(false) => "<span class=\"fail\">no</span>".into(),
        Value::Number(n) => n.as_f64().map(num).unwrap_or_else(|| n.to_string()),
        Value::String(s) => esc(s),
        Value::Array(a) if a.len() <= 8 && a.iter().all(Value::is_number) => {
            format!("[{}]", a.iter().map(cell).collect::<Vec<_>>().join(", "))
        }
        other => {
            let mut s = other.to_string();
            if s.len() > 120 {
                let cut = (0..=117).rev().find(|&i| s.is_char_boundary(i)).unwrap_or(0);
                s.truncate(cut);
                s.push('…');
            }
            format!("<code>{}</code>", esc(&s))
        }
    }
}

/// Whether `v` is a non-empty array whose elements are all objects.
pub fn is_records(v: &Value) -> bool {
    matches!(v, Value::Array(a) if !a.is_empty() && a.iter().all(Value::is_object))
}

/// An array of objects as one table; columns are the union of keys in first-seen order.
pub fn records_table(rows: &[Value]) -> String {
    let mut cols: Vec<&str> = Vec::new();
    for r in rows {
        if let Value::Object(m) = r {
            for k in m.keys() {
                if !cols.contains(&k.as_str()) {
                    cols.push(k);
                }
            }
        }
    }
    let mut s = String::from("<table><thead><tr>");
    for c in &cols {
        let _ = write!(s, "<th>{}</th>", esc(c));
    }
    s.push_str("</tr></thead><tbody>");
    for r in rows {
        s.push_str("<tr>");
        for c in &cols {
            let _ = write!(s, "<td>{}</td>", r.get(*c).map(cell).unwrap_or_default());
        }
        s.push_str("</tr>");
    }
    s.push_str("</tbody></table>");
    s
}

/// Any JSON value as HTML tables, nested values under sub-headings (depth-limited).
pub fn value(v: &Value) -> String {
    value_at(v, 3)
}

fn value_at(v: &Value, depth: usize) -> String {
    match v {
        _ if is_records(v) => records_table(v.as_array().map(Vec::as_slice).unwrap_or_default()),
        Value::Object(m) => {
            let mut scalars = String::new();
            let mut nested = String::new();
            for (k, x) in m {
                let complex = is_records(x)
                    || (x.is_object() && depth > 0)
                    || matches!(x, Value::Array(a) if a.len() > 8);
                if complex && depth > 0 {
                    let _ = write!(nested, "<h4>{}</h4>{}", esc(k), value_at(x, depth - 1));
                } else {
                    let _ = write!(scalars, "<tr><th>{}</th><td>{}</td></tr>", esc(k), cell(x));
                }
            }
            let table = if scalars.is_empty() {
                String::new()
            } else {
                format!("<table class=\"kv\">{scalars}</table>")
            };
            format!("{table}{nested}")
        }
        Value::Array(a) => {
            let shown: Vec<String> = a.iter().take(20).map(cell).collect();
            let more = if a.len() > 20 { format!(" … {} more", a.len() - 20) } else { String::new() };
            format!("<p>[{}]{more}</p>", shown.join(", "))
        }
        other => format!("<p>{}</p>", cell(other)),
    }
}

/// The inline stylesheet: no fonts to fetch, system-generic families only.
pub const STYLE: &str = "body{font-family:sans-serif;max-width:1100px;margin:1.5em auto;padding:0 1em;color:#222;line-height:1.4}\
h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}h3{margin-top:1.4em}h4{margin:1em 0 .3em}\
nav a{margin-right:1em}table{border-collapse:collapse;margin:.5em 0;font-size:.9em}\
th,td{border:1px solid #ddd;padding:.2em .5em;text-align:left;vertical-align:top}thead th{background:#f3f3f3}\
table.kv th{background:#fafafa;font-weight:normal;color:#555}.pass{color:#070}.fail{color:#b00;font-weight:bold}.notrun{color:#777}.warn{color:#a60;font-weight:bold}\
.nodata{color:#777;font-style:italic}.figerror{color:#b00}figure{margin:1em 0}figcaption{font-size:.85em;color:#555;max-width:640px}\
.demos{display:flex;flex-wrap:wrap;gap:1em}.demos figure.fig{max-width:500px}code{background:#f5f5f5;padding:0 .2em}";

/// The whole document.
pub fn page(title: &str, intro: &str, sections: &[(String, String, String)]) -> String {
    let mut s = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{t}</title><style>{STYLE}</style></head><body><h1>{t}</h1>{intro}<nav>",
        t = esc(title)
    );
    for (id, heading, _) in sections {
        let _ = write!(s, "<a href=\"#{}\">{}</a>", esc(id), esc(heading));
    }
    s.push_str("</nav>");
    for (id, heading, body) in sections {
        let _ = write!(s, "<section id=\"{}\"><h2>{}</h2>{body}</section>", esc(id), esc(heading));
    }
    s.push_str("</body></html>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn records_become_one_table_with_the_union_of_columns() {
        let t = value(&json!([{"a": 1, "b": 0.5}, {"a": 2, "c": null}]));
        assert_eq!(t.matches("<tr>").count(), 3);
        assert!(t.contains("<th>c</th>") && t.contains("<td>—</td>") && t.contains("<td>0.5</td>"));
    }

    #[test]
    fn objects_show_scalars_then_nested_tables_and_text_is_escaped() {
        let t = value(
            &json!({"K": [-0.910126, -2.132488], "rho": 0.983919, "note": "<b>", "q_sweep": [{"q": 1}]}),
        );
        assert!(t.contains("[-0.910126, -2.132488]") && t.contains("0.983919"));
        assert!(t.contains("&lt;b&gt;") && !t.contains("<b>"));
        assert!(t.contains("<h4>q_sweep</h4><table>"));
    }

    #[test]
    fn numbers_read_naturally() {
        assert_eq!(num(62144.0), "62144");
        assert_eq!(num(0.983919), "0.983919");
        assert_eq!(num(2.6e-15), "2.600e-15");
        assert_eq!(num(1.5), "1.5");
        assert_eq!(int(62064.0), "62\u{2009}064");
        assert_eq!(int(150001.0), "150\u{2009}001");
        assert_eq!(int(475.0), "475");
        assert_eq!(sig(2.169320341729921, 4), "2.169");
        assert_eq!(sig(0.983919, 3), "0.984");
        assert_eq!(sig(3.08e-12, 3), "3.08e-12");
    }
}
