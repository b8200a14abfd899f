//! Integration tests: run the `noisefield` binary and read its outputs back with independent
//! readers (png, image's GIF decoder, tiff, exr), comparing with the core's own fills.

use noisefield::{Field, Grid};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_noisefield");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("noisefield-cli-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .output()
        .expect("run noisefield")
}

fn ok(args: &[&str]) -> Output {
    let o = run(args);
    assert!(
        o.status.success(),
        "noisefield {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// Run `args`, expecting a usage error (exit 2) whose message contains every `want`; returns
/// the message.
fn refused(args: &[&str], want: &[&str]) -> String {
    let o = run(args);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    for w in want {
        assert!(err.contains(w), "{args:?}: {w:?} not in {err}");
    }
    err
}

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// Minimal .npy reader for the tests (float32, C order).
fn read_npy(path: &Path) -> (Vec<f32>, Vec<usize>) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[..6], b"\x93NUMPY");
    let hl = u16::from_le_bytes([b[8], b[9]]) as usize;
    let h = std::str::from_utf8(&b[10..10 + hl]).unwrap();
    assert!(h.contains("'descr': '<f4'"), "{h}");
    assert!(h.contains("'fortran_order': False"), "{h}");
    let s = &h[h.find("'shape': (").unwrap() + 10..];
    let s = &s[..s.find(')').unwrap()];
    let shape: Vec<usize> = s
        .split(',')
        .filter(|x| !x.trim().is_empty())
        .map(|x| x.trim().parse().unwrap())
        .collect();
    let v: Vec<f32> = b[10 + hl..]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    assert_eq!(v.len(), shape.iter().product::<usize>());
    (v, shape)
}

fn write_npy_f64(path: &Path, data: &[f64], shape: &[usize]) {
    let dims = shape
        .iter()
        .map(|s| s.to_string())
        .collect::<Vec<_>>()
        .join(", ");
    let dims = if shape.len() == 1 {
        format!("({dims},)")
    } else {
        format!("({dims})")
    };
    let mut h = format!("{{'descr': '<f8', 'fortran_order': False, 'shape': {dims}, }}");
    while (10 + h.len() + 1) % 64 != 0 {
        h.push(' ');
    }
    h.push('\n');
    let mut b = b"\x93NUMPY\x01\x00".to_vec();
    b.extend_from_slice(&(h.len() as u16).to_le_bytes());
    b.extend_from_slice(h.as_bytes());
    for v in data {
        b.extend_from_slice(&v.to_le_bytes());
    }
    std::fs::write(path, b).unwrap();
}

const RECIPE: &str =
    r#"{"kind":"perlin","dims":2,"seed":1,"wavelength":16,"fractal":{"type":"fbm","octaves":3}}"#;
const FLAGS: &[&str] = &[
    "--kind",
    "perlin",
    "--seed",
    "1",
    "--wavelength",
    "16",
    "--octaves",
    "3",
];

fn core_fill(recipe: &str, shape: &[usize]) -> Vec<f32> {
    let f = Field::from_json(recipe).unwrap();
    let g = Grid::new(shape).unwrap();
    let mut out = vec![0.0; g.len()];
    f.fill_grid(&g, &mut out).unwrap();
    out
}

fn render(dir: &Path, file: &str, extra: &[&str]) -> PathBuf {
    let out = dir.join(file);
    let mut args = vec!["render"];
    args.extend_from_slice(FLAGS);
    args.extend_from_slice(&["-s", "64x32", "-o", p(&out)]);
    args.extend_from_slice(extra);
    ok(&args);
    out
}

fn decode_png(path: &Path) -> (png::OutputInfo, Vec<u8>) {
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut r = dec.read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size().unwrap()];
    let info = r.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    (info, buf)
}

fn minmax(v: &[f32]) -> (f32, f32) {
    v.iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        })
}

#[test]
fn npy_is_the_core_fill_bit_for_bit() {
    let d = tmp("npy");
    let (v, shape) = read_npy(&render(&d, "a.npy", &[]));
    assert_eq!(shape, vec![32, 64]);
    let want = core_fill(RECIPE, &[64, 32]);
    assert!(v.iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits()));
    // A volume: shape (D, H, W).
    let out = d.join("v.npy");
    ok(&[
        "render",
        "--kind",
        "simplex",
        "--seed",
        "4",
        "--wavelength",
        "8",
        "-s",
        "16x8x4",
        "-o",
        p(&out),
    ]);
    let (v, shape) = read_npy(&out);
    assert_eq!(shape, vec![4, 8, 16]);
    let want = core_fill(
        r#"{"kind":"simplex","dims":3,"seed":4,"wavelength":8}"#,
        &[16, 8, 4],
    );
    assert!(v.iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits()));
}

