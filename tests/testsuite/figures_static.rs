//! `aniso run figures_static` with the default config: Figures 1, 2 and 4 exist as PNG (of the
//! documented size, not blank) and SVG, the stream table agrees with the stream's mean rate, and
//! the emitted number is snapshotted.

use crate::common::*;

use std::collections::HashSet;

use aniso::numbers::Numbers;
use aniso::stages::figures_static::figure_sizes;

/// Width, height and the RGB(A) pixels of a PNG, as 8-bit RGB triples.
fn decode_png(path: &std::path::Path) -> (u32, u32, Vec<[u8; 3]>) {
    let decoder = png::Decoder::new(
        std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())),
    );
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.bit_depth, png::BitDepth::Eight, "{}", path.display());
    let channels = match info.color_type {
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        other => panic!("{}: unexpected colour type {other:?}", path.display()),
    };
    let px = buf[..info.buffer_size()]
        .chunks(channels)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    (info.width, info.height, px)
}

#[test]
fn figures_1_2_4_are_drawn_and_the_stream_rate_is_reported() {
    let ws = paper_run().copy();
    let out = ws.aniso(&["run", "figures_static"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let cfg = aniso::config::load(&ws.config()).unwrap();

    for (stem, (w, h)) in figure_sizes(&cfg.config) {
        let png_path = ws.path().join("figures").join(format!("{stem}.png"));
        let (pw, ph, px) = decode_png(&png_path);
        assert_eq!((pw, ph), (w, h), "{stem}.png size");
        let colours: HashSet<[u8; 3]> = px.iter().copied().collect();
        assert!(
            colours.len() > 16,
            "{stem}.png has only {} colours",
            colours.len()
        );
        let non_white =
            px.iter().filter(|p| **p != [255, 255, 255]).count() as f64 / px.len() as f64;
        assert!(
            (0.05..0.95).contains(&non_white),
            "{stem}.png: {:.1} % non-white pixels",
            100.0 * non_white
        );

        let svg =
            std::fs::read_to_string(ws.path().join("figures").join(format!("{stem}.svg"))).unwrap();
        assert!(
            svg.starts_with(&format!("<svg width=\"{w}\" height=\"{h}\"")),
            "{stem}.svg header: {}",
            &svg[..80.min(svg.len())]
        );
        assert!(
            svg.trim_end().ends_with("</svg>") && svg.matches("<text").count() > 20,
            "{stem}.svg is incomplete"
        );
    }

    // The stream: every bin rate is a count / 50 within the refractory limit of one spike per
    // 2 steps, and the bins (which tile all 2000 recorded steps) average to the reported mean.
    let f = &cfg.config.figures;
    let rates = ws.artifact("figures_static", "stream_rates.parquet");
    let r = rates.f64s("rate_per_step").unwrap();
    let n_bins = (f.stream_steps / f.stream_bin_steps) as usize;
    assert_eq!(r.len(), n_bins * 3600);
    let bs = f.stream_bin_steps as f64;
    assert!(
        r.iter()
            .all(|&v| (0.0..=0.5).contains(&v) && ((v * bs).round() / bs - v).abs() < 1e-15),
        "rates are counts / {bs}"
    );
    let numbers = Numbers::from_table(&ws.artifact("figures_static", "numbers.parquet")).unwrap();
    let mean = numbers
        .get(
            "stream_rate_mean",
            Some(aniso::config::Net::Anisotropic),
            "",
        )
        .expect("stream_rate_mean");
    assert_eq!(f.stream_steps % f.stream_bin_steps, 0);
    assert!((r.iter().sum::<f64>() / r.len() as f64 - mean).abs() < 1e-12);
    // A stream at all: activity survives the input and is not saturated.
    assert!(mean > 0.001 && mean < 0.5, "stream rate {mean}");

    insta::with_settings!({ snapshot_path => "../../snapshots", prepend_module_to_snapshot => false }, {
        insta::assert_json_snapshot!("figures_static__figures_static_numbers", serde_json::json!({
            "stream_rate_mean": format!("{mean:.5}"),
        }));
    });
}

/// With the read-out decays, 210 steps and 1-step bins, the stream run is trial 0 of the protocol:
/// its spikes must equal the reference E spikes of trial 0 (tests/vectors/pelenet).
#[test]
fn stream_run_with_table_s1_decays_reproduces_reference_trial_0() {
    // The paper's run with other stream parameters: only the static figures are computed again.
    let ws = paper_run().copy();
    ws.edit(&[
        ("stream_decay_u_4096", "stream_decay_u_4096 = 380"),
        ("stream_decay_v_4096", "stream_decay_v_4096 = 400"),
        ("stream_steps", "stream_steps = 210"),
        ("stream_bin_steps", "stream_bin_steps = 1"),
    ]);
    let out = ws.aniso(&["run", "figures_static"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let t = ws.artifact("figures_static", "stream_rates.parquet");
    let (bin, neuron, rate) = (
        t.u32s("bin").unwrap(),
        t.u32s("neuron").unwrap(),
        t.f64s("rate_per_step").unwrap(),
    );
    let mut ours: Vec<(u32, u32)> = Vec::new();
    for i in 0..rate.len() {
        match rate[i] {
            0.0 => {}
            1.0 => ours.push((bin[i], neuron[i])),
            v => panic!("a 1-step bin holds {v} spikes per step"),
        }
    }
    let text =
        std::fs::read_to_string(vectors_dir().join("pelenet/spikes_aniso_trials0-2.csv")).unwrap();
    let reference: Vec<(u32, u32)> = text
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .map(|x| x.parse::<u32>().unwrap())
                .collect::<Vec<_>>()
        })
        .filter(|v| v[0] == 0)
        .map(|v| (v[1], v[2]))
        .collect();
    assert_eq!(ours.len(), reference.len(), "spikes of trial 0");
    assert_eq!(ours, reference);
}
