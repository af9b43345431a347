//! The `polebench` command line: argument parsing and printing only; all work is in the library.

mod cli;

use clap::Parser;

fn main() {
    let args = match cli::Cli::try_parse() {
        Ok(a) => a,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion)
                || e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            {
                e.exit();
            }
            eprintln!("error: {} (see --help)", one_line(&e.to_string()));
            std::process::exit(2);
        }
    };
    if let Err(e) = cli::run(args) {
        eprintln!("error: {e}");
        std::process::exit(e.exit_code());
    }
}

/// A clap usage error as one line, like every other error. Clap's own text spans several: its
/// first paragraph says what is wrong and may continue on indented lines (the arguments that
/// were not provided, one per line), so that paragraph is joined; tips and usage are dropped.
fn one_line(text: &str) -> String {
    let mut para = text.lines().take_while(|l| !l.trim().is_empty()).map(str::trim);
    let first = para.next().unwrap_or("").trim_start_matches("error: ");
    let rest: Vec<&str> = para.collect();
    match (first.is_empty(), rest.is_empty()) {
        (true, _) => "bad arguments".into(),
        (false, true) => first.into(),
        (false, false) => format!("{first} {}", rest.join(", ")),
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn missing_arguments_are_named_on_one_line() {
        let text = "error: the following required arguments were not provided:\n  --controller <CONTROLLER>\n  --out <OUT>\n\nUsage: polebench render --controller <CONTROLLER> --out <OUT>\n\nFor more information, try '--help'.\n";
        assert_eq!(
            super::one_line(text),
            "the following required arguments were not provided: --controller <CONTROLLER>, --out <OUT>"
        );
        let text = "error: unexpected argument '--bogus' found\n\n  tip: to pass '--bogus' as a value, use '-- --bogus'\n";
        assert_eq!(super::one_line(text), "unexpected argument '--bogus' found");
    }
}