#[test]
fn png_8_bit_rgb_and_16_bit_grey_read_back() {
    let d = tmp("png");
    let want = core_fill(RECIPE, &[64, 32]);
    let (lo, hi) = minmax(&want);
    let (info, buf) = decode_png(&render(&d, "a.png", &[]));
    assert_eq!((info.width, info.height), (64, 32));
    assert_eq!(info.color_type, png::ColorType::Rgb);
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    for (i, &v) in want.iter().enumerate() {
        let t = (v - lo) / (hi - lo);
        let g = (255.0 * t + 0.5).floor() as u8;
        assert_eq!(&buf[i * 3..i * 3 + 3], &[g, g, g], "pixel {i}");
    }
    let (info, buf) = decode_png(&render(&d, "b.png", &["--bits", "16", "--range", "fixed"]));
    assert_eq!(info.color_type, png::ColorType::Grayscale);
    assert_eq!(info.bit_depth, png::BitDepth::Sixteen);
    for (i, &v) in want.iter().enumerate() {
        let t = (v + 1.0) / 2.0;
        let g = (t * 65535.0 + 0.5).floor() as u16;
        assert_eq!(
            u16::from_be_bytes([buf[2 * i], buf[2 * i + 1]]),
            g,
            "pixel {i}"
        );
    }
    // Colour presets give colour.
    let (_, buf) = decode_png(&render(&d, "c.png", &["--color", "terrain", "--shade"]));
    assert!(buf.chunks(3).any(|c| c[0] != c[1] || c[1] != c[2]));
}

#[test]
fn exr_and_tiff_hold_float32_values() {
    let d = tmp("float");
    let want = core_fill(RECIPE, &[64, 32]);
    let img = exr::prelude::read_first_flat_layer_from_file(render(&d, "a.exr", &[])).unwrap();
    let layer = &img.layer_data;
    assert_eq!((layer.size.0, layer.size.1), (64, 32));
    let ch = &layer.channel_data.list[0];
    assert_eq!(ch.name.to_string(), "Y");
    match &ch.sample_data {
        exr::prelude::FlatSamples::F32(v) => {
            assert!(v.iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits()))
        }
        _ => panic!("EXR channel is not float32"),
    }
    let f = std::fs::File::open(render(&d, "a.tif", &[])).unwrap();
    let mut dec = tiff::decoder::Decoder::new(std::io::BufReader::new(f)).unwrap();
    assert_eq!(dec.dimensions().unwrap(), (64, 32));
    match dec.read_image().unwrap() {
        tiff::decoder::DecodingResult::F32(v) => {
            assert!(v.iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits()))
        }
        _ => panic!("TIFF is not float32"),
    }
}

#[test]
fn raw16_is_little_endian_and_flips() {
    let d = tmp("raw");
    let want = core_fill(RECIPE, &[64, 32]);
    let a = std::fs::read(render(&d, "a.r16", &["--range", "fixed"])).unwrap();
    let b = std::fs::read(render(&d, "b.raw", &["--range", "fixed", "--flip-y"])).unwrap();
    assert_eq!(a.len(), 64 * 32 * 2);
    let q = |v: f32| ((v + 1.0) / 2.0 * 65535.0 + 0.5).floor() as u16;
    for y in 0..32 {
        for x in 0..64 {
            let v = q(want[y * 64 + x]);
            let i = y * 64 + x;
            assert_eq!(u16::from_le_bytes([a[2 * i], a[2 * i + 1]]), v);
            let j = (31 - y) * 64 + x;
            assert_eq!(u16::from_le_bytes([b[2 * j], b[2 * j + 1]]), v);
        }
    }
}

#[test]
fn stdout_gets_only_the_data() {
    let mut args = vec!["render"];
    args.extend_from_slice(FLAGS);
    args.extend_from_slice(&["-s", "16x16", "-o", "-"]);
    let o = ok(&args);
    assert_eq!(&o.stdout[..8], b"\x89PNG\r\n\x1a\n");
    let mut args2 = args.clone();
    args2.extend_from_slice(&["--format", "npy"]);
    let o = ok(&args2);
    assert_eq!(&o.stdout[..6], b"\x93NUMPY");
}

#[test]
fn thread_count_does_not_change_the_output() {
    let d = tmp("threads");
    let mut outs = Vec::new();
    for t in ["1", "2", "7"] {
        let out = d.join(format!("t{t}.npy"));
        ok(&[
            "render",
            "--kind",
            "simplex",
            "--seed",
            "3",
            "--wavelength",
            "20",
            "--octaves",
            "4",
            "--warp",
            "6",
            "-s",
            "301x203",
            "--threads",
            t,
            "-o",
            p(&out),
        ]);
        outs.push(std::fs::read(&out).unwrap());
        let out = d.join(format!("g{t}.png"));
        ok(&[
            "render",
            "--kind",
            "perlin",
            "--seed",
            "3",
            "--octaves",
            "4",
            "-s",
            "130x70",
            "--shade",
            "--color",
            "terrain",
            "--threads",
            t,
            "-o",
            p(&out),
        ]);
        outs.push(std::fs::read(&out).unwrap());
    }
    assert_eq!(outs[0], outs[2]);
    assert_eq!(outs[0], outs[4]);
    assert_eq!(outs[1], outs[3]);
    assert_eq!(outs[1], outs[5]);
}

