//! `deploy/slurm.sh` under a real scheduler: a single-node Slurm (munged, slurmctld and slurmd
//! started here, on a slurm.conf of one node, and stopped by their process ids at the end, also
//! on a panic) runs `studies/bound.toml` as a 4-task array whose merge is the unsharded run's
//! bytes; one task cancelled and resubmitted alone (`sbatch --array=2`) gives the same bytes,
//! no case twice; a resubmitted task whose count contradicts the folder is refused. Skipped, on
//! one line, where Slurm and munge are not installed or not as root (`.ci/run` installs them).
//!
//! Without Slurm: the script's tasks simulated through their variables (a task resubmitted
//! alone, an array of one, shards by the count stated or the folder's, never the array's size),
//! and the script asking no more CPUs than any node has.

mod common;

use common::stderr;
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const SCRIPT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../deploy/slurm.sh");
const TASKILC: &str = env!("CARGO_BIN_EXE_taskilc");

fn repo_file(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
        .canonicalize()
        .unwrap()
}

/// PATH with the tested taskilc's folder first, as the script calls `taskilc`.
fn path_with_taskilc() -> String {
    let bin = Path::new(TASKILC).parent().unwrap().display().to_string();
    let path = std::env::var("PATH").unwrap_or_default();
    format!("{bin}:{path}:/usr/sbin:/sbin")
}

fn on_path(program: &str) -> bool {
    std::env::var_os("PATH")
        .is_some_and(|p| std::env::split_paths(&p).any(|d| d.join(program).is_file()))
        || ["/usr/sbin", "/sbin"]
            .iter()
            .any(|d| Path::new(d).join(program).is_file())
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The merged files of `dir` equal `reference`'s, byte for byte.
fn assert_same_results(dir: &Path, reference: &Path) {
    for name in ["results.csv", "cases.json", "results.parquet"] {
        assert!(
            read(&dir.join(name)) == read(&reference.join(name)),
            "{}: differs from the unsharded run's",
            dir.join(name).display()
        );
    }
}

/// No case twice in a shard's lines (its header line aside).
fn assert_no_case_twice(lines: &Path) {
    let text = String::from_utf8(read(lines)).unwrap();
    let mut seen = std::collections::BTreeSet::new();
    for line in text.lines().skip(1) {
        let Ok(v) = serde_json::from_str::<serde_json::Value>(line) else {
            continue; // a line cut short by the cancel
        };
        let id = v["case"].as_u64().unwrap();
        assert!(seen.insert(id), "{}: case {id} twice", lines.display());
    }
}

/// A smaller sweep for the simulated tasks: 3 x 2 grid points, 3 trials.
const SMALL: &str = r#"
base = "lissajous"
trials = 3
[grid]
"learning.phi" = { from = 2.0, to = 12.0, steps = 3 }
"control.zeta1" = [1.0, 2.0]
"#;

/// Runs the script as Slurm runs one array task: `SLURM_ARRAY_TASK_ID` of an array of
/// `array` tasks.
fn task(cwd: &Path, args: &[&str], id: usize, array: usize) -> Output {
    Command::new("bash")
        .arg(SCRIPT)
        .args(args)
        .current_dir(cwd)
        .env("PATH", path_with_taskilc())
        .env("SLURM_ARRAY_TASK_ID", id.to_string())
        .env("SLURM_ARRAY_TASK_COUNT", array.to_string())
        .env_remove("SLURM_CPUS_PER_TASK")
        .output()
        .unwrap()
}

#[test]
fn a_task_resubmitted_alone_is_a_shard_of_the_count_stated_or_recorded() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // an absolute path, as the merge reads the sweep from the shards' manifests
    let file = d.join("s.toml").display().to_string();
    let s = file.as_str();
    std::fs::write(s, SMALL).unwrap();
    let o = common::taskilc(&["sweep", s, "--out", "whole", "--quiet"], d);
    assert!(o.status.success(), "{}", stderr(&o));
    // the first array: tasks 0, 1 and 3 of 4 finish, 2 fails
    for id in [0, 1, 3] {
        let o = task(d, &[s, "out", "4"], id, 4);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    // resubmitted alone (`sbatch --array=2 ... out 4`): an array of one task, shard 2 of 4
    let o = task(d, &[s, "out", "4"], 2, 1);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(d.join("out/shard-2-of-4.json").exists());
    let o = common::taskilc(&["sweep", "merge", "out"], d);
    assert!(o.status.success(), "{}", stderr(&o));
    for name in ["results.csv", "cases.json", "results.parquet"] {
        assert_eq!(
            read(&d.join("out").join(name)),
            read(&d.join("whole").join(name))
        );
    }
    // without the count, the folder's: again shard 2 of 4, nothing run twice
    std::fs::remove_file(d.join("out/shard-2-of-4.json")).unwrap();
    let o = task(d, &[s, "out"], 2, 1);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(d.join("out/shard-2-of-4.json").exists());
    assert_no_case_twice(&d.join("out/shard-2-of-4.jsonl"));
    // a count that contradicts the folder: refused on one line naming both, nothing written
    let o = task(d, &[s, "out", "8"], 2, 1);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        err.contains("of-4.json") && err.contains("of 4") && err.contains("of 8"),
        "{err}"
    );
    assert!(!d.join("out/shard-2-of-8.jsonl").exists());
    // so is a whole run into a sharded folder, and K/N of another N
    for args in [
        &["sweep", s, "--out", "out"][..],
        &["sweep", s, "--out", "out", "--shard", "1/2"],
    ] {
        let o = common::taskilc(args, d);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains("of 4"), "{}", stderr(&o));
    }
    // a fresh folder and no count: the array's size, which task 2 is not a shard of; the
    // refusal says how to state the count
    let o = task(d, &[s, "fresh"], 2, 1);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        err.contains("SLURM_ARRAY_TASK_ID = 2") && err.contains("--shard-count"),
        "{err}"
    );
    assert!(!d.join("fresh").exists());
}

