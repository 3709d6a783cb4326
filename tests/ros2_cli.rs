//! The ROS 2 command line end to end: `pile serve-sim` and `pile run --robot ros2` as two
//! processes talking DDS over loopback, against `pile run` of the same scene and seed in one
//! process; and the failures a user meets (nothing serving, a bad scene, a bad config), each a
//! clear message and exit 1 within a bounded time. Every child is killed if a test fails.

use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Child, Command, ExitStatus, Output, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use serde_json::Value;

const PILE: &str = env!("CARGO_BIN_EXE_pile");
const SCENE: &str = "scenes/demo.toml";
const SEED: &str = "3";
/// A 12-item training heap: an episode long enough to kill its robot in the middle.
const HEAP: &str = "scenes/train_heap_6.toml";
/// Fixed pushing: pushes and grasps, and at 320 x 240 it does not depend on the likelihood
/// model (trained at 640 x 480), so the episode ends by counting every item.
const STRATEGY: &str = "strategies/fixed.pile";

/// Domain ids of this process: `base`, `base + 1` and `base + 2` (other ROS 2 tests use
/// other ranges).
fn domains() -> (u16, u16, u16) {
    let base = 160 + (std::process::id() % 13) as u16 * 3;
    (base, base + 1, base + 2)
}

fn temp_dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pile-ros2-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Kills the child if the test fails before it exits by itself.
struct Guard(Child);

impl Drop for Guard {
    fn drop(&mut self) {
        if let Ok(None) = self.0.try_wait() {
            let _ = self.0.kill();
            let _ = self.0.wait();
        }
    }
}

impl Guard {
    fn wait(&mut self, limit: Duration, what: &str) -> ExitStatus {
        let end = Instant::now() + limit;
        loop {
            if let Some(status) = self.0.try_wait().expect("wait") {
                return status;
            }
            assert!(Instant::now() < end, "{what} still running after {limit:?}");
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}

/// Runs `pile args` on `domain`, killed (and the test failed) after `limit`.
fn pile(args: &[&str], domain: u16, limit: Duration) -> (Output, Duration) {
    let t = Instant::now();
    let child = Command::new(PILE)
        .args(args)
        .env("ROS_DOMAIN_ID", domain.to_string())
        .env("NO_COLOR", "1")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn pile");
    let mut guard = Guard(child);
    // Read both pipes on threads so that a chatty child never blocks on a full pipe.
    let read = |r: Box<dyn std::io::Read + Send>| {
        std::thread::spawn(move || {
            let mut buf = Vec::new();
            let mut r = r;
            let _ = r.read_to_end(&mut buf);
            buf
        })
    };
    let out = read(Box::new(guard.0.stdout.take().unwrap()));
    let err = read(Box::new(guard.0.stderr.take().unwrap()));
    let status = guard.wait(limit, &format!("pile {}", args.join(" ")));
    let output = Output {
        status,
        stdout: out.join().unwrap(),
        stderr: err.join().unwrap(),
    };
    (output, t.elapsed())
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn summary(o: &Output) -> Value {
    let out = text(&o.stdout);
    let line = out.lines().last().unwrap_or_default();
    serde_json::from_str(line)
        .unwrap_or_else(|e| panic!("no JSON summary ({e}): {out}\n{}", text(&o.stderr)))
}

fn trace(path: &PathBuf) -> Vec<Value> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// What a run must have in common with the same run in process: every target, plan and
/// evaluation, every observation's units, every grasp's finger signal; and the robot time of
/// each observation, apart. Ground truth (Table I classes, lost items) exists only in process.
fn comparable(events: &[Value]) -> Vec<(Value, f64)> {
    // The simulator in process looks at the arrangement slot after a grasp whose fingers
    // closed fully, charged as one observation; a ROS 2 robot cannot look there (finger
    // closure alone counts). Robot times are compared without the looks.
    let observe = events
        .iter()
        .find(|e| e["event"] == "observe")
        .map_or(0.0, |e| e["time"].as_f64().unwrap());
    let mut looks = 0.0;
    events
        .iter()
        .filter_map(|e| {
            let mut e = e.clone();
            let o = e.as_object_mut().unwrap();
            let mut time = 0.0;
            match o["event"].as_str().unwrap() {
                "lost" | "end" => return None,
                // Ground truth is the simulator's alone.
                "grasp" => {
                    o.remove("truth");
                    if o.remove("looked").is_some_and(|l| l == true) {
                        looks += observe;
                    }
                }
                "observe" => time = o.remove("time").unwrap().as_f64().unwrap() - looks,
                _ => {}
            }
            Some((e, time))
        })
        .collect()
}

#[test]
fn serve_sim_and_run_over_dds_count_as_in_process() {
    let (domain, _, _) = domains();
    let dir = temp_dir();
    let (local_trace, remote_trace) = (dir.join("local.jsonl"), dir.join("remote.jsonl"));
    let common = [
        "run", STRATEGY, "--scene", SCENE, "--seed", SEED, "--json", "--quiet",
    ];

    let mut args = common.to_vec();
    args.extend(["--downscale", "2", "--trace", local_trace.to_str().unwrap()]);
    let (local, took) = pile(&args, domain, Duration::from_secs(120));
    assert!(local.status.success(), "{}", text(&local.stderr));
    let local_summary = summary(&local);
    eprintln!("in process: {took:?}");

    // One capture per observation, one goal per action: exactly what serve-sim must see.
    let actions = local_summary["pushes"].as_u64().unwrap()
        + local_summary["grasp_attempts"].as_u64().unwrap();
    let requests = (1 + 2 * actions).to_string();
    let serve = Command::new(PILE)
        .args([
            "serve-sim",
            "--scene",
            SCENE,
            "--seed",
            SEED,
            "--downscale",
            "2",
        ])
        .args(["--max-requests", &requests, "--max-seconds", "150"])
        .env("ROS_DOMAIN_ID", domain.to_string())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn serve-sim");
    let mut serve = Guard(serve);
    let (tx, rx) = mpsc::channel();
    let stdout = serve.0.stdout.take().unwrap();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            let _ = tx.send(line);
        }
    });
    let ready = rx
        .recv_timeout(Duration::from_secs(60))
        .expect("serve-sim prints a ready line");
    assert!(ready.starts_with("serve-sim: ready"), "{ready}");
    assert!(
        ready.contains(&format!("on ROS domain {domain}:")),
        "ROS_DOMAIN_ID is honoured: {ready}"
    );
    assert!(ready.contains("320 x 240"), "{ready}");

