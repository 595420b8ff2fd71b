//! End-to-end checks of the public API: every figure in both formats, and the replay page.

use std::collections::HashSet;
use std::path::Path;

use swarmfield_viz::{
    DroneView, ObstacleView, SceneView, VizError, demo_scene, plot_compare, plot_convergence, plot_scene, render_html,
    write_html,
};

/// The synthetic 5-drone scene: three spheres, a box and a cylinder.
fn scene() -> SceneView {
    let s = demo_scene(5, 400);
    assert!(s.obstacles.iter().any(|o| matches!(o, ObstacleView::Box { .. })));
    assert!(s.obstacles.iter().any(|o| matches!(o, ObstacleView::Cylinder { .. })));
    assert_eq!(s.obstacles.iter().filter(|o| matches!(o, ObstacleView::Sphere { .. })).count(), 3);
    s
}

fn panels() -> Vec<SceneView> {
    ["classical", "modified", "escape", "full", "guided"]
        .iter()
        .map(|m| {
            let mut s = scene();
            s.title = (*m).to_owned();
            s
        })
        .collect()
}

/// Decodes a PNG and returns its size and number of distinct colours.
fn png_stats(path: &Path) -> ((u32, u32), usize, f64) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    let pixels = &buf[..info.buffer_size()];
    let mut colours = HashSet::new();
    let mut not_white = 0usize;
    for px in pixels.chunks_exact(channels) {
        colours.insert(px[..3].to_vec());
        if px[..3] != [255, 255, 255] {
            not_white += 1;
        }
    }
    let total = (info.width * info.height) as f64;
    ((info.width, info.height), colours.len(), not_white as f64 / total)
}

/// Parses an SVG and returns its declared size and number of elements.
fn svg_stats(path: &Path) -> ((u32, u32), usize) {
    let text = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg");
    let dim = |name: &str| root.attribute(name).unwrap().trim_end_matches("px").parse::<u32>().unwrap();
    ((dim("width"), dim("height")), doc.descendants().filter(|n| n.is_element()).count())
}

fn check_png(path: &Path, size: (u32, u32)) {
    let (dims, colours, coverage) = png_stats(path);
    assert_eq!(dims, size, "{}", path.display());
    assert!(colours > 100, "{}: only {colours} colours", path.display());
    assert!(coverage > 0.03, "{}: only {coverage} of pixels drawn", path.display());
}

fn check_svg(path: &Path, size: (u32, u32)) {
    let (dims, elements) = svg_stats(path);
    assert_eq!(dims, size, "{}", path.display());
    assert!(elements > 100, "{}: only {elements} elements", path.display());
}

#[test]
fn all_figures_in_both_formats() {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene();
    let panels = panels();
    let cases: [(&str, (u32, u32)); 3] =
        [("scene", (1400, 700)), ("compare", (1200, 1000)), ("convergence", (900, 500))];
    for ext in ["png", "svg"] {
        for (name, size) in cases {
            let path = dir.path().join(format!("{name}.{ext}"));
            match name {
                "scene" => plot_scene(&scene, &path, size),
                "compare" => plot_compare(&panels, &path, size),
                _ => plot_convergence(&scene, &path, size),
            }
            .unwrap();
            if ext == "png" {
                check_png(&path, size);
            } else {
                check_svg(&path, size);
            }
        }
    }
    // Only the six figures: no temporary files left behind.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 6);
}

#[test]
fn inputs_are_not_modified_and_long_paths_render() {
    let dir = tempfile::tempdir().unwrap();
    let scene = demo_scene(3, 20_000);
    let copy = scene.clone();
    plot_scene(&scene, &dir.path().join("long.png"), (800, 400)).unwrap();
    plot_convergence(&scene, &dir.path().join("long.svg"), (800, 400)).unwrap();
    assert!(scene == copy, "input unchanged");
}

#[test]
fn odd_panel_counts_and_unknown_extensions() {
    let dir = tempfile::tempdir().unwrap();
    let three: Vec<SceneView> = panels().into_iter().take(3).collect();
    plot_compare(&three, &dir.path().join("three.png"), (900, 900)).unwrap();
    let err = plot_convergence(&scene(), &dir.path().join("out.pdf"), (400, 300)).unwrap_err();
    match err {
        VizError::UnsupportedExtension { ext, .. } => assert_eq!(ext, "pdf"),
        other => panic!("unexpected {other:?}"),
    }
    assert!(matches!(plot_compare(&[], &dir.path().join("none.svg"), (400, 300)), Err(VizError::EmptyScene { .. })));
}