#[test]
fn sample_matches_the_core_with_gradients() {
    let d = tmp("sample");
    let n = 5000;
    let pts: Vec<f64> = (0..n * 2)
        .map(|i| (i as f64 * 0.7319).sin() * 300.0)
        .collect();
    let inp = d.join("p.npy");
    write_npy_f64(&inp, &pts, &[n, 2]);
    let out = d.join("v.npy");
    let mut args = vec!["sample"];
    args.extend_from_slice(FLAGS);
    args.extend_from_slice(&["--points", p(&inp), "-o", p(&out), "--gradient"]);
    ok(&args);
    let (v, shape) = read_npy(&out);
    assert_eq!(shape, vec![n, 3]);
    let f = Field::from_json(RECIPE).unwrap();
    let mut want = vec![0.0; n];
    let mut grad = vec![0.0; n * 2];
    f.fill_points_gradient(&pts, &mut want, &mut grad).unwrap();
    for i in 0..n {
        assert_eq!(v[i * 3].to_bits(), want[i].to_bits());
        assert_eq!(v[i * 3 + 1].to_bits(), grad[i * 2].to_bits());
        assert_eq!(v[i * 3 + 2].to_bits(), grad[i * 2 + 1].to_bits());
    }
    let out = d.join("w.npy");
    let mut args = vec!["sample"];
    args.extend_from_slice(FLAGS);
    args.extend_from_slice(&["--points", p(&inp), "-o", p(&out)]);
    ok(&args);
    let (v, shape) = read_npy(&out);
    assert_eq!(shape, vec![n]);
    assert!(v.iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits()));
}

#[test]
fn looped_animation_frame_n_equals_frame_0() {
    let d = tmp("loop");
    let out = d.join("a.npy");
    ok(&[
        "animate",
        "--kind",
        "perlin",
        "--dims",
        "3",
        "--seed",
        "3",
        "--wavelength",
        "16",
        "--octaves",
        "3",
        "--loop",
        "--frames",
        "8",
        "--include-end",
        "-s",
        "32x24",
        "-o",
        p(&out),
    ]);
    let (v, shape) = read_npy(&out);
    assert_eq!(shape, vec![9, 24, 32]);
    let fr = |i: usize| &v[i * 768..(i + 1) * 768];
    assert!(
        fr(8)
            .iter()
            .zip(fr(0))
            .all(|(a, b)| a.to_bits() == b.to_bits())
    );
    assert!(
        fr(1).iter().zip(fr(0)).any(|(a, b)| a != b),
        "the animation must move"
    );
    // Any wavelength and frame count: frame N equals frame 0 (to float rounding of the time).
    let out = d.join("b.npy");
    ok(&[
        "animate",
        "--kind",
        "simplex",
        "--dims",
        "4",
        "--seed",
        "5",
        "--wavelength",
        "10",
        "--loop",
        "--cycle",
        "3",
        "--frames",
        "7",
        "--include-end",
        "-s",
        "20x10",
        "-o",
        p(&out),
    ]);
    let (v, shape) = read_npy(&out);
    assert_eq!(shape, vec![8, 10, 20]);
    let fr = |i: usize| &v[i * 200..(i + 1) * 200];
    assert!(fr(7).iter().zip(fr(0)).all(|(a, b)| (a - b).abs() < 1e-5));
    // GIF and APNG: the right number of frames and size.
    let gif = d.join("a.gif");
    ok(&[
        "animate",
        "--seed",
        "1",
        "--loop",
        "--frames",
        "6",
        "-s",
        "24x16",
        "--color",
        "sky",
        "-o",
        p(&gif),
    ]);
    use image::AnimationDecoder;
    let dec = image::codecs::gif::GifDecoder::new(std::io::BufReader::new(
        std::fs::File::open(&gif).unwrap(),
    ))
    .unwrap();
    let frames = dec.into_frames().collect_frames().unwrap();
    assert_eq!(frames.len(), 6);
    assert_eq!(frames[0].buffer().dimensions(), (24, 16));
    let apng = d.join("a.apng");
    ok(&[
        "animate",
        "--seed",
        "1",
        "--loop",
        "--frames",
        "5",
        "-s",
        "24x16",
        "-o",
        p(&apng),
    ]);
    let r = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&apng).unwrap()))
        .read_info()
        .unwrap();
    let ac = r.info().animation_control().expect("animated PNG");
    assert_eq!(ac.num_frames, 5);
    assert_eq!((r.info().width, r.info().height), (24, 16));
}

#[test]
fn mp4_without_ffmpeg_says_so() {
    let d = tmp("mp4");
    let o = Command::new(BIN)
        .args([
            "animate",
            "--seed",
            "1",
            "--frames",
            "2",
            "-s",
            "8x8",
            "-o",
            p(&d.join("a.mp4")),
        ])
        .env("PATH", p(&d))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("ffmpeg") && e.contains(".gif") && e.contains(".apng"),
        "{e}"
    );
}