#[test]
fn the_script_asks_no_more_cpus_than_any_node_has() {
    let text = std::fs::read_to_string(SCRIPT).unwrap();
    let asked: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("#SBATCH") && l.contains("cpus"))
        .collect();
    assert!(asked.is_empty(), "{asked:?}: a 2-CPU node refuses more");
    // --jobs follows what Slurm gives the task, one CPU unless asked
    let dir = tempfile::tempdir().unwrap();
    let fake = dir.path().join("taskilc");
    std::fs::write(&fake, "#!/bin/sh\necho \"$@\"\n").unwrap();
    Command::new("chmod").arg("+x").arg(&fake).status().unwrap();
    for (cpus, jobs) in [(None, "--jobs 1"), (Some("3"), "--jobs 3")] {
        let mut c = Command::new("bash");
        c.arg(SCRIPT)
            .args(["s.toml", "out", "4"])
            .env("PATH", format!("{}:/usr/bin:/bin", dir.path().display()))
            .env("SLURM_ARRAY_TASK_ID", "0");
        match cpus {
            Some(n) => c.env("SLURM_CPUS_PER_TASK", n),
            None => c.env_remove("SLURM_CPUS_PER_TASK"),
        };
        let o = c.output().unwrap();
        let args = String::from_utf8_lossy(&o.stdout);
        assert!(
            args.contains(jobs) && args.contains("--shard-count 4"),
            "{args}"
        );
    }
}

/// The daemons of a one-node cluster, stopped by their process ids when dropped (a panic
/// included), after its jobs are cancelled.
struct Cluster {
    dir: PathBuf,
    conf: PathBuf,
    daemons: Vec<(&'static str, Child)>,
}

impl Cluster {
    fn command(&self, program: &str) -> Command {
        let mut c = Command::new(program);
        c.env("SLURM_CONF", &self.conf)
            .env("PATH", path_with_taskilc())
            .current_dir(&self.dir);
        for (k, _) in std::env::vars() {
            if k.starts_with("SLURM_") && k != "SLURM_CONF" {
                c.env_remove(k);
            }
        }
        c
    }

    /// Runs `program args`, its standard output as text; panics with its error if it fails.
    fn run(&self, program: &str, args: &[&str]) -> String {
        let o = self.command(program).args(args).output().unwrap();
        assert!(
            o.status.success(),
            "{program} {args:?}: {}{}",
            stderr(&o),
            self.logs()
        );
        String::from_utf8_lossy(&o.stdout).trim().to_string()
    }

    fn logs(&self) -> String {
        ["slurmctld.log", "slurmd.log", "munged.log"]
            .iter()
            .map(|l| {
                let text = std::fs::read_to_string(self.dir.join(l)).unwrap_or_default();
                let tail: Vec<&str> = text.lines().rev().take(15).collect();
                format!(
                    "\n--- {l}\n{}",
                    tail.into_iter().rev().collect::<Vec<_>>().join("\n")
                )
            })
            .collect()
    }

    fn start(&mut self, name: &'static str, program: &str, args: &[&str]) {
        let log = std::fs::File::create(self.dir.join(format!("{name}.out"))).unwrap();
        let child = self
            .command(program)
            .args(args)
            .stdin(Stdio::null())
            .stdout(log.try_clone().unwrap())
            .stderr(log)
            .spawn()
            .unwrap_or_else(|e| panic!("{program}: {e}"));
        self.daemons.push((name, child));
    }

