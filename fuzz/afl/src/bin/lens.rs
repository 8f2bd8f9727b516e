fn main() {
    afl::fuzz!(|data: &[u8]| camsim_afl::lens(data));
}
