//! `cargo run -p sortie-dsl --example fmt -- FILE`: print the canonical form of FILE (or its
//! syntax errors). A stand-in for `sortie fmt` while developing the grammar.
fn main() {
    let path = std::env::args().nth(1).expect("usage: fmt FILE");
    let src = std::fs::read_to_string(&path).expect("readable file");
    match sortie_dsl::format_source(&src) {
        Ok(out) => print!("{out}"),
        Err(e) => {
            eprintln!("{path}: {e}");
            for err in sortie_dsl::parse(&src).errors {
                eprintln!("  {:?}", err);
            }
            std::process::exit(2);
        }
    }
}
