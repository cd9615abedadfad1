//! MJCF files on disk: includes found as MuJoCo finds them (absolute paths and `..` too,
//! from the top file's folder first, then from the including file's), within limits; only
//! regular files read (a FIFO, a device or a link to one refused at once, never read), for
//! URDF files too.

mod mjcf_common;

use mjcf_common::{arm, refused, spec};
use std::path::Path;
use std::time::Duration;
use taskilc_urdf::mjcf::load;

/// A fresh folder under the system's temporary one.
fn folder(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("taskilc-mjcf-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn includes_are_read_beside_the_file_within_limits() {
    let dir = folder("includes");
    let write = |name: &str, text: &str| std::fs::write(dir.join(name), text).unwrap();
    let top = |inc: &str| arm("", "", &format!("<include file=\"{inc}\"/>"), "");
    let run = |inc: &str| {
        load(
            &{
                write("top.xml", &top(inc));
                dir.join("top.xml")
            },
            "robot/top.xml",
            &spec(),
        )
    };
    let e = |inc: &str| run(inc).unwrap_err().to_string();
    // text has no folder: refused
    refused(
        &top("x.xml"),
        "<include> = file=\"x.xml\": includes are read only from a file on disk",
    );
    // a missing file, named
    assert!(e("missing.xml").starts_with("robot/top.xml: <include> = file=\"missing.xml\": no such file (looked for from the top file's folder, then from the including file's) (line 16)"), "{}", e("missing.xml"));
    // a file that includes itself
    write("loop.xml", "<mujoco><include file=\"loop.xml\"/></mujoco>");
    assert!(
        e("loop.xml")
            .contains("robot/loop.xml: <include> = file=\"loop.xml\": is already included"),
        "{}",
        e("loop.xml")
    );
    // a chain of includes too deep
    for i in 0..20 {
        write(
            &format!("d{i}.xml"),
            &format!("<mujoco><include file=\"d{}.xml\"/></mujoco>", i + 1),
        );
    }
    assert!(
        e("d0.xml").contains("includes nest deeper than 16 files"),
        "{}",
        e("d0.xml")
    );
    // an empty root, and a broken file, named as shown beside the top file
    write("empty.xml", "<mujoco/>");
    assert!(
        e("empty.xml").contains("root element is empty"),
        "{}",
        e("empty.xml")
    );
    write("bad.xml", "<mujoco><x></mujoco>");
    assert!(
        e("bad.xml").starts_with("robot/bad.xml: not well-formed XML at line 1"),
        "{}",
        e("bad.xml")
    );
    // an error inside an included file names that file and its line
    write(
        "sub.xml",
        "<mujoco>\n<default>\n<joint bogus=\"1\"/>\n</default>\n</mujoco>",
    );
    assert!(e("sub.xml").starts_with("robot/sub.xml: <default>/joint = bogus=\"1\": unknown attribute bogus of <joint> (MuJoCo refuses it) (line 3)"), "{}", e("sub.xml"));
    // a good include loads; load itself names a missing or non-UTF-8 file
    write("good.xml", "<mujoco><option gravity=\"0 0 -1\"/></mujoco>");
    assert_eq!(
        run("good.xml").unwrap().gravity,
        nalgebra::Vector3::new(0.0, 0.0, -1.0)
    );
    let missing = load(Path::new("/nonexistent/x.xml"), "x.xml", &spec())
        .unwrap_err()
        .to_string();
    assert_eq!(missing, "x.xml: cannot read the MJCF file: no such file");
    std::fs::write(dir.join("latin.xml"), [0x3c, 0xe9, 0x3e]).unwrap();
    let latin = load(&dir.join("latin.xml"), "latin.xml", &spec())
        .unwrap_err()
        .to_string();
    assert_eq!(latin, "latin.xml: is not UTF-8 text");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn includes_are_found_as_mujoco_finds_them() {
    let dir = folder("found");
    std::fs::create_dir_all(dir.join("sub")).unwrap();
    std::fs::create_dir_all(dir.join("other")).unwrap();
    let write = |name: &str, text: &str| std::fs::write(dir.join(name), text).unwrap();
    let gravity = |g: &str| format!("<mujoco><option gravity=\"0 0 {g}\"/></mujoco>");
    let top = |inc: &str| arm("", "", &format!("<include file=\"{inc}\"/>"), "");
    let run = |inc: &str| {
        write("top.xml", &top(inc));
        load(&dir.join("top.xml"), "robot/top.xml", &spec()).map(|c| c.gravity.z)
    };
    // an absolute path and a path up out of the folder: MuJoCo 4.2 reads both
    write("other/g.xml", &gravity("-1"));
    let abs = dir.join("other/g.xml").to_string_lossy().into_owned();
    assert_eq!(run(&abs).unwrap(), -1.0);
    std::fs::create_dir_all(dir.join("sub/deeper")).unwrap();
    write(
        "sub/deeper/up.xml",
        "<mujoco><include file=\"../../other/g.xml\"/></mujoco>",
    );
    write(
        "sub/up.xml",
        "<mujoco><include file=\"deeper/up.xml\"/></mujoco>",
    );
    // (sub/up.xml's include is found from its own folder, the top file's has no deeper/)
    assert_eq!(run("sub/up.xml").unwrap(), -1.0);
    // an include of an include: from the top file's folder first, then from the including
    // file's (MuJoCo 4.2, probed: b.xml beside the top file wins over sub/b.xml)
    write("sub/a.xml", "<mujoco><include file=\"b.xml\"/></mujoco>");
    write("sub/b.xml", &gravity("-2"));
    assert_eq!(run("sub/a.xml").unwrap(), -2.0);
    write("b.xml", &gravity("-3"));
    assert_eq!(run("sub/a.xml").unwrap(), -3.0);
    // an error names the file found, as the user would find it
    write("b.xml", "<mujoco><bogus/></mujoco>");
    let e = run("sub/a.xml").unwrap_err().to_string();
    assert!(
        e.starts_with("robot/b.xml: <bogus>: unknown section"),
        "{e}"
    );
    std::fs::remove_file(dir.join("b.xml")).unwrap();
    write("sub/b.xml", "<mujoco><bogus/></mujoco>");
    let e = run("sub/a.xml").unwrap_err().to_string();
    assert!(
        e.starts_with("robot/sub/b.xml: <bogus>: unknown section"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `f` run on another thread, or a failure naming `what` after 20 s (a FIFO read would hang).
fn within<T: Send + 'static>(what: &str, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    rx.recv_timeout(Duration::from_secs(20))
        .unwrap_or_else(|_| panic!("{what}: no answer within 20 s"))
}

/// A FIFO at `path` (by the system's mkfifo), if the system has one.
fn fifo(path: &Path) -> bool {
    std::process::Command::new("mkfifo")
        .arg(path)
        .status()
        .is_ok_and(|s| s.success())
}

#[cfg(unix)]
#[test]
fn only_regular_files_are_read_and_never_beyond_the_limit() {
    let dir = folder("regular");
    let zero = Path::new("/dev/zero");
    let link = dir.join("zero.xml");
    std::os::unix::fs::symlink(zero, &link).unwrap();
    let pipe = dir.join("pipe.xml");
    let has_fifo = fifo(&pipe);
    let mut paths = vec![zero.to_path_buf(), link.clone(), dir.clone()];
    if has_fifo {
        paths.push(pipe.clone());
    }
    for p in paths {
        let (mjcf, urdf) = within(&p.display().to_string(), {
            let p = p.clone();
            move || {
                let m = load(&p, "f.xml", &spec()).unwrap_err().to_string();
                let u = taskilc_urdf::load(
                    &p,
                    "f.urdf",
                    &taskilc_urdf::ChainSpec {
                        base_link: None,
                        tip_link: None,
                        tool: nalgebra::Vector3::zeros(),
                        gravity: nalgebra::Vector3::zeros(),
                        inertia: taskilc_urdf::InertiaCheck::Warn,
                    },
                )
                .unwrap_err()
                .to_string();
                (m, u)
            }
        });
        let want = "is not a regular file (a folder, FIFO, socket or device): not read";
        assert_eq!(mjcf, format!("f.xml: {want}"), "{}", p.display());
        assert_eq!(urdf, format!("f.urdf: {want}"), "{}", p.display());
    }
    // an include of a link to a device, or of a FIFO: refused as such, not as missing
    let write = |name: &str, text: &str| std::fs::write(dir.join(name), text).unwrap();
    let mut includes = vec!["zero.xml"];
    if has_fifo {
        includes.push("pipe.xml");
    }
    for inc in includes {
        write(
            "top.xml",
            &arm("", "", &format!("<include file=\"{inc}\"/>"), ""),
        );
        let top = dir.join("top.xml");
        let e = within(inc, move || {
            load(&top, "top.xml", &spec()).unwrap_err().to_string()
        });
        assert_eq!(
            e,
            format!(
                "top.xml: <include> = file=\"{inc}\": the file is not a regular file (a folder, FIFO, socket or device): not read (line 16)"
            )
        );
    }
    // a file above 64 MiB (sparse: nothing written), on its own or included
    let big = std::fs::File::create(dir.join("big.xml")).unwrap();
    big.set_len((64 << 20) + 1).unwrap();
    let e = load(&dir.join("big.xml"), "big.xml", &spec())
        .unwrap_err()
        .to_string();
    assert_eq!(e, "big.xml: is larger than 64 MiB: not read");
    write("top.xml", &arm("", "", "<include file=\"big.xml\"/>", ""));
    let e = load(&dir.join("top.xml"), "top.xml", &spec())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("the file is larger than 64 MiB (with what includes it): not read"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
