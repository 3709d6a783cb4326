//! Renders a scene's settled pile: `cargo run --example render -- SCENE [SEED] [OUT_DIR]`.

use std::path::PathBuf;

fn main() {
    let mut args = std::env::args().skip(1);
    let scene = PathBuf::from(args.next().unwrap_or_else(|| "scenes/demo.toml".into()));
    let seed = args
        .next()
        .map(|s| s.parse().expect("SEED must be an integer"));
    let out = PathBuf::from(args.next().unwrap_or_else(|| "target/render".into()));
    match pile::robot::sim::render_command(&scene, seed, &out) {
        Ok(report) => print!("{report}"),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
