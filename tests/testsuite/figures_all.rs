//! Every figure the README's gallery lists is written by `aniso all` as a PNG of the documented
//! size that is not trivial (several colours, ink on the page), with its SVG beside it; no figure
//! is written that the gallery does not list.

use crate::common::*;

fn gallery() -> Vec<(String, u32, u32)> {
    let readme = std::fs::read_to_string(repo_root().join("README.md")).unwrap();
    let table = readme
        .split("<!-- gallery:start -->")
        .nth(1)
        .unwrap()
        .split("<!-- gallery:end -->")
        .next()
        .unwrap();
    table
        .lines()
        .filter(|l| l.starts_with("| ![") || l.starts_with("| `fig"))
        .map(|l| {
            let cells: Vec<&str> = l.trim_matches('|').split('|').map(str::trim).collect();
            let stem = cells[1].trim_matches('`').to_string();
            let (w, h) = cells[2].split_once('×').unwrap();
            (stem, w.trim().parse().unwrap(), h.trim().parse().unwrap())
        })
        .collect()
}

#[test]
fn every_documented_figure_exists_with_its_size_and_content() {
    let figures = gallery();
    assert!(
        figures.len() >= 10,
        "gallery lists only {} figures",
        figures.len()
    );
    let ws = paper_run().copy();
    let dir = ws.path().join("figures");
    for (stem, w, h) in &figures {
        let png = dir.join(format!("{stem}.png"));
        let decoder = png::Decoder::new(std::io::BufReader::new(
            std::fs::File::open(&png).unwrap_or_else(|_| panic!("{stem}.png missing")),
        ));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), (*w, *h), "{stem}.png size");
        let bytes = &buf[..info.buffer_size()];
        let channels = info.color_type.samples();
        let pixels: Vec<&[u8]> = bytes.chunks(channels).collect();
        let mut colours: Vec<&[u8]> = pixels.clone();
        colours.sort();
        colours.dedup();
        let ink = pixels
            .iter()
            .filter(|p| p.iter().take(3).any(|&c| c < 250))
            .count() as f64
            / pixels.len() as f64;
        assert!(
            colours.len() > 16,
            "{stem}.png has only {} colours",
            colours.len()
        );
        assert!(
            ink > 0.02 && ink < 0.98,
            "{stem}.png is almost blank or almost solid ({ink:.3} ink)"
        );
        let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg")))
            .unwrap_or_else(|_| panic!("{stem}.svg missing"));
        assert!(
            svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
            "{stem}.svg is not a complete SVG"
        );
    }
    for entry in std::fs::read_dir(&dir).unwrap().flatten() {
        let name = entry.file_name().to_string_lossy().to_string();
        let stem = name.rsplit_once('.').map_or(name.as_str(), |(s, _)| s);
        assert!(
            figures.iter().any(|(s, _, _)| s == stem),
            "{name} is written but not in the README gallery"
        );
    }
}
