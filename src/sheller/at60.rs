//! The AT60-type peanut sheller (the paper's Figure 11): dimensions with their reasoning, and
//! the program that turns them into the part meshes under `meshes/at60/` (millimetres).
//!
//! Frame: the drum axis is the y axis (horizontal) through the origin, from y = 0 to y = L;
//! gravity along −z; angles around the axis are measured from +x towards +z.

use crate::error::Result;
use crate::field_check::{above, positive, within, Checked, Interval};
use crate::geometry::mesh_builder::MeshBuilder;
use crate::Vec3;
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};
use std::path::{Path, PathBuf};

/// Dimensions of the sheller, mm (angles in degrees).
///
/// Small Chinese peanut shellers of the AT60 / 6BH-60 class (3 kW motor at 1440 rpm, a few
/// hundred kg/h) have a rasp-bar drum of about 300 mm over the bars turning at 250–450 rpm
/// over a round-bar or slotted concave. The defaults follow that class, except the drum
/// length: the real drum is about 400 mm long; 150 mm is a slice long enough for 50 pods of
/// 19 mm, which keeps the default run within minutes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct At60Dimensions {
    /// Drum length L along the axis: a 150 mm slice of a ≈400 mm drum (see above).
    pub drum_length: f64,
    /// Radius of the drum's core cylinder: 130 mm.
    pub drum_core_radius: f64,
    /// Radius over the scraper bars: 150 mm (a 300 mm drum).
    pub drum_tip_radius: f64,
    /// Number of scraper bars: 6.
    pub bar_count: usize,
    /// Tangential width of a scraper bar: 12 mm.
    pub bar_width: f64,
    /// Radial gap between the bar tips and the concave: 12 mm — less than the pods' width
    /// (12.5 mm mean, 11.75 mm at the low end), so bars press pods against the concave, and more
    /// than a kernel's thickness (≈8 mm), so freed kernels are not crushed.
    pub clearance: f64,
    /// Angular span of the concave under the drum: 150° (the lower arc, symmetric about −z).
    pub concave_span: f64,
    /// Width of the concave's longitudinal bars (tangential): 6 mm.
    pub concave_bar_width: f64,
    /// Radial thickness of the concave bars: 5 mm.
    pub concave_bar_thickness: f64,
    /// Gap between concave bars: 10 mm — passes kernels (≈8 mm thick) and shell fragments,
    /// holds whole pods (smallest dimension ≈12.5 mm).
    pub concave_gap: f64,
    /// Tangential width of the feed inlet in the upper cover: 70 mm (three to four pods side
    /// by side).
    pub inlet_width: f64,
    /// Position of the inlet centre on the cover: 60°, on the side where the bars go down
    /// (the drum turns from the top towards +x), so a bar that strikes a falling pod drives it
    /// down the cover towards the concave. At 100°, just past the top where the bars still
    /// rise, the bars threw pods back up through the inlet and out of the open hopper
    /// (docs/validation.md, the sheller).
    pub inlet_angle: f64,
    /// Height of the feed hopper above the cover: 120 mm.
    pub hopper_height: f64,
    /// Whether the hopper is closed at its top: yes. The lid stands for the column of pods
    /// that fills a working hopper: a pod the bars fling up through the inlet falls back
    /// instead of leaving the machine (without it, pods left through the open top, docs/validation.md).
    /// The feed inserts pods below it.
    pub hopper_lid: bool,
    /// Vertical distance from the drum axis down to the vibrating screen's centre: 220 mm.
    pub screen_depth: f64,
    /// Length of the vibrating screen (along x): 500 mm.
    pub screen_length: f64,
    /// Downward slope of the screen towards +x: 5°.
    pub screen_slope: f64,
}

