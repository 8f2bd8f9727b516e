fn main() {
    std::process::exit(camsim_cli::cli::main());
}
