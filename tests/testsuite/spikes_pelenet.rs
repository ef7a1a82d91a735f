//! The Loihi emulation of the authors' seed-2 anisotropic network reproduces the reference E spikes
//! of trials 0–2 exactly, and the protocol invariants hold on the real networks.

use crate::common::*;

use aniso::stages::spikes::spikes_from_table;

fn reference_spikes() -> Vec<(u16, u32, u32)> {
    let text =
        std::fs::read_to_string(vectors_dir().join("pelenet/spikes_aniso_trials0-2.csv")).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let v: Vec<u32> = l.split(',').map(|x| x.parse().unwrap()).collect();
            (v[0] as u16, v[1], v[2])
        })
        .collect()
}

#[test]
fn anisotropic_trials_0_to_2_equal_the_reference_spikes() {
    let ws = paper_run().copy();
    let out = ws.aniso(&["run", "spikes"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let ours: Vec<(u16, u32, u32)> =
        spikes_from_table(&ws.artifact("spikes-anisotropic", "spikes_exc.parquet"))
            .unwrap()
            .into_iter()
            .filter(|s| s.0 < 3)
            .collect();
    let reference = reference_spikes();
    assert_eq!(ours.len(), reference.len(), "spike count of trials 0-2");
    if let Some(i) = ours.iter().zip(&reference).position(|(a, b)| a != b) {
        panic!(
            "first difference at row {i}: ours {:?}, reference {:?}",
            ours[i], reference[i]
        );
    }

    // Every E neuron feeds exactly 2 pool neurons, so pool activity exists in both networks, and
    // all recorded steps lie inside the recorded window.
    for net in ["anisotropic", "random"] {
        let pool = spikes_from_table(&ws.artifact(&format!("spikes-{net}"), "spikes_pool.parquet"))
            .unwrap();
        assert!(!pool.is_empty(), "{net}: pool is silent");
        assert!(pool.iter().all(|s| s.1 < 210 && s.2 < 72 && s.0 < 25));
        let rates = ws.artifact(&format!("spikes-{net}"), "rates.parquet");
        assert_eq!(rates.n_rows(), 25 * 210 * 2);
    }
}
