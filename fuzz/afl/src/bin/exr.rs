fn main() {
    let scratch = camsim_afl::scratch_file("exr");
    afl::fuzz!(|data: &[u8]| camsim_afl::exr(data, &scratch));
}
