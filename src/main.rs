//! The `paratol` binary: parse arguments, call the library, print, map the
//! outcome to an exit code (0 success, 1 a check failed, 2 bad input or usage, 130 / 143
//! interrupted by SIGINT / SIGTERM).

mod cli;

use clap::Parser;

fn main() {
    cli::interrupt::ignore_file_size_signal();
    let parsed = match cli::Cli::try_parse() {
        Ok(p) => p,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            std::process::exit(code);
        }
    };
    let code = match cli::run(parsed) {
        Ok(true) => 0,
        Ok(false) => 1,
        Err(e) => {
            eprintln!("error: {e}");
            match e.downcast_ref::<cli::interrupt::Interrupted>() {
                Some(i) => i.exit_code(),
                None => {
                    for cause in e.chain().skip(1) {
                        eprintln!("  caused by: {cause}");
                    }
                    2
                }
            }
        }
    };
    // Every write to the standard output checked: a write error is exit 2.
    std::process::exit(cli::output::finish(code));
}
