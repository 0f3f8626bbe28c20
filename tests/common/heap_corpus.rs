//! The corpus the photograph measurement is held to (tests/photo_corpus.rs): each condition
//! of [`HeapPhoto`] at several angles in 20-55 deg, both polarities, alone and in
//! combinations.

use std::path::Path;

use super::heap_photo::*;

/// One picture of the corpus: its name, the heap, and how it is saved.
#[derive(Clone, Debug)]
pub struct Case {
    pub name: String,
    pub photo: HeapPhoto,
    /// JPEG quality; None: PNG.
    pub jpeg_quality: Option<u8>,
}

impl Case {
    /// The file name: the case's name and `.jpg` or `.png`.
    pub fn file_name(&self) -> String {
        match self.jpeg_quality {
            Some(_) => format!("{}.jpg", self.name),
            None => format!("{}.png", self.name),
        }
    }

    /// Render and save into `dir`; the path.
    pub fn write(&self, dir: &Path) -> std::path::PathBuf {
        let path = dir.join(self.file_name());
        let img = self.photo.render();
        match self.jpeg_quality {
            Some(q) => save_jpeg(&img, &path, q),
            None => save_png(&img, &path),
        }
        path
    }
}

/// A light heap (185) on a dark wall (70).
pub fn light(angle_deg: f64) -> HeapPhoto {
    HeapPhoto {
        angle_deg,
        ..HeapPhoto::default()
    }
}

/// A dark heap (70) on a light wall (185).
pub fn dark(angle_deg: f64) -> HeapPhoto {
    HeapPhoto {
        angle_deg,
        heap_level: 70.0,
        wall_level: 185.0,
        ..HeapPhoto::default()
    }
}

