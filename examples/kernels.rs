//! Per-kernel time on this adapter: `cargo run --release --example kernels [SCENE]`.
//! Each kernel is timed alone (one dispatch, submit to idle) right after a full step.
fn main() -> anyhow::Result<()> {
    let scene = std::env::args()
        .nth(1)
        .unwrap_or("scenes/bench/box-20k.toml".into());
    let (_, p) = repose::scene::load(std::path::Path::new(&scene), &[])?;
    let mut g = repose::gpu::GpuSolver::new(repose::gpu::GpuContext::new()?, p)?;
    g.advance(5)?;
    for k in repose::gpu::kernels::Kernel::ALL {
        let mut best = f64::INFINITY;
        for _ in 0..3 {
            g.advance(1)?;
            best = best.min(g.time_kernel(k, 1)?);
        }
        println!("{:12} {:8.3} ms", k.name(), 1e3 * best);
    }
    let t = std::time::Instant::now();
    g.advance(20)?;
    println!(
        "full step    {:8.3} ms",
        1e3 * t.elapsed().as_secs_f64() / 20.0
    );
    Ok(())
}
