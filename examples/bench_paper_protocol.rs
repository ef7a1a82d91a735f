//! Times the 25-trial protocol (with the pool) on the paper's two seed-2 networks, as the `spikes`
//! stage runs it: `cargo run --release --example bench_paper_protocol [-- REPEATS]`.
use std::time::Instant;

use aniso::config::{self, Generator, Net};
use aniso::network::generate;
use aniso::sim::setup::simulate_protocol;

fn main() -> anyhow::Result<()> {
    let repeats: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(5);
    let cfg = config::load(std::path::Path::new("pipeline.toml"))?.config;
    for net in Net::ALL {
        let network = generate(
            net,
            Generator::Pelenet,
            &cfg.network,
            cfg.seeds.network(net),
        )?;
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()?;
            let mut times = Vec::new();
            let mut out = None;
            for _ in 0..repeats {
                let t = Instant::now();
                out = Some(pool.install(|| simulate_protocol(&cfg, net, &network))?);
                times.push(t.elapsed().as_secs_f64());
            }
            times.sort_by(f64::total_cmp);
            let out = out.expect("at least one repeat");
            let med = times[times.len() / 2];
            println!(
                "{:<11} {threads} thread(s): median {med:.3} s (min {:.3}) for {} steps: {:.0} steps/s, {:.3e} synaptic events/s, {} E spikes",
                net.as_str(),
                times[0],
                out.simulated_steps,
                out.simulated_steps as f64 / med,
                out.synaptic_events as f64 / med,
                out.exc_spikes.len()
            );
        }
    }
    Ok(())
}
