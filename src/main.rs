use clap::Parser;

fn main() {
    let cli = aniso::cli::Cli::parse();
    if let Err(e) = aniso::cli::main_with(cli) {
        eprintln!("error: {e:#}");
        std::process::exit(2);
    }
}
