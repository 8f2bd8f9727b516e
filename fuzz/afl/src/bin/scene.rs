fn main() {
    afl::fuzz!(|data: &[u8]| camsim_afl::scene(data));
}
