//! Sizes a sweep file claims are checked before anything of that size is made (issue 36): an
//! axis of 10^9 steps, two axes whose product is too large, a Monte Carlo of 10^12 samples, a
//! list too long for the axes before it, each refused on one line, at once.

use std::time::{Duration, Instant};
use taskilc_sweep::Sweep;
use taskilc_sweep::spec::MAX_CASES;

fn refused(body: &str, expect: &str) {
    let text = format!("base = \"lissajous\"\n{body}");
    let started = Instant::now();
    let err = Sweep::parse(&text, "s.toml", &std::env::temp_dir())
        .unwrap_err()
        .to_string();
    let took = started.elapsed();
    assert!(took < Duration::from_millis(500), "{took:?}: {err}");
    assert!(!err.contains('\n'), "{err}");
    assert!(err.starts_with("s.toml: "), "{err}");
    assert!(err.contains(expect), "{expect:?} not in {err}");
    assert!(err.contains("makes more than 10000000 cases"), "{err}");
}

#[test]
fn counts_are_checked_before_the_axes_are_built() {
    assert_eq!(MAX_CASES, 10_000_000);
    refused(
        "[grid]\n\"learning.phi\" = { from = 1.0, to = 2.0, steps = 1000000000 }\n",
        "grid.\"learning.phi\".steps = 1000000000",
    );
    refused(
        "[grid]\n\"learning.phi\" = { from = 1.0, to = 2.0, steps = 9223372036854775807 }\n",
        "steps = 9223372036854775807",
    );
    refused(
        "[grid]\n\"learning.phi\" = { from = 1.0, to = 2.0, steps = 100000 }\n\
         \"control.zeta1\" = { from = 1.0, to = 2.0, steps = 100000 }\n",
        ".steps = 100000",
    );
    refused(
        "[grid]\n\"learning.phi\" = [1.0, 2.0]\n[random]\nsamples = 1000000000000\n\
         \"plant.mass_scale\" = { normal = [1.0, 0.1] }\n",
        "random.samples = 1000000000000",
    );
    // the samples leave room for 10 grid points: a list of 11 is too many
    let list: Vec<String> = (0..11).map(|i| format!("{}.0", i + 1)).collect();
    refused(
        &format!(
            "[grid]\n\"learning.phi\" = [{}]\n[random]\nsamples = 1000000\n\
             \"plant.mass_scale\" = {{ normal = [1.0, 0.1] }}\n",
            list.join(", ")
        ),
        "grid.\"learning.phi\" = a list of 11 values",
    );
}

#[test]
fn a_sweep_within_the_limit_is_read() {
    let text = "base = \"lissajous\"\n[grid]\n\"learning.phi\" = { from = 1.0, to = 2.0, steps = 3 }\n\
                [random]\nsamples = 1000000\n\"plant.mass_scale\" = { normal = [1.0, 0.1] }\n";
    let sweep = Sweep::parse(text, "s.toml", &std::env::temp_dir()).unwrap();
    assert_eq!(sweep.cases(), 3_000_000);
}