#[test]
fn solid_textures_render() {
    let d = tmp("solid");
    for shape in ["sphere", "cube"] {
        let out = d.join(format!("{shape}.png"));
        ok(&[
            "solid",
            "--kind",
            "perlin",
            "--seed",
            "2",
            "--wavelength",
            "1",
            "--octaves",
            "3",
            "--shape",
            shape,
            "--effect",
            "marble",
            "-s",
            "64",
            "-o",
            p(&out),
        ]);
        let (info, buf) = decode_png(&out);
        assert_eq!((info.width, info.height), (64, 64));
        // The centre pixel is on the object and lit; the corner is the backdrop.
        let c = (32 * 64 + 32) * 3;
        assert!(buf[c] as u32 + buf[c + 1] as u32 + buf[c + 2] as u32 > 120);
        assert!(buf[0] < 60);
    }
}

#[test]
fn toml_and_json_recipes_agree() {
    let d = tmp("toml");
    let j = d.join("r.json");
    let t = d.join("r.toml");
    std::fs::write(&j, RECIPE).unwrap();
    std::fs::write(
        &t,
        "kind = \"perlin\"\ndims = 2\nseed = 1\nwavelength = 16\n[fractal]\ntype = \"fbm\"\noctaves = 3\n",
    )
    .unwrap();
    let (a, b) = (d.join("a.npy"), d.join("b.npy"));
    ok(&["render", p(&j), "-s", "40x30", "-o", p(&a)]);
    ok(&["render", p(&t), "-s", "40x30", "-o", p(&b)]);
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    // A flag overrides the file's key.
    let c = d.join("c.npy");
    ok(&[
        "render",
        p(&j),
        "--octaves",
        "1",
        "-s",
        "40x30",
        "-o",
        p(&c),
    ]);
    assert_ne!(std::fs::read(&a).unwrap(), std::fs::read(&c).unwrap());
}

#[test]
fn random_seed_is_printed() {
    let d = tmp("seed");
    let o = ok(&["render", "-s", "8x8", "-o", p(&d.join("a.png"))]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("seed") && e.contains("--seed"), "{e}");
    let o = ok(&["render", "-q", "-s", "8x8", "-o", p(&d.join("b.png"))]);
    assert!(o.stderr.is_empty());
}

#[test]
fn info_reports_version_and_simd() {
    let o = ok(&["info"]);
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(
        s.contains(env!("CARGO_PKG_VERSION")) && s.contains("scalar (reference)"),
        "{s}"
    );
}

#[test]
fn gallery_writes_every_file_its_index_names() {
    let d = tmp("gallery");
    let out = d.join("g");
    ok(&["gallery", p(&out), "--quick", "-q"]);
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    let srcs: Vec<&str> = html
        .split("src=\"")
        .skip(1)
        .map(|s| &s[..s.find('"').unwrap()])
        .collect();
    assert_eq!(srcs, noisefield_cli::gallery::figure_files());
    assert!(srcs.len() >= 30, "{}", srcs.len());
    for s in &srcs {
        let f = out.join(s);
        let b = std::fs::read(&f).unwrap_or_else(|_| panic!("{s} is missing"));
        if s.ends_with(".png") {
            let (info, _) = decode_png(&f);
            assert!(info.width >= 16 && info.height >= 16, "{s}");
        } else {
            assert_eq!(&b[..4], b"GIF8", "{s}");
        }
    }
    // Every figure of the lecture is there, by topic.
    for topic in [
        "White noise",
        "white noise",
        "pink noise",
        "lattice over screen space",
        "latticeNoise",
        "lerpNoise",
        "smerpNoise",
        "S-curve",
        "repeats",
        "without repeats",
        "Lattice noise in 2D",
        "Smooth noise in 2D",
        "diminishing wavelengths",
        "sky",
        "terrain",
        "starting wavelength",
        "Tileable",
        "solid texture",
        "animation",
        "Every kind",
        "Every fractal",
        "Domain warp",
        "Marble",
        "Wood",
        "Hillshaded",
    ] {
        assert!(html.contains(topic), "index.html lacks {topic}");
    }
}