/// The corpus: each condition at several angles in 20-55 deg, both polarities, alone and
/// in combinations. Names: `<polarity>-<conditions>-<angle>deg-<q..|png>`.
pub fn corpus() -> Vec<Case> {
    let mut cases = Vec::new();
    let mut add = |stem: &str, photo: HeapPhoto, q: Option<u8>| {
        let seed = cases.len() as u32 + 1;
        let fmt = q.map_or("png".to_string(), |q| format!("q{q}"));
        cases.push(Case {
            name: format!("{stem}-{}deg-{fmt}", photo.angle_deg),
            photo: HeapPhoto { seed, ..photo },
            jpeg_quality: q,
        });
    };
    let table = |p: HeapPhoto, level: f64| HeapPhoto {
        table: Some(level),
        ..p
    };
    let grains = |p: HeapPhoto, density: f64| HeapPhoto {
        grains: density,
        ..p
    };
    let blur = |p: HeapPhoto, sigma: f64| HeapPhoto {
        blur_sigma: sigma,
        ..p
    };
    let tilt = |p: HeapPhoto, deg: f64| HeapPhoto { tilt_deg: deg, ..p };
    let vignette = |p: HeapPhoto, v: f64| HeapPhoto { vignette: v, ..p };
    let shadow = |p: HeapPhoto, side: Side| HeapPhoto {
        shadow: Some(Shadow::on(side)),
        ..p
    };
    let object = |p: HeapPhoto, centre_x: f64, level: f64| HeapPhoto {
        side_object: Some(SideObject {
            centre_x,
            width_px: 40.0,
            height_px: 60.0,
            level,
        }),
        ..p
    };
    // Low contrast: the levels, and the shading, texture and noise scaled with the contrast
    // (so the heap stays visible: its darkest flank is still 40% of the contrast off the
    // wall's brightest blotch).
    let faint = |p: HeapPhoto, heap: f64, wall: f64| {
        let c = (heap - wall).abs();
        HeapPhoto {
            heap_level: heap,
            wall_level: wall,
            shading: 0.2 * c,
            wall_texture: 0.18 * c,
            noise: 0.25 * c,
            ..p
        }
    };
    let plate = |p: HeapPhoto, foot: f64| HeapPhoto {
        plate: Some(Plate::under(foot)),
        ..p
    };

    // Plain: the two polarities, a sharp apex, a rounder top, an off-centre heap.
    add("light-plain", light(20.0), None);
    add("light-plain", light(45.0), Some(90));
    add("dark-plain", dark(30.0), None);
    add("dark-plain", dark(55.0), Some(90));
    add(
        "light-sharp",
        HeapPhoto {
            cap: 0.0,
            ..light(38.0)
        },
        None,
    );
    add(
        "dark-round-top",
        HeapPhoto {
            cap: 0.18,
            ..dark(42.0)
        },
        Some(90),
    );
    add(
        "light-off-centre",
        HeapPhoto {
            centre_x: 330.0,
            ..light(33.0)
        },
        Some(90),
    );

    // Tables: darker and lighter than both heap and wall, and between them.
    add("light-table-darker", table(light(25.0), 40.0), Some(90));
    add("light-table-darker", table(light(40.0), 40.0), Some(75));
    add("light-table-lighter", table(light(30.0), 230.0), Some(90));
    add("light-table-lighter", table(light(50.0), 230.0), None);
    add("light-table-mid", table(light(35.0), 125.0), Some(90));
    add("dark-table-darker", table(dark(35.0), 30.0), Some(90));
    add("dark-table-darker", table(dark(45.0), 30.0), Some(75));
    add("dark-table-lighter", table(dark(20.0), 228.0), None);
    add("dark-table-lighter", table(dark(32.5), 228.0), Some(90));
    add("dark-table-mid", table(dark(40.0), 128.0), Some(90));

    // Textured walls.
    let textured = |p: HeapPhoto| HeapPhoto {
        wall_texture: 25.0,
        ..p
    };
    add("light-textured-wall", textured(light(30.0)), Some(90));
    add("dark-textured-wall", textured(dark(42.0)), Some(90));
    add("dark-textured-wall", textured(dark(24.0)), None);

    // Vignetting.
    add("light-vignette", vignette(light(28.0), 0.35), Some(90));
    add("dark-vignette", vignette(dark(38.0), 0.35), Some(90));
    add("light-vignette-strong", vignette(light(48.0), 0.5), None);

    // Grains on the heap (issue 14: blobs made Otsu measure 25.4 deg for 32.5).
    add("light-grains", grains(light(32.5), 0.6), Some(90));
    add("light-grains-dense", grains(light(25.0), 1.0), None);
    add("dark-grains", grains(dark(35.0), 0.6), Some(90));
    add(
        "dark-grains-bright",
        HeapPhoto {
            grain_level: Some(116.0),
            ..grains(dark(50.0), 0.8)
        },
        Some(90),
    );

    // Shadows on the ground beside a flank.
    add(
        "light-shadow-right",
        shadow(light(30.0), Side::Right),
        Some(90),
    );
    add("dark-shadow-left", shadow(dark(35.0), Side::Left), Some(90));
    add("dark-shadow-right", shadow(dark(25.0), Side::Right), None);
    add(
        "light-shadow-table-darker",
        shadow(table(light(45.0), 40.0), Side::Right),
        Some(90),
    );

    // A box beside the heap on the table.
    add(
        "light-box-table-darker",
        object(table(light(30.0), 40.0), 620.0, 140.0),
        Some(90),
    );
    add(
        "dark-box-table-lighter",
        object(table(dark(40.0), 228.0), 95.0, 110.0),
        Some(90),
    );
    add("light-box", object(light(50.0), 100.0, 185.0), None);

    // Low contrast.
    add(
        "light-low-contrast",
        faint(light(30.0), 150.0, 118.0),
        Some(90),
    );
    add("light-low-contrast", faint(light(45.0), 150.0, 118.0), None);
    add(
        "dark-low-contrast",
        faint(dark(35.0), 118.0, 150.0),
        Some(90),
    );
    add(
        "light-lower-contrast",
        faint(light(27.0), 142.0, 118.0),
        None,
    );
    add(
        "light-lower-contrast",
        faint(light(40.0), 142.0, 118.0),
        Some(95),
    );

    // Blur.
    add("light-blur1", blur(light(35.0), 1.0), Some(90));
    add("dark-blur2", blur(dark(30.0), 2.0), Some(90));
    add("light-blur3", blur(light(50.0), 3.0), None);
    add("dark-blur3", blur(dark(22.0), 3.0), Some(90));

    // A camera tilted from above (a correct measurement corrects it, or refuses).
    add("light-tilt5", tilt(light(35.0), 5.0), Some(90));
    add("dark-tilt7", tilt(dark(30.0), 7.0), Some(90));
    add(
        "light-tilt10-table-darker",
        tilt(table(light(45.0), 40.0), 10.0),
        None,
    );
    add(
        "dark-tilt5-table-lighter",
        tilt(table(dark(25.0), 228.0), 5.0),
        Some(90),
    );

    // JPEG qualities.
    add("light-jpeg", light(40.0), Some(60));
    add("dark-jpeg", dark(27.0), Some(75));
    add("light-jpeg", light(52.0), Some(95));
    add("dark-jpeg", dark(35.0), Some(60));

    // Combinations of two or three.
    add(
        "light-grains-blur2",
        blur(grains(light(32.5), 0.6), 2.0),
        Some(75),
    );
    add(
        "light-table-darker-vignette",
        vignette(table(light(35.0), 40.0), 0.35),
        Some(60),
    );
    add(
        "light-low-contrast-blur1",
        blur(faint(light(38.0), 150.0, 118.0), 1.0),
        Some(95),
    );
    add(
        "light-shadow-grains-table-darker",
        shadow(grains(table(light(30.0), 40.0), 0.6), Side::Right),
        Some(75),
    );
    add(
        "dark-textured-vignette-tilt5",
        tilt(vignette(textured(dark(35.0)), 0.3), 5.0),
        Some(75),
    );
    add(
        "dark-box-shadow",
        shadow(object(dark(45.0), 620.0, 95.0), Side::Left),
        Some(75),
    );
    add(
        "light-low-contrast-grains",
        grains(faint(light(34.0), 150.0, 118.0), 0.5),
        Some(95),
    );
    add(
        "dark-grains-table-lighter",
        grains(table(dark(28.0), 228.0), 0.6),
        Some(60),
    );
    add(
        "dark-blur2-vignette-table-darker",
        vignette(blur(table(dark(48.0), 30.0), 2.0), 0.35),
        Some(75),
    );
    add(
        "light-textured-blur3",
        blur(textured(light(26.0)), 3.0),
        Some(60),
    );
    add(
        "dark-low-contrast-table-mid",
        HeapPhoto {
            shading: 6.0,
            wall_texture: 8.0,
            noise: 8.0,
            ..table(faint(dark(33.0), 105.0, 155.0), 130.0)
        },
        Some(95),
    );
    add(
        "light-vignette-shadow-box",
        object(
            shadow(vignette(light(42.0), 0.35), Side::Right),
            640.0,
            120.0,
        ),
        Some(75),
    );

    // A plate wider than the heap's foot.
    add("light-plate-foot320", plate(light(30.0), 320.0), Some(90));
    add("light-plate-foot360", plate(light(40.0), 360.0), None);
    add("dark-plate-foot320", plate(dark(35.0), 320.0), Some(90));
    add(
        "light-plate-foot340-grains",
        grains(plate(light(45.0), 340.0), 0.5),
        Some(75),
    );
    add(
        "light-plate-foot320-table-darker",
        plate(table(light(28.0), 40.0), 320.0),
        Some(90),
    );

    // The five pictures issue 24 found measured wrong with exit 0, as near as they were
    // told: a light heap on a mid-grey textured wall over a dark table band (profile 0.01
    // deg), a steep light heap on a darker table band (0.0 deg, the band taken as a plate),
    // grains over the heap (25.4 for 32.5), a dark heap with a shadow beside it (33.2 / 22.8
    // for 29.5 / 30), heavy blur (22.3 for 21.1).
    add(
        "issue-light-grey-wall-dark-table",
        HeapPhoto {
            wall_level: 120.0,
            wall_texture: 25.0,
            ..table(light(30.5), 40.0)
        },
        Some(85),
    );
    add(
        "issue-steep-light-dark-table",
        table(light(50.0), 60.0),
        Some(85),
    );
    add("issue-grains", grains(light(32.5), 1.0), Some(85));
    add(
        "issue-dark-shadow",
        shadow(table(dark(30.0), 210.0), Side::Left),
        Some(85),
    );
    add("issue-blur3", blur(light(21.0), 3.0), Some(85));
    cases
}
