//! Load a URDF and print its joints and its joint-space mass matrix D(q) at q = 0
//! (Choi–Lee eq. 1; computed by CRBA, kg·m² for revolute joints).
//!
//! ```text
//! cargo run --release --example inspect_robot -- [URDF]     # default assets/urdf/ur5.urdf
//! ```
//!
//! Prints the robot name, one line per moving joint (index, name, type, effort limit) and the
//! n × n mass matrix, one row per line.

use loadshare::dynamics::{Data, Model, crba};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args().nth(1).map_or_else(
        || std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/urdf/ur5.urdf"),
        std::path::PathBuf::from,
    );
    let model = Model::from_urdf_file(&path, &Default::default())?;
    let mut data = Data::new(&model);
    println!(
        "robot `{}`: {} joints, total mass {} kg",
        model.name,
        model.nv(),
        model.total_mass()
    );
    for (i, j) in model.joints.iter().enumerate() {
        println!(
            "  {i:2} {:24} {:?} effort {}",
            j.name, j.joint_type, j.limits.effort
        );
    }
    let q = vec![0.0; model.nv()];
    let d = crba(&model, &mut data, &q)?;
    println!("mass matrix D(0):");
    for r in 0..d.nrows() {
        let row: Vec<String> = (0..d.ncols())
            .map(|c| format!("{:10.6}", d[(r, c)]))
            .collect();
        println!("  {}", row.join(" "));
    }
    Ok(())
}