impl Default for At60Dimensions {
    fn default() -> Self {
        At60Dimensions {
            drum_length: 150.0,
            drum_core_radius: 130.0,
            drum_tip_radius: 150.0,
            bar_count: 6,
            bar_width: 12.0,
            clearance: 12.0,
            concave_span: 150.0,
            concave_bar_width: 6.0,
            concave_bar_thickness: 5.0,
            concave_gap: 10.0,
            inlet_width: 70.0,
            inlet_angle: 60.0,
            hopper_height: 120.0,
            hopper_lid: true,
            screen_depth: 220.0,
            screen_length: 500.0,
            screen_slope: 5.0,
        }
    }
}

/// Segments of a full circle in the generated cylinders.
const SEGMENTS: usize = 96;

impl At60Dimensions {
    /// Inner radius of the concave and cover, mm.
    pub fn concave_radius(&self) -> f64 {
        self.drum_tip_radius + self.clearance
    }

    /// Checks the dimensions.
    pub fn validate(&self) -> Checked {
        for (f, v) in [
            ("drum_length", self.drum_length),
            ("drum_core_radius", self.drum_core_radius),
            ("bar_width", self.bar_width),
            ("clearance", self.clearance),
            ("concave_bar_width", self.concave_bar_width),
            ("concave_bar_thickness", self.concave_bar_thickness),
            ("concave_gap", self.concave_gap),
            ("inlet_width", self.inlet_width),
            ("hopper_height", self.hopper_height),
            ("screen_length", self.screen_length),
        ] {
            positive(f, v)?;
        }
        above(
            "drum_tip_radius",
            self.drum_tip_radius,
            "drum_core_radius",
            self.drum_core_radius,
        )?;
        within(
            "concave_span",
            self.concave_span,
            Interval::Open(0.0, 300.0),
        )?;
        above(
            "screen_depth",
            self.screen_depth,
            "the depth of the concave's underside",
            self.concave_radius() + self.concave_bar_thickness,
        )
    }

    /// The rotor: core cylinder, end disks over the bar tips, and `bars` scraper bars.
    pub fn drum(&self, bars: usize) -> MeshBuilder {
        let l = self.drum_length;
        let mut m = MeshBuilder::cylinder_y(
            (0.0, 0.0),
            self.drum_core_radius,
            (0.0, l),
            (0.0, TAU),
            SEGMENTS,
        );
        m.append(&MeshBuilder::annulus_y(
            (0.0, 0.0),
            0.0,
            self.drum_tip_radius,
            0.0,
            SEGMENTS,
        ));
        m.append(&MeshBuilder::annulus_y(
            (0.0, 0.0),
            0.0,
            self.drum_tip_radius,
            l,
            SEGMENTS,
        ));
        let r0 = self.drum_core_radius - 2.0;
        let r1 = self.drum_tip_radius;
        for k in 0..bars {
            let a = TAU * k as f64 / bars as f64;
            let radial = Vec3::new(a.cos(), 0.0, a.sin());
            let tangential = Vec3::new(-a.sin(), 0.0, a.cos());
            m.append(&MeshBuilder::oriented_box(
                radial * ((r0 + r1) / 2.0) + Vec3::new(0.0, l / 2.0, 0.0),
                [radial, Vec3::y(), tangential],
                [(r1 - r0) / 2.0, l / 2.0, self.bar_width / 2.0],
            ));
        }
        m
    }

    /// Angles (rad) of the concave's lower arc: start and end.
    fn concave_arc(&self) -> (f64, f64) {
        let half = self.concave_span.to_radians() / 2.0;
        (1.5 * PI - half, 1.5 * PI + half)
    }

    /// The concave: longitudinal bars on the lower arc with `concave_gap` between them.
    pub fn concave(&self) -> MeshBuilder {
        let (a0, a1) = self.concave_arc();
        let rc = self.concave_radius();
        let t = self.concave_bar_thickness;
        let pitch = (self.concave_bar_width + self.concave_gap) / (rc + t / 2.0);
        let n = ((a1 - a0) / pitch).floor() as usize + 1;
        let first = a0 + ((a1 - a0) - (n - 1) as f64 * pitch) / 2.0;
        let mut m = MeshBuilder::default();
        let l = self.drum_length;
        for k in 0..n {
            let a = first + pitch * k as f64;
            let radial = Vec3::new(a.cos(), 0.0, a.sin());
            let tangential = Vec3::new(-a.sin(), 0.0, a.cos());
            m.append(&MeshBuilder::oriented_box(
                radial * (rc + t / 2.0) + Vec3::new(0.0, l / 2.0, 0.0),
                [radial, Vec3::y(), tangential],
                [t / 2.0, l / 2.0 + 2.0, self.concave_bar_width / 2.0],
            ));
        }
        m
    }