/// Every bad input: exit code 2, a message naming the problem, never a panic.
#[test]
fn bad_inputs_exit_2_and_name_the_problem() {
    let d = tmp("bad");
    let bad_json = d.join("bad.json");
    std::fs::write(&bad_json, "{\"kind\": \"perlin\",").unwrap();
    let unknown = d.join("unknown.json");
    std::fs::write(&unknown, r#"{"kind": "perlin", "octaves": 3}"#).unwrap();
    let bad_toml = d.join("bad.toml");
    std::fs::write(&bad_toml, "kind = perlin").unwrap();
    let garbage = d.join("g.npy");
    std::fs::write(&garbage, b"not numpy at all").unwrap();
    let pts3 = d.join("p3.npy");
    write_npy_f64(&pts3, &[0.0; 9], &[3, 3]);
    let o = |f: &str| d.join(f).to_str().unwrap().to_string();
    let cases: Vec<(Vec<String>, Vec<&str>)> = vec![
        (
            vec![
                "render".into(),
                "--octaves".into(),
                "40".into(),
                "-o".into(),
                o("a.png"),
            ],
            vec!["--octaves", "fractal.octaves", "40", "1 to 32"],
        ),
        (
            vec![
                "render".into(),
                "--kind".into(),
                "plasma".into(),
                "-o".into(),
                o("a.png"),
            ],
            vec!["--kind", "plasma", "perlin"],
        ),
        (
            vec![
                "render".into(),
                "--dims".into(),
                "5".into(),
                "-o".into(),
                o("a.npy"),
            ],
            vec!["dims", "5", "1 to 4"],
        ),
        (
            vec!["render".into(), "-o".into(), o("a.jpg")],
            vec![".jpg", ".png"],
        ),
        (
            vec![
                "render".into(),
                "-s".into(),
                "100000x100000".into(),
                "-o".into(),
                o("a.png"),
            ],
            vec!["--max-memory", "GiB"],
        ),
        (
            vec![
                "render".into(),
                "-s".into(),
                "256x256".into(),
                "--max-memory".into(),
                "64KiB".into(),
                "-o".into(),
                o("a.png"),
            ],
            vec!["--max-memory", "KiB"],
        ),
        (
            vec![
                "render".into(),
                "--max-memory".into(),
                "lots".into(),
                "-o".into(),
                o("a.png"),
            ],
            vec!["--max-memory", "lots"],
        ),
        (
            vec![
                "render".into(),
                "--color".into(),
                "0:#zzzzzz,1:#ffffff".into(),
                "-o".into(),
                o("a.png"),
            ],
            vec!["--color", "#zzzzzz"],
        ),
        (
            vec![
                "render".into(),
                "--color".into(),
                "plasma".into(),
                "-o".into(),
                o("a.png"),
            ],
            vec!["--color", "plasma", "terrain"],
        ),
        (
            vec![
                "render".into(),
                "-s".into(),
                "0x5".into(),
                "-o".into(),
                o("a.png"),
            ],
            vec!["--size", "width", "0"],
        ),
        (
            vec![
                "render".into(),
                "-s".into(),
                "5xq".into(),
                "-o".into(),
                o("a.png"),
            ],
            vec!["--size", "height"],
        ),
        (
            vec![
                "render".into(),
                "--bits".into(),
                "12".into(),
                "-o".into(),
                o("a.png"),
            ],
            vec!["--bits", "12"],
        ),
        (
            vec![
                "render".into(),
                "--period".into(),
                "4,4,4".into(),
                "-o".into(),
                o("a.png"),
            ],
            vec!["period", "3 entries"],
        ),
        (
            vec![
                "render".into(),
                "--octaves".into(),
                "3".into(),
                "--jitter".into(),
                "0.9".into(),
                "-o".into(),
                o("a.png"),
            ],
            vec!["--jitter", "0.9", "0 to 0.5"],
        ),
        (
            vec![
                "render".into(),
                "--wavelength=-3".into(),
                "-o".into(),
                o("a.png"),
            ],
            vec!["wavelength", "-3"],
        ),
        (
            vec![
                "render".into(),
                "--warp-octaves".into(),
                "2".into(),
                "-o".into(),
                o("a.png"),
            ],
            vec!["--warp"],
        ),
        (
            vec![
                "render".into(),
                "--origin".into(),
                "1,2,3".into(),
                "-o".into(),
                o("a.png"),
            ],
            vec!["--origin", "3"],
        ),
        (
            vec!["render".into(), "--shade".into(), "-o".into(), o("a.exr")],
            vec!["--shade"],
        ),
        (
            vec![
                "render".into(),
                "-s".into(),
                "8x8x8".into(),
                "-o".into(),
                o("a.png"),
            ],
            vec!["volume", ".npy"],
        ),
        (
            vec![
                "render".into(),
                "--threads".into(),
                "0".into(),
                "-o".into(),
                o("a.png"),
            ],
            vec!["--threads", "0"],
        ),
        (
            vec!["render".into(), o("missing.json"), "-o".into(), o("a.png")],
            vec!["missing.json", "cannot read"],
        ),
        (
            vec![
                "render".into(),
                bad_json.to_str().unwrap().into(),
                "-o".into(),
                o("a.png"),
            ],
            vec!["bad.json", "JSON"],
        ),
        (
            vec![
                "render".into(),
                unknown.to_str().unwrap().into(),
                "-o".into(),
                o("a.png"),
            ],
            vec!["unknown.json", "octaves"],
        ),
        (
            vec![
                "render".into(),
                bad_toml.to_str().unwrap().into(),
                "-o".into(),
                o("a.png"),
            ],
            vec!["bad.toml", "TOML"],
        ),
        (
            vec!["render".into(), "-o".into(), o("no/such/dir/a.png")],
            vec![],
        ),
        (
            vec![
                "sample".into(),
                "--points".into(),
                o("none.npy"),
                "-o".into(),
                o("v.npy"),
            ],
            vec!["--points", "none.npy"],
        ),
        (
            vec![
                "sample".into(),
                "--points".into(),
                garbage.to_str().unwrap().into(),
                "-o".into(),
                o("v.npy"),
            ],
            vec!["--points", "NUMPY"],
        ),
        (
            vec![
                "sample".into(),
                "--dims".into(),
                "2".into(),
                "--points".into(),
                pts3.to_str().unwrap().into(),
                "-o".into(),
                o("v.npy"),
            ],
            vec!["3 coordinates", "2D"],
        ),
        (
            vec![
                "sample".into(),
                "--dims".into(),
                "3".into(),
                "--fractal".into(),
                "ridged".into(),
                "--gradient".into(),
                "--points".into(),
                pts3.to_str().unwrap().into(),
                "-o".into(),
                o("v.npy"),
            ],
            vec!["--gradient", "ridged"],
        ),
        (
            vec![
                "animate".into(),
                "--frames".into(),
                "0".into(),
                "-o".into(),
                o("a.gif"),
            ],
            vec!["--frames", "0"],
        ),
        (
            vec![
                "animate".into(),
                "--fps".into(),
                "0".into(),
                "-o".into(),
                o("a.gif"),
            ],
            vec!["--fps", "0"],
        ),
        (
            vec![
                "animate".into(),
                "--dims".into(),
                "2".into(),
                "-o".into(),
                o("a.gif"),
            ],
            vec!["--dims", "3 or 4"],
        ),
        (
            vec!["animate".into(), "-o".into(), o("a.avi")],
            vec![".avi", ".gif"],
        ),
        (
            vec![
                "solid".into(),
                "-s".into(),
                "3".into(),
                "-o".into(),
                o("s.png"),
            ],
            vec!["--size", "3", "8 to 8192"],
        ),
        (
            vec![
                "solid".into(),
                "--dims".into(),
                "2".into(),
                "-o".into(),
                o("s.png"),
            ],
            vec!["--dims"],
        ),
        (vec!["frobnicate".into()], vec!["frobnicate"]),
    ];
    for (args, needles) in cases {
        let out = Command::new(BIN).args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        let expect = if args.iter().any(|a| a.contains("no/such/dir")) {
            1
        } else {
            2
        };
        assert_eq!(out.status.code(), Some(expect), "{args:?}: {err}");
        assert!(
            !err.contains("panicked") && !err.contains("internal error"),
            "{args:?}: {err}"
        );
        for n in needles {
            assert!(err.contains(n), "{args:?}: `{n}` not in: {err}");
        }
        assert!(out.stdout.is_empty(), "{args:?} wrote to stdout");
    }
}

/// With an `ffmpeg` on PATH, the raw RGB frames are piped to it (a stand-in records them).
#[test]
fn mp4_pipes_frames_to_ffmpeg() {
    let d = tmp("mp4fake");
    let bin = d.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    let fake = bin.join("ffmpeg");
    // The last argument is the output file; stdin carries the frames.
    std::fs::write(
        &fake,
        "#!/bin/sh\nfor a in \"$@\"; do out=\"$a\"; done\ncat > \"$out\"\n",
    )
    .unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    let out = d.join("a.mp4");
    let path = format!("{}:{}", p(&bin), std::env::var("PATH").unwrap_or_default());
    let o = Command::new(BIN)
        .args([
            "animate",
            "--seed",
            "1",
            "--frames",
            "3",
            "-s",
            "10x6",
            "-o",
            p(&out),
        ])
        .env("PATH", path)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read(&out).unwrap().len(), 3 * 10 * 6 * 3);
}

