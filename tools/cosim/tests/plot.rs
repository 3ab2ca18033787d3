//! Plot output: the PNG decodes to the figure's size and is not blank, the SVG beside
//! it carries the title, the panel titles, the axis labels and the legend.

use harness::plot::{plot_table, svg_path, Figure, Panel, Series};
use harness::Table;

fn decode(path: &std::path::Path) -> image::RgbImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8()
}

/// The contents of the SVG's text elements.
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = &t[t.find('>')? + 1..];
            Some(body[..body.find("</text>")?].trim().to_string())
        })
        .collect()
}

/// Pixels that are neither white nor grey (the curves' colours).
fn coloured(img: &image::RgbImage) -> usize {
    img.pixels()
        .filter(|p| {
            let [r, g, b] = p.0;
            r.max(g).max(b) - r.min(g).min(b) > 60
        })
        .count()
}

#[test]
fn figure_png_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    let x: Vec<f64> = (0..500).map(|k| k as f64 / 499.0).collect();
    let fig = Figure {
        title: "test figure: two panels".into(),
        panels: vec![
            Panel {
                title: "sine and cosine".into(),
                x_label: "time [s]".into(),
                y_label: "force [N]".into(),
                series: vec![
                    Series::new(
                        "sin",
                        x.clone(),
                        x.iter().map(|t| (6.0 * t).sin()).collect(),
                    ),
                    Series::new(
                        "cos",
                        x.clone(),
                        x.iter().map(|t| (6.0 * t).cos()).collect(),
                    ),
                ],
            },
            Panel {
                title: "with a gap".into(),
                x_label: "length [m]".into(),
                y_label: "speed [m/s]".into(),
                series: vec![Series::new(
                    "gap",
                    x.clone(),
                    x.iter()
                        .map(|t| if (0.4..0.6).contains(t) { f64::NAN } else { *t })
                        .collect(),
                )],
            },
        ],
        columns: 2,
        panel_width: 500,
        panel_height: 260,
    };
    let png = dir.path().join("sub/fig.png");
    let svg = fig.save(&png).unwrap();
    assert_eq!(svg, dir.path().join("sub/fig.svg"));
    let img = decode(&png);
    assert_eq!((img.width(), img.height()), fig.size());
    assert_eq!(fig.size(), (1000, 260 + 32));
    assert!(coloured(&img) > 1000, "no curves drawn");
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg"), "{}", &text[..60.min(text.len())]);
    assert!(text.contains(r#"width="1000""#) && text.contains(r#"height="292""#));
    let texts = svg_texts(&text);
    for s in [
        "test figure: two panels",
        "sine and cosine",
        "with a gap",
        "time [s]",
        "force [N]",
        "length [m]",
        "speed [m/s]",
        "sin",
        "cos",
        "gap",
    ] {
        assert!(texts.iter().any(|t| t == s), "SVG lacks {s:?}: {texts:?}");
    }
}

#[test]
fn table_plot_writes_png_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    let mut t = Table::new(vec!["muscle.tendonForce".into(), "bad".into()]);
    for k in 0..100 {
        let x = k as f64 / 99.0;
        t.push(x, &[x.sin(), f64::NAN]);
    }
    let p = dir.path().join("x.png");
    plot_table(&t, "table title", &p).unwrap();
    let img = decode(&p);
    assert_eq!((img.width(), img.height()), (900, 2 * 220 + 32));
    let text = std::fs::read_to_string(svg_path(&p)).unwrap();
    for s in [
        "table title",
        "muscle.tendonForce",
        "time [s]",
        "no finite data",
    ] {
        assert!(text.contains(s), "SVG lacks {s:?}");
    }
}
