//! User story: "What are the modes of my two-storey frame?" A shear building from column
//! properties (storey stiffness = columns x 12 EI / h^3), its natural frequencies and shapes.
//!
//! Run: `cargo run --example shear_building_modes`

use modalkit::model::ShapeNormalization;
use modalkit::model::{shear_building, storey_stiffness};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // Steel HEB 140 columns (I = 15.1e-6 m^4), 3 m storeys, 4 columns per storey, 6 t floors.
    let k = storey_stiffness(4, 210e9, 15.1e-6, 3.0)?;
    let frame = shear_building(&[6000.0, 6000.0], &[k, k], None)?.with_modal_damping(&[0.02])?;
    let modes = frame.modes()?;
    println!("storey stiffness {:.4e} N/m", k);
    for i in 0..modes.len() {
        println!(
            "mode {}: {:.3} Hz, zeta {:.3}, shape (largest component +1) {:?}",
            i + 1,
            modes.natural_frequency_hz[i],
            modes.zeta[i].unwrap_or(0.0),
            modes.shape(i, ShapeNormalization::MaxAbs)
        );
    }
    Ok(())
}
