//! trace.csv: chosen particles (and their contacts) every N steps.
//!
//! One row per particle (`kind = particle`) with position, velocity, angular velocity,
//! force, torque, temperature and net heat rate; one row per contact of a traced particle
//! (`kind = contact`, `partner` = the other particle's id, or `wall<N>`) with overlap,
//! normal and tangential force. Columns that do not apply are empty.

use std::io::Write;
use std::path::Path;

use super::Checkpoint;
use crate::image::AtomicFile;

pub const HEADER: &str = "t_s,kind,id,partner,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s,\
fx_n,fy_n,fz_n,tx_n_m,ty_n_m,tz_n_m,temperature_k,heat_w,heat_density_w_m3,overlap_m,normal_force_n,tangential_force_n";

/// A trace being written: into a temporary file, moved into place by [`Trace::finish`] (a
/// run that fails before then leaves no trace.csv).
pub struct Trace {
    w: AtomicFile,
    ids: Option<Vec<u32>>,
    contacts: bool,
}

impl Trace {
    pub fn create(path: &Path, ids: Option<Vec<u32>>, contacts: bool) -> anyhow::Result<Self> {
        let mut w = AtomicFile::create(path)?;
        writeln!(w, "{HEADER}").map_err(|e| w.write_failed(e))?;
        Ok(Trace { w, ids, contacts })
    }

    /// One record of the state `c` (a checkpoint: a copy of the solver's state).
    pub fn record(&mut self, c: &Checkpoint) -> anyhow::Result<()> {
        self.rows(c).map_err(|e| self.w.write_failed(e).into())
    }

    fn rows(&mut self, c: &Checkpoint) -> std::io::Result<()> {
        let t = c.time_s;
        for (i, p) in c.particles.iter().enumerate() {
            if let Some(ids) = &self.ids {
                if !ids.contains(&p.id) {
                    continue;
                }
            }
            let l = c.loads.get(i).copied().unwrap_or_default();
            let vol = 4.0 / 3.0 * std::f64::consts::PI * p.radius.powi(3);
            writeln!(
                self.w,
                "{t:.9e},particle,{},,{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},,,",
                p.id, p.pos.x, p.pos.y, p.pos.z, p.vel.x, p.vel.y, p.vel.z, p.omega.x, p.omega.y, p.omega.z,
                l.force.x, l.force.y, l.force.z, l.torque.x, l.torque.y, l.torque.z, p.temp, l.heat_w, l.heat_w / vol
            )?;
            if self.contacts {
                for (a, b, k) in &c.contacts {
                    let other = if *a == p.id {
                        b
                    } else if *b == p.id {
                        a
                    } else {
                        continue;
                    };
                    writeln!(
                        self.w,
                        "{t:.9e},contact,{},{},,,,,,,,,,,,,,,,,,,{:e},{:e},{:e}",
                        p.id, other, k.overlap_m, k.normal_n, k.tangential_n
                    )?;
                }
                for k in c.wall_contacts.get(i).into_iter().flatten() {
                    writeln!(
                        self.w,
                        "{t:.9e},contact,{},wall{},,,,,,,,,,,,,,,,,,,{:e},{:e},{:e}",
                        p.id, k.partner, k.overlap_m, k.normal_n, k.tangential_n
                    )?;
                }
            }
        }
        Ok(())
    }

    /// Flush and move into place.
    pub fn finish(self) -> anyhow::Result<()> {
        Ok(self.w.commit()?)
    }
}
