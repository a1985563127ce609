//! `loadshare`: the command-line tool.
//!
//! ```text
//! loadshare                          run the embedded default scenario, as `loadshare run` does
//! loadshare run [SCENARIO] [--out DIR] [--json] [--method M] [--max-ticks N]
//! loadshare inspect [--urdf PATH] [--json]
//! loadshare dynamics --urdf PATH --frame NAME --states FILE [--gravity x,y,z] [--lock J1,J2]
//! loadshare bench --urdf PATH --frame NAME [--json] [--n 1000] [--reps 51]
//! loadshare solve FILE [--method exact|clarabel-reduced|clarabel-full|pseudo-inverse]
//! ```
//! `loadshare run --help` says what each summary figure means (`loadshare::summary::FIGURES`).
//! Every command that prints JSON prints exactly one JSON document on stdout; errors go to
//! stderr as one `error:` line, then one `caused by:` line per cause in the error's `source()`
//! chain, with exit status 2 for input that cannot be used, 1 for a valid input without an
//! answer (an infeasible problem, whose document is still printed; a stopped run, whose summary
//! is still printed; a back-end's numerical failure) and 0 otherwise (README, "Limits and
//! hostile input").

mod cli;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // Each error says what went wrong, its `source()` why: each message once.
            eprintln!("error: {}", one_line(&e.to_string()));
            let mut source = std::error::Error::source(&e);
            while let Some(s) = source {
                eprintln!("  caused by: {}", one_line(&s.to_string()));
                source = s.source();
            }
            ExitCode::from(e.exit_code())
        }
    }
}

/// Longest message printed, in characters (messages quote names and attribute values from the
/// input, which may be megabytes long).
const MAX_MESSAGE_CHARS: usize = 2000;

/// `message` on one line: control characters (a newline in a quoted name or value) escaped,
/// then cut at [`MAX_MESSAGE_CHARS`] printed characters (the cap counts the escapes: 3,000 NULs
/// print as 2,000 characters, not 18,000).
fn one_line(message: &str) -> String {
    let mut out = String::new();
    let mut printed = 0;
    for c in message.chars() {
        let escaped: Vec<char> = if c.is_control() {
            c.escape_default().collect()
        } else {
            vec![c]
        };
        if printed + escaped.len() > MAX_MESSAGE_CHARS {
            out.push_str(" …");
            break;
        }
        printed += escaped.len();
        out.extend(escaped);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cap_counts_escaped_characters() {
        let nuls = "\0".repeat(3000);
        let line = one_line(&nuls);
        assert!(
            line.chars().count() <= MAX_MESSAGE_CHARS + 2,
            "{}",
            line.len()
        );
        assert!(!line.contains('\0') && line.ends_with(" …"));
        assert_eq!(one_line("a\nb"), "a\\nb");
    }
}
