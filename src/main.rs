//! The `paratol` binary: parse arguments, call the library, print, map the
//! outcome to an exit code (0 success, 1 a check failed, 2 bad input or usage, 130 / 143
//! interrupted by SIGINT / SIGTERM).

mod cli;

use clap::Parser;

fn main() {
    let parsed = match cli::Cli::try_parse() {
        Ok(p) => p,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            std::process::exit(code);
        }
    };
    match cli::run(parsed) {
        Ok(true) => {}
        Ok(false) => std::process::exit(1),
        Err(e) => {
            eprintln!("error: {e}");
            if let Some(i) = e.downcast_ref::<cli::interrupt::Interrupted>() {
                std::process::exit(i.exit_code());
            }
            for cause in e.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            std::process::exit(2);
        }
    }
}
