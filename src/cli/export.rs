//! `polebench export --ckpt F.safetensors -o F.onnx [--force] [--json]`: a checkpoint's greedy
//! actor as an ONNX file any runtime can run (`polebench::policy::onnx::export`), checked by
//! importing the bytes back before anything is written, then written atomically.

use super::{CliError, CliResult};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// The polebench checkpoint (.safetensors) to export.
    #[arg(long)]
    ckpt: PathBuf,
    /// The ONNX file to write (must end in .onnx).
    #[arg(short = 'o', long = "out")]
    out: PathBuf,
    /// Overwrite an existing, different file at --out.
    #[arg(long)]
    force: bool,
    /// Print {"onnx","bytes","readout","check":{"states","max_abs_diff","action_mismatches",…}}.
    #[arg(long)]
    json: bool,
}

#[cfg(not(feature = "onnx"))]
pub fn run(_args: Args) -> CliResult {
    Err(CliError::Usage(
        "export: this polebench was built without the `onnx` feature (rebuild with default features)".into(),
    ))
}

#[cfg(feature = "onnx")]
pub fn run(args: Args) -> CliResult {
    use polebench::policy::onnx::export;
    if !args.out.extension().is_some_and(|e| e.eq_ignore_ascii_case("onnx")) {
        return Err(CliError::Usage(format!("-o {}: the file name must end in .onnx", args.out.display())));
    }
    let policy = polebench::ppo::load_checkpoint(&args.ckpt)?;
    let exported = export::export(&policy, &args.ckpt)?;
    let unchanged = match std::fs::read(&args.out) {
        Ok(existing) if existing == exported.bytes => true,
        Ok(_) if !args.force => {
            return Err(CliError::Usage(format!(
                "{} already exists and differs; pass --force to overwrite it",
                args.out.display()
            )))
        }
        _ => false,
    };
    if !unchanged {
        polebench::io::write_atomic(&args.out, &exported.bytes)?;
    }
    let c = exported.check;
    if args.json {
        let v = serde_json::json!({
            "onnx": args.out,
            "checkpoint": args.ckpt,
            "bytes": exported.bytes.len(),
            "unchanged": unchanged,
            "readout": exported.readout.as_str(),
            "check": c,
        });
        println!("{v}");
        return Ok(());
    }
    let verb = if unchanged { "unchanged (identical bytes)" } else { "wrote" };
    println!(
        "{verb} {} ({} bytes): {}",
        args.out.display(),
        exported.bytes.len(),
        exported.readout.describe()
    );
    println!(
        "  checked before writing: tract on the exported graph against the checkpoint's own forward on {} probe states: max |Δ output| = {:.3e}, {} action mismatches{}",
        c.states,
        c.max_abs_diff,
        c.action_mismatches,
        if c.max_force_diff > 0.0 { format!(", max |Δ force| = {:.3e} N", c.max_force_diff) } else { String::new() }
    );
    Ok(())
}
