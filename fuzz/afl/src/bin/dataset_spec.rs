fn main() {
    // Specs name scene files relative to their own folder: resolve them against the stored ones.
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/datasets");
    afl::fuzz!(|data: &[u8]| camsim_afl::dataset_spec(data, &dir));
}
