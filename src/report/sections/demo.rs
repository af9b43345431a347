//! The demo: the rendered episodes in `runs/demo/*.svg` (written by `polebench reproduce`'s
//! demo stage, see [`crate::report::demo`], or by hand with `polebench render -o …svg`) inline,
//! side by side, LQR first, then the worst and best PPO seed, then anything else; and the
//! per-seed critical θ̇₀ the seeds were chosen by (`demo/picks.json`). Only documents that are
//! SVG are inlined; anything else is named and skipped.

use super::html;
use crate::report::sources::DEMO;
use serde_json::Value;

const ORDER: [&str; 3] = ["lqr", "ppo_worst", "ppo_best"];

fn picks_table(p: &Value) -> String {
    let (worst, best) = (p.get("worst").and_then(Value::as_u64), p.get("best").and_then(Value::as_u64));
    let rows: Vec<Vec<String>> = p
        .get("seeds")
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
        .map(|r| {
            let seed = r.get("seed").and_then(Value::as_u64);
            let role = if seed == worst {
                "worst"
            } else if seed == best {
                "best"
            } else {
                ""
            };
            vec![
                seed.map(|s| s.to_string()).unwrap_or_default(),
                r.get("critical_theta_dot")
                    .and_then(Value::as_f64)
                    .map(|x| html::sig(x, 6))
                    .unwrap_or_default(),
                role.into(),
            ]
        })
        .collect();
    format!(
        "<p>PPO seeds chosen by critical θ̇₀ (from {}). All three start at the exact origin with θ̇₀ = {} rad/s on \
         CartPole-v1's plant.</p>{}",
        p.get("source").and_then(Value::as_str).map(html::esc).unwrap_or_default(),
        p.get("theta_dot0").and_then(Value::as_f64).map(html::num).unwrap_or_default(),
        html::table(&["seed", "critical θ̇₀ (rad/s)", ""], &rows)
    )
}

pub fn render(doc: Option<Value>, picks: Option<Value>) -> String {
    let Some(Value::Object(files)) = doc else { return html::no_data(DEMO.command) };
    let mut names: Vec<&String> = files.keys().collect();
    names.sort_by_key(|n| (ORDER.iter().position(|o| o == n).unwrap_or(ORDER.len()), n.to_string()));
    let mut s = String::from("<div class=\"demos\">");
    for name in names {
        let text = files[name].as_str().unwrap_or_default().trim();
        if text.starts_with("<svg") && text.ends_with("</svg>") {
            // `render` puts the outcome line in the SVG's <title>; repeat it as the caption.
            let outcome = text
                .split_once("<title>")
                .and_then(|(_, rest)| rest.split_once("</title>"))
                .map(|(t, _)| t.to_string())
                .unwrap_or_default();
            s += &format!(
                "<figure class=\"fig demo\" data-figure=\"demo-{n}\">{text}<figcaption><b>{n}</b> {outcome}</figcaption></figure>",
                n = html::esc(name)
            );
        } else {
            s += &html::unreadable(&format!("demo/{name}.svg is not an SVG document"));
        }
    }
    s.push_str("</div>");
    if let Some(p) = picks {
        s += &picks_table(&p);
    }
    s
}