    /// Waits until `done` holds, polling; panics with the logs after `limit`.
    fn wait_for(&self, what: &str, limit: Duration, done: &mut dyn FnMut() -> bool) {
        let start = Instant::now();
        while !done() {
            assert!(
                start.elapsed() < limit,
                "{what}: not after {limit:?}{}",
                self.logs()
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    /// Whether job `id` has tasks pending or running.
    fn queued(&self, id: &str) -> bool {
        !self.run("squeue", &["-h", "-j", id, "-o", "%i"]).is_empty()
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = self
            .command("scancel")
            .args(["--user", "root"])
            .stderr(Stdio::null())
            .status();
        // the newest first: slurmd, slurmctld, munged
        while let Some((_, mut child)) = self.daemons.pop() {
            let pid = child.id().to_string();
            let _ = Command::new("kill").args(["-TERM", &pid]).status();
            let start = Instant::now();
            while child.try_wait().ok().flatten().is_none() {
                if start.elapsed() > Duration::from_secs(10) {
                    let _ = child.kill();
                    let _ = child.wait();
                    break;
                }
                std::thread::sleep(Duration::from_millis(50));
            }
        }
    }
}

/// A port nothing listens on now.
fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

fn start_cluster(dir: &Path) -> Cluster {
    let d = dir.display();
    let host = String::from_utf8(Command::new("hostname").output().unwrap().stdout).unwrap();
    let host = host.trim().split('.').next().unwrap().to_string();
    // MinJobAge: `sbatch --wait` polls every 2 s while below half of it, else up to every 32 s
    let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
    for sub in ["munge", "state", "spool"] {
        std::fs::create_dir_all(dir.join(sub)).unwrap();
    }
    // munge's key, its own: 1024 random bytes, readable by root alone
    let key = dir.join("munge/munge.key");
    let mut bytes = vec![0u8; 1024];
    use std::io::Read;
    std::fs::File::open("/dev/urandom")
        .unwrap()
        .read_exact(&mut bytes)
        .unwrap();
    std::fs::write(&key, bytes).unwrap();
    Command::new("chmod")
        .args(["400", key.to_str().unwrap()])
        .status()
        .unwrap();
    let socket = dir.join("munge/munge.socket");
    let (ctld_port, d_port) = (free_port(), free_port());
    let conf = dir.join("slurm.conf");
    std::fs::write(
        &conf,
        format!(
            "ClusterName=taskilc-test
SlurmctldHost={host}(127.0.0.1)
SlurmctldPort={ctld_port}
SlurmdPort={d_port}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket={socket}
CredType=cred/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
ReturnToService=2
KillWait=2
MinJobAge=4
StateSaveLocation={d}/state
SlurmdSpoolDir={d}/spool
SlurmctldPidFile={d}/slurmctld.pid
SlurmdPidFile={d}/slurmd.pid
SlurmctldLogFile={d}/slurmctld.log
SlurmdLogFile={d}/slurmd.log
NodeName={host} NodeAddr=127.0.0.1 CPUs={cpus} RealMemory=256 State=UNKNOWN
PartitionName=debug Nodes={host} Default=YES MaxTime=INFINITE State=UP
",
            socket = socket.display()
        ),
    )
    .unwrap();
    let mut cluster = Cluster {
        dir: dir.to_path_buf(),
        conf,
        daemons: Vec::new(),
    };
    let arg = |flag: &str, p: &str| format!("--{flag}={d}/munge/{p}");
    cluster.start(
        "munged",
        "munged",
        &[
            "--foreground",
            "--force",
            &arg("key-file", "munge.key"),
            &format!("--socket={}", socket.display()),
            &arg("pid-file", "munged.pid"),
            &format!("--log-file={d}/munged.log"),
            &arg("seed-file", "munged.seed"),
        ],
    );
    cluster.wait_for("munged's socket", Duration::from_secs(10), &mut || {
        socket.exists()
    });
    cluster.start("slurmctld", "slurmctld", &["-D", "-i"]);
    cluster.start("slurmd", "slurmd", &["-D", "-N", &host]);
    cluster.wait_for("the node idle", Duration::from_secs(60), &mut || {
        cluster
            .command("sinfo")
            .args(["-h", "-o", "%t"])
            .output()
            .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "idle")
    });
    cluster
}

#[test]
fn a_real_slurm_array_merges_into_the_unsharded_bytes_and_reruns_one_task_alone() {
    let missing: Vec<&str> = [
        "munged",
        "slurmctld",
        "slurmd",
        "sbatch",
        "squeue",
        "scancel",
    ]
    .into_iter()
    .filter(|p| !on_path(p))
    .collect();
    let root = String::from_utf8_lossy(&Command::new("id").arg("-u").output().unwrap().stdout)
        .trim()
        == "0";
    if !missing.is_empty() || !root {
        eprintln!(
            "skipped: a real Slurm needs munge, slurmctld, slurmd and slurm-client (missing: {}) and root (root: {root}); .ci/run installs them",
            if missing.is_empty() {
                "none".to_string()
            } else {
                missing.join(", ")
            }
        );
        return;
    }
    let started = Instant::now();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let sweep = repo_file("studies/bound.toml");
    let sweep = sweep.to_str().unwrap();
    // the unsharded run
    let o = Command::new(TASKILC)
        .args(["sweep", sweep, "--out", "reference", "--quiet"])
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let reference = dir.join("reference");
    let cluster = start_cluster(dir);
    eprintln!(
        "slurm: node idle after {:.1} s",
        started.elapsed().as_secs_f64()
    );
    let out = |n: &str| dir.join(n).display().to_string();

    // a 4-task array, each task a shard of 4 on one CPU, then the merge
    let id = cluster.run(
        "sbatch",
        &[
            "--parsable",
            "--wait",
            "--array=0-3",
            SCRIPT,
            sweep,
            &out("array"),
            "4",
        ],
    );
    eprintln!(
        "slurm: array {id} done after {:.1} s",
        started.elapsed().as_secs_f64()
    );
    for k in 0..4 {
        assert!(
            dir.join(format!("array/shard-{k}-of-4.json")).exists(),
            "{k}"
        );
    }
    cluster.run(TASKILC, &["sweep", "merge", &out("array")]);
    assert_same_results(&dir.join("array"), &reference);

    // an array whose task 2 is cancelled, mid-run if it is caught running
    let id = cluster.run(
        "sbatch",
        &[
            "--parsable",
            "--array=0-3",
            SCRIPT,
            sweep,
            &out("rerun"),
            "4",
        ],
    );
    let lines = dir.join("rerun/shard-2-of-4.jsonl");
    let manifest = dir.join("rerun/shard-2-of-4.json");
    cluster.wait_for("task 2 started", Duration::from_secs(120), &mut || {
        std::fs::read_to_string(&lines).is_ok_and(|t| t.lines().count() >= 2)
            || manifest.exists()
            || !cluster.queued(&id)
    });
    cluster.run("scancel", &[&format!("{id}_2")]);
    cluster.wait_for("the array's end", Duration::from_secs(120), &mut || {
        !cluster.queued(&id)
    });
    let cut = !manifest.exists();
    eprintln!(
        "slurm: task 2 cancelled {} after {:.1} s",
        if cut {
            "before it finished"
        } else {
            "too late: it had finished"
        },
        started.elapsed().as_secs_f64()
    );
    if cut {
        let o = cluster
            .command(TASKILC)
            .args(["sweep", "merge", &out("rerun")])
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(
            stderr(&o).contains("shards 2 of 4 are missing"),
            "{}",
            stderr(&o)
        );
    }
    // resubmitted alone with a count that contradicts the folder: the task refuses
    let o = cluster
        .command("sbatch")
        .args([
            "--parsable",
            "--wait",
            "--array=2",
            SCRIPT,
            sweep,
            &out("rerun"),
            "8",
        ])
        .output()
        .unwrap();
    assert!(!o.status.success(), "a task of 8 in a folder of 4 ran");
    let id8 = String::from_utf8_lossy(&o.stdout).trim().to_string();
    let log = std::fs::read_to_string(dir.join(format!("slurm-{id8}_2.out"))).unwrap();
    assert!(log.contains("of 4") && log.contains("of 8"), "{log}");
    assert!(!dir.join("rerun/shard-2-of-8.jsonl").exists());
    // resubmitted alone, as Slurm users do: an array of one task, shard 2 of 4
    cluster.run(
        "sbatch",
        &[
            "--parsable",
            "--wait",
            "--array=2",
            SCRIPT,
            sweep,
            &out("rerun"),
            "4",
        ],
    );
    assert!(manifest.exists());
    assert_no_case_twice(&lines);
    cluster.run(TASKILC, &["sweep", "merge", &out("rerun")]);
    assert_same_results(&dir.join("rerun"), &reference);
    drop(cluster);
    eprintln!("slurm: done in {:.1} s", started.elapsed().as_secs_f64());
    // the cluster's folder (slurm.conf, logs, the tasks' output) kept for a look
    if std::env::var_os("TASKILC_SLURM_KEEP").is_some() {
        eprintln!("kept {}", tmp.keep().display());
    }
}