    let mut args = common.to_vec();
    args.extend(["--robot", "ros2", "--robot-config", "ros2/serve-sim.toml"]);
    args.extend(["--trace", remote_trace.to_str().unwrap()]);
    let t = Instant::now();
    let (remote, _) = pile(&args, domain, Duration::from_secs(120));
    eprintln!("over DDS: {:?}", t.elapsed());
    assert!(
        remote.status.success(),
        "{}\n{}",
        text(&remote.stdout),
        text(&remote.stderr)
    );
    let remote_summary = summary(&remote);

    for key in ["counted", "grasp_attempts", "pushes", "cycles", "end"] {
        assert_eq!(remote_summary[key], local_summary[key], "{key}");
    }
    assert!(local_summary["counted"].as_u64().unwrap() > 0);
    assert_eq!(local_summary["end"], "done", "{local_summary}");
    // No ground truth on a robot: no items, no Table I classes.
    assert_eq!(remote_summary["items"], 0);
    assert_eq!(local_summary["items"], 5);

    let (l, r) = (
        comparable(&trace(&local_trace)),
        comparable(&trace(&remote_trace)),
    );
    assert_eq!(l.len(), r.len());
    for ((a, ta), (b, tb)) in l.iter().zip(&r) {
        assert_eq!(a, b);
        // Robot time travels as a ROS stamp (whole nanoseconds).
        assert!((ta - tb).abs() < 1e-6, "{a}: {ta} vs {tb}");
    }

    // serve-sim handled exactly the requests of the run and stopped on its limit.
    let status = serve.wait(Duration::from_secs(20), "serve-sim");
    assert!(status.success(), "serve-sim: {status}");
    let last = rx
        .recv_timeout(Duration::from_secs(5))
        .expect("a last line");
    assert_eq!(
        last,
        format!("serve-sim: stopped after {requests} requests (--max-requests)")
    );
}

#[test]
fn a_run_with_nothing_serving_fails_with_a_timeout_not_a_hang() {
    let (_, domain, _) = domains();
    let dir = temp_dir();
    let on_demand = dir.join("on_demand.toml");
    std::fs::write(
        &on_demand,
        "preset = \"serve-sim\"\n[timeouts]\nconnect = 2\n",
    )
    .unwrap();
    let streaming = dir.join("streaming.toml");
    std::fs::write(&streaming, "[timeouts]\nconnect = 2\nimage = 2\n").unwrap();
    for (config, needle) in [
        (
            &on_demand,
            format!("no capture service `/pile/capture` on ROS domain {domain} after 2s"),
        ),
        (
            &streaming,
            "colour image, depth image, camera info timed out after 2s".to_string(),
        ),
    ] {
        let args = [
            "run",
            STRATEGY,
            "--robot",
            "ros2",
            "--robot-config",
            config.to_str().unwrap(),
            "--json",
        ];
        let (out, took) = pile(&args, domain, Duration::from_secs(30));
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(err.contains(&needle), "{needle}: {err}");
        // The episode ended cleanly: its summary says so.
        assert_eq!(summary(&out)["end"], "error");
        assert!(took < Duration::from_secs(20), "{took:?}");
    }
}