    /// Inlet window on the cover: angles (rad) of its two edges.
    fn inlet_arc(&self) -> (f64, f64) {
        let c = self.inlet_angle.to_radians();
        let half = self.inlet_width / self.concave_radius() / 2.0;
        (c - half, c + half)
    }

    /// The upper cover: the rest of the circle at the concave radius, open at the inlet.
    pub fn cover(&self) -> MeshBuilder {
        let (c0, c1) = self.concave_arc();
        let (i0, i1) = self.inlet_arc();
        let rc = self.concave_radius();
        let l = self.drum_length;
        // From the concave's end (past 2π) round to the inlet, and from the inlet round to
        // the concave's start.
        let seg = |from: f64, to: f64| {
            let n = ((to - from) / TAU * SEGMENTS as f64).ceil().max(1.0) as usize;
            MeshBuilder::cylinder_y((0.0, 0.0), rc, (-1.0, l + 1.0), (from, to), n)
        };
        let mut m = seg(c1 - TAU, i0);
        m.append(&seg(i1, c0));
        m
    }

    /// The inlet's check flap: the cover's arc across the inlet window, wound so that its
    /// front faces the drum. Listed in the machine file as a one-sided part (`side: Front`),
    /// it lets pods fall from the hopper into the drum and turns back those the bars throw up
    /// at it, as the cover does (src/boundary/contacts.rs, one-sided parts).
    pub fn inlet_flap(&self) -> MeshBuilder {
        let (i0, i1) = self.inlet_arc();
        let n = ((i1 - i0) / TAU * SEGMENTS as f64).ceil().max(1.0) as usize;
        // From i1 down to i0: the reversed winding puts the normals towards the axis.
        MeshBuilder::cylinder_y(
            (0.0, 0.0),
            self.concave_radius(),
            (-1.0, self.drum_length + 1.0),
            (i1, i0),
            n,
        )
    }

    /// The two fixed end plates, just outside the rotor's end disks.
    pub fn end_plates(&self) -> MeshBuilder {
        let r = self.concave_radius() + self.concave_bar_thickness + 5.0;
        let mut m = MeshBuilder::annulus_y((0.0, 0.0), 0.0, r, -1.5, SEGMENTS);
        m.append(&MeshBuilder::annulus_y(
            (0.0, 0.0),
            0.0,
            r,
            self.drum_length + 1.5,
            SEGMENTS,
        ));
        m
    }

    /// The feed hopper above the inlet: two walls flaring out from the window's edges, closed
    /// at both ends, and at the top when `hopper_lid`.
    pub fn hopper(&self) -> MeshBuilder {
        let (i0, i1) = self.inlet_arc();
        let rc = self.concave_radius();
        let l = self.drum_length;
        let p = |a: f64| Vec3::new(rc * a.cos(), 0.0, rc * a.sin());
        let (e0, e1) = (p(i1), p(i0)); // e0 on the −x side (larger angle), e1 on the +x side
        let top = e0.z.max(e1.z) + self.hopper_height;
        let flare = 0.35 * self.hopper_height;
        let t0 = Vec3::new(e0.x - flare, 0.0, top);
        let t1 = Vec3::new(e1.x + flare, 0.0, top);
        let ly = Vec3::new(0.0, l + 1.0, 0.0);
        let y0 = Vec3::new(0.0, -1.0, 0.0);
        let mut m = MeshBuilder::default();
        m.quad(e0 + y0, t0 + y0, t0 + ly, e0 + ly);
        m.quad(e1 + y0, e1 + ly, t1 + ly, t1 + y0);
        // End walls of the funnel.
        for y in [y0, ly] {
            m.quad(e0 + y, e1 + y, t1 + y, t0 + y);
        }
        if self.hopper_lid {
            m.quad(t0 + y0, t1 + y0, t1 + ly, t0 + ly);
        }
        m
    }

