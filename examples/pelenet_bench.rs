//! Times the generators (and optionally the spectral radius) in release:
//! `cargo run --release --example pelenet_bench [-- --spectral [threads]]`.
use std::time::Instant;

use aniso::network::pelenet::{
    generate_anisotropic, generate_random, PelenetAnisoParams, PelenetRandomParams,
};
use aniso::network::spectral::{spectral_radius, spectral_radius_with};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let t = Instant::now();
    let aniso = generate_anisotropic(&PelenetAnisoParams::paper())?;
    println!(
        "generate_anisotropic: {:.3} s, {} edges",
        t.elapsed().as_secs_f64(),
        aniso.n_edges()
    );
    let t = Instant::now();
    let random = generate_random(&PelenetRandomParams::paper())?;
    println!(
        "generate_random: {:.3} s, {} edges",
        t.elapsed().as_secs_f64(),
        random.n_edges()
    );
    if args.iter().any(|a| a == "--dump") {
        use std::io::Write;
        for (net, path) in [
            (&aniso, "/tmp/pyref/aniso_edges_rs.txt"),
            (&random, "/tmp/pyref/random_edges_rs.txt"),
        ] {
            let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
            for e in net.edges() {
                writeln!(f, "{} {} {}", e.source, e.target, e.weight_mantissa)?;
            }
        }
    }
    if let Some(pos) = args.iter().position(|a| a == "--spectral") {
        let threads: Option<usize> = args.get(pos + 1).and_then(|s| s.parse().ok());
        for (name, net) in [("aniso", &aniso), ("random", &random)] {
            let t = Instant::now();
            let r = match threads {
                Some(k) => spectral_radius_with(net, faer::Par::rayon(k))?,
                None => spectral_radius(net)?,
            };
            println!(
                "spectral_radius({name}) = {r:.16} in {:.1} s (threads {:?})",
                t.elapsed().as_secs_f64(),
                threads.unwrap_or(1)
            );
        }
    }
    Ok(())
}
