//! `loadshare`: the command-line tool.
//!
//! ```text
//! loadshare                          inspect the embedded default robot (UR5-class arm)
//! loadshare inspect [--urdf PATH] [--json]
//! loadshare dynamics --urdf PATH --frame NAME --states FILE [--gravity x,y,z] [--lock J1,J2]
//! loadshare bench --urdf PATH --frame NAME [--json] [--n 1000] [--reps 51]
//! loadshare solve FILE [--method exact|clarabel-reduced|clarabel-full|pseudo-inverse]
//! ```
//! Every command that prints JSON prints exactly one JSON document on stdout; errors go to
//! stderr with a non-zero exit status (2 for bad input, 1 for anything else).

mod cli;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let mut last = e.to_string();
            eprintln!("error: {last}");
            let mut source = std::error::Error::source(&e);
            while let Some(s) = source {
                // Some errors already spell out their cause: print each message once.
                let text = s.to_string();
                if !last.contains(&text) {
                    eprintln!("  caused by: {text}");
                }
                last = text;
                source = s.source();
            }
            ExitCode::from(e.exit_code())
        }
    }
}
