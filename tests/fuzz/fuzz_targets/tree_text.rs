#![no_main]
//! `cargo fuzz run tree_text`: see ../src/lib.rs.

use libfuzzer_sys::fuzz_target;
use rosie_executive::Registry;

fuzz_target!(|data: &[u8]| {
    let text = rosie_fuzz::text(data);
    rosie_fuzz::on_test_stack(move || {
        let registry = Registry::with_builtins();
        rosie_fuzz::tree(&registry, &text, &[]);
    });
});
