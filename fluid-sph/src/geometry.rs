//! Geometry of the channel, the bodies and the open boundaries (Turek & Hron 2006 layout).

use serde::{Deserialize, Serialize};

/// A solid region used to exclude fluid and to detect particles that left through a wall.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Shape {
    /// |x − centre| < radius.
    Disc {
        /// Centre \[m\].
        centre: [f64; 2],
        /// Radius \[m\].
        radius: f64,
    },
    /// The outside of a circle, |x − centre| > radius (the solid around a Couette cell).
    Exterior {
        /// Centre \[m\].
        centre: [f64; 2],
        /// Radius \[m\].
        radius: f64,
    },
    /// Axis-aligned rectangle min < x < max.
    Rect {
        /// Lower-left corner \[m\].
        min: [f64; 2],
        /// Upper-right corner \[m\].
        max: [f64; 2],
    },
}

impl Shape {
    /// Signed distance to the boundary \[m\]: negative inside.
    pub fn signed_distance(&self, p: [f64; 2]) -> f64 {
        match *self {
            Shape::Disc { centre, radius } => {
                ((p[0] - centre[0]).powi(2) + (p[1] - centre[1]).powi(2)).sqrt() - radius
            }
            Shape::Exterior { centre, radius } => {
                radius - ((p[0] - centre[0]).powi(2) + (p[1] - centre[1]).powi(2)).sqrt()
            }
            Shape::Rect { min, max } => {
                let c = [0.5 * (min[0] + max[0]), 0.5 * (min[1] + max[1])];
                let e = [0.5 * (max[0] - min[0]), 0.5 * (max[1] - min[1])];
                let q = [(p[0] - c[0]).abs() - e[0], (p[1] - c[1]).abs() - e[1]];
                let outside = (q[0].max(0.0).powi(2) + q[1].max(0.0).powi(2)).sqrt();
                outside + q[0].max(q[1]).min(0.0)
            }
        }
    }
}

/// The rigid cylinder.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Cylinder {
    /// Centre \[m\] (Turek–Hron: (0.2, 0.2)).
    pub centre: [f64; 2],
    /// Radius \[m\] (0.05).
    pub radius: f64,
}

/// How a body's boundary particles move.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BodyMotion {
    /// Fixed in space.
    Fixed,
    /// Positions, velocities and accelerations set from outside (coupling).
    Driven,
}

/// The plate behind the cylinder: from the cylinder centre to centre.x + radius + length, of
/// thickness `thickness`, centred at centre.y + `y_offset`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Plate {
    /// Free length behind the cylinder \[m\] (0.35).
    pub length: f64,
    /// Thickness \[m\] (0.02).
    pub thickness: f64,
    /// Offset of the plate mid-line from the cylinder centre in y \[m\] (0).
    pub y_offset: f64,
    /// Fixed (CFD) or driven by a structural solver (FSI).
    pub motion: BodyMotion,
}

/// Parabolic inflow u(y, t) = 1.5 Ū · 4 (y − y0)(y0 + H − y)/H² · ramp(t) with the Turek–Hron
/// ramp (1 − cos(π t/T))/2 for t < T.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParabolicInflow {
    /// Mean inflow speed Ū [m/s].
    pub mean: f64,
    /// Channel bottom y0 \[m\].
    pub y0: f64,
    /// Channel height H \[m\].
    pub height: f64,
    /// Ramp time T \[s\] (Turek–Hron: 2 s); 0 = no ramp.
    pub ramp_time: f64,
}

impl ParabolicInflow {
    /// Ramp factor in [0, 1].
    pub fn ramp(&self, t: f64) -> f64 {
        if self.ramp_time > 0.0 && t < self.ramp_time {
            0.5 * (1.0 - (std::f64::consts::PI * t / self.ramp_time).cos())
        } else {
            1.0
        }
    }
    /// u_x(y, t) [m/s].
    pub fn velocity(&self, y: f64, t: f64) -> f64 {
        let s = y - self.y0;
        let h = self.height;
        if s <= 0.0 || s >= h {
            return 0.0;
        }
        1.5 * self.mean * 4.0 * s * (h - s) / (h * h) * self.ramp(t)
    }
    /// Flux ∫ u dy at time t [m²/s].
    pub fn flux(&self, t: f64) -> f64 {
        self.mean * self.height * self.ramp(t)
    }
}

/// What bounds the channel in x.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum ChannelEnds {
    /// Parabolic inflow buffer at x = 0 and free-outlet buffer at x = L.
    Open(ParabolicInflow),
    /// Periodic in x (no buffers).
    Periodic,
    /// Walls at x = 0 and x = L.
    Closed,
}

/// A 2D channel [0, L] × [0, H] with optional cylinder and plate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChannelGeometry {
    /// Length L \[m\] (2.5).
    pub length: f64,
    /// Height H \[m\] (0.41).
    pub height: f64,
    /// The cylinder.
    pub cylinder: Option<Cylinder>,
    /// The plate (requires the cylinder).
    pub plate: Option<Plate>,
    /// Channel ends.
    pub ends: ChannelEnds,
}

impl ChannelGeometry {
    /// The Turek–Hron channel with cylinder and plate, open ends, mean inflow `mean`.
    pub fn turek_hron(mean: f64, plate: bool) -> Self {
        Self {
            length: 2.5,
            height: 0.41,
            cylinder: Some(Cylinder {
                centre: [0.2, 0.2],
                radius: 0.05,
            }),
            plate: plate.then_some(Plate {
                length: 0.35,
                thickness: 0.02,
                y_offset: 0.0,
                motion: BodyMotion::Fixed,
            }),
            ends: ChannelEnds::Open(ParabolicInflow {
                mean,
                y0: 0.0,
                height: 0.41,
                ramp_time: 2.0,
            }),
        }
    }

    /// The plate rectangle (from the cylinder centre to the tip), if any.
    pub fn plate_rect(&self) -> Option<Shape> {
        let (c, p) = (self.cylinder?, self.plate?);
        let yc = c.centre[1] + p.y_offset;
        Some(Shape::Rect {
            min: [c.centre[0], yc - 0.5 * p.thickness],
            max: [c.centre[0] + c.radius + p.length, yc + 0.5 * p.thickness],
        })
    }
}
