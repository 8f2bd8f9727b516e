fn main() {
    std::process::exit(camsim::cli::main());
}
