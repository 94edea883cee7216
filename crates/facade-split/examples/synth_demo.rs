//! Writes a generated facade and its ground truth:
//! `cargo run --release -p facade-split --example synth_demo -- OUT.png [SEED] [brick]`.

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let out = args
        .first()
        .ok_or("usage: synth_demo OUT.png [SEED] [brick]")?;
    let seed = args.get(1).map_or(Ok(1), |s| s.parse())?;
    let brick = args.iter().any(|a| a == "brick");
    let spec = facade_split::synth::SynthSpec {
        seed,
        brick,
        width_px: 800,
        height_px: 640,
        ..Default::default()
    };
    let f = facade_split::synth::generate(&spec);
    f.rgb.save(out)?;
    eprintln!("truth x {:?}\ntruth y {:?}", f.truth_x, f.truth_y);
    Ok(())
}
