//! Per-kernel time on this adapter: `cargo run --release --example kernels [SCENE [K]]`,
//! with K copies of the scene as one batch's heaps (default 1). Each kernel is timed as 100
//! dispatches in one pass right after a full step.
fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let scene = args.next().unwrap_or("scenes/bench/box-20k.toml".into());
    let k: usize = args.next().map_or(Ok(1), |a| a.parse())?;
    let (_, p) = repose::scene::load(std::path::Path::new(&scene), &[])?;
    let cpu = repose::physics::Solver::new(p).map_err(|e| anyhow::anyhow!(e))?;
    let copies: Vec<_> = (0..k).map(|_| &cpu).collect();
    let mut g = repose::gpu::GpuSolver::from_states(repose::gpu::GpuContext::new()?, &copies)?;
    g.advance(5)?;
    for kernel in repose::gpu::kernels::Kernel::ALL {
        let mut best = f64::INFINITY;
        for _ in 0..3 {
            g.advance(1)?;
            best = best.min(g.time_kernel(kernel, 100)?);
        }
        println!("{:12} {:8.3} ms", kernel.name(), 1e3 * best);
    }
    let t = std::time::Instant::now();
    g.advance(200)?;
    println!(
        "full step    {:8.3} ms",
        1e3 * t.elapsed().as_secs_f64() / 200.0
    );
    Ok(())
}
