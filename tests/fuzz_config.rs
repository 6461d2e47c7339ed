//! A generated corpus of broken experiment and study files: every bundled file mutated many
//! times (a field removed, a value made negative, zero, huge, tiny, or of the wrong type). The
//! parser and validation must never panic, and every refusal must name a field path; a sample
//! of the refusals goes through the binary, which must exit 2 and name the same field.

mod common;

use rheo::config::ConfigError;
use rheo::experiment::Protocol;
use serde_json::{json, Value};
use std::path::Path;

/// xorshift64*: a deterministic corpus.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// Every path to a value in `v` (object keys and array indices).
fn paths(v: &Value, prefix: Vec<Value>, out: &mut Vec<Vec<Value>>) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                let mut p = prefix.clone();
                p.push(json!(k));
                out.push(p.clone());
                paths(x, p, out);
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                let mut p = prefix.clone();
                p.push(json!(i));
                out.push(p.clone());
                paths(x, p, out);
            }
        }
        _ => {}
    }
}

fn get_mut<'a>(v: &'a mut Value, path: &[Value]) -> &'a mut Value {
    path.iter().fold(v, |v, k| match k {
        Value::String(s) => &mut v[s.as_str()],
        Value::Number(n) => &mut v[n.as_u64().unwrap() as usize],
        _ => unreachable!(),
    })
}

const REPLACEMENTS: [&str; 14] = [
    "-1",
    "0",
    "1e300",
    "-1e300",
    "1e-300",
    "18446744073709551615",
    "3.5",
    "\"text\"",
    "[]",
    "{}",
    "null",
    "true",
    "[1e308, 1e308, 1e308]",
    "-0.0",
];

/// One mutation of `base`.
fn mutate(base: &Value, rng: &mut Rng) -> Value {
    let mut v = base.clone();
    for _ in 0..1 + rng.below(2) {
        // Paths of the value as the last mutation left it.
        let mut all = Vec::new();
        paths(&v, Vec::new(), &mut all);
        if all.is_empty() {
            break;
        }
        let path = &all[rng.below(all.len())];
        let (last, parent) = path.split_last().unwrap();
        if rng.below(4) == 0 {
            if let (Value::Object(m), Value::String(k)) = (get_mut(&mut v, parent), last) {
                m.remove(k);
                continue;
            }
        }
        let r: Value = serde_json::from_str(REPLACEMENTS[rng.below(REPLACEMENTS.len())]).unwrap();
        *get_mut(&mut v, path) = r;
    }
    v
}

fn field(e: &ConfigError) -> Option<String> {
    e.field().map(str::to_string)
}

/// Mutations of each protocol file: parse + validate never panics; a refusal names a field.
#[test]
fn mutated_experiment_files_are_refused_by_field_and_never_panic() {
    let files = [
        ("saos.json", Protocol::Saos),
        ("saos_3d.json", Protocol::Saos),
        ("droplet_static.json", Protocol::StaticDroplet),
        ("droplet_static_3d.json", Protocol::StaticDroplet),
        ("droplet_oscillating.json", Protocol::OscillatingDroplet),
        ("droplet_oscillating_45.json", Protocol::OscillatingDroplet),
        ("droplet_oscillating_hex.json", Protocol::OscillatingDroplet),
        ("droplet_adami.json", Protocol::OscillatingDroplet),
        ("droplet_oscillating_3d.json", Protocol::OscillatingDroplet),
        ("taylor_green.json", Protocol::TaylorGreen),
        ("film.json", Protocol::Film),
        ("film_pif_pismf.json", Protocol::Film),
    ];
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let (mut refused, mut accepted) = (0, 0);
    let mut sample = Vec::new();
    for (name, protocol) in files {
        let base: Value =
            serde_json::from_str(&std::fs::read_to_string(common::bundled(name)).unwrap()).unwrap();
        for _ in 0..400 {
            let v = mutate(&base, &mut rng);
            let got = std::panic::catch_unwind(|| protocol.parse(&v, "<fuzz>", Path::new(".")));
            let result = got.unwrap_or_else(|_| panic!("{name}: panicked on {v}"));
            match result {
                Ok(_) => accepted += 1,
                Err(e) => {
                    let f =
                        field(&e).unwrap_or_else(|| panic!("{name}: no field in `{e}` for {v}"));
                    assert!(!f.is_empty(), "{name}: empty field in `{e}`");
                    refused += 1;
                    if sample.len() < 40 && rng.below(20) == 0 {
                        sample.push((protocol, v, f));
                    }
                }
            }
        }
    }
    println!("{refused} refused, {accepted} accepted");
    assert!(
        refused > 1000,
        "the corpus hardly breaks anything: {refused}"
    );
    // Through the binary: exit code 2, the field named, no output folder.
    for (protocol, v, f) in sample {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("e.json");
        std::fs::write(&file, v.to_string()).unwrap();
        let out = dir.path().join("out");
        let o = common::rheo(&[
            protocol.command(),
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{v}: {err}");
        assert!(err.contains(&f), "{v}: `{f}` not in {err}");
        assert!(!out.exists());
    }
}

/// Mutations of the study and map files (in a copy of the experiments folder, so their
/// relative paths hold): never a panic, always a field.
#[test]
fn mutated_study_and_map_files_are_refused_by_field_and_never_panic() {
    let dir = tempfile::tempdir().unwrap();
    for e in std::fs::read_dir(format!("{}/experiments", env!("CARGO_MANIFEST_DIR"))).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "json") {
            std::fs::copy(&p, dir.path().join(p.file_name().unwrap())).unwrap();
        }
    }
    let mut rng = Rng(0xD1B5_4A32_D192_ED03);
    type Loader = fn(&Path) -> Result<(), ConfigError>;
    let loaders: [(&str, Loader, usize); 3] = [
        (
            "convergence.json",
            |p| rheo::config::study::load_convergence(p).map(|_| ()),
            150,
        ),
        (
            "stability.json",
            |p| rheo::config::study::load_stability(p).map(|_| ()),
            150,
        ),
        (
            "pif_map.json",
            |p| rheo::config::map::load_map(p).map(|_| ()),
            60,
        ),
    ];
    let mut refused = 0;
    for (name, load, n) in loaders {
        let base: Value =
            serde_json::from_str(&std::fs::read_to_string(dir.path().join(name)).unwrap()).unwrap();
        for k in 0..n {
            let v = mutate(&base, &mut rng);
            let f = dir.path().join(format!("mutant_{k}_{name}"));
            std::fs::write(&f, v.to_string()).unwrap();
            let got = std::panic::catch_unwind(|| load(&f));
            match got.unwrap_or_else(|_| panic!("{name}: panicked on {v}")) {
                Ok(()) => {}
                Err(e) => {
                    assert!(
                        field(&e).is_some_and(|f| !f.is_empty()),
                        "{name}: no field in `{e}`"
                    );
                    refused += 1;
                }
            }
        }
    }
    assert!(refused > 100, "{refused}");
}
