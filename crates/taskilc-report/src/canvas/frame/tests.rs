//! Equal windows, plotting areas and keys measured against plotters' own layout.

use super::*;

#[test]
fn an_equal_window_has_the_same_metres_per_pixel_on_both_axes() {
    let pts = [(0.0, 0.3), (0.15, 0.5), (-0.1, 0.42)];
    for pixels in [(790.0, 740.0), (336.0, 400.0), (900.0, 300.0)] {
        let (xs, ys) = equal_window(pts.into_iter(), 0.1, pixels);
        let sx = (xs.end - xs.start) / pixels.0;
        let sy = (ys.end - ys.start) / pixels.1;
        assert!((sx / sy - 1.0).abs() < 1e-12, "{sx} {sy}");
        for (x, y) in pts {
            assert!(xs.contains(&x) && ys.contains(&y));
        }
    }
}

#[test]
fn the_plotting_area_is_the_size_equal_scales_are_computed_for() {
    crate::canvas::font::ensure_font();
    let mut buf = String::new();
    let root = SVGBackend::with_string(&mut buf, (900, 800)).into_drawing_area();
    for (margin, xl, yl) in [(20, 50, 70), (12, 45, 60)] {
        let chart = ChartBuilder::on(&root)
            .margin(margin)
            .x_label_area_size(xl)
            .y_label_area_size(yl)
            .build_cartesian_2d(0.0..1.0, 0.0..1.0)
            .unwrap();
        let (w, h) = chart.plotting_area().dim_in_pixel();
        assert_eq!(
            plot_pixels((900, 800), margin, xl, yl),
            (w as f64, h as f64)
        );
    }
}

#[test]
fn a_key_wraps_into_rows_that_fit_and_takes_room_from_the_panels() {
    crate::canvas::font::ensure_font();
    let mut buf = String::new();
    let root = SVGBackend::with_string(&mut buf, (500, 400)).into_drawing_area();
    let key = Key::new(
        (1..=10)
            .map(|i| Entry::solid(format!("trial {i}"), RED, 2))
            .collect(),
        15,
    );
    let rows = key.rows(&root, 460).unwrap();
    assert!(rows.len() >= 2, "{} rows", rows.len());
    assert!(rows.iter().all(|(_, w)| *w <= 460));
    assert_eq!(rows.iter().map(|(r, _)| r.len()).sum::<usize>(), 10);
    let rest = key.draw_above(&root).unwrap();
    let below = rest.get_base_pixel().1;
    assert_eq!(below, (25 * rows.len() + 8) as i32);
    assert_eq!(rest.dim_in_pixel().1, 400 - below as u32);
}

#[test]
fn a_repeated_key_entry_is_shown_once() {
    let k = Key::new(
        vec![
            Entry::dashed("desired", BLACK, 2),
            Entry::solid("trial 1", RED, 2),
            Entry::dashed("desired", BLACK, 2),
        ],
        14,
    );
    assert_eq!(k.entries.len(), 2);
}
