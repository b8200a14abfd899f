//! The memory a command states before it starts (`--max-memory`'s estimate) is an upper bound
//! of what it then uses: the peak resident size of the process, measured by the kernel
//! (`wait4`'s `ru_maxrss`), stays under the estimate.

#![cfg(target_os = "linux")]

use std::process::{Command, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_noisefield");

/// The estimate in bytes: what the command says it would need when `--max-memory` is 1 byte.
fn estimate(args: &[&str]) -> u64 {
    let o = Command::new(BIN)
        .args(args)
        .args(["--max-memory", "1"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    let (_, rest) = err
        .split_once(" (")
        .unwrap_or_else(|| panic!("{args:?}: no estimate in {err}"));
    let (n, _) = rest.split_once(" bytes)").unwrap();
    n.parse().unwrap()
}

/// The peak resident size of one run, in bytes.
#[allow(clippy::zombie_processes)] // reaped by wait4, which also gives its rusage
fn peak(args: &[&str]) -> u64 {
    let child = Command::new(BIN)
        .args(args)
        .arg("-q")
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let mut status = 0;
    // SAFETY: an all-zero rusage is valid; wait4 writes it and reaps this child only.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let pid = unsafe { libc::wait4(child.id() as i32, &mut status, 0, &mut usage) };
    assert_eq!(pid, child.id() as i32);
    assert!(
        libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0,
        "{args:?} failed"
    );
    usage.ru_maxrss as u64 * 1024 // kilobytes on Linux
}

#[test]
fn the_memory_estimate_is_an_upper_bound_of_the_peak() {
    let d = std::env::temp_dir().join(format!("noisefield-memory-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let o = |name: &str| d.join(name).to_string_lossy().into_owned();
    let (npy, png, nm, exr, tif) = (o("a.npy"), o("a.png"), o("nm.png"), o("a.exr"), o("a.tif"));
    let (gif, apng, frames, ball) = (o("a.gif"), o("a.apng"), o("f.npy"), o("s.png"));
    let big = [
        "render",
        "--kind",
        "perlin",
        "--seed",
        "1",
        "-s",
        "2048x2048",
    ];
    let cases: Vec<Vec<&str>> = vec![
        [&big[..], &["-o", &npy]].concat(),
        [&big[..], &["-o", &png]].concat(),
        [&big[..], &["--shade", "--normal-map", &nm, "-o", &png]].concat(),
        [&big[..], &["--bits", "16", "-o", &png]].concat(),
        [&big[..], &["-o", &exr]].concat(),
        [&big[..], &["-o", &tif]].concat(),
        vec![
            "render",
            "--kind",
            "simplex",
            "--dims",
            "3",
            "-s",
            "256x256x64",
            "-o",
            &npy,
        ],
        vec![
            "animate", "--kind", "perlin", "--dims", "3", "-s", "256x256", "--frames", "40", "-o",
            &gif,
        ],
        vec![
            "animate", "--kind", "perlin", "--dims", "3", "-s", "256x256", "--frames", "40", "-o",
            &apng,
        ],
        vec![
            "animate", "--kind", "perlin", "--dims", "3", "-s", "256x256", "--frames", "40", "-o",
            &frames,
        ],
        vec!["solid", "--kind", "perlin", "--size", "1024", "-o", &ball],
    ];
    for args in &cases {
        let (want, have) = (estimate(args), peak(args));
        assert!(
            have <= want,
            "{args:?}: peak {have} bytes, estimate {want} bytes"
        );
    }
    std::fs::remove_dir_all(&d).ok();
}

/// Under an address-space limit, every refused allocation is a message and exit 2, the fill's
/// own (naming the buffer) or the allocator's, never an abort; some limit in the ladder lets
/// the fill through and refuses an encoder's buffer, some refuses the fill.
#[test]
fn out_of_memory_is_a_message_and_exit_2_wherever_it_happens() {
    let d = std::env::temp_dir().join(format!("noisefield-oom-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let out = d.join("x.png");
    let mut refused = 0;
    for limit_kib in (100_000..=400_000).step_by(20_000) {
        let cmd = format!(
            "ulimit -v {limit_kib}; exec '{BIN}' render --kind perlin --seed 1 -s 4096x4096 \
             --max-memory 100G -q -o '{}'",
            out.display()
        );
        let o = Command::new("bash").args(["-c", &cmd]).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        match o.status.code() {
            Some(0) => {}
            Some(2) => {
                assert!(
                    err.contains("out of memory: the system refused")
                        || err.contains("cannot allocate"),
                    "{limit_kib} KiB: {err}"
                );
                refused += 1;
            }
            code => panic!("{limit_kib} KiB: exit {code:?}: {err}"),
        }
    }
    assert!(refused > 0, "no limit of the ladder refused anything");
    std::fs::remove_dir_all(&d).ok();
}