#[test]
fn bad_input_is_a_clear_error() {
    let (domain, _, _) = domains();
    let dir = temp_dir();
    let bad_scene = dir.join("bad_scene.toml");
    std::fs::write(&bad_scene, "name = \"x\"\n[pile\n").unwrap();
    let bad_config = dir.join("bad_robot.toml");
    std::fs::write(&bad_config, "colour_topic = \"/x\"\n").unwrap();
    let missing = dir.join("missing.toml");
    let cases: Vec<(Vec<&str>, String)> = vec![
        (
            vec!["serve-sim", "--scene", missing.to_str().unwrap()],
            "missing.toml".into(),
        ),
        (
            vec!["serve-sim", "--scene", bad_scene.to_str().unwrap()],
            "bad_scene.toml".into(),
        ),
        (
            vec!["serve-sim", "--scene", SCENE, "--downscale", "3"],
            "--downscale must be 1, 2 or 4".into(),
        ),
        (
            vec!["serve-sim", "--scene", SCENE, "--max-seconds=-1"],
            "--max-seconds -1".into(),
        ),
        (
            vec![
                "serve-sim",
                "--scene",
                SCENE,
                "--robot-config",
                bad_config.to_str().unwrap(),
            ],
            "bad_robot.toml: TOML parse error at line 1".into(),
        ),
        (
            vec![
                STRATEGY,
                "--robot",
                "ros2",
                "--robot-config",
                bad_config.to_str().unwrap(),
            ],
            "bad_robot.toml: TOML parse error at line 1".into(),
        ),
        (vec![STRATEGY], "--robot sim needs --scene FILE".into()),
        (
            vec![STRATEGY, "--robot", "ros2", "--downscale", "2"],
            "give it to `pile serve-sim`".into(),
        ),
    ];
    for (args, needle) in cases {
        let mut full = Vec::new();
        if args[0] != "serve-sim" {
            full.push("run");
        }
        full.extend(args.iter().copied());
        let (out, _) = pile(&full, domain, Duration::from_secs(30));
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{full:?}: {err}");
        assert!(err.contains(&needle), "{full:?}: {needle}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

/// The robot dies mid-run (serve-sim killed with SIGKILL, so its DDS participant says no
/// goodbye and discovery keeps it for about a minute): the run reports it within its accept,
/// feedback, image and cancel limits, not after the 60 s push timeout.
#[test]
fn a_robot_that_dies_mid_run_is_reported_within_seconds() {
    let (_, _, domain) = domains();
    let dir = temp_dir();
    let config = dir.join("short_limits.toml");
    std::fs::write(
        &config,
        "preset = \"serve-sim\"\n[timeouts]\nconnect = 2\nimage = 2\naccept = 2\nfeedback = 1\ncancel = 1\n",
    )
    .unwrap();
    let serve = Command::new(PILE)
        .args([
            "serve-sim",
            "--scene",
            HEAP,
            "--seed",
            SEED,
            "--max-seconds",
            "120",
        ])
        .env("ROS_DOMAIN_ID", domain.to_string())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("spawn serve-sim");
    let mut serve = Guard(serve);
    let mut lines = BufReader::new(serve.0.stdout.take().unwrap()).lines();
    let ready = lines.next().expect("a ready line").unwrap();
    assert!(ready.starts_with("serve-sim: ready"), "{ready}");

    let args: Vec<String> = [
        "run",
        "strategies/adaptive.pile",
        "--robot",
        "ros2",
        "--robot-config",
        config.to_str().unwrap(),
        "--json",
        "--quiet",
    ]
    .map(String::from)
    .into();
    let client = std::thread::spawn(move || {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        pile(&args, domain, Duration::from_secs(90))
    });
    // Mid-run: a 12-item heap at 640 x 480 takes adaptive interaction about ten seconds.
    std::thread::sleep(Duration::from_secs(3));
    if client.is_finished() {
        let (out, _) = client.join().unwrap();
        panic!(
            "the run ended before serve-sim died: {}\n{}",
            text(&out.stdout),
            text(&out.stderr)
        );
    }
    serve.0.kill().expect("kill serve-sim");
    let killed = Instant::now();
    let _ = serve.0.wait();
    let (out, _) = client.join().unwrap();
    let noticed = killed.elapsed();
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(summary(&out)["end"], "error", "{err}");
    // Before: `push timed out after 60s` (plus the cancel). Now the longest path is a goal
    // sent to the dead robot: 2 s for the goal response and 1 s for the cancel.
    assert!(noticed < Duration::from_secs(15), "{noticed:?}: {err}");
    eprintln!("noticed after {noticed:?}: {err}");
}