#[test]
fn gallery_does_not_depend_on_the_thread_count() {
    let d = tmp("gallery-threads");
    let (a, b) = (d.join("a"), d.join("b"));
    ok(&["gallery", p(&a), "--quick", "-q", "--threads", "1"]);
    ok(&["gallery", p(&b), "--quick", "-q", "--threads", "3"]);
    for f in noisefield_cli::gallery::figure_files() {
        assert_eq!(
            std::fs::read(a.join(&f)).unwrap(),
            std::fs::read(b.join(&f)).unwrap(),
            "{f} differs between 1 and 3 threads"
        );
    }
}

/// --shade and --normal-map use the core's analytic gradient through `noisefield_image::color`.
#[test]
fn shading_and_normal_maps_come_from_the_analytic_gradient() {
    use noisefield_image::color;
    let d = tmp("shade");
    let (img, nm) = (d.join("s.png"), d.join("n.png"));
    let mut args = vec!["render"];
    args.extend_from_slice(FLAGS);
    args.extend_from_slice(&[
        "-s", "48x20", "--color", "terrain", "--shade", "--relief", "20",
    ]);
    args.extend_from_slice(&["--normal-map", p(&nm), "-o", p(&img)]);
    ok(&args);
    let f = Field::from_json(RECIPE).unwrap();
    let g = Grid::new(&[48, 20]).unwrap();
    let mut v = vec![0.0; g.len()];
    let mut grad = vec![0.0; g.len() * 2];
    f.fill_grid_gradient(&g, &mut v, &mut grad).unwrap();
    let (lo, hi) = minmax(&v);
    let rgb = color::colorize(&v, lo, hi, &color::Gradient::preset("terrain").unwrap());
    let shade = color::hillshade(&grad, 2, 20.0, color::DEFAULT_LIGHT);
    let want: Vec<u8> = color::shade_rgb(&rgb, &shade, 0.35)
        .into_iter()
        .flatten()
        .collect();
    assert_eq!(decode_png(&img).1, want);
    let want: Vec<u8> = color::normal_map(&grad, 2, 20.0)
        .into_iter()
        .flatten()
        .collect();
    assert_eq!(decode_png(&nm).1, want);
}

