//! The step on the GPU: a batch of steps encoded into one compute pass (each step the
//! kernels of `kernels::Kernel` in order, the slot parity swapped), submitted, and the
//! scalars read back and checked at the batch's end (`readback.rs`); a reorder now and then
//! (`reorder.rs`).

use anyhow::anyhow;

use super::kernels::{self, Kernel};
use super::solver::GpuSolver;

/// Steps encoded per submission.
const BATCH: u64 = 200;

impl GpuSolver {
    /// Work items of a kernel: particles, one workgroup (the scan), or one a heap (reduce).
    fn items(&self, k: Kernel) -> u32 {
        match k {
            Kernel::ScanCells => 1,
            // One workgroup a heap.
            Kernel::Reduce => self.gp.n_heaps * k.workgroup_size(),
            _ => self.gp.n,
        }
    }

    pub(super) fn dispatch(&self, pass: &mut wgpu::ComputePass<'_>, k: Kernel) {
        pass.set_pipeline(&self.pipes.pipelines[k as usize]);
        pass.dispatch_workgroups(kernels::groups(self.items(k), k.workgroup_size()), 1, 1);
    }

    /// The counting-sort grid of the active particles (no work unless the list is stale).
    pub(super) fn encode_grid(&self, pass: &mut wgpu::ComputePass<'_>) {
        for k in [
            Kernel::CountCells,
            Kernel::ScanCells,
            Kernel::Scatter,
            Kernel::SortCells,
        ] {
            self.dispatch(pass, k);
        }
    }

    /// Encode `count` steps into one compute pass.
    fn encode_steps(&mut self, pass: &mut wgpu::ComputePass<'_>, count: u64) {
        for _ in 0..count {
            pass.set_bind_group(0, &self.pipes.groups[self.parity], &[]);
            self.dispatch(pass, Kernel::KickDrift);
            // The grid and the list: no work unless kick_drift marked the list stale.
            self.encode_grid(pass);
            self.dispatch(pass, Kernel::BuildList);
            self.dispatch(pass, Kernel::Forces);
            self.dispatch(pass, Kernel::KickHeat);
            self.parity ^= 1;
        }
    }

    /// Seconds per dispatch of one kernel, `count` times in one pass (profiling aid for
    /// `repose bench`; the state is left inconsistent: use a throwaway solver).
    #[doc(hidden)]
    pub fn time_kernel(&mut self, k: Kernel, count: u32) -> anyhow::Result<f64> {
        let t = std::time::Instant::now();
        let mut enc = self.ctx.device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_bind_group(0, &self.pipes.groups[self.parity], &[]);
            for _ in 0..count {
                self.dispatch(&mut pass, k);
            }
        }
        self.ctx.queue.submit([enc.finish()]);
        self.ctx
            .device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| anyhow!("{e}"))?;
        Ok(t.elapsed().as_secs_f64() / count as f64)
    }

    /// Advance `steps` steps; only the scalars come back. Stops with the blow-up message
    /// (as the CPU solver's) or on a contact slot overflow: a run alone's, heap 0's.
    pub fn advance(&mut self, steps: u64) -> anyhow::Result<()> {
        match self.advance_heaps(steps)?.into_iter().next() {
            Some((_, e)) => Err(e),
            None => Ok(()),
        }
    }

    /// Advance every heap that is stepped (`Heap::stepped`) by `steps` steps, then read the
    /// scalars back. The heaps that stopped in these steps (a blow-up, an overflow) are
    /// failed, not stepped again, and come back with their reasons; the error is the
    /// device's (a batch cannot go on).
    pub fn advance_heaps(&mut self, steps: u64) -> anyhow::Result<Vec<(usize, anyhow::Error)>> {
        let mut left = steps;
        while left > 0 {
            let count = left.min(BATCH);
            let mut enc = self.ctx.device.create_command_encoder(&Default::default());
            {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("steps"),
                    timestamp_writes: None,
                });
                self.encode_steps(&mut pass, count);
            }
            self.ctx.queue.submit([enc.finish()]);
            left -= count;
        }
        self.steps += steps;
        let dt = self.params.dt_s;
        for heap in self.heaps.iter_mut().filter(|h| h.stepped()) {
            heap.steps += steps;
            heap.time_s += steps as f64 * dt;
        }
        self.read_scalars()?;
        if let Some(e) = self.ctx.take_error() {
            anyhow::bail!(
                "the GPU reported an error after {} steps of the domain: {e}",
                self.steps
            );
        }
        let mut stopped = Vec::new();
        for h in 0..self.heaps.len() {
            let heap = &mut self.heaps[h];
            if !heap.stepped() {
                continue;
            }
            heap.peak_overlap_ratio = heap
                .peak_overlap_ratio
                .max(heap.last.max_overlap_ratio as f64);
            if let Err(e) = self.check(h) {
                self.heaps[h].failed = true;
                self.write_heap(h);
                stopped.push((h, e));
            }
        }
        if self.reorder_due() {
            self.reorder()?;
        }
        Ok(stopped)
    }
}
