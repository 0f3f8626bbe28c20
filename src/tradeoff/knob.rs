//! The knobs of a tradeoff: what each variant set changes from the reference, its name on
//! the command line and in the folders, the unit of its values, and how its error is set
//! against the reference's (paired or independent).

/// One thing a variant changes from the reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Knob {
    /// The time step, as a fraction of the Rayleigh time (`super::DT_FRACTIONS`).
    Dt,
    /// Young's modulus softened (`super::MODULUS_FACTORS`).
    Modulus,
    /// Every settle stage's still speed loosened (`super::settle::STILL_SPEED_FACTORS`).
    Settle,
    /// Every settle stage's hold time shortened (`super::settle::HOLD_FACTORS`).
    Hold,
    /// The reference's scene on the GPU backend (`super::backend`).
    Backend,
    /// The neighbour skin (`super::SKIN_DIAMETERS`).
    Skin,
    /// The base and cylinder scaled, the fill with them (`super::size::HEAP_SIZE_FACTORS`).
    HeapSize,
    /// The particles coarse-grained (`super::size::PARTICLE_SIZE_FACTORS`).
    ParticleSize,
    /// The silhouette pixel (`super::remeasure::PIXEL_MM`): a re-measure, no new runs.
    Pixel,
    /// The number of view azimuths (`super::remeasure::AZIMUTH_COUNTS`): a re-measure.
    Azimuths,
}

/// How a variant's error gets its standard error.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SeKind {
    /// Two independent sets of seeds: sqrt(sd_ref^2 / N_ref + sd^2 / N).
    #[default]
    Independent,
    /// The same states seed by seed: the sample sd of the per-seed differences over sqrt N.
    Paired,
}

impl SeKind {
    pub fn name(self) -> &'static str {
        match self {
            SeKind::Independent => "independent",
            SeKind::Paired => "paired",
        }
    }
}

impl Knob {
    pub const ALL: [Knob; 10] = [
        Knob::Dt,
        Knob::Modulus,
        Knob::Settle,
        Knob::Hold,
        Knob::Backend,
        Knob::Skin,
        Knob::HeapSize,
        Knob::ParticleSize,
        Knob::Pixel,
        Knob::Azimuths,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Knob::Dt => "dt",
            Knob::Modulus => "modulus",
            Knob::Settle => "settle",
            Knob::Hold => "hold",
            Knob::Backend => "backend",
            Knob::Skin => "skin",
            Knob::HeapSize => "heap_size",
            Knob::ParticleSize => "particle_size",
            Knob::Pixel => "pixel",
            Knob::Azimuths => "azimuths",
        }
    }

    /// A size knob: its variants are other heaps, for which the reference is no truth;
    /// reported by their own spread (`super::convergence`), not as cheaper methods.
    pub fn sizes(self) -> bool {
        matches!(self, Knob::HeapSize | Knob::ParticleSize)
    }

    /// The knob measures the reference's final states again instead of running a sweep.
    pub fn remeasures(self) -> bool {
        matches!(self, Knob::Pixel | Knob::Azimuths)
    }

    /// Whether the variant's seed-`s` heap is the reference's seed-`s` heap, so that the
    /// error is paired seed by seed. The re-measures measure the very reference states; the
    /// skin's runs are the reference's to the bit (the skin changes only which pairs are
    /// listed, not the forces), so pairing shows that their differences are exactly 0.
    /// Every other knob simulates anew, and a heap is chaotic: from the same fill a changed
    /// step, material, settle criterion or summation order (the GPU) ends in another heap,
    /// no closer to the reference's seed-`s` heap than to any other, so those take the
    /// independent formula.
    pub fn se_kind(self) -> SeKind {
        match self {
            Knob::Pixel | Knob::Azimuths | Knob::Skin => SeKind::Paired,
            Knob::Dt
            | Knob::Modulus
            | Knob::Settle
            | Knob::Hold
            | Knob::Backend
            | Knob::HeapSize
            | Knob::ParticleSize => SeKind::Independent,
        }
    }

    /// What the knob's values are, for tables and charts.
    pub fn unit(self) -> &'static str {
        match self {
            Knob::Dt => "dt / T_R",
            Knob::Modulus => "E / E_reference",
            // Factors on the reference's own values: the stages have different ones (the
            // study's heap stills its fill at 5 mm/s and its run-off at 2 mm/s), and each is
            // scaled from its own, so one m/s or s value would name only one stage.
            Knob::Settle => "still speed / the reference's (every settle stage)",
            Knob::Hold => "hold time / the reference's (every settle stage)",
            Knob::Backend => "backend (0 = CPU, 1 = GPU)",
            Knob::Skin => "skin / largest diameter",
            Knob::HeapSize => "base diameter / the reference's",
            Knob::ParticleSize => "particle diameter / the reference's",
            Knob::Pixel => "pixel (mm)",
            Knob::Azimuths => "view azimuths",
        }
    }

    /// The knob's values spread over decades: its chart takes a log x axis (the hold's
    /// 0.25-1 is less than one, and a log axis would label none of its values).
    pub fn log_axis(self) -> bool {
        matches!(
            self,
            Knob::Modulus | Knob::Settle | Knob::Pixel | Knob::Azimuths
        )
    }

    /// The knob of this name (a sweep folder's, a variant's).
    pub fn from_name(name: &str) -> Option<Knob> {
        Knob::ALL.into_iter().find(|k| k.name() == name)
    }

    /// `dt,modulus` as given to `--knobs`.
    pub fn parse_list(s: &str) -> anyhow::Result<Vec<Knob>> {
        let knobs = s
            .split(',')
            .map(str::trim)
            .filter(|k| !k.is_empty())
            .map(|k| {
                Knob::from_name(k).ok_or_else(|| {
                    anyhow::anyhow!(
                        "--knobs {k}: expected a list of {}",
                        Knob::ALL.map(Knob::name).join(", ")
                    )
                })
            })
            .collect::<anyhow::Result<Vec<Knob>>>()?;
        // A knob twice would run and report each of its rows twice.
        for (i, k) in knobs.iter().enumerate() {
            anyhow::ensure!(
                !knobs[..i].contains(k),
                "--knobs {s}: {} is named twice",
                k.name()
            );
        }
        Ok(knobs)
    }
}