/// A recipe file without `seed` means the recipe default (0), as in every other front end.
#[test]
fn recipe_file_without_seed_is_seed_0() {
    let d = tmp("seed0");
    let r = d.join("r.json");
    std::fs::write(&r, r#"{"kind": "value", "wavelength": 8}"#).unwrap();
    let out = d.join("a.npy");
    let o = ok(&["render", p(&r), "-s", "16x8", "-o", p(&out)]);
    assert!(
        o.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let want = core_fill(r#"{"kind": "value", "dims": 2, "wavelength": 8}"#, &[16, 8]);
    let (v, _) = read_npy(&out);
    assert!(v.iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits()));
}

/// Bad recipe input on the command line and in files is refused (exit 2) with the flag or key,
/// the value and what is allowed, never silently replaced by a default.
#[test]
fn bad_recipe_input_is_refused_with_the_key() {
    let d = tmp("bad-input");
    let out = d.join("x.npy");
    let write = |name: &str, text: &str| {
        let f = d.join(name);
        std::fs::write(&f, text).unwrap();
        f
    };
    let files = [
        (
            write("trail.json", r#"{"kind":"perlin"} garbage"#),
            "allowed one JSON object",
        ),
        (
            write("dup.json", r#"{"kind":"perlin","kind":"value"}"#),
            "`kind` appears twice",
        ),
        (
            write("arr.json", r#"{"kind":"perlin","fractal":["ridged",3]}"#),
            "fractal",
        ),
        (write("nokind.toml", ""), "`kind` is missing"),
        (
            write("inf.toml", "kind = \"perlin\"\nwavelength = inf\n"),
            "wavelength",
        ),
        (
            write("date.toml", "kind = \"perlin\"\nseed = 1979-05-27\n"),
            "date-time",
        ),
        (
            write(
                "bigseed.toml",
                "kind = \"perlin\"\nseed = 9223372036854775808\n",
            ),
            "TOML integers stop at 9223372036854775807",
        ),
        (
            write("choice.json", r#"{"kind":"perlin","interp":3}"#),
            "recipe key `interp` is 3; allowed \"lerp\"",
        ),
        (
            write("long.json", r#"{"kind":"perlin","wavelength":1e300}"#),
            "`wavelength` is 1e300; allowed 1e-9 to 1e12",
        ),
    ];
    for (f, want) in &files {
        let o = run(&["render", p(f), "-s", "8x8", "-o", p(&out)]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{}: {err}", f.display());
        assert!(err.contains(want), "{}: {err}", f.display());
    }
    for (flag, value) in [
        ("--wavelength", "inf"),
        ("--frequency", "nan"),
        ("--gain", "nan"),
        ("--hurst", "inf"),
        ("--fractal-offset", "inf"),
        ("--warp-frequency", "nan"),
    ] {
        let mut args = vec!["render", "--kind", "perlin", flag, value];
        if flag.starts_with("--warp-") {
            args.extend(["--warp", "4"]);
        }
        args.extend(["-s", "8x8", "-o", p(&out)]);
        let o = run(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{flag} {value}: {err}");
        assert!(
            err.contains(flag) && err.contains("finite"),
            "{flag} {value}: {err}"
        );
    }
    // A fractal value that is not an object is not dropped when --octaves adds to it.
    let f = write("junk.json", r#"{"kind":"perlin","fractal":7}"#);
    refused(
        &[
            "render",
            p(&f),
            "--octaves",
            "3",
            "-s",
            "8x8",
            "-o",
            p(&out),
        ],
        &["--octaves", "fractal"],
    );
    assert!(!out.exists(), "nothing is written for a refused recipe");
}

/// Every output is checked before any work: a bad `-o` leaves an existing `--normal-map` file
/// as it was.
#[test]
fn a_bad_output_path_replaces_no_other_output() {
    let d = tmp("bad-output");
    let nm = d.join("nm.png");
    std::fs::write(&nm, b"keep").unwrap();
    let bad = d.join("no-such-folder").join("x.png");
    let o = run(&[
        "render",
        "--kind",
        "perlin",
        "-s",
        "16x16",
        "--normal-map",
        p(&nm),
        "-o",
        p(&bad),
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("does not exist"), "{err}");
    assert_eq!(std::fs::read(&nm).unwrap(), b"keep");
}

/// `-o -` into a pipe whose reader has gone is an error (exit 1), not a silent success.
#[test]
fn a_closed_pipe_on_stdout_is_an_error() {
    // 1 MiB of .npy: more than a pipe holds, so the write meets the closed end.
    let cmd = format!(
        "set -o pipefail; '{BIN}' render --kind perlin -s 512x512 -o - --format npy | true"
    );
    let o = Command::new("bash").args(["-c", &cmd]).output().unwrap();
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("writing to stdout"));
}

/// Argument messages give the allowed range in the user's terms.
#[test]
fn argument_messages_name_the_allowed_range() {
    let d = tmp("args");
    let o = run(&["animate", "--frames", "-1", "-o", p(&d.join("a.gif"))]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("allowed 1 to 10000") && !err.contains("4294967295"),
        "{err}"
    );
    // A negative step runs an axis backwards; it is a value, not a flag.
    let a = d.join("a.npy");
    let b = d.join("b.npy");
    ok(&[
        "render",
        "--kind",
        "value",
        "--seed",
        "1",
        "-s",
        "9x1",
        "--origin",
        "8,0",
        "--step",
        "-1,1",
        "-o",
        p(&a),
    ]);
    ok(&[
        "render",
        "--kind",
        "value",
        "--seed",
        "1",
        "-s",
        "9x1",
        "-o",
        p(&b),
    ]);
    let (va, _) = read_npy(&a);
    let (mut vb, _) = read_npy(&b);
    vb.reverse();
    assert_eq!(va, vb);
    // Memory limits up to just under 16 EiB, in every unit the message names.
    ok(&[
        "--max-memory",
        "2PiB",
        "render",
        "--kind",
        "value",
        "-s",
        "4x4",
        "-o",
        p(&a),
    ]);
    ok(&[
        "--max-memory",
        "15EiB",
        "render",
        "--kind",
        "value",
        "-s",
        "4x4",
        "-o",
        p(&a),
    ]);
    let o = run(&["--max-memory", "16EiB", "render", "-s", "4x4", "-o", p(&a)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("just under 16 EiB"));
}

/// A fill larger than the machine's memory is refused with exit 2 and a message, not aborted.
#[test]
fn a_fill_larger_than_memory_is_refused() {
    // Under the kernel's heuristic (0) or strict (2) overcommit, a 4 TB request fails at once;
    // with overcommit always on (1) it would be granted and the fill would start.
    let mode = std::fs::read_to_string("/proc/sys/vm/overcommit_memory").unwrap_or_default();
    if mode.trim() == "1" {
        eprintln!("skipped: vm.overcommit_memory = 1 grants any allocation");
        return;
    }
    let d = tmp("oom");
    let out = d.join("x.npy");
    let args = [
        "--max-memory",
        "15EiB",
        "render",
        "--kind",
        "value",
        "--seed",
        "1",
        "-s",
        "1000000x1000000",
        "-o",
        p(&out),
    ];
    refused(&args, &["cannot allocate", "not enough memory"]);
    assert!(!out.exists());
}

/// A gradient the recipe cannot give is a usage error (exit 2) that says why.
#[test]
fn an_unsupported_gradient_is_a_usage_error() {
    let d = tmp("unsupported-gradient");
    let pts = d.join("pts.npy");
    write_npy_f64(&pts, &[0.5, 0.25, 3.0, 4.0], &[2, 2]);
    let out = d.join("v.npy");
    let args = [
        "sample",
        "--kind",
        "cellular",
        "--points",
        p(&pts),
        "-o",
        p(&out),
        "--gradient",
    ];
    refused(&args, &["gradient", "cellular"]);
}

/// A tiling image that is not a whole number of periods says so (it would show a seam where
/// tiles meet), and `--strict` refuses it; a whole number of periods says nothing.
#[test]
fn a_tile_that_is_not_whole_periods_is_named() {
    let d = tmp("tile-seam");
    let out = d.join("t.png");
    let base = [
        "render", "--kind", "perlin", "--seed", "1", "-w", "128", "--period", "4",
    ];
    let o = ok(&[&base[..], &["-s", "500x512", "-o", p(&out)]].concat());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("axis x") && err.contains("seam") && err.contains("512 samples"),
        "{err}"
    );
    refused(
        &[
            &base[..],
            &["-s", "500x512", "--strict", "-o", p(&d.join("s.png"))],
        ]
        .concat(),
        &["--strict", "axis x", "seam"],
    );
    assert!(!d.join("s.png").exists());
    let o = ok(&[&base[..], &["-s", "512x1024", "--strict", "-o", p(&out)]].concat());
    assert!(
        o.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A size too large for any machine is named as the number it is, not as "not a number".
#[test]
fn an_overflowing_size_is_named_as_given() {
    let d = tmp("big-size");
    refused(
        &[
            "render",
            "-s",
            "99999999999999999999x2",
            "-o",
            p(&d.join("a.npy")),
        ],
        &["width is 99999999999999999999; allowed 1 to 1048576"],
    );
}
