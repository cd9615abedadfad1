//! What every HTML page of the crate shares: escaping text, and the reports' head (a viewport
//! for phones, tables that scroll sideways inside their box).

/// `s` with the characters HTML gives a meaning (`& < > "`) escaped.
pub(crate) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The page's head: a viewport for phones, tables that scroll sideways inside their box.
pub(crate) fn head(title: &str) -> String {
    format!(
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{}</title>
<style>
body {{ font-family: sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em; color: #222; }}
figure {{ margin: 2em 0; }} figure img {{ max-width: 100%; height: auto; border: 1px solid #ddd; }}
figcaption {{ margin-top: .4em; }} .scroll {{ overflow-x: auto; }}
.player iframe {{ width: 100%; height: 760px; border: 1px solid #ddd; }}
@media (max-width: 640px) {{ .player iframe {{ height: 1180px; }} }}
table {{ border-collapse: collapse; margin: 1em 0; }}
td, th {{ border: 1px solid #ccc; padding: .25em .6em; text-align: right; }}
th {{ background: #f3f3f3; }} td.l, th.l {{ text-align: left; }}
.rec {{ background: #fff1c9; }} .der {{ background: #e3f1ff; }} .warn {{ color: #a40000; }}
</style></head><body>
"#,
        esc(title)
    )
}