#[test]
fn scene_without_drones_still_draws_obstacles() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = scene();
    s.drones.clear();
    let path = dir.path().join("obstacles.png");
    plot_scene(&s, &path, (800, 400)).unwrap();
    let (_, colours, _) = png_stats(&path);
    assert!(colours > 50);
}

/// The text between `<script type="application/json" id="ID">` and the next `</script>`.
fn json_block<'a>(html: &'a str, id: &str) -> &'a str {
    let open = format!(r#"<script type="application/json" id="{id}">"#);
    let start = html.find(&open).unwrap() + open.len();
    let end = start + html[start..].find("</script>").unwrap();
    &html[start..end]
}

#[test]
fn html_is_self_contained_and_embeds_the_scene() {
    let scene = scene();
    let html = render_html(&scene).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    let lower = html.to_ascii_lowercase();
    assert!(!lower.contains("<script src"), "no external scripts");
    assert!(!lower.contains("<link rel=\"stylesheet\""), "no external stylesheets");
    for needle in ["http://", "https://", "//cdn", "src=\"//", "href=\"//"] {
        assert!(!lower.contains(needle), "found {needle}");
    }
    // The demo scene has no `<`, `>` or `&`, so the block is exactly serde_json's output.
    // (Comparing text, not parsed values: serde_json's default float parser may differ in the
    // last bit, while JSON.parse in the browser reads the shortest round-trip form exactly.)
    let block = json_block(&html, "scene-data");
    assert!(block == serde_json::to_string(&scene).unwrap(), "scene JSON embedded verbatim");
    let back: SceneView = serde_json::from_str(block).unwrap();
    assert_eq!(back.drones.len(), scene.drones.len());
    let colours: Vec<String> = serde_json::from_str(json_block(&html, "scene-colors")).unwrap();
    assert_eq!(colours.len(), scene.drones.len());
    for id in [
        "view",
        "play",
        "slider",
        "speed",
        "time-readout",
        "goal-readout",
        "sep-readout",
        "toggle-flown",
        "toggle-shortened",
        "toggle-obstacles",
        "reset-view",
        "legend",
    ] {
        assert_eq!(html.matches(&format!(r#"id="{id}""#)).count(), 1, "#{id}");
    }
}

#[test]
fn hostile_text_cannot_break_out_of_the_page() {
    let mut scene = SceneView::new("</script><script>alert(1)</script><!--", 0.5, 0.1);
    scene.subtitle = Some("<b>&amp;</b> </SCRIPT>".into());
    let mut d = DroneView::new("</script>", [0.0; 3], [1.0, 0.0, 0.0]);
    d.samples = vec![[0.0; 3], [1.0, 0.0, 0.0]];
    scene.drones.push(d);
    let html = render_html(&scene).unwrap();
    let template = render_html(&SceneView::new("plain", 0.5, 0.1)).unwrap();
    let count = |s: &str, pat: &str| s.to_ascii_lowercase().matches(pat).count();
    assert_eq!(count(&html, "<script"), count(&template, "<script"));
    assert_eq!(count(&html, "</script"), count(&template, "</script"));
    assert_eq!(count(&html, "<!--"), count(&template, "<!--"));
    assert!(html.contains("<title>&lt;/script&gt;&lt;script&gt;alert(1)"));
    let back: SceneView = serde_json::from_str(json_block(&html, "scene-data")).unwrap();
    assert_eq!(back.title, scene.title);
    assert_eq!(back.subtitle, scene.subtitle);
    assert_eq!(back.drones[0].id, "</script>");
}

#[test]
fn write_html_writes_the_rendered_page() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("replay.html");
    let scene = scene();
    write_html(&scene, &path).unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), render_html(&scene).unwrap());
    let err = write_html(&scene, &dir.path().join("missing/replay.html")).unwrap_err();
    assert!(matches!(err, VizError::Io { .. }));
}

#[test]
fn guide_routes_are_drawn_dashed_with_a_key_entry_unless_hidden() {
    let dir = tempfile::tempdir().unwrap();
    let mut shown = scene();
    assert!(shown.drones.iter().all(|d| d.guide.len() >= 2), "the demo has guide routes");
    let with = dir.path().join("with.svg");
    plot_scene(&shown, &with, (1200, 600)).unwrap();
    shown.show_guides = false;
    let without = dir.path().join("without.svg");
    plot_scene(&shown, &without, (1200, 600)).unwrap();
    let text = |p: &Path| std::fs::read_to_string(p).unwrap();
    assert!(text(&with).contains("guide route") && !text(&without).contains("guide route"));
    // Each route is dashes: many short pieces more than the figure without them.
    let (_, with_elements) = svg_stats(&with);
    let (_, without_elements) = svg_stats(&without);
    assert!(with_elements > without_elements + 5 * shown.drones.len(), "{with_elements} against {without_elements}");
}
