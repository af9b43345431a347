//! `polebench act --policy F.onnx|F.safetensors --states FILE.json|- [--json]`: what a policy
//! file does on given states — its raw outputs and the action polebench takes from them, all
//! states in one batched call. The states file is a JSON array of `[x, ẋ, θ, θ̇]` arrays, or an
//! object with such an array under `"states"` (the layout of the ONNX fixtures' expected files).

use super::{CliError, CliResult};
use polebench::cartpole::State;
use polebench::control::Action;
use polebench::policy::Readout;
use std::io::Read;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// The policy: an ONNX graph (.onnx) or a polebench checkpoint (.safetensors).
    #[arg(long)]
    policy: PathBuf,
    /// JSON file of states ([[x, x_dot, theta, theta_dot], …] or {"states": […]}); - reads stdin.
    #[arg(long)]
    states: PathBuf,
    /// Print {"policy","describe","readout","outputs":[[…]…],"actions":[…]} (a force policy
    /// gives "forces" in newtons instead of "actions").
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> CliResult {
    let states = read_states(&args.states)?;
    let policy = polebench::policy::load(&args.policy)?;
    let out = policy.outputs(&states)?;
    let actions: Vec<Action> = (0..states.len()).map(|i| policy.readout().action(out.row(i))).collect();
    if args.json {
        let rows: Vec<&[f32]> = (0..states.len()).map(|i| out.row(i)).collect();
        let mut v = serde_json::json!({
            "policy": policy.path(),
            "describe": policy.describe(),
            "readout": policy.readout().as_str(),
            "outputs": rows,
        });
        let key = match policy.readout() {
            Readout::Action(_) => "forces",
            _ => "actions",
        };
        let values: Vec<serde_json::Value> = actions
            .iter()
            .map(|a| match a {
                Action::Discrete(d) => (*d).into(),
                Action::Force(f) => (*f).into(),
            })
            .collect();
        v[key] = values.into();
        println!("{v}");
        return Ok(());
    }
    println!("{}\n", policy.describe());
    println!("| # | x | ẋ | θ | θ̇ | outputs | action |");
    println!("|---|---|---|---|---|---|---|");
    for (i, (s, a)) in states.iter().zip(&actions).enumerate() {
        let outputs: Vec<String> = out.row(i).iter().map(|v| format!("{v}")).collect();
        let action = match a {
            Action::Discrete(d) => d.to_string(),
            Action::Force(f) => format!("{f} N"),
        };
        println!("| {i} | {} | {} | {} | {} | {} | {action} |", s[0], s[1], s[2], s[3], outputs.join(", "));
    }
    Ok(())
}

/// Parse the states file (or stdin for `-`): every state four finite numbers.
fn read_states(path: &std::path::Path) -> Result<Vec<State>, CliError> {
    let name = path.display().to_string();
    let bytes = if name == "-" {
        let mut b = Vec::new();
        std::io::stdin().read_to_end(&mut b).map_err(|e| CliError::Failed(format!("stdin: {e}")))?;
        b
    } else {
        std::fs::read(path).map_err(|e| CliError::Failed(format!("{name}: {e}")))?
    };
    let usage = |detail: String| CliError::Usage(format!("--states {name}: {detail}"));
    let value: serde_json::Value =
        serde_json::from_slice(&bytes).map_err(|e| usage(format!("not JSON ({e})")))?;
    let list = match &value {
        serde_json::Value::Array(a) => a,
        serde_json::Value::Object(o) => match o.get("states") {
            Some(serde_json::Value::Array(a)) => a,
            _ => return Err(usage("a JSON object must hold the states as an array under \"states\"".into())),
        },
        _ => return Err(usage("expected a JSON array of [x, x_dot, theta, theta_dot] arrays".into())),
    };
    list.iter()
        .enumerate()
        .map(|(i, item)| {
            let bad = || usage(format!("state {i} is {item}, expected four finite numbers"));
            let parts = item.as_array().filter(|a| a.len() == 4).ok_or_else(bad)?;
            let mut s = [0.0; 4];
            for (slot, p) in s.iter_mut().zip(parts) {
                *slot = p.as_f64().filter(|v| v.is_finite()).ok_or_else(bad)?;
            }
            polebench::cartpole::text::check_state(&format!("--states {name}: state {i}"), &s)?;
            Ok(s)
        })
        .collect()
}