    /// Centre of the vibrating screen, mm.
    pub fn screen_centre(&self) -> Vec3 {
        Vec3::new(0.0, self.drum_length / 2.0, -self.screen_depth)
    }

    /// The vibrating screen: a plate under the concave sloping down towards +x, with side
    /// boards.
    pub fn screen(&self) -> MeshBuilder {
        let s = self.screen_slope.to_radians();
        let along = Vec3::new(s.cos(), 0.0, -s.sin());
        let half = self.screen_length / 2.0;
        let c = self.screen_centre();
        let (y0, y1) = (-20.0, self.drum_length + 20.0);
        let at = |u: f64, y: f64, h: f64| c + along * u + Vec3::new(0.0, y - c.y, h);
        let mut m = MeshBuilder::default();
        m.quad(
            at(-half, y0, 0.0),
            at(-half, y1, 0.0),
            at(half, y1, 0.0),
            at(half, y0, 0.0),
        );
        for y in [y0, y1] {
            m.quad(
                at(-half, y, 0.0),
                at(half, y, 0.0),
                at(half, y, 40.0),
                at(-half, y, 40.0),
            );
        }
        // Back board at the upper end.
        m.quad(
            at(-half, y0, 0.0),
            at(-half, y0, 40.0),
            at(-half, y1, 40.0),
            at(-half, y1, 0.0),
        );
        m
    }

    /// Height of the casing floor, mm.
    pub fn floor_height(&self) -> f64 {
        -self.screen_depth - 120.0
    }

    /// The casing: floor and four walls around drum chamber and screen.
    pub fn casing(&self) -> MeshBuilder {
        let x = self.screen_length / 2.0 + 60.0;
        let (y0, y1) = (-25.0, self.drum_length + 25.0);
        let (z0, z1) = (
            self.floor_height(),
            self.concave_radius() + self.hopper_height + 60.0,
        );
        let mut m = MeshBuilder::default();
        let v = Vec3::new;
        m.quad(v(-x, y0, z0), v(-x, y1, z0), v(x, y1, z0), v(x, y0, z0));
        m.quad(v(-x, y0, z0), v(-x, y0, z1), v(-x, y1, z1), v(-x, y1, z0));
        m.quad(v(x, y0, z0), v(x, y1, z0), v(x, y1, z1), v(x, y0, z1));
        m.quad(v(-x, y0, z0), v(x, y0, z0), v(x, y0, z1), v(-x, y0, z1));
        m.quad(v(-x, y1, z0), v(-x, y1, z1), v(x, y1, z1), v(x, y1, z0));
        m
    }

    /// Writes every part mesh into `dir` as binary STL (mm), with the main drum and a drum
    /// with `alt_bars` bars; returns the files written.
    pub fn write_meshes(&self, dir: &Path, alt_bars: usize) -> Result<Vec<PathBuf>> {
        let parts = [
            ("drum.stl", self.drum(self.bar_count)),
            (
                &format!("drum_{alt_bars}bars.stl") as &str,
                self.drum(alt_bars),
            ),
            ("concave.stl", self.concave()),
            ("cover.stl", self.cover()),
            ("flap.stl", self.inlet_flap()),
            ("end_plates.stl", self.end_plates()),
            ("hopper.stl", self.hopper()),
            ("screen.stl", self.screen()),
            ("casing.stl", self.casing()),
        ];
        let mut files = Vec::new();
        for (name, mesh) in parts.iter() {
            let path = dir.join(name);
            mesh.write_stl(&path)?;
            files.push(path);
        }
        Ok(files)
    }
}
