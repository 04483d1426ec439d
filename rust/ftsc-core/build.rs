//! Whether this build's vector copies may use hardware gathers: they do not when
//! the workspace's `.cargo/config.toml` applied LLVM's `prefer-no-gather` tuning
//! (the cfg `ftsc_gathers` is set otherwise). `simulation/dispatch.rs` needs to
//! know: the AVX-512 copy with gathers is slower than the AVX2 copy on CPUs whose
//! gathers are slow, without them it is the fastest.

fn main() {
    println!("cargo::rustc-check-cfg=cfg(ftsc_gathers)");
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rerun-if-env-changed=CARGO_ENCODED_RUSTFLAGS");
    let flags = std::env::var("CARGO_ENCODED_RUSTFLAGS").unwrap_or_default();
    // "-C target-feature=+a,+b" arrives as one or two flags; the last mention wins
    let last = flags
        .split(['\x1f', ','])
        .filter_map(|f| {
            let f = f.trim_start_matches("-C").trim_start_matches("target-feature=");
            match f {
                "+prefer-no-gather" => Some(true),
                "-prefer-no-gather" => Some(false),
                _ => None,
            }
        })
        .next_back();
    if last != Some(true) {
        println!("cargo::rustc-cfg=ftsc_gathers");
    }
}
