//! Where the cup and its handle stand, as the plant reports them (`cup_x`, `cup_y`,
//! `cup_radius`, `handle_radius`, `handle_angle`): read by the probes, drawn by the figures.

/// Cup and handle as seen from above (m, world frame).
#[derive(Debug, Clone, Copy, serde::Serialize, serde::Deserialize)]
pub struct Geometry {
    pub cup_x: f64,
    pub cup_y: f64,
    pub cup_radius: f64,
    pub handle_radius: f64,
    /// Where the handle sits on the cup wall, rad from +x (0: the +x wall, the default).
    #[serde(default)]
    pub handle_angle: f64,
}

impl Geometry {
    /// The handle's centre: on the cup wall at `handle_angle`.
    pub fn handle_centre(&self) -> (f64, f64) {
        (self.cup_x + self.cup_radius * self.handle_angle.cos(), self.cup_y + self.cup_radius * self.handle_angle.sin())
    }
}
