//! `pile perceive` without the binary: prints the spatial units of a recorded observation
//! and writes an overlay.
//!
//! `cargo run --release --example perceive -- FILE [overlay.png] [--json]`

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let input = args
        .first()
        .ok_or("usage: perceive FILE [overlay.png] [--json]")?;
    let json = args.iter().any(|a| a == "--json");
    let out = args.iter().skip(1).find(|a| a.ends_with(".png"));
    let text = pile::perception::cli::perceive(input.as_ref(), json, out.map(|s| s.as_ref()))?;
    println!("{text}");
    Ok(())
}
